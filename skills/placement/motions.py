"""The robot's motions in the placement cell: IK, straight and joint moves, transfers, grasps."""

from __future__ import annotations

import math

import numpy as np
import pybullet

from knowledge.plans import Constraint
from knowledge.plans.reference import (
    pose,
)
from skills.cell import GRIPPER, ExecutionReport
from skills.motion import (
    HOME_Q,
    IKError,
    Limits,
    MotionError,
    Trajectory,
    plan_path,
    plan_point_to_point,
)
from skills.placement.geometry import (
    _T,
    BESIDE_M,
    CLEARANCE_M,
    DOF_STEP_RAD,
    F64,
    FIXTURE_XY,
    LINE_POINTS,
    LINE_STEP_M,
    MAX_JOINT_STEP_RAD,
    NEAR_XY,
    RAY_START_M,
    SAFE_HEIGHT_M,
    SIDE_GRASP_DEPTH_M,
    SIDE_GRASP_FROM_END_M,
    TOP_GRASP_DEPTH_M,
    TRANSFER_LIFTS_M,
    Move,
    PlacementError,
    _corners,
    _rot,
    _slerp,
)
from skills.placement.layout import Layout
from skills.placement.records import trajectory_record


class Motions(Layout):
    """Planning, checking and running the robot's motions, and gripping."""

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

    def _run(self, traj: Trajectory, part: str, phase: str, cap: float | None = None) -> ExecutionReport:
        """Execute ``traj`` (planned at the tool-speed ``cap`` [m/s] that safety's forecast gave,
        or None: at the cell's limit) and log its record."""
        report = self.cell.drive(self.cell.execute_steps(traj, cap))
        self.result.trajectories.append(trajectory_record(report, part, phase))
        return report

    def _safe_limits(self, waypoints: F64) -> tuple[Limits, float | None]:
        """The limits to plan a move through joint ``waypoints`` (n, 6) [rad] at: the cell's, with
        the tool speed capped where the whole-body monitor's forecast allows less along them
        (the person present, :mod:`skills.simworld.forecasting`), and that cap (None: the limit)."""
        return self.cell._planning_limits(np.asarray(waypoints, dtype=float))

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
        for extra in TRANSFER_LIFTS_M:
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
                wps = np.array([q_now] + list(m.waypoints[1:]))
                limits, cap = self._safe_limits(wps)
                traj = plan_path(wps, limits, self.cell.kin)
            else:
                limits, cap = self._safe_limits(np.array([q_now, m.waypoints[-1]]))
                traj = plan_point_to_point(q_now, m.waypoints[-1], limits, self.cell.kin)
            hit = self.scene.first_collision(traj.q, touch_parent=touch_parent_last and i == len(moves) - 1,
                                             held_may_touch=held_may_touch)
            if hit:
                raise PlacementError(f"re-planned from the measured joints, the robot would touch {hit}")
            self._run(traj, part, phase, cap)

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
        self.cell.carry_rigidly(body, True)
        self._held = (part, cid)
        self.monitor.held = body
        return True, ""

    def _release(self) -> None:
        if self._held is not None:
            self.cell.carry_rigidly(self.ids[self._held[0]], False)
            self.p.removeConstraint(self._held[1])
            self._held = None
        self.cell.set_gripper(GRIPPER.max_gap)
        self.monitor.held = None
        self.scene.drop()

    def _grasp_pose(self, part: str, other_edge: bool = False) -> F64:
        """``T_world_tcp`` for picking ``part`` where it stands: a leg from above across its
        section below its free end; a hanging child (the back) at its side edge nearest the
        robot (``other_edge``: the opposite one), across its thickness, the edge found by a ray
        along the tool axis."""
        g = self._geometry(part)
        T = self.T_world(part)
        lo, hi = np.array(g.bbox_min_m), np.array(g.bbox_max_m)
        c = next((c for c in self.plan.constraints if c.child == part), None)
        if c is not None and self._hangs(c):
            thin = int(np.argmin(hi - lo))
            across = 0 if thin == 2 else 2
            sign = 1.0 if T[0, across] < 0 else -1.0  # the end of this body axis nearest the robot
            if other_edge:
                sign = -sign
            z_tool = -sign * T[:3, across]
            centre = (lo + hi) / 2.0
            centre[1] = lo[1] + SIDE_GRASP_FROM_END_M
            outside = centre.copy()
            # from just outside its box (farther out, the ray can meet the fixture or another part first)
            outside[across] = sign * (float(max(-lo[across], hi[across])) + RAY_START_M)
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
