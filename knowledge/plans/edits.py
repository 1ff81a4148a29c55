"""Typed, logged edit operations on a plan, and replayable lists of them.

Operations (``op`` in a file), each addressing a constraint by its child part:

=========== ============================================================================
``create``  a new constraint ``child`` on ``parent`` at a pose (rigid unless ``dof``);
            appended to the steps, or inserted at ``index``
``delete``  remove the constraint of ``child`` (and its step)
``adjust``  set the pose of ``child``'s constraint: ``position_m`` and/or ``quaternion_wxyz``
``dof``     set its degrees of freedom: ``translation_m`` and/or ``rotation_rpy_rad``
``reassign`` give the constraint to another pair of parts: ``to_child`` and/or ``to_parent``
``reorder`` move ``child``'s step to position ``index`` (0-based; negative from the end)
=========== ============================================================================

An edit list file::

    kind: plan-edits
    version: 1
    product: chair
    edits:
    - {op: dof, child: /chair/leg1, rotation_rpy_rad: [0, 0, -3.1416, 3.1416, 0, 0]}
    - {op: adjust, child: /chair/back, position_m: [0.0, 0.0, 0.12]}

:func:`apply_edits` applies them in order; every applied edit is logged (logger
``knowledge.plans``) and appended to the plan's ``edits``, so a corrected plan says how it was
corrected and the same list replays on the plan it started from.  An edit that does not apply
(unknown part, no such constraint, a step placed before its parent, ...) raises
:class:`~knowledge.plans.plan.PlanError` (``PLN2xx``) at the edit's line.
"""

from __future__ import annotations

import logging
import math
import os
from collections.abc import Sequence
from dataclasses import MISSING, dataclass, fields
from pathlib import Path
from typing import Any

from knowledge.errors import Diagnostic, did_you_mean, one_of
from knowledge.plans.plan import (
    QUATERNION_NORM_TOLERANCE,
    Constraint,
    Dof,
    Plan,
    PlanError,
    Quat,
    Ranges,
    Vec3,
    dump_yaml,
    normalised,
    to_python,
    write_text_atomic,
)
from knowledge.yamlio import Mark, YNode, load_file

log = logging.getLogger("knowledge.plans")

EDITS_VERSION = 1


@dataclass(frozen=True)
class Create:
    child: str
    parent: str
    position_m: Vec3
    quaternion_wxyz: Quat = (1.0, 0.0, 0.0, 0.0)
    dof: Dof | None = None
    index: int | None = None
    op = "create"


@dataclass(frozen=True)
class Delete:
    child: str
    op = "delete"


@dataclass(frozen=True)
class Adjust:
    child: str
    position_m: Vec3 | None = None
    quaternion_wxyz: Quat | None = None
    op = "adjust"


@dataclass(frozen=True)
class SetDof:
    child: str
    translation_m: Ranges | None = None
    rotation_rpy_rad: Ranges | None = None
    op = "dof"


@dataclass(frozen=True)
class Reassign:
    child: str
    to_child: str | None = None
    to_parent: str | None = None
    op = "reassign"


@dataclass(frozen=True)
class Reorder:
    child: str
    index: int
    op = "reorder"


Edit = Create | Delete | Adjust | SetDof | Reassign | Reorder
OPS: dict[str, type] = {c.op: c for c in (Create, Delete, Adjust, SetDof, Reassign, Reorder)}  # type: ignore[attr-defined]


def edit_as_dict(edit: Edit) -> dict[str, Any]:
    out: dict[str, Any] = {"op": edit.op}
    for f in fields(edit):
        value = getattr(edit, f.name)
        if value is None:
            continue
        if isinstance(value, Dof):
            value = value.as_dict()
        elif isinstance(value, tuple):
            value = [round(float(v), 5) + 0.0 for v in value]
        out[f.name] = value
    return out


def values_entered(edit: Edit) -> int:
    """How many values a person enters for this edit (the effort beside the operation count)."""
    if isinstance(edit, Create):
        return 2 + 7 + (12 if edit.dof is not None else 0)
    if isinstance(edit, Adjust):
        return (3 if edit.position_m is not None else 0) + (4 if edit.quaternion_wxyz is not None else 0)
    if isinstance(edit, SetDof):
        return (6 if edit.translation_m is not None else 0) + (6 if edit.rotation_rpy_rad is not None else 0)
    if isinstance(edit, Reassign):
        return int(edit.to_child is not None) + int(edit.to_parent is not None)
    if isinstance(edit, Reorder):
        return 1
    return 0


# ----------------------------------------------------------------------------- parsing


def _err(display: str, mark: Mark | None, code: str, path: str, message: str) -> Diagnostic:
    return Diagnostic(display, mark.line if mark else 0, mark.column if mark else 0, code, message, path)


def edit_from_dict(raw: Any, display: str = "<edit>", mark: Mark | None = None, path: str = "") -> Edit:
    """An edit from its mapping form; raises :class:`PlanError` (PLN201) saying what is wrong."""

    def fail(message: str) -> PlanError:
        return PlanError([_err(display, mark, "PLN201", path, message)])

    if not isinstance(raw, dict):
        raise fail("expected a mapping with an 'op'")
    op = raw.get("op")
    if op not in OPS:
        raise fail(f"unknown op {op!r}; expected one of {one_of(OPS)}" + did_you_mean(str(op), OPS))
    cls = OPS[op]
    names = [f.name for f in fields(cls)]
    unknown = sorted(set(raw) - set(names) - {"op"})
    if unknown:
        raise fail(f"unknown key '{unknown[0]}' for op {op}; expected {', '.join(names)}" + did_you_mean(unknown[0], names))
    kwargs: dict[str, Any] = {}
    for f in fields(cls):
        if f.name not in raw:
            if f.default is not MISSING:
                continue
            raise fail(f"op {op} needs '{f.name}'")
        value = raw[f.name]
        if f.name in ("child", "parent", "to_child", "to_parent"):
            if not isinstance(value, str) or not value:
                raise fail(f"'{f.name}' must be a part name, got {value!r}")
        elif f.name in ("position_m", "quaternion_wxyz", "translation_m", "rotation_rpy_rad"):
            n = {"position_m": 3, "quaternion_wxyz": 4}.get(f.name, 6)
            if (not isinstance(value, list) or len(value) != n or
                    not all(isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v) for v in value)):
                raise fail(f"'{f.name}' must be a list of {n} numbers, got {value!r}")
            value = tuple(float(v) for v in value)
            if f.name == "quaternion_wxyz":
                norm = math.sqrt(sum(v * v for v in value))
                if abs(norm - 1.0) > QUATERNION_NORM_TOLERANCE:
                    raise fail(f"the quaternion's norm is {norm:.4f}; expected 1")
                value = normalised(value)
            if f.name in ("translation_m", "rotation_rpy_rad"):
                for i in range(3):
                    if value[2 * i] > 0 or value[2 * i + 1] < 0:
                        raise fail(f"'{f.name}' axis {'xyz'[i]}: expected [-a, +b] with -a <= 0 <= +b")
        elif f.name == "dof":
            if not isinstance(value, dict) or set(value) - {"translation_m", "rotation_rpy_rad"}:
                raise fail("'dof' must be a mapping with translation_m and/or rotation_rpy_rad")
            inner = edit_from_dict({"op": "dof", "child": "-", **value}, display, mark, path)
            assert isinstance(inner, SetDof)
            value = Dof(inner.translation_m or (0.0,) * 6, inner.rotation_rpy_rad or (0.0,) * 6)  # type: ignore[arg-type]
        elif f.name == "index":
            if not isinstance(value, int) or isinstance(value, bool):
                raise fail(f"'index' must be an integer, got {value!r}")
        kwargs[f.name] = value
    if op == "adjust" and "position_m" not in kwargs and "quaternion_wxyz" not in kwargs:
        raise fail("op adjust needs position_m and/or quaternion_wxyz")
    if op == "dof" and "translation_m" not in kwargs and "rotation_rpy_rad" not in kwargs:
        raise fail("op dof needs translation_m and/or rotation_rpy_rad")
    if op == "reassign" and "to_child" not in kwargs and "to_parent" not in kwargs:
        raise fail("op reassign needs to_child and/or to_parent")
    if op == "create" and "position_m" not in kwargs:
        raise fail("op create needs 'position_m'")
    return cls(**kwargs)  # type: ignore[no-any-return]


@dataclass(frozen=True)
class LocatedEdit:
    edit: Edit
    display: str
    mark: Mark | None
    path: str


def read_edits(path: str | os.PathLike[str]) -> tuple[str, list[LocatedEdit]]:
    """Load an edit list (``kind: plan-edits``): its product and its located edits."""
    root, diagnostics, display = load_file(path)
    if root is None or diagnostics:
        raise PlanError(diagnostics)
    if root.kind != "map":
        raise PlanError([_err(display, root.mark, "PLN200", "", "expected a mapping with kind: plan-edits")])
    doc = {k.raw: v for k, v in root.items}

    def need(key: str) -> YNode:
        node = doc.get(key)
        if node is None:
            raise PlanError([_err(display, root.mark, "PLN200", key, f"the edit list needs a key '{key}'")])
        return node

    kind = need("kind")
    if kind.value != "plan-edits":
        raise PlanError([_err(display, kind.mark, "PLN200", "kind", f"expected 'kind: plan-edits', got {kind.raw!r}")])
    version = need("version")
    if version.value != EDITS_VERSION:
        raise PlanError([_err(display, version.mark, "PLN200", "version",
                              f"format version {version.raw} is not supported; this program reads version {EDITS_VERSION}")])
    unknown = sorted(set(doc) - {"kind", "version", "product", "edits", "notes"})
    if unknown:
        raise PlanError([_err(display, root.mark, "PLN200", unknown[0], f"unknown key '{unknown[0]}'; expected kind, "
                              "version, product, edits, notes")])
    edits_node = need("edits")
    if edits_node.kind != "seq":
        raise PlanError([_err(display, edits_node.mark, "PLN200", "edits", "expected a list of edits")])
    out = []
    problems: list[Diagnostic] = []
    for i, node in enumerate(edits_node.items):
        try:
            out.append(LocatedEdit(edit_from_dict(to_python(node), display, node.mark, f"edits[{i}]"), display, node.mark,
                                   f"edits[{i}]"))
        except PlanError as error:
            problems.extend(error.diagnostics)
    if problems:
        raise PlanError(problems)
    product = doc.get("product")
    return (str(product.value) if product is not None else ""), out


def write_edits(path: str | os.PathLike[str], edits: Sequence[Edit], product: str = "", notes: Sequence[str] = ()) -> Path:
    doc: dict[str, Any] = {"kind": "plan-edits", "version": EDITS_VERSION, "product": product}
    if notes:
        doc["notes"] = list(notes)
    doc["edits"] = [edit_as_dict(e) for e in edits]
    return write_text_atomic(Path(path), dump_yaml(doc))


# ----------------------------------------------------------------------------- applying


def apply_edit(plan: Plan, edit: Edit, where: LocatedEdit | None = None) -> Plan:
    """``plan`` with ``edit`` applied (logged and appended to ``plan.edits``)."""

    def fail(code: str, message: str) -> PlanError:
        if where is None:
            return PlanError([Diagnostic("<edit>", 0, 0, code, f"{edit.op} {edit.child}: {message}")])
        return PlanError([_err(where.display, where.mark, code, where.path, f"{edit.op} {edit.child}: {message}")])

    names = plan.part_names

    def known(name: str, role: str) -> None:
        if name not in names:
            raise fail("PLN210", f"{role} '{name}' is not a part of the plan; parts: {one_of(names)}" + did_you_mean(name, names))

    known(edit.child, "child")
    current = plan.constraint(edit.child)
    constraints = [c for c in plan.constraints if c.child != edit.child]
    steps = list(plan.steps)
    if isinstance(edit, Create):
        known(edit.parent, "parent")
        if current is not None:
            raise fail("PLN211", "it already has a constraint (adjust or delete it)")
        if edit.child == plan.root:
            raise fail("PLN212", "the root lies on the fixture and takes no constraint")
        constraints.append(Constraint(edit.child, edit.parent, edit.position_m, edit.quaternion_wxyz, edit.dof or Dof()))
        index = len(steps) if edit.index is None else edit.index
        steps.insert(index if index >= 0 else len(steps) + 1 + index, edit.child)
    else:
        if current is None:
            with_constraints = sorted(c.child for c in plan.constraints)
            raise fail("PLN213", f"no constraint for '{edit.child}'; constrained parts: {one_of(with_constraints)}"
                       + did_you_mean(edit.child, with_constraints))
        if isinstance(edit, Delete):
            steps.remove(edit.child)
            orphans = [c.child for c in constraints if c.parent == edit.child]
            if orphans:
                raise fail("PLN214", f"parts are attached to it: {', '.join(orphans)} (reassign them first)")
        elif isinstance(edit, Adjust):
            constraints.append(Constraint(current.child, current.parent, edit.position_m or current.position_m,
                                          edit.quaternion_wxyz or current.quaternion_wxyz, current.dof, current.symbol))
        elif isinstance(edit, SetDof):
            dof = Dof(edit.translation_m or current.dof.translation_m, edit.rotation_rpy_rad or current.dof.rotation_rpy_rad)
            constraints.append(Constraint(current.child, current.parent, current.position_m, current.quaternion_wxyz, dof,
                                          current.symbol))
        elif isinstance(edit, Reassign):
            child = edit.to_child or current.child
            parent = edit.to_parent or current.parent
            known(child, "new child")
            known(parent, "new parent")
            if child != current.child and plan.constraint(child) is not None:
                raise fail("PLN211", f"'{child}' already has a constraint")
            if child == plan.root:
                raise fail("PLN212", "the root lies on the fixture and takes no constraint")
            constraints = [Constraint(c.child, child if c.parent == current.child else c.parent, c.position_m,
                                      c.quaternion_wxyz, c.dof, c.symbol) for c in constraints]
            constraints.append(Constraint(child, parent, current.position_m, current.quaternion_wxyz, current.dof,
                                          current.symbol))
            steps[steps.index(current.child)] = child
        elif isinstance(edit, Reorder):
            constraints.append(current)
            steps.remove(edit.child)
            if not -len(steps) - 1 <= edit.index <= len(steps):
                raise fail("PLN215", f"index {edit.index} is outside the steps (0..{len(steps)})")
            steps.insert(edit.index if edit.index >= 0 else len(steps) + 1 + edit.index, edit.child)
    result = plan.with_(constraints=constraints, steps=tuple(steps), edits=plan.edits + (edit_as_dict(edit),))
    problems = result.problems()
    if problems:
        raise fail("PLN220", "; ".join(problems))
    log.info("plan %s: %s", plan.product, edit_as_dict(edit))
    return result


def apply_edits(plan: Plan, edits: Sequence[Edit | LocatedEdit]) -> Plan:
    """Apply edits in order (see :func:`apply_edit`)."""
    for e in edits:
        if isinstance(e, LocatedEdit):
            plan = apply_edit(plan, e.edit, e)
        else:
            plan = apply_edit(plan, e)
    return plan


def replay(plan: Plan, path: str | os.PathLike[str]) -> Plan:
    """Apply the edit list in ``path`` to ``plan`` (its product must match, if named)."""
    product, edits = read_edits(path)
    if product and product != plan.product:
        raise PlanError([Diagnostic(str(path), 1, 1, "PLN202", f"the edits are for '{product}', the plan is '{plan.product}'",
                                    "product")])
    return apply_edits(plan, edits)


def inline_edits(plan: Plan) -> list[Edit]:
    """The edits a plan records (``edits:``), parsed."""
    return [edit_from_dict(e, f"<plan {plan.product}>", None, f"edits[{i}]") for i, e in enumerate(plan.edits)]

