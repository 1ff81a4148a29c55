"""Exact distances between capsules, and capsules that enclose a point set (plain numpy).

A capsule is a segment ``a``-``b`` [m] swept by a sphere of radius ``r`` [m] (a sphere when
``a == b``).  :func:`capsule_distances` gives the distance between every pair of two sets of
capsules in one vectorised pass (the closest points of the two segments, by Ericson's clamped
solution, *Real-Time Collision Detection* 5.1.9, less the two radii): negative when they overlap.

:func:`enclosing_capsule` fits a capsule around points (a link's collision mesh vertices, a
box's corners): its axis is the points' principal axis, its radius the largest distance of a
point from that axis, and its end points the shortest segment for which every point lies within
the radius; so every point, and hence the points' convex hull (what a physics engine collides),
is inside it.  A distance to an enclosing capsule is never more than the distance to what it
encloses: safety distances measured this way are conservative.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

Arr = NDArray[np.float64]
_EPS = 1e-12


def _sum3(x: Arr) -> Arr:
    """``x.sum(-1)`` (the same reduction, without the method's wrapper)."""
    out: Arr = np.add.reduce(x, axis=-1)
    return out


def _unit(x: Arr) -> Arr:
    """``x`` clamped to [0, 1] (as ``np.clip(x, 0.0, 1.0)``, without its wrapper's cost)."""
    return np.minimum(np.maximum(x, 0.0), 1.0)


def segment_closest(p1: Arr, q1: Arr, p2: Arr, q2: Arr) -> tuple[Arr, Arr]:
    """The closest points ``(c1, c2)`` of segments ``p1-q1`` and ``p2-q2`` (arrays (..., 3),
    broadcast together): ``c1`` on the first, ``c2`` on the second."""
    d1, d2, r = q1 - p1, q2 - p2, p1 - p2
    a = _sum3(d1 * d1)
    e = _sum3(d2 * d2)
    f = _sum3(d2 * r)
    c = _sum3(d1 * r)
    b = _sum3(d1 * d2)
    a_safe = np.maximum(a, _EPS)  # a degenerate segment (a point) gives s = 0 below
    e_safe = np.maximum(e, _EPS)
    denom = a * e - b * b
    # the lines' closest parameter on the first, clamped (parallel: s = 0)
    s = _unit((b * f - c * e) / np.maximum(denom, _EPS))
    s = np.where(denom > _EPS * a * e, s, 0.0)
    # the second's parameter for that s, clamped, and the first's again for it
    t = _unit((b * s + f) / e_safe)
    s = _unit((b * t - c) / a_safe)
    s = np.where(a > _EPS, s, 0.0)
    t = np.where(e > _EPS, _unit((b * s + f) / e_safe), 0.0)
    return p1 + s[..., None] * d1, p2 + t[..., None] * d2


def capsule_distances(a1: Arr, b1: Arr, r1: Arr, a2: Arr, b2: Arr, r2: Arr) -> tuple[Arr, Arr, Arr, Arr]:
    """Distances between capsules ``i`` of the first set ((n, 3) end points, (n,) radii) and
    ``j`` of the second ((m, 3), (m,)): ``(d, p1, p2, u)`` with ``d`` (n, m) the surface distance
    (negative: overlap), ``p1``, ``p2`` (n, m, 3) the nearest surface points on each, and ``u``
    (n, m, 3) the unit vector from the second capsule's axis towards the first's (any unit vector
    where the axes meet)."""
    c1, c2 = segment_closest(a1[:, None, :], b1[:, None, :], a2[None, :, :], b2[None, :, :])
    delta = c1 - c2
    n = np.sqrt(_sum3(delta * delta))  # np.linalg.norm(delta, axis=-1), the same operations
    apart = n > _EPS
    u = delta / np.where(apart, n, 1.0)[..., None]
    if not apart.all():
        u[~apart] = (0.0, 0.0, 1.0)
    d = n - r1[:, None] - r2[None, :]
    return d, c1 - r1[:, None, None] * u, c2 + r2[None, :, None] * u, u


def enclosing_capsule(points: Arr, margin: float = 0.0) -> tuple[Arr, Arr, float]:
    """A capsule ``(a, b, r)`` containing every one of ``points`` (k, 3), grown by ``margin``
    [m] (see the module doc)."""
    pts = np.asarray(points, dtype=float).reshape(-1, 3)
    centre = pts.mean(axis=0)
    x = pts - centre
    if len(pts) > 1 and float(np.abs(x).max()) > _EPS:
        axis = np.linalg.svd(x, full_matrices=False)[2][0]
    else:
        axis = np.array([0.0, 0.0, 1.0])
    t = x @ axis
    rho = np.linalg.norm(x - t[:, None] * axis, axis=1)
    best: tuple[float, Arr, Arr, float] | None = None
    for grow in np.linspace(1.0, 2.0, 21):  # a larger radius shortens the segment: least volume
        r = float(rho.max()) * grow + 1e-9
        reach = np.sqrt(np.maximum(r * r - rho * rho, 0.0))
        hi, lo = float((t - reach).max()), float((t + reach).min())
        if hi < lo:  # the points fit in a sphere of this radius around the axis' midpoint
            lo = hi = 0.5 * (lo + hi)
        volume = np.pi * r * r * (hi - lo) + 4.0 / 3.0 * np.pi * r ** 3
        if best is None or volume < best[0] - 1e-15:
            best = (volume, centre + lo * axis, centre + hi * axis, r)
    assert best is not None
    return best[1], best[2], best[3] + margin


def box_corners(size: Arr | tuple[float, float, float], center: Arr | tuple[float, float, float] = (0.0, 0.0, 0.0)) -> Arr:
    """The 8 corners (8, 3) of an axis-aligned box of ``size`` [m] around ``center``."""
    half = np.asarray(size, dtype=float) / 2.0
    signs = np.array([[sx, sy, sz] for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)], dtype=float)
    return np.asarray(center, dtype=float) + signs * half


__all__ = ["box_corners", "capsule_distances", "enclosing_capsule", "segment_closest"]
