"""Product files (``kind: product``): a product's parts, their shapes, its slots and symmetries.

A product file says what a product is made of, once, for every part of the project (the
synthetic demonstrations, the plans' reference, transfer, execution)::

    kind: product
    version: 1
    name: stool
    root: /stool/seating                  # the part that lies on the fixture
    tolerance: {position_m: 0.015, orientation_deg: 20.0}   # beyond it a placed part has fallen
    study_reference: chair                # optional: see below
    parts:
    - name: /stool/seating
      type: seating
      box_m: {min: [-0.13, 0.0, -0.13], max: [0.13, 0.02, 0.13]}   # its shape in the body frame
      mesh: {file: meshes/x.stl, position_m: [0, 0, 0], quaternion_wxyz: [1, 0, 0, 0]}
                                          # optional: an STL (mm) in the 3rdHand data folder and its
                                          # pose in the body frame; without it (or the data) the box
      symmetry: [{axis: y, order: 0}]     # optional: turns about its own axes that leave it as it was
    slots:                                # where the children go, in their parent's frame
    - {id: c1, parent: /stool/seating, child_type: leg, position_m: [...], quaternion_wxyz: [...],
       dof: {translation_m: [0,0,0,0,0,0], rotation_rpy_rad: [0,0,-3.1416,3.1416,0,0]}}

A symmetry ``{axis: y, order: n}`` says that turning the part by a multiple of 360/n degrees
about its own ``y`` axis leaves its shape as it was (``order: 0``: by any angle, a round leg);
the rotation error of a placed part is measured modulo these turns and nothing else (never
assumed from the part's name).  ``study_reference: chair`` names a product of the 3rdHand
``chair_bench_constraints.yaml``: when the data folder holds that file, the study's meshes,
bounding boxes, slots and tolerance replace the approximate ones written here (which stay the
geometry without the data); the file itself is never copied into the repository.

The built-in products are the files of ``knowledge/demonstrations/products/`` (chair, bench,
stool, toolbox); :func:`resolve_product` accepts a built-in name or a file path.  Bad files
raise :class:`ProductError` (``PRD0xx``) at ``FILE:LINE:COL``.
"""

from __future__ import annotations

import math
import os
from dataclasses import dataclass
from pathlib import Path

from knowledge.errors import Diagnostic, InputError, did_you_mean, one_of
from knowledge.yamlio import YNode, load_file

FOLDER = Path(__file__).resolve().parent / "products"
AXES = ("x", "y", "z")
Ranges = tuple[float, float, float, float, float, float]
RIGID: Ranges = (0.0, 0.0, 0.0, 0.0, 0.0, 0.0)


class ProductError(InputError):
    """A product file is invalid (codes ``PRD...``)."""

    kind = "product"


@dataclass(frozen=True)
class Symmetry:
    axis: int  #: 0 = x, 1 = y, 2 = z (of the part's body frame)
    order: int  #: n: turns by 360/n deg leave the part as it was; 0: any turn


@dataclass(frozen=True)
class ProductPart:
    name: str
    type: str
    box_min_m: tuple[float, float, float]
    box_max_m: tuple[float, float, float]
    mesh: str  #: path in the 3rdHand data folder, "" for a box
    mesh_position_m: tuple[float, float, float]
    mesh_quaternion_wxyz: tuple[float, float, float, float]
    symmetries: tuple[Symmetry, ...]


@dataclass(frozen=True)
class ProductSlot:
    id: str
    parent: str
    child_type: str
    position_m: tuple[float, float, float]
    quaternion_wxyz: tuple[float, float, float, float]
    dof_translation_m: Ranges
    dof_rotation_rpy_rad: Ranges


@dataclass(frozen=True)
class ProductData:
    name: str
    root: str
    parts: tuple[ProductPart, ...]
    slots: tuple[ProductSlot, ...]  #: sorted by id
    tolerance_position_m: float
    tolerance_orientation_deg: float
    study_reference: str  #: "" when none
    path: str

    def part(self, name: str) -> ProductPart:
        return next(p for p in self.parts if p.name == name)

    def symmetries_of(self, part_type: str) -> tuple[Symmetry, ...]:
        """The declared symmetries of the parts of ``part_type`` (the first such part's)."""
        return next((p.symmetries for p in self.parts if p.type == part_type), ())


def builtin_products() -> tuple[str, ...]:
    """The names of the built-in product files, sorted."""
    return tuple(sorted(p.stem for p in FOLDER.glob("*.yaml")))


def resolve_product(name_or_path: str | os.PathLike[str]) -> ProductData:
    """A built-in product by name (``chair``) or a product file by path."""
    text = str(name_or_path)
    if text in builtin_products():
        return read_product(FOLDER / f"{text}.yaml")
    if Path(text).suffix in (".yaml", ".yml") or os.sep in text or "/" in text:
        return read_product(text)
    raise ProductError([Diagnostic("<product>", 0, 0, "PRD000", f"unknown product '{text}': expected a product file or "
                                   f"one of {one_of(list(builtin_products()))}" + did_you_mean(text, builtin_products()))])


# ----------------------------------------------------------------------------- reading

class _Reader:
    def __init__(self, display: str):
        self.display = display

    def fail(self, node: YNode | None, code: str, path: str, message: str) -> ProductError:
        line, col = (node.mark.line, node.mark.column) if node is not None else (0, 0)
        return ProductError([Diagnostic(self.display, line, col, code, message, path)])

    def field(self, parent: YNode, key: str, path: str) -> YNode:
        node = parent.get(key)
        if node is None:
            raise self.fail(parent, "PRD003", f"{path}.{key}".lstrip("."), f"missing field '{key}'")
        return node

    def text(self, node: YNode, path: str) -> str:
        if node.kind != "scalar" or not isinstance(node.value, str) or not node.value:
            raise self.fail(node, "PRD004", path, f"expected a text, got {node.raw or node.kind!r}")
        return str(node.value)

    def number(self, node: YNode, path: str, positive: bool = False) -> float:
        ok = node.kind == "scalar" and isinstance(node.value, (int, float)) and not isinstance(node.value, bool)
        if not ok or not math.isfinite(float(node.value)) or (positive and float(node.value) <= 0):
            raise self.fail(node, "PRD004", path, f"expected a {'positive ' if positive else ''}number, got "
                            f"{node.raw or node.kind!r}")
        return float(node.value)

    def numbers(self, node: YNode, path: str, n: int) -> tuple[float, ...]:
        if node.kind != "seq" or len(node.items) != n:
            raise self.fail(node, "PRD004", path, f"expected a list of {n} numbers")
        return tuple(self.number(item, f"{path}[{i}]") for i, item in enumerate(node.items))

    def seq(self, node: YNode, path: str) -> list[YNode]:
        if node.kind != "seq":
            raise self.fail(node, "PRD004", path, "expected a list")
        return list(node.items)

    def keys(self, node: YNode, path: str, allowed: tuple[str, ...]) -> None:
        if node.kind != "map":
            raise self.fail(node, "PRD004", path, "expected a mapping")
        for k, _ in node.pairs():
            if k.raw not in allowed:
                raise self.fail(k, "PRD005", f"{path}.{k.raw}".lstrip("."), f"unknown field '{k.raw}'; expected "
                                f"{one_of(list(allowed))}" + did_you_mean(k.raw, allowed))


def _part(r: _Reader, node: YNode, path: str) -> ProductPart:
    r.keys(node, path, ("name", "type", "box_m", "mesh", "symmetry"))
    box = r.field(node, "box_m", path)
    r.keys(box, f"{path}.box_m", ("min", "max"))
    lo = r.numbers(r.field(box, "min", f"{path}.box_m"), f"{path}.box_m.min", 3)
    hi = r.numbers(r.field(box, "max", f"{path}.box_m"), f"{path}.box_m.max", 3)
    if not all(a < b for a, b in zip(lo, hi, strict=True)):
        raise r.fail(box, "PRD006", f"{path}.box_m", f"the box's min {list(lo)} must be below its max {list(hi)} on every axis")
    symmetries = []
    sym = node.get("symmetry")
    for i, s in enumerate(r.seq(sym, f"{path}.symmetry") if sym is not None else []):
        p = f"{path}.symmetry[{i}]"
        r.keys(s, p, ("axis", "order"))
        axis = r.text(r.field(s, "axis", p), p + ".axis")
        if axis not in AXES:
            raise r.fail(s.get("axis"), "PRD007", p + ".axis", f"expected x, y or z, got '{axis}'")
        order_node = r.field(s, "order", p)
        order = r.number(order_node, p + ".order")
        if order < 0 or order != int(order) or order == 1:
            raise r.fail(order_node, "PRD007", p + ".order", "expected 0 (any turn) or a whole number of 2 or more")
        symmetries.append(Symmetry(AXES.index(axis), int(order)))
    mesh = node.get("mesh")
    file, position, quaternion = "", (0.0, 0.0, 0.0), (1.0, 0.0, 0.0, 0.0)
    if mesh is not None:
        p = f"{path}.mesh"
        r.keys(mesh, p, ("file", "position_m", "quaternion_wxyz"))
        file = r.text(r.field(mesh, "file", p), p + ".file")
        position = r.numbers(r.field(mesh, "position_m", p), p + ".position_m", 3)  # type: ignore[assignment]
        quaternion = _unit(r, r.field(mesh, "quaternion_wxyz", p), p + ".quaternion_wxyz")
    return ProductPart(r.text(r.field(node, "name", path), path + ".name"), r.text(r.field(node, "type", path), path + ".type"),
                       lo, hi, file, position, quaternion, tuple(symmetries))  # type: ignore[arg-type]


def _unit(r: _Reader, node: YNode, path: str) -> tuple[float, float, float, float]:
    q = r.numbers(node, path, 4)
    n = math.sqrt(sum(x * x for x in q))
    if abs(n - 1.0) > 1e-3:
        raise r.fail(node, "PRD009", path, f"not a unit quaternion (norm {n:.4f})")
    if abs(n - 1.0) < 1e-12:
        return q  # type: ignore[return-value]  # as written (a written unit value is kept bit for bit)
    return (q[0] / n, q[1] / n, q[2] / n, q[3] / n)


def _ranges(r: _Reader, node: YNode | None, path: str) -> Ranges:
    if node is None:
        return RIGID
    values = r.numbers(node, path, 6)
    for i in range(3):
        if values[2 * i] > 0 or values[2 * i + 1] < 0:
            raise r.fail(node, "PRD008", path, "expected [-x, +x, -y, +y, -z, +z]: each lower bound <= 0 <= its upper bound")
    return values  # type: ignore[return-value]


def _slot(r: _Reader, node: YNode, path: str) -> ProductSlot:
    r.keys(node, path, ("id", "parent", "child_type", "position_m", "quaternion_wxyz", "dof"))
    q = _unit(r, r.field(node, "quaternion_wxyz", path), path + ".quaternion_wxyz")
    dof = node.get("dof")
    if dof is not None:
        r.keys(dof, path + ".dof", ("translation_m", "rotation_rpy_rad"))
    return ProductSlot(r.text(r.field(node, "id", path), path + ".id"), r.text(r.field(node, "parent", path), path + ".parent"),
                       r.text(r.field(node, "child_type", path), path + ".child_type"),
                       r.numbers(r.field(node, "position_m", path), path + ".position_m", 3),  # type: ignore[arg-type]
                       q,
                       _ranges(r, dof.get("translation_m") if dof is not None else None, path + ".dof.translation_m"),
                       _ranges(r, dof.get("rotation_rpy_rad") if dof is not None else None, path + ".dof.rotation_rpy_rad"))


def read_product(path: str | os.PathLike[str]) -> ProductData:
    """Read and check a product file.

    Raises:
        ProductError: PRD001 kind, PRD002 version, PRD003 a missing field, PRD004 a wrong
            type, PRD005 an unknown field, PRD006 an empty box, PRD007 a bad symmetry,
            PRD008 a DoF range, PRD009 a quaternion, PRD010 an inconsistency (duplicate
            names, a slot's parent or child type that is no part, more slots of a type than
            parts of it, the root as a slot's child).
    """
    node, diagnostics, display = load_file(path)
    if node is None:
        raise ProductError(diagnostics)
    r = _Reader(display)
    r.keys(node, "", ("kind", "version", "name", "root", "tolerance", "study_reference", "parts", "slots"))
    kind = r.field(node, "kind", "")
    if kind.value != "product":
        raise r.fail(kind, "PRD001", "kind", f"expected 'kind: product', got '{kind.raw}'")
    version = r.field(node, "version", "")
    if version.value != 1 or isinstance(version.value, bool):
        raise r.fail(version, "PRD002", "version", f"unsupported version '{version.raw}'; expected 1")
    name = r.text(r.field(node, "name", ""), "name")
    root_node = r.field(node, "root", "")
    root = r.text(root_node, "root")
    tol = r.field(node, "tolerance", "")
    r.keys(tol, "tolerance", ("position_m", "orientation_deg"))
    tol_p = r.number(r.field(tol, "position_m", "tolerance"), "tolerance.position_m", positive=True)
    tol_o = r.number(r.field(tol, "orientation_deg", "tolerance"), "tolerance.orientation_deg", positive=True)
    study = node.get("study_reference")
    parts_node = r.field(node, "parts", "")
    parts = [_part(r, p, f"parts[{i}]") for i, p in enumerate(r.seq(parts_node, "parts"))]
    slots_node = r.field(node, "slots", "")
    slot_nodes = r.seq(slots_node, "slots")
    slots = [_slot(r, s, f"slots[{i}]") for i, s in enumerate(slot_nodes)]
    names = [p.name for p in parts]
    for i, p in enumerate(parts):
        if p.name in names[:i]:
            raise r.fail(parts_node.items[i], "PRD010", f"parts[{i}].name", f"part '{p.name}' is listed twice")
    if root not in names:
        raise r.fail(root_node, "PRD010", "root", f"the root '{root}' is not a part: {one_of(names)}" + did_you_mean(root, names))
    types = {p.type for p in parts}
    ids = [s.id for s in slots]
    for i, (s, sn) in enumerate(zip(slots, slot_nodes, strict=True)):
        if s.id in ids[:i]:
            raise r.fail(sn, "PRD010", f"slots[{i}].id", f"slot '{s.id}' is listed twice")
        if s.parent not in names:
            raise r.fail(sn.get("parent"), "PRD010", f"slots[{i}].parent", f"'{s.parent}' is not a part: {one_of(names)}"
                         + did_you_mean(s.parent, names))
        if s.child_type not in types:
            raise r.fail(sn.get("child_type"), "PRD010", f"slots[{i}].child_type", f"no part is of type '{s.child_type}': "
                         f"{one_of(sorted(types))}" + did_you_mean(s.child_type, sorted(types)))
    root_type = next(p.type for p in parts if p.name == root)
    for t in sorted(types):
        have = sum(1 for p in parts if p.type == t) - (1 if t == root_type else 0)
        need = sum(1 for s in slots if s.child_type == t)
        if need > have:
            raise r.fail(slots_node, "PRD010", "slots", f"{need} slots for a {t} but {have} {t} part(s) besides the root")
    return ProductData(name, root, tuple(parts), tuple(sorted(slots, key=lambda s: s.id)), tol_p, tol_o,
                       r.text(study, "study_reference") if study is not None else "", display)
