"""The headless planning scene: the robot and boxes for the obstacles and the carried part."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np
import pybullet

from skills.placement.geometry import (
    F64,
    HELD_MARGIN_M,
    JOIN_GAP_M,
    SCENE_MARGIN_M,
    _quat_xyzw,
)
from skills.quiet import native_quiet


class PlanningScene:
    """A second, headless pybullet client with the robot and boxes for the obstacles, to check
    planned trajectories for collisions before they run (the live cell is never teleported).
    A carried part is a box that follows the TCP."""

    def __init__(self, folder: Path, kin: Any):
        from pybullet_utils.bullet_client import BulletClient

        from skills.cell.gripper import write_robot_urdf
        from skills.motion import JOINT_NAMES

        self.kin = kin
        with native_quiet():  # pybullet's argv[0]= banner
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
