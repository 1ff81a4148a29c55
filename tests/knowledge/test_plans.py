"""Plans: learning from symbol sequences with a known plan, each edit and its replay, transfer."""

from __future__ import annotations

from pathlib import Path

import pytest

from knowledge.plans import (
    Adjust,
    Create,
    Delete,
    Part,
    PlanError,
    Reassign,
    Reorder,
    SetDof,
    apply_edit,
    apply_edits,
    learn_plan,
    read_edits,
    read_plan,
    replay,
    transfer,
    write_edits,
    write_plan,
)

ROOT = "/chair/seating"
PARTS = [Part(ROOT, "seating")] + [Part(f"/chair/leg{i}", "leg") for i in range(1, 5)] + [Part("/chair/back", "back")]
LEG_SLOTS = {"C1": (0.115, 0.0, -0.115), "C2": (-0.115, 0.0, 0.115), "C3": (-0.115, 0.0, -0.115), "C4": (0.115, 0.0, 0.115)}
FLIP = [0.0, 1.0, 0.0, 0.0]


def _doc(sequences: list[list[tuple[str, str, str]]]) -> dict:
    symbols = [{"id": s, "transform": {"position_m": list(p), "quaternion_wxyz": FLIP}} for s, p in LEG_SLOTS.items()]
    symbols.append({"id": "C5", "transform": {"position_m": [0.0, 0.0, 0.12], "quaternion_wxyz": [1, 0, 0, 0]}})
    symbols.append({"id": "C6", "transform": {"position_m": [0.0, -0.3, 0.0], "quaternion_wxyz": [1, 0, 0, 0]}})
    relations = [{"demonstration": f"d{i}", "facts": [{"predicate": "is_constraint", "o1": a, "o2": b, "c": c, "frame": 10 * k}
                                                    for k, (a, b, c) in enumerate(seq)]} for i, seq in enumerate(sequences)]
    return {"kind": "symbols", "version": 1, "symbols": symbols, "relations": relations}


def _known_plan_doc() -> dict:
    """Known plan: four legs (any leg in any corner) then the back.  Demonstration 2 misses a
    leg and shows a spurious leg-leg constraint (C6) before anything else."""
    return _doc([
        [(ROOT, "/chair/leg2", "C1"), (ROOT, "/chair/leg1", "C2"), (ROOT, "/chair/leg3", "C3"), (ROOT, "/chair/leg4", "C4"),
         (ROOT, "/chair/back", "C5")],
        [(ROOT, "/chair/leg1", "C1"), (ROOT, "/chair/leg4", "C2"), (ROOT, "/chair/leg2", "C3"), (ROOT, "/chair/leg3", "C4"),
         (ROOT, "/chair/back", "C5")],
        [("/chair/leg3", "/chair/leg4", "C6"), (ROOT, "/chair/leg2", "C1"), (ROOT, "/chair/leg1", "C2"),
         (ROOT, "/chair/back", "C5")],
    ])


def test_precedence_learner_recovers_the_known_plan():
    plan, report = learn_plan(_known_plan_doc(), "chair", ROOT, PARTS)
    symbols = [c.symbol for c in plan.ordered_constraints()]
    assert symbols == ["C1", "C2", "C3", "C4", "C5"]
    assert plan.steps[-1] == "/chair/back"
    assert {c.parent for c in plan.constraints} == {ROOT}
    assert sorted(plan.steps[:4]) == [f"/chair/leg{i}" for i in range(1, 5)]
    assert plan.constraint(plan.steps[0]).child == "/chair/leg2"  # the leg most often put in C1
    assert ("C6", "shown by 1 of 3 demonstrations (needs 50%)") in report.dropped
    assert not plan.problems()


def test_last_demo_baseline_keeps_the_mistakes():
    plan, _ = learn_plan(_known_plan_doc(), "chair", ROOT, PARTS, learner="last-demo")
    assert [c.symbol for c in plan.ordered_constraints()] == ["C6", "C1", "C2", "C5"]
    assert plan.constraint("/chair/leg4").parent == "/chair/leg3"


@pytest.fixture()
def plan():
    return learn_plan(_known_plan_doc(), "chair", ROOT, PARTS)[0]


def test_plan_roundtrip(plan, tmp_path):
    path = write_plan(tmp_path / "p.yaml", plan)
    again = read_plan(path)
    assert again.steps == plan.steps and again.constraints == plan.constraints


def test_each_edit_and_its_replay(plan, tmp_path):
    leg = plan.steps[0]
    edits = [
        SetDof(leg, None, (0.0, 0.0, -3.1416, 3.1416, 0.0, 0.0)),
        Adjust(leg, (0.1, 0.0, -0.1), None),
        Reorder("/chair/back", 0),
        Delete("/chair/back"),
        Create("/chair/back", ROOT, (0.0, 0.0, 0.125), (1.0, 0.0, 0.0, 0.0), None, 1),
        Reassign("/chair/back", None, ROOT),
    ]
    out = plan
    out = apply_edit(out, edits[0])
    assert out.constraint(leg).dof.free_rotation_axes() == (1,)
    out = apply_edit(out, edits[1])
    assert out.constraint(leg).position_m == (0.1, 0.0, -0.1)
    out = apply_edit(out, edits[2])
    assert out.steps[0] == "/chair/back"
    out = apply_edit(out, edits[3])
    assert out.constraint("/chair/back") is None and "/chair/back" not in out.steps
    out = apply_edit(out, edits[4])
    assert out.steps[1] == "/chair/back" and out.constraint("/chair/back").position_m == (0.0, 0.0, 0.125)
    out = apply_edit(out, edits[5])
    assert len(out.edits) == 6
    path = write_edits(tmp_path / "e.yaml", edits, "chair")
    assert replay(plan, path).constraints == out.constraints
    assert replay(plan, path).steps == out.steps
    assert [e.edit for e in read_edits(path)[1]] == edits


def test_reassign_gives_a_constraint_to_another_part(plan):
    moved = apply_edits(plan, [Delete("/chair/back"), Reassign(plan.steps[0], "/chair/back", None)])
    assert moved.constraint("/chair/back").symbol == "C1"


def test_edit_errors_are_located(plan, tmp_path):
    path = tmp_path / "e.yaml"
    path.write_text("kind: plan-edits\nversion: 1\nproduct: chair\nedits:\n- {op: adjust, child: /chair/leg9, position_m: [0, 0, 0]}\n")
    with pytest.raises(PlanError) as info:
        replay(plan, path)
    assert str(info.value).startswith(f"{path}:5:3: PLN210: edits[0]: adjust /chair/leg9: child '/chair/leg9' is not a part")
    path.write_text("kind: plan-edits\nversion: 1\nedits:\n- {op: ajust, child: /chair/leg1}\n")
    with pytest.raises(PlanError) as info:
        read_edits(path)
    assert "unknown op 'ajust'" in str(info.value) and "did you mean 'adjust'?" in str(info.value)


def test_invalid_plan_file_is_rejected(plan, tmp_path):
    path = write_plan(tmp_path / "p.yaml", plan)
    text = Path(path).read_text().replace("version: 1", "version: 2", 1)
    Path(path).write_text(text)
    with pytest.raises(PlanError) as info:
        read_plan(path)
    assert "PLN002" in str(info.value)


def test_transfer_report(plan):
    bench_parts = [Part("/bench/seating", "seating")] + [Part(f"/bench/leg{i}", "leg") for i in range(1, 5)]
    bench, report = transfer(plan, "bench", "/bench/seating", bench_parts)
    assert report.dropped_parts == ("/chair/back",)
    assert [c for c, _ in report.dropped_constraints] == ["/chair/back"]
    assert ("/chair/leg1", "/bench/leg1") in report.mapped
    assert report.unconstrained == ()
    assert sorted(bench.steps) == [f"/bench/leg{i}" for i in range(1, 5)]
    assert bench.constraint("/bench/leg2").position_m == plan.constraint("/chair/leg2").position_m
    assert any("not transferred: part /chair/back" in line for line in report.lines())
    swapped, _ = transfer(plan, "bench", "/bench/seating", bench_parts, {"/chair/leg1": "/bench/leg2", "/chair/leg2": ""})
    assert swapped.constraint("/bench/leg2").symbol == plan.constraint("/chair/leg1").symbol
    assert swapped.constraint("/bench/leg1") is None


@pytest.mark.skipif(__import__("knowledge.plans", fromlist=["reference_file"]).reference_file() is None,
                    reason="chair_bench_constraints.yaml not found (set $COBOT_3RDHAND_DATA)")
def test_an_incomplete_or_empty_plan_is_not_an_assembly(tmp_path, capsys):
    from knowledge.plans import load_reference
    from knowledge.plans.completeness import completeness_message, missing
    from skills.placement import run_plan_file

    reference = load_reference("chair")
    chair = read_plan(Path(__file__).resolve().parents[2] / "recipes" / "chair.yaml")
    assert completeness_message(chair, reference) is None
    no_back = chair.with_(constraints=tuple(c for c in chair.constraints if c.child != "/chair/back"),
                          steps=tuple(s for s in chair.steps if s != "/chair/back"))
    assert missing(no_back, reference) == {"back": 1}
    assert "1 back" in (completeness_message(no_back, reference) or "")
    empty = chair.with_(constraints=(), steps=())
    path = write_plan(tmp_path / "empty.yaml", empty)
    assert run_plan_file(path, 0, tmp_path / "out") == 1
    assert "the plan has no steps" in capsys.readouterr().err


def test_rotation_error_counts_everything_but_the_declared_freedom():
    import math

    import numpy as np

    from knowledge.demonstrations.geometry import axis_angle, make_pose
    from knowledge.plans import Dof
    from knowledge.plans.reference import Slot, slot_rotation_error_deg

    rigid = Slot.of("c5", "/chair/seating", "back", (0.0, -0.2, 0.1), (1.0, 0.0, 0.0, 0.0), Dof())
    free_y = Slot.of("c1", "/chair/seating", "leg", (0.1, 0.0, 0.1), (1.0, 0.0, 0.0, 0.0),
                     Dof(rotation_rpy_rad=(0.0, 0.0, -math.pi, math.pi, 0.0, 0.0)))
    turned = make_pose(np.array([0.1, 0.0, 0.1]), axis_angle([0, 1, 0], math.pi))  # 180 deg about y
    assert slot_rotation_error_deg(turned, rigid) > 179.0  # the back turned round is wrong
    assert slot_rotation_error_deg(turned, free_y) < 0.01  # a leg may turn about its axis
    tilted = make_pose(np.array([0.1, 0.0, 0.1]), axis_angle([1, 0, 0], math.radians(10)))
    assert abs(slot_rotation_error_deg(tilted, free_y) - 10.0) < 0.01
