"""Skills as py_trees behaviours.

Every action class of a model maps to a skill:

- each *atomic* class to a :class:`StepSkill` (an atomic skill), looked up by name in
  :data:`ATOMIC_SKILLS`, the registry of what the world can carry out;
- each *basic* or *collaborative* class to a subtree built by :func:`skill_tree`::

      [-] robot+human:handover_and_insert:ring:heater+base      (Sequence, memory)
          --> robot and human ready for handover and insert?    (prerequisites, once)
          --> robot move_to at handover                         (StepSkill: pre/hold/post)
          --> human receive ring from robot
          --> robot release
          --> robot move_to at home
          --> human insert ring onto heater+base
          --> done: robot+human:handover_and_insert:ring:heater+base  (records it)

A behaviour's constructor works offline (any tree can be built and rendered without a
simulator); the world arrives through ``setup(world=...)``; ``update()`` never blocks: it reads
the perceived world and the state of its job, which the runner advances between ticks.

Guards (see :mod:`skills.spec`): pre conditions are checked once on entry, hold conditions on
every tick while the step runs, post conditions on success.  A failed guard ends the skill
with FAILURE and a feedback message naming the condition (``hold: ring on table, or held by
robot? no``); it is a deviation for the tree to handle, not an exception.  While perception
reports an unknown state the skill waits for it to settle (at most :data:`SETTLE_S` of sim
time), never acting on a guess.  Halting a running skill stops its motion smoothly and never
reports success.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import py_trees
from py_trees.common import Status

from knowledge.errors import Diagnostic, InputError, did_you_mean, one_of
from knowledge.model import SELF_ROLE, Model
from knowledge.proposals import Action
from knowledge.state import ProcessState
from skills.spec import Condition, Prerequisite, SkillSpec, StepSpec, describe_skill
from skills.world import FAILED, STOPPED, SUCCEEDED, Job, World

#: Longest wait for perception to settle on a known state before a guard is decided [s].
SETTLE_S = 2.0


@dataclass(frozen=True)
class AtomicSkill:
    """The registry entry of an atomic skill: what it does and which agent types the world
    can carry it out for."""

    name: str
    description: str
    agent_types: frozenset[str]


ATOMIC_SKILLS: Mapping[str, AtomicSkill] = {
    s.name: s for s in (
        AtomicSkill("pick", "take a part from a surface (robot: approach, grasp, check, lift)",
                    frozenset({"robot", "human"})),
        AtomicSkill("place", "put the held part on a surface and let go", frozenset({"robot", "human"})),
        AtomicSkill("insert", "put the held part onto another part at its compound offset",
                    frozenset({"robot", "human"})),
        AtomicSkill("hold", "keep holding the part (checks the grasp)", frozenset({"robot", "human"})),
        AtomicSkill("receive", "take a part that another agent presents", frozenset({"human"})),
        AtomicSkill("release", "let go of a part that another agent holds too", frozenset({"robot", "human"})),
        AtomicSkill("move_to", "move to a pose (the handover pose, home)", frozenset({"robot", "human"})),
        AtomicSkill("idle", "do nothing", frozenset({"robot", "human"})),
    )
}


class SkillError(InputError):
    """A model names an action class that no skill carries out."""

    kind = "skill"


def check_skills(model: Model) -> None:
    """Raise :class:`SkillError` naming every atomic class (and agent type) without a skill."""
    problems = []
    for name in model.atomic:
        if name not in ATOMIC_SKILLS:
            problems.append(Diagnostic(model.source, 0, 0, "no-skill",
                                       f"action class '{name}' has no skill behind it; skills: "
                                       f"{one_of(ATOMIC_SKILLS)}" + did_you_mean(name, ATOMIC_SKILLS)))
    for agent_type, names in sorted(model.capabilities.items()):
        for name in sorted(names):
            skill = ATOMIC_SKILLS.get(name)
            if skill is not None and agent_type not in skill.agent_types:
                problems.append(Diagnostic(model.source, 0, 0, "no-skill",
                                           f"no skill carries out '{name}' for a {agent_type}"))
    if problems:
        raise SkillError(problems)


class UsesWorld:
    """Mixin for behaviours that read or act in a world: it arrives through
    ``setup(world=...)`` (so a tree can be built offline and set up later); ``self.world``
    raises a clear error until then."""

    _world_ref: World | None = None
    name: str

    def setup(self, **kwargs: Any) -> None:
        world = kwargs.get("world")
        if world is not None:
            self._world_ref = world

    @property
    def world(self) -> World:
        if self._world_ref is None:
            raise RuntimeError(f"{self.name}: not set up with a world (call setup(world=...))")
        return self._world_ref

    @property
    def has_world(self) -> bool:
        return self._world_ref is not None


def _fails(conditions: tuple[Condition, ...], objects: tuple[tuple[str, str], ...]) -> Condition | None:
    for c in conditions:
        if not c.test(objects):
            return c
    return None


class StepSkill(UsesWorld, py_trees.behaviour.Behaviour):
    """One atomic step of an action by one agent, guarded by its pre, hold and post
    conditions, carried out by the world as a job."""

    def __init__(self, spec: StepSpec, name: str | None = None):
        super().__init__(name or spec.name)
        self.spec = spec
        self.job: Job | None = None
        self._phase = "pre"
        self._waited_since: float | None = None

    def dump_kind(self) -> str:
        return "Action"

    def dump_type(self) -> str:
        """The skill class (``Pick``, ``Insert``, ``MoveTo``): one node type per atomic skill,
        whatever its parameters."""
        return "".join(word.capitalize() for word in self.spec.do.split("_"))

    def dump_attributes(self) -> dict[str, str]:
        out = {"agent": self.spec.agent}
        for key in ("part", "onto", "at", "giver"):
            value = getattr(self.spec, key)
            if value:
                out[key] = value
        return out

    def initialise(self) -> None:
        self.job = None
        self._phase = "pre"
        self._waited_since = None

    def _settled(self) -> tuple[tuple[str, str], ...] | None:
        """The perceived objects, or None while perception has not settled (within SETTLE_S)."""
        world = self.world
        seen = world.perceive()
        if seen.known:
            self._waited_since = None
            return seen.objects
        if self._waited_since is None:
            self._waited_since = world.sim_time_s
        if world.sim_time_s - self._waited_since > SETTLE_S:
            raise _Unknown("; ".join(seen.reasons) or "perception reports an unknown state")
        return None

    def _guard(self, phase: str, conditions: tuple[Condition, ...]) -> Status | None:
        """Check settled-state conditions: RUNNING while perception settles, FAILURE naming
        the first false condition, None when all hold."""
        objects = self._settled()
        if objects is None:
            self.feedback_message = "waiting for perception to settle"
            return Status.RUNNING
        failed = _fails(conditions, objects)
        if failed is not None:
            self.feedback_message = f"{phase}: {failed.question} no"
            return Status.FAILURE
        return None

    def update(self) -> Status:
        world = self.world
        try:
            if self._phase == "pre":
                verdict = self._guard("pre", self.spec.pre)
                if verdict is not None:
                    return verdict
                self.job = world.start(self.spec)
                self._phase = "run"
                self.feedback_message = "started"
                return Status.RUNNING
            assert self.job is not None
            if self._phase == "run":
                seen = world.perceive()
                if seen.known:
                    failed = _fails(self.spec.hold, seen.objects)
                    if failed is not None:
                        world.stop(self.job)
                        self.feedback_message = f"hold: {failed.question} no"
                        return Status.FAILURE
                if not self.job.done:
                    self.feedback_message = "running"
                    return Status.RUNNING
                if self.job.status != SUCCEEDED:
                    self.feedback_message = f"{self.job.status}: {self.job.message}"
                    return Status.FAILURE
                self._phase = "post"
            verdict = self._guard("post", self.spec.post)
            if verdict is not None:
                return verdict
            self.feedback_message = "done"
            return Status.SUCCESS
        except _Unknown as unknown:
            if self.job is not None and not self.job.done:
                world.stop(self.job)
            self.feedback_message = f"{self._phase}: state unknown: {unknown}"
            return Status.FAILURE

    def terminate(self, new_status: Status) -> None:
        if self.job is not None and not self.job.done and self.has_world:
            # Halted (or failed) while running: stop smoothly; never a success.
            self.world.stop(self.job)
        if new_status == Status.INVALID and self.job is not None and self.job.status not in (FAILED, STOPPED):
            self.feedback_message = "halted"


class _Unknown(Exception):
    pass


class PrerequisiteGuard(UsesWorld, py_trees.behaviour.Behaviour):
    """The prerequisites of an action on the agents' previous actions, checked once."""

    def __init__(self, prerequisite: Prerequisite):
        super().__init__(prerequisite.question)
        self.prerequisite = prerequisite

    def dump_kind(self) -> str:
        return "Condition"

    def dump_attributes(self) -> dict[str, str]:
        return {"action": self.prerequisite.action, **role_ports(self.prerequisite.roles)}

    def update(self) -> Status:
        last = self.world.last
        if self.prerequisite.test(last):
            self.feedback_message = "yes"
            return Status.SUCCESS
        agents = dict(self.prerequisite.roles)
        self.feedback_message = "no: " + ", ".join(f"{a} after {last.get(a)}" for a in agents.values())
        return Status.FAILURE


class RecordAction(UsesWorld, py_trees.behaviour.Behaviour):
    """Records a finished action as the agents' previous action."""

    def __init__(self, action: Action):
        super().__init__(f"done: {action.id}")
        self.action = action

    def dump_kind(self) -> str:
        return "Action"

    def dump_attributes(self) -> dict[str, str]:
        return {"action": self.action.name, **skill_ports(self.action)}

    def update(self) -> Status:
        self.world.record(self.action)
        return Status.SUCCESS


def role_ports(roles: tuple[tuple[str, str], ...]) -> dict[str, str]:
    """The agents of an action by role, as dump ports (a basic action's role ``self`` is
    ``agent``, as on the atomic skills)."""
    return {("agent" if role == SELF_ROLE else role): agent for role, agent in roles}


def skill_ports(action: Action) -> dict[str, str]:
    """The parameters of a bound action as the ports of its skill's node type: its agents by
    role, ``part``, ``target`` and, where the action names them, the surfaces they are taken
    from (``part_source``, ``target_source``)."""
    out = role_ports(action.roles)
    for key in ("part", "target", "part_source", "target_source"):
        value = getattr(action, key)
        if value is not None:
            out.setdefault(key, value)
    return out


class SkillSequence(py_trees.composites.Sequence):
    """The subtree of a basic or collaborative skill (a Sequence with memory: the
    prerequisites, the atomic steps, the record).  In the dumps it is one node type per action
    class (``PickAndInsert``, ``HandoverAndInsert``), its parameters as ports."""

    @property
    def skill_action(self) -> Action | None:
        for child in reversed(self.children):
            if isinstance(child, RecordAction):
                return child.action
        return None

    def dump_type(self) -> str:
        action = self.skill_action
        name = action.name if action is not None else self.name
        return "".join(word.capitalize() for word in name.split("_"))

    def dump_attributes(self) -> dict[str, str]:
        action = self.skill_action
        return skill_ports(action) if action is not None else {}


def skill_tree(model: Model, state: ProcessState, action: Action) -> SkillSequence:
    """The subtree of a basic or collaborative action run from ``state`` (see the module
    docstring for its shape)."""
    spec = describe_skill(model, state, action)
    return skill_tree_of(spec)


def skill_tree_of(spec: SkillSpec) -> SkillSequence:
    children: list[py_trees.behaviour.Behaviour] = [PrerequisiteGuard(spec.prerequisite)]
    children.extend(StepSkill(step) for step in spec.steps)
    children.append(RecordAction(spec.action))
    root = SkillSequence(spec.action.id, memory=True, children=children)
    return root


def tick_until_done(root: py_trees.behaviour.Behaviour, world: World, timeout_s: float = 600.0) -> Status:
    """Tick ``root`` and step ``world`` after every tick until it finishes or ``timeout_s``
    of sim time pass (then it is halted and FAILURE returned)."""
    start = world.sim_time_s
    while True:
        root.tick_once()
        if root.status in (Status.SUCCESS, Status.FAILURE):
            return root.status
        if world.sim_time_s - start > timeout_s:
            root.stop(Status.INVALID)
            return Status.FAILURE
        world.step()
