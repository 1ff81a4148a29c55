#!/usr/bin/env python3
"""Whole-body safety in the simulated cell, measured over seeded episodes of the heater recipe.

Each episode runs the heater recipe (``recipes/heater.yaml``) in the cell with its whole-body
monitor (the cell's safety), from its own seed; every other episode the person also reaches, at a random moment,
into the robot's path (a point between the robot's tool and the fixture) for a random dwell, and
every third one a deviation of the cell is injected (``human-idle``).  Printed: control-period
samples, violations (must be 0), faults, contacts and the worst contact force ratio, the robot's
time in each mode, and the cycle time with the person present against the same episode with the
person away (no one for the monitor to see), with their ratio.

    .venv/bin/python tools/bench_safety.py                 # 200 episodes (hours on 2 cores)
    .venv/bin/python tools/bench_safety.py --episodes 4    # a quick look (progress and CPU per episode)
    .venv/bin/python tools/bench_safety.py --jobs 2        # 200 episodes, two at a time
    .venv/bin/python tools/bench_safety.py --distances     # cost of the whole-body distances
    .venv/bin/python tools/bench_safety.py --actions       # seed 0: each action's time and modes
    .venv/bin/python tools/bench_safety.py --braking       # the executor's stops against the braking model

``--distances`` runs the heater recipe once (seed 0) and, at every control period, times the
cell's capsule distances (:class:`skills.simworld.proximity.CellProximity`) against the pybullet
query they replace, on the same state: the person's capsules as pybullet bodies moved to the
body's pose, ``getClosestPoints`` from the robot and the carried part to each, and the clamping
queries against the table and the parts; it prints both costs per period, their ratio, and how
much nearer the enclosing capsules are than the robot's own geometry (the price of the bound).
"""

from __future__ import annotations

import argparse
import sys
import time
from concurrent.futures import ProcessPoolExecutor
from contextlib import nullcontext
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from collections.abc import Callable, Sequence  # noqa: E402
from typing import Any  # noqa: E402

from knowledge.proposals import engine_for  # noqa: E402
from knowledge.recipe import load_recipe  # noqa: E402
from skills.cell import Cell  # noqa: E402
from skills.cell.gripper import GRIPPER  # noqa: E402
from skills.execution import WorldExecutor  # noqa: E402
from skills.human.collision import HumanCollisionBodies  # noqa: E402
from skills.safety.monitor import MODES  # noqa: E402
from skills.safety.proximity import Proximity, RegionProximity  # noqa: E402
from skills.simworld import SimWorld  # noqa: E402
from skills.simworld.proximity import (  # noqa: E402
    CLAMP_CHECK_RANGE_M,
    CLAMP_GAP_M,
    LOOKAHEAD_M,
    QUERY_DISTANCE_M,
)


def episode(seed: int, present: bool, reach: bool, deviate: bool,
            per_action: list[tuple[str, float, dict[str, float]]] | None = None) -> dict:
    recipe = load_recipe(ROOT / "recipes" / "heater.yaml")
    engine = engine_for(recipe.model)
    rng = np.random.default_rng(10_000 + seed)
    reach_at = float(rng.uniform(5.0, 25.0)) if reach else None
    dwell = float(rng.uniform(0.5, 2.0))
    deviations = ["human-idle"] if deviate else []
    with SimWorld(recipe.model, seed=seed, deviations=deviations) as world:
        if not present:  # the same cell and layout with no one for the monitor to see
            world.cell.monitors.remove(world.monitor)
        if reach_at is not None:
            cell = world.cell
            reached = [False]

            class Reacher:
                def step(self, t: float, dt: float) -> None:
                    if not reached[0] and t >= reach_at and not world.human.held:
                        reached[0] = True
                        tool = cell.robot_state().tool_position
                        fixture = np.array(cell.location_position("fixture")) + np.array([0.0, 0.0, 0.15])
                        world.human.reach_into(0.5 * (tool + fixture), dwell=dwell)

            cell.actors.insert(0, Reacher())
        executor = WorldExecutor(world, timeout_s=200.0)
        state = world.state()
        ok = True
        for action in recipe.actions:
            t0, n0 = world.sim_time_s, len(world.reports)
            outcome = executor.execute(state, engine.action(state, action.id))
            if per_action is not None:
                modes = dict.fromkeys(MODES, 0.0)
                for r in world.reports[n0:]:
                    for m in MODES:
                        modes[m] += (r.safety or {}).get("time_s", {}).get(m, 0.0)
                per_action.append((action.id, world.sim_time_s - t0, modes))
            if not outcome.ok:
                ok = False
                break
            state = outcome.state
        safety = [r.safety for r in world.reports if r.safety is not None]
        return {"ok": ok and world.state().is_final(recipe.model), "cycle_s": world.sim_time_s, "safety": safety}


class PybulletProximity:
    """The whole-body distances as the cell measured them before the capsules (kept here as the
    benchmark's baseline): ``getClosestPoints`` from the robot and the carried part to each of the
    person's capsules as pybullet bodies, and to the table and the parts for clamping.

    ``carried()`` gives the bodies the robot carries now (the gripped part and the parts
    joined to it); ``held_by_human()`` those the person holds.
    """

    def __init__(self, cell: Cell, bodies: HumanCollisionBodies,
                 carried: Callable[[], Sequence[str]], held_by_human: Callable[[], Sequence[str]]) -> None:
        self.cell = cell
        self.bodies = bodies
        self.carried = carried
        self.held_by_human = held_by_human
        p = cell.p
        self._link_names = {-1: p.getBodyInfo(cell.robot_id)[0].decode()}
        for j in range(p.getNumJoints(cell.robot_id)):
            self._link_names[j] = p.getJointInfo(cell.robot_id, j)[12].decode()
        self._axes_local = [np.array(p.getJointInfo(cell.robot_id, j)[13], dtype=float) for j in cell.arm_joints]

    # ------------------------------------------------------------------ kinematics
    def _joint_frames(self) -> tuple[np.ndarray, np.ndarray]:
        """World origins (6, 3) and axes (6, 3) of the arm joints at the measured positions."""
        p = self.cell.p
        states = p.getLinkStates(self.cell.robot_id, self.cell.arm_joints, computeForwardKinematics=True)
        origins = np.array([s[4] for s in states])
        axes = np.array([np.array(p.getMatrixFromQuaternion(s[5])).reshape(3, 3) @ a
                         for s, a in zip(states, self._axes_local, strict=True)])
        return origins, axes

    def _chain(self, link: int) -> int:
        """How many arm joints move robot link ``link`` (all 6 for the gripper and a carried part)."""
        return sum(1 for j in self.cell.arm_joints if j <= link) if link >= 0 else 0

    @staticmethod
    def _levers(points: np.ndarray, chains: np.ndarray, origins: np.ndarray,
                axes: np.ndarray) -> np.ndarray:
        """``a_j x (p_i - o_j)`` (m, 6, 3) for points (m, 3), zero for the joints that do not
        move point ``i`` (only the first ``chains[i]`` do)."""
        arms = points[:, None, :] - origins[None, :, :]
        ax = np.broadcast_to(axes[None, :, :], arms.shape)
        cr = np.stack([ax[..., 1] * arms[..., 2] - ax[..., 2] * arms[..., 1],
                       ax[..., 2] * arms[..., 0] - ax[..., 0] * arms[..., 2],
                       ax[..., 0] * arms[..., 1] - ax[..., 1] * arms[..., 0]], axis=-1)
        mask = np.arange(origins.shape[0])[None, :] < chains[:, None]
        return np.asarray(cr * mask[..., None])

    # ------------------------------------------------------------------ measure
    def __call__(self, t: float, state: Any) -> Proximity:
        cell, p = self.cell, self.cell.p
        dq = np.asarray(state.dq, float)
        # (the largest |dq/dtau| per joint over the look-ahead, as this bound was computed)
        planned = np.abs(np.asarray(getattr(state, "planned_dq", np.zeros((1, 6))), float).reshape(-1, 6)).max(axis=0)
        origins, axes = self._joint_frames()
        carried = list(self.carried())
        held = set(self.held_by_human())
        payload = GRIPPER.palm_mass + 2 * GRIPPER.finger_mass + sum(
            float(cell.part_types[c].mass) for c in carried)
        robot_sources: list[tuple[int, str | None]] = [(cell.robot_id, None)]
        robot_sources += [(cell.part_ids[c], c) for c in carried]
        fixed = [cell.table_id] + [cell.part_ids[n] for n in sorted(cell.part_ids)
                                   if n not in held and n not in carried]
        regions = []
        for name in sorted(self.bodies.ids):
            body = self.bodies.ids[name]
            part = self.bodies.parts[name]
            candidates = []
            for src, carried_name in robot_sources:
                for c in p.getClosestPoints(src, body, QUERY_DISTANCE_M):
                    link = 6 if carried_name is not None else int(c[3])
                    label = f"part:{carried_name}" if carried_name is not None else self._link_names[int(c[3])]
                    candidates.append((float(c[8]), label, np.array(c[5]), np.array(c[6]),
                                       np.array(c[7]), self._chain(link if carried_name is None else 99)))
            mid = 0.5 * (np.asarray(part.a) + np.asarray(part.b))
            if not candidates:
                regions.append(RegionProximity(name, part.region, QUERY_DISTANCE_M, "", mid, mid,
                                               0.0, 0.0, 0.0, 0.0, False))
                continue
            candidates.sort(key=lambda c: (c[0], c[1]))
            d, label, pa, pb, normal_on_b, _ = candidates[0]
            near = [c for c in candidates if c[0] <= d + LOOKAHEAD_M]
            pts = np.array([c[2] for c in near])
            chains = np.array([c[5] for c in near])
            levers = self._levers(pts, chains, origins, axes)
            # Speed bounds at scale 1: each joint at its largest planned speed, signs unknown.
            bounds = np.linalg.norm(levers, axis=2) @ np.abs(planned)
            v_nom = float(bounds[0])
            v_meas = (levers[0] * dq[:, None]).sum(axis=0)
            scaling = float(bounds.max())
            # contactNormalOnB points from the human (B) towards the robot (A); the robot's own
            # speed into the body (a person moving into a robot is not a force the robot exerts).
            approach = float(v_meas @ -np.asarray(normal_on_b))
            clamped = False
            if d < CLAMP_CHECK_RANGE_M:
                clamped = any(p.getClosestPoints(f, body, CLAMP_GAP_M) for f in fixed)
            regions.append(RegionProximity(name, part.region, d, label, pa, pb, v_nom, scaling,
                                           float(np.linalg.norm(v_meas)), approach, clamped))
        tcp = np.array(p.getLinkState(cell.robot_id, cell.tcp_link, computeForwardKinematics=True)[4])
        tool_nom = float(np.linalg.norm(self._levers(tcp[None, :], np.array([6]), origins, axes)[0], axis=1)
                          @ np.abs(planned))
        return Proximity(float(t), tuple(regions), payload, tool_nom, float(state.tool_speed))



def distances() -> int:
    """The cost of the whole-body distances per control period (see the module doc)."""
    recipe = load_recipe(ROOT / "recipes" / "heater.yaml")
    engine = engine_for(recipe.model)
    clock = time.thread_time  # this thread's CPU time: other processes' load does not count
    with SimWorld(recipe.model, seed=0) as world:
        prox = world.proximity
        assert prox is not None and world.monitor is not None
        bodies = HumanCollisionBodies(world.cell.client, world.human)
        world.human.observers.remove(bodies.sync)  # synced below, inside the timed query
        old = PybulletProximity(world.cell, bodies, world._carried_bodies,
                                lambda: sorted(world.human.held.values()))
        new_s, old_s, gaps = [], [], []

        def timed(t: float, state: Any) -> Proximity:
            t0 = clock()
            r = prox(t, state)
            t1 = clock()
            bodies.sync(world.human)
            ref = old(t, state)
            t2 = clock()
            new_s.append(t1 - t0)
            old_s.append(t2 - t1)
            real = {g.part: g.distance for g in ref.regions}
            gaps.extend(real[g.part] - g.distance for g in r.regions if real[g.part] < QUERY_DISTANCE_M)
            return r

        world.monitor.measure = timed  # type: ignore[union-attr]
        executor = WorldExecutor(world, timeout_s=200.0)
        state = world.state()
        for action in recipe.actions:
            state = executor.execute(state, engine.action(state, action.id)).state
        ok = world.state().is_final(recipe.model)
    new_ms, old_ms = 1e3 * float(np.mean(new_s)), 1e3 * float(np.mean(old_s))
    g = np.array(gaps)
    print(f"heater recipe, seed 0, person present: {len(new_s)} control periods measured; final: {ok}")
    print(f"capsule distances: {new_ms:.3f} ms CPU per period (median {1e3 * float(np.median(new_s)):.3f})")
    print(f"pybullet getClosestPoints (before): {old_ms:.3f} ms CPU per period "
          f"(median {1e3 * float(np.median(old_s)):.3f})")
    print(f"ratio before / now: {old_ms / new_ms:.1f}")
    print(f"capsule distance below the robot's own geometry: min {g.min() * 1e3:.1f} mm, median "
          f"{float(np.median(g)) * 1e3:.1f} mm, max {g.max() * 1e3:.1f} mm over {len(g)} body-part samples "
          f"(>= 0: conservative)")
    return 0 if ok and g.min() >= -1e-4 else 1


def actions() -> int:
    """Seed 0 (no reach, no deviation), person present and away: each action's time and the
    robot's motion time per mode in it."""
    present: list[tuple[str, float, dict[str, float]]] = []
    away: list[tuple[str, float, dict[str, float]]] = []
    a = episode(0, True, False, False, present)
    b = episode(0, False, False, False, away)
    print(f"{'action':50s} {'present':>8s} {'away':>6s}  robot motion per mode [s]")
    for (aid, tp, modes), (_, ta, _) in zip(present, away, strict=True):
        shown = ", ".join(f"{m} {v:.2f}" for m, v in modes.items() if v > 0) or "-"
        print(f"{aid:50s} {tp:8.2f} {ta:6.2f}  {shown}")
    print(f"{'cycle':50s} {a['cycle_s']:8.2f} {b['cycle_s']:6.2f}  ratio {a['cycle_s'] / b['cycle_s']:.2f}")
    return 0 if a["ok"] and b["ok"] else 1


def braking() -> int:
    """Protective stops on 12 planned UR10 moves (seeded random goals from the home pose),
    commanded at 10 to 80 % of each from scale 1, 0.5 and 0.25 and run by the executor's time
    scaler as the cell runs it under whole-body safety: the trajectory time run until the scale
    is 0 against the monitor's braking model ``sigma0 L + sigma0^2 / (2 r)`` with the rate ``r``
    the executor gives at the stop command (:meth:`TimeScaler.braking_rate`, what the monitor
    takes each period), and, for comparison, with the constant 4 /s of the time scale alone."""
    from skills.safety.braking import model_s, protective_stops
    from skills.safety.monitor import WholeBodyMonitor
    from skills.safety.pfl import load_limits

    ssm = WholeBodyMonitor(lambda t, s: None, [], load_limits()).ssm
    rows: list[tuple[float, float, float, float]] = []  # (scale, ratio to the model, to 4 /s, rate)
    for stop in protective_stops(ssm, GRIPPER.tcp_offset, 12, (0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8),
                                 (1.0, 0.5, 0.25)):
        if stop.sigma0 < 0.05:
            continue
        model = model_s(ssm, stop.sigma0, stop.rate) if stop.rate > 0 else float("inf")
        const = model_s(ssm, stop.sigma0, ssm.scale_rate)
        rows.append((stop.commanded, stop.run_s / model, stop.run_s / const, stop.rate))
    print(f"monitor's braking: latency {ssm.latency * 1e3:.0f} ms, the time scale falling at the executor's rate "
          f"(at most {ssm.scale_rate:.0f} /s)")
    print(f"{'from scale':>10s} {'stops':>6s} {'above the model':>16s} {'worst / model':>14s} "
          f"{'median / model':>15s} {'least rate':>11s} {'worst / 4 /s':>13s}")
    for s0 in (1.0, 0.5, 0.25):
        sel = [r for r in rows if r[0] == s0]
        print(f"{s0:10.2f} {len(sel):6d} {sum(r[1] > 1.0 for r in sel):16d} {max(r[1] for r in sel):14.2f} "
              f"{float(np.median([r[1] for r in sel])):15.2f} {min(r[3] for r in sel):11.2f} "
              f"{max(r[2] for r in sel):13.2f}")
    print(f"{len(rows)} stops; above the model: {sum(r[1] > 1.0 for r in rows)}; with the rate below 4 /s: "
          f"{sum(r[3] < ssm.scale_rate for r in rows)}; with no braking (rate 0): {sum(r[3] <= 0 for r in rows)}")
    return 0


def both_runs(seed: int) -> tuple[int, dict, dict, float]:
    """One episode: the person present, then away; with the CPU time both took [s]."""
    reach, deviate = seed % 2 == 1, seed % 3 == 2
    c0 = time.process_time()
    a = episode(seed, True, reach, deviate)
    b = episode(seed, False, reach, deviate)
    return seed, a, b, time.process_time() - c0


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--episodes", type=int, default=200, help="seeded episodes (default 200)")
    ap.add_argument("--jobs", type=int, default=1,
                    help="episodes run side by side in this many processes (results printed in seed order)")
    ap.add_argument("--distances", action="store_true",
                    help="time the whole-body distances per control period against the pybullet query")
    ap.add_argument("--actions", action="store_true",
                    help="seed 0: each action's time with the person present and away, and its modes")
    ap.add_argument("--braking", action="store_true",
                    help="protective stops of the executor against the monitor's braking model")
    args = ap.parse_args(argv)
    if args.braking:
        return braking()
    if args.distances:
        return distances()
    if args.actions:
        return actions()
    if args.episodes < 1:
        ap.error("--episodes: expected at least 1")
    t0 = time.perf_counter()
    totals = {"samples": 0, "violations": 0, "faults": 0, "contacts": 0}
    worst_force, worst_ratio = 0.0, 0.0
    mode_time = dict.fromkeys(MODES, 0.0)
    present, away, failed = [], [], 0
    cpu: list[float] = []
    if args.jobs < 1:
        ap.error("--jobs: expected at least 1")
    with ProcessPoolExecutor(args.jobs) if args.jobs > 1 else nullcontext() as pool:
        runs = pool.map(both_runs, range(args.episodes)) if pool else map(both_runs, range(args.episodes))
        for seed, a, b, used in runs:
            cpu.append(used)
            failed += int(not a["ok"]) + int(not b["ok"])
            present.append(a["cycle_s"])
            away.append(b["cycle_s"])
            for s in a["safety"]:
                for k in totals:
                    totals[k] += s[k]
                worst_force = max(worst_force, s["max_contact_force_ratio"])
                worst_ratio = max(worst_ratio, s["max_speed_ratio"])
                for m in MODES:
                    mode_time[m] += s["time_s"][m]
            print(f"episode {seed + 1}/{args.episodes} (seed {seed}): cycle {a['cycle_s']:.1f} s present, "
                  f"{b['cycle_s']:.1f} s away, violations {sum(s['violations'] for s in a['safety'])}, "
                  f"CPU {cpu[-1]:.1f} s (both runs); elapsed {time.perf_counter() - t0:.0f} s", flush=True)
    moving = sum(mode_time.values()) or 1.0
    print()
    print(f"episodes: {args.episodes} (person present and away each); not finished: {failed}")
    print(f"control-period samples: {totals['samples']}; violations: {totals['violations']}; "
          f"faults: {totals['faults']}")
    print(f"contacts: {totals['contacts']}; worst contact force / limit: {worst_force:.3f}; "
          f"worst speed / allowed: {worst_ratio:.3f}")
    print("robot motion time per mode: " + ", ".join(
        f"{m} {mode_time[m]:.1f} s ({100 * mode_time[m] / moving:.1f} %)" for m in MODES))
    mp, ma = float(np.median(present)), float(np.median(away))
    print(f"cycle (median): {mp:.1f} s with the person present, {ma:.1f} s away: ratio {mp / ma:.2f}")
    print(f"CPU per episode (present + away): median {float(np.median(cpu)):.1f} s, "
          f"total {sum(cpu):.0f} s; wall time: {time.perf_counter() - t0:.0f} s")
    return 0 if totals["violations"] == 0 and failed == 0 else 1


if __name__ == "__main__":
    sys.exit(main())
