"""The cycle's lower bound: the longest chain of dependent steps, each at its best duration.

Of a run, take every atomic step that succeeded (tree and teaching alike), and in a run that
reached the final state the step cut off by its end (still running, or halted by the final
check: its work is done).  A step depends on

- the previous step of the same agent (one hand, one step at a time);
- the earlier steps of the same action that it follows (``StepSpec.follows``,
  :func:`knowledge.independence.step_order`: an action's steps run in the model's order, a
  handover is a script, except that another agent's trailing motion, the robot's return
  home, need not finish first);
- every earlier step of another action whose footprint conflicts with it
  (:mod:`knowledge.independence`: an object entry or a place that both use).

Each step counts at its best duration: a robot step at its time-optimal motion under the limits
that applied, i.e. its duration minus what its trajectories took beyond their durations at the
speed scales the safety monitors allowed (``allowed_duration_s``,
:func:`skills.cell.types.allowed_period`: each control period's advance in trajectory time
divided by the scale allowed in it, a period that allowed no motion in full, never less than
the planned, time-optimal duration), which is what the executor's lag in following the allowed
scale added; a trajectory without that field counts at its planned duration.  A human step
counts at its duration in the run (the modelled person's).  The bound is the longest chain through
that graph, from the start of the run; no dispatch can finish the same steps sooner.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

from knowledge.independence import Footprint, step_footprint
from trees.runner.observer import JobRecord

#: How the bound is computed, in the report (``bound_basis``).
BOUND_BASIS = ("longest chain of dependent steps; robot motions at the speed scale safety allowed in each "
               "control period (allowed_duration_s, at least the planned time-optimal duration), "
               "human steps as modelled")


@dataclass(frozen=True)
class Bound:
    """``bound_s`` [s]: the longest chain; ``chain``: its steps, in order; ``best_s``: the
    best duration of every counted step (in job order)."""

    bound_s: float
    chain: tuple[str, ...]
    best_s: tuple[float, ...]


def _footprint(job: JobRecord) -> Footprint | None:
    spec = job.spec
    if spec is None:
        return None
    return step_footprint(spec.agent, spec.before, spec.after, spec.at)


def best_durations(jobs: Sequence[JobRecord], trajectories: Sequence[Mapping[str, Any]],
                   end_s: float) -> list[float]:
    """The best duration [s] of each job: robot jobs without their trajectories' excess over
    their durations under the limits that applied (``allowed_duration_s``, at least the planned
    duration; the planned duration where a record lacks it)."""
    robot = sorted((j.end_s if j.end_s is not None else end_s, i)
                   for i, j in enumerate(jobs) if j.agent_type == "robot")
    excess = [0.0] * len(jobs)
    for t in trajectories:
        planned, executed = t.get("planned_duration_s"), t.get("duration_s")
        if not isinstance(planned, int | float) or not isinstance(executed, int | float):
            continue
        allowed = t.get("allowed_duration_s")
        if isinstance(allowed, int | float):
            planned = max(float(planned), float(allowed))
        # A step's trajectories are reported when it has finished (a control period or so
        # later, perhaps after the next step started): they belong to the latest robot step
        # that ended before the report.
        owner = next((i for end, i in reversed(robot) if end <= t["t"] + 1e-9), None)
        if owner is not None:
            excess[owner] += max(float(executed) - float(planned), 0.0)
    out = []
    for i, job in enumerate(jobs):
        end = job.end_s if job.end_s is not None else end_s
        out.append(max(end - job.start_s - excess[i], 0.0))
    return out


def lower_bound(jobs: Sequence[JobRecord], trajectories: Sequence[Mapping[str, Any]],
                start_s: float, end_s: float, final: bool = True) -> Bound:
    """The lower bound of a run's cycle (see the module docstring); ``final``: the run reached
    the final state, so the step cut off by its end (running, or halted by the final check)
    did its work."""
    def counts(j: JobRecord) -> bool:
        if j.status == "succeeded":
            return True
        cut = j.status in ("unfinished", "stopped") and (j.end_s is None or j.end_s >= end_s - 1e-6)
        return final and cut

    done = [j for j in jobs if counts(j)]
    done.sort(key=lambda j: j.start_s)  # stable: jobs of one instant keep their order
    best = best_durations(done, trajectories, end_s)
    prints = [_footprint(j) for j in done]
    finish: list[float] = []
    parent: list[int | None] = []
    for i, job in enumerate(done):
        ready, via = start_s, None
        for k in range(i):
            other = done[k]
            same_agent = other.agent == job.agent
            same_action = (other.action == job.action and job.spec is not None and other.spec is not None
                           and other.spec.index < job.spec.index and other.spec.index in job.spec.follows)
            fi, fk = prints[i], prints[k]
            conflict = fi is not None and fk is not None and other.action != job.action and fi.conflicts(fk)
            if (same_agent or same_action or conflict) and finish[k] > ready:
                ready, via = finish[k], k
        finish.append(ready + best[i])
        parent.append(via)
    if not done:
        return Bound(0.0, (), ())
    last = max(range(len(done)), key=lambda i: finish[i])
    chain: list[str] = []
    node: int | None = last
    while node is not None:
        chain.append(done[node].step)
        node = parent[node]
    return Bound(finish[last] - start_s, tuple(reversed(chain)), tuple(best))
