"""Small rigid-transform helpers on plain numpy arrays.

Quaternions are ``(x, y, z, w)``, pybullet's order, unless a name says otherwise (the
demonstration export writes ``qw qx qy qz`` as the 3rdHand recordings do).  Positions in [m].
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

Vec = NDArray[np.float64]

IDENTITY_QUAT: Vec = np.array([0.0, 0.0, 0.0, 1.0])


def vec3(value: ArrayLike, field: str = "position") -> Vec:
    """A finite 3-vector, or ``ValueError`` naming ``field``."""
    arr = np.asarray(value, dtype=float).reshape(-1)
    if arr.shape != (3,) or not np.all(np.isfinite(arr)):
        raise ValueError(f"{field}: expected 3 finite numbers [m], got {value!r}")
    return arr


def quat(value: ArrayLike, field: str = "orientation") -> Vec:
    """A finite unit quaternion ``(x, y, z, w)``, normalised, or ``ValueError``."""
    arr = np.asarray(value, dtype=float).reshape(-1)
    if arr.shape != (4,) or not np.all(np.isfinite(arr)) or np.linalg.norm(arr) < 1e-9:
        raise ValueError(f"{field}: expected a quaternion (x, y, z, w), got {value!r}")
    return arr / np.linalg.norm(arr)


def quat_mul(a: Vec, b: Vec) -> Vec:
    """Hamilton product ``a * b`` of ``(x, y, z, w)`` quaternions."""
    ax, ay, az, aw = a
    bx, by, bz, bw = b
    return np.array(
        [
            aw * bx + ax * bw + ay * bz - az * by,
            aw * by - ax * bz + ay * bw + az * bx,
            aw * bz + ax * by - ay * bx + az * bw,
            aw * bw - ax * bx - ay * by - az * bz,
        ]
    )


def quat_conj(q: Vec) -> Vec:
    """Inverse of a unit quaternion."""
    return np.array([-q[0], -q[1], -q[2], q[3]])


def rotate(q: Vec, v: Vec) -> Vec:
    """Rotate vector ``v`` by unit quaternion ``q``."""
    qv = np.array([v[0], v[1], v[2], 0.0])
    return quat_mul(quat_mul(q, qv), quat_conj(q))[:3]


def quat_angle(q: Vec) -> float:
    """Rotation angle [rad] in [0, pi] of a unit quaternion."""
    return float(2.0 * np.arccos(min(1.0, abs(float(q[3])))))


def quat_from_axis_angle(axis: ArrayLike, angle: float) -> Vec:
    """Quaternion for a rotation of ``angle`` [rad] about ``axis``."""
    ax = np.asarray(axis, dtype=float)
    ax = ax / np.linalg.norm(ax)
    s = np.sin(angle / 2.0)
    return np.array([ax[0] * s, ax[1] * s, ax[2] * s, np.cos(angle / 2.0)])


def slerp(a: Vec, b: Vec, s: float) -> Vec:
    """Spherical interpolation from ``a`` (s = 0) to ``b`` (s = 1)."""
    dot = float(np.dot(a, b))
    if dot < 0.0:
        b, dot = -b, -dot
    if dot > 0.9995:
        out = a + s * (b - a)
        return out / np.linalg.norm(out)
    theta = np.arccos(dot)
    return (np.sin((1.0 - s) * theta) * a + np.sin(s * theta) * b) / np.sin(theta)


def relative(pos_a: Vec, q_a: Vec, pos_b: Vec, q_b: Vec) -> tuple[Vec, Vec]:
    """Pose of frame ``b`` expressed in frame ``a`` (``T_a_b = T_w_a^-1 T_w_b``)."""
    qi = quat_conj(q_a)
    return rotate(qi, pos_b - pos_a), quat_mul(qi, q_b)


def compose(pos_a: Vec, q_a: Vec, pos_ab: Vec, q_ab: Vec) -> tuple[Vec, Vec]:
    """``T_w_b = T_w_a T_a_b``."""
    return pos_a + rotate(q_a, pos_ab), quat_mul(q_a, q_ab)
