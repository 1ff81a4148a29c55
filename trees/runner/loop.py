"""The run: the tick loop, its node-status watch and its result."""

from __future__ import annotations

from collections.abc import Callable, Iterable, Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

import py_trees
from py_trees.common import Status

from knowledge.learning import Profile
from knowledge.policy import PolicyStore
from knowledge.proposals import Action
from skills.behaviours import PrerequisiteGuard, RecordAction
from skills.execution import failure_message
from skills.spec import SkillSpec, StepSpec
from skills.world import World
from trees.compiler import PolicyTree
from trees.runner.log import Record, RunLog, log_time
from trees.runner.observer import JobRecord, ObservedWorld, Observer
from trees.runner.recovery import (
    MAX_FAILURES,
    TeachingRecovery,
)
from trees.teaching import (
    Teacher,
)

#: Default sim-time limit of a run [s].
TIME_LIMIT_S = 1800.0

#: ``on_tick(tree, world, log)``: called after every tick, once the tick's records are logged
#: (a front end that shows the run as it goes); it must not change the tree, the world or the log.
TickObserver = Callable[[py_trees.behaviour.Behaviour, World, RunLog], None]


@dataclass
class RunResult:
    """How a run ended: ``status`` is ``final``, ``failed`` or ``time-limit``; ``exit_code`` 0
    for ``final``, else 1; the jobs per agent; the log."""

    status: str
    exit_code: int
    message: str
    start_s: float
    end_s: float
    jobs: list[JobRecord]
    log: RunLog
    agents: dict[str, str] = field(default_factory=dict)  #: agent -> agent type
    deviations: int = 0
    taught: int = 0

    @property
    def cycle_s(self) -> float:
        return self.end_s - self.start_s


def _recorded(node: py_trees.behaviour.Behaviour) -> Action | None:
    """The action of a skill subtree (prerequisites first, its record last or, in a
    concurrent tree's action with a step beside the rest, a ``spec``), else None."""
    if not isinstance(node, py_trees.composites.Sequence) or not node.children \
            or not isinstance(node.children[0], PrerequisiteGuard):
        return None
    if isinstance(node.children[-1], RecordAction):
        return node.children[-1].action
    spec = getattr(node, "spec", None)
    return spec.action if isinstance(spec, SkillSpec) else None


def _skill_roots(root: py_trees.behaviour.Behaviour) -> dict[int, py_trees.behaviour.Behaviour]:
    return {id(node): node for node in root.iterate() if _recorded(node) is not None}


class _TreeWatch:
    """Status changes of every node, with stable ids (numbered in preorder when first seen)."""

    def __init__(self, root: py_trees.behaviour.Behaviour, log: RunLog, observer: Observer,
                 recovery: TeachingRecovery | None):
        self.root = root
        self.log = log
        self.observer = observer
        self.recovery = recovery
        self.ids: dict[int, int] = {}
        self.status: dict[int, Status] = {}
        self.started: dict[int, float] = {}
        self.version = -1
        self.refresh()

    def refresh(self) -> None:
        self.nodes = list(self._preorder(self.root))
        for node in self.nodes:
            if id(node) not in self.ids:
                self.ids[id(node)] = len(self.ids)
                self.status[id(node)] = node.status
        self.skills = _skill_roots(self.root)
        specs = {}
        for node in self.skills.values():
            for child in node.iterate():
                spec = getattr(child, "spec", None)
                if isinstance(spec, StepSpec):
                    specs[id(spec)] = node.name
        self.observer.actions_of(specs)
        if self.recovery is not None and isinstance(self.root, PolicyTree):
            self.recovery.tree_actions = dict(self.root.actions)
        self.version = getattr(self.root, "version", 0)

    @staticmethod
    def _preorder(node: py_trees.behaviour.Behaviour) -> Iterable[py_trees.behaviour.Behaviour]:
        yield node
        for child in node.children:
            yield from _TreeWatch._preorder(child)

    def check(self, now: float) -> None:
        if getattr(self.root, "version", 0) != self.version:
            self.refresh()
        for node in self.nodes:
            key = id(node)
            old, new = self.status[key], node.status
            if old == new:
                continue
            self.status[key] = new
            fields: Record = {"id": self.ids[key], "node": node.name, "old": old.name, "new": new.name}
            if new == Status.FAILURE and node.feedback_message:
                fields["feedback"] = node.feedback_message
            self.log.emit("status", now, **fields)
            if key in self.skills:
                self._action(node, old, new, now)

    def _action(self, node: py_trees.behaviour.Behaviour, old: Status, new: Status, now: float) -> None:
        action = _recorded(node)
        assert action is not None
        if old != Status.RUNNING and new != Status.INVALID:
            self.started[id(node)] = now
            world = self.observer.world
            seen = world.perceive()
            self.log.emit("action-started", now, action=action.id, agents=list(action.agents),
                          state=seen.state(world.last).key if seen.known else None, source="tree")
        if new in (Status.SUCCESS, Status.FAILURE) or (old == Status.RUNNING and new == Status.INVALID):
            start = self.started.pop(id(node), now)
            ok = new == Status.SUCCESS
            message = "" if ok else ("halted" if new == Status.INVALID else failure_message(node))
            if new == Status.INVALID and self.root.status == Status.SUCCESS:
                # Its last step made the state final: the final check ends the run before the
                # action's record is ticked.
                ok, message = True, "the final state is reached"
            self.log.emit("action-finished", now, action=action.id, ok=ok, message=message,
                          duration_s=log_time(now - start), source="tree")
            if ok and self.recovery is not None:
                self.recovery.progress()


def _why(tree: py_trees.behaviour.Behaviour) -> str:
    """Why a tree failed: in a policy tree, teaching or perception (the final check and the
    state tests fail on every tick by design); else the deepest failed behaviour."""
    if isinstance(tree, PolicyTree):
        lanes = [*getattr(tree, "teaches", ()), *getattr(tree, "perceives", ())]
        for node in lanes or (tree.teach, tree.perceive):
            if node.status == Status.FAILURE:
                return f"{node.name}: {node.feedback_message}"
    return failure_message(tree)


def run(
    tree: py_trees.behaviour.Behaviour,
    world: World,
    log: RunLog | None = None,
    *,
    teacher: Teacher | None = None,
    store: PolicyStore | None = None,
    others: Sequence[Profile] = (),
    time_limit_s: float = TIME_LIMIT_S,
    max_failures: int = MAX_FAILURES,
    header: Mapping[str, Any] | None = None,
    on_tick: TickObserver | None = None,
) -> RunResult:
    """Tick ``tree`` in ``world`` (stepping the world after every tick) until the final state,
    an unrecoverable failure, or ``time_limit_s`` [s] of simulated time; every event goes to
    ``log``.  ``teacher`` and ``store`` (the policy file that learns the taught steps) let a
    compiled policy recover from deviations; ``header`` adds fields to the first record;
    ``on_tick`` (see :data:`TickObserver`) watches the run tick by tick."""
    log = log or RunLog()
    model = world.model
    observer = Observer(world, log)
    observed = ObservedWorld(world, observer)
    recovery = TeachingRecovery(model, store, teacher, observed, log, others=others,
                                max_failures=max_failures)
    for node in tree.iterate():
        node.setup(world=observed, recovery=recovery)
    start = world.sim_time_s
    log.emit("run", start, tree=tree.name, model=model.name, period_s=log_time(world.period_s),
             time_limit_s=log_time(time_limit_s), **dict(header or {}))
    watch = _TreeWatch(tree, log, observer, recovery)
    recovery.before_deviation = lambda: watch.check(world.sim_time_s)
    observer.check()
    status, message = "failed", ""
    while True:
        tree.tick_once()
        now = world.sim_time_s
        watch.check(now)
        observer.check()
        if on_tick is not None:
            on_tick(tree, world, log)
        if tree.status == Status.SUCCESS:
            seen = world.perceive()
            if seen.known and (seen.state(world.last).is_final(model) or isinstance(tree, PolicyTree)):
                status, message = "final", "the final state is reached"
            else:
                status, message = "failed", "the tree finished but the final state is not reached"
            break
        if tree.status == Status.FAILURE:
            status, message = "failed", _why(tree)
            break
        if now - start >= time_limit_s:
            tree.stop(Status.INVALID)
            watch.check(now)
            status, message = "time-limit", f"the sim-time limit of {time_limit_s:g} s is reached"
            break
        observed.step()
    end = world.sim_time_s
    observer.close_jobs(end)
    code = 0 if status == "final" else 1
    deviations = len(log.of("deviation"))
    taught = sum(1 for r in log.of("resolution") if r["how"] == "taught")
    log.emit("end", end, status=status, exit=code, message=message, cycle_s=log_time(end - start),
             deviations=deviations, taught=taught)
    log.close()
    agents = {a: model.agent_type(a) for a in sorted(model.agents)}
    return RunResult(status, code, message, start, end, observer.jobs, log, agents, deviations, taught)

