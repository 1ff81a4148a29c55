"""The studio's parts without a browser: the token gate, who controls, the screen's words."""

from __future__ import annotations

from pathlib import Path

from conftest import free_port

from knowledge.model import load_model
from knowledge.recipe import load_recipe
from trees.studio import text
from trees.studio.clients import Control
from trees.studio.gate import Gate, new_token
from trees.teaching import SymbolicExecutor, TeachingSession

ROOT = Path(__file__).resolve().parents[3]


def headers(**values: str):
    table = {k.lower(): v for k, v in values.items()}
    return lambda name: table.get(name.lower())


def test_tokens_differ_per_start_and_are_long():
    tokens = {new_token() for _ in range(50)}
    assert len(tokens) == 50
    assert min(len(t) for t in tokens) >= 32


def test_the_link_sets_a_cookie_and_the_cookie_lets_requests_through():
    gate = Gate("s3cret-token")
    verdict = gate.judge("/?token=s3cret-token", headers(Host="127.0.0.1:8080"))
    assert verdict.kind == "redirect" and verdict.location == "/"
    name, _, rest = verdict.cookie.partition("=")
    assert name == gate.cookie_name and rest.startswith("s3cret-token;")
    assert "HttpOnly" in verdict.cookie and "SameSite=Strict" in verdict.cookie
    assert gate.judge("/", headers(Cookie=f"other=1; {name}=s3cret-token")).kind == "pass"
    ws = headers(Upgrade="websocket", Host="127.0.0.1:8080", Origin="http://127.0.0.1:8080",
                 Cookie=f"{name}=s3cret-token")
    assert gate.judge("/", ws).kind == "pass"


def test_requests_without_the_right_token_are_forbidden():
    gate = Gate("s3cret-token")
    name = gate.cookie_name
    assert gate.judge("/", headers()).reason == "no access token"
    assert gate.judge("/?token=guess", headers()).kind == "forbid"
    assert gate.judge("/", headers(Cookie=f"{name}=s3cret-tokem")).kind == "forbid"
    assert gate.judge("/", headers(Cookie="garbage;;=\x00")).kind == "forbid"
    assert gate.judge("/index.html", headers(Cookie="cobot-studio-x=s3cret-token")).kind == "forbid"
    # another studio's cookie does not open this one
    other = Gate("another-token")
    assert gate.judge("/", headers(Cookie=f"{other.cookie_name}=another-token")).kind == "forbid"


def test_a_websocket_from_another_site_is_refused_even_with_the_cookie():
    gate = Gate("t0ken")
    ws = headers(Upgrade="websocket", Host="127.0.0.1:8080", Origin="http://evil.example",
                 Cookie=f"{gate.cookie_name}=t0ken")
    verdict = gate.judge("/", ws)
    assert verdict.kind == "forbid" and "another site" in verdict.reason


def test_the_first_browser_teaches_and_the_next_takes_over_when_it_leaves():
    control = Control()
    assert control.connect(3) is True
    assert control.connect(5) is False
    assert control.connect(7) is False
    assert control.may_act(3) and not control.may_act(5)
    assert control.disconnect(7) is None  # a watcher left: nothing changes
    assert control.disconnect(3) == 5
    assert control.may_act(5)
    assert control.disconnect(5) is None and control.controller is None


def test_the_screen_says_what_the_session_knows(tmp_path):
    model = load_model("heater")
    session = TeachingSession.open(model, "anna", tmp_path, SymbolicExecutor(model))
    assert text.tree(session) == "Nothing taught yet."
    s = session.stages
    assert f"all **{s.all}** → capable **{s.capable}** → feasible **{s.feasible}**" in text.status(session)
    table = text.options_table(session).splitlines()
    assert len(table) == 2 + len(session.options())
    left = text.steps_left(session)
    recipe = load_recipe(ROOT / "recipes" / "heater.yaml")
    first = recipe.actions[0].id
    assert 0 < left[first] <= len(recipe.actions) - 1  # the recipe is one way to the end
    best = min(left, key=lambda aid: (left[aid], aid))
    session.pick(best)
    assert min(text.steps_left(session).values()) == left[best] - 1
    session.undo()
    session.pick(first)
    session.undo()
    session.pick(first)
    option = next(o for o in session.options())
    assert text.button_label(option) == f"1. {option.action.describe()}"
    groups = session.why_not()
    words = text.why_not(groups)
    for reason, items in groups.items():
        assert f"**{reason}** ({len(items)})" in words
    assert text.tree(session).startswith("1 state taught; here the tree takes no branch")
    for action in recipe.actions[1:]:
        session.pick(action.id)
    session.undo()  # the last step: its state is no longer taught
    words = text.tree(session)
    assert words.startswith(f"{len(recipe.actions) - 1} states taught; here the tree takes no branch")
    assert f"done: {recipe.actions[-2].id}" in words and recipe.actions[-1].id not in words
    session.pick(recipe.actions[-1].id)
    assert f"done: {recipe.actions[-1].id}" in text.tree(session)
    assert session.done
    assert "The process is complete" in text.status(session)
    assert text.options_table(session) == ""


def test_the_person_confirms_a_step_on_the_page():
    import contextlib
    import io
    from types import SimpleNamespace

    import viser
    from conftest import free_port

    from trees.studio.confirm import BrowserConfirm

    with contextlib.redirect_stdout(io.StringIO()):
        server = viser.ViserServer(host="127.0.0.1", port=free_port(), verbose=False)
    try:
        control = Control()
        control.connect(1)
        control.connect(2)
        confirm = BrowserConfirm()
        confirm.attach(server.gui, control)
        assert confirm("human: pick and place base -> fixture") is None
        assert confirm._text.visible and "pick and place base" in confirm._text.content
        notes: list[str] = []
        watcher = SimpleNamespace(client=SimpleNamespace(
            client_id=2, add_notification=lambda title, body, **kw: notes.append(title)))
        confirm._clicked(watcher, True)  # a watching browser's click is refused
        assert notes == ["Watching"]
        assert confirm("human: pick and place base -> fixture") is None
        confirm._clicked(SimpleNamespace(client=SimpleNamespace(client_id=1)), False)
        assert confirm("human: pick and place base -> fixture") is False
        assert not confirm._text.visible
        confirm.answer(True)  # nothing is asked: ignored
        assert confirm("human: pick and hold ring") is None
        confirm.answer(True)
        assert confirm("human: pick and hold ring") is True
    finally:
        with contextlib.redirect_stdout(io.StringIO()):
            server.stop()


def test_the_command_line_names_what_is_wrong(capsys, tmp_path):
    from trees.cli import main

    bad = tmp_path / "heater.anna.policy.yaml"
    bad.write_text("kind: policy\nversion: 1\nprocess: heater\nteacher: anna\nq: [1\n")
    cases = [
        (["heater"], "--user: missing: name the teacher with --user NAME"),
        (["heater", "--user", "a b"], "--user: bad-name: teacher name 'a b' is not valid"),
        ([str(tmp_path / "x.policy.yaml")], "bad-name: a policy file is named <model>.<teacher>.policy.yaml"),
        ([str(bad), "--user", "ben"], "--user: mismatch: this policy file is anna's, not ben's"),
        (["heater", "--user", "anna", "--port", "0"], "--port: bad-value: a port is 1-65535, not 0"),
        ([str(bad), "--no-sim", "--port", str(free_port())], f"{bad}:6:1: yaml-syntax:"),
    ]
    for args, message in cases:
        assert main(["studio", *args]) == 2, args
        err = capsys.readouterr().err
        assert message in err, (args, err)
        assert "Traceback" not in err
    assert bad.read_text().endswith("q: [1\n")  # a bad file is left as it was


def test_a_policy_file_names_the_model_the_teacher_and_the_folder(tmp_path):
    import argparse

    from trees.cli.studio import resolve

    args = argparse.Namespace(target=str(tmp_path / "heater.anna.policy.yaml"), user=None,
                              policies=None)
    model, teacher, folder = resolve(args)
    assert (model.name, teacher, folder) == ("heater", "anna", tmp_path)
    args = argparse.Namespace(target="heater", user="ben", policies=None)
    assert resolve(args)[1:] == ("ben", Path("policies"))


def test_the_live_panel_follows_a_run_tick_by_tick_and_shows_the_spliced_branch(tmp_path, monkeypatch):
    import contextlib
    import io

    import viser

    from knowledge.policy import PolicyStore
    from knowledge.proposals import engine_for
    from trees.cli.demo import VARIANTS
    from trees.compiler import compile_policy
    from trees.dumps.cards import RUN_FILLS
    from trees.runner import DeviatingWorld, RunLog, ShortestPathTeacher, run
    from trees.studio import live as lives

    monkeypatch.setattr(lives, "TREE_FRAME_S", 0.0)  # draw after every tick (the pace is wall-clock)
    model = load_model("heater")
    store = PolicyStore.open(tmp_path, "heater", "anna")
    for before, aid, after in engine_for(model).transitions(VARIANTS[1][2]):
        store.teach(before.key, aid, after.key, final=after.is_final(model))
    profile = store.load()
    with contextlib.redirect_stdout(io.StringIO()):
        server = viser.ViserServer(host="127.0.0.1", port=free_port(), verbose=False)
    try:
        panel = lives.LiveRun(server)
        assert not panel.panel.visible
        panel.start()
        assert panel.panel.visible
        cards: list[str] = []

        def watch(tree, world, log):
            panel(tree, world, log)
            cards.append(panel.cards.content)

        world = DeviatingWorld(model, ["unknown-state"], known=profile.q)
        result = run(compile_policy(model, profile), world, RunLog(tmp_path / "run.jsonl"),
                     teacher=ShortestPathTeacher(), store=store, on_tick=watch)
        panel.finish()
    finally:
        with contextlib.redirect_stdout(io.StringIO()):
            server.stop()
    assert result.status == "final"
    # drawn while it ran: a branch running (blue), then done (green), before the run ended
    assert len(set(cards)) >= 3 and panel.frames >= len(set(cards))
    running = f'fill="{RUN_FILLS["running"]}"'
    assert any(running in c for c in cards) and running not in panel.cards.content
    assert "ran #1 ✓" not in cards[0] and any("ran #1 ✓" in c for c in cards[:-1])
    # the branch taught at the deviation, spliced in while the run went on
    assert not any("spliced in by teaching (" in c for c in cards[:2])
    assert "spliced in by teaching (inserted)" in panel.cards.content
    assert "The run has ended" in panel.status.content
    assert "spliced in by teaching (inserted)" in panel.nodes.content
    assert panel.timeline.image.shape[1] > 100  # the timeline of the jobs logged


def test_stop_ends_the_run_and_teaching_waits_for_it(tmp_path):
    """Stop at the person's failed pick ends the run (the robot's branch, which waited for it,
    is not asked about again), and the teaching screen's commands are held while it runs."""
    import contextlib
    import io
    import json
    import threading
    from types import SimpleNamespace

    import viser

    from knowledge.policy import PolicyStore
    from knowledge.proposals import engine_for
    from trees.cli import run as run_command
    from trees.cli.demo import VARIANTS
    from trees.studio.deviation import STOPPED_TEXT, PageTeacher
    from trees.studio.teach import RUN_GOING_TEXT, TeachPanel
    from trees.studio.worker import SessionThread
    from trees.teaching import Choice

    model = load_model("heater")
    store = PolicyStore.open(tmp_path / "taught", "heater", "anna")
    for before, aid, after in engine_for(model).transitions(VARIANTS[1][2]):
        store.teach(before.key, aid, after.key, final=after.is_final(model))
    with contextlib.redirect_stdout(io.StringIO()):
        server = viser.ViserServer(host="127.0.0.1", port=free_port(), verbose=False)
    worker = SessionThread()
    try:
        control = Control()
        control.connect(1)
        notes: list[str] = []
        teacher_page = SimpleNamespace(client=SimpleNamespace(
            client_id=1, add_notification=lambda title, body, **kw: notes.append(body)))
        session = worker.call(TeachingSession.open, model, "ben", tmp_path, SymbolicExecutor(model))
        panel = TeachPanel(server.gui, session, worker, control, lambda summary: None)
        worker.call(panel.refresh)
        first = panel.option_buttons[0]
        panel.hold(True)  # a run starts
        assert all(b.disabled for b in [*panel.option_buttons, panel.undo_button, panel.quit_button])
        panel._command("pick", session.options()[0].action.id)(teacher_page)  # reached the server anyway
        worker.call(lambda: None)  # whatever was queued has run
        assert notes == [RUN_GOING_TEXT] and session.results == []
        panel.hold(False)
        assert not first.disabled and not panel.undo_button.disabled

        page = PageTeacher(server.gui, control)
        page.begin()

        ended = threading.Event()

        def press_stop() -> None:  # the person presses Stop whenever the page asks
            pressed = 0
            while not ended.wait(0.05):
                if page.folder.visible and page.asked > pressed:
                    pressed = page.asked
                    page._clicked(Choice("quit"))(teacher_page)

        presser = threading.Thread(target=press_stop, daemon=True)
        presser.start()
        args = run_command.parse_args(["run", str(store.path), "--symbolic", "--deviate", "human-other-part",
                                       "--out", str(tmp_path / "run")])  # as the run screen starts it
        with contextlib.redirect_stdout(io.StringIO()):
            status = run_command.run(args, page)
        ended.set()
        presser.join()
    finally:
        worker.close()
        with contextlib.redirect_stdout(io.StringIO()):
            server.stop()
    records = [json.loads(line) for line in (tmp_path / "run" / "run.jsonl").read_text().splitlines()]
    resolutions = [r for r in records if r["event"] == "resolution"]
    assert status == 1 and page.asked == 1
    assert len(resolutions) == 2  # the human's branch and the robot's waiting for it
    assert {r["message"] for r in resolutions} == {f"the teacher quit: {STOPPED_TEXT}"}
    assert not page.folder.visible and page.buttons == []
    page.begin()  # the next run asks again
    assert not page.stopped
