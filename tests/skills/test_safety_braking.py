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

import numpy as np
import pytest

from skills.cell.gripper import GRIPPER
from skills.motion.kinematics import Kinematics
from skills.motion.online import BRAKING_SCALE_JERK_LIMIT, LOOKAHEAD_S, TimeScaler
from skills.motion.planning import plan_point_to_point
from skills.safety.monitor import WholeBodyMonitor
from skills.safety.pfl import load_limits

P = 0.008
HOME = np.array([0.0, -1.57, 1.57, -1.57, -1.57, 0.0])


def _stops():
    """(sigma0, trajectory time run until the scale is 0, the rate the joint limits leave at
    the stop command) for protective stops on four planned moves at 20, 50 and 80 % of each,
    from scale 1 and 0.5."""
    kin = Kinematics(tcp_offset_m=GRIPPER.tcp_offset)
    limits = kin.limits()
    rng = np.random.default_rng(1)
    mon = WholeBodyMonitor(lambda t, s: None, [], load_limits())
    out = []
    for _ in range(4):
        goal = HOME + rng.uniform(-1.2, 1.2, 6) * np.array([1.5, 0.6, 0.8, 1.0, 1.0, 1.0])
        traj = plan_point_to_point(HOME, goal, limits, kin)
        for frac in (0.2, 0.5, 0.8):
            for s0 in (1.0, 0.5):
                sc = TimeScaler(traj, limits, P, initial_scale=s0, scale_jerk=BRAKING_SCALE_JERK_LIMIT)
                while sc.tau < frac * traj.duration_s:
                    sc.step(s0)
                sigma0, tau0 = sc.sigma, sc.tau
                taus = np.linspace(sc.tau, min(sc.tau + LOOKAHEAD_S, traj.duration_s), 9)
                _, dq, ddq = traj.evaluate(taus)
                room = (sc.a_max[None, :] - np.abs(ddq) * sigma0**2) / np.maximum(np.abs(dq), 1e-9)
                rate = float(min(mon.ssm.scale_rate, room.min()))
                while sc.sigma > 0.0 and sc.tau < traj.duration_s - 1e-12:
                    sc.step(0.0)
                if sc.sigma > 0.0:  # (the move ended first)
                    continue
                out.append((sigma0, sc.tau - tau0, rate))
    return mon, out


@pytest.fixture(scope="module")
def stops():
    return _stops()


def _model(mon: WholeBodyMonitor, sigma0: float, rate: float) -> float:
    return sigma0 * mon.ssm.latency + sigma0**2 / (2.0 * rate)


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
