"""Power and force limiting and the whole-body SSM: hand-computed values from the limits file,
the speed cap at several nominal speeds, and each fail-safe case of the monitor."""

from __future__ import annotations

import math

import numpy as np
import pytest

from skills.safety.monitor import Ssm, WholeBodyMonitor
from skills.safety.pfl import (
    BODY_REGIONS_FILE,
    LimitsFileError,
    effective_robot_mass,
    load_limits,
    parse_limits,
)
from skills.safety.proximity import Proximity, RegionProximity
from skills.safety.separation import SsmParameters

LIMITS = load_limits()


def _row(region: str) -> list[str]:
    for line in BODY_REGIONS_FILE.read_text().splitlines():
        if line.startswith(region + ","):
            return line.split(",")
    raise AssertionError(region)


@pytest.mark.parametrize("region", ["hand", "lower_arm", "upper_arm", "chest", "abdomen"])
def test_transient_speed_by_hand_from_the_file(region):
    # v = F / sqrt(mu k), mu = (1/m_H + 1/m_R)^-1, m_R = 28.4/2 + 2.0 kg, F transient = 2 x F_qs.
    _, _, f_qs, factor, m_h, k, *_ = _row(region)
    m_r = 28.4 / 2 + 2.0
    mu = 1.0 / (1.0 / float(m_h) + 1.0 / m_r)
    expected = float(f_qs) * float(factor) / math.sqrt(mu * float(k) * 1000.0)
    assert LIMITS[region].max_speed(effective_robot_mass(2.0)) == pytest.approx(expected, rel=1e-12)
    # and quasi-static (clamping): half of it
    assert LIMITS[region].max_speed(effective_robot_mass(2.0), clamped=True) == pytest.approx(expected / 2)


def test_reference_table_values():
    # REFERENCE.md's transient column: hand 1.34, lower arm 1.20, upper arm 1.09, chest 0.52 m/s
    m_r = effective_robot_mass(2.0)
    assert m_r == pytest.approx(16.2)
    got = {r: round(LIMITS[r].max_speed(m_r), 2) for r in ("hand", "lower_arm", "upper_arm", "chest")}
    assert got == {"hand": 1.34, "lower_arm": 1.2, "upper_arm": 1.09, "chest": 0.52}
    assert LIMITS["head"].keep_out and LIMITS["head"].max_speed(m_r) == 0.0
    assert LIMITS["neck"].keep_out
    assert all(lim.source for lim in LIMITS.values())


def test_contact_force_model():
    lim, m_r = LIMITS["hand"], effective_robot_mass(1.0)
    mu = 1.0 / (1.0 / 0.6 + 1.0 / m_r)
    assert lim.contact_force(0.5, m_r) == pytest.approx(0.5 * math.sqrt(mu * 75000.0))
    assert lim.contact_force(0.0, m_r, penetration_m=0.002) == pytest.approx(150.0)  # k x
    # at the permissible speed the force is exactly the limit
    assert lim.contact_force(lim.max_speed(m_r), m_r) == pytest.approx(280.0)


def test_bad_limits_files_name_line_and_field(tmp_path):
    head = "region,contact,f_quasi_static_n,transient_factor,m_h_kg,k_n_per_mm,source\n"
    with pytest.raises(LimitsFileError, match=r"x\.csv:2: source"):
        parse_limits(head + "hand,pfl,140,2,0.6,75,\n", "x.csv")
    with pytest.raises(LimitsFileError, match=r"x\.csv:2: k_n_per_mm: expected a number"):
        parse_limits(head + "hand,pfl,140,2,0.6,soft,src\n", "x.csv")
    with pytest.raises(LimitsFileError, match=r"x\.csv:3: region 'hand' given twice"):
        parse_limits(head + "hand,pfl,140,2,0.6,75,a\nhand,pfl,140,2,0.6,75,b\n", "x.csv")
    with pytest.raises(LimitsFileError, match="contact: expected pfl or keep_out"):
        parse_limits(head + "hand,maybe,140,2,0.6,75,a\n", "x.csv")
    with pytest.raises(LimitsFileError, match="cannot read"):
        load_limits(tmp_path / "none.csv")


SSM = Ssm(SsmParameters(), latency=0.048, scale_rate=4.0, control_period=0.008)


def test_the_allowed_speed_is_continuous_across_the_switch_of_the_approach_speed():
    """ISO 13855's K jumps from 2.0 to 1.6 m/s at 0.5 m; the monitor takes K down linearly over
    the next 0.05 m (never below the standard's value), so the allowed speed has no step down."""
    from skills.safety.monitor import human_speed

    cell = Ssm(SsmParameters(reaction_time=0.016), latency=0.048, scale_rate=4.0, control_period=0.008)
    p = cell.params
    assert [human_speed(p, d) for d in (0.45, 0.5, 0.525, 0.55, 0.7)] == pytest.approx([2.0, 2.0, 1.8, 1.6, 1.6])
    at = [cell.speed(0.5 + k * 1e-4, 1.0) for k in range(-5, 1006)]
    assert at[0] > 0.0 and max(abs(b - a) for a, b in zip(at, at[1:], strict=False)) < 1e-3  # no jump
    assert all(b >= a for a, b in zip(at, at[1:], strict=False))  # farther: never slower
    # in the band the speed is the one of S_p with K interpolated: here K = 1.8 at 0.525 m
    t, z, v = 0.016 + 0.048 + 0.008, 0.278, cell.speed(0.525, 1.0)
    assert v > 0.0 and 1.8 * t + v * t + 1.8 * v / 4.0 + v * v / 8.0 + z == pytest.approx(0.525)
    # without the band the step at 0.5 m: 2.0 m/s just inside, 1.6 m/s just beyond
    iso = Ssm(SsmParameters(reaction_time=0.016, human_speed_band=1e-9), latency=0.048, scale_rate=4.0,
              control_period=0.008)
    assert iso.speed(0.5001, 1.0) > 1.3 * iso.speed(0.4999, 1.0)


def test_protective_distance_by_hand():
    # at rest: K (T_r + L) + C + Z_d + Z_r + K P, K = 2.0 gives 0.59 m > 0.5, so K = 1.6
    expected = 1.6 * (0.1 + 0.048) + 0.208 + 0.05 + 0.02 + 1.6 * 0.008
    d, k = SSM.protective_distance(0.0, 1.0)
    assert (d, k) == (pytest.approx(expected), 1.6)
    # at 0.5 m/s with n = 1 m/s: a = 4 m/s^2, T_s = L + v/a, S_s = v L + v^2 / (2a)
    v, a = 0.5, 4.0
    t_s = 0.048 + v / a
    expected = (1.6 * (0.1 + t_s) + v * 0.1 + v * 0.048 + v * v / (2 * a) + 0.278
                + (1.6 + v) * 0.008)
    assert SSM.protective_distance(v, 1.0)[0] == pytest.approx(expected)
    # the inverse
    assert SSM.speed(expected, 1.0) == pytest.approx(v, abs=1e-6)
    assert SSM.speed(0.4, 1.0) == 0.0
    # faster than planned (n = 0.1 m/s), the scale's full braking time L + 1/4 s bounds the stop
    v, t_full = 0.5, 0.048 + 0.25
    expected = 1.6 * (0.1 + t_full) + v * (0.1 + t_full) + 0.278 + (1.6 + v) * 0.008
    assert SSM.protective_distance(v, 0.1)[0] == pytest.approx(expected)
    assert SSM.speed(expected, 0.1) == pytest.approx(v, abs=1e-6)


def _region(part="right_hand", region="hand", d=0.3, n=1.0, speed=0.0, clamped=False, approach=0.0):
    p = np.zeros(3)
    return RegionProximity(part, region, d, "wrist_3_link", p, p, n, n, speed, approach, clamped)


PARTS = ("head", "right_hand")


def _prox(t, *regions, tool=0.5):
    return Proximity(t, tuple(regions), 1.0, tool, 0.0)


def _monitor(measure):
    return WholeBodyMonitor(measure, PARTS, LIMITS, latency=0.048, scale_rate=4.0)


@pytest.mark.parametrize("nominal", [0.2, 0.5, 1.0, 1.5])
def test_pfl_cap_at_several_nominal_speeds(nominal):
    # A hand 30 cm from the robot (well within S_p), clamped near the table: the scale keeps the
    # robot point at 96 % of the quasi-static hand speed; the head far away.  (Nearer, the robot
    # point must also be able to stop before it compresses the hand beyond F / k:
    # tests/skills/test_safety_clamping.py; at 30 cm that does not lower the scale.)
    m_r = effective_robot_mass(1.0)
    v_pfl = LIMITS["hand"].max_speed(m_r, clamped=True)
    hand = _region(d=0.30, n=nominal, clamped=True)
    mon = _monitor(lambda t, s: _prox(t, hand, _region("head", "head", d=2.0, n=nominal), tool=0.1))
    clamp = mon.clamp_speed(hand, 0.0, 2 * 0.008, commanded=True)
    assert min(1.0, 0.96 * clamp / nominal) >= min(1.0, 0.96 * v_pfl / nominal)
    mon(-0.008, None)  # (a sample before: the hand's own approach speed is measured, 0)
    scale = mon(0.0, None)
    assert scale == pytest.approx(min(1.0, 0.96 * v_pfl / nominal))
    assert mon.mode == ("pfl" if nominal * scale > mon.ssm.speed(0.30, nominal) else "free")


def test_head_near_stops_and_resumes_with_hysteresis():
    state = {"d": 0.4}
    mon = _monitor(lambda t, s: _prox(t, _region(d=1.0), _region("head", "head", d=state["d"])))
    assert mon(0.0, None) == 0.0 and mon.mode == "stopped"
    s_p0 = mon.ssm.protective_distance(0.0, 1.0)[0]
    state["d"] = s_p0 + 0.05  # beyond S_p but within the hysteresis: still stopped
    assert mon(0.008, None) == 0.0
    state["d"] = s_p0 + 0.2
    assert mon(0.016, None) > 0.0


def test_a_keep_out_stop_resumes_after_its_hold_time_beyond_s_p():
    # The robot stopped just inside S_p of the head and stands; the person stays still beyond
    # S_p at rest but within the hysteresis: the stop holds 0.5 s, then SSM's speed applies.
    state = {"d": 0.4}
    mon = _monitor(lambda t, s: _prox(t, _region(d=1.0), _region("head", "head", d=state["d"])))
    assert mon(0.0, None) == 0.0
    s_p0 = mon.ssm.protective_distance(0.0, 1.0)[0]
    state["d"] = s_p0 + 0.02
    assert mon(0.25, None) == 0.0 and mon.mode == "stopped"
    assert mon(0.5, None) > 0.0
    assert mon.scale == pytest.approx(0.96 * mon.ssm.speed(s_p0 + 0.02, 1.0) / 1.0)
    state["d"] = s_p0 - 0.01  # within S_p again: stopped again, the hold starts anew
    assert mon(0.6, None) == 0.0
    state["d"] = s_p0 + 0.02
    assert mon(0.9, None) == 0.0 and mon(1.1, None) > 0.0


@pytest.mark.parametrize("case", ["nan", "inf", "stale", "missing", "error", "wrong type"])
def test_fail_safe_cases_stop(case):
    def measure(t, s):
        if case == "error":
            raise RuntimeError("sensor gone")
        if case == "wrong type":
            return None
        d = {"nan": math.nan, "inf": math.inf}.get(case, 1.5)
        when = t - 0.008 if case == "stale" else t
        regions = [_region(d=d), _region("head", "head", d=2.0)]
        if case == "missing":
            regions = regions[1:]
        return _prox(when, *regions)

    mon = _monitor(measure)
    assert mon(0.0, None) == 0.0
    assert mon.mode == "stopped" and mon.fault
    summary = mon.trajectory_summary()
    assert summary["faults"] == 1 and summary["time_s"]["stopped"] == pytest.approx(0.008)


def test_all_clear_is_full_speed_and_nan_speed_is_not():
    mon = _monitor(lambda t, s: _prox(t, _region(d=2.0), _region("head", "head", d=2.0), tool=0.5))
    assert mon(0.0, None) == 1.0 and mon.mode == "free"
    mon = _monitor(lambda t, s: _prox(t, _region(d=2.0, n=math.nan), _region("head", "head", d=2.0)))
    assert mon(0.0, None) == 0.0


def test_speed_above_allowed_and_contact_over_limit_are_violations():
    m_r = effective_robot_mass(1.0)
    v_pfl = LIMITS["hand"].max_speed(m_r)
    # a robot point at 1.1 x the allowed hand speed at 1 cm: one violation
    mon = _monitor(lambda t, s: _prox(t, _region(d=0.01, n=2.0, speed=1.1 * v_pfl),
                                      _region("head", "head", d=2.0)))
    mon(0.0, None)
    s = mon.trajectory_summary()
    assert s["violations"] == 1 and s["max_speed_ratio"] == pytest.approx(1.1, rel=1e-3)
    # a contact closing at 0.5 m/s: counted, below the transient limit, no violation
    mon = _monitor(lambda t, s: _prox(t, _region(d=-0.001, n=0.5, speed=0.5, approach=0.5),
                                      _region("head", "head", d=2.0)))
    mon(0.0, None)
    s = mon.trajectory_summary()
    assert s["contacts"] == 1 and s["violations"] == 0
    # not clamped: the transient force v sqrt(mu k) against the transient limit 2 x 140 N
    expected = 0.5 * math.sqrt(1.0 / (1.0 / 0.6 + 1.0 / m_r) * 75000.0) / 280.0
    assert s["max_contact_force_ratio"] == pytest.approx(expected, rel=1e-5)
    # a hand closing on a standing robot (a handover): a contact without force
    mon = _monitor(lambda t, s: _prox(t, _region(d=-0.03, n=0.5), _region("head", "head", d=2.0)))
    mon(0.0, None)
    s = mon.trajectory_summary()
    assert s["contacts"] == 1 and s["max_contact_force_n"] == 0.0 and s["violations"] == 0
    # the same contact while clamped at 1.5 m/s: above the quasi-static limit
    mon = _monitor(lambda t, s: _prox(t, _region(d=-0.001, n=0.5, speed=0.3, approach=1.5, clamped=True),
                                      _region("head", "head", d=2.0)))
    mon(0.0, None)
    assert mon.trajectory_summary()["violations"] == 1
