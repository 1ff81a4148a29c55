"""The dumps of compiled policies as a person reads them: the overview and the detail view fit
the screen (PNG sizes), labels tell branches apart, process order, runs shown as runs, the XML
as a skill library that BehaviorTree.CPP loads and ticks with its ports; golden files of every
format for the demo's policy (compiled and as it ran) and for a 30-branch generated policy.

Rewrite the golden files after an intended change with
``COBOT_UPDATE_GOLDEN=1 .venv/bin/python -m pytest tests/trees -k dumps`` and review the diff.
"""

from __future__ import annotations

import json
import os
import re
import xml.etree.ElementTree as ET
from pathlib import Path

import pytest
from PIL import Image

from knowledge.learning import Profile
from knowledge.model import load_model
from knowledge.policy import PolicyStore
from knowledge.proposals import engine_for
from knowledge.state import ProcessState
from knowledge.statespace import explore, remaining_steps
from trees.cli.demo import VARIANTS
from trees.compiler import compile_policy
from trees.dumps import load_btcpp_tree, policy_view, render_dumps, write_dumps
from trees.dumps.cards import PAGE_HEIGHT, PAGE_WIDTH
from trees.runner import DeviatingWorld, RunLog, ShortestPathTeacher, run

GOLDEN = Path(__file__).parent / "golden"
UPDATE = os.environ.get("COBOT_UPDATE_GOLDEN") == "1"
MODEL = load_model("heater")
ENGINE = engine_for(MODEL)
#: The screen the pictures must fit at 100 % zoom [px].
SCREEN = (1920, 1080)


def demo_profile() -> Profile:
    profile = Profile("heater", "demo")
    for _, _, ids in VARIANTS:
        for before, aid, after in ENGINE.transitions(ids):
            profile.update(before.key, aid, after.key, final=after.is_final(MODEL))
    return profile


def generated_profile(branches: int = 30) -> Profile:
    """A policy of ``branches`` states: the first non-final states of the heater's state space
    in breadth-first order, each taught the action that leads closest to a final state (ties:
    the smallest id)."""
    remaining = remaining_steps(MODEL)
    assert remaining is not None
    profile = Profile("heater", "generated")
    space = explore(MODEL)
    chosen = [s for s in space.states if not s.is_final(MODEL)][:branches]
    for state in chosen:
        options = []
        for action in ENGINE.propose(state).actions:
            nxt = ENGINE.apply(state, action)
            if nxt.key in remaining:
                options.append((remaining[nxt.key], action.id, nxt))
        _, aid, nxt = min(options, key=lambda o: (o[0], o[1]))
        profile.update(state.key, aid, nxt.key, final=nxt.is_final(MODEL))
    return profile


def _golden(name: str, text: str) -> None:
    path = GOLDEN / name
    if UPDATE:
        path.write_text(text, encoding="utf-8", newline="\n")
    assert path.exists(), f"no golden file {path}: run with COBOT_UPDATE_GOLDEN=1"
    assert path.read_text(encoding="utf-8") == text, f"{name} differs: rerun with COBOT_UPDATE_GOLDEN=1 and review"


def _file(stem: str, key: str) -> str:
    return f"{stem}.{key}" if "." not in key else f"{stem}-{key}"


def demo_run(tmp_path: Path) -> tuple[object, list[dict[str, object]]]:
    """The demo's policy run on the symbolic world with the demo's deviation (unknown-state),
    resolved by the shortest-path teacher."""
    store = PolicyStore.open(tmp_path, "heater", "demo")
    profile = demo_profile()
    for key in sorted(profile.q):
        aid = profile.greedy(key)
        assert aid is not None
        state = ProcessState.from_key(key)
        nxt = ENGINE.apply(state, ENGINE.action(state, aid))
        store.teach(key, aid, nxt.key, final=nxt.is_final(MODEL))
    tree = compile_policy(MODEL, store.load())
    world = DeviatingWorld(MODEL, ["unknown-state"], known=sorted(profile.q))
    result = run(tree, world, RunLog(), teacher=ShortestPathTeacher(), store=store, time_limit_s=600.0)
    assert result.status == "final"
    return tree, list(result.log.records)


def test_thirty_branches_fit_the_screen_as_png(tmp_path: Path) -> None:
    tree = compile_policy(MODEL, generated_profile(30))
    assert len(tree.branches) == 30
    paths = write_dumps(tree, tmp_path, "tree", png=True)
    pngs = sorted(k for k in paths if k.endswith("png"))
    assert pngs == ["detail.png", "png"]  # 30 branches fit one overview page
    for key in pngs:
        width, height = Image.open(paths[key]).size
        assert width <= PAGE_WIDTH <= SCREEN[0] and height <= PAGE_HEIGHT <= SCREEN[1], (key, width, height)
    svg = paths["svg"].read_text(encoding="utf-8")
    assert svg.count('<g class="branch') == 30
    assert re.search(r'width="(\d+)"', svg) and int(re.search(r'width="(\d+)"', svg).group(1)) <= SCREEN[0]  # type: ignore[union-attr]


def test_many_branches_go_on_further_pages_each_within_the_screen(tmp_path: Path) -> None:
    tree = compile_policy(MODEL, generated_profile(60))
    texts = render_dumps(tree)
    pages = ["svg"] + sorted(k for k in texts if k.startswith("page"))
    assert len(pages) >= 2
    total = 0
    for key in pages:
        w, h = (float(x) for x in re.search(r'width="([\d.]+)" height="([\d.]+)"', texts[key]).groups())  # type: ignore[union-attr]
        assert w <= SCREEN[0] and h <= SCREEN[1]
        total += texts[key].count('<g class="branch')
    assert total == 60


def test_labels_tell_siblings_apart_and_keep_the_full_keys() -> None:
    tree = compile_policy(MODEL, generated_profile(30))
    view = policy_view(tree)
    assert view is not None
    labels = [(b.when, b.does) for b in view.branches]
    assert len(set(labels)) == len(labels)  # no two branches read the same
    texts = render_dumps(tree)
    document = json.loads(texts["json"])
    assert [b["key"] for b in document["policy"]["branches"]] == [b.key for b in view.branches]
    assert sorted(b.key for b in view.branches) == sorted(tree.branches)
    for b in view.branches:
        assert f"from {b.key}" in texts["svg"]  # the full key in the card's tooltip
    assert all(len(line) <= 100 for line in texts["txt"].splitlines())
    # Nothing is cut: every word of every label is in the text dump.
    flat = " ".join(texts["txt"].split())
    for b in view.branches:
        assert " ".join(f"when {b.when}".split()) in flat
        assert " ".join(f"→ {b.does}".split()) in flat


def test_process_order_follows_the_taught_path_first() -> None:
    tree = compile_policy(MODEL, demo_profile())
    view = policy_view(tree)
    assert view is not None
    state = ProcessState.initial(MODEL)
    path = []
    while state.key in tree.actions:
        path.append(state.key)
        state = ENGINE.apply(state, ENGINE.action(state, tree.actions[state.key]))
    assert [b.key for b in view.branches][:len(path)] == path
    assert [b.on_path for b in view.branches] == [True] * len(path) + [False] * (len(view.branches) - len(path))
    assert view.branches[0].does == "human: pick and place base → fixture"
    assert view.common == "tray on table"


def test_a_run_is_shown_as_a_run(tmp_path: Path) -> None:
    tree, records = demo_run(tmp_path)
    view = policy_view(tree, records)
    assert view is not None
    spliced = [b for b in view.branches if b.spliced]
    assert [b.action for b in spliced] == ["human:pick_and_place:ring:table"] and spliced[0].spliced == "inserted"
    ran = sorted((r.n, b.order) for b in view.branches for r in b.runs)
    assert [order for _, order in ran] == [1, 2, 3, 4, 5]  # the taught path, in order
    assert all(r.ok for b in view.branches for r in b.runs)
    assert [d.kind for d in view.deviations] == ["unknown-state"]
    assert view.deviations[0].taught == "human:pick_and_place:ring:table"
    text = render_dumps(tree, with_status=True, run=records)["txt"]
    assert "(stale:" not in text.split("Branch details")[0]  # the overview shows the run, not old notes
    assert "not run" in text


@pytest.mark.parametrize("name", ["compiled", "run", "generated30"])
def test_every_format_matches_its_golden_file(tmp_path: Path, name: str) -> None:
    if name == "compiled":
        texts = render_dumps(compile_policy(MODEL, demo_profile()))
    elif name == "run":
        tree, records = demo_run(tmp_path)
        texts = render_dumps(tree, with_status=True, run=records)
    else:
        texts = render_dumps(compile_policy(MODEL, generated_profile(30)))
    assert {"txt", "dot", "svg", "json", "xml", "full.svg", "detail.svg"} <= set(texts)
    for key, text in sorted(texts.items()):
        if key.endswith("svg") or key == "xml":
            ET.fromstring(text.encode("utf-8"))  # well-formed
        _golden(_file(f"policy_{name}", key), text)


def test_the_xml_is_a_skill_library_that_btcpp_ticks_with_its_ports() -> None:
    tree = compile_policy(MODEL, demo_profile())
    xml = render_dumps(tree)["xml"]
    model = xml[xml.index("<TreeNodesModel>"):]
    ids = re.findall(r'<(?:Action|Condition|Decorator) ID="([^"]+)"', model)
    assert {"Pick", "Place", "Insert", "Hold", "Release", "Receive", "MoveTo", "StateIs", "Perceive", "Teach"} <= set(ids)
    # One subtree per composite skill class of the policy, however many parts it acts on.
    skills = sorted({a.split(":")[1] for a in tree.actions.values()})
    assert re.findall(r'<SubTree ID="([^"]+)">', model) == sorted(
        "".join(w.capitalize() for w in s.split("_")) for s in skills)
    assert not any("heater" in i or "ring" in i for i in ids)  # no type per parameter combination
    document = ET.fromstring(xml)
    calls = [e for e in document.iter("SubTree") if e.get("name", "").startswith("robot+human:handover_and_insert")]
    assert [dict(e.attrib) for e in calls] == [{
        "ID": "HandoverAndInsert", "name": "robot+human:handover_and_insert:ring:heater+base", "giver": "robot",
        "taker": "human", "part": "ring", "target": "heater+base", "target_source": "fixture"}]
    first = policy_view(tree).branches[0]  # type: ignore[union-attr]

    def leaf(node_id: str, name: str) -> str:
        if node_id == "FinalReached":
            return "FAILURE"
        if node_id == "StateIs":
            return "SUCCESS" if name == f"state {first.key}?" else "FAILURE"
        return "SUCCESS"

    run = load_btcpp_tree(xml, leaf)
    run.tick()
    # BehaviorTree.CPP carried the subtree call's port values to the atomic skills in its body.
    call = first.action  # human:pick_and_place:base:fixture
    assert run.ports[f"{call}/agent pick part"] == {"agent": "human", "part": "base"}
    assert run.ports[f"{call}/agent place part at target"] == {"agent": "human", "at": "fixture", "part": "base"}
    assert run.ports["within 60 s"] == {"limit_s": "60.0"}
    assert f"{call}/agent pick part" in run.ticked and f"{call}/agent place part at target" in run.ticked


IDENTIFIER = re.compile(r"[A-Za-z_][A-Za-z0-9_]*\Z")


@pytest.mark.parametrize("name", ["compiled", "run", "generated30"])
def test_the_xml_declares_every_node_type_it_uses_with_valid_ports(name: str) -> None:
    """What Groot2's loader needs of a BT.CPP v4 file: every node type that is not built in is
    declared in TreeNodesModel with its ports, every attribute is a declared port with a valid
    name, every SubTree call names a tree of the file, the main tree exists."""
    from trees.dumps.btcpp import BTCPP_BUILTINS

    document = ET.fromstring((GOLDEN / f"policy_{name}.xml").read_bytes())
    assert document.get("BTCPP_format") == "4"
    trees = {t.get("ID"): t for t in document.findall("BehaviorTree")}
    assert document.get("main_tree_to_execute") in trees
    declared = {e.get("ID"): (e.tag, {p.get("name") for p in e}) for e in document.find("TreeNodesModel")}
    assert all(IDENTIFIER.match(i or "") and all(IDENTIFIER.match(p or "") for p in ports)
               for i, (_, ports) in declared.items())
    used = set()
    for tree in trees.values():
        for element in tree.iter():
            if element is tree:
                continue
            if element.tag == "SubTree":
                node_id = element.get("ID")
                assert node_id in trees and declared[node_id][0] == "SubTree"
            elif element.tag in BTCPP_BUILTINS:
                continue
            else:
                node_id = element.tag
                assert declared[node_id][0] in ("Action", "Condition", "Decorator")
            used.add(node_id)
            assert set(element.keys()) - {"ID", "name"} <= declared[node_id][1], element.attrib
    assert used == set(declared)  # nothing declared that is not used
