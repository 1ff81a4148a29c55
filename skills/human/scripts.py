"""The script of each command of the simulated human (:mod:`skills.human.commands`): the phases
its hands go through (:mod:`skills.human.phases`), run by :class:`skills.human.human.SimulatedHuman`."""

from __future__ import annotations

from collections.abc import Callable
from typing import TYPE_CHECKING, Any

import numpy as np

from skills.human.commands import (
    Command,
    Drop,
    Hold,
    HumanEvent,
    Insert,
    Pick,
    Place,
    Present,
    ReachInto,
    Receive,
    Retreat,
    Wait,
)
from skills.human.frames import IDENTITY_QUAT, compose, vec3
from skills.human.phases import _Dwell, _Failed, _Script, _WaitUntil

if TYPE_CHECKING:
    from skills.human.human import SimulatedHuman

#: How close [m] a presented part must be to the waiting hand for the human to take it.
RECEIVE_CAPTURE_RADIUS = 0.06

#: Height [m] above the target from which placing and inserting descend slowly.
APPROACH_HEIGHT = 0.05


def script_for(h: SimulatedHuman, cmd: Command) -> _Script:
    """The phases of ``cmd`` (one script per command type, :data:`SCRIPTS`)."""
    return SCRIPTS[type(cmd)](h, cmd)


def _pick(h: SimulatedHuman, cmd: Pick) -> _Script:
    hand = cmd.hand
    if h.hands[hand].held:
        raise _Failed(f"{hand} hand already holds {h.hands[hand].held}")
    if cmd.part not in h.world.part_names():
        raise _Failed(f"no part {cmd.part!r}")
    part = h.world.root(cmd.part)
    if h.world.holder(part):
        raise _Failed(f"{part} is held by {h.world.holder(part)}")
    yield h._move(hand, h._grasp_point(part) + np.array([0, 0, 0.02]), lift=0.06)
    yield h._move(hand, h._grasp_point(part), width=h.timing.fine_width, min_time=0.15)
    yield h._dwell(h.timing.grasp_median)
    if h.world.holder(part):
        raise _Failed(f"{part} was taken by {h.world.holder(part)}")
    h._grasp(hand, part)
    h.events.append(HumanEvent(h.time, "picked", part, hand))
    yield h._move(hand, h.hands[hand].position + np.array([0, 0, 0.08]), min_time=0.25)


def _place(h: SimulatedHuman, cmd: Place) -> _Script:
    hand = cmd.hand
    part = h._holding(hand)
    _, q_part = h.world.pose(part)
    target = vec3(cmd.position, "Place.position") + np.array([0.0, 0.0, 0.001])
    above = target + np.array([0.0, 0.0, APPROACH_HEIGHT])
    goal = h._hand_goal_for_part(hand, above, q_part)
    yield h._move(hand, goal[0], goal[1], lift=0.06)
    goal = h._hand_goal_for_part(hand, target, q_part)
    yield h._move(hand, goal[0], goal[1], width=h.timing.fine_width, min_time=0.25)
    yield h._dwell(h.timing.release_median)
    h._let_go(hand)
    h.world.release(part)
    h.events.append(HumanEvent(h.time, "placed", part, hand, cmd.location))
    yield h._move(hand, h.hands[hand].position + np.array([0, 0, 0.08]), min_time=0.25)


def _insert(h: SimulatedHuman, cmd: Insert) -> _Script:
    hand = cmd.hand
    part = h._holding(hand)
    if cmd.onto not in h.world.part_names():
        raise _Failed(f"no part {cmd.onto!r} to insert onto")
    root = h.world.root(cmd.onto)
    r_pos, r_q = h.world.pose(root)
    target, target_q = compose(r_pos, r_q, vec3(cmd.offset, "Insert.offset"), IDENTITY_QUAT)
    above = h._hand_goal_for_part(hand, target + np.array([0, 0, APPROACH_HEIGHT]), target_q)
    yield h._move(hand, above[0], above[1], lift=0.06)
    yield h._dwell(h.timing.align_median)
    # Re-read the root: it may have been moved while the human approached.
    r_pos, r_q = h.world.pose(root)
    target, target_q = compose(r_pos, r_q, vec3(cmd.offset, "Insert.offset"), IDENTITY_QUAT)
    goal = h._hand_goal_for_part(hand, target, target_q)
    yield h._move(hand, goal[0], goal[1], width=h.timing.fine_width, min_time=0.3)
    yield h._dwell(h.timing.release_median)
    if cmd.hold_on:
        # Joined onto a part another agent holds: keep the grip, stop carrying it.
        h.world.set_pose(part, target, target_q)
        h.world.attach(part, root)
        h.hands[hand].other_holds = True
        h.events.append(HumanEvent(h.time, "inserted", part, hand, root))
        return
    h._let_go(hand)
    h.world.set_pose(part, target, target_q)
    h.world.attach(part, root)
    h.world.release(part)
    h.events.append(HumanEvent(h.time, "inserted", part, hand, root))
    yield h._move(hand, h.hands[hand].position + np.array([0, 0, 0.08]), min_time=0.25)


def _receive(h: SimulatedHuman, cmd: Receive) -> _Script:
    hand = cmd.hand
    if h.hands[hand].held:
        raise _Failed(f"{hand} hand already holds {h.hands[hand].held}")
    at = vec3(cmd.position, "Receive.position")
    yield h._move(hand, at, lift=0.03)
    found: list[str] = []

    def presented() -> bool:
        hp = h.hands[hand].position
        for p in h.world.part_names():
            if p in h.held.values():
                continue
            if np.linalg.norm(h._grasp_point(p) - hp) <= RECEIVE_CAPTURE_RADIUS:
                if not cmd.part or p == cmd.part:
                    found[:] = [p]
                    return True
        return False

    wait = _WaitUntil(presented, cmd.timeout)
    yield wait
    if wait.timed_out:
        raise _Failed(f"nothing presented at the hand within {cmd.timeout:.1f} s")
    part = h.world.root(found[0])
    # Close the hand on the part where it is.
    h.hands[hand].position = h._grasp_point(part)
    yield h._dwell(h.timing.grasp_median)
    h._grasp(hand, part)
    h.hands[hand].other_holds = True
    let_go = _WaitUntil(lambda: h.world.holder(part) is None, cmd.timeout)
    yield let_go
    h.hands[hand].other_holds = False
    if let_go.timed_out:
        h._let_go(hand)
        raise _Failed(f"the other agent did not let go of {part} within {cmd.timeout:.1f} s")
    h.events.append(HumanEvent(h.time, "received", part, hand))
    yield h._move(hand, h.layout.rest(hand) + np.array([0, 0, 0.1]), lift=0.03)


def _hold(h: SimulatedHuman, cmd: Hold) -> _Script:
    yield _Dwell(float(cmd.duration))


def _wait(h: SimulatedHuman, cmd: Wait) -> _Script:
    yield _Dwell(float(cmd.duration))


def _retreat(h: SimulatedHuman, cmd: Retreat) -> _Script:
    yield h._move(cmd.hand, h.layout.rest(cmd.hand), h._neutral, lift=0.03)


def _present(h: SimulatedHuman, cmd: Present) -> _Script:
    hand = cmd.hand
    part = h._holding(hand)
    _, q_part = h.world.pose(part)
    goal = h._hand_goal_for_part(hand, vec3(cmd.position, "Present.position"), q_part)
    yield h._move(hand, goal[0], goal[1], lift=0.04)
    h.events.append(HumanEvent(h.time, "presented", part, hand))


def _drop(h: SimulatedHuman, cmd: Drop) -> _Script:
    if h._drop_part(cmd.hand) is None:
        raise _Failed(f"{cmd.hand} hand holds nothing to drop")
    yield from ()


def _reach_into(h: SimulatedHuman, cmd: ReachInto) -> _Script:
    target = vec3(cmd.target, "ReachInto.target")
    yield h._move(cmd.hand, target, lift=0.05)
    h.events.append(HumanEvent(h.time, "reached_into", h.hands[cmd.hand].held or "", cmd.hand))
    yield _Dwell(float(cmd.dwell))
    yield h._move(cmd.hand, h.layout.rest(cmd.hand), lift=0.03)


#: The script of each command type.
SCRIPTS: dict[type, Callable[[SimulatedHuman, Any], _Script]] = {
    Pick: _pick, Place: _place, Insert: _insert, Receive: _receive, Hold: _hold, Wait: _wait,
    Retreat: _retreat, Present: _present, Drop: _drop, ReachInto: _reach_into,
}


__all__ = ["APPROACH_HEIGHT", "SCRIPTS", "RECEIVE_CAPTURE_RADIUS", "script_for"]
