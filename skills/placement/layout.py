"""Laying a plan's product out in the cell (see the package docstring)."""

from __future__ import annotations

import math
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np
import pybullet

from knowledge.plans import Constraint, Plan, Reference
from knowledge.plans.reference import (
    PartGeometry,
    pose,
)
from skills.cell import Cell
from skills.cell.meshes import mesh_shapes, stl_volume_m3
from skills.placement.geometry import (
    _T,
    CLEARANCE_M,
    DENSITY_KG_M3,
    F64,
    FIXTURE_SECTION_M,
    FIXTURE_XY,
    HANG_CLEARANCE_M,
    PARTS_ROW_STEP,
    PARTS_ROW_X0,
    PARTS_ROW_Y,
    RACK_CLEARANCE_M,
    RACK_HEIGHT_M,
    RACK_LENGTH_M,
    RACK_OFFSET_M,
    RACK_WALL_M,
    ROOT_MIN_HEIGHT_M,
    SCENE_MARGIN_M,
    PlacementError,
    _corners,
    _quat_xyzw,
    _R_from_xyzw,
    _rot,
    _standing,
)
from skills.placement.person import AssemblyWorker, PlanPerson, add_person
from skills.placement.records import ContactMonitor, RunResult
from skills.placement.scene import PlanningScene, _NoModel
from skills.quiet import native_quiet
from skills.simworld.safety_setup import CellSafety


class Layout:
    """A plan's product laid out in the cell: the fixture, the seating turned upside down on it, the
    parts in a row or a rack, and their boxes in the planning scene."""

    def __init__(self, plan: Plan, reference: Reference, rng: np.random.Generator, gui: bool = False,
                 use_meshes: bool = True, reorder: bool = True, person: PlanPerson | None = None):
        self.plan = plan
        self.may_reorder = reorder
        self.reference = reference
        self.rng = rng
        with native_quiet():  # pybullet's argv[0]= banner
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
        #: The person beside the run and the whole-body monitor (None: the robot alone).
        self.safety: CellSafety | None = None
        self.worker: AssemblyWorker | None = None
        if person is not None:
            self.safety = add_person(self, person, gui=gui)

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
        # every part of the product is in the cell: those the plan leaves out wait in the row too
        unplaced = [q.name for q in self.plan.parts if q.name != root and q.name not in self.plan.steps]
        for step in list(self.plan.steps) + unplaced:
            geo = self._geometry(step)
            lo = np.array(geo.bbox_min_m)
            noise = self.rng.uniform(-0.005, 0.005, 2)
            cs = by_child.get(step)
            if cs is not None and cs.parent == root and self._hangs(cs):
                # standing on its end, turned about the vertical as it will be joined (a tilt would
                # only rock it onto its end face after the watch has begun)
                Rg = _standing(R @ pose(cs.position_m, cs.quaternion_wxyz)[:3, :3])
                z_low = min((Rg @ corner)[2] for corner in _corners(geo))
                T = _T(Rg, (fx + noise[0], -side * RACK_OFFSET_M + noise[1], 0.002 - z_low))
                self._rack(step, T)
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
        for name in [root] + list(self.plan.steps) + unplaced:
            self._scene_part(name)

    def _rack(self, name: str, T: F64) -> None:
        """The rack of a part standing at ``T``: two walls across its thinnest axis, turned with it
        about the vertical, each RACK_CLEARANCE_M from its box where the box meets the table
        (its four lowest corners), centred on it along the walls."""
        g = self._geometry(name)
        lo, hi = np.array(g.bbox_min_m), np.array(g.bbox_max_m)
        n = T[:3, int(np.argmin(hi - lo))].copy()
        n[2] = 0.0
        n /= float(np.linalg.norm(n))
        t = np.array([-n[1], n[0], 0.0])
        low = sorted((T[:3, :3] @ corner + T[:3, 3] for corner in _corners(g)), key=lambda p: float(p[2]))[:4]
        across = [float(n @ p) for p in low]
        along = float(np.mean([t @ p for p in low]))
        turn = _quat_xyzw(_rot(2, math.atan2(float(n[1]), float(n[0]))))
        for face, s in ((min(across), -1.0), (max(across), 1.0)):
            centre = n * (face + s * (RACK_CLEARANCE_M + RACK_WALL_M / 2.0)) + t * along
            wall = f"rack{len(self.racks)}:{name}"
            self.racks[wall] = body = self.cell.add_box(wall, (RACK_WALL_M, RACK_LENGTH_M, RACK_HEIGHT_M), 0.0,
                                                        (centre[0], centre[1], RACK_HEIGHT_M / 2.0), (0.3, 0.3, 0.35, 1.0))
            self.p.resetBasePositionAndOrientation(body, [float(centre[0]), float(centre[1]), RACK_HEIGHT_M / 2.0], turn)

    def _hangs(self, c: Constraint) -> bool:
        """The child hangs below its parent once the seating is turned upside down (the back)."""
        T = pose(c.position_m, c.quaternion_wxyz)
        return bool(T[1, 1] > 0.5)  # its y along the seating's y, which points down

    def _choose_root_orientation(self) -> F64:
        """The seating upside down (its y down), turned about the vertical so that, in the
        plan's order, no child standing on it is carried in from the robot's side past one
        placed before it, and a hanging child is at a side (not between robot and post, not
        beyond it).  When every turn leaves such a conflict, the steps are reordered (see
        :meth:`_reorder`) and ``self.reordered`` says how and why."""
        flipped = np.array([[-1.0, 0.0, 0.0], [0.0, 0.0, -1.0], [0.0, -1.0, 0.0]])
        turns = [_rot(2, k * math.pi / 2) @ flipped for k in range(4)]
        keyed = [((self._conflicts(R, self.plan.steps), self._sideways(R), k), R) for k, R in enumerate(turns)]
        best = min(keyed, key=lambda x: x[0])
        self.reordered: dict[str, Any] | None = None
        if best[0][:2] == (0, 0) or not self.may_reorder:
            return best[1]
        # no turn carries the plan's order out: the order that needs no carrying past a placed
        # part, within the plan's precedences, for each turn; the least change from the plan wins
        options = []
        for k, R in enumerate(turns):
            order = self._reorder(R)
            moved = sum(abs(i - self.plan.steps.index(s)) for i, s in enumerate(order))
            options.append(((self._conflicts(R, order), self._sideways(R), moved, k), R, order))
        key, R, order = min(options, key=lambda x: x[0])
        if key[:2] < best[0][:2]:
            why = (f"in the plan's order a part would be carried in past one placed before it "
                   f"({best[0][0]} time(s) at the best turn of the seating)" if best[0][0] else
                   "where the plan's order needs no part carried in past another, a hanging child would lie "
                   "between the robot and the fixture or beyond it (out of reach of its grasps)")
            self.reordered = {"record": "reordered", "from": list(self.plan.steps), "to": list(order),
                              "why": why + "; reordered far parts first within the plan's precedences "
                                           "(a parent before its child)"}
            self.plan = self.plan.with_(steps=tuple(order))
            return R
        return best[1]

    def _footprints(self, R: F64) -> dict[str, tuple[F64, float, bool]]:
        """Per child of the root: its slot in the cell's axes (turned by ``R``), its radius, hangs."""
        out = {}
        for c in self.plan.constraints:
            if c.parent != self.plan.root:
                continue
            g = self._geometry(c.child)
            r = float(max(np.abs(g.bbox_min_m[0]), g.bbox_max_m[0], np.abs(g.bbox_min_m[2]), g.bbox_max_m[2]))
            out[c.child] = (R @ np.array(c.position_m), r, self._hangs(c))
        return out

    def _blocks(self, a: tuple[F64, float, bool], b: tuple[F64, float, bool]) -> bool:
        """Placed before ``b``, ``a`` stands in ``b``'s way in from the robot's side."""
        (p, rp, hp), (q, rq, hq) = a, b
        return not hp and not hq and bool(p[0] < q[0]) and abs(p[1] - q[1]) < rp + rq + CLEARANCE_M

    def _conflicts(self, R: F64, steps: Sequence[str]) -> int:
        feet = self._footprints(R)
        placed: list[tuple[F64, float, bool]] = []
        conflicts = 0
        for step in steps:
            if step not in feet:
                continue
            conflicts += sum(1 for a in placed if self._blocks(a, feet[step]))
            placed.append(feet[step])
        return conflicts

    def _sideways(self, R: F64) -> int:
        return sum(1 for p, _, hangs in self._footprints(R).values() if hangs and abs(p[1]) < abs(p[0]))

    def _reorder(self, R: F64) -> list[str]:
        """A topological re-sort of the steps: a parent before its child (the plan's precedence)
        and a part before any part it would stand in the way of; among the steps free to go
        next, the earliest in the plan's order."""
        feet = self._footprints(R)
        parent = {c.child: c.parent for c in self.plan.constraints}
        left = list(self.plan.steps)
        done: set[str] = set()
        order: list[str] = []
        while left:
            def free(s: str) -> bool:
                if parent.get(s, self.plan.root) != self.plan.root and parent[s] not in done:
                    return False
                return not any(o != s and o in feet and s in feet and self._blocks(feet[s], feet[o]) for o in left)
            pick = next((s for s in left if free(s)), left[0])
            order.append(pick)
            done.add(pick)
            left.remove(pick)
        return order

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
