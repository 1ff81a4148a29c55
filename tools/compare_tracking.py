"""The synthetic tracker's noise, gaps and rate against the real 3rdHand recording.

For the real ``toolbox_coop_4`` recording (read in place from the data folder) and for
synthetic toolbox demonstrations (``realism="human"``, seeds 0..N-1), from the tracker reset
on, per kind of sensor (part, finger): the white noise per axis, estimated robustly from second
differences of consecutive valid samples (a second difference of white noise of std s has std
s * sqrt(6); motion at ~95 Hz adds little, and the median absolute deviation ignores the
rest), position [mm] and orientation [deg] (the rotation vectors of consecutive relative
rotations); the missing sensor-frames, the share of gaps one frame long and the longest gap
[frames]; the median time step and the share of steps over 15 ms.  Prints one table.

    .venv/bin/python tools/compare_tracking.py [--synthetic 3]
"""

from __future__ import annotations

import argparse
import math
import sys

import numpy as np

from knowledge.demonstrations.data import toolbox_recording
from knowledge.demonstrations.geometry import quat_to_matrix
from knowledge.demonstrations.recording import Recording, read_recording, runs
from knowledge.demonstrations.synthetic import generate

MAD_TO_STD = 1.4826


def _rotvec(R: np.ndarray) -> np.ndarray:
    c = float(np.clip((np.trace(R) - 1.0) / 2.0, -1.0, 1.0))
    angle = math.acos(c)
    v = np.array([R[2, 1] - R[1, 2], R[0, 2] - R[2, 0], R[1, 0] - R[0, 1]])
    return v * (angle / (2.0 * math.sin(angle))) if angle > 1e-9 else v / 2.0


def noise(rec: Recording, columns: list[int]) -> tuple[float, float]:
    """White noise per axis: position [mm], orientation [deg] (see the module docstring)."""
    d2p, d2r = [], []
    for s in columns:
        ok = rec.valid[:, s]
        for f in np.flatnonzero(ok[1:-1] & ok[:-2] & ok[2:]) + 1:
            x = rec.poses[f - 1:f + 2, s]
            d2p.append(x[2, :3] - 2 * x[1, :3] + x[0, :3])
            R = [quat_to_matrix(q) for q in x[:, 3:]]
            d2r.append(_rotvec(R[1].T @ R[2]) - _rotvec(R[0].T @ R[1]))
    def robust(a: list[np.ndarray]) -> float:
        v = np.asarray(a)
        return float(np.median(MAD_TO_STD * np.median(np.abs(v - np.median(v, axis=0)), axis=0)) / math.sqrt(6.0))
    return 1000.0 * robust(d2p), math.degrees(robust(d2r))


def gaps(rec: Recording, columns: list[int]) -> tuple[float, float, int]:
    """Missing sensor-frames after the reset [%], gaps one frame long [%], longest gap [frames]."""
    present = rec.present[rec.reset_frame:, columns]
    lengths = [b - a + 1 for s in range(present.shape[1]) for a, b in runs(~present[:, s])]
    single = 100.0 * sum(1 for n in lengths if n == 1) / max(1, len(lengths))
    return 100.0 * float(1.0 - present.mean()), single, max(lengths, default=0)


def rate(rec: Recording) -> tuple[float, float]:
    steps = np.diff(rec.times_s[rec.reset_frame:])
    return 1000.0 * float(np.median(steps)), 100.0 * float((steps > 0.015).mean())


def row(name: str, rec: Recording) -> list[str]:
    out = [name]
    for kind in ("object", "digit"):
        cols = [i for i, k in enumerate(rec.sensor_kinds) if k == kind]
        pos, rot = noise(rec, cols)
        missing, single, longest = gaps(rec, cols)
        out += [f"{pos:.3f} mm", f"{rot:.3f} deg", f"{missing:.0f} %", f"{single:.0f} %", str(longest)]
    step, late = rate(rec)
    return out + [f"{step:.1f} ms", f"{late:.1f} %"]


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--synthetic", type=int, default=3, help="how many synthetic toolbox demonstrations (seeds 0..N-1)")
    args = ap.parse_args()
    real = toolbox_recording()
    rows = []
    if real is None:
        print("the real recording (toolbox_coop_4) is missing: set COBOT_3RDHAND_DATA", file=sys.stderr)
    else:
        rows.append(row("real toolbox_coop_4", read_recording(real)))
    for seed in range(args.synthetic):
        rows.append(row(f"synthetic toolbox, seed {seed}", generate("toolbox", np.random.default_rng(seed)).recording()))
    head = ["", "part noise pos", "rot", "missing", "1-frame gaps", "longest", "finger noise pos", "rot", "missing",
            "1-frame gaps", "longest", "median step", "steps > 15 ms"]
    print("| " + " | ".join(head) + " |")
    print("|" + " --- |" * len(head))
    for r in rows:
        print("| " + " | ".join(r) + " |")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
