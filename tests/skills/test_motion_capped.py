"""The ruckig planner's capped moves: the path-lever probe and the stretch."""

from __future__ import annotations

import numpy as np
import pytest
import ruckig

import skills.motion.point_to_point as p2p
from skills.motion import Kinematics, Limits, plan_point_to_point
from skills.motion.robot import PLAN_LIMIT_FRACTION
from skills.motion.verify import check_profile

#: A pick-to-place move over the table whose TCP lever shrinks by a third along the line.
Q_A = (0.155, -1.982, 2.431, -2.02, -1.571, -2.987)
Q_B = (-0.639, -1.096, 1.7, -2.175, -1.571, -3.781)


def test_capped_move_reaches_the_planning_tool_speed_and_respects_every_limit_exactly(
        kin: Kinematics, limits: Limits) -> None:
    traj = plan_point_to_point(Q_A, Q_B, limits, kin)
    report = check_profile(traj, limits, kin)  # exact joint peaks between samples too
    assert report.ok, report.violations
    assert np.allclose(traj.q_end, Q_B, atol=1e-9) and np.allclose(traj.dq[-1], 0.0, atol=1e-9)
    d = np.array(Q_B) - np.array(Q_A)  # on the straight joint line all along
    s = (traj.q - np.array(Q_A)) @ d / (d @ d)
    assert np.abs(traj.q - np.array(Q_A) - s[:, None] * d).max() < 1e-9
    # the stretch stops within its tolerance under the planning tool speed: no margin wasted
    plan_speed = limits.tool_speed * PLAN_LIMIT_FRACTION
    peak = float(np.linalg.norm(kin.tcp_velocities(traj.q, traj.dq), axis=1).max())
    assert plan_speed * (1.0 - 2.0 * p2p.TOOL_SPEED_SCALE_TOLERANCE) <= peak <= plan_speed * (1.0 + 1e-6)


def test_path_lever_probe_matches_the_chain(kin: Kinematics, limits: Limits) -> None:
    q0, q1 = np.array(Q_A), np.array(Q_B)
    probe = p2p._ToolSpeedProbe(kin, q0, q1, np.zeros(6), np.zeros(6))
    plan = limits.scaled(PLAN_LIMIT_FRACTION)
    cand = p2p._candidate(ruckig.Ruckig(6), p2p.ruckig_input(q0, q1, plan), 6, probe)
    ts = np.arange(0.0, cand.duration, 0.002)
    q, dq, _ = cand.profile(ts)
    chain = float(np.linalg.norm(kin.tcp_velocities(q, dq), axis=1).max())
    assert cand.peak == pytest.approx(chain, rel=1e-5)
    # a start in motion leaves the line: the chain probes it
    moving = p2p._ToolSpeedProbe(kin, q0, q1, np.full(6, 0.1), np.zeros(6))
    assert moving.gain is None
