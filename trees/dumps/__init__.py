"""Dumps of any py_trees tree: text, DOT, SVG (and PNG), JSON and BehaviorTree.CPP v4 XML.

>>> import py_trees, tempfile
>>> root = py_trees.composites.Sequence("Root", memory=False,
...                                     children=[py_trees.behaviours.Success("done")])
>>> paths = write_dumps(root, tempfile.mkdtemp(), "root")
>>> sorted(paths)
['dot', 'json', 'svg', 'txt', 'xml']

Every file is deterministic: the same tree gives byte-identical files (no UUIDs, no times,
attributes sorted).  Leaves describe themselves through a small protocol (``dump_kind``,
``dump_type``, ``dump_attributes``): see :mod:`trees.dumps.model` and ``docs/dumps.md``.
"""

from __future__ import annotations

import os
from pathlib import Path

import py_trees

from trees.dumps.btcpp import identifier, to_btcpp_xml
from trees.dumps.btcpp_check import (
    BtcppCheck,
    BtcppRun,
    BtcppXmlError,
    check_btcpp_xml,
    load_btcpp_tree,
)
from trees.dumps.formats import to_dot, to_json, to_text
from trees.dumps.layout import layout
from trees.dumps.model import DumpError, DumpNode, describe, format_value
from trees.dumps.svg import to_svg, write_png

__all__ = [
    "FORMATS",
    "BtcppCheck",
    "BtcppRun",
    "BtcppXmlError",
    "DumpError",
    "DumpNode",
    "check_btcpp_xml",
    "describe",
    "format_value",
    "identifier",
    "layout",
    "load_btcpp_tree",
    "render_dumps",
    "to_btcpp_xml",
    "to_dot",
    "to_json",
    "to_svg",
    "to_text",
    "write_dumps",
    "write_png",
]

# The file suffixes that write_dumps writes, in this order.
FORMATS: tuple[str, ...] = ("txt", "dot", "svg", "json", "xml")


def render_dumps(
    root: py_trees.behaviour.Behaviour, *, with_status: bool = False
) -> dict[str, str]:
    """The text of every dump, by suffix (see :data:`FORMATS`), without writing files."""
    if isinstance(root, py_trees.trees.BehaviourTree):
        root = root.root
    described = describe(root, with_status=with_status)
    return {
        "txt": to_text(root, with_status=with_status),
        "dot": to_dot(described),
        "svg": to_svg(described),
        "json": to_json(described),
        "xml": to_btcpp_xml(described),
    }


def _write_atomically(path: Path, text: str) -> None:
    temporary = path.with_name(f".{path.name}.tmp")
    with open(temporary, "w", encoding="utf-8", newline="\n") as handle:
        handle.write(text)
        handle.flush()
        os.fsync(handle.fileno())
    os.replace(temporary, path)


def write_dumps(
    root: py_trees.behaviour.Behaviour,
    out_dir: str | Path,
    stem: str,
    *,
    with_status: bool = False,
    png: bool = False,
) -> dict[str, Path]:
    """Write ``STEM.txt``, ``.dot``, ``.svg``, ``.json`` and ``.xml`` into ``out_dir``.

    ``with_status`` adds each node's current status (text, colours, JSON; never the XML);
    ``png`` also draws ``STEM.png`` with matplotlib.  Returns the paths by suffix.  The
    directory is created if needed; each file is replaced atomically.
    """
    if not stem or Path(stem).name != stem:
        raise ValueError(f"stem must be a plain file name without directories, got {stem!r}")
    directory = Path(out_dir)
    directory.mkdir(parents=True, exist_ok=True)
    paths: dict[str, Path] = {}
    for suffix, text in render_dumps(root, with_status=with_status).items():
        path = directory / f"{stem}.{suffix}"
        _write_atomically(path, text)
        paths[suffix] = path
    if png:
        if isinstance(root, py_trees.trees.BehaviourTree):
            root = root.root
        paths["png"] = write_png(describe(root, with_status=with_status), directory / f"{stem}.png")
    return paths
