"""Process states: where every object is, what each agent holds, each agent's last action.

A :class:`ProcessState` is immutable and canonical: objects of the same type are
interchangeable, so the state is a sorted multiset of ``(object type, place)`` pairs, where a
place is a surface location name or ``held:AGENT``.  Its :attr:`~ProcessState.key` is a
canonical string (the Q-table is indexed by it) from which the state can be rebuilt
(:meth:`ProcessState.from_key`)::

    base@table,heater@table,ring@table,tray@table|human=idle,robot=idle
"""

from __future__ import annotations

from collections import Counter
from collections.abc import Iterable, Mapping
from dataclasses import dataclass
from functools import cached_property

from knowledge.model import ANY_LOCATION, Model

HELD = "held:"


@dataclass(frozen=True)
class ProcessState:
    objects: tuple[tuple[str, str], ...]  #: sorted (object type, place)
    last: tuple[tuple[str, str], ...]  #: sorted (agent, previous action)

    @staticmethod
    def make(objects: Iterable[tuple[str, str]], last: Mapping[str, str]) -> ProcessState:
        return ProcessState(tuple(sorted(objects)), tuple(sorted(last.items())))

    @staticmethod
    def initial(model: Model) -> ProcessState:
        return ProcessState.make(model.initial_objects, model.initial_last)

    @cached_property
    def key(self) -> str:
        objs = ",".join(f"{t}@{p}" for t, p in self.objects)
        agents = ",".join(f"{a}={x}" for a, x in self.last)
        return f"{objs}|{agents}"

    def __str__(self) -> str:
        return self.key

    @staticmethod
    def from_key(key: str) -> ProcessState:
        """Rebuild a state from its key; raises ValueError on a malformed key."""
        if key.count("|") != 1:
            raise ValueError(f"a state key has one '|' between objects and agents: {key!r}")
        objs_text, agents_text = key.split("|")
        objects = []
        for item in filter(None, objs_text.split(",")):
            if item.count("@") != 1:
                raise ValueError(f"an object entry is TYPE@PLACE: {item!r}")
            t, p = item.split("@")
            objects.append((t, p))
        last = {}
        for item in filter(None, agents_text.split(",")):
            if item.count("=") != 1:
                raise ValueError(f"an agent entry is AGENT=ACTION: {item!r}")
            a, x = item.split("=")
            last[a] = x
        state = ProcessState.make(objects, last)
        if state.key != key:
            raise ValueError(f"not a canonical state key (sorted): {key!r}")
        return state

    @cached_property
    def counts(self) -> Counter[tuple[str, str]]:
        return Counter(self.objects)

    @cached_property
    def last_of(self) -> Mapping[str, str]:
        return dict(self.last)

    def holding(self, agent: str) -> str | None:
        """The object type the agent holds, or None."""
        place = HELD + agent
        for t, p in self.objects:
            if p == place:
                return t
        return None

    def surfaces_of(self, obj: str) -> list[str]:
        """The surfaces on which an object of this type lies (sorted, without repeats)."""
        return sorted({p for t, p in self.objects if t == obj and not p.startswith(HELD)})

    def is_final(self, model: Model) -> bool:
        """True when every object the final state asks for lies where it should and nothing is held."""
        if any(p.startswith(HELD) for _, p in self.objects):
            return False
        have = Counter(self.objects)
        anywhere = Counter(t for t, _ in self.objects)
        need_at = Counter((o, loc) for o, loc in model.final_objects if loc != ANY_LOCATION)
        for item, n in need_at.items():
            if have[item] < n:
                return False
            anywhere[item[0]] -= n
        need_any = Counter(o for o, loc in model.final_objects if loc == ANY_LOCATION)
        return all(anywhere[o] >= n for o, n in need_any.items())

    def problems(self, model: Model) -> list[str]:
        """Why this state is not a valid state of the model (empty when it is)."""
        out = []
        held_by: Counter[str] = Counter()
        for t, p in self.objects:
            if t not in model.parts and t not in model.compounds:
                out.append(f"unknown object type '{t}'")
            if p.startswith(HELD):
                agent = p[len(HELD):]
                if agent not in model.agents:
                    out.append(f"'{t}' is held by unknown agent '{agent}'")
                held_by[agent] += 1
            elif p not in model.locations or model.locations[p].kind != "surface":
                out.append(f"'{t}' lies on '{p}', which is not a surface")
        out.extend(f"agent '{a}' holds {n} objects" for a, n in held_by.items() if n > 1)
        agents = dict(self.last)
        if set(agents) != set(model.agents):
            out.append(f"agents {sorted(agents)} differ from the model's {sorted(model.agents)}")
        for a, x in agents.items():
            if x not in model.atomic and x not in model.composite:
                out.append(f"agent '{a}' has unknown previous action '{x}'")
        parts = Counter(p for t, _ in self.objects for p in model.components(t)
                        if t in model.parts or t in model.compounds)
        initial_parts = Counter(p for t, _ in model.initial_objects for p in model.components(t))
        if parts != initial_parts:
            out.append(f"parts {dict(parts)} are not those of the initial state {dict(initial_parts)}")
        return out

    def describe(self, model: Model | None = None) -> str:
        """A readable one-paragraph description."""
        where: dict[str, list[str]] = {}
        for t, p in self.objects:
            where.setdefault(p, []).append(t)
        bits = []
        for p in sorted(where, key=lambda x: (x.startswith(HELD), x)):
            label = f"held by {p[len(HELD):]}" if p.startswith(HELD) else f"on {p}"
            bits.append(f"{label}: {', '.join(where[p])}")
        last = ", ".join(f"{a} after {x}" for a, x in self.last)
        return "; ".join(bits) + f" ({last})"
