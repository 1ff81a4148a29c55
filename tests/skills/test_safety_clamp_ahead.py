"""A body part in transient contact with the robot that comes within the clamping gap of a fixed
surface by its own motion: the monitor anticipates it (``RegionProximity.clamp_margin`` closing
at the part's measured speed within the robot's longest stop), so that the clamping bound that
applies once the part is clamped is kept from the first clamped sample on."""

from __future__ import annotations

import numpy as np
import pytest
from straight_moves import straight

from skills.motion.online import BRAKING_ACCELERATION_FACTOR, BRAKING_SCALE_JERK_LIMIT, TimeScaler
from skills.motion.robot import Limits
from skills.safety.monitor import WholeBodyMonitor
from skills.safety.pfl import load_limits
from skills.safety.proximity import Proximity, RegionProximity
from skills.safety.separation import SsmParameters

LIMITS = load_limits()
P = 0.008


def _drift_into_clamp(n: float, margin0: float, drift: float, periods: int = 150):
    """A robot point planned at ``n`` [m/s] 5 cm inside a hand (a transient contact: the hand
    moves with it, the distance stays), the whole speed into the hand; the hand drifts towards a
    fixed part ``margin0`` [m] beyond its clamping gap at ``drift`` [m/s] and counts as clamped
    once there, as the cell's proximity reports it.  Returns the summary, the point's speed at
    the first clamped sample and the clamping bound there."""
    state = {"v": 0.0, "m": margin0}
    seen: list[tuple[float, float | None]] = []

    def measure(t, _):
        p, margin = np.zeros(3), max(state["m"], 0.0)
        hand = RegionProximity("right_hand", "hand", -0.05, "wrist_2_link", p, p, n, n, state["v"], state["v"],
                               margin <= 0.0, margin <= 0.0, margin)
        head = RegionProximity("head", "head", 1.5, "wrist_3_link", p, p, 0.0, 0.0, 0.0, 0.0, False)
        return Proximity(t, (hand, head), 1.0, n, state["v"], scaler.braking_rate(2 * P)[0])

    def on_sample(t, prox, scale, mode, verdicts, fault):
        hand = next(r for r in prox.regions if r.part == "right_hand")
        if hand.clamped and not seen:
            seen.append((hand.speed, next(v for v in verdicts if v.part == "right_hand").clamp_speed))

    mon = WholeBodyMonitor(measure, ("head", "right_hand"), LIMITS, params=SsmParameters(reaction_time=0.016),
                           on_sample=on_sample)
    limits = Limits((-10.0,), (10.0,), (10.0,), (1000.0,), (1e5,), 1.0)
    scaler = TimeScaler(straight(n, 2.0), limits, P, initial_scale=0.0,
                        scale_jerk=BRAKING_SCALE_JERK_LIMIT, braking_acceleration=BRAKING_ACCELERATION_FACTOR)
    mon(-P, None)  # (a sample before: the hand's own motion is measured from the first on)
    state["m"] -= drift * P
    mon.start_trajectory()
    for k in range(periods):
        scale = mon(k * P, None)
        if k == 0:
            scaler.sigma = scale
        state["v"] = float(scaler.step(scale).dq[0])
        state["m"] -= drift * P
    assert seen, "the hand never came within the clamping gap"
    return mon.trajectory_summary(), seen[0]


@pytest.mark.parametrize(("n", "margin0", "drift"), [(0.3, 0.01, 0.03), (0.3, 0.003, 0.02), (0.6, 0.05, 0.2)])
def test_a_hand_drifting_into_the_clamping_gap_is_anticipated(n, margin0, drift):
    # (heater benchmark, seed 71: a reaching hand 7 to 9 cm inside the wrist, 3.7 mm beyond the
    # clamping gap of the base on the fixture, closing it at 0.01 to 0.04 m/s; when it was
    # clamped the bound fell to 0.014 m/s with the wrist at 0.09 m/s: 9 samples above it)
    summary, (speed, bound) = _drift_into_clamp(n, margin0, drift)
    assert bound is not None and speed <= bound
    assert summary["violations"] == 0 and summary["max_speed_ratio"] <= 1.0 and summary["faults"] == 0


def test_a_hand_far_from_any_surface_keeps_its_transient_speed():
    # no surface measured near (clamp_margin inf): nothing is anticipated, the point keeps its
    # planned speed in transient contact (the hand's transient PFL speed is above it)
    p = np.zeros(3)

    def measure(t, _):
        hand = RegionProximity("right_hand", "hand", -0.05, "wrist_2_link", p, p, 0.3, 0.3, 0.3, 0.3, False)
        head = RegionProximity("head", "head", 1.5, "wrist_3_link", p, p, 0.0, 0.0, 0.0, 0.0, False)
        return Proximity(t, (hand, head), 1.0, 0.3, 0.3)

    mon = WholeBodyMonitor(measure, ("head", "right_hand"), LIMITS, params=SsmParameters(reaction_time=0.016))
    mon(-P, None)
    assert mon(0.0, None) == pytest.approx(1.0)


def test_a_clamping_margin_that_is_not_a_distance_stops():
    p = np.zeros(3)
    for bad in (float("nan"), -0.01):
        def measure(t, _, bad=bad):
            hand = RegionProximity("right_hand", "hand", 0.2, "wrist_2_link", p, p, 0.3, 0.3, 0.3, 0.3, False,
                                   False, bad)
            head = RegionProximity("head", "head", 1.5, "wrist_3_link", p, p, 0.0, 0.0, 0.0, 0.0, False)
            return Proximity(t, (hand, head), 1.0, 0.3, 0.3)

        mon = WholeBodyMonitor(measure, ("head", "right_hand"), LIMITS)
        assert mon(0.0, None) == 0.0 and "clamping margin" in (mon.fault or "")
