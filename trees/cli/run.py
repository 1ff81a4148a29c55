"""``cobot run POLICY_OR_RECIPE``: run a policy's tree (or a recipe's) in the simulated cell,
or symbolically, with injected deviations; log, report and timeline in ``--out``.

Exit status: 0 the final state was reached, 1 it was not (an unrecoverable failure, the
sim-time limit), 2 bad input.  A policy is compiled with :func:`trees.compiler.compile_policy`
and learns from deviations: the taught steps are saved to a copy of the policy in the output
folder (the input file is never changed, so a run can be repeated).
"""

from __future__ import annotations

import argparse
import dataclasses
import shutil
import sys
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import py_trees

from knowledge.errors import Diagnostic, UsageError, did_you_mean
from knowledge.model import Model
from knowledge.policy import PolicyStore, load_policy
from knowledge.recipe import load_recipe
from knowledge.yamlio import load_file
from skills.safety.totals import safety_totals, unsafe_message
from skills.world import World
from trees import runner
from trees.cli._common import (
    DETAIL_HELP,
    check_display,
    detail_branch,
    get_model,
    input_file,
    out_folder,
    positive_float,
    seed,
)
from trees.compiler import ACTION_LIMIT_S, compile_policy, compile_recipe
from trees.dumps import BranchChoiceError, check_detail, write_dumps


def register(sub: argparse._SubParsersAction) -> None:  # type: ignore[type-arg]
    p = sub.add_parser(
        "run",
        help="run a policy or recipe in the simulated cell",
        description=(
            "Run a taught policy (compiled into a behaviour tree) or a recipe in the simulated "
            "UR10 cell beside the simulated human (or symbolically with --symbolic), with "
            "optional injected deviations. A deviation goes to teaching (--teacher, or the "
            "terminal); the taught step is learned and spliced into the running tree. Writes "
            "run.jsonl, report.txt, report.json, timeline.png and the tree's dumps to --out."
        ),
    )
    p.add_argument("file", metavar="POLICY_OR_RECIPE", help="a policy file (kind: policy) or a recipe (kind: recipe)")
    p.add_argument("--model", metavar="MODEL", help="the model of a policy (default: its process's embedded model)")
    p.add_argument("--seed", type=seed, default=0, help="seed of the simulated cell (default 0)")
    p.add_argument("--gui", action="store_true", help="show the simulated cell in a window")
    p.add_argument("--real-human", action="store_true",
                   help="a person does the human steps and confirms each one (Enter: done, f: failed); "
                        "the simulated human then repeats it in the simulated cell")
    p.add_argument("--symbolic", action="store_true",
                   help="run on the symbolic world (steps take effect at once, 1 s each)")
    p.add_argument("--deviate", metavar="KIND", action="append", default=[], choices=runner.DEVIATION_KINDS,
                   help="inject a deviation (repeatable): " + ", ".join(runner.DEVIATION_KINDS))
    p.add_argument("--teacher", metavar="SCRIPT",
                   help=f"who teaches at a deviation: a teacher script, or '{runner.SHORTEST_PATH}' "
                        "(built in); default: the terminal if there is one, else nobody")
    p.add_argument("--out", metavar="DIR", default="cobot-run", help="output folder (default ./cobot-run)")
    p.add_argument("--limit", type=positive_float, default=runner.TIME_LIMIT_S, metavar="S",
                   help=f"sim-time limit of the run [s] (default {runner.TIME_LIMIT_S:g})")
    p.add_argument("--dispatch", choices=("concurrent", "sequential"), default="concurrent",
                   help="one lane per agent, independent steps at the same time (default), or one action at a time")
    p.add_argument("--patience", type=positive_float, default=ACTION_LIMIT_S, metavar="S",
                   help=f"sim-time limit of one action before it counts as failed [s] (default {ACTION_LIMIT_S:g})")
    p.add_argument("--detail", metavar="BRANCH", help=DETAIL_HELP)
    p.add_argument("--safety-samples", metavar="FILE",
                   help="write one JSONL audit record per control period of robot motion (the cell's "
                        "whole-body safety monitor: distances, allowed speeds, modes)")
    p.add_argument("--person", choices=("present", "away"), default="present",
                   help="a plan (kind: plan) only: the person stands across the table and reaches towards "
                        "the assembly, every move under the whole-body safety monitor (present, the default, "
                        "as in recipe and policy runs, whose person does the human steps), or the robot "
                        "works alone with no one for the monitor to see (away)")
    p.set_defaults(func=run)


def file_kind(path: str) -> str:
    """The top-level ``kind:`` of a YAML file (UsageError when there is none)."""
    root, diagnostics, display = load_file(path)
    if root is None:
        raise UsageError(diagnostics)
    kind = root.get("kind") if root.kind == "map" else None
    if kind is None or kind.kind != "scalar" or str(kind.raw) not in ("policy", "recipe", "plan"):
        found = f"'{kind.raw}'" if kind is not None and kind.kind == "scalar" else "no kind"
        raise UsageError([Diagnostic(display, kind.mark.line if kind else 0, kind.mark.column if kind else 0,
                                     "wrong-kind", f"{found}: cobot run takes a policy (kind: policy) "
                                     "or a recipe (kind: recipe)", "kind")])
    return str(kind.raw)


def _plan_options(args: argparse.Namespace) -> None:
    """A plan is validated by execution in the simulated cell with its seed, output folder and
    (optionally) window; refuse the options that would do nothing there."""
    given = [option for option, used in (("--symbolic", args.symbolic), ("--deviate", bool(args.deviate)),
                                         ("--model", bool(args.model)),
                                         ("--real-human", args.real_human))
             if used]
    if given:
        raise UsageError([Diagnostic(given[0], 0, 0, "unused-option",
                                     f"{', '.join(given)}: a plan (kind: plan) is checked by execution in the "
                                     "simulated cell, with --seed, --out, --gui, --person and --safety-samples only")])
    if getattr(args, "safety_samples", None) and getattr(args, "person", "present") == "away":
        raise UsageError([Diagnostic("--safety-samples", 0, 0, "unused-option",
                                     "--safety-samples: with --person away there is no one for the whole-body "
                                     "monitor to see and no audit record to write")])


def _open_samples(args: argparse.Namespace, sink: Callable[[Path], Any]) -> Any:
    """The ``--safety-samples`` sink opened for writing (None without the option)."""
    if not getattr(args, "safety_samples", None):
        return None
    try:
        return sink(Path(args.safety_samples))
    except OSError as error:
        raise UsageError([Diagnostic("--safety-samples", 0, 0, "bad-value",
                                     f"{args.safety_samples}: cannot write: {error.strerror or error}")]) from None


def make_world(model: Model, deviations: Sequence[str], *, symbolic: bool, seed: int, gui: bool,
               known: Sequence[str] = (), patience_s: float = ACTION_LIMIT_S,
               real_human: bool = False, safety_samples: Any = None) -> tuple[World, str]:
    """The world to run in and its name: the simulated cell, or the symbolic world when asked
    (or when the simulator cannot be loaded, with a note)."""
    if not symbolic:
        try:
            from skills.quiet import native_quiet

            with native_quiet():
                from skills.simworld import SimWorld
        except ImportError as error:
            print(f"note: the simulated cell is not available ({error}); running symbolically",
                  file=sys.stderr)
        else:
            confirm = None
            if real_human:
                from skills.simworld import CONTROL_PERIOD_S, TerminalConfirm

                confirm = TerminalConfirm(sys.stdin, sys.stdout, wait_s=CONTROL_PERIOD_S)  # sim time keeps pace
            with native_quiet():
                world = SimWorld(model, seed=seed, gui=gui, deviations=tuple(deviations), confirm=confirm,
                                 safety_samples=safety_samples)
            return world, "simulated"  # type: ignore[return-value]
    return runner.DeviatingWorld(model, deviations, known=known, idle_s=patience_s + 10.0), "symbolic"


def execute(tree: py_trees.behaviour.Behaviour, model: Model, out: Path, *, world: World, world_name: str,
            store: PolicyStore | None, teacher: Any, limit_s: float, header: dict[str, Any],
            quiet: bool = False, detail: str | None = None,
            on_tick: runner.TickObserver | None = None) -> runner.RunResult:
    """Run ``tree`` and write the log, the report, the timeline and the tree after the run
    (``tree-run.*``, with its pictures as PNG too unless ``quiet``; ``detail``: the branch of
    the detail view, checked against the tree before the run; ``on_tick``: see
    :data:`trees.runner.TickObserver`)."""
    progress = None if quiet else (lambda line: print(line, flush=True))
    log = runner.RunLog(out / "run.jsonl", progress=progress)
    try:
        result = runner.run(tree, world, log, teacher=teacher, store=store, time_limit_s=limit_s,
                            header={"world": world_name, **header}, on_tick=on_tick)
    finally:
        close = getattr(world, "close", None)
        if callable(close):
            close()
    # a run that broke a safety limit on its way did not succeed, whatever state it reached
    # (the same rule as plan runs: the whole-body monitor's totals, docs/safety.md)
    unsafe = unsafe_message(safety_totals(result.log.of("trajectory")))
    if unsafe and result.exit_code == 0:
        result = dataclasses.replace(result, exit_code=1, message=f"{result.message}; {unsafe}")
    runner.write_report(result, out)
    records = result.log.records
    try:
        chosen = check_detail(tree, detail, records)
    except BranchChoiceError as error:  # its action was replaced by teaching during the run
        print(f"note: --detail: {str(error).splitlines()[0]}; the detail view shows the default branch",
              file=sys.stderr)
        chosen = check_detail(tree, None, records)
    write_dumps(tree, out, "tree-run", with_status=True, run=records, detail=chosen, png=not quiet)
    return result


@dataclass
class Episode:
    """One episode of ``cobot run``: its exit status, the run's result (None for a plan, which
    has no tree) and the policy store that learned the taught steps (None for a recipe)."""

    exit_code: int
    result: runner.RunResult | None = None
    store: PolicyStore | None = None


#: ``adjust(world, world_name)``: changes the world before the run and returns the fields it
#: adds to the log's first record (a sweep's per-episode variation); None adds nothing.
WorldAdjust = Callable[[World, str], dict[str, Any] | None]


def run_episode(args: argparse.Namespace, *, quiet: bool = False,
                adjust: WorldAdjust | None = None, teacher: Any = None,
                on_tick: runner.TickObserver | None = None) -> Episode:
    """The episode of ``cobot run`` with the parsed arguments ``args``: everything but the
    closing printout (also the episode that ``cobot sweep`` runs, see ``docs/sweeps.md``);
    ``teacher`` (a :class:`trees.teaching.Teacher`) replaces ``--teacher`` (the studio's teacher
    on the page); ``on_tick`` watches the run tick by tick (the studio's live view, see
    :data:`trees.runner.TickObserver`)."""
    out = out_folder(args.out)
    if not args.symbolic:
        check_display(args.gui)
    elif args.gui or args.real_human:
        option = "--gui" if args.gui else "--real-human"
        raise UsageError([Diagnostic(option, 0, 0, "unused-option",
                                     f"{option} acts on the simulated cell; --symbolic has none")])
    input_file(args.file, "cobot run takes a policy or a recipe file")
    if args.teacher and args.teacher != runner.SHORTEST_PATH and not Path(args.teacher).exists():
        hint = did_you_mean(args.teacher, [runner.SHORTEST_PATH])
        raise UsageError([Diagnostic("--teacher", 0, 0, "file-not-found",
                                     f"'{args.teacher}' is neither a teacher script nor '{runner.SHORTEST_PATH}'"
                                     + hint)])
    kind = file_kind(args.file)
    if kind == "plan":
        _plan_options(args)
    elif getattr(args, "person", "present") != "present":
        raise UsageError([Diagnostic("--person", 0, 0, "unused-option",
                                     "--person away: the person of a recipe or policy run does its human steps; "
                                     "--person is for plans (kind: plan)")])
    out.mkdir(parents=True, exist_ok=True)
    if kind == "plan":  # a learned assembly plan: validation by execution in the simulated cell
        from skills.quiet import native_quiet

        with native_quiet():  # pybullet's build-time banner
            from skills.placement import run_plan_file
            from skills.placement.records import AuditFile

        audit = _open_samples(args, AuditFile)
        try:
            return Episode(run_plan_file(args.file, seed=args.seed, out_dir=out, gui=args.gui,
                                         person=getattr(args, "person", "present") == "present",
                                         safety_samples=audit))
        finally:
            if audit is not None:
                audit.close()
    store = None
    known: list[str] = []
    tree: py_trees.behaviour.Behaviour
    if kind == "policy":
        profile = load_policy(args.file)
        model = get_model(args.model or profile.process)
        copy = out / Path(args.file).name
        if Path(args.file).resolve() != copy.resolve():
            shutil.copyfile(args.file, copy)
        store = PolicyStore(copy, profile.process, profile.teacher)
        profile = store.load()
        tree = compile_policy(model, profile, action_limit_s=args.patience,
                              concurrent=args.dispatch == "concurrent")
        known = sorted(profile.q)
        detail_branch(tree, getattr(args, "detail", None))
    else:
        if args.model:
            raise UsageError([Diagnostic("--model", 0, 0, "bad-value", "a recipe names its own model")])
        if args.teacher:
            raise UsageError([Diagnostic("--teacher", 0, 0, "unused-option",
                                         "a recipe is not taught: nobody teaches at its deviations; --teacher "
                                         "needs a policy (kind: policy), e.g. the one `cobot demo` writes")])
        recipe = load_recipe(args.file)
        model = recipe.model
        tree = compile_recipe(recipe, concurrent=args.dispatch == "concurrent")
        detail_branch(tree, getattr(args, "detail", None))
    if teacher is None:
        teacher = runner.make_teacher(args.teacher, model, sys.stdin, sys.stdout)
    from skills.simworld.audit import JsonlSink

    samples = _open_samples(args, JsonlSink)
    try:
        world, name = make_world(model, args.deviate, symbolic=args.symbolic, seed=args.seed, gui=args.gui,
                                 known=known, patience_s=args.patience, real_human=args.real_human,
                                 safety_samples=samples)
        header = {"seed": args.seed, "deviations": sorted(args.deviate), "input": Path(args.file).name,
                  "dispatch": args.dispatch}
        if adjust is not None:
            header.update(adjust(world, name) or {})
        result = execute(tree, model, out, world=world, world_name=name, store=store, teacher=teacher,
                         limit_s=args.limit, header=header, quiet=quiet, detail=getattr(args, "detail", None),
                         on_tick=on_tick)
    finally:
        if samples is not None:
            samples.close()
    return Episode(result.exit_code, result, store)


def parse_args(argv: Sequence[str]) -> argparse.Namespace:
    """``argv`` (``["run", FILE, ...]``) parsed by ``cobot run``'s own parser, with its defaults
    for every option not given: how other front ends (the studio, sweeps) call the episode, so
    that an option added here reaches them too."""
    parser = argparse.ArgumentParser(prog="cobot")
    register(parser.add_subparsers(dest="command"))
    return parser.parse_args(list(argv))


def run(args: argparse.Namespace, teacher: Any = None, on_tick: runner.TickObserver | None = None) -> int:
    """``cobot run``; ``teacher`` replaces ``--teacher``, ``on_tick`` watches the run (see
    :func:`run_episode`)."""
    episode = run_episode(args, teacher=teacher, on_tick=on_tick)
    result, store, out = episode.result, episode.store, Path(args.out)
    if result is None:
        return episode.exit_code
    print()
    print(runner.report_text(runner.cycle_report(result), result.log.records))
    if store is not None and result.taught:
        print(f"learned {result.taught} step(s): saved to {store.path}")
    print(f"written to {out}/: run.jsonl, report.txt, report.json, timeline.png, tree-run.*")
    return result.exit_code
