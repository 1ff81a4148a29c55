"""The model-level half of the proposal engine (see :mod:`knowledge.proposals`): counting the
``all`` and ``capable`` stages, and enumerating the candidates that pass every check that does
not depend on the state (capability, affordance, combination)."""

from __future__ import annotations

import itertools
from collections.abc import Iterator, Sequence

from knowledge.actions import Action, Rejection
from knowledge.effects import Candidate, Reject, check_static
from knowledge.model import CompositeAction, Model

Group = tuple[str, tuple[tuple[str, str], ...]]  #: (class, roles)


class StaticCandidates:
    """The candidates of one model, built once."""

    def __init__(self, model: Model):
        self.model = model
        self.capable_atomic: list[tuple[str, str, str | None]] = []  #: (agent, atomic, object)
        self.stages = self._count_static()  #: (all, capable, the capable-stage rejections)
        self._static_rejections: list[Rejection] | None = None  # built on first explain
        #: (class, roles) -> candidates that pass every model-level check
        self.viable: dict[Group, list[Candidate]] = {}
        #: (class, roles, part, target) of every viable candidate
        self.viable_keys: set[tuple[str, tuple[tuple[str, str], ...], str, str | None]] = set()
        self._enumerate()

    def _count_static(self) -> tuple[int, int, list[Rejection]]:
        m = self.model
        total = capable = 0
        rejected: list[Rejection] = []
        for agent in m.agents.values():
            for atom in m.atomic.values():
                if atom.step_only:
                    continue
                targets: Sequence[str | None] = m.objects if atom.acts_on_part else (None,)
                for obj in targets:
                    total += 1
                    cid = f"{agent.name}:{atom.name}" + (f":{obj}" if obj else "")
                    if not m.can(agent.type, atom.name):
                        rejected.append(Rejection(cid, "capable", "capability",
                                                  f"a {agent.type} ({agent.name}) cannot {atom.name}"))
                    elif obj is not None and not m.affords(obj, agent.type, atom.name):
                        rejected.append(Rejection(cid, "capable", "affordance",
                                                  f"{obj} does not support {atom.name} by a {agent.type}"))
                    else:
                        capable += 1
                        self.capable_atomic.append((agent.name, atom.name, obj))
        return total, capable, rejected

    def role_assignments(self, cls: CompositeAction) -> Iterator[tuple[tuple[str, str], ...]]:
        m = self.model
        options = []
        for _role, agent_type in cls.roles:
            options.append([a.name for a in m.agents.values() if agent_type is None or a.type == agent_type])
        for combo in itertools.product(*options):
            if len(set(combo)) == len(combo):
                yield tuple(zip(cls.role_names, combo, strict=True))

    def _pairs(self, cls: CompositeAction) -> list[tuple[str, str | None]]:
        """The (part, target) values worth checking: with an insert step between the two
        parameters only the pairs that make a compound, otherwise every combination."""
        m = self.model
        for step in cls.steps:
            if step.do == "insert" and {step.part, step.onto} == {"part", "target"}:
                if step.part == "part":
                    return sorted(m.combine)
                return sorted((onto, ins) for ins, onto in m.combine)
        return self._all_pairs(cls)

    def _all_pairs(self, cls: CompositeAction) -> list[tuple[str, str | None]]:
        m = self.model
        if cls.target is None:
            targets: Sequence[str | None] = (None,)
        elif cls.target.kind == "location":
            targets = m.surfaces
        else:
            targets = m.objects
        return [(p, t) for p in m.objects for t in targets]

    def _enumerate(self) -> None:
        for cls in self.model.composite.values():
            pairs = self._pairs(cls)
            for roles in self.role_assignments(cls):
                group = self.viable.setdefault((cls.name, roles), [])
                for part, target in pairs:
                    cand = Candidate(cls, roles, part, target)
                    try:
                        check_static(self.model, cand)
                    except Reject:
                        continue
                    group.append(cand)
                    self.viable_keys.add((cls.name, roles, part, target))

    def static_rejections(self) -> list[Rejection]:
        """Every candidate that a fact of the model rules out, whatever the state (cached)."""
        if self._static_rejections is None:
            out = []
            for cls in self.model.composite.values():
                pairs = self._all_pairs(cls)
                for roles in self.role_assignments(cls):
                    for part, target in pairs:
                        cand = Candidate(cls, roles, part, target)
                        try:
                            check_static(self.model, cand)
                        except Reject as r:
                            out.append(Rejection(cand.id, "feasible", r.reason, r.detail))
            self._static_rejections = out
        return self._static_rejections

    def hierarchy_rejections(self, actions: Sequence[Action]) -> list[Rejection]:
        """Every capable atomic candidate: only a step of the proposed ``actions``."""
        m = self.model
        out = []
        for agent, atomic, obj in self.capable_atomic:
            cid = f"{agent}:{atomic}" + (f":{obj}" if obj else "")
            using = [a.id for a in actions if agent in a.agents and (obj is None or obj in (a.part, a.target))
                     and any(s.do == atomic for s in m.composite[a.name].steps)]
            detail = "atomic actions are only steps of basic and collaborative ones"
            if using:
                detail += "; it is a step of " + ", ".join(using[:4]) + (" ..." if len(using) > 4 else "")
            out.append(Rejection(cid, "feasible", "hierarchy", detail))
        return out
