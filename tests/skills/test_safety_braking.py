"""The whole-body monitor's braking model against the executor's real stops.

The monitor assumes that after a latency ``L`` the time scale falls at ``rate`` = 4 /s, so that
from scale ``sigma0`` the trajectory time still run is ``sigma0 L + sigma0^2 / (2 rate)`` (a
robot point of planned speed ``n`` then decelerates at ``a = rate n``).  The executor
(:class:`skills.motion.online.TimeScaler`, as the cell runs it under whole-body safety) also
keeps every joint's acceleration ``q'' sigma^2 + q' dsigma/dt`` within its limit, so where a
joint is fast (``|q'|`` near ``a_max / rate``) or the trajectory's own acceleration uses the
budget the scale falls more slowly.  Here: real planned moves of the cell's UR10, a protective
stop commanded at several instants and scales, the trajectory time actually run until the
scale is 0 against (1) the rate the joint limits leave, ``min(rate, (a_max - |q''| sigma^2) /
|q'|)`` over the look-ahead, which the executor keeps, and (2) the monitor's constant rate,
which it does not keep yet (docs/safety.md, "Braking")."""

from __future__ import annotations

import pytest

from skills.cell.gripper import GRIPPER
from skills.safety.braking import model_s, protective_stops
from skills.safety.monitor import WholeBodyMonitor
from skills.safety.pfl import load_limits


@pytest.fixture(scope="module")
def stops():
    """The monitor and (sigma0, trajectory time run until the scale is 0, the rate the joint
    limits leave at the stop command) for protective stops on four planned moves at 20, 50 and
    80 % of each, from scale 1 and 0.5."""
    mon = WholeBodyMonitor(lambda t, s: None, [], load_limits())
    cases = protective_stops(mon.ssm, GRIPPER.tcp_offset, 4, (0.2, 0.5, 0.8), (1.0, 0.5))
    return mon, [(c.sigma0, c.run_s, c.joint_rate) for c in cases]


def _model(mon: WholeBodyMonitor, sigma0: float, rate: float) -> float:
    return model_s(mon.ssm, sigma0, rate)


def test_the_executor_stops_within_the_braking_its_joint_limits_leave(stops):
    mon, cases = stops
    assert len(cases) >= 16
    assert any(rate < mon.ssm.scale_rate for _, _, rate in cases)  # the joint limits do bind
    for sigma0, run, rate in cases:
        # (0 where the move's own deceleration uses the whole budget at scale 1: no bound)
        assert rate <= 0.0 or run <= _model(mon, sigma0, rate), (sigma0, run, rate)
    assert sum(rate > 0.0 for _, _, rate in cases) >= 12


@pytest.mark.xfail(strict=True, reason="the monitor's constant 4 /s exceeds what the joint limits leave on "
                   "fast moves (here up to 1.49 x the modelled trajectory time to a stop): docs/safety.md")
def test_the_executor_stops_within_the_monitors_constant_braking(stops):
    mon, cases = stops
    worst = max(run / _model(mon, sigma0, mon.ssm.scale_rate) for sigma0, run, _ in cases)
    assert worst <= 1.0, worst
