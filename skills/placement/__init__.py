"""Validation by execution: the UR10 assembles a plan's product in the simulated cell.

The seating lies on a fixture (a post under its centre, the seating clamped to it); the other
parts wait on the table, the legs standing on their seat end, the back in a rack.  For every
step of the plan the robot picks the child with its parallel gripper and places it at its
constraint pose relative to its parent, within its degrees of freedom, on verified
trajectories; each placed part's error against the reference is then measured in the
simulator, and a part beyond the study's tolerance (15 mm or 20 deg) counts as fallen.

Parts are the real meshes (STL in millimetres, scale 0.001, placed in the body frame by the
scene transformation of ``chair_bench_constraints.yaml``; a dynamic part collides by its
convex hull, the fixed seating by its triangles) with a mass of volume x
:data:`DENSITY_KG_M3`; without the meshes, boxes of the meshes' bounding boxes.

Grasps.  The parallel gripper (stroke 100 mm) closes across a leg's section (80 mm chair,
61 mm bench) from above, the leg standing on its seat end, and across the back's 30 mm
thickness at its side edge nearest the robot; the seating (300 mm) is never picked.  The
seating lies upside down, so a leg is lowered into its slot from :data:`APPROACH_M` above,
the tool vertical; the back, which then hangs below the seating, comes in sideways at its
slot's height from outside the seating's outline.  Where a constraint lets the child turn
about an axis (the legs about their own axis), the goal is chosen among rotations in that
range (steps of :data:`DOF_STEP_RAD`, least turn of the tool first): the first whose whole
motion plans, verifies and is collision-free in the planning scene wins.

The joint.  Convex hulls cannot model pegs and holes, so a child does not collide with its
parent; when the child is at its slot and still held, the joint forms (a fixed constraint to
the parent at the pose where the child *is*) only if the child is within the tolerance of a
reference slot for its type, as the study's simulator decided whether a part fell.  The
insert ends where the child meets its parent (no deeper than at its slot plus
:data:`~skills.placement.geometry.SEAT_DEPTH_M`), not inside it.  A child beyond it is left to
gravity and falls.  After the last step the cell settles for :data:`SETTLE_S` and every
child's pose is measured in the seating's frame: position error [mm] against the slot it took
(or the nearest of its type) and the full rotation error [deg], less only the turns its slot's
degrees of freedom and its declared symmetries (product file) leave free.  Every part of the
product is in the cell (the parts a plan leaves out wait in the row too) and
:mod:`skills.placement.watch` watches them all: a waiting part moved by a step is knocked, and
parts inside each other at the end penetrate.  Every motion is a toppra or ruckig
trajectory of the UR10 checked by ``skills.motion.verify``; robot contacts with anything but
the held part are counted by a monitor and reported.

``run_plan_file(path, seed, out_dir, gui)`` runs a ``kind: plan`` file and writes
``out_dir/run.jsonl`` (one record per trajectory, per placed part, and a summary with the
knocked and penetrating parts); exit code 0 when the plan is the whole product and no part
fell, was knocked or penetrates another, 1 otherwise, 2 on bad input.

Modules: ``geometry`` (constants, helpers), ``records``, ``scene`` (the planning scene),
``layout`` (the cell laid out), ``motions``, ``assembly`` (steps, the run), ``watch``,
``trials`` (other step orders tried in scratch cells when a step fails).
"""

from __future__ import annotations

import json
import sys
from collections.abc import Callable
from pathlib import Path

import numpy as np

from knowledge.errors import InputError
from knowledge.plans import Plan, Reference, read_plan
from knowledge.plans.reference import plan_reference
from skills.placement.assembly import Assembly
from skills.placement.geometry import (
    APPROACH_M,
    DENSITY_KG_M3,
    DOF_STEP_RAD,
    SETTLE_S,
    Move,
    PlacementError,
)
from skills.placement.person import PlanPerson
from skills.placement.records import ContactMonitor, PartResult, RunResult
from skills.placement.scene import PlanningScene
from skills.placement.trials import MAX_ORDER_TRIES, execute_with_trials
from skills.safety.totals import safety_line, safety_totals, unsafe_message
from skills.simworld.safety_setup import SampleSink

__all__ = [
    "APPROACH_M",
    "DENSITY_KG_M3",
    "DOF_STEP_RAD",
    "MAX_ORDER_TRIES",
    "SETTLE_S",
    "Assembly",
    "ContactMonitor",
    "Move",
    "PartResult",
    "PlacementError",
    "PlanPerson",
    "PlanningScene",
    "RunResult",
    "boxes_message",
    "execute_plan",
    "run_plan_file",
    "write_log",
]


def execute_plan(plan: Plan, seed: int = 0, gui: bool = False, reference: Reference | None = None,
                 use_meshes: bool = True, reorder: bool = True, tries: int = MAX_ORDER_TRIES,
                 progress: Callable[[str], None] | None = None, person: PlanPerson | None = None) -> RunResult:
    """Assemble ``plan``'s product in a new cell and measure each part (see the module
    docstring); ``reorder``: the layout may reorder the steps and, when a step still fails, up
    to ``tries`` other orders are tried in scratch cells (:mod:`skills.placement.trials`),
    ``progress`` told of each; ``person``: the person beside the robot under the whole-body
    monitor (:mod:`skills.placement.person`; None: the robot alone)."""
    ref = reference if reference is not None else plan_reference(plan)
    if reorder:
        return execute_with_trials(plan, ref, seed, gui=gui, use_meshes=use_meshes, tries=tries, progress=progress,
                                   person=person)
    assembly = Assembly(plan, ref, np.random.default_rng(seed), gui=gui, use_meshes=use_meshes, reorder=reorder,
                        person=person)
    try:
        return assembly.run()
    finally:
        assembly.close()


def write_log(result: RunResult, out_dir: Path) -> Path:
    """``out_dir/run.jsonl``: trajectories, parts, and a summary, one JSON object a line."""
    out_dir.mkdir(parents=True, exist_ok=True)
    path = out_dir / "run.jsonl"
    lines = [json.dumps(result.reordered, sort_keys=False)] if result.reordered else []
    lines += [json.dumps(t, sort_keys=False) for t in result.trajectories]
    lines += [json.dumps(p.record(), sort_keys=False) for p in result.parts]
    if result.orders_tried:
        lines.append(json.dumps({"record": "orders-tried", "orders": result.orders_tried,
                                 "why": "a step of the plan's order failed; no other order tried assembles"}))
    lines.append(json.dumps({"record": "summary", "product": result.product, "parts": len(result.parts),
                             "fallen": result.fallen, "trajectories": len(result.trajectories),
                             "watched": result.watched, "knocked": result.knocked, "penetrating": result.penetrating,
                             "robot_contacts": result.robot_contacts, "sim_time_s": round(result.sim_time_s, 3),
                             "safety": safety_totals(result.trajectories)}))
    path.write_text("\n".join(lines) + "\n", encoding="utf-8")
    return path


def boxes_message(reference: Reference) -> str:
    """One line when the product's real shapes are not found (the 3rdHand data folder is
    missing, or meshes in it), so the cell uses plain boxes; else ""."""
    from knowledge.demonstrations.data import ENV_VAR, data_dir
    from knowledge.demonstrations.productfile import resolve_product

    missing = sorted({g.mesh.name for g in reference.parts if g.mesh is not None and not g.mesh.is_file()})
    study = resolve_product(reference.product_file or reference.product).study_reference
    if not missing and not (study and reference.source == reference.product_file):
        return ""
    return (f"the 3rdHand data for the {reference.product} (its meshes and reference slots) is not in {data_dir()}: "
            f"plain boxes and the product file's own slots are used (set ${ENV_VAR} to the data folder)")


def run_plan_file(path: str | Path, seed: int, out_dir: Path, gui: bool = False, person: bool = False,
                  safety_samples: SampleSink | None = None) -> int:
    """Run a ``kind: plan`` file in the simulated cell: 0 when the plan is the whole product, no
    part fell, none was knocked and none penetrates another, and (``person``: the person beside
    the robot, :mod:`skills.placement.person`, as ``cobot run`` has it by default; False: the
    robot alone) no control period broke a safety limit; 1
    otherwise (an empty plan is not run); 2 on bad input.  ``safety_samples``: the whole-body
    monitor's audit records of the kept run, one per control period (with ``person`` only; an
    :class:`~skills.placement.records.AuditFile` keeps only the last run's, the one logged)."""
    from knowledge.plans.completeness import completeness_message

    try:
        plan = read_plan(path)
        reference = plan_reference(plan)
    except InputError as error:
        for d in error.diagnostics:
            print(d, file=sys.stderr)
        return 2
    incomplete = completeness_message(plan, reference)
    if not plan.steps:
        print(f"{path}: {incomplete}", file=sys.stderr)
        return 1
    boxes = boxes_message(reference)
    if boxes:
        print(f"{path}: {boxes}", file=sys.stderr)
    result = execute_plan(plan, seed=seed, gui=gui, reference=reference,
                          progress=lambda message: print(f"{path}: {message}", file=sys.stderr, flush=True),
                          person=PlanPerson(seed=seed, safety_samples=safety_samples) if person else None)
    write_log(result, Path(out_dir))
    totals = safety_totals(result.trajectories)
    for r in result.parts:
        print(f"{r.part}: {r.position_error_mm:.1f} mm, {r.orientation_error_deg:.1f} deg"
              + (" FALLEN" if r.fallen else "") + (f" ({r.note})" if r.note else ""), file=sys.stderr)
    if result.reordered:
        print(f"{path}: steps reordered to {', '.join(result.reordered['to'])}: {result.reordered['why']}", file=sys.stderr)
    if result.orders_tried:
        print(f"{path}: {len(result.orders_tried)} other order(s) tried, none assembles: "
              + "; ".join(f"{', '.join(t['order'])}: {t['result']}" for t in result.orders_tried), file=sys.stderr)
    for k in result.knocked:
        print(f"{k['part']}: KNOCKED while placing {k['during']} (moved {k['moved_mm']} mm, turned {k['turned_deg']} deg)",
              file=sys.stderr)
    for x in result.penetrating:
        print(f"{x['parts'][0]} and {x['parts'][1]}: PENETRATING by {x['depth_mm']} mm", file=sys.stderr)
    if totals is not None:
        print(safety_line(totals), file=sys.stderr)
    if incomplete:
        print(f"{path}: {incomplete}", file=sys.stderr)
        return 1
    unsafe = unsafe_message(totals)
    if unsafe:
        print(f"{path}: {unsafe}", file=sys.stderr)
        return 1
    return 1 if result.fallen or result.knocked or result.penetrating else 0
