"""A one-joint trajectory [m] of a robot point moving along a line from rest, for the monitor's
tests that drive such a point with the executor's own time scaler."""

from __future__ import annotations

import numpy as np

from skills.motion.trajectory import Trajectory


def straight(n: float, length: float, accel: float = 4.0) -> Trajectory:
    """A robot point moving along a line from rest, at ``accel`` [m/s^2] up to ``n`` [m/s],
    then at ``n``, over ``length`` [m]: a move of the cell starts at rest."""
    t_a = n / accel

    def evaluate(ts):
        ts = np.asarray(ts, dtype=float)
        ramp = ts < t_a
        s = np.where(ramp, 0.5 * accel * ts**2, 0.5 * accel * t_a**2 + n * (ts - t_a))
        v = np.where(ramp, accel * ts, n)
        return s[:, None], v[:, None], np.where(ramp, accel, 0.0)[:, None]

    return Trajectory.from_evaluator("ruckig", t_a + (length - 0.5 * accel * t_a**2) / n, evaluate, 0.0)
