"""The proposal engine: which actions are feasible now, and why every other candidate is not.

Three stages, each counted (see ``docs/model.md``, "Proposal stages"):

``all``
    every agent x every atomic action class that may stand on its own (not ``step_only``),
    once per object type if the class acts on a part, once otherwise.
``capable``
    those that the agent's type can perform (capabilities) on an object that supports the
    class for that agent type (affordances).
``feasible``
    basic and collaborative actions (the hierarchy: atomic actions are only their steps),
    instantiated over agents, parts and targets, whose prerequisites hold in the current
    state and whose steps all succeed from it.

An action's effect is the fold of the fixed meaning of its atomic steps over the state:

- ``pick X``: X lies on a surface, the agent's hand is free; the agent then holds X.
- ``hold X``: the agent keeps holding X.
- ``place X at L``: the agent puts the X it holds on surface L.
- ``insert X onto Y``: ``X onto Y`` must make a compound C.  If Y lies on a surface, C lies
  there and the agent's hand is free; if Y is held by another role, both now hold C.
- ``receive X from G``: G holds X; both now hold it.
- ``release``: the agent lets go of an object that another agent also holds.
- ``move_to``, ``idle``: no change to the process state.

The steps follow where each parameter's object is (a part picked by one step is in that hand
for the next), and nobody inserts onto what is in its own hand (:mod:`knowledge.effects`).

After the last step nobody may share an object, every agent must support ``hold`` for what it
holds, and the objects must have changed (an action that leaves every object where it was is
rejected as ``no-effect``).  Every participating agent's previous action becomes the action.

Rejection reasons, in the order they are checked (the first one that applies is reported):
``capability``, ``affordance``, ``combine`` (facts of the model, independent of the state),
``hierarchy`` (atomic candidates), then ``prerequisite``, ``hand``, ``part``, ``no-effect``
(facts of the state).
"""

from __future__ import annotations

import itertools
from collections.abc import Mapping, Sequence

from knowledge.actions import (  # re-exported: knowledge.proposals is the public name
    REASONS,
    STATIC_REASONS,
    Action,
    InfeasibleAction,
    Proposal,
    Rejection,
    Stages,
    StepState,
    _action_id,
)
from knowledge.candidates import StaticCandidates
from knowledge.effects import Candidate, Reject, World, check_static, simulate
from knowledge.lookup import not_found
from knowledge.model import Model
from knowledge.state import HELD, ProcessState

__all__ = [
    "REASONS", "STATIC_REASONS", "Action", "Engine", "InfeasibleAction", "Proposal", "Rejection", "Stages",
    "StepState", "apply", "engine_for", "propose", "stage_counts",
]


class Engine:
    """Proposals and state transitions for one model.  Build once, query many states."""

    def __init__(self, model: Model):
        self.model = model
        self.candidates = StaticCandidates(model)

    def static_rejections(self) -> list[Rejection]:
        """Every candidate that a fact of the model rules out, whatever the state (cached)."""
        return self.candidates.static_rejections()

    # -- per state ---------------------------------------------------------------------------

    def stages(self, feasible: int) -> Stages:
        total, capable, _ = self.candidates.stages
        return Stages(total, capable, feasible)

    def propose(self, state: ProcessState, explain: bool = False) -> Proposal:
        """The feasible actions in ``state`` (sorted by id); with ``explain``, every rejection."""
        actions: list[Action] = []
        rejected: list[Rejection] = []
        on_surface = {t for t, p in state.objects if not p.startswith(HELD)}
        hands = {p[len(HELD):]: t for t, p in state.objects if p.startswith(HELD)}
        base = World.of(state)
        for group in self.candidates.viable.values():
            if not group:
                continue
            try:
                self._check_prerequisites(group[0], state)
            except Reject as r:
                if explain:
                    rejected.extend(Rejection(c.id, "feasible", r.reason, r.detail) for c in group)
                continue
            for cand in group:
                if not explain and not self._may_bind(cand, on_surface, hands):
                    continue
                try:
                    actions.extend(self._bind(cand, state, prerequisites_checked=True, base=base))
                except Reject as r:
                    if explain:
                        rejected.append(Rejection(cand.id, "feasible", r.reason, r.detail))
        actions.sort(key=lambda a: a.id)
        if explain:
            rejected.extend(self.candidates.stages[2])
            rejected.extend(self.candidates.hierarchy_rejections(actions))
            rejected.extend(self.candidates.static_rejections())
            order = {r: i for i, r in enumerate(REASONS)}
            rejected.sort(key=lambda r: (order[r.reason], r.id))
        return Proposal(state, self.stages(len(actions)), tuple(actions), tuple(rejected))

    @staticmethod
    def _may_bind(cand: Candidate, on_surface: set[str], hands: Mapping[str, str]) -> bool:
        """A cheap necessary condition for :meth:`_bind` to succeed."""
        agents = dict(cand.roles)
        for param, value in (("part", cand.part), ("target", cand.target)):
            binding = getattr(cand.cls, param)
            if binding is None or binding.kind == "location":
                continue
            if binding.kind == "held":
                if hands.get(agents[str(binding.held_by)]) != value:
                    return False
            elif value not in on_surface:
                return False
        return True

    def _check_prerequisites(self, cand: Candidate, state: ProcessState) -> None:
        cls = cand.cls
        if not cls.after:
            return
        agents = dict(cand.roles)
        last = state.last_of
        first_failure = ""
        for alt in cls.after:
            failed = [(role, allowed) for role, allowed in alt.items() if last.get(agents[role]) not in allowed]
            if not failed:
                return
            if not first_failure:
                role, allowed = failed[0]
                who = agents[role]
                first_failure = (f"{who}'s previous action is {last.get(who)}; "
                                 f"it needs one of {', '.join(sorted(allowed))}")
        raise Reject("prerequisite", first_failure)

    def _bind(self, cand: Candidate, state: ProcessState, prerequisites_checked: bool = False,
              base: World | None = None) -> list[Action]:
        """Every way of carrying out the candidate in ``state`` (usually one), or Reject."""
        if not prerequisites_checked:
            self._check_prerequisites(cand, state)
        cls = cand.cls
        agents = dict(cand.roles)
        world = base if base is not None else World.of(state)
        # Where the free parameters come from.
        part_sources: Sequence[str | None] = (None,)
        target_sources: Sequence[str | None] = (None,)
        for param, value in (("part", cand.part), ("target", cand.target)):
            binding = getattr(cls, param)
            if binding is None or binding.kind == "location":
                continue
            if binding.kind == "held":
                holder = agents[str(binding.held_by)]
                has = world.hand(holder)
                if has != value:
                    raise Reject("part", f"{holder} holds {has}, not {value}" if has else f"{holder} holds nothing")
                continue
            surfaces = world.surfaces(str(value))
            if not surfaces:
                holders = [p[len(HELD):] for t, p in state.objects if t == value]
                raise Reject("part", f"{value} is held by {', '.join(holders)}, and {cls.name} takes "
                                     f"its {param} from a surface" if holders else f"there is no {value}")
            if param == "part":
                part_sources = surfaces
            else:
                target_sources = surfaces
        out = []
        first: Reject | None = None
        for ps, ts in itertools.product(part_sources, target_sources):
            try:
                simulate(self.model, cand, world, ps, ts)
            except Reject as r:
                first = first or r
                continue
            ambiguous_p = len(part_sources) > 1
            ambiguous_t = len(target_sources) > 1
            aid = _action_id(cand.roles, cls.name, cand.part, cand.target,
                             ps if ambiguous_p else None, ts if ambiguous_t else None)
            out.append(Action(aid, cls.name, cls.level, cand.roles, cand.part, cand.target, ps, ts))
        if not out:
            assert first is not None
            raise first
        return out

    # -- transitions --------------------------------------------------------------------------

    def apply(self, state: ProcessState, action: Action) -> ProcessState:
        """The state after ``action``; raises :class:`InfeasibleAction` if it cannot run."""
        cls = self.model.composite.get(action.name)
        if cls is None:
            raise InfeasibleAction(action.id, "unknown action class")
        cand = Candidate(cls, action.roles, action.part, action.target)
        try:
            if (cls.name, action.roles, action.part, action.target) not in self.candidates.viable_keys:
                check_static(self.model, cand)  # raises: the model rules it out
            self._check_prerequisites(cand, state)
            world = simulate(self.model, cand, World.of(state), action.part_source, action.target_source)
        except Reject as r:
            raise InfeasibleAction(action.id, f"{r.reason}: {r.detail}") from None
        last = dict(state.last)
        for _, a in cand.roles:
            last[a] = cls.name
        return ProcessState(tuple(sorted(world.objects())), tuple(sorted(last.items())))

    def step_states(self, state: ProcessState, action: Action) -> list[StepState]:
        """The state after each atomic step of ``action`` from ``state`` (the last one is
        ``apply(state, action)`` but for the agents' previous actions).  Inside an action an
        object may be held by two agents at once (a handover, a mount): its place is then
        ``held:A+B``."""
        cls = self.model.composite[action.name]
        cand = Candidate(cls, action.roles, action.part, action.target)
        trace: list[World] = []
        try:
            simulate(self.model, cand, World.of(state), action.part_source, action.target_source, trace)
        except Reject as r:
            raise InfeasibleAction(action.id, f"{r.reason}: {r.detail}") from None
        out = []
        for world in trace:
            objects = [k for k, n in world.lying.items() for _ in range(n)]
            shared: set[tuple[str, frozenset[str]]] = set()
            for t, holders in world.held.values():
                if (t, holders) in shared:
                    continue
                shared.add((t, holders))
                objects.append((t, HELD + "+".join(sorted(holders))))
            out.append(StepState(tuple(sorted(objects))))
        return out

    def action(self, state: ProcessState, action_id: str, argument: str = "--after") -> Action:
        """The feasible action with this id in ``state``, or a :class:`UsageError` saying why not."""
        proposal = self.propose(state)
        found = proposal.by_id().get(action_id)
        if found is not None:
            return found
        raise not_found(self.model, proposal, self.propose(state, explain=True), action_id, argument)

    def transitions(self, ids: Sequence[str],
                    state: ProcessState | None = None) -> list[tuple[ProcessState, str, ProcessState]]:
        """The ``(before, action id, after)`` of each action of a sequence of action ids from
        ``state`` (default: the initial state), e.g. to teach it step by step."""
        out = []
        s = state or ProcessState.initial(self.model)
        for aid in ids:
            after = self.apply(s, self.action(s, aid))
            out.append((s, aid, after))
            s = after
        return out

    def run(self, ids: Sequence[str], state: ProcessState | None = None) -> ProcessState:
        """Apply a sequence of action ids from ``state`` (default: the initial state)."""
        steps = self.transitions(ids, state)
        return steps[-1][2] if steps else state or ProcessState.initial(self.model)


def engine_for(model: Model) -> Engine:
    """The (cached) engine of a model."""
    eng = model._cache.get("engine")
    if eng is None:
        eng = Engine(model)
        model._cache["engine"] = eng
    return eng  # type: ignore[no-any-return]


def propose(model: Model, state: ProcessState, explain: bool = False) -> Proposal:
    return engine_for(model).propose(state, explain)


def apply(model: Model, state: ProcessState, action: Action) -> ProcessState:
    return engine_for(model).apply(state, action)


def stage_counts(model: Model, state: ProcessState) -> Mapping[str, int]:
    s = propose(model, state).stages
    return {"all": s.all, "capable": s.capable, "feasible": s.feasible}
