"""Part meshes: binary STL files in millimetres, read in place from the 3rdHand data folder.

The folder is ``meshes/`` under :func:`knowledge.demonstrations.data.data_dir` (``$COBOT_3RDHAND_DATA``
or ``../shared/data/3rdhand``); it may be absent, and callers fall back to boxes then.
"""

from __future__ import annotations

import struct
from pathlib import Path
from typing import Any

import numpy as np
import pybullet
from numpy.typing import NDArray

from knowledge.demonstrations.data import data_dir

#: STL files are in millimetres; pybullet works in metres.
MESH_SCALE = 0.001


def mesh_dir() -> Path:
    """The folder of the part meshes (it may not exist)."""
    return data_dir() / "meshes"


def find_mesh(name: str) -> Path | None:
    """The mesh file ``name`` in :func:`mesh_dir`, or None when it is not there."""
    path = mesh_dir() / name
    return path if path.is_file() else None


def stl_triangles_m(path: Path) -> NDArray[np.float64]:
    """The triangles (N, 3, 3) of a binary STL in millimetres, in metres."""
    raw = path.read_bytes()
    n = struct.unpack("<I", raw[80:84])[0]
    tri = np.frombuffer(raw[84:84 + 50 * n], dtype=np.dtype([("n", "<3f4"), ("v", "<9f4"), ("a", "<u2")]))
    return tri["v"].reshape(-1, 3, 3).astype(float) * MESH_SCALE


def stl_volume_m3(path: Path) -> float:
    """Volume of a closed binary STL in millimetres [m^3]."""
    v = stl_triangles_m(path)
    return float(abs(np.einsum("ij,ij->i", v[:, 0], np.cross(v[:, 1], v[:, 2])).sum()) / 6.0)


def stl_bounds_m(path: Path) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Axis-aligned bounding box (min, max) of a binary STL in millimetres, in the mesh frame [m]."""
    v = stl_triangles_m(path).reshape(-1, 3)
    return v.min(axis=0), v.max(axis=0)


def mesh_shapes(
    p: Any,
    path: Path,
    color: tuple[float, float, float, float] | list[float],
    position: tuple[float, ...] | list[float] = (0.0, 0.0, 0.0),
    orientation: tuple[float, ...] | list[float] = (0.0, 0.0, 0.0, 1.0),
    concave: bool = False,
) -> tuple[int, int]:
    """Collision and visual shapes of ``path`` on client ``p`` (scale 0.001), the mesh placed in
    the body frame at ``position`` [m] / ``orientation`` (x, y, z, w).  A dynamic body collides by
    the mesh's convex hull; ``concave`` (static bodies only) by its triangles."""
    scale = [MESH_SCALE] * 3
    col = p.createCollisionShape(
        pybullet.GEOM_MESH, fileName=str(path), meshScale=scale,
        flags=pybullet.GEOM_FORCE_CONCAVE_TRIMESH if concave else 0,
        collisionFramePosition=list(position), collisionFrameOrientation=list(orientation),
    )
    vis = p.createVisualShape(
        pybullet.GEOM_MESH, fileName=str(path), meshScale=scale,
        visualFramePosition=list(position), visualFrameOrientation=list(orientation), rgbaColor=list(color),
    )
    return int(col), int(vis)
