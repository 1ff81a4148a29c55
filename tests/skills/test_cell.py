"""The simulated cell: pinocchio against pybullet, pick and place, failed grasps, hooks."""

from __future__ import annotations

from collections.abc import Iterator

import numpy as np
import pytest

from knowledge.model import load_model
from skills.cell import Cell, RobotState
from skills.motion import InvalidInputError, plan_point_to_point

#: A placed part must end this close to its target [m].
PLACE_TOLERANCE_M = 0.005


@pytest.fixture(scope="module")
def cell() -> Iterator[Cell]:
    with Cell(load_model("heater"), np.random.default_rng(0)) as c:
        yield c


def test_pinocchio_matches_pybullet_link_poses() -> None:
    with Cell(load_model("heater"), np.random.default_rng(1)) as c:
        rng = np.random.default_rng(2)
        for _ in range(20):
            q = rng.uniform(-3.0, 3.0, 6)
            c.reset_robot(q, gap_m=0.05)
            T_pin = c.T_world_base @ c.kin.fk(q)
            T_pb = c.tcp_pose_pybullet()
            assert np.abs(T_pin[:3, 3] - T_pb[:3, 3]).max() < 1e-6
            assert np.abs(T_pin[:3, :3] - T_pb[:3, :3]).max() < 1e-6


def test_robot_picks_and_places_each_manipulable_heater_part(cell: Cell) -> None:
    fixture = np.array(cell.location_position("fixture"))
    parts = [p for p in cell.part_ids if cell.robot_may_grasp(p)]
    assert parts == ["heater", "ring", "tray"]
    for i, part in enumerate(parts):
        target = fixture + np.array([0.0, -0.25 + 0.25 * i, 0.0])
        result = cell.pick_and_place(part, target)
        assert result.ok, result.reason
        assert result.grasp is not None and result.grasp.left_contact and result.grasp.right_contact
        assert abs(result.grasp.gap_m - cell.part_types[part].size[0]) < 0.004
        assert np.linalg.norm(cell.part_position(part) - target) < PLACE_TOLERANCE_M
        for rep in result.reports:
            assert rep.peak_velocity_ratio <= 1.0 and rep.peak_acceleration_ratio <= 1.0 + 1e-9
            assert rep.peak_tool_speed <= 1.0 + 1e-9
            assert rep.max_tool_tracking_error_m < 0.02
            assert rep.min_separation is None and rep.human_in_zone is None
        assert cell.held_part is None


def test_base_is_not_grasped_by_the_robot(cell: Cell) -> None:
    result = cell.pick("base")
    assert not result.ok and "cannot grasp" in result.reason


def test_grasp_of_a_misplaced_part_fails_and_is_detected() -> None:
    with Cell(load_model("heater"), np.random.default_rng(3)) as c:
        believed = c.part_position("ring")
        c.set_part_position("ring", believed + np.array([0.0, 0.25, 0.0]))
        c.hold(0.2)
        actual = c.part_position("ring")
        result = c.pick("ring", at=believed)
        assert not result.ok
        assert result.grasp is not None and not result.grasp.left_contact
        assert "grasp failed" in result.reason and c.held_part is None
        assert np.linalg.norm(c.part_position("ring") - actual) < 1e-3


class _StopWhile:
    """A monitor asking for a protective stop between two sim times, reporting a separation."""

    def __init__(self, t_stop: float, t_go: float) -> None:
        self.t_stop, self.t_go = t_stop, t_go
        self.separation_m: float | None = None
        self.human_in_zone: bool | None = None
        self.calls = 0

    def __call__(self, sim_time_s: float, state: RobotState) -> float:
        self.calls += 1
        self.separation_m = 2.0 - 0.1 * self.calls / 100.0
        self.human_in_zone = self.t_stop <= sim_time_s < self.t_go
        return 0.0 if self.human_in_zone else 1.0


class _Counter:
    def __init__(self) -> None:
        self.steps = 0

    def step(self, sim_time_s: float, period_s: float) -> None:
        self.steps += 1


def test_monitors_stop_and_resume_and_actors_are_stepped() -> None:
    with Cell(load_model("heater"), np.random.default_rng(4)) as c:
        q0, _ = c.joint_state()
        traj = plan_point_to_point(q0, q0 + np.array([0.6, 0.2, -0.3, 0.2, 0.2, 0.2]), c.limits, c.kin)
        t0 = c.sim_time_s
        mon = _StopWhile(t0 + 0.2, t0 + 1.0)
        actor = _Counter()
        c.monitors.append(mon)
        c.actors.append(actor)
        rep = c.execute(traj)
        assert rep.min_speed_scale == 0.0 and rep.human_in_zone is True
        assert rep.min_separation is not None and rep.min_separation < 2.0
        assert rep.duration_s > traj.duration_s + 0.5
        assert rep.peak_velocity_ratio <= 1.0 and rep.peak_acceleration_ratio <= 1.0 + 1e-9
        assert actor.steps == mon.calls == round(rep.duration_s / 0.008)
        q1, _ = c.joint_state()
        assert np.abs(q1 - traj.q_end).max() < 0.01


def test_a_trajectory_that_does_not_start_at_the_robot_is_refused(cell: Cell) -> None:
    q0, _ = cell.joint_state()
    traj = plan_point_to_point(q0 + 0.1, q0 + 0.3, cell.limits, cell.kin)
    with pytest.raises(InvalidInputError) as err:
        cell.execute(traj)
    assert err.value.field == "traj.q[0]"


def test_same_seed_same_outcome() -> None:
    ends = []
    for _ in range(2):
        with Cell(load_model("heater"), np.random.default_rng(7), placement_noise_m=0.01) as c:
            c.pick_and_place("ring", c.location_position("fixture"))
            ends.append(c.part_position("ring"))
    assert np.array_equal(ends[0], ends[1])
