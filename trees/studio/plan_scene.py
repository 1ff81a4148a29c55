"""A plan in 3D: every part at the pose its chain of constraints gives it, and a handle to
move the selected one.

The root lies at the origin (on its fixture); a constrained part is drawn at
``T_world_parent @ T_parent_child``, as a frame with its name.  Parts without a constraint
stand in a row beside the product, marked so.  The selected constraint's part carries viser's
transform controls: dragging them gives the new pose in the parent's frame
(:meth:`PlanScene.parent_pose`), which the page offers as an ``adjust`` edit; nothing is
changed in the plan until that edit is made.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import numpy as np

from knowledge.plans import Plan

#: Where the parts without a constraint stand, and how far apart [m].
LOOSE_ROW_M = np.array([0.0, -0.4, 0.0])
LOOSE_STEP_M = np.array([0.15, 0.0, 0.0])
AXES_LENGTH_M = 0.05
PART_SIZE_M = 0.03
#: Where the camera starts, looking at the root [m].
CAMERA_M = (0.45, -0.55, 0.4)


def _se3(position: Any, wxyz: Any) -> Any:
    from viser.transforms import SE3, SO3

    return SE3.from_rotation_and_translation(SO3(np.asarray(wxyz, dtype=float)), np.asarray(position, dtype=float))


def world_poses(plan: Plan) -> dict[str, Any]:
    """Each placed part's pose in the world (``SE3``): the root at the origin, every other
    one through its chain of constraints; a part whose chain does not reach the root is left
    out."""
    poses: dict[str, Any] = {plan.root: _se3((0.0, 0.0, 0.0), (1.0, 0.0, 0.0, 0.0))}
    pending = {c.child: c for c in plan.constraints}
    while pending:
        ready = sorted(child for child, c in pending.items() if c.parent in poses)
        if not ready:
            break
        for child in ready:
            c = pending.pop(child)
            poses[child] = poses[c.parent] @ _se3(c.position_m, c.quaternion_wxyz)
    return poses


def in_parent_frame(plan: Plan, poses: dict[str, Any], child: str, position: Any,
                    wxyz: Any) -> tuple[tuple[float, ...], tuple[float, ...]]:
    """The world pose ``(position, wxyz)`` of ``child`` in the frame of its parent (``poses``:
    :func:`world_poses`), with ``w >= 0``."""
    constraint = plan.constraint(child)
    parent = constraint.parent if constraint is not None else plan.root
    local = poses[parent].inverse() @ _se3(position, wxyz)
    w = np.asarray(local.rotation().wxyz, dtype=float)
    if w[0] < 0:  # one of the two equal quaternions
        w = -w
    return tuple(float(v) for v in local.translation()), tuple(float(v) for v in w)


class PlanScene:
    """``plan`` drawn in a viser ``server``'s scene; ``on_drag(position, wxyz)`` is called with
    the selected part's pose in its parent's frame while its handle is dragged (by ``client``,
    viser's client id, or None)."""

    def __init__(self, server: Any, on_drag: Callable[[int | None, tuple[float, ...], tuple[float, ...]], None]):
        self.server = server
        self.on_drag = on_drag
        self.handles: dict[str, list[Any]] = {}
        self.control: Any = None
        self.selected: str | None = None
        self.poses: dict[str, Any] = {}
        self.plan: Plan | None = None
        server.scene.set_up_direction("+z")
        server.initial_camera.look_at = (0.0, -0.1, 0.0)
        server.initial_camera.position = CAMERA_M
        server.scene.add_grid("/plan/grid", width=1.0, height=1.0, cell_size=0.05, position=(0.0, 0.0, -0.2))

    def draw(self, plan: Plan, selected: str | None) -> None:
        """Draw ``plan`` (replacing what was drawn) with a handle on ``selected``."""
        scene = self.server.scene
        for handles in self.handles.values():
            for handle in handles:
                handle.remove()
        self.handles = {}
        if self.control is not None:
            self.control.remove()
            self.control = None
        self.plan = plan
        self.poses = world_poses(plan)
        loose = [p.name for p in plan.parts if p.name not in self.poses]
        for i, name in enumerate(loose):
            self.poses[name] = _se3(LOOSE_ROW_M + i * LOOSE_STEP_M, (1.0, 0.0, 0.0, 0.0))
        for name in sorted(self.poses):
            pose = self.poses[name]
            key = "/plan/parts" + name
            placed = name not in loose
            colour = (60, 120, 200) if name == selected else ((200, 140, 60) if placed else (150, 150, 150))
            frame = scene.add_frame(key, axes_length=AXES_LENGTH_M, axes_radius=0.003,
                                    wxyz=pose.rotation().wxyz, position=pose.translation())
            box = scene.add_box(key + "/box", color=colour, dimensions=(PART_SIZE_M,) * 3)
            words = name if placed else f"{name} (no constraint)"
            label = scene.add_label(key + "/label", words, position=(0.0, 0.0, PART_SIZE_M))
            self.handles[name] = [label, box, frame]
        self.selected = selected if selected in self.poses and selected != plan.root else None
        if self.selected is not None:
            pose = self.poses[self.selected]
            self.control = scene.add_transform_controls("/plan/handle", scale=0.12, wxyz=pose.rotation().wxyz,
                                                        position=pose.translation())
            self.control.on_update(self._dragged)

    def _dragged(self, event: Any) -> None:
        if self.selected is None or self.control is None:
            return
        client = getattr(event, "client", None)
        assert self.plan is not None
        position, wxyz = in_parent_frame(self.plan, self.poses, self.selected, self.control.position,
                                         self.control.wxyz)
        self.on_drag(client.client_id if client is not None else None, position, wxyz)
