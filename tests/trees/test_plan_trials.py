"""``cobot run PLAN`` headless on plans that need no 3rdHand data: the trial path
(``skills.placement.trials``) on a stool plan whose order the cell cannot carry out, and the
shipped bench recipe with plain boxes."""

from __future__ import annotations

import json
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
