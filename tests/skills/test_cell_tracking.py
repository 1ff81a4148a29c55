"""The arm's joint controller follows a streamed command: the measured joint velocities at the
end of every control period, against the commanded ones, while the robot carries a part.

Each period's targets are interpolated over its 4 physics steps (``Cell._physics_period``) and a
rigidly carried part is not also pressed by the fingers (``Cell.carry_rigidly``).  With the
period's target held over all 4 steps, or with the fingers pressing the carried part, the
measured velocities swung by 15 to 25 % around the commanded ones (docs/safety.md).
"""

from __future__ import annotations

import numpy as np

from knowledge.model import load_model
from skills.cell import CONTROL_PERIOD_S, Cell
from skills.cell.cell import LOOKBACK_PERIODS
from skills.motion import HOME_Q, Kinematics, Limits, TimeScaler, plan_point_to_point


def test_measured_joint_velocities_follow_the_command_while_carrying_a_heavy_part() -> None:
    with Cell(load_model("heater"), np.random.default_rng(0)) as cell:
        part = next(p for p in cell.part_ids if cell.robot_may_grasp(p))
        assert cell.pick(part).ok
        body = cell.part_ids[part]
        cell.p.changeDynamics(body, -1, mass=2.3)  # the chair's back, the heaviest plan part [kg]
        gap = cell.finger_gap()
        cell.carry_rigidly(body, True)

        def in_gripper() -> np.ndarray:
            tcp = cell.p.getLinkState(cell.robot_id, cell.tcp_link)
            inv_pos, inv_orn = cell.p.invertTransform(tcp[4], tcp[5])
            pos, orn = cell.p.getBasePositionAndOrientation(body)
            return np.array(cell.p.multiplyTransforms(inv_pos, inv_orn, pos, orn)[0])

        seated = in_gripper()
        q0, _ = cell.joint_state()
        commanded, measured = [], []
        steps = cell.move_joints_steps(q0 + np.array([0.3, -0.4, 0.5, 0.2, 0.0, 0.5]))
        while True:
            try:
                next(steps)
            except StopIteration:
                break
            cell.step()
            commanded.append(cell.commanded[1])
            measured.append(cell.joint_state()[1])
        cmd, meas = np.array(commanded), np.array(measured)
        peak = np.abs(cmd).max()
        assert peak > 0.5  # rad/s: a real move
        # every joint, every period, within 2 % of the move's peak joint speed (measured: 0.5 %)
        assert np.abs(meas - cmd).max() < 0.02 * peak, np.abs(meas - cmd).max(axis=0)
        # and the whole joint velocity within 10 % of the commanded one wherever it moves
        # faster than a tenth of the peak (measured: 5 %)
        fast = np.linalg.norm(cmd, axis=1) > 0.1 * peak
        ratio = np.linalg.norm(meas[fast], axis=1) / np.linalg.norm(cmd[fast], axis=1)
        assert 0.9 < ratio.min() and ratio.max() < 1.1, (ratio.min(), ratio.max())
        # the part stayed where it sits in the gripper and the fingers where they held it
        assert np.linalg.norm(in_gripper() - seated) < 1e-3
        assert abs(cell.finger_gap() - gap) < 1e-3
        cell.carry_rigidly(body, False)
        cell.hold(0.04)
        assert cell.check_grasp(part).ok  # the fingers touch the part again


def test_the_monitor_is_given_the_planned_speeds_from_one_period_back(kin: Kinematics, limits: Limits) -> None:
    """Braking to a stop, the measured velocity (the last physics step's) lags the command: the
    speeds at scale 1 given to the whole-body monitor start one control period back."""
    traj = plan_point_to_point(np.array(HOME_Q), np.array(HOME_Q) + 0.3, limits, kin)
    scaler = TimeScaler(traj, limits, CONTROL_PERIOD_S)
    first = Cell._planned_speeds(scaler)
    np.testing.assert_allclose(first[0], traj.evaluate(np.array([0.0]))[1][0])  # clipped at the start
    np.testing.assert_allclose(first[1:], scaler.planned_velocities())
    while scaler.tau < traj.duration_s - 0.05:
        scaler.step(1.0)
    rows = Cell._planned_speeds(scaler)
    back = traj.evaluate(np.array([scaler.tau - LOOKBACK_PERIODS * CONTROL_PERIOD_S]))[1][0]
    np.testing.assert_allclose(rows[0], back)
    np.testing.assert_allclose(rows[1:], scaler.planned_velocities())
    # near the end the speed falls, so the row from back is the largest of them
    assert np.abs(rows[0]).max() > np.abs(rows[1:]).max()
