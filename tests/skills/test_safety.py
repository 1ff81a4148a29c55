"""The SSM maths against hand-computed values (REFERENCE.md examples)."""

from __future__ import annotations

import math

import pytest

from skills.safety import (
    BrakingModel,
    CollaborativeZone,
    SpeedSeparationMonitor,
    SsmParameters,
    intrusion_distance,
    protective_separation_distance,
    robot_view,
)

# REFERENCE.md: T_r = 0.1 s, T_s = 0.45 s, Z_d = 0.05 m, Z_r = 0.02 m, C = 0.208 m.
REF = SsmParameters(reaction_time=0.1, stopping_time=0.45, human_uncertainty=0.05, robot_uncertainty=0.02)


def test_intrusion_distance_iso13855():
    assert intrusion_distance(0.040) == pytest.approx(0.208)
    assert intrusion_distance(0.014) == pytest.approx(0.0)
    assert intrusion_distance(0.010) == 0.0
    assert intrusion_distance(0.070) == pytest.approx(0.850)
    with pytest.raises(ValueError, match="detection resolution"):
        intrusion_distance(-1.0)


def test_protective_distance_at_full_speed_is_1_48_m():
    sp = protective_separation_distance(1.0, REF)
    # by hand: 1.6 * 0.55 + 1.0 * 0.1 + 1.0 * 0.45 / 2 + 0.208 + 0.05 + 0.02
    assert sp.human == pytest.approx(0.88)
    assert sp.robot_reaction == pytest.approx(0.1)
    assert sp.robot_stopping == pytest.approx(0.225)
    assert sp.total == pytest.approx(1.483)
    assert round(sp.total, 2) == 1.48
    assert sp.human_speed == 1.6


def test_protective_distance_at_reduced_speed_is_1_24_m():
    sp = protective_separation_distance(0.25, REF)
    assert sp.total == pytest.approx(0.88 + 0.025 + 0.05625 + 0.278)
    assert round(sp.total, 2) == 1.24


def test_human_speed_2_m_s_when_the_distance_is_short():
    # A fast, finely sensing robot: with K = 2.0 the distance stays under 0.5 m.
    quick = SsmParameters(reaction_time=0.05, stopping_time=0.1, detection_resolution=0.014,
                          human_uncertainty=0.0, robot_uncertainty=0.0)
    sp = protective_separation_distance(0.1, quick)
    assert sp.human_speed == 2.0
    assert sp.total == pytest.approx(2.0 * 0.15 + 0.1 * 0.05 + 0.1 * 0.1 / 2)


def test_human_speed_floor_of_half_a_metre():
    # With K = 2.0 it exceeds 0.5 m, with K = 1.6 it falls below: ISO 13855 keeps 0.5 m.
    p = SsmParameters(reaction_time=0.1, stopping_time=0.2, detection_resolution=0.014,
                      human_uncertainty=0.0, robot_uncertainty=0.0)
    sp = protective_separation_distance(0.5, p)  # 2.0*0.3 + 0.05 + 0.05 = 0.7 > 0.5; 1.6: 0.58
    assert sp.human_speed == 1.6 and sp.total == pytest.approx(0.58)
    sp = protective_separation_distance(0.0, p)  # 2.0*0.3 = 0.6 > 0.5; 1.6*0.3 = 0.48 < 0.5
    assert sp.total == pytest.approx(0.5)


def test_bad_inputs_name_the_field():
    with pytest.raises(ValueError, match="robot_speed"):
        protective_separation_distance(math.nan)
    with pytest.raises(ValueError, match="SsmParameters.stopping_time"):
        SsmParameters(stopping_time=-1.0)
    with pytest.raises(ValueError, match="reduced_tool_speed"):
        SsmParameters(reduced_tool_speed=2.0)
    with pytest.raises(ValueError, match="BrakingModel.deceleration"):
        BrakingModel(deceleration=0.0)
    with pytest.raises(ValueError, match="upper corner"):
        CollaborativeZone((0, 0, 0), (-1, 1, 1))
    with pytest.raises(TypeError, match="no tool position"):
        robot_view({"tool_speed": 0.1})


def test_required_separation_and_its_inverse():
    mon = SpeedSeparationMonitor([], params=REF, braking=BrakingModel(latency=0.1, deceleration=2.5),
                                 control_period=0.008)
    lam = 0.108
    # standing still: S_p(0) + K * (latency + one period)
    assert mon.stop_distance == pytest.approx(1.158 + 1.6 * lam)
    for v in (0.0, 0.1, 0.24, 0.5, 0.96):
        by_hand = (protective_separation_distance(v, REF).total + 1.6 * (lam + v / 2.5) + v * lam
                   + v * v / 5.0)
        assert mon.required_separation(v) == pytest.approx(by_hand)
        if v > 0:
            assert mon.speed_for_separation(by_hand) == pytest.approx(v)
    assert mon.speed_for_separation(1.0) == 0.0


def test_zone_speed_ramp():
    zone = CollaborativeZone((0, 0, 0), (1, 1, 1))
    mon = SpeedSeparationMonitor([], zone, braking=BrakingModel(latency=0.1, deceleration=2.5))
    assert zone.contains((0.5, 0.5, 0.5)) and zone.distance((2, 0.5, 0.5)) == pytest.approx(1.0)
    assert mon.speed_for_zone(0.0) == pytest.approx(0.24)
    # Outside: from this speed the robot brakes to 0.24 m/s before a person at 1.6 m/s arrives.
    d = 0.5
    v = mon.speed_for_zone(d)
    assert 0.108 + (v - 0.24) / 2.5 == pytest.approx(d / 1.6)


def test_braking_model_from_jerk_limits():
    b = BrakingModel.from_limits(acceleration=2.5, jerk=50.0, control_period=0.008)
    assert b.latency == pytest.approx(0.108)
    assert b.stopping_distance(1.0) == pytest.approx(0.108 + 0.2)
    assert b.stopping_time(1.0) == pytest.approx(0.508)
