"""The fixed meaning of the atomic steps (see :mod:`knowledge.proposals`): a symbolic run on
the model's facts (:func:`check_static`) and a run on the objects of a state (:func:`simulate`).

Both follow where each parameter's object *is* as the steps go, not how the parameter is
declared: an object that a step picks or receives is in that agent's hand for the later steps,
a placed one lies where it was put, and a compound is where its lower object was.  An insert
onto an object in the inserting agent's own hand is refused in both.
"""

from __future__ import annotations

from collections import Counter
from dataclasses import dataclass, field

from knowledge.actions import _action_id
from knowledge.model import CompositeAction, Model, Step
from knowledge.state import HELD, ProcessState


@dataclass(frozen=True)
class Candidate:
    """An action class bound to agents (per role), a part and a target."""

    cls: CompositeAction
    roles: tuple[tuple[str, str], ...]  #: (role, agent)
    part: str
    target: str | None

    @property
    def id(self) -> str:
        return _action_id(self.roles, self.cls.name, self.part, self.target)

    def obj(self, ref: str | None) -> str:
        """The object a step's ``part:`` / ``onto:`` (``part`` or ``target``) names."""
        assert ref is not None
        return self.part if ref == "part" else str(self.target)


class Reject(Exception):
    """A candidate fails: the reason (one of ``REASONS``) and a sentence."""

    def __init__(self, reason: str, detail: str):
        self.reason = reason
        self.detail = detail


@dataclass
class World:
    """The mutable state of one simulated action: objects and who holds them."""

    lying: dict[tuple[str, str], int]  #: (type, surface) -> count (no zero entries)
    held: dict[str, tuple[str, frozenset[str]]] = field(default_factory=dict)  #: agent -> (type, holders)

    @staticmethod
    def of(state: ProcessState) -> World:
        lying: dict[tuple[str, str], int] = {}
        held: dict[str, tuple[str, frozenset[str]]] = {}
        for t, p in state.objects:
            if p.startswith(HELD):
                a = p[len(HELD):]
                held[a] = (t, frozenset({a}))
            else:
                lying[(t, p)] = lying.get((t, p), 0) + 1
        return World(lying, held)

    def copy(self) -> World:
        return World(dict(self.lying), dict(self.held))

    def surfaces(self, obj: str) -> list[str]:
        """The surfaces on which an ``obj`` lies, sorted."""
        index = self.__dict__.get("_surfaces")
        if index is None:
            index = {}
            for t, p in sorted(self.lying):
                index.setdefault(t, []).append(p)
            self.__dict__["_surfaces"] = index
        return index.get(obj, [])

    def hand(self, agent: str) -> str | None:
        item = self.held.get(agent)
        return item[0] if item else None

    def holders(self, agent: str) -> frozenset[str]:
        """Everybody who holds what ``agent`` holds (empty if its hand is free)."""
        item = self.held.get(agent)
        return item[1] if item else frozenset()

    def take(self, obj: str, surface: str) -> bool:
        n = self.lying.get((obj, surface), 0)
        if n < 1:
            return False
        if n == 1:
            del self.lying[(obj, surface)]
        else:
            self.lying[(obj, surface)] = n - 1
        return True

    def put(self, obj: str, surface: str) -> None:
        self.lying[(obj, surface)] = self.lying.get((obj, surface), 0) + 1

    def objects(self) -> list[tuple[str, str]]:
        """(type, place) of every object, one entry per agent holding it."""
        out = [k for k, n in self.lying.items() for _ in range(n)]
        out.extend((t, HELD + a) for a, (t, _) in self.held.items())
        return out


def check_static(model: Model, cand: Candidate) -> None:
    """Capability, affordance and combination checks: a symbolic run of the steps that follows
    which role holds each parameter's object; raises :class:`Reject`."""
    m = model
    agents = dict(cand.roles)
    hand: dict[str, str | None] = {r: None for r, _ in cand.roles}
    holding: dict[str, set[str]] = {}  #: parameter -> the roles holding its object
    for param, value in (("part", cand.part), ("target", cand.target)):
        binding = getattr(cand.cls, param)
        if binding is not None and binding.kind == "held":
            hand[str(binding.held_by)] = value
            holding[param] = {str(binding.held_by)}
    for step in cand.cls.steps:
        agent = agents[step.role]
        atype = m.agent_type(agent)
        if not m.can(atype, step.do):
            raise Reject("capability", f"a {atype} ({agent}) cannot {step.do}")
        obj = cand.obj(step.part) if step.part else None
        if obj is not None and not m.affords(obj, atype, step.do):
            raise Reject("affordance", f"{obj} does not support {step.do} by a {atype} ({agent})")
        if step.do == "pick":
            hand[step.role] = obj
            holding[str(step.part)] = {step.role}
        elif step.do == "place":
            hand[step.role] = None
            holding.pop(str(step.part), None)
        elif step.do == "insert":
            onto = cand.obj(step.onto)
            made = m.combine.get((str(obj), onto))
            if made is None:
                raise Reject("combine", f"{obj} onto {onto} makes no compound")
            under = holding.get(str(step.onto), set())
            if step.role in under:
                raise Reject("hand", f"{agent} would insert {obj} onto the {onto} in its own hand")
            if under:
                hand[step.role] = made
                for role in under:
                    hand[role] = made
                holding[str(step.part)] = holding[str(step.onto)] = under | {step.role}
            else:
                hand[step.role] = None
                holding.pop(str(step.part), None)
        elif step.do == "receive":
            hand[step.role] = obj
            holding[str(step.part)] = holding.get(str(step.part), set()) | {step.role, str(step.source)}
        elif step.do == "release":
            hand[step.role] = None
            for roles in holding.values():
                roles.discard(step.role)
    for role, held in hand.items():
        if held is None:
            continue
        atype = m.agent_type(agents[role])
        if not m.affords(held, atype, "hold"):
            raise Reject("affordance", f"{agents[role]} would end up holding {held}, "
                                       f"which does not support hold by a {atype}")
    counts = Counter(h for h in hand.values() if h is not None)
    for held, n in counts.items():
        if n > 1:
            raise Reject("hand", f"the steps end with {n} agents holding {held}; one must release it")


def _start_places(cand: Candidate, part_source: str | None, target_source: str | None) -> dict[str, str]:
    """Where each object parameter's object is when the action starts: a surface, or
    ``held:AGENT``."""
    agents = dict(cand.roles)
    where: dict[str, str] = {}
    for param, source in (("part", part_source), ("target", target_source)):
        binding = getattr(cand.cls, param)
        if binding is None or binding.kind == "location":
            continue
        if binding.kind == "held":
            where[param] = HELD + agents[str(binding.held_by)]
        elif source is not None:
            where[param] = source
    return where


def simulate(model: Model, cand: Candidate, base: World, part_source: str | None, target_source: str | None,
             trace: list[World] | None = None) -> World:
    """Run the steps on a copy of ``base``; the world after them, or :class:`Reject`.  With
    ``trace``, the world after each step is appended to it."""
    cls = cand.cls
    agents = dict(cand.roles)
    world = base.copy()
    where = _start_places(cand, part_source, target_source)
    for step in cls.steps:
        if trace is not None and step is not cls.steps[0]:
            trace.append(world.copy())
        _step(model, cand, world, where, agents, step)
    if trace is not None:
        trace.append(world.copy())
    for t, holders in world.held.values():
        if len(holders) > 1:
            raise Reject("hand", f"{' and '.join(sorted(holders))} both still hold {t}")
    if world.lying == base.lying and world.held == base.held:
        raise Reject("no-effect", "every object would end where it is")
    return world


def _holder(place: str | None) -> str | None:
    return place[len(HELD):] if place is not None and place.startswith(HELD) else None


def _step(model: Model, cand: Candidate, world: World, where: dict[str, str], agents: dict[str, str],
          step: Step) -> None:
    """One atomic step's effect on ``world``; ``where`` (parameter -> place) follows it."""
    agent, do, part, onto_ref, at = agents[step.role], step.do, step.part, step.onto, step.at
    obj = cand.obj(part) if part else None
    if do == "pick":
        assert part is not None and obj is not None
        if world.hand(agent) is not None:
            raise Reject("hand", f"{agent} already holds {world.hand(agent)}")
        source = where.get(part)
        holder = _holder(source)
        if source is None or holder is not None:
            raise Reject("part", f"{obj} is held by {holder}, not lying on a surface" if holder else f"there is no {obj}")
        if not world.take(obj, source):
            raise Reject("part", f"no {obj} lies on {source}")
        world.held[agent] = (obj, frozenset({agent}))
        where[part] = HELD + agent
    elif do == "hold":
        if world.hand(agent) != obj:
            raise Reject("part", f"{agent} does not hold {obj}")
    elif do == "place":
        item = world.held.get(agent)
        if item is None or item[0] != obj or len(item[1]) > 1:
            raise Reject("part", f"{agent} does not hold {obj} alone")
        dest = str(cand.target) if at == "target" else str(at)
        del world.held[agent]
        world.put(str(obj), dest)
        if part is not None:
            where[part] = dest
    elif do == "insert":
        assert part is not None and onto_ref is not None
        item = world.held.get(agent)
        if item is None or item[0] != obj:
            raise Reject("part", f"{agent} does not hold {obj}")
        onto = cand.obj(onto_ref)
        made = model.combine[(str(obj), onto)]
        place = where.get(onto_ref)
        holder = _holder(place)
        if place is None:
            raise Reject("part", f"there is no {onto}")
        if holder is not None:
            if holder == agent or agent in world.holders(holder):
                raise Reject("hand", f"{agent} cannot insert {obj} onto the {onto} in its own hand")
            if world.hand(holder) != onto:
                raise Reject("part", f"{holder} does not hold {onto}")
            shared = frozenset({agent, holder})
            world.held[agent] = (made, shared)
            world.held[holder] = (made, shared)
        else:
            if not world.take(onto, place):
                raise Reject("part", f"no {onto} lies on {place}")
            world.put(made, place)
            del world.held[agent]
        where[part] = where[onto_ref] = place
    elif do == "receive":
        giver = agents[str(step.source)]
        if world.hand(agent) is not None:
            raise Reject("hand", f"{agent} already holds {world.hand(agent)}")
        item = world.held.get(giver)
        if item is None or item[0] != obj:
            raise Reject("part", f"{giver} does not hold {obj}")
        shared = item[1] | {agent}
        for a in shared:
            world.held[a] = (item[0], shared)
        if part is not None:
            where[part] = HELD + agent
    elif do == "release":
        item = world.held.get(agent)
        if item is None or len(item[1]) < 2:
            raise Reject("hand", f"{agent} holds nothing that another agent also holds")
        rest = item[1] - {agent}
        del world.held[agent]
        for a in rest:
            world.held[a] = (item[0], rest)
        for param, place in list(where.items()):
            if place == HELD + agent:
                where[param] = HELD + min(rest)
    # move_to, idle and model-specific atomic classes without effect: nothing changes.
