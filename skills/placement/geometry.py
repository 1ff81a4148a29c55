"""The placement cell's constants, its small geometry helpers and the planned motion record."""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from knowledge.plans.reference import (
    PartGeometry,
)
from skills.motion import Trajectory

F64 = NDArray[np.float64]

#: Density of the parts (wood) [kg/m^3]: chair leg 0.46 kg, back 1.6 kg.
DENSITY_KG_M3 = 500.0
#: The child moves this far along its own y axis before it is joined (approach) [m].
APPROACH_M = 0.06
#: Steps over a free rotation range [rad].
DOF_STEP_RAD = math.pi / 4
#: Where the fixture post stands (cell frame) [m] and its section [m].
FIXTURE_XY = (0.60, -0.15)
FIXTURE_SECTION_M = 0.10
#: Lowest height of the seating's joined face (turned up) above the table [m] ...
ROOT_MIN_HEIGHT_M = 0.30
#: ... raised so that a child hanging below the seating clears the table by this at its approach [m].
HANG_CLEARANCE_M = 0.05
#: Where the legs wait on the table (a row on the side away from hanging children) [m].
PARTS_ROW_Y = 0.50
PARTS_ROW_X0 = 0.25
PARTS_ROW_STEP = 0.14
#: Distance of the back's rack from the fixture, on the back's side [m].
RACK_OFFSET_M = 0.50
#: The rack: two walls (this thick, long and high [m]) on either side of the part, turned with
#: it about the vertical, each RACK_CLEARANCE_M from the part's box [m] (a slot 8 mm wider than
#: the part).  A dynamic part collides by its convex hull, which reaches 1 mm beyond its mesh
#: (pybullet's collision margin): walls 1 mm from the box, square to the cell's axes, stood into
#: a back that its plan turned 6 deg about its own axis and pinched it (340 N on each, none on
#: the table), and the robot could not lift it out.
RACK_WALL_M = 0.02
RACK_LENGTH_M = 0.12
RACK_HEIGHT_M = 0.05
RACK_CLEARANCE_M = 0.004
#: A leg is held from above this far below its free end [m] (the palm stays 15 mm above it).
TOP_GRASP_DEPTH_M = 0.045
#: The back is held at its side edge, this far from its seat end [m], the TCP this far inside the edge [m].
SIDE_GRASP_FROM_END_M = 0.10
SIDE_GRASP_DEPTH_M = 0.045
#: The open fingers come in to a grasp along the tool axis from this far back [m] (or as far
#: outside the part's box, where the gripped edge lies inside it).
PRE_GRASP_M = 0.12
#: The ray that finds the back's edge starts this far outside its box [m].
RAY_START_M = 0.05
#: After the joint the open fingers back off along the tool axis by the first of these that
#: plans [m] (the TCP is TOP_GRASP_DEPTH_M / SIDE_GRASP_DEPTH_M inside the part's edge).
RETREAT_M = (0.12, 0.09, 0.07)
#: Inserting, the child stops where it lies no deeper in its parent than at its slot plus this [m]
#: (a real part meets its seat; it cannot be pushed through), moving back at most SEAT_MAX_M [m].
SEAT_DEPTH_M = 0.001
SEAT_MAX_M = 0.015
#: A joint forms only where the child touches its parent: their collision shapes at most this
#: far apart [m] (pybullet's closest points); an insert that ends short of it goes on along its
#: way in until the child meets its parent (at most SEAT_MAX_M).
JOIN_CONTACT_M = 0.001
#: Horizontal clearance of a carried part from its parent's outline before it moves in [m].
CLEARANCE_M = 0.03
#: Sim time to settle after each release and at the end [s].
RELEASE_SETTLE_S = 0.3
SETTLE_S = 1.0
#: Consecutive IK solutions along a path may differ by at most this per joint [rad].
MAX_JOINT_STEP_RAD = 0.6
#: Straight moves: IK points at most this far apart [m] (at least LINE_POINTS).
LINE_STEP_M = 0.05
LINE_POINTS = 5
#: A point near the robot that transfers may pass through (cell frame) [m].
NEAR_XY = (0.30, 0.0)
#: ... or one beside the fixture, on the side of the parts' row, this far from its centre [m].
BESIDE_M = 0.40
#: A transfer rises this much above the higher of its ends (the first that plans) [m]: the last
#: for leaving the legs placed (the chair's stand 0.35 m above the seating's joined face).
TRANSFER_LIFTS_M = (0.0, 0.15, 0.30)
#: Height of the TCP for moves between the fixture and the table [m].
SAFE_HEIGHT_M = 0.55
#: Margins of the planning scene's obstacle boxes and of the carried part's box [m].
SCENE_MARGIN_M = 0.01
HELD_MARGIN_M = 0.005
#: On its joining move the carried part keeps this gap from bodies other than its parent [m].
JOIN_GAP_M = 0.003


@dataclass(frozen=True)
class Move:
    """One planned motion: ``kind`` "line" (toppra through IK points) or "joint" (ruckig),
    its joint waypoints and the verified trajectory."""

    kind: str
    waypoints: F64
    traj: Trajectory


def _corners(g: PartGeometry) -> list[F64]:
    lo, hi = g.bbox_min_m, g.bbox_max_m
    return [np.array([(lo, hi)[i][0], (lo, hi)[j][1], (lo, hi)[k][2]], float)
            for i in (0, 1) for j in (0, 1) for k in (0, 1)]


class PlacementError(Exception):
    """A step could not be executed (no goal within the degrees of freedom could be planned)."""


# ----------------------------------------------------------------------------- geometry

def _rot(axis: int, angle: float) -> F64:
    c, s = math.cos(angle), math.sin(angle)
    if axis == 0:
        return np.array([[1, 0, 0], [0, c, -s], [0, s, c]], dtype=float)
    if axis == 1:
        return np.array([[c, 0, s], [0, 1, 0], [-s, 0, c]], dtype=float)
    return np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]], dtype=float)


def _standing(R: F64) -> F64:
    """``R`` turned the least way that points its y axis straight down: a part standing on the
    end face its y points to (the back in its rack, upside down), turned about the vertical
    as ``R`` has it."""
    a, b = R[:, 1], np.array([0.0, 0.0, -1.0])
    v = np.cross(a, b)
    s, c = float(np.linalg.norm(v)), float(a @ b)
    if s < 1e-12:
        return R
    k = v / s
    K = np.array([[0.0, -k[2], k[1]], [k[2], 0.0, -k[0]], [-k[1], k[0], 0.0]])
    return (np.eye(3) + s * K + (1.0 - c) * K @ K) @ R


def _T(R: F64, p: Any) -> F64:
    T = np.eye(4)
    T[:3, :3] = R
    T[:3, 3] = np.asarray(p, float)
    return T


def _slerp(R0: F64, R1: F64, s: float) -> F64:
    from knowledge.demonstrations.geometry import slerp_matrix
    return slerp_matrix(R0, R1, s)


def _quat_xyzw(R: F64) -> list[float]:
    from knowledge.demonstrations.geometry import matrix_to_quat
    w, x, y, z = matrix_to_quat(R)
    return [float(x), float(y), float(z), float(w)]


def _R_from_xyzw(q: Any) -> F64:
    from knowledge.demonstrations.geometry import quat_to_matrix
    return quat_to_matrix(np.array([q[3], q[0], q[1], q[2]], float))
