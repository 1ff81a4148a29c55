"""The default cell monitor's per-trajectory summary: every control period counted in its mode,
the measured tool speed against the speed allowed at that period, violations where it is above."""

from __future__ import annotations

from types import SimpleNamespace

import numpy as np
import pytest

from skills.cell import CONTROL_PERIOD_S
from skills.safety import SpeedSeparationMonitor, cell_braking
from skills.simworld.collaborative import PFL_TOOL_SPEED, CollaborativeMonitor


def _monitor(hand: list[np.ndarray]) -> CollaborativeMonitor:
    return CollaborativeMonitor(SpeedSeparationMonitor([lambda: {"hand": hand[0]}], braking=cell_braking()))


def _state(speed: float) -> SimpleNamespace:
    # the executor's robot state is an object with these attributes (skills.cell)
    return SimpleNamespace(tool_position=np.zeros(3), tool_speed=speed, planned_peak_tool_speed=1.0)


def test_far_person_free_mode_and_no_violation() -> None:
    hand = [np.array([5.0, 0.0, 0.0])]
    mon = _monitor(hand)
    mon.start_trajectory()
    for i in range(10):
        mon(i * CONTROL_PERIOD_S, _state(0.5))
    s = mon.trajectory_summary()
    assert s["samples"] == 10 and s["time_s"]["free"] == pytest.approx(10 * CONTROL_PERIOD_S)
    assert s["violations"] == 0 and 0.5 < s["max_speed_ratio"] < 1.0
    assert s["min_separation_m"] == pytest.approx(5.0)


@pytest.mark.parametrize("speed", [0.05, 0.099, 0.2, 0.53])
def test_near_person_runs_under_the_fallback_and_counts_every_period_above_it(speed: float) -> None:
    hand = [np.array([0.3, 0.0, 0.0])]  # inside S_p, outside the 5 cm clearance
    mon = _monitor(hand)
    mon.start_trajectory()
    scales = [mon(i * CONTROL_PERIOD_S, _state(speed)) for i in range(5)]
    s = mon.trajectory_summary()
    assert mon.mode == "pfl" and s["time_s"]["pfl"] == pytest.approx(5 * CONTROL_PERIOD_S)
    assert scales == [pytest.approx(PFL_TOOL_SPEED / 1.0)] * 5
    assert s["max_speed_ratio"] == pytest.approx(speed / PFL_TOOL_SPEED)
    assert s["violations"] == (5 if speed > PFL_TOOL_SPEED else 0)


def test_moving_within_the_clearance_is_a_stop_and_a_violation() -> None:
    hand = [np.array([0.03, 0.0, 0.0])]
    mon = _monitor(hand)
    mon.start_trajectory()
    assert mon(0.0, _state(0.01)) == 0.0 and mon(CONTROL_PERIOD_S, _state(0.0)) == 0.0
    s = mon.trajectory_summary()
    assert s["time_s"]["stopped"] == pytest.approx(2 * CONTROL_PERIOD_S)
    assert s["violations"] == 1  # the first period still moving, the second standing still
    mon.start_trajectory()
    assert mon.trajectory_summary()["samples"] == 0
