"""Every subcommand, with generated arguments and generated or mutated files.

Properties (hypothesis), for every command line drawn:

* the exit status is 0, 1 or 2 (argparse's own usage errors are 2 as well);
* nothing escapes as an exception (no traceback), and nothing says "Traceback";
* every message about one of the files given is ``FILE:LINE:COL: CODE: ...`` (a file that
  cannot be read at all: at ``FILE:1:1``);
* a command that fails changes no file that existed before it.

The files are mutations of valid ones (a model, a recipe, a policy, a teacher script, a plan,
an edit list, a symbols file): lines deleted, swapped or replaced by hostile snippets (huge
integers, control characters, open brackets, aliases, tags, non-numbers).  Most commands run
without the simulated cell (``--no-sim``, ``--symbolic``); the simulator commands get tiny
jobs that go past their argument checks into the cell: ``run`` with ``--limit 0.2`` [s of sim
time], ``teach`` that quits at the first prompt, a one-part plan (``cobot run PLAN``, which
refuses it as incomplete once loaded).  ``plan learn`` learns from a one-fact symbols file and
``plan transfer`` maps the chair plan onto the bench.  The examples are
derandomized so that CI runs the same ones every time; ``COBOT_HARNESS_EXAMPLES=500`` explores
more locally.
"""

from __future__ import annotations

import contextlib
import io
import os
import re
import tempfile
import time
from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from knowledge.model import model_path
from trees import cli

ROOT = Path(__file__).resolve().parents[2]
EXAMPLES = int(os.environ.get("COBOT_HARNESS_EXAMPLES", "40"))

HEATER_STEPS = [
    "human:pick_and_place:base:fixture",
    "robot:pick_and_insert:heater:base",
    "robot:pick_and_hold:ring",
    "robot+human:handover_and_insert:ring:heater+base",
    "human:pick_and_insert:tray:heater+base+ring",
]


def _policy_text() -> str:
    """A policy taught from the recipe (symbolically), as a user would have it."""
    with tempfile.TemporaryDirectory() as folder:
        status, _, err = call(["teach", "heater", "--user", "anna", "--policies", folder, "--no-sim",
                               "--target", str(ROOT / "recipes" / "heater.yaml")])
        assert status == 0, err
        return (Path(folder) / "heater.anna.policy.yaml").read_text(encoding="utf-8")


SEEDS: dict[str, str] = {}

#: The smallest symbols file a plan learner learns from: one symbol, one demonstrated fact.
SYMBOLS = """\
kind: symbols
version: 1
product: chair
symbols:
  - id: C1
    transform: {position_m: [0.0, 0.0, 0.12], quaternion_wxyz: [1.0, 0.0, 0.0, 0.0]}
relations:
  - demonstration: d0
    facts:
      - {predicate: is_constraint, o1: /chair/seating, o2: /chair/leg1, c: C1, frame: 1}
"""

#: A one-part chair plan (what ``plan learn`` makes of :data:`SYMBOLS`).
PLAN1 = """\
kind: plan
version: 1
product: chair
root: /chair/seating
parts:
  - {name: /chair/leg1, type: leg}
  - {name: /chair/seating, type: seating}
constraints:
  - child: /chair/leg1
    parent: /chair/seating
    symbol: C1
    position_m: [0.0, 0.0, 0.12]
    quaternion_wxyz: [1.0, 0.0, 0.0, 0.0]
    dof: {translation_m: [0.0, 0.0, 0.0, 0.0, 0.0, 0.0], rotation_rpy_rad: [0.0, 0.0, 0.0, 0.0, 0.0, 0.0]}
steps: [/chair/leg1]
provenance: []
edits: []
"""


def seeds() -> dict[str, str]:
    """The valid files the mutations start from (file name -> text)."""
    if not SEEDS:
        SEEDS.update({
            "model.yaml": model_path("heater").read_text(encoding="utf-8"),
            "recipe.yaml": (ROOT / "recipes" / "heater.yaml").read_text(encoding="utf-8"),
            "policy.yaml": _policy_text(),
            "script.yaml": "kind: teacher-script\nversion: 1\nmodel: heater\nchoices:\n"
                           + "".join(f"  - {a}\n" for a in HEATER_STEPS[:2]) + "  - undo\n"
                           + "".join(f"  - {a}\n" for a in HEATER_STEPS[1:]) + "  - quit\n",
            "plan.yaml": (ROOT / "recipes" / "chair.yaml").read_text(encoding="utf-8"),
            "edits.yaml": (ROOT / "recipes" / "chair-edits.yaml").read_text(encoding="utf-8"),
            "symbols.yaml": SYMBOLS,
            "plan1.yaml": PLAN1,
            "product.yaml": (ROOT / "knowledge" / "demonstrations" / "products" / "stool.yaml").read_text(
                encoding="utf-8"),
        })
    return SEEDS


HOSTILE = [
    "9" * 5000, "-" + "9" * 4500, "nan", "-1", "0", "1e999", "0x1F", "yes", "1:30", "~", "''",
    "\x01", "\t", "\ufeff", "é", "[[[[", "{", "}", "- - -", "key: [1, 2", "&a x", "*a", "*undefined",
    "!!python/object/apply:os.system ['true']", "!custom x", "<<: {a: 1}", "---", "...", "%YAML 1.1",
    "kind: model", "kind: policy", "kind: recipe", "kind: plan", "version: 2", "x" * 300,
    "  - robot:pick_and_hold:heater", "  - {pick_and_place: {agent: robot, part: ring, target: base}}",
    "states: {}", "steps: []", "choices: [undo, undo, final, final]",
]

mutation = st.one_of(
    st.tuples(st.just("delete"), st.integers(0, 400)),
    st.tuples(st.just("replace"), st.integers(0, 400), st.sampled_from(HOSTILE)),
    st.tuples(st.just("insert"), st.integers(0, 400), st.sampled_from(HOSTILE)),
    st.tuples(st.just("swap"), st.integers(0, 400), st.integers(0, 400)),
    st.tuples(st.just("truncate"), st.integers(0, 20000)),
    st.tuples(st.just("token"), st.integers(0, 4000), st.sampled_from(HOSTILE)),
)


def mutate(text: str, ops: list[tuple]) -> str:
    lines = text.split("\n")
    for op in ops:
        n = max(len(lines), 1)
        if op[0] == "delete" and lines:
            del lines[op[1] % n]
        elif op[0] == "replace" and lines:
            lines[op[1] % n] = op[2]
        elif op[0] == "insert":
            lines.insert(op[1] % (n + 1), op[2])
        elif op[0] == "swap" and lines:
            i, j = op[1] % n, op[2] % n
            lines[i], lines[j] = lines[j], lines[i]
        elif op[0] == "truncate":
            joined = "\n".join(lines)
            lines = joined[: op[1] % (len(joined) + 1)].split("\n")
        elif op[0] == "token":
            joined = "\n".join(lines)
            words = list(re.finditer(r"[A-Za-z0-9_.+:@/-]+", joined))
            if words:
                w = words[op[1] % len(words)]
                joined = joined[: w.start()] + op[2] + joined[w.end():]
            lines = joined.split("\n")
    return "\n".join(lines)


VALUES = ["-1", "0", "1", "3", "nan", "inf", "1e999", "-0.5", "../x", "x/../../y", "", "heater", "chair",
          "shortest", "shortest-path", "{file}", "{dir}", "{missing}", "{other}"]
value = st.sampled_from(VALUES)

# Command templates: {f} is the mutated file, {d} a fresh output folder, {v} a drawn value.
TEMPLATES: list[tuple[str, list[str]]] = [
    ("model.yaml", ["validate", "{f}"]),
    ("model.yaml", ["propose", "{f}"]),
    ("model.yaml", ["propose", "{f}", "--after", "{v}", "--why=all"]),
    ("model.yaml", ["states", "{f}", "--limit", "{v}"]),
    ("model.yaml", ["teach", "{f}", "--user", "anna", "--no-sim", "--policies", "{d}"]),
    ("recipe.yaml", ["validate", "{f}"]),
    ("recipe.yaml", ["run", "{f}", "--symbolic", "--out", "{d}"]),
    ("recipe.yaml", ["run", "{f}", "--symbolic", "--out", "{d}", "--teacher", "{v}"]),
    ("recipe.yaml", ["teach", "heater", "--user", "{v}", "--no-sim", "--target", "{f}", "--policies", "{d}"]),
    ("policy.yaml", ["validate", "{f}"]),
    ("policy.yaml", ["compile", "{f}", "--out", "{d}", "--stem", "{v}"]),
    ("policy.yaml", ["compile", "{f}", "--out", "{d}", "--patience", "{v}"]),
    ("policy.yaml", ["run", "{f}", "--symbolic", "--out", "{d}", "--deviate", "unknown-state",
                     "--teacher", "shortest-path", "--limit", "{v}"]),
    ("policy.yaml", ["run", "{f}", "--seed", "-1", "--out", "{d}"]),  # refused before the cell starts
    ("script.yaml", ["validate", "{f}"]),
    ("script.yaml", ["teach", "heater", "--user", "anna", "--no-sim", "--script", "{f}", "--policies", "{d}"]),
    ("plan.yaml", ["validate", "{f}"]),
    ("plan.yaml", ["plan", "show", "{f}"]),
    ("plan.yaml", ["plan", "edit", "{f}", "adjust", "/chair/leg1", "--position", "{v}", "0", "0"]),
    ("plan.yaml", ["plan", "edit", "{f}", "adjust", "/chair/leg1", "--quaternion", "{v}", "0", "0", "0"]),
    ("edits.yaml", ["validate", "{f}"]),
    ("edits.yaml", ["plan", "edit", "{other}", "--out", "{d}/out.yaml", "replay", "{f}"]),
    ("symbols.yaml", ["validate", "{f}"]),
    ("product.yaml", ["validate", "{f}"]),
    ("model.yaml", ["constraints", "{dir}", "--out", "{d}"]),
    ("model.yaml", ["demo", "--out", "{v}", "--seed", "-1"]),
    ("model.yaml", ["teach", "heater", "--user", "anna", "--policies", "{v}", "--seed", "-1"]),
]

#: Past the argument checks: plan learning and transfer, and the simulated cell (tiny jobs).
PAST_CHECKS: list[tuple[str, list[str]]] = [
    ("symbols.yaml", ["plan", "learn", "--symbols", "{f}", "--out", "{d}/plan.yaml"]),
    ("symbols.yaml", ["plan", "learn", "--symbols", "{f}", "--out", "{d}/plan.yaml", "--root", "{v}"]),
    ("plan.yaml", ["plan", "transfer", "{f}", "--to", "bench", "--out", "{d}/bench.yaml"]),
    ("plan.yaml", ["plan", "transfer", "{f}", "--to", "bench", "--out", "{d}/bench.yaml", "--map", "{v}"]),
    ("plan1.yaml", ["run", "{f}", "--out", "{d}", "--seed", "{v}"]),
    ("recipe.yaml", ["run", "{f}", "--out", "{d}", "--limit", "0.2", "--seed", "{v}"]),
    ("policy.yaml", ["run", "{f}", "--out", "{d}", "--limit", "0.2", "--deviate", "grasp-fail"]),
    ("model.yaml", ["teach", "{f}", "--user", "anna", "--policies", "{d}", "--seed", "{v}"]),  # quits at once
    ("product.yaml", ["plan", "transfer", "{other}", "--to", "{f}", "--out", "{d}/stool.yaml"]),
    ("product.yaml", ["plan", "learn", "--synthetic", "stool", "--demos", "1", "--seed", "{v}",
                      "--out", "{d}/plan.yaml"]),
]
TEMPLATES += PAST_CHECKS


def call(argv: list[str], stdin: str = "") -> tuple[int, str, str]:
    """Run the command line in this process with ``stdin`` as the terminal's input."""
    import sys

    out, err = io.StringIO(), io.StringIO()
    saved = sys.stdin
    sys.stdin = io.StringIO(stdin)
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        try:
            status = cli.main(argv)
        except SystemExit as stop:  # argparse: --help (0) and usage errors (2)
            status = stop.code if isinstance(stop.code, int) else 2
        finally:
            sys.stdin = saved
    return status, out.getvalue(), err.getvalue()


def snapshot(folder: Path) -> dict[Path, bytes]:
    return {p: p.read_bytes() for p in sorted(folder.rglob("*")) if p.is_file()}


def located(line: str, path: str) -> bool:
    """A message about ``path`` says where: ``FILE:LINE:COL: CODE:`` (a problem with the file
    as a whole, such as one that cannot be read, at ``1:1``)."""
    return line.startswith(path) and bool(re.match(r":\d+:\d+: [A-Za-z0-9-]+: ", line[len(path):]))


def check(template: list[str], kind: str, ops: list[tuple], values: list[str]) -> None:
    if os.environ.get("COBOT_HARNESS_TRACE"):
        print(kind, " ".join(template), ops, values, flush=True)
    with tempfile.TemporaryDirectory() as tmp:
        folder = Path(tmp)
        for name, text in seeds().items():
            (folder / name).write_text(text, encoding="utf-8")
        target = folder / kind
        target.write_text(mutate(seeds()[kind], ops), encoding="utf-8")
        (folder / "dir").mkdir()
        (folder / "dir" / "poses.dat").write_text(mutate("1 2 3\n", ops), encoding="utf-8")
        fills = iter(values)
        names = {"{f}": str(target), "{d}": str(folder / "out"), "{dir}": str(folder / "dir"),
                 "{other}": str(folder / "plan.yaml")}

        def fill(word: str) -> str:
            if word == "{v}":
                word = next(fills, "1")
                word = {"{file}": str(folder / "recipe.yaml"), "{dir}": str(folder / "dir"),
                        "{missing}": str(folder / "none.yaml"), "{other}": str(folder / "model.yaml")}.get(word, word)
            for key, path in names.items():
                word = word.replace(key, path)
            return word

        argv = [fill(w) for w in template]
        before = snapshot(folder)
        in_cell = argv[0] == "teach" and "--no-sim" not in argv  # nothing carried out: quit at the prompt
        status, out, err = call(argv, "q\n" if in_cell else "\n".join(values + ["1", "u", "w", "f", "2", "q"]) + "\n")
        assert status in (0, 1, 2), (argv, status, err)
        assert "Traceback" not in out + err, (argv, err)
        for line in err.splitlines() if status == 2 else ():  # bad input (1: the job's own findings)
            if line.startswith(str(target)) and not line.startswith(str(target) + "."):
                assert located(line, str(target)), (argv, line)
        if status != 0:
            after = snapshot(folder)
            changed = [p.name for p, data in before.items() if after.get(p) != data]
            assert not changed, (argv, status, changed, err)


@settings(max_examples=EXAMPLES, deadline=None, derandomize=True, database=None,
          suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large])
@given(st.sampled_from(TEMPLATES), st.lists(mutation, min_size=0, max_size=3), st.lists(value, min_size=3, max_size=3))
def test_every_command_on_generated_input(case: tuple[str, list[str]], ops: list[tuple], values: list[str]) -> None:
    kind, template = case
    check(template, kind, ops, values)


@pytest.mark.parametrize("case", PAST_CHECKS, ids=[" ".join(t[:2]) + f"-{i}" for i, (_, t) in enumerate(PAST_CHECKS)])
@settings(max_examples=3, deadline=None, derandomize=True, database=None,
          suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large])
@given(ops=st.lists(mutation, min_size=1, max_size=2), values=st.lists(value, min_size=3, max_size=3))
def test_past_the_argument_checks_on_generated_input(case: tuple[str, list[str]], ops: list[tuple],
                                                     values: list[str]) -> None:
    """The commands that do real work (a plan learned or transferred, the simulated cell) get a
    few mutated files each: the draw above rarely picks them among all templates."""
    kind, template = case
    check(template, kind, ops, values)


def test_every_command_on_its_valid_files() -> None:
    """The unmutated files go through every template (the mutations need a passing baseline)."""
    for kind, template in TEMPLATES:
        check(template, kind, [], ["1", "1", "1"])


HOSTILE_FILES = {
    "huge-integer": lambda p: p.write_text("kind: model\nversion: " + "9" * 5000 + "\n"),
    "two-keys-step": lambda p: p.write_text(seeds()["recipe.yaml"].replace(
        "  - pick_and_hold: {agent: robot, part: ring}",
        "  - {pick_and_hold: {agent: robot, part: ring}, pick_and_place: {agent: robot, part: ring}}")),
    "deep": lambda p: p.write_text("[" * 10_000 + "]" * 10_000),
    "alias-bomb": lambda p: p.write_text(
        "a: &a [" + ",".join(["x"] * 10) + "]\n"
        + "".join(f"{n}: &{n} [" + ",".join([f"*{m}"] * 10) + "]\n" for n, m in zip("bcdefgh", "abcdefg", strict=True))),
    "10-MB-5-M-nodes": lambda p: p.write_text("x:\n" + "- 1\n" * 2_500_000),
    "control-character": lambda p: p.write_text("kind: model\nname: \x07\n"),
    "not-utf8": lambda p: p.write_bytes(b"kind: model\nname: \xff\xfe\n"),
}


@pytest.mark.parametrize("name", sorted(HOSTILE_FILES))
def test_hostile_files_are_refused_quickly(name: str, tmp_path: Path) -> None:
    """Each is refused (exit 2, one located line or a handful) without a traceback.  The time
    is printed; the bound asserted is ten times the issue's 1 s, so that a loaded machine does
    not fail it, while a return of the old behaviour (minutes) would."""
    path = tmp_path / "hostile.yaml"
    HOSTILE_FILES[name](path)
    start = time.perf_counter()
    status, _, err = call(["validate", str(path)])
    took = time.perf_counter() - start
    print(f"{name}: {took:.3f} s")
    assert status == 2 and "Traceback" not in err
    assert all(located(line, str(path)) for line in err.splitlines()), err
    assert took < 10.0


@pytest.mark.skipif(not hasattr(os, "mkfifo"), reason="no named pipes here")
def test_devices_and_pipes_are_refused_without_reading(tmp_path: Path) -> None:
    pipe = tmp_path / "pipe.yaml"
    os.mkfifo(pipe)
    for path in (str(pipe), "/dev/zero"):
        status, _, err = call(["validate", path])
        assert status == 2 and err.startswith(f"{path}:1:1: not-a-file: "), err


def test_a_failed_command_leaves_the_output_it_would_have_replaced(tmp_path: Path) -> None:
    """An --out that is a file is refused before any work; the file is as it was."""
    existing = tmp_path / "existing"
    existing.write_text("keep me")
    policy = tmp_path / "p.yaml"
    policy.write_text(seeds()["policy.yaml"])
    for option, argv in (("--out", ["run", str(ROOT / "recipes" / "heater.yaml"), "--symbolic"]),
                         ("--out", ["compile", str(policy)]),
                         ("--out", ["demo"]),
                         ("--policies", ["teach", "heater", "--user", "anna"])):
        status, _, err = call([*argv, option, str(existing)])
        assert (status, err) == (2, f"{option}: bad-value: {existing} is a file; give a folder (it is made "
                                    "if needed)\n")
        assert existing.read_text() == "keep me"


def test_a_simulated_command_prints_no_simulator_banner(cobot, tmp_path: Path) -> None:
    """pybullet prints its build time on import and ``argv[0]=`` on connect, from native code
    (so only a separate process shows it): the cell starts, and neither reaches the user."""
    done = cobot("teach", "heater", "--user", "anna", "--policies", str(tmp_path), stdin="q\n")
    assert done.returncode == 0, done.stderr
    assert "nothing taught" in done.stdout
    for text in (done.stdout, done.stderr):
        assert "build time" not in text and "argv[0]=" not in text, text


def test_options_that_do_nothing_for_a_plan_are_refused(tmp_path: Path) -> None:
    """A plan is checked by execution in the simulated cell: --symbolic (and the other options
    of policies and recipes) would be ignored, so they are refused before anything runs."""
    plan = tmp_path / "plan.yaml"
    plan.write_text(PLAN1, encoding="utf-8")
    for option in (["--symbolic"], ["--deviate", "grasp-fail"], ["--model", "heater"]):
        status, _, err = call(["run", str(plan), "--out", str(tmp_path / "out"), *option])
        assert status == 2 and err.startswith(f"{option[0]}: unused-option: "), err
    assert not (tmp_path / "out").exists()
