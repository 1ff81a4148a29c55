"""A kinematic simulated human with two hands, steppable in simulated time.

The human stands at a fixed place (:class:`HumanLayout`, :mod:`skills.human.layout`) and works
with its two hands.  Its plan is a queue of commands (:mod:`skills.human.commands`);
:meth:`SimulatedHuman.step` advances it by one period of simulated time and never blocks.  Each
command runs as a short script (:mod:`skills.human.scripts`) of phases (move a hand along a
minimum-jerk path, dwell, wait for a condition: :mod:`skills.human.phases`); durations are drawn
from a seeded ``numpy.random.Generator`` (:class:`HumanTiming`).  The recorded motion is a
:class:`HumanMotion` (:mod:`skills.human.motion`).

What the rest of the system sees:

- :meth:`SimulatedHuman.points` -- the tracked body points (head, chest, each hand and each
  forearm midpoint) [m], which the speed and separation monitor reads;
- :attr:`SimulatedHuman.held` -- which part each hand holds (perception reads it);
- :attr:`SimulatedHuman.events` -- the ground truth of its actions;
- :meth:`SimulatedHuman.motion` -- the recorded hand and finger-sensor trajectories, in the
  row layout of the 3rdHand recordings, for synthetic demonstrations.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping, Sequence

import numpy as np

from skills.human.commands import (
    HANDS,
    Command,
    CommandResult,
    Hold,
    HumanEvent,
    Insert,
    Pick,
    Place,
    ReachInto,
    Receive,
    Wait,
)
from skills.human.frames import (
    Vec,
    compose,
    quat_conj,
    quat_from_axis_angle,
    quat_mul,
    relative,
    rotate,
    vec3,
)
from skills.human.layout import HumanLayout, HumanTiming
from skills.human.motion import _SENSOR_PREFIX, FINGERS, HumanMotion
from skills.human.phases import (
    OPEN_APERTURE,
    _Active,
    _Dwell,
    _Failed,
    _HandState,
    _Move,
    _move_pose,
    _peak_speed_unit,
    _Phase,
)
from skills.human.scripts import APPROACH_HEIGHT, RECEIVE_CAPTURE_RADIUS, script_for
from skills.human.world import PartWorld

#: The fastest the simulated hand ever moves [m/s]: the approach speed that ISO 13855 assumes
#: for a person beyond 0.5 m (REFERENCE.md, "Collaborative safety").  Keeping the simulated
#: hand at or below it keeps the speed and separation monitor's assumption true in simulation.
MAX_HAND_SPEED = 1.6

__all__ = [
    "APPROACH_HEIGHT",
    "FINGERS",
    "MAX_HAND_SPEED",
    "OPEN_APERTURE",
    "RECEIVE_CAPTURE_RADIUS",
    "HumanLayout",
    "HumanMotion",
    "HumanTiming",
    "SimulatedHuman",
]


class SimulatedHuman:
    """A two-handed kinematic human that carries out a queue of commands.

    ``world`` gives access to the parts; ``rng`` draws every duration; ``locations`` maps
    location names to positions [m] (for :meth:`place_at`); ``name`` is the agent name used in
    events and held states (``"human"``).  ``t0`` [s] is the simulated start time.
    """

    def __init__(
        self,
        world: PartWorld,
        rng: np.random.Generator,
        *,
        layout: HumanLayout | None = None,
        timing: HumanTiming | None = None,
        locations: Mapping[str, Sequence[float]] | None = None,
        name: str = "human",
        t0: float = 0.0,
        record: bool = True,
    ) -> None:
        self.world = world
        self.rng = rng
        self.layout = layout or HumanLayout()
        self.timing = timing or HumanTiming()
        self.locations = {k: vec3(v, f"locations.{k}") for k, v in (locations or {}).items()}
        self.name = name
        self.time = float(t0)
        self.record = record
        fwd, _ = self.layout._axes()
        # Palm down, fingers pointing where the human faces.
        yaw = math.atan2(fwd[1], fwd[0])
        self._neutral = quat_from_axis_angle((0.0, 0.0, 1.0), yaw)
        self.hands: dict[str, _HandState] = {
            h: _HandState(self.layout.rest(h), self._neutral.copy()) for h in HANDS
        }
        #: Called with the human after every step (e.g. to move its pybullet bodies).
        self.observers: list[Callable[[SimulatedHuman], None]] = []
        self._queue: list[Command] = []
        self._stack: list[_Active] = []
        self.results: list[CommandResult] = []
        self.events: list[HumanEvent] = []
        self._times: list[float] = []
        self._samples: dict[str, list[np.ndarray]] = {h: [] for h in HANDS}
        self._held_log: dict[str, list[str]] = {h: [] for h in HANDS}
        self._fingers: dict[str, list[np.ndarray]] = {
            _SENSOR_PREFIX[h] + f: [] for h in HANDS for f in FINGERS
        }
        self._sample()

    # ----------------------------------------------------------------- plan and deviations
    def command(self, *commands: Command) -> None:
        """Append commands to the plan."""
        for c in commands:
            hand = getattr(c, "hand", "right")
            if hand not in HANDS:
                raise ValueError(f"{type(c).__name__}.hand: expected one of {HANDS}, got {hand!r}")
        self._queue.extend(commands)

    def place_at(self, location: str, hand: str = "right", dx: float = 0.0, dy: float = 0.0) -> Place:
        """A :class:`Place` command for a named location (plus an xy offset [m])."""
        if location not in self.locations:
            known = ", ".join(sorted(self.locations)) or "(none)"
            raise ValueError(f"unknown location {location!r}; known: {known}")
        p = self.locations[location] + np.array([dx, dy, 0.0])
        return Place((float(p[0]), float(p[1]), float(p[2])), hand, location)

    @property
    def pending(self) -> tuple[Command, ...]:
        """Commands not yet started."""
        return tuple(self._queue)

    @property
    def busy(self) -> bool:
        """True while a command runs or waits in the queue."""
        return bool(self._stack or self._queue)

    @property
    def current(self) -> Command | None:
        """The command running now."""
        return self._stack[-1].command if self._stack else None

    def take_other(self, part: str) -> None:
        """Deviation: the next pick (running but not yet grasped, or queued) takes ``part``."""
        if self._stack and isinstance(self._stack[0].command, Pick):
            active = self._stack[0]
            hand = getattr(active.command, "hand", "right")
            if self.hands[hand].held is None:
                new = Pick(part, hand)
                active.command = new
                active.script = script_for(self, new)
                active.phase = None
                return
        for i, c in enumerate(self._queue):
            if isinstance(c, Pick):
                self._queue[i] = Pick(part, c.hand)
                return
        raise ValueError("take_other: no pick in the plan to replace")

    def do_nothing(self, duration: float) -> None:
        """Deviation: skip the next queued command and stand still for ``duration`` [s]."""
        if self._queue:
            self._queue.pop(0)
        self._queue.insert(0, Wait(duration))

    def drop(self, hand: str | None = None) -> str | None:
        """Deviation: open ``hand`` (default: whichever holds a part) now; the part falls.
        Returns the part dropped, or None.  The command that was carrying it fails."""
        dropped = self._drop_part(hand)
        if dropped is None:
            return None
        part, h = dropped
        carrying = (Pick, Place, Insert, Receive, Hold)
        for active in [a for a in self._stack if isinstance(a.command, carrying)]:
            if getattr(active.command, "hand", None) == h:
                self._stack.remove(active)
                self.results.append(
                    CommandResult(active.command, "failed", active.t_start, self.time, f"{part} dropped")
                )
        return part

    def _drop_part(self, hand: str | None) -> tuple[str, str] | None:
        hands = [hand] if hand else [h for h in HANDS if self.hands[h].held]
        for h in hands:
            part = self.hands[h].held
            if part:
                self._let_go(h)
                self.world.release(part)
                self.events.append(HumanEvent(self.time, "dropped", part, h))
                return part, h
        return None

    def reach_into(self, target: Sequence[float], dwell: float = 1.0, hand: str | None = None) -> None:
        """Deviation: now, interrupt what the human does, reach to ``target`` [m] (e.g. into
        the robot's workspace), stay ``dwell`` [s], return, then carry on."""
        if hand is None:
            free = [h for h in HANDS if self.hands[h].held is None]
            hand = free[0] if free else "right"
        t = vec3(target, "target")
        cmd = ReachInto((float(t[0]), float(t[1]), float(t[2])), dwell, hand)
        self._stack.append(_Active(cmd, script_for(self, cmd), None, self.time))

    # ----------------------------------------------------------------- observation
    @property
    def held(self) -> dict[str, str]:
        """Part held by each hand that holds one: ``{hand: part}``."""
        return {h: s.held for h, s in self.hands.items() if s.held}

    def holding(self) -> dict[str, str]:
        """``{part: agent name}`` for every part this human holds (for perception)."""
        return {p: self.name for p in self.held.values()}

    def share(self, part: str) -> None:
        """Another agent now holds what a hand holds (a part was joined onto it): the hand
        keeps its grip but stops carrying the part, until a :class:`Drop` lets go."""
        for hs in self.hands.values():
            if hs.held is not None and self.world.root(hs.held) == self.world.root(part):
                hs.other_holds = True

    def hand_position(self, hand: str) -> Vec:
        """Current position [m] of ``hand`` (its grasp point)."""
        return self.hands[hand].position.copy()

    def points(self) -> dict[str, Vec]:
        """Tracked body points [m]: ``head``, ``chest``, ``{hand}_hand``, ``{hand}_forearm``."""
        pts = {"head": self.layout.head(), "chest": self.layout.chest()}
        for h in HANDS:
            p = self.hands[h].position
            pts[f"{h}_hand"] = p.copy()
            pts[f"{h}_forearm"] = 0.5 * (p + self.layout.shoulder(h))
        return pts

    def motion(self) -> HumanMotion:
        """The recorded hand and finger-sensor trajectories so far."""
        return HumanMotion(
            times=np.array(self._times),
            hand_positions={h: np.array(v) for h, v in self._samples.items()},
            held={h: np.array(v) for h, v in self._held_log.items()},
            sensors={k: np.array(v) for k, v in self._fingers.items()},
        )

    # ----------------------------------------------------------------- stepping
    def step(self, t: float, dt: float) -> None:
        """Advance to simulated time ``t + dt`` [s].  Never blocks."""
        end = t + dt
        self.time = end
        guard = 0
        while True:
            guard += 1
            if guard > 1000:
                raise RuntimeError("human: a command script makes no progress")
            if not self._stack:
                if not self._queue:
                    break
                cmd = self._queue.pop(0)
                self._stack.append(_Active(cmd, script_for(self, cmd), None, end))
            active = self._stack[-1]
            if active.phase is None and not self._advance(active, end):
                continue
            phase = active.phase
            assert phase is not None
            if self._run_phase(phase, end):
                active.phase = None  # finished: take the next phase at once
                continue
            break
        self._carry()
        self._sample()
        for observer in self.observers:
            observer(self)

    def _advance(self, active: _Active, now: float) -> bool:
        """Start the next phase of ``active``; False if the command ended."""
        try:
            phase = next(active.script)
        except StopIteration:
            self._finish(active, "succeeded", "")
            return False
        except _Failed as exc:
            self._finish(active, "failed", str(exc))
            return False
        self._start_phase(phase, now)
        active.phase = phase
        return True

    def _finish(self, active: _Active, status: str, reason: str) -> None:
        self._stack.remove(active)
        self.results.append(CommandResult(active.command, status, active.t_start, self.time, reason))
        if self._stack:  # an interrupted command resumes: replan its current move
            below = self._stack[-1]
            if below.phase is not None:
                self._start_phase(below.phase, self.time)

    def _start_phase(self, phase: _Phase, now: float) -> None:
        phase.t0 = now
        if isinstance(phase, _Move):
            hs = self.hands[phase.hand]
            phase.start = (hs.position.copy(), hs.orientation.copy())

    def _run_phase(self, phase: _Phase, now: float) -> bool:
        """Apply ``phase`` at time ``now``; True when it is over."""
        if isinstance(phase, _Move):
            tau = (now - phase.t0) / phase.duration if phase.duration > 0 else 1.0
            hs = self.hands[phase.hand]
            if not hs.other_holds:
                hs.position, hs.orientation = _move_pose(phase, tau)
            return tau >= 1.0
        if isinstance(phase, _Dwell):
            return now - phase.t0 >= phase.duration
        if phase.condition():
            return True
        if now - phase.t0 >= phase.timeout:
            phase.timed_out = True
            return True
        return False

    def _carry(self) -> None:
        for hs in self.hands.values():
            if hs.held and hs.grasp and not hs.other_holds:
                pos, q = compose(hs.position, hs.orientation, *hs.grasp)
                self.world.set_pose(hs.held, pos, q)

    def _sample(self) -> None:
        if not self.record:
            return
        self._times.append(self.time)
        for h in HANDS:
            hs = self.hands[h]
            self._samples[h].append(hs.position.copy())
            self._held_log[h].append(hs.held or "")
            q = hs.orientation
            q_wxyz = np.array([q[3], q[0], q[1], q[2]])
            half = hs.aperture / 2.0
            side = 1.0 if h == "right" else -1.0
            local = {
                "thumb": np.array([0.0, -side * half, 0.0]),
                "index": np.array([0.015, side * half, 0.0]),
                "middle": np.array([-0.015, side * half, 0.0]),
            }
            for f in FINGERS:
                p = hs.position + rotate(q, local[f])
                self._fingers[_SENSOR_PREFIX[h] + f].append(np.concatenate([p, q_wxyz]))

    # ----------------------------------------------------------------- scripts
    def _move(self, hand: str, goal_pos: Vec, goal_q: Vec | None = None, *, lift: float = 0.0,
              width: float | None = None, min_time: float = 0.0) -> _Move:
        hs = self.hands[hand]
        goal_q = hs.orientation if goal_q is None else goal_q
        if np.linalg.norm(goal_pos - self.layout.shoulder(hand)) > self.layout.reach + 1e-9:
            raise _Failed(
                f"{hand} hand cannot reach ({goal_pos[0]:.3f}, {goal_pos[1]:.3f}, {goal_pos[2]:.3f}):"
                f" {np.linalg.norm(goal_pos - self.layout.shoulder(hand)):.3f} m from the shoulder,"
                f" reach {self.layout.reach:.2f} m"
            )
        dist = float(np.linalg.norm(goal_pos - hs.position))
        duration = max(min_time, self.timing.reach(self.rng, dist, width)) if dist > 1e-6 else max(min_time, 0.05)
        peak = _peak_speed_unit(hs.position, goal_pos, lift)
        duration = max(duration, peak / (0.98 * MAX_HAND_SPEED))
        return _Move(hand, (goal_pos.copy(), goal_q.copy()), duration, lift)

    def _dwell(self, median: float) -> _Dwell:
        return _Dwell(self.timing.dwell(self.rng, median))

    def _grasp(self, hand: str, part: str) -> None:
        hs = self.hands[hand]
        pos, q = self.world.pose(part)
        hs.grasp = relative(hs.position, hs.orientation, pos, q)
        hs.held = part
        size = self.world.part_size(part)
        hs.aperture = float(min(size[0], size[1]))

    def _let_go(self, hand: str) -> None:
        hs = self.hands[hand]
        hs.held = None
        hs.grasp = None
        hs.aperture = OPEN_APERTURE
        hs.other_holds = False

    def _grasp_point(self, part: str) -> Vec:
        pos, q = self.world.pose(part)
        size = self.world.part_size(part)
        return pos + rotate(q, np.array([0.0, 0.0, 0.5 * size[2]]))

    def _hand_goal_for_part(self, hand: str, part_pos: Vec, part_q: Vec) -> tuple[Vec, Vec]:
        """Hand pose that puts the held part's frame at (``part_pos``, ``part_q``)."""
        hs = self.hands[hand]
        assert hs.grasp is not None
        g_pos, g_q = hs.grasp
        hand_q = quat_mul(part_q, quat_conj(g_q))
        return part_pos - rotate(hand_q, g_pos), hand_q

    def _holding(self, hand: str) -> str:
        part = self.hands[hand].held
        if part is None:
            raise _Failed(f"{hand} hand holds nothing")
        return part
