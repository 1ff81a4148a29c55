"""Trying other step orders when a step fails: which orders, which failure, what counts."""

from __future__ import annotations

import math

from skills.placement.records import PartResult, RunResult
from skills.placement.trials import assembled, candidate_orders, first_failure

ROOT = "/chair/seating"


def _placed(part: str) -> PartResult:
    return PartResult(part, "c0", True, 3.0, 1.0, False)


def _failed(part: str, note: str) -> PartResult:
    return PartResult(part, "", False, math.inf, math.inf, True, note=note)


def test_a_failed_part_is_tried_earlier_nearest_place_first():
    order = ("/a", "/b", "/x", "/c")
    parent = {s: ROOT for s in order}
    assert candidate_orders(order, ("/x", "", "why"), parent) == [("/a", "/x", "/b", "/c"), ("/x", "/a", "/b", "/c")]
    assert candidate_orders(order, ("/a", "", "why"), parent) == []  # already first: nothing earlier


def test_candidates_keep_every_parent_before_its_child():
    order = ("/a", "/b", "/x")
    parent = {"/a": ROOT, "/b": ROOT, "/x": "/a"}  # /x stands on /a
    assert candidate_orders(order, ("/x", "", "why"), parent) == [("/a", "/x", "/b")]


def test_a_knocked_part_is_tried_before_the_step_that_knocked_it():
    order = ("/a", "/x", "/b", "/w")
    parent = {s: ROOT for s in order}
    assert candidate_orders(order, ("/w", "/x", "why"), parent) == [("/a", "/w", "/x", "/b"), ("/w", "/a", "/x", "/b")]


def test_the_first_failed_step_and_why():
    run = RunResult("chair", parts=[_placed("/a"), _failed("/b", "no goal of '/b' could be planned"), _failed("/c", "x")])
    assert first_failure(run) == ("/b", "", "/b could not be placed (no goal of '/b' could be planned)")
    run.knocked = [{"part": "/c", "during": "/a", "moved_mm": 30.0, "turned_deg": 0.0}]
    assert first_failure(run) == ("/c", "/a", "placing /a knocked /c")
    assert first_failure(RunResult("chair", parts=[_placed("/a")])) is None


def test_assembled_means_every_step_joined_and_nothing_disturbed():
    steps = ("/a", "/b")
    assert assembled(RunResult("chair", parts=[_placed("/a"), _placed("/b")]), steps)
    assert not assembled(RunResult("chair", parts=[_placed("/a")]), steps)  # a trial stopped early
    assert not assembled(RunResult("chair", parts=[_placed("/a"), _failed("/b", "x")]), steps)
    unjoined = PartResult("/b", "c1", False, 3.0, 1.0, False)
    assert not assembled(RunResult("chair", parts=[_placed("/a"), unjoined]), steps)
    assert not assembled(RunResult("chair", parts=[_placed("/a"), _placed("/b")],
                                   penetrating=[{"parts": ["/a", "/b"], "depth_mm": 9.0}]), steps)
    assert not assembled(RunResult("chair", parts=[_placed("/a"), _placed("/b")],
                                   knocked=[{"part": "/b", "during": "/a", "moved_mm": 20.0, "turned_deg": 0.0}]), steps)
