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
    Trajectory,
    check,
    plan_point_to_point,
    verify,
)
from skills.motion.line_speed import ToolLine, line_speed_bounds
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


def _capped_moves(kin: Kinematics, n: int, seed: int) -> list[tuple[np.ndarray, np.ndarray]]:
    """Long moves from rest whose base sweep takes the tool near its cap."""
    rng = np.random.default_rng(seed)
    q0 = np.array(HOME_Q)
    moves = []
    for _ in range(n):
        qa = q0 + rng.uniform(-0.8, 0.8, 6)
        qb = qa + np.concatenate(([rng.choice((-1.0, 1.0)) * rng.uniform(0.8, 1.6)], rng.uniform(-0.6, 0.6, 5)))
        moves.append((qa, np.clip(qb, limits_min(kin), limits_max(kin))))
    return moves


def limits_min(kin: Kinematics) -> np.ndarray:
    return np.array(kin.limits().position_min)


def limits_max(kin: Kinematics) -> np.ndarray:
    return np.array(kin.limits().position_max)


def test_line_bounds_hold_on_every_sample_and_are_tight(kin: Kinematics, limits: Limits) -> None:
    """The straight-line bounds of the verifier (skills.motion.line_speed) are above the chain's
    TCP speed on every 2 ms sample of the planner's moves from rest, and within 0.1 % of its
    peak; the verifier's report then names the largest bound."""
    for qa, qb in _moves(kin, 8, 11) + _capped_moves(kin, 8, 12):
        traj = plan_point_to_point(qa, qb, limits, kin)
        assert traj.tool_line is not None
        speed = np.linalg.norm(kin.tcp_velocities(traj.q, traj.dq), axis=1)
        bounds = line_speed_bounds(traj.tool_line, traj.q, traj.dq, kin)
        assert (speed <= bounds).all()
        assert bounds.max() <= speed.max() * 1.001 + 1e-6
        rep = verify(traj, limits, kin)
        assert rep.peak_tool_speed_mps == pytest.approx(float(bounds.max()), rel=0, abs=0)


def test_verify_rejects_a_move_only_a_little_too_fast_at_the_tool(kin: Kinematics, limits: Limits) -> None:
    """A capped move checked against a tool limit just under its sampled peak: the sampled
    check and the verifier (with its line bounds) both reject it on the tool speed alone, and
    both accept it just over the peak."""
    for qa, qb in _capped_moves(kin, 6, 13):
        traj = plan_point_to_point(qa, qb, limits, kin)
        assert traj.tool_line is not None
        peak = check(traj, limits, kin).peak_tool_speed_mps
        for rel in (1e-6, 1e-4):
            tight = limits.with_tool_speed(peak * (1.0 - rel))
            rep = check(traj, tight, kin)
            assert [v.quantity for v in rep.violations] == ["tool_speed"]
            with pytest.raises(LimitViolationError) as err:
                verify(traj, tight, kin)
            assert [v.quantity for v in err.value.violations] == ["tool_speed"]
            assert err.value.violations == rep.violations
        loose = limits.with_tool_speed(peak * (1.0 + 1e-6))
        assert check(traj, loose, kin).ok and verify(traj, loose, kin).ok


def test_verify_does_not_trust_a_wrong_line(kin: Kinematics, limits: Limits) -> None:
    """A too-fast move carrying another move's line, or its own line with the velocities
    halved, is still rejected: off the line the bounds grow, a wrong grid is not used."""
    q0 = np.array(HOME_Q)
    q1 = q0 + np.array([1.4, 0.3, -0.3, 0.0, 0.0, 0.0])
    fast = plan_point_to_point(q0, q1, limits.with_tool_speed(10.0), kin)
    other = plan_point_to_point(q0, q0 + np.array([0.3, -0.2, 0.2, 0.1, 0.0, 0.0]), limits, kin)
    line = fast.tool_line
    assert line is not None and other.tool_line is not None
    halved = ToolLine(line.q0, line.delta, line.sigma, line.velocity * 0.5)
    assert not np.isfinite(line_speed_bounds(halved, fast.q, fast.dq, kin)).any()
    for wrong in (other.tool_line, halved):
        traj = Trajectory.from_evaluator("ruckig", fast.duration_s, fast.evaluate, 0.0,
                                         fast.position_extrema, fast.profile, wrong)
        with pytest.raises(LimitViolationError) as err:
            verify(traj, limits, kin)
        assert [v.quantity for v in err.value.violations] == ["tool_speed"]


def test_verify_decides_as_the_sampled_check(kin: Kinematics, limits: Limits) -> None:
    """On moves planned under random tool caps and checked against others, the verifier accepts
    exactly the moves the sampled check accepts."""
    rng = np.random.default_rng(14)
    decided = {True: 0, False: 0}
    for qa, qb in _moves(kin, 10, 15) + _capped_moves(kin, 10, 16):
        traj = plan_point_to_point(qa, qb, limits.with_tool_speed(rng.uniform(0.6, 1.6)), kin)
        for cap in rng.uniform(0.5, 1.5, 4):
            tight = limits.with_tool_speed(float(cap))
            sampled = check(traj, tight, kin)
            try:
                verify(traj, tight, kin)
                ok = True
            except LimitViolationError as err:
                ok = False
                assert err.violations == sampled.violations
            assert ok == sampled.ok
            decided[ok] += 1
    assert decided[True] > 5 and decided[False] > 5
