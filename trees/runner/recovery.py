"""Recovery: the tree's deviations go into teaching; a taught step is learned, saved and
returned for splicing."""

from __future__ import annotations

from collections.abc import Callable, Sequence
from typing import Any

from knowledge.errors import InputError
from knowledge.learning import Profile
from knowledge.model import Model
from knowledge.policy import PolicyStore
from knowledge.proposals import Action
from knowledge.state import ProcessState
from skills.execution import WorldExecutor
from trees.compiler import Deviation, Resolution
from trees.runner.log import Record, RunLog, log_time
from trees.runner.observer import ObservedWorld
from trees.teaching import (
    Choice,
    SessionError,
    StepResult,
    Teacher,
    TeachingSession,
)

#: Consecutive deviations (and failed taught executions) without a finished action before the
#: run gives up.
MAX_FAILURES = 5

#: Deviations in one and the same state before the run gives up: teaching that keeps coming
#: back to a state is a loop, not progress.
MAX_REVISITS = 3

#: Commands a teacher may give in one deviation without a successful pick (undo, why, ...).
MAX_COMMANDS = 50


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
                      message=outcome.message, duration_s=log_time(self.world.sim_time_s - start),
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
        noticed: Record = {} if deviation.noticed_s is None else {"noticed": log_time(deviation.noticed_s)}
        self.log.emit("deviation", deviation.sim_time_s, n=n, kind=deviation.kind,
                      state=deviation.state.key, known=deviation.known,
                      from_state=deviation.from_state, action=deviation.action,
                      message=deviation.message, **noticed)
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
                why = getattr(self.teacher, "reason", None)
                return self._fail("the teacher quit" + (f": {why}" if why else ""))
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

