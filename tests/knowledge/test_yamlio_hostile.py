"""Hostile files: each is refused with one located diagnostic, before the expensive work."""

from __future__ import annotations

import os
from pathlib import Path

import pytest

from knowledge import yamlio


def diagnostics(path: Path) -> list[str]:
    root, found, _ = yamlio.load_file(path)
    return [str(d) for d in found]


def test_an_integer_too_long_for_python_is_a_bad_value(tmp_path: Path) -> None:
    f = tmp_path / "m.yaml"
    f.write_text("kind: model\nmass: " + "9" * 5000 + "\nb: '1:" + "9" * 5000 + "'\n")
    assert diagnostics(f) == [f"{f}:2:7: bad-value: a number of 5000 digits is too long to read (at most 4000)"]


def test_a_control_character_is_located_on_one_line(tmp_path: Path) -> None:
    f = tmp_path / "m.yaml"
    f.write_text("kind: model\nname: a\x01b\n")
    assert diagnostics(f) == [f"{f}:2:8: yaml-syntax: control character #x0001 is not allowed in YAML text"]


def test_bad_utf8_is_located(tmp_path: Path) -> None:
    f = tmp_path / "m.yaml"
    f.write_bytes(b"kind: model\nname: a\xffb\n")
    assert diagnostics(f) == [f"{f}:2:8: yaml-syntax: the file is not UTF-8 text (invalid start byte at byte 19)"]


def test_deep_nesting_is_refused_while_composing(tmp_path: Path) -> None:
    f = tmp_path / "m.yaml"
    f.write_text("[" * 10_000 + "]" * 10_000)
    (message,) = diagnostics(f)
    assert message.startswith(f"{f}:1:") and ": too-deep: " in message


def test_an_alias_bomb_is_refused_at_the_alias(tmp_path: Path) -> None:
    f = tmp_path / "m.yaml"
    text = "a: &a [" + ",".join(["x"] * 20) + "]\n"
    for name, prev in zip("bcdef", "abcde", strict=True):
        text += f"{name}: &{name} [" + ",".join([f"*{prev}"] * 20) + "]\n"
    f.write_text(text)
    (message,) = diagnostics(f)
    assert ": too-large: the document has more than 200000 nodes" in message
    assert message.startswith(f"{f}:5:")  # the first alias that passes the budget (e: 20**5 nodes)


def test_many_nodes_are_refused_before_the_rest_is_read(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setattr(yamlio, "MAX_NODES", 1000)
    f = tmp_path / "m.yaml"
    f.write_text("x:\n" + "".join(f"  - {i}\n" for i in range(5000)))  # node 1001 is item 997, line 999
    assert diagnostics(f) == [f"{f}:999:5: too-large: the document has more than 1000 nodes (aliases expanded)"]


def test_a_file_over_the_byte_limit_is_refused_unread(tmp_path: Path) -> None:
    f = tmp_path / "m.yaml"
    with open(f, "wb") as stream:
        stream.truncate(yamlio.MAX_BYTES + 1)  # sparse: nothing is written, nothing need be read
    assert diagnostics(f) == [f"{f}:1:1: too-large: the file has {yamlio.MAX_BYTES + 1} bytes; "
                              f"at most {yamlio.MAX_BYTES} are accepted"]


@pytest.mark.skipif(not hasattr(os, "mkfifo"), reason="no named pipes here")
def test_devices_pipes_and_folders_are_not_read(tmp_path: Path) -> None:
    pipe = tmp_path / "pipe.yaml"
    os.mkfifo(pipe)
    assert diagnostics(pipe) == [f"{pipe}:1:1: not-a-file: this is not a regular file (a device, a pipe or a "
                                 "socket); give a YAML file"]
    assert diagnostics(Path("/dev/zero"))[0].endswith("not-a-file: this is not a regular file (a device, "
                                                      "a pipe or a socket); give a YAML file")
    assert diagnostics(tmp_path) == [f"{tmp_path}:1:1: not-a-file: this is a folder; give a YAML file"]


def test_libyaml_and_pyyaml_compose_the_same_tree() -> None:
    text = "a: &x [1, 'two', {b: null, c: 1.5}]\nd: *x\ne: |\n  text\nf: yes\n"
    fast = yamlio._compose(yamlio.yaml.CSafeLoader, text, "t")
    pure = yamlio._compose(yamlio.yaml.SafeLoader, text, "t")

    def shape(node: object) -> object:
        import yaml

        assert isinstance(node, yaml.Node)
        where = (node.start_mark.line, node.start_mark.column, node.tag)
        if isinstance(node, yaml.ScalarNode):
            return (*where, node.value, node.style)
        if isinstance(node, yaml.SequenceNode):
            return (*where, [shape(n) for n in node.value])
        return (*where, [(shape(k), shape(v)) for k, v in node.value])

    assert shape(fast) == shape(pure)
