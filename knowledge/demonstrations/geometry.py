"""Rigid transforms and quaternions in numpy, in the recording's conventions.

Quaternions are ``w, x, y, z`` (the order of ``poses.dat``), unit norm.  A pose is a
homogeneous 4x4 matrix ``T_world_body`` [m]; arrays of poses are ``(..., 4, 4)``.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

FloatArray = NDArray[np.float64]


def quat_to_matrix(q_wxyz: FloatArray) -> FloatArray:
    """Rotation matrices ``(..., 3, 3)`` from quaternions ``(..., 4)`` (normalised first)."""
    q = np.asarray(q_wxyz, dtype=float)
    q = q / np.linalg.norm(q, axis=-1, keepdims=True)
    w, x, y, z = q[..., 0], q[..., 1], q[..., 2], q[..., 3]
    r = np.empty(q.shape[:-1] + (3, 3))
    r[..., 0, 0] = 1 - 2 * (y * y + z * z)
    r[..., 0, 1] = 2 * (x * y - w * z)
    r[..., 0, 2] = 2 * (x * z + w * y)
    r[..., 1, 0] = 2 * (x * y + w * z)
    r[..., 1, 1] = 1 - 2 * (x * x + z * z)
    r[..., 1, 2] = 2 * (y * z - w * x)
    r[..., 2, 0] = 2 * (x * z - w * y)
    r[..., 2, 1] = 2 * (y * z + w * x)
    r[..., 2, 2] = 1 - 2 * (x * x + y * y)
    return r


def matrix_to_quat(r: FloatArray) -> FloatArray:
    """Quaternions ``(..., 4)`` ``w, x, y, z`` with ``w >= 0`` from rotation matrices (Shepperd)."""
    m = np.asarray(r, dtype=float)
    m00, m11, m22 = m[..., 0, 0], m[..., 1, 1], m[..., 2, 2]
    trace = m00 + m11 + m22
    # Four candidate quaternions, each accurate when its largest component is not small.
    candidates = np.stack(
        [
            np.stack([1 + trace, m[..., 2, 1] - m[..., 1, 2], m[..., 0, 2] - m[..., 2, 0], m[..., 1, 0] - m[..., 0, 1]], -1),
            np.stack([m[..., 2, 1] - m[..., 1, 2], 1 + m00 - m11 - m22, m[..., 0, 1] + m[..., 1, 0], m[..., 0, 2] + m[..., 2, 0]], -1),
            np.stack([m[..., 0, 2] - m[..., 2, 0], m[..., 0, 1] + m[..., 1, 0], 1 - m00 + m11 - m22, m[..., 1, 2] + m[..., 2, 1]], -1),
            np.stack([m[..., 1, 0] - m[..., 0, 1], m[..., 0, 2] + m[..., 2, 0], m[..., 1, 2] + m[..., 2, 1], 1 - m00 - m11 + m22], -1),
        ],
        axis=-2,
    )
    choice = np.argmax(np.stack([trace, m00, m11, m22], -1), axis=-1)
    q = np.take_along_axis(candidates, choice[..., None, None], axis=-2)[..., 0, :]
    q = q / np.linalg.norm(q, axis=-1, keepdims=True)
    return np.where(q[..., :1] < 0, -q, q)


def make_pose(position_m: FloatArray, rotation: FloatArray) -> FloatArray:
    """Homogeneous poses ``(..., 4, 4)`` from positions ``(..., 3)`` [m] and rotations ``(..., 3, 3)``."""
    p = np.asarray(position_m, dtype=float)
    t = np.zeros(p.shape[:-1] + (4, 4))
    t[..., :3, :3] = rotation
    t[..., :3, 3] = p
    t[..., 3, 3] = 1.0
    return t


def pose_from_7(row: FloatArray) -> FloatArray:
    """Poses from ``(..., 7)`` rows ``x y z qw qx qy qz`` [m]."""
    row = np.asarray(row, dtype=float)
    return make_pose(row[..., :3], quat_to_matrix(row[..., 3:7]))


def pose_to_7(t: FloatArray) -> FloatArray:
    """Rows ``(..., 7)`` ``x y z qw qx qy qz`` [m] from poses ``(..., 4, 4)``."""
    t = np.asarray(t, dtype=float)
    return np.concatenate([t[..., :3, 3], matrix_to_quat(t[..., :3, :3])], axis=-1)


def invert(t: FloatArray) -> FloatArray:
    """Inverse of rigid transforms ``(..., 4, 4)``."""
    r = np.swapaxes(t[..., :3, :3], -1, -2)
    p = -np.einsum("...ij,...j->...i", r, t[..., :3, 3])
    return make_pose(p, r)


def axis_angle(axis: ArrayLike, angle_rad: float) -> FloatArray:
    """Rotation matrix about ``axis`` by ``angle_rad`` [rad] (Rodrigues)."""
    a = np.asarray(axis, dtype=float)
    return rotation_vector(a / np.linalg.norm(a) * angle_rad)


def rotation_vector(w_rad: FloatArray) -> FloatArray:
    """Rotation matrices ``(..., 3, 3)`` from rotation vectors ``(..., 3)`` [rad] (Rodrigues)."""
    w = np.asarray(w_rad, dtype=float)
    angle = np.linalg.norm(w, axis=-1)
    a = w / np.where(angle > 0, angle, 1.0)[..., None]
    k = np.zeros(w.shape[:-1] + (3, 3))
    k[..., 0, 1], k[..., 0, 2], k[..., 1, 2] = -a[..., 2], a[..., 1], -a[..., 0]
    k[..., 1, 0], k[..., 2, 0], k[..., 2, 1] = a[..., 2], -a[..., 1], a[..., 0]
    s, c = np.sin(angle)[..., None, None], np.cos(angle)[..., None, None]
    return np.eye(3) + s * k + (1 - c) * (k @ k)


def rotation_angle(r: FloatArray) -> FloatArray:
    """Rotation angle [rad] of rotation matrices ``(..., 3, 3)``."""
    cos = (np.trace(r, axis1=-2, axis2=-1) - 1.0) / 2.0
    return np.arccos(np.clip(cos, -1.0, 1.0))


def mean_rotation(rotations: FloatArray) -> FloatArray:
    """Chordal mean of rotation matrices ``(n, 3, 3)``: the rotation nearest their average."""
    m = np.asarray(rotations, dtype=float).mean(axis=0)
    u, _, vt = np.linalg.svd(m)
    d = np.sign(np.linalg.det(u @ vt))
    return u @ np.diag([1.0, 1.0, d]) @ vt


def slerp_matrix(r0: FloatArray, r1: FloatArray, s: float) -> FloatArray:
    """Rotation a fraction ``s`` in [0, 1] of the way from ``r0`` to ``r1`` (geodesic)."""
    delta = r0.T @ r1
    angle = float(rotation_angle(delta))
    if angle < 1e-9:
        return r0.copy()
    w = np.array([delta[2, 1] - delta[1, 2], delta[0, 2] - delta[2, 0], delta[1, 0] - delta[0, 1]])
    norm = np.linalg.norm(w)
    if norm < 1e-9:  # angle close to pi: pick the axis from the symmetric part
        sym = (delta + np.eye(3)) / 2.0
        w = sym[:, int(np.argmax(np.diag(sym)))]
        norm = np.linalg.norm(w)
    return r0 @ axis_angle(w / norm, s * angle)
