"""Plan runs beside the person against the robot alone: the same plan and seed twice.

For each plan and seed: the run with the person beside the robot under the whole-body monitor
(``cobot run PLAN``, the default) and with ``--person away`` (the robot alone).  Prints per run
the simulated cycle, the CPU time, the parts fallen or knocked and the worst part's position
error [mm]; with the person, the safety totals (violations, the largest speed ratio, the least
separation, robot motion per mode [s]); then the cycle with the person over the cycle alone.

    .venv/bin/python tools/bench_plan_person.py [--plans chair bench] [--seeds 3]
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from knowledge.plans import read_plan  # noqa: E402
from skills.placement import PlanPerson, execute_plan  # noqa: E402
from skills.safety.totals import safety_totals  # noqa: E402


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--plans", nargs="+", default=["chair", "bench"], help="plans in recipes/ (default chair bench)")
    parser.add_argument("--seeds", type=int, default=3, help="seeds 0..N-1 (default 3)")
    args = parser.parse_args(argv)
    for name in args.plans:
        plan = read_plan(ROOT / "recipes" / f"{name}.yaml")
        ratios = []
        for seed in range(args.seeds):
            cycles = {}
            for present in (False, True):
                cpu = time.process_time()
                r = execute_plan(plan, seed=seed, person=PlanPerson(seed=seed) if present else None)
                cpu = time.process_time() - cpu
                cycles[present] = r.sim_time_s
                worst = max((p.position_error_mm for p in r.parts), default=float("nan"))
                line = (f"{name} seed {seed} {'present' if present else 'away   '}: cycle {r.sim_time_s:.1f} s, "
                        f"CPU {cpu:.1f} s, fallen {len(r.fallen)}, knocked {len(r.knocked)}, worst part {worst:.1f} mm")
                t = safety_totals(r.trajectories)
                if t is not None:
                    line += (f"; violations {t['violations']}, max speed ratio {t['max_speed_ratio']:.3f}, "
                             f"min separation {t['min_separation_m']:.3f} m, "
                             + ", ".join(f"{m} {v:.1f} s" for m, v in t["time_s"].items()))
                print(line, flush=True)
            ratios.append(cycles[True] / cycles[False])
        print(f"{name}: cycle with the person / alone: " + ", ".join(f"{x:.2f}" for x in ratios), flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
