"""Scoring detected constraints against ground truth, and plausibility checks without it.

Frame level: over every pair and every frame from the tracker reset on, a frame is a true
positive when the pair is constrained in both truth and detection.  Event level: a true
interval and a detected interval of the same pair match when their intersection covers at
least :data:`EVENT_OVERLAP` of their union (greedy, one to one); unmatched true intervals are
missed, unmatched detections spurious; for matches the onset error [frames] is reported.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from knowledge.demonstrations.detection import PairConstraint

#: Intersection over union needed for an event match.
EVENT_OVERLAP = 0.5


@dataclass
class Score:
    tp: int = 0
    fp: int = 0
    fn: int = 0
    events_true: int = 0
    events_detected: int = 0
    events_matched: int = 0
    onset_errors: list[int] | None = None

    @property
    def precision(self) -> float:
        return self.tp / max(self.tp + self.fp, 1)

    @property
    def recall(self) -> float:
        return self.tp / max(self.tp + self.fn, 1)

    @property
    def f1(self) -> float:
        return 2 * self.tp / max(2 * self.tp + self.fp + self.fn, 1)

    @property
    def median_onset_error(self) -> float:
        return float(np.median(np.abs(self.onset_errors))) if self.onset_errors else float("nan")

    def add(self, other: Score) -> None:
        self.tp += other.tp
        self.fp += other.fp
        self.fn += other.fn
        self.events_true += other.events_true
        self.events_detected += other.events_detected
        self.events_matched += other.events_matched
        self.onset_errors = (self.onset_errors or []) + (other.onset_errors or [])


def score(detected: Sequence[PairConstraint], truth: object, n_frames: int, start_frame: int = 0) -> Score:
    """Frame- and event-level score of detections against a synthetic ground truth."""
    out = Score(onset_errors=[])
    for p in detected:
        true = truth.labels((p.a, p.b), n_frames)[start_frame:]  # type: ignore[attr-defined]
        got = p.labels[start_frame:]
        out.tp += int(np.sum(true & got))
        out.fp += int(np.sum(~true & got))
        out.fn += int(np.sum(true & ~got))
        spans_true = [s for s in truth.intervals.get((p.a, p.b), []) if s[1] >= start_frame]  # type: ignore[attr-defined]
        spans_got = list(p.intervals)
        out.events_true += len(spans_true)
        out.events_detected += len(spans_got)
        used: set[int] = set()
        for t0, t1 in spans_true:
            best, best_iou = -1, EVENT_OVERLAP
            for j, (d0, d1) in enumerate(spans_got):
                if j in used:
                    continue
                inter = min(t1, d1) - max(t0, d0) + 1
                union = max(t1, d1) - min(t0, d0) + 1
                if inter > 0 and inter / union >= best_iou:
                    best, best_iou = j, inter / union
            if best >= 0:
                used.add(best)
                out.events_matched += 1
                assert out.onset_errors is not None
                out.onset_errors.append(spans_got[best][0] - t0)
    return out
