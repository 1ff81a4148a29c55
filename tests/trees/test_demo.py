"""``cobot demo``, ``cobot run`` and ``cobot compile`` through the command line's entry point
(the sub-commands are added to ``trees.cli.COMMANDS`` here until the command line lists them)."""

from __future__ import annotations

import json
from pathlib import Path

import pytest
from PIL import Image

import trees.cli as cli
from trees.dumps import check_btcpp_xml

MINE = ("compile", "run", "demo")


@pytest.fixture(autouse=True)
def commands(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setattr(cli, "COMMANDS", cli.COMMANDS + tuple(c for c in MINE if c not in cli.COMMANDS))


def test_demo_teaches_compiles_runs_recovers_and_writes_every_artefact(tmp_path: Path,
                                                                      capsys: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / "demo"
    assert cli.main(["demo", "--out", str(out), "--symbolic"]) == 0
    text = capsys.readouterr().out
    for name in ("policies/heater.demo.policy.yaml", "teacher-collaborative.yaml", "teacher-by-hand.yaml",
                 "tree.txt", "tree.dot", "tree.svg", "tree.png", "tree.json", "tree.xml",
                 "run.jsonl", "report.txt", "report.json", "timeline.png", "tree-run.txt", "tree-learned.txt"):
        assert (out / name).is_file(), name
    check_btcpp_xml(out / "tree.xml")
    records = [json.loads(line) for line in (out / "run.jsonl").read_text().splitlines()]
    deviations = [r for r in records if r["event"] == "deviation"]
    resolutions = [r for r in records if r["event"] == "resolution"]
    assert deviations and [r["how"] for r in resolutions] == ["taught"] * len(deviations)
    assert records[-1]["status"] == "final"
    assert "1/4 teaching heater" in text and "resolution 1: taught" in text
    assert "tree: 10 branches before the run, 11 after it (spliced), 11 compiled from the learned policy" in text
    # The tree as it ran is the tree of the learned policy.
    learned = json.loads((out / "tree-learned.json").read_text())["tree"]
    assert learned == _without_status(json.loads((out / "tree-run.json").read_text())["tree"])
    # The run's dumps show the run: the path taken, the branch spliced in, the deviation.
    run_text = (out / "tree-run.txt").read_text()
    assert "spliced in by teaching (inserted)" in run_text and "deviation 1" in run_text
    assert "#1 " in run_text and "✓ branch 1 " in run_text
    # Each run is shown on the branch whose step it ran, also where an agent's lane started
    # its step while its partner's step was still running (concurrent dispatch).
    branches = json.loads((out / "tree-run.json").read_text())["policy"]["branches"]
    runs = [(r["n"], b["action"], r["action"]) for b in branches for r in b["runs"]]
    assert len(runs) >= 5 and all(ran == step for _, step, ran in runs)
    assert all(len(line) <= 100 for line in run_text.splitlines())
    report = (out / "report.txt").read_text()
    assert "deviation 1 at" in report and "taught:  human:pick_and_place:ring:table" in report


def _without_status(node: dict) -> dict:  # type: ignore[type-arg]
    out = {k: v for k, v in node.items() if k not in ("status", "feedback")}
    out["children"] = [_without_status(c) for c in node["children"]]
    return out


def test_run_and_compile_commands(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    assert cli.main(["demo", "--out", str(tmp_path / "d"), "--symbolic", "--deviate", "grasp-fail"]) == 0
    policy = tmp_path / "d" / "policies" / "heater.demo.policy.yaml"
    before = policy.read_bytes()
    capsys.readouterr()
    assert cli.main(["compile", str(policy), "--out", str(tmp_path / "c")]) == 0
    printed = capsys.readouterr().out.splitlines()
    # A missed grasp is retried: the same step in the same state, no new branch.
    assert printed[0].startswith("heater policy of demo: 10 branches")
    names = ("tree-detail.svg", "tree.dot", "tree-full.svg", "tree.json", "tree.svg", "tree.txt", "tree.xml")
    assert printed[1:] == [str(tmp_path / "c" / name) for name in names]
    # --detail names a branch by number, state key or action id; an unknown one lists them all.
    assert cli.main(["compile", str(policy), "--out", str(tmp_path / "c"), "--detail", "robot:mount"]) == 2
    error = capsys.readouterr().err
    assert error.startswith("--detail: unknown-branch: 'robot:mount' is no branch number, state key or action id")
    assert "  10: " in error and "Traceback" not in error
    assert cli.main(["compile", str(policy), "--out", str(tmp_path / "c"), "--detail",
                     "robot+human:handover_and_insert:ring:heater+base"]) == 0
    detail = (tmp_path / "c" / "tree-detail.svg").read_text()
    assert "handover and insert ring" in detail and "skill HandoverAndInsert" in detail
    code = cli.main(["run", str(policy), "--symbolic", "--deviate", "unknown-state",
                     "--teacher", "shortest-path", "--out", str(tmp_path / "r"), "--detail", "3"])
    assert code == 0
    # The tree as it ran, as PNG too, each picture within a 1920 x 1080 screen.
    for name in ("tree-run.png", "tree-run-detail.png"):
        with Image.open(tmp_path / "r" / name) as picture:
            assert picture.width <= 1920 and picture.height <= 1080, (name, picture.size)
    assert "branch 3 of 11" in (tmp_path / "r" / "tree-run-detail.svg").read_text()
    assert policy.read_bytes() == before  # learning goes to the copy in --out
    assert (tmp_path / "r" / "heater.demo.policy.yaml").read_bytes() != before
    # Without a teacher (no terminal in tests) the deviation ends the run: exit 1.
    assert cli.main(["run", str(policy), "--symbolic", "--deviate", "grasp-fail", "--out", str(tmp_path / "n")]) == 1


def test_run_refuses_a_file_of_another_kind(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    model = tmp_path / "m.yaml"
    model.write_text("kind: model\nversion: 1\n", encoding="utf-8")
    assert cli.main(["run", str(model), "--symbolic", "--out", str(tmp_path / "o")]) == 2
    assert capsys.readouterr().err.strip() == (
        f"{model}:1:7: wrong-kind: kind: 'model': cobot run takes a policy (kind: policy) or a recipe (kind: recipe)")


def test_run_a_recipe(tmp_path: Path) -> None:
    recipe = Path(__file__).resolve().parents[2] / "recipes" / "heater.yaml"
    assert cli.main(["run", str(recipe), "--symbolic", "--out", str(tmp_path / "o")]) == 0
