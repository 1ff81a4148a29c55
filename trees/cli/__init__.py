"""The ``cobot`` command line: one program, one sub-command per module.

Each sub-command lives in its own module of this package and exposes
``register(subparsers)``, which adds its parser and sets ``func`` to a callable taking the
parsed arguments and returning the exit status.  Exit status: 0 success, 1 the job failed
(e.g. the final state was not reached), 2 bad input (a user's file or argument).
"""

from __future__ import annotations

import argparse
import importlib
import os
import sys
from collections.abc import Sequence

from knowledge.errors import InputError

# Sub-command modules, in the order ``cobot --help`` lists them.
COMMANDS: tuple[str, ...] = (
    "validate",
    "propose",
    "states",
    "teach",
    "compile",
    "run",
    "sweep",
    "demo",
    "constraints",
    "plan",
    "studio",
)

#: Each command's line in ``cobot --help``, so that the listing imports no command module (a
#: test checks that every module's own parser gives the same line).
SUMMARIES: dict[str, str] = {
    "validate": "check model, recipe, policy, teacher-script and plan files",
    "propose": "list the feasible actions in a state",
    "states": "explore the reachable state space",
    "teach": "teach a process by choosing among the proposed actions",
    "compile": "compile a policy into a behaviour tree and write its dumps",
    "run": "run a policy or recipe in the simulated cell",
    "sweep": "many seeded episodes on Ray, with deviations, and their summary",
    "demo": "teach, compile and run the heater example with a deviation; every artefact in --out",
    "constraints": "detect rigid constraints (grasps, joined parts) in a motion-capture recording",
    "plan": "learn, correct, transfer and show assembly plans",
    "studio": "teach a process, or correct a plan, in the browser (a local web page)",
}


def build_parser(only: str | None = None) -> argparse.ArgumentParser:
    """The parser of ``only``, one sub-command (its module alone is imported, so a command that
    needs no simulator or planner imports none of them); without ``only``, the listing of every
    sub-command by its :data:`SUMMARIES` line (no module imported)."""
    parser = argparse.ArgumentParser(
        prog="cobot",
        description=(
            "Teach a collaborative robot a human-robot assembly process, by choosing and by "
            "showing, and run it as a behaviour tree in a simulated UR10 cell."
        ),
    )
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    sub.required = True
    from skills.quiet import native_quiet

    if only is None:  # the listing (``cobot --help``, no or an unknown command): no module needed
        for name in COMMANDS:
            sub.add_parser(name, help=SUMMARIES.get(name, ""))
        return parser
    for name in COMMANDS:
        if name != only:
            continue
        with native_quiet():  # (a command module may import the simulator, which prints a banner)
            module = importlib.import_module(f"trees.cli.{name}")
        module.register(sub)
    return parser


def _named_command(argv: Sequence[str]) -> str | None:
    """The sub-command ``argv`` starts with, when it starts with a known one."""
    return argv[0] if argv and argv[0] in COMMANDS else None


def main(argv: Sequence[str] | None = None) -> int:
    args_list = list(sys.argv[1:] if argv is None else argv)
    parser = build_parser(_named_command(args_list))
    args = parser.parse_args(args_list)
    try:
        status = int(args.func(args))
    except InputError as error:
        for diagnostic in error.diagnostics:
            print(diagnostic, file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("cobot: interrupted", file=sys.stderr)
        return 130
    except BrokenPipeError:
        # The reader of our output went away (e.g. `cobot ... | head`): not an error of ours.
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
        return 0
    return status


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
