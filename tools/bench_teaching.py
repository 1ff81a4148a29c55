#!/usr/bin/env python3
"""Benchmark: the effort of teaching the heater process by choosing.

A simulated teacher follows a target sequence through a real :class:`TeachingSession` (the
code path of ``cobot teach``): in each state it looks for the target's next action in the
ranked menu and picks it.  Four sessions, each with its own policy directory history:

1. ``anna`` teaches the hand-authored recipe (``recipes/heater.yaml``) with no profile at all;
2. ``bob`` teaches a sequence that shares its first two steps and then differs (the human
   inserts the ring and the tray himself), ranked with anna's profile as the prior;
3. ``anna`` teaches her sequence again, ranked by her own profile;
4. ``cora``, a third teacher, teaches anna's sequence with anna's and bob's profiles as prior.

Per step it prints the choices shown, the rank of the wanted action and the clicks; per
session the totals.

Clicks
------
The menu is read in screens of ``--screen`` items (default 6, a teach pendant's column of
buttons).  A step costs one click for the pick, plus one "next screen" click for every screen
before the one that shows the wanted action::

    clicks(step) = 1 + (rank - 1) // screen

so a wanted action in the first screen costs 1 click, and a session's clicks equal its steps
exactly when every wanted action is in the first screen.  Undo, final marks and why-not are
not used by a teacher who follows a target, so they cost nothing here.  ``scanned`` is the
rank itself: the items a teacher reads, top down, before finding the wanted one.

Executor: the symbolic one (instant, exactly the model's effects) by default; ``--sim`` uses
``skills.execution.SimExecutor`` (the simulated cell) when it is installed.

Usage: ``python tools/bench_teaching.py [--screen N] [--sim] [--seed N] [--policies DIR]``.
"""

from __future__ import annotations

import argparse
import sys
import tempfile
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from knowledge.model import Model, load_model  # noqa: E402
from knowledge.recipe import load_recipe  # noqa: E402
from trees.teaching import (  # noqa: E402
    Executor,
    SymbolicExecutor,
    TargetTeacher,
    TeachingSession,
    drive,
)

#: Items per screen of the menu (see the module docstring).
SCREEN = 6

#: The second teacher's sequence: anna's first two steps, then the human does the rest.
VARIANT_TAIL = (
    "human:pick_and_insert:ring:heater+base",
    "human:pick_and_insert:tray:heater+base+ring",
)


@dataclass(frozen=True)
class StepRow:
    step: int
    action: str
    shown: int
    rank: int
    clicks: int


@dataclass(frozen=True)
class Run:
    label: str
    teacher: str
    prior: tuple[str, ...]
    rows: tuple[StepRow, ...]
    final: bool

    @property
    def steps(self) -> int:
        return len(self.rows)

    @property
    def clicks(self) -> int:
        return sum(r.clicks for r in self.rows)

    @property
    def first(self) -> int:
        return sum(1 for r in self.rows if r.rank == 1)


def clicks_for(rank: int, screen: int) -> int:
    """One click for the pick plus one per screen scrolled past (see the module docstring)."""
    if rank < 1 or screen < 1:
        raise ValueError(f"rank and screen must be >= 1, got rank {rank}, screen {screen}")
    return 1 + (rank - 1) // screen


def teach(model: Model, teacher: str, target: Sequence[str], directory: Path, executor: Executor,
          screen: int, label: str) -> Run:
    """One session of ``teacher`` following ``target``; the per-step figures."""
    session = TeachingSession.open(model, teacher, directory, executor)
    prior = tuple(o.teacher for o in session.others)
    scripted = TargetTeacher(target)
    summary = drive(session, scripted)
    rows = tuple(
        StepRow(i, r.action.id, r.shown, r.rank, clicks_for(r.rank, screen))
        for i, r in enumerate(session.results, 1)
    )
    return Run(label, teacher, prior, rows, summary.final)


def print_run(run: Run) -> None:
    prior = ", ".join(run.prior) or "none"
    print(f"\n{run.label}: teacher {run.teacher}, prior: {prior}")
    print(f"  {'step':>4}  {'shown':>5}  {'rank':>4}  {'clicks':>6}  action")
    for r in run.rows:
        print(f"  {r.step:>4}  {r.shown:>5}  {r.rank:>4}  {r.clicks:>6}  {r.action}")
    print(f"  steps {run.steps}, clicks {run.clicks}, ranked first {run.first} of {run.steps}, "
          f"scanned {sum(r.rank for r in run.rows)}, most shown {max(r.shown for r in run.rows)}"
          + ("" if run.final else "  (final state NOT reached)"))


def make_executor(model: Model, sim: bool, seed: int) -> Executor:
    if not sim:
        return SymbolicExecutor(model)
    try:
        from skills import execution
    except ImportError as error:
        raise SystemExit(f"--sim: the simulated cell is not available ({error})") from None
    factory = getattr(execution, "SimExecutor", None)
    if factory is None:
        raise SystemExit("--sim: skills.execution has no SimExecutor yet")
    executor: Executor = factory(model, seed=seed, gui=False)
    return executor


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=(__doc__ or "").splitlines()[0])
    parser.add_argument("--screen", type=int, default=SCREEN, help=f"menu items per screen (default {SCREEN})")
    parser.add_argument("--sim", action="store_true", help="carry out the actions in the simulated cell")
    parser.add_argument("--seed", type=int, default=0, help="seed of the simulated cell")
    parser.add_argument("--policies", metavar="DIR",
                        help="write the policy files here (default: a temporary directory); must be empty")
    args = parser.parse_args(argv)
    if args.screen < 1:
        parser.error("--screen must be >= 1")

    model = load_model("heater")
    recipe = load_recipe(ROOT / "recipes" / "heater.yaml")
    first = [a.id for a in recipe.actions]
    variant = first[:2] + list(VARIANT_TAIL)
    executor = make_executor(model, args.sim, args.seed)

    with tempfile.TemporaryDirectory() as tmp:
        directory = Path(args.policies) if args.policies else Path(tmp)
        if directory.exists() and any(directory.iterdir()):
            parser.error(f"--policies {directory}: the directory must be empty")
        runs = [
            teach(model, "anna", first, directory, executor, args.screen, "1. first teacher, no profile"),
            teach(model, "bob", variant, directory, executor, args.screen,
                  "2. second teacher, sequence differs in part"),
            teach(model, "anna", first, directory, executor, args.screen,
                  "3. first teacher again, her own profile"),
            teach(model, "cora", first, directory, executor, args.screen,
                  "4. third teacher, the first teacher's sequence"),
        ]
    close = getattr(executor, "close", None)
    if callable(close):
        close()

    print(f"heater: teaching effort by choosing ({'simulated cell' if args.sim else 'symbolic execution'}; "
          f"clicks with {args.screen} items per screen)")
    for run in runs:
        print_run(run)

    print("\ntotals")
    print(f"  {'session':<48} {'steps':>5} {'clicks':>6} {'first':>5} {'most shown':>10}")
    for run in runs:
        print(f"  {run.label:<48} {run.steps:>5} {run.clicks:>6} {run.first:>5} "
              f"{max(r.shown for r in run.rows):>10}")
    print("\nreferences (the papers' figures, for comparison)")
    print("  Akkaladevi et al. 2018 (teach by choosing, the heater): up to 18 choices per step")
    print("  Mollard et al. 2015 (teach by showing, a chair): 81-153 clicks per user")
    with_prior = [r for r in runs if r.prior]
    ranked_first = sum(r.first for r in with_prior)
    steps_with_prior = sum(r.steps for r in with_prior)
    print("\nour aim")
    print(f"  clicks = steps in every session: "
          f"{'yes' if all(r.clicks == r.steps for r in runs) else 'no'} "
          f"({', '.join(f'{r.clicks}/{r.steps}' for r in runs)})")
    print(f"  wanted action ranked first once another profile exists: {ranked_first} of "
          f"{steps_with_prior} steps")
    print(f"  most choices shown in one step: {max(r.shown for run in runs for r in run.rows)}")
    return 0 if all(r.final for r in runs) else 1


if __name__ == "__main__":
    sys.exit(main())
