"""``cobot validate``: check models, recipes, policies, teacher scripts, plans, plan edit lists
and symbols files; every error as FILE:LINE:COL."""

from __future__ import annotations

import argparse
import importlib
import sys
from collections.abc import Callable
from pathlib import Path
from typing import Any

from knowledge.errors import Diagnostic, InputError
from knowledge.yamlio import load_file

#: File kind (the top-level `kind:` key) -> "module:function" that loads and validates it.
LOADERS: dict[str, str] = {
    "model": "knowledge.model:load_model",
    "policy": "knowledge.policy:load_policy",
    "recipe": "knowledge.recipe:load_recipe",
    "teacher-script": "trees.teaching:check_script",
    "plan": "knowledge.plans.plan:read_plan",
    "plan-edits": "knowledge.plans.edits:read_edits",
    "symbols": "knowledge.demonstrations.symbols:read_symbols",
    "product": "knowledge.demonstrations.productfile:read_product",
}


def register_kind(kind: str, loader: str) -> None:
    """Let another layer add a file kind (``"recipe"``, ``"policy"``, ...)."""
    LOADERS[kind] = loader


def register(sub: argparse._SubParsersAction) -> None:  # type: ignore[type-arg]
    p = sub.add_parser(
        "validate",
        help="check model, recipe, policy, teacher-script and plan files",
        description=("Check files; each problem is printed as FILE:LINE:COL: CODE: message. The kind "
                     f"of each file is its top-level `kind:` ({', '.join(sorted(LOADERS))}). "
                     "Exit status 0 when every file is valid, 2 otherwise."),
    )
    p.add_argument("files", metavar="FILE", nargs="+",
                   help="files to check (an embedded model's name, e.g. heater, checks its file in the package)")
    p.add_argument("-q", "--quiet", action="store_true", help="print only the problems")
    p.set_defaults(func=run)


def _loader(kind: str) -> Callable[[str], Any]:
    module, func = LOADERS[kind].split(":")
    return getattr(importlib.import_module(module), func)  # type: ignore[no-any-return]


def check_file(path: str) -> list[Diagnostic]:
    """All problems of one file (empty when valid)."""
    root, diagnostics, display = load_file(path)
    if root is None:
        return diagnostics
    kind_node = root.get("kind") if root.kind == "map" else None
    kind = kind_node.raw if kind_node is not None and kind_node.kind == "scalar" else None
    if kind not in LOADERS:
        from knowledge.errors import did_you_mean, one_of
        mark = kind_node.mark if kind_node is not None else root.mark
        found = f"'{kind}'" if kind else "no `kind:` key"
        return diagnostics + [Diagnostic(display, mark.line, mark.column, "wrong-kind",
                                         f"found {found}; expected a top-level `kind:` of {one_of(LOADERS)}"
                                         + (did_you_mean(kind, LOADERS) if kind else ""), "kind")]
    try:
        _loader(kind)(path)
    except InputError as error:
        return list(error.diagnostics)
    return []


def run(args: argparse.Namespace) -> int:
    from knowledge.model import embedded_models, model_path

    bad = 0
    embedded = embedded_models()
    for path in args.files:
        # an embedded model's name (``heater``) that names no file: its file in the package
        problems = check_file(str(model_path(path)) if path in embedded and not Path(path).exists() else path)
        for d in problems:
            print(d, file=sys.stderr)
        if problems:
            bad += 1
        elif not args.quiet:
            print(f"{path}: ok")
    return 2 if bad else 0
