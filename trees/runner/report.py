"""The report: the cycle time split by agent, as JSON and text, and the timeline picture."""

from __future__ import annotations

import json
import os
from collections.abc import Callable, Iterable, Mapping
from pathlib import Path
from typing import Any

from skills.safety.totals import safety_line, safety_totals, unsafe_message
from trees.runner.bound import BOUND_BASIS, lower_bound
from trees.runner.log import log_time
from trees.runner.loop import RunResult


def _union(intervals: Iterable[tuple[float, float]]) -> list[tuple[float, float]]:
    out: list[tuple[float, float]] = []
    for a, b in sorted(intervals):
        if b <= a:
            continue
        if out and a <= out[-1][1]:
            out[-1] = (out[-1][0], max(out[-1][1], b))
        else:
            out.append((a, b))
    return out


def _length(intervals: Iterable[tuple[float, float]]) -> float:
    return sum(b - a for a, b in intervals)


def _intersect(xs: list[tuple[float, float]], ys: list[tuple[float, float]]) -> list[tuple[float, float]]:
    out = []
    i = j = 0
    while i < len(xs) and j < len(ys):
        a, b = max(xs[i][0], ys[j][0]), min(xs[i][1], ys[j][1])
        if a < b:
            out.append((a, b))
        if xs[i][1] < ys[j][1]:
            i += 1
        else:
            j += 1
    return out


def cycle_report(result: RunResult) -> dict[str, Any]:
    """The cycle time and its split (see ``docs/running.md``): with R the union of the robots'
    job intervals and H the humans', ``robot_s`` = |R|, ``human_s`` = |H|, ``both_s`` =
    |R ∩ H|, ``robot_only_s`` + ``human_only_s`` + ``both_s`` + ``waiting_s`` = ``cycle_s``
    (``waiting_s``: nobody carries out a step)."""
    def busy(kind: str) -> list[tuple[float, float]]:
        return _union((j.start_s, j.end_s if j.end_s is not None else result.end_s)
                      for j in result.jobs if j.agent_type == kind)

    robot, human = busy("robot"), busy("human")
    both = _intersect(robot, human)
    cycle = result.cycle_s
    r, h, b = _length(robot), _length(human), _length(both)
    trajectories = result.log.of("trajectory")

    def peak(name: str, pick: Callable[[Iterable[float]], float]) -> float | None:
        values = [t[name] for t in trajectories if isinstance(t.get(name), int | float)]
        return log_time(pick(values)) if values else None

    per_agent = {}
    for agent in result.agents:
        spans = _union((j.start_s, j.end_s or result.end_s) for j in result.jobs if j.agent == agent)
        per_agent[agent] = {"busy_s": log_time(_length(spans)), "steps": sum(1 for j in result.jobs if j.agent == agent)}
    actions = result.log.of("action-finished")
    bound = lower_bound(result.jobs, trajectories, result.start_s, result.end_s, result.status == "final")
    return {
        "status": result.status,
        "exit": result.exit_code,
        "message": result.message,
        "cycle_s": log_time(cycle),
        "robot_s": log_time(r),
        "human_s": log_time(h),
        "both_s": log_time(b),
        "robot_only_s": log_time(r - b),
        "human_only_s": log_time(h - b),
        "waiting_s": log_time(cycle - (r + h - b)),
        "agents": per_agent,
        "actions": sum(1 for a in actions if a["ok"]),
        "failed_actions": sum(1 for a in actions if not a["ok"]),
        "deviations": result.deviations,
        "taught": result.taught,
        "trajectories": len(trajectories),
        "peak_velocity_ratio": peak("peak_velocity_ratio", max),
        "peak_acceleration_ratio": peak("peak_acceleration_ratio", max),
        "peak_tool_speed": peak("peak_tool_speed", max),
        "min_separation": peak("min_separation", min),
        "human_in_zone_trajectories": sum(1 for t in trajectories if t.get("human_in_zone")),
        "lower_bound_s": log_time(bound.bound_s),
        "cycle_to_bound": log_time(cycle / bound.bound_s) if bound.bound_s > 0 else None,
        "bound_chain": list(bound.chain),
        "bound_basis": BOUND_BASIS,
        "safety": safety_totals(trajectories),
    }


def deviation_lines(records: Iterable[Mapping[str, Any]]) -> list[str]:
    """Each deviation of a run's log in words, at most 100 columns: when, what kind, the state
    (in words and its key), the failed action, and how it was resolved (what was taught and
    how the tree changed)."""
    from trees.dumps.policy import state_words
    from trees.dumps.text import wrap

    records = list(records)
    resolutions = {r.get("n"): r for r in records if r.get("event") == "resolution"}
    lines: list[str] = []
    for d in (r for r in records if r.get("event") == "deviation"):
        lines += wrap(f"deviation {d['n']} at {d['t']:.2f} s: {d['kind']}: {d.get('message') or ''}".rstrip(": "),
                      "", "  ")
        state = str(d.get("state") or "")
        lines += wrap(state_words(state), "  in:      ", " " * 11)
        lines += wrap(f"({state})", " " * 11)
        if d.get("action"):
            lines += wrap(f"{d['action']} (from {d.get('from_state')})", "  failed:  ", " " * 11)
        res = resolutions.get(d.get("n"))
        if res is None:
            lines.append("  resolved: no (the run ended first)")
        elif res.get("how") == "taught":
            lines += wrap(f"{res.get('action')} (rank {res.get('rank')} of {res.get('shown')} proposals), "
                          f"branch {res.get('branch')}", "  taught:  ", " " * 11)
            lines += wrap(state_words(str(res.get("next") or "")), "  then:    ", " " * 11)
        else:
            lines += wrap(f"{res.get('how')}: {res.get('message') or ''}".rstrip(": "), "  resolved: ", " " * 11)
    return lines


def report_text(report: Mapping[str, Any], records: Iterable[Mapping[str, Any]] = ()) -> str:
    """The report as lines of text; with the run's log ``records`` also each deviation and
    what was taught (:func:`deviation_lines`)."""
    c = report["cycle_s"] or 1.0

    def pct(x: float) -> str:
        return f"{x:8.2f} s  {100 * x / c:5.1f} %"

    lines = [
        f"result: {report['status']} ({report['message']})",
        f"cycle time      {report['cycle_s']:8.2f} s",
        f"  robot only    {pct(report['robot_only_s'])}",
        f"  human only    {pct(report['human_only_s'])}",
        f"  both at work  {pct(report['both_s'])}",
        f"  waiting       {pct(report['waiting_s'])}",
        f"robot busy      {pct(report['robot_s'])}",
        f"human busy      {pct(report['human_s'])}",
        f"lower bound     {report['lower_bound_s']:8.2f} s  (cycle = {report['cycle_to_bound'] or 0:.2f} x bound)",
        "  the longest chain of dependent steps, robot motions at the speed scales",
        "  safety allowed, human steps as modelled",
        f"actions {report['actions']} done, {report['failed_actions']} failed; deviations "
        f"{report['deviations']}, taught {report['taught']}",
    ]
    if report["trajectories"]:
        sep = report["min_separation"]
        lines.append(
            f"trajectories {report['trajectories']}: peak velocity ratio {report['peak_velocity_ratio']}, "
            f"peak acceleration ratio {report['peak_acceleration_ratio']}, peak tool speed "
            f"{report['peak_tool_speed']} m/s, min separation {sep if sep is not None else '-'} m, "
            f"human in zone during {report['human_in_zone_trajectories']}")
    if report.get("safety") is not None:
        lines.append(safety_line(report["safety"]))
        unsafe = unsafe_message(report["safety"])
        if unsafe:
            lines.append(unsafe)
    lines.extend(deviation_lines(records))
    return "\n".join(lines)


# How each outcome of a step is drawn in the timeline (and named in its legend).
STEP_STYLES: dict[str, dict[str, Any]] = {
    "succeeded": {"edgecolor": "black", "linewidth": 0.5, "hatch": None, "linestyle": "solid", "alpha": 1.0},
    "failed": {"edgecolor": "#c92a2a", "linewidth": 1.5, "hatch": "xxx", "linestyle": "solid", "alpha": 1.0},
    "stopped": {"edgecolor": "#495057", "linewidth": 1.0, "hatch": None, "linestyle": (0, (2, 2)), "alpha": 0.45},
    "running": {"edgecolor": "#1c7ed6", "linewidth": 1.0, "hatch": "..", "linestyle": "solid", "alpha": 0.6},
}
STEP_LEGEND = {
    "succeeded": "step succeeded",
    "failed": "step failed (red edge, crossed)",
    "stopped": "step stopped: halted, e.g. when the run ended (pale, dotted edge)",
    "running": "step still running at the end (dotted)",
}


def _label_rows(spans: list[tuple[float, float]], rows: int) -> list[int | None]:
    """For labels wanting the x-intervals ``spans``, the first of ``rows`` label rows where
    each fits without overlapping an earlier one (None: no room anywhere)."""
    taken: list[list[tuple[float, float]]] = [[] for _ in range(rows)]
    out: list[int | None] = []
    for a, b in spans:
        for r in range(rows):
            if all(b <= x or a >= y for x, y in taken[r]):
                taken[r].append((a, b))
                out.append(r)
                break
        else:
            out.append(None)
    return out


def write_timeline(result: RunResult, path: str | os.PathLike[str]) -> Path:
    """A PNG (matplotlib, Agg) with one row per agent and one bar per atomic step, coloured by
    action and drawn by outcome (:data:`STEP_STYLES`: only a failed step is crossed and
    red-edged); deviations as red lines.  A step's label sits inside its bar when it fits,
    else on a free label line beside the row, else it is left out (the colour still names the
    action); no two labels overlap.  The legend lists every colour, outcome and mark used."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.patches import Patch

    agents = list(result.agents)
    actions = sorted({j.action or "?" for j in result.jobs})
    cmap = plt.get_cmap("tab20")
    colour = {a: cmap(i % 20) for i, a in enumerate(actions)}
    width_in = 14.0
    fig, ax = plt.subplots(figsize=(width_in, 2.2 + 1.3 * len(agents)), dpi=100)
    x0, x1 = result.start_s, max(result.end_s, result.start_s + 1e-3)
    ax.set_xlim(x0, x1)
    fontsize = 7.0
    # Data units per point of text along x (the axes are about 0.8 of the figure wide).
    per_char = 0.62 * fontsize / 72 * (x1 - x0) / (0.8 * width_in)
    used: set[str] = set()
    for row, agent in enumerate(agents):
        jobs = sorted((j for j in result.jobs if j.agent == agent), key=lambda j: j.start_s)
        outside: list[tuple[float, float]] = []
        outside_jobs = []
        for j in jobs:
            end = j.end_s if j.end_s is not None else result.end_s
            width = max(end - j.start_s, 1e-3)
            outcome = j.status if j.status in STEP_STYLES else ("running" if j.end_s is None else "failed")
            used.add(outcome)
            look = STEP_STYLES[outcome]
            ax.barh(row, width, left=j.start_s, height=0.5, color=colour[j.action or "?"],
                    alpha=look["alpha"], edgecolor=look["edgecolor"], linewidth=look["linewidth"],
                    hatch=look["hatch"], linestyle=look["linestyle"])
            label = j.step.split(" ", 1)[-1]
            need = per_char * (len(label) + 1)
            if need <= width:
                ax.text(j.start_s + width / 2, row, label, ha="center", va="center", fontsize=fontsize)
            else:
                middle = j.start_s + width / 2
                outside.append((middle - need / 2, middle + need / 2))
                outside_jobs.append((middle, label))
        for (middle, label), slot in zip(outside_jobs, _label_rows(outside, 2), strict=True):
            if slot is not None:
                ax.text(middle, row + (0.42 if slot == 0 else -0.42), label, ha="center", va="center",
                        fontsize=fontsize, color="#343a40")
    deviations = result.log.of("deviation")
    spans = [(float(d["t"]), float(d["t"]) + per_char * (len(d["kind"]) + 3)) for d in deviations]
    for d, slot in zip(deviations, _label_rows(spans, 3), strict=True):
        ax.axvline(d["t"], color="red", linewidth=1.0)
        if slot is not None:
            ax.text(d["t"], len(agents) - 0.35 + 0.22 * slot, f" {d['n']}: {d['kind']}", color="red",
                    fontsize=fontsize, va="bottom")
    ax.set_yticks(range(len(agents)), agents)
    ax.set_ylim(-0.7, len(agents) + 0.4)
    ax.set_xlabel("simulated time [s]")
    ax.set_title(f"{result.status}: cycle {result.cycle_s:.2f} s")
    handles: list[Any] = [Patch(facecolor=colour[a], edgecolor="black", linewidth=0.5, label=a) for a in actions]
    for outcome in STEP_STYLES:
        if outcome in used:
            look = STEP_STYLES[outcome]
            handles.append(Patch(facecolor="#dee2e6", alpha=look["alpha"], edgecolor=look["edgecolor"],
                                 linewidth=look["linewidth"], hatch=look["hatch"],
                                 linestyle=look["linestyle"], label=STEP_LEGEND[outcome]))
    if deviations:
        handles.append(plt.Line2D([0], [0], color="red", linewidth=1.0, label="deviation (number: kind)"))
    ax.legend(handles=handles, fontsize=6.5, loc="upper center", bbox_to_anchor=(0.5, -0.3),
              ncol=2, frameon=False)
    fig.tight_layout()
    out = Path(path)
    fig.savefig(out, metadata={"Software": None})
    plt.close(fig)
    return out


def write_report(result: RunResult, out_dir: str | os.PathLike[str]) -> dict[str, Path]:
    """``report.json``, ``report.txt`` and ``timeline.png`` in ``out_dir``."""
    directory = Path(out_dir)
    directory.mkdir(parents=True, exist_ok=True)
    report = cycle_report(result)
    paths = {"report.json": directory / "report.json", "report.txt": directory / "report.txt"}
    paths["report.json"].write_text(json.dumps(report, indent=2, sort_keys=True) + "\n", encoding="utf-8")
    paths["report.txt"].write_text(report_text(report, result.log.records) + "\n", encoding="utf-8")
    paths["timeline.png"] = write_timeline(result, directory / "timeline.png")
    return paths

