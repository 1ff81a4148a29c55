"""The exact check of ruckig trajectories (their constant-jerk pieces) against the sampled verifier:
the planner's moves stay within the limits between samples too."""

from __future__ import annotations

import numpy as np
import pytest

from skills.motion import (
    HOME_Q,
    Kinematics,
    Limits,
    LimitViolationError,
    check,
    plan_point_to_point,
    verify,
)
from skills.motion.verify import VERIFY_RELATIVE_TOLERANCE, check_profile, tool_speed_bounds

TOL = 1.0 + VERIFY_RELATIVE_TOLERANCE


def _moves(kin: Kinematics, n: int, seed: int) -> list[tuple[np.ndarray, np.ndarray]]:
    rng = np.random.default_rng(seed)
    q0 = np.array(HOME_Q)
    return [(q0 + rng.uniform(-0.8, 0.8, 6), q0 + rng.uniform(-0.8, 0.8, 6)) for _ in range(n)]


def test_tool_levers_bound_the_tcp_speed_everywhere(kin: Kinematics) -> None:
    rng = np.random.default_rng(7)
    qs = rng.uniform(-6.0, 6.0, (4000, 6))
    dqs = rng.uniform(-2.0, 2.0, (4000, 6))
    speed = np.linalg.norm(kin.tcp_velocities(qs, dqs), axis=1)
    bound = np.abs(dqs) @ kin.tool_levers()
    assert (speed <= bound * (1.0 + 1e-12)).all()
    # and not absurdly loose: one joint at a time reaches most of its lever somewhere
    for i in range(5):
        one = np.zeros_like(dqs)
        one[:, i] = 1.0
        assert np.linalg.norm(kin.tcp_velocities(qs, one), axis=1).max() > 0.5 * kin.tool_levers()[i]


def test_exact_profile_check_agrees_with_the_samples(kin: Kinematics, limits: Limits) -> None:
    for qa, qb in _moves(kin, 12, 3):
        traj = plan_point_to_point(qa, qb, limits, kin)
        assert traj.profile is not None
        exact, sampled = check_profile(traj, limits, kin), check(traj, limits, kin)
        assert exact.ok and sampled.ok
        # exact peaks are never below the sampled ones, and the samples come close to them
        for e, s in ((exact.peak_velocity_ratio, sampled.peak_velocity_ratio),
                     (exact.peak_acceleration_ratio, sampled.peak_acceleration_ratio)):
            assert s <= e * (1.0 + 1e-12) and e - s < 0.01
        # the TCP speed: where it was sampled, the same peak; elsewhere the bound is above it
        if exact.samples:
            assert exact.peak_tool_speed_mps == pytest.approx(sampled.peak_tool_speed_mps, rel=1e-12)
        else:
            assert exact.peak_tool_speed_mps >= sampled.peak_tool_speed_mps
        assert exact.samples <= sampled.samples
        bounds = tool_speed_bounds(traj.profile, kin)
        iv = traj.profile.intervals()
        ts = traj.times
        speed = np.linalg.norm(kin.tcp_velocities(traj.q, traj.dq), axis=1)
        for lo, hi, b in zip(iv.start_s, iv.end_s, bounds, strict=True):
            inside = (ts >= lo) & (ts <= hi)
            assert (speed[inside] <= b).all()


def test_exact_check_rejects_a_profile_planned_past_the_limits(kin: Kinematics, limits: Limits) -> None:
    """A ruckig trajectory planned at 1.3 x the joint limits (tool cap lifted) carries its profile;
    the exact check names the joint speeds and accelerations over their limits, and the times."""
    fast_limits = Limits(
        position_min=limits.position_min, position_max=limits.position_max,
        velocity=tuple(1.3 * v for v in limits.velocity),
        acceleration=tuple(1.3 * a for a in limits.acceleration),
        jerk=limits.jerk, tool_speed=10.0,
    )
    traj = plan_point_to_point(HOME_Q, np.array(HOME_Q) + np.array([2.0, -0.6, 0.9, 0.4, 0.0, 0.5]), fast_limits, kin)
    rep = check_profile(traj, limits, kin)
    quantities = {v.quantity for v in rep.violations}
    assert {"velocity", "acceleration", "tool_speed"} <= quantities
    assert rep.peak_velocity_ratio > TOL and rep.peak_acceleration_ratio > TOL
    for v in rep.violations:
        assert 0.0 <= v.time_s <= traj.duration_s and v.value > v.limit
    with pytest.raises(LimitViolationError):
        verify(traj, limits, kin)


def test_samples_are_the_evaluator_s_and_read_only(kin: Kinematics, limits: Limits) -> None:
    traj = plan_point_to_point(HOME_Q, np.array(HOME_Q) + 0.4, limits, kin)
    q, dq, ddq = traj.evaluate(np.asarray(traj.times))
    assert np.array_equal(traj.q, q) and np.array_equal(traj.dq, dq) and np.array_equal(traj.ddq, ddq)
    assert not traj.q.flags.writeable and not traj.times.flags.writeable
