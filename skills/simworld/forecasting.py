"""The cell's forecast of the speed whole-body safety will allow along a move, before it is
planned (:mod:`skills.safety.forecast`; installed as :attr:`skills.cell.Cell.speed_forecast`).

For a move through joint waypoints: the joint path sampled at :data:`SAMPLES_PER_SEGMENT`
points per segment (straight in joint space: ruckig's phase-synchronised moves and a toppra path
through two waypoints are; a longer toppra spline stays within the capsules' margin of it);
at each sample the robot's enclosing capsules (:mod:`skills.simworld.robot_capsules`) of the arm
links posed by the kinematics, the gripper's palm and fingers (the monitor's own capsules, where
they sit relative to the tool now) and one around each carried part; and their velocities per
unit joint speed (:class:`skills.safety.forecast.Levers`); the person's body as it stands, and as it will stand
with each hand where the person's current step puts it (and half-way there), every predicted
hand and arm counted as clamped (it is going to a surface or a part); the payload as the
monitor counts it.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import NDArray

from skills.cell.gripper import GRIPPER
from skills.human import Insert, Pick, Place, ReachInto, Receive
from skills.human.body import _pose, body_parts
from skills.human.commands import HANDS
from skills.motion.online import LOOKAHEAD_S
from skills.safety.forecast import BodyCapsule, Forecast, Levers, forecast
from skills.simworld.proximity import CLAMP_CHECK_RANGE_M, CLAMP_GAP_M

#: Samples of the joint path per waypoint segment.
SAMPLES_PER_SEGMENT = 8
#: The arm links whose enclosing capsules are posed along the path (the base and shoulder barely
#: move towards the person).
ARM_LINKS = ("upper_arm_link", "forearm_link", "wrist_1_link", "wrist_2_link", "wrist_3_link")
#: The gripper's links, whose enclosing capsules move with the tool frame during a move.
GRIPPER_LINKS = ("gripper_palm", "finger_left", "finger_right")
#: Joint step [rad] of the finite differences that give the capsules' speeds per joint speed.
LEVER_STEP_RAD = 1e-5
_TABLE_TOP_M = 0.0


def _frame(link_state: Any) -> NDArray[np.float64]:
    """The 4x4 world pose of a pybullet link state's URDF link frame."""
    T = np.eye(4)
    x, y, z, w = link_state[5]
    T[:3, :3] = [[1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
                 [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
                 [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)]]
    T[:3, 3] = link_state[4]
    return T


class _Hand:
    def __init__(self, position: NDArray[np.float64]) -> None:
        self.position = position


class CellForecast:
    """``forecast(waypoints) -> cap or None`` for a cell under whole-body safety
    (``world``: its :class:`skills.simworld.safety_setup.CellSafety`; see the module doc);
    ``forecasts``: every forecast made, in order."""

    def __init__(self, world: Any) -> None:
        self.world = world
        self.forecasts: list[Forecast] = []
        capsules = {c.name: c for c in world.proximity.link_capsules}
        self._links = [capsules[n] for n in ARM_LINKS if n in capsules]
        self._hand = [capsules[n] for n in GRIPPER_LINKS if n in capsules]

    def __call__(self, waypoints: NDArray[np.float64]) -> float | None:
        fc = self.forecast(np.asarray(waypoints, dtype=float))
        self.forecasts.append(fc)
        return fc.cap

    # ------------------------------------------------------------------ inputs
    def samples(self, waypoints: NDArray[np.float64]) -> NDArray[np.float64]:
        """The joint path (n, 6) [rad] sampled straight between the waypoints."""
        return self.path(waypoints)[0]

    @staticmethod
    def path(waypoints: NDArray[np.float64]) -> tuple[NDArray[np.float64], NDArray[np.int_], NDArray[np.float64]]:
        """The joint path (K, 6) [rad] sampled straight between the waypoints, the segment whose
        direction each sample moves along (the last sample: the last segment's) and the
        segments' unit directions (S, 6); a segment without length keeps a zero direction."""
        out, segs = [waypoints[:1]], [0]
        for i, (q0, q1) in enumerate(zip(waypoints[:-1], waypoints[1:], strict=True)):
            s = np.linspace(0.0, 1.0, SAMPLES_PER_SEGMENT + 1)[1:, None]
            out.append(q0 + s * (q1 - q0))
            segs += [i] * (SAMPLES_PER_SEGMENT - 1) + [min(i + 1, len(waypoints) - 2)]
        steps = np.diff(waypoints, axis=0)
        norms = np.linalg.norm(steps, axis=1)
        dirs = np.where(norms[:, None] > 0, steps / np.maximum(norms, 1e-300)[:, None], 0.0)
        return np.vstack(out), np.array(segs), dirs

    def _setup(self) -> tuple[list[tuple[NDArray[np.float64], NDArray[np.float64]]], list[float]]:
        """The capsules fixed to the tool frame, as ``(a, b)`` end points [m] in it: the
        gripper's (its palm and fingers, as the monitor's proximity fits and poses them, where
        they are now) and a point at the middle of each carried part; and every capsule's radius
        [m]: the tool point (0), those, then the arm links."""
        cell = self.world.cell
        p = cell.p
        T_wt = _frame(p.getLinkState(cell.robot_id, cell.tcp_link, computeForwardKinematics=True))
        T_tw = np.linalg.inv(T_wt)
        fixed: list[tuple[NDArray[np.float64], NDArray[np.float64]]] = []
        radii = [0.0]
        for c in self._hand:
            T = T_tw @ _frame(p.getLinkState(cell.robot_id, c.link, computeForwardKinematics=True))
            fixed.append((T[:3, :3] @ np.asarray(c.a) + T[:3, 3], T[:3, :3] @ np.asarray(c.b) + T[:3, 3]))
            radii.append(c.radius)
        for name in self.world._carried_bodies():
            mid = cell.part_position(name) + np.array([0.0, 0.0, 0.5 * cell.part_types[name].size[2]])
            at = T_tw[:3, :3] @ mid + T_tw[:3, 3]
            fixed.append((at, at))
            radii.append(0.5 * float(np.linalg.norm(cell.part_types[name].size)))
        radii += [c.radius for c in self._links]
        return fixed, radii

    def _pose(self, q: NDArray[np.float64], fixed: list[tuple[NDArray[np.float64], NDArray[np.float64]]]) -> tuple[
            NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]:
        """End points (J, 3) [m] and frame rotations (J, 3, 3) of the capsules at ``q`` [rad]."""
        cell = self.world.cell
        kin, T_wb = cell.kin, cell.T_world_base
        j_n = 1 + len(fixed) + len(self._links)
        a, b, rot = np.empty((j_n, 3)), np.empty((j_n, 3)), np.empty((j_n, 3, 3))
        tcp = T_wb @ kin.fk(q)
        R, t = tcp[:3, :3], tcp[:3, 3]
        a[0], b[0], rot[0] = t, t, R
        for i, (fa, fb) in enumerate(fixed, start=1):
            a[i], b[i], rot[i] = R @ fa + t, R @ fb + t, R
        for i, c in enumerate(self._links, start=1 + len(fixed)):
            T = T_wb @ kin.frame_pose(q, c.name)
            a[i] = T[:3, :3] @ np.asarray(c.a) + T[:3, 3]
            b[i] = T[:3, :3] @ np.asarray(c.b) + T[:3, 3]
            rot[i] = T[:3, :3]
        return a, b, rot

    def robot_capsules(self, qs: NDArray[np.float64]) -> tuple[NDArray[np.float64], NDArray[np.float64], list[float]]:
        """End points (K, J, 3) and radii (J,) of the robot's capsules at each sample: the tool
        point first (a capsule of radius 0), then the gripper's and the carried parts', then
        the arm links."""
        fixed, radii = self._setup()
        posed = [self._pose(q, fixed) for q in qs]
        return np.array([p[0] for p in posed]), np.array([p[1] for p in posed]), radii

    def levers(self, qs: NDArray[np.float64], segments: NDArray[np.int_], directions: NDArray[np.float64],
               tool_path: NDArray[np.float64]) -> Levers:
        """The capsules' velocities per unit joint speed at each sample along each segment's
        direction (by finite differences of :data:`LEVER_STEP_RAD`), for
        :func:`skills.safety.forecast.point_ratios`."""
        fixed, radii = self._setup()
        k_n, s_n, j_n = len(qs), len(directions), len(radii)
        v_a = np.zeros((k_n, s_n, j_n, 3))
        omega = np.zeros_like(v_a)
        for k, q in enumerate(qs):
            a0, _, r0 = self._pose(q, fixed)
            for s, u in enumerate(directions):
                a1, _, r1 = self._pose(q + LEVER_STEP_RAD * u, fixed)
                v_a[k, s] = (a1 - a0) / LEVER_STEP_RAD
                rel = np.einsum("jab,jcb->jac", r1, r0)  # R1 R0^T = I + [w eps]x
                omega[k, s] = 0.5 * np.stack([rel[:, 2, 1] - rel[:, 1, 2], rel[:, 0, 2] - rel[:, 2, 0],
                                              rel[:, 1, 0] - rel[:, 0, 1]], axis=1) / LEVER_STEP_RAD
        tool = np.linalg.norm(v_a[np.arange(k_n), segments, 0], axis=1)
        reach = LOOKAHEAD_S * self.world.cell.limits.tool_speed
        return Levers(v_a, omega, tool, segments, tool_path, reach)

    def hand_targets(self) -> dict[str, NDArray[np.float64]]:
        """Where the person's running step puts each hand [m] (grasp points)."""
        world = self.world
        out: dict[str, NDArray[np.float64]] = {}
        for cmd in world.person_commands():
            hand = getattr(cmd, "hand", None)
            if hand not in HANDS or hand in out:
                continue
            if isinstance(cmd, Pick):
                body = cmd.part
                size = world.cell.part_types[body].size
                out[hand] = world.cell.part_position(body) + np.array([0.0, 0.0, 0.5 * size[2]])
            elif isinstance(cmd, Place | Receive):
                out[hand] = np.asarray(cmd.position, dtype=float)
            elif isinstance(cmd, Insert):
                out[hand] = world.cell.part_position(cmd.onto) + np.asarray(cmd.offset, dtype=float)
            elif isinstance(cmd, ReachInto):
                out[hand] = np.asarray(cmd.target, dtype=float)
        return out

    def bodies(self) -> list[BodyCapsule]:
        """The body now (clamped as the proximity judges a part near the table) and with each
        hand at its target and half-way there (clamped)."""
        human = self.world.human
        now = body_parts(human)
        out = [BodyCapsule.of(p, self._near_table(p)) for p in now]
        targets = self.hand_targets()
        for hand, target in sorted(targets.items(), key=lambda kv: kv[0]):
            here = np.asarray(human.hands[hand].position, dtype=float)
            for goal in (0.5 * (here + target), target):
                hands = {h: _Hand(goal if h == hand else np.asarray(human.hands[h].position, dtype=float))
                         for h in HANDS}
                for p in _pose(human.layout, hands):
                    if p.name.startswith(hand + "_"):
                        out.append(BodyCapsule.of(p, True))
        return out

    @staticmethod
    def _near_table(p: Any) -> bool:
        low = min(p.a[2], p.b[2]) - p.radius
        return bool(low <= _TABLE_TOP_M + CLAMP_GAP_M)

    # ------------------------------------------------------------------ forecast
    def forecast(self, waypoints: NDArray[np.float64]) -> Forecast:
        world = self.world
        qs, segments, directions = self.path(waypoints)
        a, b, radii = self.robot_capsules(qs)
        tool_path = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(a[:, 0], axis=0), axis=1))])
        levers = self.levers(qs, segments, directions, tool_path)
        payload = GRIPPER.palm_mass + 2 * GRIPPER.finger_mass + sum(
            float(world.cell.part_types[c].mass) for c in world._carried_bodies())
        return forecast(world.monitor, a, b, radii, self.bodies(), payload, world.cell.limits.tool_speed,
                        levers, CLAMP_CHECK_RANGE_M)


__all__ = ["ARM_LINKS", "GRIPPER_LINKS", "SAMPLES_PER_SEGMENT", "CellForecast"]
