"""The simulated human in a pybullet world: each action, each deviation, timing, records."""

from __future__ import annotations

import numpy as np
import pybullet
import pytest

from knowledge.model import load_model
from skills.human import (
    MAX_HAND_SPEED,
    Drop,
    Hold,
    Insert,
    Pick,
    Present,
    ReachInto,
    Receive,
    Retreat,
    Wait,
)
from skills.human.pybullet_world import create_human
from skills.perception import Perception, observe_pybullet, perception_events

MODEL = load_model("heater")
DT = 0.008
LOCATIONS = {n: loc.position for n, loc in MODEL.locations.items() if loc.position is not None}
START = {"base": (0.75, -0.45), "heater": (0.45, -0.45), "ring": (0.55, -0.25), "tray": (0.95, -0.30)}


class Bench:
    """A floor-level table (z = 0), the heater's parts as boxes, a human, optional robot hold."""

    def __init__(self, seed: int = 0):
        self.cid = pybullet.connect(pybullet.DIRECT)
        p = pybullet
        p.setGravity(0, 0, -9.81, physicsClientId=self.cid)
        p.setTimeStep(DT / 4, physicsClientId=self.cid)
        col = p.createCollisionShape(p.GEOM_BOX, halfExtents=[1.5, 1.5, 0.05], physicsClientId=self.cid)
        p.createMultiBody(0, col, basePosition=[0.5, 0, -0.05], physicsClientId=self.cid)
        self.ids = {}
        for name, part in MODEL.parts.items():
            col = p.createCollisionShape(p.GEOM_BOX, halfExtents=[s / 2 for s in part.size], physicsClientId=self.cid)
            x, y = START[name]
            self.ids[name] = p.createMultiBody(part.mass, col, basePosition=[x, y, part.size[2] / 2],
                                               physicsClientId=self.cid)
        self.robot_holds: set[str] = set()
        self.human = create_human(
            self.cid, self.ids, {n: MODEL.parts[n].size for n in self.ids}, np.random.default_rng(seed),
            holder=lambda part: "robot" if part in self.robot_holds else None, locations=LOCATIONS,
        )
        self.t = 0.0
        self.perception = Perception(MODEL)

    def run(self, until=None, limit: float = 30.0):
        while self.t < limit and (self.human.busy if until is None else not until()):
            self.human.step(self.t, DT)
            for _ in range(4):
                pybullet.stepSimulation(physicsClientId=self.cid)
            self.t += DT

    def run_for(self, duration: float):
        end = self.t + duration
        self.run(until=lambda: self.t >= end - 1e-9, limit=end + DT)

    def state(self):
        held = {p: [a] for p, a in self.human.holding().items()}
        for p in self.robot_holds:
            held.setdefault(p, []).append("robot")
        types = {n: n for n in self.ids}
        sizes = {n: MODEL.parts[n].size for n in self.ids}
        return self.perception.perceive(observe_pybullet(self.cid, self.ids, types, sizes, held=held, t=self.t))

    def close(self):
        pybullet.disconnect(self.cid)


@pytest.fixture()
def bench():
    b = Bench()
    yield b
    b.close()


def test_pick_place_insert_with_realistic_durations(bench):
    h = bench.human
    s0 = bench.state()
    h.command(Pick("base"), h.place_at("fixture"))
    bench.run()
    s1 = bench.state()
    h.command(Pick("ring", "left"), Insert("base", MODEL.compounds["heater+base+ring"].offset, "left"))
    # (the ring goes straight onto the base here: not a model compound, so it stays unknown)
    h.command(Retreat("left"))
    bench.run()
    assert [r.status for r in h.results] == ["succeeded"] * 5
    kinds = [(e.kind, e.part, e.target) for e in h.events]
    assert kinds == [("picked", "base", ""), ("placed", "base", "fixture"), ("picked", "ring", ""),
                     ("inserted", "ring", "base")]
    assert [str(e) for e in perception_events(s0, s1)] == ["placed base at fixture"]  # nobody seen holding it
    pick = h.results[0]
    assert 0.8 < pick.t_end - pick.t_start < 3.0  # reach, fine approach, grasp, lift
    # The base lies at the fixture, the ring on it at the offset.
    pos, _ = h.world.pose("base")
    assert np.allclose(pos[:2], LOCATIONS["fixture"][:2], atol=0.003) and abs(pos[2]) < 0.003
    ring, _ = h.world.pose("ring")
    assert np.allclose(ring - pos, MODEL.compounds["heater+base+ring"].offset, atol=0.003)
    # Never faster than the approach speed the safety layer assumes.
    m = h.motion()
    for hand in ("right", "left"):
        v = np.linalg.norm(np.diff(m.hand_positions[hand], axis=0), axis=1) / np.diff(m.times)
        assert v.max() <= MAX_HAND_SPEED + 1e-6


def test_compound_is_reported_by_perception_after_a_human_insert(bench):
    h = bench.human
    h.world.set_pose("heater", np.array([0.8, -0.1, 0.0]), np.array([0, 0, 0, 1.0]))
    h.world.set_pose("base", np.array([0.6, 0.15, 0.0]), np.array([0, 0, 0, 1.0]))
    # The human may not touch the heater; put it onto the base as the robot would, then the
    # human adds the ring.
    h.world.set_pose("heater", np.array([0.6, 0.15, 0.03]), np.array([0, 0, 0, 1.0]))
    h.world.attach("heater", "base")
    before = bench.state()
    assert ("heater+base", "fixture") in before.objects
    h.command(Pick("ring"), Insert("base", MODEL.compounds["heater+base+ring"].offset), Retreat())
    bench.run()
    after = bench.state()
    assert after.known and ("heater+base+ring", "fixture") in after.objects, after.reasons
    assert [str(e) for e in perception_events(before, after)] == ["inserted ring onto heater+base"]


def test_durations_are_seeded(bench):
    def pick_time(seed):
        b = Bench(seed)
        b.human.command(Pick("tray"))
        b.run()
        r = b.human.results[0]
        b.close()
        return r.t_end - r.t_start

    assert pick_time(5) == pick_time(5)
    assert len({round(pick_time(s), 3) for s in range(4)}) > 1


def test_receive_from_the_robot(bench):
    h = bench.human
    at = np.array(LOCATIONS["handover"])
    h.command(Receive(tuple(at), "right", timeout=10.0))
    bench.run(limit=1.5)
    assert h.busy and h.held == {}  # waiting with the hand at the handover pose
    # The robot presents the tray there (holding it), waits, then lets go.
    bench.robot_holds.add("tray")
    size = MODEL.parts["tray"].size
    h.world.set_pose("tray", at - np.array([0, 0, size[2] / 2]), np.array([0, 0, 0, 1.0]))
    bench.run(until=lambda: h.held.get("right") == "tray", limit=6.0)
    assert h.held == {"right": "tray"}
    assert ("tray", "held:human+robot") in bench.state().objects  # held by both for a moment
    bench.robot_holds.clear()
    bench.run()
    assert h.results[-1].status == "succeeded" and h.events[-1].kind == "received"
    assert ("tray", "held:human") in bench.state().objects


def test_receive_times_out_when_nothing_comes(bench):
    h = bench.human
    h.command(Receive(tuple(LOCATIONS["handover"]), timeout=2.0))
    bench.run()
    assert h.results[-1].status == "failed" and "within 2.0 s" in h.results[-1].reason


def test_hold_keeps_the_part_still(bench):
    h = bench.human
    h.command(Pick("tray"), Hold(2.0))
    bench.run(until=lambda: isinstance(h.current, Hold))
    p0, _ = h.world.pose("tray")
    bench.run()
    p1, _ = h.world.pose("tray")
    assert h.held == {"right": "tray"} and np.linalg.norm(p1 - p0) < 1e-3


def test_present_brings_the_held_part_to_the_point_and_keeps_it_there(bench):
    h = bench.human
    at = (0.80, -0.10, 0.10)
    h.command(Pick("base"), Retreat("right"), Present(at, "right"), Hold(1.0))
    bench.run(until=lambda: isinstance(h.current, Hold))
    bottom, _ = h.world.pose("base")
    assert np.linalg.norm(bottom - np.array(at)) < 1e-3, bottom  # its bottom centre at the point
    assert h.held == {"right": "base"} and [e.kind for e in h.events] == ["picked", "presented"]
    bench.run()
    assert np.linalg.norm(h.world.pose("base")[0] - np.array(at)) < 1e-3  # still there, still held
    assert h.results[2].status == "succeeded"


def test_present_without_a_part_in_the_hand_fails(bench):
    h = bench.human
    h.command(Present((0.80, -0.10, 0.10), "left"))
    bench.run()
    assert h.results[-1].status == "failed" and h.events == []


def test_deviation_take_another_part(bench):
    h = bench.human
    h.command(Pick("base"), h.place_at("fixture"))
    bench.run(limit=0.3)
    h.take_other("tray")
    bench.run()
    assert [(e.kind, e.part) for e in h.events] == [("picked", "tray"), ("placed", "tray")]
    assert ("tray", "fixture") in bench.state().objects


def test_deviation_do_nothing(bench):
    h = bench.human
    h.command(Pick("base"))
    h.do_nothing(2.0)
    bench.run()
    assert h.events == [] and isinstance(h.results[0].command, Wait)
    assert bench.state().objects == tuple(sorted((n, "table") for n in MODEL.parts))


def test_deviation_drop_a_part(bench):
    h = bench.human
    h.command(Pick("tray"), h.place_at("fixture"))
    bench.run(until=lambda: h.held and h.hand_position("right")[2] > 0.12)
    dropped = h.drop()
    assert dropped == "tray" and h.results[-1].status == "failed"
    bench.run_for(1.5)  # it falls onto the table
    pos, _ = h.world.pose("tray")
    assert pos[2] < 0.01 and h.events[-1].kind == "dropped"
    # A dropped part somewhere on the table is found on the nearest surface or reported unknown.
    s = bench.state()
    assert ("tray", "held:human") not in s.objects


def test_drop_command_and_reach_into_the_workspace(bench):
    h = bench.human
    h.command(Pick("ring"), Drop())
    bench.run()
    assert [r.status for r in h.results] == ["succeeded", "succeeded"] and h.held == {}
    target = (0.45, 0.05, 0.35)
    h.command(Wait(5.0))
    bench.run(limit=bench.t + 0.5)
    h.reach_into(target, dwell=0.5)
    seen = []
    bench.run(until=lambda: seen.append(h.hand_position("right").copy()) or not h.busy)
    assert min(np.linalg.norm(p - target) for p in seen) < 1e-3
    assert isinstance(h.results[-1].command, Wait)  # the interrupted wait carried on
    assert any(e.kind == "reached_into" for e in h.events)
    pts = h.points()
    assert set(pts) == {"head", "chest", "right_hand", "left_hand", "right_forearm", "left_forearm"}


def test_out_of_reach_fails_with_the_distance(bench):
    h = bench.human
    h.command(ReachInto((-0.5, 0.0, 0.3)))
    bench.run()
    assert h.results[-1].status == "failed" and "cannot reach" in h.results[-1].reason


def test_motion_record_has_three_finger_sensors_per_hand(bench):
    h = bench.human
    h.command(Pick("tray"), h.place_at("fixture"))
    bench.run()
    m = h.motion()
    names = sorted(m.sensors)
    assert names == sorted(f"/human/{s}/{f}" for s in ("rh", "lh") for f in ("thumb", "index", "middle"))
    n = len(m.times)
    assert all(v.shape == (n, 7) for v in m.sensors.values())
    # While holding, the thumb-index gap equals the tray's width across the grip.
    holding = m.held["right"] == "tray"
    gap = np.linalg.norm(m.sensors["/human/rh/thumb"][holding, :3] - m.sensors["/human/rh/index"][holding, :3]
                         - np.array([0, 0, 0]), axis=1)
    assert holding.any() and np.allclose(np.min(gap), np.hypot(0.08, 0.015), atol=1e-6)
    # Quaternions are unit (qw qx qy qz).
    assert np.allclose(np.linalg.norm(m.sensors["/human/lh/middle"][:, 3:], axis=1), 1.0)


def test_bad_hand_is_rejected(bench):
    with pytest.raises(ValueError, match="hand"):
        bench.human.command(Pick("tray", "third"))
    with pytest.raises(ValueError, match="unknown location"):
        bench.human.place_at("shelf")
