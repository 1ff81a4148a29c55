"""Online re-timing of a verified trajectory: slow down, stop smoothly and resume.

A *speed scale* in [0, 1] (1 = as planned, 0 = stop) comes from the safety monitors every
control period. The executor does not leave the planned path: it advances the trajectory's own
time ``tau`` at a rate ``sigma = dtau/dt``. ruckig (one degree of freedom, velocity interface)
re-plans ``sigma`` every period towards the scale with bounded ``dsigma/dt`` and jerk, so slowing
down, stopping and resuming are smooth. On top, ``dsigma/dt`` is clamped each period so that the
joint accelerations ``q''(tau) sigma^2 + q'(tau) dsigma/dt`` stay within the limits (``sigma``
<= 1 keeps the velocities and the TCP speed at or below the verified ones).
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
#: How far ahead [s of trajectory time] :meth:`TimeScaler.planned_velocities` looks.
LOOKAHEAD_S = 0.3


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
    """

    def __init__(self, traj: Trajectory, limits: Limits, period_s: float, initial_scale: float = 1.0,
                 scale_jerk: float = SCALE_JERK_LIMIT) -> None:
        self.traj = traj
        self.period_s = period_s
        self.a_max = np.array(limits.acceleration) * PLAN_LIMIT_FRACTION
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

    def _dsigma_bounds(self, tau: float, sigma: float) -> tuple[float, float]:
        """Range of dsigma/dt keeping |q'' sigma^2 + q' dsigma| <= a_max at ``tau``."""
        q, dq, ddq = self.traj.evaluate(np.array([tau]))
        qp = dq[0]  # dq/dtau [rad/s] at sigma = 1
        qpp = ddq[0]
        lo, hi = -np.inf, np.inf
        base = qpp * sigma * sigma
        for j in range(qp.shape[0]):
            if abs(qp[j]) < 1e-9:
                continue
            a = (-self.a_max[j] - base[j]) / qp[j]
            b = (self.a_max[j] - base[j]) / qp[j]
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
        signs) at 9 instants over the next ``horizon_s`` of trajectory time, now first: (9, 6)
        (one row at the end of the trajectory).  A robot point's speed at scale 1 at each is
        ``|sum_j dq_j a_j x (p - o_j)|``: what a monitor bounds the point's speed with."""
        end = min(self.tau + horizon_s, self.traj.duration_s)
        taus = np.linspace(self.tau, end, 9) if end > self.tau else np.array([self.tau])
        _, dq, _ = self.traj.evaluate(taus)
        return np.asarray(dq, dtype=float)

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
        # the bounds where the period starts and where it will about land (tau moves by about
        # sigma P): a change of sigma within both rarely needs the halving below
        lo, hi = self._dsigma_bounds(self.tau, self.sigma)
        lo2, hi2 = self._dsigma_bounds(min(self.tau + self.sigma * self.period_s, self.traj.duration_s), self.sigma)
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
            if np.all(np.abs(acc) <= self.a_max / PLAN_LIMIT_FRACTION):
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
