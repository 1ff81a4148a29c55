"""Point-to-point moves with ruckig under the TCP speed limit, verified.

ruckig plans a jerk-limited move at ``PLAN_LIMIT_FRACTION`` (0.99) of the joint limits; when its
TCP speed exceeds 0.99 of the tool limit, each joint's speed limit is lowered by one common
scale until it passes (:func:`_stretch`). A rest-to-rest move stays on the straight joint line,
so its TCP speed per unit of path rate is a property of the path, computed once per plan
(:class:`_ToolSpeedProbe`), and each candidate's peak is probed on the verifier's 2 ms grid
for the cost of evaluating one joint. Every result passes :func:`skills.motion.verify.verify`,
which bounds the samples' TCP speed with the same path velocities (the trajectory's
``tool_line``) before it evaluates them.

One speed cap for the whole move is set by the path's worst point, where toppra's optimum slows
only there (docs/performance.md). Moves in several ruckig pieces meeting in motion were tried:
ruckig leaves phase synchronisation when a piece starts or ends in motion (0.4 to 14 mrad off
the straight line), so they are not the same path, and are not made.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np
import ruckig
from numpy.typing import NDArray

from skills.motion.errors import InvalidInputError, PlanningError
from skills.motion.kinematics import Kinematics
from skills.motion.line_speed import ToolLine
from skills.motion.profile import JerkProfile
from skills.motion.robot import PLAN_LIMIT_FRACTION, Limits
from skills.motion.trajectory import Trajectory, sample_times
from skills.motion.validation import as_vector
from skills.motion.verify import verify

#: ruckig: at most this many duration stretches to bring the TCP speed under its limit.
TOOL_SPEED_ITERATIONS = 12
#: ruckig: the probe aims at this fraction of the planning TCP speed limit (it samples the
#: verifier's 2 ms grid, so no margin beyond the planning fraction is needed).
TOOL_SPEED_PROBE_MARGIN = 1.0
#: ruckig: a move off the straight joint line (a start in motion) is probed with the chain on
#: this coarser grid [s] instead, its peak counted this much higher so that the finer
#: verification passes.
TOOL_SPEED_PROBE_PERIOD_S = 0.008
TOOL_SPEED_COARSE_MARGIN = 0.995
#: ruckig: the stretch stops at a candidate this close under the target (relative).
TOOL_SPEED_SCALE_TOLERANCE = 1e-3
#: ruckig: points of the straight joint path on which the TCP speed per unit path rate is
#: computed once per plan, and how far [rad] a candidate may be off that line to use them.
TOOL_SPEED_PATH_POINTS = 257
TOOL_SPEED_PATH_TOLERANCE_RAD = 1e-9
#: ruckig: every this many probe samples all joints are checked on the straight line.
TOOL_SPEED_PATH_CHECK_STRIDE = 8
#: ruckig: floor of a stretched joint speed limit [rad/s] (ruckig needs > 0).
MIN_VELOCITY_LIMIT = 1e-3

_OK = (ruckig.Result.Working, ruckig.Result.Finished)


def _check_in_limits(field: str, q: NDArray[np.float64], limits: Limits) -> None:
    lo = np.array(limits.position_min)
    hi = np.array(limits.position_max)
    bad = np.flatnonzero((q < lo) | (q > hi))
    if bad.size:
        j = int(bad[0])
        raise InvalidInputError(f"{field}[{j}]", f"{q[j]:.6g} rad", f"within [{lo[j]:.6g}, {hi[j]:.6g}] rad")


def ruckig_input(q0: NDArray[np.float64], q1: NDArray[np.float64], limits: Limits,
                 v0: NDArray[np.float64] | None = None, a0: NDArray[np.float64] | None = None,
                 phase: bool = True) -> Any:  # noqa: ANN401 - ruckig's InputParameter
    """ruckig's input for a move from ``q0`` (at rest, or at ``v0`` / ``a0``) to rest at ``q1``
    within ``limits``' velocities, accelerations and jerks; phase-synchronised (every joint on
    the straight joint-space line from a rest start) unless ``phase`` is false."""
    inp = ruckig.InputParameter(limits.dof)
    inp.current_position = q0.tolist()
    if v0 is not None:
        inp.current_velocity = v0.tolist()
    if a0 is not None:
        inp.current_acceleration = a0.tolist()
    inp.target_position = q1.tolist()
    inp.max_velocity = list(limits.velocity)
    inp.max_acceleration = list(limits.acceleration)
    inp.max_jerk = list(limits.jerk)
    if phase:
        inp.synchronization = ruckig.Synchronization.Phase
    return inp


def plan_point_to_point(
    q_start: NDArray[np.float64] | tuple[float, ...],
    q_goal: NDArray[np.float64] | tuple[float, ...],
    limits: Limits,
    kin: Kinematics,
    dq_start: NDArray[np.float64] | tuple[float, ...] | None = None,
    ddq_start: NDArray[np.float64] | tuple[float, ...] | None = None,
) -> Trajectory:
    """Time-optimal jerk-limited move from a state to a goal at rest (ruckig), verified.

    The kinematic limits are planned at 0.99; if the TCP speed exceeds 0.99 of
    ``limits.tool_speed`` the joint speed caps are lowered by one common scale until it passes
    (see the module).

    Args:
        q_start: start positions [rad]; dq_start [rad/s] and ddq_start [rad/s^2] default to 0.
        q_goal: goal positions [rad], reached at rest.

    Raises:
        InvalidInputError: malformed input (field named) or a goal outside the position limits.
        PlanningError: ruckig found no trajectory.
        LimitViolationError: the sampled trajectory exceeds a limit (never returned).
    """
    n = limits.dof
    q0 = as_vector("q_start", q_start, n)
    q1 = as_vector("q_goal", q_goal, n)
    v0 = np.zeros(n) if dq_start is None else as_vector("dq_start", dq_start, n)
    a0 = np.zeros(n) if ddq_start is None else as_vector("ddq_start", ddq_start, n)
    _check_in_limits("q_start", q0, limits)
    _check_in_limits("q_goal", q1, limits)
    v_tool0 = float(np.linalg.norm(kin.tcp_velocity(q0, v0)))
    if v_tool0 > limits.tool_speed:
        raise InvalidInputError("dq_start", f"a TCP speed of {v_tool0:.3f} m/s", f"<= {limits.tool_speed} m/s")
    plan = limits.scaled(PLAN_LIMIT_FRACTION)
    t_wall = time.perf_counter()
    otg = ruckig.Ruckig(n)
    inp = ruckig_input(q0, q1, plan, v0, a0)
    probe = _ToolSpeedProbe(kin, q0, q1, v0, a0)
    target = plan.tool_speed * TOOL_SPEED_PROBE_MARGIN
    candidate = _candidate(otg, inp, n, probe)
    if candidate.peak > target:
        # each joint's speed limit: its own peak speed in the time-optimal move times c (with
        # phase synchronisation the TCP speed scales with the joint speeds and the
        # accelerations stay time-optimal under the reduced speeds)
        base = candidate.peak_dq

        def make(c: float) -> _Candidate:
            inp.max_velocity = np.maximum(base * c, MIN_VELOCITY_LIMIT).tolist()
            return _candidate(otg, inp, n, probe)

        candidate = _stretch(make, candidate, target)
    planning = time.perf_counter() - t_wall
    traj = Trajectory.from_evaluator(
        "ruckig", candidate.duration, candidate.profile, planning, candidate.extrema, candidate.profile,
        probe.line,
    )
    verify(traj, limits, kin)
    return traj


@dataclass(frozen=True)
class _Candidate:
    """One calculated ruckig move: its profile, duration, position extrema, probed TCP peak
    and joint peaks."""

    profile: JerkProfile
    duration: float
    extrema: tuple[tuple[float, float], ...]
    peak: float
    peak_dq: NDArray[np.float64]


class _ToolSpeedProbe:
    """The peak TCP speed of a candidate on the verifier's 2 ms grid.

    A move from rest to rest is phase-synchronised: q(t) = q0 + sigma(t) (q1 - q0), so its TCP
    speed is g(sigma) |dsigma/dt| with g(sigma) = |J(q0 + sigma d) d| a property of the path
    alone. g is computed once per plan with the vectorised chain on ``TOOL_SPEED_PATH_POINTS``
    points and interpolated; each candidate then costs only its own evaluation. A candidate off
    the straight line (a start in motion, or ruckig falling back from phase synchronisation)
    or past its ends is probed with the chain itself. Either way the verifier checks the result
    independently.
    """

    def __init__(self, kin: Kinematics, q0: NDArray[np.float64], q1: NDArray[np.float64],
                 v0: NDArray[np.float64], a0: NDArray[np.float64]) -> None:
        self.kin = kin
        self.q0 = q0
        self.delta = q1 - q0
        self.norm2 = float(self.delta @ self.delta)
        self.gain: NDArray[np.float64] | None = None
        #: the line and its velocities, for the verifier's bounds (None off a straight move)
        self.line: ToolLine | None = None
        if self.norm2 > 0.0 and not v0.any() and not a0.any():
            self.sigma = np.linspace(0.0, 1.0, TOOL_SPEED_PATH_POINTS)
            qs = q0 + self.sigma[:, None] * self.delta
            dqs = np.broadcast_to(self.delta, qs.shape)
            velocity = kin.tcp_velocities(qs, dqs)
            self.gain = np.linalg.norm(velocity, axis=1)
            self.line = ToolLine(q0, self.delta, self.sigma, velocity)
            self.lead = int(np.argmax(np.abs(self.delta)))

    def peak(self, profile: JerkProfile, duration: float) -> tuple[float, NDArray[np.float64]]:
        """(peak TCP speed [m/s], per-joint peak |dq| [rad/s]) of a candidate."""
        ts = sample_times(duration)
        if self.gain is not None:
            # sigma from the joint that moves most; the other joints checked on the line at
            # every TOOL_SPEED_PATH_CHECK_STRIDE-th sample
            qd, dqd = profile.joint(self.lead, ts)
            sigma = (qd - self.q0[self.lead]) / self.delta[self.lead]
            rate = dqd / self.delta[self.lead]
            few = slice(None, None, TOOL_SPEED_PATH_CHECK_STRIDE)
            qs, _, _ = profile(ts[few])
            off = np.abs(qs - self.q0 - sigma[few, None] * self.delta).max()
            tol = TOOL_SPEED_PATH_TOLERANCE_RAD
            inside = sigma.min() >= -tol and sigma.max() <= 1.0 + tol
            if off <= TOOL_SPEED_PATH_TOLERANCE_RAD and inside:
                speed = np.interp(sigma, self.sigma, self.gain) * np.abs(rate)
                return float(speed.max()), np.abs(self.delta) * float(np.abs(rate).max())
        qs, dqs, _ = profile(sample_times(duration, TOOL_SPEED_PROBE_PERIOD_S))
        peak_dq = np.abs(dqs).max(axis=0)
        speed = float(np.linalg.norm(self.kin.tcp_velocities(qs, dqs), axis=1).max())
        return speed / TOOL_SPEED_COARSE_MARGIN, peak_dq


def _candidate(otg: Any, inp: Any, n: int, probe: _ToolSpeedProbe) -> _Candidate:  # noqa: ANN401
    rtraj = ruckig.Trajectory(n)
    result = otg.calculate(inp, rtraj)
    if result not in _OK:
        raise PlanningError("ruckig", str(result))
    profile = JerkProfile(rtraj, n)
    peak, peak_dq = probe.peak(profile, profile.duration_s)
    extrema = tuple((float(e.min), float(e.max)) for e in rtraj.position_extrema)
    return _Candidate(profile, profile.duration_s, extrema, peak, peak_dq)


def _stretch(make: Callable[[float], _Candidate], fastest: _Candidate, target: float) -> _Candidate:
    """The fastest candidate found whose probed TCP peak is at most ``target``.

    ``make(c)`` is the candidate with every speed cap times c (``fastest`` is c = 1). The peak
    is nearly proportional to c: secant steps aim at ``1 - TOOL_SPEED_SCALE_TOLERANCE / 2`` of
    the target (the first in proportion, then through the last two candidates, kept inside the
    middle of the bracket once one candidate passed and one failed) and stop at the first
    candidate within ``TOOL_SPEED_SCALE_TOLERANCE`` under the target. Without a candidate under
    the target (after ``TOOL_SPEED_ITERATIONS``, or once a stretch no longer
    lowers the peak) the last is returned: the verifier, at 1.0 of the limits, decides.
    """
    aim = target * (1.0 - TOOL_SPEED_SCALE_TOLERANCE / 2.0)
    lo: tuple[float, _Candidate] | None = None
    hi = (1.0, fastest)
    last = (0.0, 0.0)  # the first secant is the proportional step
    c = aim / fastest.peak
    for _ in range(TOOL_SPEED_ITERATIONS):
        cand = make(c)
        if cand.peak <= target:
            if lo is None or c > lo[0]:
                lo = (c, cand)
            if cand.peak >= target * (1.0 - TOOL_SPEED_SCALE_TOLERANCE):
                break
        elif c < hi[0]:
            hi = (c, cand)
        slope = (last[1] - cand.peak) / (last[0] - c)
        stalled = last[0] > 0.0 and cand.peak >= last[1] * (1.0 - TOOL_SPEED_SCALE_TOLERANCE)
        if lo is None and (slope <= 0.0 or stalled):
            break  # slower joints no longer lower the peak (a start too fast at the tool)
        last = (c, cand.peak)
        c = c + (aim - cand.peak) / slope if slope > 0.0 else c / 2.0
        if lo is not None:  # kept inside the bracket's middle 80 %
            gap = hi[0] - lo[0]
            c = min(max(c, lo[0] + 0.1 * gap), hi[0] - 0.1 * gap)
        else:
            c = max(c, last[0] / 2.0)
    return hi[1] if lo is None else lo[1]


