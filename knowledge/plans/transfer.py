"""Transferring a plan to a similar product through a part correspondence.

``transfer(plan, target_product, target_root, target_parts, mapping)`` renames every part of
the source plan that has a counterpart (by default: the same type and the same trailing
number, ``/chair/leg2`` -> ``/bench/leg2``; the roots map onto each other; ``mapping`` gives
or overrides pairs) and keeps its constraint as it is: the relational structure (which part
goes on which, in which order, with which degrees of freedom) carries over, the geometry is
the source's and is reported as to be checked, because the difference between the products
cannot be computed.  Source parts without a counterpart (the chair's back on a bench) are
dropped with their constraints, and target parts left without a constraint are reported.

With the target product's reference (its product file, ``target_reference``), the report says
which geometry was carried over and which needs the user: a carried constraint that lands
within the target's tolerance of a free slot of its type on its parent *fits* (carried as it
is); one beyond it *needs the user* (how far from the nearest slot); a slot of the target that
no constraint reaches is to be created; and, with the source's reference too, each mapped
part's shape (its box) is compared: the same, or different (the user checks the grasp and the
clearances).
"""

from __future__ import annotations

import re
from collections.abc import Mapping, Sequence
from dataclasses import dataclass

from knowledge.errors import Diagnostic, did_you_mean, one_of
from knowledge.plans.plan import Constraint, Part, Plan, PlanError
from knowledge.plans.reference import Reference, pose, position_error_m, slot_rotation_error_deg


@dataclass(frozen=True)
class TransferReport:
    source: str
    target: str
    mapped: tuple[tuple[str, str], ...]  #: (source part, target part)
    dropped_parts: tuple[str, ...]  #: source parts with no counterpart
    dropped_constraints: tuple[tuple[str, str], ...]  #: (source child, why)
    unconstrained: tuple[str, ...]  #: target parts (not the root) that got no constraint
    carried_geometry: tuple[str, ...]  #: target children whose pose was carried over unchanged
    fits: tuple[tuple[str, str, float, float], ...] = ()  #: (child, target slot, mm, deg) within tolerance
    needs_user: tuple[tuple[str, str], ...] = ()  #: (child, why) carried but beyond the tolerance
    empty_slots: tuple[tuple[str, str], ...] = ()  #: (target slot, child type) no constraint reaches
    shapes: tuple[tuple[str, str, str], ...] = ()  #: (source part, target part, "same" or how it differs)

    def lines(self) -> list[str]:
        out = [f"transfer {self.source} -> {self.target}: {len(self.mapped)} parts mapped"]
        out += [f"  {a} -> {b}" for a, b in self.mapped]
        out += [f"not transferred: part {p} (no counterpart in the {self.target})" for p in self.dropped_parts]
        out += [f"not transferred: constraint of {c}: {why}" for c, why in self.dropped_constraints]
        out += [f"no constraint: {p} (create one)" for p in self.unconstrained]
        if self.carried_geometry and not (self.fits or self.needs_user):
            out.append("geometry carried over unchanged, check against the "
                       f"{self.target}: {', '.join(self.carried_geometry)}")
        out += [f"geometry carried: {c} fits the {self.target}'s slot {slot} ({mm:.1f} mm, {deg:.1f} deg)"
                for c, slot, mm, deg in self.fits]
        out += [f"geometry needs the user: {c}: {why}" for c, why in self.needs_user]
        out += [f"geometry needs the user: slot {slot} ({t}) of the {self.target} has no constraint (create one)"
                for slot, t in self.empty_slots]
        out += [f"shape: {a} -> {b}: {how}" for a, b, how in self.shapes]
        return out

    def as_dict(self) -> dict[str, object]:
        return {"source": self.source, "target": self.target, "mapped": [list(m) for m in self.mapped],
                "dropped_parts": list(self.dropped_parts),
                "dropped_constraints": [{"child": c, "why": w} for c, w in self.dropped_constraints],
                "unconstrained": list(self.unconstrained), "carried_geometry": list(self.carried_geometry),
                "fits": [{"child": c, "slot": slot, "position_error_mm": round(mm, 2), "orientation_error_deg": round(deg, 2)}
                         for c, slot, mm, deg in self.fits],
                "needs_user": [{"child": c, "why": w} for c, w in self.needs_user],
                "empty_slots": [{"slot": slot, "child_type": t} for slot, t in self.empty_slots],
                "shapes": [{"source": a, "target": b, "shape": how} for a, b, how in self.shapes]}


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


def _extent_mm(ref: Reference, name: str) -> tuple[float, ...]:
    g = ref.part(name)
    return tuple(round((b - a) * 1000.0, 1) for a, b in zip(g.bbox_min_m, g.bbox_max_m, strict=True))


def check_geometry(plan: Plan, target: Reference, source: Reference | None = None,
                   pairs: Mapping[str, str] | None = None) -> dict[str, tuple[tuple[object, ...], ...]]:
    """Which constraints of the transferred ``plan`` fit ``target``'s slots (see the module
    docstring); ``pairs``: source part -> target part, for comparing the shapes."""
    taken: set[str] = set()
    fits, needs = [], []
    for c in plan.ordered_constraints():
        T = pose(c.position_m, c.quaternion_wxyz)
        kind = plan.part_type(c.child)
        free = [s for s in target.slots if s.child_type == kind and s.parent == c.parent and s.ref_id not in taken]
        if not free:
            needs.append((c.child, f"the {target.product} has no free slot for a {kind} on {c.parent}"))
            continue
        slot = min(free, key=lambda s: (position_error_m(T, s.matrix()), s.ref_id))
        mm, deg = position_error_m(T, slot.matrix()) * 1000.0, slot_rotation_error_deg(T, slot)
        taken.add(slot.ref_id)  # the slot it is meant for, whether it fits or is to be adjusted
        if mm <= target.tolerance_position_m * 1000.0 and deg <= target.tolerance_orientation_deg:
            fits.append((c.child, slot.ref_id, mm, deg))
        else:
            needs.append((c.child, f"carried {mm:.1f} mm, {deg:.1f} deg from the nearest slot {slot.ref_id} "
                         f"(tolerance {target.tolerance_position_m * 1000:.0f} mm, {target.tolerance_orientation_deg:.0f} deg): "
                         "adjust it"))
    empty = [(s.ref_id, s.child_type) for s in target.slots if s.ref_id not in taken]
    shapes = []
    names = {g.name for g in target.parts}
    for a, b in sorted((pairs or {}).items()):
        if source is None or b not in names or a not in {g.name for g in source.parts}:
            continue
        ea, eb = _extent_mm(source, a), _extent_mm(target, b)
        shapes.append((a, b, "same shape" if max(abs(x - y) for x, y in zip(ea, eb, strict=True)) < 1.0 else
                       "different shape: box {} mm -> {} mm (check the grasp and clearances)".format(
                           " x ".join(f"{x:g}" for x in ea), " x ".join(f"{x:g}" for x in eb))))
    return {"fits": tuple(fits), "needs_user": tuple(needs), "empty_slots": tuple(empty), "shapes": tuple(shapes)}


def transfer(plan: Plan, target_product: str, target_root: str, target_parts: Sequence[Part],
             mapping: Mapping[str, str] | None = None, target_reference: Reference | None = None,
             source_reference: Reference | None = None) -> tuple[Plan, TransferReport]:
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
    checked = check_geometry(new, target_reference, source_reference, pairs) if target_reference is not None else {}
    report = TransferReport(plan.product, target_product, tuple(sorted(pairs.items())),
                            tuple(sorted(set(plan.part_names) - set(pairs))), tuple(dropped_constraints), unconstrained,
                            steps, **checked)  # type: ignore[arg-type]
    return new, report
