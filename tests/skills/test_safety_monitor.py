"""The monitor in a loop with the simulated human and a kinematic point robot.

The point robot moves its tool back and forth along a straight line; every control period the
monitor's scale sets the allowed path speed, and ruckig (1 DoF, jerk-limited) re-times the
motion online towards it, as the cell's executor does along its joint path.
"""

from __future__ import annotations

import numpy as np
import pybullet
import pytest
import ruckig

from skills.human import HumanLayout, ReachInto, SimulatedHuman, Wait
from skills.human.pybullet_world import PyBulletWorld
from skills.safety import (
    STANDSTILL_SPEED,
    BrakingModel,
    CollaborativeZone,
    RobotView,
    SpeedSeparationMonitor,
)

DT = 0.008  # control period [s]
ACC = 2.5  # point-robot tool acceleration limit [m/s^2]
JERK = 50.0  # point-robot tool jerk limit [m/s^3]
V_MAX = 1.0  # point-robot tool speed limit [m/s]
# The human stands 1.8 m in front of the robot, facing it; the zone ends 0.23 m before its
# resting hands.
LAYOUT = HumanLayout(position=(1.8, 0.0, 0.0), facing=(-1.0, 0.0))
ZONE = CollaborativeZone((-0.8, -1.2, -0.1), (1.35, 1.2, 1.5))


class PointRobot:
    """A tool point moving between ``a`` and ``b`` [m] at up to ``V_MAX`` times the scale."""

    def __init__(self, a, b, s0: float = 0.0):
        self.a, self.b = np.asarray(a, float), np.asarray(b, float)
        self.length = float(np.linalg.norm(self.b - self.a))
        self.otg = ruckig.Ruckig(1, DT)
        self.inp = ruckig.InputParameter(1)
        self.out = ruckig.OutputParameter(1)
        self.inp.max_acceleration = [ACC]
        self.inp.max_jerk = [JERK]
        self.inp.current_position = [s0]
        self.inp.current_velocity = [0.0]
        self.inp.current_acceleration = [0.0]
        self.goal = self.length

    @property
    def position(self):
        return self.a + (self.b - self.a) * self.inp.current_position[0] / self.length

    @property
    def speed(self) -> float:
        return abs(self.inp.current_velocity[0])

    def view(self) -> RobotView:
        return RobotView(self.position, self.speed, nominal_tool_speed=V_MAX)

    def step(self, scale: float) -> None:
        inp = self.inp
        if scale * V_MAX < 1e-4:
            inp.control_interface = ruckig.ControlInterface.Velocity
            inp.target_velocity = [0.0]
        else:
            inp.control_interface = ruckig.ControlInterface.Position
            inp.max_velocity = [scale * V_MAX]
            inp.target_position = [self.goal]
            inp.target_velocity = [0.0]
        inp.target_acceleration = [0.0]
        res = self.otg.update(inp, self.out)
        assert res in (ruckig.Result.Working, ruckig.Result.Finished), res
        self.out.pass_to_input(inp)
        if inp.control_interface == ruckig.ControlInterface.Position and abs(
            inp.current_position[0] - self.goal
        ) < 1e-6 and self.speed < 1e-6:
            self.goal = 0.0 if self.goal > 0 else self.length


@pytest.fixture()
def client():
    cid = pybullet.connect(pybullet.DIRECT)
    yield cid
    pybullet.disconnect(cid)


def make_monitor(human) -> SpeedSeparationMonitor:
    return SpeedSeparationMonitor(
        [human], ZONE, braking=BrakingModel.from_limits(ACC, JERK, DT), control_period=DT, record=True
    )


def run(human, robot, monitor, duration: float):
    t = 0.0
    while t < duration:
        robot_scale = monitor(t, robot.view())
        human.step(t, DT)
        robot.step(robot_scale)
        t += DT
    return monitor.samples


def test_robot_slows_stops_and_resumes_as_a_hand_reaches_in(client):
    human = SimulatedHuman(PyBulletWorld(client, {}, {}), np.random.default_rng(3), layout=LAYOUT)
    human.command(Wait(2.0), ReachInto((1.05, 0.0, 0.40), dwell=1.5), Wait(4.0))
    robot = PointRobot((0.0, -0.8, 0.4), (0.0, 0.8, 0.4))
    mon = make_monitor(human)
    samples = run(human, robot, mon, 10.0)
    t = np.array([s.t for s in samples])
    sep = np.array([s.separation for s in samples])
    speed = np.array([s.tool_speed for s in samples])
    allowed = np.array([s.allowed_speed for s in samples])
    sp = np.array([s.protective_distance for s in samples])
    moving = speed > STANDSTILL_SPEED
    # Before the reach the robot moves; the hand comes within S_p(0) = 1.158 m of the tool.
    assert speed[t < 2.0].max() > 0.2
    assert sep.min() < 1.158
    # It slows as the hand approaches: the allowed speed falls monotonically until the stop.
    approach = (t > 2.0) & (t < t[np.argmin(sep)])
    first_stop = np.argmax((t > 2.0) & (allowed == 0.0))
    assert first_stop > 0 and all(np.diff(allowed[approach & (np.arange(len(t)) <= first_stop)]) <= 1e-9)
    # It stands still before the separation falls below the protective distance ...
    assert not np.any(moving & (sep < sp)), "moving with separation below S_p"
    assert not np.any(moving & (sep < 1.158))
    assert np.all(speed[sep < 1.158] <= STANDSTILL_SPEED)
    # ... counts one protective stop, and resumes after the hand has left.
    assert mon.report().protective_stops == 1
    assert speed[t > 8.0].max() > 0.2
    # Never above 0.25 m/s with a human in the zone.
    in_zone = np.array([s.human_in_zone for s in samples])
    assert in_zone.any() and speed[in_zone].max() <= 0.25
    rep = mon.report()
    assert rep.min_separation == pytest.approx(sep.min()) and rep.human_in_zone
    assert rep.violations == 0 and rep.min_margin > 0


def test_full_speed_without_anyone_near(client):
    far = HumanLayout(position=(5.0, 0.0, 0.0), facing=(-1.0, 0.0))
    human = SimulatedHuman(PyBulletWorld(client, {}, {}), np.random.default_rng(0), layout=far)
    robot = PointRobot((0.0, -0.8, 0.4), (0.0, 0.8, 0.4))
    samples = run(human, robot, make_monitor(human), 3.0)
    assert max(s.tool_speed for s in samples) == pytest.approx(0.96, abs=1e-3)
    assert all(s.mode == "free" for s in samples)


def test_hundred_random_reaches_into_the_workspace(client):
    """100 seeded episodes, a reach at a random moment to a random point of the workspace."""
    min_margin = np.inf
    min_sep = np.inf
    peak_in_zone = 0.0
    stops = 0
    for seed in range(100):
        rng = np.random.default_rng(seed)
        human = SimulatedHuman(PyBulletWorld(client, {}, {}), rng, layout=LAYOUT, record=False)
        while True:  # a reachable target in the robot's workspace
            target = rng.uniform((0.95, -0.6, 0.1), (1.3, 0.6, 0.7))
            if min(np.linalg.norm(target - LAYOUT.shoulder(h)) for h in ("right", "left")) < 0.79:
                break
        hand = min(("right", "left"), key=lambda h: np.linalg.norm(target - LAYOUT.shoulder(h)))
        human.command(Wait(float(rng.uniform(0.0, 3.0))),
                      ReachInto(tuple(target), float(rng.uniform(0.2, 2.0)), hand))
        y0, y1 = rng.uniform(-0.9, -0.3), rng.uniform(0.3, 0.9)
        x, z = rng.uniform(-0.4, 0.5), rng.uniform(0.1, 0.8)
        robot = PointRobot((x, y0, z), (x, y1, z), s0=float(rng.uniform(0, y1 - y0)))
        mon = make_monitor(human)
        run(human, robot, mon, 7.0)
        assert all(r.status == "succeeded" for r in human.results)
        rep = mon.report()
        assert rep.violations == 0, f"seed {seed}: moving below the protective distance"
        min_margin = min(min_margin, rep.min_margin)
        min_sep = min(min_sep, rep.min_separation)
        peak_in_zone = max(peak_in_zone, rep.peak_speed_in_zone)
        stops += rep.protective_stops
        assert rep.peak_speed_in_zone <= 0.25, f"seed {seed}: {rep.peak_speed_in_zone} m/s in the zone"
    print(f"100 episodes: min separation {min_sep:.3f} m, least margin over S_p while moving "
          f"{min_margin:.3f} m, peak tool speed in zone {peak_in_zone:.3f} m/s, stops {stops}")
    assert min_margin >= 0.0 and stops > 30
