"""``cobot propose``: the feasible actions in a state, the stage counts, and why-nots."""

from __future__ import annotations

import argparse
from collections import defaultdict

from knowledge.proposals import REASONS, STATIC_REASONS, Proposal, engine_for
from knowledge.state import ProcessState
from trees.cli._common import get_model, model_arg, print_json, table


def register(sub: argparse._SubParsersAction) -> None:  # type: ignore[type-arg]
    p = sub.add_parser(
        "propose",
        help="list the feasible actions in a state",
        description=(
            "List the actions that are feasible in a state of a model's process, with the number "
            "of candidates left after each proposal stage (all, capable, feasible). The state is "
            "the initial one, after the actions given with --after."
        ),
    )
    model_arg(p)
    p.add_argument("--after", metavar="ACTION_ID", action="append", default=[],
                   help="apply this action first (repeatable, in order); ids as listed by this command")
    p.add_argument("--json", action="store_true", help="print a JSON object instead of a menu")
    p.add_argument("--why", nargs="?", const="state", choices=("state", "all"),
                   help="also say why each other candidate was rejected (`all`: with the model-level reasons in full)")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    model = get_model(args.model)
    engine = engine_for(model)
    state = ProcessState.initial(model)
    for aid in args.after:
        state = engine.apply(state, engine.action(state, aid))
    proposal = engine.propose(state, explain=bool(args.json or args.why))
    if args.json:
        print_json({
            "model": model.name,
            "state": state.key,
            "final": state.is_final(model),
            "stages": {"all": proposal.stages.all, "capable": proposal.stages.capable,
                       "feasible": proposal.stages.feasible},
            "actions": [a.as_dict() for a in proposal.actions],
            "rejected": [r.as_dict() for r in proposal.rejected],
        })
        return 0
    print(menu(model.name, model.title, proposal, state.is_final(model)))
    if args.why:
        print()
        print(why_not(proposal, full=args.why == "all"))
    return 0


def menu(name: str, title: str, proposal: Proposal, final: bool) -> str:
    s = proposal.stages
    lines = [f"{name}: {title}" if title else name,
             f"state: {proposal.state.describe()}" + ("  [final]" if final else ""),
             f"stages: all {s.all} -> capable {s.capable} -> feasible {s.feasible}", ""]
    if not proposal.actions:
        lines.append("no feasible action" + (" (the process is complete)" if final else ""))
        return "\n".join(lines)
    rows = []
    for i, a in enumerate(proposal.actions, 1):
        rows.append([str(i), " + ".join(a.agents), a.name.replace("_", " "), a.part, a.target or "", a.id])
    lines.append(table(rows, ["#", "agent", "action", "part", "target", "id"]))
    return "\n".join(lines)


def why_not(proposal: Proposal, full: bool) -> str:
    groups: dict[str, list[str]] = defaultdict(list)
    for r in proposal.rejected:
        groups[r.reason].append(f"  {r.id}: {r.detail}")
    lines = ["why not:"]
    for reason in REASONS:
        items = groups.get(reason, [])
        if not items:
            continue
        lines.append(f"{reason} ({len(items)}):")
        if reason in STATIC_REASONS and not full:
            lines.append("  (facts of the model, the same in every state; --why=all lists them)")
        else:
            lines.extend(items)
    return "\n".join(lines)
