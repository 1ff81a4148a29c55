"""The verifier: every trajectory is checked at 1.0 of the limits before it runs.

The planners aim at ``PLAN_LIMIT_FRACTION`` (0.99) of the limits; their outputs are not trusted
(toppra's spline parametrisation overshoots accelerations, ruckig's free version ignores the
position limits). A trajectory that fails here raises :class:`LimitViolationError`.

:func:`check` measures a trajectory on its samples (every 2 ms); :func:`verify` uses it, with
the TCP speed of a straight move from rest bounded first (:mod:`skills.motion.line_speed`).
:func:`check_profile` checks a ruckig trajectory that carries its constant-jerk pieces exactly
instead: its position extrema (ruckig's own), the exact peak joint speed and acceleration of
every interval between piece changes, and the TCP speed by the bound sum_i lever_i max |dq_i|
per interval (:meth:`Kinematics.tool_levers`); only inside intervals where that bound exceeds
the limit are the 2 ms samples evaluated, as :func:`check` takes them. A sample that
:func:`check` rejects is rejected there too; a joint speed or acceleration over its limit between
samples is rejected there only. It is the tests' stricter check of the planner, not the
planner's: the bound is 3 to 5 times the true peak on capped moves, so most samples are still
evaluated, and it measured slower than :func:`check` (1.2 against 0.8 ms a move, sampling
included; docs/performance.md).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from skills.motion.errors import LimitViolationError, Violation
from skills.motion.kinematics import Kinematics
from skills.motion.line_speed import ToolLine, line_speed_bounds
from skills.motion.profile import JerkProfile
from skills.motion.robot import Limits
from skills.motion.trajectory import Trajectory

#: The verifier checks the limits themselves (not the planning fraction).
VERIFY_LIMIT_FRACTION = 1.0
#: Relative slack for floating-point noise only (1e-9 of the limit).
VERIFY_RELATIVE_TOLERANCE = 1e-9
#: Absolute slack on joint positions [rad] for floating-point noise only.
VERIFY_POSITION_TOLERANCE_RAD = 1e-9
#: Relative margin on the TCP-speed bound for its own floating-point rounding.
BOUND_ROUNDING = 1e-12


@dataclass(frozen=True)
class VerificationReport:
    """What the verifier measured on a trajectory's samples.

    Attributes:
        duration_s: trajectory duration [s].
        samples: number of samples checked.
        peak_velocity_ratio: max over samples and joints of |dq| / v_max.
        peak_acceleration_ratio: max of |ddq| / a_max.
        peak_tool_speed_mps: max TCP speed over the samples [m/s] (from :func:`check_profile`:
            over the samples it evaluated, or the largest bound when the bounds decided
            everywhere; from :func:`verify` on a move with its straight line: the largest
            line bound when those decided every sample; see module).
        min_position_margin_rad: smallest distance of a sample to a position limit [rad].
        violations: the worst violation per quantity and joint (empty when accepted).
    """

    duration_s: float
    samples: int
    peak_velocity_ratio: float
    peak_acceleration_ratio: float
    peak_tool_speed_mps: float
    min_position_margin_rad: float
    violations: tuple[Violation, ...]

    @property
    def ok(self) -> bool:
        return not self.violations


def check(traj: Trajectory, limits: Limits, kin: Kinematics) -> VerificationReport:
    """Measure ``traj`` against ``limits`` (at ``VERIFY_LIMIT_FRACTION``) without raising."""
    return _measure(traj, limits, kin, None)


def _measure(traj: Trajectory, limits: Limits, kin: Kinematics, line: ToolLine | None) -> VerificationReport:
    """:func:`check`; with a ``line``, the samples' TCP speed is not evaluated when its bounds
    (:func:`skills.motion.line_speed.line_speed_bounds`) are all within the limit (the report's
    peak TCP speed is then the largest bound)."""
    lim = limits.arrays()
    f = VERIFY_LIMIT_FRACTION * (1.0 + VERIFY_RELATIVE_TOLERANCE)
    ts, q, dq, ddq = traj.times, traj.q, traj.dq, traj.ddq
    violations: list[Violation] = []

    q_lo = q.min(axis=0)
    q_hi = q.max(axis=0)
    if traj.position_extrema is not None:
        ext = np.array(traj.position_extrema)
        q_lo = np.minimum(q_lo, ext[:, 0])
        q_hi = np.maximum(q_hi, ext[:, 1])
    margin = np.minimum(q_lo - lim["position_min"], lim["position_max"] - q_hi)
    for j in np.flatnonzero(margin < -VERIFY_POSITION_TOLERANCE_RAD):
        low = q_lo[j] < lim["position_min"][j]
        k = int(np.argmin(q[:, j]) if low else np.argmax(q[:, j]))
        violations.append(
            Violation(
                "position", int(j), float(ts[k]),
                float(q_lo[j] if low else q_hi[j]),
                float(lim["position_min"][j] if low else lim["position_max"][j]),
            )
        )
    peaks = {}
    for name, arr, key in (("velocity", dq, "velocity"), ("acceleration", ddq, "acceleration")):
        ratio = np.abs(arr) / lim[key]
        peak = ratio.max(axis=0)
        peaks[name] = float(peak.max())
        for j in np.flatnonzero(peak > f):
            k = int(np.argmax(ratio[:, j]))
            violations.append(Violation(name, int(j), float(ts[k]), float(abs(arr[k, j])), float(lim[key][j])))
    bounds = None if line is None else line_speed_bounds(line, q, dq, kin)
    if bounds is not None and float(bounds.max()) <= limits.tool_speed * f:
        peak_tool = float(bounds.max())
    else:
        speed = np.linalg.norm(kin.tcp_velocities(q, dq), axis=1)
        k = int(np.argmax(speed))
        peak_tool = float(speed[k])
        if speed[k] > limits.tool_speed * f:
            violations.append(Violation("tool_speed", None, float(ts[k]), float(speed[k]), limits.tool_speed))
    return VerificationReport(
        duration_s=traj.duration_s,
        samples=int(ts.shape[0]),
        peak_velocity_ratio=peaks["velocity"],
        peak_acceleration_ratio=peaks["acceleration"],
        peak_tool_speed_mps=peak_tool,
        min_position_margin_rad=float(margin.min()),
        violations=tuple(violations),
    )


def tool_speed_bounds(profile: JerkProfile, kin: Kinematics) -> NDArray[np.float64]:
    """Per interval of ``profile`` an upper bound of the TCP speed over it [m/s]:
    sum_i lever_i max |dq_i| with the exact per-interval joint-speed peaks (see module)."""
    levers = kin.tool_levers()
    bounds: NDArray[np.float64] = (profile.intervals().peak_velocity @ levers) * (1.0 + BOUND_ROUNDING)
    return bounds


def check_profile(traj: Trajectory, limits: Limits, kin: Kinematics) -> VerificationReport:
    """Check a ruckig ``traj`` with its constant-jerk pieces (see module) without raising."""
    profile = traj.profile
    if profile is None or traj.position_extrema is None:
        raise ValueError("check_profile needs a trajectory with its profile and position extrema")
    lim = limits.arrays()
    f = VERIFY_LIMIT_FRACTION * (1.0 + VERIFY_RELATIVE_TOLERANCE)
    violations: list[Violation] = []
    ext = np.array(traj.position_extrema)
    q_lo, q_hi = ext[:, 0], ext[:, 1]
    margin = np.minimum(q_lo - lim["position_min"], lim["position_max"] - q_hi)
    for j in np.flatnonzero(margin < -VERIFY_POSITION_TOLERANCE_RAD):
        low = q_lo[j] < lim["position_min"][j]
        k = int(np.argmin(traj.q[:, j]) if low else np.argmax(traj.q[:, j]))
        violations.append(
            Violation(
                "position", int(j), float(traj.times[k]),
                float(q_lo[j] if low else q_hi[j]),
                float(lim["position_min"][j] if low else lim["position_max"][j]),
            )
        )
    iv = profile.intervals()
    peaks = {}
    for name, arr, at in (("velocity", iv.peak_velocity, iv.peak_velocity_time_s),
                          ("acceleration", iv.peak_acceleration, iv.peak_acceleration_time_s)):
        ratio = arr / lim[name]
        peaks[name] = float(ratio.max())
        for j in np.flatnonzero(ratio.max(axis=0) > f):
            k = int(np.argmax(ratio[:, j]))
            violations.append(Violation(name, int(j), float(at[k, j]), float(arr[k, j]), float(lim[name][j])))
    # TCP speed: the 2 ms samples (as check() takes them) inside the intervals whose bound
    # exceeds the limit; elsewhere the bound decides.
    limit = limits.tool_speed * f
    bounds = tool_speed_bounds(profile, kin)
    open_ = np.flatnonzero(bounds > limit)
    peak_tool = float(bounds.max()) if open_.size == 0 else 0.0
    samples = 0
    if open_.size:
        ts = np.asarray(traj.times)
        inside = np.zeros(ts.shape[0], dtype=bool)
        for m in open_:
            inside |= (ts >= iv.start_s[m]) & (ts <= iv.end_s[m])
        ts = ts[inside]
        samples = int(ts.shape[0])
        if samples:
            q, dq, _ = profile(ts)
            speed = np.linalg.norm(kin.tcp_velocities(q, dq), axis=1)
            k = int(np.argmax(speed))
            peak_tool = float(speed[k])
            if speed[k] > limit:
                violations.append(Violation("tool_speed", None, float(ts[k]), float(speed[k]), limits.tool_speed))
    return VerificationReport(
        duration_s=traj.duration_s,
        samples=samples,
        peak_velocity_ratio=peaks["velocity"],
        peak_acceleration_ratio=peaks["acceleration"],
        peak_tool_speed_mps=peak_tool,
        min_position_margin_rad=float(margin.min()),
        violations=tuple(violations),
    )


def verify(traj: Trajectory, limits: Limits, kin: Kinematics) -> VerificationReport:
    """Check ``traj`` on its samples (:func:`check`) and raise :class:`LimitViolationError` if
    any sample exceeds a limit.

    A trajectory that carries its straight joint line (``traj.tool_line``, a ruckig move from
    rest) has its samples' TCP speed bounded first: when every bound is within the limit the
    chain is not evaluated on them (they are then provably within it), otherwise every sample
    is evaluated as :func:`check` does, so the same trajectories pass and fail. The report's
    peak TCP speed is then the largest bound (at most 0.1 % above the sampled peak on the
    planner's moves, docs/performance.md).
    """
    report = _measure(traj, limits, kin, traj.tool_line)
    if not report.ok:
        raise LimitViolationError(traj.planner, report.violations)
    return report
