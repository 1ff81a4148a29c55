#!/usr/bin/env python3
"""Benchmark: the cycle time against its lower bound, sequential against concurrent dispatch.

For the hand-authored heater recipe (``recipes/heater.yaml``) and the demo's policy (the two
variants that ``cobot demo`` teaches, the by-hand one last, so it is the greedy path), each
run in the simulated cell (headless, the simulated person present, safety on, no injected
deviation) over ``--seeds`` seeds, once with one action at a time (``sequential``, the tree of
before) and once with one lane per agent (``concurrent``), it prints per run: the cycle, the
lower bound (``trees.runner.bound``: the longest chain of dependent steps, robot motions at
their time-optimal durations under the speed scales safety allowed, human steps as modelled),
their ratio, the bound of before (robot motions at their planned durations, whatever safety
allowed: ``planned``) and the cycle's ratio to it, the share of the
cycle with both agents at work, the smallest separation and whether the run ended final; then
the means per input and mode, and concurrent / sequential in the same run.

Usage: ``python tools/bench_cycle.py [--seeds N] [--only recipe|policy] [--dispatch D] [--symbolic]
[--forecast on|off|both]`` (the cell runs whole-body safety; each run also prints the
control periods the online scaler slowed, the moves planned at a forecast cap and the violations;
``--forecast both`` runs each twice, planned at the cell's limit, ``:off``, and at the forecast, ``:on``)
(``--symbolic``: the symbolic world, one second per step, a few seconds in all).
"""

from __future__ import annotations

import argparse
import statistics
import sys
import tempfile
import time
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from knowledge.learning import Profile  # noqa: E402
from knowledge.model import load_model  # noqa: E402
from knowledge.policy import PolicyStore  # noqa: E402
from knowledge.proposals import engine_for  # noqa: E402
from knowledge.recipe import load_recipe  # noqa: E402
from trees.cli.demo import VARIANTS  # noqa: E402
from trees.compiler import compile_policy, compile_recipe  # noqa: E402
from trees.runner import RunLog, cycle_report, run  # noqa: E402
from trees.runner.bound import lower_bound  # noqa: E402


def demo_profile(directory: Path) -> Profile:
    model = load_model("heater")
    engine = engine_for(model)
    store = PolicyStore.open(directory, "heater", "demo")
    for _, _, ids in VARIANTS:
        for before, aid, after in engine.transitions(ids):
            store.teach(before.key, aid, after.key, final=after.is_final(model))
    return store.load()


def one_run(kind: str, concurrent: bool, seed: int, symbolic: bool, profile: Profile,
            forecast: bool = True) -> dict[str, Any]:
    recipe = load_recipe(ROOT / "recipes" / "heater.yaml")
    model = recipe.model
    tree = (compile_recipe(recipe, concurrent=concurrent) if kind == "recipe"
            else compile_policy(model, profile, concurrent=concurrent))
    if symbolic:
        from skills.world import SymbolicWorld

        world: Any = SymbolicWorld(model)
    else:
        from skills.simworld import SimWorld

        samples: list[float] = []

        def sink(record: dict[str, Any]) -> None:
            if record.get("record") == "sample":
                samples.append(float(record["scale"]))

        world = SimWorld(model, seed=seed, safety_samples=sink)
        if not forecast:
            world.cell.speed_forecast = None  # planned at the cell's limit, slowed online only
    try:
        result = run(tree, world, RunLog())
    finally:
        close = getattr(world, "close", None)
        if callable(close):
            close()
    report = cycle_report(result)
    # The bound of before: robot motions at their planned durations, whatever safety allowed.
    planned = [{k: v for k, v in t.items() if k != "allowed_duration_s"} for t in result.log.of("trajectory")]
    report["planned_bound_s"] = lower_bound(result.jobs, planned, result.start_s, result.end_s,
                                            result.status == "final").bound_s
    if not symbolic:
        report["slowed"] = sum(1 for s in samples if s < 1.0 - 1e-9)
        report["samples"] = len(samples)
        report["violations"] = sum((t.get("safety") or {}).get("violations", 0)
                                   for t in result.log.of("trajectory"))
        report["capped"] = sum(1 for t in result.log.of("trajectory") if t.get("tool_speed_cap") is not None)
    return report


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", type=int, default=5)
    parser.add_argument("--only", choices=("recipe", "policy"))
    parser.add_argument("--symbolic", action="store_true")
    parser.add_argument("--dispatch", choices=("sequential", "concurrent"), help="only this dispatch")
    parser.add_argument("--forecast", choices=("on", "off", "both"), default="on",
                        help="plan moves at the forecast allowed speed (both: each run twice)")
    args = parser.parse_args(argv)
    kinds = [args.only] if args.only else ["recipe", "policy"]
    modes = [args.dispatch] if args.dispatch else ["sequential", "concurrent"]
    if not args.symbolic and args.forecast != "on":
        modes = [f"{m}{tag}" for m in modes for tag in ((":off", ":on") if args.forecast == "both" else (":off",))]
    with tempfile.TemporaryDirectory() as tmp:
        profile = demo_profile(Path(tmp))
    rows: dict[tuple[str, str], list[dict[str, Any]]] = {}
    print(f"{'input':7} {'dispatch':10} {'seed':>4} {'cycle s':>8} {'bound s':>8} {'ratio':>6} "
          f"{'planned':>8} {'ratio':>6} {'both %':>7} {'min sep m':>9} {'end':>6} {'wall s':>6}")
    for kind in kinds:
        for mode in modes:
            for seed in range(args.seeds):
                t0 = time.perf_counter()
                r = one_run(kind, mode.startswith("concurrent"), seed, args.symbolic, profile,
                            not mode.endswith(":off"))
                wall = time.perf_counter() - t0
                rows.setdefault((kind, mode), []).append(r)
                both = 100 * r["both_s"] / r["cycle_s"] if r["cycle_s"] else 0.0
                sep = r["min_separation"]
                print(f"{kind:7} {mode:10} {seed:4d} {r['cycle_s']:8.2f} {r['lower_bound_s']:8.2f} "
                      f"{r['cycle_to_bound'] or 0:6.2f} {r['planned_bound_s']:8.2f} "
                      f"{r['cycle_s'] / r['planned_bound_s'] if r['planned_bound_s'] else 0:6.2f} {both:7.1f} "
                      f"{sep if sep is not None else float('nan'):9.3f} {r['status']:>6} {wall:6.1f}"
                      + (f"  slowed {r['slowed']}/{r['samples']} capped {r['capped']} violations {r['violations']}"
                         if "slowed" in r else ""), flush=True)
    print()
    print(f"{'input':7} {'dispatch':10} {'cycle s':>8} {'bound s':>8} {'ratio':>6} {'planned':>8} {'ratio':>6} "
          f"{'both %':>7} {'final':>6}")
    for kind in kinds:
        means = {}
        for mode in modes:
            rs = rows[(kind, mode)]
            cycle = statistics.mean(r["cycle_s"] for r in rs)
            bound = statistics.mean(r["lower_bound_s"] for r in rs)
            ratio = statistics.mean(r["cycle_to_bound"] or 0 for r in rs)
            planned = statistics.mean(r["planned_bound_s"] for r in rs)
            planned_ratio = statistics.mean(r["cycle_s"] / r["planned_bound_s"] for r in rs if r["planned_bound_s"])
            both = statistics.mean(100 * r["both_s"] / r["cycle_s"] for r in rs if r["cycle_s"])
            final = sum(r["status"] == "final" for r in rs)
            means[mode] = cycle
            extra = ""
            if all("slowed" in r for r in rs):
                extra = (f"  slowed {statistics.mean(r['slowed'] for r in rs):.0f} of "
                         f"{statistics.mean(r['samples'] for r in rs):.0f}, "
                         f"violations {sum(r['violations'] for r in rs)}")
            print(f"{kind:7} {mode:10} {cycle:8.2f} {bound:8.2f} {ratio:6.2f} {planned:8.2f} {planned_ratio:6.2f} "
                  f"{both:7.1f} {final:3d}/{len(rs)}{extra}")
        for tag in ("", ":off", ":on"):
            if f"concurrent{tag}" in means and f"sequential{tag}" in means:
                print(f"{kind:7} concurrent / sequential cycle{tag}: "
                      f"{means[f'concurrent{tag}'] / means[f'sequential{tag}']:.3f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
