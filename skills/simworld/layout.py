"""Where things stand in the simulated cell.

:data:`HUMAN_LAYOUT` is the person's place in the cell as the models' locations were drawn (across
the table, hands resting close to the body).  Under the whole-body monitor the head and neck must
stay out of the robot's protective separation distance (0.42 m at rest), which that layout does
not allow (the robot's home pose is 0.39 m from the head); :func:`whole_body_layout` gives a
layout for it: the person's station farther back, the robot's parts at the robot's end of the
storage row, the fixture and the handover pose within both reaches.  It changes geometry only
(the model's states and actions stay as they are), for the models it knows (``heater``).
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

from knowledge.model import Model
from skills.human import HumanLayout
from skills.perception import SurfaceRegion

#: The person's place as the models were drawn.
HUMAN_LAYOUT = HumanLayout(rest_forward=0.10)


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


def cell_layout(model: Model) -> CellLayout:
    """This cell's layout for ``model`` (:data:`HUMAN_LAYOUT` and the model's own positions for
    a model without one here)."""
    return WHOLE_BODY_LAYOUTS.get(model.name) or CellLayout(HUMAN_LAYOUT, {}, {}, {})


def whole_body_layout(model: Model) -> tuple[Model, HumanLayout, dict[str, SurfaceRegion]]:
    """The model with this cell's positions for the whole-body monitor, the person's place and
    the surface rectangles (the model, :data:`HUMAN_LAYOUT` and none for a model without a
    layout here)."""
    layout = WHOLE_BODY_LAYOUTS.get(model.name)
    if layout is None:
        return model, HUMAN_LAYOUT, {}
    locations = {n: dataclasses.replace(loc, position=layout.positions.get(n, loc.position))
                 for n, loc in model.locations.items()}
    rank = {(o, s): i for s, objs in layout.order.items() for i, o in enumerate(objs)}
    initial = tuple(sorted(model.initial_objects, key=lambda os: (os[1], rank.get(os, len(rank)), os[0])))
    return dataclasses.replace(model, locations=locations, initial_objects=initial), layout.human, layout.surfaces


__all__ = ["HUMAN_LAYOUT", "WHOLE_BODY_LAYOUTS", "CellLayout", "cell_layout", "whole_body_layout"]
