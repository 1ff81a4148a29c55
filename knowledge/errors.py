"""Errors raised at the boundary for bad user input.

Every problem found in a user's file is a :class:`Diagnostic`: a location (file, line,
column), a stable code, the dotted path in the document, and a message saying what was found,
what was expected and, where one fits, "did you mean ...?".  A batch of diagnostics is raised
as one :class:`InputError` subclass per input kind, so the command line can print them all as
``FILE:LINE:COL: CODE: message`` and exit with status 2, without a traceback.
"""

from __future__ import annotations

import difflib
from collections.abc import Iterable, Sequence
from dataclasses import dataclass


@dataclass(frozen=True)
class Diagnostic:
    """One problem in one input file.

    ``line`` and ``column`` are 1-based; 0 means "unknown" (e.g. a file that cannot be read).
    ``path`` is the dotted path in the document (``parts.base.mass``), empty for the root.
    """

    file: str
    line: int
    column: int
    code: str
    message: str
    path: str = ""

    def __str__(self) -> str:
        where = f"{self.path}: " if self.path else ""
        at = f"{self.file}:{self.line}:{self.column}" if self.line else self.file
        return f"{at}: {self.code}: {where}{self.message}"


class InputError(Exception):
    """Bad user input: one or more diagnostics.  ``kind`` names the input kind."""

    kind = "input"

    def __init__(self, diagnostics: Sequence[Diagnostic]):
        if not diagnostics:
            raise ValueError("InputError needs at least one diagnostic")
        self.diagnostics: tuple[Diagnostic, ...] = tuple(diagnostics)
        super().__init__("\n".join(str(d) for d in self.diagnostics))

    @property
    def codes(self) -> list[str]:
        return [d.code for d in self.diagnostics]


class ModelError(InputError):
    """A knowledge model file is invalid."""

    kind = "model"


class RecipeError(InputError):
    """A recipe file is invalid."""

    kind = "recipe"


class PolicyError(InputError):
    """A policy file is invalid."""

    kind = "policy"


class DemonstrationError(InputError):
    """A demonstration recording is malformed."""

    kind = "demonstration"


class UsageError(InputError):
    """A command-line argument is invalid (unknown model name, unknown action id, ...)."""

    kind = "usage"


def did_you_mean(word: str, candidates: Iterable[str]) -> str:
    """Return ``"; did you mean 'x'?"`` for the closest candidate, or ``""`` if none is close."""
    matches = difflib.get_close_matches(word, sorted(set(candidates)), n=1, cutoff=0.6)
    return f"; did you mean '{matches[0]}'?" if matches else ""


def one_of(candidates: Iterable[str], limit: int = 12) -> str:
    """Format the available choices for a message: ``a, b, c`` (shortened past ``limit``)."""
    items = sorted(set(candidates))
    if not items:
        return "(none)"
    if len(items) > limit:
        return ", ".join(items[:limit]) + f", ... ({len(items) - limit} more)"
    return ", ".join(items)
