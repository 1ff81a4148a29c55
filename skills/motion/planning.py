"""Trajectory planning: ruckig for point-to-point moves, toppra for multi-waypoint joint paths.

Both plan at ``PLAN_LIMIT_FRACTION`` (0.99) of the limits, respect the TCP speed limit and
return only trajectories that :func:`skills.motion.verify.verify` accepted at 1.0.
"""

from __future__ import annotations

import functools
import time
from bisect import bisect_right
from typing import TYPE_CHECKING, Any

import numpy as np
import ruckig
from numpy.typing import NDArray

from skills.motion.errors import LimitViolationError, PlanningError
from skills.motion.kinematics import Kinematics
from skills.motion.point_to_point import (  # noqa: F401 - the ruckig planner's old import path
    _OK,
    MIN_VELOCITY_LIMIT,
    TOOL_SPEED_ITERATIONS,
    TOOL_SPEED_PROBE_MARGIN,
    _check_in_limits,
    plan_point_to_point,
    ruckig_input,
)
from skills.motion.ppoly import PointPolynomial
from skills.motion.robot import PLAN_LIMIT_FRACTION, Limits
from skills.motion.trajectory import Trajectory
from skills.motion.validation import as_matrix, as_vector
from skills.motion.verify import verify

if TYPE_CHECKING:
    import toppra

#: toppra: grid points per unit of normalised path length, and the minimum.
TOPPRA_GRIDPOINTS = 200
#: toppra plans at 0.99 of the limits; when its sampled result still fails verification at
#: 1.0 (its grid-point constraints can be exceeded between grid points) it re-plans lower.
TOPPRA_FRACTIONS = (PLAN_LIMIT_FRACTION, 0.95, 0.90)
#: Waypoints closer than this in every joint are merged [rad].
WAYPOINT_MERGE_RAD = 1e-6

def time_optimal_duration(
    q_start: NDArray[np.float64] | tuple[float, ...],
    q_goal: NDArray[np.float64] | tuple[float, ...],
    limits: Limits,
) -> float:
    """ruckig's time-optimal duration [s] between two rest states at 1.0 of the joint limits,
    ignoring the tool speed: the lower bound for benchmarks."""
    n = limits.dof
    otg = ruckig.Ruckig(n)
    inp = ruckig_input(as_vector("q_start", q_start, n), as_vector("q_goal", q_goal, n), limits, phase=False)
    rtraj = ruckig.Trajectory(n)
    if otg.calculate(inp, rtraj) not in _OK:
        raise PlanningError("ruckig", "no time-optimal trajectory")
    return float(rtraj.duration)


# --------------------------------------------------------------------------- toppra
@functools.cache
def _toppra() -> Any:  # noqa: ANN401
    """toppra, imported on the first path to plan (it imports scipy and matplotlib: about 1 s)."""
    import toppra
    import toppra.algorithm
    import toppra.constraint

    return toppra


@functools.cache
def _tool_speed_constraint_class() -> type:
    toppra = _toppra()

    class ToolSpeedConstraint(toppra.constraint.LinearConstraint):  # type: ignore[misc,name-defined]
        """toppra constraint |J(q(s)) q'(s)| * sdot <= v_max: a bound on sdot^2 per grid point."""

        def __init__(self, kin: Kinematics, tool_speed_mps: float) -> None:
            super().__init__()
            self.kin = kin
            self.dof = kin.dof
            self.tool_speed_mps = tool_speed_mps
            self._format_string = f"    Tool speed limit: {tool_speed_mps} m/s\n"

        def compute_constraint_params(self, path, gridpoints):  # noqa: ANN001, ANN202
            qs = path(gridpoints)
            dqs = path(gridpoints, 1)
            per_sdot = np.linalg.norm(self.kin.tcp_velocities(qs, dqs), axis=1)
            ub = (self.tool_speed_mps / np.maximum(per_sdot, 1e-12)) ** 2
            xbound = np.column_stack([np.zeros_like(ub), np.minimum(ub, 1e12)])
            return None, None, None, None, None, None, xbound

    return ToolSpeedConstraint


def tool_speed_constraint(kin: Kinematics, tool_speed_mps: float) -> Any:  # noqa: ANN401
    """A toppra constraint |J(q(s)) q'(s)| * sdot <= v_max [m/s] (a bound on sdot^2 per grid point)."""
    return _tool_speed_constraint_class()(kin, tool_speed_mps)


def plan_path(
    waypoints: NDArray[np.float64] | list[tuple[float, ...]],
    limits: Limits,
    kin: Kinematics,
    gridpoints: int = TOPPRA_GRIDPOINTS,
) -> Trajectory:
    """Time-parameterise a joint path through ``waypoints`` (rest to rest) with toppra, verified.

    The geometric path is a clamped cubic spline through the waypoints, parameterised by
    cumulative joint-space distance; toppra uses the constant-acceleration parametrisation,
    joint velocity and acceleration limits and the TCP speed limit, all at 0.99 (then 0.95 and
    0.90 if the sampled result fails verification at 1.0).

    Args:
        waypoints: (n >= 2, dof) joint positions [rad].

    Raises:
        InvalidInputError: malformed waypoints (index named) or outside the position limits.
        PlanningError: toppra returned no trajectory.
        LimitViolationError: the sampled trajectory exceeds a limit (never returned).
    """
    wp = as_matrix("waypoints", waypoints, limits.dof, min_rows=2)
    for i, q in enumerate(wp):
        _check_in_limits(f"waypoints[{i}]", q, limits)
    keep = [0] + [i for i in range(1, len(wp)) if np.abs(wp[i] - wp[i - 1]).max() > WAYPOINT_MERGE_RAD]
    wp = wp[keep]
    t_wall = time.perf_counter()
    if len(wp) < 2:
        q = wp[0]

        def hold(ts: NDArray[np.float64]) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]:
            n = np.asarray(ts).shape[0]
            return np.tile(q, (n, 1)), np.zeros((n, len(q))), np.zeros((n, len(q)))

        return Trajectory.from_evaluator("toppra", 0.0, hold, time.perf_counter() - t_wall)
    seg = np.linalg.norm(np.diff(wp, axis=0), axis=1)
    ss = np.concatenate([[0.0], np.cumsum(seg)])
    ss /= ss[-1]
    toppra = _toppra()
    path = toppra.SplineInterpolator(ss, wp, bc_type="clamped")
    error: LimitViolationError | None = None
    for fraction in TOPPRA_FRACTIONS:
        traj = _toppra_once(path, wp[-1], limits.scaled(fraction), kin, gridpoints, t_wall)
        try:
            verify(traj, limits, kin)
        except LimitViolationError as exc:
            error = exc
            continue
        return traj
    assert error is not None
    raise error


def _toppra_once(
    path: toppra.SplineInterpolator,
    q_end: NDArray[np.float64],
    plan: Limits,
    kin: Kinematics,
    gridpoints: int,
    t_wall: float,
) -> Trajectory:
    toppra = _toppra()
    constraints = [
        toppra.constraint.JointVelocityConstraint(np.array(plan.velocity)),
        toppra.constraint.JointAccelerationConstraint(np.array(plan.acceleration)),
        tool_speed_constraint(kin, plan.tool_speed),
    ]
    algo = toppra.algorithm.TOPPRA(
        constraints, path, gridpoints=np.linspace(0.0, 1.0, gridpoints + 1),
        parametrizer="ParametrizeConstAccel",
    )
    jnt = algo.compute_trajectory(0.0, 0.0)
    if jnt is None:
        raise PlanningError("toppra", "the path is not time-parameterisable under the limits")
    duration = float(jnt.duration)
    spline = jnt._path
    # The path and its derivatives at one point, with scipy's arithmetic on plain floats (the
    # online time scaler asks for one time at a time, every control period).
    at_point = [PointPolynomial(pp) for pp in (spline.cspl, spline.cspld, spline.cspldd)] \
        if isinstance(spline, toppra.SplineInterpolator) and len(spline.ss_waypoints) > 1 \
        and spline.cspl.c.ndim == 3 else None
    grid = jnt._ts.tolist()

    def evaluate(ts: NDArray[np.float64]) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]:
        # jnt(t), jnt(t, 1) and jnt(t, 2) with the same arithmetic, but the time
        # parametrisation evaluated once and the path's first derivative once (not 3 and 2 times).
        t = np.clip(np.asarray(ts, dtype=float), 0.0, duration)
        if at_point is not None and t.shape == (1,):
            return _one_time(at_point, jnt, grid, t[0], bool(np.asarray(ts)[0] >= duration), q_end)
        ss, vs, us = jnt._eval_params(t)
        d1 = spline(ss, 1)
        q = np.atleast_2d(spline(ss))
        dq = np.atleast_2d(np.multiply(d1, vs[:, np.newaxis]))
        ddq = np.atleast_2d(np.multiply(spline(ss, 2), vs[:, np.newaxis] ** 2) + np.multiply(d1, us[:, np.newaxis]))
        after = np.asarray(ts) >= duration
        if after.any():
            q[after] = q_end
            dq[after] = 0.0
            ddq[after] = 0.0
        return q, dq, ddq

    return Trajectory.from_evaluator("toppra", duration, evaluate, time.perf_counter() - t_wall)


def _one_time(at_point: list[PointPolynomial], jnt: Any, grid: list[float], t: np.float64,  # noqa: ANN401
              after: bool, q_end: NDArray[np.float64],
              ) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]:
    """The toppra evaluator's answer at one time ``t`` (clipped to the duration): toppra's
    parametrisation (``ParametrizeConstAccel._eval_params``, its numpy scalar arithmetic, the
    grid interval by ``bisect_right`` as its ``searchsorted(side="right")``) and the products
    element by element."""
    if after:
        return q_end[None, :].copy(), np.zeros((1, q_end.shape[0])), np.zeros((1, q_end.shape[0]))
    idx = bisect_right(grid, float(t)) - 1
    if idx == len(jnt._us):
        idx -= 1
    dt = t - jnt._ts[idx]
    u = jnt._us[idx]
    v = jnt._velocities[idx] + dt * jnt._us[idx]
    s = jnt._ss[idx] + dt * jnt._velocities[idx] + 0.5 * dt ** 2 * jnt._us[idx]
    uf, vf = float(u), float(v)
    v2 = vf * vf  # numpy's square of the velocity column (x * x), as the vectorised form
    path, d1, d2 = (pp(float(s)) for pp in at_point)
    return (np.array([path]), np.array([[a * vf for a in d1]]),
            np.array([[b * v2 + a * uf for a, b in zip(d1, d2, strict=True)]]))
