"""How many corrected realistic chair plans the cell assembles, with and without reordering.

For each seed: 3 realistic synthetic chair demonstrations (``realism="human"``) are detected,
clustered and learned into a plan (precedence learner), the simulated user corrects it (its
own random stream per seed, as in ``tools/bench_plans.py``), and the plan is run in the
simulated cell (seed 0) twice: in the plan's order as it is, and with the automatic reordering
(far parts first within the plan's precedences, when no turn of the seating lets the plan's
order be carried out; then, when a step still fails, other orders tried in scratch cells, see
``skills.placement.trials``).  A run *assembles* when the plan is complete and no part fell, was
knocked or penetrates another (``cobot run`` exit 0).  Prints one line per seed and the counts.

    .venv/bin/python tools/bench_plan_runs.py [--seeds 20] [--demos 3] [--first 0] [--transfer bench stool]
"""

from __future__ import annotations

import argparse
import math
import sys
import time
from collections import Counter

import numpy as np

from knowledge.plans import load_reference
from knowledge.plans.completeness import completeness_message
from knowledge.plans.corrector import simulated_user
from knowledge.plans.pipeline import learn_from_synthetic, product_parts
from knowledge.plans.transfer import transfer
from skills.placement import RunResult, execute_plan


def _causes(result: RunResult, incomplete: str | None) -> set[str]:
    """The failure causes of a run, as the table in docs/plans.md counts them."""
    out = {"incomplete"} if incomplete else set()
    for p in result.parts:
        if p.fallen or not p.joined:
            kind = "back" if "back" in p.part else "leg"
            out.add(f"{kind} not placed" if not math.isfinite(p.position_error_mm) else f"{kind} fell")
    if result.knocked:
        out.add("knocked")
    if result.penetrating:
        out.add("penetration")
    return out


def _ways_in(result: RunResult) -> str:
    """Which way in (approach direction) and grasp each placed part used; "usual" for both usual."""
    out = []
    for p in result.parts:
        if not p.way_in:
            continue
        way = p.way_in.replace("the usual way", "usual").replace(" from the usual way", "").replace("turned ", "")
        held = [n for n in p.note.split("; ") if n.startswith("held ")]
        out.append(f"{p.part.rsplit('/', 1)[1]} {way}" + (f" ({held[0]})" if held else ""))
    return ", ".join(out) or "none placed"


def _outcome(result: RunResult, incomplete: str | None) -> str:
    why = []
    if incomplete:
        why.append("incomplete")
    why += [f"{p.part.rsplit('/', 1)[1]} fell" + (f" ({p.note[:60]})" if p.note else "") for p in result.parts if p.fallen]
    why += [f"{k['part'].rsplit('/', 1)[1]} knocked" for k in result.knocked]
    why += [f"{'+'.join(x['parts'])} penetrate" for x in result.penetrating]
    return "ok" if not why else "; ".join(why)


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--seeds", type=int, default=20)
    ap.add_argument("--demos", type=int, default=3)
    ap.add_argument("--first", type=int, default=0, help="the first seed (to split a long run in parts)")
    ap.add_argument("--transfer", nargs="*", default=[], metavar="PRODUCT",
                    help="also transfer each corrected chair to these products (bench, stool, toolbox), correct it "
                         "by the simulated user and run it with the reordering")
    args = ap.parse_args()
    chair = load_reference("chair")
    targets = {name: (load_reference(name), *product_parts(name)) for name in args.transfer}
    moved_ok: Counter[str] = Counter()
    moved_causes: dict[str, Counter[str]] = {name: Counter() for name in args.transfer}
    counts = {"as is": 0, "reordered": 0}
    causes: dict[str, Counter[str]] = {"as is": Counter(), "reordered": Counter()}
    changed = tried = 0
    start = time.process_time()
    for seed in range(args.first, args.first + args.seeds):
        learned = learn_from_synthetic("chair", args.demos, seed)
        plan = simulated_user(learned.plan, chair, np.random.default_rng(1000 + seed)).apply(learned.plan)
        incomplete = completeness_message(plan, chair)
        line = [f"seed {seed:2d}: {len(plan.steps)} steps"]
        for name, reorder in (("as is", False), ("reordered", True)):
            result = execute_plan(plan, seed=0, reference=chair, reorder=reorder) if plan.steps else RunResult("chair")
            outcome = _outcome(result, incomplete)
            counts[name] += outcome == "ok"
            causes[name].update(_causes(result, incomplete))
            trials = len(result.reordered.get("tried", [])) if result.reordered else len(result.orders_tried)
            tried += trials if reorder else 0
            if reorder and result.reordered:
                changed += 1
            line.append(f"{name}: {outcome}" + (" [order changed]" if reorder and result.reordered else "")
                        + (f" [{trials} other order(s) tried]" if reorder and trials else "")
                        + (f" [ways in: {_ways_in(result)}]" if reorder else ""))
        rng = np.random.default_rng(2000 + seed)  # the person's stream for the transfers
        for name, (ref, root, parts) in targets.items():
            moved, _ = transfer(plan, name, root, parts, target_reference=ref, source_reference=chair)
            moved = simulated_user(moved, ref, rng).apply(moved)
            missing = completeness_message(moved, ref)
            result = execute_plan(moved, seed=0, reference=ref) if moved.steps else RunResult(name)
            outcome = _outcome(result, missing)
            moved_ok[name] += outcome == "ok"
            moved_causes[name].update(_causes(result, missing))
            line.append(f"{name}: {outcome}")
        print(" | ".join(line), flush=True)
    print(f"\nassembled, of {args.seeds} corrected realistic chair plans ({args.demos} demonstrations each):")
    print(f"  in the plan's order:      {counts['as is']}")
    print(f"  with automatic reordering: {counts['reordered']}  (order changed in {changed}; "
          f"{tried} other orders tried in scratch cells)")
    for name in ("as is", "reordered"):
        print(f"  failure causes, {name} (runs with the cause): "
              + (", ".join(f"{k} {v}" for k, v in sorted(causes[name].items())) or "none"))
    for name in args.transfer:
        print(f"  transferred to the {name} and corrected, with reordering: {moved_ok[name]} of {args.seeds}; "
              "failure causes: " + (", ".join(f"{k} {v}" for k, v in sorted(moved_causes[name].items())) or "none"))
    print(f"CPU {time.process_time() - start:.0f} s", file=sys.stderr)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
