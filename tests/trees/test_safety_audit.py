"""The heater recipe end to end under whole-body safety (``cobot run --safety-samples``): it
reaches its final state with no violation in any trajectory record, and an auditor recomputes
the distances and allowed speeds from the audit records (URDF, the robot's enclosing capsules,
body capsules, limits file, constants) with pybullet and plain arithmetic, without the project's
code (replaying each body part's compression over the samples for the clamping bound), and checks with pybullet that the capsule distance never exceeds the distance to the
robot's own collision geometry."""

from __future__ import annotations

import csv
import io
import json
import math
import subprocess
import sys
from pathlib import Path

import pybullet
import pytest

ROOT = Path(__file__).resolve().parents[2]


def _speed_ssm(d: float, n: float, c: dict) -> float:
    """The largest v with S(v) <= d, S(v) = K (T_r + L + P) + v (T_r + L + P) + K v / a
    + v^2 / (2 a) + C + Z_d + Z_r with a = rate * n for v <= n, and with the braking time
    L + 1/rate beyond (rate: the sample's braking rate); K = 2.0 within 0.5 m, 1.6 beyond 0.5 m + the band, linear between
    (1.6 throughout where S at rest with K = 2.0 exceeds 0.5 m)."""
    t = c["reaction_time_s"] + c["braking_latency_s"] + c["control_period_s"]
    z = c["intrusion_m"] + c["human_uncertainty_m"] + c["robot_uncertainty_m"]

    def s(v: float, k: float) -> float:
        if 0 < n and v <= n:
            a = c["scale_rate_per_s"] * n
            return k * t + v * t + k * v / a + v * v / (2 * a) + z
        full = 1.0 / c["scale_rate_per_s"]
        return k * (t + full) + v * (t + full) + z

    def s_iso(v: float) -> float:
        near = s(v, c["human_speed_near_m_s"])
        return near if near <= c["human_speed_switch_m"] else max(s(v, c["human_speed_far_m_s"]), 0.5)

    if d <= s_iso(0.0):
        return 0.0
    beyond = min(max(d - c["human_speed_switch_m"], 0.0), c["human_speed_band_m"]) / c["human_speed_band_m"]
    k = c["human_speed_near_m_s"] + (c["human_speed_far_m_s"] - c["human_speed_near_m_s"]) * beyond
    if s(0.0, c["human_speed_near_m_s"]) > c["human_speed_switch_m"]:  # ISO's K = 1.6 throughout
        k = c["human_speed_far_m_s"]
    lo, hi = 0.0, 100.0
    for _ in range(80):
        mid = (lo + hi) / 2
        lo, hi = (mid, hi) if s(mid, k) <= d else (lo, mid)
    return lo


def _pfl(limits: dict, region: str, m_r: float, clamped: bool) -> float:
    row = limits[region]
    if row["contact"] != "pfl":
        return 0.0
    f = float(row["f_quasi_static_n"]) * (1.0 if clamped else float(row["transient_factor"]))
    mu = 1.0 / (1.0 / float(row["m_h_kg"]) + 1.0 / m_r)
    return f / math.sqrt(mu * float(row["k_n_per_mm"]) * 1000.0)


def _clamp(limits: dict, region: str, d: float, x: float, v: float, n: float, v_h: float, c: dict) -> float:
    """The bound on the approach component of a robot point at speed v near a clamped part:
    v_n (t + T/2) <= max(d - v_h (t + T), 0) + F_qs / k - x with t = T_r + L + P, T = v / a,
    a = rate * n (t + T on the left and T = 1/rate for n = 0 or v > n); 0 where the right side
    is <= 0.  (The part's own travel closes at most the gap d.)"""
    row = limits[region]
    rest = float(row["f_quasi_static_n"]) / (float(row["k_n_per_mm"]) * 1000.0) - x
    t = c["reaction_time_s"] + c["braking_latency_s"] + c["control_period_s"]
    if n > 0 and v <= n:
        stop = v / (c["scale_rate_per_s"] * n)
        robot = t + stop / 2
    else:
        stop = 1.0 / c["scale_rate_per_s"]
        robot = t + stop
    return max(0.0, (max(max(d, 0.0) - v_h * (t + stop), 0.0) + rest) / robot)


def _k(d: float, c: dict) -> float:
    """ISO 13855's approach speed at distance d: 2.0 m/s up to 0.5 m, then down to 1.6 m/s
    linearly over the band."""
    beyond = min(max(d - c["human_speed_switch_m"], 0.0), c["human_speed_band_m"]) / c["human_speed_band_m"]
    return c["human_speed_near_m_s"] + (c["human_speed_far_m_s"] - c["human_speed_near_m_s"]) * beyond


def _compressions(records: list, c: dict):
    """Replays the compression of every body part over the records: 0 out of contact, else the
    approach speed (signed, the sum never below 0) integrated by trapezoids from the sample
    before the contact on, over the samples in which the part is clamped; and each part's own
    approach speed: from the sample one period
    before, the rate at which the distance closes less the robot point's mean approach speed,
    >= 0 (K without such a sample).
    Yields (index, record, {part: compression}, {part: approach speed of the part})."""
    period = c["control_period_s"]
    x: dict = {}
    last: dict = {}
    before: dict = {}
    for i, rec in enumerate(records):
        if rec["fault"] is not None:
            continue
        v_h = {}
        for near in rec["nearest"]:
            part, d, u = near["part"], near["distance"], near["approach_speed"]
            prev = before.get(part)
            if prev is None or abs(rec["t"] - prev[0] - period) > 1e-5:
                v_h[part] = _k(max(d, 0.0), c)
            else:
                v_h[part] = max(0.0, -(d - prev[1]) / period - (u + prev[2]) / 2)
            before[part] = (rec["t"], d, u)
            if d > 0:
                x.pop(part, None)
            elif near["clamped"]:
                x[part] = max(0.0, x.get(part, 0.0) + 0.5 * (last.get(part, max(u, 0.0)) + u) * period)
            last[part] = u
        yield i, rec, dict(x), v_h


def _sub(u: list, v: list) -> list:
    return [u[i] - v[i] for i in range(3)]


def _dot(u: list, v: list) -> float:
    return sum(u[i] * v[i] for i in range(3))


def _capsule_distance(p1: list, q1: list, r1: float, p2: list, q2: list, r2: float) -> float:
    """Surface distance of two capsules: the segments' closest points (clamped parameters,
    refined by alternating projections, which converge for segments) less the radii."""
    d1, d2 = _sub(q1, p1), _sub(q2, p2)

    def at(p: list, d: list, s: float) -> list:
        return [p[i] + s * d[i] for i in range(3)]

    def project(x: list, p: list, d: list) -> float:
        n = _dot(d, d)
        return 0.0 if n < 1e-18 else max(0.0, min(1.0, _dot(_sub(x, p), d) / n))

    best = math.inf
    for s0 in (0.0, 0.5, 1.0):  # from several starts: the least is the distance
        s = s0
        for _ in range(200):
            t = project(at(p1, d1, s), p2, d2)
            s = project(at(p2, d2, t), p1, d1)
        t = project(at(p1, d1, s), p2, d2)
        best = min(best, math.dist(at(p1, d1, s), at(p2, d2, t)))
    return best - r1 - r2


def _link_pose(robot: int, link: int, cid: int) -> tuple:
    st = pybullet.getLinkState(robot, link, computeForwardKinematics=True, physicsClientId=cid)
    return st[4], st[5]


def _apply(pose: tuple, cap: dict) -> tuple:
    pos, orn = pose
    m = pybullet.getMatrixFromQuaternion(orn)

    def tf(v: list) -> list:
        return [pos[i] + m[3 * i] * v[0] + m[3 * i + 1] * v[1] + m[3 * i + 2] * v[2] for i in range(3)]

    return tf(cap["a"]), tf(cap["b"]), cap["radius"]


def _body_capsule(b: dict, cid: int) -> int:
    """A pybullet body of the recorded capsule of a body part."""
    a, e = b["a"], b["b"]
    length = math.dist(a, e)
    if length > 1e-9:
        shape = pybullet.createCollisionShape(pybullet.GEOM_CAPSULE, radius=b["radius"], height=length,
                                              physicsClientId=cid)
        d = [(e[i] - a[i]) / length for i in range(3)]
        axis = [-d[1], d[0], 0.0]
        s = math.sqrt(sum(x * x for x in axis))
        angle = math.acos(max(-1.0, min(1.0, d[2])))
        orn = ([x / s * math.sin(angle / 2) for x in axis] + [math.cos(angle / 2)]) if s > 1e-9 \
            else ([0, 0, 0, 1] if d[2] > 0 else [1, 0, 0, 0])
    else:
        shape = pybullet.createCollisionShape(pybullet.GEOM_SPHERE, radius=b["radius"], physicsClientId=cid)
        orn = [0, 0, 0, 1]
    mid = [(a[i] + e[i]) / 2 for i in range(3)]
    return pybullet.createMultiBody(0, shape, -1, mid, orn, physicsClientId=cid)


def test_an_auditor_recomputes_distances_and_allowed_speeds(tmp_path):
    samples = tmp_path / "samples.jsonl"
    cmd = [sys.executable, "-m", "trees.cli", "run", str(ROOT / "recipes" / "heater.yaml"), "--seed", "0",
           "--out", str(tmp_path / "out"), "--safety-samples", str(samples)]
    done = subprocess.run(cmd, cwd=ROOT, capture_output=True, text=True, timeout=900)
    assert done.returncode == 0, done.stdout[-2000:] + done.stderr[-2000:]
    log = [json.loads(x) for x in (tmp_path / "out" / "run.jsonl").read_text().splitlines()]
    trajectories = [r for r in log if r["event"] == "trajectory"]
    assert trajectories and log[-1]["status"] == "final"
    for r in trajectories:
        s = r["safety"]
        assert s["samples"] > 0 and s["violations"] == 0 and s["faults"] == 0, r
        assert s["max_speed_ratio"] <= 1.0, r
        assert r["end_s"] >= r["start_s"]
    lines = [json.loads(x) for x in samples.read_text().splitlines()]
    header, records = lines[0], lines[1:]
    assert header["record"] == "header" and len(records) > 100
    c = header["constants"]
    text = "\n".join(x for x in header["limits_file"].splitlines() if not x.startswith("#"))
    limits = {r["region"]: r for r in csv.DictReader(io.StringIO(text))}
    urdf = tmp_path / "robot.urdf"
    urdf.write_text(header["urdf"])
    cid = pybullet.connect(pybullet.DIRECT)
    try:
        robot = pybullet.loadURDF(str(urdf), useFixedBase=True, physicsClientId=cid)
        kinds = [pybullet.getJointInfo(robot, j, physicsClientId=cid)[2]
                 for j in range(pybullet.getNumJoints(robot, physicsClientId=cid))]
        arm = [j for j, k in enumerate(kinds) if k == pybullet.JOINT_REVOLUTE]
        fingers = [j for j, k in enumerate(kinds) if k == pybullet.JOINT_PRISMATIC]
        names = {pybullet.getJointInfo(robot, j, physicsClientId=cid)[12].decode(): j
                 for j in range(pybullet.getNumJoints(robot, physicsClientId=cid))}
        capsules = header["robot_capsules"]
        # the compression of every part and the clamping bound, at every sample
        clamped = 0
        distances = set(range(0, len(records), 100))  # (the distances too, at every 100th)
        sampled = set(distances)
        measured = 0
        rates = set()
        for i, rec, x, v_h in _compressions(records, c):
            # the braking the monitor took at this sample: the executor's rate, at most the
            # time scale's own
            assert 0.0 < rec["braking_rate_per_s"] <= c["scale_rate_per_s"], rec["t"]
            rates.add(rec["braking_rate_per_s"])
            c_rec = dict(c, scale_rate_per_s=rec["braking_rate_per_s"])
            for near in rec["nearest"]:
                assert near["compression_m"] == pytest.approx(x.get(near["part"], 0.0), abs=2e-6), near
                # (the distances are rounded to 1 um: 1 um / 8 ms = 0.125 mm/s per sample)
                assert near["human_approach_speed"] == pytest.approx(v_h[near["part"]], abs=3e-4), near
                if not near["clamped"] or limits[near["region"]]["contact"] != "pfl":
                    assert near["clamp_speed"] is None, near
                    continue
                clamped += 1
                measured += int(v_h[near["part"]] < c["human_speed_far_m_s"])
                if near["speed"] <= 0.005:
                    # at rest (its ratio 0); its stopping time v / a is all rounding here (v and
                    # n recorded to 1 um/s)
                    continue
                v_clamp = _clamp(limits, near["region"], near["distance"], x.get(near["part"], 0.0),
                                 near["speed"], near["nominal_speed"], v_h[near["part"]], c_rec)
                assert near["clamp_speed"] == pytest.approx(v_clamp, rel=1e-3, abs=1e-3), near
                # the point's approach component within it
                if near["approach_speed"] > 0.005:
                    assert near["approach_speed"] <= near["clamp_speed"], near
                if clamped % 25 == 1:  # the whole allowed speed below, on a share of them
                    sampled.add(i)
        assert clamped > 0  # the heater's hands at the fixture can be pinched
        assert measured > 0  # (the parts' approach speeds measured, not only K)
        assert min(rates) < c["scale_rate_per_s"]  # (the joint limits do slow some stops)
        checked = 0
        for idx in sorted(sampled):
            rec = records[idx]
            if rec["fault"] is not None:
                continue
            for j, q in zip(arm + fingers, rec["q"] + rec["finger_q"], strict=True):
                pybullet.resetJointState(robot, j, q, physicsClientId=cid)
            m_r = c["moving_mass_kg"] / 2 + rec["payload_kg"]
            by_part = {b["part"]: b for b in rec["body"]}
            for near in rec["nearest"]:
                b = by_part[near["part"]]
                # the allowed speed from the limits file and the constants alone
                v_ssm = _speed_ssm(near["distance"], near["nominal_speed"],
                                   dict(c, scale_rate_per_s=rec["braking_rate_per_s"]))
                v_pfl = _pfl(limits, near["region"], m_r, near["clamped"])
                assert near["ssm_speed"] == pytest.approx(v_ssm, abs=2e-5)
                assert near["pfl_speed"] == pytest.approx(v_pfl, abs=2e-5)
                # (the whole speed's; the approach component's clamping bound is checked above)
                if near["allowed_speed"] > 0:  # (0 also after a keep-out stop's hysteresis)
                    assert near["allowed_speed"] == pytest.approx(max(v_ssm, v_pfl), abs=2e-5)
                if near["speed"] > 0.005:
                    assert near["speed"] <= near["allowed_speed"], near
                # the distance from the URDF's link frames, the robot's capsules and the part's
                if near["distance"] >= 1.5 or idx not in distances:
                    continue
                robot_caps = [(_apply(_link_pose(robot, names[k["link"]], cid), k)) for k in capsules]
                robot_caps += [_apply((part["position"], part["orientation"]), part["capsule"])
                               for part in rec["carried"]]
                d = min(_capsule_distance(a, e, r, b["a"], b["b"], b["radius"]) for a, e, r in robot_caps)
                assert d == pytest.approx(near["distance"], abs=1e-4), near
                # ... which is never more than pybullet's distance to the robot itself (the
                # capsules enclose the links)
                body = _body_capsule(b, cid)
                pts = pybullet.getClosestPoints(robot, body, 2.0, physicsClientId=cid)
                pybullet.removeBody(body, physicsClientId=cid)
                assert d <= min(p[8] for p in pts) + 1e-4, near
                checked += 1
        assert checked > 20 and len(sampled) > len(distances)
    finally:
        pybullet.disconnect(cid)
