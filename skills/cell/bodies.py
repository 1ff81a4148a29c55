"""The bodies of the simulated cell: boxes, the parts of a model laid out on their surfaces,
their positions, and the model's locations in the cell frame."""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np
import pybullet
from numpy.typing import NDArray

from skills.cell.meshes import find_mesh, mesh_shapes, stl_bounds_m
from skills.cell.types import ModelLike, PartTypeLike
from skills.motion import HOME_Q
from skills.motion.validation import as_vector

if TYPE_CHECKING:
    from pybullet_utils.bullet_client import BulletClient

    from skills.motion import Kinematics

#: Gap between parts laid out side by side on a surface [m].
LAYOUT_GAP_M = 0.06


class CellBodies:
    """The bodies of :class:`skills.cell.Cell` (a mixin: the cell provides the client, the
    model, the generator and the kinematics declared below)."""

    p: BulletClient
    model: ModelLike
    rng: np.random.Generator
    kin: Kinematics
    T_world_base: NDArray[np.float64]
    bodies: dict[str, int]
    part_ids: dict[str, int]
    part_types: dict[str, PartTypeLike]
    _part_half_heights: dict[str, float]

    def add_box(
        self,
        name: str,
        size: tuple[float, float, float],
        mass: float,
        center: tuple[float, float, float] | NDArray[np.float64],
        color: tuple[float, float, float, float] = (0.6, 0.6, 0.6, 1.0),
    ) -> int:
        """Add a box body of ``size`` [m] and ``mass`` [kg] (0 = static) centred at ``center``."""
        half = [s / 2.0 for s in size]
        col = self.p.createCollisionShape(pybullet.GEOM_BOX, halfExtents=half)
        vis = self.p.createVisualShape(pybullet.GEOM_BOX, halfExtents=half, rgbaColor=list(color))
        body = int(self.p.createMultiBody(mass, col, vis, basePosition=list(center)))
        self.add_body(name, body)
        return body

    def add_body(self, name: str, body_id: int) -> None:
        """Register a body created on ``self.client`` (e.g. by the human model) under ``name``."""
        if name in self.bodies:
            raise ValueError(f"body name '{name}' already used; names: {sorted(self.bodies)}")
        self.bodies[name] = body_id

    def _add_part(self, name: str, part: PartTypeLike, bottom_center: NDArray[np.float64]) -> int:
        """A part's body with its bottom centre at ``bottom_center`` [m]: the part type's mesh when
        it names one and the mesh folder has it, else the box of its ``size``.  Either way the
        body's base sits at its bounding box's centre, so the frame convention is the same."""
        mesh = getattr(part, "mesh", None)
        path = find_mesh(mesh) if mesh else None
        if path is not None:
            lo, hi = stl_bounds_m(path)
            half_height = float(hi[2] - lo[2]) / 2.0
            col, vis = mesh_shapes(self.p, path, part.color, position=(-(lo + hi) / 2.0).tolist())
            center = bottom_center + np.array([0.0, 0.0, half_height])
            body = int(self.p.createMultiBody(part.mass, col, vis, basePosition=center.tolist()))
            self.add_body(name, body)
        else:
            half_height = part.size[2] / 2.0
            center = bottom_center + np.array([0.0, 0.0, half_height])
            body = self.add_box(name, part.size, part.mass, center, part.color)
        self._part_half_heights[name] = half_height
        self.p.changeDynamics(body, -1, lateralFriction=0.8)
        self.part_ids[name] = body
        self.part_types[name] = part
        return body

    def _place_initial_parts(self, noise_m: float) -> None:
        by_surface: dict[str, list[str]] = {}
        for obj, surface in self.model.initial_objects:
            if obj in self.model.parts:
                by_surface.setdefault(surface, []).append(obj)
        for surface, objs in by_surface.items():
            origin = np.array(self.location_position(surface))
            widths = [self.model.parts[o].size[0] for o in objs]
            total = sum(widths) + LAYOUT_GAP_M * (len(objs) - 1)
            x = origin[0] - total / 2.0
            for obj, w in zip(objs, widths, strict=True):
                pos = np.array([x + w / 2.0, origin[1], origin[2]])
                if noise_m > 0.0:
                    pos[:2] += self.rng.uniform(-noise_m, noise_m, 2)
                self._add_part(obj, self.model.parts[obj], pos)
                x += w + LAYOUT_GAP_M

    def location_position(self, name: str) -> tuple[float, float, float]:
        """Position [m] of a model location in the cell frame (``home``: the TCP at HOME_Q)."""
        loc = self.model.locations.get(name)
        if loc is None:
            raise KeyError(f"unknown location '{name}'; locations: {sorted(self.model.locations)}")
        if loc.position is None:
            p = (self.T_world_base @ self.kin.fk(HOME_Q))[:3, 3]
            return (float(p[0]), float(p[1]), float(p[2]))
        return tuple(float(x) for x in loc.position)  # type: ignore[return-value]

    def part_position(self, name: str) -> NDArray[np.float64]:
        """Bottom-centre position of a part [m] in the cell frame."""
        pos, _ = self.p.getBasePositionAndOrientation(self.part_ids[name])
        return np.array(pos) - np.array([0.0, 0.0, self._part_half_heights[name]])

    def set_part_position(self, name: str, bottom_center: NDArray[np.float64] | tuple[float, ...]) -> None:
        """Teleport a part (bottom centre [m], axis-aligned) and zero its velocity."""
        pos = as_vector("bottom_center", bottom_center, 3) + np.array([0.0, 0.0, self._part_half_heights[name]])
        self.p.resetBasePositionAndOrientation(self.part_ids[name], pos.tolist(), [0, 0, 0, 1])
        self.p.resetBaseVelocity(self.part_ids[name], [0, 0, 0], [0, 0, 0])

    def robot_may_grasp(self, part: str) -> bool:
        """The model affords ``pick`` of this part type to the robot."""
        return "pick" in self.model.affordances.get(part, {}).get("robot", frozenset())


__all__ = ["LAYOUT_GAP_M", "CellBodies"]
