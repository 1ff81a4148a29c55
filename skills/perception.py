"""Perception: from the simulated world to a symbolic process state.

Input is a :class:`WorldObservation` -- each part body's type and model-frame pose (bottom
centre, world frame) and who holds which body (the robot's gripper, the human's hands).
:func:`observe_pybullet` and :func:`observe_cell` take one from a pybullet client.  A
:class:`Perception` turns it into a :class:`PerceivedState`:

- a held body puts its object at ``held:AGENT``;
- a body whose pose relative to another object's root matches a compound's offset (within
  :class:`PerceptionTolerances`) is inserted: the two become that compound;
- any other object lies at the surface location under it.

Optional seeded pose noise (:class:`PoseNoise`) perturbs the observation.  Every decision is
taken with a margin of ``confidence`` standard deviations of that noise on both sides of its
threshold; a fact inside the margin is *ambiguous*, and the state is then reported as unknown
(``known=False`` with the reasons) -- never as a wrong state.  :func:`perception_events`
compares two states and names what happened (picked, placed, inserted, received).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any, Protocol

import numpy as np

from skills.human.frames import (
    Vec,
    quat,
    quat_from_axis_angle,
    quat_mul,
    vec3,
)

#: Place name of an object whose place could not be decided.
UNKNOWN_PLACE = "unknown"
HELD = "held:"


# Perception runs every control period: the frame arithmetic below is that of
# :mod:`skills.human.frames` (``rotate``, ``relative``, ``quat_mul``) term for term on plain
# floats, so the same numbers bit for bit without a small array per product.
def _mul(a: Sequence[float], b: Sequence[float]) -> tuple[float, float, float, float]:
    ax, ay, az, aw = a
    bx, by, bz, bw = b
    return (aw * bx + ax * bw + ay * bz - az * by,
            aw * by - ax * bz + ay * bw + az * bx,
            aw * bz + ax * by - ay * bx + az * bw,
            aw * bw - ax * bx - ay * by - az * bz)


def _rotated(q: Sequence[float], v: Sequence[float]) -> tuple[float, float, float]:
    """``rotate(q, v)`` (``q`` x, y, z, w)."""
    x, y, z, _ = _mul(_mul(q, (v[0], v[1], v[2], 0.0)), (-q[0], -q[1], -q[2], q[3]))
    return x, y, z


def _relative(pos_a: Vec, q_a: Vec, pos_b: Vec, q_b: Vec) -> tuple[Vec, tuple[float, float, float, float]]:
    """``relative(pos_a, q_a, pos_b, q_b)``: the pose of frame ``b`` in frame ``a``."""
    qi = (-float(q_a[0]), -float(q_a[1]), -float(q_a[2]), float(q_a[3]))
    d = pos_b - pos_a
    return np.array(_rotated(qi, (float(d[0]), float(d[1]), float(d[2])))), _mul(qi, tuple(map(float, q_b)))


@dataclass(frozen=True)
class PerceptionTolerances:
    """Thresholds of perception [m], [rad].

    ``insert_position`` / ``insert_angle``: the largest position and orientation error of an
    inserted part against its compound offset -- 15 mm and 20 deg, the 3rdHand study's limit
    beyond which a part counts as fallen (``../shared/data/3rdhand/README.md``).
    ``rest_height``: a loose part rests on a surface when its bottom is within this of the
    surface height.  ``surface_reach``: the largest horizontal distance from a surface
    location's point to a part lying there; ``surface_separation``: how much nearer that
    location must be than the next one.  ``confidence``: decision margin in noise standard
    deviations (5: a wrong decision has a probability below 2e-5 per fact).
    """

    insert_position: float = 0.015
    insert_angle: float = math.radians(20.0)
    rest_height: float = 0.015
    surface_reach: float = 0.50
    surface_separation: float = 0.05
    confidence: float = 5.0


@dataclass(frozen=True)
class PoseNoise:
    """Seeded sensor noise: ``position`` [m] standard deviation per axis, ``angle`` [rad]
    standard deviation of a rotation about a random axis."""

    position: float = 0.0
    angle: float = 0.0


@dataclass(frozen=True)
class SurfaceRegion:
    """A surface location as an axis-aligned rectangle: centre ``(x, y)`` [m], half extents
    ``(hx, hy)`` [m], surface height ``z`` [m]."""

    center: tuple[float, float]
    half_extents: tuple[float, float]
    height: float


@dataclass(frozen=True)
class BodyObservation:
    """One part body: ``name``, part ``type``, model-frame ``position`` [m] and
    ``orientation`` (x, y, z, w)."""

    name: str
    type: str
    position: Vec
    orientation: Vec


@dataclass(frozen=True)
class WorldObservation:
    """The world at time ``t`` [s]: the part bodies and ``held`` (body name -> agent names)."""

    t: float
    bodies: tuple[BodyObservation, ...]
    held: Mapping[str, tuple[str, ...]] = field(default_factory=dict)


@dataclass(frozen=True)
class PerceivedObject:
    """An object as perceived: its ``type`` (part or compound), ``place``, the body names it
    is made of (``members``), its ``root`` body and the root's position [m]."""

    type: str
    place: str
    members: tuple[str, ...]
    root: str
    position: tuple[float, float, float]


@dataclass(frozen=True)
class PerceivedState:
    """The perceived process state.

    ``objects``: sorted ``(type, place)`` pairs (place ``unknown`` where undecided), as in
    ``knowledge.state.ProcessState``; ``known``: every fact was decided; ``reasons``: why not.
    """

    t: float
    objects: tuple[tuple[str, str], ...]
    details: tuple[PerceivedObject, ...]
    known: bool
    reasons: tuple[str, ...] = ()

    @property
    def key(self) -> str:
        """Canonical string of the objects (``?`` appended when unknown)."""
        text = ",".join(f"{t}@{p}" for t, p in self.objects)
        return text if self.known else text + "?"

    def to_process_state(self, last: Mapping[str, str]) -> Any:
        """The ``knowledge.state.ProcessState`` with each agent's previous action ``last``.
        Raises ``ValueError`` (with the reasons) when the state is unknown."""
        if not self.known:
            raise ValueError("perceived state is unknown: " + "; ".join(self.reasons))
        from knowledge.state import ProcessState

        return ProcessState.make(self.objects, last)


@dataclass(frozen=True)
class PerceptionEvent:
    """What changed between two perceived states: ``kind`` is ``picked``, ``placed``,
    ``inserted``, ``received`` or ``separated``; ``agent`` who did it (``""`` if not seen),
    ``object`` the object type acted on, ``target`` the location or the object inserted onto."""

    t: float
    kind: str
    agent: str
    object: str
    target: str = ""

    def __str__(self) -> str:
        by = f"{self.agent} " if self.agent else ""
        if self.kind == "placed":
            return f"{by}placed {self.object} at {self.target}"
        if self.kind in ("inserted", "separated"):
            return f"{by}{self.kind} {self.object} {'onto' if self.kind == 'inserted' else 'from'} {self.target}"
        return f"{by}{self.kind} {self.object}"


class ModelLike(Protocol):
    """What perception reads of a knowledge model (``knowledge.model.Model`` fits)."""

    @property
    def parts(self) -> Any: ...
    @property
    def compounds(self) -> Any: ...
    @property
    def locations(self) -> Any: ...


@dataclass
class _Obj:
    type: str
    members: list[str]
    root: str
    holders: tuple[str, ...]


class Perception:
    """Turns world observations into process states for the knowledge model ``model``.

    ``surfaces`` maps surface location names to rectangles (default: the model's surface
    locations, each part going to the nearest one within ``surface_reach``); ``noise`` with
    ``rng`` perturbs every observation.
    """

    def __init__(
        self,
        model: ModelLike,
        *,
        surfaces: Mapping[str, SurfaceRegion] | None = None,
        tolerances: PerceptionTolerances | None = None,
        noise: PoseNoise | None = None,
        rng: np.random.Generator | None = None,
    ) -> None:
        self.model = model
        self.tol = tolerances or PerceptionTolerances()
        self.noise = noise or PoseNoise()
        if (self.noise.position > 0 or self.noise.angle > 0) and rng is None:
            raise ValueError("pose noise needs a seeded rng")
        self.rng = rng
        self.surfaces = dict(surfaces or {})
        self.surface_points = {
            n: vec3(loc.position, f"locations.{n}.position")
            for n, loc in model.locations.items()
            if loc.kind == "surface" and loc.position is not None
        }
        self._combine = {(c.insert, c.onto): c for c in model.compounds.values()}
        self._offsets = {k: np.asarray(c.offset, dtype=float) for k, c in self._combine.items()}
        self._heights = [float(q[2]) for q in self.surface_points.values()] or [0.0]
        self._regions = [(name, np.asarray(r.center), np.asarray(r.half_extents))
                         for name, r in sorted(self.surfaces.items())]

    # ------------------------------------------------------------------ noise
    def _noisy(self, body: BodyObservation) -> BodyObservation:
        if self.rng is None or (self.noise.position <= 0 and self.noise.angle <= 0):
            return body
        pos = body.position + self.rng.normal(0.0, self.noise.position, 3)
        axis = self.rng.normal(size=3)
        q = quat_mul(quat_from_axis_angle(axis, float(self.rng.normal(0.0, self.noise.angle))), body.orientation)
        return BodyObservation(body.name, body.type, pos, quat(q))

    # ------------------------------------------------------------------ perceive
    def perceive(self, obs: WorldObservation) -> PerceivedState:
        """The process state of ``obs``."""
        bodies = {b.name: self._noisy(b) for b in obs.bodies}
        reasons: list[str] = []
        k = self.tol.confidence
        m_pos = k * self.noise.position * math.sqrt(2.0)  # difference of two noisy positions
        m_ang = k * self.noise.angle * math.sqrt(2.0)
        objs = [
            _Obj(b.type, [b.name], b.name, tuple(sorted(obs.held.get(b.name, ()))))
            for b in sorted(bodies.values(), key=lambda b: b.name)
        ]
        offsets = self._offsets
        # Insertions, bottom-up until nothing more combines.
        ambiguous_pairs: set[tuple[str, str]] = set()
        changed = True
        while changed:
            changed = False
            for x in objs:
                matches: list[_Obj] = []
                for y in objs:
                    if y is x or (x.type, y.type) not in self._combine:
                        continue
                    if x.holders and not y.holders and self._resting(bodies[y.root]):
                        continue  # carried over an object lying on a surface: not inserted (yet)
                    comp = self._combine[(x.type, y.type)]
                    bx, by = bodies[x.root], bodies[y.root]
                    rel_p, rel_q = _relative(by.position, by.orientation, bx.position, bx.orientation)
                    gap = rel_p - offsets[(x.type, y.type)]
                    err = math.sqrt(gap.dot(gap))  # np.linalg.norm's sum, its square root
                    ang = float(2.0 * np.arccos(min(1.0, abs(rel_q[3]))))  # quat_angle(rel_q)
                    if err <= self.tol.insert_position - m_pos and ang <= self.tol.insert_angle - m_ang:
                        matches.append(y)
                    elif err < self.tol.insert_position + m_pos and ang < self.tol.insert_angle + m_ang:
                        ambiguous_pairs.add((x.root, y.root))
                        reasons.append(
                            f"{x.type} on {y.type}: {err * 1000:.1f} mm / {math.degrees(ang):.1f} deg from the "
                            f"{comp.name} pose, within the noise margin of the "
                            f"{self.tol.insert_position * 1000:.0f} mm / {math.degrees(self.tol.insert_angle):.0f} deg limit"
                        )
                if len(matches) > 1:
                    reasons.append(f"{x.type} fits onto {len(matches)} objects: " + ", ".join(m.type for m in matches))
                    continue
                if matches:
                    y = matches[0]
                    comp = self._combine[(x.type, y.type)]
                    objs.remove(x)
                    objs.remove(y)
                    # Two agents holding the two halves of a join hold the compound together.
                    holders = tuple(sorted(set(x.holders) | set(y.holders)))
                    objs.append(_Obj(comp.name, sorted(x.members + y.members), y.root, holders))
                    changed = True
                    break
        details: list[PerceivedObject] = []
        for o in objs:
            place = self._place(o, bodies, m_pos, reasons, ambiguous_pairs)
            p = bodies[o.root].position
            details.append(PerceivedObject(o.type, place, tuple(o.members), o.root, (float(p[0]), float(p[1]), float(p[2]))))
        details.sort(key=lambda d: (d.type, d.place, d.members))
        known = not reasons
        return PerceivedState(
            obs.t, tuple(sorted((d.type, d.place) for d in details)), tuple(details), known, tuple(dict.fromkeys(reasons))
        )

    def _place(
        self,
        o: _Obj,
        bodies: Mapping[str, BodyObservation],
        m_pos: float,
        reasons: list[str],
        ambiguous_pairs: set[tuple[str, str]],
    ) -> str:
        if o.holders:
            # Held by one agent, or by two at once (inside a handover or a mount).
            return HELD + "+".join(sorted(o.holders))
        margin = m_pos / math.sqrt(2.0)  # one noisy position against a fixed surface
        p = bodies[o.root].position
        name = self._surface_under(o.type, p, margin, reasons)
        if name is None:
            return UNKNOWN_PLACE
        height = self.surfaces[name].height if name in self.surfaces else float(self.surface_points[name][2])
        dz = abs(float(p[2]) - height)
        if dz <= self.tol.rest_height - margin:
            return name
        if any(o.root in pair for pair in ambiguous_pairs):
            return UNKNOWN_PLACE  # reason given already
        reasons.append(
            f"{o.type} at ({p[0]:.3f}, {p[1]:.3f}, {p[2]:.3f}) is {dz * 1000:.0f} mm off the {name} surface "
            "and neither held nor inserted"
        )
        return UNKNOWN_PLACE

    def _resting(self, body: BodyObservation) -> bool:
        """Whether a body's bottom is at the height of a surface (it lies there; a body that
        hangs below a held one is carried with it)."""
        z = float(body.position[2])
        return min(abs(z - h) for h in self._heights) <= self.tol.rest_height

    def _surface_under(self, what: str, p: Vec, margin: float, reasons: list[str]) -> str | None:
        if self.surfaces:
            inside = []
            for name, center, half in self._regions:
                gap = np.abs(p[:2] - center) - half
                if np.all(gap <= -margin):
                    inside.append(name)
                elif np.all(gap < margin):
                    reasons.append(f"{what} at ({p[0]:.3f}, {p[1]:.3f}) is on the border of the {name} surface")
                    return None
            if len(inside) == 1:
                return inside[0]
            reasons.append(f"{what} at ({p[0]:.3f}, {p[1]:.3f}) lies on {len(inside)} known surfaces")
            return None
        if not self.surface_points:
            reasons.append("the model has no surface locations")
            return None
        dists = sorted((math.sqrt(d.dot(d)), n) for n, d in  # np.linalg.norm's sum, its square root
                       ((n, p[:2] - q[:2]) for n, q in self.surface_points.items()))
        d1, name = dists[0]
        d2 = dists[1][0] if len(dists) > 1 else math.inf
        if d1 > self.tol.surface_reach - margin:
            reasons.append(f"{what} at ({p[0]:.3f}, {p[1]:.3f}) is {d1:.2f} m from the nearest surface ({name})")
            return None
        if d2 - d1 < self.tol.surface_separation + 2.0 * margin:
            reasons.append(f"{what} at ({p[0]:.3f}, {p[1]:.3f}) lies between surfaces {dists[0][1]} and {dists[1][1]}")
            return None
        return name


# ---------------------------------------------------------------------- events
def perception_events(before: PerceivedState, after: PerceivedState) -> tuple[PerceptionEvent, ...]:
    """What happened between two perceived states, object by object (by the bodies they are
    made of); objects whose place is unknown in either state give no event."""
    prev = {frozenset(d.members): d for d in before.details}
    events: list[PerceptionEvent] = []
    for d in after.details:
        key = frozenset(d.members)
        if d.place == UNKNOWN_PLACE:
            continue
        if key in prev:
            old = prev[key]
            if old.place == d.place or old.place == UNKNOWN_PLACE:
                continue
            if d.place.startswith(HELD) and old.place.startswith(HELD):
                events.append(PerceptionEvent(after.t, "received", d.place[len(HELD):], d.type, old.place[len(HELD):]))
            elif d.place.startswith(HELD):
                events.append(PerceptionEvent(after.t, "picked", d.place[len(HELD):], d.type, old.place))
            elif old.place.startswith(HELD):
                events.append(PerceptionEvent(after.t, "placed", old.place[len(HELD):], d.type, d.place))
            else:  # moved between surfaces while nobody was seen holding it
                events.append(PerceptionEvent(after.t, "placed", "", d.type, d.place))
            continue
        # A new combination: which two earlier objects make it up?
        parts = [o for k, o in prev.items() if k < key]
        for x in parts:
            for y in parts:
                if x is not y and frozenset(x.members) | frozenset(y.members) == key and y.root == d.root:
                    agent = x.place[len(HELD):] if x.place.startswith(HELD) else ""
                    events.append(PerceptionEvent(after.t, "inserted", agent, x.type, y.type))
    now = {frozenset(d.members) for d in after.details}
    for k, old in prev.items():
        if k not in now and not any(k < n for n in now):
            pieces = [after_d for after_d in after.details if frozenset(after_d.members) < k]
            if len(pieces) >= 2:
                top = [p for p in pieces if p.root != old.root]
                for p in top:
                    agent = p.place[len(HELD):] if p.place.startswith(HELD) else ""
                    events.append(PerceptionEvent(after.t, "separated", agent, p.type, old.type))
    return tuple(sorted(events, key=lambda e: (e.kind, e.object, e.agent, e.target)))


# ---------------------------------------------------------------------- observing pybullet
def observe_pybullet(
    client: Any,
    bodies: Mapping[str, int],
    types: Mapping[str, str],
    sizes: Mapping[str, Sequence[float]],
    *,
    held: Mapping[str, Sequence[str]] | None = None,
    t: float = 0.0,
    frame_offsets: Mapping[str, Sequence[float]] | None = None,
) -> WorldObservation:
    """Observe part bodies on pybullet client ``client``: ``bodies`` name -> body id,
    ``types`` name -> part type, ``sizes`` box extents [m] (the model frame is the bottom
    centre, ``frame_offsets`` [m] in the base frame, default ``(0, 0, -z/2)``), ``held`` body
    name -> agents holding it, ``t`` [s]."""
    import pybullet

    from skills.human.pybullet_world import client_id

    cid = client_id(client)
    offs = frame_offsets or {}
    out = []
    for name in sorted(bodies):
        pos, q = pybullet.getBasePositionAndOrientation(bodies[name], physicsClientId=cid)
        off = vec3(offs[name]) if name in offs else (0.0, 0.0, -0.5 * float(sizes[name][2]))
        r = _rotated(q, (float(off[0]), float(off[1]), float(off[2])))
        out.append(BodyObservation(name, types[name], np.array((pos[0] + r[0], pos[1] + r[1], pos[2] + r[2])),
                                   np.array(q, dtype=float)))
    return WorldObservation(float(t), tuple(out), {k: tuple(v) for k, v in (held or {}).items()})


def observe_cell(cell: Any, holders: Sequence[Callable[[], Mapping[str, str]]] = ()) -> WorldObservation:
    """Observe a :class:`skills.cell.Cell`: its parts, the part in the robot's gripper and the
    parts that ``holders`` (e.g. ``human.holding``, giving ``{part: agent}``) report held."""
    held: dict[str, list[str]] = {}
    if cell.held_part is not None:
        held.setdefault(cell.held_part, []).append("robot")
    for h in holders:
        for part, agent in h().items():
            held.setdefault(part, []).append(agent)
    types = {n: cell.part_types[n].name for n in cell.part_ids}
    sizes = {n: cell.part_types[n].size for n in cell.part_ids}
    return observe_pybullet(cell.client, cell.part_ids, types, sizes, held=held, t=cell.sim_time_s)


__all__ = [
    "BodyObservation",
    "PerceivedObject",
    "PerceivedState",
    "Perception",
    "PerceptionEvent",
    "PerceptionTolerances",
    "PoseNoise",
    "SurfaceRegion",
    "WorldObservation",
    "observe_cell",
    "observe_pybullet",
    "perception_events",
]
