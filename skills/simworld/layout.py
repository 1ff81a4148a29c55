"""Where things stand in the simulated cell.

:data:`HUMAN_LAYOUT` is the person's place in the cell as the models' locations were drawn (across
the table, hands resting close to the body).  Under the whole-body monitor the head and neck must
stay out of the robot's protective separation distance (0.42 m at rest), which that layout does
not allow (the robot's home pose is 0.39 m from the head); :func:`whole_body_layout` gives a
layout for it: the person's station farther back, the robot's parts at the robot's end of the
storage row, the fixture and the handover pose within both reaches.  It changes geometry only
(the model's states and actions stay as they are), hand-written for the models it knows
(``heater``, :data:`WHOLE_BODY_LAYOUTS`).

Any other model gets a layout derived from its locations (:func:`derived_layout`): the person's
station moved back from :data:`HUMAN_LAYOUT`'s, along the way the person faces, to at least
:data:`STATION_MIN_X` (the body beyond the table's end, where it cannot be pinched against the
top) and until the head and neck are :data:`HEAD_CLEARANCE_M` from the robot's tool and wrists
at home and from the tool above every location (:data:`TOOL_ABOVE_M`); then every location
beyond the person's reach (less :data:`~skills.simworld.parts.HUMAN_REACH_MARGIN_M`) is brought
towards the station, level, until the nearer shoulder reaches it, unless that would take it
within the head's clearance or beyond the robot's reach
(:data:`~skills.simworld.parts.ROBOT_REACH_M`), where it stays.
"""

from __future__ import annotations

import dataclasses
import functools
import math
from dataclasses import dataclass

import numpy as np

from knowledge.model import Model
from skills.human import HumanLayout
from skills.perception import SurfaceRegion

#: The person's place as the models were drawn.
HUMAN_LAYOUT = HumanLayout(rest_forward=0.10)
#: Derived layouts: the station's x at least this [m] (the table ends at 1.40 m; the torso's
#: radius and a margin beyond it) ...
STATION_MIN_X = 1.55
#: ... the head and neck this far [m] from the robot's working points: the protective
#: separation distance at rest for the head (0.42 m, ``docs/safety.md``) and 0.20 m for the
#: gripper, a carried part and the links' radii around those points ...
HEAD_CLEARANCE_M = 0.62
#: ... the tool this high [m] above a location when it works there; the station moves back in
#: steps of this [m], at most this far [m].
TOOL_ABOVE_M = 0.15
STATION_STEP_M = 0.05
STATION_MAX_BACK_M = 1.5


@dataclass(frozen=True)
class CellLayout:
    """A person's place, location positions [m] that replace the model's, the order of the
    parts laid out on each surface (robot's parts first: nearer the robot), and the surfaces as
    rectangles for perception (a long storage row reaches from the robot's end to the person's);
    ``present``: where the person brings the bottom centre of a part they hold when the robot
    mounts its part onto it [m] (within both reaches; None: the person holds it where it is);
    ``initial``: where each part of the initial state lies [m] (bottom centre x, y on its
    surface; the others as the cell lays them out in a row)."""

    human: HumanLayout
    positions: dict[str, tuple[float, float, float]]
    order: dict[str, tuple[str, ...]]
    surfaces: dict[str, SurfaceRegion]
    present: tuple[float, float, float] | None = None
    initial: dict[str, tuple[float, float]] = dataclasses.field(default_factory=dict)


WHOLE_BODY_LAYOUTS = {
    "heater": CellLayout(
        human=HumanLayout(position=(1.55, -0.15, 0.0), rest_forward=0.10),
        positions={"table": (0.93, -0.40, 0.0), "fixture": (0.92, -0.05, 0.0), "handover": (0.85, 0.30, 0.30)},
        order={"table": ("heater", "ring", "tray", "base")},
        surfaces={"table": SurfaceRegion((0.95, -0.51), (0.62, 0.29), 0.0),
                  "fixture": SurfaceRegion((0.92, -0.05), (0.32, 0.16), 0.0)},
        present=(0.85, -0.05, 0.10),
        initial={"heater": (0.55, -0.45), "ring": (0.78, -0.26), "tray": (0.86, -0.62), "base": (1.00, -0.38)},
    ),
}


@functools.lru_cache(maxsize=1)
def _robot_home_points() -> tuple[tuple[float, float, float], ...]:
    """The robot's tool point and wrist frames at home [m] (cell frame: the robot's base)."""
    from skills.cell.gripper import GRIPPER
    from skills.motion import HOME_Q, Kinematics

    kin = Kinematics(tcp_offset_m=GRIPPER.tcp_offset)
    q = np.array(HOME_Q)
    frames = [kin.fk(q)] + [kin.frame_pose(q, n) for n in ("wrist_1_link", "wrist_2_link", "wrist_3_link")]
    return tuple((float(T[0, 3]), float(T[1, 3]), float(T[2, 3])) for T in frames)


def _head_distance(human: HumanLayout, point: np.ndarray) -> float:
    """Distance [m] from ``point`` to the head's and neck's capsules (their surfaces)."""
    from skills.human.body import HEAD_RADIUS_M, NECK_RADIUS_M, BodyPart

    head = human.head()
    mid = 0.5 * (human.shoulder("right") + human.shoulder("left")) + np.array([0.0, 0.0, 0.02])
    parts = [BodyPart("head", "head", tuple(head), tuple(head), HEAD_RADIUS_M),  # type: ignore[arg-type]
             BodyPart("neck", "neck", tuple(mid), tuple(head - np.array([0.0, 0.0, HEAD_RADIUS_M + 0.01])),  # type: ignore[arg-type]
                      NECK_RADIUS_M)]
    return min(p.distance(point) for p in parts)


def derived_layout(model: Model) -> CellLayout:
    """A layout for a model without a hand-written one (see the module doc)."""
    from skills.simworld.parts import HUMAN_REACH_MARGIN_M, ROBOT_REACH_M

    located = {n: np.array(loc.position, dtype=float) for n, loc in sorted(model.locations.items())
               if loc.position is not None}
    points = [np.array(p) for p in _robot_home_points()] + [p + np.array([0.0, 0.0, TOOL_ABOVE_M])
                                                          for p in located.values()]
    human = HUMAN_LAYOUT
    fwd, _ = human._axes()
    start = np.array(human.position, dtype=float)
    back = max(0.0, (STATION_MIN_X - start[0]) / -fwd[0]) if fwd[0] < 0 else 0.0
    while back <= STATION_MAX_BACK_M:
        at = start - back * fwd
        human = dataclasses.replace(HUMAN_LAYOUT, position=(float(at[0]), float(at[1]), float(at[2])))
        if min(_head_distance(human, p) for p in points) >= HEAD_CLEARANCE_M:
            break
        back += STATION_STEP_M
    reach = human.reach - HUMAN_REACH_MARGIN_M
    positions: dict[str, tuple[float, float, float]] = {}
    for name, p in located.items():
        shoulder = min((human.shoulder(h) for h in ("right", "left")), key=lambda s: float(np.linalg.norm(p - s)))
        if float(np.linalg.norm(p - shoulder)) <= reach:
            continue
        toward = np.array([shoulder[0] - p[0], shoulder[1] - p[1], 0.0])
        level = math.sqrt(max(reach**2 - (shoulder[2] - p[2]) ** 2, 0.0))
        moved = p + toward / float(np.linalg.norm(toward)) * (float(np.linalg.norm(toward)) - level)
        if (_head_distance(human, moved + np.array([0.0, 0.0, TOOL_ABOVE_M])) >= HEAD_CLEARANCE_M
                and float(np.linalg.norm(moved[:2])) <= ROBOT_REACH_M):
            positions[name] = (round(float(moved[0]), 3), round(float(moved[1]), 3), float(moved[2]))
    return CellLayout(human, positions, {}, {})


def cell_layout(model: Model) -> CellLayout:
    """This cell's layout for ``model``: its hand-written one, else one derived from its
    locations (:func:`derived_layout`)."""
    return WHOLE_BODY_LAYOUTS.get(model.name) or derived_layout(model)


def whole_body_layout(model: Model) -> tuple[Model, HumanLayout, dict[str, SurfaceRegion]]:
    """The model with this cell's positions for the whole-body monitor, the person's place and
    the surface rectangles (none for a derived layout: perception's defaults)."""
    layout = cell_layout(model)
    if not layout.positions and not layout.order:
        return model, layout.human, {}
    locations = {n: dataclasses.replace(loc, position=layout.positions.get(n, loc.position))
                 for n, loc in model.locations.items()}
    rank = {(o, s): i for s, objs in layout.order.items() for i, o in enumerate(objs)}
    initial = tuple(sorted(model.initial_objects, key=lambda os: (os[1], rank.get(os, len(rank)), os[0])))
    return dataclasses.replace(model, locations=locations, initial_objects=initial), layout.human, layout.surfaces


__all__ = ["HEAD_CLEARANCE_M", "HUMAN_LAYOUT", "STATION_MIN_X", "TOOL_ABOVE_M", "WHOLE_BODY_LAYOUTS", "CellLayout",
           "cell_layout", "derived_layout", "whole_body_layout"]
