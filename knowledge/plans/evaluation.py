"""Scoring a plan against the reference (the study's Table I quantities) and the corrections a
person would make, as edit operations.

:func:`table_quantities` gives, for a plan: the number of symbols it was learned from (given
by the caller), the mean position error [mm] and orientation error [deg] of its constraints
against their nearest reference slots (see :mod:`knowledge.plans.reference`), the number of
wrong associations and the number of actions (steps).

:func:`corrections` is a scripted corrector: the edits that turn a plan into one that matches
the reference within :data:`CORRECT_POSITION_M` and :data:`CORRECT_ORIENTATION_DEG` (a
constraint already that close is left as it is, as a person would leave a constraint that
looks right), with the reference degrees of freedom, every slot filled, no wrong
association.  Its edits are counted as the correction effort.  ``cold_start_edits`` builds
the plan from nothing the same way.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from knowledge.plans.edits import (
    Adjust,
    Create,
    Delete,
    Edit,
    Reassign,
    SetDof,
    apply_edits,
    values_entered,
)
from knowledge.plans.plan import Plan, normalised
from knowledge.plans.reference import (
    Reference,
    Slot,
    axis_error_deg,
    match_slots,
    pose,
    position_error_m,
)

#: A constraint within this of its reference slot is not adjusted [m] ...
CORRECT_POSITION_M = 0.005
#: ... and within this [deg] (angle between the y axes, as the study measures).
CORRECT_ORIENTATION_DEG = 5.0


@dataclass(frozen=True)
class Quantities:
    symbols: int
    position_error_mm: float
    orientation_error_deg: float
    wrong_associations: int
    actions: int


def table_quantities(plan: Plan, reference: Reference, symbols: int) -> Quantities:
    matches = match_slots(plan, reference)
    pos = [m.position_error_m * 1000.0 for m in matches if math.isfinite(m.position_error_m)]
    ori = [m.orientation_error_deg for m in matches if math.isfinite(m.orientation_error_deg)]
    return Quantities(symbols, float(np.mean(pos)) if pos else float("nan"), float(np.mean(ori)) if ori else float("nan"),
                      sum(1 for m in matches if m.wrong_association or m.duplicate), len(plan.steps))


def _slot_edits(child: str, parent: str, slot: Slot, T_now: np.ndarray | None) -> list[Edit]:
    """Adjust (or nothing) so that ``child`` sits at ``slot``."""
    if T_now is None:
        return []
    out: list[Edit] = []
    pos_off = position_error_m(T_now, slot.matrix()) > CORRECT_POSITION_M
    ori_off = axis_error_deg(T_now, slot.matrix()) > CORRECT_ORIENTATION_DEG
    if pos_off or ori_off:
        out.append(Adjust(child, slot.position_m if pos_off else None, slot.quaternion_wxyz if ori_off else None))
    return out


def corrections(plan: Plan, reference: Reference) -> list[Edit]:
    """The edits that make ``plan`` match ``reference`` (see the module docstring)."""
    edits: list[Edit] = []
    types = {p.name: p.type for p in plan.parts}
    matches = match_slots(plan, reference)
    taken: set[str] = set()
    keep: dict[str, Slot] = {}
    # 1. wrong associations and doubly used slots: give the constraint to the right part or drop it
    work = plan
    for m in sorted(matches, key=lambda m: m.position_error_m):
        c = work.constraint(m.child)
        assert c is not None
        slot = m.slot
        ok = slot is not None and not m.wrong_association and slot.ref_id not in taken
        if ok:
            assert slot is not None
            taken.add(slot.ref_id)
            keep[m.child] = slot
            continue
        free_slots = [s for s in reference.slots if s.ref_id not in taken and s.child_type == types[m.child]]
        if free_slots and c.parent == reference.root:
            T_c = pose(c.position_m, c.quaternion_wxyz)
            s = min(free_slots, key=lambda s: position_error_m(T_c, s.matrix()))
            edits.append(Adjust(m.child, s.position_m, s.quaternion_wxyz))
            taken.add(s.ref_id)
            keep[m.child] = s
            continue
        if slot is not None and slot.ref_id not in taken:
            # the pose is right but the parts are not: give it to a free part of the slot's type
            free_parts = sorted(n for n, t in types.items() if t == slot.child_type and n != work.root
                                and work.constraint(n) is None)
            if free_parts:
                e: Edit = Reassign(m.child, free_parts[0] if types[m.child] != slot.child_type else None,
                                   reference.root if c.parent != reference.root else None)
                edits.append(e)
                work = apply_edits(work, [e])
                taken.add(slot.ref_id)
                keep[free_parts[0] if types[m.child] != slot.child_type else m.child] = slot
                continue
        edits.append(Delete(m.child))
        work = apply_edits(work, [edits[-1]])
    work = apply_edits(plan, edits)
    # 2. poses and degrees of freedom of the kept constraints
    for child, slot in sorted(keep.items()):
        c = work.constraint(child)
        assert c is not None
        edits += _slot_edits(child, c.parent, slot, pose(c.position_m, c.quaternion_wxyz))
        if c.dof != slot.dof:
            edits.append(SetDof(child, slot.dof.translation_m if c.dof.translation_m != slot.dof.translation_m else None,
                                slot.dof.rotation_rpy_rad if c.dof.rotation_rpy_rad != slot.dof.rotation_rpy_rad else None))
    # 3. empty slots: create a constraint for a free part of the slot's type
    work = apply_edits(plan, edits)
    for slot in reference.slots:
        if slot.ref_id in taken:
            continue
        free_parts = sorted(n for n, t in types.items() if t == slot.child_type and n != work.root
                            and work.constraint(n) is None)
        if not free_parts:
            continue
        new: list[Edit] = [Create(free_parts[0], slot.parent, slot.position_m, normalised(slot.quaternion_wxyz))]
        if not slot.dof.rigid:
            new.append(SetDof(free_parts[0], None if not any(slot.dof.translation_m) else slot.dof.translation_m,
                              None if not any(slot.dof.rotation_rpy_rad) else slot.dof.rotation_rpy_rad))
        edits += new
        work = apply_edits(work, new)
        taken.add(slot.ref_id)
    return edits


def cold_start_edits(plan_parts: Plan, reference: Reference) -> list[Edit]:
    """The edits that build the reference plan from ``plan_parts`` with no constraint."""
    empty = plan_parts.with_(constraints=(), steps=(), edits=())
    return corrections(empty, reference)


def effort(edits: Sequence[Edit]) -> tuple[int, int]:
    """(edit operations, values entered)."""
    return len(edits), sum(values_entered(e) for e in edits)
