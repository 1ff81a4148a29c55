"""``cobot constraints RECORDING_DIR [--json] [--out DIR]``: rigid constraints in a recording.

Reads a 3rdHand-format recording, detects over time when each pair of tracked bodies (a hand
and a part, two parts) is rigidly constrained, and prints the intervals (0-based, inclusive
frame indices into poses.dat) with each pair's relative transform.  Without ``--json`` it
prints a table and writes a timeline picture (PNG) to ``--out``.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path
from typing import Any

from knowledge.demonstrations.detection import (
    PairConstraint,
    default_model,
    detect,
    load_model,
    require_part_data,
)
from knowledge.demonstrations.recording import Recording, body_poses, read_recording
from knowledge.errors import Diagnostic, UsageError


def register(subparsers: Any) -> None:
    parser = subparsers.add_parser(
        "constraints",
        help="detect rigid constraints (grasps, joined parts) in a motion-capture recording",
        description=("Detect when each pair of tracked bodies (a hand and a part, two parts) is rigidly "
                     "constrained in a 3rdHand-format recording, and print the intervals with each pair's "
                     "relative transform; without --json also write a timeline picture to --out."),
    )
    parser.add_argument("recording", metavar="RECORDING_DIR", help="folder with poses.dat, poses.dat.times, meta.kvg")
    parser.add_argument("--json", action="store_true", help="print the result as JSON")
    parser.add_argument("--out", metavar="DIR", default=".", help="folder for the timeline picture (default: .)")
    parser.add_argument("--method", choices=("crf", "threshold"), default="crf",
                        help="detector: the CRF (default) or the relative-variance threshold baseline")
    parser.add_argument("--model", metavar="FILE",
                        help="a trained model (.crfsuite with its .json); default: the cached default model")
    parser.set_defaults(func=run)


def _progress(message: str) -> None:
    print(f"cobot constraints: {message}", file=sys.stderr, flush=True)


def run(args: argparse.Namespace) -> int:
    folder = Path(args.recording)
    if not folder.is_dir():
        raise UsageError([Diagnostic(str(folder), 1, 1, "USAGE001", "recording folder not found")])
    if args.model and not Path(args.model).with_suffix(".json").is_file():
        raise UsageError([Diagnostic(str(args.model), 1, 1, "USAGE002",
                                     "model description (.json beside the .crfsuite file) not found")])
    _progress(f"reading {folder}")
    recording = read_recording(folder)
    require_part_data(recording)
    model = load_model(args.model) if args.model else default_model(progress=_progress)
    bodies = body_poses(recording)
    pairs = detect(bodies, model, args.method, start_frame=recording.reset_frame, progress=_progress)
    if args.json:
        print(json.dumps(to_json(recording, pairs, args.method), indent=2))
        return 0
    print(table(recording, pairs))
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    picture = timeline(recording, pairs, out / f"{folder.resolve().name}-constraints.png")
    print(f"timeline: {picture}")
    return 0


def to_json(recording: Recording, pairs: list[PairConstraint], method: str) -> dict[str, Any]:
    """The JSON document: recording facts and ``pairs`` with intervals and transforms."""
    return {
        "recording": recording.directory,
        "frames": recording.n_frames,
        "reset_frame": recording.reset_frame,
        "method": method,
        "pairs": [
            {
                "a": p.a,
                "b": p.b,
                "kind": p.kind,
                "intervals": [[f0, f1] for f0, f1 in p.intervals],
                "transform": p.transform.to_dict() if p.transform else None,
                "transforms": [t.to_dict() if t else None for t in p.transforms],
            }
            for p in pairs
        ],
    }


def table(recording: Recording, pairs: list[PairConstraint]) -> str:
    t0 = float(recording.times_s[0])
    lines = [
        f"{recording.directory}: {recording.n_frames} frames, "
        f"{recording.times_s[-1] - t0:.1f} s, tracker reset until frame {recording.reset_frame}",
        f"{'a':<22} {'b':<22} {'intervals (frames, inclusive)':<44} transform of the longest [m]",
    ]
    for p in pairs:
        spans = ", ".join(f"{f0}-{f1}" for f0, f1 in p.intervals) or "-"
        if len(spans) > 44:
            spans = spans[:40] + " ..."
        tf = p.transform
        where = (f"p=({tf.position_m[0]:+.3f},{tf.position_m[1]:+.3f},{tf.position_m[2]:+.3f}) "
                 f"+-{max(tf.position_std_m) * 1000:.1f}mm {tf.rotation_std_deg:.1f}deg") if tf else ""
        lines.append(f"{p.a:<22} {p.b:<22} {spans:<44} {where}")
    return "\n".join(lines)


def timeline(recording: Recording, pairs: list[PairConstraint], path: Path) -> Path:
    """One row per pair, a bar per detected interval, time [s] on the x axis."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    t = recording.times_s - recording.times_s[0]
    fig, ax = plt.subplots(figsize=(10, 0.4 * len(pairs) + 1.5))
    for row, p in enumerate(pairs):
        bars = [(float(t[f0]), float(t[f1] - t[f0])) for f0, f1 in p.intervals]
        ax.broken_barh(bars, (row - 0.35, 0.7), color="tab:orange" if p.kind == "part-part" else "tab:blue")
    ax.set_yticks(range(len(pairs)), [f"{p.a} - {p.b}" for p in pairs], fontsize=8)
    ax.axvspan(0, float(t[min(recording.reset_frame, len(t) - 1)]), color="0.85")
    ax.set_xlabel("time [s]")
    ax.set_title(f"rigid constraints: {Path(recording.directory).name}")
    ax.invert_yaxis()
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)
    return path
