#!/usr/bin/env python3
"""The CPU time of a command and of every process it starts, browsers included.

``python tools/session_cpu.py CMD ARGS...`` runs CMD in a session of its own and samples
``/proc`` every 0.5 s: the CPU time [s] (user + system) of every process of that session, at
its last sample, summed, with the wall time and the processes that used the most.  Unlike
``time``, it counts the processes that are never waited for by CMD's own process (Chromium's
GPU and renderer processes under chromedriver).  A process that lives less than one sample
period is missed, and one's last half second may be: the figure is a lower bound.

    nice tools/session_cpu.py .venv/bin/python -m pytest tests/trees/studio -q
"""

from __future__ import annotations

import os
import subprocess
import sys
import time
from collections.abc import Iterator

PERIOD_S = 0.5
TICK = os.sysconf("SC_CLK_TCK")


def processes() -> Iterator[tuple[str, str, list[str]]]:
    """Every process now: its pid, its name and the fields of ``/proc/PID/stat`` after the
    name (``fields[1]`` the parent, ``[3]`` the session, ``[11]`` + ``[12]`` the CPU in ticks,
    ``[19]`` the start time)."""
    for pid in os.listdir("/proc"):
        if not pid.isdigit():
            continue
        try:
            with open(f"/proc/{pid}/stat") as handle:
                stat = handle.read()
        except OSError:
            continue
        yield pid, stat[stat.index("(") + 1:stat.rindex(")")], stat[stat.rindex(")") + 2:].split()


def cpu_s(fields: list[str]) -> float:
    return (int(fields[11]) + int(fields[12])) / TICK


def _sample(session: int, cpu: dict[tuple[str, str], float], names: dict[tuple[str, str], str]) -> None:
    for pid, name, fields in processes():
        if int(fields[3]) != session:
            continue
        key = (pid, fields[19])  # pid and start time: a reused pid is another process
        cpu[key] = cpu_s(fields)
        names.setdefault(key, name)


def main(argv: list[str]) -> int:
    if not argv:
        print(__doc__, file=sys.stderr)
        return 2
    started = time.monotonic()
    process = subprocess.Popen(argv, start_new_session=True)
    cpu: dict[tuple[str, str], float] = {}
    names: dict[tuple[str, str], str] = {}
    while process.poll() is None:
        _sample(process.pid, cpu, names)
        time.sleep(PERIOD_S)
    wall = time.monotonic() - started
    by_name: dict[str, float] = {}
    for key, seconds in cpu.items():
        by_name[names[key]] = by_name.get(names[key], 0.0) + seconds
    print(f"CPU {sum(cpu.values()):.1f} s in {len(cpu)} processes, wall {wall:.0f} s, exit {process.returncode}",
          file=sys.stderr)
    for name, seconds in sorted(by_name.items(), key=lambda item: -item[1])[:6]:
        print(f"  {seconds:7.1f} s  {name}", file=sys.stderr)
    return process.returncode


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
