"""Perception on a pybullet world of the heater's parts: every step of a scripted assembly,
events, deviations, and noise that degrades to an explicit unknown state."""

from __future__ import annotations

import numpy as np
import pybullet
import pytest

from knowledge.model import load_model
from knowledge.state import ProcessState
from skills.perception import (
    Perception,
    PerceptionEvent,
    PoseNoise,
    observe_pybullet,
    perception_events,
)

MODEL = load_model("heater")
TABLE = np.array(MODEL.locations["table"].position)
FIXTURE = np.array(MODEL.locations["fixture"].position)
HUMAN_HAND = np.array([0.85, -0.2, 0.25])
GRIPPER = np.array([0.45, 0.1, 0.35])


class World:
    """The heater's parts as boxes on a pybullet client, moved as each step would."""

    def __init__(self, cid: int):
        self.cid = cid
        self.ids: dict[str, int] = {}
        self.held: dict[str, list[str]] = {}
        for i, (name, part) in enumerate(MODEL.parts.items()):
            col = pybullet.createCollisionShape(pybullet.GEOM_BOX, halfExtents=[s / 2 for s in part.size],
                                                physicsClientId=cid)
            self.ids[name] = pybullet.createMultiBody(part.mass, col, physicsClientId=cid)
            self.put(name, TABLE + np.array([-0.3 + 0.2 * i, 0.0, 0.0]))

    def put(self, name: str, bottom, yaw: float = 0.0):
        size = MODEL.parts[name].size
        q = pybullet.getQuaternionFromEuler([0, 0, yaw])
        centre = np.asarray(bottom, float) + np.array([0, 0, size[2] / 2])
        pybullet.resetBasePositionAndOrientation(self.ids[name], centre.tolist(), q, physicsClientId=self.cid)

    def insert(self, name: str, onto_root: str, compound: str, error=(0.0, 0.0, 0.0)):
        base_bottom = self.bottom(onto_root)
        self.put(name, base_bottom + np.array(MODEL.compounds[compound].offset) + np.array(error))

    def bottom(self, name: str):
        pos, _ = pybullet.getBasePositionAndOrientation(self.ids[name], physicsClientId=self.cid)
        return np.array(pos) - np.array([0, 0, MODEL.parts[name].size[2] / 2])

    def observe(self, t: float = 0.0):
        types = {n: n for n in self.ids}
        sizes = {n: MODEL.parts[n].size for n in self.ids}
        return observe_pybullet(self.cid, self.ids, types, sizes, held=self.held, t=t)


@pytest.fixture()
def world():
    cid = pybullet.connect(pybullet.DIRECT)
    yield World(cid)
    pybullet.disconnect(cid)


def scripted_assembly(w: World):
    """Yield (description, expected objects) after moving the bodies as each step would."""
    yield "start", [("base", "table"), ("heater", "table"), ("ring", "table"), ("tray", "table")]
    w.held["base"] = ["human"]
    w.put("base", HUMAN_HAND)
    yield "human picks base", [("base", "held:human"), ("heater", "table"), ("ring", "table"), ("tray", "table")]
    del w.held["base"]
    w.put("base", FIXTURE, yaw=0.03)
    yield "human places base on fixture", [("base", "fixture"), ("heater", "table"), ("ring", "table"),
                                           ("tray", "table")]
    w.held["heater"] = ["robot"]
    w.put("heater", GRIPPER)
    yield "robot picks heater", [("base", "fixture"), ("heater", "held:robot"), ("ring", "table"), ("tray", "table")]
    w.insert("heater", "base", "heater+base", error=(0.004, -0.003, 0.0))
    yield "robot inserts heater (still holding)", [("base", "fixture"), ("heater", "held:robot"),
                                                   ("ring", "table"), ("tray", "table")]
    del w.held["heater"]
    yield "robot releases heater", [("heater+base", "fixture"), ("ring", "table"), ("tray", "table")]
    w.held["ring"] = ["human"]
    w.put("ring", HUMAN_HAND)
    yield "human picks ring", [("heater+base", "fixture"), ("ring", "held:human"), ("tray", "table")]
    w.insert("ring", "base", "heater+base+ring")
    del w.held["ring"]
    yield "human inserts ring", [("heater+base+ring", "fixture"), ("tray", "table")]
    w.held["base"] = ["robot"]
    lift = np.array([0.0, 0.0, 0.2])
    for n in ("base", "heater", "ring"):
        w.put(n, w.bottom(n) + lift)
    yield "robot lifts heater+base+ring", [("heater+base+ring", "held:robot"), ("tray", "table")]
    for n in ("base", "heater", "ring"):
        w.put(n, w.bottom(n) - lift)
    del w.held["base"]
    yield "robot sets it down", [("heater+base+ring", "fixture"), ("tray", "table")]
    w.held["tray"] = ["human"]
    w.put("tray", HUMAN_HAND)
    yield "human picks tray", [("heater+base+ring", "fixture"), ("tray", "held:human")]
    w.insert("tray", "base", "heater+base+ring+tray", error=(0.0, 0.006, 0.001))
    del w.held["tray"]
    yield "human inserts tray", [("heater+base+ring+tray", "fixture")]


def test_every_step_of_a_scripted_heater_assembly(world):
    perception = Perception(MODEL)
    states = []
    for step, expected in scripted_assembly(world):
        s = perception.perceive(world.observe(len(states)))
        assert s.known, (step, s.reasons)
        assert s.objects == tuple(sorted(expected)), step
        states.append(s)
    # The converter gives the lead's process state.
    assert states[0].to_process_state(MODEL.initial_last) == ProcessState.initial(MODEL)
    final = states[-1].to_process_state({"human": "pick_and_insert", "robot": "idle"})
    assert final.objects == (("heater+base+ring+tray", "fixture"),)
    # The events between the steps.
    ev = [tuple(str(e) for e in perception_events(a, b)) for a, b in zip(states, states[1:], strict=False)]
    assert ev == [
        ("human picked base",),
        ("human placed base at fixture",),
        ("robot picked heater",),
        (),
        ("robot inserted heater onto base",),
        ("human picked ring",),
        ("human inserted ring onto heater+base",),
        ("robot picked heater+base+ring",),
        ("robot placed heater+base+ring at fixture",),
        ("human picked tray",),
        ("human inserted tray onto heater+base+ring",),
    ]
    assert isinstance(perception_events(states[0], states[1])[0], PerceptionEvent)


def test_misaligned_or_misplaced_parts_give_unknown_with_reasons(world):
    perception = Perception(MODEL)
    world.put("base", FIXTURE)
    world.insert("heater", "base", "heater+base", error=(0.02, 0.0, 0.0))  # 20 mm off
    s = perception.perceive(world.observe())
    assert not s.known and ("heater", "unknown") in s.objects
    assert any("heater+base pose" in r or "off the" in r for r in s.reasons)
    world.insert("heater", "base", "heater+base", error=(0.06, 0.0, 0.0))  # clearly off
    s = perception.perceive(world.observe())
    assert not s.known and any("neither held nor inserted" in r for r in s.reasons)
    world.insert("heater", "base", "heater+base")
    world.put("ring", (2.0, 2.0, -0.5))  # fell off the table
    s = perception.perceive(world.observe())
    assert not s.known and any("nearest surface" in r for r in s.reasons)
    assert ("heater+base", "fixture") in s.objects
    with pytest.raises(ValueError, match="unknown"):
        s.to_process_state({})


def test_noise_never_gives_a_wrong_state(world):
    """Each step of the assembly, 40 noisy looks at each noise level: the state is either
    right or flagged unknown; small noise is always right, large noise mostly unknown."""
    steps = [(d, tuple(sorted(e)), world.observe()) for d, e in scripted_assembly(world)]
    rates = {}
    for sigma in (0.0005, 0.001, 0.002, 0.004, 0.01, 0.03):
        rng = np.random.default_rng(int(sigma * 1e5))
        perception = Perception(MODEL, noise=PoseNoise(sigma, sigma * 10.0), rng=rng)
        right = unknown = 0
        for step, expected, obs in steps:
            for _ in range(40):
                s = perception.perceive(obs)
                if s.known:
                    assert s.objects == expected, (sigma, step, s.objects)
                    right += 1
                else:
                    assert s.reasons
                    unknown += 1
        rates[sigma] = right / (right + unknown)
    assert rates[0.0005] == 1.0 and rates[0.001] > 0.9
    assert rates[0.03] < 0.2
    assert all(a >= b for a, b in zip(list(rates.values()), list(rates.values())[1:], strict=False))
    print("share of right states by noise [m]:", {k: round(v, 3) for k, v in rates.items()})
