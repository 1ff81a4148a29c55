"""Skill descriptions: what each step of an action needs, keeps and achieves.

A skill is described as data, separately from its implementation (as in SkiROS2), so that
proposing, guarding and explaining read the same description.  The description of a bound
action (:class:`knowledge.proposals.Action` in a state) is derived from the knowledge model by
one idiom: the engine gives the objects before and after every atomic step
(:meth:`knowledge.proposals.Engine.step_states`); for each step,

- **pre** conditions (checked once, on entry) are the facts the step consumes: the objects it
  moves, where they are, and what the acting agent's hand holds;
- **hold** conditions (re-checked on every tick while the step runs) say that each of those
  objects is still where it was *or* already where the step puts it: nobody else took it;
- **post** conditions (checked on success) are the facts the step produces.

A basic or collaborative skill adds the prerequisites of its class on the agents' previous
actions, checked once before its first step.  Every condition is named as a question
("ring on table?", "robot gripper empty?") and names the object or agent it is about, so
that a failed guard reads as a deviation, not as an error.
"""

from __future__ import annotations

from collections import Counter
from collections.abc import Mapping, Sequence
from dataclasses import dataclass

from knowledge.independence import step_footprints, step_order
from knowledge.model import Model
from knowledge.proposals import Action, StepState, engine_for
from knowledge.state import HELD, ProcessState

#: Perceived objects: (object type, place); a place is a surface or ``held:AGENT`` (or
#: ``held:A+B`` for an object two agents hold together).
Objects = Sequence[tuple[str, str]]


def _holders(place: str) -> frozenset[str]:
    return frozenset(place[len(HELD):].split("+")) if place.startswith(HELD) else frozenset()


def place_matches(expected: str, perceived: str) -> bool:
    """Whether a perceived place is the expected one (held places compare their sets of
    holders, so ``held:human+robot`` is ``held:robot+human``)."""
    if expected == perceived:
        return True
    return expected.startswith(HELD) and perceived.startswith(HELD) and _holders(expected) == _holders(perceived)


def _where(place: str) -> str:
    if place.startswith(HELD):
        holders = sorted(_holders(place))
        return "held by " + " and ".join(holders)
    return f"on {place}"


@dataclass(frozen=True)
class Condition:
    """A question about the perceived world.

    ``kind`` is ``present`` (an object of one of the ``any_of`` (type, place) pairs is
    perceived there), ``hand-free`` (``agent`` holds nothing) or ``holds`` (``agent`` holds an
    object of type ``type``).
    """

    question: str
    kind: str
    subject: str  #: the object or agent the question is about
    any_of: tuple[tuple[str, str], ...] = ()
    agent: str = ""
    type: str = ""

    def test(self, objects: Objects) -> bool:
        if self.kind == "present":
            return any(t == u and place_matches(p, q) for u, p in self.any_of for t, q in objects)
        if self.kind == "hand-free":
            return not any(self.agent in _holders(q) for _, q in objects)
        if self.kind == "holds":
            return any(t == self.type and self.agent in _holders(q) for t, q in objects)
        raise ValueError(f"unknown condition kind {self.kind!r}")


def present(options: Sequence[tuple[str, str]]) -> Condition:
    """An object at a place, or any of several (type, place) alternatives."""
    first = options[0][0]
    text = ", or ".join(f"{t} {_where(p)}" if i == 0 or t != first else _where(p)
                        for i, (t, p) in enumerate(options))
    return Condition(f"{text}?", "present", first, tuple(options))


def hand_free(agent: str, agent_type: str) -> Condition:
    hand = "gripper" if agent_type == "robot" else "hand"
    return Condition(f"{agent} {hand} empty?", "hand-free", agent, agent=agent)


def holds(agent: str, obj: str) -> Condition:
    return Condition(f"{agent} holds {obj}?", "holds", agent, agent=agent, type=obj)


@dataclass(frozen=True)
class Prerequisite:
    """The class's prerequisites on the agents' previous actions (a union of alternatives)."""

    question: str
    action: str
    roles: tuple[tuple[str, str], ...]  #: (role, agent)
    alternatives: tuple[Mapping[str, frozenset[str]], ...]

    def test(self, last: Mapping[str, str]) -> bool:
        if not self.alternatives:
            return True
        agents = dict(self.roles)
        return any(all(last.get(agents[r]) in allowed for r, allowed in alt.items()) for alt in self.alternatives)


@dataclass(frozen=True)
class StepSpec:
    """One atomic step of a bound action, with its guards and its concrete parameters."""

    index: int
    agent: str
    agent_type: str
    do: str  #: the atomic action class
    part: str | None  #: object type acted on
    source: str | None  #: where ``part`` is taken from (a surface or ``held:AGENT``)
    onto: str | None  #: insert: the object type it goes onto
    onto_place: str | None  #: where that object is (a surface or ``held:AGENT``)
    at: str | None  #: place/move_to: the location
    giver: str | None  #: receive: the agent handing over
    before: StepState
    after: StepState
    pre: tuple[Condition, ...]
    hold: tuple[Condition, ...]
    post: tuple[Condition, ...]
    #: the earlier steps of the action this one follows (``knowledge.independence.step_order``:
    #: all of them but another agent's trailing motion)
    follows: tuple[int, ...] = ()

    @property
    def name(self) -> str:
        bits = [self.agent, self.do]
        if self.part:
            bits.append(self.part)
        if self.onto:
            bits.append(f"onto {self.onto}")
        if self.at:
            bits.append(f"at {self.at}")
        if self.giver:
            bits.append(f"from {self.giver}")
        return " ".join(bits)


@dataclass(frozen=True)
class SkillSpec:
    """A bound basic or collaborative action: its prerequisites and its guarded steps."""

    action: Action
    level: str
    description: str
    prerequisite: Prerequisite
    steps: tuple[StepSpec, ...]
    start: ProcessState
    expected: ProcessState  #: the state the action should lead to

    @property
    def name(self) -> str:
        return self.action.id

    @property
    def pre(self) -> tuple[Condition, ...]:
        return self.steps[0].pre if self.steps else ()

    @property
    def post(self) -> tuple[Condition, ...]:
        return self.steps[-1].post if self.steps else ()


def _diff(before: StepState, after: StepState) -> tuple[list[tuple[str, str]], list[tuple[str, str]]]:
    b = Counter(before.objects)
    a = Counter(after.objects)
    return sorted((b - a).elements()), sorted((a - b).elements())


def _hand(objects: Objects, agent: str) -> str | None:
    for t, p in objects:
        if agent in _holders(p):
            return t
    return None


def describe_skill(model: Model, state: ProcessState, action: Action) -> SkillSpec:
    """The description of ``action`` run from ``state`` (which it must be feasible in)."""
    engine = engine_for(model)
    cls = model.composite[action.name]
    agents = dict(action.roles)
    trace = [StepState(state.objects), *engine.step_states(state, action)]
    steps = []
    order = step_order([s.do for s in cls.steps], step_footprints(engine, state, action))
    for i, step in enumerate(cls.steps):
        before, after = trace[i], trace[i + 1]
        agent = agents[step.role]
        atype = model.agent_type(agent)
        removed, added = _diff(before, after)
        obj = (action.part if step.part == "part" else action.target) if step.part else None
        onto = (action.part if step.onto == "part" else action.target) if step.onto else None
        source = next((p for t, p in before.objects if t == obj and (t, p) in removed), None) if obj else None
        onto_place = next((p for t, p in before.objects if t == onto and (t, p) in removed), None) if onto else None
        if onto and onto_place is None:
            onto_place = next((p for t, p in before.objects if t == onto), None)
        at = None
        if step.at is not None:
            at = str(action.target) if step.at == "target" else step.at
        giver = agents[step.source] if step.source else None
        pre: list[Condition] = [present([(t, p)]) for t, p in removed]
        post: list[Condition] = [present([(t, p)]) for t, p in added]
        # While the step runs, what it consumes is still where it was, or already turned
        # into what the step makes.
        hold: list[Condition] = [present([(t, p), *added]) for t, p in removed]
        hb, ha = _hand(before.objects, agent), _hand(after.objects, agent)
        if step.do in ("pick", "receive"):
            pre.append(hand_free(agent, atype))
        elif hb is not None and not any(c.kind == "present" and c.subject == hb for c in pre):
            pre.append(holds(agent, hb))
        if ha is None:
            post.append(hand_free(agent, atype))
        elif not any(c.kind == "present" and c.subject == ha for c in post):
            post.append(holds(agent, ha))
        if not removed and hb is not None:
            hold.append(holds(agent, hb))
        steps.append(StepSpec(i, agent, atype, step.do, obj, source, onto, onto_place, at, giver,
                              before, after, tuple(pre), tuple(hold), tuple(post), order[i]))
    prerequisite = Prerequisite(
        f"{' and '.join(action.agents)} ready for {action.name.replace('_', ' ')}?",
        action.name, action.roles, cls.after)
    expected = engine.apply(state, action)
    return SkillSpec(action, cls.level, action.describe(), prerequisite, tuple(steps), state, expected)
