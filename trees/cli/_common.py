"""Helpers shared by the sub-commands."""

from __future__ import annotations

import json
import os
import sys
from pathlib import Path
from typing import Any

from knowledge.model import Model, load_model


def model_arg(parser: Any) -> None:
    parser.add_argument("model", metavar="MODEL",
                        help="an embedded model's name (e.g. heater) or the path of a model file")


def get_model(name: str) -> Model:
    return load_model(name)


def print_json(data: Any) -> None:
    json.dump(data, sys.stdout, indent=2, sort_keys=False)
    sys.stdout.write("\n")


def table(rows: list[list[str]], header: list[str]) -> str:
    """A plain text table with left-aligned columns."""
    widths = [max(len(str(r[i])) for r in rows + [header]) for i in range(len(header))]
    lines = ["  ".join(h.ljust(w) for h, w in zip(header, widths, strict=True)).rstrip()]
    lines.append("  ".join("-" * w for w in widths))
    for r in rows:
        lines.append("  ".join(str(c).ljust(w) for c, w in zip(r, widths, strict=True)).rstrip())
    return "\n".join(lines)


# ---------------------------------------------------------------------------------------------
# Argument types: a bad value is an argparse error (usage, exit 2) before any work is done.


def finite_float(text: str) -> float:
    """A finite number (``nan`` and ``inf`` are refused)."""
    import argparse
    import math

    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"'{text}' is not a number") from None
    if not math.isfinite(value):
        raise argparse.ArgumentTypeError(f"'{text}' is not a finite number")
    return value


def unit_quaternion(values: list[float], option: str = "--quaternion") -> None:
    """Refuse a quaternion that cannot be normalised (all components zero): exit 2."""
    from knowledge.errors import Diagnostic, UsageError

    if sum(v * v for v in values) < 1e-12:
        raise UsageError([Diagnostic(option, 0, 0, "bad-value",
                                     "a zero quaternion is no rotation; give W X Y Z with a non-zero "
                                     "component (1 0 0 0: no rotation)")])


def _number(text: str, kind: type, what: str, ok: Any) -> Any:
    import argparse
    import math

    try:
        value = kind(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"'{text}' is not {'an integer' if kind is int else 'a number'}") from None
    if (kind is float and not math.isfinite(value)) or not ok(value):
        raise argparse.ArgumentTypeError(f"'{text}': expected {what}")
    return value


def seed(text: str) -> int:
    """A random seed: an integer from 0 to 2**32 - 1 (what the simulator's generators take)."""
    return _number(text, int, "a seed from 0 to 4294967295", lambda v: 0 <= v < 2**32)


def positive_int(text: str) -> int:
    return _number(text, int, "a whole number of at least 1", lambda v: v >= 1)


def positive_float(text: str) -> float:
    return _number(text, float, "a number greater than 0", lambda v: v > 0)


def out_folder(path: str, option: str = "--out") -> Path:
    """An output folder that exists or can be made: refuse (exit 2) a path that is a file, or
    under a file, before any work is done."""
    from knowledge.errors import Diagnostic, UsageError

    folder = Path(path)
    for p in (folder, *folder.parents):
        if p.exists():
            if not p.is_dir():
                where = "is a file" if p == folder else f"is under {p}, which is a file"
                raise UsageError([Diagnostic(option, 0, 0, "bad-value",
                                             f"{path} {where}; give a folder (it is made if needed)")])
            if not os.access(p, os.W_OK | os.X_OK):
                raise UsageError([Diagnostic(option, 0, 0, "bad-value", f"{p} cannot be written")])
            break
    return folder


DETAIL_HELP = ("the branch the detail view (STEM-detail.svg) shows: its number in process order, "
               "its state key or its action id (default: the branch spliced in by teaching, else "
               "the first that failed, else 1)")


def detail_branch(tree: Any, detail: str | None, run: Any = None) -> int | None:
    """``--detail``: the tree's branch for the detail view, or exit 2 listing its branches."""
    from knowledge.errors import Diagnostic, UsageError
    from trees.dumps import BranchChoiceError, check_detail

    try:
        return check_detail(tree, detail, run)
    except BranchChoiceError as error:
        raise UsageError([Diagnostic("--detail", 0, 0, "unknown-branch", str(error))]) from None


def file_stem(text: str) -> str:
    """A file name stem: a plain name, no folder (``../x`` is refused)."""
    import argparse
    import re

    if not re.fullmatch(r"[A-Za-z0-9_][A-Za-z0-9_.\-]*", text) or ".." in text:
        raise argparse.ArgumentTypeError(f"'{text}' is not a plain file name stem (letters, digits, _ . -; "
                                         "no folders)")
    return text


def check_display(gui: bool) -> None:
    """``--gui`` needs a display: refuse it (exit 2) at once when there is none, before the
    simulator is started (it would print its own noise and then fail)."""
    from knowledge.errors import Diagnostic, UsageError

    if gui and sys.platform.startswith("linux") and not (os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY")):
        raise UsageError([Diagnostic("--gui", 0, 0, "no-display",
                                     "there is no display to open the simulator's window on (DISPLAY is not set); "
                                     "run without --gui (headless), or from a desktop session")])


def input_file(path: str, what: str) -> None:
    """Refuse (exit 2) a file argument that names nothing, with a hint when it is an embedded
    model's name given where a file is expected."""
    from knowledge.errors import Diagnostic, UsageError, did_you_mean
    from knowledge.model import embedded_models

    if Path(path).exists():
        return
    names = embedded_models()
    if path in names:
        hint = f"'{path}' is an embedded model's name, not a file; {what}"
    else:
        hint = "no such file" + did_you_mean(path, [p.name for p in Path(path).parent.glob("*.yaml")]
                                                  if Path(path).parent.is_dir() else [])
    raise UsageError([Diagnostic(path, 1, 1, "file-not-found", hint)])


def expect_kind(path: str, kind: str, command: str) -> None:
    """Refuse (exit 2) a file whose top-level ``kind:`` names another kind, in one line at that
    key (instead of a list of the keys the expected kind would need)."""
    from knowledge.errors import Diagnostic, UsageError
    from knowledge.yamlio import load_file

    root, _, display = load_file(path)
    node = root.get("kind") if root is not None and root.kind == "map" else None
    if node is not None and node.kind == "scalar" and node.raw and node.raw != kind:
        raise UsageError([Diagnostic(display, node.mark.line, node.mark.column, "wrong-kind",
                                     f"this is a '{node.raw}' file; {command} takes a {kind} (kind: {kind})",
                                     "kind")])
