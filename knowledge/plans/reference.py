"""A product's reference assembly and part geometry: its product file, or the study's data.

Every product is a product file (:mod:`knowledge.demonstrations.productfile`: parts with boxes
or meshes, slots, symmetries, tolerance).  For a product whose file names a
``study_reference`` (the chair, the bench), ``chair_bench_constraints.yaml`` (in
``$COBOT_3RDHAND_DATA``, else ``../shared/data/3rdhand``; never copied into the repository)
gives, when present, the root, the parts (type, mesh, the mesh pose in the part's body frame,
the mesh's bounding box in the body frame) and the reference constraints (one per slot; the
four legs are interchangeable, the slot is the constraint).  :func:`load_reference` reads it
with located YAML and checks the fields used here, raising
:class:`~knowledge.plans.plan.PlanError` (``PLN1xx``) with ``FILE:LINE:COL``; the symmetries
always come from the product file.

The errors of a plan against the reference are measured as in the study: position error =
distance between the constraint's and the slot's child origin [m]; orientation error = the
angle between the child's y axes (the study's logged errors ignore rotation about each part's
own axis, y for every part of the chair and the bench) [deg].
"""

from __future__ import annotations

import math
import os
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from knowledge.demonstrations import data
from knowledge.demonstrations.geometry import FloatArray, make_pose, quat_to_matrix
from knowledge.demonstrations.productfile import ProductData, ProductSlot, Symmetry, resolve_product
from knowledge.errors import Diagnostic
from knowledge.plans.plan import Dof, Plan, PlanError, normalised, to_python
from knowledge.yamlio import YNode, load_file

PRODUCTS = ("chair", "bench")  #: the study's products (with a reference in the 3rdHand data)


@dataclass(frozen=True)
class PartGeometry:
    """A part's shape: its STL mesh (millimetres) and where the mesh sits in the body frame."""

    name: str
    type: str
    mesh: Path | None  #: absolute path of the STL (it may not exist); None: a box
    mesh_position_m: tuple[float, float, float]  #: mesh origin in the body frame [m]
    mesh_quaternion_xyzw: tuple[float, float, float, float]  #: mesh orientation in the body frame
    bbox_min_m: tuple[float, float, float]  #: the mesh's bounding box in the body frame [m]
    bbox_max_m: tuple[float, float, float]


@dataclass(frozen=True)
class Slot:
    """A reference constraint: ``child_type`` at ``T_parent_child`` on ``parent``; the product
    file's slot (:class:`~knowledge.demonstrations.productfile.ProductSlot`, its degrees of
    freedom as ranges) with the child's declared symmetries; its :class:`Dof` is derived."""

    spec: ProductSlot
    symmetries: tuple[Symmetry, ...] = ()  #: the child's declared symmetries (product file)

    @classmethod
    def of(cls, ref_id: str, parent: str, child_type: str, position_m: tuple[float, float, float],
           quaternion_wxyz: tuple[float, float, float, float], dof: Dof | None = None,
           symmetries: tuple[Symmetry, ...] = ()) -> Slot:
        """A slot from its fields (the study's data file, tests)."""
        d = dof if dof is not None else Dof()
        return cls(ProductSlot(ref_id, parent, child_type, tuple(position_m), tuple(quaternion_wxyz),  # type: ignore[arg-type]
                               d.translation_m, d.rotation_rpy_rad), tuple(symmetries))

    @property
    def ref_id(self) -> str:
        return self.spec.id

    @property
    def parent(self) -> str:
        return self.spec.parent

    @property
    def child_type(self) -> str:
        return self.spec.child_type

    @property
    def position_m(self) -> tuple[float, float, float]:
        return self.spec.position_m

    @property
    def quaternion_wxyz(self) -> tuple[float, float, float, float]:
        return self.spec.quaternion_wxyz

    @property
    def dof(self) -> Dof:
        return Dof(self.spec.dof_translation_m, self.spec.dof_rotation_rpy_rad)

    def matrix(self) -> FloatArray:
        return make_pose(np.array(self.position_m), quat_to_matrix(np.array(self.quaternion_wxyz)))


@dataclass(frozen=True)
class Reference:
    product: str
    root: str
    parts: tuple[PartGeometry, ...]
    slots: tuple[Slot, ...]
    tolerance_position_m: float
    tolerance_orientation_deg: float
    source: str
    product_file: str = ""

    def part(self, name: str) -> PartGeometry:
        return next(p for p in self.parts if p.name == name)


def reference_file() -> Path | None:
    """``chair_bench_constraints.yaml`` if the data folder holds it, else None."""
    return data.constraints_file()


def _fail(display: str, node: YNode | None, code: str, path: str, message: str) -> PlanError:
    line, col = (node.mark.line, node.mark.column) if node is not None else (0, 0)
    return PlanError([Diagnostic(display, line, col, code, message, path)])


def _numbers(display: str, node: YNode | None, path: str, n: int) -> tuple[float, ...]:
    if node is None or node.kind != "seq" or len(node.items) != n or not all(
            i.kind == "scalar" and isinstance(i.value, (int, float)) and not isinstance(i.value, bool) and math.isfinite(i.value)
            for i in node.items):
        raise _fail(display, node, "PLN102", path, f"expected a list of {n} numbers")
    return tuple(float(i.value) for i in node.items)


def _text(display: str, node: YNode | None, path: str) -> str:
    if node is None or node.kind != "scalar" or not isinstance(node.value, str):
        raise _fail(display, node, "PLN102", path, "expected a text")
    return str(node.value)


def load_reference(product: str, path: str | os.PathLike[str] | None = None) -> Reference:
    """The reference assembly of ``product``: a built-in product's name or a product file.

    With a ``study_reference`` in the product file and the study's data file (``path``, default
    the data folder's), the study's geometry; else the product file's own.

    Raises:
        ProductError: the product file is bad or unknown.
        PlanError: the study's data file lacks the product (PLN101) or a field is
            malformed (PLN102).
    """
    spec = resolve_product(product)
    target = Path(path) if path is not None else reference_file()
    if not spec.study_reference or target is None:
        return reference_of(spec)
    reference = _study_reference(spec.study_reference, target)
    symmetries = {t: spec.symmetries_of(t) for t in {s.child_type for s in reference.slots}}
    return Reference(spec.name, reference.root, reference.parts,
                     tuple(Slot(s.spec, symmetries[s.child_type]) for s in reference.slots),
                     reference.tolerance_position_m, reference.tolerance_orientation_deg, reference.source, spec.path)


def plan_reference(plan: Plan) -> Reference:
    """The reference of a plan's product: its ``product_file`` when it names one, else the
    built-in product of its name."""
    return load_reference(plan.product_file or plan.product)


def reference_of(spec: ProductData) -> Reference:
    """The reference written in a product file (its boxes, meshes in the data folder, slots)."""
    base = data.data_dir()
    parts = tuple(PartGeometry(p.name, p.type, (base / p.mesh).resolve() if p.mesh else None, p.mesh_position_m,
                               (p.mesh_quaternion_wxyz[1], p.mesh_quaternion_wxyz[2], p.mesh_quaternion_wxyz[3],
                                p.mesh_quaternion_wxyz[0]), p.box_min_m, p.box_max_m) for p in spec.parts)
    slots = tuple(Slot(s, spec.symmetries_of(s.child_type)) for s in spec.slots)
    return Reference(spec.name, spec.root, parts, slots, spec.tolerance_position_m, spec.tolerance_orientation_deg,
                     spec.path, spec.path)


def _study_reference(product: str, target: Path) -> Reference:
    if not target.is_file():
        raise PlanError([Diagnostic(str(target), 1, 1, "PLN100",
                                    f"the 3rdHand reference file is missing; set ${data.ENV_VAR} to the data folder")])
    root, diagnostics, display = load_file(target)
    if root is None:
        raise PlanError(diagnostics)
    if root.get(product) is None:
        raise _fail(display, root, "PLN101", product, f"no product '{product}'; expected one of {', '.join(PRODUCTS)}")
    node = root.get(product)
    assert node is not None
    base = target.parent
    parts = []
    objects = node.get("objects")
    if objects is None or objects.kind != "seq":
        raise _fail(display, node, "PLN102", f"{product}.objects", "expected a list of objects")
    for i, obj in enumerate(objects.items):
        p = f"{product}.objects[{i}]"
        st = obj.get("scene_transformation")
        bbox = obj.get("mesh_bbox_in_body_frame_m")
        if st is None or bbox is None:
            raise _fail(display, obj, "PLN102", p, "expected scene_transformation and mesh_bbox_in_body_frame_m")
        t_mm = _numbers(display, st.get("t_mm"), p + ".scene_transformation.t_mm", 3)
        q = _numbers(display, st.get("q_xyzw"), p + ".scene_transformation.q_xyzw", 4)
        qn = normalised((q[3], q[0], q[1], q[2]))
        parts.append(PartGeometry(
            _text(display, obj.get("name"), p + ".name"), _text(display, obj.get("type"), p + ".type"),
            (base / _text(display, obj.get("mesh"), p + ".mesh")).resolve(),
            (t_mm[0] / 1000.0, t_mm[1] / 1000.0, t_mm[2] / 1000.0), (qn[1], qn[2], qn[3], qn[0]),
            _numbers(display, bbox.get("min"), p + ".mesh_bbox_in_body_frame_m.min", 3),  # type: ignore[arg-type]
            _numbers(display, bbox.get("max"), p + ".mesh_bbox_in_body_frame_m.max", 3),  # type: ignore[arg-type]
        ))
    types = {p.name: p.type for p in parts}
    slots = []
    cons = node.get("constraints")
    if cons is None or cons.kind != "seq":
        raise _fail(display, node, "PLN102", f"{product}.constraints", "expected a list of constraints")
    for i, c in enumerate(cons.items):
        p = f"{product}.constraints[{i}]"
        child = _text(display, c.get("child"), p + ".child")
        child_type = "leg" if "/leg" in child else types.get(child, child.rsplit("/", 1)[-1])
        translation = _numbers(display, c.get("dof_translation_m"), p + ".dof_translation_m", 6)
        rotation = _numbers(display, c.get("dof_rotation_rpy_rad"), p + ".dof_rotation_rpy_rad", 6)
        slots.append(Slot.of(_text(display, c.get("ref_id"), p + ".ref_id"), _text(display, c.get("parent"), p + ".parent"),
                          child_type, _numbers(display, c.get("position_m"), p + ".position_m", 3),  # type: ignore[arg-type]
                          normalised(_numbers(display, c.get("quaternion_wxyz"), p + ".quaternion_wxyz", 4)),
                          Dof(translation, rotation)))  # type: ignore[arg-type]
    tol_node = root.get("tolerance_fallen")
    tol = to_python(tol_node) if tol_node is not None else {}
    if not isinstance(tol, dict) or not isinstance(tol.get("position_m"), (int, float)) or not isinstance(
            tol.get("orientation_deg"), (int, float)):
        raise _fail(display, root.get("tolerance_fallen") or root, "PLN102", "tolerance_fallen",
                    "expected position_m and orientation_deg")
    return Reference(product, _text(display, node.get("root"), f"{product}.root"), tuple(parts),
                     tuple(sorted(slots, key=lambda s: s.ref_id)), float(tol["position_m"]), float(tol["orientation_deg"]),
                     str(target))


# ----------------------------------------------------------------------------- errors


def pose(position_m: Any, quaternion_wxyz: Any) -> FloatArray:
    return make_pose(np.asarray(position_m, float), quat_to_matrix(np.asarray(quaternion_wxyz, float)))


def position_error_m(T_a: FloatArray, T_b: FloatArray) -> float:
    """Distance between two poses' origins [m]."""
    return float(np.linalg.norm(T_a[:3, 3] - T_b[:3, 3]))


def axis_error_deg(T_a: FloatArray, T_b: FloatArray, axis: int = 1) -> float:
    """Angle between the ``axis`` (default y) of two poses [deg]: rotation about it is ignored."""
    c = float(np.clip(np.dot(T_a[:3, axis], T_b[:3, axis]), -1.0, 1.0))
    return math.degrees(math.acos(c))


def full_rotation_error_deg(T_a: FloatArray, T_b: FloatArray) -> float:
    """The whole rotation angle between two poses [deg]."""
    r = T_a[:3, :3].T @ T_b[:3, :3]
    return math.degrees(math.acos(float(np.clip((np.trace(r) - 1.0) / 2.0, -1.0, 1.0))))


def _axis_rotation(axis: int, angle: float) -> FloatArray:
    c, s = math.cos(angle), math.sin(angle)
    i, j = (axis + 1) % 3, (axis + 2) % 3
    R = np.eye(3)
    R[i, i], R[i, j], R[j, i], R[j, j] = c, -s, s, c
    return R


def _symmetry_turns(symmetries: tuple[Symmetry, ...]) -> list[FloatArray]:
    """Every rotation of the discrete symmetries (products of their turns), identity first."""
    turns = [np.eye(3)]
    for sym in symmetries:
        if sym.order >= 2:
            turns = [R @ _axis_rotation(sym.axis, 2.0 * math.pi * k / sym.order) for R in turns for k in range(sym.order)]
    return turns


def slot_rotation_error_deg(T: FloatArray, slot: Slot) -> float:
    """The rotation error of a placed child against ``slot`` [deg], with the freedom the
    product data declares: rotation about an axis the slot's DoF leaves free (a chair leg about
    its own axis) does not count, nor a turn of the child that its declared symmetries say
    leaves it as it was (a square leg by 90 deg, a round one by any angle); every other
    rotation does (the back, which declares no symmetry, turned 180 deg about its own axis is
    180 deg off).  Two or more free axes: only the remaining axis counts."""
    free = set(slot.dof.free_rotation_axes()) | {s.axis for s in slot.symmetries if s.order == 0}
    best = math.inf
    for turn in _symmetry_turns(slot.symmetries):
        Tg = T.copy()
        Tg[:3, :3] = T[:3, :3] @ turn
        if not free:
            error = full_rotation_error_deg(Tg, slot.matrix())
        elif len(free) == 1:
            error = axis_error_deg(Tg, slot.matrix(), next(iter(free)))
        elif len(free) == 2:
            error = axis_error_deg(Tg, slot.matrix(), 3 - sum(free))
        else:
            error = 0.0
        best = min(best, error)
    return best


@dataclass(frozen=True)
class SlotMatch:
    """A plan constraint matched to its nearest reference slot of the same parent."""

    child: str
    child_type: str
    slot: Slot | None
    position_error_m: float
    orientation_error_deg: float
    wrong_association: bool  #: the slot is for another part type, or the parent is not its parent
    duplicate: bool  #: another constraint of the plan already took this slot


def match_slots(plan: Plan, reference: Reference, mapping: dict[str, str] | None = None) -> list[SlotMatch]:
    """Each constraint of ``plan`` against the reference slot nearest to its pose.

    ``mapping`` renames plan parts to reference parts (default: identical names).  A
    constraint is a *wrong association* when the nearest slot belongs to another part type
    (e.g. a leg's symbol given to the back) or to another parent.
    """
    rename = mapping or {}
    out = []
    taken: set[str] = set()
    for c in plan.ordered_constraints():
        T = pose(c.position_m, c.quaternion_wxyz)
        best = min(reference.slots, key=lambda s: position_error_m(T, s.matrix()), default=None)
        if best is None:
            out.append(SlotMatch(c.child, plan.part_type(c.child), None, math.inf, math.inf, True, False))
            continue
        child_type = plan.part_type(c.child)
        wrong = best.child_type != child_type or rename.get(c.parent, c.parent) != best.parent
        out.append(SlotMatch(c.child, child_type, best, position_error_m(T, best.matrix()),
                             axis_error_deg(T, best.matrix()), wrong, best.ref_id in taken))
        taken.add(best.ref_id)
    return out
