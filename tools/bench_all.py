#!/usr/bin/env python3
"""Every speed measure of the project in one table, each against a reference measured in the
same run (a figure, never a timed test):

    .venv/bin/python tools/bench_all.py [--quick]

Columns: the measure, the reference, their ratio, the goal. CPU time (``time.process_time``),
medians of repeats. ``--quick`` skips the heater runs (about 40 s of CPU); ``--motion`` prints only
rows 3 to 5 (and the worst capped moves).

1. heater run: simulated time per CPU second, against raw pybullet stepping the same cell, under
   the cell's whole-body safety, and with its audit file written too (``--safety-samples``); and the CPU
   of its physics alone (inside ``stepSimulation``), the most the run could reach with
   everything else free;
2. the compiled heater policy tree's tick per node, against a plain py_trees tree of the same shape;
3. the capped point-to-point move's duration against max(joint time-optimal, toppra optimum
   with the tool cap on the same straight joint path), median and 95th percentile;
4. one ruckig plan in the project (probe + verification) against ruckig's own ``calculate()``;
5. TCP kinematics per sample: the vectorised chain against pinocchio;
6. start-up CPU time of ``cobot validate`` and ``cobot --help`` (goal 0.3 s).
"""

from __future__ import annotations

import argparse
import contextlib
import io
import json
import resource
import subprocess
import sys
import tempfile
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np
import py_trees
import ruckig

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from knowledge.model import load_model  # noqa: E402
from knowledge.policy import load_policy  # noqa: E402
from skills.cell import SIM_RATE_HZ, Cell  # noqa: E402
from skills.motion import (  # noqa: E402
    HOME_Q,
    PLAN_LIMIT_FRACTION,
    plan_path,
    plan_point_to_point,
    time_optimal_duration,
)
from skills.motion.point_to_point import ruckig_input  # noqa: E402
from skills.world import SymbolicWorld  # noqa: E402
from trees.compiler import compile_policy  # noqa: E402

Row = tuple[str, str, str, str, str]


def cpu_median(fn: Callable[[], object], repeats: int, inner: int = 1) -> float:
    """Median CPU seconds of ``inner`` calls of ``fn``, over ``repeats``, per call."""
    times = []
    for _ in range(repeats):
        t0 = time.process_time()
        for _ in range(inner):
            fn()
        times.append((time.process_time() - t0) / inner)
    return float(np.median(times))


# ----------------------------------------------------------------------------- 1. heater run
def raw_stepping_speed(cell: Cell, steps: int = 4000) -> float:
    """Simulated seconds per CPU second of bare ``stepSimulation`` in the cell."""
    t0 = time.process_time()
    for _ in range(steps):
        cell.p.stepSimulation()
    return steps / SIM_RATE_HZ / (time.process_time() - t0)


def heater_run_speed(whole_body: bool = False) -> tuple[float, float, float]:
    """(simulated s per CPU s, simulated s, CPU s inside ``stepSimulation``) of ``cobot run
    recipes/heater.yaml --seed 0`` (with ``--safety-samples FILE``, the monitor's audit record
    of every control period written too, when ``whole_body``)."""
    from pybullet_utils.bullet_client import BulletClient

    from trees.cli import main

    lookup = BulletClient.__getattr__
    physics = [0.0]

    def timed_lookup(client: BulletClient, name: str) -> Any:  # noqa: ANN401
        attribute = lookup(client, name)
        if name != "stepSimulation":
            return attribute

        def timed_step(*args: object, **kwargs: object) -> object:
            t = time.process_time()
            out = attribute(*args, **kwargs)
            physics[0] += time.process_time() - t
            return out

        return timed_step

    with tempfile.TemporaryDirectory() as out:
        buf = io.StringIO()
        extra = ["--safety-samples", str(Path(out) / "safety.jsonl")] if whole_body else []
        BulletClient.__getattr__ = timed_lookup  # type: ignore[method-assign]  # the cell's calls
        try:
            t0 = time.process_time()
            with contextlib.redirect_stdout(buf):
                status = main(["run", str(ROOT / "recipes/heater.yaml"), "--seed", "0", "--out", out, *extra])
            cpu = time.process_time() - t0
        finally:
            BulletClient.__getattr__ = lookup  # type: ignore[method-assign]
        if status != 0:
            raise SystemExit(f"the heater run failed (status {status})")
        last = (Path(out) / "run.jsonl").read_text().splitlines()[-1]
        sim = float(json.loads(last)["t"])
    return sim / cpu, sim, physics[0]


# ----------------------------------------------------------------------------- 2. tree tick
class _Fixed(py_trees.behaviour.Behaviour):
    def __init__(self, name: str, status: py_trees.common.Status) -> None:
        super().__init__(name)
        self._status = status

    def update(self) -> py_trees.common.Status:
        return self._status


def _mirror(node: py_trees.behaviour.Behaviour) -> py_trees.behaviour.Behaviour:
    """A plain py_trees tree of ``node``'s shape whose leaves return what ``node``'s did."""
    if isinstance(node, py_trees.composites.Sequence):
        return py_trees.composites.Sequence(node.name, node.memory, [_mirror(c) for c in node.children])
    if isinstance(node, py_trees.composites.Selector):
        return py_trees.composites.Selector(node.name, node.memory, [_mirror(c) for c in node.children])
    if isinstance(node, py_trees.composites.Parallel):
        return py_trees.composites.Parallel(node.name, node.policy, [_mirror(c) for c in node.children])
    if isinstance(node, py_trees.decorators.Decorator):
        return py_trees.decorators.PassThrough(node.name, _mirror(node.decorated))
    status = node.status if node.status != py_trees.common.Status.INVALID else py_trees.common.Status.SUCCESS
    return _Fixed(node.name, status)


def tick_cost() -> tuple[float, float, int, int]:
    """(project, plain py_trees) CPU seconds per ticked node of the heater's compiled policy
    tree (taught by following the heater recipe), in a symbolic world whose first step keeps running."""
    from trees.cli import main

    model = load_model("heater")
    with tempfile.TemporaryDirectory() as policies, contextlib.redirect_stdout(io.StringIO()):
        main(["teach", "heater", "--user", "bench", "--policies", policies, "--no-sim",
              "--target", str(ROOT / "recipes/heater.yaml")])
        tree = compile_policy(model, load_policy(Path(policies) / "heater.bench.policy.yaml"))
    world = SymbolicWorld(model)
    for node in tree.iterate():
        node.setup(world=world)
    for _ in range(3):  # the first step starts; its job runs until the world steps
        nodes = len(list(tree.tick()))
    plain = _mirror(tree)
    for _ in range(3):
        plain_nodes = len(list(plain.tick()))
    # The compiled tree's own dispatch may visit fewer nodes than the plain copy: each is
    # divided by the nodes it ticked.
    ours = cpu_median(lambda: list(tree.tick()), 7, 300) / nodes
    ref = cpu_median(lambda: list(plain.tick()), 7, 300) / plain_nodes
    return ours, ref, nodes, plain_nodes


# ----------------------------------------------------------------------------- 3.-5. motion
def random_moves(cell: Cell, n: int, rng: np.random.Generator) -> list[tuple[np.ndarray, np.ndarray]]:
    """Pick-to-place style moves: TCP points over the table, tool down, 0.3-0.9 m apart."""
    moves = []
    q_home = np.array(HOME_Q)
    while len(moves) < n:
        a = np.array([rng.uniform(0.3, 0.9), rng.uniform(-0.6, 0.6), rng.uniform(0.1, 0.4)])
        b = np.array([rng.uniform(0.3, 0.9), rng.uniform(-0.6, 0.6), rng.uniform(0.1, 0.4)])
        if not 0.3 <= np.linalg.norm(a - b) <= 0.9:
            continue
        qa = cell.ik_world(cell.tcp_target(a), q_home)
        qb = cell.ik_world(cell.tcp_target(b), qa)
        moves.append((qa, qb))
    return moves


def move_durations(cell: Cell, moves: list[tuple[np.ndarray, np.ndarray]]) -> list[float]:
    """Duration of each capped ruckig move over its lower bound."""
    ratios = []
    for qa, qb in moves:
        traj = plan_point_to_point(qa, qb, cell.limits, cell.kin)
        joint_opt = time_optimal_duration(qa, qb, cell.limits)
        try:  # toppra on the same straight joint path with the tool cap, at the full limits
            path_opt = plan_path([qa, qb], cell.limits.scaled(1.0 / PLAN_LIMIT_FRACTION * 0.999999), cell.kin).duration_s
        except Exception:  # noqa: BLE001 - a bound we cannot compute is left out, not guessed
            path_opt = 0.0
        ratios.append(traj.duration_s / max(joint_opt, path_opt))
    return ratios


def ruckig_costs(cell: Cell, moves: list[tuple[np.ndarray, np.ndarray]]) -> tuple[float, float]:
    """(project plan, raw calculate) CPU seconds per plan, medians over the moves."""
    plan = cell.limits.scaled(PLAN_LIMIT_FRACTION)
    ours, raw = [], []
    for qa, qb in moves:
        ours.append(cpu_median(lambda qa=qa, qb=qb: plan_point_to_point(qa, qb, cell.limits, cell.kin), 3))
        otg = ruckig.Ruckig(6)
        inp = ruckig_input(qa, qb, plan)
        out = ruckig.Trajectory(6)
        raw.append(cpu_median(lambda otg=otg, inp=inp, out=out: otg.calculate(inp, out), 3, 200))
    return float(np.median(ours)), float(np.median(raw))


def kinematics_costs(cell: Cell, rng: np.random.Generator) -> tuple[float, float]:
    """(vectorised chain on one sample, pinocchio on one sample) CPU seconds."""
    q = rng.uniform(-2, 2, 6)
    dq = rng.uniform(-1, 1, 6)
    kin = cell.kin
    chain = cpu_median(lambda: kin.tcp_velocities(q[None], dq[None]), 5, 300)
    pin = cpu_median(lambda: kin.tcp_velocity(q, dq), 5, 300)
    return chain, pin


# ----------------------------------------------------------------------------- 6. start-up
def startup_cpu(*argv: str, repeats: int = 5) -> float:
    """Median CPU seconds (user + system) of ``python -m trees.cli ARGV`` in a child."""
    times = []
    for _ in range(repeats):
        before = resource.getrusage(resource.RUSAGE_CHILDREN)
        subprocess.run([sys.executable, "-m", "trees.cli", *argv], cwd=ROOT, capture_output=True, check=False)
        after = resource.getrusage(resource.RUSAGE_CHILDREN)
        times.append(after.ru_utime - before.ru_utime + after.ru_stime - before.ru_stime)
    return float(np.median(times))


def python_startup_cpu(repeats: int = 5) -> float:
    times = []
    for _ in range(repeats):
        before = resource.getrusage(resource.RUSAGE_CHILDREN)
        subprocess.run([sys.executable, "-c", "import numpy"], capture_output=True, check=False)
        after = resource.getrusage(resource.RUSAGE_CHILDREN)
        times.append(after.ru_utime - before.ru_utime + after.ru_stime - before.ru_stime)
    return float(np.median(times))


# ----------------------------------------------------------------------------- table
def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="skip the heater run")
    ap.add_argument("--moves", type=int, default=40, help="random capped moves (default 40)")
    ap.add_argument("--motion", action="store_true",
                    help="only the motion rows (capped moves, one ruckig plan, TCP kinematics), and the worst moves")
    args = ap.parse_args()
    rng = np.random.default_rng(0)
    rows: list[Row] = []
    with Cell(load_model("heater"), rng) as cell:
        raw = raw_stepping_speed(cell)
        moves = random_moves(cell, args.moves, rng)
        ratios = move_durations(cell, moves)
        plan_s, calc_s = ruckig_costs(cell, moves[:10])
        chain_s, pin_s = kinematics_costs(cell, rng)
    if args.motion:
        print("worst capped moves (index: duration / lower bound): "
              + ", ".join(f"{int(i)}: {ratios[i]:.4f}" for i in np.argsort(ratios)[::-1][:5]))
    elif not args.quick:
        for label, whole_body in (("", False), (", audit file written (--safety-samples)", True)):
            speed, sim, physics = heater_run_speed(whole_body)
            rows.append((f"heater run{label} ({sim:.1f} s simulated), sim / CPU time", f"{speed:.1f} x real time",
                         f"raw stepping at {SIM_RATE_HZ} Hz: {raw:.1f} x", f"{raw / speed:.1f} x slower",
                         ">= 15 x real time, <= 3 x raw"))
            rows.append((f"heater run{label}: its physics alone (CPU in stepSimulation)",
                         f"{sim / physics:.1f} x real time ({physics * speed / sim:.0%} of the run)",
                         f"raw stepping at {SIM_RATE_HZ} Hz: {raw:.1f} x", f"{raw * physics / sim:.1f} x slower",
                         "-"))
    else:
        rows.append(("raw pybullet stepping of the cell", "-", f"{raw:.1f} x real time at {SIM_RATE_HZ} Hz", "-", "-"))
    if not args.motion:
        ours, ref, nodes, plain_nodes = tick_cost()
        rows.append((f"compiled heater policy tree, per ticked node ({nodes} a tick)", f"{ours * 1e6:.1f} us",
                     f"plain py_trees, same shape ({plain_nodes} a tick): {ref * 1e6:.1f} us", f"{ours / ref:.2f} x",
                     "<= 1.3 x"))
    rows.append((f"capped point-to-point duration / lower bound ({len(ratios)} moves)",
                 f"median {np.median(ratios):.3f}, p95 {np.percentile(ratios, 95):.3f}",
                 "max(joint time-optimal, toppra with the tool cap, same path)", "-",
                 "<= 1.03 median, <= 1.10 p95"))
    rows.append(("one ruckig plan in the project (probe + verification)", f"{plan_s * 1e3:.2f} ms",
                 f"raw calculate(): {calc_s * 1e6:.1f} us", f"{plan_s / calc_s:.0f} x", "<= 50 x"))
    rows.append(("TCP velocity of one sample (executor, per period)", f"pinocchio {pin_s * 1e6:.1f} us",
                 f"vectorised chain: {chain_s * 1e6:.1f} us", f"{chain_s / pin_s:.0f} x faster", "-"))
    base = python_startup_cpu() if not args.motion else 0.0
    for argv in (("validate", "recipes/heater.yaml"), ("--help",)) if not args.motion else ():
        cpu = startup_cpu(*argv)
        rows.append((f"cobot {' '.join(argv)} start-up (CPU)", f"{cpu:.2f} s",
                     f"python -c 'import numpy': {base:.2f} s", f"{cpu / base:.1f} x", "<= 0.3 s"))
    header = ("measure", "now", "reference in the same run", "ratio", "goal")
    print("| " + " | ".join(header) + " |")
    print("|" + " --- |" * len(header))
    for row in rows:
        print("| " + " | ".join(row) + " |")


if __name__ == "__main__":
    main()
