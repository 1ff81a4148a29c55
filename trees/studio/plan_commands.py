"""A plan edit made on the page, carried out as the ``cobot plan edit`` command line.

Every edit in the plan studio becomes the argument list of ``cobot plan edit PLAN --log
EDITS OP ...`` (:func:`edit_argv`), which is parsed by the command line's own parser and run
by its own function (:func:`run`): the plan file and the edit list are written by the same
code as in the terminal, so a session in the browser and the same edits typed as commands
give the same files, byte for byte.  :func:`shell_line` is the command as a person would
type it (shown on the page and in the studio's output).
"""

from __future__ import annotations

import contextlib
import io
import shlex
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

from knowledge.errors import InputError


def number(value: float) -> str:
    """A number as the command line gets it (the shortest text that reads back the same)."""
    text = repr(float(value) + 0.0)
    return text[:-2] if text.endswith(".0") else text


def numbers(values: Sequence[float]) -> list[str]:
    return [number(v) for v in values]


@dataclass(frozen=True)
class Files:
    """The plan being corrected, where it is written (in place unless ``out``) and the edit list."""

    plan: Path
    log: Path
    out: Path | None = None

    def source(self) -> Path:
        """The plan the next edit starts from: ``out`` once it has been written."""
        return self.out if self.out is not None and self.out.exists() else self.plan


def edit_argv(files: Files, op: str, child: str, *rest: str) -> list[str]:
    """``plan edit SOURCE [--out OUT] --log LOG OP CHILD REST...`` (after ``cobot``)."""
    argv = ["plan", "edit", str(files.source())]
    if files.out is not None:
        argv += ["--out", str(files.out)]
    return argv + ["--log", str(files.log), op, child, *rest]


def shell_line(argv: Sequence[str]) -> str:
    return "cobot " + shlex.join(argv)


def run(argv: Sequence[str]) -> str | None:
    """Run ``cobot ARGV`` in this process; None when it succeeded, else what was wrong (the
    diagnostics the command line would print)."""
    from trees.cli import build_parser

    errors = io.StringIO()
    with contextlib.redirect_stderr(errors):
        try:
            args = build_parser("plan").parse_args(list(argv))
        except SystemExit:  # argparse's usage error (already written to ``errors``)
            return errors.getvalue().strip().splitlines()[-1]
    try:
        with contextlib.redirect_stderr(io.StringIO()):  # the edit's log line
            status = int(args.func(args))
    except InputError as error:
        return "; ".join(str(d) for d in error.diagnostics)
    return None if status == 0 else f"the command ended with status {status}"
