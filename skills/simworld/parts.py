"""What the simulated world's steps share: the jobs of the robot and the person, the cell's
placing constants, and the look-ups of bodies, holders, hands and free spots on a surface
(:class:`CellParts`, a base of :class:`skills.simworld.world.SimWorld`)."""

from __future__ import annotations

from collections.abc import Callable, Generator, Iterable
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from knowledge.model import Model
from skills.cell import Cell, ExecutionReport
from skills.human import SimulatedHuman
from skills.human.pybullet_world import PyBulletWorld
from skills.world import Job, Perceived

#: Spacing [m] of the slots in which parts are put down on a surface.
SLOT_PITCH_M = 0.12
#: Margin [m] kept from the human's arm reach when choosing where the human puts a part.
HUMAN_REACH_MARGIN_M = 0.08
#: Horizontal distance [m] from the robot base within which the robot puts parts down (the
#: UR10 reaches 1.3 m; the tool pointing down takes some of it).
ROBOT_REACH_M = 1.05
#: How long a human step may take before it counts as failed [s].
HUMAN_STEP_TIMEOUT_S = 60.0


@dataclass
class _RobotJob:
    job: Job
    steps: Generator[None, None, Any]
    stopping: bool = False


@dataclass
class _HumanJob:
    job: Job
    command: Any = None  #: the first command of the step
    track: Any = None  #: the command whose end ends the step (default: ``command``)
    done_when: Any = None  #: predicate: the step's effect is there (e.g. a receive's grasp)
    deadline_s: float = 0.0
    commands: list[Any] = field(default_factory=list)
    waiting: str | None = None  #: real-human mode: the step awaiting the person's confirmation


#: Real-human mode: ``confirm(step_description)`` is polled each control period while a human
#: step waits for the person: None = not yet, True = done, False = it failed.
Confirm = Callable[[str], bool | None]
#: The failure of a human step that the person reports as failed.
PERSON_FAILED = "the person reports the step failed"


class _StopMonitor:
    """A monitor that brings the robot to a smooth stop when asked (halting a skill)."""

    def __init__(self) -> None:
        self.stop = False

    def __call__(self, sim_time_s: float, state: Any) -> float:
        return 0.0 if self.stop else 1.0


class CellParts:
    """The bodies of the cell as the steps see them (the attributes are set by
    :class:`skills.simworld.world.SimWorld`)."""

    model: Model
    cell: Cell
    parts: PyBulletWorld
    human: SimulatedHuman
    deviations: set[str]
    deviation_log: list[tuple[float, str, str]]
    reports: list[ExecutionReport]
    robot_agents: list[str]
    human_agents: list[str]
    present_at: tuple[float, float, float] | None
    confirm: Confirm | None
    _robot: _RobotJob | None
    _humans: list[_HumanJob]

    @property
    def sim_time_s(self) -> float:
        return self.cell.sim_time_s

    def perceive(self) -> Perceived:
        raise NotImplementedError

    def _group(self, body: str) -> list[str]:
        """The bodies joined with ``body`` (its compound), itself included."""
        root = self.parts.root(body)
        return [m for m in self.cell.part_ids if self.parts.root(m) == root]

    def _body_of(self, obj: str, place: str | None) -> str:
        """The body standing for an object: a part's own body, or a compound's root."""
        names = [n for n in self.cell.part_ids if self.cell.part_types[n].name == obj]
        if names:
            return names[0]
        members = set(self.model.components(obj))
        for name in self.cell.part_ids:
            root = self.parts.root(name)
            group = {self.cell.part_types[n].name for n in self.cell.part_ids if self.parts.root(n) == root}
            if group == members:
                return root
        raise KeyError(f"no body makes up {obj}")

    def _grasp_body(self, obj: str) -> str:
        """The member of an object that the robot's gripper takes."""
        root = self._body_of(obj, None)
        members = [n for n in self.cell.part_ids if self.parts.root(n) == root]
        graspable = [n for n in members if self.cell.robot_may_grasp(self.cell.part_types[n].name)]
        if not graspable:
            raise KeyError(f"the robot can grasp no part of {obj}")
        return graspable[-1]

    def _slot(self, surface: str, obj: str, reserved: Iterable[np.ndarray] = (),
              agent_type: str = "robot") -> np.ndarray:
        """A free spot on a surface for the bottom centre of ``obj`` [m]: away from the parts
        lying there and from ``reserved`` spots (where a part is about to go), within reach of
        the agent that puts it down (the nearest to the surface's point that qualifies)."""
        centre = np.array(self.cell.location_position(surface), dtype=float)
        size = self.model.parts[self.model.components(obj)[0]].size
        occupied = [self.cell.part_position(n) for n in self.cell.part_ids
                    if self.parts.root(n) == n and self._holder_of(n) is None]
        occupied.extend(np.asarray(r, dtype=float) for r in reserved)
        clear = 0.5 * max(size[0], size[1]) + 0.06
        for k in range(15):
            dx = SLOT_PITCH_M * ((k + 1) // 2) * (1 if k % 2 else -1)
            spot = centre + np.array([dx, 0.0, 0.0])
            if not all(np.linalg.norm((p - spot)[:2]) > clear for p in occupied):
                continue
            if agent_type == "human":
                layout = self.human.layout
                top = spot + np.array([0.0, 0.0, size[2]])
                if min(float(np.linalg.norm(top - layout.shoulder(h))) for h in ("right", "left")) \
                        > layout.reach - HUMAN_REACH_MARGIN_M:
                    continue
            elif float(np.linalg.norm(spot[:2])) > ROBOT_REACH_M:
                continue
            return spot
        return centre

    def _holder_of(self, body: str) -> str | None:
        root = self.parts.root(body)
        if self.cell.held_part is not None and self.parts.root(self.cell.held_part) == root:
            return "robot"
        held = self.human.holding()
        if any(self.parts.root(p) == root for p in held):
            return self.human.name
        return None

    def _other_holder(self, body: str) -> str | None:
        """For the human's part world: which other agent (the robot) holds a body."""
        if self.cell.held_part is not None and self.parts.root(self.cell.held_part) == self.parts.root(body):
            return self.robot_agents[0] if self.robot_agents else "robot"
        return None

    def _hand(self, part_body: str | None = None, near: np.ndarray | None = None) -> str:
        """The hand that holds ``part_body``; else the free hand nearest to ``near`` [m]."""
        held = self.human.held
        if part_body is not None:
            for hand, p in held.items():
                if self.parts.root(p) == self.parts.root(part_body):
                    return hand
        free = [h for h in ("right", "left") if h not in held]
        if not free:
            return "right"
        if near is None:
            return free[0]
        layout = self.human.layout
        return min(free, key=lambda h: float(np.linalg.norm(np.asarray(near) - layout.shoulder(h))))

    def _human_may(self, atomic: str, body: str) -> bool:
        t = self.cell.part_types[body].name
        return self.model.affords(t, "human", atomic)


__all__ = ["HUMAN_REACH_MARGIN_M", "HUMAN_STEP_TIMEOUT_S", "PERSON_FAILED", "ROBOT_REACH_M", "SLOT_PITCH_M",
           "CellParts", "Confirm"]
