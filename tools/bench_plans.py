"""Table I of the study on synthetic chair demonstrations, and the correction effort.

For several seeds, 3 synthetic chair demonstrations are generated, detected (CRF),
clustered into symbols and learned into a plan (the precedence learner and the last-demo
baseline); the plan is scored against the reference (after learning) and corrected by the
scripted corrector (after correction).  The effort is the number of edit operations (and of
values entered) for a cold start (chair from nothing), a bootstrap (chair from the learned
plan) and a transfer (bench from the corrected chair).  The study's figures are printed beside
ours as references; they are not used in any computation.

    .venv/bin/python tools/bench_plans.py [--seeds 5] [--demos 3]
"""

from __future__ import annotations

import argparse
import statistics
import sys

from knowledge.plans import (
    apply_edits,
    cold_start_edits,
    corrections,
    effort,
    load_reference,
    table_quantities,
    transfer,
)
from knowledge.plans.pipeline import learn_from_synthetic, product_parts, symbols_from_synthetic

PAPER_LEARNED = ("4.28", "25 mm", "10.2 deg", "0.29", "3.5")
PAPER_CORRECTED = ("5", "8.8 mm", "4.3 deg", "0", "5")
PAPER_CLICKS = {"cold start (chair)": "153", "bootstrap (chair)": "81", "transfer (bench)": "72"}


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--seeds", type=int, default=5)
    ap.add_argument("--demos", type=int, default=3)
    args = ap.parse_args()
    chair, bench = load_reference("chair"), load_reference("bench")
    rows: dict[str, list[tuple[float, ...]]] = {}
    efforts: dict[str, list[tuple[int, int]]] = {k: [] for k in PAPER_CLICKS}
    bench_root, bench_parts = product_parts("bench")
    for seed in range(args.seeds):
        doc = symbols_from_synthetic("chair", args.demos, seed)
        n_symbols = len(doc["symbols"])
        for learner in ("precedence", "last-demo"):
            learned = learn_from_synthetic("chair", args.demos, seed, learner, symbols_doc=doc)
            q = table_quantities(learned.plan, chair, n_symbols)
            edits = corrections(learned.plan, chair)
            fixed = apply_edits(learned.plan, edits)
            qc = table_quantities(fixed, chair, len(fixed.steps))
            rows.setdefault(f"{learner}: after learning", []).append(
                (q.symbols, q.position_error_mm, q.orientation_error_deg, q.wrong_associations, q.actions))
            rows.setdefault(f"{learner}: after correction", []).append(
                (qc.symbols, qc.position_error_mm, qc.orientation_error_deg, qc.wrong_associations, qc.actions))
            if learner == "precedence":
                efforts["bootstrap (chair)"].append(effort(edits))
                efforts["cold start (chair)"].append(effort(cold_start_edits(learned.plan, chair)))
                moved, _ = transfer(fixed, "bench", bench_root, bench_parts)
                efforts["transfer (bench)"].append(effort(corrections(moved, bench)))
        print(f"seed {seed}: {n_symbols} symbols", file=sys.stderr)
    print(f"Table I on synthetic chairs ({args.seeds} seeds x {args.demos} demonstrations; means)")
    head = f"{'':34s} {'symbols':>8s} {'pos err':>10s} {'ori err':>10s} {'wrong':>6s} {'actions':>8s}"
    print(head)
    for name, values in rows.items():
        m = [statistics.mean(v[i] for v in values) for i in range(5)]
        print(f"{name:34s} {m[0]:8.2f} {m[1]:7.1f} mm {m[2]:6.1f} deg {m[3]:6.2f} {m[4]:8.2f}")
    print(f"{'study: after learning':34s} {PAPER_LEARNED[0]:>8s} {PAPER_LEARNED[1]:>10s} {PAPER_LEARNED[2]:>10s} "
          f"{PAPER_LEARNED[3]:>6s} {PAPER_LEARNED[4]:>8s}")
    print(f"{'study: after correction':34s} {PAPER_CORRECTED[0]:>8s} {PAPER_CORRECTED[1]:>10s} {PAPER_CORRECTED[2]:>10s} "
          f"{PAPER_CORRECTED[3]:>6s} {PAPER_CORRECTED[4]:>8s}")
    print()
    print("Correction effort (medians): edit operations / values entered   [study: clicks]")
    for name, counts in efforts.items():
        ops = statistics.median(v[0] for v in counts)
        vals = statistics.median(v[1] for v in counts)
        print(f"  {name:22s} {ops:5.1f} ops / {vals:5.1f} values   [{PAPER_CLICKS[name]} clicks]")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
