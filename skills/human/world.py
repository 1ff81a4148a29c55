"""What the simulated human needs to know about, and do to, the parts of the world.

The human never talks to pybullet directly: it goes through a :class:`PartWorld`.  Part poses
are those of the part's *model frame*, the bottom centre of the part (the convention of the
knowledge model's compound offsets), in the world frame; positions [m], quaternions
``(x, y, z, w)``.  :class:`skills.human.pybullet_world.PyBulletWorld` is the implementation on a
pybullet client.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Protocol

from skills.human.frames import Vec


class PartWorld(Protocol):
    """The parts as the human sees and moves them."""

    def part_names(self) -> Sequence[str]:
        """Names of all part bodies, sorted."""
        ...

    def part_size(self, name: str) -> Vec:
        """Box extents ``(x, y, z)`` [m] of a part body."""
        ...

    def pose(self, name: str) -> tuple[Vec, Vec]:
        """Model-frame pose (bottom centre) of a part: position [m], quaternion (x, y, z, w)."""
        ...

    def set_pose(self, name: str, position: Vec, orientation: Vec) -> None:
        """Move a part kinematically (velocity zeroed); parts inserted onto it move along."""
        ...

    def release(self, name: str) -> None:
        """Let a part go: from now on physics moves it (it falls if nothing supports it)."""
        ...

    def attach(self, child: str, parent: str) -> None:
        """Record that ``child`` was inserted onto ``parent`` (it now moves with it)."""
        ...

    def detach(self, child: str) -> None:
        """Undo :meth:`attach` (the child was taken off its parent)."""
        ...

    def root(self, name: str) -> str:
        """The bottom-most part of the compound that ``name`` belongs to (itself if loose)."""
        ...

    def holder(self, name: str) -> str | None:
        """The agent other than this human that holds ``name`` (e.g. ``"robot"``), or None."""
        ...
