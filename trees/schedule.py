"""The schedule of a concurrent run: which actions are dispatched, and when a step may run.

Every action that a concurrent tree starts (or, in a recipe, will start) is an :class:`Entry`
of the tree's :class:`Schedule`, numbered in the order of the taught sequence: an entry with
a lower number comes first in the process.  Its skill subtree (:func:`scheduled_skill_tree`)
is the usual one (prerequisites, guarded steps, record) with two gates:

- the prerequisite check waits until every earlier entry has no step left to do for one of
  the action's agents (the agents' previous actions are then recorded);
- each step waits for the steps of its own action that it follows (``StepSpec.follows``: all
  earlier ones but another agent's trailing motion, which runs in a branch of its own beside
  the rest), and while a step still to do of an earlier, unfinished entry conflicts with it
  (:mod:`knowledge.independence`): the step never touches an object or place that an earlier
  action still takes or changes.  A step whose earlier entry failed fails with it.

Later entries wait for earlier ones, never the other way round, so two actions never wait
for each other.  A step that conflicts with nothing unfinished runs at once: the robot picks
the heater while the person still seats the base, and inserts it when the base is there.
"""

from __future__ import annotations

from collections import Counter
from dataclasses import dataclass, field

import py_trees
from py_trees.common import ParallelPolicy, Status

from knowledge.independence import Footprint, action_footprint, step_footprints
from knowledge.model import Model
from knowledge.proposals import Action, engine_for
from knowledge.state import ProcessState
from skills.behaviours import PrerequisiteGuard, RecordAction, SkillSequence, StepSkill
from skills.spec import SkillSpec, StepSpec, describe_skill

PENDING = "pending"
RUNNING = "running"
DONE = "done"
FAILED = "failed"
RETIRED = "retired"  #: failed, and the deviation is resolved: it blocks nothing any more


@dataclass
class Entry:
    """One dispatched (or, in a recipe, planned) action."""

    n: int
    action: Action
    footprint: Footprint
    status: str = PENDING
    steps: tuple[Footprint, ...] = ()  #: the footprints of its steps, in the model's order
    done: set[int] = field(default_factory=set)  #: the steps that have finished

    @property
    def agents(self) -> frozenset[str]:
        return frozenset(self.action.agents)

    def left(self) -> Footprint:
        """What the entry still takes or changes: while it is pending or running, the union
        of its steps that have not finished (all of it without step footprints); once it
        failed, all of it (what it did is not known)."""
        if self.status == FAILED or not self.steps:
            return self.footprint
        return Footprint.union(fp for i, fp in enumerate(self.steps) if i not in self.done)

    @property
    def finished(self) -> bool:
        return self.status in (DONE, FAILED, RETIRED)


@dataclass
class Schedule:
    """The entries of one concurrent tree, in process order, and what the dispatch knows:
    ``projected`` is the state once every running entry has finished (None: read the world);
    ``teacher`` the lane whose deviation is being taught (the other lanes start nothing);
    ``base`` the state last perceived with nothing running (the entries since start there)."""

    entries: list[Entry] = field(default_factory=list)
    projected: ProcessState | None = None
    teacher: str | None = None
    base: ProcessState | None = None  #: the state last perceived with nothing running

    def add(self, action: Action, footprint: Footprint, status: str = PENDING,
            steps: tuple[Footprint, ...] = ()) -> Entry:
        entry = Entry(len(self.entries), action, footprint, status, steps)
        self.entries.append(entry)
        return entry

    def unfinished(self, before: int | None = None) -> list[Entry]:
        return [e for e in self.entries if not e.finished and (before is None or e.n < before)]

    def running(self) -> list[Entry]:
        return [e for e in self.entries if e.status == RUNNING]

    def busy(self, agent: str) -> Entry | None:
        """The running entry that still has a step of ``agent`` to do, if any."""
        return next((e for e in self.running() if agent in e.left().agents), None)

    def blockers(self, n: int, footprint: Footprint) -> list[Entry]:
        """The entries before ``n``, unfinished or failed, whose steps still to do conflict
        with ``footprint``."""
        return [e for e in self.entries
                if e.n < n and e.status not in (DONE, RETIRED) and e.left().conflicts(footprint)]

    def agent_blockers(self, n: int, agents: frozenset[str]) -> list[Entry]:
        """The entries before ``n``, unfinished or failed, with a step still to do for one of
        ``agents``."""
        return [e for e in self.entries
                if e.n < n and e.status not in (DONE, RETIRED) and e.left().agents & agents]

    def unexplained(self, objects: tuple[tuple[str, str], ...]) -> tuple[tuple[str, str], ...]:
        """The object entries whose count in the perceived ``objects`` differs from the
        projected state's although no step still to do of a running entry takes or adds them:
        a change nobody was asked for (the person moved a part).  Empty when nothing runs, or
        when an action has failed (its lane deals with it)."""
        running = self.running()
        if self.projected is None or not running or any(e.status == FAILED for e in self.entries):
            return ()
        expected = Counter(self.projected.objects)
        seen = Counter(objects)
        changing = set().union(*(e.left().objects for e in running))
        return tuple(sorted(k for k in set(expected) | set(seen)
                            if expected[k] != seen[k] and k not in changing))

    def retire(self) -> None:
        """A deviation is resolved: the failed entries no longer block what comes after them."""
        for e in self.entries:
            if e.status == FAILED:
                e.status = RETIRED


def _wait_or_fail(node: py_trees.behaviour.Behaviour, blockers: list[Entry]) -> Status | None:
    failed = [e for e in blockers if e.status == FAILED]
    if failed:
        node.feedback_message = f"{failed[0].action.id}, which it waits for, failed"
        return Status.FAILURE
    if blockers:
        node.feedback_message = f"waiting for {blockers[0].action.id}"
        return Status.RUNNING
    return None


class ScheduledAction(SkillSequence):
    """The skill subtree of one action in a concurrent tree (a Sequence with memory): it keeps
    its schedule entry's status.  With ``entry`` None (a policy branch) a new entry is added to
    the schedule each time the action starts, and ``schedule.projected`` becomes the state the
    action leads to."""

    def __init__(self, spec: SkillSpec, schedule: Schedule, footprint: Footprint,
                 steps: tuple[Footprint, ...], entry: Entry | None = None):
        self.spec = spec
        self.schedule = schedule
        self.footprint = footprint
        self.steps = steps
        self.entry = entry
        self._fixed = entry is not None
        gated = [GatedStep(step, self, fp) for step, fp in zip(spec.steps, steps, strict=True)]
        # A step that a later step need not follow (another agent's trailing motion) runs in
        # its own branch beside the rest of the action.
        released = [i for i, _ in enumerate(spec.steps)
                    if any(i not in later.follows for later in spec.steps[i + 1:])]
        children: list[py_trees.behaviour.Behaviour] = [GatedPrerequisite(self)]
        if not released:
            children.extend(gated)
            children.append(RecordAction(spec.action))
        else:
            work = [g for i, g in enumerate(gated) if i not in released]
            branches = [py_trees.composites.Sequence(f"{spec.action.id}: the work", memory=True,
                                                     children=[*work, RecordAction(spec.action)])]
            for agent in dict.fromkeys(spec.steps[i].agent for i in released):
                moves = [gated[i] for i in released if spec.steps[i].agent == agent]
                branches.append(py_trees.composites.Sequence(f"{spec.action.id}: {agent} moves on",
                                                             memory=True, children=moves))
            children.append(py_trees.composites.Parallel(
                f"{spec.action.id}: side by side", policy=ParallelPolicy.SuccessOnAll(synchronise=True),
                children=branches))
        super().__init__(spec.action.id, memory=True, children=children)

    @property
    def skill_action(self) -> Action:
        # the record may sit inside the side-by-side branch, not among the direct children
        return self.spec.action

    @property
    def n(self) -> int:
        return self.entry.n if self.entry is not None else len(self.schedule.entries)

    def initialise(self) -> None:
        super().initialise()
        if not self._fixed:
            self.entry = self.schedule.add(self.spec.action, self.footprint, steps=self.steps)
            self.schedule.projected = self.spec.expected
        assert self.entry is not None
        self.entry.status = RUNNING

    def terminate(self, new_status: Status) -> None:
        super().terminate(new_status)
        if self.entry is not None and self.entry.status == RUNNING:
            self.entry.status = DONE if new_status == Status.SUCCESS else FAILED


class AwaitTurn(py_trees.behaviour.Behaviour):
    """In a recipe lane, before an action: RUNNING until every earlier entry that shares one of
    its agents has finished (so the action starts, and is logged, when its agents are free);
    FAILURE when one of them failed."""

    def __init__(self, schedule: Schedule, entry: Entry):
        super().__init__(f"turn of {entry.action.id}")
        self.schedule = schedule
        self.entry = entry

    def dump_kind(self) -> str:
        return "Action"

    def update(self) -> Status:
        verdict = _wait_or_fail(self, self.schedule.agent_blockers(self.entry.n, self.entry.agents))
        if verdict is not None:
            return verdict
        self.feedback_message = "free"
        return Status.SUCCESS


class GatedPrerequisite(PrerequisiteGuard):
    """The prerequisites, checked once every earlier action of the same agents has finished
    (RUNNING until then)."""

    def __init__(self, owner: ScheduledAction):
        super().__init__(owner.spec.prerequisite)
        self.owner = owner

    def dump_kind(self) -> str:
        return "Action"  # it may wait

    def update(self) -> Status:
        owner = self.owner
        verdict = _wait_or_fail(self, owner.schedule.agent_blockers(owner.n, owner.footprint.agents))
        if verdict is not None:
            return verdict
        return super().update()


class GatedStep(StepSkill):
    """An atomic step that starts only when the steps of its action that it follows
    (``StepSpec.follows``) have finished and no earlier unfinished action still has a step to
    do that conflicts with it."""

    def __init__(self, spec: StepSpec, owner: ScheduledAction, footprint: Footprint):
        super().__init__(spec)
        self.owner = owner
        self.footprint = footprint

    def update(self) -> Status:
        entry = self.owner.entry
        assert entry is not None
        if self._phase == "pre":
            missing = [j for j in self.spec.follows if j not in entry.done]
            if missing:
                self.feedback_message = f"waiting for {self.owner.spec.steps[missing[0]].name}"
                return Status.RUNNING
            verdict = _wait_or_fail(self, self.owner.schedule.blockers(self.owner.n, self.footprint))
            if verdict is not None:
                return verdict
        status = super().update()
        if status == Status.SUCCESS:
            entry.done.add(self.spec.index)
        return status


def scheduled_skill_tree(model: Model, state: ProcessState, action: Action, schedule: Schedule,
                         entry: Entry | None = None) -> ScheduledAction:
    """The gated skill subtree of ``action`` run from ``state`` (see the module docstring)."""
    engine = engine_for(model)
    spec = describe_skill(model, state, action)
    return ScheduledAction(spec, schedule, action_footprint(engine, state, action),
                           step_footprints(engine, state, action), entry)
