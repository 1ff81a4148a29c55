"""A run's safety totals: the sums and extremes of its trajectory records' safety objects, and
when a run is not safe."""

from __future__ import annotations

from typing import Any

from skills.safety.totals import safety_line, safety_totals, unsafe_message


def _safety(samples: int, ratio: float, sep: float | None, violations: int = 0, faults: int = 0,
            force: float = 0.0) -> dict[str, Any]:
    return {"samples": samples, "time_s": {"free": 0.1 * samples, "ssm_reduced": 0.0, "pfl": 0.0, "stopped": 0.0},
            "max_speed_ratio": ratio, "min_separation_m": sep,
            "nearest": None if sep is None else {"robot_link": f"link{samples}", "body_part": "left_hand"},
            "contacts": 1 if force else 0, "max_contact_force_n": force, "max_contact_force_region": "hand" if force else None,
            "max_contact_force_ratio": force / 140.0, "violations": violations, "faults": faults}


def test_totals_sum_the_counts_and_keep_each_extreme_with_its_own_record() -> None:
    records = [{"safety": _safety(10, 0.4, 0.30)}, {"safety": None}, {"action": "a"},
               {"safety": _safety(20, 0.9, 0.12, force=70.0)}, {"safety": _safety(5, 0.2, None, violations=2)}]
    t = safety_totals(records)
    assert t is not None
    assert (t["trajectories"], t["samples"], t["violations"], t["contacts"]) == (3, 35, 2, 1)
    assert t["time_s"]["free"] == 3.5 and t["max_speed_ratio"] == 0.9
    assert t["min_separation_m"] == 0.12 and t["nearest"]["robot_link"] == "link20"
    assert (t["max_contact_force_n"], t["max_contact_force_region"], t["max_contact_force_ratio"]) == (70.0, "hand", 0.5)
    assert "2 violations" in safety_line(t) and "link20 to left_hand" in safety_line(t)
    assert unsafe_message(t).startswith("NOT SAFE: 2 control period(s)")


def test_a_run_without_the_monitor_has_no_totals_and_a_clean_run_is_safe() -> None:
    assert safety_totals([{"action": "a"}, {"safety": None}]) is None
    assert unsafe_message(None) == ""
    assert unsafe_message(safety_totals([{"safety": _safety(3, 1.0, 0.5)}])) == ""
    assert "1 monitor fault" in unsafe_message(safety_totals([{"safety": _safety(3, 0.5, 0.5, faults=1)}]))
