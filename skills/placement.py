"""Validation by execution: the UR10 assembles a plan's product in the simulated cell.

The seating lies on a fixture (a post under its centre, the seating clamped to it); the other
parts wait on the table, the legs standing on their seat end, the back in a rack.  For every
step of the plan the robot picks the child with its parallel gripper and places it at its
constraint pose relative to its parent, within its degrees of freedom, on verified
trajectories; each placed part's error against the reference is then measured in the
simulator, and a part beyond the study's tolerance (15 mm or 20 deg) counts as fallen.

Parts are the real meshes (STL in millimetres, scale 0.001, placed in the body frame by the
scene transformation of ``chair_bench_constraints.yaml``; a dynamic part collides by its
convex hull, the fixed seating by its triangles) with a mass of volume x
:data:`DENSITY_KG_M3`; without the meshes, boxes of the meshes' bounding boxes.

Grasps.  The parallel gripper (stroke 100 mm) closes across a leg's section (80 mm chair,
61 mm bench) from above, the leg standing on its seat end, and across the back's 30 mm
thickness at its side edge nearest the robot; the seating (300 mm) is never picked.  The
seating lies upside down, so a leg is lowered into its slot from :data:`APPROACH_M` above,
the tool vertical; the back, which then hangs below the seating, comes in sideways at its
slot's height from outside the seating's outline.  Where a constraint lets the child turn
about an axis (the legs about their own axis), the goal is chosen among rotations in that
range (steps of :data:`DOF_STEP_RAD`, least turn of the tool first): the first whose whole
motion plans, verifies and is collision-free in the planning scene wins.

The joint.  Convex hulls cannot model pegs and holes, so a child does not collide with its
parent; when the child is at its slot and still held, the joint forms (a fixed constraint to
the parent at the pose where the child *is*) only if the child is within the tolerance of a
reference slot for its type, as the study's simulator decided whether a part fell.  A child beyond it is left to
gravity and falls.  After the last step the cell settles for :data:`SETTLE_S` and every
child's pose is measured in the seating's frame: position error [mm] against the nearest
reference slot of its type and orientation error [deg] as the angle between the y axes (the
study ignores rotation about each part's own axis).  Every motion is a toppra or ruckig
trajectory of the UR10 checked by ``skills.motion.verify``; robot contacts with anything but
the held part are counted by a monitor and reported.

``run_plan_file(path, seed, out_dir, gui)`` runs a ``kind: plan`` file and writes
``out_dir/run.jsonl`` (one record per trajectory, per placed part, and a summary); exit code
0 when no part fell, 1 otherwise, 2 on bad input.
"""

from __future__ import annotations

import json
import math
import sys
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import pybullet
from numpy.typing import NDArray

from knowledge.errors import InputError
from knowledge.plans import Constraint, Plan, Reference, read_plan
from knowledge.plans.reference import (
    PartGeometry,
    plan_reference,
    pose,
    position_error_m,
    slot_rotation_error_deg,
)
from skills.cell import GRIPPER, Cell, ExecutionReport, RobotState
from skills.cell.meshes import mesh_shapes, stl_volume_m3
from skills.motion import HOME_Q, IKError, MotionError, Trajectory, plan_path, plan_point_to_point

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
#: A leg is held from above this far below its free end [m] (the palm stays 15 mm above it).
TOP_GRASP_DEPTH_M = 0.045
#: The back is held at its side edge, this far from its seat end [m], the TCP this far inside the edge [m].
SIDE_GRASP_FROM_END_M = 0.10
SIDE_GRASP_DEPTH_M = 0.045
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


# ----------------------------------------------------------------------------- records

@dataclass
class PartResult:
    part: str
    slot: str
    joined: bool
    position_error_mm: float
    orientation_error_deg: float
    fallen: bool
    goal_rotation_deg: float = 0.0
    note: str = ""

    def record(self) -> dict[str, Any]:
        def num(x: float) -> float | None:
            return round(x, 3) if math.isfinite(x) else None  # JSON has no infinity: null = not placed

        return {"record": "part", "part": self.part, "slot": self.slot, "joined": self.joined,
                "position_error_mm": num(self.position_error_mm),
                "orientation_error_deg": num(self.orientation_error_deg), "fallen": self.fallen,
                "goal_rotation_deg": round(self.goal_rotation_deg, 1), "note": self.note}


@dataclass
class RunResult:
    product: str
    parts: list[PartResult] = field(default_factory=list)
    trajectories: list[dict[str, Any]] = field(default_factory=list)
    robot_contacts: dict[str, int] = field(default_factory=dict)
    sim_time_s: float = 0.0

    @property
    def fallen(self) -> list[str]:
        return [p.part for p in self.parts if p.fallen]


class ContactMonitor:
    """A cell monitor (speed scale 1) that counts control periods in which the robot touches
    a body other than the part it holds."""

    def __init__(self, cell: Cell, names: dict[int, str]):
        self.cell = cell
        self.names = names
        self.held: int | None = None
        self.counts: dict[str, int] = {}

    def __call__(self, sim_time_s: float, state: RobotState) -> float:
        touched = set()
        for c in self.cell.p.getContactPoints(bodyA=self.cell.robot_id):
            other = int(c[2])
            if other == self.cell.table_id and int(c[3]) <= 0:
                continue  # the robot's base stands on the table
            if other != self.held and other != self.cell.robot_id and c[8] < -0.0005:
                touched.add(self.names.get(other, str(other)))
        for name in touched:
            self.counts[name] = self.counts.get(name, 0) + 1
        return 1.0


class PlanningScene:
    """A second, headless pybullet client with the robot and boxes for the obstacles, to check
    planned trajectories for collisions before they run (the live cell is never teleported).
    A carried part is a box that follows the TCP."""

    def __init__(self, folder: Path, kin: Any):
        from pybullet_utils.bullet_client import BulletClient

        from skills.cell.gripper import write_robot_urdf
        from skills.motion import JOINT_NAMES

        self.kin = kin
        self.p = BulletClient(connection_mode=pybullet.DIRECT)
        urdf = write_robot_urdf(folder, visual=False)
        self.robot = int(self.p.loadURDF(str(urdf), basePosition=[0, 0, 0], useFixedBase=True))
        index = {self.p.getJointInfo(self.robot, j)[1].decode(): j for j in range(self.p.getNumJoints(self.robot))}
        self.joints = [index[n] for n in JOINT_NAMES]
        self.obstacles: dict[str, int] = {}
        self.held: tuple[int, F64, str] | None = None  # (body, T_tcp_part, parent)

    def _box(self, lo: F64, hi: F64, margin: float) -> int:
        half = ((hi - lo) / 2.0 + margin).tolist()
        return int(self.p.createCollisionShape(pybullet.GEOM_BOX, halfExtents=half,
                                               collisionFramePosition=((hi + lo) / 2.0).tolist()))

    def add_box(self, name: str, T_world_box: F64, lo: F64, hi: F64, margin: float = 0.0) -> None:
        col = self._box(lo, hi, margin)
        self.obstacles[name] = int(self.p.createMultiBody(0.0, col, -1, basePosition=T_world_box[:3, 3].tolist(),
                                                          baseOrientation=_quat_xyzw(T_world_box[:3, :3])))

    def remove(self, name: str) -> None:
        if name in self.obstacles:
            self.p.removeBody(self.obstacles.pop(name))

    def hold(self, lo: F64, hi: F64, T_tcp_part: F64, parent: str) -> None:
        """The robot carries a part of body-frame box ``lo``..``hi`` at ``T_tcp_part``."""
        self.drop()
        self.held = (int(self.p.createMultiBody(0.0, self._box(lo, hi, HELD_MARGIN_M), -1)), T_tcp_part, parent)

    def drop(self) -> None:
        if self.held is not None:
            self.p.removeBody(self.held[0])
            self.held = None

    def first_collision(self, qs: F64, every: int = 10, touch_parent: bool = False,
                        held_may_touch: tuple[str, ...] = ()) -> str:
        """The obstacle that a configuration of ``qs`` (N, 6), or the carried part, touches
        ("" when none); ``touch_parent``: the carried part may touch its parent (the joining);
        ``held_may_touch``: obstacles the carried part (not the robot) may touch (the rack it
        slides out of)."""
        names = {v: k for k, v in self.obstacles.items()}
        for q in list(qs[::every]) + [qs[-1]]:
            for j, x in zip(self.joints, q, strict=True):
                self.p.resetJointState(self.robot, j, float(x))
            self.p.performCollisionDetection()
            for c in self.p.getContactPoints(bodyA=self.robot):
                if int(c[3]) >= 1 and int(c[2]) in names:
                    return f"{names[int(c[2])]} (robot link {int(c[3])})"
            if self.held is not None:
                body, T_tcp_part, parent = self.held
                T = np.asarray(self.kin.fk(q)) @ T_tcp_part
                self.p.resetBasePositionAndOrientation(body, T[:3, 3].tolist(), _quat_xyzw(T[:3, :3]))
                # joining, it keeps JOIN_GAP_M from the other bodies' true boxes instead of the margins
                limit = JOIN_GAP_M - SCENE_MARGIN_M - HELD_MARGIN_M if touch_parent else 0.0
                for name, other in self.obstacles.items():
                    if (touch_parent and name == parent) or name in held_may_touch:
                        continue
                    if self.p.getClosestPoints(body, other, limit):
                        return f"{name} (the carried part)"
        return ""

    def close(self) -> None:
        self.p.disconnect()


class _NoModel:
    parts: dict[str, Any] = {}
    locations: dict[str, Any] = {}
    affordances: dict[str, Any] = {}
    initial_objects: tuple[tuple[str, str], ...] = ()


# ----------------------------------------------------------------------------- the assembly

class Assembly:
    """A plan's product in the cell: the fixture, the parts, and the robot's pick and place."""

    def __init__(self, plan: Plan, reference: Reference, rng: np.random.Generator, gui: bool = False,
                 use_meshes: bool = True):
        self.plan = plan
        self.reference = reference
        self.rng = rng
        self.cell = Cell(_NoModel(), rng, gui=gui)
        self.p = self.cell.p
        self.ids: dict[str, int] = {}
        self.com: dict[str, F64] = {}
        self.geometry = {g.name: g for g in reference.parts}
        self.use_meshes = use_meshes and all(g.mesh is not None and g.mesh.is_file() for g in reference.parts)
        self.result = RunResult(plan.product)
        self._held: tuple[str, int] | None = None
        import tempfile
        self._tmp = tempfile.TemporaryDirectory(prefix="cobot_placement_")
        self.scene = PlanningScene(Path(self._tmp.name), self.cell.kin)
        self._build()
        names = {v: k for k, v in self.ids.items()} | {self.cell.table_id: "table", self.fixture_id: "fixture"}
        names.update({b: n for n, b in self.racks.items()})
        self.monitor = ContactMonitor(self.cell, names)
        self.cell.monitors.append(self.monitor)

    # ------------------------------------------------------------------ scene
    def _geometry(self, name: str) -> PartGeometry:
        g = self.geometry.get(name)
        if g is None:
            kind = self.plan.part_type(name)
            g = next((x for x in self.reference.parts if x.type == kind), None)
        if g is None:
            raise PlacementError(f"no geometry for '{name}' in the reference ({self.reference.source})")
        return g

    def _body(self, name: str, T_world_body: F64, static: bool) -> int:
        g = self._geometry(name)
        lo, hi = np.array(g.bbox_min_m), np.array(g.bbox_max_m)
        color = {"seating": (0.75, 0.55, 0.3, 1), "leg": (0.55, 0.35, 0.2, 1), "back": (0.7, 0.5, 0.25, 1)}.get(
            g.type, (0.6, 0.6, 0.6, 1))
        if self.use_meshes and g.mesh is not None:
            col, vis = mesh_shapes(self.p, g.mesh, color, g.mesh_position_m, g.mesh_quaternion_xyzw, concave=static)
            volume = stl_volume_m3(g.mesh)
        else:
            half = ((hi - lo) / 2.0).tolist()
            center = ((hi + lo) / 2.0).tolist()
            col = self.p.createCollisionShape(pybullet.GEOM_BOX, halfExtents=half, collisionFramePosition=center)
            vis = self.p.createVisualShape(pybullet.GEOM_BOX, halfExtents=half, visualFramePosition=center,
                                           rgbaColor=list(color))
            volume = float(np.prod(hi - lo))
        mass = 0.0 if static else DENSITY_KG_M3 * volume
        body = int(self.p.createMultiBody(mass, col, vis, basePosition=T_world_body[:3, 3].tolist(),
                                          baseOrientation=_quat_xyzw(T_world_body[:3, :3]),
                                          baseInertialFramePosition=((hi + lo) / 2.0).tolist()))
        self.p.changeDynamics(body, -1, lateralFriction=0.9)
        self.cell.add_body(name, body)
        self.ids[name] = body
        self.com[name] = (hi + lo) / 2.0
        return body

    def _build(self) -> None:
        root = self.plan.root
        g = self._geometry(root)
        fx, fy = FIXTURE_XY
        self.R_world_root = self._choose_root_orientation()
        R = self.R_world_root
        # the seating upside down: its joined face (y = 0) up, its other face on the post
        hang = 0.0
        for c in self.plan.constraints:
            if c.parent == root and self._hangs(c):
                T_rc = pose(c.position_m, c.quaternion_wxyz)
                gc = self._geometry(c.child)
                z = [(R @ (T_rc[:3, :3] @ corner + T_rc[:3, 3]))[2] for corner in _corners(gc)]
                hang = max(hang, -min(z))
        z_root = max(ROOT_MIN_HEIGHT_M, hang + HANG_CLEARANCE_M)  # it comes in sideways, at its slot's height
        z_bottom = min((R @ corner)[2] for corner in _corners(g))
        h = z_root + z_bottom
        self.fixture_id = self.cell.add_box("fixture", (FIXTURE_SECTION_M, FIXTURE_SECTION_M, h), 0.0, (fx, fy, h / 2.0),
                                            (0.3, 0.3, 0.35, 1.0))
        self.T_world_root = _T(R, (fx, fy, z_root))
        self._body(root, self.T_world_root, static=True)
        # the legs stand on their joined end in a row on the side away from hanging children,
        # a hanging child waits in a rack on its own side, already turned as it will be joined
        hanging = [c for c in self.plan.constraints if c.parent == root and self._hangs(c)]
        side = -1.0 if any((R @ pose(c.position_m, c.quaternion_wxyz)[:3, 3])[1] > 0 for c in hanging) else 1.0
        self.row_side = side
        self.racks: dict[str, int] = {}
        x = PARTS_ROW_X0
        by_child = {c.child: c for c in self.plan.constraints}
        for step in self.plan.steps:
            geo = self._geometry(step)
            lo, hi = np.array(geo.bbox_min_m), np.array(geo.bbox_max_m)
            noise = self.rng.uniform(-0.005, 0.005, 2)
            cs = by_child.get(step)
            if cs is not None and cs.parent == root and self._hangs(cs):
                Rg = R @ pose(cs.position_m, cs.quaternion_wxyz)[:3, :3]
                z_low = min((Rg @ corner)[2] for corner in _corners(geo))
                T = _T(Rg, (fx + noise[0], -side * RACK_OFFSET_M + noise[1], 0.002 - z_low))
                thin = int(np.argmin(hi - lo))
                n = Rg[:, thin]
                for s in (-1, 1):
                    centre = T[:3, 3] + Rg @ ((hi + lo) / 2.0) + s * n * ((hi - lo)[thin] / 2.0 + 0.011)
                    name = f"rack{len(self.racks)}:{step}"
                    self.racks[name] = self.cell.add_box(name, (0.12, 0.02, 0.05) if abs(n[1]) > 0.5 else (0.02, 0.12, 0.05),
                                                         0.0, (centre[0], centre[1], 0.025), (0.3, 0.3, 0.35, 1.0))
            else:
                # standing on its joined end (its y up)
                T = _T(_rot(0, math.pi / 2), (x + noise[0], side * PARTS_ROW_Y + noise[1], 0.001 - lo[1]))
                x += PARTS_ROW_STEP
            self._body(step, T, static=False)
        for c in self.plan.constraints:  # pegs and holes are not modelled: a child passes through its parent
            if c.child in self.ids and c.parent in self.ids:
                self.p.setCollisionFilterPair(self.ids[c.child], self.ids[c.parent], -1, -1, 0)
        for _ in range(100):
            self.cell.step_idle()
        self.scene.add_box("table", _T(np.eye(3), (0.45, 0.0, -0.03)), np.array([-0.8, -1.0, -0.02]), np.array([0.8, 1.0, 0.02]))
        self.scene.add_box("fixture", _T(np.eye(3), (fx, fy, h / 2.0)), -np.array([0.05, 0.05, h / 2.0]),
                           np.array([0.05, 0.05, h / 2.0]), SCENE_MARGIN_M)
        for name, body in self.racks.items():
            pos, orn = self.p.getBasePositionAndOrientation(body)
            half = np.array(self.p.getCollisionShapeData(body, -1)[0][3]) / 2.0
            self.scene.add_box(name, _T(_R_from_xyzw(orn), pos), -half, half, SCENE_MARGIN_M)
        for name in [root] + list(self.plan.steps):
            self._scene_part(name)

    def _hangs(self, c: Constraint) -> bool:
        """The child hangs below its parent once the seating is turned upside down (the back)."""
        T = pose(c.position_m, c.quaternion_wxyz)
        return bool(T[1, 1] > 0.5)  # its y along the seating's y, which points down

    def _choose_root_orientation(self) -> F64:
        """The seating upside down (its y down), turned about the vertical so that, in the
        plan's order, no child standing on it is carried in from the robot's side past one
        placed before it, and a hanging child is at a side (not between robot and post, not
        beyond it)."""
        flipped = np.array([[-1.0, 0.0, 0.0], [0.0, 0.0, -1.0], [0.0, -1.0, 0.0]])
        by_child = {c.child: c for c in self.plan.constraints}
        best: tuple[tuple[int, int, int], F64] | None = None
        for k in range(4):
            R = _rot(2, k * math.pi / 2) @ flipped
            conflicts = sideways = 0
            placed: list[tuple[F64, float]] = []
            for step in self.plan.steps:
                c = by_child.get(step)
                if c is None or c.parent != self.plan.root:
                    continue
                g = self._geometry(step)
                p = R @ np.array(c.position_m)
                r = float(max(np.abs(g.bbox_min_m[0]), g.bbox_max_m[0], np.abs(g.bbox_min_m[2]), g.bbox_max_m[2]))
                if self._hangs(c):
                    sideways += int(abs(p[1]) < abs(p[0]))
                    continue
                conflicts += sum(1 for q, rq in placed if q[0] < p[0] and abs(q[1] - p[1]) < r + rq + CLEARANCE_M)
                placed.append((p, r))
            key = (conflicts, sideways, k)
            if best is None or key < best[0]:
                best = (key, R)
        assert best is not None
        return best[1]

    def _scene_part(self, name: str) -> None:
        g = self._geometry(name)
        self.scene.remove(name)
        self.scene.add_box(name, self.T_world(name) if name != self.plan.root else self.T_world_root,
                           np.array(g.bbox_min_m), np.array(g.bbox_max_m), SCENE_MARGIN_M)

    # ------------------------------------------------------------------ helpers
    def T_world(self, name: str) -> F64:
        """The body frame of a part in the cell (pybullet reports its centre of mass)."""
        pos, orn = self.p.getBasePositionAndOrientation(self.ids[name])
        T_world_com = _T(_R_from_xyzw(orn), pos)
        return T_world_com @ _T(np.eye(3), -self.com[name])

    def T_world_tcp(self) -> F64:
        q, _ = self.cell.joint_state()
        return np.asarray(self.cell.T_world_base @ self.cell.kin.fk(q))

    def _ik_elbow_up(self, T_world_tcp: F64, q_now: F64) -> F64:
        """IK seeded from the home posture turned towards the target (elbow up, wrist above),
        unwrapped towards ``q_now``; the branch then carries along the straight moves."""
        home = np.array(HOME_Q)
        p_home = (self.cell.T_world_base @ self.cell.kin.fk(home))[:3, 3]
        p = T_world_tcp[:3, 3]
        seed = home.copy()
        seed[0] = math.atan2(p[1], p[0]) - math.atan2(p_home[1], p_home[0])
        q = self.cell.ik_world(T_world_tcp, seed)
        # the same posture, each joint wrapped by 2 pi towards the current configuration
        q = q + 2 * math.pi * np.round((q_now - q) / (2 * math.pi))
        lo, hi = np.array(self.cell.limits.position_min), np.array(self.cell.limits.position_max)
        return np.where((q < lo) | (q > hi), q - 2 * math.pi * np.round((q_now - q) / (2 * math.pi)), q)

    def _ik_near(self, T_world_tcp: F64, q_seed: F64) -> F64:
        """IK from ``q_seed`` alone (the branch continues), else with the cell's full seeding."""
        T_base = np.linalg.inv(self.cell.T_world_base) @ T_world_tcp
        try:
            return np.array(self.cell.kin.ik(T_base, q_seed=q_seed, rng=self.rng, random_seeds=0).q)
        except IKError:
            return self.cell.ik_world(T_world_tcp, q_seed)

    def _ik_path(self, poses: list[F64], q_start: F64) -> list[F64]:
        wps = [q_start]
        for T in poses:
            q = self._ik_near(T, wps[-1])
            if np.abs(q - wps[-1]).max() > MAX_JOINT_STEP_RAD:
                raise PlacementError(f"IK jumps {np.abs(q - wps[-1]).max():.2f} rad between path points")
            wps.append(q)
        return wps

    def _run(self, traj: Trajectory, part: str, phase: str) -> ExecutionReport:
        report = self.cell.execute(traj)
        self.result.trajectories.append({
            "record": "trajectory", "part": part, "phase": phase, "planner": report.planner,
            "duration_s": round(report.duration_s, 4), "peak_velocity_ratio": round(report.peak_velocity_ratio, 4),
            "peak_acceleration_ratio": round(report.peak_acceleration_ratio, 4),
            "peak_tool_speed": round(report.peak_tool_speed, 4),
            "max_tool_tracking_error_m": round(report.max_tool_tracking_error_m, 5)})
        return report

    def _line(self, T0: F64, T1: F64, n: int = LINE_POINTS) -> list[F64]:
        n = max(n, int(math.ceil(float(np.linalg.norm(T1[:3, 3] - T0[:3, 3])) / LINE_STEP_M)) + 1)
        out = []
        for k in range(1, n):
            s = k / (n - 1)
            out.append(_T(_slerp(T0[:3, :3], T1[:3, :3], s), T0[:3, 3] + s * (T1[:3, 3] - T0[:3, 3])))
        return out

    def _free_axis_goals(self, c: Constraint) -> list[tuple[float, F64]]:
        """Goals ``(angle [rad], T_parent_child)`` within the constraint's rotation ranges."""
        T = pose(c.position_m, c.quaternion_wxyz)
        goals = [(0.0, T)]
        for axis in c.dof.free_rotation_axes():
            lo, hi = c.dof.rotation_rpy_rad[2 * axis], c.dof.rotation_rpy_rad[2 * axis + 1]
            n = int(math.floor((hi - lo) / DOF_STEP_RAD + 1e-9))
            angles = sorted({round(lo + k * DOF_STEP_RAD, 9) for k in range(n + 1)} - {0.0}, key=lambda a: (abs(a), a))
            goals += [(a, T @ _T(_rot(axis, a), (0, 0, 0))) for a in angles
                      if not any(abs(abs(a - b) - 2 * math.pi) < 1e-6 for b, _ in goals)]
        return goals

    # ------------------------------------------------------------------ motions: plan, check, run
    def _plan_moves(self, moves: list[tuple[str, F64]], q0: F64, touch_parent_last: bool = False,
                    held_may_touch: tuple[str, ...] = ()) -> list[Move]:
        """Plan ``moves`` (``("line", T)``: straight, IK point by point; ``("joint", T)``:
        ruckig to an elbow-up IK solution) from ``q0``; every trajectory verified and checked
        in the planning scene (raises PlacementError on a collision)."""
        out: list[Move] = []
        q = q0
        T_now = np.asarray(self.cell.T_world_base @ self.cell.kin.fk(q0))
        for i, (kind, T) in enumerate(moves):
            if kind == "line":
                wps = np.array(self._ik_path(self._line(T_now, T), q))
                traj = plan_path(wps, self.cell.limits, self.cell.kin)
            else:
                q_goal = self._ik_elbow_up(T, q)
                wps = np.array([q, q_goal])
                traj = plan_point_to_point(q, q_goal, self.cell.limits, self.cell.kin)
            hit = self.scene.first_collision(traj.q, touch_parent=touch_parent_last and i == len(moves) - 1,
                                             held_may_touch=held_may_touch)
            if hit:
                raise PlacementError(f"the robot would touch {hit}")
            out.append(Move(kind, wps, traj))
            q, T_now = wps[-1], T
        return out

    def _plan_transfer(self, T_target: F64, q0: F64, finish: list[tuple[str, F64]] | None = None,
                       touch_parent_last: bool = False) -> list[Move]:
        """To ``T_target`` (then through ``finish``): a joint move; or straight up, a joint move
        at that height and straight down; or the same by way of a point near the robot (reached
        straight or by a joint move); the first whose every trajectory verifies and is
        collision-free."""
        T_now = np.asarray(self.cell.T_world_base @ self.cell.kin.fk(q0))
        finish = finish or []
        options: list[list[tuple[str, F64]]] = []
        for extra in (0.0, 0.15):
            z = max(T_now[2, 3], T_target[2, 3], SAFE_HEIGHT_M if extra else 0.0) + extra
            up, over = T_now.copy(), T_target.copy()
            up[2, 3] = over[2, 3] = z
            near = up.copy()
            near[:2, 3] = NEAR_XY
            head = [("line", up)] if z - T_now[2, 3] > 1e-3 else []
            tail = [("line", T_target)] if z - T_target[2, 3] > 1e-3 else []
            low = near.copy()
            low[2, 3] = max(T_target[2, 3], SAFE_HEIGHT_M)
            beside = up.copy()
            beside[1, 3] = FIXTURE_XY[1] + self.row_side * BESIDE_M
            beside_low = beside.copy()
            beside_low[2, 3] = low[2, 3]
            for via in ([], [("line", near)], [("line", near), ("line", low)], [("line", beside), ("line", beside_low)],
                        [("joint", near)]):
                options += [head + via + [("joint", over)] + tail, head + via + [("joint", T_target)]]
        # straight lines: a short hop (the back from its rack beside the seating), or over at the height
        over = T_target.copy()
        over[2, 3] = max(T_now[2, 3], T_target[2, 3])
        options += [[("line", T_target)], [("line", over), ("line", T_target)]]
        errors = []
        for option in options:
            try:
                return self._plan_moves(option + finish, q0, touch_parent_last)
            except (MotionError, PlacementError) as error:
                errors.append(str(error))
        raise PlacementError("no collision-free transfer: " + "; ".join(dict.fromkeys(errors)))

    def _execute(self, moves: list[Move], part: str, phases: str | list[str], touch_parent_last: bool = False,
                 held_may_touch: tuple[str, ...] = ()) -> None:
        """Run planned moves, each re-planned from the measured joints (and checked again)."""
        names = [phases] * len(moves) if isinstance(phases, str) else phases
        for i, (m, phase) in enumerate(zip(moves, names, strict=True)):
            q_now, _ = self.cell.joint_state()
            if m.kind == "line":
                traj = plan_path(np.array([q_now] + list(m.waypoints[1:])), self.cell.limits, self.cell.kin)
            else:
                traj = plan_point_to_point(q_now, m.waypoints[-1], self.cell.limits, self.cell.kin)
            hit = self.scene.first_collision(traj.q, touch_parent=touch_parent_last and i == len(moves) - 1,
                                             held_may_touch=held_may_touch)
            if hit:
                raise PlacementError(f"re-planned from the measured joints, the robot would touch {hit}")
            self._run(traj, part, phase)

    # ------------------------------------------------------------------ gripping
    def _grasp(self, part: str) -> tuple[bool, str]:
        self.cell.set_gripper(0.0)
        body = self.ids[part]
        contact = [len(self.p.getContactPoints(bodyA=self.cell.robot_id, bodyB=body, linkIndexA=link)) > 0
                   for link in self.cell.finger_joints]
        gap = self.cell.finger_gap()
        if not all(contact) or gap < 0.005:
            return False, f"grasp failed: contacts {contact}, gap {gap * 1000:.1f} mm"
        tcp = self.p.getLinkState(self.cell.robot_id, self.cell.tcp_link)
        pos, orn = self.p.getBasePositionAndOrientation(body)
        inv_pos, inv_orn = self.p.invertTransform(tcp[4], tcp[5])
        rel_pos, rel_orn = self.p.multiplyTransforms(inv_pos, inv_orn, pos, orn)
        cid = self.p.createConstraint(self.cell.robot_id, self.cell.tcp_link, body, -1, pybullet.JOINT_FIXED, [0, 0, 0],
                                      parentFramePosition=rel_pos, childFramePosition=[0, 0, 0],
                                      parentFrameOrientation=rel_orn, childFrameOrientation=[0, 0, 0, 1])
        self.p.changeConstraint(cid, maxForce=200.0)
        self._held = (part, cid)
        self.monitor.held = body
        return True, ""

    def _release(self) -> None:
        if self._held is not None:
            self.p.removeConstraint(self._held[1])
            self._held = None
        self.cell.set_gripper(GRIPPER.max_gap)
        self.monitor.held = None
        self.scene.drop()

    def _grasp_pose(self, part: str) -> F64:
        """``T_world_tcp`` for picking ``part`` where it stands: a leg from above across its
        section below its free end; a hanging child (the back) at its side edge nearest the
        robot, across its thickness, the edge found by a ray along the tool axis."""
        g = self._geometry(part)
        T = self.T_world(part)
        lo, hi = np.array(g.bbox_min_m), np.array(g.bbox_max_m)
        c = next((c for c in self.plan.constraints if c.child == part), None)
        if c is not None and self._hangs(c):
            thin = int(np.argmin(hi - lo))
            across = 0 if thin == 2 else 2
            sign = 1.0 if T[0, across] < 0 else -1.0  # the end of this body axis nearest the robot
            z_tool = -sign * T[:3, across]
            centre = (lo + hi) / 2.0
            centre[1] = lo[1] + SIDE_GRASP_FROM_END_M
            outside = centre.copy()
            outside[across] = sign * (float(max(-lo[across], hi[across])) + 0.3)
            start, end = T[:3, :3] @ outside + T[:3, 3], T[:3, :3] @ centre + T[:3, 3]
            hit = self.p.rayTest(start.tolist(), end.tolist())[0]
            if int(hit[0]) != self.ids[part]:
                raise PlacementError(f"the edge of '{part}' was not found where expected")
            p = np.array(hit[3]) + SIDE_GRASP_DEPTH_M * z_tool
            y_tool = T[:3, thin]
        else:
            p = T[:3, :3] @ np.array([(lo[0] + hi[0]) / 2, hi[1] - TOP_GRASP_DEPTH_M, (lo[2] + hi[2]) / 2]) + T[:3, 3]
            z_tool = -T[:3, 1]
            y_now = self.T_world_tcp()[:3, 1]
            y_tool = max([T[:3, 0], -T[:3, 0], T[:3, 2], -T[:3, 2]], key=lambda v: float(v @ y_now))
        y_tool = y_tool - (y_tool @ z_tool) * z_tool
        y_tool /= np.linalg.norm(y_tool)
        x_tool = np.cross(y_tool, z_tool)
        return _T(np.column_stack([x_tool, y_tool, z_tool]), p)

    def _out_offset(self, T_app_part: F64, part: str, parent: str, u: F64) -> float:
        """How far a carried part at ``T_app_part`` must move along the horizontal ``u`` for its
        box to clear the parent's box by CLEARANCE_M [m]."""
        T_parent = self.T_world_root if parent == self.plan.root else self.T_world(parent)
        child = min(float(u @ (T_app_part[:3, :3] @ k + T_app_part[:3, 3])) for k in _corners(self._geometry(part)))
        outline = max(float(u @ (T_parent[:3, :3] @ k + T_parent[:3, 3])) for k in _corners(self._geometry(parent)))
        return max(0.0, outline + CLEARANCE_M - child)

    # ------------------------------------------------------------------ one step
    def place_step(self, c: Constraint) -> PartResult:
        part = c.child
        q_now, _ = self.cell.joint_state()
        T_grasp = self._grasp_pose(part)
        T_pre = _T(T_grasp[:3, :3], T_grasp[:3, 3] - T_grasp[:3, 2] * 0.12)  # back along the tool axis
        self.cell.set_gripper(GRIPPER.max_gap)
        self._execute(self._plan_transfer(T_pre, q_now), part, "to-part")
        q_now, _ = self.cell.joint_state()
        self._run(plan_path(np.array(self._ik_path(self._line(self.T_world_tcp(), T_grasp), q_now)),
                            self.cell.limits, self.cell.kin), part, "approach-part")
        ok, why = self._grasp(part)
        self.scene.remove(part)
        if not ok:
            self._release()
            return PartResult(part, "", False, math.inf, math.inf, True, note=why)
        T_part_tcp = np.linalg.inv(self.T_world(part)) @ self.T_world_tcp()
        g = self._geometry(part)
        self.scene.hold(np.array(g.bbox_min_m), np.array(g.bbox_max_m), np.asarray(np.linalg.inv(T_part_tcp), float), c.parent)
        T_lift = self.T_world_tcp()
        T_lift[2, 3] += 0.10
        q_now, _ = self.cell.joint_state()
        own_racks = tuple(n for n in self.racks if n.endswith(":" + part))  # it slides up out of its rack
        self._execute(self._plan_moves([("line", T_lift)], q_now, held_may_touch=own_racks), part, "lift",
                      held_may_touch=own_racks)
        # choose the goal within the degrees of freedom: the first whose motions plan, verify and are collision-free
        T_parent = self.T_world_root if c.parent == self.plan.root else self.T_world(c.parent)
        R_tool = self.T_world_tcp()[:3, :3]
        goals = []
        for angle, T_pc in self._free_axis_goals(c):
            T_goal = T_parent @ T_pc @ T_part_tcp
            turn = math.acos(float(np.clip((np.trace(R_tool.T @ T_goal[:3, :3]) - 1) / 2, -1, 1)))
            goals.append((turn, abs(angle), angle, T_pc))
        goals.sort(key=lambda x: (round(x[0], 6), x[1]))
        errors = []
        hangs = self._hangs(c)
        for _, _, angle, T_pc in goals:
            T_goal_part = T_parent @ T_pc
            T_goal = T_goal_part @ T_part_tcp
            if hangs:
                # a hanging child comes in sideways at its slot's height, from outside the parent's
                # outline on its own side (straight from there onto its slot)
                u = T_goal_part[:3, 3] - T_parent[:3, 3]
                u[2] = 0.0
                u /= max(float(np.linalg.norm(u)), 1e-9)
                T_out = T_goal.copy()
                T_out[:3, 3] += u * max(APPROACH_M, self._out_offset(T_goal_part, part, c.parent, u))
                finish = [("line", T_goal)]
            else:
                # along its own axis from APPROACH_M above, reached from outside the parent's outline
                # on the robot's side
                T_app_part = T_goal_part.copy()
                T_app_part[:3, 3] += T_goal_part[:3, 1] * APPROACH_M
                T_app = T_app_part @ T_part_tcp
                u = np.array([-1.0, 0.0, 0.0])
                T_out = T_app.copy()
                T_out[:3, 3] += u * self._out_offset(T_app_part, part, c.parent, u)
                finish = [("line", T_app), ("line", T_goal)]
            try:
                q_now, _ = self.cell.joint_state()
                moves = self._plan_transfer(T_out, q_now, finish, touch_parent_last=True)
            except (MotionError, PlacementError) as error:
                errors.append(f"{math.degrees(angle):.0f} deg: {error}")
                continue
            phases = ["transfer"] * (len(moves) - len(finish)) + ["approach-slot", "insert"][-len(finish):]
            self._execute(moves, part, phases, touch_parent_last=True)
            joined, slot = self._join(part, c.parent)
            self._release()
            T_back = self.T_world_tcp()
            T_away = T_back.copy()
            T_away[:3, 3] -= T_back[:3, 2] * 0.12
            q_now, _ = self.cell.joint_state()
            self._execute(self._plan_moves([("line", T_away)], q_now), part, "retreat")  # the fingers leave the part
            self._scene_part(part)
            return PartResult(part, slot, joined, 0.0, 0.0, False, math.degrees(angle))
        self._release()
        raise PlacementError(f"no goal of '{part}' within its degrees of freedom could be planned: " + "; ".join(errors))

    def _join(self, part: str, parent: str) -> tuple[bool, str]:
        """While the fingers still hold it: form the joint (a fixed constraint to the parent at
        the pose where the child is) if ``part`` lies within the tolerance of a free reference slot."""
        slot, pos_err, ori_err = self.slot_error(part)
        if slot and pos_err <= self.reference.tolerance_position_m and ori_err <= self.reference.tolerance_orientation_deg:
            parent_id = self.ids[parent]
            ppos, porn = self.p.getBasePositionAndOrientation(parent_id)
            cpos, corn = self.p.getBasePositionAndOrientation(self.ids[part])
            ipos, iorn = self.p.invertTransform(ppos, porn)
            rpos, rorn = self.p.multiplyTransforms(ipos, iorn, cpos, corn)
            cid = self.p.createConstraint(parent_id, -1, self.ids[part], -1, pybullet.JOINT_FIXED, [0, 0, 0],
                                          parentFramePosition=rpos, childFramePosition=[0, 0, 0],
                                          parentFrameOrientation=rorn, childFrameOrientation=[0, 0, 0, 1])
            self.p.changeConstraint(cid, maxForce=500.0)
            self._taken.add(slot)
            return True, slot
        return False, slot

    def slot_error(self, part: str) -> tuple[str, float, float]:
        """The nearest free reference slot for ``part``'s type: (slot, position [m], angle of y axes [deg])."""
        T_root_part = np.linalg.inv(self.T_world_root) @ self.T_world(part)
        kind = self.plan.part_type(part)
        slots = [s for s in self.reference.slots if s.child_type == kind and s.ref_id not in self._taken]
        if not slots:
            return "", math.inf, math.inf
        s = min(slots, key=lambda s: position_error_m(T_root_part, s.matrix()))
        return s.ref_id, position_error_m(T_root_part, s.matrix()), slot_rotation_error_deg(T_root_part, s)

    # ------------------------------------------------------------------ the whole plan
    def run(self) -> RunResult:
        self._taken: set[str] = set()
        for c in self.plan.ordered_constraints():
            try:
                result = self.place_step(c)
            except (PlacementError, MotionError) as error:
                result = PartResult(c.child, "", False, math.inf, math.inf, True, note=str(error))
                self._release()
                try:  # back home, unless that motion would touch something (then the robot stays)
                    q_now, _ = self.cell.joint_state()
                    traj = plan_point_to_point(q_now, np.array(HOME_Q), self.cell.limits, self.cell.kin)
                    if not self.scene.first_collision(traj.q):
                        self._run(traj, c.child, "home")
                except MotionError:
                    pass
            self.result.parts.append(result)
            self.cell.hold(RELEASE_SETTLE_S)
        self.cell.hold(SETTLE_S)
        # measure every placed part against the slot it took (or the nearest one)
        taken_by = {r.part: r.slot for r in self.result.parts}
        for r in self.result.parts:
            if not math.isfinite(r.position_error_mm) and r.note:
                continue
            T_root_part = np.linalg.inv(self.T_world_root) @ self.T_world(r.part)
            slot = next((s for s in self.reference.slots if s.ref_id == taken_by.get(r.part)), None)
            if slot is None:
                kind = self.plan.part_type(r.part)
                cands = [s for s in self.reference.slots if s.child_type == kind]
                slot = min(cands, key=lambda s: position_error_m(T_root_part, s.matrix())) if cands else None
            if slot is None:
                r.fallen, r.note = True, "no reference slot for its type"
                continue
            r.slot = slot.ref_id
            r.position_error_mm = 1000.0 * position_error_m(T_root_part, slot.matrix())
            r.orientation_error_deg = slot_rotation_error_deg(T_root_part, slot)
            r.fallen = (r.position_error_mm > 1000.0 * self.reference.tolerance_position_m
                        or r.orientation_error_deg > self.reference.tolerance_orientation_deg)
        self.result.robot_contacts = dict(sorted(self.monitor.counts.items()))
        self.result.sim_time_s = self.cell.sim_time_s
        return self.result

    def close(self) -> None:
        self.scene.close()
        self.cell.close()
        self._tmp.cleanup()


def execute_plan(plan: Plan, seed: int = 0, gui: bool = False, reference: Reference | None = None,
                 use_meshes: bool = True) -> RunResult:
    """Assemble ``plan``'s product in a new cell and measure each part (see the module docstring)."""
    ref = reference if reference is not None else plan_reference(plan)
    assembly = Assembly(plan, ref, np.random.default_rng(seed), gui=gui, use_meshes=use_meshes)
    try:
        return assembly.run()
    finally:
        assembly.close()


def write_log(result: RunResult, out_dir: Path) -> Path:
    """``out_dir/run.jsonl``: trajectories, parts, and a summary, one JSON object a line."""
    out_dir.mkdir(parents=True, exist_ok=True)
    path = out_dir / "run.jsonl"
    lines = [json.dumps(t, sort_keys=False) for t in result.trajectories]
    lines += [json.dumps(p.record(), sort_keys=False) for p in result.parts]
    lines.append(json.dumps({"record": "summary", "product": result.product, "parts": len(result.parts),
                             "fallen": result.fallen, "trajectories": len(result.trajectories),
                             "robot_contacts": result.robot_contacts, "sim_time_s": round(result.sim_time_s, 3)}))
    path.write_text("\n".join(lines) + "\n", encoding="utf-8")
    return path


def run_plan_file(path: str | Path, seed: int, out_dir: Path, gui: bool = False) -> int:
    """Run a ``kind: plan`` file in the simulated cell: 0 when the plan is the whole product and
    no part fell, 1 otherwise (an empty plan is not run), 2 on bad input."""
    from knowledge.plans.completeness import completeness_message

    try:
        plan = read_plan(path)
        reference = plan_reference(plan)
    except InputError as error:
        for d in error.diagnostics:
            print(d, file=sys.stderr)
        return 2
    incomplete = completeness_message(plan, reference)
    if not plan.steps:
        print(f"{path}: {incomplete}", file=sys.stderr)
        return 1
    result = execute_plan(plan, seed=seed, gui=gui, reference=reference)
    write_log(result, Path(out_dir))
    for r in result.parts:
        print(f"{r.part}: {r.position_error_mm:.1f} mm, {r.orientation_error_deg:.1f} deg"
              + (" FALLEN" if r.fallen else "") + (f" ({r.note})" if r.note else ""), file=sys.stderr)
    if incomplete:
        print(f"{path}: {incomplete}", file=sys.stderr)
        return 1
    return 1 if result.fallen else 0
