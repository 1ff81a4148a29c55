"""A run's safety in figures: the whole-body monitor's ``safety`` objects of every trajectory
record of a log (recipe, policy and plan runs alike, ``docs/running.md``) summed into one set of
totals, and those totals as one line of text."""

from __future__ import annotations

from typing import Any


def safety_totals(trajectories: list[dict[str, Any]]) -> dict[str, Any] | None:
    """The whole-body monitor's figures over every trajectory of a run (None when none has a
    ``safety`` object: the robot alone): trajectories, samples, time per mode [s], the largest
    speed ratio, the least separation [m] with its nearest pair, contacts, the largest contact
    force [N] with its region and ratio to its limit, violations and monitor faults."""
    with_safety = [t["safety"] for t in trajectories if t.get("safety") is not None]
    if not with_safety:
        return None
    modes = list(with_safety[0]["time_s"])
    separated = [s for s in with_safety if s["min_separation_m"] is not None]
    nearest = min(separated, key=lambda s: s["min_separation_m"]) if separated else None
    forced = max(with_safety, key=lambda s: s["max_contact_force_ratio"])
    return {
        "trajectories": len(with_safety), "samples": sum(s["samples"] for s in with_safety),
        "time_s": {m: round(sum(s["time_s"][m] for s in with_safety), 6) for m in modes},
        "max_speed_ratio": max(s["max_speed_ratio"] for s in with_safety),
        "min_separation_m": None if nearest is None else nearest["min_separation_m"],
        "nearest": None if nearest is None else nearest["nearest"],
        "contacts": sum(s["contacts"] for s in with_safety),
        "max_contact_force_n": forced["max_contact_force_n"],
        "max_contact_force_region": forced["max_contact_force_region"],
        "max_contact_force_ratio": forced["max_contact_force_ratio"],
        "violations": sum(s["violations"] for s in with_safety),
        "faults": sum(s.get("faults", 0) for s in with_safety),
    }


def safety_line(totals: dict[str, Any]) -> str:
    """One line of a run's safety totals (:func:`safety_totals`)."""
    moving = sum(totals["time_s"].values())
    share = ", ".join(f"{m} {100.0 * t / moving:.1f} %" for m, t in totals["time_s"].items()) if moving else "no motion"
    sep = totals["min_separation_m"]
    near = totals["nearest"] or {}
    where = f" ({near.get('robot_link', '?')} to {near.get('body_part', '?')})" if near else ""
    return (f"safety: {totals['samples']} control periods in {totals['trajectories']} trajectories, "
            f"{totals['violations']} violations, {totals['faults']} faults, max speed ratio "
            f"{totals['max_speed_ratio']:.3f}, min separation "
            + ("-" if sep is None else f"{sep:.3f} m{where}")
            + f", {totals['contacts']} contacts (worst force ratio {totals['max_contact_force_ratio']:.3f}); "
            f"robot motion: {share}")


def unsafe_message(totals: dict[str, Any] | None) -> str:
    """Why a run with these totals is not safe ("" when it is, or had no monitor)."""
    if totals is None or not (totals["violations"] or totals["faults"]):
        return ""
    return (f"NOT SAFE: {totals['violations']} control period(s) above the allowed speed or contact force, "
            f"{totals['faults']} monitor fault(s) (see the trajectory records' safety objects)")


__all__ = ["safety_line", "safety_totals", "unsafe_message"]
