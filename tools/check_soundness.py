#!/usr/bin/env python3
"""Soundness of the proposals in the simulator: every action the engine proposes in a state
must succeed when the simulated cell carries it out from that state, and end in the state the
engine predicts.

For each state along seeded random walks of the model (each reached in a fresh cell by the
walk's actions), every proposed action is executed in a fresh cell; prints one line per action
and the totals.  Usage: ``python tools/check_soundness.py [--model heater] [--walks 2]
[--steps 3] [--seed 0]`` (minutes of wall time: each action runs in the full simulator).
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

import numpy as np  # noqa: E402

from knowledge.model import load_model  # noqa: E402
from knowledge.proposals import engine_for  # noqa: E402
from knowledge.state import ProcessState  # noqa: E402
from skills.execution import WorldExecutor  # noqa: E402
from skills.simworld import SimWorld  # noqa: E402


def replay(model, prefix: list[str], seed: int) -> tuple[SimWorld, WorldExecutor, ProcessState]:
    world = SimWorld(model, seed=seed)
    executor = WorldExecutor(world, timeout_s=300.0)
    engine = engine_for(model)
    state = world.state()
    for aid in prefix:
        outcome = executor.execute(state, engine.action(state, aid))
        if not outcome.ok:
            raise RuntimeError(f"the walk's own step {aid} failed: {outcome.message}")
        state = outcome.state
    return world, executor, state


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--model", default="heater")
    parser.add_argument("--walks", type=int, default=2)
    parser.add_argument("--steps", type=int, default=3)
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args()
    model = load_model(args.model)
    engine = engine_for(model)
    rng = np.random.default_rng(args.seed)
    prefixes: list[list[str]] = []
    for _ in range(args.walks):
        state, walk = ProcessState.initial(model), []
        for _ in range(args.steps + 1):
            if walk not in prefixes:
                prefixes.append(list(walk))
            actions = engine.propose(state).actions
            if not actions:
                break
            action = actions[int(rng.integers(len(actions)))]
            walk.append(action.id)
            state = engine.apply(state, action)
    total = failed = 0
    t0 = time.perf_counter()
    for prefix in prefixes:
        world, _, state = replay(model, prefix, args.seed)
        world.close()
        print(f"after {' -> '.join(prefix) or 'nothing'}: {len(engine.propose(state).actions)} proposals", flush=True)
        for action in engine.propose(state).actions:
            world, executor, start = replay(model, prefix, args.seed)
            outcome = executor.execute(start, action)
            expected = engine.apply(start, action)
            ok = outcome.ok and outcome.state == expected
            total += 1
            failed += not ok
            print(f"  {'ok  ' if ok else 'FAIL'} {action.id:55s} {outcome.duration_s:6.1f} s sim"
                  + ("" if ok else f"  {outcome.message or outcome.state.key}"), flush=True)
            world.close()
    print(f"{total - failed} of {total} proposed actions succeeded in the simulator as predicted "
          f"({len(prefixes)} states, {time.perf_counter() - t0:.0f} s wall)")
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
