"""The dumps of a py_trees tree: golden files, determinism, and that every format parses.

Golden files live in ``tests/trees/golden/``.  After an intended change of a format, rewrite
them with ``COBOT_UPDATE_GOLDEN=1 .venv/bin/python -m pytest tests/trees -k dumps`` and review
the diff before committing.
"""

from __future__ import annotations

import json
import os
import xml.etree.ElementTree as ET
from dataclasses import dataclass, field
from pathlib import Path

import py_trees
import pydot
import pytest
from py_trees.common import ParallelPolicy, Status

from trees.dumps import (
    FORMATS,
    BtcppXmlError,
    DumpError,
    check_btcpp_xml,
    describe,
    format_value,
    identifier,
    load_btcpp_tree,
    render_dumps,
    to_btcpp_xml,
    write_dumps,
)

GOLDEN = Path(__file__).parent / "golden"
UPDATE = os.environ.get("COBOT_UPDATE_GOLDEN") == "1"
SVG = "{http://www.w3.org/2000/svg}"


@dataclass(frozen=True)
class SkillSpec:
    """A stand-in for a skill description: a name and parameter values."""

    name: str
    parameters: dict[str, object] = field(default_factory=dict)
    kind: str = "action"


class Skill(py_trees.behaviour.Behaviour):
    """A leaf described by a ``spec`` (no dump methods): type and ports come from the spec."""

    # The JSON dump records the class's module, which depends on how pytest imports this file.
    __module__ = "golden_example"

    def __init__(self, name: str, spec: SkillSpec, result: Status = Status.SUCCESS):
        super().__init__(name)
        self.spec = spec
        self.result = result

    def update(self) -> Status:
        self.feedback_message = f"{self.spec.name} {self.result.name.lower()}"
        return self.result


class Done(py_trees.behaviour.Behaviour):
    """A plain leaf without a spec or dump methods."""

    def update(self) -> Status:
        return Status.SUCCESS


class Guard(py_trees.behaviour.Behaviour):
    """A leaf that implements the dump protocol itself."""

    __module__ = "golden_example"

    def __init__(self, name: str, question: str, answer: bool):
        super().__init__(name)
        self.question = question
        self.answer = answer

    def dump_kind(self) -> str:
        return "Condition"

    def dump_type(self) -> str:
        return "IsTrue"

    def dump_attributes(self) -> dict[str, object]:
        return {"question": self.question, "expected": True}

    def update(self) -> Status:
        self.feedback_message = f"{self.question} {'yes' if self.answer else 'no'}"
        return Status.SUCCESS if self.answer else Status.FAILURE


def example_tree() -> py_trees.behaviour.Behaviour:
    """The golden example: every kind of node, with memory on and off."""
    pick = SkillSpec("Pick", {"part": "base", "speed": 0.25, "grasp": ["top", "side"]})
    place = SkillSpec("Place", {"part": "base", "target": "fixture"})
    guarded = py_trees.composites.Sequence(
        "place base",
        memory=False,
        children=[
            Guard("gripper empty?", "gripper empty?", True),
            py_trees.decorators.Retry("retry pick", Skill("pick base", pick), num_failures=3),
            Skill("place base", place),
        ],
    )
    both = py_trees.composites.Parallel(
        "hold and screw",
        policy=ParallelPolicy.SuccessOnAll(synchronise=True),
        children=[
            Skill("hold lid", SkillSpec("Hold", {"part": "lid"})),
            py_trees.decorators.Inverter(
                "not jammed", Guard("jammed?", "screw jammed?", answer=False)
            ),
        ],
    )
    teach = py_trees.decorators.FailureIsSuccess(
        "teach if unknown", Skill("teach", SkillSpec("Teach"), result=Status.FAILURE)
    )
    return py_trees.composites.Selector(
        "Heater assembly",
        memory=False,
        children=[
            py_trees.composites.Sequence("taught path", memory=True, children=[guarded, both]),
            teach,
        ],
    )


def _golden(name: str, text: str) -> None:
    path = GOLDEN / name
    if UPDATE:
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(text, encoding="utf-8", newline="\n")
    assert path.exists(), f"no golden file {path}: run with COBOT_UPDATE_GOLDEN=1"
    assert text == path.read_text(encoding="utf-8"), (
        f"{name} differs from its golden file; if intended, rerun with COBOT_UPDATE_GOLDEN=1"
    )


@pytest.mark.parametrize("suffix", FORMATS)
def test_dumps_match_golden_files(suffix: str) -> None:
    _golden(f"example.{suffix}", render_dumps(example_tree())[suffix])


@pytest.mark.parametrize("suffix", FORMATS)
def test_dumps_with_status_match_golden_files(suffix: str) -> None:
    root = example_tree()
    root.tick_once()
    _golden(f"example_status.{suffix}", render_dumps(root, with_status=True)[suffix])


def test_write_dumps_writes_every_format_twice_byte_identical(tmp_path: Path) -> None:
    first = write_dumps(example_tree(), tmp_path / "a", "heater", png=True)
    second = write_dumps(example_tree(), tmp_path / "b", "heater", png=True)
    assert sorted(first) == sorted([*FORMATS, "png"])
    for suffix, path in first.items():
        assert path.name == f"heater.{suffix}"
        assert path.read_bytes() == second[suffix].read_bytes(), suffix
    assert first["png"].read_bytes().startswith(b"\x89PNG")
    assert not list((tmp_path / "a").glob(".*.tmp"))


def test_write_dumps_rejects_a_stem_with_directories(tmp_path: Path) -> None:
    with pytest.raises(ValueError, match="stem must be a plain file name"):
        write_dumps(example_tree(), tmp_path, "sub/heater")


def test_exported_xml_loads_in_behaviortree_cpp(tmp_path: Path) -> None:
    paths = write_dumps(example_tree(), tmp_path, "heater")
    check = check_btcpp_xml(paths["xml"])
    assert check.main_tree == "Heater_assembly"
    assert check.nodes == len(describe(example_tree()).walk())
    models = {m.id: (m.category, m.ports) for m in check.custom}
    assert models == {
        "Hold": ("Action", ("part",)),
        "IsTrue": ("Condition", ("expected", "question")),
        "Pick": ("Action", ("grasp", "part", "speed")),
        "Place": ("Action", ("part", "target")),
        "Teach": ("Action", ()),
    }


def test_btcpp_tree_ticks_like_py_trees_on_the_example(tmp_path: Path) -> None:
    root = example_tree()
    results = {n.name: n for n in root.iterate() if isinstance(n, Skill | Guard)}

    def leaf(_node_id: str, name: str) -> str:
        node = results[name]
        if isinstance(node, Guard):
            return "SUCCESS" if node.answer else "FAILURE"
        return node.result.name

    run = load_btcpp_tree(write_dumps(root, tmp_path, "heater")["xml"], leaf)
    root.tick_once()
    assert run.tick() == root.status.name == "SUCCESS"
    assert run.ticked[:3] == ["gripper empty?", "pick base", "place base"]


def test_svg_is_well_formed_with_one_element_per_node() -> None:
    root = example_tree()
    root.tick_once()
    svg = ET.fromstring(render_dumps(root, with_status=True)["svg"])
    groups = [g for g in svg.iter(f"{SVG}g") if "node" in g.get("class", "").split()]
    names = [n.name for n in describe(root).walk()]
    assert [g.get("data-name") for g in groups] == names
    classes = {g.get("data-name"): g.get("class", "").split() for g in groups}
    assert classes["Heater assembly"] == ["node", "selector", "success"]
    assert classes["jammed?"] == ["node", "condition", "failure"]
    assert [e.tag for e in groups[0]][:2] == [f"{SVG}title", f"{SVG}rect"]
    assert groups[names.index("jammed?")].find(f"{SVG}ellipse") is not None
    assert groups[names.index("retry pick")].find(f"{SVG}polygon") is not None


def test_svg_boxes_do_not_overlap() -> None:
    from trees.dumps import layout

    placed = layout(describe(example_tree())).nodes
    for a in placed:
        for b in placed:
            if a.index < b.index and a.depth == b.depth:
                assert (
                    a.x + a.width / 2 <= b.x - b.width / 2 or b.x + b.width / 2 <= a.x - a.width / 2
                )


def test_dot_parses_with_pydot() -> None:
    graphs = pydot.graph_from_dot_data(render_dumps(example_tree())["dot"])
    assert graphs is not None and len(graphs) == 1
    assert len(graphs[0].get_nodes()) == len(list(example_tree().iterate())) + 2  # + defaults
    assert len(graphs[0].get_edges()) == len(list(example_tree().iterate())) - 1


def test_json_form_is_nested_and_has_a_py_trees_js_snapshot() -> None:
    document = json.loads(render_dumps(example_tree())["json"])
    tree = document["tree"]
    assert (tree["name"], tree["kind"], tree["memory"]) == ("Heater assembly", "Selector", False)
    pick = tree["children"][0]["children"][0]["children"][1]["children"][0]
    assert pick == {
        "name": "pick base",
        "type": "Pick",
        "kind": "Action",
        "class": "golden_example.Skill",
        "attributes": {"grasp": "top;side", "part": "base", "speed": "0.25"},
        "memory": None,
        "children": [],
    }
    snapshot = document["py_trees_js"]
    assert snapshot["behaviours"]["1"]["children"] == ["2", "12"]
    assert snapshot["visited_path"] == []


def test_awkward_names_survive_every_format(tmp_path: Path) -> None:
    names = ['quote " and <tag> & amp', "ünïcödé → 部品", "line\nbreak", "{bb_key}", "name"]
    root = py_trees.composites.Sequence(
        "3 × root",
        memory=True,
        children=[
            Skill(
                n, SkillSpec("Pick up", {"name": n, "ID": 1, "1st": 2.0, "": 0} if i == 0 else {})
            )
            for i, n in enumerate(names[:1])
        ]
        + [py_trees.behaviours.Success(n) for n in names[1:]],
    )
    with pytest.raises(DumpError, match="attribute keys must be non-empty strings"):
        render_dumps(root)
    root.children[0].spec.parameters.pop("")  # type: ignore[attr-defined]
    paths = write_dumps(root, tmp_path, "awkward")
    check = check_btcpp_xml(paths["xml"])
    assert check.main_tree == "N3_root"
    assert {m.id: m.ports for m in check.custom}["Pick_up"] == ("ID_", "N1st", "name_")
    xml_names = [e.get("name") for e in ET.parse(paths["xml"]).getroot().iter() if e.get("name")]
    assert names[0] in xml_names and "line\nbreak" in xml_names
    svg_names = [g.get("data-name") for g in ET.parse(paths["svg"]).getroot().iter(f"{SVG}g")]
    assert "ünïcödé → 部品" in svg_names
    assert pydot.graph_from_dot_data(paths["dot"].read_text(encoding="utf-8"))
    assert json.loads(paths["json"].read_text(encoding="utf-8"))["tree"]["name"] == "3 × root"


def test_leaf_types_that_clash_with_builtins_or_each_other_get_distinct_ids() -> None:
    class Sequence(Done):  # a leaf named like a BT.CPP control node
        pass

    class Checked(Done):
        def __init__(self, name: str, kind: str):
            super().__init__(name)
            self.kind = kind

    root = py_trees.composites.Selector(
        "r",
        memory=True,
        children=[Sequence("s"), Checked("a", "action"), Checked("c", "condition")],
    )
    document = ET.fromstring(to_btcpp_xml(describe(root)))
    model = {e.get("ID"): e.tag for e in document.find("TreeNodesModel") or []}
    assert model == {
        "SequenceAction": "Action",
        "CheckedAction": "Action",
        "CheckedCondition": "Condition",
    }
    load_btcpp_tree(to_btcpp_xml(describe(root)))
    for tree_name, expected in [("Checked", "Checked"), ("CheckedAction", "CheckedActionTree")]:
        root.name = tree_name
        assert check_main_tree(to_btcpp_xml(describe(root))) == expected


def check_main_tree(xml: str) -> str:
    """The main tree ID, after checking that BehaviorTree.CPP loads the document."""
    load_btcpp_tree(xml).tick()
    return ET.fromstring(xml).get("main_tree_to_execute", "")


def test_mapping_of_composites_and_decorators() -> None:
    leaf = py_trees.behaviours.Success
    root = py_trees.composites.Sequence(
        "root",
        memory=False,
        children=[
            py_trees.composites.Sequence("seq", memory=True, children=[leaf("a")]),
            py_trees.composites.Selector("sel", memory=True, children=[leaf("b")]),
            py_trees.composites.Selector("rsel", memory=False, children=[leaf("c")]),
            py_trees.composites.Parallel(
                "one", policy=ParallelPolicy.SuccessOnOne(), children=[leaf("d")]
            ),
            py_trees.decorators.SuccessIsFailure("sif", leaf("e")),
            py_trees.decorators.Repeat("rep", leaf("f"), num_success=2),
            py_trees.decorators.Timeout("to", leaf("g"), duration=1.5),
            py_trees.decorators.OneShot(
                "once", leaf("h"), py_trees.common.OneShotPolicy.ON_COMPLETION
            ),
            py_trees.decorators.RunningIsFailure("rif", leaf("i")),
            py_trees.composites.Sequence("empty seq", memory=True),
            py_trees.composites.Selector("empty sel", memory=False),
        ],
    )
    xml = to_btcpp_xml(describe(root))
    main = ET.fromstring(xml).find("BehaviorTree")
    assert main is not None
    top = main[0]
    assert top.tag == "ReactiveSequence"
    assert [(e.tag, {k: v for k, v in e.attrib.items() if k != "name"}) for e in top] == [
        ("Sequence", {}),
        ("Fallback", {}),
        ("ReactiveFallback", {}),
        ("Parallel", {"success_count": "1", "failure_count": "1"}),
        ("ForceFailure", {}),
        ("Repeat", {"num_cycles": "2"}),
        ("Timeout", {"msec": "1500"}),
        ("RunOnce", {"then_skip": "false"}),
        ("RunningIsFailure", {}),
        ("AlwaysSuccess", {}),
        ("AlwaysFailure", {}),
    ]
    assert load_btcpp_tree(xml).tick() == "FAILURE"  # ForceFailure


def test_check_reports_every_problem_with_the_node(tmp_path: Path) -> None:
    path = tmp_path / "bad.xml"
    path.write_text(
        '<root BTCPP_format="4" main_tree_to_execute="Main"><BehaviorTree ID="Main">'
        '<Sequence name="s"><Pick name="p" part="x" colour="red"/><Mystery name="m"/></Sequence>'
        '</BehaviorTree><TreeNodesModel><Action ID="Pick"><input_port name="part"/></Action>'
        "</TreeNodesModel></root>",
        encoding="utf-8",
    )
    with pytest.raises(BtcppXmlError) as caught:
        check_btcpp_xml(path)
    assert caught.value.problems == (
        "<Pick name='p'>: attribute 'colour' is not a port of Pick; ports: ['part']",
        "<Mystery name='m'>: node type 'Mystery' is neither built in nor in TreeNodesModel",
    )
    path.write_text(path.read_text().replace('main_tree_to_execute="Main"', ""), "utf-8")
    with pytest.raises(BtcppXmlError, match="main_tree_to_execute='' is not a BehaviorTree"):
        check_btcpp_xml(path)


def test_check_surfaces_behaviortree_cpp_errors() -> None:
    xml = (
        '<root BTCPP_format="4" main_tree_to_execute="Main"><BehaviorTree ID="Main">'
        '<RetryUntilSuccessful name="r" num_attempts="lots"><AlwaysSuccess/></RetryUntilSuccessful>'
        "</BehaviorTree></root>"
    )
    with pytest.raises(BtcppXmlError, match="BehaviorTree.CPP"):
        load_btcpp_tree(xml).tick()


def test_exceptions_in_leaf_callbacks_are_raised_not_turned_into_failure() -> None:
    xml = to_btcpp_xml(describe(example_tree()))

    def broken(_node_id: str, _name: str) -> str:
        raise KeyError("no outcome")

    with pytest.raises(KeyError, match="no outcome"):
        load_btcpp_tree(xml, broken).tick()
    with pytest.raises(ValueError, match="returned 'MAYBE'"):
        load_btcpp_tree(xml, lambda _i, _n: "MAYBE").tick()


def test_protocol_errors_name_the_node() -> None:
    class Odd(Done):
        def dump_kind(self) -> str:
            return "Question"

    with pytest.raises(DumpError, match=r"node 'odd': dump_kind\(\) returned 'Question'"):
        describe(Odd("odd"))

    class Mine(py_trees.composites.Composite):
        def tick(self):  # type: ignore[no-untyped-def]
            yield self

    with pytest.raises(DumpError, match="is not a Sequence, Selector or Parallel"):
        describe(Mine("mine"))


def test_identifiers_and_values_are_mapped_deterministically() -> None:
    assert identifier("Pick base → table") == "Pick_base_table"
    assert identifier("3 screws") == "N3_screws"
    assert identifier("→") == "Node"
    assert identifier("Schraube_größe") == "Schraube_groe"
    assert format_value(True) == "true"
    assert format_value(0.1) == "0.1"
    assert format_value([1, 2.5, "x"]) == "1;2.5;x"
    assert format_value({"b": 1, "a": None}) == '{"a": "", "b": "1"}'
    assert format_value(Status.RUNNING) == "RUNNING"


def test_text_has_no_terminal_colour_codes(monkeypatch: pytest.MonkeyPatch) -> None:
    coloured = {**py_trees.display.unicode_symbols, Status.SUCCESS: "\x1b[32m✓\x1b[0m"}
    monkeypatch.setattr(py_trees.display, "unicode_symbols", coloured)
    root = example_tree()
    root.tick_once()
    assert "\x1b" not in render_dumps(root, with_status=True)["txt"]
    assert "✓" in render_dumps(root, with_status=True)["txt"]
