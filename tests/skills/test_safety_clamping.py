"""The clamping bound of the whole-body monitor: the approach component of a robot point near a
part that could be clamped may be only as fast as the point can stop within the separation plus
the part's allowed compression ``F_qs / k``, less the part's own travel towards it,
``v_n (t + T/2) + v_h (t + T) <= max(d, 0) + F_qs / k - x``; the scale keeps the whole speed
within it.  Hand-computed values, and a robot point driven period by period into a clamped
lower arm by the executor's own time scaler at the speed the monitor allows, with the monitor's
own compression model."""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
import pytest
from straight_moves import straight

from skills.motion.online import BRAKING_ACCELERATION_FACTOR, BRAKING_SCALE_JERK_LIMIT, TimeScaler
from skills.motion.robot import Limits
from skills.safety.monitor import WholeBodyMonitor
from skills.safety.pfl import effective_robot_mass, load_limits
from skills.safety.proximity import CLAMP_CHECK_RANGE_M, Proximity, RegionProximity
from skills.safety.separation import SsmParameters

LIMITS = load_limits()
PARTS = ("head", "right_lower_arm")
# The cell's braking (skills.simworld.world.CELL_SSM, the monitor's defaults): reaction time two
# periods, braking latency one period + 2 * 4 / 200 s, the scale falling at 4 /s.
T_R, L, P, RATE = 0.016, 0.008 + 2 * 4.0 / 200.0, 0.008, 4.0
T = T_R + L + P  # 0.072 s from the sample to the start of braking
PAYLOAD = 1.0


def _monitor(measure=lambda t, s: None):
    return WholeBodyMonitor(measure, PARTS, LIMITS, params=SsmParameters(reaction_time=T_R))


def _arm(d, n, speed=0.0, approach=0.0, clamped=True):
    p = np.zeros(3)
    return RegionProximity("right_lower_arm", "lower_arm", d, "part:base", p, p, n, n, speed, approach, clamped)


def _head():
    p = np.zeros(3)
    return RegionProximity("head", "head", 2.0, "wrist_3_link", p, p, 0.5, 0.5, 0.0, 0.0, False)


def _prox(t, arm):
    return Proximity(t, (arm, _head()), PAYLOAD, 0.1, 0.0)


def _quadratic(room, n, t=T):
    """The positive root of v^2 / (2a) + t v - room = 0, a = 4 n, by the textbook formula."""
    a2, b, c = 1.0 / (2.0 * RATE * n), t, -room
    return (-b + math.sqrt(b * b - 4.0 * a2 * c)) / (2.0 * a2)


def test_the_constants_are_the_monitors_braking():
    mon = _monitor()
    assert (mon.ssm.latency, mon.ssm.scale_rate, mon.ssm.control_period) == pytest.approx((L, RATE, P))
    assert LIMITS["lower_arm"].allowed_compression_m == pytest.approx(160.0 / 40000.0)  # 4 mm
    assert LIMITS["hand"].allowed_compression_m == pytest.approx(140.0 / 75000.0)
    assert LIMITS["neck"].allowed_compression_m == 0.0


@pytest.mark.parametrize(("d", "x", "n"), [(0.02, 0.0, 0.5), (0.01, 0.0, 1.0), (-0.001, 0.002, 0.5)])
def test_stopping_speed_by_hand(d, x, n):
    # not in contact (x = 0), and in contact (d < 0 counts as 0, 2 mm driven in: 2 mm left)
    room = max(d, 0.0) + 0.004 - x
    v = _quadratic(room, n)
    assert v < n  # the braking of a point at its planned speed applies
    assert v * T + v * v / (2 * RATE * n) == pytest.approx(room)
    mon = _monitor()
    assert mon.clamp_speed(_arm(d, n), x) == pytest.approx(v, rel=1e-12)
    assert mon.ssm.stopping_speed(room, n) == pytest.approx(v, rel=1e-12)


def test_stopping_speed_beyond_the_planned_speed_and_at_rest():
    # n = 0.05 m/s: the root (0.085 m/s) is faster than planned; a point measured faster than
    # n tracks above a command (<= n) that stops in time, so the root holds, and so does the
    # time scale's full braking bound v (T + 1/4 s) <= room (0.0745 m/s): the larger of them
    mon = _monitor()
    room = 0.024
    root = _quadratic(room, 0.05)
    assert root > 0.05 and root > room / (T + 0.25)
    assert mon.ssm.stopping_speed(room, 0.05) == pytest.approx(root)
    # a point planned nearly at rest: the root (0.0058 m/s) is below the full braking bound
    assert _quadratic(room, 1e-4) < room / (T + 0.25)
    assert mon.ssm.stopping_speed(room, 1e-4) == pytest.approx(room / (T + 0.25))
    assert mon.ssm.stopping_speed(room, 0.0) == pytest.approx(room / (T + 0.25))
    # what the scale may command (never more than n): the root alone
    assert mon.ssm.stopping_speed(room, 1e-4, commanded=True) == pytest.approx(_quadratic(room, 1e-4))


def test_at_the_limit_a_protective_stop():
    mon = _monitor()
    assert mon.clamp_speed(_arm(-0.001, 0.5), 0.004) == 0.0  # the whole 4 mm driven in
    assert mon.clamp_speed(_arm(0.0, 0.5), 0.005) == 0.0  # beyond it
    assert mon.clamp_speed(_arm(0.0, 0.5, clamped=False), 0.004) is None  # free: no bound
    # in the monitor: the compression integrates the approach speed by trapezoids, here
    # 0.25 m/s for two periods and 0 at the third sample: 1, 3, then 4 mm; at 4 mm the scale is 0
    steps = iter([(0.0, 0.0), (-0.001, 0.25), (-0.003, 0.25), (-0.004, 0.0)])

    def measure(t, s):
        d, v = next(steps)
        return _prox(t, _arm(d, 0.5, speed=v, approach=v))

    mon = _monitor(measure)
    # no earlier sample: the arm's approach is taken as K, which closes the (0) gap, 4 mm left
    assert mon(0.0, None) == pytest.approx(0.96 * _quadratic(0.004, 0.5, T + 2 * P) / 0.5)
    assert mon(0.008, None) > 0.0  # 1 mm: 3 mm left
    assert mon(0.016, None) > 0.0  # 3 mm: 1 mm left
    assert mon.scale == pytest.approx(0.96 * _quadratic(0.001, 0.5, T + 2 * P) / 0.5)
    assert mon(0.024, None) == 0.0 and mon.mode == "stopped"
    assert mon.trajectory_summary()["max_contact_force_ratio"] == pytest.approx(1.0)


def test_a_standing_point_jittering_in_place_drives_no_compression():
    # A robot point driven 3.9 mm into a clamped lower arm, then standing: its measured speed
    # into the arm jitters around 0 (the position controller holding it, as measured in the
    # cell: +0.2, +0.1, +0.2, -0.5 mm/s, period after period).  The compression is the point's
    # travel into the arm, so the jitter cancels: it stays at 3.9 mm, the force at 0.975 x the
    # arm's limit, however long it stands (counted as pushing only, it would pass the 4 mm
    # within a second).
    jitter = [0.0, 0.25, 0.2375, 0.0] + [0.0002, 0.0001, 0.0002, -0.0005] * 100
    x_drive = [0.0]
    for before, v in zip(jitter, jitter[1:], strict=False):
        x_drive.append(x_drive[-1] + 0.5 * (before + v) * P)
    steps = iter(zip(jitter, x_drive, strict=True))

    def measure(t, s):
        v, x = next(steps)
        return _prox(t, _arm(-x, 0.5, speed=abs(v), approach=v))

    mon = _monitor(measure)
    for i in range(len(jitter)):
        mon(i * P, None)
    x_end = mon._compression["right_lower_arm"]
    assert x_end == pytest.approx(x_drive[-1], abs=1e-12)
    assert x_end == pytest.approx(0.0039, abs=2e-6)
    assert x_end < LIMITS["lower_arm"].allowed_compression_m
    assert mon.trajectory_summary()["max_contact_force_ratio"] < 1.0


def test_a_free_part_pushed_along_is_compressed_only_once_it_can_be_clamped():
    # A lower arm away from every surface, in contact with a robot point moving into it at
    # 0.1 m/s for 10 periods (8 mm: a free arm is pushed along, the force the transient one);
    # then the arm comes near the table (clamped) while the point slows to 0 in 4 periods: the
    # compression is what is driven in from then on, 0.05 + 0.1 + 0.15 + 0.2 mm ... by trapezoids.
    steps = [(0.1, False)] * 10 + [(0.075, True), (0.05, True), (0.025, True), (0.0, True)]
    it = iter(steps)
    depth = [0.0]

    def measure(t, s):
        v, clamped = next(it)
        depth[0] += v * P
        return _prox(t, _arm(-depth[0], 0.5, speed=v, approach=v, clamped=clamped))

    mon = _monitor(measure)
    for i in range(10):
        mon(i * P, None)
        assert "right_lower_arm" not in mon._compression or mon._compression["right_lower_arm"] == 0.0
    for i in range(10, len(steps)):
        mon(i * P, None)
    expect = 0.5 * P * ((0.1 + 0.075) + (0.075 + 0.05) + (0.05 + 0.025) + (0.025 + 0.0))
    assert mon._compression["right_lower_arm"] == pytest.approx(expect, rel=1e-12)  # 1.6 mm, not 9.6
    assert mon.trajectory_summary()["max_contact_force_ratio"] < 1.0


def test_the_bound_caps_the_scale_and_bounds_the_approach_component():
    m_r = effective_robot_mass(PAYLOAD)
    v_pfl = LIMITS["lower_arm"].max_speed(m_r, clamped=True)  # 0.60 m/s
    mon = _monitor(lambda t, s: _prox(t, _arm(0.01, 1.0)))
    # the first sample has no earlier one to measure the arm's own approach from: ISO 13855's
    # K = 2.0 m/s, whose travel in t + 2P = 88 ms (176 mm) closes the whole 10 mm gap: what is
    # left is the 4 mm of compression
    assert mon(0.0, None) == pytest.approx(0.96 * _quadratic(0.004, 1.0, T + 2 * P))
    scale = mon(P, None)  # the arm stands still: v_h = 0
    v_clamp = _quadratic(0.014, 1.0)  # 10 mm + 4 mm
    assert v_clamp < v_pfl
    assert mon.clamp_speed(_arm(0.01, 1.0)) == pytest.approx(v_clamp)
    allowed, v_ssm, pfl = mon.allowed(_arm(0.01, 1.0), m_r)
    # the whole speed's allowed speed is SSM / PFL's; the clamping bound applies to the part of
    # it that goes into the arm (a point at rest: stop time 0, v_n t <= room)
    assert (allowed, pfl) == (pytest.approx(v_pfl), pytest.approx(v_pfl)) and v_ssm == 0.0
    assert mon.approach_limit(_arm(0.01, 1.0)) == pytest.approx(0.014 / T)
    # the scale keeps the point within the bound two periods ahead (t + 2P): from one sample to
    # the next the room falls by a period's travel, at the first contact by up to one more
    assert scale == pytest.approx(0.96 * _quadratic(0.014, 1.0, T + 2 * P) / 1.0) and mon.mode == "pfl"
    # far from the part the bound no longer binds: SSM / PFL as before
    far = _arm(0.30, 1.0)
    assert mon.allowed(far, m_r)[0] == pytest.approx(max(mon.ssm.speed(0.30, 1.0), v_pfl))
    # not clamped: no bound
    assert mon.allowed(_arm(0.01, 1.0, clamped=False), m_r)[0] == pytest.approx(
        LIMITS["lower_arm"].max_speed(m_r))


def _drive_into_clamped_arm(n: float, gap: float, periods: int = 500):
    """A robot point planned at ``n`` [m/s] towards a clamped lower arm ``gap`` [m] away and
    5 cm into it; the executor's time scaler re-times it to the monitor's scale every period.
    Returns the monitor's summary and the point's path [m] and speeds [m/s]."""
    state = {"s": 0.0, "v": 0.0}

    def measure(t, _):
        return _prox(t, _arm(gap - state["s"], n, speed=state["v"], approach=state["v"]))

    mon = _monitor(measure)
    limits = Limits((-10.0,), (10.0,), (10.0,), (1000.0,), (1e5,), 1.0)
    scaler = TimeScaler(straight(n, gap + 0.05), limits, P, initial_scale=0.0,
                        scale_jerk=BRAKING_SCALE_JERK_LIMIT)
    # one sample before the move, as at the end of the one before: the arm's own approach
    # speed is measured (0) from the first period of this one on (without it, ISO 13855's K:
    # a stop in the first period, test_the_bound_caps_the_scale_and_bounds_the_approach_component)
    mon(-P, None)
    mon.start_trajectory()
    path, speeds = [], []
    for k in range(periods):
        scale = mon(k * P, None)
        if k == 0:  # the move starts at the monitor's first scale, as in the cell
            scaler.sigma = scale
        cmd = scaler.step(scale)
        state["s"], state["v"] = float(cmd.q[0]), float(cmd.dq[0])
        path.append(state["s"])
        speeds.append(state["v"])
    return mon.trajectory_summary(), np.array(path), np.array(speeds)


@pytest.mark.parametrize(("n", "gap"), [(1.0, 0.10), (0.5, 0.03), (0.25, 0.01)])
def test_driving_into_a_clamped_lower_arm_stays_below_its_limit(n, gap):
    # The 300 N scenario at the monitor: the robot's insert onto the base pressed a clamped
    # forearm.  Without the bound the quasi-static PFL speed applied in contact too, and one
    # control period at 96 % of it drives k x past 160 N:
    m_r = effective_robot_mass(PAYLOAD)
    lim = LIMITS["lower_arm"]
    v_pfl = lim.max_speed(m_r, clamped=True)
    assert lim.contact_force(0.0, m_r, 0.96 * v_pfl * P) > lim.force_limit(clamped=True)
    # With it: the point reaches the arm, presses it, and stops below 160 N, never faster than
    # allowed
    summary, path, speeds = _drive_into_clamped_arm(n, gap)
    assert summary["contacts"] > 0 and summary["faults"] == 0
    assert summary["max_contact_force_ratio"] <= 1.0
    assert summary["max_contact_force_ratio"] > 0.9  # it does press (the bound is not a stop at contact)
    assert summary["max_speed_ratio"] <= 1.0 and summary["violations"] == 0
    assert path[-1] - gap <= lim.allowed_compression_m  # driven in less than 4 mm
    assert speeds[-1] < 0.005  # at rest against the arm



def _approach_clampable_hand(n: float, d0: float, person: float, until: float = 0.30):
    """A robot point planned at ``n`` [m/s] moving straight at a hand that lies on the table
    (``clampable``) ``d0`` [m] away and comes towards it at ``person`` [m/s], the executor's time
    scaler re-timing the move to the monitor's scale every period; the hand counts as clamped
    (the quasi-static PFL speed) once within the clamping check range, as the cell's proximity
    reports it.  Runs until the hand is ``until`` [m] away; returns the monitor's summary and
    the point's least and largest speed [m/s] within the range."""
    state = {"s": 0.0, "v": 0.0, "h": 0.0}

    def distance():
        return d0 - state["s"] - state["h"]

    def measure(t, _):
        d, p = distance(), np.zeros(3)
        hand = RegionProximity("right_hand", "hand", d, "part:leg", p, p, n, n, state["v"], state["v"],
                               d < CLAMP_CHECK_RANGE_M, True)
        return Proximity(t, (hand, _head()), PAYLOAD, 0.1, 0.0, scaler.braking_rate(2 * P)[0])

    mon = WholeBodyMonitor(measure, ("head", "right_hand"), LIMITS, params=SsmParameters(reaction_time=T_R))
    limits = Limits((-10.0,), (10.0,), (10.0,), (1000.0,), (1e5,), 1.0)
    scaler = TimeScaler(straight(n, d0 + 1.0), limits, P, initial_scale=0.0,
                        scale_jerk=BRAKING_SCALE_JERK_LIMIT, braking_acceleration=BRAKING_ACCELERATION_FACTOR)
    mon(-P, None)  # (a sample before: the hand's own approach is measured from the first on)
    mon.start_trajectory()
    inside = []
    k = 0
    while distance() > until:
        scale = mon(k * P, None)
        if k == 0:
            scaler.sigma = scale
        if distance() < CLAMP_CHECK_RANGE_M:
            inside.append(state["v"])
        cmd = scaler.step(scale)
        state["s"], state["v"] = float(cmd.q[0]), float(cmd.dq[0])
        state["h"] += person * P
        k += 1
    return mon.trajectory_summary(), min(inside, default=math.nan), max(inside, default=math.nan)


@pytest.mark.parametrize(("n", "person"), [(1.2, 0.0), (1.2, 0.5), (0.9, 1.2)])
def test_the_quasi_static_speed_is_anticipated(n, person):
    # A hand on the table comes within the clamping check range of a robot point moving at it
    # (the carried leg of the bench plan, seed 1): its allowed speed steps from the transient
    # PFL speed (1.35 m/s) to the quasi-static one (0.67 m/s) within one period.  The scale
    # slows the point to the quasi-static speed before the hand can be in range, from as far
    # as the hand's approach and the point's braking need, and not earlier than that.
    m_r = effective_robot_mass(PAYLOAD)
    quasi = LIMITS["hand"].max_speed(m_r, clamped=True)
    transient = LIMITS["hand"].max_speed(m_r, clamped=False)
    assert quasi < 0.8 < n < transient
    summary, slowest, fastest = _approach_clampable_hand(n, 1.2, person)
    assert summary["violations"] == 0 and summary["faults"] == 0
    assert summary["max_speed_ratio"] <= 1.0
    assert fastest <= quasi
    # the point kept most of the quasi-static speed within the range (SSM and the hand's
    # approach lower it as the distance falls, not a stop)
    assert slowest > 0.0
    # far from the range nothing is anticipated: at 1.2 m with the hand still, the point runs
    # at its full planned speed for a while
    far, _, _ = _approach_clampable_hand(n, 1.5, 0.0, until=1.4)
    assert far["time_s"]["free"] > 0.0


def test_slowing_speed_by_hand():
    # the largest v from which a point planned at n = 1 m/s slows to q = 0.67 m/s (a = 4 n after
    # t = T + 2P) before a part 0.2 m from the range, at 0.5 m/s, and the point close the gap
    mon = _monitor()
    t, a, q, h, g = T + 2 * P, RATE * 1.0, 0.67, 0.5, 0.2
    v = mon.ssm.slowing_speed(g, q, 1.0, h, 2 * P)
    assert v > q
    assert (h + v) * (t + (v - q) / a) == pytest.approx(g)
    # nearer, nothing faster than q; with no gap left, q itself; a slower braking rate allows less
    assert mon.ssm.slowing_speed(0.05, q, 1.0, h, 2 * P) == q
    assert mon.ssm.slowing_speed(0.0, q, 1.0, h) == q
    slow = replace(mon.ssm, scale_rate=1.0).slowing_speed(g, q, 1.0, h, 2 * P)
    assert q < slow < v
