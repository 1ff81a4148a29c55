"""The runner: ticks a compiled tree in a world, logs every event, and reports the cycle.

:func:`run` ticks the tree and steps the world once after every tick, until the final state
(exit status 0), an unrecoverable failure (1), or the sim-time limit (1).  Everything that
happens is one record of the JSONL log (``run.jsonl``; record types in ``docs/running.md``):
node status changes, perceived state changes, actions started and finished, the atomic jobs
of each agent, one record per executed robot trajectory (``world.reports``), the world's own
deviation notes, each deviation of the tree and its resolution.  Records have sorted keys and
carry simulated time only, so the same seed gives a byte-identical log.

Deviations go to a :class:`TeachingRecovery`: a :class:`trees.teaching.TeachingSession` from
the perceived state with a teacher (a teacher script, the built-in shortest-path teacher, or
the terminal), whose picks are carried out in the same world and learned through the policy
store (saved atomically); the taught step is spliced into the running tree.  While the
teacher teaches, the tree waits (the taught action runs in the world through
:class:`skills.execution.WorldExecutor`, logged like any other).  The number of consecutive
deviations without progress is bounded (:data:`MAX_FAILURES`), so a run never loops forever.

:func:`cycle_report` splits the cycle time by agent from the jobs' start and finish times and
:func:`write_timeline` draws one row per agent with a bar per atomic step.

One concept per module: :mod:`~trees.runner.log` (records, progress lines),
:mod:`~trees.runner.observer` (the world watched), :mod:`~trees.runner.teachers` (teachers for
deviations), :mod:`~trees.runner.recovery` (deviations into teaching),
:mod:`~trees.runner.loop` (the tick loop and its result), :mod:`~trees.runner.deviating`
(deviations on the symbolic world), :mod:`~trees.runner.report` (report and timeline).
"""

from trees.runner.deviating import DEVIATION_KINDS, DeviatingWorld
from trees.runner.log import Record, RunLog, log_time, progress_line
from trees.runner.loop import TIME_LIMIT_S, RunResult, TickObserver, run
from trees.runner.observer import TRAJECTORY_FIELDS, JobRecord, ObservedWorld, Observer
from trees.runner.recovery import (
    MAX_COMMANDS,
    MAX_FAILURES,
    MAX_REVISITS,
    LoggedExecutor,
    TeachingRecovery,
)
from trees.runner.report import cycle_report, report_text, write_report, write_timeline
from trees.runner.teachers import (
    SHORTEST_PATH,
    ShortestPathTeacher,
    load_deviation_script,
    make_teacher,
    rejoining_states,
    shortest_first_steps,
)

__all__ = [
    "DEVIATION_KINDS", "MAX_COMMANDS", "MAX_FAILURES", "MAX_REVISITS", "SHORTEST_PATH",
    "TIME_LIMIT_S", "TRAJECTORY_FIELDS", "DeviatingWorld", "JobRecord", "LoggedExecutor",
    "ObservedWorld", "Observer", "Record", "RunLog", "RunResult", "ShortestPathTeacher",
    "TeachingRecovery", "TickObserver", "cycle_report", "load_deviation_script", "log_time", "make_teacher",
    "progress_line", "rejoining_states", "report_text", "run", "shortest_first_steps",
    "write_report", "write_timeline",
]
