"""The blocking forms of the simulated cell's motions: each drives a ``*_steps`` generator to
its end, stepping the cell after every control period."""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import NDArray

from skills.cell.types import ExecutionReport, PickPlaceResult, Steps, T

if TYPE_CHECKING:
    from skills.motion import Trajectory


class Driving:
    """The blocking motions of :class:`skills.cell.Cell` (a mixin: the cell provides the
    control period, the commands and the ``*_steps`` generators declared below)."""

    _q_cmd: NDArray[np.float64]

    if TYPE_CHECKING:
        def _control_period(self) -> None: ...
        def _send(self, q: NDArray[np.float64], dq: NDArray[np.float64]) -> None: ...
        def hold_steps(self, duration_s: float) -> Steps[None]: ...
        def execute_steps(self, traj: Trajectory) -> Steps[ExecutionReport]: ...
        def move_joints_steps(self, q_goal: NDArray[np.float64] | tuple[float, ...]) -> Steps[ExecutionReport]: ...
        def move_through_steps(self, positions: list[NDArray[np.float64]]) -> Steps[ExecutionReport]: ...
        def set_gripper_steps(self, gap_m: float) -> Steps[float]: ...
        def pick_steps(self, part: str, at: NDArray[np.float64] | tuple[float, ...] | None = None
                       ) -> Steps[PickPlaceResult]: ...
        def place_steps(self, bottom_center: NDArray[np.float64] | tuple[float, ...]) -> Steps[PickPlaceResult]: ...
        def pick_and_place_steps(self, part: str, bottom_center: NDArray[np.float64] | tuple[float, ...]
                                 ) -> Steps[PickPlaceResult]: ...

    # Every motion exists as a generator (``*_steps``) that sets the commands of one control
    # period and yields; whoever drives it runs ``step()`` after each yield.  The methods below
    # drive one to its end on their own; a runner that ticks a behaviour tree drives several
    # (the robot's and the human's) side by side, one control period per tick.

    def step(self) -> None:
        """Advance the cell by one control period: actors, then 4 physics steps."""
        self._control_period()

    def step_idle(self) -> None:
        """One control period with the arm holding its last command."""
        self._send(self._q_cmd, np.zeros(6))
        self._control_period()

    def drive(self, steps: Steps[T]) -> T:
        """Run a ``*_steps`` generator to its end, stepping the cell after each yield."""
        while True:
            try:
                next(steps)
            except StopIteration as stop:
                return stop.value  # type: ignore[no-any-return]
            self._control_period()

    def hold(self, duration_s: float) -> None:
        """Keep the arm at its last command for ``duration_s`` of sim time [s]."""
        self.drive(self.hold_steps(duration_s))

    def execute(self, traj: Trajectory) -> ExecutionReport:
        """Run a verified trajectory (see :meth:`execute_steps`)."""
        return self.drive(self.execute_steps(traj))

    def move_joints(self, q_goal: NDArray[np.float64] | tuple[float, ...]) -> ExecutionReport:
        """Point-to-point move (ruckig, verified) from the measured joints to ``q_goal`` [rad]."""
        return self.drive(self.move_joints_steps(q_goal))

    def move_through(self, positions: list[NDArray[np.float64]]) -> ExecutionReport:
        """A toppra path through TCP positions [m] (tool down)."""
        return self.drive(self.move_through_steps(positions))

    def set_gripper(self, gap_m: float) -> float:
        """Command the finger gap [m] and wait until the fingers stop; return the gap [m]."""
        return self.drive(self.set_gripper_steps(gap_m))

    def pick(self, part: str, at: NDArray[np.float64] | tuple[float, ...] | None = None) -> PickPlaceResult:
        """Pick ``part`` (see :meth:`pick_steps`)."""
        return self.drive(self.pick_steps(part, at))

    def place(self, bottom_center: NDArray[np.float64] | tuple[float, ...]) -> PickPlaceResult:
        """Place the held part (see :meth:`place_steps`)."""
        return self.drive(self.place_steps(bottom_center))

    def pick_and_place(self, part: str, bottom_center: NDArray[np.float64] | tuple[float, ...]) -> PickPlaceResult:
        """Pick ``part`` where it lies and place it at ``bottom_center`` [m]."""
        return self.drive(self.pick_and_place_steps(part, bottom_center))


__all__ = ["Driving"]
