"""Online re-timing of a verified trajectory: slow down, stop smoothly and resume.

A *speed scale* in [0, 1] (1 = as planned, 0 = stop) comes from the safety monitors every
control period. The executor does not leave the planned path: it advances the trajectory's own
time ``tau`` at a rate ``sigma = dtau/dt``. ruckig (one degree of freedom, velocity interface)
re-plans ``sigma`` every period towards the scale with bounded ``dsigma/dt`` and jerk, so slowing
down, stopping and resuming are smooth. On top, ``dsigma/dt`` is clamped each period so that the
joint accelerations ``q''(tau) sigma^2 + q'(tau) dsigma/dt`` stay within the limits (``sigma``
<= 1 keeps the velocities and the TCP speed at or below the verified ones); while the scale falls
(braking) within ``braking_acceleration`` times them.  :meth:`TimeScaler.braking_rate` is the
rate at which the scale is sure to fall if a stop is commanded now: what a safety monitor's
braking model takes each control period.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import ruckig
from numpy.typing import NDArray

from skills.motion.robot import PLAN_LIMIT_FRACTION, Limits
from skills.motion.trajectory import Trajectory

#: Largest rate of change of the time scale [1/s]: full speed to stop in 0.25 s (+ latency).
SCALE_RATE_LIMIT = 4.0
#: Largest second derivative of the time scale [1/s^2].
SCALE_JERK_LIMIT = 40.0
#: The same for an executor under whole-body safety (``fast_braking`` monitors): a full
#: deceleration of the scale builds up in 4 / 200 = 20 ms (braking latency one period + 40 ms).
BRAKING_SCALE_JERK_LIMIT = 200.0
#: How far ahead [s of trajectory time] :meth:`TimeScaler.planned_velocities` looks (at least).
LOOKAHEAD_S = 0.3
#: Spacing [s of trajectory time] of the instants at which the look-ahead is evaluated.
LOOKAHEAD_STEP_S = LOOKAHEAD_S / 8
#: While the time scale falls (braking, a protective stop), an executor under whole-body safety
#: lets every joint's acceleration reach this many times its planned limit (4, 4, 6, 8, 8, 8
#: rad/s^2, a project choice): 6 rad/s^2 for base and shoulder stops them from their full
#: 2.1 rad/s in 0.35 s, within the UR10's published stopping times (450 ms from a 1.0 m/s tool
#: speed).  Above the largest planned acceleration, it leaves every stop a rate of at least
#: ``(1.5 - 0.99) a_max / |q'|`` (0.95 /s for base and shoulder at full speed), never 0.
BRAKING_ACCELERATION_FACTOR = 1.5
#: Spacing [s of trajectory time] of the instants at which :meth:`TimeScaler.braking_rate`
#: evaluates the trajectory (once per trajectory).
BRAKING_GRID_S = 0.008


@dataclass(frozen=True)
class ScaledSample:
    """The command for one control period.

    Attributes:
        tau_s: trajectory time reached [s].
        sigma: current time-scale rate dtau/dt (1 = as planned).
        q: commanded positions [rad]; dq [rad/s]; ddq [rad/s^2].
        done: the end of the trajectory has been reached.
    """

    tau_s: float
    sigma: float
    q: NDArray[np.float64]
    dq: NDArray[np.float64]
    ddq: NDArray[np.float64]
    done: bool


class TimeScaler:
    """Plays a trajectory at a varying speed scale without leaving its path.

    Args:
        traj: a verified trajectory.
        limits: the limits the commands must respect (acceleration is enforced here).
        period_s: control period [s].
        initial_scale: the scale of the first control period (the monitors' first answer),
            so that a move never starts faster than the monitors allow.
        scale_jerk: largest second derivative of the scale [1/s^2].
        braking_acceleration: while the scale falls, the joint accelerations may reach this
            many times the limits (:data:`BRAKING_ACCELERATION_FACTOR` under whole-body safety).
    """

    def __init__(self, traj: Trajectory, limits: Limits, period_s: float, initial_scale: float = 1.0,
                 scale_jerk: float = SCALE_JERK_LIMIT, braking_acceleration: float = 1.0) -> None:
        self.traj = traj
        self.period_s = period_s
        self.a_max = np.array(limits.acceleration) * PLAN_LIMIT_FRACTION
        #: The joint acceleration limits while the scale falls [rad/s^2].
        self.a_brake = self.a_max * max(braking_acceleration, 1.0)
        #: The braking latency [s]: one control period, then the scale's deceleration builds up
        #: at the jerk limit (``2 rate / jerk``, as a monitor's braking model takes it).
        self.latency_s = period_s + 2.0 * SCALE_RATE_LIMIT / scale_jerk
        self._grid: tuple[NDArray[np.float64], NDArray[np.float64]] | None = None
        self._grid_step = 0.0
        self.tau = 0.0
        self.sigma = float(np.clip(initial_scale, 0.0, 1.0)) if np.isfinite(initial_scale) else 0.0
        self.dsigma = 0.0
        self._otg = ruckig.Ruckig(1, period_s)
        self._inp = ruckig.InputParameter(1)
        self._inp.control_interface = ruckig.ControlInterface.Velocity
        self._inp.max_velocity = [1.0]
        self._inp.max_acceleration = [SCALE_RATE_LIMIT]
        self._inp.max_jerk = [scale_jerk]
        self._out = ruckig.OutputParameter(1)

    def _dsigma_bounds(self, tau: float, sigma: float, a_max: NDArray[np.float64]) -> tuple[float, float]:
        """Range of dsigma/dt keeping |q'' sigma^2 + q' dsigma| <= ``a_max`` at ``tau``."""
        q, dq, ddq = self.traj.evaluate(np.array([tau]))
        qp = dq[0]  # dq/dtau [rad/s] at sigma = 1
        qpp = ddq[0]
        lo, hi = -np.inf, np.inf
        base = qpp * sigma * sigma
        for j in range(qp.shape[0]):
            if abs(qp[j]) < 1e-9:
                continue
            a = (-a_max[j] - base[j]) / qp[j]
            b = (a_max[j] - base[j]) / qp[j]
            lo = max(lo, min(a, b))
            hi = min(hi, max(a, b))
        return lo, hi

    def _advance(self, sigma_new: float) -> float:
        if sigma_new >= 1.0 - 1e-12 and self.sigma >= 1.0 - 1e-12:
            # Unscaled: land on the planned sample grid exactly.
            return min(self.tau + self.period_s, self.traj.duration_s)
        return min(self.tau + 0.5 * (self.sigma + sigma_new) * self.period_s, self.traj.duration_s)

    def planned_velocities(self, horizon_s: float = LOOKAHEAD_S) -> NDArray[np.float64]:
        """The planned joint velocities dq/dtau [rad/s] (the velocities at scale 1, with their
        signs) at instants :data:`LOOKAHEAD_STEP_S` apart (9 at least) over the next
        ``max(horizon_s, LOOKAHEAD_S)`` of trajectory time, now first: (k, 6) (one row at the
        end of the trajectory).  A robot point's speed at scale 1 at each is ``|sum_j dq_j a_j
        x (p - o_j)|``: what a monitor bounds the point's speed with."""
        horizon = max(horizon_s, LOOKAHEAD_S)
        end = min(self.tau + horizon, self.traj.duration_s)
        count = max(9, int(np.ceil(horizon / LOOKAHEAD_STEP_S - 1e-9)) + 1)
        taus = np.linspace(self.tau, end, count) if end > self.tau else np.array([self.tau])
        _, dq, _ = self.traj.evaluate(taus)
        return np.asarray(dq, dtype=float)

    def stop_window(self, rate: float, sigma: float | None = None) -> float:
        """The trajectory time [s] a stop from ``sigma`` (default: now) runs at ``rate`` [1/s]
        after the latency: ``sigma L + sigma^2 / (2 rate)``."""
        s = self.sigma if sigma is None else sigma
        return s * self.latency_s + s * s / (2.0 * rate)

    def _braking_grid(self) -> tuple[NDArray[np.float64], NDArray[np.float64], int]:
        """``|q'|``, ``|q''|`` at instants :data:`BRAKING_GRID_S` apart over the trajectory
        (evaluated once) and the index of the instant at or before ``tau``."""
        if self._grid is None:
            n = max(2, int(np.ceil(self.traj.duration_s / BRAKING_GRID_S)) + 1)
            _, dq, ddq = self.traj.evaluate(np.linspace(0.0, self.traj.duration_s, n))
            self._grid = (np.maximum(np.abs(np.asarray(dq, dtype=float)), 1e-9), np.abs(np.asarray(ddq, dtype=float)))
            self._grid_step = self.traj.duration_s / (n - 1)
        qp, qpp = self._grid
        k = min(int(self.tau / self._grid_step) if self._grid_step > 0 else 0, len(qp) - 1)
        return qp, qpp, k

    def braking_rate(self, rise_s: float = 0.0, rest: bool = False) -> tuple[float, float]:
        """``(r, window)``: the rate [1/s] at which the time scale is sure to fall if a stop is
        commanded now, and the trajectory time [s] such a stop runs at it (:meth:`stop_window`).

        ``r = min(SCALE_RATE_LIMIT, (a_brake - |q''| s^2) / |q'|)`` over the joints and the
        instants (:data:`BRAKING_GRID_S` apart, the one at or before ``tau`` first) of the
        trajectory that the stop runs through, the window widened until ``r`` holds over all of
        it, with ``s = min(1, sigma + SCALE_RATE_LIMIT rise_s)`` (the scale ``rise_s`` from now
        at the fastest rise: the bound falls with the scale, so it holds from every scale up
        to ``s``).  ``|q''|`` whatever its sign (a joint that the move accelerates is slowed by
        a falling scale).  With ``a_brake`` above the planned accelerations
        (``braking_acceleration`` > 1) ``r`` is positive; at 1 it can be 0 (the move's own
        acceleration at its limit).

        ``rest``: over the whole rest of the trajectory instead of the stop's window, a rate
        that never falls as the move runs on at a given ``s`` (it is at most the window's: what a
        monitor can steer by, since a rate over the window alone steps down within one period
        when a fast stretch of the move comes within it)."""
        qp, qpp, k = self._braking_grid()
        s = min(1.0, self.sigma + SCALE_RATE_LIMIT * max(rise_s, 0.0))
        if rest:
            rate = float(min(SCALE_RATE_LIMIT, ((self.a_brake - qpp[k:] * s * s) / qp[k:]).min()))
            return (rate, self.stop_window(rate, s)) if rate > 0.0 else (0.0, float("inf"))
        rate, end = SCALE_RATE_LIMIT, k
        while True:
            if not rate > 0.0:
                return 0.0, float("inf")
            # every instant up to the first one at or beyond the stop's end
            last = min(k + int(np.ceil(self.stop_window(rate, s) / self._grid_step)) + 1, len(qp) - 1)
            if last < end:
                break
            new = float(((self.a_brake - qpp[end:last + 1] * s * s) / qp[end:last + 1]).min())
            end = last + 1
            if new >= rate:
                if end > len(qp) - 1:
                    break
                continue
            rate = new
        return rate, self.stop_window(rate, s)

    def step(self, scale: float) -> ScaledSample:
        """Advance one control period towards ``scale`` in [0, 1] and return the command."""
        target = float(np.clip(scale, 0.0, 1.0)) if np.isfinite(scale) else 0.0
        inp = self._inp
        inp.current_position = [self.tau]
        inp.current_velocity = [self.sigma]
        inp.current_acceleration = [self.dsigma]
        inp.target_velocity = [target]
        inp.target_acceleration = [0.0]
        self._otg.update(inp, self._out)
        sigma_new = float(np.clip(self._out.new_velocity[0], 0.0, 1.0))
        if sigma_new > max(target, self.sigma):
            # never above the scale asked for: a rise that the new scale cuts short stops at
            # once (ruckig's jerk-limited rise would run on above it for a few periods)
            sigma_new = max(target, self.sigma)
        dsigma = (sigma_new - self.sigma) / self.period_s
        # braking (the scale falls): the braking limits of the joint accelerations
        a_lim = self.a_brake if dsigma < 0.0 else self.a_max
        # the bounds where the period starts and where it will about land (tau moves by about
        # sigma P): a change of sigma within both rarely needs the halving below
        lo, hi = self._dsigma_bounds(self.tau, self.sigma, a_lim)
        lo2, hi2 = self._dsigma_bounds(min(self.tau + self.sigma * self.period_s, self.traj.duration_s),
                                       self.sigma, a_lim)
        lo, hi = max(lo, lo2), min(hi, hi2)
        if lo <= hi:
            dsigma = float(np.clip(dsigma, min(lo, 0.0), max(hi, 0.0)))
        else:
            dsigma = 0.0
        # Check the command where it lands (tau moves during the period): halve the change of
        # sigma until the joint accelerations there are within the limits.
        for shrink in (1.0, 0.5, 0.25, 0.125, 0.0):
            sigma_new = float(np.clip(self.sigma + shrink * dsigma * self.period_s, 0.0, 1.0))
            tau_new = self._advance(sigma_new)
            _, dq, ddq = self.traj.evaluate(np.array([tau_new]))
            acc = ddq[0] * sigma_new**2 + dq[0] * (sigma_new - self.sigma) / self.period_s
            if np.all(np.abs(acc) <= a_lim / PLAN_LIMIT_FRACTION):
                break
        self.dsigma = (sigma_new - self.sigma) / self.period_s
        self.sigma = sigma_new
        self.tau = tau_new
        q, dq, ddq = self.traj.evaluate(np.array([tau_new]))
        done = tau_new >= self.traj.duration_s - 1e-12
        return ScaledSample(
            tau_s=tau_new,
            sigma=self.sigma,
            q=q[0],
            dq=dq[0] * self.sigma,
            ddq=ddq[0] * self.sigma**2 + dq[0] * self.dsigma,
            done=done,
        )
