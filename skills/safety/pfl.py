"""Power and force limiting (PFL): the permissible robot speed per body region.

The transient-contact model of ISO/TS 15066 Annex A (now ISO 10218-2:2025): a contact between a
robot of effective mass ``m_R`` and a body region of effective mass ``m_H`` and spring constant
``k`` at relative speed ``v`` transfers the energy ``E = mu v^2 / 2`` with the reduced mass
``mu = (1/m_H + 1/m_R)^-1``; the region's peak force is ``F = v sqrt(mu k)``.  The largest
permissible relative speed for a force limit ``F_max`` is therefore

    v_max = F_max / sqrt(mu k)

with ``F_max`` the transient limit (``transient_factor`` x the quasi-static one) where the region
is free to move away, and the quasi-static limit itself where it can be clamped (pinched
between the robot or its part and the table, a fixture or another part).  A clamped region
must also never be compressed beyond ``F_qs / k`` (:attr:`BodyRegionLimit.allowed_compression_m`):
the monitor bounds the robot's speed so that it can stop within that
(:meth:`skills.safety.monitor.Ssm.stopping_speed`).  Head and neck are
``keep_out``: no contact at all (speed 0 near them is left to SSM's protective stop).

The robot's effective mass is the standard's simple model ``m_R = M/2 + m_payload`` with
``M`` the mass of the moving links (:data:`UR10_MOVING_MASS_KG`) and the payload the gripper and
the carried part.

The limits come from a data file (:data:`BODY_REGIONS_FILE`), one row per body region, each
with its source.  These are design values and test oracles, not certified ones.
"""

from __future__ import annotations

import csv
import io
import math
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path

#: The body-region limits shipped with the project (``region,contact,f_quasi_static_n,...``).
BODY_REGIONS_FILE = Path(__file__).with_name("body_regions.csv")
#: Mass [kg] of the UR10's moving links (UR's published physical parameters, REFERENCE.md).
UR10_MOVING_MASS_KG = 28.4
#: Contact kinds of the data file.
PFL, KEEP_OUT = "pfl", "keep_out"
_COLUMNS = ("region", "contact", "f_quasi_static_n", "transient_factor", "m_h_kg", "k_n_per_mm", "source")


class LimitsFileError(ValueError):
    """A body-region limits file is malformed (the message names file, line and field)."""


@dataclass(frozen=True)
class BodyRegionLimit:
    """One row of the limits file.  Forces [N], mass [kg], spring constant [N/mm]; the numbers
    are None for a ``keep_out`` region."""

    region: str
    contact: str
    f_quasi_static_n: float | None
    transient_factor: float | None
    m_h_kg: float | None
    k_n_per_mm: float | None
    source: str

    @property
    def keep_out(self) -> bool:
        return self.contact == KEEP_OUT

    def force_limit(self, clamped: bool) -> float:
        """The force limit [N]: quasi-static where the region can be clamped, else transient."""
        if self.keep_out or self.f_quasi_static_n is None or self.transient_factor is None:
            return 0.0
        return self.f_quasi_static_n if clamped else self.f_quasi_static_n * self.transient_factor

    @property
    def allowed_compression_m(self) -> float:
        """The compression [m] at which a clamped region's spring force ``k x`` reaches the
        quasi-static limit, ``F_qs / k`` (lower arm: 160 N / 40 N/mm = 4 mm); 0 for a keep-out
        region."""
        if self.keep_out or self.f_quasi_static_n is None or self.k_n_per_mm is None:
            return 0.0
        return self.f_quasi_static_n / (self.k_n_per_mm * 1000.0)

    def reduced_mass(self, robot_mass_kg: float) -> float:
        """``mu = (1/m_H + 1/m_R)^-1`` [kg]."""
        if self.m_h_kg is None:
            return 0.0
        return 1.0 / (1.0 / self.m_h_kg + 1.0 / robot_mass_kg)

    def max_speed(self, robot_mass_kg: float, clamped: bool = False) -> float:
        """The permissible relative speed [m/s] ``F / sqrt(mu k)`` (0 for a keep-out region)."""
        if self.keep_out or self.k_n_per_mm is None:
            return 0.0
        if not (math.isfinite(robot_mass_kg) and robot_mass_kg > 0):
            raise ValueError(f"robot effective mass: expected > 0 [kg], got {robot_mass_kg!r}")
        mu = self.reduced_mass(robot_mass_kg)
        return self.force_limit(clamped) / math.sqrt(mu * self.k_n_per_mm * 1000.0)

    def contact_force(self, relative_speed: float, robot_mass_kg: float, penetration_m: float = 0.0) -> float:
        """Peak normal force [N] of a contact at ``relative_speed`` [m/s] (transient model
        ``v sqrt(mu k)``) or of a compression by ``penetration_m`` [m] (spring ``k x``),
        whichever is larger."""
        if self.k_n_per_mm is None:
            return math.inf if relative_speed > 0 or penetration_m > 0 else 0.0
        k = self.k_n_per_mm * 1000.0
        mu = self.reduced_mass(robot_mass_kg)
        return max(max(relative_speed, 0.0) * math.sqrt(mu * k), k * max(penetration_m, 0.0))


def effective_robot_mass(payload_kg: float, moving_mass_kg: float = UR10_MOVING_MASS_KG) -> float:
    """The standard's effective mass of the robot ``M/2 + m_payload`` [kg]."""
    if not (math.isfinite(payload_kg) and payload_kg >= 0):
        raise ValueError(f"payload: expected a mass >= 0 [kg], got {payload_kg!r}")
    return moving_mass_kg / 2.0 + payload_kg


def _number(text: str, where: str, name: str) -> float | None:
    if text.strip() == "":
        return None
    try:
        value = float(text)
    except ValueError:
        raise LimitsFileError(f"{where}: {name}: expected a number, got {text!r}") from None
    if not math.isfinite(value) or value <= 0:
        raise LimitsFileError(f"{where}: {name}: expected a positive number, got {text!r}")
    return value


def parse_limits(text: str, name: str = "<limits>") -> dict[str, BodyRegionLimit]:
    """Read a limits file's text (CSV; ``#`` lines are comments): ``{region: limit}``."""
    lines = text.splitlines()
    data = [(i + 1, line) for i, line in enumerate(lines) if line.strip() and not line.lstrip().startswith("#")]
    if not data:
        raise LimitsFileError(f"{name}: no header line")
    header_line, header = data[0]
    cols = next(csv.reader([header]))
    if tuple(c.strip() for c in cols) != _COLUMNS:
        raise LimitsFileError(f"{name}:{header_line}: header: expected {','.join(_COLUMNS)}, got {header}")
    out: dict[str, BodyRegionLimit] = {}
    for lineno, line in data[1:]:
        where = f"{name}:{lineno}"
        row = next(csv.reader(io.StringIO(line)))
        if len(row) != len(_COLUMNS):
            raise LimitsFileError(f"{where}: expected {len(_COLUMNS)} fields, got {len(row)}")
        region, contact, fqs, factor, mh, k, source = (c.strip() for c in row)
        if not region:
            raise LimitsFileError(f"{where}: region: empty")
        if region in out:
            raise LimitsFileError(f"{where}: region {region!r} given twice")
        if contact not in (PFL, KEEP_OUT):
            raise LimitsFileError(f"{where}: contact: expected {PFL} or {KEEP_OUT}, got {contact!r}")
        if not source:
            raise LimitsFileError(f"{where}: source: every row names its source")
        nums = [_number(v, where, n) for v, n in zip((fqs, factor, mh, k), _COLUMNS[2:6], strict=True)]
        if contact == PFL and any(v is None for v in nums):
            missing = [n for v, n in zip(nums, _COLUMNS[2:6], strict=True) if v is None]
            raise LimitsFileError(f"{where}: {', '.join(missing)}: needed for a pfl region")
        out[region] = BodyRegionLimit(region, contact, nums[0], nums[1], nums[2], nums[3], source)
    return out


def load_limits(path: Path | str = BODY_REGIONS_FILE) -> dict[str, BodyRegionLimit]:
    """The body-region limits of a file (default: the project's)."""
    p = Path(path)
    try:
        text = p.read_text(encoding="utf-8")
    except OSError as exc:
        raise LimitsFileError(f"{p}: cannot read: {exc.strerror or exc}") from None
    return parse_limits(text, str(p))


def region_speeds(limits: Mapping[str, BodyRegionLimit], robot_mass_kg: float,
                  clamped: bool = False) -> dict[str, float]:
    """``{region: permissible speed [m/s]}`` at one effective robot mass."""
    return {r: lim.max_speed(robot_mass_kg, clamped) for r, lim in sorted(limits.items())}


__all__ = [
    "BODY_REGIONS_FILE",
    "KEEP_OUT",
    "PFL",
    "UR10_MOVING_MASS_KG",
    "BodyRegionLimit",
    "LimitsFileError",
    "effective_robot_mass",
    "load_limits",
    "parse_limits",
    "region_speeds",
]
