"""A time-parameterised joint trajectory: a continuous evaluator plus its verification samples."""

from __future__ import annotations

import functools
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import NDArray

if TYPE_CHECKING:
    from skills.motion.line_speed import ToolLine
    from skills.motion.profile import JerkProfile

#: Sampling period of the verifier and of the simulation step [s] (500 Hz).
SAMPLE_PERIOD_S = 0.002

#: Evaluator: times (N,) [s] -> (q [rad], dq [rad/s], ddq [rad/s^2]) each (N, dof).
Evaluator = Callable[
    [NDArray[np.float64]],
    tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]],
]


def sample_times(duration_s: float, period_s: float = SAMPLE_PERIOD_S) -> NDArray[np.float64]:
    """Sample times 0, period, 2 period, ..., always ending exactly at ``duration_s`` [s]."""
    n = int(np.floor(duration_s / period_s + 1e-9))
    ts: NDArray[np.float64] = np.arange(n + 1, dtype=float) * period_s
    if duration_s - ts[-1] > 1e-9:
        ts = np.concatenate((ts, [duration_s]))
    return ts


class _RecentSamples:
    """An evaluator that remembers its last two single-time answers.

    The online time scaler asks for the same trajectory time up to three times per control
    period (the bounds at the current time, the candidate landing time, the command there):
    a repeated time is answered from memory with copies of the same arrays, bit for bit.
    """

    def __init__(self, evaluate: Evaluator) -> None:
        self._evaluate = evaluate
        self._recent: list[tuple[float, tuple[NDArray[np.float64], ...]]] = []

    def __call__(
        self, ts: NDArray[np.float64]
    ) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]:
        arr = np.asarray(ts, dtype=float)
        if arr.shape != (1,):
            return self._evaluate(arr)
        t = float(arr[0])
        for t_seen, out in self._recent:
            if t_seen == t:
                return out[0].copy(), out[1].copy(), out[2].copy()
        q, dq, ddq = self._evaluate(arr)
        self._recent = [(t, (q.copy(), dq.copy(), ddq.copy()))] + self._recent[:1]
        return q, dq, ddq


@dataclass(frozen=True)
class Trajectory:
    """A joint trajectory from one planner.

    Attributes:
        planner: ``"ruckig"`` or ``"toppra"``.
        duration_s: total duration [s].
        evaluate: continuous evaluator, times [s] -> (q, dq, ddq).
        planning_time_s: wall-clock time the planner took, for benchmarks only [s].
        position_extrema: exact per-joint (min, max) [rad] when the planner reports them.
        profile: the constant-jerk pieces (:class:`skills.motion.profile.JerkProfile`) when the
            planner is ruckig: the verifier then checks exact extrema instead of samples.
        tool_line: the straight joint line of a move from rest with its TCP velocity per unit
            path rate (:class:`skills.motion.line_speed.ToolLine`), from the planner: the
            verifier bounds the samples' TCP speed with it before evaluating them.

    The verification samples (``times``, ``q``, ``dq``, ``ddq``: every ``SAMPLE_PERIOD_S`` plus
    the end, read-only) are evaluated on first use.
    """

    planner: str
    duration_s: float
    evaluate: Evaluator = field(repr=False, compare=False)
    planning_time_s: float = 0.0
    position_extrema: tuple[tuple[float, float], ...] | None = None
    profile: JerkProfile | None = field(default=None, repr=False, compare=False)
    tool_line: ToolLine | None = field(default=None, repr=False, compare=False)

    @functools.cached_property
    def times(self) -> NDArray[np.float64]:
        """Verification sample times [s] (every ``SAMPLE_PERIOD_S``, plus the end)."""
        ts = sample_times(self.duration_s)
        ts.setflags(write=False)
        return ts

    @functools.cached_property
    def _samples(self) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]:
        q, dq, ddq = self.evaluate(self.times)
        for arr in (q, dq, ddq):
            arr.setflags(write=False)
        return q, dq, ddq

    @property
    def q(self) -> NDArray[np.float64]:
        """Sampled positions (N, dof) [rad]."""
        return self._samples[0]

    @property
    def dq(self) -> NDArray[np.float64]:
        """Sampled velocities (N, dof) [rad/s]."""
        return self._samples[1]

    @property
    def ddq(self) -> NDArray[np.float64]:
        """Sampled accelerations (N, dof) [rad/s^2]."""
        return self._samples[2]

    @property
    def q_start(self) -> NDArray[np.float64]:
        return np.array(self.q[0])

    @property
    def q_end(self) -> NDArray[np.float64]:
        return np.array(self.q[-1])

    @staticmethod
    def from_evaluator(
        planner: str,
        duration_s: float,
        evaluate: Evaluator,
        planning_time_s: float,
        position_extrema: tuple[tuple[float, float], ...] | None = None,
        profile: JerkProfile | None = None,
        tool_line: ToolLine | None = None,
    ) -> Trajectory:
        return Trajectory(planner, float(duration_s), _RecentSamples(evaluate), planning_time_s,
                          position_extrema, profile, tool_line)
