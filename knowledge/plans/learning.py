"""Learning an assembly plan from the symbol sequences of several demonstrations.

Each demonstration is a sequence of relational facts ``is_constraint(O1, O2, C)`` (parent
``O1``, child ``O2``, symbol ``C``) in the order in which the constraints appeared (the
``relations`` of a ``kind: symbols`` file).  As in the study, the state is the set of
constraints made so far and each fact is the action that adds one; the learned plan is that
policy unrolled from the empty state.

Learners (``LEARNERS``):

``precedence`` (default)
    A relational precedence learner.  Facts are lifted to their types: ``C`` with the parent
    type and child type most of its facts have.  A symbol enters the plan when at least
    :data:`MIN_DEMO_FRACTION` of the demonstrations show it (a constraint that only one
    demonstration of three shows is taken for a detection error).  The order comes from the
    pairwise precedences ``C_i before C_j`` counted over the demonstrations that show both:
    symbols are ranked by their Copeland score (pairwise majorities won), ties by mean
    relative rank, then by name.  Unrolling grounds each lifted action on objects: the parent
    is the root when its type fits (else the placed part of that type most often its parent),
    the child is the free part of the child type that the demonstrations most often put
    there (ties by name), else any free part of that type.  Legs are interchangeable, so which
    leg goes to which corner is a choice, not a fact.
``last-demo`` (baseline)
    Replays the last demonstration's facts as they are, in order: what a system without
    learning across demonstrations would execute.

Why not TBRIL (gradient boosting with relational trees): the furniture demonstrations are a
handful of short sequences over a few symbols with no branching in the intended task; a
boosted relational policy needs many state-action pairs to beat counting, and on these data
its decisions reduce to the same lifted precedences.  ``tools/bench_plans.py`` measures the
learner against the baseline on the study's Table I quantities.
"""

from __future__ import annotations

import logging
from collections import Counter, defaultdict
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

from knowledge.demonstrations.symbols import part_type
from knowledge.plans.plan import Constraint, Dof, Part, Plan, normalised

log = logging.getLogger("knowledge.plans")

LEARNERS = ("precedence", "last-demo")
#: A symbol enters the plan when at least this fraction of the demonstrations shows it.
MIN_DEMO_FRACTION = 0.5


@dataclass(frozen=True)
class Fact:
    """``is_constraint(parent, child, symbol)`` seen in ``demo`` at ``frame``."""

    demo: str
    parent: str
    child: str
    symbol: str
    frame: int


@dataclass(frozen=True)
class LearnReport:
    learner: str
    demonstrations: int
    symbols: int
    kept: tuple[str, ...]  #: symbols in the plan, in step order
    dropped: tuple[tuple[str, str], ...]  #: (symbol, why)

    def lines(self) -> list[str]:
        out = [f"learner {self.learner}: {self.demonstrations} demonstration{'' if self.demonstrations == 1 else 's'}, {self.symbols} symbols, "
               f"{len(self.kept)} in the plan ({', '.join(self.kept) or 'none'})"]
        out += [f"dropped {s}: {why}" for s, why in self.dropped]
        return out


def facts_of(symbols_doc: dict[str, Any]) -> list[Fact]:
    """The facts of a ``kind: symbols`` document, by demonstration then frame."""
    facts = []
    for rel in symbols_doc.get("relations", []):
        for f in rel.get("facts", []):
            if f.get("predicate", "is_constraint") == "is_constraint":
                facts.append(Fact(str(rel["demonstration"]), str(f["o1"]), str(f["o2"]), str(f["c"]), int(f.get("frame", 0))))
    return sorted(facts, key=lambda f: (f.demo, f.frame, f.parent, f.child))


def learn_plan(
    symbols_doc: dict[str, Any],
    product: str,
    root: str,
    parts: Sequence[Part] | None = None,
    learner: str = "precedence",
) -> tuple[Plan, LearnReport]:
    """A plan from a symbols document (see :func:`knowledge.demonstrations.read_symbols`).

    Args:
        symbols_doc: the symbols and their relations (facts per demonstration).
        product: the product's name; root: the part on the fixture.
        parts: every part of the product (default: the parts the facts name, and the root).
        learner: one of :data:`LEARNERS`.
    """
    if learner not in LEARNERS:
        raise ValueError(f"unknown learner '{learner}'; expected one of {', '.join(LEARNERS)}")
    facts = facts_of(symbols_doc)
    transforms = {str(s["id"]): s["transform"] for s in symbols_doc.get("symbols", [])}
    if parts is None:
        names = sorted({root} | {f.parent for f in facts} | {f.child for f in facts})
        parts = [Part(n, part_type(n)) for n in names]
    types = {p.name: p.type for p in parts}
    demos = sorted({f.demo for f in facts})
    if learner == "last-demo":
        chosen, report = _last_demo(facts, demos, transforms)
    else:
        chosen, report = _precedence(facts, demos, transforms, root, types)
    constraints = [Constraint(child, parent, tuple(float(x) for x in transforms[c]["position_m"]),  # type: ignore[arg-type]
                              normalised(transforms[c]["quaternion_wxyz"]), Dof(), c)
                   for parent, child, c in chosen]
    plan = Plan(product, root, tuple(parts), tuple(sorted(constraints, key=lambda k: k.child)),
                tuple(child for _, child, _ in chosen),
                (f"learned from {len(demos)} demonstration{'' if len(demos) == 1 else 's'} ({', '.join(demos)}) by the {learner} learner",))
    for line in report.lines():
        log.info("%s", line)
    return plan, report


def _last_demo(facts: list[Fact], demos: list[str], transforms: dict[str, Any]) -> tuple[list[tuple[str, str, str]], LearnReport]:
    last = demos[-1] if demos else ""
    chosen: list[tuple[str, str, str]] = []
    seen: set[str] = set()
    for f in facts:
        if f.demo == last and f.child not in seen and f.parent != f.child:
            chosen.append((f.parent, f.child, f.symbol))
            seen.add(f.child)
    kept = chosen
    used = {c for _, _, c in kept}
    dropped = tuple((s, f"not in the last demonstration {last}") for s in sorted(transforms) if s not in used)
    return kept, LearnReport("last-demo", len(demos), len(transforms), tuple(c for _, _, c in kept), dropped)


def _precedence(facts: list[Fact], demos: list[str], transforms: dict[str, Any], root: str,
                types: dict[str, str]) -> tuple[list[tuple[str, str, str]], LearnReport]:
    def t(name: str) -> str:
        return types.get(name, part_type(name))

    by_symbol: dict[str, list[Fact]] = defaultdict(list)
    for f in facts:
        by_symbol[f.symbol].append(f)
    n = max(len(demos), 1)
    dropped: list[tuple[str, str]] = []
    kept: list[str] = []
    lifted: dict[str, tuple[str, str]] = {}
    for s in sorted(set(transforms) | set(by_symbol)):
        fs = by_symbol.get(s, [])
        shown = len({f.demo for f in fs})
        if shown < MIN_DEMO_FRACTION * n:
            dropped.append((s, f"shown by {shown} of {n} demonstrations (needs {MIN_DEMO_FRACTION:.0%})"))
            continue
        tp, tc = Counter((t(f.parent), t(f.child)) for f in fs).most_common(1)[0][0]
        lifted[s] = (tp, tc)
        kept.append(s)
    # pairwise precedences over the demonstrations that show both symbols
    ranks: dict[str, dict[str, float]] = defaultdict(dict)
    for d in demos:
        seq: list[str] = []
        for f in facts:
            if f.demo == d and f.symbol in lifted and f.symbol not in seq:
                seq.append(f.symbol)
        for i, s in enumerate(seq):
            ranks[s][d] = i / max(len(seq) - 1, 1)
    def before(a: str, b: str) -> int:
        return sum(1 for d in demos if d in ranks[a] and d in ranks[b] and ranks[a][d] < ranks[b][d])

    copeland = {a: sum(1 for b in kept if b != a and before(a, b) > before(b, a)) for a in kept}
    mean_rank = {a: sum(ranks[a].values()) / max(len(ranks[a]), 1) for a in kept}
    order = sorted(kept, key=lambda a: (-copeland[a], mean_rank[a], a))
    # unroll: ground each lifted action on free objects
    placed = {root}
    chosen: list[tuple[str, str, str]] = []
    final_order = []
    for s in order:
        tp, tc = lifted[s]
        if t(root) == tp:
            parent = root
        else:
            options = Counter(f.parent for f in by_symbol[s] if f.parent in placed and t(f.parent) == tp)
            parents = [p for p in sorted(placed) if t(p) == tp]
            parent = options.most_common(1)[0][0] if options else (parents[0] if parents else "")
        if not parent:
            dropped.append((s, f"no placed part of type '{tp}' to attach to"))
            continue
        free = [name for name in sorted(types) if t(name) == tc and name not in placed]
        if not free:
            dropped.append((s, f"no free part of type '{tc}' left"))
            continue
        seen_here = Counter(f.child for f in by_symbol[s] if f.child in free)
        child = max(free, key=lambda c: (seen_here[c], -free.index(c)))
        placed.add(child)
        chosen.append((parent, child, s))
        final_order.append(s)
    return chosen, LearnReport("precedence", len(demos), len(transforms), tuple(final_order), tuple(dropped))
