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
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import py_trees

from trees.dumps.btcpp import identifier, to_btcpp_xml
from trees.dumps.btcpp_check import (
    BtcppCheck,
    BtcppRun,
    BtcppXmlError,
    check_btcpp_xml,
    load_btcpp_tree,
)
from trees.dumps.cards import detail_scene, overview_pages
from trees.dumps.choice import BranchChoiceError, choose_branch
from trees.dumps.formats import to_dot, to_json, to_text
from trees.dumps.layout import layout
from trees.dumps.model import DumpError, DumpNode, describe, format_value
from trees.dumps.policy import PolicyView, policy_json, policy_view
from trees.dumps.scene import Scene
from trees.dumps.scene import to_svg as scene_svg
from trees.dumps.scene import write_png as scene_png
from trees.dumps.svg import to_svg, write_png
from trees.dumps.text import policy_text, to_outline_text

__all__ = [
    "BranchChoiceError",
    "check_detail",
    "choose_branch",
    "FORMATS",
    "PolicyView",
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
    "policy_view",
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


Records = Sequence[Mapping[str, Any]]


def check_detail(root: py_trees.behaviour.Behaviour, detail: int | str | None,
                 run: Records | None = None) -> int | None:
    """The process-order number of the detail view's branch of ``root`` (None for a tree that
    is not a compiled policy, with no choice); raises :class:`BranchChoiceError` for a choice
    that the tree does not have (see :mod:`trees.dumps.choice`), before any file is written."""
    if isinstance(root, py_trees.trees.BehaviourTree):
        root = root.root
    view = policy_view(root, run)
    if view is None or not view.branches:
        if detail is not None:
            raise BranchChoiceError(f"'{detail}': the tree is not a compiled policy with branches, "
                                    "so it has no detail view")
        return None
    return choose_branch(view, detail)


def _scenes(
    root: py_trees.behaviour.Behaviour, with_status: bool, run: Records | None, detail: int | str | None
) -> tuple[dict[str, str], dict[str, Scene]]:
    """Texts by key and, for a compiled policy, the pictures by key (see :func:`render_dumps`)."""
    if isinstance(root, py_trees.trees.BehaviourTree):
        root = root.root
    described = describe(root, with_status=with_status)
    view = policy_view(root, run)
    texts = {
        "txt": to_outline_text(described),
        "dot": to_dot(described),
        "svg": to_svg(described),
        "json": to_json(described),
        "xml": to_btcpp_xml(described),
    }
    scenes: dict[str, Scene] = {}
    if view is not None and view.branches:
        details = {b.key: describe(b.node, with_status=with_status) for b in view.branches}
        texts["txt"] = policy_text(view, details)
        texts["json"] = to_json(described, policy_json(view))
        texts["full.svg"] = texts["svg"]
        pages = overview_pages(view)
        for number, page in enumerate(pages, start=1):
            scenes["svg" if number == 1 else f"page{number}.svg"] = page
        chosen = view.branches[choose_branch(view, detail) - 1]
        scenes["detail.svg"] = detail_scene(view, chosen, details[chosen.key])
        texts.update({key: scene_svg(scene) for key, scene in scenes.items()})
    return texts, scenes


def render_dumps(
    root: py_trees.behaviour.Behaviour,
    *,
    with_status: bool = False,
    run: Records | None = None,
    detail: int | str | None = None,
) -> dict[str, str]:
    """The text of every dump, by key, without writing files: the :data:`FORMATS`, and for a
    compiled policy tree also ``full.svg`` (the whole tree laid out), ``detail.svg`` (one
    branch) and ``page2.svg``, ... (more overview pages); its ``svg`` is then the overview.
    ``run``: the log records of a run of the tree (the run marks); ``detail``: the branch of the
    detail view, by process-order number, state key or action id (:func:`choose_branch`)."""
    return _scenes(root, with_status, run, detail)[0]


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
    run: Records | None = None,
    detail: int | str | None = None,
) -> dict[str, Path]:
    """Write ``STEM.txt``, ``.dot``, ``.svg``, ``.json`` and ``.xml`` into ``out_dir``; for a
    compiled policy also ``STEM-full.svg``, ``STEM-detail.svg`` and ``STEM-page2.svg``, ...
    (see :func:`render_dumps`).

    ``with_status`` adds each node's current status (text, colours, JSON; never the XML);
    ``run`` the marks of a run from its log records; ``png`` also draws ``STEM.png`` (and
    ``STEM-detail.png``, ``STEM-page2.png``, ... for a policy) with matplotlib.  Returns the
    paths by key.  The directory is created if needed; each file is replaced atomically.
    """
    if not stem or Path(stem).name != stem:
        raise ValueError(f"stem must be a plain file name without directories, got {stem!r}")
    directory = Path(out_dir)
    directory.mkdir(parents=True, exist_ok=True)
    paths: dict[str, Path] = {}
    texts, scenes = _scenes(root, with_status, run, detail)
    for key, text in texts.items():
        path = directory / _file_name(stem, key)
        _write_atomically(path, text)
        paths[key] = path
    if png:
        if scenes:
            for key, scene in scenes.items():
                png_key = key.replace("svg", "png")
                paths[png_key] = scene_png(scene, directory / _file_name(stem, png_key))
        else:
            if isinstance(root, py_trees.trees.BehaviourTree):
                root = root.root
            paths["png"] = write_png(describe(root, with_status=with_status), directory / f"{stem}.png")
    return paths


def _file_name(stem: str, key: str) -> str:
    """``svg`` -> ``STEM.svg``; ``detail.svg`` -> ``STEM-detail.svg``."""
    return f"{stem}.{key}" if "." not in key else f"{stem}-{key}"
