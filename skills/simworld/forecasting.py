"""The cell's forecast of the speed whole-body safety will allow along a move, before it is
planned (:mod:`skills.safety.forecast`; installed as :attr:`skills.cell.Cell.speed_forecast`).

For a move through joint waypoints: the joint path sampled at :data:`SAMPLES_PER_SEGMENT`
points per segment (straight in joint space: ruckig's phase-synchronised moves and a toppra path
through two waypoints are; a longer toppra spline stays within the capsules' margin of it);
at each sample the robot's enclosing capsules (:mod:`skills.simworld.robot_capsules`) of the arm
links posed by the kinematics, one capsule around the gripper and one around each carried part
(where it sits relative to the tool now); the person's body as it stands, and as it will stand
with each hand where the person's current step puts it (and half-way there), every predicted
hand and arm counted as clamped (it is going to a surface or a part); the payload as the
monitor counts it.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import NDArray

from skills.cell.gripper import GRIPPER
from skills.human import Insert, Pick, Place, Receive
from skills.human.body import _pose, body_parts
from skills.human.commands import HANDS
from skills.safety.forecast import BodyCapsule, Forecast, forecast
from skills.simworld.proximity import CLAMP_GAP_M

#: Samples of the joint path per waypoint segment.
SAMPLES_PER_SEGMENT = 8
#: The arm links whose enclosing capsules are posed along the path (the base and shoulder barely
#: move towards the person).
ARM_LINKS = ("upper_arm_link", "forearm_link", "wrist_1_link", "wrist_2_link", "wrist_3_link")
#: A capsule from the flange to the tool point around the palm and the fingers [m]: the palm's
#: half-diagonal (0.14 x 0.05 m box).
GRIPPER_RADIUS_M = 0.075
_TABLE_TOP_M = 0.0


class _Hand:
    def __init__(self, position: NDArray[np.float64]) -> None:
        self.position = position


class CellForecast:
    """``forecast(waypoints) -> cap or None`` for a :class:`skills.simworld.SimWorld` under
    whole-body safety (see the module doc); ``forecasts``: every forecast made, in order."""

    def __init__(self, world: Any) -> None:
        self.world = world
        self.forecasts: list[Forecast] = []
        capsules = {c.name: c for c in world.proximity.link_capsules}
        self._links = [capsules[n] for n in ARM_LINKS if n in capsules]

    def __call__(self, waypoints: NDArray[np.float64]) -> float | None:
        fc = self.forecast(np.asarray(waypoints, dtype=float))
        self.forecasts.append(fc)
        return fc.cap

    # ------------------------------------------------------------------ inputs
    def samples(self, waypoints: NDArray[np.float64]) -> NDArray[np.float64]:
        """The joint path (n, 6) [rad] sampled straight between the waypoints."""
        out = [waypoints[:1]]
        for q0, q1 in zip(waypoints[:-1], waypoints[1:], strict=True):
            s = np.linspace(0.0, 1.0, SAMPLES_PER_SEGMENT + 1)[1:, None]
            out.append(q0 + s * (q1 - q0))
        return np.vstack(out)

    def robot_capsules(self, qs: NDArray[np.float64]) -> tuple[NDArray[np.float64], NDArray[np.float64], list[float]]:
        """End points (K, J, 3) and radii (J,) of the robot's capsules at each sample: the gripper
        first (its ``a`` the tool point), then the carried parts, then the arm links."""
        cell = self.world.cell
        kin, T_wb = cell.kin, cell.T_world_base
        carried = self.world._carried_bodies()
        q_now, _ = cell.joint_state()
        tcp_now = (T_wb @ kin.fk(q_now))[:3, 3]
        offsets, radii = [], [GRIPPER_RADIUS_M]
        for name in carried:
            offsets.append(cell.part_position(name) + np.array([0.0, 0.0, 0.5 * cell.part_types[name].size[2]])
                           - tcp_now)
            radii.append(0.5 * float(np.linalg.norm(cell.part_types[name].size)))
        radii += [c.radius for c in self._links]
        a = np.empty((len(qs), len(radii), 3))
        b = np.empty_like(a)
        for k, q in enumerate(qs):
            tcp = T_wb @ kin.fk(q)
            flange = T_wb @ kin.frame_pose(q, "tool0")
            a[k, 0], b[k, 0] = tcp[:3, 3], flange[:3, 3]
            for i, off in enumerate(offsets, start=1):
                a[k, i] = b[k, i] = tcp[:3, 3] + off
            for i, c in enumerate(self._links, start=1 + len(offsets)):
                T = T_wb @ kin.frame_pose(q, c.name)
                a[k, i] = T[:3, :3] @ np.asarray(c.a) + T[:3, 3]
                b[k, i] = T[:3, :3] @ np.asarray(c.b) + T[:3, 3]
        return a, b, radii

    def hand_targets(self) -> dict[str, NDArray[np.float64]]:
        """Where the person's running step puts each hand [m] (grasp points)."""
        world = self.world
        out: dict[str, NDArray[np.float64]] = {}
        for h in world._humans:
            for cmd in [h.command, *h.commands]:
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
        a, b, radii = self.robot_capsules(self.samples(waypoints))
        payload = GRIPPER.palm_mass + 2 * GRIPPER.finger_mass + sum(
            float(world.cell.part_types[c].mass) for c in world._carried_bodies())
        return forecast(world.monitor, a, b, radii, self.bodies(), payload, world.cell.limits.tool_speed)


__all__ = ["ARM_LINKS", "GRIPPER_RADIUS_M", "SAMPLES_PER_SEGMENT", "CellForecast"]
