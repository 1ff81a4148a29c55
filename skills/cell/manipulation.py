"""Pick and place in the simulated cell: grasping (checked by contact and finger gap),
carrying by a fixed constraint, setting down and retreating, as control-period generators."""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np
import pybullet
from numpy.typing import NDArray

from skills.cell.gripper import GRIPPER
from skills.cell.types import ExecutionReport, GraspResult, PartTypeLike, PickPlaceResult, Steps
from skills.motion.validation import as_vector

if TYPE_CHECKING:
    from pybullet_utils.bullet_client import BulletClient

    from skills.motion import Kinematics

#: Height of the approach and retreat points above grasp and place poses [m].
APPROACH_HEIGHT_M = 0.10
#: Transfer height of the TCP above the table [m].
TRANSFER_HEIGHT_M = 0.25
#: Straight descents are tracked through this many IK points.
DESCENT_POINTS = 5
#: A grasp holds when the finger gap is within this of the part's width [m] ...
GRASP_GAP_TOLERANCE_M = 0.004
#: ... and both fingers touch the part.
#: Part extents along the finger axis must not exceed the stroke minus this clearance [m].
GRASP_CLEARANCE_M = 0.01
#: Sim time allowed for the fingers to close or open [s].
GRIPPER_TIMEOUT_S = 1.0
#: A held part that sits more than this [m] from where its grasp put it in the gripper (it was
#: knocked there, e.g. by a part a person carried past it) is carried by where it sits.
GRASP_SLIP_TOLERANCE_M = 0.005


class PickAndPlace:
    """The pick-and-place motions of :class:`skills.cell.Cell` (a mixin: the cell provides the
    client, the bodies, the joint state and the arm's motions declared below)."""

    p: BulletClient
    kin: Kinematics
    robot_id: int
    tcp_link: int
    finger_joints: list[int]
    part_ids: dict[str, int]
    part_types: dict[str, PartTypeLike]
    T_world_base: NDArray[np.float64]
    sim_time_s: float
    _held: tuple[str, int] | None
    _gap_cmd: float
    _q_cmd: NDArray[np.float64]

    if TYPE_CHECKING:
        def finger_gap(self) -> float: ...
        def joint_state(self) -> tuple[NDArray[np.float64], NDArray[np.float64]]: ...
        def part_position(self, name: str) -> NDArray[np.float64]: ...
        def robot_may_grasp(self, part: str) -> bool: ...
        def _send(self, q: NDArray[np.float64], dq: NDArray[np.float64]) -> None: ...
        def hold_steps(self, duration_s: float) -> Steps[None]: ...
        def move_through_steps(self, positions: list[NDArray[np.float64]]) -> Steps[ExecutionReport]: ...

    def _line(self, a: NDArray[np.float64], b: NDArray[np.float64]) -> list[NDArray[np.float64]]:
        return [a + (b - a) * k / (DESCENT_POINTS - 1) for k in range(1, DESCENT_POINTS)]

    def _grasp_height(self, part: str) -> float:
        """TCP height above a part's bottom when grasping it [m]."""
        h = self.part_types[part].size[2]
        return max(h / 2.0, GRIPPER.tip_to_tcp + 0.003)

    def set_gripper_steps(self, gap_m: float) -> Steps[float]:
        """Command the finger gap [m], hold the arm until the fingers stop; return the gap [m]."""
        self._gap_cmd = float(np.clip(gap_m, 0.0, GRIPPER.max_gap))
        last = self.finger_gap()
        t_end = self.sim_time_s + GRIPPER_TIMEOUT_S
        still = 0
        while self.sim_time_s < t_end:
            self._send(self._q_cmd, np.zeros(6))
            yield
            gap = self.finger_gap()
            still = still + 1 if abs(gap - last) < 1e-5 else 0
            last = gap
            if still >= 5:
                break
        return self.finger_gap()

    def check_grasp(self, part: str) -> GraspResult:
        """Is ``part`` between both fingers, touching each, at a gap matching its width?"""
        body = self.part_ids[part]
        contact = [
            len(self.p.getContactPoints(bodyA=self.robot_id, bodyB=body, linkIndexA=link)) > 0
            for link in self.finger_joints
        ]
        gap = self.finger_gap()
        width = self.part_types[part].size[0]
        reasons = []
        if not all(contact):
            reasons.append("finger(s) not touching the part: "
                           + ", ".join(s for s, c in zip(("left", "right"), contact, strict=True) if not c))
        if abs(gap - width) > GRASP_GAP_TOLERANCE_M:
            reasons.append(f"finger gap {gap * 1000:.1f} mm, part width {width * 1000:.1f} mm")
        return GraspResult(not reasons, part, gap, width, contact[0], contact[1], "; ".join(reasons))

    def pick_steps(self, part: str, at: NDArray[np.float64] | tuple[float, ...] | None = None) -> Steps[PickPlaceResult]:
        """Pick ``part`` from where it is believed to be (``at``, bottom centre [m]; default:
        where the simulator has it). Fails (ok=False) when the grasp does not hold the part."""
        if part not in self.part_ids:
            raise KeyError(f"unknown part '{part}'; parts: {sorted(self.part_ids)}")
        if self._held is not None:
            return PickPlaceResult(False, part, f"already holding '{self._held[0]}'", None)
        width = self.part_types[part].size[0]
        if width > GRIPPER.max_gap - GRASP_CLEARANCE_M or not self.robot_may_grasp(part):
            return PickPlaceResult(False, part, f"the robot cannot grasp '{part}' (width {width} m)", None)
        base = self.part_position(part) if at is None else as_vector("at", at, 3)
        grasp = base + np.array([0.0, 0.0, self._grasp_height(part)])
        above = grasp + np.array([0.0, 0.0, APPROACH_HEIGHT_M])
        reports = []
        (yield from self.set_gripper_steps(GRIPPER.max_gap))
        reports.append((yield from self.move_through_steps([above])))
        reports.append((yield from self.move_through_steps(self._line(above, grasp))))
        (yield from self.set_gripper_steps(0.0))
        result = self.check_grasp(part)
        if not result.ok:
            (yield from self.set_gripper_steps(GRIPPER.max_gap))
            reports.append((yield from self.move_through_steps(self._line(grasp, above))))
            return PickPlaceResult(False, part, "grasp failed: " + result.reason, result, tuple(reports))
        self._attach(part)
        reports.append((yield from self.move_through_steps(self._line(grasp, above))))
        still = self.check_grasp(part)
        if not still.ok:
            self._detach()
            return PickPlaceResult(False, part, "part slipped while lifting: " + still.reason, still, tuple(reports))
        return PickPlaceResult(True, part, "", result, tuple(reports))

    def carry_to_steps(self, bottom_center: NDArray[np.float64] | tuple[float, ...]) -> Steps[PickPlaceResult]:
        """Carry the held part, over the transfer height, down until its bottom centre is at
        ``bottom_center`` [m] (2 mm above, to set it down), and keep holding it."""
        if self._held is None:
            return PickPlaceResult(False, "", "not holding a part", None)
        part = self._held[0]
        target = as_vector("bottom_center", bottom_center, 3)
        q_now, _ = self.joint_state()
        p_now = (self.T_world_base @ self.kin.fk(q_now))[:3, 3]
        release = target + self.grip_offset(part, p_now) + np.array([0.0, 0.0, 0.002])
        above = release + np.array([0.0, 0.0, APPROACH_HEIGHT_M])
        high = max(TRANSFER_HEIGHT_M, p_now[2], above[2])
        lift = np.array([p_now[0], p_now[1], high])
        over = np.array([above[0], above[1], high])
        reports = [(yield from self.move_through_steps([lift, over, above])),
                   (yield from self.move_through_steps(self._line(above, release)))]
        return PickPlaceResult(True, part, "", None, tuple(reports))

    def grip_offset(self, part: str, tcp: NDArray[np.float64]) -> NDArray[np.float64]:
        """The TCP's position relative to the held ``part``'s bottom centre [m] (the tool
        points down): the grasp's, unless the part sits more than
        :data:`GRASP_SLIP_TOLERANCE_M` from it in the gripper; then where it sits."""
        planned = np.array([0.0, 0.0, self._grasp_height(part)])
        seated = np.asarray(tcp, dtype=float) - self.part_position(part)
        return seated if float(np.linalg.norm(seated - planned)) > GRASP_SLIP_TOLERANCE_M else planned

    def release_steps(self, retreat_m: float = APPROACH_HEIGHT_M) -> Steps[PickPlaceResult]:
        """Let go of the held part (open the fingers) and retreat ``retreat_m`` [m] upwards."""
        part = self._held[0] if self._held is not None else ""
        self._detach()
        (yield from self.set_gripper_steps(GRIPPER.max_gap))
        q_now, _ = self.joint_state()
        p_now = (self.T_world_base @ self.kin.fk(q_now))[:3, 3]
        reports = [(yield from self.move_through_steps(self._line(p_now, p_now + np.array([0.0, 0.0, retreat_m]))))]
        (yield from self.hold_steps(0.2))
        return PickPlaceResult(True, part, "", None, tuple(reports))

    def place_steps(self, bottom_center: NDArray[np.float64] | tuple[float, ...]) -> Steps[PickPlaceResult]:
        """Put the held part down with its bottom centre at ``bottom_center`` [m] and retreat."""
        carried = (yield from self.carry_to_steps(bottom_center))
        if not carried.ok:
            return carried
        released = (yield from self.release_steps())
        return PickPlaceResult(True, carried.part, "", None, carried.reports + released.reports)

    def pick_and_place_steps(self, part: str, bottom_center: NDArray[np.float64] | tuple[float, ...]) -> Steps[PickPlaceResult]:
        """Pick ``part`` where it lies and place it at ``bottom_center`` [m]."""
        picked = (yield from self.pick_steps(part))
        if not picked.ok:
            return picked
        placed = (yield from self.place_steps(bottom_center))
        return PickPlaceResult(placed.ok, part, placed.reason, picked.grasp, picked.reports + placed.reports)

    def _attach(self, part: str) -> None:
        """Carry the grasped part rigidly with the TCP (the grasp was checked first)."""
        body = self.part_ids[part]
        tcp = self.p.getLinkState(self.robot_id, self.tcp_link)
        pos, orn = self.p.getBasePositionAndOrientation(body)
        inv_pos, inv_orn = self.p.invertTransform(tcp[4], tcp[5])
        rel_pos, rel_orn = self.p.multiplyTransforms(inv_pos, inv_orn, pos, orn)
        cid = self.p.createConstraint(
            self.robot_id, self.tcp_link, body, -1, pybullet.JOINT_FIXED, [0, 0, 0],
            parentFramePosition=rel_pos, childFramePosition=[0, 0, 0],
            parentFrameOrientation=rel_orn, childFrameOrientation=[0, 0, 0, 1],
        )
        self.p.changeConstraint(cid, maxForce=200.0)
        self._held = (part, cid)

    def carry_rigidly(self, body: int, on: bool) -> None:
        """While a fixed constraint carries ``body`` (``on``): no finger-part collisions, the
        fingers held at their measured gap.  Gripped by both fingers and the constraint at
        once, the part is held twice over, the solver never converges and the fingers' contact
        forces shake the wrist: the measured joint speed ran up to 1.5 x the commanded one in
        the last periods of a move, and the whole-body monitor's speed ratio above 1
        (docs/safety.md).  ``on=False`` (before the constraint goes): the collisions and the
        gripper's command back (the fingers press again)."""
        if on:
            self._grip_cmd = self._gap_cmd
            self._gap_cmd = self.finger_gap()
        else:
            self._gap_cmd = getattr(self, "_grip_cmd", self._gap_cmd)
        for link in self.finger_joints:
            self.p.setCollisionFilterPair(self.robot_id, body, link, -1, int(not on))

    def _detach(self) -> None:
        if self._held is not None:
            self.p.removeConstraint(self._held[1])
            self._held = None
