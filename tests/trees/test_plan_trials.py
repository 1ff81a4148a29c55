"""``cobot run PLAN`` headless on plans that need no 3rdHand data: the trial path
(``skills.placement.trials``) on a stool plan that no order can carry out and on a bench plan
whose order the cell cannot carry out but another order can, and the shipped bench recipe
with plain boxes."""

from __future__ import annotations

import json
import math
import os
import subprocess
import sys
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[2]

LEG = """- child: /stool/{leg}
  parent: /stool/seating
  symbol: C{n}
  position_m: [{x}, {y}, {z}]
  quaternion_wxyz: [0.0, 1.0, 0.0, 0.0]
  dof:
    translation_m: [0.0, 0.0, 0.0, 0.0, 0.0, 0.0]
    rotation_rpy_rad: [0.0, 0.0, 0.0, 0.0, 0.0, 0.0]
"""


def _plan(path: Path, legs: list[tuple[str, float, float, float]]) -> Path:
    text = ("kind: plan\nversion: 1\nproduct: stool\nroot: /stool/seating\nparts:\n- name: /stool/seating\n  type: seating\n"
            + "".join(f"- name: /stool/{leg}\n  type: leg\n" for leg, *_ in legs)
            + "constraints:\n" + "".join(LEG.format(leg=leg, n=n, x=x, y=y, z=z) for n, (leg, x, y, z) in enumerate(legs, 1))
            + f"steps: [{', '.join('/stool/' + leg for leg, *_ in legs)}]\n")
    path.write_text(text, encoding="utf-8")
    return path


def test_no_order_works_orders_tried_and_exit_1(tmp_path):
    # leg2's pose is 1.5 m out from the seating, beyond the UR10's reach: no order can place it;
    # leg3's pose leaves it 6 mm short of the seat: the insert goes on until it touches
    plan = _plan(tmp_path / "stool.yaml", [("leg1", 0.0, 0.0, 0.09), ("leg2", 0.0, 0.0, -1.5),
                                           ("leg3", 0.07794, -0.006, -0.045)])
    out = tmp_path / "run"
    done = subprocess.run([sys.executable, "-m", "trees.cli", "run", str(plan), "--seed", "0", "--out", str(out),
                           "--person", "away"],
                          cwd=REPO, capture_output=True, text=True, timeout=300)
    assert done.returncode == 1, done.stderr[-2000:]
    assert "Traceback" not in done.stderr
    records = [json.loads(line) for line in (out / "run.jsonl").read_text().splitlines()]
    tried = [r for r in records if r["record"] == "orders-tried"]
    assert len(tried) == 1 and tried[0]["orders"], records[-1]
    orders = [t["order"] for t in tried[0]["orders"]]
    assert ["/stool/leg2", "/stool/leg1", "/stool/leg3"] in orders  # the failed leg tried first
    assert all(sorted(o) == ["/stool/leg1", "/stool/leg2", "/stool/leg3"] for o in orders)
    assert all("/stool/leg2 could not be placed" in t["result"] for t in tried[0]["orders"])
    assert "other order(s) tried, none assembles" in done.stderr and "trying another order (1 of at most 6)" in done.stderr
    parts = {r["part"]: r for r in records if r["record"] == "part"}
    assert parts["/stool/leg2"]["joined"] is False and parts["/stool/leg2"]["position_error_mm"] is None
    assert parts["/stool/leg1"]["joined"] and parts["/stool/leg3"]["joined"]  # the others are placed, by contact
    for leg in ("/stool/leg1", "/stool/leg3"):
        assert parts[leg]["contact_points"] > 0 and parts[leg]["contact_mm"] <= 1.0
        assert parts[leg]["settled_contact_mm"] <= 1.0 and parts[leg]["way_in"] == "the usual way"
    assert parts["/stool/leg3"]["stopped_short_mm"] == pytest.approx(-6.0, abs=1.0)  # on past the plan's pose
    assert abs(parts["/stool/leg1"]["stopped_short_mm"]) <= 0.5  # at its slot: face on face, at most nudged on


BENCH_SLOTS = {"leg1": (0.075, -0.075), "leg2": (-0.075, 0.075), "leg3": (-0.075, -0.075), "leg4": (0.075, 0.075)}


def _bench_plan(path: Path, tilt_deg: float, steps: list[str]) -> Path:
    """A bench plan (the product file's own slots, boxes) with leg1 tilted by ``tilt_deg``
    towards leg4, its neighbour 15 cm away (a rotation about the seating's x axis), and turned
    about its own axis no other way than the plan's (fixed DoF: one goal to plan)."""
    half = math.radians(180.0 - tilt_deg) / 2.0
    legs = []
    for n, (leg, (x, z)) in enumerate(BENCH_SLOTS.items(), 1):
        q = (round(math.cos(half), 5), round(math.sin(half), 5), 0.0, 0.0) if leg == "leg1" else (0.0, 1.0, 0.0, 0.0)
        free = "0.0, 0.0" if leg == "leg1" else "-3.1416, 3.1416"
        legs.append(f"- child: /bench/{leg}\n  parent: /bench/seating\n  symbol: C{n}\n  position_m: [{x}, -0.02, {z}]\n"
                    f"  quaternion_wxyz: [{q[0]}, {q[1]}, {q[2]}, {q[3]}]\n  dof:\n"
                    f"    translation_m: [0.0, 0.0, 0.0, 0.0, 0.0, 0.0]\n    rotation_rpy_rad: [0.0, 0.0, {free}, 0.0, 0.0]\n")
    text = ("kind: plan\nversion: 1\nproduct: bench\nroot: /bench/seating\nparts:\n- name: /bench/seating\n  type: seating\n"
            + "".join(f"- name: /bench/{leg}\n  type: leg\n" for leg in BENCH_SLOTS) + "constraints:\n" + "".join(legs)
            + f"steps: [{', '.join('/bench/' + s for s in steps)}]\n")
    path.write_text(text, encoding="utf-8")
    return path


def test_an_order_tried_in_the_simulator_assembles_and_becomes_the_run(tmp_path):
    """leg1 leans 13.5 deg towards leg4 (within the 20 deg tolerance).  Placed after leg4, it
    cannot come in: along its own axis, from 6 cm out, its top would pass within the planning
    scene's margins of leg4 (15 mm).  Placed before it, leg4 comes down beside leg1's top more
    than 15 mm away.  The layout's check (standing parts in each other's way from the robot's
    side) sees no conflict, so the given order is run, leg1 fails, and the first order tried in
    a scratch cell, leg1 one place earlier, assembles and is the run.  (With a lean of 12.5 deg
    the given order assembles as it is; with 14.5 deg neither order does.)"""
    plan = _bench_plan(tmp_path / "bench.yaml", 13.5, ["leg4", "leg1", "leg2", "leg3"])
    out = tmp_path / "run"
    env = dict(os.environ, COBOT_3RDHAND_DATA=str(tmp_path / "no-data"))
    done = subprocess.run([sys.executable, "-m", "trees.cli", "run", str(plan), "--seed", "0", "--out", str(out),
                           "--person", "away"], cwd=REPO, capture_output=True, text=True, timeout=300, env=env)
    assert done.returncode == 0, done.stderr[-2000:]
    assert "trying another order (1 of at most 6): /bench/leg1, /bench/leg4, /bench/leg2, /bench/leg3" in done.stderr
    records = [json.loads(line) for line in (out / "run.jsonl").read_text().splitlines()]
    order = ["/bench/leg1", "/bench/leg4", "/bench/leg2", "/bench/leg3"]
    reordered = records[0]
    assert reordered["record"] == "reordered", records[0]
    assert reordered["from"] == ["/bench/leg4", "/bench/leg1", "/bench/leg2", "/bench/leg3"]
    assert reordered["to"] == order
    assert reordered["tried"] == [{"order": order, "result": "assembles"}]
    assert reordered["why"].startswith("in the plan's order /bench/leg1 could not be placed (")
    assert "/bench/leg4" in reordered["why"] and "1 other order(s) tried in a scratch cell" in reordered["why"]
    assert not [r for r in records if r["record"] == "orders-tried"]
    # the kept run is that order's: every leg joined by contact where it was put, nothing disturbed
    parts = {r["part"]: r for r in records if r["record"] == "part"}
    assert list(parts) == order
    for p in parts.values():
        assert p["joined"] and not p["fallen"] and p["contact_points"] > 0 and p["contact_mm"] <= 1.0, p
        assert p["position_error_mm"] < 10.0, p
    assert parts["/bench/leg1"]["orientation_error_deg"] == pytest.approx(13.5, abs=1.0)  # the plan's lean, kept
    assert all(parts[leg]["orientation_error_deg"] < 1.0 for leg in order[1:])
    summary = records[-1]
    assert summary["record"] == "summary" and summary["fallen"] == []
    assert summary["knocked"] == [] and summary["penetrating"] == []
    assert f"steps reordered to {', '.join(order)}" in done.stderr


def test_the_bench_recipe_runs_in_the_cell_with_boxes_when_the_data_is_missing(tmp_path):
    """``recipes/bench.yaml`` through ``cobot run`` without the 3rdHand data (as in CI): one line
    says plain boxes are used, and the bench assembles (every leg joined by contact, exit 0)."""
    import os

    env = dict(os.environ, COBOT_3RDHAND_DATA=str(tmp_path / "no-data"))
    out = tmp_path / "run"
    done = subprocess.run([sys.executable, "-m", "trees.cli", "run", "recipes/bench.yaml", "--seed", "0", "--out", str(out),
                           "--person", "away"],
                          cwd=REPO, capture_output=True, text=True, timeout=300, env=env)
    assert "plain boxes and the product file's own slots are used" in done.stderr
    records = [json.loads(line) for line in (out / "run.jsonl").read_text().splitlines()]
    parts = [r for r in records if r["record"] == "part"]
    assert sorted(p["part"] for p in parts) == ["/bench/leg1", "/bench/leg2", "/bench/leg3", "/bench/leg4"]
    assert all(p["joined"] and not p["fallen"] and p["contact_points"] > 0 for p in parts), parts
    assert records[-1]["knocked"] == [] and records[-1]["penetrating"] == []
    assert done.returncode == 0, done.stderr[-2000:]
