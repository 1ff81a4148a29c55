"""Kinematics, planning, verification and online re-timing of the UR10 (no simulator)."""

from __future__ import annotations

import numpy as np
import pytest
import ruckig

from skills.motion import (
    HOME_Q,
    IKError,
    InvalidInputError,
    Kinematics,
    Limits,
    LimitViolationError,
    TimeScaler,
    Trajectory,
    check,
    plan_path,
    plan_point_to_point,
    time_optimal_duration,
    verify,
)
from skills.motion.kinematics import IK_MAX_POSITION_RESIDUAL_M, IK_MAX_ROTATION_RESIDUAL_RAD
from skills.motion.profile import JerkProfile
from skills.motion.verify import VERIFY_RELATIVE_TOLERANCE

TOL = 1.0 + VERIFY_RELATIVE_TOLERANCE


def test_limits_come_from_urdf_and_datasheet(limits: Limits) -> None:
    assert limits.position_max[2] == pytest.approx(np.pi)
    assert limits.position_max[0] == pytest.approx(2 * np.pi)
    # URDF 2.16 rad/s tightened to the data sheet's 120 deg/s; wrists 3.2 -> 180 deg/s.
    assert limits.velocity[0] == pytest.approx(np.deg2rad(120), abs=1e-6)
    assert limits.velocity[5] == pytest.approx(np.deg2rad(180), abs=1e-6)
    assert limits.tool_speed == 1.0


def test_vectorised_fk_and_tool_velocity_match_pinocchio(kin: Kinematics) -> None:
    rng = np.random.default_rng(1)
    qs = rng.uniform(-3, 3, (50, 6))
    dqs = rng.uniform(-2, 2, (50, 6))
    P = kin.tcp_positions(qs)
    V = kin.tcp_velocities(qs, dqs)
    for i in range(50):
        assert np.allclose(P[i], kin.fk(qs[i])[:3, 3], atol=1e-12)
        assert np.allclose(V[i], kin.jacobian(qs[i])[:3] @ dqs[i], atol=1e-12)
        # the single-sample pinocchio forms agree with the vectorised chain
        assert np.allclose(kin.tcp_position(qs[i]), P[i], rtol=0.0, atol=1e-14)
        assert np.allclose(kin.tcp_velocity(qs[i], dqs[i]), V[i], rtol=0.0, atol=1e-13)


def test_the_chain_shortcuts_give_the_general_products_bit_for_bit(kin: Kinematics) -> None:
    general = Kinematics(tcp_offset_m=kin.tcp_offset_m)
    general._unit_axis = [None] * general.dof
    general._identity_rotation = [False] * general.dof
    assert any(k is not None for k in kin._unit_axis) and any(kin._identity_rotation)
    rng = np.random.default_rng(4)
    for n in (1, 3, 250):
        qs = rng.uniform(-7, 7, (n, 6))
        dqs = rng.uniform(-3, 3, (n, 6))
        assert np.array_equal(kin.tcp_positions(qs), general.tcp_positions(qs))
        assert np.array_equal(kin.tcp_velocities(qs, dqs), general.tcp_velocities(qs, dqs))


def test_tool_velocities_are_the_joint_by_joint_sum_bit_for_bit(kin: Kinematics) -> None:
    # v = sum_i dq_i (a_i x (p_tcp - o_i)), summed from zero joint after joint, component by
    # component: the stacked cross products must give the same numbers.
    rng = np.random.default_rng(5)
    for n in (1, 2, 149, 600):
        qs = rng.uniform(-7, 7, (n, 6))
        dqs = rng.uniform(-3, 3, (n, 6))
        dqs[:, rng.integers(0, 6)] = 0.0
        joints, p_tcp = kin._chain(qs)
        ref = np.zeros((n, 3))
        for i, (a, o) in enumerate(joints):
            r = p_tcp - o
            w = dqs[:, i]
            ref[:, 0] += w * (a[:, 1] * r[:, 2] - a[:, 2] * r[:, 1])
            ref[:, 1] += w * (a[:, 2] * r[:, 0] - a[:, 0] * r[:, 2])
            ref[:, 2] += w * (a[:, 0] * r[:, 1] - a[:, 1] * r[:, 0])
        assert kin.tcp_velocities(qs, dqs).tobytes() == ref.tobytes()


def test_repeated_single_time_evaluations_are_answered_bit_for_bit(kin: Kinematics, limits: Limits) -> None:
    for traj in (
        plan_point_to_point(np.zeros(6), np.full(6, 0.4), limits, kin),
        plan_path([np.zeros(6), np.full(6, 0.2), np.full(6, 0.4)], limits, kin),
    ):
        ts = np.append(np.linspace(0.0, traj.duration_s, 41), traj.duration_s + 0.1)
        fresh = traj.evaluate(ts)  # a batch is never remembered
        for k, t in enumerate(ts):
            first = traj.evaluate(np.array([t]))  # one time: each planner's own one-time form
            assert [a[0].tobytes() for a in first] == [b[k].tobytes() for b in fresh]
            first[0][0, 0] = np.nan  # a caller's change must not reach the remembered copy
            again = traj.evaluate(np.array([t]))
            for a, b in zip(again, fresh, strict=True):
                assert a[0].tobytes() == b[k].tobytes()


def test_jacobian_matches_finite_differences(kin: Kinematics) -> None:
    rng = np.random.default_rng(2)
    for _ in range(10):
        q = rng.uniform(-3, 3, 6)
        J = kin.jacobian(q)
        h = 1e-6
        for j in range(6):
            dq = np.zeros(6)
            dq[j] = h
            dp = (kin.fk(q + dq)[:3, 3] - kin.fk(q - dq)[:3, 3]) / (2 * h)
            assert np.allclose(J[:3, j], dp, atol=1e-7)


def test_ik_round_trip_within_accepted_residual(kin: Kinematics) -> None:
    rng = np.random.default_rng(3)
    for _ in range(30):
        q = rng.uniform(-3, 3, 6)
        T = kin.fk(q)
        sol = kin.ik(T, q_seed=q + rng.normal(0, 0.2, 6), rng=rng)
        dp, dr = kin.residual(np.array(sol.q), T)
        assert dp <= IK_MAX_POSITION_RESIDUAL_M and dr <= IK_MAX_ROTATION_RESIDUAL_RAD
        assert np.all(np.array(sol.q) >= kin.q_min) and np.all(np.array(sol.q) <= kin.q_max)


def test_unreachable_target_gives_typed_error_with_residual(kin: Kinematics) -> None:
    T = kin.fk(HOME_Q)
    T[:3, 3] = [1.8, 0.0, 0.3]  # beyond the 1.3 m reach
    with pytest.raises(IKError) as err:
        kin.ik(T, rng=np.random.default_rng(0))
    assert err.value.position_residual_m > IK_MAX_POSITION_RESIDUAL_M
    assert err.value.seeds_tried >= 3
    assert "out of reach" in str(err.value)


@pytest.mark.parametrize(
    ("call", "field"),
    [
        (lambda k, L: plan_point_to_point([0.0] * 6, [0, 0, np.nan, 0, 0, 0], L, k), "q_goal[2]"),
        (lambda k, L: plan_point_to_point([0.0] * 6, [0, 0, 0, np.inf, 0, 0], L, k), "q_goal[3]"),
        (lambda k, L: plan_point_to_point([0.0] * 5, [0.0] * 6, L, k), "q_start"),
        (lambda k, L: plan_point_to_point([0.0] * 6, [0.0] * 6, L, k, dq_start=[0.0] * 7), "dq_start"),
        (lambda k, L: plan_point_to_point([0.0] * 6, [0, 0, 4.0, 0, 0, 0], L, k), "q_goal[2]"),
        (lambda k, L: plan_path([[0.0] * 6, [0, 0, 0, 0, np.nan, 0]], L, k), "waypoints[1][4]"),
        (lambda k, L: plan_path([[0.0] * 6], L, k), "waypoints"),
        (lambda k, L: plan_path([[0.0] * 6, [0.0] * 5], L, k), "waypoints"),
        (lambda k, L: k.fk([0.0, np.nan, 0, 0, 0, 0]), "q[1]"),
        (lambda k, L: k.fk([0.0] * 3), "q"),
        (lambda k, L: k.ik(np.full((4, 4), np.nan)), "T_base_target"),
        (lambda k, L: k.ik(k.fk(HOME_Q), q_seed=[np.inf] * 6), "q_seed[0]"),
    ],
)
def test_bad_inputs_are_rejected_naming_the_field(kin: Kinematics, limits: Limits, call, field: str) -> None:  # noqa: ANN001
    with pytest.raises(InvalidInputError) as err:
        call(kin, limits)
    assert err.value.field == field
    assert str(err.value).startswith(field + ":")


def test_ruckig_evaluator_matches_at_time(limits: Limits) -> None:
    rng = np.random.default_rng(4)
    for _ in range(50):
        otg = ruckig.Ruckig(6)
        inp = ruckig.InputParameter(6)
        inp.current_position = rng.uniform(-2, 2, 6).tolist()
        inp.current_velocity = rng.uniform(-1, 1, 6).tolist()
        inp.current_acceleration = rng.uniform(-1, 1, 6).tolist()
        inp.target_position = rng.uniform(-2, 2, 6).tolist()
        inp.max_velocity = list(limits.velocity)
        inp.max_acceleration = list(limits.acceleration)
        inp.max_jerk = list(limits.jerk)
        tr = ruckig.Trajectory(6)
        otg.calculate(inp, tr)
        ts = np.linspace(0.0, tr.duration + 0.2, 97)
        prof = JerkProfile(tr, 6)
        q, dq, ddq = prof(ts)
        for k in range(0, len(ts), 8):  # one time at a time (the executor's query): the same bits
            one = prof(ts[k:k + 1])
            assert [a.tobytes() for a in one] == [b[k:k + 1].tobytes() for b in (q, dq, ddq)]
        ref = np.array([np.concatenate(tr.at_time(float(t))[:3]) for t in ts if t <= tr.duration])
        n = ref.shape[0]
        assert np.allclose(q[:n], ref[:, :6], atol=1e-9)
        assert np.allclose(dq[:n], ref[:, 6:12], atol=1e-9)
        assert np.allclose(ddq[:n], ref[:, 12:], atol=1e-9)


def _independent_check(traj: Trajectory, limits: Limits, kin: Kinematics, rng: np.random.Generator) -> int:
    """Re-sample on a fresh, offset 1 ms grid and count limit violations."""
    ts = np.clip(np.arange(0.0, traj.duration_s + 1e-3, 1e-3) + rng.uniform(0, 1e-3), 0, traj.duration_s)
    q, dq, ddq = traj.evaluate(ts)
    lim = limits.arrays()
    bad = int(np.sum(q < lim["position_min"] - 1e-9) + np.sum(q > lim["position_max"] + 1e-9))
    bad += int(np.sum(np.abs(dq) > lim["velocity"] * TOL))
    bad += int(np.sum(np.abs(ddq) > lim["acceleration"] * TOL))
    bad += int(np.sum(np.linalg.norm(kin.tcp_velocities(q, dq), axis=1) > limits.tool_speed * TOL))
    return bad


def test_10000_random_ruckig_trajectories_respect_every_limit(kin: Kinematics, limits: Limits) -> None:
    rng = np.random.default_rng(5)
    lo = np.array(limits.position_min) * 0.45
    hi = np.array(limits.position_max) * 0.45
    violations = rejected = 0
    for i in range(10_000):
        q0 = rng.uniform(lo, hi)
        q1 = np.clip(q0 + rng.uniform(-1.5, 1.5, 6), lo, hi)
        dq0 = None
        if i % 2:  # every other move starts moving, at a TCP speed of at most 0.5 m/s
            dq0 = rng.uniform(-0.3, 0.3, 6) * np.array(limits.velocity)
            v0 = float(np.linalg.norm(kin.tcp_velocities(q0[None], dq0[None])[0]))
            dq0 *= min(1.0, 0.5 / max(v0, 1e-9))
        try:
            traj = plan_point_to_point(q0, q1, limits, kin, dq_start=dq0)
        except LimitViolationError as exc:  # a start velocity can make the TCP exceed its limit
            rejected += 1
            assert all(v.quantity in ("tool_speed", "position") for v in exc.violations)
            continue
        # plan_point_to_point returns verified trajectories only (verify raises otherwise): the
        # verifier is not run a second time here; a tenth is re-sampled independently.
        if i % 10 == 0:  # the independent 1 ms re-sampling on a tenth keeps the test fast
            violations += _independent_check(traj, limits, kin, rng)
        assert np.allclose(traj.q_end, q1, atol=1e-9) and np.allclose(traj.dq[-1], 0.0, atol=1e-9)
    assert violations == 0
    assert rejected < 100


def _smooth_path(rng: np.random.Generator, n: int) -> np.ndarray:
    q0 = rng.uniform(-2.0, 2.0, 6)
    steps = rng.uniform(-0.5, 0.5, (n - 1, 6))
    return np.vstack([q0, q0 + np.cumsum(steps, axis=0)])


def test_1000_random_toppra_trajectories_respect_every_limit(kin: Kinematics, limits: Limits) -> None:
    rng = np.random.default_rng(6)
    violations = 0
    for i in range(1000):
        wp = _smooth_path(rng, 2 + i % 4)
        wp[:, 2] = np.clip(wp[:, 2], -3.0, 3.0)
        traj = plan_path(wp, limits, kin, gridpoints=100)
        assert check(traj, limits, kin).ok
        assert np.allclose(traj.q_start, wp[0], atol=1e-6) and np.allclose(traj.q_end, wp[-1], atol=1e-6)
        if i % 5 == 0:
            violations += _independent_check(traj, limits, kin, rng)
    assert violations == 0


def test_tool_speed_cap_lengthens_the_time_optimal_move(kin: Kinematics, limits: Limits) -> None:
    q0 = np.array(HOME_Q)
    q1 = q0 + np.array([1.4, 0.3, -0.3, 0.0, 0.0, 0.0])
    traj = plan_point_to_point(q0, q1, limits, kin)
    free = time_optimal_duration(q0, q1, limits)
    rep = check(traj, limits, kin)
    assert rep.peak_tool_speed_mps <= limits.tool_speed
    assert traj.duration_s > free  # the base sweep at full joint speed would exceed 1 m/s


def test_verifier_rejects_a_too_fast_trajectory(kin: Kinematics, limits: Limits) -> None:
    good = plan_point_to_point(HOME_Q, np.array(HOME_Q) + 0.5, limits, kin)

    def fast(ts: np.ndarray):  # noqa: ANN202 - the same path played 1.5 x faster
        q, dq, ddq = good.evaluate(np.asarray(ts) * 1.5)
        return q, dq * 1.5, ddq * 2.25

    bad = Trajectory.from_evaluator("ruckig", good.duration_s / 1.5, fast, 0.0)
    with pytest.raises(LimitViolationError) as err:
        verify(bad, limits, kin)
    assert {v.quantity for v in err.value.violations} >= {"acceleration"}


def test_verifier_rejects_a_trajectory_whose_only_fault_is_the_tool_speed(kin: Kinematics,
                                                                           limits: Limits) -> None:
    """Joint-limited and within every joint limit, but the base sweep takes the tool past the
    1 m/s cap: the verifier names the tool speed and nothing else."""
    q0 = np.array(HOME_Q)
    q1 = q0 + np.array([1.4, 0.3, -0.3, 0.0, 0.0, 0.0])
    uncapped = limits.with_tool_speed(10.0)
    traj = plan_point_to_point(q0, q1, uncapped, kin)
    rep = check(traj, limits, kin)
    assert rep.peak_velocity_ratio <= TOL and rep.peak_acceleration_ratio <= TOL
    assert rep.min_position_margin_rad > 0.0
    assert rep.peak_tool_speed_mps > 1.2 * limits.tool_speed
    assert [v.quantity for v in rep.violations] == ["tool_speed"]
    (only,) = rep.violations
    assert only.value == pytest.approx(rep.peak_tool_speed_mps) and only.limit == limits.tool_speed
    with pytest.raises(LimitViolationError):
        verify(traj, limits, kin)
    assert check(traj, uncapped, kin).ok  # the same samples pass where the cap is not exceeded


def test_time_scaler_slows_stops_and_resumes_within_limits(kin: Kinematics, limits: Limits) -> None:
    traj = plan_point_to_point(HOME_Q, np.array(HOME_Q) + np.array([0.8, 0.3, -0.4, 0.2, 0.5, 0.3]), limits, kin)
    period = 0.008
    scaler = TimeScaler(traj, limits, period)
    dqs, ddqs, sigmas = [], [], []
    k = 0
    while True:
        t = k * period
        scale = 1.0 if t < 0.3 else 0.0 if t < 1.2 else 0.25 if t < 1.8 else 1.0
        s = scaler.step(scale)
        dqs.append(s.dq)
        ddqs.append(s.ddq)
        sigmas.append(s.sigma)
        k += 1
        if s.done or k > 2000:
            break
    dq = np.array(dqs)
    ddq = np.array(ddqs)
    assert s.done and np.allclose(s.q, traj.q_end, atol=1e-9)
    assert (np.abs(dq) / limits.velocity).max() <= TOL
    assert (np.abs(ddq) / limits.acceleration).max() <= TOL
    fd = np.diff(dq, axis=0) / period  # what the controller really sees between periods
    assert (np.abs(fd) / limits.acceleration).max() <= TOL
    stopped = np.array(sigmas)[int(1.0 / period): int(1.2 / period)]
    assert np.all(stopped == 0.0)  # stopped smoothly within 0.7 s and held
    assert k * period > traj.duration_s + 0.9
