"""The simulated world: the pybullet cell with the UR10, the simulated human beside it, speed
and separation monitoring, and perception — as a :class:`skills.world.World` for skills.

One tick of a tree, then :meth:`SimWorld.step`: the robot's running motion (a generator of
the cell, :mod:`skills.cell`) sets the joint commands of one control period (8 ms), the
simulated human moves, the physics advances.  The robot carries out its atomic steps through
the cell's verified trajectories; the human its steps as commands of
:class:`skills.human.SimulatedHuman`; the result is read back through
:class:`skills.perception.Perception`, never assumed.

Compounds are real: an inserted part is fixed to the object it went onto (the human's part
world keeps the joins), so picking a heater+base by its heater lifts the base too.

Deviations for tests and the demo (``deviations=``, each happens once):

- ``grasp-fail``: the part the robot is about to grasp first slides 0.25 m away;
- ``human-other-part``: the human's first pick takes another free part than asked;
- ``unknown-state``: after its first placement the human also moves another part to
  another surface, unasked (a state the policy does not know);
- ``human-idle``: the human waits 4 s before its first command.
"""

from __future__ import annotations

from collections.abc import Iterable
from typing import Any

import numpy as np

from knowledge.model import Model
from knowledge.proposals import Action, engine_for
from knowledge.state import ProcessState
from skills.cell import CONTROL_PERIOD_S, Cell, ExecutionReport
from skills.human import SimulatedHuman
from skills.human.collision import HumanCollisionBodies
from skills.human.pybullet_world import PyBulletWorld, create_human
from skills.perception import Perception, observe_cell
from skills.safety.monitor import WholeBodyMonitor
from skills.simworld.human_steps import HumanSteps
from skills.simworld.layout import cell_layout, whole_body_layout
from skills.simworld.parts import (
    HUMAN_REACH_MARGIN_M,
    HUMAN_STEP_TIMEOUT_S,
    PERSON_FAILED,
    ROBOT_REACH_M,
    SLOT_PITCH_M,
    Confirm,
    _HumanJob,
    _RobotJob,
    _StopMonitor,
)
from skills.simworld.proximity import CellProximity
from skills.simworld.robot_steps import RobotSteps
from skills.simworld.safety_setup import CELL_SSM, CellSafety, SampleSink
from skills.spec import StepSpec
from skills.world import FAILED, STOPPED, Job, Perceived

DEVIATIONS = ("grasp-fail", "human-other-part", "unknown-state", "human-idle")
#: The cell's safety: the whole-body monitor (SSM and PFL per body region, ``docs/safety.md``),
#: on unless ``safety=False`` (a robot alone, for tests of the motion itself).
WHOLE_BODY = "whole-body"


class SimWorld(RobotSteps, HumanSteps):
    """The pybullet cell, the simulated human, safety and perception (see the module doc)."""

    def __init__(self, model: Model, seed: int = 0, gui: bool = False,
                 deviations: Iterable[str] = (), safety: bool | str = True, confirm: Confirm | None = None,
                 safety_samples: SampleSink | None = None):
        unknown = sorted(set(deviations) - set(DEVIATIONS))
        if unknown:
            raise ValueError(f"unknown deviation(s) {', '.join(unknown)}; known: {', '.join(DEVIATIONS)}")
        if safety not in (True, False, WHOLE_BODY):
            raise ValueError(f"safety: expected True, False or {WHOLE_BODY!r}, got {safety!r}")
        self.safety = WHOLE_BODY if safety else "off"
        if safety_samples is not None and self.safety != WHOLE_BODY:
            raise ValueError("safety_samples: audit records come from the whole-body monitor (safety off)")
        cell_model, human_layout, surfaces = whole_body_layout(model)
        #: Where the person presents a part they hold for the robot to mount onto [m] (or None).
        self.present_at = cell_layout(model).present
        #: The model with this cell's positions (the same states and actions).
        self.model = cell_model
        seeds = np.random.SeedSequence(seed).spawn(4)
        self.rng = np.random.default_rng(seeds[0])
        self.cell = Cell(self.model, np.random.default_rng(seeds[1]), gui=gui)
        for name in self.cell.part_ids:  # the layout's own places of the initial parts
            xy = cell_layout(model).initial.get(self.cell.part_types[name].name)
            if xy is not None:
                z = float(self.cell.part_position(name)[2])
                self.cell.set_part_position(name, (xy[0], xy[1], z))
        self.period_s = CONTROL_PERIOD_S
        self.last: dict[str, str] = dict(model.initial_last)
        self.reports: list[ExecutionReport] = []
        self.deviations = set(deviations)
        self.deviation_log: list[tuple[float, str, str]] = []
        sizes = {n: self.cell.part_types[n].size for n in self.cell.part_ids}
        locations = {n: self.cell.location_position(n) for n in model.locations}
        self.human: SimulatedHuman = create_human(
            self.cell.client, self.cell.part_ids, sizes, np.random.default_rng(seeds[2]),
            holder=self._other_holder, locations=locations, layout=human_layout,
            visible=gui and self.safety != WHOLE_BODY, t0=0.0,
            record=False)  # no demonstration is recorded here: no finger-sensor samples
        self.parts: PyBulletWorld = self.human.world  # type: ignore[assignment]
        self.cell.actors.append(self.human)
        self._stopper = _StopMonitor()
        self.cell.monitors.append(self._stopper)
        self.monitor: WholeBodyMonitor | None = None
        #: The person's capsules shown in the cell's window (whole-body safety with ``gui`` only).
        self.body: HumanCollisionBodies | None = None
        self.proximity: CellProximity | None = None
        #: The person under the whole-body monitor (:mod:`skills.simworld.safety_setup`).
        self.cell_safety: CellSafety | None = None
        if self.safety == WHOLE_BODY:
            safety_set = self.cell_safety = CellSafety(
                self.cell, self.human, self._carried_bodies, self._person_commands,
                safety_samples=safety_samples, gui=gui, add_actor=False)
            self.body, self.proximity, self.monitor = safety_set.body, safety_set.proximity, safety_set.monitor
        self.perception = Perception(self.model, surfaces=surfaces or None)
        #: Real-human mode (see :meth:`_poll_humans`); None: the simulated human acts at once.
        self.confirm = confirm
        self._robot: _RobotJob | None = None
        self._humans: list[_HumanJob] = []
        self._seen: tuple[float, Perceived] | None = None
        #: The last state in which every change was accounted for by a recorded action.
        self._settled = ProcessState.initial(self.model)
        self.human_agents = [a.name for a in model.agents.values() if a.type == "human"]
        self.robot_agents = [a.name for a in model.agents.values() if a.type == "robot"]
        if len(self.robot_agents) > 1 or len(self.human_agents) > 1:
            raise ValueError("the simulated cell has one UR10 and one human; this model has "
                             f"{len(self.robot_agents)} robots and {len(self.human_agents)} humans")

    # -- the World protocol ----------------------------------------------------------------


    def close(self) -> None:
        self.cell.close()

    def __enter__(self) -> SimWorld:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    def perceive(self) -> Perceived:
        now = self.sim_time_s
        if self._seen is not None and self._seen[0] == now:
            return self._seen[1]
        obs = observe_cell(self.cell, holders=[self._human_members, self._robot_members])
        state = self.perception.perceive(obs)
        seen = Perceived(tuple(state.objects), state.known, tuple(state.reasons))
        self._seen = (now, seen)
        return seen

    def _human_members(self) -> dict[str, str]:
        """Every body in the human's hands, with the bodies joined to it (a compound taken by
        one of its parts is held as a whole): {body: agent}."""
        out: dict[str, str] = {}
        for body, agent in self.human.holding().items():
            out.update({m: agent for m in self._group(body)})
        return out

    def _carried_bodies(self) -> list[str]:
        """The bodies the robot carries now: the gripped one and those joined to it."""
        gripped = self.cell.held_part
        return [] if gripped is None else sorted(self._group(gripped))

    def _person_commands(self) -> list[Any]:
        """The commands of the person's running steps, each step's first and those after it."""
        return [c for h in self._humans for c in [h.command, *h.commands]]

    def _robot_members(self) -> dict[str, str]:
        """The bodies joined to the one in the gripper (the cell reports that one itself)."""
        gripped = self.cell.held_part
        if gripped is None:
            return {}
        robot = self.robot_agents[0] if self.robot_agents else "robot"
        return {m: robot for m in self._group(gripped) if m != gripped}

    def state(self) -> ProcessState:
        """The perceived state.  When the objects changed in a way no recorded action
        explains (a person did something else than asked), the engine recognises the action
        that explains it, and its agent's previous action is brought in line."""
        seen = self.perceive()
        if seen.known and not self._robot and not self._humans and seen.objects != self._settled.objects:
            engine = engine_for(self.model)
            for action in engine.propose(self._settled).actions:
                after = engine.apply(self._settled, action)
                if after.objects == seen.objects:
                    self.deviation_log.append((self.sim_time_s, "recognised", f"the world shows {action.id}"))
                    self.record(action)
                    break
        return seen.state(self.last)

    def record(self, action: Action) -> None:
        for agent in action.agents:
            self.last[agent] = action.name
        seen = self.perceive()
        if seen.known:
            self._settled = seen.state(self.last)

    def start(self, step: StepSpec) -> Job:
        job = Job(step, started_s=self.sim_time_s)
        if step.agent_type == "robot":
            if self._robot is not None:
                job.finish(FAILED, self.sim_time_s, "the robot is busy with another step")
                return job
            self._robot = _RobotJob(job, self._robot_steps(step))
        else:
            self._start_human(job)
        return job

    def stop(self, job: Job) -> None:
        if job.done:
            return
        if self._robot is not None and self._robot.job is job:
            self._robot.stopping = True
            self._stopper.stop = True
            return
        for h in self._humans:
            if h.job is job:
                job.finish(STOPPED, self.sim_time_s, "stopped")
        self._humans = [h for h in self._humans if not h.job.done]

    def step(self) -> None:
        robot = self._robot
        advanced = False
        if robot is not None:
            if robot.stopping and self._at_rest():
                robot.steps.close()
                robot.job.finish(STOPPED, self.sim_time_s, "stopped")
                self._stopper.stop = False
                self._robot = None
            else:
                try:
                    next(robot.steps)
                    advanced = True
                except StopIteration as done:
                    self._finish_robot(robot, done.value)
                except Exception as exc:  # a planning failure is the step's failure, with its reason
                    robot.job.finish(FAILED, self.sim_time_s, f"{type(exc).__name__}: {exc}")
                    self._robot = None
        if advanced:
            self.cell.step()
        else:
            self.cell.step_idle()
        self._poll_humans()


__all__ = ["CELL_SSM", "CONTROL_PERIOD_S", "DEVIATIONS", "HUMAN_REACH_MARGIN_M", "HUMAN_STEP_TIMEOUT_S", "PERSON_FAILED",
           "ROBOT_REACH_M", "SLOT_PITCH_M", "Confirm", "SampleSink", "SimWorld"]
