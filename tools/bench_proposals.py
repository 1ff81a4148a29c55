#!/usr/bin/env python3
"""Benchmark: proposals per second on the heater model and on generated chain models.

Prints, for each model, the number of object types, agents, feasible actions in the initial
state and along a random walk, the time per proposal (median of repeated runs) and the
proposals per second, then how the cost grows with size (ratio to the 10-part model measured
in the same run).  Usage: ``python tools/bench_proposals.py [--repeat N]``.
"""

from __future__ import annotations

import argparse
import statistics
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

import numpy as np  # noqa: E402

from knowledge.generated import chain_model  # noqa: E402
from knowledge.model import Model, load_model  # noqa: E402
from knowledge.proposals import engine_for  # noqa: E402
from knowledge.state import ProcessState  # noqa: E402


def walk_states(model: Model, steps: int, seed: int) -> list[ProcessState]:
    engine = engine_for(model)
    rng = np.random.default_rng(seed)
    state = ProcessState.initial(model)
    out = [state]
    for _ in range(steps):
        actions = engine.propose(state).actions
        if not actions:
            break
        state = engine.apply(state, actions[int(rng.integers(len(actions)))])
        out.append(state)
    return out


def measure(model: Model, repeat: int) -> dict[str, float]:
    t0 = time.perf_counter()
    engine = engine_for(model)
    build = time.perf_counter() - t0
    states = walk_states(model, 20, seed=1)
    samples = []
    for _ in range(repeat):
        t = time.perf_counter()
        for s in states:
            engine.propose(s)
        samples.append((time.perf_counter() - t) / len(states))
    per = statistics.median(samples)
    feasible = statistics.mean(len(engine.propose(s).actions) for s in states)
    return {"objects": len(model.objects), "agents": len(model.agents), "build_s": build,
            "feasible": feasible, "ms": per * 1e3, "per_s": 1.0 / per}


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=7, help="repetitions per model (median taken)")
    args = parser.parse_args()
    models = [("heater", load_model("heater"))]
    for n in (10, 30, 100):
        for agents in (2, 3):
            models.append((f"chain {n} parts, {agents} agents", chain_model(n, agents, seed=0)))
    print(f"{'model':<28} {'objects':>7} {'agents':>6} {'feasible':>8} {'build [s]':>9} "
          f"{'ms/proposal':>11} {'proposals/s':>11} {'x 10-part':>9}")
    base: dict[int, float] = {}
    for name, model in models:
        r = measure(model, args.repeat)
        key = int(r["agents"])
        if name.startswith("chain 10 "):
            base[key] = r["ms"]
        ratio = f"{r['ms'] / base[key]:.1f}" if key in base and name.startswith("chain") else "-"
        print(f"{name:<28} {int(r['objects']):>7} {key:>6} {r['feasible']:>8.1f} {r['build_s']:>9.3f} "
              f"{r['ms']:>11.3f} {r['per_s']:>11.0f} {ratio:>9}", flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
