"""The summary of a sweep, from its folder alone (so it can be made again at any time): the
success rate with its Wilson score interval, the cycle-time distribution, safety, the
deviations and how each was resolved, the states that needed teaching, the failed actions.

Every figure comes from the episodes' own files (``episode.json``, ``run.jsonl``,
``report.json``); nothing is timed here, so the same episodes give the same summary.
"""

from __future__ import annotations

import math
from collections import Counter, defaultdict
from collections.abc import Iterable, Mapping, Sequence
from typing import Any

import numpy as np

from skills.safety.monitor import MODES as SAFETY_MODES
from trees.sweep.store import SweepDir, sort_keys

#: z of the two-sided 95 % interval.
Z95 = 1.959963984540054
#: A trajectory's peak velocity or acceleration ratio above 1 + this is a limit violation.
LIMIT_TOLERANCE = 1e-6
#: The cycle split fields of ``report.json`` summarised by their medians.
SPLIT = ("robot_only_s", "human_only_s", "both_s", "waiting_s")


def wilson_interval(successes: int, n: int, z: float = Z95) -> tuple[float, float]:
    """The Wilson score interval of a binomial proportion (95 % by default); (0, 1) for n = 0."""
    if n <= 0:
        return 0.0, 1.0
    p = successes / n
    denominator = 1.0 + z * z / n
    centre = (p + z * z / (2 * n)) / denominator
    half = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / denominator
    return max(0.0, centre - half), min(1.0, centre + half)


def distribution(values: Sequence[float]) -> dict[str, float] | None:
    """Median, 5th and 95th percentile (linear interpolation), min and max; None if empty."""
    if not values:
        return None
    a = np.asarray(values, dtype=float)
    return {"n": int(a.size), "median": round(float(np.median(a)), 3),
            "p5": round(float(np.percentile(a, 5)), 3), "p95": round(float(np.percentile(a, 95)), 3),
            "min": round(float(a.min()), 3), "max": round(float(a.max()), 3)}


def _pairs(log: Iterable[Mapping[str, Any]]) -> list[tuple[dict[str, Any], dict[str, Any] | None]]:
    """Each deviation record with its resolution (None when the log ends first)."""
    deviations: dict[int, dict[str, Any]] = {}
    resolutions: dict[int, dict[str, Any]] = {}
    for r in log:
        if r.get("event") == "deviation":
            deviations[r["n"]] = dict(r)
        elif r.get("event") == "resolution":
            resolutions[r["n"]] = dict(r)
    return [(deviations[n], resolutions.get(n)) for n in sorted(deviations)]


def summarize(sweep: SweepDir, keys: Iterable[str] | None = None) -> dict[str, Any]:
    """The summary of the episodes ``keys`` (default: all recorded) of ``sweep``."""
    keys = sort_keys(keys if keys is not None else sweep.finished())
    status: Counter[str] = Counter()
    cycles: list[float] = []
    splits: dict[str, list[float]] = defaultdict(list)
    by_injected: dict[str, list[bool]] = defaultdict(list)
    deviations: dict[str, Counter[str]] = defaultdict(Counter)
    teaching: dict[str, dict[str, Any]] = {}
    failed_actions: Counter[tuple[str, str]] = Counter()
    not_run: list[dict[str, Any]] = []
    modes: dict[str, float] = defaultdict(float)
    safety_records = 0
    safety_violations = 0
    violating_trajectories = 0
    max_speed_ratio = 0.0
    worst_ratio: dict[str, Any] | None = None
    limit_violations: list[dict[str, Any]] = []
    separations: list[float] = []
    trajectories = 0
    timing: dict[str, list[float]] = defaultdict(list)
    for key in keys:
        record = sweep.record(key)
        for name in ("wall_s", "cpu_s"):
            if isinstance(record.get(name), int | float) and record.get("status") not in ("crashed", "timed-out"):
                timing[name].append(float(record[name]))
        st = str(record.get("status"))
        status[st] += 1
        ok = st == "final"
        if st in ("crashed", "timed-out"):
            not_run.append({"seed": key, "status": st, "message": record.get("message", "")})
        for kind in record.get("deviations") or ["none"]:
            by_injected[kind].append(ok)
        if ok and isinstance(record.get("cycle_s"), int | float):
            cycles.append(float(record["cycle_s"]))
            report = sweep.report(key) or {}
            for name in SPLIT:
                if isinstance(report.get(name), int | float):
                    splits[name].append(float(report[name]))
        log = sweep.log(key)
        for deviation, resolution in _pairs(log):
            how = resolution["how"] if resolution else "unresolved"
            deviations[deviation["kind"]][how] += 1
            if how == "known-state":
                continue
            entry = teaching.setdefault(deviation["state"], {"count": 0, "resolutions": Counter(),
                                                              "taught": Counter(), "kinds": Counter()})
            entry["count"] += 1
            entry["resolutions"][how] += 1
            entry["kinds"][deviation["kind"]] += 1
            if resolution and resolution.get("action"):
                entry["taught"][resolution["action"]] += 1
        for r in log:
            event = r.get("event")
            if event == "action-finished" and not r["ok"]:
                failed_actions[(r["action"], r.get("message") or "")] += 1
            elif event == "trajectory":
                trajectories += 1
                if isinstance(r.get("min_separation"), int | float):
                    separations.append(float(r["min_separation"]))
                over = [name for name in ("peak_velocity_ratio", "peak_acceleration_ratio")
                        if isinstance(r.get(name), int | float) and r[name] > 1.0 + LIMIT_TOLERANCE]
                if over:
                    limit_violations.append({"seed": key, "t": r["t"], "action": r.get("action"),
                                             **{name: r[name] for name in over}})
                safety = r.get("safety")
                if isinstance(safety, dict):
                    safety_records += 1
                    times = safety.get("time_s") or {}
                    for mode in SAFETY_MODES:  # the whole-body monitor's modes (docs/safety.md)
                        if isinstance(times.get(mode), int | float):
                            modes[mode] += float(times[mode])
                    count = safety.get("violations")
                    if isinstance(count, int) and count > 0:
                        safety_violations += count
                        violating_trajectories += 1
                    ratio = safety.get("max_speed_ratio")
                    if isinstance(ratio, int | float) and ratio > max_speed_ratio:
                        max_speed_ratio = float(ratio)
                        worst_ratio = {"seed": key, "t": r["t"], "action": r.get("action"),
                                       "max_speed_ratio": float(ratio)}
    n = len(keys)
    successes = status.get("final", 0)
    low, high = wilson_interval(successes, n)
    return {
        "episodes": n,
        "status": dict(sorted(status.items())),
        "success": {"final": successes, "n": n, "rate": round(successes / n, 4) if n else None,
                    "interval": "Wilson score, 95 %", "low": round(low, 4), "high": round(high, 4)},
        "cycle_s": distribution(cycles),
        "cycle_values_s": [round(c, 3) for c in cycles],
        "cycle_split_median_s": {name: round(float(np.median(v)), 3) for name, v in sorted(splits.items())},
        "safety": {
            "mode_s": ({m: round(modes[m], 3) for m in SAFETY_MODES} if safety_records else None),
            "violations": safety_violations if safety_records else None,
            "violating_trajectories": violating_trajectories if safety_records else None,
            "max_speed_ratio": round(max_speed_ratio, 6) if safety_records else None,
            "worst_speed_ratio": worst_ratio,
            "records": safety_records,
            "limit_violations": len(limit_violations),
            "limit_violation_list": limit_violations[:50],
            "trajectories": trajectories,
            "min_separation_m": round(min(separations), 4) if separations else None,
        },
        "success_by_injected": {
            kind: {"final": sum(v), "n": len(v), "rate": round(sum(v) / len(v), 4)}
            for kind, v in sorted(by_injected.items())},
        "deviations": {kind: dict(sorted(c.items())) for kind, c in sorted(deviations.items())},
        "needs_teaching": [
            {"state": state, "count": e["count"], "resolutions": dict(sorted(e["resolutions"].items())),
             "kinds": dict(sorted(e["kinds"].items())), "taught": dict(sorted(e["taught"].items()))}
            for state, e in sorted(teaching.items(), key=lambda kv: (-kv[1]["count"], kv[0]))],
        "failed_actions": [
            {"action": action, "message": message, "count": count}
            for (action, message), count in sorted(failed_actions.items(), key=lambda kv: (-kv[1], kv[0]))],
        "not_run": not_run,
        # the one part that depends on the machine: an episode's wall-clock and CPU time [s]
        "timing": {f"episode_{name}": distribution(v) for name, v in sorted(timing.items())},
    }


def summary_text(summary: Mapping[str, Any], *, max_rows: int = 15) -> str:
    """The summary as lines of text."""
    s = summary["success"]
    lines = [f"episodes: {summary['episodes']} ("
             + ", ".join(f"{k} {v}" for k, v in summary["status"].items()) + ")"]
    if s["n"]:
        lines.append(f"success (final state reached): {s['final']}/{s['n']} = {100 * s['rate']:.1f} %, "
                     f"95 % Wilson score interval {100 * s['low']:.1f}-{100 * s['high']:.1f} %")
    c = summary["cycle_s"]
    if c:
        lines.append(f"cycle time of the successful episodes [s]: median {c['median']:.1f}, "
                     f"p5 {c['p5']:.1f}, p95 {c['p95']:.1f} (min {c['min']:.1f}, max {c['max']:.1f}, n {c['n']})")
        split = summary["cycle_split_median_s"]
        if split:
            lines.append("  medians [s]: " + ", ".join(f"{k[:-2].replace('_', ' ')} {v:.1f}" for k, v in split.items()))
    else:
        lines.append("cycle time: no successful episode")
    safety = summary["safety"]
    if safety["mode_s"] is None:
        lines.append("time per safety mode: absent (the episodes' trajectory records carry no safety summary)")
    else:
        total = sum(safety["mode_s"].values())
        lines.append(f"time per safety mode of the robot's motions [s] ({safety['records']} trajectories):")
        lines.append("  " + ", ".join(f"{m} {v:.1f} ({100 * v / total:.1f} %)" if total else f"{m} {v:.1f}"
                                      for m, v in safety["mode_s"].items()))
        worst = safety["worst_speed_ratio"]
        lines.append(f"safety violations (control periods above the allowed speed or contact force): "
                     f"{safety['violations']} in {safety['violating_trajectories']} of {safety['records']} "
                     f"trajectories; largest speed / allowed "
                     + (f"{safety['max_speed_ratio']:.3f}" if safety["max_speed_ratio"] < 1e9
                        else "unbounded (the robot moved while the monitor allowed no motion)")
                     + (f" (seed {worst['seed']}, {worst['action']})" if worst else ""))
    sep = safety["min_separation_m"]
    lines.append(f"trajectory limit violations (peak velocity or acceleration ratio above 1): "
                 f"{safety['limit_violations']} of {safety['trajectories']} trajectories"
                 + (f"; smallest separation {sep:.3f} m" if sep is not None else ""))
    lines.append("success by injected deviation:")
    for kind, v in summary["success_by_injected"].items():
        lines.append(f"  {kind:18s} {v['final']:4d}/{v['n']:<4d} {100 * v['rate']:5.1f} %")
    lines.append("deviations of the tree, by kind and resolution:")
    if not summary["deviations"]:
        lines.append("  none")
    for kind, hows in summary["deviations"].items():
        lines.append(f"  {kind:18s} " + ", ".join(f"{h} {n}" for h, n in hows.items()))
    teach = summary["needs_teaching"]
    lines.append(f"states that needed teaching: {len(teach)}")
    for e in teach[:max_rows]:
        how = ", ".join(f"{h} {n}" for h, n in e["resolutions"].items())
        taught = "; learned " + ", ".join(f"{a} ({n})" for a, n in e["taught"].items()) if e["taught"] else ""
        lines.append(f"  {e['count']:4d} x {e['state']}")
        lines.append(f"         resolved: {how}{taught}")
    if len(teach) > max_rows:
        lines.append(f"  ... {len(teach) - max_rows} more in summary.json")
    failed = summary["failed_actions"]
    lines.append(f"failed actions: {sum(f['count'] for f in failed)}")
    for f in failed[:max_rows]:
        lines.append(f"  {f['count']:4d} x {f['action']}: {f['message']}")
    if len(failed) > max_rows:
        lines.append(f"  ... {len(failed) - max_rows} more in summary.json")
    timing = summary.get("timing") or {}
    if timing.get("episode_cpu_s"):
        w, c = timing["episode_wall_s"], timing["episode_cpu_s"]
        lines.append(f"one episode in its worker [s]: wall median {w['median']:.1f} (p95 {w['p95']:.1f}), "
                     f"CPU median {c['median']:.1f} (p95 {c['p95']:.1f})")
    if summary["not_run"]:
        lines.append(f"episodes without a result: {len(summary['not_run'])}")
        for e in summary["not_run"][:max_rows]:
            lines.append(f"  seed {e['seed']}: {e['status']}: {e['message']}")
    return "\n".join(lines)
