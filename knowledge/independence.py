"""Independence of actions: which actions of different agents may run at the same time.

Teaching is one choice at a time; execution need not be.  What an action *takes* and
*changes* follows from the fixed meaning of its atomic steps (the engine's
:meth:`~knowledge.proposals.Engine.step_states`): every step removes some objects from their
places and adds others, and may go to a location.  The **footprint** of a step is

- ``agent``: who carries it out (an agent's hand is its own: one step at a time);
- ``objects``: the ``(type, place)`` entries it removes or adds, surfaces and hands alike
  (objects of one type are interchangeable, so an entry stands for any object of that type
  there: two steps that touch ``ring@table`` conflict even if two rings lie there);
- ``places``: the surfaces (and poses) it takes from, puts to or goes to;
- ``puts``: the surfaces (and poses) it puts objects on or goes to.

A step **conflicts** with a footprint when they share the agent, an object entry, or when one
puts onto a place the other uses.  Two actions of different agents are **independent** in a
state when no step of the one conflicts with any step of the other *and* both orders lead to
the same state through the engine (each is feasible after the other): neither needs what the
other takes or changes.  A step that conflicts with nothing that is still running may run now;
that is the rule of the concurrent dispatch in the compiled trees (see ``docs/running.md``).

Nothing here knows py_trees or a simulator: it reads the model through the engine.
"""

from __future__ import annotations

from collections import Counter
from collections.abc import Iterable, Sequence
from dataclasses import dataclass

from knowledge.proposals import Action, Engine, InfeasibleAction, StepState
from knowledge.state import HELD, ProcessState


@dataclass(frozen=True)
class Footprint:
    """What one atomic step, or a whole action (the union of its steps), takes and changes."""

    agents: frozenset[str]
    objects: frozenset[tuple[str, str]]  #: (type, place) removed or added
    places: frozenset[str]  #: surfaces and poses used (taken from, put to, gone to)
    puts: frozenset[str]  #: surfaces and poses put to or gone to

    def conflicts(self, other: Footprint) -> bool:
        """Whether the two cannot run at the same time (shared agent, object entry, or a place
        that one puts to and the other uses)."""
        return bool(self.agents & other.agents or self.objects & other.objects
                    or self.puts & other.places or other.puts & self.places)

    def why(self, other: Footprint) -> str:
        """The first reason of :meth:`conflicts`, as words ("" when they do not conflict)."""
        if self.agents & other.agents:
            return "the same agent: " + ", ".join(sorted(self.agents & other.agents))
        if self.objects & other.objects:
            return "the same object: " + ", ".join(f"{t}@{p}" for t, p in sorted(self.objects & other.objects))
        shared = (self.puts & other.places) | (other.puts & self.places)
        if shared:
            return "the same place: " + ", ".join(sorted(shared))
        return ""

    @staticmethod
    def union(parts: Iterable[Footprint]) -> Footprint:
        agents: set[str] = set()
        objects: set[tuple[str, str]] = set()
        places: set[str] = set()
        puts: set[str] = set()
        for fp in parts:
            agents |= fp.agents
            objects |= fp.objects
            places |= fp.places
            puts |= fp.puts
        return Footprint(frozenset(agents), frozenset(objects), frozenset(places), frozenset(puts))


EMPTY = Footprint(frozenset(), frozenset(), frozenset(), frozenset())


def _surface(place: str) -> str | None:
    return None if place.startswith(HELD) else place


def step_footprint(agent: str, before: StepState, after: StepState, at: str | None = None) -> Footprint:
    """The footprint of one atomic step of ``agent`` from the objects ``before`` it to those
    ``after`` it; ``at`` is the location it goes to (``place``, ``move_to``), if any."""
    b, a = Counter(before.objects), Counter(after.objects)
    removed, added = b - a, a - b
    objects = frozenset(removed) | frozenset(added)
    took = {s for _, p in removed if (s := _surface(p))}
    put = {s for _, p in added if (s := _surface(p))}
    if at is not None:
        put.add(at)
    return Footprint(frozenset({agent}), objects, frozenset(took | put), frozenset(put))


def step_footprints(engine: Engine, state: ProcessState, action: Action) -> tuple[Footprint, ...]:
    """The footprint of every atomic step of ``action`` run from ``state`` (where it must be
    feasible), in step order."""
    cls = engine.model.composite[action.name]
    agents = dict(action.roles)
    trace = [StepState(state.objects), *engine.step_states(state, action)]
    out = []
    for i, step in enumerate(cls.steps):
        at = None
        if step.at is not None:
            at = str(action.target) if step.at == "target" else step.at
        out.append(step_footprint(agents[step.role], trace[i], trace[i + 1], at))
    return tuple(out)


def action_footprint(engine: Engine, state: ProcessState, action: Action) -> Footprint:
    """The union of the footprints of ``action``'s steps from ``state``; its agents are every
    agent of the action (also one whose only step has no effect)."""
    fp = Footprint.union(step_footprints(engine, state, action))
    return Footprint(fp.agents | frozenset(action.agents), fp.objects, fp.places, fp.puts)


def commute(engine: Engine, state: ProcessState, a: Action, b: Action) -> bool:
    """Whether ``a`` then ``b`` and ``b`` then ``a`` are both feasible from ``state`` and lead to
    the same state (the engine's semantics, prerequisites included)."""
    try:
        ab = engine.apply(engine.apply(state, a), b)
        ba = engine.apply(engine.apply(state, b), a)
    except InfeasibleAction:
        return False
    return ab == ba


def independent(engine: Engine, state: ProcessState, a: Action, b: Action) -> bool:
    """Whether ``a`` and ``b`` (both feasible in ``state``) may run at the same time: different
    agents, no step of one conflicting with a step of the other, and both orders giving the
    same state."""
    if set(a.agents) & set(b.agents):
        return False
    fa, fb = action_footprint(engine, state, a), action_footprint(engine, state, b)
    return not fa.conflicts(fb) and commute(engine, state, a, b)


def why_dependent(engine: Engine, state: ProcessState, a: Action, b: Action) -> str:
    """Why ``a`` and ``b`` are not independent in ``state`` ("" when they are)."""
    fa, fb = action_footprint(engine, state, a), action_footprint(engine, state, b)
    reason = fa.why(fb)
    if reason:
        return reason
    if not commute(engine, state, a, b):
        return "the two orders do not lead to the same state"
    return ""


def independent_pairs(engine: Engine, state: ProcessState) -> list[tuple[str, str]]:
    """Every pair of feasible actions in ``state`` that are independent (ids, sorted)."""
    actions = engine.propose(state).actions
    out = []
    for i, a in enumerate(actions):
        for b in actions[i + 1:]:
            if independent(engine, state, a, b):
                out.append((a.id, b.id))
    return out


def first_blocked_step(steps: Sequence[Footprint], running: Iterable[Footprint]) -> int | None:
    """The index of the first step that conflicts with one of the ``running`` footprints, or
    None when every step may run now."""
    busy = list(running)
    for i, step in enumerate(steps):
        if any(step.conflicts(other) for other in busy):
            return i
    return None


def trailing_motions(dos: Sequence[str], steps: Sequence[Footprint]) -> frozenset[int]:
    """The steps of one action that are an agent's *trailing motions*: a ``move_to`` that
    takes and adds no object, after which that agent only makes such moves in the action
    (the robot's return home after a handover)."""
    out: set[int] = set()
    for j, fp in enumerate(steps):
        later = [k for k in range(j, len(steps)) if steps[k].agents == fp.agents]
        if all(dos[k] == "move_to" and not steps[k].objects for k in later):
            out.add(j)
    return frozenset(out)


def step_order(dos: Sequence[str], steps: Sequence[Footprint]) -> tuple[tuple[int, ...], ...]:
    """For each step of one action (its atomic classes ``dos`` and footprints ``steps``, in
    the model's order), the earlier steps of the action it must follow: all of them except
    another agent's trailing motion (:func:`trailing_motions`) that does not conflict with
    it.  So the person inserts the ring as soon as the robot has released it, while the
    robot returns home; every other step keeps the model's order (a handover is a script)."""
    free = trailing_motions(dos, steps)
    return tuple(tuple(j for j in range(i) if not (j in free and steps[j].agents != fp.agents
                                                   and not steps[j].conflicts(fp)))
                 for i, fp in enumerate(steps))


def path_steps(engine: Engine, state: ProcessState,
               actions: Sequence[Action]) -> list[tuple[str, Footprint, tuple[int, ...], int]]:
    """The atomic steps of ``actions`` run one after the other from ``state``, each as
    ``(agent, footprint, follows, action)``: ``follows`` the indices (into the returned list)
    of the earlier steps of its own action that it must follow (:func:`step_order`),
    ``action`` the index of its action in ``actions``."""
    out: list[tuple[str, Footprint, tuple[int, ...], int]] = []
    for n, action in enumerate(actions):
        cls = engine.model.composite[action.name]
        roles = dict(action.roles)
        prints = step_footprints(engine, state, action)
        first = len(out)
        for i, follows in enumerate(step_order([s.do for s in cls.steps], prints)):
            out.append((roles[cls.steps[i].role], prints[i], tuple(first + j for j in follows), n))
        state = engine.apply(state, action)
    return out


def chain_length(steps: Sequence[tuple[str, Footprint, tuple[int, ...], int]],
                 durations: Sequence[float] | None = None, ready: Sequence[float] | None = None) -> float:
    """The longest chain of dependent ``steps`` (as :func:`path_steps` gives them, in order),
    each taking its ``durations`` entry (default 1 each), by the rule of the cycle's lower
    bound: a step follows the previous step of its agent, the steps of its action that it
    follows, and every earlier step of another action whose footprint conflicts with it.
    ``ready``: the earliest start of each step (default 0), e.g. where an agent is still busy."""
    finish: list[float] = []
    for i, (agent, fp, follows, action) in enumerate(steps):
        start = 0.0 if ready is None else float(ready[i])
        for k in range(i):
            o_agent, o_fp, _, o_action = steps[k]
            if o_agent == agent or k in follows or (o_action != action and o_fp.conflicts(fp)):
                start = max(start, finish[k])
        finish.append(start + (1.0 if durations is None else float(durations[i])))
    return max(finish, default=0.0)
