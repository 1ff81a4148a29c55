"""Helpers shared by the sub-commands."""

from __future__ import annotations

import json
import sys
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
