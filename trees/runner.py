"""The runner: ticks a compiled tree in a world, logs every event, and reports the cycle.

:func:`run` ticks the tree and steps the world once after every tick, until the final state
(exit status 0), an unrecoverable failure (1), or the sim-time limit (1).  Everything that
happens is one record of the JSONL log (``run.jsonl``; record types in ``docs/running.md``):
node status changes, perceived state changes, actions started and finished, the atomic jobs
of each agent, one record per executed robot trajectory (``world.reports``), the world's own
deviation notes, each deviation of the tree and its resolution.  Records have sorted keys and
carry simulated time only, so the same seed gives a byte-identical log.

Deviations go to a :class:`TeachingRecovery`: a :class:`trees.teaching.TeachingSession` from
the perceived state with a teacher (a teacher script, the built-in shortest-path teacher, or
the terminal), whose picks are carried out in the same world and learned through the policy
store (saved atomically); the taught step is spliced into the running tree.  While the
teacher teaches, the tree waits (the taught action runs in the world through
:class:`skills.execution.WorldExecutor`, logged like any other).  The number of consecutive
deviations without progress is bounded (:data:`MAX_FAILURES`), so a run never loops forever.

:func:`cycle_report` splits the cycle time by agent from the jobs' start and finish times and
:func:`write_timeline` draws one row per agent with a bar per atomic step.
"""

from __future__ import annotations

import dataclasses
import io
import json
import os
from collections import Counter
from collections.abc import Callable, Iterable, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, TextIO

import py_trees
from py_trees.common import Status

from knowledge.errors import InputError
from knowledge.learning import Profile
from knowledge.model import Model
from knowledge.policy import PolicyStore
from knowledge.proposals import Action, Engine, InfeasibleAction, engine_for
from knowledge.state import ProcessState
from skills.behaviours import PrerequisiteGuard, RecordAction
from skills.execution import WorldExecutor, failure_message
from skills.spec import StepSpec
from skills.world import FAILED, Job, Perceived, SymbolicWorld, World
from trees.compiler import ACTION_LIMIT_S, Deviation, PolicyTree, Resolution
from trees.teaching import (
    Choice,
    ScriptTeacher,
    SessionError,
    StepResult,
    Teacher,
    TeacherScript,
    TeachingSession,
    load_script,
)

#: Default sim-time limit of a run [s].
TIME_LIMIT_S = 1800.0
#: Consecutive deviations (and failed taught executions) without a finished action before the
#: run gives up.
MAX_FAILURES = 5
#: Deviations in one and the same state before the run gives up: teaching that keeps coming
#: back to a state is a loop, not progress.
MAX_REVISITS = 3
#: Commands a teacher may give in one deviation without a successful pick (undo, why, ...).
MAX_COMMANDS = 50
#: Deviation kinds that ``--deviate`` accepts (carried out by the world).
DEVIATION_KINDS = ("human-other-part", "grasp-fail", "unknown-state", "human-idle")
#: The built-in scripted teacher's name for ``--teacher``.
SHORTEST_PATH = "shortest-path"

Record = dict[str, Any]


def _t(value: float) -> float:
    """A time for the log [s], rounded to the microsecond (readable, and the same on every
    machine that computes the same floats)."""
    return round(float(value), 6)


# ---------------------------------------------------------------------------------------------
# The log


class RunLog:
    """The records of a run: kept in memory, streamed to ``path`` (JSONL, sorted keys) and
    announced on ``progress`` (one line per action, deviation and resolution)."""

    PROGRESS = ("action-started", "action-finished", "deviation", "resolution", "end")

    def __init__(self, path: str | os.PathLike[str] | None = None,
                 progress: Callable[[str], None] | None = None):
        self.records: list[Record] = []
        self.path = Path(path) if path is not None else None
        self.progress = progress
        self._file: TextIO | None = None
        if self.path is not None:
            self.path.parent.mkdir(parents=True, exist_ok=True)
            self._file = open(self.path, "w", encoding="utf-8", newline="\n")

    def emit(self, event: str, t: float, **fields: Any) -> Record:
        record: Record = {"event": event, "t": _t(t), **fields}
        self.records.append(record)
        if self._file is not None:
            self._file.write(json.dumps(record, sort_keys=True, ensure_ascii=False) + "\n")
        if self.progress is not None and event in self.PROGRESS:
            self.progress(progress_line(record))
        return record

    def close(self) -> None:
        if self._file is not None:
            self._file.flush()
            os.fsync(self._file.fileno())
            self._file.close()
            self._file = None

    def of(self, event: str) -> list[Record]:
        return [r for r in self.records if r["event"] == event]


def progress_line(r: Record) -> str:
    """One line of progress for a record."""
    t = f"{r['t']:8.2f} s"
    e = r["event"]
    if e == "action-started":
        return f"{t}  start     {r['action']}" + (" (teaching)" if r.get("source") == "teaching" else "")
    if e == "action-finished":
        verdict = "done" if r["ok"] else "FAILED"
        tail = f": {r['message']}" if not r["ok"] and r.get("message") else ""
        return f"{t}  {verdict:8}  {r['action']} ({r['duration_s']:.2f} s){tail}"
    if e == "deviation":
        return f"{t}  DEVIATION {r['n']}: {r['kind']}: {r['message']} (now {r['state']})"
    if e == "resolution":
        what = f" {r['action']} ({r['branch']})" if r.get("action") else ""
        return f"{t}  resolved {r['n']}: {r['how']}{what}{': ' + r['message'] if r.get('message') else ''}"
    if e == "end":
        return f"{t}  end: {r['status']}: {r['message']}"
    return f"{t}  {e}"


# ---------------------------------------------------------------------------------------------
# Watching the world


@dataclass
class JobRecord:
    """One atomic step of one agent, from its start to its finish [s]."""

    agent: str
    agent_type: str
    step: str
    action: str | None
    start_s: float
    end_s: float | None = None
    status: str = "running"


def _plain(value: Any) -> Any:
    """A world event as JSON data (dataclasses as dicts, tuples as lists, numbers as floats)."""
    if dataclasses.is_dataclass(value) and not isinstance(value, type):
        return _plain(dataclasses.asdict(value))
    if isinstance(value, Mapping):
        return {str(k): _plain(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [_plain(v) for v in value]
    if isinstance(value, bool | str) or value is None:
        return value
    if isinstance(value, int | float):
        return _t(value) if isinstance(value, float) else value
    try:
        return _t(float(value))
    except (TypeError, ValueError):
        return str(value)


TRAJECTORY_FIELDS = ("duration_s", "peak_velocity_ratio", "peak_acceleration_ratio",
                     "peak_tool_speed", "min_separation", "human_in_zone")


class Observer:
    """Turns what the world does into records: jobs, perceived states, trajectories, the
    world's deviation notes."""

    def __init__(self, world: World, log: RunLog):
        self.world = world
        self.log = log
        self.jobs: list[JobRecord] = []
        self._running: list[tuple[Job, JobRecord]] = []
        self._specs: dict[int, str] = {}  # id(StepSpec) -> action id (tree actions)
        self.teaching_action: str | None = None
        self._perceived: tuple[bool, str | None] | None = None
        self._reports = 0
        self._notes = 0

    def actions_of(self, specs: Mapping[int, str]) -> None:
        self._specs = dict(specs)

    def job_started(self, job: Job) -> None:
        step = job.step
        action = self._specs.get(id(step), self.teaching_action)
        record = JobRecord(step.agent, step.agent_type, step.name, action, job.started_s)
        self.jobs.append(record)
        self._running.append((job, record))
        self.log.emit("job-started", job.started_s, agent=step.agent, step=step.name, action=action)

    def check(self) -> None:
        """Finished jobs, perceived state, new trajectory reports and world notes."""
        still = []
        for job, record in self._running:
            if job.done:
                record.end_s = job.finished_s if job.finished_s is not None else self.world.sim_time_s
                record.status = job.status
                self.log.emit("job-finished", record.end_s, agent=record.agent, step=record.step,
                              action=record.action, status=job.status, message=job.message,
                              start=_t(record.start_s))
            else:
                still.append((job, record))
        self._running = still
        now = self.world.sim_time_s
        seen = self.world.perceive()
        key = seen.state(self.world.last).key if seen.known else None
        if self._perceived != (seen.known, key):
            self._perceived = (seen.known, key)
            self.log.emit("perceived", now, known=seen.known, state=key, reasons=list(seen.reasons))
        reports = getattr(self.world, "reports", None) or []
        for report in reports[self._reports:]:
            fields = {name: _plain(getattr(report, name, None)) for name in TRAJECTORY_FIELDS}
            self.log.emit("trajectory", now, action=self._current_robot_action(), **fields)
        self._reports = len(reports)
        notes = getattr(self.world, "deviation_log", None) or []
        for note in notes[self._notes:]:
            at, kind, detail = note
            self.log.emit("injected", at, kind=kind, detail=detail)
        self._notes = len(notes)

    def _current_robot_action(self) -> str | None:
        for record in reversed(self.jobs):
            if record.agent_type == "robot":
                return record.action
        return None

    def close_jobs(self, now: float) -> None:
        for _job, record in self._running:
            record.end_s, record.status = now, "unfinished"
        self._running = []


class ObservedWorld:
    """The world as the tree sees it: every call passes through; starting a job and stepping
    the world are reported to the :class:`Observer`."""

    def __init__(self, world: World, observer: Observer):
        self.inner = world
        self.observer = observer

    @property
    def model(self) -> Model:
        return self.inner.model

    @property
    def sim_time_s(self) -> float:
        return self.inner.sim_time_s

    @property
    def period_s(self) -> float:
        return self.inner.period_s

    @property
    def last(self) -> dict[str, str]:
        return self.inner.last

    def perceive(self) -> Perceived:
        return self.inner.perceive()

    def state(self) -> ProcessState:
        return self.inner.state()

    def start(self, step: StepSpec) -> Job:
        job = self.inner.start(step)
        self.observer.job_started(job)
        return job

    def stop(self, job: Job) -> None:
        self.inner.stop(job)

    def record(self, action: Action) -> None:
        self.inner.record(action)

    def step(self) -> None:
        self.inner.step()
        self.observer.check()

    def __getattr__(self, name: str) -> Any:
        return getattr(self.inner, name)


# ---------------------------------------------------------------------------------------------
# Teachers for deviations


def load_deviation_script(path: str | os.PathLike[str], model: Model) -> TeacherScript:
    """A teacher script (``kind: teacher-script``, see ``docs/teaching.md``) for deviations:
    checked for its format and model, but not played from the initial state (its choices are
    made where deviations happen, each checked against the proposals then).  Raises
    :class:`TeacherScriptError`."""
    return load_script(path, model, play=False)


class ShortestPathTeacher:
    """A scripted teacher that needs no script: in each state it picks, among the ranked
    proposals, the first that starts a shortest action sequence to a final state or back to a
    state that the policy knows (so the run rejoins the taught process as soon as it can;
    breadth first over the engine's states, at most ``max_states`` states).  With nothing to
    reach, it quits."""

    def __init__(self, max_states: int = 20000):
        self.max_states = max_states

    def choose(self, session: TeachingSession) -> Choice:
        options = session.options()
        if not options:
            return Choice("quit")
        goals = rejoining_states(session.engine, session.model, session.profile)
        goals.discard(session.state.key)
        best = shortest_first_steps(session.engine, session.model, session.state,
                                    [o.action for o in options], self.max_states, goals)
        for option in options:
            if option.action.id in best:
                return Choice("pick", option.action.id)
        return Choice("quit")


def rejoining_states(engine: Engine, model: Model, profile: Profile) -> set[str]:
    """The states from which the policy's greedy actions lead to a final state (without a
    cycle): where a recovery may hand back to the tree."""
    good: set[str] = set(profile.final)
    bad: set[str] = set()
    for start in sorted(profile.q):
        path: list[str] = []
        key = start
        while key not in good and key not in bad and key not in path:
            state = ProcessState.from_key(key)
            if state.is_final(model):
                good.add(key)
                break
            action_id = profile.greedy(key)
            if action_id is None:
                break
            path.append(key)
            try:
                key = engine.apply(state, engine.action(state, action_id)).key
            except (InputError, InfeasibleAction):
                break
        (good if key in good or ProcessState.from_key(key).is_final(model) else bad).update(path)
    return good


def shortest_first_steps(engine: Engine, model: Model, state: ProcessState,
                         first: Sequence[Action], max_states: int = 20000,
                         goals: Iterable[str] = ()) -> set[str]:
    """The ids among ``first`` (actions feasible in ``state``) that start a shortest action
    sequence to a final state or to one of the ``goals`` (state keys); empty when none is
    found within ``max_states`` states."""
    targets = set(goals)
    level: dict[str, tuple[ProcessState, str]] = {}
    seen = {state.key}
    for action in first:
        try:
            nxt = engine.apply(state, action)
        except InfeasibleAction:
            continue
        if nxt.key not in level and nxt.key not in seen:
            level[nxt.key] = (nxt, action.id)
    while level:
        found = {aid for k, (s, aid) in level.items() if k in targets or s.is_final(model)}
        if found:
            return found
        seen.update(level)
        if len(seen) > max_states:
            return set()
        nxt_level: dict[str, tuple[ProcessState, str]] = {}
        for key in sorted(level):
            s, aid = level[key]
            for action in engine.propose(s).actions:
                n = engine.apply(s, action)
                if n.key not in seen and n.key not in nxt_level:
                    nxt_level[n.key] = (n, aid)
        level = nxt_level
    return set()


def make_teacher(spec: str | None, model: Model, stdin: TextIO | None = None,
                 out: TextIO | None = None) -> Teacher | None:
    """The teacher for deviations: ``shortest-path`` (built in), a teacher script's path, or
    None: the terminal when ``stdin`` is one, else no teacher (a deviation then ends the run)."""
    if spec == SHORTEST_PATH:
        return ShortestPathTeacher()
    if spec is not None:
        return ScriptTeacher(load_deviation_script(spec, model))
    if stdin is not None and stdin.isatty():
        from trees.cli.teach import TerminalTeacher

        return TerminalTeacher(stdin, out or io.StringIO())
    return None


# ---------------------------------------------------------------------------------------------
# Recovery: deviations into teaching


class LoggedExecutor:
    """Carries out a taught action in the run's world (a :class:`WorldExecutor`), with
    action-started / action-finished records."""

    def __init__(self, world: ObservedWorld, log: RunLog):
        self.world = world
        self.log = log
        self.inner = WorldExecutor(world)  # type: ignore[arg-type]

    def execute(self, state: ProcessState, action: Action) -> Any:
        observer = self.world.observer
        start = self.world.sim_time_s
        self.log.emit("action-started", start, action=action.id, agents=list(action.agents),
                      state=state.key, source="teaching")
        observer.teaching_action = action.id
        try:
            outcome = self.inner.execute(state, action)
        finally:
            observer.teaching_action = None
        observer.check()
        self.log.emit("action-finished", self.world.sim_time_s, action=action.id, ok=outcome.ok,
                      message=outcome.message, duration_s=_t(self.world.sim_time_s - start),
                      source="teaching")
        return outcome


class TeachingRecovery:
    """Resolves the tree's deviations (see the module docstring).

    A failed action that leaves the world in another state the tree knows needs no teaching
    (``known-state``).  Otherwise a teaching session starts from the perceived state; the
    teacher's first successful pick is learned (the store saves the policy atomically) and
    returned for splicing (``taught``); a final mark is returned as ``final``; a quit, a
    teacher that cannot go on, or more than ``max_failures`` consecutive deviations without
    progress end the run (``failed``).
    """

    def __init__(self, model: Model, store: PolicyStore | None, teacher: Teacher | None,
                 world: ObservedWorld, log: RunLog, *, others: Sequence[Profile] = (),
                 max_failures: int = MAX_FAILURES):
        self.model = model
        self.store = store
        self.teacher = teacher
        self.world = world
        self.log = log
        self.others = tuple(others)
        self.max_failures = max_failures
        self.count = 0
        self.consecutive = 0
        self.visits: dict[str, int] = {}  #: deviations per state key
        self.executor = LoggedExecutor(world, log)
        self.tree_actions: dict[str, str] = {}  #: the tree's branches: state key -> action id
        self.before_deviation: Callable[[], None] | None = None
        self._extra: Record = {}

    def progress(self) -> None:
        """An action finished: the failures are no longer consecutive."""
        self.consecutive = 0

    def handle(self, deviation: Deviation) -> Resolution:
        if self.before_deviation is not None:
            self.before_deviation()  # the failed action's records come first
        self.count += 1
        n = self.count
        self.consecutive += 1
        self.log.emit("deviation", deviation.sim_time_s, n=n, kind=deviation.kind,
                      state=deviation.state.key, known=deviation.known,
                      from_state=deviation.from_state, action=deviation.action,
                      message=deviation.message)
        resolution = self._resolve(deviation)
        fields: Record = {"n": n, "how": resolution.how, "message": resolution.message}
        if resolution.taught:
            key, action_id = resolution.taught[0]
            fields.update(action=action_id, state=key)
        self.log.emit("resolution", self.world.sim_time_s, **fields, **self._extra)
        return resolution

    def _fail(self, message: str) -> Resolution:
        self._extra = {}
        return Resolution("failed", message)

    def _resolve(self, deviation: Deviation) -> Resolution:
        self._extra = {}
        key = deviation.state.key
        self.visits[key] = self.visits.get(key, 0) + 1
        if self.visits[key] > MAX_REVISITS:
            return self._fail(f"giving up: the run deviated {self.visits[key]} times in the same state "
                              f"({key}): a loop, not progress")
        if self.consecutive > self.max_failures:
            return self._fail(f"giving up: {self.consecutive} consecutive deviations without a "
                              f"finished action (at most {self.max_failures})")
        if not deviation.needs_teaching:
            return Resolution("known-state", "the perceived state has a branch: dispatching there")
        if self.teacher is None or self.store is None:
            return self._fail(f"{deviation.kind} needs teaching, and there is no teacher "
                              "(give --teacher SCRIPT or shortest-path, or run in a terminal)")
        session = TeachingSession(self.model, self.store, self.executor, self.others,
                                  start=deviation.state)
        for _ in range(MAX_COMMANDS):
            try:
                choice = self.teacher.choose(session)
            except InputError as error:
                return self._fail("the teacher cannot go on: " + "; ".join(str(d) for d in error.diagnostics))
            if choice.kind == "quit":
                return self._fail("the teacher quit")
            try:
                if choice.kind == "pick":
                    assert choice.action is not None
                    result = session.pick(choice.action)
                    event: Any = result
                elif choice.kind == "final":
                    event = session.mark_final()
                    self._extra = {"state": session.state.key}
                    self._report(choice, event)
                    return Resolution("final", "the teacher marked the state final",
                                      finals=(session.state.key,))
                elif choice.kind == "why":
                    event = session.why_not()
                else:
                    raise SessionError("undo is not available while running: the cell cannot be "
                                       "put back; choose the step to take from here")
            except SessionError as error:
                handler = getattr(self.teacher, "rejected", None)
                if handler is None:
                    return self._fail(f"the teacher's choice cannot be made: {error}")
                handler(choice, error)
                continue
            self._report(choice, event)
            if isinstance(event, StepResult):
                if event.ok:
                    self.consecutive = 0
                    key, aid = event.before.key, event.action.id
                    self._extra = {"next": event.state.key, "q": session.profile.value(key, aid),
                                   "branch": ("unchanged" if self.tree_actions.get(key) == aid else
                                              "replaced" if key in self.tree_actions else "inserted"),
                                   "rank": event.rank, "shown": event.shown}
                    return Resolution("taught", f"learned {aid}", taught=((key, aid),))
                self.consecutive += 1
                if self.consecutive > self.max_failures:
                    return self._fail(f"giving up: {self.consecutive} consecutive failures "
                                      f"(last: {event.outcome.message})")
        return self._fail(f"no step taught after {MAX_COMMANDS} commands")

    def _report(self, choice: Choice, event: Any) -> None:
        report = getattr(self.teacher, "report", None)
        if callable(report):
            report(choice, event)


# ---------------------------------------------------------------------------------------------
# The run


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


def _skill_roots(root: py_trees.behaviour.Behaviour) -> dict[int, py_trees.behaviour.Behaviour]:
    out: dict[int, py_trees.behaviour.Behaviour] = {}
    for node in root.iterate():
        if isinstance(node, py_trees.composites.Sequence) and node.children \
                and isinstance(node.children[0], PrerequisiteGuard) and isinstance(node.children[-1], RecordAction):
            out[id(node)] = node
    return out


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
            for child in node.children:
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
        record = node.children[-1]
        assert isinstance(record, RecordAction)
        action = record.action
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
                          duration_s=_t(now - start), source="tree")
            if ok and self.recovery is not None:
                self.recovery.progress()


def _why(tree: py_trees.behaviour.Behaviour) -> str:
    """Why a tree failed: in a policy tree, teaching or perception (the final check and the
    state tests fail on every tick by design); else the deepest failed behaviour."""
    if isinstance(tree, PolicyTree):
        for node in (tree.teach, tree.perceive):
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
) -> RunResult:
    """Tick ``tree`` in ``world`` (stepping the world after every tick) until the final state,
    an unrecoverable failure, or ``time_limit_s`` [s] of simulated time; every event goes to
    ``log``.  ``teacher`` and ``store`` (the policy file that learns the taught steps) let a
    compiled policy recover from deviations; ``header`` adds fields to the first record."""
    log = log or RunLog()
    model = world.model
    observer = Observer(world, log)
    observed = ObservedWorld(world, observer)
    recovery = TeachingRecovery(model, store, teacher, observed, log, others=others,
                                max_failures=max_failures)
    for node in tree.iterate():
        node.setup(world=observed, recovery=recovery)
    start = world.sim_time_s
    log.emit("run", start, tree=tree.name, model=model.name, period_s=_t(world.period_s),
             time_limit_s=_t(time_limit_s), **dict(header or {}))
    watch = _TreeWatch(tree, log, observer, recovery)
    recovery.before_deviation = lambda: watch.check(world.sim_time_s)
    observer.check()
    status, message = "failed", ""
    while True:
        tree.tick_once()
        now = world.sim_time_s
        watch.check(now)
        observer.check()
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
    log.emit("end", end, status=status, exit=code, message=message, cycle_s=_t(end - start),
             deviations=deviations, taught=taught)
    log.close()
    agents = {a: model.agent_type(a) for a in sorted(model.agents)}
    return RunResult(status, code, message, start, end, observer.jobs, log, agents, deviations, taught)


# ---------------------------------------------------------------------------------------------
# Deviations on the symbolic world


class DeviatingWorld(SymbolicWorld):
    """The symbolic world with injected deviations (each happens once), for runs and tests
    without the simulator; the same kinds as :class:`skills.simworld.SimWorld`:

    - ``grasp-fail``: the robot's first ``pick`` fails (the part stays where it was);
    - ``human-other-part``: at its first ``pick`` the human takes another part (it does the
      proposed ``pick_and_hold`` of another part instead); the step fails;
    - ``unknown-state``: after the robot's first action, the human moves a part to another
      surface (a ``pick_and_place`` whose result the policy does not know, if any);
    - ``human-idle``: the human's first step takes ``idle_s`` [s] longer.

    Each injection is noted in :attr:`deviation_log` as (sim time, kind, detail).
    """

    def __init__(self, model: Model, deviations: Iterable[str] = (), *, known: Iterable[str] = (),
                 idle_s: float = ACTION_LIMIT_S + 10.0, state: ProcessState | None = None,
                 period_s: float = 1.0):
        super().__init__(model, state, period_s)
        unknown = sorted(set(deviations) - set(DEVIATION_KINDS))
        if unknown:
            raise ValueError(f"unknown deviation(s) {', '.join(unknown)}; known: {', '.join(DEVIATION_KINDS)}")
        self.deviations = set(deviations)
        self.known = set(known)
        self.idle_s = idle_s
        self.engine = engine_for(model)
        self.deviation_log: list[tuple[float, str, str]] = []
        self._fail: dict[int, str] = {}
        self._idle: dict[int, float] = {}

    def _note(self, kind: str, detail: str) -> None:
        self.deviations.discard(kind)
        self.deviation_log.append((self.sim_time_s, kind, detail))

    def _become(self, state: ProcessState) -> None:
        self.objects = Counter(state.objects)
        self.last = dict(state.last)

    def _human_alternatives(self, agent: str, cls: str, exclude: Iterable[str]) -> list[tuple[Action, ProcessState]]:
        state = self.state()
        out = []
        skip = set(exclude)
        for action in self.engine.propose(state).actions:
            if action.agents == (agent,) and action.name == cls and action.part not in skip:
                out.append((action, self.engine.apply(state, action)))
        return sorted(out, key=lambda pair: pair[0].id)

    def start(self, step: StepSpec) -> Job:
        if "human-other-part" in self.deviations and step.agent_type == "human" and step.do == "pick":
            options = self._human_alternatives(step.agent, "pick_and_hold", [step.part or ""])
            if options:
                action, after = options[0]
                job = super().start(step)
                self._become(after)
                job.finish(FAILED, self.sim_time_s, f"the human took the {action.part} instead of the {step.part}")
                self.jobs.remove(job)
                self._note("human-other-part", f"the human takes the {action.part} instead of the {step.part}")
                return job
        job = super().start(step)
        if "grasp-fail" in self.deviations and step.agent_type == "robot" and step.do == "pick":
            self._fail[id(job)] = f"grasp missed: the {step.part} slipped"
            self._note("grasp-fail", f"the robot's grasp of the {step.part} misses")
        if "human-idle" in self.deviations and step.agent_type == "human":
            self._idle[id(job)] = self.sim_time_s + self.idle_s
            self._note("human-idle", f"the human waits {self.idle_s:g} s before '{step.name}'")
        return job

    def record(self, action: Action) -> None:
        super().record(action)
        if "unknown-state" in self.deviations and any(self.model.agent_type(a) == "robot" for a in action.agents):
            humans = [a for a in sorted(self.model.agents) if self.model.agent_type(a) == "human"]
            options = [o for h in humans for o in self._human_alternatives(h, "pick_and_place", [])]
            options.sort(key=lambda pair: (pair[1].key in self.known, pair[0].id))
            if options:
                action, after = options[0]
                self._become(after)
                self._note("unknown-state", f"the human moves the {action.part} to the {action.target}")

    def step(self) -> None:
        now = self.sim_time_s + self.period_s
        waiting = []
        for job in list(self.jobs):
            if job.done:
                continue
            if id(job) in self._fail:
                job.finish(FAILED, now, self._fail.pop(id(job)))
            elif id(job) in self._idle and now < self._idle[id(job)]:
                waiting.append(job)
        self.jobs = [j for j in self.jobs if j not in waiting]
        super().step()
        self.jobs.extend(j for j in waiting if not j.done)


# ---------------------------------------------------------------------------------------------
# The report


def _union(intervals: Iterable[tuple[float, float]]) -> list[tuple[float, float]]:
    out: list[tuple[float, float]] = []
    for a, b in sorted(intervals):
        if b <= a:
            continue
        if out and a <= out[-1][1]:
            out[-1] = (out[-1][0], max(out[-1][1], b))
        else:
            out.append((a, b))
    return out


def _length(intervals: Iterable[tuple[float, float]]) -> float:
    return sum(b - a for a, b in intervals)


def _intersect(xs: list[tuple[float, float]], ys: list[tuple[float, float]]) -> list[tuple[float, float]]:
    out = []
    i = j = 0
    while i < len(xs) and j < len(ys):
        a, b = max(xs[i][0], ys[j][0]), min(xs[i][1], ys[j][1])
        if a < b:
            out.append((a, b))
        if xs[i][1] < ys[j][1]:
            i += 1
        else:
            j += 1
    return out


def cycle_report(result: RunResult) -> dict[str, Any]:
    """The cycle time and its split (see ``docs/running.md``): with R the union of the robots'
    job intervals and H the humans', ``robot_s`` = |R|, ``human_s`` = |H|, ``both_s`` =
    |R ∩ H|, ``robot_only_s`` + ``human_only_s`` + ``both_s`` + ``waiting_s`` = ``cycle_s``
    (``waiting_s``: nobody carries out a step)."""
    def busy(kind: str) -> list[tuple[float, float]]:
        return _union((j.start_s, j.end_s if j.end_s is not None else result.end_s)
                      for j in result.jobs if j.agent_type == kind)

    robot, human = busy("robot"), busy("human")
    both = _intersect(robot, human)
    cycle = result.cycle_s
    r, h, b = _length(robot), _length(human), _length(both)
    trajectories = result.log.of("trajectory")

    def peak(name: str, pick: Callable[[Iterable[float]], float]) -> float | None:
        values = [t[name] for t in trajectories if isinstance(t.get(name), int | float)]
        return _t(pick(values)) if values else None

    per_agent = {}
    for agent in result.agents:
        spans = _union((j.start_s, j.end_s or result.end_s) for j in result.jobs if j.agent == agent)
        per_agent[agent] = {"busy_s": _t(_length(spans)), "steps": sum(1 for j in result.jobs if j.agent == agent)}
    actions = result.log.of("action-finished")
    return {
        "status": result.status,
        "exit": result.exit_code,
        "message": result.message,
        "cycle_s": _t(cycle),
        "robot_s": _t(r),
        "human_s": _t(h),
        "both_s": _t(b),
        "robot_only_s": _t(r - b),
        "human_only_s": _t(h - b),
        "waiting_s": _t(cycle - (r + h - b)),
        "agents": per_agent,
        "actions": sum(1 for a in actions if a["ok"]),
        "failed_actions": sum(1 for a in actions if not a["ok"]),
        "deviations": result.deviations,
        "taught": result.taught,
        "trajectories": len(trajectories),
        "peak_velocity_ratio": peak("peak_velocity_ratio", max),
        "peak_acceleration_ratio": peak("peak_acceleration_ratio", max),
        "peak_tool_speed": peak("peak_tool_speed", max),
        "min_separation": peak("min_separation", min),
        "human_in_zone_trajectories": sum(1 for t in trajectories if t.get("human_in_zone")),
    }


def report_text(report: Mapping[str, Any]) -> str:
    """The report as lines of text."""
    c = report["cycle_s"] or 1.0

    def pct(x: float) -> str:
        return f"{x:8.2f} s  {100 * x / c:5.1f} %"

    lines = [
        f"result: {report['status']} ({report['message']})",
        f"cycle time      {report['cycle_s']:8.2f} s",
        f"  robot only    {pct(report['robot_only_s'])}",
        f"  human only    {pct(report['human_only_s'])}",
        f"  both at work  {pct(report['both_s'])}",
        f"  waiting       {pct(report['waiting_s'])}",
        f"robot busy      {pct(report['robot_s'])}",
        f"human busy      {pct(report['human_s'])}",
        f"actions {report['actions']} done, {report['failed_actions']} failed; deviations "
        f"{report['deviations']}, taught {report['taught']}",
    ]
    if report["trajectories"]:
        sep = report["min_separation"]
        lines.append(
            f"trajectories {report['trajectories']}: peak velocity ratio {report['peak_velocity_ratio']}, "
            f"peak acceleration ratio {report['peak_acceleration_ratio']}, peak tool speed "
            f"{report['peak_tool_speed']} m/s, min separation {sep if sep is not None else '-'} m, "
            f"human in zone during {report['human_in_zone_trajectories']}")
    return "\n".join(lines)


def write_timeline(result: RunResult, path: str | os.PathLike[str]) -> Path:
    """A PNG (matplotlib, Agg) with one row per agent and one bar per atomic step, coloured by
    action; deviations as red lines."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    agents = list(result.agents)
    actions = sorted({j.action or "?" for j in result.jobs})
    cmap = plt.get_cmap("tab20")
    colour = {a: cmap(i % 20) for i, a in enumerate(actions)}
    fig, ax = plt.subplots(figsize=(12, 1.2 + 0.9 * len(agents)), dpi=100)
    for row, agent in enumerate(agents):
        for j in result.jobs:
            if j.agent != agent:
                continue
            end = j.end_s if j.end_s is not None else result.end_s
            width = max(end - j.start_s, 1e-3)
            hatch = "//" if j.status not in ("succeeded",) else None
            ax.barh(row, width, left=j.start_s, height=0.6, color=colour[j.action or "?"],
                    edgecolor="black", linewidth=0.5, hatch=hatch)
            if width > 0.04 * max(result.cycle_s, 1e-9):
                ax.text(j.start_s + width / 2, row, j.step.split(" ", 1)[-1], ha="center",
                        va="center", fontsize=6, clip_on=True)
    for d in result.log.of("deviation"):
        ax.axvline(d["t"], color="red", linewidth=1.0)
        ax.text(d["t"], len(agents) - 0.45, f" {d['kind']}", color="red", fontsize=7, va="bottom")
    ax.set_yticks(range(len(agents)), agents)
    ax.set_ylim(-0.6, len(agents) - 0.1)
    ax.set_xlim(result.start_s, max(result.end_s, result.start_s + 1e-3))
    ax.set_xlabel("simulated time [s]")
    ax.set_title(f"{result.status}: cycle {result.cycle_s:.2f} s")
    handles = [plt.Rectangle((0, 0), 1, 1, color=colour[a]) for a in actions]
    ax.legend(handles, actions, fontsize=6, loc="upper center", bbox_to_anchor=(0.5, -0.35),
              ncol=2, frameon=False)
    fig.tight_layout()
    out = Path(path)
    fig.savefig(out, metadata={"Software": None})
    plt.close(fig)
    return out


def write_report(result: RunResult, out_dir: str | os.PathLike[str]) -> dict[str, Path]:
    """``report.json``, ``report.txt`` and ``timeline.png`` in ``out_dir``."""
    directory = Path(out_dir)
    directory.mkdir(parents=True, exist_ok=True)
    report = cycle_report(result)
    paths = {"report.json": directory / "report.json", "report.txt": directory / "report.txt"}
    paths["report.json"].write_text(json.dumps(report, indent=2, sort_keys=True) + "\n", encoding="utf-8")
    paths["report.txt"].write_text(report_text(report) + "\n", encoding="utf-8")
    paths["timeline.png"] = write_timeline(result, directory / "timeline.png")
    return paths
