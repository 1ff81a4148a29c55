"""The cell in 3D: the UR10 with its gripper, the parts and the simulated person, as viser
draws them, read from the same simulated world that carries out the actions.

:class:`CellView` reads only the world's own accessors (the robot's joints and finger gap,
each part's pose and size, the person's points, the safety monitor's mode and separation), so
no second model of the cell is kept.  The tables (every static box body of the cell that is
not a part) are drawn from the cell's own pybullet bodies, and each surface location (the
fixture, the storage area) as a thin plate with its name at the position the cell gives it.  It redraws on the session thread: after every command,
and while an action runs, from the simulated person's observer hook (called every control
period; the view redraws at most :data:`FRAME_S` apart in wall-clock time, which only paces
the drawing, never the simulation).
"""

from __future__ import annotations

import tempfile
import time
from pathlib import Path
from typing import Any

import numpy as np

#: Least wall-clock time between two redraws while an action runs [s].
FRAME_S = 0.1

#: Where the camera starts, from the middle of the robot and the parts [m].
CAMERA_OFFSET_M = np.array([1.3, -1.3, 1.0])
PART_COLOUR = (200, 140, 60)
PLATE_COLOUR = (90, 98, 110)
#: A surface location's plate: side and thickness [m].
PLATE_M = (0.30, 0.004)
HUMAN_SKIN = (240, 190, 150)
HUMAN_SHIRT = (76, 128, 90)
#: The colour of the safety text per mode of the safety layer.
MODE_WORDS = {
    "free": "free (no one near)",
    "ssm_reduced": "slowed by separation monitoring",
    "stopped": "protective stop",
    "pfl": "power and force limited",
}


def _wxyz(xyzw: Any) -> tuple[float, float, float, float]:
    x, y, z, w = (float(v) for v in xyzw)
    return (w, x, y, z)


class CellView:
    """The cell of a simulated ``world`` (:class:`skills.simworld.SimWorld`) in a viser
    ``server``'s scene under ``root``, and one line about safety in ``status`` (a Markdown
    handle); while an action runs it redraws at most ``frame_s`` [s] apart (``keep_last``:
    see :meth:`observe`)."""

    def __init__(self, server: Any, world: Any, status: Any, root: str = "/cell", frame_s: float = FRAME_S,
                 *, keep_last: bool = False):
        import yourdfpy
        from viser.extras import ViserUrdf

        from skills.cell.gripper import FINGER_JOINTS, write_robot_urdf
        from skills.motion import JOINT_NAMES

        self.server = server
        self.world = world
        self.status = status
        self._last = 0.0
        self._pending: tuple[Any, ...] | None = None  #: read, not drawn yet (see :meth:`observe`)
        self.frame_s = frame_s
        self.keep_last = keep_last
        self._tmp = tempfile.TemporaryDirectory(prefix="cobot-studio-")
        urdf = write_robot_urdf(Path(self._tmp.name), visual=True)
        scene = server.scene
        scene.set_up_direction("+z")
        self.root = scene.add_frame(root, show_axes=False)
        scene.add_grid(f"{root}/floor", width=3.0, height=3.0, cell_size=0.25)
        self._fixed(scene, world, root)
        self.robot = ViserUrdf(server, yourdfpy.URDF.load(str(urdf)), root_node_name=f"{root}/robot")
        names = self.robot.get_actuated_joint_names()
        self._arm = [names.index(n) for n in JOINT_NAMES]
        self._fingers = [names.index(n) for n in FINGER_JOINTS if n in names]
        self._cfg = np.zeros(len(names))
        self.parts = {}
        for name in world.parts.part_names():
            size = tuple(float(v) for v in world.parts.part_size(name))
            # the part's frame is its bottom centre (as the world reports poses); the box hangs
            # from it by half its height
            self.parts[name] = scene.add_frame(f"{root}/parts/{name}", show_axes=False)
            scene.add_box(f"{root}/parts/{name}/box", color=PART_COLOUR, dimensions=size,
                          position=(0.0, 0.0, size[2] / 2.0))
            scene.add_label(f"{root}/parts/{name}/label", name, position=(0.0, 0.0, size[2] + 0.03))
        human = world.human
        lay = human.layout
        scene.add_icosphere(f"{root}/human/head", radius=0.1, color=HUMAN_SKIN,
                            position=tuple(float(v) for v in lay.head()))
        yaw = float(np.arctan2(lay.facing[1], lay.facing[0]))
        scene.add_box(f"{root}/human/chest", color=HUMAN_SHIRT,
                      dimensions=(0.2, 2 * lay.shoulder_half_width, 0.5),
                      position=tuple(float(v) for v in lay.chest()),
                      wxyz=(float(np.cos(yaw / 2)), 0.0, 0.0, float(np.sin(yaw / 2))))
        self.points = {
            name: scene.add_icosphere(f"{root}/human/{name}",
                                      radius=0.05 if name.endswith("_hand") else 0.035,
                                      color=HUMAN_SKIN if name.endswith("_hand") else HUMAN_SHIRT)
            for name in human.points() if name.endswith(("_hand", "_forearm"))
        }
        human.observers.append(self._observe)
        # look at the table from the robot's side, over the shoulder of no one
        centre = np.mean([world.parts.pose(n)[0] for n in self.parts] + [np.zeros(3)], axis=0)
        server.initial_camera.look_at = tuple(float(v) for v in centre)
        server.initial_camera.position = tuple(float(v) for v in centre + CAMERA_OFFSET_M)
        self.update()

    @staticmethod
    def _fixed(scene: Any, world: Any, root: str) -> None:
        """The tables and the surface locations, as the cell has them."""
        cell = world.cell
        p = cell.p
        parts = set(world.parts.part_names())
        for name, body in sorted(cell.bodies.items()):
            if name in parts or p.getDynamicsInfo(body, -1)[0] != 0.0:
                continue
            for shape in p.getVisualShapeData(body):
                if shape[2] != p.GEOM_BOX:
                    continue
                position, orientation = p.getBasePositionAndOrientation(body)
                scene.add_box(f"{root}/fixed/{name}", dimensions=tuple(float(v) for v in shape[3]),
                              color=tuple(int(255 * c) for c in shape[7][:3]),
                              position=tuple(float(v) for v in position), wxyz=_wxyz(orientation))
        side, thick = PLATE_M
        for name, location in sorted(cell.model.locations.items()):
            if location.kind != "surface" or location.position is None:
                continue
            x, y, z = (float(v) for v in cell.location_position(name))
            scene.add_box(f"{root}/surfaces/{name}", dimensions=(side, side, thick), color=PLATE_COLOUR,
                          position=(x, y, z + thick / 2.0))
            scene.add_label(f"{root}/surfaces/{name}/label", str(name), position=(-side / 2.0, -side / 2.0, 0.02))

    def _observe(self, human: Any) -> None:
        self.observe()

    def observe(self) -> None:
        """Draw the world now unless it was drawn less than ``frame_s`` ago; then, with
        ``keep_last``, it is only read, so that :meth:`flush` can still draw it once the world
        is gone (reading costs about 0.1 ms, drawing 2.4 ms)."""
        if time.monotonic() - self._last >= self.frame_s:
            self.update()
        elif self.keep_last:
            self._pending = self._read()

    def flush(self) -> None:
        """Draw the world as last read, if that was not drawn yet (its world may be closed)."""
        if self._pending is not None:
            self._draw(self._pending)

    def show(self, visible: bool) -> None:
        self.root.visible = visible

    def update(self) -> None:
        """Draw the world as it is now (on the session thread, where the world lives)."""
        self._draw(self._read())

    def _read(self) -> tuple[Any, ...]:
        world = self.world
        cfg = self._cfg.copy()
        q, _ = world.cell.joint_state()
        for i, value in zip(self._arm, q, strict=True):
            cfg[i] = float(value)
        half = float(world.cell.finger_gap()) / 2.0
        for i in self._fingers:
            cfg[i] = half
        parts = {name: world.parts.pose(name) for name in self.parts}
        points = {name: p for name, p in world.human.points().items() if name in self.points}
        return cfg, parts, points, self.safety_line()

    def _draw(self, read: tuple[Any, ...]) -> None:
        self._last = time.monotonic()
        self._pending = None
        cfg, parts, points, safety = read
        self._cfg = cfg
        with self.server.atomic():
            self.robot.update_cfg(cfg)
            for name, (position, orientation) in parts.items():
                handle = self.parts[name]
                handle.position = tuple(float(v) for v in position)
                handle.wxyz = _wxyz(orientation)
            for name, p in points.items():
                self.points[name].position = tuple(float(v) for v in p)
        self.status.content = safety

    def safety_line(self) -> str:
        """The safety layer's mode and the separation against the protective distance."""
        monitor = getattr(self.world, "monitor", None)
        if monitor is None:
            return "Safety: off"
        mode = MODE_WORDS.get(monitor.mode, monitor.mode)
        separation = monitor.separation_m  # whole body, the last control period of motion
        text = f"Safety: **{mode}**"
        if separation is not None and np.isfinite(separation):
            text += f"; separation {separation:.2f} m"
            text += f" (protective distance at rest {monitor.ssm.protective_distance(0.0, 1.0)[0]:.2f} m)"
        return text

    def close(self) -> None:
        if self._observe in self.world.human.observers:
            self.world.human.observers.remove(self._observe)
        self._tmp.cleanup()

    def remove(self) -> None:
        """Take the whole view out of the scene (its world may be closed)."""
        self.close()
        self.root.remove()
