"""One plan step after another: pick, place, join, measure (see the package docstring)."""

from __future__ import annotations

import math

import numpy as np
import pybullet

from knowledge.plans import Constraint
from knowledge.plans.reference import (
    position_error_m,
    slot_rotation_error_deg,
)
from skills.cell import GRIPPER
from skills.motion import HOME_Q, MotionError, plan_path, plan_point_to_point
from skills.placement.geometry import (
    _T,
    APPROACH_M,
    F64,
    JOIN_CONTACT_M,
    PRE_GRASP_M,
    RELEASE_SETTLE_S,
    RETREAT_M,
    SEAT_DEPTH_M,
    SEAT_MAX_M,
    SETTLE_S,
    SIDE_GRASP_DEPTH_M,
    TOP_GRASP_DEPTH_M,
    Move,
    PlacementError,
    _corners,
    _quat_xyzw,
    _rot,
)
from skills.placement.motions import Motions
from skills.placement.records import PartResult, RunResult
from skills.placement.watch import depth_m, gap_m, knocked, penetrations


class Assembly(Motions):
    """A plan's product in the cell: the fixture, the parts, and the robot's pick and place."""

    # ------------------------------------------------------------------ one step
    def place_step(self, c: Constraint) -> PartResult:
        part = c.child
        q_now, _ = self.cell.joint_state()
        T_grasp, to_part, grasp_note = self._plan_to_grasp(part, q_now)
        self.cell.set_gripper(GRIPPER.max_gap)
        self._execute(to_part, part, "to-part")
        q_now, _ = self.cell.joint_state()
        wps = np.array(self._ik_path(self._line(self.T_world_tcp(), T_grasp), q_now))
        limits, cap = self._safe_limits(wps)
        self._run(plan_path(wps, limits, self.cell.kin), part, "approach-part", cap)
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
        z_part = self.T_world(part)[2, 3]
        self._execute(self._plan_moves([("line", T_lift)], q_now, held_may_touch=own_racks), part, "lift",
                      held_may_touch=own_racks)
        rose = self.T_world(part)[2, 3] - z_part
        if rose < 0.05:  # held, it did not come with the fingers (wedged in its rack)
            self._release()
            return PartResult(part, "", False, math.inf, math.inf, True,
                              note=f"lifted 10 cm, '{part}' rose {1000 * rose:.0f} mm: stuck where it waited"
                              + (f" ({grasp_note})" if grasp_note else ""))
        # choose the goal within the degrees of freedom: the first whose motions plan, verify and are collision-free
        T_parent = self.T_world_root if c.parent == self.plan.root else self.T_world(c.parent)
        R_tool = self.T_world_tcp()[:3, :3]
        goals = []
        for angle, T_pc in self._free_axis_goals(c):
            T_goal = T_parent @ T_pc @ T_part_tcp
            turn = math.acos(float(np.clip((np.trace(R_tool.T @ T_goal[:3, :3]) - 1) / 2, -1, 1)))
            goals.append((turn, abs(angle), angle, T_pc))
        goals.sort(key=lambda x: (round(x[0], 6), x[1]))
        errors: list[str] = []
        others: list[str] = []
        hangs = self._hangs(c)
        # every goal the usual way first, then every goal from the other sides; each goal where
        # the child meets its parent (seated), not deeper
        ways = []
        for _, _, angle, T_pc in goals:
            T_goal_part, short = self._seat(c, T_parent @ T_pc, angle, hangs)
            ways += [(k, angle, short, way) for k, way in
                     enumerate(self._approaches(c, T_goal_part, T_part_tcp, T_parent, hangs))]
        for k, angle, short, (side, T_out, finish) in sorted(ways, key=lambda w: w[0]):
            try:
                q_now, _ = self.cell.joint_state()
                if k:  # another side: its last moves must clear the placed parts, whatever comes before
                    self._plan_moves(finish, self._ik_elbow_up(T_out, q_now), touch_parent_last=True)
                moves = self._plan_transfer(T_out, q_now, finish, touch_parent_last=True)
            except (MotionError, PlacementError) as error:
                (others if k else errors).append(f"{math.degrees(angle):.0f} deg{', in ' + side if k else ''}: {error}")
                continue
            phases = ["transfer"] * (len(moves) - len(finish)) + ["approach-slot", "insert"][-len(finish):]
            self._execute(moves, part, phases, touch_parent_last=True)
            joined, slot, gap, points = self._join(part, c.parent)
            self._release()
            self._retreat(part)
            self._scene_part(part)
            untouched = "" if joined or gap <= JOIN_CONTACT_M else \
                f"not joined: not touching its parent ({1000 * gap:.1f} mm apart)"
            return PartResult(part, slot, joined, 0.0, 0.0, False, math.degrees(angle),
                              note="; ".join(n for n in (grasp_note, f"came in {side}" if k else "", untouched) if n),
                              stopped_short_mm=1000.0 * short, way_in=side, contact_mm=1000.0 * gap,
                              contact_points=points)
        self._release()
        raise PlacementError(f"no goal of '{part}' within its degrees of freedom could be planned: " + "; ".join(errors)
                             + (f"; nor from {len(others)} other ways in (first: {others[0]})" if others else ""))

    def _plan_to_grasp(self, part: str, q_now: F64) -> tuple[F64, list[Move], str]:
        """The first grasp of ``part`` whose transfer to its pre-grasp pose plans, the usual one
        first: a leg has one; a hanging child (the back) is held at its side edge nearest the
        robot, else at its other side edge (when the back faces the robot both are as near,
        and the first may be reached only over the parts already placed).  The pre-grasp pose
        is PRE_GRASP_M back along the tool axis, else as far outside the part's box (where the
        edge lies inside its box, the back being a trapezoid, the usual one can be too near the
        box for any transfer to reach it).  Returns ``(T_world_tcp of the grasp, the transfer,
        a note: "" for the usual grasp)``."""
        c = next((c for c in self.plan.constraints if c.child == part), None)
        edges = (False, True) if c is not None and self._hangs(c) else (False,)
        errors = []
        grasps: list[tuple[bool, F64]] = []
        for other in edges:
            try:
                grasps.append((other, self._grasp_pose(part, other_edge=other)))
            except PlacementError as error:
                errors.append(("at its other side edge: " if other else "") + str(error))
        depth = SIDE_GRASP_DEPTH_M if len(edges) > 1 else TOP_GRASP_DEPTH_M
        # each edge from the usual distance first, then each from outside its box
        tries = [(other, T, PRE_GRASP_M) for other, T in grasps]
        tries += [(other, T, PRE_GRASP_M + inside) for other, T in grasps
                  if (inside := self._inside_box_m(part, T, depth)) > 0.0]
        for other, T_grasp, back in tries:
            far = back > PRE_GRASP_M
            T_pre = _T(T_grasp[:3, :3], T_grasp[:3, 3] - T_grasp[:3, 2] * back)
            try:
                moves = self._plan_transfer(T_pre, q_now)
            except (MotionError, PlacementError) as error:
                errors.append(("at its other side edge" if other else "")
                              + (f"{', ' if other else ''}from {100 * back:.0f} cm" if far else "")
                              + (": " if other or far else "") + str(error))
                continue
            note = ", ".join(n for n in ("at its other side edge" if other else "",
                                         f"from {100 * back:.0f} cm out" if far else "") if n)
            return T_grasp, moves, f"held {note}" if note else ""
        raise PlacementError("; ".join(errors))

    def _inside_box_m(self, part: str, T_grasp: F64, depth_m: float) -> float:
        """How much farther than ``depth_m`` (the grasp's depth inside the part's edge) the
        part's box reaches back along the tool's way in from the grasp [m]; under 5 mm: 0 (the
        edge is the box's face)."""
        T_part_world = np.linalg.inv(self.T_world(part))
        z = T_part_world[:3, :3] @ T_grasp[:3, 2]  # the tool axis in the part's frame
        p = T_part_world[:3, :3] @ T_grasp[:3, 3] + T_part_world[:3, 3]
        reach = max(float(-z @ (corner - p)) for corner in _corners(self._geometry(part)))
        return reach - depth_m if reach - depth_m > 0.005 else 0.0

    def _seat(self, c: Constraint, T_goal_part: F64, angle: float, hangs: bool) -> tuple[F64, float]:
        """Where the insert ends: the plan's pose, or, when the child would lie deeper in its
        parent there than at its nearest slot (turned by ``angle`` about its free axis) plus
        SEAT_DEPTH_M, the pose moved back (a leg along its own y, away from the parent; a
        hanging child sideways out along its insert, else along its own y) until it meets the
        parent as at its slot; at most SEAT_MAX_M [m], else the plan's pose (the penetration
        check judges it).  The depths are queries in the cell with the bodies put back (its
        saved state restored, nothing stepped).  Returns ``(T_world_part, how far back [m])``."""
        body, parent = self.ids[c.child], self.ids[c.parent]
        T_parent = self.T_world_root if c.parent == self.plan.root else self.T_world(c.parent)
        kind = self.plan.part_type(c.child)
        slots = [s for s in self.reference.slots if s.child_type == kind and s.ref_id not in self._taken]
        if not slots:
            return T_goal_part, 0.0
        T_rel = np.linalg.inv(T_parent) @ T_goal_part
        slot = min(slots, key=lambda s: position_error_m(T_rel, s.matrix()))
        T_slot = slot.matrix()
        free = c.dof.free_rotation_axes()
        if free:
            T_slot = T_slot @ _T(_rot(free[0], angle), (0, 0, 0))
        ways_back = [T_goal_part[:3, 1].copy()]  # the child's own y points away from its parent
        if hangs:
            out = T_goal_part[:3, 3] - T_parent[:3, 3]
            out[2] = 0.0
            ways_back.insert(0, out / max(float(np.linalg.norm(out)), 1e-9))

        def depth(T_world_part: F64) -> float:
            T_com = T_world_part @ _T(np.eye(3), self.com[c.child])
            self.p.resetBasePositionAndOrientation(body, T_com[:3, 3].tolist(), _quat_xyzw(T_com[:3, :3]))
            return depth_m(self.p, body, parent)

        def moved(back: F64, s: float) -> F64:
            T = T_goal_part.copy()
            T[:3, 3] += back * s
            return T

        def apart(T_world_part: F64) -> bool:
            T_com = T_world_part @ _T(np.eye(3), self.com[c.child])
            self.p.resetBasePositionAndOrientation(body, T_com[:3, 3].tolist(), _quat_xyzw(T_com[:3, :3]))
            return gap_m(self.p, body, parent, JOIN_CONTACT_M)[0] > 0.0

        state = self.p.saveState()
        try:
            allowed = depth(T_parent @ T_slot) + SEAT_DEPTH_M
            if apart(T_goal_part):  # short of its seat: on along the way in until it meets its parent
                for back in ways_back:
                    if apart(moved(back, -SEAT_MAX_M)):
                        continue
                    lo, hi = 0.0, SEAT_MAX_M  # apart at lo, touching at hi
                    while hi - lo > 2e-4:
                        mid = (lo + hi) / 2.0
                        lo, hi = (mid, hi) if apart(moved(back, -mid)) else (lo, mid)
                    return moved(back, -hi), -hi
                return T_goal_part, 0.0
            if depth(T_goal_part) <= allowed:
                return T_goal_part, 0.0
            for back in ways_back:
                if depth(moved(back, SEAT_MAX_M)) > allowed:
                    continue
                lo, hi = 0.0, SEAT_MAX_M  # too deep at lo, seated at hi
                while hi - lo > 2e-4:
                    mid = (lo + hi) / 2.0
                    lo, hi = (mid, hi) if depth(moved(back, mid)) > allowed else (lo, mid)
                return moved(back, hi), hi
            return T_goal_part, 0.0
        finally:
            self.p.restoreState(state)
            self.p.removeState(state)

    def _retreat(self, part: str) -> None:
        """The open fingers leave the placed part back along the tool axis: RETREAT_M, or less
        where the straight line would pass a wrist singularity (IK jumps: the back's retreat
        towards the robot's base), but never less than the fingers need to clear its edge."""
        T_back = self.T_world_tcp()
        q_now, _ = self.cell.joint_state()
        errors = []
        for distance in RETREAT_M:
            T_away = T_back.copy()
            T_away[:3, 3] -= T_back[:3, 2] * distance
            try:
                moves = self._plan_moves([("line", T_away)], q_now)
            except (MotionError, PlacementError) as error:
                errors.append(f"{100 * distance:.0f} cm: {error}")
                continue
            self._execute(moves, part, "retreat")
            return
        raise PlacementError(f"the fingers cannot leave '{part}' (joined): " + "; ".join(errors))

    def _approaches(self, c: Constraint, T_goal_part: F64, T_part_tcp: F64, T_parent: F64,
                    hangs: bool) -> list[tuple[str, F64, list[tuple[str, F64]]]]:
        """Ways in to the slot, ``(side, T_world_tcp outside the parent's outline, final moves)``,
        the usual one first: a hanging child (the back) sideways at its slot's height, straight
        out from the parent's centre, then at 45 deg to that and along the parent's edge (both
        ways); a standing child (a leg) along its own axis from APPROACH_M above, reached from the
        robot's side, then at 45 deg to it and from either side (its transfer then comes round
        the parts placed before it).  Which one is used is decided by collision checks in the
        planning scene (see :meth:`place_step`)."""
        T_goal = T_goal_part @ T_part_tcp
        if hangs:
            u = T_goal_part[:3, 3] - T_parent[:3, 3]
            u[2] = 0.0
            u /= max(float(np.linalg.norm(u)), 1e-9)
            start, reach, finish = T_goal_part, T_goal, [("line", T_goal)]
            least = APPROACH_M
        else:
            u = np.array([-1.0, 0.0, 0.0])
            start = T_goal_part.copy()
            start[:3, 3] += T_goal_part[:3, 1] * APPROACH_M
            reach = start @ T_part_tcp
            finish = [("line", reach), ("line", T_goal)]
            least = 0.0
        t = np.cross(np.array([0.0, 0.0, 1.0]), u)
        sides = [("the usual way", u), ("turned 45 deg from the usual way", (u + t) / math.sqrt(2)),
                 ("turned -45 deg from the usual way", (u - t) / math.sqrt(2)),
                 ("turned 90 deg from the usual way", t), ("turned -90 deg from the usual way", -t)]
        out = []
        for side, d in sides:
            T_out = reach.copy()
            T_out[:3, 3] += d * max(least, self._out_offset(start, c.child, c.parent, d))
            out.append((side, T_out, finish))
        return out

    def _join(self, part: str, parent: str) -> tuple[bool, str, float, int]:
        """While the fingers still hold it: form the joint (a fixed constraint to the parent at
        the pose where the child is) if ``part`` lies within the tolerance of a free reference
        slot **and** touches its parent there (their collision shapes at most JOIN_CONTACT_M
        apart, pybullet's closest points).  Returns ``(joined, slot, gap [m] (negative: overlap;
        inf: farther than SEAT_MAX_M), the closest points within JOIN_CONTACT_M)``."""
        slot, pos_err, ori_err = self.slot_error(part)
        gap = gap_m(self.p, self.ids[part], self.ids[parent], SEAT_MAX_M)[0]
        points = gap_m(self.p, self.ids[part], self.ids[parent], JOIN_CONTACT_M)[1]
        if (slot and pos_err <= self.reference.tolerance_position_m and ori_err <= self.reference.tolerance_orientation_deg
                and gap <= JOIN_CONTACT_M):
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
            return True, slot, gap, points
        return False, slot, gap, points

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
    def run(self, stop_early: bool = False) -> RunResult:
        """Every step in order, then the settled cell measured; ``stop_early``: stop at the
        first step that fails (not placed, not joined, or it knocked a part), as a trial of an
        order does (see :mod:`skills.placement.trials`)."""
        self._taken: set[str] = set()
        # every part but the root, from start to end: waiting on the table or in a rack, or
        # already placed; not the one being placed, nor one already reported (knocked, fallen)
        watched = [n for n in self.ids if n != self.plan.root]
        self.result.watched = sorted(watched)
        self.result.reordered = self.reordered
        for c in self.plan.ordered_constraints():
            others = [n for n in watched if n != c.child]
            before = {n: self.T_world(n) for n in others}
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
            for k in knocked(before, {n: self.T_world(n) for n in others}, c.child):
                self.result.knocked.append(k.as_dict())
                watched.remove(k.part)  # reported once
            if result.fallen or not result.joined:
                watched = [n for n in watched if n != c.child]  # reported as fallen; it may still roll
                if stop_early:
                    break
            if stop_early and self.result.knocked:
                break
        self.cell.hold(SETTLE_S)
        # measure every placed part against the slot it took (or the nearest one)
        taken_by = {r.part: r.slot for r in self.result.parts}
        parents = {c.child: c.parent for c in self.plan.constraints}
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
            parent = parents.get(r.part)
            if r.joined and parent in self.ids:  # still touching its parent after the cell settled
                r.settled_contact_mm = 1000.0 * gap_m(self.p, self.ids[r.part], self.ids[parent], SEAT_MAX_M)[0]
            r.fallen = (r.position_error_mm > 1000.0 * self.reference.tolerance_position_m
                        or r.orientation_error_deg > self.reference.tolerance_orientation_deg)
        # last (it moves bodies for a query and back): parts inside each other beyond their design
        self.result.penetrating = [x.as_dict() for x in penetrations(self.p, self.ids, self._designed_overlaps())]
        self.result.robot_contacts = dict(sorted(self.monitor.counts.items()))
        self.result.sim_time_s = self.cell.sim_time_s
        return self.result

    def _designed_overlaps(self) -> dict[tuple[str, str], float]:
        """Per joined (child, parent), sorted by name: how deep they overlap with the child
        exactly at its slot, turned about its free axis as it was placed (see ``watch``).  The
        child is put there for the query and put back: nothing is stepped in between."""
        out: dict[tuple[str, str], float] = {}
        by_child = {c.child: c for c in self.plan.constraints}
        for r in self.result.parts:
            c = by_child.get(r.part)
            slot = next((s for s in self.reference.slots if s.ref_id == r.slot), None)
            if not r.joined or c is None or slot is None or c.parent not in self.ids:
                continue
            T_ref = slot.matrix()
            free = c.dof.free_rotation_axes()
            if free:
                T_ref = T_ref @ _T(_rot(free[0], math.radians(r.goal_rotation_deg)), (0, 0, 0))
            T_parent = self.T_world_root if c.parent == self.plan.root else self.T_world(c.parent)
            body = self.ids[r.part]
            pos, orn = self.p.getBasePositionAndOrientation(body)
            T_com = T_parent @ T_ref @ _T(np.eye(3), self.com[r.part])
            self.p.resetBasePositionAndOrientation(body, T_com[:3, 3].tolist(), _quat_xyzw(T_com[:3, :3]))
            key = (min(r.part, c.parent), max(r.part, c.parent))
            out[key] = depth_m(self.p, body, self.ids[c.parent])
            self.p.resetBasePositionAndOrientation(body, pos, orn)
        return out

    def close(self) -> None:
        self.scene.close()
        self.cell.close()
        self._tmp.cleanup()
