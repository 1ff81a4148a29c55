"""Capsules that enclose the robot's collision geometry, fitted once from its URDF.

For every robot link with collision geometry (the UR10's link meshes, the gripper's palm and
fingers, the flange's small box) :func:`fit_link_capsules` takes the vertices of each collision
shape (the STL mesh's vertices, a box's corners) in the link's URDF frame, from the pybullet
body loaded from that URDF, and fits a capsule around them
(:func:`skills.safety.capsules.enclosing_capsule`, grown by :data:`CAPSULE_MARGIN_M`).  Every
vertex lies inside its capsule, so the convex hull the physics engine collides by does too, and
a distance measured to the capsules is never more than the distance to the robot: conservative.
The fit is recorded in the audit header (``robot_capsules``) so that an auditor can recompute
every distance, and check the enclosure, from the URDF alone.

A carried part is enclosed the same way, by a capsule fitted around its own collision geometry
(mesh vertices or box corners) in its frame (:func:`part_capsule`).
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import pybullet
from numpy.typing import NDArray

from skills.safety.capsules import box_corners, enclosing_capsule

#: Each capsule is grown by this much [m] beyond the tightest fit (rounding of the fit, the
#: convex-hull margin of the physics engine).
CAPSULE_MARGIN_M = 0.002

Arr = NDArray[np.float64]


@dataclass(frozen=True)
class LinkCapsule:
    """A capsule fixed to robot link ``link`` (its pybullet index; ``name``: its URDF name):
    end points ``a``, ``b`` [m] in the link's URDF frame and radius [m]."""

    link: int
    name: str
    a: tuple[float, float, float]
    b: tuple[float, float, float]
    radius: float


def _stl_vertices(path: Path) -> Arr:
    """The vertices (k, 3) of an STL file (binary or ASCII), in its own units."""
    raw = path.read_bytes()
    if raw[:5].lower() == b"solid" and b"facet" in raw[:400]:
        nums = [line.split()[1:4] for line in raw.decode("ascii", "replace").splitlines()
                if line.strip().startswith("vertex")]
        return np.array(nums, dtype=float)
    n = int(np.frombuffer(raw[80:84], dtype="<u4")[0])
    tri = np.frombuffer(raw[84:84 + 50 * n], dtype=np.dtype([("n", "<3f4"), ("v", "<9f4"), ("a", "<u2")]))
    return np.unique(tri["v"].reshape(-1, 3).astype(float), axis=0)


def _matrix(orn: Any) -> Arr:
    return np.array(pybullet.getMatrixFromQuaternion(orn), dtype=float).reshape(3, 3)


def shape_points(p: Any, body: int, link: int) -> Arr:
    """The vertices (k, 3) of the collision geometry of ``link`` of ``body`` (-1: its base) on
    client ``p``, in that link's URDF frame (the base's frame for -1); empty without geometry."""
    shapes = p.getCollisionShapeData(body, link)
    if link >= 0:
        st = p.getLinkState(body, link, computeForwardKinematics=True)
        com_pos, com_rot = np.asarray(st[0]), _matrix(st[1])
        link_pos, link_rot = np.asarray(st[4]), _matrix(st[5])
    else:  # a base's frame is its inertial frame
        com_pos, com_rot = np.zeros(3), np.eye(3)
        link_pos, link_rot = np.zeros(3), np.eye(3)
    pts = [np.zeros((0, 3))]
    for shape in shapes:
        geom, dims, filename = shape[2], np.asarray(shape[3], dtype=float), shape[4]
        local_pos, local_rot = np.asarray(shape[5]), _matrix(shape[6])
        if geom == pybullet.GEOM_MESH:
            v = _stl_vertices(Path(filename.decode())) * dims
        elif geom == pybullet.GEOM_BOX:
            v = box_corners(dims)
        else:
            raise ValueError(f"body {body} link {link}: collision geometry type {geom} is not fitted")
        world = com_pos + (local_pos + v @ local_rot.T) @ com_rot.T
        pts.append((world - link_pos) @ link_rot)
    return np.vstack(pts)


def fit_link_capsules(p: Any, robot: int) -> tuple[LinkCapsule, ...]:
    """One enclosing capsule per robot link with collision geometry (see the module doc), for
    the robot body ``robot`` on client ``p`` (a pybullet client object or the module)."""
    out = []
    for link in range(p.getNumJoints(robot)):
        pts = shape_points(p, robot, link)
        if len(pts) == 0:
            continue
        a, b, r = enclosing_capsule(pts, margin=CAPSULE_MARGIN_M)
        name = p.getJointInfo(robot, link)[12].decode()
        out.append(LinkCapsule(link, name, _t(a), _t(b), float(r)))
    return tuple(out)


def part_capsule(p: Any, body: int) -> tuple[Arr, Arr, float]:
    """The capsule ``(a, b, r)`` in the frame of part ``body`` enclosing its collision geometry
    (its mesh's vertices or its box's corners), grown by :data:`CAPSULE_MARGIN_M`."""
    return enclosing_capsule(shape_points(p, body, -1), margin=CAPSULE_MARGIN_M)


def _t(v: Arr) -> tuple[float, float, float]:
    return (float(v[0]), float(v[1]), float(v[2]))


__all__ = ["CAPSULE_MARGIN_M", "LinkCapsule", "fit_link_capsules", "part_capsule"]
