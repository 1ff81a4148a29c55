"""``cobot run PLAN``: a ``kind: plan`` recipe is validated by execution in the simulated cell."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest

from knowledge.plans import read_plan, reference_file

REPO = Path(__file__).resolve().parents[2]


@pytest.mark.skipif(reference_file() is None,
                    reason="the 3rdHand data folder (chair_bench_constraints.yaml, meshes) is missing; "
                           "set COBOT_3RDHAND_DATA")
@pytest.mark.parametrize("name", ["chair", "bench"])
def test_cobot_run_plan(name, tmp_path):
    recipe = REPO / "recipes" / f"{name}.yaml"
    # the assembly itself, the robot alone (a plan run with the person: tests/trees/test_plan_safety.py)
    done = subprocess.run([sys.executable, "-m", "trees.cli", "run", str(recipe), "--seed", "0", "--out", str(tmp_path),
                           "--person", "away"], cwd=REPO, capture_output=True, text=True, timeout=300)
    records = [json.loads(line) for line in (tmp_path / "run.jsonl").read_text().splitlines()]
    parts = [r for r in records if r["record"] == "part"]
    steps = list(read_plan(recipe).steps)
    reordered = [r for r in records if r["record"] == "reordered"]
    if reordered:  # the cell could not carry the plan's order out: the run says so first, and why
        assert records[0] is reordered[0] and reordered[0]["from"] == steps and sorted(reordered[0]["to"]) == sorted(steps)
        assert "carried in past" in reordered[0]["why"]
        steps = reordered[0]["to"]
    assert [p["part"] for p in parts] == steps
    assert all({"part", "position_error_mm", "orientation_error_deg", "fallen"} <= set(p) for p in parts)
    assert any(r["record"] == "trajectory" for r in records)
    assert [p["part"] for p in parts if p["fallen"]] == [], done.stderr[-2000:]
    assert done.returncode == 0, done.stderr[-2000:]
