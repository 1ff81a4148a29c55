"""Trying other step orders when a step fails: which orders, which failure, what counts."""

from __future__ import annotations

import math

import pytest

from skills.placement.records import PartResult, RunResult
from skills.placement.trials import assembled, candidate_orders, first_failure

ROOT = "/chair/seating"


def _placed(part: str) -> PartResult:
    return PartResult(part, "c0", True, 3.0, 1.0, False)


def _failed(part: str, note: str) -> PartResult:
    return PartResult(part, "", False, math.inf, math.inf, True, note=note)


def test_a_failed_part_is_tried_earlier_nearest_place_first():
    order = ("/a", "/b", "/x", "/c")
    parent = {s: ROOT for s in order}
    assert candidate_orders(order, ("/x", "", "why"), parent) == [("/a", "/x", "/b", "/c"), ("/x", "/a", "/b", "/c")]
    assert candidate_orders(order, ("/a", "", "why"), parent) == []  # already first: nothing earlier


def test_candidates_keep_every_parent_before_its_child():
    order = ("/a", "/b", "/x")
    parent = {"/a": ROOT, "/b": ROOT, "/x": "/a"}  # /x stands on /a
    assert candidate_orders(order, ("/x", "", "why"), parent) == [("/a", "/x", "/b")]


def test_a_knocked_part_is_tried_before_the_step_that_knocked_it():
    order = ("/a", "/x", "/b", "/w")
    parent = {s: ROOT for s in order}
    assert candidate_orders(order, ("/w", "/x", "why"), parent) == [("/a", "/w", "/x", "/b"), ("/w", "/a", "/x", "/b")]


def test_the_first_failed_step_and_why():
    run = RunResult("chair", parts=[_placed("/a"), _failed("/b", "no goal of '/b' could be planned"), _failed("/c", "x")])
    assert first_failure(run) == ("/b", "", "/b could not be placed (no goal of '/b' could be planned)")
    run.knocked = [{"part": "/c", "during": "/a", "moved_mm": 30.0, "turned_deg": 0.0}]
    assert first_failure(run) == ("/c", "/a", "placing /a knocked /c")
    assert first_failure(RunResult("chair", parts=[_placed("/a")])) is None


def test_assembled_means_every_step_joined_and_nothing_disturbed():
    steps = ("/a", "/b")
    assert assembled(RunResult("chair", parts=[_placed("/a"), _placed("/b")]), steps)
    assert not assembled(RunResult("chair", parts=[_placed("/a")]), steps)  # a trial stopped early
    assert not assembled(RunResult("chair", parts=[_placed("/a"), _failed("/b", "x")]), steps)
    unjoined = PartResult("/b", "c1", False, 3.0, 1.0, False)
    assert not assembled(RunResult("chair", parts=[_placed("/a"), unjoined]), steps)
    assert not assembled(RunResult("chair", parts=[_placed("/a"), _placed("/b")],
                                   penetrating=[{"parts": ["/a", "/b"], "depth_mm": 9.0}]), steps)
    assert not assembled(RunResult("chair", parts=[_placed("/a"), _placed("/b")],
                                   knocked=[{"part": "/b", "during": "/a", "moved_mm": 20.0, "turned_deg": 0.0}]), steps)


def test_the_ways_in_start_with_the_usual_one_and_all_clear_the_parent_outline():
    import numpy as np

    from knowledge.demonstrations.productfile import resolve_product
    from knowledge.plans import Constraint, Dof, Part, Plan
    from knowledge.plans.reference import reference_of
    from skills.placement.assembly import Assembly
    from skills.placement.geometry import APPROACH_M, CLEARANCE_M, _corners

    leg = Constraint("/stool/leg1", "/stool/seating", (0.0, 0.0, 0.09), (0.0, 1.0, 0.0, 0.0), Dof())
    parts = (Part("/stool/seating", "seating"), Part("/stool/leg1", "leg"))
    a = Assembly.__new__(Assembly)  # the geometry only: no cell
    a.plan = Plan("stool", "/stool/seating", parts, (leg,), ("/stool/leg1",))
    a.reference = reference_of(resolve_product("stool"))
    a.geometry = {g.name: g for g in a.reference.parts}
    flipped = np.array([[-1.0, 0.0, 0.0], [0.0, 0.0, -1.0], [0.0, -1.0, 0.0]])
    a.T_world_root = np.eye(4)
    a.T_world_root[:3, :3], a.T_world_root[:3, 3] = flipped, (0.6, -0.15, 0.3)
    T_goal_part = a.T_world_root.copy()
    T_goal_part[:3, :3] = flipped @ np.diag([1.0, -1.0, -1.0])  # the slot's turn: its y up
    T_goal_part[:3, 3] = a.T_world_root[:3, :3] @ np.array([0.0, 0.0, 0.09]) + a.T_world_root[:3, 3]
    T_part_tcp = np.eye(4)
    ways = a._approaches(leg, T_goal_part, T_part_tcp, a.T_world_root, hangs=False)
    assert [w[0] for w in ways] == ["the usual way", "turned 45 deg from the usual way",
                                    "turned -45 deg from the usual way", "turned 90 deg from the usual way",
                                    "turned -90 deg from the usual way"]
    T_app = T_goal_part.copy()
    T_app[:3, 3] += T_goal_part[:3, 1] * APPROACH_M
    for _, _, finish in ways:  # whichever way in: down the leg's axis from APPROACH_M above its slot
        assert [m[0] for m in finish] == ["line", "line"]
        assert np.allclose(finish[0][1], T_app) and np.allclose(finish[1][1], T_goal_part)
    dirs = []
    for _, T_out, _ in ways:
        d = T_out[:3, 3] - T_app[:3, 3]
        assert abs(d[2]) < 1e-12  # horizontal, at the approach height
        d /= np.linalg.norm(d)
        dirs.append(d)
        # the leg's box there clears the seat's box by CLEARANCE_M along the way in
        T_out_part = T_app.copy()
        T_out_part[:3, 3] = T_out[:3, 3]
        leg_near = min(float(d @ (T_out_part[:3, :3] @ k + T_out_part[:3, 3])) for k in _corners(a.geometry["/stool/leg1"]))
        seat_far = max(float(d @ (a.T_world_root[:3, :3] @ k + a.T_world_root[:3, 3]))
                       for k in _corners(a.geometry["/stool/seating"]))
        assert leg_near == pytest.approx(seat_far + CLEARANCE_M)
    assert np.allclose(dirs[0], [-1.0, 0.0, 0.0])  # from the robot's side
    assert len({tuple(np.round(d, 6)) for d in dirs}) == 5
