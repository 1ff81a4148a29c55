"""The whole-body monitor's braking model against the executor's real stops.

The monitor assumes that after a latency ``L`` the time scale falls at the executor's braking
rate ``r`` of the control period (``Proximity.braking_rate``, from
:meth:`skills.motion.online.TimeScaler.braking_rate`: at most 4 /s, less where a joint's braking
acceleration ``a_brake = 1.5 a_max`` leaves less, ``(a_brake - |q''| sigma^2) / |q'|`` over the
stop's window), so that from scale ``sigma0`` the trajectory time still run is ``sigma0 L +
sigma0^2 / (2 r)`` (a robot point of planned speed ``n`` then decelerates at ``a = r n``).
Here: real planned moves of the cell's UR10, a protective stop commanded at several instants
and scales, run by the executor's own time scaler as the cell runs it under whole-body safety,
the trajectory time actually run until the scale is 0 against that model (docs/safety.md,
"Braking")."""

from __future__ import annotations

import numpy as np
import pytest

from skills.cell.gripper import GRIPPER
from skills.safety.braking import model_s, protective_stops
from skills.safety.monitor import WholeBodyMonitor
from skills.safety.pfl import load_limits
from skills.safety.proximity import Proximity, RegionProximity


@pytest.fixture(scope="module")
def stops():
    """The monitor and the protective stops on four planned moves at 20, 50 and 80 % of each,
    from scale 1 and 0.5."""
    mon = WholeBodyMonitor(lambda t, s: None, [], load_limits())
    return mon, protective_stops(mon.ssm, GRIPPER.tcp_offset, 4, (0.2, 0.5, 0.8), (1.0, 0.5))


def test_the_executor_stops_within_the_braking_model_the_monitor_takes(stops):
    mon, cases = stops
    assert len(cases) >= 16
    assert any(c.rate < mon.ssm.scale_rate for c in cases)  # the joint limits do bind
    # without the braking accelerations, the planned ones leave no braking at all in some
    assert any(c.joint_rate <= 0.0 for c in cases)
    for c in cases:
        assert c.rate > 0.0, c
        assert c.run_s <= model_s(mon.ssm, c.sigma0, c.rate), c


def _neck(t: float, rate: float) -> Proximity:
    """The neck 0.9 m from a robot point planned at 0.5 m/s, with the executor's braking rate."""
    p = np.zeros(3)
    neck = RegionProximity("neck", "neck", 0.9, "wrist_3_link", p, p, 0.5, 0.5, 0.0, 0.0, False)
    return Proximity(t, (neck,), 0.7, 0.5, 0.0, rate)


def test_the_monitor_takes_the_executors_braking_rate():
    """The monitor's allowed speed follows the sample's braking rate (a slower stop needs more
    room, so SSM against the neck allows less), and a rate that is not positive and finite is a
    fault (protective stop)."""
    mon = WholeBodyMonitor(lambda t, s: _neck(t, s), ["neck"], load_limits())
    fast = mon(0.0, 4.0)
    assert mon.braking.scale_rate == 4.0
    assert fast == pytest.approx(0.96 * mon.ssm.speed(0.9, 0.5) / 0.5)
    slow = mon(0.008, 1.0)
    assert mon.braking.scale_rate == 1.0 and mon.ssm.scale_rate == 4.0
    assert slow == pytest.approx(0.96 * mon.braking.speed(0.9, 0.5) / 0.5)
    assert 0.0 < slow < 0.9 * fast
    # above the time scale's own rate, the monitor keeps its own
    assert mon(0.016, 9.0) == pytest.approx(fast) and mon.braking.scale_rate == 4.0
    for i, bad in enumerate((0.0, -1.0, float("nan"), float("inf"))):
        assert mon(0.024 + 0.008 * i, bad) == 0.0
        assert mon.mode == "stopped" and mon.fault is not None
