"""The executor's protective stops against the whole-body monitor's braking model.

The monitor (:class:`skills.safety.ssm_braking.Ssm`) assumes that after a latency ``L`` the time
scale falls at a rate ``r`` [1/s], so that from scale ``sigma0`` the trajectory time still run
is ``sigma0 L + sigma0^2 / (2 r)``; ``r`` is the executor's own each control period
(:meth:`skills.motion.online.TimeScaler.braking_rate`: at most 4 /s, less where the joints'
braking accelerations leave less, ``(a_brake - |q''| sigma^2) / |q'|`` over the stop's window).
:func:`protective_stops` commands stops on real planned moves of the cell's UR10, run by the
executor's time scaler as the cell runs it under whole-body safety, and measures the trajectory
time run until the scale is 0; the test of the braking model
(``tests/skills/test_safety_braking.py``) and ``tools/bench_safety.py --braking`` both measure
with it (``docs/safety.md``, "Braking")."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from skills.motion.kinematics import Kinematics
from skills.motion.online import BRAKING_ACCELERATION_FACTOR, BRAKING_SCALE_JERK_LIMIT, TimeScaler
from skills.motion.planning import plan_point_to_point
from skills.safety.ssm_braking import Ssm

#: The UR10's home pose, where every measured move starts [rad].
HOME = (0.0, -1.57, 1.57, -1.57, -1.57, 0.0)


@dataclass(frozen=True)
class Stop:
    """One protective stop: the scale it was commanded from (``commanded``) and the scale it
    had (``sigma0``), the trajectory time run until the scale was 0 [s], the braking rate the
    executor gave at the command (:meth:`TimeScaler.braking_rate`, what the monitor takes) [1/s]
    and the rate the planned joint accelerations alone would leave there (``joint_rate``,
    ``(a_max - |q''| sigma0^2) / |q'|`` over the same window; <= 0: none, the move's own
    acceleration at its limit)."""

    commanded: float
    sigma0: float
    run_s: float
    rate: float
    joint_rate: float


def model_s(ssm: Ssm, sigma0: float, rate: float) -> float:
    """The monitor's trajectory time to a stop from scale ``sigma0`` at braking ``rate`` [s]."""
    return sigma0 * ssm.latency + sigma0**2 / (2.0 * rate)


def protective_stops(ssm: Ssm, tcp_offset_m: float, moves: int, fractions: Sequence[float],
                     scales: Sequence[float], seed: int = 1) -> list[Stop]:
    """Stops commanded at each of ``fractions`` of ``moves`` seeded random moves from
    :data:`HOME`, from each of ``scales``, each run by the executor's own time scaler at the
    monitor's control period; a stop that the move's end cuts short is left out."""
    kin = Kinematics(tcp_offset_m=tcp_offset_m)
    limits = kin.limits()
    rng = np.random.default_rng(seed)
    home = np.array(HOME)
    out: list[Stop] = []
    for _ in range(moves):
        goal = home + rng.uniform(-1.2, 1.2, 6) * np.array([1.5, 0.6, 0.8, 1.0, 1.0, 1.0])
        traj = plan_point_to_point(home, goal, limits, kin)
        for frac in fractions:
            for s0 in scales:
                sc = TimeScaler(traj, limits, ssm.control_period, initial_scale=s0,
                                scale_jerk=BRAKING_SCALE_JERK_LIMIT, braking_acceleration=BRAKING_ACCELERATION_FACTOR)
                while sc.tau < frac * traj.duration_s:
                    sc.step(s0)
                sigma0, tau0 = sc.sigma, sc.tau
                rate, window = sc.braking_rate()
                taus = np.linspace(sc.tau, min(sc.tau + window, traj.duration_s), 9)
                _, dq, ddq = traj.evaluate(taus)
                room = (sc.a_max[None, :] - np.abs(ddq) * sigma0**2) / np.maximum(np.abs(dq), 1e-9)
                joint_rate = float(min(ssm.scale_rate, room.min()))
                while sc.sigma > 0.0 and sc.tau < traj.duration_s - 1e-12:
                    sc.step(0.0)
                if sc.sigma > 0.0:  # the move ended first
                    continue
                out.append(Stop(s0, sigma0, sc.tau - tau0, rate, joint_rate))
    return out


__all__ = ["HOME", "Stop", "model_s", "protective_stops"]
