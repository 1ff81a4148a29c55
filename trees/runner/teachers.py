"""Teachers for deviations: a teacher script, the built-in shortest-path teacher, or the
terminal."""

from __future__ import annotations

import io
import os
from collections.abc import Iterable, Sequence
from typing import TextIO

from knowledge.errors import InputError
from knowledge.learning import Profile
from knowledge.model import Model
from knowledge.proposals import Action, Engine, InfeasibleAction
from knowledge.state import ProcessState
from trees.teaching import (
    Choice,
    ScriptTeacher,
    Teacher,
    TeacherScript,
    TeachingSession,
    load_script,
)

#: The built-in scripted teacher's name for ``--teacher``.
SHORTEST_PATH = "shortest-path"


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
    reach, it quits, and ``reason`` says why (None after a pick)."""

    def __init__(self, max_states: int = 20000):
        self.max_states = max_states
        self.reason: str | None = None

    def choose(self, session: TeachingSession) -> Choice:
        self.reason = None
        key = session.state.key
        options = session.options()
        if not options:
            self.reason = f"no path from {key}: the model proposes no action there"
            return Choice("quit")
        goals = rejoining_states(session.engine, session.model, session.profile)
        goals.discard(key)
        best = shortest_first_steps(session.engine, session.model, session.state,
                                    [o.action for o in options], self.max_states, goals)
        for option in options:
            if option.action.id in best:
                return Choice("pick", option.action.id)
        self.reason = (f"no path from {key}: none of its {len(options)} proposed actions leads to a final "
                       f"state or to a state the policy knows (searched up to {self.max_states} states)")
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

