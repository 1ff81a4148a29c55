"""A ruckig trajectory as per-joint cubic pieces: vectorised evaluation and exact extrema.

ruckig's jerk-limited profiles are piecewise cubic in position (constant jerk per piece). Over an
interval in which no joint changes piece, a joint's acceleration is linear (extrema at the
interval's ends) and its velocity quadratic (extrema at the ends or where the acceleration is
zero). :meth:`JerkProfile.intervals` gives those exact per-interval extrema; the verifier and the
planner's tool-speed probe bound the TCP speed with them (see :mod:`skills.motion.verify`).
"""

from __future__ import annotations

from bisect import bisect_right
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray


@dataclass(frozen=True)
class Intervals:
    """The profile cut where any joint changes piece, with exact extrema per interval.

    Attributes:
        start_s: (K,) interval starts [s]; end_s: (K,) interval ends [s].
        peak_velocity: (K, dof) max |dq| of each joint over each closed interval [rad/s].
        peak_velocity_time_s: (K, dof) a time where it is reached [s].
        peak_acceleration: (K, dof) max |ddq| over each closed interval [rad/s^2].
        peak_acceleration_time_s: (K, dof) a time where it is reached [s].
    """

    start_s: NDArray[np.float64]
    end_s: NDArray[np.float64]
    peak_velocity: NDArray[np.float64]
    peak_velocity_time_s: NDArray[np.float64]
    peak_acceleration: NDArray[np.float64]
    peak_acceleration_time_s: NDArray[np.float64]


class JerkProfile:
    """Per-joint constant-jerk pieces of a ruckig trajectory (brake pre-trajectory included).

    Args:
        traj: a calculated ``ruckig.Trajectory``.
        dof: its number of joints.
    """

    def __init__(self, traj: Any, dof: int) -> None:  # noqa: ANN401 - ruckig's pybind type
        # Every attribute of the pybind objects is a fresh copy: each is read once.
        profiles = traj.profiles[0]
        segments = []
        for d in range(dof):
            prof = profiles[d]
            segs: list[tuple[float, float, float, float, float]] = []  # t0, p0, v0, a0, j
            t0 = 0.0
            brake = prof.brake
            if brake.duration > 0.0:
                for t, p, v, a, j in zip(brake.t, brake.p, brake.v, brake.a, brake.j, strict=False):
                    if t > 0.0:
                        segs.append((t0, p, v, a, j))
                        t0 += t
            ts, ps, vs, accs, js = prof.t, prof.p, prof.v, prof.a, prof.j
            for k in range(7):
                if ts[k] > 0.0:
                    segs.append((t0, ps[k], vs[k], accs[k], js[k]))
                    t0 += ts[k]
            segs.append((t0, ps[7], vs[7], accs[7], 0.0))
            segments.append(segs)
        self.dof = dof
        self.duration_s = float(traj.duration)
        # All joints' segments in one (dof, longest, 5) table, each padded with its final
        # (hold) segment, so one evaluation serves every joint with the same arithmetic per element.
        counts = [len(segs) for segs in segments]
        longest = max(counts)
        self.counts = np.array(counts)
        # padding is never searched into (its start is infinite)
        table = np.array([segs + [(np.inf, *segs[-1][1:])] * (longest - len(segs)) for segs in segments], dtype=float)
        self.table = table
        self._joints = np.arange(dof)[None, :]
        self._last = self.counts[None, :] - 1
        #: Per joint, its pieces' start times (an array, and plain floats) and rows as plain floats.
        self._start_arrays = [table[d, :count, 0].copy() for d, count in enumerate(counts)]
        self._starts = [[row[0] for row in segs] for segs in segments]
        self._rows = segments
        # Per quantity (start, p0, v0, a0, j and a0 / 2: the same division as per sample, done
        # once) one row over every joint's pieces, joint d's at d * longest + piece.
        terms = np.concatenate((table, table[:, :, 3:4] / 2.0), axis=2)
        self._columns = np.ascontiguousarray(terms.reshape(dof * longest, 6).T)
        self._offsets = np.arange(dof)[None, :] * longest
        self._intervals: Intervals | None = None

    def _pieces(self, ts: NDArray[np.float64]) -> NDArray[np.intp]:
        """(N, dof) index of each joint's piece at times ``ts``."""
        idx = np.array([starts.searchsorted(ts, side="right") for starts in self._start_arrays]).T - 1
        clipped: NDArray[np.intp] = np.maximum(idx, 0)  # searchsorted gives at most the count
        return clipped

    def __call__(self, ts: NDArray[np.float64]) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]:
        """(q, dq, ddq), each (N, dof), at times ``ts`` (N,) [s]; the final state held after the end."""
        ts = np.asarray(ts, dtype=float)
        if ts.shape == (1,):
            return self._at(float(ts[0]))
        idx = self._pieces(ts)
        start, p0, v0, a0, j, half_a0 = self._columns[:, idx + self._offsets]  # each (N, dof)
        t = ts[:, None] - start
        t[idx == self._last] = 0.0  # hold the final state after the end
        tj = t * j
        q = p0 + t * (v0 + t * (half_a0 + tj / 6.0))
        dq = v0 + t * (a0 + tj / 2.0)
        ddq = a0 + tj
        return q, dq, ddq

    def joint(self, d: int, ts: NDArray[np.float64]) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """(q, dq), each (N,), of joint ``d`` alone at times ``ts`` (N,) [s]: the same pieces and
        arithmetic as :meth:`__call__` for that joint (the planner's probe of a straight move)."""
        k = np.maximum(self._start_arrays[d].searchsorted(ts, side="right") - 1, 0)
        start, p0, v0, a0, j, half_a0 = self._columns[:, k + d * self.table.shape[1]]
        t = ts - start
        t[k == self.counts[d] - 1] = 0.0
        tj = t * j
        return p0 + t * (v0 + t * (half_a0 + tj / 6.0)), v0 + t * (a0 + tj / 2.0)

    def _at(self, time_s: float) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]:
        """``self(np.array([time_s]))`` joint by joint on plain floats (the executor asks for one
        time a control period): the same pieces (``bisect_right`` is ``searchsorted(side=
        "right")``) and the same operations in the same order, so the same numbers bit for bit."""
        q, dq, ddq = np.empty((1, self.dof)), np.empty((1, self.dof)), np.empty((1, self.dof))
        for d in range(self.dof):
            starts = self._starts[d]
            last = len(starts) - 1
            k = min(max(bisect_right(starts, time_s) - 1, 0), last)
            t0, p0, v0, a0, j = self._rows[d][k]
            t = 0.0 if k == last else time_s - t0
            q[0, d] = p0 + t * (v0 + t * (a0 / 2.0 + t * j / 6.0))
            dq[0, d] = v0 + t * (a0 + t * j / 2.0)
            ddq[0, d] = a0 + t * j
        return q, dq, ddq

    def intervals(self) -> Intervals:
        """The exact per-interval extrema of |dq| and |ddq| (computed once)."""
        if self._intervals is not None:
            return self._intervals
        starts = self.table[:, :, 0]
        cuts = np.unique(np.concatenate([[0.0, self.duration_s], starts[np.isfinite(starts)]]))
        cuts = cuts[(cuts >= 0.0) & (cuts <= self.duration_s)]
        if cuts.shape[0] < 2:
            cuts = np.array([0.0, max(self.duration_s, 0.0)])
        lo, hi = cuts[:-1], cuts[1:]
        idx = self._pieces((lo + hi) / 2.0)  # (K, dof): the piece each joint is in
        s = self.table[self._joints, idx]  # (K, dof, 5)
        final = idx == self.counts[None, :] - 1
        t0 = s[:, :, 0]
        v0, a0, j = s[:, :, 2], s[:, :, 3], s[:, :, 4]
        # Local times of the interval's ends and of the velocity's stationary point (a = 0).
        t_lo = np.where(final, 0.0, lo[:, None] - t0)
        t_hi = np.where(final, 0.0, hi[:, None] - t0)
        with np.errstate(divide="ignore", invalid="ignore"):
            t_st = np.where(j != 0.0, -a0 / j, t_lo)
        t_st = np.where((t_st > t_lo) & (t_st < t_hi), t_st, t_lo)
        cand = np.stack([t_lo, t_hi, t_st])  # (3, K, dof)
        vel = np.abs(v0 + cand * (a0 + cand * j / 2.0))
        acc = np.abs(a0 + cand[:2] * j)
        kv = vel.argmax(axis=0)
        ka = acc.argmax(axis=0)
        rows, cols = np.indices(kv.shape)
        self._intervals = Intervals(
            start_s=lo, end_s=hi,
            peak_velocity=vel[kv, rows, cols],
            peak_velocity_time_s=np.where(final, lo[:, None], cand[kv, rows, cols] + t0),
            peak_acceleration=acc[ka, rows, cols],
            peak_acceleration_time_s=np.where(final, lo[:, None], cand[ka, rows, cols] + t0),
        )
        return self._intervals
