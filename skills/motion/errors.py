"""Typed errors of the motion layer.

Every error carries structured fields (what was received, what was expected) so that callers
can react without parsing messages; the message names the offending field.
"""

from __future__ import annotations

from dataclasses import dataclass


class MotionError(Exception):
    """Base class of every error raised by :mod:`skills.motion`."""


class InvalidInputError(MotionError, ValueError):
    """An input array is malformed: wrong length, NaN or infinite values, outside a range.

    Attributes:
        field: dotted name of the offending argument, e.g. ``"q_start"``.
        received: short description of what was received.
        expected: short description of what was expected.
    """

    def __init__(self, field: str, received: str, expected: str) -> None:
        self.field = field
        self.received = received
        self.expected = expected
        super().__init__(f"{field}: received {received}, expected {expected}")


class IKError(MotionError):
    """No inverse-kinematics solution within the accepted residual.

    Attributes:
        position_residual_m: best position residual reached over all seeds [m].
        rotation_residual_rad: rotation residual of that best attempt [rad].
        seeds_tried: number of seeds tried.
    """

    def __init__(
        self, position_residual_m: float, rotation_residual_rad: float, seeds_tried: int
    ) -> None:
        self.position_residual_m = position_residual_m
        self.rotation_residual_rad = rotation_residual_rad
        self.seeds_tried = seeds_tried
        super().__init__(
            "target pose out of reach: best residual "
            f"{position_residual_m * 1000.0:.2f} mm / {rotation_residual_rad * 57.29577951308232:.3f} deg "
            f"after {seeds_tried} seeds (accepted: <= 1 mm and <= 0.5 deg)"
        )


class PlanningError(MotionError):
    """A planner (toppra or ruckig) returned no trajectory.

    Attributes:
        planner: ``"toppra"`` or ``"ruckig"``.
        reason: what the planner reported.
    """

    def __init__(self, planner: str, reason: str) -> None:
        self.planner = planner
        self.reason = reason
        super().__init__(f"{planner} found no trajectory: {reason}")


@dataclass(frozen=True)
class Violation:
    """One limit violated on a sampled trajectory.

    Attributes:
        quantity: ``"position"``, ``"velocity"``, ``"acceleration"`` or ``"tool_speed"``.
        joint: joint index (None for the tool speed).
        time_s: sample time of the worst violation [s].
        value: the sampled value (rad, rad/s, rad/s^2 or m/s).
        limit: the limit it exceeded (same unit).
    """

    quantity: str
    joint: int | None
    time_s: float
    value: float
    limit: float


class LimitViolationError(MotionError):
    """A planned trajectory exceeds a limit on its samples: it is never executed.

    Attributes:
        violations: the worst violation per quantity and joint.
        planner: the planner that produced the trajectory.
    """

    def __init__(self, planner: str, violations: tuple[Violation, ...]) -> None:
        self.planner = planner
        self.violations = violations
        worst = ", ".join(
            f"{v.quantity}[{'tool' if v.joint is None else v.joint}]={v.value:.4g} > {v.limit:.4g} at t={v.time_s:.3f} s"
            for v in violations[:4]
        )
        super().__init__(f"{planner} trajectory violates {len(violations)} limit(s): {worst}")
