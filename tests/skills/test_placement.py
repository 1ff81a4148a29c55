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


_RUNS: dict[str, tuple[int, list[dict]]] = {}


def _run(name: str, tmp_path_factory) -> tuple[int, list[dict]]:
    """One run per recipe for the whole module: (exit code, the run.jsonl records)."""
    if name not in _RUNS:
        from skills.placement import run_plan_file

        out = tmp_path_factory.mktemp(name)
        code = run_plan_file(REPO / "recipes" / f"{name}.yaml", seed=0, out_dir=out)
        _RUNS[name] = code, [json.loads(line) for line in (out / "run.jsonl").read_text().splitlines()]
    return _RUNS[name]


@needs_data
@pytest.mark.parametrize("name", ["chair", "bench"])
def test_assembled_with_no_fallen_part(name, tmp_path_factory):
    code, records = _run(name, tmp_path_factory)
    parts = [r for r in records if r["record"] == "part"]
    trajectories = [r for r in records if r["record"] == "trajectory"]
    assert trajectories and all(t["peak_velocity_ratio"] <= 1.0 + 1e-9 for t in trajectories)
    assert len(parts) == len(read_plan(REPO / "recipes" / f"{name}.yaml").steps)
    assert [p["part"] for p in parts if p["fallen"]] == []
    assert all(p["joined"] and p["position_error_mm"] <= 15.0 and p["orientation_error_deg"] <= 20.0 for p in parts)
    assert records[-1]["robot_contacts"] == {}
    assert records[-1]["knocked"] == [] and records[-1]["penetrating"] == []  # the whole cell watched
    assert code == 0


@needs_data
@pytest.mark.parametrize("name", ["chair", "bench"])
def test_log_records_have_the_fields(name, tmp_path_factory):
    _, records = _run(name, tmp_path_factory)
    parts = [r for r in records if r["record"] == "part"]
    assert parts and all({"part", "position_error_mm", "orientation_error_deg", "fallen"} <= set(p) for p in parts)
    assert records[-1]["record"] == "summary"
    for t in (r for r in records if r["record"] == "trajectory"):
        assert {"duration_s", "peak_velocity_ratio", "peak_acceleration_ratio", "peak_tool_speed"} <= set(t)
