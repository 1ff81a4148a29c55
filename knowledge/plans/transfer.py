"""Transferring a plan to a similar product through a part correspondence.

``transfer(plan, target_product, target_root, target_parts, mapping)`` renames every part of
the source plan that has a counterpart (by default: the same type and the same trailing
number, ``/chair/leg2`` -> ``/bench/leg2``; the roots map onto each other; ``mapping`` gives
or overrides pairs) and keeps its constraint as it is: the relational structure (which part
goes on which, in which order, with which degrees of freedom) carries over, the geometry is
the source's and is reported as to be checked, because the difference between the products
cannot be computed.  Source parts without a counterpart (the chair's back on a bench) are
dropped with their constraints, and target parts left without a constraint are reported.
"""

from __future__ import annotations

import re
from collections.abc import Mapping, Sequence
from dataclasses import dataclass

from knowledge.errors import Diagnostic, did_you_mean, one_of
from knowledge.plans.plan import Constraint, Part, Plan, PlanError


@dataclass(frozen=True)
class TransferReport:
    source: str
    target: str
    mapped: tuple[tuple[str, str], ...]  #: (source part, target part)
    dropped_parts: tuple[str, ...]  #: source parts with no counterpart
    dropped_constraints: tuple[tuple[str, str], ...]  #: (source child, why)
    unconstrained: tuple[str, ...]  #: target parts (not the root) that got no constraint
    carried_geometry: tuple[str, ...]  #: target children whose pose was carried over unchanged

    def lines(self) -> list[str]:
        out = [f"transfer {self.source} -> {self.target}: {len(self.mapped)} parts mapped"]
        out += [f"  {a} -> {b}" for a, b in self.mapped]
        out += [f"not transferred: part {p} (no counterpart in the {self.target})" for p in self.dropped_parts]
        out += [f"not transferred: constraint of {c}: {why}" for c, why in self.dropped_constraints]
        out += [f"no constraint: {p} (create one)" for p in self.unconstrained]
        if self.carried_geometry:
            out.append("geometry carried over unchanged, check against the "
                       f"{self.target}: {', '.join(self.carried_geometry)}")
        return out

    def as_dict(self) -> dict[str, object]:
        return {"source": self.source, "target": self.target, "mapped": [list(m) for m in self.mapped],
                "dropped_parts": list(self.dropped_parts),
                "dropped_constraints": [{"child": c, "why": w} for c, w in self.dropped_constraints],
                "unconstrained": list(self.unconstrained), "carried_geometry": list(self.carried_geometry)}


def _index(name: str) -> str:
    m = re.search(r"(\d+)$", name)
    return m.group(1) if m else ""


def default_mapping(plan: Plan, target_root: str, target_parts: Sequence[Part]) -> dict[str, str]:
    """Root -> root; otherwise the target part of the same type and trailing number, else the
    first unused target part of that type (by name)."""
    out = {plan.root: target_root}
    used = {target_root}
    for p in sorted(plan.parts, key=lambda p: p.name):
        if p.name == plan.root:
            continue
        same = [t for t in target_parts if t.type == p.type and t.name not in used]
        pick = next((t for t in same if _index(t.name) == _index(p.name)), same[0] if same else None)
        if pick is not None:
            out[p.name] = pick.name
            used.add(pick.name)
    return out


def transfer(plan: Plan, target_product: str, target_root: str, target_parts: Sequence[Part],
             mapping: Mapping[str, str] | None = None) -> tuple[Plan, TransferReport]:
    """The plan for ``target_product`` and what could not be transferred (see module docstring)."""
    target_names = [p.name for p in target_parts]
    if target_root not in target_names:
        raise PlanError([Diagnostic("<transfer>", 0, 0, "PLN301", f"the target root '{target_root}' is not among the "
                                    f"target parts: {one_of(target_names)}")])
    pairs = default_mapping(plan, target_root, target_parts)
    for a, b in (mapping or {}).items():
        if a not in plan.part_names:
            raise PlanError([Diagnostic("<transfer>", 0, 0, "PLN302", f"'{a}' is not a part of the source plan; parts: "
                                        f"{one_of(plan.part_names)}" + did_you_mean(a, plan.part_names))])
        if b and b not in target_names:
            raise PlanError([Diagnostic("<transfer>", 0, 0, "PLN302", f"'{b}' is not a part of the {target_product}; "
                                        f"parts: {one_of(target_names)}" + did_you_mean(b, target_names))])
        pairs = {k: v for k, v in pairs.items() if v != b}
        if b:
            pairs[a] = b
        else:
            pairs.pop(a, None)
    images = list(pairs.values())
    if len(set(images)) != len(images):
        dup = sorted({x for x in images if images.count(x) > 1})
        raise PlanError([Diagnostic("<transfer>", 0, 0, "PLN303", f"two source parts map onto {', '.join(dup)}")])
    dropped_constraints = []
    constraints = []
    for c in plan.ordered_constraints():
        if c.child not in pairs:
            dropped_constraints.append((c.child, "its part has no counterpart"))
        elif c.parent not in pairs:
            dropped_constraints.append((c.child, f"its parent {c.parent} has no counterpart"))
        else:
            constraints.append(Constraint(pairs[c.child], pairs[c.parent], c.position_m, c.quaternion_wxyz, c.dof, c.symbol))
    # parents must be the root or placed: drop constraints whose parent was dropped (repeat)
    changed = True
    while changed:
        changed = False
        placed = {target_root} | {c.child for c in constraints}
        for c in list(constraints):
            if c.parent not in placed:
                constraints.remove(c)
                dropped_constraints.append((next(a for a, b in pairs.items() if b == c.child),
                                            "its parent is not placed in the target"))
                changed = True
    steps = tuple(c.child for c in constraints)
    unconstrained = tuple(sorted(n for n in target_names if n != target_root and n not in steps))
    new = Plan(target_product, target_root, tuple(target_parts), tuple(sorted(constraints, key=lambda c: c.child)), steps,
               plan.provenance + (f"transferred from the {plan.product} plan: "
                                  + ", ".join(f"{a} -> {b}" for a, b in sorted(pairs.items()))
                                  + "".join(f"; dropped {p}" for p in sorted(set(plan.part_names) - set(pairs))),), ())
    report = TransferReport(plan.product, target_product, tuple(sorted(pairs.items())),
                            tuple(sorted(set(plan.part_names) - set(pairs))), tuple(dropped_constraints), unconstrained,
                            steps)
    return new, report
