"""Validation by execution: the shipped chair and bench plans in the simulated cell.

Needs the 3rdHand data folder (reference constraints and meshes); skipped without it.
"""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from knowledge.plans import read_plan, reference_file

REPO = Path(__file__).resolve().parents[2]
needs_data = pytest.mark.skipif(reference_file() is None,
                                reason="the 3rdHand data folder (chair_bench_constraints.yaml, meshes) is missing; "
                                       "set COBOT_3RDHAND_DATA")


@pytest.mark.parametrize("name", ["chair", "bench"])
def test_shipped_plans_load(name):
    plan = read_plan(REPO / "recipes" / f"{name}.yaml")
    assert plan.product == name and not plan.problems()


@needs_data
@pytest.mark.parametrize("name", [
    pytest.param("chair", marks=pytest.mark.xfail(
        reason="the last near leg and the back find no reachable, collision-free transfer yet (docs/plans.md)",
        strict=True)),
    "bench"])
def test_assembled_with_no_fallen_part(name, tmp_path):
    from skills.placement import run_plan_file

    code = run_plan_file(REPO / "recipes" / f"{name}.yaml", seed=0, out_dir=tmp_path)
    records = [json.loads(line) for line in (tmp_path / "run.jsonl").read_text().splitlines()]
    parts = [r for r in records if r["record"] == "part"]
    trajectories = [r for r in records if r["record"] == "trajectory"]
    assert trajectories and all(t["peak_velocity_ratio"] <= 1.0 + 1e-9 for t in trajectories)
    assert len(parts) == len(read_plan(REPO / "recipes" / f"{name}.yaml").steps)
    assert [p["part"] for p in parts if p["fallen"]] == []
    assert code == 0


@needs_data
def test_log_records_have_the_fields(tmp_path):
    from skills.placement import run_plan_file

    run_plan_file(REPO / "recipes" / "bench.yaml", seed=0, out_dir=tmp_path)
    records = [json.loads(line) for line in (tmp_path / "run.jsonl").read_text().splitlines()]
    parts = [r for r in records if r["record"] == "part"]
    assert parts and all({"part", "position_error_mm", "orientation_error_deg", "fallen"} <= set(p) for p in parts)
    assert records[-1]["record"] == "summary"
    for t in (r for r in records if r["record"] == "trajectory"):
        assert {"duration_s", "peak_velocity_ratio", "peak_acceleration_ratio", "peak_tool_speed"} <= set(t)
