"""``cobot studio``: teach a process by choosing, or correct a plan, in a browser (see
docs/studio.md)."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path
from typing import TYPE_CHECKING, Any

from knowledge.errors import Diagnostic, UsageError
from knowledge.model import Model
from knowledge.policy import SUFFIX, policy_path
from trees.cli._common import get_model
from trees.cli.teach import DEFAULT_POLICIES, make_executor, summary_text
from trees.teaching import Executor

if TYPE_CHECKING:
    from trees.studio.plan_commands import Files


def register(sub: argparse._SubParsersAction) -> None:  # type: ignore[type-arg]
    p = sub.add_parser(
        "studio",
        help="teach a process, or correct a plan, in the browser (a local web page)",
        description=(
            "Serve the teaching screen as a local web page: the state, the ranked proposals "
            "with their Q-values and steps left, the stage counts, why not, undo, mark final "
            "and quit, on the same session as `cobot teach`. The page is served on 127.0.0.1 "
            "only, with an access token in the printed link; one browser teaches, any other "
            "one watches. The policy file is locked while the studio runs. Given a plan file "
            "(kind: plan), the page corrects the plan instead: every edit is a `cobot plan edit` "
            "command, written to the plan and appended to its edit list."
        ),
    )
    p.add_argument("target", metavar="MODEL_OR_POLICY_OR_PLAN",
                   help="an embedded model's name (e.g. heater), a model file (with --user), "
                        f"a policy file <model>.<teacher>{SUFFIX} to go on teaching, or a plan "
                        "file (kind: plan) to correct")
    p.add_argument("--user", metavar="NAME",
                   help="the teacher (required with a model; taken from a policy file's name)")
    p.add_argument("--policies", metavar="DIR", default=None,
                   help=f"the directory of the policy files (default: ./{DEFAULT_POLICIES}/, or "
                        "the policy file's own)")
    p.add_argument("--no-sim", action="store_true",
                   help="carry out actions symbolically (instantly, by the model's effects)")
    p.add_argument("--seed", type=int, default=0, help="seed of the simulated cell (default 0)")
    p.add_argument("--real-human", action="store_true",
                   help="a person does the human steps and confirms each one on the page (Done / "
                        "It failed); the simulated human then repeats it in the simulated cell")
    p.add_argument("--host", default="127.0.0.1",
                   help="the address to listen on (default 127.0.0.1: this machine only); "
                        "another one opens the studio to the network (with a warning)")
    p.add_argument("--port", type=int, default=8080,
                   help="the port (default 8080; the next free one if it is taken)")
    p.add_argument("--log", metavar="EDITS",
                   help="with a plan: the edit list (kind: plan-edits) the edits are appended to "
                        "(default: PLAN's name with .edits.yaml, beside it)")
    p.add_argument("--out", metavar="PLAN",
                   help="with a plan: write the corrected plan here (default: in place)")
    p.set_defaults(func=run)


def plan_files(args: argparse.Namespace) -> Files | None:
    """The files of a plan studio when the target is a plan file, else None (and --log and
    --out are refused: they belong to plans)."""
    from trees.studio.plan_commands import Files

    target = Path(args.target)
    if target.suffix in (".yaml", ".yml") and target.is_file() and _kind(target) == "plan":
        if args.user or args.real_human:
            option = "--user" if args.user else "--real-human"
            raise UsageError([Diagnostic(option, 0, 0, "not-for-plans",
                                         f"{option} is for teaching; a plan file is corrected without it")])
        log = Path(args.log) if args.log else target.with_name(target.name.rsplit(".", 1)[0] + ".edits.yaml")
        for option, path in (("--log", log), ("--out", Path(args.out) if args.out else None)):
            if path is not None and path.is_dir():
                raise UsageError([Diagnostic(option, 0, 0, "bad-value", f"{path} is a folder; give a file name")])
        from knowledge.plans import read_plan

        read_plan(target)  # a bad plan: its diagnostics now, before anything is served
        if log.exists():
            from knowledge.plans import read_edits

            read_edits(log)  # appended to: it must be an edit list
        return Files(target, log, Path(args.out) if args.out else None)
    for option in ("log", "out"):
        if getattr(args, option):
            raise UsageError([Diagnostic(f"--{option}", 0, 0, "not-for-teaching",
                                         f"--{option} is for correcting a plan file (kind: plan)")])
    return None


def _kind(path: Path) -> str:
    from knowledge.yamlio import load_file

    root, _, _ = load_file(path)
    node = root.get("kind") if root is not None and root.kind == "map" else None
    return str(node.raw) if node is not None and node.kind == "scalar" else ""


def run_plan(files: Files, args: argparse.Namespace) -> int:
    from trees.studio.plan_app import PlanStudio

    studio = PlanStudio(files, host=args.host, port=args.port)
    words = _serve(studio, args.host, can="change this plan",
                   doing=f"correcting {files.plan}; edits appended to {files.log}",
                   interrupted="interrupted (every edit was written when it was made)")
    print(f"cobot studio: {words}", flush=True)
    return 0


#: The addresses that serve this machine only (any other one gets a warning).
LOCAL_HOSTS = ("127.0.0.1", "localhost", "::1")


def _serve(studio: Any, host: str, *, can: str, doing: str, interrupted: str) -> Any:
    """Start ``studio``, say what it does and where (warning that anyone who has the link
    ``can`` do that when it listens beyond this machine), and wait until it ends; what its
    ``wait()`` returns."""
    url = studio.start()
    if host not in LOCAL_HOSTS:
        print(f"cobot studio: WARNING: listening on {host}: anyone on the network who has "
              f"the link can {can}", file=sys.stderr)
    print(f"cobot studio: {doing}", flush=True)
    print(f"open {url}", flush=True)
    result = studio.wait()
    if studio.interrupted:
        print(f"cobot studio: {interrupted}", flush=True)
    return result


def resolve(args: argparse.Namespace) -> tuple[Model, str, Path]:
    """The model, the teacher and the policy directory the arguments name."""
    target = args.target
    if target.endswith(SUFFIX):
        path = Path(target)
        process, _, teacher = path.name[: -len(SUFFIX)].partition(".")
        if not teacher or "." in teacher:
            raise UsageError([Diagnostic(target, 0, 0, "bad-name",
                                         f"a policy file is named <model>.<teacher>{SUFFIX}")])
        if args.user and args.user != teacher:
            raise UsageError([Diagnostic("--user", 0, 0, "mismatch",
                                         f"this policy file is {teacher}'s, not {args.user}'s")])
        model = get_model(process)
        return model, teacher, Path(args.policies) if args.policies else path.parent
    if not args.user:
        raise UsageError([Diagnostic("--user", 0, 0, "missing",
                                     "name the teacher with --user NAME (or give a policy file)")])
    model = get_model(target)
    directory = Path(args.policies or DEFAULT_POLICIES)
    try:
        policy_path(directory, model.name, args.user)
    except ValueError as error:
        raise UsageError([Diagnostic("--user", 0, 0, "bad-name", str(error))]) from None
    return model, args.user, directory


def run(args: argparse.Namespace) -> int:
    from trees.studio.app import PolicyBusy, Studio
    from trees.studio.confirm import BrowserConfirm

    if not 0 < args.port < 65536:
        raise UsageError([Diagnostic("--port", 0, 0, "bad-value",
                                     f"a port is 1-65535, not {args.port}")])
    files = plan_files(args)
    if files is not None:
        return run_plan(files, args)
    model, teacher, directory = resolve(args)
    args.gui = False
    confirm = None
    if args.real_human and not args.no_sim:
        from skills.execution import SimExecutor
        from skills.simworld import CONTROL_PERIOD_S

        person = BrowserConfirm(wait_s=CONTROL_PERIOD_S)  # sim time keeps pace
        confirm = person

        def build() -> Executor:
            return SimExecutor(model, seed=args.seed, confirm=person)
    else:
        def build() -> Executor:
            return make_executor(model, args)
    studio = Studio(model, teacher, directory, build, host=args.host, port=args.port,
                    confirm=confirm)
    try:
        session = studio.open_session()
    except PolicyBusy as busy:
        studio.stop()
        print(f"cobot studio: {busy}", file=sys.stderr)
        return 1
    except BaseException:  # e.g. a bad policy file: reported by the caller
        studio.stop()
        raise
    summary = _serve(studio, args.host, can="teach this robot",
                     doing=f"teaching {model.name} as {teacher} ({session.path})",
                     interrupted="interrupted; the session has ended (every step was saved)")
    print(summary_text(summary), flush=True)
    return 0
