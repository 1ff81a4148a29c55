"""Upper bounds of the TCP speed on the samples of a move near a straight joint line.

A rest-to-rest ruckig move is phase-synchronised: q(t) = q0 + sigma(t) d with d = q1 - q0, so
its TCP velocity is dsigma/dt w(sigma), with w(sigma) = J(q0 + sigma d) d a property of the path.
The planner computes w once per plan with the vectorised chain on a grid of sigma
(:class:`ToolLine`); :func:`line_speed_bounds` bounds the TCP speed of every sample from it,
rigorously, for any sample (on the line or not):

* a sample (q, dq) is written q = l + e, dq = rho d + eps with l = q0 + s d the line's point at
  the lead joint's path parameter s (clipped to [0, 1]) and rho its path rate, so that
  v = J(q) dq = rho w(s) + rho (J(q) - J(l)) d + J(q) eps;
* |w(s) - lerp(s)| <= h^2 / 8 sup |w''| between grid points h apart (linear interpolation),
  with sup |w''| <= sum_ijk |d_i d_j d_k| reach_max(i,j,k);
* |(J(q) - J(l)) d| <= sum_ij |d_i| |e_j| reach_max(i,j) and |J(q) eps| <= sum_i lever_i |eps_i|;

every partial derivative of the TCP position being a nested cross product of unit axes around
p_tcp - o_k, at most ``Kinematics.tool_reaches()[k]`` long (k the largest joint index). A
fixed slack (:data:`LINE_BOUND_SLACK_MPS`) covers the floating-point rounding of it all.

The verifier (:func:`skills.motion.verify.verify`) skips the chain on a trajectory's samples
when every bound is within the limit, and evaluates all samples as before otherwise, so it
accepts and rejects exactly the trajectories it did.
"""

from __future__ import annotations

import weakref
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from skills.motion.kinematics import Kinematics

#: Absolute slack [m/s] on every bound for the floating-point rounding of the grid, the
#: interpolation and the sums (they are of the order of 1e-15 m/s).
LINE_BOUND_SLACK_MPS = 1e-9
#: The grid's velocities are spot-checked with pinocchio at a few points to this tolerance
#: [m/s] before the bounds trust them (they are the chain's: the two agree within 1e-15).
GRID_CHECK_TOLERANCE_MPS = 1e-9


@dataclass(frozen=True)
class ToolLine:
    """The straight joint path q0 + sigma delta and its TCP velocity per unit path rate.

    Attributes:
        q0: (dof,) the line's start [rad]; delta: (dof,) q1 - q0 [rad] (not zero).
        sigma: (M,) increasing grid of the path parameter from 0 to 1.
        velocity: (M, 3) w(sigma) = J(q0 + sigma delta) delta [m/s per unit path rate].
    """

    q0: NDArray[np.float64]
    delta: NDArray[np.float64]
    sigma: NDArray[np.float64]
    velocity: NDArray[np.float64]


def _grid_is_the_kinematics(line: ToolLine, kin: Kinematics) -> bool:
    """The grid's velocities at its ends and its fastest point, computed again (pinocchio)."""
    m = line.sigma.shape[0]
    fastest = int(np.argmax(np.einsum("ij,ij->i", line.velocity, line.velocity)))
    for g in {0, m - 1, fastest}:
        v = kin.tcp_velocity(line.q0 + line.sigma[g] * line.delta, line.delta)
        if not (np.abs(v - line.velocity[g]) <= GRID_CHECK_TOLERANCE_MPS).all():
            return False
    return True


def _reach_tables(kin: Kinematics) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """reach_max(i, j) (dof, dof) and reach_max(i, j, k) (dof, dof, dof), once per model."""
    cached = _REACH_TABLES.get(kin)
    if cached is None:
        reach = kin.tool_reaches()
        idx = np.arange(reach.shape[0])
        two = reach[np.maximum(idx[:, None], idx[None, :])]
        three = reach[np.maximum(np.maximum(idx[:, None, None], idx[None, :, None]), idx[None, None, :])]
        cached = _REACH_TABLES[kin] = (two, three)
    return cached


#: Per model, while it lives (a model that is dropped takes its tables with it).
_REACH_TABLES: weakref.WeakKeyDictionary[Kinematics, tuple[NDArray[np.float64], NDArray[np.float64]]] = (
    weakref.WeakKeyDictionary())


def line_speed_bounds(line: ToolLine, q: NDArray[np.float64], dq: NDArray[np.float64],
                      kin: Kinematics) -> NDArray[np.float64]:
    """(N,) upper bounds [m/s] of |v_tcp| at the samples ``q``, ``dq`` (N, dof); infinite
    everywhere if the line's grid does not agree with ``kin`` or the axes are not unit vectors."""
    n = q.shape[0]
    d = line.delta
    sigma = line.sigma
    if (sigma.shape[0] < 2 or not kin.unit_axes() or not np.all(np.diff(sigma) > 0.0)
            or not np.any(d) or not _grid_is_the_kinematics(line, kin)):
        return np.full(n, np.inf)
    reach2, reach3 = _reach_tables(kin)
    ad = np.abs(d)
    w2 = float(reach3 @ ad @ ad @ ad)  # sup |w''| <= sum_ijk |d_i d_j d_k| reach_max(i, j, k)
    spacing = float(np.diff(sigma).max())
    lead = int(np.argmax(ad))
    s = np.clip((q[:, lead] - line.q0[lead]) / d[lead], 0.0, 1.0)
    rho = dq[:, lead] / d[lead]
    e = np.abs(q - (line.q0 + s[:, None] * d))
    eps = np.abs(dq - rho[:, None] * d)
    w = line.velocity
    lx, ly, lz = (np.interp(s, sigma, w[:, c]) for c in range(3))  # linear between grid points
    gain = np.sqrt(lx * lx + ly * ly + lz * lz) + spacing * spacing / 8.0 * w2 + e @ (ad @ reach2)
    bounds: NDArray[np.float64] = np.abs(rho) * gain + eps @ kin.tool_levers() + LINE_BOUND_SLACK_MPS
    return bounds
