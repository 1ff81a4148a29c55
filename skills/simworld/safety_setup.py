"""The simulated person and the whole-body safety that watches them, installed in a cell.

One mechanism for every run in the cell: recipe and policy runs (:class:`skills.simworld.SimWorld`)
and plan runs (:mod:`skills.placement`) both call :class:`CellSafety` on their
:class:`skills.cell.Cell` with the person they created.  It puts the person among the cell's
actors (stepped every control period, ``add_actor``), measures whole-body proximity
(:class:`skills.simworld.proximity.CellProximity`), governs every move with the
:class:`skills.safety.monitor.WholeBodyMonitor` (SSM and PFL per body region, ``docs/safety.md``),
optionally writes the per-control-period audit records (``--safety-samples``,
:class:`skills.simworld.audit.AuditRecorder`) and plans moves at the speed the monitor will
allow along them (:class:`skills.simworld.forecasting.CellForecast`, the cell's
``speed_forecast``).

What it needs from the run: the bodies the robot carries now (``carried``) and the commands the
person is carrying out or will carry out next (``person_commands``, for the forecast of where
the hands go).  The audit records and the forecast read the cell, the person, the monitor and
the proximity from this object.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from typing import Any

from skills.cell import CONTROL_PERIOD_S, Cell
from skills.human import SimulatedHuman
from skills.human.body import body_parts
from skills.human.collision import HumanCollisionBodies
from skills.safety.monitor import WholeBodyMonitor
from skills.safety.pfl import load_limits
from skills.safety.separation import SsmParameters
from skills.simworld.proximity import CellProximity

#: The constants of whole-body SSM in this cell: ISO 13855's approach speeds and intrusion distance,
#: REFERENCE.md's uncertainties, and the reaction time of this executor: the body model is
#: sensed at the start of a control period and the scale acts in the next (two periods, 16 ms).
#: A real cell adds its sensor's latency here.
CELL_SSM = SsmParameters(reaction_time=2 * CONTROL_PERIOD_S)
#: Called with one audit record (a dict) per control period of robot motion (``--safety-samples``).
SampleSink = Callable[[dict[str, Any]], None]


class CellSafety:
    """The person ``human`` in ``cell`` under the whole-body monitor (see the module doc).

    ``carried()``: the bodies the robot carries now (the gripped one and those joined to it);
    ``person_commands()``: the person's running command and those that follow (the forecast
    reads where they put the hands); ``safety_samples``: the audit sink, or None; ``gui``: show
    the person's capsules in the cell's window; ``add_actor``: put the person among the cell's
    actors (a caller that orders its actors and monitors itself passes False).
    """

    def __init__(self, cell: Cell, human: SimulatedHuman, carried: Callable[[], Sequence[str]],
                 person_commands: Callable[[], Sequence[Any]], *, safety_samples: SampleSink | None = None,
                 gui: bool = False, add_actor: bool = True) -> None:
        from skills.simworld.audit import AuditRecorder
        from skills.simworld.forecasting import CellForecast

        self.cell = cell
        self.human = human
        self.carried = carried
        self.person_commands = person_commands
        if add_actor:
            cell.actors.append(human)
        #: The person's capsules shown in the cell's window (``gui`` only; distances are computed
        #: from :func:`body_parts` directly).
        self.body = HumanCollisionBodies(cell.client, human, visible=True) if gui else None
        self.proximity = CellProximity(cell, lambda: body_parts(human), carried,
                                       lambda: sorted(human.held.values()))
        recorder = AuditRecorder(self, safety_samples) if safety_samples is not None else None
        self.monitor = WholeBodyMonitor(self.proximity, [p.name for p in body_parts(human)],
                                        load_limits(), params=CELL_SSM, on_sample=recorder)
        cell.monitors.append(self.monitor)
        # moves are planned at the speed this monitor will allow along them (docs/running.md)
        self.forecast = CellForecast(self)
        cell.speed_forecast = self.forecast

    def _carried_bodies(self) -> list[str]:
        """The bodies the robot carries now (for the audit records and the forecast)."""
        return list(self.carried())


__all__ = ["CELL_SSM", "CellSafety", "SampleSink"]
