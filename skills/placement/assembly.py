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
    RELEASE_SETTLE_S,
    SETTLE_S,
    PlacementError,
    _quat_xyzw,
    _rot,
)
from skills.placement.motions import Motions
from skills.placement.records import PartResult, RunResult
from skills.placement.watch import depth_m, knocked, penetrations


class Assembly(Motions):
    """A plan's product in the cell: the fixture, the parts, and the robot's pick and place."""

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
