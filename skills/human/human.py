"""A kinematic simulated human with two hands, steppable in simulated time.

The human stands at a fixed place (:class:`HumanLayout`) and works with its two hands.  Its plan
is a queue of commands (:mod:`skills.human.commands`); :meth:`SimulatedHuman.step` advances it
by one period of simulated time and never blocks.  Each command runs as a short script of
phases (move a hand along a minimum-jerk path, dwell, wait for a condition); durations are drawn
from a seeded ``numpy.random.Generator`` (:class:`HumanTiming`).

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
from collections.abc import Callable, Generator, Mapping, Sequence
from dataclasses import dataclass, field

import numpy as np

from skills.human.commands import (
    HANDS,
    Command,
    CommandResult,
    Drop,
    Hold,
    HumanEvent,
    Insert,
    Pick,
    Place,
    ReachInto,
    Receive,
    Retreat,
    Wait,
)
from skills.human.frames import (
    IDENTITY_QUAT,
    Vec,
    compose,
    quat_conj,
    quat_from_axis_angle,
    quat_mul,
    relative,
    rotate,
    slerp,
    vec3,
)
from skills.human.world import PartWorld

#: The fastest the simulated hand ever moves [m/s]: the approach speed that ISO 13855 assumes
#: for a person beyond 0.5 m (REFERENCE.md, "Collaborative safety").  Keeping the simulated
#: hand at or below it keeps the speed and separation monitor's assumption true in simulation.
MAX_HAND_SPEED = 1.6

#: How close [m] a presented part must be to the waiting hand for the human to take it.
RECEIVE_CAPTURE_RADIUS = 0.06

#: Height [m] above the target from which placing and inserting descend slowly.
APPROACH_HEIGHT = 0.05

#: Finger aperture [m] of an open hand (thumb to index).
OPEN_APERTURE = 0.10


@dataclass(frozen=True)
class HumanTiming:
    """Seeded duration model of the human's motions.

    Reach time follows Fitts' law in Shannon form, ``T = a + b log2(D / W + 1)`` with ``D`` the
    distance [m] and ``W`` the target tolerance [m], multiplied by log-normal variability; the
    constants give 0.6-0.9 s for a 0.3-0.6 m reach, the range of MTM-1 reach times for such
    distances.  Grasp, release and fine-alignment dwell times are log-normal around the given
    medians [s].  Every duration is stretched if needed so that the hand never exceeds
    :data:`MAX_HAND_SPEED`.
    """

    fitts_a: float = 0.25
    fitts_b: float = 0.10
    target_width: float = 0.02
    fine_width: float = 0.004
    spread: float = 0.15
    grasp_median: float = 0.35
    release_median: float = 0.25
    align_median: float = 0.8
    dwell_spread: float = 0.2

    def reach(self, rng: np.random.Generator, distance: float, width: float | None = None) -> float:
        """Duration [s] of a reach over ``distance`` [m] to a target of tolerance ``width``."""
        w = self.target_width if width is None else width
        base = self.fitts_a + self.fitts_b * math.log2(distance / w + 1.0)
        return float(base * rng.lognormal(0.0, self.spread))

    def dwell(self, rng: np.random.Generator, median: float) -> float:
        """A log-normal dwell time [s] around ``median`` [s]."""
        return float(median * rng.lognormal(0.0, self.dwell_spread))


@dataclass(frozen=True)
class HumanLayout:
    """Where the human stands and how far it reaches.

    ``position`` is the point [m] on the work-surface plane in front of the chest; the human
    faces along ``facing`` (a unit vector in the xy-plane).  Shoulders sit ``shoulder_height``
    [m] above it and ``shoulder_half_width`` [m] to each side; a hand reaches at most ``reach``
    [m] from its shoulder (an arm of about 0.7 m and a lean of the torso); at rest each hand is ``rest_forward`` [m] in front of the body and
    ``rest_height`` [m] above the surface.
    """

    position: tuple[float, float, float] = (1.10, -0.15, 0.0)
    facing: tuple[float, float] = (-1.0, 0.0)
    shoulder_height: float = 0.45
    shoulder_half_width: float = 0.19
    reach: float = 0.90
    rest_forward: float = 0.22
    rest_height: float = 0.12
    head_height: float = 0.70

    def _axes(self) -> tuple[Vec, Vec]:
        fwd = np.array([self.facing[0], self.facing[1], 0.0])
        fwd = fwd / np.linalg.norm(fwd)
        right = np.array([fwd[1], -fwd[0], 0.0])  # facing x right-hand side, z up
        return fwd, right

    def shoulder(self, hand: str) -> Vec:
        """Shoulder position [m] of ``hand``."""
        fwd, right = self._axes()
        side = 1.0 if hand == "right" else -1.0
        return (
            vec3(self.position)
            + side * self.shoulder_half_width * right
            + np.array([0.0, 0.0, self.shoulder_height])
        )

    def rest(self, hand: str) -> Vec:
        """Rest position [m] of ``hand``."""
        fwd, right = self._axes()
        side = 1.0 if hand == "right" else -1.0
        return (
            vec3(self.position)
            + self.rest_forward * fwd
            + side * 0.15 * right
            + np.array([0.0, 0.0, self.rest_height])
        )

    def head(self) -> Vec:
        """Head centre [m]."""
        return vec3(self.position) + np.array([0.0, 0.0, self.head_height]) - 0.05 * self._axes()[0]

    def chest(self) -> Vec:
        """Chest centre [m]."""
        return vec3(self.position) + np.array([0.0, 0.0, self.shoulder_height - 0.12])


class _Failed(Exception):
    """Raised inside a command script to end the command as failed."""


@dataclass
class _Move:
    """Move ``hand`` to ``goal`` (position, orientation) in ``duration`` [s], arcing up by
    ``lift`` [m] half-way."""

    hand: str
    goal: tuple[Vec, Vec]
    duration: float
    lift: float = 0.0
    start: tuple[Vec, Vec] | None = None
    t0: float = 0.0


@dataclass
class _Dwell:
    duration: float
    t0: float = 0.0


@dataclass
class _WaitUntil:
    condition: Callable[[], bool]
    timeout: float
    t0: float = 0.0
    timed_out: bool = False


_Phase = _Move | _Dwell | _WaitUntil
_Script = Generator[_Phase, None, None]


@dataclass
class _Active:
    command: Command
    script: _Script
    phase: _Phase | None
    t_start: float
    resumable: bool = True


@dataclass
class _HandState:
    position: Vec
    orientation: Vec
    aperture: float = OPEN_APERTURE
    held: str | None = None
    grasp: tuple[Vec, Vec] | None = None  # part frame in the hand frame
    other_holds: bool = False  # another agent still holds the part (hand must not move it)


@dataclass
class HumanMotion:
    """Recorded motion of the human.

    ``times`` (N,) [s]; ``hand_positions[hand]`` (N, 3) [m]; ``held[hand]`` (N,) the part held
    or ``""``; ``sensors[name]`` (N, 7) rows ``x y z qw qx qy qz`` (the 3rdHand ``poses.dat``
    layout) for the finger sensors ``/human/{rh,lh}/{thumb,index,middle}``.
    """

    times: np.ndarray
    hand_positions: dict[str, np.ndarray]
    held: dict[str, np.ndarray]
    sensors: dict[str, np.ndarray] = field(default_factory=dict)


_SENSOR_PREFIX = {"right": "/human/rh/", "left": "/human/lh/"}
FINGERS: tuple[str, ...] = ("thumb", "index", "middle")


def _min_jerk(s: float) -> float:
    return s * s * s * (10.0 - 15.0 * s + 6.0 * s * s)


def _move_pose(move: _Move, tau: float) -> tuple[Vec, Vec]:
    assert move.start is not None
    p0, q0 = move.start
    p1, q1 = move.goal
    s = _min_jerk(min(max(tau, 0.0), 1.0))
    pos = p0 + (p1 - p0) * s + np.array([0.0, 0.0, move.lift * math.sin(math.pi * s)])
    return pos, slerp(q0, q1, s)


def _peak_speed_unit(p0: Vec, p1: Vec, lift: float) -> float:
    """Peak speed [m/s] of a 1-second move (speed scales with 1/duration)."""
    taus = np.linspace(0.0, 1.0, 201)
    pts = np.array([p0 + (p1 - p0) * _min_jerk(t) for t in taus])
    pts[:, 2] += lift * np.sin(np.pi * np.array([_min_jerk(t) for t in taus]))
    speeds = np.linalg.norm(np.diff(pts, axis=0), axis=1) / (taus[1] - taus[0])
    return float(speeds.max())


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
                active.script = self._script(new)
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
        self._stack.append(_Active(cmd, self._script(cmd), None, self.time))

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
                self._stack.append(_Active(cmd, self._script(cmd), None, end))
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

    def _script(self, cmd: Command) -> _Script:
        if isinstance(cmd, Pick):
            return self._pick(cmd)
        if isinstance(cmd, Place):
            return self._place(cmd)
        if isinstance(cmd, Insert):
            return self._insert(cmd)
        if isinstance(cmd, Receive):
            return self._receive(cmd)
        if isinstance(cmd, Hold):
            return self._hold(cmd)
        if isinstance(cmd, Wait):
            return self._wait(cmd)
        if isinstance(cmd, Retreat):
            return self._retreat(cmd)
        if isinstance(cmd, Drop):
            return self._drop(cmd)
        return self._reach_into(cmd)

    def _pick(self, cmd: Pick) -> _Script:
        hand = cmd.hand
        if self.hands[hand].held:
            raise _Failed(f"{hand} hand already holds {self.hands[hand].held}")
        if cmd.part not in self.world.part_names():
            raise _Failed(f"no part {cmd.part!r}")
        part = self.world.root(cmd.part)
        if self.world.holder(part):
            raise _Failed(f"{part} is held by {self.world.holder(part)}")
        yield self._move(hand, self._grasp_point(part) + np.array([0, 0, 0.02]), lift=0.06)
        yield self._move(hand, self._grasp_point(part), width=self.timing.fine_width, min_time=0.15)
        yield self._dwell(self.timing.grasp_median)
        if self.world.holder(part):
            raise _Failed(f"{part} was taken by {self.world.holder(part)}")
        self._grasp(hand, part)
        self.events.append(HumanEvent(self.time, "picked", part, hand))
        yield self._move(hand, self.hands[hand].position + np.array([0, 0, 0.08]), min_time=0.25)

    def _place(self, cmd: Place) -> _Script:
        hand = cmd.hand
        part = self._holding(hand)
        _, q_part = self.world.pose(part)
        target = vec3(cmd.position, "Place.position") + np.array([0.0, 0.0, 0.001])
        above = target + np.array([0.0, 0.0, APPROACH_HEIGHT])
        goal = self._hand_goal_for_part(hand, above, q_part)
        yield self._move(hand, goal[0], goal[1], lift=0.06)
        goal = self._hand_goal_for_part(hand, target, q_part)
        yield self._move(hand, goal[0], goal[1], width=self.timing.fine_width, min_time=0.25)
        yield self._dwell(self.timing.release_median)
        self._let_go(hand)
        self.world.release(part)
        self.events.append(HumanEvent(self.time, "placed", part, hand, cmd.location))
        yield self._move(hand, self.hands[hand].position + np.array([0, 0, 0.08]), min_time=0.25)

    def _insert(self, cmd: Insert) -> _Script:
        hand = cmd.hand
        part = self._holding(hand)
        if cmd.onto not in self.world.part_names():
            raise _Failed(f"no part {cmd.onto!r} to insert onto")
        root = self.world.root(cmd.onto)
        r_pos, r_q = self.world.pose(root)
        target, target_q = compose(r_pos, r_q, vec3(cmd.offset, "Insert.offset"), IDENTITY_QUAT)
        above = self._hand_goal_for_part(hand, target + np.array([0, 0, APPROACH_HEIGHT]), target_q)
        yield self._move(hand, above[0], above[1], lift=0.06)
        yield self._dwell(self.timing.align_median)
        # Re-read the root: it may have been moved while the human approached.
        r_pos, r_q = self.world.pose(root)
        target, target_q = compose(r_pos, r_q, vec3(cmd.offset, "Insert.offset"), IDENTITY_QUAT)
        goal = self._hand_goal_for_part(hand, target, target_q)
        yield self._move(hand, goal[0], goal[1], width=self.timing.fine_width, min_time=0.3)
        yield self._dwell(self.timing.release_median)
        if cmd.hold_on:
            # Joined onto a part another agent holds: keep the grip, stop carrying it.
            self.world.set_pose(part, target, target_q)
            self.world.attach(part, root)
            self.hands[hand].other_holds = True
            self.events.append(HumanEvent(self.time, "inserted", part, hand, root))
            return
        self._let_go(hand)
        self.world.set_pose(part, target, target_q)
        self.world.attach(part, root)
        self.world.release(part)
        self.events.append(HumanEvent(self.time, "inserted", part, hand, root))
        yield self._move(hand, self.hands[hand].position + np.array([0, 0, 0.08]), min_time=0.25)

    def _receive(self, cmd: Receive) -> _Script:
        hand = cmd.hand
        if self.hands[hand].held:
            raise _Failed(f"{hand} hand already holds {self.hands[hand].held}")
        at = vec3(cmd.position, "Receive.position")
        yield self._move(hand, at, lift=0.03)
        found: list[str] = []

        def presented() -> bool:
            hp = self.hands[hand].position
            for p in self.world.part_names():
                if p in self.held.values():
                    continue
                if np.linalg.norm(self._grasp_point(p) - hp) <= RECEIVE_CAPTURE_RADIUS:
                    if not cmd.part or p == cmd.part:
                        found[:] = [p]
                        return True
            return False

        wait = _WaitUntil(presented, cmd.timeout)
        yield wait
        if wait.timed_out:
            raise _Failed(f"nothing presented at the hand within {cmd.timeout:.1f} s")
        part = self.world.root(found[0])
        # Close the hand on the part where it is.
        self.hands[hand].position = self._grasp_point(part)
        yield self._dwell(self.timing.grasp_median)
        self._grasp(hand, part)
        self.hands[hand].other_holds = True
        let_go = _WaitUntil(lambda: self.world.holder(part) is None, cmd.timeout)
        yield let_go
        self.hands[hand].other_holds = False
        if let_go.timed_out:
            self._let_go(hand)
            raise _Failed(f"the other agent did not let go of {part} within {cmd.timeout:.1f} s")
        self.events.append(HumanEvent(self.time, "received", part, hand))
        yield self._move(hand, self.layout.rest(hand) + np.array([0, 0, 0.1]), lift=0.03)

    def _hold(self, cmd: Hold) -> _Script:
        yield _Dwell(float(cmd.duration))

    def _wait(self, cmd: Wait) -> _Script:
        yield _Dwell(float(cmd.duration))

    def _retreat(self, cmd: Retreat) -> _Script:
        yield self._move(cmd.hand, self.layout.rest(cmd.hand), self._neutral, lift=0.03)

    def _drop(self, cmd: Drop) -> _Script:
        if self._drop_part(cmd.hand) is None:
            raise _Failed(f"{cmd.hand} hand holds nothing to drop")
        yield from ()

    def _reach_into(self, cmd: ReachInto) -> _Script:
        target = vec3(cmd.target, "ReachInto.target")
        yield self._move(cmd.hand, target, lift=0.05)
        self.events.append(HumanEvent(self.time, "reached_into", self.hands[cmd.hand].held or "", cmd.hand))
        yield _Dwell(float(cmd.dwell))
        yield self._move(cmd.hand, self.layout.rest(cmd.hand), lift=0.03)
