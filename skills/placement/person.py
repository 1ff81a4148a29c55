"""The person beside a plan run, watched by the whole-body monitor.

A plan is assembled by the robot alone, but not in an empty cell: the person who works with
it stands across the table from the robot, facing the fixture (:data:`STATION_X`, at the
fixture's y; the table ends at x = 1.40 m, so the body is not over it and cannot be pinched
against its top), hands resting at the table edge (:data:`REST_FORWARD_M` in front of the
body).  Between the robot's steps the person reaches towards the assembly, as someone
steadying the work or checking a joint would: after a seeded pause (:data:`PAUSE_S`) one hand
goes to a seeded point on the table just in front of the seating on the fixture
(:data:`REACH_BEYOND_M` beyond its outline on the person's side, within :data:`REACH_HALF_WIDTH_M`
of the fixture's y, the grasp point :data:`REACH_HEIGHT_M` above the table, where the hand
counts as clampable against it), once the robot's tool is at least :data:`ROBOT_CLEAR_M` from
that point (between the robot's steps there), stays for a seeded dwell (:data:`DWELL_S`) and
comes back to rest; the robot may come back meanwhile.  The hand never reaches into the seating's outline itself: there the robot
inserts the legs.

The person and the whole-body monitor are installed by
:class:`skills.simworld.safety_setup.CellSafety`, the same as in recipe runs: every move of the
robot is governed by it, each trajectory record carries its ``safety`` object, and
``--safety-samples`` writes its audit records.  For the proximity, every body of the plan's
cell (the parts, the fixture and the racks) is registered as a part of the cell: a body region
near one of them could be pinched, and the carried part's capsule is part of the robot.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np

from skills.human import HANDS, HumanLayout, ReachInto, SimulatedHuman
from skills.human.pybullet_world import create_human
from skills.safety.capsules import box_corners, enclosing_capsule
from skills.simworld.robot_capsules import CAPSULE_MARGIN_M
from skills.simworld.safety_setup import CellSafety, SampleSink

#: The person's station: x of the point in front of the chest [m] (the heater's station too).
STATION_X = 1.55
#: The hands at rest, this far in front of the body [m] (on the table, at its edge).
REST_FORWARD_M = 0.20
#: A reach ends this far [m] (min, max) beyond the seating's outline, towards the person ...
REACH_BEYOND_M = (0.08, 0.25)
#: ... within this much [m] of the fixture's y on either side, the grasp point this high above
#: the table [m] (the hand's capsule then lies within the clamping gap of the table top).
REACH_HALF_WIDTH_M = 0.25
REACH_HEIGHT_M = 0.06
#: Seeded pause before each reach and dwell at its end [s] (uniform between the bounds).
PAUSE_S = (2.0, 6.0)
DWELL_S = (1.0, 3.0)
#: After the pause the person waits until the robot's tool point is this far [m] from the
#: reach's target (between the robot's steps at the assembly, as a coworker would).
ROBOT_CLEAR_M = 0.5


@dataclass(frozen=True)
class PlanPerson:
    """The person in a plan run: ``seed`` of their reaches, ``reaches`` whether they reach
    towards the assembly at all (False: hands at rest throughout), and ``safety_samples``: the
    audit sink of the whole-body monitor (``--safety-samples``), or None."""

    seed: int = 0
    reaches: bool = True
    safety_samples: SampleSink | None = None


def station(fixture_xy: tuple[float, float]) -> HumanLayout:
    """The person's place across the table from the robot, facing the fixture."""
    return HumanLayout(position=(STATION_X, float(fixture_xy[1]), 0.0), facing=(-1.0, 0.0),
                       rest_forward=REST_FORWARD_M)


@dataclass(frozen=True)
class _CellPart:
    """A body of the plan's cell as the cell's parts are described (``skills.cell.types.PartTypeLike``)."""

    name: str
    size: tuple[float, float, float]
    mass: float
    color: tuple[float, float, float, float] = (0.6, 0.6, 0.6, 1.0)
    mesh: str | None = None


class AssemblyWorker:
    """A cell actor: the person's reaches towards the assembly (see the module doc), then
    the person's own step."""

    def __init__(self, human: SimulatedHuman, rng: np.random.Generator, near_edge_x: float,
                 fixture_y: float, reaches: bool = True, tool: Callable[[], Any] | None = None) -> None:
        self.human = human
        self.tool = tool
        self.rng = rng
        self.near_edge_x = near_edge_x
        self.fixture_y = fixture_y
        self.reaches = reaches
        self._next_s: float | None = None
        self._target: tuple[float, float, float] | None = None
        #: Every reach started: (time [s], hand, target [m]).
        self.started: list[tuple[float, str, tuple[float, float, float]]] = []

    def step(self, t: float, dt: float) -> None:
        if self.reaches and not self.human.busy:
            if self._next_s is None:
                self._next_s = t + float(self.rng.uniform(*PAUSE_S))
            elif t >= self._next_s:
                if self._target is None:
                    x = self.near_edge_x + float(self.rng.uniform(*REACH_BEYOND_M))
                    y = self.fixture_y + float(self.rng.uniform(-REACH_HALF_WIDTH_M, REACH_HALF_WIDTH_M))
                    self._target = (x, y, REACH_HEIGHT_M)
                    self._dwell = float(self.rng.uniform(*DWELL_S))
                target = self._target
                if self.tool is None or float(np.linalg.norm(np.asarray(self.tool()) - target)) >= ROBOT_CLEAR_M:
                    self._next_s = self._target = None
                    # the hand on the target's side (the person faces -x: their right is +y)
                    hand = HANDS[0] if target[1] >= self.fixture_y else HANDS[1]
                    self.human.command(ReachInto(target, self._dwell, hand))
                    self.started.append((t, hand, target))
        self.human.step(t, dt)


def add_person(layout: Any, person: PlanPerson, gui: bool = False) -> CellSafety:
    """Put ``person`` in the cell of ``layout`` (a :class:`skills.placement.layout.Layout`
    after it built its scene) under the whole-body monitor (see the module doc)."""
    cell = layout.cell
    p = cell.p
    bodies = dict(layout.ids)
    bodies["fixture"] = layout.fixture_id
    bodies.update(layout.racks)
    for name in sorted(bodies):
        body = bodies[name]
        lo, hi = (np.array(v) for v in p.getAABB(body))
        size = tuple(float(x) for x in hi - lo)
        cell.part_ids[name] = body
        cell.part_types[name] = _CellPart(name, size, float(p.getDynamicsInfo(body, -1)[0]))  # type: ignore[arg-type]
        # the cell's bottom centre of a part is its base position less this: the base (centre of
        # mass) less half the height of its box
        cell._part_half_heights[name] = 0.5 * size[2]
    fx, fy = layout.T_world_root[0, 3], layout.T_world_root[1, 3]
    lo, hi = (np.array(v) for v in p.getAABB(layout.ids[layout.plan.root]))
    rng = np.random.default_rng(np.random.SeedSequence(person.seed).spawn(1)[0])
    human = create_human(cell.client, {}, {}, rng, layout=station((fx, fy)), visible=False, record=False)
    def tool() -> Any:
        return p.getLinkState(cell.robot_id, cell.tcp_link, computeForwardKinematics=True)[4]

    worker = AssemblyWorker(human, rng, float(hi[0]), float(fy), person.reaches, tool)
    cell.actors.append(worker)
    layout.worker = worker

    def carried() -> list[str]:
        held = layout._held
        return [] if held is None else [held[0]]

    def commands() -> list[Any]:
        return [c for c in (human.current, *human.pending) if c is not None]

    safety = CellSafety(cell, human, carried, commands, safety_samples=person.safety_samples, gui=gui,
                        add_actor=False)
    # A part's capsule encloses its box in the reference (its convex hull, built from the mesh's
    # vertices, names no file to fit it from), in the frame pybullet reports it in: the box's centre.
    for name in layout.ids:
        g = layout._geometry(name)
        half = 0.5 * (np.array(g.bbox_max_m) - np.array(g.bbox_min_m))
        a, b, r = enclosing_capsule(box_corners(2.0 * half), margin=CAPSULE_MARGIN_M)
        safety.proximity._part_capsules[name] = (a, b, r)
    return safety


__all__ = ["DWELL_S", "PAUSE_S", "REACH_BEYOND_M", "REACH_HALF_WIDTH_M", "REACH_HEIGHT_M", "REST_FORWARD_M",
           "STATION_X", "AssemblyWorker", "PlanPerson", "add_person", "station"]
