"""``cobot plan transfer PLAN --to PRODUCT_FILE`` end to end: a product of the user's own, bad
product files, and the transferred stool plan assembled in the cell (headless)."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import yaml

from knowledge.plans import read_plan

REPO = Path(__file__).resolve().parents[2]
STOOL = REPO / "knowledge" / "demonstrations" / "products" / "stool.yaml"


def cobot(*args: str, cwd: Path = REPO) -> subprocess.CompletedProcess[str]:
    return subprocess.run([sys.executable, "-m", "trees.cli", *args], cwd=cwd, capture_output=True, text=True, timeout=300)


def test_transfer_to_a_product_file_and_show_it(tmp_path):
    table = tmp_path / "products" / "table.yaml"
    table.parent.mkdir()
    table.write_text(STOOL.read_text(encoding="utf-8").replace("stool", "table"), encoding="utf-8")
    out = tmp_path / "plans" / "table-plan.yaml"
    done = cobot("plan", "transfer", "recipes/chair.yaml", "--to", str(table), "--out", str(out), "--json")
    assert done.returncode == 0, done.stderr
    report = json.loads(done.stdout)
    assert report["target"] == "table"
    assert [m[1] for m in report["mapped"]] == ["/table/leg1", "/table/leg2", "/table/leg3", "/table/seating"]
    assert sorted(report["dropped_parts"]) == ["/chair/back", "/chair/leg4"]
    # the chair's leg poses are 8-12 cm from the three-legged slots: each needs the user
    assert [n["child"] for n in report["needs_user"]] == ["/table/leg1", "/table/leg2", "/table/leg3"]
    assert report["fits"] == [] and report["empty_slots"] == []
    written = yaml.safe_load(out.read_text(encoding="utf-8"))
    assert written["product"] == "table" and written["product_file"] == "../products/table.yaml"
    assert read_plan(out).product_file == str(table.resolve())
    shown = cobot("plan", "show", str(out), "--reference")
    assert shown.returncode == 0, shown.stderr
    assert "c1" in shown.stdout and "table: 3 steps" in shown.stdout


def test_a_bad_product_file_exits_2_at_its_line(tmp_path):
    bad = tmp_path / "bad.yaml"
    bad.write_text(STOOL.read_text(encoding="utf-8").replace("child_type: leg, position_m: [0.0, 0.0, 0.09]",
                                                             "child_type: legs, position_m: [0.0, 0.0, 0.09]"),
                   encoding="utf-8")
    done = cobot("plan", "transfer", "recipes/chair.yaml", "--to", str(bad), "--out", str(tmp_path / "x.yaml"))
    assert done.returncode == 2
    line = next(i for i, text in enumerate(bad.read_text().splitlines(), 1) if "child_type: legs" in text)
    assert f"{bad}:{line}:" in done.stderr and "PRD010" in done.stderr and "did you mean 'leg'?" in done.stderr
    assert "Traceback" not in done.stderr and not (tmp_path / "x.yaml").exists()
    unknown = cobot("plan", "transfer", "recipes/chair.yaml", "--to", "stol", "--out", str(tmp_path / "x.yaml"))
    assert unknown.returncode == 2 and "did you mean 'stool'?" in unknown.stderr


def test_the_transferred_stool_assembles(tmp_path):
    plan = tmp_path / "stool.yaml"
    assert cobot("plan", "transfer", "recipes/chair.yaml", "--to", "stool", "--out", str(plan)).returncode == 0
    for leg, xyz in (("/stool/leg1", ("0", "0", "0.09")), ("/stool/leg2", ("-0.078", "0", "-0.045")),
                     ("/stool/leg3", ("0.078", "0", "-0.045"))):
        assert cobot("plan", "edit", str(plan), "adjust", leg, "--position", *xyz).returncode == 0
    # the assembly itself, the robot alone (a plan run with the person: tests/trees/test_plan_safety.py)
    done = cobot("run", str(plan), "--seed", "0", "--out", str(tmp_path / "run"), "--person", "away")
    records = [json.loads(line) for line in (tmp_path / "run" / "run.jsonl").read_text().splitlines()]
    parts = {r["part"]: r for r in records if r["record"] == "part"}
    assert sorted(parts) == ["/stool/leg1", "/stool/leg2", "/stool/leg3"]
    assert all(p["joined"] and not p["fallen"] and p["position_error_mm"] < 5.0 for p in parts.values()), parts
    assert done.returncode == 0, done.stderr[-2000:]


def test_plan_correct_is_the_simulated_user_and_its_edits_replay(tmp_path):
    from knowledge.plans import match_slots, plan_reference

    off = tmp_path / "off.yaml"
    assert cobot("plan", "edit", "recipes/chair.yaml", "--out", str(off), "adjust", "/chair/leg1",
                 "--position", "0.05", "0.0", "0.05").returncode == 0
    runs = []
    for name in ("a", "b"):
        done = cobot("plan", "correct", str(off), "--seed", "3", "--out", str(tmp_path / f"{name}.yaml"),
                     "--log", str(tmp_path / f"{name}-edits.yaml"))
        assert done.returncode == 0, done.stderr
        runs.append(((tmp_path / f"{name}.yaml").read_text(), (tmp_path / f"{name}-edits.yaml").read_text()))
    assert runs[0] == runs[1]  # the same seed, the same person
    assert "clicks" in done.stderr
    replayed = tmp_path / "replayed.yaml"
    assert cobot("plan", "edit", str(off), "--out", str(replayed), "replay", str(tmp_path / "a-edits.yaml")).returncode == 0
    assert replayed.read_text() == runs[0][0]
    corrected = read_plan(tmp_path / "a.yaml")
    leg1 = next(m for m in match_slots(corrected, plan_reference(corrected)) if m.child == "/chair/leg1")
    assert leg1.position_error_m < 0.015  # dragged back to where it looks right (not onto the value)
    assert corrected.constraint("/chair/leg1").position_m != read_plan(REPO / "recipes" / "chair.yaml").constraint("/chair/leg1").position_m
