"""Assembly plans: parts, one constraint per child part, and the order of the steps.

A plan says, for each child part, which parent part it is attached to, at which pose
``T_parent_child`` (position [m], quaternion ``w x y z``), with which degrees of freedom
(the ranges around that pose that are still acceptable, in the format of the study's data:
``[-x, +x, -y, +y, -z, +z]`` [m] for translation and [rad] for roll-pitch-yaw), and the
symbol it came from; ``steps`` is the order in which the children are placed.  The root part
(the seating) has no constraint: it lies on a fixture.

File format (``kind: plan``, ``version: 1``; see ``docs/plans.md``)::

    kind: plan
    version: 1
    product: chair
    root: /chair/seating
    parts:
    - {name: /chair/seating, type: seating}
    - {name: /chair/leg1, type: leg}
    constraints:
    - child: /chair/leg1
      parent: /chair/seating
      symbol: C5
      position_m: [0.115, 0.0, -0.115]
      quaternion_wxyz: [0.0, 1.0, 0.0, 0.0]
      dof: {translation_m: [0, 0, 0, 0, 0, 0], rotation_rpy_rad: [0, 0, -3.1416, 3.1416, 0, 0]}
    steps: [/chair/leg1]
    provenance: [learned from 3 synthetic chair demonstrations]
    edits: []            # the edits applied since the plan was learned or transferred
    product_file: stool.yaml   # optional: the product file (kind: product) of a product that is
                               # not built in, relative to the plan file's folder

Reading checks every field with ``FILE:LINE:COL`` diagnostics (:class:`PlanError`, codes
``PLN...``) and the plan's invariants: unique part names, every child and parent a part of
the plan, one constraint per child, the root never a child, no cycle, every constrained child
exactly once in ``steps`` and its parent (unless the root) placed before it.
"""

from __future__ import annotations

import math
import os
from collections.abc import Iterable, Sequence
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any

import yaml

from knowledge.errors import Diagnostic, InputError, did_you_mean, one_of
from knowledge.schema import INVALID, Ctx, Field, LDict, ListOf, Number, Record, Text
from knowledge.yamlio import Mark, YNode, load_file

PLAN_VERSION = 1
#: Quaternions read from a file must have a norm within this of 1 (then they are normalised).
QUATERNION_NORM_TOLERANCE = 1e-2


class PlanError(InputError):
    """A plan, an edit list or an edit is invalid (codes ``PLN...``)."""

    kind = "plan"


Vec3 = tuple[float, float, float]
Quat = tuple[float, float, float, float]
Ranges = tuple[float, float, float, float, float, float]

RIGID: Ranges = (0.0, 0.0, 0.0, 0.0, 0.0, 0.0)


@dataclass(frozen=True)
class Dof:
    """Degrees of freedom around a constraint pose.

    Attributes:
        translation_m: ``[-x, +x, -y, +y, -z, +z]`` allowed offsets along the child's axes [m].
        rotation_rpy_rad: ``[-x, +x, -y, +y, -z, +z]`` allowed rotations about them [rad].
    """

    translation_m: Ranges = RIGID
    rotation_rpy_rad: Ranges = RIGID

    @property
    def rigid(self) -> bool:
        return not any(self.translation_m) and not any(self.rotation_rpy_rad)

    def free_rotation_axes(self) -> tuple[int, ...]:
        """Axes (0 = x, 1 = y, 2 = z) about which the child may turn by a nonzero range."""
        r = self.rotation_rpy_rad
        return tuple(i for i in range(3) if r[2 * i + 1] - r[2 * i] > 1e-9)

    def as_dict(self) -> dict[str, list[float]]:
        return {"translation_m": _r(self.translation_m, 4), "rotation_rpy_rad": _r(self.rotation_rpy_rad, 4)}


@dataclass(frozen=True)
class Constraint:
    """``child`` attached to ``parent`` at ``T_parent_child`` within ``dof``."""

    child: str
    parent: str
    position_m: Vec3
    quaternion_wxyz: Quat
    dof: Dof = field(default_factory=Dof)
    symbol: str = ""  #: the symbol it was learned from ("" when created by hand)

    def as_dict(self) -> dict[str, Any]:
        out: dict[str, Any] = {"child": self.child, "parent": self.parent}
        if self.symbol:
            out["symbol"] = self.symbol
        out["position_m"] = _r(self.position_m, 5)
        out["quaternion_wxyz"] = _r(self.quaternion_wxyz, 5)
        out["dof"] = self.dof.as_dict()
        return out


@dataclass(frozen=True)
class Part:
    name: str
    type: str


@dataclass(frozen=True)
class Plan:
    """An assembly plan (see the module docstring).  Constraints are kept sorted by child."""

    product: str
    root: str
    parts: tuple[Part, ...]
    constraints: tuple[Constraint, ...]
    steps: tuple[str, ...]
    provenance: tuple[str, ...] = ()
    edits: tuple[dict[str, Any], ...] = ()
    product_file: str = ""  #: the product file of a product that is not built in (absolute once read)

    def constraint(self, child: str) -> Constraint | None:
        return next((c for c in self.constraints if c.child == child), None)

    def part_type(self, name: str) -> str:
        return next(p.type for p in self.parts if p.name == name)

    @property
    def part_names(self) -> tuple[str, ...]:
        return tuple(p.name for p in self.parts)

    def ordered_constraints(self) -> list[Constraint]:
        """The constraints in step order."""
        by_child = {c.child: c for c in self.constraints}
        return [by_child[s] for s in self.steps]

    def with_(self, **changes: Any) -> Plan:
        if "constraints" in changes:
            changes["constraints"] = tuple(sorted(changes["constraints"], key=lambda c: c.child))
        return replace(self, **changes)

    def problems(self) -> list[str]:
        """Violations of the plan's invariants (empty when valid)."""
        out: list[str] = []
        names = self.part_names
        if len(set(names)) != len(names):
            dup = sorted({n for n in names if names.count(n) > 1})
            out.append(f"part names used twice: {', '.join(dup)}")
        if self.root not in names:
            out.append(f"the root '{self.root}' is not a part; parts: {one_of(names)}")
        children = [c.child for c in self.constraints]
        for c in self.constraints:
            for role, name in (("child", c.child), ("parent", c.parent)):
                if name not in names:
                    out.append(f"constraint of '{c.child}': {role} '{name}' is not a part of the plan"
                               + did_you_mean(name, names))
            if c.child == c.parent:
                out.append(f"constraint of '{c.child}': a part cannot be its own parent")
        if len(set(children)) != len(children):
            out.append("more than one constraint for " + ", ".join(sorted({c for c in children if children.count(c) > 1})))
        if self.root in children:
            out.append(f"the root '{self.root}' cannot be a child (it lies on the fixture)")
        steps = list(self.steps)
        if sorted(steps) != sorted(set(children)) or len(set(steps)) != len(steps):
            missing = sorted(set(children) - set(steps))
            extra = sorted(set(steps) - set(children))
            twice = sorted({s for s in steps if steps.count(s) > 1})
            detail = "; ".join(x for x in (
                f"constrained but not in steps: {', '.join(missing)}" if missing else "",
                f"in steps without a constraint: {', '.join(extra)}" if extra else "",
                f"in steps twice: {', '.join(twice)}" if twice else "") if x)
            out.append("steps must list every constrained child once: " + detail)
        else:
            position = {s: i for i, s in enumerate(steps)}
            for c in self.constraints:
                if c.parent != self.root and c.parent in position and position[c.parent] > position[c.child]:
                    out.append(f"'{c.child}' is placed (step {position[c.child] + 1}) before its parent "
                               f"'{c.parent}' (step {position[c.parent] + 1})")
                if c.parent != self.root and c.parent not in position and c.parent in names:
                    out.append(f"the parent '{c.parent}' of '{c.child}' is neither the root nor placed by a step")
        return out

    def as_document(self, folder: Path | None = None) -> dict[str, Any]:
        """The plan as a document; ``product_file`` relative to ``folder`` (where it is written)."""
        extra: dict[str, Any] = {}
        if self.product_file:
            extra["product_file"] = (os.path.relpath(self.product_file, folder) if folder is not None
                                     else self.product_file).replace(os.sep, "/")
        return {
            "kind": "plan",
            "version": PLAN_VERSION,
            "product": self.product,
            "root": self.root,
            "parts": [{"name": p.name, "type": p.type} for p in self.parts],
            "constraints": [c.as_dict() for c in self.constraints],
            "steps": list(self.steps),
            "provenance": list(self.provenance),
            "edits": [dict(e) for e in self.edits],
        } | extra


def _r(values: Iterable[float], digits: int) -> list[float]:
    return [round(float(v), digits) + 0.0 for v in values]


def normalised(q: Sequence[float]) -> Quat:
    """A unit quaternion with ``w >= 0`` (the same rotation)."""
    n = math.sqrt(sum(float(x) * float(x) for x in q))
    s = -1.0 if q[0] < 0 else 1.0
    return (s * q[0] / n, s * q[1] / n, s * q[2] / n, s * q[3] / n)


# ----------------------------------------------------------------------------- schema

class _AnyMapping(Record):
    """A mapping of anything (edits inside a plan are checked when they are replayed)."""

    def check(self, node: YNode, path: str, ctx: Ctx) -> Any:
        if node.kind != "map":
            return ctx.error(node.mark, "wrong-type", path, "expected a mapping")
        return to_python(node)


_VEC3 = ListOf(Number(unit="m"), length=3, doc="x, y, z [m]")
_QUAT = ListOf(Number(minimum=-1.0 - QUATERNION_NORM_TOLERANCE, maximum=1.0 + QUATERNION_NORM_TOLERANCE),
               length=4, doc="w, x, y, z (unit norm)")
_RANGES = ListOf(Number(), length=6, doc="[-x, +x, -y, +y, -z, +z]")
DOF_SCHEMA = Record({
    "translation_m": Field(_RANGES, doc="allowed translation ranges along the child's axes [m]"),
    "rotation_rpy_rad": Field(_RANGES, doc="allowed rotation ranges about the child's axes [rad]"),
}, what="degrees of freedom")
_CONSTRAINT = Record({
    "child": Field(Text(), required=True, doc="the part that is placed"),
    "parent": Field(Text(), required=True, doc="the part it is attached to"),
    "symbol": Field(Text(), doc="the constraint symbol it was learned from"),
    "position_m": Field(_VEC3, required=True, doc="position of the child's frame in the parent's frame [m]"),
    "quaternion_wxyz": Field(_QUAT, required=True, doc="orientation of the child's frame in the parent's frame"),
    "dof": Field(DOF_SCHEMA, doc="degrees of freedom (default: rigid)"),
}, what="constraint")
_PART = Record({
    "name": Field(Text(), required=True, doc="part name, e.g. /chair/leg1"),
    "type": Field(Text(), required=True, doc="part type, e.g. leg"),
}, what="part")
PLAN_SCHEMA = Record({
    "kind": Field(Text(), required=True, doc="always `plan`"),
    "version": Field(Number(integer=True, minimum=1), required=True, doc=f"format version ({PLAN_VERSION})"),
    "product": Field(Text(), required=True, doc="product name (chair, bench, ...)"),
    "root": Field(Text(), required=True, doc="the part on the fixture"),
    "parts": Field(ListOf(_PART, min_len=1), required=True, doc="every part"),
    "constraints": Field(ListOf(_CONSTRAINT), required=True, doc="one per child part"),
    "steps": Field(ListOf(Text()), required=True, doc="children in placing order"),
    "provenance": Field(ListOf(Text()), doc="how the plan was made"),
    "edits": Field(ListOf(_AnyMapping({}, what="edit")), doc="edits applied since it was learned or transferred"),
    "product_file": Field(Text(), doc="the product file of a product that is not built in, relative to the plan's folder"),
}, what="plan")


def check_quaternion(q: Sequence[float], ctx: Ctx, mark: Mark, path: str) -> Quat | None:
    n = math.sqrt(sum(x * x for x in q))
    if abs(n - 1.0) > QUATERNION_NORM_TOLERANCE:
        ctx.error(mark, "PLN003", path, f"the quaternion's norm is {n:.4f}; expected 1 (within {QUATERNION_NORM_TOLERANCE})")
        return None
    return normalised(q)


def dof_from(doc: dict[str, Any] | None) -> Dof:
    doc = doc or {}
    return Dof(tuple(float(x) for x in doc.get("translation_m", RIGID)),  # type: ignore[arg-type]
               tuple(float(x) for x in doc.get("rotation_rpy_rad", RIGID)))  # type: ignore[arg-type]


def check_dof(dof: Dof, ctx: Ctx, mark: Mark, path: str) -> None:
    for name, ranges in (("translation_m", dof.translation_m), ("rotation_rpy_rad", dof.rotation_rpy_rad)):
        for i in range(3):
            if ranges[2 * i] > 0 or ranges[2 * i + 1] < 0:
                ctx.error(mark, "PLN004", f"{path}.{name}",
                          f"axis {'xyz'[i]}: expected a range [-a, +b] with -a <= 0 <= +b, got "
                          f"[{ranges[2 * i]}, {ranges[2 * i + 1]}]")


def _node_at(root: YNode, *keys: str | int) -> YNode:
    node = root
    for k in keys:
        nxt = node.items[k] if isinstance(k, int) and node.kind == "seq" and k < len(node.items) else (
            node.get(k) if isinstance(k, str) else None)
        if nxt is None:
            return node
        node = nxt
    return node


def plan_from_document(doc: LDict, root_node: YNode, ctx: Ctx) -> Plan | None:
    """Convert a schema-checked plan document; records diagnostics, None when invalid."""
    if doc["kind"] != "plan":
        ctx.error(_node_at(root_node, "kind").mark, "PLN001", "kind", f"expected 'kind: plan', got '{doc['kind']}'")
        return None
    if doc["version"] != PLAN_VERSION:
        ctx.error(_node_at(root_node, "version").mark, "PLN002", "version",
                  f"format version {doc['version']} is not supported; this program reads version {PLAN_VERSION}")
        return None
    parts = tuple(Part(str(p["name"]), str(p["type"])) for p in doc["parts"])
    constraints = []
    for i, c in enumerate(doc["constraints"]):
        node = _node_at(root_node, "constraints", i)
        q = check_quaternion(c["quaternion_wxyz"], ctx, _node_at(node, "quaternion_wxyz").mark,
                             f"constraints[{i}].quaternion_wxyz")
        dof = dof_from(c.get("dof"))
        check_dof(dof, ctx, _node_at(node, "dof").mark, f"constraints[{i}].dof")
        if q is None:
            continue
        constraints.append(Constraint(str(c["child"]), str(c["parent"]),
                                      tuple(float(x) for x in c["position_m"]), q, dof,  # type: ignore[arg-type]
                                      str(c.get("symbol", ""))))
    if ctx.diagnostics:
        return None
    plan = Plan(str(doc["product"]), str(doc["root"]), parts,
                tuple(sorted(constraints, key=lambda c: c.child)), tuple(str(s) for s in doc["steps"]),
                tuple(str(s) for s in doc.get("provenance", [])), tuple(dict(e) for e in doc.get("edits", [])),
                str(doc.get("product_file", "")))
    for problem in plan.problems():
        ctx.error(root_node.mark, "PLN010", "", problem)
    return None if ctx.diagnostics else plan


def to_python(node: YNode) -> Any:
    """Plain Python values of a located node."""
    if node.kind == "map":
        return {k.raw: to_python(v) for k, v in node.items}
    if node.kind == "seq":
        return [to_python(v) for v in node.items]
    return node.value


def read_plan(path: str | os.PathLike[str]) -> Plan:
    """Load and check a plan file; raises :class:`PlanError` with every problem found."""
    root, diagnostics, display = load_file(path)
    if root is None:
        raise PlanError(diagnostics)
    ctx = Ctx(display, list(diagnostics))
    doc = PLAN_SCHEMA.check(root, "", ctx)
    if doc is INVALID or ctx.diagnostics:
        raise PlanError(sorted(ctx.diagnostics, key=lambda d: (d.line, d.column)) or
                        [Diagnostic(display, 1, 1, "PLN000", "invalid plan")])
    plan = plan_from_document(doc, root, ctx)
    if plan is None:
        raise PlanError(ctx.diagnostics)
    if plan.product_file and not Path(plan.product_file).is_absolute():
        plan = plan.with_(product_file=str((Path(path).parent / plan.product_file).resolve()))
    return plan


def dump_yaml(document: dict[str, Any]) -> str:
    """YAML with short lists of numbers in flow style (readable, deterministic)."""

    class _Dumper(yaml.SafeDumper):
        pass

    def _list(dumper: yaml.SafeDumper, data: list[Any]) -> yaml.Node:
        flow = all(isinstance(x, (int, float, str)) and not (isinstance(x, str) and len(x) > 40) for x in data) and len(data) <= 12
        return dumper.represent_sequence("tag:yaml.org,2002:seq", data, flow_style=flow)

    _Dumper.add_representer(list, _list)
    return yaml.dump(document, Dumper=_Dumper, sort_keys=False, width=110, allow_unicode=True)


def write_plan(path: str | os.PathLike[str], plan: Plan) -> Path:
    """Write ``plan`` atomically (temporary file + ``os.replace``)."""
    problems = plan.problems()
    if problems:
        raise ValueError("refusing to write an invalid plan: " + "; ".join(problems))
    return write_text_atomic(Path(path), dump_yaml(plan.as_document(Path(path).resolve().parent)))


def write_text_atomic(target: Path, text: str) -> Path:
    target.parent.mkdir(parents=True, exist_ok=True)
    tmp = target.with_name(f".{target.name}.tmp{os.getpid()}")
    with open(tmp, "w", encoding="utf-8") as f:
        f.write(text)
        f.flush()
        os.fsync(f.fileno())
    os.replace(tmp, target)
    return target
