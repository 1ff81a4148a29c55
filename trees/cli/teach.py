"""``cobot teach``: teach a process by choosing, in a terminal or from a script.

The terminal is one front end of :class:`trees.teaching.TeachingSession`: in each state it
prints the numbered, ranked menu (with the agents and whose policy would pick each action) and
reads a command: a number picks, ``u`` undoes the last step, ``f`` marks the state final, ``w``
says why the other candidates are not proposed, ``q`` (or the end of the input) quits.  A
bad command is answered and asked again.  ``--script FILE`` and ``--target FILE`` replace the
person by a scripted teacher on the same code path.
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Callable
from typing import TextIO

from knowledge.errors import Diagnostic, UsageError
from knowledge.learning import Change
from knowledge.model import Model
from knowledge.policy import policy_path
from knowledge.proposals import STATIC_REASONS, Action, Rejection
from knowledge.recipe import load_recipe
from trees.cli._common import check_display, get_model, model_arg, out_folder, seed, table
from trees.teaching import (
    Choice,
    Event,
    Executor,
    ScriptTeacher,
    SessionError,
    StepResult,
    Summary,
    SymbolicExecutor,
    TargetTeacher,
    Teacher,
    TeachingSession,
    UndoResult,
    drive,
    load_script,
)

#: Where policy files go unless ``--policies`` says otherwise.
DEFAULT_POLICIES = "policies"


def register(sub: argparse._SubParsersAction) -> None:  # type: ignore[type-arg]
    p = sub.add_parser(
        "teach",
        help="teach a process by choosing among the proposed actions",
        description=(
            "Teach a model's process step by step: in each state choose one of the feasible "
            "actions, ranked by your own policy and then by the other teachers'. The chosen "
            "action is carried out (in the simulated cell, or symbolically with --no-sim) and "
            "learned; the policy file is saved after every step. Commands: a number picks, "
            "u undo, f mark the state final, w why not, q quit (also end of input)."
        ),
    )
    model_arg(p)
    p.add_argument("--user", required=True, metavar="NAME",
                   help="the teacher: the profile is the policy file <model>.<NAME>.policy.yaml")
    p.add_argument("--policies", metavar="DIR", default=DEFAULT_POLICIES,
                   help=f"the directory of the policy files (default: ./{DEFAULT_POLICIES}/)")
    who = p.add_mutually_exclusive_group()
    who.add_argument("--script", metavar="FILE",
                     help="play a teacher script (kind: teacher-script) instead of asking")
    who.add_argument("--target", metavar="FILE",
                     help="follow a recipe: pick its next action in each state from the menu")
    p.add_argument("--no-sim", action="store_true",
                   help="carry out actions symbolically (instantly, by the model's effects)")
    p.add_argument("--seed", type=seed, default=0, help="seed of the simulated cell (default 0)")
    p.add_argument("--gui", action="store_true", help="show the simulated cell in a window")
    p.add_argument("--real-human", action="store_true",
                   help="a person does the human steps and confirms each one (Enter: done, f: failed); "
                        "the simulated human then repeats it in the simulated cell")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    out: TextIO = sys.stdout
    out_folder(args.policies, "--policies")
    if not args.no_sim:
        check_display(args.gui)
    elif args.gui or args.real_human or args.seed:
        used = [o for o, on in (("--gui", args.gui), ("--real-human", args.real_human), ("--seed", args.seed)) if on]
        raise UsageError([Diagnostic(used[0], 0, 0, "unused-option",
                                     f"{', '.join(used)} acts on the simulated cell; --no-sim has none")])
    model = get_model(args.model)
    teacher: Teacher
    if args.script:
        teacher = ScriptTeacher(load_script(args.script, model))
    elif args.target:
        recipe = load_recipe(args.target)
        if recipe.model.name != model.name:
            raise UsageError([Diagnostic(args.target, 0, 0, "mismatch",
                                         f"this recipe is for model '{recipe.model.name}', not '{model.name}'")])
        teacher = TargetTeacher.from_recipe(recipe)
    else:
        teacher = TerminalTeacher(sys.stdin, out, announce=not args.no_sim)
    try:
        policy_path(args.policies, model.name, args.user)
    except ValueError as error:
        raise UsageError([Diagnostic("--user", 0, 0, "bad-name", str(error))]) from None
    session = TeachingSession.open(model, args.user, args.policies, make_executor(model, args))
    if isinstance(teacher, TerminalTeacher) and not args.no_sim and not getattr(args, "real_human", False):
        watch_sim_time(session.executor, out)
    session.progress = lambda line: print(f"  {line}", file=out, flush=True)
    try:
        print(header(session), file=out)
        report = teacher.report if isinstance(teacher, TerminalTeacher) else scripted_report(session, out)
        summary = drive(session, teacher, report)
    finally:
        close = getattr(session.executor, "close", None)
        if callable(close):
            close()
    print(summary_text(summary), file=out)
    return 0


def watch_sim_time(executor: Executor, out: TextIO) -> None:
    """A live sim-time line on ``out`` while the cell carries out each action (only on a
    terminal; with ``--real-human`` the person's prompts use the terminal instead)."""
    from trees.teaching.ticker import Ticker

    def watch(action: Action) -> Ticker:
        return Ticker(out, action.describe(), lambda: executor.world.sim_time_s)  # type: ignore[attr-defined]

    executor.watch = watch  # type: ignore[attr-defined]


def make_executor(model: Model, args: argparse.Namespace) -> Executor:
    """The simulated cell (:class:`skills.execution.SimExecutor`), or with ``--no-sim`` the
    symbolic executor that applies each action's effect at once."""
    if args.no_sim:
        return SymbolicExecutor(model)
    from skills.quiet import native_quiet

    with native_quiet():
        from skills.execution import SimExecutor

    confirm = None
    if getattr(args, "real_human", False):
        from skills.simworld import CONTROL_PERIOD_S, TerminalConfirm

        confirm = TerminalConfirm(sys.stdin, sys.stdout, wait_s=CONTROL_PERIOD_S)  # sim time keeps pace
    return SimExecutor(model, seed=args.seed, gui=args.gui, confirm=confirm)


# ---------------------------------------------------------------------------------------------
# Text


def header(session: TeachingSession) -> str:
    model = session.model
    prior = ", ".join(o.teacher for o in session.others) or "none"
    known = len([s for s, row in session.profile.q.items() if row])
    return "\n".join([
        f"{model.name}: {model.title}" if model.title else model.name,
        f"teacher {session.teacher}: {session.path} ({known} states taught; prior: {prior})",
    ])


def menu(session: TeachingSession) -> str:
    """The current state and its numbered, ranked options, in 80 columns: who, what, ``Q`` as
    this teacher's value / the other teachers' sum (the ranking keys, in that order; ``-`` for
    none), ``left``: the steps still needed after it (the next key), and ``by``: whose policy
    would pick it.  (``cobot propose`` lists the action ids.)"""
    s = session.stages
    lines = ["", wrap(f"step {session.steps + 1}: {session.state.describe()}", "  ")]
    if session.done:
        lines.append("the process is complete (final state)")
        return "\n".join(lines)
    lines.append(f"stages: all {s.all} -> capable {s.capable} -> feasible {s.feasible}")
    rows = []
    for o in session.options():
        who = (["you"] if o.own_pick else []) + list(o.others_pick)
        what = o.action.name.replace("_", " ") + f" {o.action.part}" + (f" -> {o.action.target}" if o.action.target else "")
        rows.append([str(o.index), "+".join(o.action.agents), what, f"{_q(o.own_q)}/{_q(o.prior_q)}",
                     "" if o.to_go is None else str(o.to_go), ", ".join(who)])
    lines.append(table(rows, ["#", "agent", "action", "Q", "left", "by"]))
    return "\n".join(lines)


#: Width of the terminal teacher's text [characters].
WIDTH = 80


def wrap(text: str, indent: str) -> str:
    """``text`` folded to :data:`WIDTH` columns, continuation lines indented by ``indent``."""
    import textwrap

    return textwrap.fill(text, WIDTH, subsequent_indent=indent, break_on_hyphens=False, break_long_words=False)


def _q(value: float) -> str:
    return f"{value:.2f}" if value else "-"


def prompt(session: TeachingSession) -> str:
    if session.done:
        return "u undo, w why not, q quit> "
    return f"choose 1-{len(session.options())}, u undo, f final, w why not, q quit> "


def why_not_text(groups: dict[str, tuple[Rejection, ...]]) -> str:
    """The rejections by reason; the model's facts and the atomic candidates as counts only
    (``cobot propose --why=all`` lists them)."""
    lines = ["why not:"]
    for reason, items in groups.items():
        lines.append(f"{reason} ({len(items)}):")
        if reason in STATIC_REASONS:
            lines.append("  (facts of the model, the same in every state; `cobot propose --why=all`)")
        elif reason == "hierarchy":
            lines.append("  (atomic actions: only steps of the proposed basic and collaborative ones)")
        else:
            lines.extend(wrap(f"  {r.id}: {r.detail}", "      ") for r in items)
    return "\n".join(lines)


def event_text(event: Event) -> str:
    if isinstance(event, StepResult):
        took = f" ({event.outcome.duration_s:.1f} s sim time)" if event.outcome.duration_s else ""
        if event.ok:
            return f"  {event.outcome.message or 'done: ' + event.action.describe()}{took}"
        return (f"  FAILED: {event.outcome.message}{took}; nothing learned; now: "
                f"{event.state.describe()}")
    if isinstance(event, UndoResult):
        text = f"  undone: {event.description}"
        if not event.exact:
            text += " (another session has taught this state since; its newer values are kept)"
        if event.world:
            text += f"\n  note: {event.world}"
        return text
    if isinstance(event, Change):
        return "  marked final"
    if isinstance(event, dict):
        return why_not_text(event)
    return "  nothing to undo"


def scripted_report(session: TeachingSession, out: TextIO) -> Callable[[Choice, Event], None]:
    """One line per command of a scripted teacher."""

    def report(choice: Choice, event: Event) -> None:
        if isinstance(event, StepResult):
            print(f"step {len(session.results)}: {event.action.id} (rank {event.rank} of "
                  f"{event.shown})", file=out)
        elif choice.kind != "why":
            print(choice.kind, file=out)
        print(event_text(event), file=out)

    return report


def summary_text(summary: Summary) -> str:
    def n(count: int, word: str) -> str:
        return f"{count} {word}{'' if count == 1 else 's'}"

    done = "the process is complete" if summary.final else "the process is not complete"
    lines = [
        "",
        f"taught {n(summary.steps, 'step')} with {n(summary.clicks, 'click')} "
        f"({n(summary.picks, 'pick')}, {n(summary.undos, 'undo')}, {n(summary.finals, 'final mark')}"
        + (f", {n(summary.failures, 'failed execution')}" if summary.failures else "") + ")",
        done,
    ]
    if summary.saved:
        lines.append(f"policy saved to {summary.path}")
    else:
        lines.append(f"nothing taught; no policy file written ({summary.path})")
    return "\n".join(lines)


# ---------------------------------------------------------------------------------------------
# The terminal teacher


class TerminalTeacher:
    """A person at a terminal: menus and answers on ``out``, commands read from ``stdin``.

    The end of the input (or Ctrl-C at the prompt) quits; every taught step is already saved.
    """

    def __init__(self, stdin: TextIO, out: TextIO, announce: bool = False):
        self.stdin = stdin
        self.out = out
        self.announce = announce  # say that a pick is being carried out (the simulator takes a while)
        self._menu_due = True

    def choose(self, session: TeachingSession) -> Choice:
        while True:
            if self._menu_due:
                print(menu(session), file=self.out)
                self._menu_due = False
            self.out.write(prompt(session))
            self.out.flush()
            try:
                line = self.stdin.readline()
            except KeyboardInterrupt:
                line = ""
            if line and not _isatty(self.stdin):
                self.out.write(line if line.endswith("\n") else line + "\n")  # echo piped input
            if not line:
                self.out.write("\n")
                return Choice("quit")
            choice = self.parse(line.strip(), session)
            if choice is not None and choice.kind == "final" and session.done:
                print("  this state is already final: u undo, or q quit", file=self.out)
                continue
            if choice is not None and choice.kind == "pick" and self.announce:
                try:
                    option = session.find(choice.action)  # type: ignore[arg-type]
                except SessionError:
                    return choice  # the session says what is wrong
                print(f"  carrying out {option.action.describe()} in the simulated cell ...",
                      file=self.out, flush=True)
            if choice is not None:
                return choice

    def parse(self, text: str, session: TeachingSession) -> Choice | None:
        """The command typed, or None (after saying what is expected)."""
        commands = {"u": "undo", "f": "final", "w": "why", "q": "quit"}
        word = text.lower()
        if word in commands:
            return Choice(commands[word])
        if word in commands.values():
            return Choice(word)
        if text.isdigit():
            return Choice("pick", int(text))
        options = session.options()
        expected = f"a number 1-{len(options)}, " if options else ""
        print(f"  '{text}' is not a command: type {expected}u, f, w or q", file=self.out)
        return None

    def rejected(self, choice: Choice, error: SessionError) -> None:
        print(f"  {error}", file=self.out)

    def report(self, choice: Choice, event: Event) -> None:
        print(event_text(event), file=self.out)
        self._menu_due = True


def _isatty(stream: TextIO) -> bool:
    try:
        return stream.isatty()
    except (AttributeError, ValueError):
        return False
