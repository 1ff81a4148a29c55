"""``cobot plan learn|edit|correct|transfer|show``: assembly plans from demonstrations, corrected and transferred.

``learn`` learns a plan from a symbols file (``kind: symbols``) or from synthetic
demonstrations; ``edit`` applies one typed edit (create, delete, adjust, dof, reassign,
reorder) or replays an edit list, logging what it did (``--log`` appends to an edit list);
``correct`` corrects a plan as the simulated user does (``knowledge.plans.corrector``);
``transfer`` maps a plan onto a similar product (built in or a product file) and reports what
could not be transferred and which geometry needs the user;
``show`` prints a plan (``--json``) and, with ``--reference``, its errors against the study's
reference.  Bad input exits 2 with ``FILE:LINE:COL: CODE: message``.
"""

from __future__ import annotations

import argparse
import json
import logging
import sys
from pathlib import Path
from typing import Any

from knowledge.demonstrations import read_symbols
from knowledge.errors import Diagnostic, InputError, UsageError
from knowledge.plans import (
    LEARNERS,
    OPS,
    Adjust,
    Create,
    Delete,
    Edit,
    Part,
    Reassign,
    Reorder,
    SetDof,
    apply_edit,
    learn_plan,
    load_reference,
    match_slots,
    read_edits,
    read_plan,
    replay,
    transfer,
    write_edits,
    write_plan,
)
from knowledge.plans.plan import normalised
from knowledge.plans.reference import plan_reference
from trees.cli._common import (
    expect_kind,
    finite_float,
    positive_int,
    print_json,
    seed,
    table,
    unit_quaternion,
)


def _s(n: int) -> str:
    """The plural ending for a count of ``n``."""
    return "" if n == 1 else "s"

def register(subparsers: Any) -> None:
    parser = subparsers.add_parser(
        "plan", help="learn, correct, transfer and show assembly plans",
        description=("Assembly plans from demonstrations: learn one from a symbols file or synthetic "
                     "demonstrations, correct it by typed edits (logged, replayable), transfer it to a "
                     "similar product, show it. Bad input exits 2 with FILE:LINE:COL: CODE: message."))
    sub = parser.add_subparsers(dest="plan_command", metavar="ACTION")
    sub.required = True

    learn = sub.add_parser("learn", help="learn a plan from symbols or synthetic demonstrations")
    src = learn.add_mutually_exclusive_group(required=True)
    src.add_argument("--symbols", metavar="FILE", help="a kind: symbols file")
    src.add_argument("--synthetic", metavar="PRODUCT", choices=("bench", "chair", "stool"),
                     help="generate, detect and cluster synthetic demonstrations of this product (bench, chair, stool)")
    learn.add_argument("--product", help="product name (with --symbols; default: from the part names)")
    learn.add_argument("--root", help="the part on the fixture (with --symbols; default /PRODUCT/seating)")
    learn.add_argument("--demos", type=positive_int, default=3, help="synthetic demonstrations (default 3)")
    learn.add_argument("--seed", type=seed, default=0, help="seed of the synthetic demonstrations (default 0)")
    learn.add_argument("--realism", choices=("human", "clean"), default="human",
                       help="synthetic demonstrations as a person makes them (default) or clean (1 mm, complete)")
    learn.add_argument("--learner", choices=LEARNERS, default="precedence", help="default: precedence")
    learn.add_argument("--out", required=True, metavar="PLAN", help="plan file to write")
    learn.add_argument("--symbols-out", metavar="FILE", help="also write the symbols (with --synthetic)")
    learn.set_defaults(func=run_learn)

    edit = sub.add_parser("edit", help="apply an edit or replay an edit list")
    edit.add_argument("plan", metavar="PLAN", help="the plan file (kind: plan) to edit")
    edit.add_argument("--out", metavar="PLAN", help="where to write the result (default: in place)")
    edit.add_argument("--log", metavar="EDITS", help="append the applied edit(s) to this edit list (kind: plan-edits)")
    ops = edit.add_subparsers(dest="op", metavar="OP")
    ops.required = True
    for name in ("create", "adjust"):
        o = ops.add_parser(name, help=f"{name} a constraint")
        o.add_argument("child", help="the constrained part (e.g. /chair/leg_1)")
        if name == "create":
            o.add_argument("--parent", required=True, help="the part it is fixed to")
            o.add_argument("--index", type=int, help="step position (default: last)")
        o.add_argument("--position", type=finite_float, nargs=3, metavar=("X", "Y", "Z"), required=name == "create",
                       help="[m] in the parent's frame")
        o.add_argument("--quaternion", type=finite_float, nargs=4, metavar=("W", "X", "Y", "Z"),
                       help="rotation in the parent's frame, w first (normalised; not all zero)")
    o = ops.add_parser("delete", help="delete a constraint")
    o.add_argument("child", help="the constrained part")
    o = ops.add_parser("dof", help="set a constraint's degrees of freedom")
    o.add_argument("child", help="the constrained part")
    o.add_argument("--translation", type=finite_float, nargs=6, metavar="V", help="[-x +x -y +y -z +z] [m]")
    o.add_argument("--rotation", type=finite_float, nargs=6, metavar="V", help="[-x +x -y +y -z +z] [rad]")
    o = ops.add_parser("reassign", help="give a constraint to another pair of parts")
    o.add_argument("child", help="the constrained part now")
    o.add_argument("--to-child", help="the part that takes the constraint (default: the same)")
    o.add_argument("--to-parent", help="the part it is fixed to from now on (default: the same)")
    o = ops.add_parser("reorder", help="move a step")
    o.add_argument("child", help="the part whose step moves")
    o.add_argument("index", type=int, help="new position (0-based; negative from the end)")
    o = ops.add_parser("replay", help="apply an edit list")
    o.add_argument("edits", metavar="EDITS", help="an edit list (kind: plan-edits), e.g. one --log wrote")
    edit.set_defaults(func=run_edit)

    co = sub.add_parser("correct", help="correct a plan as a simulated person at the editor would",
                        description=("The simulated user of docs/plans.md: looks at the plan against the product's "
                                     "reference, drags each wrong part with a visual error until it looks right, "
                                     "creates missing constraints, sets the degrees of freedom, puts the back last. "
                                     "Deterministic for a seed; writes the corrected plan and, with --log, the edit list."))
    co.add_argument("plan", metavar="PLAN", help="the plan file (kind: plan) to correct")
    co.add_argument("--out", required=True, metavar="PLAN", help="the corrected plan file to write")
    co.add_argument("--seed", type=seed, default=0, help="seed of the person's visual errors (default 0)")
    co.add_argument("--log", metavar="EDITS", help="also write the edits made (kind: plan-edits) to this file")
    co.set_defaults(func=run_correct)

    tr = sub.add_parser("transfer", help="transfer a plan to a similar product")
    tr.add_argument("plan", metavar="PLAN", help="the plan file to transfer")
    tr.add_argument("--to", required=True, metavar="PRODUCT",
                    help="the product to transfer to: a built-in product (chair, bench, stool, toolbox) or a "
                         "product file (kind: product)")
    tr.add_argument("--map", action="append", default=[], metavar="SRC=DST",
                    help="a part correspondence (repeatable; DST empty drops SRC); default: same type and number")
    tr.add_argument("--out", required=True, metavar="PLAN", help="the transferred plan file to write")
    tr.add_argument("--json", action="store_true", help="print the report as JSON")
    tr.set_defaults(func=run_transfer)

    show = sub.add_parser("show", help="print a plan")
    show.add_argument("plan", metavar="PLAN", help="the plan file to print")
    show.add_argument("--json", action="store_true", help="as JSON")
    show.add_argument("--reference", action="store_true", help="errors against the study's reference (needs the data)")
    show.set_defaults(func=run_show)


def _logging() -> None:
    logging.basicConfig(level=logging.INFO, format="%(name)s: %(message)s", stream=sys.stderr)


def run_learn(args: argparse.Namespace) -> int:
    for option, target in (("--out", args.out), ("--symbols-out", args.symbols_out)):
        if target and Path(target).is_dir():  # checked before the (long) learning
            raise UsageError([Diagnostic(option, 0, 0, "bad-value", f"{target} is a folder; give a file name")])
    _logging()
    if args.synthetic:
        from knowledge.plans.pipeline import learn_from_synthetic

        learned = learn_from_synthetic(args.synthetic, args.demos, args.seed, args.learner, realism=args.realism)
        plan = learned.plan
        if args.symbols_out:
            Path(args.symbols_out).write_text(json.dumps(learned.symbols_doc, indent=1) if args.symbols_out.endswith(".json")
                                              else _yaml(learned.symbols_doc), encoding="utf-8")
    else:
        doc = read_symbols(args.symbols)
        from knowledge.demonstrations.symbols import part_type
        from knowledge.plans.learning import facts_of

        names = sorted({f.parent for f in facts_of(doc)} | {f.child for f in facts_of(doc)})
        product = args.product or (names[0].split("/")[1] if names and names[0].count("/") >= 2 else "product")
        root = args.root or f"/{product}/seating"
        parts = [Part(n, part_type(n)) for n in sorted(set(names) | {root})]
        plan, _ = learn_plan(doc, product, root, parts, args.learner)
    write_plan(args.out, plan)
    print(f"wrote {args.out}: {len(plan.steps)} step{_s(len(plan.steps))}", file=sys.stderr)
    if not plan.steps:
        print(f"cobot plan learn: the learned plan is empty: no constraint symbol was shown by enough "
              f"demonstrations to enter it (see the learner's report above); {args.out} has no steps", file=sys.stderr)
        return 1
    return 0


def _yaml(doc: dict[str, Any]) -> str:
    import yaml
    return yaml.safe_dump(doc, sort_keys=False)


def _edit_of(args: argparse.Namespace) -> Edit:
    if getattr(args, "quaternion", None):
        unit_quaternion(args.quaternion)
    q = normalised(args.quaternion) if getattr(args, "quaternion", None) else None
    if args.op == "create":
        return Create(args.child, args.parent, tuple(args.position), q or (1.0, 0.0, 0.0, 0.0), None, args.index)
    if args.op == "adjust":
        if args.position is None and q is None:
            raise UsageError([Diagnostic("<command line>", 0, 0, "PLN201", "adjust needs --position and/or --quaternion")])
        return Adjust(args.child, tuple(args.position) if args.position else None, q)
    if args.op == "delete":
        return Delete(args.child)
    if args.op == "dof":
        if args.translation is None and args.rotation is None:
            raise UsageError([Diagnostic("<command line>", 0, 0, "PLN201", "dof needs --translation and/or --rotation")])
        return SetDof(args.child, tuple(args.translation) if args.translation else None,
                      tuple(args.rotation) if args.rotation else None)
    if args.op == "reassign":
        return Reassign(args.child, args.to_child, args.to_parent)
    assert args.op == "reorder", OPS
    return Reorder(args.child, args.index)


def run_edit(args: argparse.Namespace) -> int:
    expect_kind(args.plan, "plan", "cobot plan edit")
    _logging()
    plan = read_plan(args.plan)
    if args.op == "replay":
        new = replay(plan, args.edits)
        applied = new.edits[len(plan.edits):]
    else:
        edit = _edit_of(args)
        new = apply_edit(plan, edit)
        applied = new.edits[len(plan.edits):]
    write_plan(args.out or args.plan, new)
    if args.log:
        from knowledge.plans import edit_from_dict

        previous = read_edits(args.log)[1] if Path(args.log).exists() else []
        write_edits(args.log, [e.edit for e in previous] + [edit_from_dict(e) for e in applied], plan.product)
    return 0


def run_correct(args: argparse.Namespace) -> int:
    expect_kind(args.plan, "plan", "cobot plan correct")
    for option, target in (("--out", args.out), ("--log", args.log)):
        if target and Path(target).is_dir():
            raise UsageError([Diagnostic(option, 0, 0, "bad-value", f"{target} is a folder; give a file name")])
    import numpy as np

    from knowledge.plans.corrector import simulated_user

    _logging()
    plan = read_plan(args.plan)
    session = simulated_user(plan, plan_reference(plan), np.random.default_rng(args.seed))
    new = session.apply(plan)
    write_plan(args.out, new)
    if args.log:
        write_edits(args.log, list(session.edits), plan.product,
                    [f"made by cobot plan correct {Path(args.plan).name} --seed {args.seed} (the simulated user)"])
    print(f"wrote {args.out}: {len(session.edits)} edits, {session.clicks} clicks, {session.drags} drags", file=sys.stderr)
    return 0


def run_transfer(args: argparse.Namespace) -> int:
    expect_kind(args.plan, "plan", "cobot plan transfer")
    from knowledge.demonstrations.productfile import resolve_product

    plan = read_plan(args.plan)
    if Path(args.to).suffix in (".yaml", ".yml"):
        expect_kind(args.to, "product", "cobot plan transfer --to")
    spec = resolve_product(args.to)
    root, parts = spec.root, tuple(Part(p.name, p.type) for p in spec.parts)
    target = load_reference(args.to)
    try:
        source = plan_reference(plan)
    except InputError:  # a product of its own: the shapes are not compared
        source = None
    mapping = {}
    for item in args.map:
        if "=" not in item:
            raise UsageError([Diagnostic("<command line>", 0, 0, "PLN302", f"--map expects SRC=DST, got '{item}'")])
        a, b = item.split("=", 1)
        mapping[a] = b
    new, report = transfer(plan, spec.name, root, parts, mapping, target, source)
    if Path(args.to).suffix in (".yaml", ".yml"):
        new = new.with_(product_file=str(Path(args.to).resolve()))
    write_plan(args.out, new)
    if args.json:
        print_json(report.as_dict())
    else:
        print("\n".join(report.lines()))
    return 0


def run_show(args: argparse.Namespace) -> int:
    expect_kind(args.plan, "plan", "cobot plan show")
    plan = read_plan(args.plan)
    if args.json:
        print_json(plan.as_document())
        return 0
    errors: dict[str, tuple[str, str, str]] = {}
    if args.reference:
        for m in match_slots(plan, plan_reference(plan)):
            errors[m.child] = (m.slot.ref_id if m.slot else "-", f"{m.position_error_m * 1000:.1f}",
                               f"{m.orientation_error_deg:.1f}" + (" WRONG" if m.wrong_association else ""))
    rows = []
    for i, c in enumerate(plan.ordered_constraints(), 1):
        free = "".join("xyz"[a] for a in c.dof.free_rotation_axes())
        row = [str(i), c.child, c.parent, c.symbol or "-", " ".join(f"{v:+.3f}" for v in c.position_m),
               "rigid" if c.dof.rigid else f"turns about {free or '-'}"]
        if args.reference:
            row += list(errors.get(c.child, ("", "", "")))
        rows.append(row)
    header = ["#", "child", "parent", "symbol", "position [m]", "dof"] + (["slot", "err [mm]", "err [deg]"] if args.reference else [])
    print(f"{plan.product}: {len(plan.steps)} step{_s(len(plan.steps))}, root {plan.root}")
    print(table(rows, header))
    unconstrained = [p.name for p in plan.parts if p.name != plan.root and plan.constraint(p.name) is None]
    if unconstrained:
        print("no constraint: " + ", ".join(unconstrained))
    return 0
