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


@needs_data
@pytest.mark.parametrize("turn", ["as shipped", "turned 6 deg"])
def test_the_back_stands_free_in_its_rack(turn):
    """The back waits in its rack standing on the table, its weight on the table and none on
    the walls, whichever way its plan turns it: as the shipped chair has it, and turned 6 deg
    about its own axis (the back of a corrected realistic plan, seed 17 of
    tools/bench_plan_runs.py), which walls square to the cell's axes 1 mm from its box had
    pinched: 340 N on each, nothing on the table, and the robot could not lift it out."""
    import dataclasses

    import numpy as np

    from knowledge.plans.reference import plan_reference
    from skills.placement import Assembly

    plan = read_plan(REPO / "recipes" / "chair.yaml")
    if turn != "as shipped":
        plan = plan.with_(constraints=[dataclasses.replace(c, quaternion_wxyz=(0.99855, -0.01468, -0.05154, 0.00579))
                                       if c.child == "/chair/back" else c for c in plan.constraints])
    cell = Assembly(plan, plan_reference(plan), np.random.default_rng(0))
    try:
        back = cell.ids["/chair/back"]
        names = {cell.cell.table_id: "table"} | {body: "rack" for body in cell.racks.values()}
        push = {"table": 0.0, "rack": 0.0}
        for c in cell.p.getContactPoints(bodyA=back):
            push[names.get(int(c[2]), "other")] = push.get(names.get(int(c[2]), "other"), 0.0) + float(c[9])
        weight = cell.p.getDynamicsInfo(back, -1)[0] * 9.81
        assert len(cell.racks) == 2
        assert push["table"] == pytest.approx(weight, rel=0.05), push
        assert push["rack"] < 0.5 and push.get("other", 0.0) == 0.0, push
        # each wall parallel to the back's faces, as it stands
        thin = cell.T_world("/chair/back")[:3, 2]
        for body in cell.racks.values():
            R = np.array(cell.p.getMatrixFromQuaternion(cell.p.getBasePositionAndOrientation(body)[1])).reshape(3, 3)
            across = int(np.argmin(cell.p.getCollisionShapeData(body, -1)[0][3]))  # the wall's thickness
            assert abs(float(R[:, across] @ thin)) > np.cos(np.radians(2.0))
    finally:
        cell.close()
