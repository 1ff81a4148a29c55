"""The forecast of the speed whole-body safety allows along a path, against hand-computed values
(:mod:`skills.safety.forecast`), and the cell planning a move at it."""

from __future__ import annotations

import math

import numpy as np
import pytest

from skills.safety.forecast import TRACKING_MARGIN, BodyCapsule, forecast, sustainable_speed
from skills.safety.monitor import WholeBodyMonitor
from skills.safety.pfl import load_limits
from skills.safety.separation import SPEED_PLANNING_FRACTION, SsmParameters

F = SPEED_PLANNING_FRACTION


def _monitor() -> WholeBodyMonitor:
    return WholeBodyMonitor(lambda t, s: None, [], load_limits(), params=SsmParameters(reaction_time=0.016))


def _hand_clamped_speed() -> float:
    """Hand, quasi-static (clamped): 140 N, m_H 0.6 kg, k 75 N/mm; robot 28.4 / 2 kg, no payload."""
    mu = 1.0 / (1.0 / 0.6 + 1.0 / 14.2)
    return 140.0 / math.sqrt(mu * 75_000.0)


def _path(y: float, ratio: float = 1.0) -> tuple[np.ndarray, np.ndarray]:
    """A tool point moving 0.4 m along x at height 0.2 m and offset ``y``; a second capsule (a
    point 0.5 m above) moving ``ratio`` times as far."""
    xs = np.linspace(0.0, 0.4, 9)
    tool = np.stack([xs, np.full(9, y), np.full(9, 0.2)], axis=1)
    other = np.stack([xs * ratio, np.full(9, y), np.full(9, 0.7)], axis=1)
    a = np.stack([tool, other], axis=1)
    return a, a.copy()


def _hand(y: float = 0.0, clamped: bool = True) -> BodyCapsule:
    return BodyCapsule("left_hand", "hand", (0.2, y, 0.0), (0.2, y, 0.0), 0.05, clamped)


def _clamp_sustainable(room: float) -> float:
    """The planned speed N whose clamping bound two periods ahead (t = 0.072 + 0.016 s,
    a = 4 N) the scale keeps at 1: N / f (t + (N / f) / (2 a)) = room, N = room / (t / f +
    1 / (8 f^2))."""
    t = 0.016 + 0.048 + 0.008 + 0.016
    return room / (t / F + 1.0 / (8.0 * F * F))


def test_a_clamped_hand_near_the_path_sets_the_cap_at_its_clamping_bound() -> None:
    mon = _monitor()
    v = _hand_clamped_speed()
    assert v == pytest.approx(0.6738, abs=1e-4)
    # 0.2 m - 0.05 m - 0.05 m: 0.1 m, well inside S_p at rest (0.422 m): PFL, 0.96 x 0.674
    # m/s, but the robot point must also stop within the 0.1 m and the hand's 1.9 mm
    n = _clamp_sustainable(0.1 + 140.0 / 75_000.0)
    assert n == pytest.approx(0.4482, abs=1e-4) and n < F * v
    assert sustainable_speed(mon, "hand", 0.1, 14.2, True, 2.0) == pytest.approx(n, abs=1e-4)
    fc = forecast(mon, *_path(0.0), [0.05, 0.05], [_hand()], 0.0, 1.0)
    assert fc.cap == pytest.approx(n / (1 + TRACKING_MARGIN), abs=1e-4)  # 0.415 m/s
    # 0.2 m farther: the quasi-static PFL speed sets it
    assert sustainable_speed(mon, "hand", 0.3, 14.2, True, 2.0) == pytest.approx(F * v, abs=1e-9)
    assert (fc.part, fc.region) == ("left_hand", "hand")
    assert fc.distance == pytest.approx(0.2 - 0.05 - 0.05)


def test_a_robot_point_that_moves_twice_as_far_halves_the_cap() -> None:
    mon = _monitor()
    # (0.2 m above the second capsule: the quasi-static PFL speed binds, not the clamping bound)
    body = [BodyCapsule("left_hand", "hand", (0.2, 0.0, 1.0), (0.2, 0.0, 1.0), 0.05, True)]
    fc = forecast(mon, *_path(0.0, ratio=2.0), [0.05, 0.05], body, 0.0, 1.0)
    assert fc.cap == pytest.approx(F * _hand_clamped_speed() / (1 + TRACKING_MARGIN) / 2.0, abs=1e-6)


def test_free_hand_allows_the_tool_limit_and_far_parts_do_not_count() -> None:
    mon = _monitor()
    # Unclamped hand: 280 N transient, 1.347 m/s: f 1.347 > 1.08, the tool limit holds.
    assert forecast(mon, *_path(0.0), [0.05, 0.05], [_hand(clamped=False)], 0.0, 1.0).cap is None
    far = forecast(mon, *_path(3.0), [0.05, 0.05], [_hand()], 0.0, 1.0)
    assert far.cap is None and far.why == "the tool limit holds along the path"


def test_the_sustainable_speed_is_the_largest_the_monitor_keeps_at_scale_1() -> None:
    mon = _monitor()
    for d in (0.6, 1.0, 1.3):
        n = sustainable_speed(mon, "chest", d, 14.2, False, 2.0)
        v_pfl = mon.limits["chest"].max_speed(14.2, False)
        assert F * max(mon.ssm.speed(d, n), v_pfl) >= n - 1e-9
        assert F * max(mon.ssm.speed(d, n + 1e-3), v_pfl) < n + 1e-3
    # keep-out: no PFL term; inside S_p at rest nothing
    assert sustainable_speed(mon, "neck", 0.3, 14.2, False, 2.0) == 0.0


def test_a_keep_out_part_that_ssm_would_slow_the_capped_move_for_leaves_it_uncapped() -> None:
    mon = _monitor()
    # The neck 0.5 m from the path: at 0.6 m/s planned (a = 4 N) SSM allows far less.
    neck = BodyCapsule("neck", "neck", (0.2, 0.65, 0.2), (0.2, 0.65, 0.3), 0.05, False)
    assert F * mon.ssm.speed(0.5, 0.65) < 0.65
    fc = forecast(mon, *_path(0.0), [0.05, 0.05], [_hand(), neck], 0.0, 1.0)
    assert fc.cap is None and fc.part == "neck"
    assert "SSM would slow a move capped at 0.415 m/s" in fc.why  # (the hand's clamping bound)


def test_bad_shapes_are_refused() -> None:
    mon = _monitor()
    a, b = _path(0.0)
    with pytest.raises(ValueError, match="radii: expected 2 values"):
        forecast(mon, a, b, [0.05], [_hand()], 0.0, 1.0)
    with pytest.raises(ValueError, match="expected two"):
        forecast(mon, a[:1], b[:1], [0.05, 0.05], [_hand()], 0.0, 1.0)


def test_a_point_counts_its_lever_now_against_the_slowest_tool_the_look_ahead_reaches() -> None:
    from skills.safety.forecast import Levers, lookahead_tool_speeds, point_ratios

    # One segment, 3 samples 0.1 m apart at the tool; the tool's lever falls from 1.0 to 0.5 m/rad.
    tool = np.array([1.0, 0.8, 0.5])
    path = np.array([0.0, 0.1, 0.2])
    seg = np.zeros(3, dtype=int)
    slow = lookahead_tool_speeds(tool, seg, path, 0.15, 1)
    # sample 0 reaches samples 0-1 (0.1 m <= 0.15 m), sample 1 reaches 0-2, sample 2 reaches 1-2
    assert slow[:, 0].tolist() == [0.8, 0.5, 0.5]
    # a tool that hardly moves (a turn on the spot) is not counted
    assert np.isinf(lookahead_tool_speeds(np.full(3, 1e-4), seg, path, 0.15, 1)).all()
    # capsule 1 turns at 2 rad/s per rad/s about z through its end point a, without moving it:
    # its point 0.1 m off a moves at 0.2 m/s, 0.3 m off at 0.6 m/s (per rad/s)
    v_a = np.zeros((3, 1, 2, 3))
    v_a[:, 0, 0] = [[1.0, 0, 0], [0.8, 0, 0], [0.5, 0, 0]]
    omega = np.zeros((3, 1, 2, 3))
    omega[:, 0, 1] = [0.0, 0.0, 2.0]
    levers = Levers(v_a, omega, tool, seg, path, 0.15)
    robot_a = np.zeros((3, 2, 3))
    points = np.zeros((3, 2, 2, 3))
    points[:, 1, 0] = [0.1, 0.0, 0.0]
    points[:, 1, 1] = [0.0, 0.3, 0.0]
    rho = point_ratios(levers, robot_a, points)
    assert rho[:, 1, 0] == pytest.approx([0.2 / 0.8, 0.2 / 0.5, 0.2 / 0.5])
    assert rho[:, 1, 1] == pytest.approx([0.6 / 0.8, 0.6 / 0.5, 0.6 / 0.5])
    # the tool itself: its speed now over the slowest ahead (at least 1)
    assert rho[:, 0, 0] == pytest.approx([1.0 / 0.8, 0.8 / 0.5, 1.0])


class _State:
    def __init__(self, dq: np.ndarray, planned: np.ndarray) -> None:
        self.dq, self.planned_dq, self.tool_speed = dq, planned, 0.0


def test_along_a_capped_move_the_monitor_keeps_scale_1_near_every_force_limited_part() -> None:
    """The move planned at the forecast cap, sampled every control period and measured as the
    monitor measures it (nearest capsule points, their levers at the pose now applied to the
    planned velocities of the next 0.3 s, the 8 % margin): its scale stays 1 near every part with
    a force limit.  From end-point steps alone the cap was 0.477 m/s here and the chest's scale
    fell to 0.96 (the gripper turns: its point nearest the chest moves faster than its axis).
    The clamping bound of the hand on the table counts (``scale_speed``, the hand at rest)."""
    import dataclasses

    from knowledge.model import load_model
    from skills.motion.online import LOOKAHEAD_S
    from skills.motion.planning import plan_path
    from skills.safety.pfl import effective_robot_mass
    from skills.simworld import SimWorld

    w = SimWorld(load_model("heater"), safety="whole-body")
    try:
        w.human.layout = dataclasses.replace(w.human.layout, position=(1.8, -0.15, 0.0))
        w.human.hands["left"].position = np.array([0.7, 0.3, 0.03])
        cell = w.cell
        q0, _ = cell.joint_state()
        wps = np.array([q0, cell.ik_world(cell.tcp_target(np.array([0.6, 0.2, 0.12])), q0)])
        fc = w.cell.speed_forecast.forecast(wps)
        # the left hand on the table 7 cm from the path: its clamping bound (the chest set the
        # cap before the forecast knew the bound)
        assert fc.cap is not None and fc.part == "left_hand" and fc.cap < 0.477
        traj = plan_path(wps, cell.limits.with_tool_speed(fc.cap), cell.kin)
        worst = math.inf
        for t in np.arange(0.0, traj.duration_s, 0.008):
            q, dq, _ = traj.evaluate(np.array([t]))
            for j, jid in enumerate(cell.arm_joints):
                cell.p.resetJointState(cell.robot_id, jid, q[0, j], dq[0, j])
            _, planned, _ = traj.evaluate(np.linspace(t, min(t + LOOKAHEAD_S, traj.duration_s), 9))
            prox = w.proximity(float(t), _State(dq[0], planned))
            m_r = effective_robot_mass(prox.payload_kg)
            for r in prox.regions:
                if not w.monitor.limits[r.region].keep_out and r.scaling_speed > 0.0:
                    worst = min(worst, F * w.monitor.scale_speed(r, m_r) / r.scaling_speed)
        assert worst >= 1.0
    finally:
        w.close()
