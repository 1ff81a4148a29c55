"""The verifier: every trajectory is sampled and checked at 1.0 of the limits before it runs.

The planners aim at ``PLAN_LIMIT_FRACTION`` (0.99) of the limits; their outputs are not trusted
(toppra's spline parametrisation overshoots accelerations, ruckig's free version ignores the
position limits). A trajectory that fails here raises :class:`LimitViolationError`.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from skills.motion.errors import LimitViolationError, Violation
from skills.motion.kinematics import Kinematics
from skills.motion.robot import Limits
from skills.motion.trajectory import Trajectory

#: The verifier checks the limits themselves (not the planning fraction).
VERIFY_LIMIT_FRACTION = 1.0
#: Relative slack for floating-point noise only (1e-9 of the limit).
VERIFY_RELATIVE_TOLERANCE = 1e-9
#: Absolute slack on joint positions [rad] for floating-point noise only.
VERIFY_POSITION_TOLERANCE_RAD = 1e-9


@dataclass(frozen=True)
class VerificationReport:
    """What the verifier measured on a trajectory's samples.

    Attributes:
        duration_s: trajectory duration [s].
        samples: number of samples checked.
        peak_velocity_ratio: max over samples and joints of |dq| / v_max.
        peak_acceleration_ratio: max of |ddq| / a_max.
        peak_tool_speed_mps: max TCP speed [m/s].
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
    for name, arr, key in (("velocity", dq, "velocity"), ("acceleration", ddq, "acceleration")):
        ratio = np.abs(arr) / lim[key]
        peak = ratio.max(axis=0)
        for j in np.flatnonzero(peak > f):
            k = int(np.argmax(ratio[:, j]))
            violations.append(Violation(name, int(j), float(ts[k]), float(abs(arr[k, j])), float(lim[key][j])))
    speed = np.linalg.norm(kin.tcp_velocities(q, dq), axis=1)
    k = int(np.argmax(speed))
    if speed[k] > limits.tool_speed * f:
        violations.append(Violation("tool_speed", None, float(ts[k]), float(speed[k]), limits.tool_speed))
    return VerificationReport(
        duration_s=traj.duration_s,
        samples=int(ts.shape[0]),
        peak_velocity_ratio=float((np.abs(dq) / lim["velocity"]).max()),
        peak_acceleration_ratio=float((np.abs(ddq) / lim["acceleration"]).max()),
        peak_tool_speed_mps=float(speed[k]),
        min_position_margin_rad=float(margin.min()),
        violations=tuple(violations),
    )


def verify(traj: Trajectory, limits: Limits, kin: Kinematics) -> VerificationReport:
    """Check ``traj`` and raise :class:`LimitViolationError` if any sample exceeds a limit."""
    report = check(traj, limits, kin)
    if not report.ok:
        raise LimitViolationError(traj.planner, report.violations)
    return report
