"""One-point evaluation of scipy piecewise polynomials on plain floats, bit for bit.

The online time scaler evaluates a toppra trajectory at one time per query, every control
period; scipy's ``PPoly.__call__`` spends most of such a call in its wrapper (input checks,
array allocation).  :class:`PointPolynomial` evaluates the same polynomial at one point with
scipy's own arithmetic (``scipy.interpolate._ppoly.evaluate``: the interval by the same search,
``x[i] <= s < x[i + 1]``, closed on the right at the last breakpoint and extrapolating from the
first and last intervals; then ``res = res + c[k - kp - 1, i, j] * z * 1.0`` with ``z``
multiplied by ``s - x[i]`` after each term), so it gives the same numbers to the last bit.
"""

from __future__ import annotations

from bisect import bisect_right
from typing import Any


class PointPolynomial:
    """``pp(s)`` (a list of the ``dof`` values) of a scipy ``PPoly`` (or ``CubicSpline``) ``pp``
    with coefficients ``c`` (k, m, dof) over breakpoints ``x`` (m + 1,)."""

    def __init__(self, pp: Any) -> None:  # noqa: ANN401 - scipy's PPoly
        c = pp.c
        if c.ndim != 3 or pp.axis != 0:
            raise ValueError(f"expected coefficients (k, m, dof) along axis 0, got shape {c.shape}, axis {pp.axis}")
        self.x: list[float] = [float(v) for v in pp.x]
        #: per interval, per joint, the coefficients highest power first
        self.coefficients: list[list[list[float]]] = [
            [[float(c[k, i, j]) for k in range(c.shape[0])] for j in range(c.shape[2])]
            for i in range(c.shape[1])
        ]

    def __call__(self, s: float) -> list[float]:
        last = len(self.x) - 2
        i = min(max(bisect_right(self.x, s) - 1, 0), last)
        ds = s - self.x[i]
        out = []
        for coeffs in self.coefficients[i]:
            res = 0.0
            z = 1.0
            top = len(coeffs) - 1
            for kp in range(top + 1):
                res = res + coeffs[top - kp] * z * 1.0
                if kp < top:
                    z *= ds
            out.append(res)
        return out


__all__ = ["PointPolynomial"]
