"""Reading and writing motion-capture recordings in the 3rdHand format.

A recording is a folder with three files:

``poses.dat``
    one matrix per frame in square brackets; one row per sensor, 7 columns
    ``x y z qw qx qy qz`` (position [m], unit quaternion); a row of zeros = no data.
``poses.dat.times``
    one line per frame: frame number and timestamp [s].
``meta.kvg``
    which row (``rn``) is which sensor, in an ``agents { ... }`` section (finger sensors,
    ``/human/rh/thumb``) and an ``objects { ... }`` section (parts, ``/toolbox/side_left``).

:func:`read_recording` validates all three and returns a :class:`Recording`; problems are
raised as one :class:`~knowledge.errors.DemonstrationError` with ``file:line:col`` and a stable
code (see ``docs/demonstrations.md``).  :func:`body_poses` turns sensors into tracked bodies:
each part is its sensor, each hand the frame spanned by its three finger sensors.
"""

from __future__ import annotations

import math
import re
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from knowledge.demonstrations.geometry import FloatArray, make_pose, pose_from_7
from knowledge.errors import DemonstrationError, Diagnostic

POSES_FILE = "poses.dat"
TIMES_FILE = "poses.dat.times"
META_FILE = "meta.kvg"

#: A non-zero row must have a quaternion norm within this of 1.
QUATERNION_NORM_TOLERANCE = 1e-3
#: A row whose position is within this of the origin is a tracker placeholder [m].
COLLAPSED_POSITION_M = 2e-3
#: A sensor moving faster than this between two samples has jumped (frame change) [m/s].
JUMP_SPEED_M_S = 2.5
#: The tracker reset is searched for in the first this many seconds [s].
RESET_SEARCH_S = 10.0
#: Frames kept out after the last reset anomaly while the tracker settles [s].
RESET_SETTLE_S = 0.1

CODES = {
    "DEM001": "a required file is missing or unreadable",
    "DEM002": "poses.dat: bracket structure broken",
    "DEM003": "poses.dat: a row does not have 7 numbers",
    "DEM004": "poses.dat: a frame has a different number of rows than the first",
    "DEM005": "poses.dat: a value is not a finite number",
    "DEM006": "poses.dat: a quaternion is not of unit norm",
    "DEM007": "the recording has no frames",
    "DEM010": "poses.dat.times: a line is not 'FRAME SECONDS'",
    "DEM011": "poses.dat.times: frame count differs from poses.dat",
    "DEM012": "poses.dat.times: timestamps do not increase",
    "DEM020": "meta.kvg: a line cannot be parsed",
    "DEM021": "meta.kvg: a sensor's row number is missing, duplicated or out of range",
    "DEM022": "meta.kvg: no sensors",
    "DEM030": "no part sensor carries data (checked before detection)",
}


@dataclass(frozen=True)
class Recording:
    """One demonstration: ``F`` frames x ``S`` named sensors.

    ``poses[f, s]`` is the row ``x y z qw qx qy qz`` [m] of sensor ``s`` at frame ``f`` (frame
    ``f`` is the ``f``-th matrix of poses.dat, 0-based); ``present`` marks rows that are not all
    zeros; ``valid`` is ``present`` minus tracker placeholders and minus the frames before
    ``reset_frame`` (the first frame after the initial tracker reset; 0 when none was found).
    """

    directory: str
    times_s: FloatArray
    sensor_names: tuple[str, ...]
    sensor_rows: tuple[int, ...]
    sensor_kinds: tuple[str, ...]  # "digit" (finger of a hand) or "object" (a part)
    poses: FloatArray
    present: np.ndarray
    valid: np.ndarray
    reset_frame: int
    rows_per_frame: int
    notes: tuple[str, ...] = field(default=())

    @property
    def n_frames(self) -> int:
        return int(self.poses.shape[0])

    @property
    def missing_fraction(self) -> float:
        """Fraction of sensor-frames with an all-zero row."""
        return float(1.0 - self.present.mean())

    def gaps(self, sensor: str) -> list[tuple[int, int]]:
        """Runs of frames ``(first, last)`` (inclusive) where ``sensor`` has no row."""
        column = self.sensor_names.index(sensor)
        return runs(~self.present[:, column])


@dataclass(frozen=True)
class Bodies:
    """Tracked bodies of a recording: ``T_world_body[f, b]`` [m] and their validity."""

    names: tuple[str, ...]
    kinds: tuple[str, ...]  # "hand" or "part"
    T_world_body: FloatArray  # (F, B, 4, 4)
    valid: np.ndarray  # (F, B)
    times_s: FloatArray

    def index(self, name: str) -> int:
        return self.names.index(name)


def runs(mask: np.ndarray) -> list[tuple[int, int]]:
    """Inclusive ``(first, last)`` index runs where the 1-D boolean ``mask`` is true."""
    m = np.asarray(mask, dtype=bool).astype(np.int8)
    edges = np.diff(np.concatenate([[0], m, [0]]))
    starts = np.flatnonzero(edges == 1)
    ends = np.flatnonzero(edges == -1) - 1
    return [(int(a), int(b)) for a, b in zip(starts, ends, strict=True)]


# ----------------------------------------------------------------------------- reading


def read_recording(directory: str | Path) -> Recording:
    """Read and validate a recording folder (see the module docstring)."""
    folder = Path(directory)
    missing = [
        Diagnostic(str(folder / name), 1, 1, "DEM001", f"missing file '{name}' in recording folder")
        for name in (POSES_FILE, TIMES_FILE, META_FILE)
        if not (folder / name).is_file()
    ]
    if missing:
        raise DemonstrationError(missing)
    sensors = _read_meta(folder / META_FILE)
    frames = _read_poses(folder / POSES_FILE)
    n_rows = frames.shape[1]
    diagnostics = []
    for name, (row, _kind, line) in sensors.items():
        if row >= n_rows:
            diagnostics.append(
                Diagnostic(
                    str(folder / META_FILE), line, 1, "DEM021",
                    f"sensor '{name}' has rn = {row}, but poses.dat has {n_rows} rows per frame "
                    f"(rn 0..{n_rows - 1})", name,
                )
            )
    if diagnostics:
        raise DemonstrationError(diagnostics)
    times = _read_times(folder / TIMES_FILE, frames.shape[0])
    order = sorted(sensors, key=lambda n: sensors[n][0])
    rows = tuple(sensors[n][0] for n in order)
    unused = sorted(set(range(n_rows)) - set(rows))
    notes = [f"rows {unused} of poses.dat are not named in meta.kvg; ignored"] if unused else []
    return assemble_recording(
        str(folder), times, tuple(order), rows, tuple(sensors[n][1] for n in order),
        frames[:, list(rows), :], n_rows, notes,
    )


def assemble_recording(
    directory: str,
    times_s: FloatArray,
    sensor_names: tuple[str, ...],
    sensor_rows: tuple[int, ...],
    sensor_kinds: tuple[str, ...],
    poses: FloatArray,
    rows_per_frame: int,
    notes: Sequence[str] = (),
) -> Recording:
    """A :class:`Recording` from parsed arrays: marks placeholders and the tracker reset."""
    poses = np.ascontiguousarray(poses, dtype=float)
    times = np.array(times_s, dtype=float)
    present = ~np.all(poses == 0.0, axis=2)
    collapsed = present & (np.linalg.norm(poses[:, :, :3], axis=2) < COLLAPSED_POSITION_M)
    reset = detect_reset(times, poses[:, :, :3], present & ~collapsed, collapsed)
    valid = present & ~collapsed
    valid[:reset] = False
    all_notes = list(notes)
    if reset:
        all_notes.append(f"tracker reset detected: frames 0..{reset - 1} left out")
    for array in (poses, present, valid, times):
        array.setflags(write=False)
    return Recording(
        directory=directory,
        times_s=times,
        sensor_names=sensor_names,
        sensor_rows=sensor_rows,
        sensor_kinds=sensor_kinds,
        poses=poses,
        present=present,
        valid=valid,
        reset_frame=reset,
        rows_per_frame=rows_per_frame,
        notes=tuple(all_notes),
    )


_META_SECTION = re.compile(r"^\s*(\w+)\s*\{\s*$")
_META_ENTRY = re.compile(r"^\s*(\S+)\s*=\s*\{(.*)\}\s*$")


def _read_meta(path: Path) -> dict[str, tuple[int, str, int]]:
    """Sensor name -> (row, kind, line) from meta.kvg."""
    text = _read_text(path)
    sensors: dict[str, tuple[int, str, int]] = {}
    section = ""
    seen_rows: dict[int, str] = {}
    diagnostics: list[Diagnostic] = []
    for number, line in enumerate(text.splitlines(), start=1):
        stripped = line.strip()
        if not stripped or stripped.startswith("#"):
            continue
        if stripped == "}":
            section = ""
            continue
        head = _META_SECTION.match(line)
        if head and not section:
            section = head.group(1)
            continue
        entry = _META_ENTRY.match(line)
        if not entry or not section:
            diagnostics.append(
                Diagnostic(str(path), number, 1, "DEM020",
                           f"expected 'NAME = {{ key = value, ... }}' inside a section, got '{stripped}'")
            )
            continue
        name, body = entry.group(1), entry.group(2)
        column = line.index(name) + 1
        fields: dict[str, str] = {}
        for item in body.split(","):
            if item.strip():
                key, _, value = item.partition("=")
                fields[key.strip()] = value.strip()
        rn = fields.get("rn")
        if rn is None or not rn.isdigit():
            diagnostics.append(
                Diagnostic(str(path), number, column, "DEM021",
                           f"sensor '{name}' needs an integer row number 'rn', got {rn!r}", name)
            )
            continue
        row = int(rn)
        if row in seen_rows:
            diagnostics.append(
                Diagnostic(str(path), number, column, "DEM021",
                           f"sensor '{name}' has rn = {row}, already used by '{seen_rows[row]}'", name)
            )
            continue
        seen_rows[row] = name
        kind = "digit" if section == "agents" else "object"
        sensors[name] = (row, kind, number)
    if diagnostics:
        raise DemonstrationError(diagnostics)
    if not sensors:
        raise DemonstrationError([Diagnostic(str(path), 1, 1, "DEM022", "meta.kvg names no sensors")])
    return sensors


def _read_text(path: Path) -> str:
    try:
        return path.read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as error:
        raise DemonstrationError(
            [Diagnostic(str(path), 1, 1, "DEM001", f"cannot read file: {error}")]
        ) from None


def _read_poses(path: Path) -> FloatArray:
    """All frames of poses.dat as ``(F, R, 7)``."""
    text = _read_text(path)
    frames: list[list[list[float]]] = []
    current: list[list[float]] | None = None
    first_line = 0
    width = 0
    for number, line in enumerate(text.splitlines(), start=1):
        column = 0
        tokens = re.finditer(r"\[|\]|[^\s\[\]]+", line)
        row: list[float] = []
        row_column = 0
        for match in tokens:
            token = match.group(0)
            column = match.start() + 1
            if token == "[":
                if current is not None:
                    _fail(path, number, column, "DEM002",
                          f"'[' opens a new frame before the frame opened on line {first_line} was closed with ']'")
                current, first_line = [], number
                continue
            if current is None:
                _fail(path, number, column, "DEM002",
                      f"expected '[' to open a frame, got '{token}'")
            assert current is not None
            if token == "]":
                if row:
                    _close_row(path, number, row_column, row, current)
                    row = []
                if not current:
                    _fail(path, number, column, "DEM002", "empty frame '[ ]'")
                if frames and len(current) != width:
                    _fail(path, first_line, 1, "DEM004",
                          f"frame {len(frames)} has {len(current)} rows, expected {width} as in frame 0")
                if not frames:
                    width = len(current)
                frames.append(current)
                current = None
                continue
            try:
                value = float(token)
            except ValueError:
                _fail(path, number, column, "DEM005", f"expected a number, got '{token}'")
            if not math.isfinite(value):
                _fail(path, number, column, "DEM005", f"expected a finite number, got '{token}'")
            if not row:
                row_column = column
            row.append(value)
        if row:
            assert current is not None
            _close_row(path, number, row_column, row, current)
    if current is not None:
        _fail(path, first_line, 1, "DEM002", "frame opened with '[' is never closed with ']'")
    if not frames:
        _fail(path, 1, 1, "DEM007", "poses.dat holds no frames")
    return np.asarray(frames, dtype=float)


def _close_row(path: Path, line: int, column: int, row: list[float], frame: list[list[float]]) -> None:
    if len(row) != 7:
        _fail(path, line, column, "DEM003",
              f"expected 7 numbers 'x y z qw qx qy qz', got {len(row)}")
    if any(row):
        norm = math.sqrt(sum(v * v for v in row[3:]))
        if abs(norm - 1.0) > QUATERNION_NORM_TOLERANCE:
            _fail(path, line, column, "DEM006",
                  f"quaternion 'qw qx qy qz' has norm {norm:.6g}, expected 1 "
                  f"(within {QUATERNION_NORM_TOLERANCE:g}) or an all-zero row for no data")
    frame.append(row)


def _fail(path: Path, line: int, column: int, code: str, message: str) -> None:
    raise DemonstrationError([Diagnostic(str(path), line, column, code, message)])


def _read_times(path: Path, n_frames: int) -> FloatArray:
    text = _read_text(path)
    times: list[float] = []
    last_line = 0
    for number, line in enumerate(text.splitlines(), start=1):
        if not line.strip():
            continue
        last_line = number
        parts = line.split()
        try:
            if len(parts) != 2:
                raise ValueError
            int(parts[0])
            stamp = float(parts[1])
            if not math.isfinite(stamp):
                raise ValueError
        except ValueError:
            column = len(line) - len(line.lstrip()) + 1
            _fail(path, number, column, "DEM010",
                  f"expected 'FRAME SECONDS' (an integer and a number), got '{line.strip()}'")
        if times and stamp <= times[-1]:
            column = line.index(parts[1]) + 1
            _fail(path, number, column, "DEM012",
                  f"timestamp {stamp!r} s does not increase (previous {times[-1]!r} s)")
        times.append(stamp)
    if len(times) != n_frames:
        _fail(path, last_line, 1, "DEM011",
              f"{len(times)} timestamps for {n_frames} frames of poses.dat")
    return np.asarray(times, dtype=float)


# ----------------------------------------------------------------------------- tracker reset


def detect_reset(
    times_s: FloatArray, positions_m: FloatArray, usable: np.ndarray, placeholder: np.ndarray
) -> int:
    """First trusted frame after an initial tracker reset, or 0 when there is none.

    A frame is anomalous when at least half of its usable sensors (and at least two) jumped
    since their previous usable sample (speed above :data:`JUMP_SPEED_M_S`), or when at least
    half of all sensors (and at least two) have ``placeholder`` rows at the origin (a single
    body still lost after the reset is only masked, not a reset).  The reset ends :data:`RESET_SETTLE_S` after the last anomalous
    frame in the first :data:`RESET_SEARCH_S` seconds.
    """
    n_frames, n_sensors = usable.shape
    horizon = int(np.searchsorted(times_s, times_s[0] + RESET_SEARCH_S))
    horizon = max(1, min(horizon, n_frames))
    last_pos = np.full((n_sensors, 3), np.nan)
    last_time = np.full(n_sensors, np.nan)
    last_anomaly = -1
    for f in range(horizon):
        ok = usable[f]
        jumped = 0
        counted = 0
        for s in np.flatnonzero(ok):
            if not np.isnan(last_time[s]):
                dt = max(times_s[f] - last_time[s], 1e-3)
                speed = float(np.linalg.norm(positions_m[f, s] - last_pos[s])) / dt
                counted += 1
                jumped += speed > JUMP_SPEED_M_S
            last_pos[s] = positions_m[f, s]
            last_time[s] = times_s[f]
        held = int(placeholder[f].sum())
        if (counted >= 2 and 2 * jumped >= counted) or (held >= 2 and 2 * held >= n_sensors):
            last_anomaly = f
    if last_anomaly < 0:
        return 0
    end = int(np.searchsorted(times_s, times_s[last_anomaly] + RESET_SETTLE_S, side="right"))
    return min(end, n_frames)


# ----------------------------------------------------------------------------- bodies


def body_poses(recording: Recording) -> Bodies:
    """Parts (one sensor each) and hands (three finger sensors each) as rigid bodies.

    A hand is named by its prefix (``/human/rh`` for ``/human/rh/thumb`` ...).  Its frame:
    origin at the fingers' centroid, x from the thumb towards the middle of the other two,
    z normal to the fingers' plane.  It is valid only where all three fingers are.
    """
    names: list[str] = []
    kinds: list[str] = []
    poses: list[FloatArray] = []
    valids: list[np.ndarray] = []
    hands: dict[str, list[int]] = {}
    for s, (name, kind) in enumerate(zip(recording.sensor_names, recording.sensor_kinds, strict=True)):
        if kind == "digit":
            hands.setdefault(name.rsplit("/", 1)[0], []).append(s)
    for hand, columns in sorted(hands.items()):
        if len(columns) != 3:
            continue
        ordered = _finger_order([recording.sensor_names[c] for c in columns], columns)
        t, ok = hand_frames(recording.poses[:, ordered, :3], recording.valid[:, ordered])
        names.append(hand)
        kinds.append("hand")
        poses.append(t)
        valids.append(ok)
    for s, (name, kind) in enumerate(zip(recording.sensor_names, recording.sensor_kinds, strict=True)):
        if kind != "object":
            continue
        ok = recording.valid[:, s].copy()
        rows = np.where(ok[:, None], recording.poses[:, s, :], np.array([0, 0, 0, 1, 0, 0, 0.0]))
        names.append(name)
        kinds.append("part")
        poses.append(pose_from_7(rows))
        valids.append(ok)
    return Bodies(
        names=tuple(names),
        kinds=tuple(kinds),
        T_world_body=np.stack(poses, axis=1),
        valid=np.stack(valids, axis=1),
        times_s=recording.times_s,
    )


def _finger_order(names: Sequence[str], columns: Sequence[int]) -> list[int]:
    rank = {"thumb": 0, "index": 1, "middle": 2}
    return [c for _, c in sorted(zip((rank.get(n.rsplit("/", 1)[1], 9) for n in names), columns, strict=True))]


def hand_frames(fingers_m: FloatArray, valid: np.ndarray) -> tuple[FloatArray, np.ndarray]:
    """Hand poses ``(F, 4, 4)`` from finger positions ``(F, 3, 3)`` (thumb, index, middle)."""
    thumb, index, middle = fingers_m[:, 0], fingers_m[:, 1], fingers_m[:, 2]
    x = (index + middle) / 2.0 - thumb
    z = np.cross(index - thumb, middle - thumb)
    nx = np.linalg.norm(x, axis=1)
    nz = np.linalg.norm(z, axis=1)
    ok = valid.all(axis=1) & (nx > 1e-4) & (nz > 1e-8)
    x = x / np.where(nx > 0, nx, 1.0)[:, None]
    z = z / np.where(nz > 0, nz, 1.0)[:, None]
    z = z - (z * x).sum(axis=1, keepdims=True) * x
    z = z / np.maximum(np.linalg.norm(z, axis=1, keepdims=True), 1e-12)
    y = np.cross(z, x)
    r = np.stack([x, y, z], axis=2)
    r[~ok] = np.eye(3)
    centroid = fingers_m.mean(axis=1)
    centroid[~ok] = 0.0
    return make_pose(centroid, r), ok


# ----------------------------------------------------------------------------- writing


def write_recording(
    directory: str | Path,
    times_s: FloatArray,
    sensor_names: Sequence[str],
    rows_7: FloatArray,
    present: np.ndarray,
) -> Path:
    """Write ``rows_7[f, s]`` (``x y z qw qx qy qz``) in the 3rdHand format.

    Sensors whose name has three parts under ``/human`` are written as finger sensors
    (``agents``), the others as parts (``objects``); row ``s`` of each matrix is sensor ``s``.
    Rows where ``present`` is false are written as zeros.
    """
    folder = Path(directory)
    folder.mkdir(parents=True, exist_ok=True)
    lines = []
    for f in range(rows_7.shape[0]):
        rows = []
        for s in range(rows_7.shape[1]):
            values = rows_7[f, s] if present[f, s] else np.zeros(7)
            rows.append(" ".join("0" if v == 0 else f"{v:.6g}" for v in values))
        lines.append("[ " + "\n  ".join(rows) + " ]")
    (folder / POSES_FILE).write_text("\n".join(lines) + "\n", encoding="utf-8")
    base = 52972.0
    (folder / TIMES_FILE).write_text(
        "".join(f"{f + 1:6d}         {base + t:.6f}\n" for f, t in enumerate(times_s)), encoding="utf-8"
    )
    agents = [(s, n) for s, n in enumerate(sensor_names) if n.startswith("/human/")]
    objects = [(s, n) for s, n in enumerate(sensor_names) if not n.startswith("/human/")]
    meta = ["agents {"]
    meta += [f"  {n} = {{ type = digit, rn = {s} }}" for s, n in agents]
    meta += ["}", "", "objects {"]
    meta += [f"  {n} = {{ type = {n.rsplit('/', 1)[1].rstrip('0123456789')}, rn = {s} }}" for s, n in objects]
    meta += ["}", ""]
    (folder / META_FILE).write_text("\n".join(meta), encoding="utf-8")
    return folder
