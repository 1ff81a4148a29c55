"""Input validation, separate from computation: every public entry point checks its arrays here."""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import NDArray

from skills.motion.errors import InvalidInputError


def as_vector(field: str, value: Any, length: int) -> NDArray[np.float64]:
    """Return ``value`` as a finite float vector of ``length`` entries, or raise naming ``field``.

    Raises:
        InvalidInputError: wrong shape, non-numeric, NaN or infinite entries.
    """
    try:
        arr = np.asarray(value, dtype=float)
    except (TypeError, ValueError) as exc:
        raise InvalidInputError(field, f"non-numeric value {value!r}", f"{length} floats") from exc
    if arr.ndim != 1 or arr.shape[0] != length:
        raise InvalidInputError(field, f"shape {arr.shape}", f"shape ({length},)")
    bad = ~np.isfinite(arr)
    if bad.any():
        idx = int(np.flatnonzero(bad)[0])
        raise InvalidInputError(
            f"{field}[{idx}]", f"{arr[idx]!r}", "a finite number (no NaN or inf)"
        )
    return arr.copy()


def as_matrix(field: str, value: Any, columns: int, min_rows: int = 1) -> NDArray[np.float64]:
    """Return ``value`` as a finite (rows, columns) float array with at least ``min_rows`` rows."""
    try:
        arr = np.asarray(value, dtype=float)
    except (TypeError, ValueError) as exc:
        raise InvalidInputError(field, "non-numeric value", f"(n, {columns}) floats") from exc
    if arr.ndim != 2 or arr.shape[1] != columns or arr.shape[0] < min_rows:
        raise InvalidInputError(field, f"shape {arr.shape}", f"shape (n >= {min_rows}, {columns})")
    bad = ~np.isfinite(arr)
    if bad.any():
        r, c = (int(i) for i in np.argwhere(bad)[0])
        raise InvalidInputError(f"{field}[{r}][{c}]", f"{arr[r, c]!r}", "a finite number (no NaN or inf)")
    return arr.copy()


def as_transform(field: str, value: Any) -> NDArray[np.float64]:
    """Return ``value`` as a finite 4x4 homogeneous transform with an orthonormal rotation."""
    try:
        arr = np.asarray(value, dtype=float)
    except (TypeError, ValueError) as exc:
        raise InvalidInputError(field, "non-numeric value", "a 4x4 transform") from exc
    if arr.shape != (4, 4):
        raise InvalidInputError(field, f"shape {arr.shape}", "shape (4, 4)")
    if not np.isfinite(arr).all():
        raise InvalidInputError(field, "NaN or inf entries", "a finite 4x4 transform")
    rot = arr[:3, :3]
    if np.abs(rot @ rot.T - np.eye(3)).max() > 1e-6 or np.linalg.det(rot) < 0.0:
        raise InvalidInputError(field, "a non-orthonormal rotation", "a rotation matrix (R R^T = I, det R = 1)")
    if np.abs(arr[3] - np.array([0.0, 0.0, 0.0, 1.0])).max() > 1e-9:
        raise InvalidInputError(field, f"last row {arr[3].tolist()}", "[0, 0, 0, 1]")
    return arr.copy()


def as_positive(field: str, value: Any) -> float:
    """Return ``value`` as a finite, strictly positive float, or raise naming ``field``."""
    try:
        x = float(value)
    except (TypeError, ValueError) as exc:
        raise InvalidInputError(field, f"{value!r}", "a positive number") from exc
    if not np.isfinite(x) or x <= 0.0:
        raise InvalidInputError(field, f"{x!r}", "a finite number > 0")
    return x
