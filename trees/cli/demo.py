"""``cobot demo [--out DIR]``: the whole loop on the embedded heater example.

1. A scripted teacher teaches the process through a teaching session, twice: first a
   collaborative variant (mount and pick-and-mount), then the hand-authored order of
   ``recipes/heater.yaml`` (which, taught last, becomes the greedy path; the first variant's
   states keep their branches).  The teacher scripts are written to the output folder.
2. The policy is compiled into a behaviour tree and dumped (text, DOT, SVG, PNG, JSON,
   BehaviorTree.CPP XML, which BehaviorTree.CPP loads).
3. The tree runs in the simulated cell (``--symbolic``: on the symbolic world) with an
   injected deviation (``--deviate``, default ``unknown-state``); the deviation goes to
   teaching (the built-in shortest-path teacher), the new step is learned into the policy and
   spliced into the running tree, and the run carries on to the final state.
4. The log, the report, the timeline and the tree as it ran are written, and the updated
   policy is compiled again (``tree-learned.*``).

Exit status 0 when the run reached the final state, 1 otherwise.
"""

from __future__ import annotations

import argparse
import time

from knowledge.errors import Diagnostic, UsageError
from knowledge.model import load_model
from knowledge.policy import PolicyStore, load_policy, policy_path
from trees import runner
from trees.cli._common import DETAIL_HELP, check_display, detail_branch, out_folder, seed
from trees.cli.run import execute, make_world
from trees.compiler import compile_policy
from trees.dumps import check_btcpp_xml, write_dumps
from trees.teaching import ScriptTeacher, SymbolicExecutor, TeachingSession, drive, load_script

TEACHER = "demo"
#: The taught variants, in teaching order: (file stem, title, action ids).
VARIANTS: tuple[tuple[str, str, tuple[str, ...]], ...] = (
    ("collaborative", "heater, collaborative variant (mount, pick and mount)", (
        "human:pick_and_hold:base",
        "robot:pick_and_hold:heater",
        "robot+human:mount:heater:base",
        "robot+human:pick_and_mount:ring:heater+base",
        "robot:place_held:heater+base+ring:fixture",
        "human:pick_and_insert:tray:heater+base+ring",
    )),
    ("by-hand", "heater, the order of recipes/heater.yaml", (
        "human:pick_and_place:base:fixture",
        "robot:pick_and_insert:heater:base",
        "robot:pick_and_hold:ring",
        "robot+human:handover_and_insert:ring:heater+base",
        "human:pick_and_insert:tray:heater+base+ring",
    )),
)


def register(sub: argparse._SubParsersAction) -> None:  # type: ignore[type-arg]
    p = sub.add_parser(
        "demo",
        help="teach, compile and run the heater example with a deviation; every artefact in --out",
        description=(
            "The whole loop on the embedded heater example: a scripted teacher teaches two "
            "variants, the policy is compiled and dumped, the tree runs in the simulated cell "
            "with an injected deviation that goes back to teaching and is recovered; policy, "
            "dumps, log, report and pictures land in the output folder."
        ),
    )
    p.add_argument("--out", metavar="DIR", default="cobot-demo", help="output folder (default ./cobot-demo)")
    p.add_argument("--seed", type=seed, default=0, help="seed of the simulated cell (default 0)")
    p.add_argument("--deviate", metavar="KIND", default="unknown-state", choices=runner.DEVIATION_KINDS,
                   help="the injected deviation (default unknown-state): " + ", ".join(runner.DEVIATION_KINDS))
    p.add_argument("--symbolic", action="store_true", help="run on the symbolic world instead of the cell")
    p.add_argument("--dispatch", choices=("concurrent", "sequential"), default="concurrent",
                   help="one lane per agent (default) or one action at a time")
    p.add_argument("--gui", action="store_true", help="show the simulated cell in a window")
    p.add_argument("--detail", metavar="BRANCH", help=DETAIL_HELP.replace("STEM", "tree"))
    p.set_defaults(func=run)


def script_text(title: str, choices: tuple[str, ...]) -> str:
    lines = ["kind: teacher-script", "version: 1", "model: heater", f"title: \"{title}\"", "choices:"]
    lines += [f"  - \"{c}\"" for c in choices]
    return "\n".join(lines) + "\n"


def run(args: argparse.Namespace) -> int:
    began = time.monotonic()  # for the summary line only; nothing in the artefacts
    out = out_folder(args.out)
    if not args.symbolic:
        check_display(args.gui)
    elif args.gui:
        raise UsageError([Diagnostic("--gui", 0, 0, "unused-option",
                                     "--gui acts on the simulated cell; --symbolic has none")])
    out.mkdir(parents=True, exist_ok=True)
    model = load_model("heater")
    policies = out / "policies"
    path = policy_path(policies, model.name, TEACHER)
    path.unlink(missing_ok=True)  # the demo starts from nothing, every time

    print(f"1/4 teaching {model.name} by choosing (teacher '{TEACHER}', scripted)", flush=True)
    for stem, title, choices in VARIANTS:
        script_path = out / f"teacher-{stem}.yaml"
        script_path.write_text(script_text(title, choices), encoding="utf-8")
        session = TeachingSession.open(model, TEACHER, policies, SymbolicExecutor(model))
        summary = drive(session, ScriptTeacher(load_script(script_path, model)))
        print(f"    {script_path.name}: {summary.steps} steps taught, final: {summary.final}")
    profile = load_policy(path)
    print(f"    policy: {path} ({len(profile.q)} states)")

    print("2/4 compiling the policy into a behaviour tree", flush=True)
    concurrent = getattr(args, "dispatch", "concurrent") == "concurrent"
    tree = compile_policy(model, profile, concurrent=concurrent)
    branches = len(tree.branches)
    detail = getattr(args, "detail", None)
    dumps = write_dumps(tree, out, "tree", png=True, detail=detail_branch(tree, detail))
    check = check_btcpp_xml(dumps["xml"])
    print(f"    {len(tree.branches)} branches, {sum(1 for _ in tree.iterate())} nodes; "
          f"BehaviorTree.CPP loads {dumps['xml'].name} ({check.nodes} nodes)")

    world, world_name = make_world(model, [args.deviate], symbolic=args.symbolic, seed=args.seed,
                                   gui=args.gui, known=sorted(profile.q))
    print(f"3/4 running the tree in the {world_name} world with deviation '{args.deviate}'", flush=True)
    store = PolicyStore(path, model.name, TEACHER)
    result = execute(tree, model, out, world=world, world_name=world_name, store=store,
                     teacher=runner.ShortestPathTeacher(), limit_s=runner.TIME_LIMIT_S,
                     header={"seed": args.seed, "deviations": [args.deviate], "input": path.name,
                             "dispatch": "concurrent" if concurrent else "sequential"},
                     detail=detail)

    print("4/4 compiling the policy as learned during the run", flush=True)
    learned = compile_policy(model, load_policy(path), concurrent=concurrent)
    write_dumps(learned, out, "tree-learned")

    report = runner.cycle_report(result)
    print()
    print(runner.report_text(report))
    for record in result.log.of("deviation"):
        noticed = f" (noticed at {record['noticed']:.2f} s)" if "noticed" in record else ""
        print(f"deviation {record['n']} at {record['t']:.2f} s{noticed}: {record['kind']}: {record['message']}")
    for record in result.log.of("resolution"):
        what = f" {record['action']} from {record['state']}" if record.get("action") else ""
        print(f"resolution {record['n']}: {record['how']}{what}")
    print(f"tree: {branches} branches before the run, {len(tree.branches)} after it (spliced), "
          f"{len(learned.branches)} compiled from the learned policy")
    print(f"artefacts in {out}/: {', '.join(sorted(p.name for p in out.iterdir() if p.is_file()))}")
    print(f"demo took {time.monotonic() - began:.0f} s")
    return result.exit_code
