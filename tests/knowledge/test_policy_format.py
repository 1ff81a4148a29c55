"""The policy file format: exact round trip, deterministic text, the documented example, and
the documented error for each kind of bad file."""

from __future__ import annotations

import re
from pathlib import Path

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from knowledge.errors import PolicyError
from knowledge.learning import LearningParams, Profile
from knowledge.policy import dump_policy, parse_policy, validate_policy

S0 = "base@table,heater@table,ring@table|human=idle,robot=idle"
S1 = "base@held:human,heater@table,ring@table|human=pick_and_hold,robot=idle"
FILE = "anna.policy.yaml"
DOCS = Path(__file__).resolve().parents[2] / "docs" / "learning.md"


def small_profile() -> Profile:
    q = Profile("heater", "anna")
    change = q.update(S0, "human:pick_and_hold:base", S1, descriptions={S0: "all parts on the table"})
    q.update(S1, "robot:pick_and_hold:ring", "done", final=True, episode=change.episode)
    return q


BASE = dump_policy(small_profile())


def test_dump_then_parse_gives_the_same_profile() -> None:
    q = small_profile()
    episode = q.update(S0, "robot:pick_and_hold:ring", S1).episode
    for _ in range(30):  # tiny values: 0.25**30 needs an exponent
        q.update(S1, "human:wait", S1, episode=episode)
        q.update(S1, "robot:pick_and_hold:ring", S1, episode=episode)
    q.mark_final(S1, episode=episode)
    back = parse_policy(dump_policy(q), FILE)
    assert back.snapshot() == q.snapshot()
    assert back.updates == q.updates
    assert dump_policy(back) == dump_policy(q)


names = st.text(min_size=1, max_size=30)


@settings(max_examples=150, deadline=None)
@given(states=st.lists(names, min_size=2, max_size=4, unique=True), actions=st.lists(names, min_size=1, max_size=3),
       text=st.text(max_size=40), gamma=st.sampled_from([0.0, 0.3, 0.5, 0.9]))
def test_any_text_round_trips_exactly(states: list[str], actions: list[str], text: str, gamma: float) -> None:
    q = Profile("p-1", "t_2", LearningParams(gamma=gamma, decay=(1 - gamma) / 3))
    episode = None
    for i, action in enumerate(actions):
        change = q.update(states[i % len(states)], action, states[(i + 1) % len(states)], episode=episode,
                          descriptions={states[0]: text} if text else None)
        episode = change.episode
    assert parse_policy(dump_policy(q), FILE).snapshot() == q.snapshot()


def test_the_text_is_deterministic_and_readable() -> None:
    assert dump_policy(small_profile()) == BASE
    assert "      human:pick_and_hold:base: 1.0\n" in BASE  # ids stay unquoted
    assert "    description: all parts on the table\n" in BASE
    assert '  "base@table,heater@table,ring@table|human=idle,robot=idle":\n' in BASE


def test_the_documented_example_is_what_the_store_writes() -> None:
    """docs/learning.md shows the file of a scripted teaching; it must stay true."""
    docs = DOCS.read_text()
    example = re.search(r"<!-- policy-example -->\n```yaml\n(.*?)```", docs, re.DOTALL)
    assert example is not None
    q = Profile("heater", "anna")
    first = q.update(S0, "human:pick_and_hold:base", S1, descriptions={
        S0: "all parts on the table, both idle", S1: "the human holds the base"})
    q.update(S1, "robot+human:handover_and_insert:ring:heater+base", "heater@table|human=idle,robot=idle",
             final=True, episode=first.episode, descriptions={"heater@table|human=idle,robot=idle": "assembled"})
    q.update(S0, "robot:pick_and_hold:ring", "base@table,heater@table,ring@held:robot|human=idle,robot=pick_and_hold")
    assert example.group(1) == dump_policy(q)


BAD = [
    ("duplicate key", ("  alpha: 1.0\n", "  alpha: 1.0\n  alpha: 1.0\n"),
     "11:3: duplicate-key: key 'alpha' appears twice in this mapping (first at line 10); "
     "YAML would silently keep only the last one"),
    ("unknown key", ("teacher: anna\n", "teacher: anna\nteachr: bob\n"),
     "9:1: unknown-key: teachr: unknown key 'teachr' in a policy; expected one of episodes, kind, "
     "learning, process, states, teacher, updates, version; did you mean 'teacher'?"),
    ("unknown key in a state", ("    final: true\n", "    finale: true\n"),
     "24:5: unknown-key: states.done.finale: unknown key 'finale' in a state; expected one of "
     "actions, description, final; did you mean 'final'?"),
    ("YAML 1.1 boolean as a name", ("teacher: anna", "teacher: no"),
     "8:10: yaml11-ambiguity: teacher: 'no' is read by YAML 1.1 as the boolean false; expected a "
     "teacher name: quote it (\"no\") if the text is meant"),
    ("YAML 1.1 boolean as a flag", ("    final: true", "    final: yes"),
     "24:12: yaml11-ambiguity: states.done.final: 'yes' is a YAML 1.1 boolean; write true or false"),
    ("number as a state key", ("  done:\n", "  123:\n"),
     "23:3: wrong-type: states.123: expected a state key, found the number 123: quote it (\"123\") if "
     "the text is meant"),
    ("wrong type", ("  gamma: 0.5", "  gamma: half"),
     "11:10: wrong-type: learning.gamma: expected a number, found the text 'half'"),
    ("parameters that break the promise", ("  decay: 0.25", "  decay: 0.5"),
     "13:3: bad-value: learning.decay: decay must be in (0, alpha*(1-gamma)) = (0, 0.5) so that the "
     "most recent choice wins, got 0.5"),
    ("value above the bound", ("      robot:pick_and_hold:ring: 1.0", "      robot:pick_and_hold:ring: 2.5"),
     f"22:7: bad-value: states.{S1}.actions.robot:pick_and_hold:ring: Q-value 2.5 is above the "
     "largest reachable value reward / (1 - gamma) = 2.0"),
    ("negative value", ("      robot:pick_and_hold:ring: 1.0", "      robot:pick_and_hold:ring: -1.0"),
     f"22:33: bad-value: states.{S1}.actions.robot:pick_and_hold:ring: expected a number >= 0, found -1.0"),
    ("another kind of file", ("kind: policy", "kind: model"),
     "5:7: wrong-kind: kind: this is a 'model' file, not a policy (a policy file has kind: policy)"),
    ("another version", ("version: 1", "version: 2"),
     "6:10: bad-version: version: version 2 is not supported; this program reads version 1"),
    ("missing key", ("process: heater\n", ""),
     "5:1: missing-key: process: the policy needs a key 'process' (process name)"),
    ("episode step with an unknown action", ("    action: robot:pick_and_hold:ring", "    action: robot:pick_and_hold:rings"),
     f"36:13: dangling-reference: episodes[0].steps[1].action: action 'robot:pick_and_hold:rings' has no "
     f"value in state '{S1}'; did you mean 'robot:pick_and_hold:ring'?"),
    ("update number used twice", ("  - n: 2", "  - n: 1"),
     "34:5: duplicate-id: episodes[0].steps[1].n: update number 1 is used twice (first at line 30)"),
    ("update counter behind the steps", ("updates: 2", "updates: 1"),
     "14:1: bad-value: updates: updates is 1 but an episode step has update number 2"),
    ("YAML syntax", ("episodes:\n", "episodes:\n  - [\n"),
     "28:1: yaml-syntax: expected the node content, but found '-'"),
    ("empty file", (BASE, ""), "1:1: wrong-type: the file is empty; expected a mapping"),
    ("cut in the middle", (BASE, BASE[: BASE.index("ring: 1.0") + 4]),
     f"22:7: wrong-type: states.{S1}.actions: expected a mapping of action id to number >= 0, "
     "found the text 'robot:pick_and_hold:ring'"),
]


@pytest.mark.parametrize(("edit", "expected"), [case[1:] for case in BAD], ids=[case[0] for case in BAD])
def test_each_bad_file_gives_its_documented_error(edit: tuple[str, str], expected: str) -> None:
    old, new = edit
    assert old in BASE
    with pytest.raises(PolicyError) as info:
        parse_policy(BASE.replace(old, new, 1), FILE)
    assert [str(d) for d in info.value.diagnostics] == [f"{FILE}:{expected}"]


def test_every_error_code_is_documented() -> None:
    docs = DOCS.read_text()
    for _, _, expected in BAD:
        code = expected.split(": ")[1]
        assert f"`{code}`" in docs, code
    assert "`mismatch`" in docs and "`file-not-found`" in docs


def test_several_problems_are_reported_together(tmp_path: Path) -> None:
    path = tmp_path / FILE
    path.write_text(BASE.replace("  gamma: 0.5", "  gamma: half").replace("    final: true", "    final: yes"))
    assert [d.code for d in validate_policy(path)] == ["wrong-type", "yaml11-ambiguity"]
    assert [d.code for d in validate_policy(tmp_path / "none.policy.yaml")] == ["file-not-found"]
    path.write_text(BASE)
    assert validate_policy(path) == []
