"""How many corrected realistic chair plans the cell assembles, with and without reordering.

For each seed: 3 realistic synthetic chair demonstrations (``realism="human"``) are detected,
clustered and learned into a plan (precedence learner), the simulated user corrects it (its
own random stream per seed, as in ``tools/bench_plans.py``), and the plan is run in the
simulated cell (seed 0) twice: in the plan's order as it is, and with the automatic reordering
(far parts first within the plan's precedences, when no turn of the seating lets the plan's
order be carried out).  A run *assembles* when the plan is complete and no part fell, was
knocked or penetrates another (``cobot run`` exit 0).  Prints one line per seed and the counts.

    .venv/bin/python tools/bench_plan_runs.py [--seeds 20] [--demos 3] [--first 0]
"""

from __future__ import annotations

import argparse
import sys
import time

import numpy as np

from knowledge.plans import load_reference
from knowledge.plans.completeness import completeness_message
from knowledge.plans.corrector import simulated_user
from knowledge.plans.pipeline import learn_from_synthetic
from skills.placement import RunResult, execute_plan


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
    args = ap.parse_args()
    chair = load_reference("chair")
    counts = {"as is": 0, "reordered": 0}
    changed = 0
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
            if reorder and result.reordered:
                changed += 1
            line.append(f"{name}: {outcome}" + (" [order changed]" if reorder and result.reordered else ""))
        print(" | ".join(line), flush=True)
    print(f"\nassembled, of {args.seeds} corrected realistic chair plans ({args.demos} demonstrations each):")
    print(f"  in the plan's order:      {counts['as is']}")
    print(f"  with automatic reordering: {counts['reordered']}  (order changed in {changed})")
    print(f"CPU {time.process_time() - start:.0f} s", file=sys.stderr)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
