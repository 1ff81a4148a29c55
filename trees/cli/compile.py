"""``cobot compile POLICY --out DIR``: compile a taught policy into a behaviour tree and write
its dumps (text, DOT, SVG, JSON, BehaviorTree.CPP XML; see ``docs/running.md``)."""

from __future__ import annotations

import argparse
import sys

from knowledge.model import Model
from knowledge.policy import load_policy
from trees.cli._common import (
    DETAIL_HELP,
    detail_branch,
    file_stem,
    get_model,
    out_folder,
    positive_float,
)
from trees.compiler import ACTION_LIMIT_S, compile_policy
from trees.dumps import check_btcpp_xml, write_dumps


def register(sub: argparse._SubParsersAction) -> None:  # type: ignore[type-arg]
    p = sub.add_parser(
        "compile",
        help="compile a policy into a behaviour tree and write its dumps",
        description=(
            "Compile a taught policy into a reactive behaviour tree (a guarded branch for every "
            "state the policy knows, teaching for any other) and write it as text, DOT, SVG, "
            "JSON and BehaviorTree.CPP v4 XML (checked with BehaviorTree.CPP)."
        ),
    )
    p.add_argument("policy", metavar="POLICY", help="a policy file (kind: policy)")
    p.add_argument("--out", metavar="DIR", default="cobot-tree", help="output folder (default ./cobot-tree)")
    p.add_argument("--model", metavar="MODEL",
                   help="the model (default: the embedded model named by the policy's process)")
    p.add_argument("--stem", metavar="NAME", type=file_stem, default="tree", help="file name stem (default: tree)")
    p.add_argument("--png", action="store_true", help="also draw a PNG")
    p.add_argument("--detail", metavar="BRANCH", help=DETAIL_HELP)
    p.add_argument("--patience", type=positive_float, default=ACTION_LIMIT_S, metavar="S",
                   help=f"sim-time limit of one action [s] (default {ACTION_LIMIT_S:g})")
    p.add_argument("--dispatch", choices=("concurrent", "sequential"), default="concurrent",
                   help="one lane per agent, as cobot run runs it (default), or one action at a time")
    p.set_defaults(func=run)


def policy_model(process: str, model: str | None) -> Model:
    return get_model(model or process)


def run(args: argparse.Namespace) -> int:
    out_folder(args.out)
    profile = load_policy(args.policy)
    model = policy_model(profile.process, args.model)
    tree = compile_policy(model, profile, action_limit_s=args.patience,
                          concurrent=args.dispatch == "concurrent")
    paths = write_dumps(tree, args.out, args.stem, png=args.png, detail=detail_branch(tree, args.detail))
    check = check_btcpp_xml(paths["xml"])
    print(f"{tree.name}: {len(tree.branches)} branches (states the policy knows), "
          f"{sum(1 for _ in tree.iterate())} nodes; BehaviorTree.CPP loads the XML "
          f"({check.nodes} nodes)", file=sys.stdout)
    for suffix in sorted(paths):
        print(paths[suffix])
    return 0
