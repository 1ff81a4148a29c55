"""The whole cell watched in a plan run: knocked parts, penetrating parts, left-out parts."""

from __future__ import annotations

import itertools
import json
import math
import subprocess
import sys
from pathlib import Path

import numpy as np
import pybullet
import pytest
from pybullet_utils.bullet_client import BulletClient

from skills.placement.watch import (
    JOINED_PENETRATION_M,
    PENETRATION_M,
    depth_m,
    gap_m,
    knocked,
    penetrations,
)

REPO = Path(__file__).resolve().parents[2]


def _T(x: float, turn_deg: float = 0.0) -> np.ndarray:
    T = np.eye(4)
    c, s = math.cos(math.radians(turn_deg)), math.sin(math.radians(turn_deg))
    T[:2, :2] = [[c, -s], [s, c]]
    T[0, 3] = x
    return T


def test_a_waiting_part_that_moved_or_turned_is_knocked():
    before = {"/a": _T(0.0), "/b": _T(0.5), "/c": _T(1.0)}
    after = {"/a": _T(0.004), "/b": _T(0.5, 15.0), "/c": _T(1.03)}
    found = knocked(before, after, "/stool/leg2")
    assert [(k.part, k.step) for k in found] == [("/b", "/stool/leg2"), ("/c", "/stool/leg2")]
    assert found[0].turned_deg == pytest.approx(15.0) and found[1].moved_mm == pytest.approx(30.0)
    assert found[1].as_dict() == {"part": "/c", "during": "/stool/leg2", "moved_mm": 30.0, "turned_deg": 0.0}


def test_penetration_is_measured_between_parts_even_when_they_do_not_collide():
    p = BulletClient(connection_mode=pybullet.DIRECT)
    try:
        box = p.createCollisionShape(pybullet.GEOM_BOX, halfExtents=[0.05, 0.05, 0.05])
        ids = {"/a": p.createMultiBody(1.0, box, -1, [0, 0, 0]), "/b": p.createMultiBody(1.0, box, -1, [0.095, 0, 0]),
               "/c": p.createMultiBody(1.0, box, -1, [0.5, 0, 0])}
        p.setCollisionFilterPair(ids["/a"], ids["/b"], -1, -1, 0)  # as a child and its parent while joining
        assert depth_m(p, ids["/a"], ids["/b"]) == pytest.approx(0.005, abs=1e-4)
        assert depth_m(p, ids["/a"], ids["/c"]) == 0.0
        [found] = penetrations(p, ids)
        assert (found.a, found.b) == ("/a", "/b") and found.depth_mm == pytest.approx(5.0, abs=0.1)
        # a joined pair may overlap as much as at its slot, plus JOINED_PENETRATION_M
        assert PENETRATION_M < 0.005
        assert penetrations(p, ids, {("/a", "/b"): 0.005 - JOINED_PENETRATION_M + 1e-4}) == []
        assert penetrations(p, ids, {("/a", "/b"): 0.005 - JOINED_PENETRATION_M - 1e-3}) == [found]
        # the contact a join needs: closest points through the filter, signed (negative: overlap)
        gap, points = gap_m(p, ids["/a"], ids["/b"], 0.001)
        assert gap == pytest.approx(-0.005, abs=1e-4) and points > 0
        p.resetBasePositionAndOrientation(ids["/b"], [0.104, 0, 0], [0, 0, 0, 1])
        assert gap_m(p, ids["/a"], ids["/b"], 0.01)[0] == pytest.approx(0.004, abs=1e-4)
        assert gap_m(p, ids["/a"], ids["/b"], 0.001) == (math.inf, 0)  # 4 mm apart: not touching
    finally:
        p.disconnect()


def test_a_left_out_part_waits_in_the_cell_a_deep_leg_is_seated_and_the_run_exits_1(tmp_path):
    def cobot(*args: str) -> subprocess.CompletedProcess[str]:
        return subprocess.run([sys.executable, "-m", "trees.cli", *args], cwd=REPO, capture_output=True, text=True,
                              timeout=300)

    plan = tmp_path / "stool.yaml"
    assert cobot("plan", "transfer", "recipes/chair.yaml", "--to", "stool", "--out", str(plan)).returncode == 0
    # leg1 8 mm into the seat (within the 15 mm tolerance): the insert stops where it meets the seat
    for leg, xyz in (("/stool/leg1", ("0", "0.008", "0.09")), ("/stool/leg2", ("-0.078", "0", "-0.045"))):
        assert cobot("plan", "edit", str(plan), "adjust", leg, "--position", *xyz).returncode == 0
    assert cobot("plan", "edit", str(plan), "delete", "/stool/leg3").returncode == 0
    done = cobot("run", str(plan), "--seed", "0", "--out", str(tmp_path / "run"), "--person", "away")
    records = [json.loads(line) for line in (tmp_path / "run" / "run.jsonl").read_text().splitlines()]
    parts = [r for r in records if r["record"] == "part"]
    assert [p["part"] for p in parts] == ["/stool/leg1", "/stool/leg2"] and not any(p["fallen"] for p in parts)
    assert 6.0 <= parts[0]["stopped_short_mm"] <= 8.0 and parts[0]["position_error_mm"] < 2.0  # tilted as carried
    assert parts[1]["stopped_short_mm"] < 1.0  # at its slot, only its tilted corner met the seat
    assert records[-1]["knocked"] == [] and records[-1]["penetrating"] == []
    assert records[-1]["watched"] == ["/stool/leg1", "/stool/leg2", "/stool/leg3"]  # the left-out leg too
    assert done.returncode == 1
    assert "the plan is incomplete: 1 leg of the stool have no constraint (2 of 3 parts placed)" in done.stderr


def _chair_ordering(back_parent: str, back_position: tuple[float, float, float]):
    """A chair plan's parts and constraints (four legs on the seating, the back on
    ``back_parent``), a layout with the ordering logic only (no cell), and the four turns of the
    seating upside down about the vertical: (corners, parts, constraints, layout, turns)."""
    from knowledge.demonstrations.productfile import resolve_product
    from knowledge.plans import Constraint, Dof, Part
    from knowledge.plans.reference import reference_of
    from skills.placement.layout import Layout

    free_y = Dof(rotation_rpy_rad=(0.0, 0.0, -math.pi, math.pi, 0.0, 0.0))
    corners = {"/chair/leg1": (0.11, -0.11), "/chair/leg2": (-0.11, 0.11), "/chair/leg3": (-0.11, -0.11),
               "/chair/leg4": (0.11, 0.11)}
    cons = [Constraint(n, "/chair/seating", (x, 0.0, z), (0.0, 1.0, 0.0, 0.0), free_y) for n, (x, z) in corners.items()]
    cons.append(Constraint("/chair/back", back_parent, back_position, (1.0, 0.0, 0.0, 0.0)))
    parts = (Part("/chair/seating", "seating"),) + tuple(Part(n, "leg") for n in sorted(corners)) + (
        Part("/chair/back", "back"),)
    layout = Layout.__new__(Layout)  # the ordering logic only: no cell
    layout.reference = reference_of(resolve_product("chair"))
    layout.geometry = {g.name: g for g in layout.reference.parts}
    flipped = np.array([[-1.0, 0.0, 0.0], [0.0, 0.0, -1.0], [0.0, -1.0, 0.0]])
    turns = [np.array([[math.cos(k * math.pi / 2), -math.sin(k * math.pi / 2), 0.0],
                       [math.sin(k * math.pi / 2), math.cos(k * math.pi / 2), 0.0], [0.0, 0.0, 1.0]]) @ flipped
             for k in range(4)]
    return corners, parts, cons, layout, turns


def test_an_order_the_cell_cannot_carry_out_is_resorted_within_the_precedences():
    from knowledge.plans import Plan

    # the back on a leg (not the root): it must stay after that leg whatever else moves
    corners, parts, cons, layout, turns = _chair_ordering("/chair/leg3", (0.0, 0.1, 0.0))
    blocked = 0
    for steps in itertools.permutations(sorted(corners) + ["/chair/back"]):
        if steps.index("/chair/leg3") > steps.index("/chair/back"):
            continue  # not a valid plan: the back's parent must come first
        layout.plan = Plan("chair", "/chair/seating", parts, tuple(sorted(cons, key=lambda c: c.child)), steps)
        blocked += min(layout._conflicts(R, steps) for R in turns) > 0  # no turn of the seating carries it out
        for R in turns:
            order = layout._reorder(R)
            assert sorted(order) == sorted(steps)
            assert layout._conflicts(R, order) == 0  # nothing carried in past a part placed before it
            assert order.index("/chair/leg3") < order.index("/chair/back")  # the plan's precedence holds
            if layout._conflicts(R, steps) == 0:
                assert order == list(steps)  # a feasible order is kept
    assert blocked > 0


def test_the_seating_is_turned_with_the_back_at_a_side_when_reordering_allows():
    """Where only the turns that put the back between the robot and the fixture (or beyond it)
    carry the plan's order out, the steps are reordered at a turn with the back at a side."""
    from knowledge.plans import Plan

    corners, parts, cons, layout, turns = _chair_ordering("/chair/seating", (0.0, 0.0, 0.125))
    cases = 0
    for legs in itertools.permutations(sorted(corners)):
        steps = (*legs, "/chair/back")
        plan = Plan("chair", "/chair/seating", parts, tuple(sorted(cons, key=lambda c: c.child)), steps)
        layout.plan = plan
        best = min((layout._conflicts(R, steps), layout._sideways(R)) for R in turns)
        layout.may_reorder = True
        R = layout._choose_root_orientation()
        if best != (0, 1):
            continue
        cases += 1
        assert layout._sideways(R) == 0 and layout._conflicts(R, layout.plan.steps) == 0
        assert layout.reordered is not None and layout.reordered["to"] == list(layout.plan.steps) != list(steps)
        assert "between the robot and the fixture" in layout.reordered["why"]
        layout.plan, layout.may_reorder = plan, False  # the plan's order as it is: that turn stays
        assert layout._sideways(layout._choose_root_orientation()) == 1 and layout.reordered is None
    assert cases > 0
