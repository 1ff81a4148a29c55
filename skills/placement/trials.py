"""Trying step orders in a scratch cell when the chosen one cannot be carried out.

The layout's reordering (:meth:`skills.placement.layout.Layout._reorder`) is geometric: it
looks at the approach the cell uses, before any motion.  When the run in that order still
fails at a step (the part could not be planned, was not joined, or knocked another part), other
orders are tried, each in a new cell with the same seed (so a trial is the run that order
would give, byte for byte): the failed part moved earlier, nearest place first, within the
plan's precedences (a parent before its child); a part knocked by a step moved before that
step.  A trial stops at its first failed step, and its failure gives the next candidates
(breadth first); at most :data:`MAX_ORDER_TRIES` are tried.  The first order that assembles
(every step placed and joined, nothing knocked, nothing penetrating) is the run, and its log
starts with a ``reordered`` record saying why.  A run that fails only by penetration is not
retried: the order does not change where a plan puts a part.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable, Sequence

import numpy as np

from knowledge.plans import Plan, Reference
from skills.placement.assembly import Assembly
from skills.placement.person import PlanPerson
from skills.placement.records import RunResult

#: At most this many other orders are tried in a scratch cell.
MAX_ORDER_TRIES = 6


def _run(plan: Plan, reference: Reference, seed: int, gui: bool, use_meshes: bool, reorder: bool,
         stop_early: bool = False, person: PlanPerson | None = None) -> RunResult:
    assembly = Assembly(plan, reference, np.random.default_rng(seed), gui=gui, use_meshes=use_meshes, reorder=reorder,
                        person=person)
    try:
        return assembly.run(stop_early=stop_early)
    finally:
        assembly.close()


def assembled(result: RunResult, steps: Sequence[str]) -> bool:
    """Every step placed and joined, none fallen, nothing knocked, nothing penetrating."""
    placed = {p.part for p in result.parts if p.joined and not p.fallen}
    return placed == set(steps) and len(result.parts) == len(steps) and not result.knocked and not result.penetrating


def first_failure(result: RunResult) -> tuple[str, str, str] | None:
    """``(part to move earlier, before which step or "", why)`` of a run's first failed step."""
    for p in result.parts:
        knocked = [k for k in result.knocked if k["during"] == p.part]
        if knocked:
            return knocked[0]["part"], p.part, f"placing {p.part} knocked {knocked[0]['part']}"
        if p.fallen or not p.joined:
            why = p.note or ("not joined" if not p.joined else "fallen")
            return p.part, "", f"{p.part} could not be placed ({why[:160]})"
    return None


def candidate_orders(order: Sequence[str], failure: tuple[str, str, str], parent: dict[str, str]) -> list[tuple[str, ...]]:
    """Orders with the failed part earlier (nearest place first) that keep every parent before
    its child."""
    part, before, _ = failure
    rest = [s for s in order if s != part]
    if part not in order:
        return []
    i = order.index(before) if before in order else order.index(part)
    out = []
    for j in range(min(i, len(rest)) - (0 if before else 1), -1, -1):
        cand = tuple(rest[:j] + [part] + rest[j:])
        if cand != tuple(order) and all(parent.get(s) not in cand[k:] for k, s in enumerate(cand)):
            out.append(cand)
    return out


def execute_with_trials(plan: Plan, reference: Reference, seed: int = 0, gui: bool = False, use_meshes: bool = True,
                        tries: int = MAX_ORDER_TRIES,
                        progress: Callable[[str], None] | None = None, person: PlanPerson | None = None) -> RunResult:
    """The plan run (with the layout's reordering); when a step fails, up to ``tries`` other
    orders tried in scratch cells, the first that assembles taken (see the module docstring);
    ``person``: the person beside every one of these runs (:mod:`skills.placement.person`)."""
    first = _run(plan, reference, seed, gui, use_meshes, reorder=True, person=person)
    start = tuple(first.reordered["to"]) if first.reordered else tuple(plan.steps)
    failure = first_failure(first)
    if failure is None or tries <= 0:
        return first
    parent = {c.child: c.parent for c in plan.constraints}
    queue = [(o, failure) for o in candidate_orders(start, failure, parent)]
    seen = {start, tuple(plan.steps)}
    tried: list[dict[str, object]] = []
    while queue and len(tried) < tries:
        order, cause = queue.pop(0)
        if order in seen:
            continue
        seen.add(order)
        if progress is not None:
            progress(f"trying another order ({len(tried) + 1} of at most {tries}): {', '.join(order)}")
        # (a trial writes no audit records: only the run that is kept does)
        scratch = None if person is None else dataclasses.replace(person, safety_samples=None)
        trial = _run(plan.with_(steps=order), reference, seed, False, use_meshes, reorder=False, stop_early=True,
                     person=scratch)
        if assembled(trial, order):
            if gui or (person is not None and person.safety_samples is not None):
                # the trial was headless, without audit records: the same run again, in the window, audited
                trial = _run(plan.with_(steps=order), reference, seed, gui, use_meshes, reorder=False, person=person)
            trial.reordered = {
                "record": "reordered", "from": list(plan.steps), "to": list(order),
                "why": (f"in the {'cell' if first.reordered else 'plan'}'s order {failure[2]}; "
                        f"{len(tried) + 1} other order(s) tried in a scratch cell with the same seed, "
                        "this is the first that assembles (within the plan's precedences: a parent before its child)"),
                "tried": tried + [{"order": list(order), "result": "assembles"}]}
            return trial
        why = first_failure(trial)
        tried.append({"order": list(order), "result": why[2] if why else "penetrating"})
        if why is not None:
            queue += [(o, why) for o in candidate_orders(order, why, parent)]
    if tried:
        first.orders_tried = tried
    return first
