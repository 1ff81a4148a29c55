#!/usr/bin/env python3
"""What fewer solver iterations cost in accuracy and gain in speed (figures, not a test):

    .venv/bin/python tools/bench_physics.py [--iterations 100 50 25]
    .venv/bin/python tools/bench_physics.py --runs [--iterations 100 50]
    .venv/bin/python tools/bench_physics.py --contacts [--safety-samples]
    .venv/bin/python tools/bench_physics.py --carry

For each pybullet solver-iteration count, the robot picks each of the heater's robot parts and
places it beside the fixture (as ``tests/skills/test_cell.py`` does); printed per setting: grasps
held, the worst finger-gap error, placement error and tracking errors (joint and TCP), and the
simulated seconds per CPU second. With ``--runs``: every shipped recipe (``cobot run
recipes/NAME.yaml --seed 0``) and ``cobot demo --seed 0`` per setting, with the run's result,
cycle time, actions, the perceived states (joins) in order, trajectories, the smallest
separation, peak ratios, the worst tracking errors and the CPU time inside ``stepSimulation``.
With ``--contacts``: where the physics' CPU goes in ``cobot run recipes/heater.yaml --seed 0``
(whole-body safety with ``--safety-samples``): every control period's 4 steps timed (this
thread's CPU) with the contact points pybullet reports after them, the step's cost grouped by
how many there are and by whether the robot holds a part, against the same cell stepped idle.
With ``--carry``: why a step costs more while the robot holds a part. The robot picks the
heater's first robot part and holds it at rest; from that saved state, 125 control periods are
stepped per variant of the physics (solver iterations, the solver's residual threshold, the
finger-part collisions, the fixed carrying constraint), each timed (this thread's CPU), with the
contact points after them and how far the part moved in the gripper. Measurement only: the
cell's settings are restored after each variant.
"""

from __future__ import annotations

import argparse
import contextlib
import hashlib
import io
import json
import sys
import tempfile
import time
from collections.abc import Generator
from pathlib import Path
from typing import Any

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

import skills.cell.cell as cell_module  # noqa: E402
from knowledge.model import load_model  # noqa: E402
from skills.cell import Cell  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
RUNS = ("heater", "chair", "bench", "demo")


def measure(iterations: int) -> dict[str, float]:
    with Cell(load_model("heater"), np.random.default_rng(0)) as cell:
        cell.p.setPhysicsEngineParameter(numSolverIterations=iterations, deterministicOverlappingPairs=1)
        fixture = np.array(cell.location_position("fixture"))
        parts = [p for p in cell.part_ids if cell.robot_may_grasp(p)]
        held = gap = place = track = track_tool = 0.0
        t0, sim0 = time.process_time(), cell.sim_time_s
        for i, part in enumerate(parts):
            target = fixture + np.array([0.0, -0.25 + 0.25 * i, 0.0])
            result = cell.pick_and_place(part, target)
            held += float(result.ok)
            if result.grasp is not None:
                gap = max(gap, abs(result.grasp.gap_m - cell.part_types[part].size[0]))
            place = max(place, float(np.linalg.norm(cell.part_position(part) - target)))
            for rep in result.reports:
                track = max(track, rep.max_tracking_error_rad)
                track_tool = max(track_tool, rep.max_tool_tracking_error_m)
        cpu = time.process_time() - t0
        return {"parts": len(parts), "held": held, "gap": gap, "place": place, "track": track,
                "track_tool": track_tool, "speed": (cell.sim_time_s - sim0) / cpu}


def run_once(name: str, iterations: int) -> dict[str, Any]:
    """One shipped recipe (or the demo) at ``iterations``: its outcome and the physics' CPU."""
    from trees.cli import main as cobot

    setting = cell_module.SOLVER_ITERATIONS
    cell_module.SOLVER_ITERATIONS = iterations
    reports: list[Any] = []
    step_cpu = [0.0]
    orig_execute, orig_init = Cell.execute_steps, Cell.__init__

    def execute_steps(self: Cell, traj: Any) -> Generator[None, None, Any]:  # noqa: ANN401
        rep = yield from orig_execute(self, traj)
        reports.append(rep)
        return rep

    def init(self: Cell, *args: Any, **kwargs: Any) -> None:  # noqa: ANN401
        orig_init(self, *args, **kwargs)
        raw = self.p.stepSimulation

        def step() -> None:
            t = time.process_time()
            raw()
            step_cpu[0] += time.process_time() - t

        self.p.stepSimulation = step

    Cell.execute_steps, Cell.__init__ = execute_steps, init  # type: ignore[method-assign]
    try:
        with tempfile.TemporaryDirectory() as out:
            argv = (["demo", "--seed", "0", "--out", out] if name == "demo"
                    else ["run", str(ROOT / "recipes" / f"{name}.yaml"), "--seed", "0", "--out", out])
            t0 = time.process_time()
            with contextlib.redirect_stdout(io.StringIO()):
                status = cobot(argv)
            cpu = time.process_time() - t0
            report_file = Path(out) / "report.json"
            report = json.loads(report_file.read_text()) if report_file.exists() else None
            records = [json.loads(line) for line in (Path(out) / "run.jsonl").read_text().splitlines()]
    finally:
        Cell.execute_steps, Cell.__init__ = orig_execute, orig_init  # type: ignore[method-assign]
        cell_module.SOLVER_ITERATIONS = setting
    common = {
        "status": status, "cpu": cpu, "step_cpu": step_cpu[0],
        "track": max((r.max_tracking_error_rad for r in reports), default=0.0),
        "track_tool": max((r.max_tool_tracking_error_m for r in reports), default=0.0),
    }
    if report is None:  # a plan (the robot assembles the product): per-part records
        parts = [r for r in records if r.get("record") == "part"]
        (summary,) = [r for r in records if r.get("record") == "summary"]
        return {**common, "plan": True, "parts": len(parts), "joined": sum(bool(r["joined"]) for r in parts),
                "fallen": len(summary["fallen"]), "sim": summary["sim_time_s"],
                "trajectories": summary["trajectories"],
                "position": max(r["position_error_mm"] for r in parts),
                "angle": max(r["orientation_error_deg"] for r in parts)}
    states = [r["state"] for r in records if r.get("event") == "perceived"]
    return {
        **common, "plan": False, "result": report["status"], "cycle": report["cycle_s"], "actions": report["actions"],
        "failed": report["failed_actions"], "trajectories": report["trajectories"],
        "states": hashlib.sha256("\n".join(states).encode()).hexdigest()[:8], "n_states": len(states),
        "separation": report["min_separation"], "peak_v": report["peak_velocity_ratio"],
        "peak_a": report["peak_acceleration_ratio"],
    }


def runs(iterations: list[int]) -> None:
    results = {(name, n): run_once(name, n) for name in RUNS for n in iterations}
    print("| run | solver iterations | result | cycle | actions (failed) | perceived states (hash) "
          "| trajectories | min separation | peak velocity / acceleration ratio "
          "| worst tracking error (joint / TCP) | CPU (in stepSimulation) |")
    print("|" + " --- |" * 11)
    for (name, n), m in results.items():
        if m["plan"]:
            continue
        sep = "-" if m["separation"] is None else f"{m['separation'] * 1000:.2f} mm"
        print(f"| {name} | {n} | {m['result']} (exit {m['status']}) | {m['cycle']:.2f} s "
              f"| {m['actions']} ({m['failed']}) | {m['n_states']} ({m['states']}) | {m['trajectories']} | {sep} "
              f"| {m['peak_v']:.4f} / {m['peak_a']:.4f} | {m['track'] * 1000:.2f} mrad / {m['track_tool'] * 1000:.2f} mm "
              f"| {m['cpu']:.1f} s ({m['step_cpu']:.1f} s) |")
    print()
    print("| plan | solver iterations | exit | parts joined | fallen | worst placement (position / angle) "
          "| trajectories | sim time | worst tracking error (joint / TCP) | CPU (in stepSimulation) |")
    print("|" + " --- |" * 10)
    for (name, n), m in results.items():
        if not m["plan"]:
            continue
        print(f"| {name} | {n} | {m['status']} | {m['joined']} / {m['parts']} | {m['fallen']} "
              f"| {m['position']:.2f} mm / {m['angle']:.2f} deg | {m['trajectories']} | {m['sim']:.2f} s "
              f"| {m['track'] * 1000:.2f} mrad / {m['track_tool'] * 1000:.2f} mm | {m['cpu']:.1f} s ({m['step_cpu']:.1f} s) |")


def contacts(whole_body: bool) -> None:
    """The physics' cost per step of the heater run by contact points (see the module doc)."""
    from trees.cli import main as cobot

    clock = time.thread_time  # this thread's CPU: other processes' load does not count
    rows: list[tuple[float, int, bool]] = []
    orig = Cell._control_period

    def control_period(self: Cell) -> None:
        for actor in self.actors:
            actor.step(self.sim_time_s, cell_module.CONTROL_PERIOD_S)
        t = clock()
        self._physics_period()
        rows.append(((clock() - t) / cell_module.SUBSTEPS, len(self.p.getContactPoints()), self.held_part is not None))
        self.sim_time_s += cell_module.CONTROL_PERIOD_S

    Cell._control_period = control_period  # type: ignore[method-assign]
    try:
        with tempfile.TemporaryDirectory() as out, contextlib.redirect_stdout(io.StringIO()):
            extra = ["--safety-samples", str(Path(out) / "safety.jsonl")] if whole_body else []
            status = cobot(["run", str(ROOT / "recipes" / "heater.yaml"), "--seed", "0", "--out", out, *extra])
    finally:
        Cell._control_period = orig  # type: ignore[method-assign]
    with Cell(load_model("heater"), np.random.default_rng(0)) as cell:
        t = clock()
        for _ in range(2000):
            cell.p.stepSimulation()
        idle = (clock() - t) / 2000
    cost = np.array([r[0] for r in rows])
    count = np.array([r[1] for r in rows])
    held = np.array([r[2] for r in rows])
    print(f"heater run{' (whole-body safety)' if whole_body else ''}, exit {status}: {len(rows)} control periods, "
          f"a step {cost.mean() * 1e6:.0f} us on average (median {np.median(cost) * 1e6:.0f}); the cell idle: "
          f"{idle * 1e6:.0f} us a step")
    print("| contact points | robot holds a part | periods | us a step (mean) | share of the physics |")
    print("| --- | --- | --- | --- | --- |")
    for lo, hi in ((0, 10), (10, 20), (20, 30), (30, 1000)):
        for h in (False, True):
            sel = (count >= lo) & (count < hi) & (held == h)
            if sel.any():
                print(f"| {lo}-{min(hi, 999) - 1} | {'yes' if h else 'no'} | {int(sel.sum())} "
                      f"| {cost[sel].mean() * 1e6:.0f} | {cost[sel].sum() / cost.sum():.0%} |")


def carry(periods: int = 125) -> None:
    """The step's cost while the robot holds a part at rest, per physics variant (module doc)."""
    clock = time.thread_time
    with Cell(load_model("heater"), np.random.default_rng(0)) as cell:
        p = cell.p
        part = next(q for q in cell.part_ids if cell.robot_may_grasp(q))
        picked = cell.drive(cell.pick_steps(part))
        held = cell._held
        if not picked.ok or held is None:
            raise SystemExit(f"the robot did not pick {part}: {picked.reason}")
        body = cell.part_ids[part]

        def in_gripper() -> np.ndarray:
            tcp = p.getLinkState(cell.robot_id, cell.tcp_link)
            inv_pos, inv_orn = p.invertTransform(tcp[4], tcp[5])
            return np.array(p.multiplyTransforms(inv_pos, inv_orn, *p.getBasePositionAndOrientation(body))[0])

        def fingers(on: bool) -> None:
            for j in cell.finger_joints:
                p.setCollisionFilterPair(cell.robot_id, body, j, -1, int(on))

        saved = p.saveState()
        variants: list[tuple[str, Any, Any]] = [
            (f"as run ({cell_module.SOLVER_ITERATIONS} iterations: the fixed constraint and both fingers pressing)",
             None, None)]
        variants += [(f"{n} solver iterations", lambda n=n: p.setPhysicsEngineParameter(numSolverIterations=n),
                      lambda: p.setPhysicsEngineParameter(numSolverIterations=cell_module.SOLVER_ITERATIONS))
                     for n in (50, 25, 10)]
        variants += [(f"solver residual threshold {thr:g} (pybullet's 1e-7)",
                      lambda thr=thr: p.setPhysicsEngineParameter(solverResidualThreshold=thr),
                      lambda: p.setPhysicsEngineParameter(solverResidualThreshold=1e-7))
                     for thr in (1e-5, 1e-3)]
        variants += [("finger-part collisions off", lambda: fingers(False), lambda: fingers(True)),
                      ("no fixed constraint (the fingers' friction holds the part)",
                       lambda: p.removeConstraint(held[1]), None)]
        print(f"the robot holds the {part} at rest; {periods} control periods ({cell_module.SUBSTEPS} steps each) "
              "per variant:")
        print("| variant | us a step (mean) | median | contact points | the part moved in the gripper |")
        print("| --- | --- | --- | --- | --- |")
        for label, setup, undo in variants:
            p.restoreState(saved)
            if setup is not None:
                setup()
            start = in_gripper()
            costs = []
            for _ in cell.hold_steps(periods * cell_module.CONTROL_PERIOD_S):
                for actor in cell.actors:
                    actor.step(cell.sim_time_s, cell_module.CONTROL_PERIOD_S)
                t = clock()
                for _ in range(cell_module.SUBSTEPS):
                    p.stepSimulation()
                costs.append((clock() - t) / cell_module.SUBSTEPS)
            moved = float(np.linalg.norm(in_gripper() - start))
            print(f"| {label} | {np.mean(costs) * 1e6:.0f} | {np.median(costs) * 1e6:.0f} "
                  f"| {len(p.getContactPoints())} | {moved * 1e3:.3f} mm |")
            if undo is not None:
                undo()


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--iterations", type=int, nargs="+", default=None,
                    help="solver iterations to compare (default 100 50 25; with --runs 100 50)")
    ap.add_argument("--runs", action="store_true", help="every shipped recipe and the demo, per setting")
    ap.add_argument("--contacts", action="store_true",
                    help="the heater run's physics cost per step by contact points (and held parts)")
    ap.add_argument("--safety-samples", action="store_true", help="with --contacts: under whole-body safety")
    ap.add_argument("--carry", action="store_true",
                    help="a step's cost while the robot holds a part at rest, per physics variant")
    args = ap.parse_args()
    if args.carry:
        carry()
        return
    if args.contacts:
        contacts(args.safety_samples)
        return
    if args.runs:
        runs(args.iterations or [100, 50])
        return
    args.iterations = args.iterations or [100, 50, 25]
    print("| solver iterations | picks and places ok | worst gap error | worst placement error "
          "| worst tracking error | worst TCP tracking error | sim / CPU time |")
    print("|" + " --- |" * 7)
    for n in args.iterations:
        m = measure(n)
        print(f"| {n} | {m['held']:.0f} / {m['parts']:.0f} | {m['gap'] * 1000:.2f} mm | {m['place'] * 1000:.2f} mm "
              f"| {m['track'] * 1000:.2f} mrad | {m['track_tool'] * 1000:.2f} mm | {m['speed']:.1f} x |")


if __name__ == "__main__":
    main()
