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

from collections.abc import Callable, Generator, Iterable
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from knowledge.model import Model
from knowledge.proposals import Action, engine_for
from knowledge.state import HELD, ProcessState
from skills.cell import CONTROL_PERIOD_S, Cell, ExecutionReport, PickPlaceResult
from skills.human import (
    Drop,
    Insert,
    Pick,
    Place,
    Receive,
    Retreat,
    SimulatedHuman,
    Wait,
)
from skills.human.body import body_parts
from skills.human.collision import HumanCollisionBodies
from skills.human.pybullet_world import PyBulletWorld, create_human
from skills.perception import Perception, observe_cell
from skills.safety import SpeedSeparationMonitor, cell_braking
from skills.safety.monitor import WholeBodyMonitor
from skills.safety.pfl import load_limits
from skills.safety.separation import SsmParameters
from skills.simworld.collaborative import DEFAULT_ZONE, CollaborativeMonitor
from skills.simworld.layout import HUMAN_LAYOUT, whole_body_layout
from skills.simworld.proximity import CellProximity
from skills.spec import StepSpec
from skills.world import FAILED, STOPPED, SUCCEEDED, Job, Perceived

DEVIATIONS = ("grasp-fail", "human-other-part", "unknown-state", "human-idle")
#: Spacing [m] of the slots in which parts are put down on a surface.
SLOT_PITCH_M = 0.12
#: Margin [m] kept from the human's arm reach when choosing where the human puts a part.
HUMAN_REACH_MARGIN_M = 0.08
#: Horizontal distance [m] from the robot base within which the robot puts parts down (the
#: UR10 reaches 1.3 m; the tool pointing down takes some of it).
ROBOT_REACH_M = 1.05
#: How long a human step may take before it counts as failed [s].
HUMAN_STEP_TIMEOUT_S = 60.0
#: The two kinds of safety of the cell: the tool-point monitor with its speed fallback (the
#: default, ``safety=True``) and the whole-body monitor (SSM and PFL per body region,
#: ``safety="whole-body"``; ``docs/safety.md``).
TOOL_POINT, WHOLE_BODY = "tool-point", "whole-body"
#: The constants of whole-body SSM in this cell: ISO 13855's approach speeds and intrusion distance,
#: REFERENCE.md's uncertainties, and the reaction time of this executor: the body model is
#: sensed at the start of a control period and the scale acts in the next (two periods, 16 ms).
#: A real cell adds its sensor's latency here.
CELL_SSM = SsmParameters(reaction_time=2 * CONTROL_PERIOD_S)
#: Called with one audit record (a dict) per control period of robot motion (``--safety-samples``).
SampleSink = Callable[[dict[str, Any]], None]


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


class SimWorld:
    """The pybullet cell, the simulated human, safety and perception (see the module doc)."""

    def __init__(self, model: Model, seed: int = 0, gui: bool = False,
                 deviations: Iterable[str] = (), safety: bool | str = True, confirm: Confirm | None = None,
                 safety_samples: SampleSink | None = None):
        unknown = sorted(set(deviations) - set(DEVIATIONS))
        if unknown:
            raise ValueError(f"unknown deviation(s) {', '.join(unknown)}; known: {', '.join(DEVIATIONS)}")
        if safety not in (True, False, TOOL_POINT, WHOLE_BODY):
            raise ValueError(f"safety: expected True, False, {TOOL_POINT!r} or {WHOLE_BODY!r}, got {safety!r}")
        self.safety = WHOLE_BODY if safety == WHOLE_BODY else (TOOL_POINT if safety else "off")
        if safety_samples is not None and self.safety != WHOLE_BODY:
            raise ValueError("safety_samples: audit records come from the whole-body monitor (safety='whole-body')")
        cell_model, human_layout, surfaces = whole_body_layout(model) if self.safety == WHOLE_BODY \
            else (model, HUMAN_LAYOUT, {})
        #: The model with this cell's positions (the same states and actions).
        self.model = cell_model
        seeds = np.random.SeedSequence(seed).spawn(4)
        self.rng = np.random.default_rng(seeds[0])
        self.cell = Cell(self.model, np.random.default_rng(seeds[1]), gui=gui)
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
        self.monitor: WholeBodyMonitor | CollaborativeMonitor | None = None
        #: The person's capsules shown in the cell's window (whole-body safety with ``gui`` only;
        #: distances are computed from :func:`body_parts` directly).
        self.body: HumanCollisionBodies | None = None
        self.proximity: CellProximity | None = None
        if self.safety == TOOL_POINT:
            ssm = SpeedSeparationMonitor(self.human, DEFAULT_ZONE, braking=cell_braking())
            self.monitor = CollaborativeMonitor(ssm)
            self.cell.monitors.append(self.monitor)
        elif self.safety == WHOLE_BODY:
            from skills.simworld.audit import AuditRecorder

            if gui:
                self.body = HumanCollisionBodies(self.cell.client, self.human, visible=True)
            proximity = self.proximity = CellProximity(self.cell, lambda: body_parts(self.human),
                                                       self._carried_bodies, lambda: sorted(self.human.held.values()))
            recorder = AuditRecorder(self, safety_samples) if safety_samples is not None else None
            self.monitor = WholeBodyMonitor(proximity, [p.name for p in body_parts(self.human)],
                                            load_limits(), params=CELL_SSM, on_sample=recorder)
            self.cell.monitors.append(self.monitor)
            from skills.simworld.forecasting import CellForecast

            # moves are planned at the speed this monitor will allow along them (docs/running.md)
            self.cell.speed_forecast = CellForecast(self)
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

    @property
    def sim_time_s(self) -> float:
        return self.cell.sim_time_s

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

    def _robot_members(self) -> dict[str, str]:
        """The bodies joined to the one in the gripper (the cell reports that one itself)."""
        gripped = self.cell.held_part
        if gripped is None:
            return {}
        robot = self.robot_agents[0] if self.robot_agents else "robot"
        return {m: robot for m in self._group(gripped) if m != gripped}

    def _group(self, body: str) -> list[str]:
        """The bodies joined with ``body`` (its compound), itself included."""
        root = self.parts.root(body)
        return [m for m in self.cell.part_ids if self.parts.root(m) == root]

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
            if isinstance(self.monitor, CollaborativeMonitor):
                # Contact is the purpose of a mount onto a part a person holds, and of moving a
                # compound a person still holds with the robot.
                shared = self.cell.held_part is not None and any(
                    self.parts.root(p) == self.parts.root(self.cell.held_part) for p in self.human.held.values())
                self.monitor.contact_planned = shared or bool(
                    step.onto_place and step.onto_place.startswith(HELD)
                    and any(a in self.human_agents for a in step.onto_place[len(HELD):].split("+")))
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

    # -- robot -----------------------------------------------------------------------------

    def _at_rest(self) -> bool:
        _, dq = self.cell.joint_state()
        return float(np.abs(dq).max()) < 1e-3

    def _finish_robot(self, robot: _RobotJob, result: Any) -> None:
        self._robot = None
        if isinstance(result, PickPlaceResult):
            self.reports.extend(result.reports)
            robot.job.reports.extend(result.reports)
            if not result.ok:
                robot.job.finish(FAILED, self.sim_time_s, result.reason)
                return
        elif isinstance(result, ExecutionReport):
            self.reports.append(result)
            robot.job.reports.append(result)
        robot.job.finish(SUCCEEDED, self.sim_time_s)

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

    def _robot_steps(self, step: StepSpec) -> Generator[None, None, Any]:
        cell = self.cell
        if step.do == "pick":
            assert step.part is not None
            body = self._grasp_body(step.part)
            believed = cell.part_position(body)  # where perception saw it when the step began
            if "grasp-fail" in self.deviations:
                self.deviations.discard("grasp-fail")
                cell.set_part_position(body, believed + np.array([0.0, -0.25, 0.0]))
                self.deviation_log.append((self.sim_time_s, "grasp-fail", f"{step.part} slid 0.25 m"))
            return (yield from cell.pick_steps(body, at=believed))
        if step.do == "hold":
            if cell.held_part is None:
                return PickPlaceResult(False, step.part or "", "the gripper holds nothing", None)
            return (yield from cell.hold_steps(0.1))
        if step.do in ("place", "insert"):
            held = cell.held_part
            if held is None:
                return PickPlaceResult(False, step.part or "", "the gripper holds nothing", None)
            root = self.parts.root(held)
            # Where the held body's bottom goes, from where the held object's root must go.
            delta = cell.part_position(held) - cell.part_position(root)
            if step.do == "place":
                assert step.at is not None
                goal = self._slot(step.at, step.part or "") + delta
                return (yield from cell.place_steps(goal))
            assert step.onto is not None
            onto_body = self._body_of(step.onto, step.onto_place)
            onto_root = self.parts.root(onto_body)
            compound = self.model.compounds[self.model.combine[(str(step.part), step.onto)]]
            goal = cell.part_position(onto_root) + np.asarray(compound.offset) + delta
            held_by_other = step.onto_place is not None and step.onto_place.startswith(HELD)
            carried = yield from cell.carry_to_steps(goal)
            if not carried.ok:
                return carried
            if held_by_other:
                # Onto a part another agent holds: join and keep holding (both hold it now).
                self.parts.attach(root, onto_root)
                self.human.share(onto_root)
                return carried
            released = yield from cell.release_steps()
            self.parts.attach(root, onto_root)
            return PickPlaceResult(True, carried.part, "", None, carried.reports + released.reports)
        if step.do == "release":
            return (yield from cell.release_steps())
        if step.do == "move_to":
            assert step.at is not None
            loc = self.model.locations[step.at]
            if loc.position is None:
                from skills.cell.cell import HOME_Q
                return (yield from cell.move_joints_steps(np.array(HOME_Q)))
            return (yield from cell.move_through_steps([np.array(loc.position, dtype=float)]))
        if step.do == "idle":
            return (yield from cell.hold_steps(0.1))
        return PickPlaceResult(False, step.part or "", f"the robot has no skill for {step.do}", None)

    # -- human -----------------------------------------------------------------------------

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

    def _start_human(self, job: Job) -> None:
        step = job.step
        h = _HumanJob(job, deadline_s=self.sim_time_s + HUMAN_STEP_TIMEOUT_S)
        human = self.human
        if "human-idle" in self.deviations:
            self.deviations.discard("human-idle")
            human.command(Wait(4.0))
            self.deviation_log.append((self.sim_time_s, "human-idle", "the human waits 4 s"))
        if step.do == "pick":
            assert step.part is not None
            body = self._body_of(step.part, step.source)
            if "human-other-part" in self.deviations:
                others = [n for n in self.cell.part_ids if n != body and self.parts.root(n) == n
                          and self._holder_of(n) is None and self._human_may("pick", n)]
                if others:
                    self.deviations.discard("human-other-part")
                    body = others[0]
                    self.deviation_log.append((self.sim_time_s, "human-other-part",
                                               f"the human takes {body} instead of {step.part}"))
            h.command = Pick(body, self._hand(near=self.cell.part_position(body)))
        elif step.do == "place":
            assert step.at is not None and step.part is not None
            body = self._body_of(step.part, f"held:{step.agent}")
            surface = step.at
            spot = self._slot(surface, step.part, agent_type="human")
            hand = self._hand(body)
            h.command = Place((float(spot[0]), float(spot[1]), float(spot[2])), hand, surface)
            h.commands.append(Retreat(hand))  # the empty hand withdraws from the shared fixture
            if "unknown-state" in self.deviations:
                extra = self._unasked_move(body, spot)
                if extra:
                    self.deviations.discard("unknown-state")
                    h.commands.extend(extra)
                    h.track = extra[-2]  # the step ends once the unasked move is done
        elif step.do == "insert":
            assert step.onto is not None and step.part is not None
            onto = self.parts.root(self._body_of(step.onto, step.onto_place))
            compound = self.model.compounds[self.model.combine[(step.part, step.onto)]]
            body = self._body_of(step.part, f"held:{step.agent}")
            hand = self._hand(body)
            ox, oy, oz = (float(v) for v in compound.offset)
            shared = bool(step.onto_place and step.onto_place.startswith(HELD))
            h.command = Insert(onto, (ox, oy, oz), hand, hold_on=shared)
            if not shared:
                h.commands.append(Retreat(hand))
        elif step.do == "receive":
            assert step.part is not None
            body = self._grasp_body(step.part) if step.giver in self.robot_agents else self._body_of(step.part, None)
            bottom, _ = self.parts.pose(body)
            pos = np.asarray(bottom) + np.array([0.0, 0.0, 0.5 * self.cell.part_types[body].size[2]])
            hand = self._hand(near=pos)
            h.command = Receive((float(pos[0]), float(pos[1]), float(pos[2])), hand, part=self.parts.root(body))
            h.done_when = lambda: any(self.parts.root(p) == self.parts.root(body) for p in self.human.held.values())
        elif step.do == "release":
            hand = next(iter(self.human.held), "right")
            h.command = Drop(hand)
            h.commands.append(Retreat(hand))
        elif step.do == "hold" and step.part is not None and self.human.held:
            # Holding a part means keeping it close to the body, out of the robot's way
            # (a part held over the table would stop the robot working beside it).
            held = [hand for hand, p in self.human.held.items()
                    if self.cell.part_types[p].name in self.model.components(step.part)]
            h.command = Retreat(held[0]) if held else None
        elif step.do in ("hold", "idle", "move_to"):
            h.command = None
        else:
            job.finish(FAILED, self.sim_time_s, f"the simulated human has no skill for {step.do}")
            return
        if h.command is None:
            job.finish(SUCCEEDED, self.sim_time_s)
            return
        if self.confirm is not None:  # the person acts first; the simulated human follows
            h.waiting = f"{step.agent}: {step.name[len(step.agent):].strip()}"
            self._humans.append(h)
            return
        human.command(h.command, *h.commands)
        self._humans.append(h)

    def _unasked_move(self, busy: str, reserved: np.ndarray) -> list[Any]:
        """Commands for a move nobody asked for: another free part the human may handle, to
        another surface (the ``unknown-state`` deviation)."""
        for name in sorted(self.cell.part_ids):
            if name == busy or self.parts.root(name) != name or self._holder_of(name) is not None:
                continue
            if not (self._human_may("pick", name) and self._human_may("place", name)):
                continue
            here = self.perceive()
            kind = self.cell.part_types[name].name
            where = next((p for t, p in here.objects if t == kind), None)
            others = [s for s in self.model.surfaces if s != where]
            if not others:
                continue
            spot = self._slot(others[0], kind, reserved=[reserved], agent_type="human")
            hand = self._hand(near=self.cell.part_position(name))
            self.deviation_log.append((self.sim_time_s, "unknown-state",
                                       f"the human also moves {kind} to {others[0]}, unasked"))
            return [Pick(name, hand), Place((float(spot[0]), float(spot[1]), float(spot[2])), hand, others[0]),
                    Retreat(hand)]
        return []

    def _human_may(self, atomic: str, body: str) -> bool:
        t = self.cell.part_types[body].name
        return self.model.affords(t, "human", atomic)

    def _ask_person(self) -> None:
        """Real-human mode: poll the person about the first human step that waits (one at a
        time, in order).  On True the simulated human carries the step out, so that the cell
        stays in step with what the person did; on False the step fails."""
        h = next((h for h in self._humans if h.waiting is not None and not h.job.done), None)
        if h is None or self.confirm is None or h.waiting is None:
            return
        answer = self.confirm(h.waiting)
        if answer is None:
            return
        h.waiting = None
        if answer:
            h.deadline_s = self.sim_time_s + HUMAN_STEP_TIMEOUT_S
            self.human.command(h.command, *h.commands)
        else:
            h.job.finish(FAILED, self.sim_time_s, PERSON_FAILED)

    def _poll_humans(self) -> None:
        self._ask_person()
        results = {id(r.command): r for r in self.human.results}
        for h in self._humans:
            if h.job.done or h.waiting is not None:
                continue
            result = results.get(id(h.track if h.track is not None else h.command))
            if result is not None and result.status != "succeeded":
                h.job.finish(FAILED, self.sim_time_s, result.reason)
            elif h.done_when is not None and h.done_when():
                h.job.finish(SUCCEEDED, self.sim_time_s)
            elif result is not None and h.done_when is None:
                h.job.finish(SUCCEEDED, self.sim_time_s)
            elif self.sim_time_s > h.deadline_s:
                h.job.finish(FAILED, self.sim_time_s, f"the human did not finish within {HUMAN_STEP_TIMEOUT_S:.0f} s")
        self._humans = [h for h in self._humans if not h.job.done]


__all__ = ["CONTROL_PERIOD_S", "DEVIATIONS", "PERSON_FAILED", "Confirm", "SimWorld"]
