"""Composite skills as BehaviorTree.CPP subtrees with ports, and the choice of the detail view's
branch: small trees built here, checked with the real BehaviorTree.CPP."""

from __future__ import annotations

import xml.etree.ElementTree as ET

import py_trees
import pytest

from trees.dumps import (
    BranchChoiceError,
    check_detail,
    choose_branch,
    describe,
    load_btcpp_tree,
    to_btcpp_xml,
)
from trees.dumps.btcpp_check import BtcppXmlError


class Step(py_trees.behaviours.Success):
    def __init__(self, name: str, kind: str, **ports: str):
        super().__init__(name)
        self.kind = kind
        self.ports = ports

    def dump_type(self) -> str:
        return self.kind

    def dump_attributes(self) -> dict[str, str]:
        return dict(self.ports)


class Skill(py_trees.composites.Sequence):
    """A composite skill: carry a part to a place."""

    def __init__(self, agent: str, part: str, at: str, extra: bool = False):
        children: list[py_trees.behaviour.Behaviour] = [
            Step(f"{agent} pick {part}", "Pick", agent=agent, part=part),
            Step(f"{agent} place {part} at {at}", "Place", agent=agent, part=part, at=at),
        ]
        if extra:
            children.append(Step(f"{agent} wave", "Wave", agent=agent))
        super().__init__(f"{agent}:carry:{part}:{at}", memory=True, children=children)
        self.ports = {"agent": agent, "part": part, "target": at}

    def dump_type(self) -> str:
        return "Carry"

    def dump_attributes(self) -> dict[str, str]:
        return dict(self.ports)


def tree(*skills: py_trees.behaviour.Behaviour) -> py_trees.composites.Sequence:
    return py_trees.composites.Sequence("job", memory=True, children=list(skills))


def test_one_subtree_per_skill_class_and_btcpp_passes_each_call_its_values() -> None:
    xml = to_btcpp_xml(describe(tree(Skill("robot", "heater", "fixture"), Skill("human", "ring", "table"))))
    document = ET.fromstring(xml)
    assert [t.get("ID") for t in document.findall("BehaviorTree")] == ["job", "Carry"]
    body = document.find("BehaviorTree[@ID='Carry']/Sequence")
    assert body is not None
    assert [(e.tag, e.get("name"), dict(e.attrib)) for e in body] == [
        ("Pick", "agent pick part", {"name": "agent pick part", "agent": "{agent}", "part": "{part}"}),
        ("Place", "agent place part at target",
         {"name": "agent place part at target", "agent": "{agent}", "at": "{target}", "part": "{part}"}),
    ]
    model = document.find("TreeNodesModel/SubTree[@ID='Carry']")
    assert model is not None and [p.get("name") for p in model] == ["agent", "part", "target"]
    run = load_btcpp_tree(xml)
    assert run.tick() == "SUCCESS"
    assert run.ports["robot:carry:heater:fixture/agent place part at target"] == {
        "agent": "robot", "at": "fixture", "part": "heater"}
    assert run.ports["human:carry:ring:table/agent pick part"] == {"agent": "human", "part": "ring"}
    assert run.ticked == ["robot:carry:heater:fixture/agent pick part",
                          "robot:carry:heater:fixture/agent place part at target",
                          "human:carry:ring:table/agent pick part",
                          "human:carry:ring:table/agent place part at target"]


def test_a_different_body_is_a_type_of_its_own() -> None:
    xml = to_btcpp_xml(describe(tree(Skill("robot", "heater", "fixture"),
                                     Skill("human", "ring", "table", extra=True))))
    document = ET.fromstring(xml)
    calls = [e.get("ID") for e in document.iter("SubTree") if e.get("name")]
    assert calls == ["Carry", "Carry_2"]
    assert load_btcpp_tree(xml).tick() == "SUCCESS"


def test_a_reference_to_no_port_of_the_subtree_is_refused() -> None:
    xml = to_btcpp_xml(describe(tree(Skill("robot", "heater", "fixture"))))
    broken = xml.replace('part="{part}" />', 'part="{parts}" />', 1)
    assert broken != xml
    with pytest.raises(BtcppXmlError, match=r"part='\{parts\}' names no port of Carry"):
        load_btcpp_tree(broken)
    unknown = xml.replace('<SubTree ID="Carry" name', '<SubTree ID="Cary" name')
    with pytest.raises(BtcppXmlError, match="SubTree ID 'Cary' is not a BehaviorTree of the file"):
        load_btcpp_tree(unknown)


def test_the_detail_branch_by_number_key_or_action() -> None:
    from knowledge.learning import Profile
    from knowledge.model import load_model
    from knowledge.proposals import engine_for
    from trees.cli.demo import VARIANTS
    from trees.compiler import compile_policy
    from trees.dumps import policy_view

    model = load_model("heater")
    profile = Profile("heater", "demo")
    for _, _, ids in VARIANTS:
        for before, aid, after in engine_for(model).transitions(ids):
            profile.update(before.key, aid, after.key, final=after.is_final(model))
    policy = compile_policy(model, profile)
    view = policy_view(policy)
    assert view is not None
    third = view.branches[2]
    assert choose_branch(view, None) == 1
    assert choose_branch(view, "3") == choose_branch(view, 3) == 3
    assert choose_branch(view, third.key) == 3
    assert choose_branch(view, third.action) == 3
    with pytest.raises(BranchChoiceError, match=r"branch 11: the tree has branches 1 to 10:\n  1: "):
        choose_branch(view, 11)
    with pytest.raises(BranchChoiceError, match="'nothing' is no branch number, state key or action id"):
        choose_branch(view, "nothing")
    with pytest.raises(BranchChoiceError, match="not a compiled policy"):
        check_detail(tree(Skill("robot", "heater", "fixture")), "1")
    assert check_detail(tree(), None) is None
