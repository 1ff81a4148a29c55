"""Products as data: the product files, their checks, symmetries, and transfer to any of them."""

from __future__ import annotations

import math
import textwrap
from pathlib import Path

import numpy as np
import pytest

from knowledge.demonstrations import generate, load_product
from knowledge.demonstrations.productfile import (
    ProductError,
    Symmetry,
    builtin_products,
    read_product,
    resolve_product,
)
from knowledge.plans import Constraint, Dof, Part, Plan, load_reference, transfer
from knowledge.plans.reference import Slot, reference_of, slot_rotation_error_deg

GOOD = """\
kind: product
version: 1
name: table
root: /table/top
tolerance: {position_m: 0.015, orientation_deg: 20.0}
parts:
- {name: /table/top, type: top, box_m: {min: [-0.3, 0.0, -0.2], max: [0.3, 0.03, 0.2]}}
- {name: /table/leg1, type: leg, box_m: {min: [-0.02, 0.0, -0.02], max: [0.02, 0.4, 0.02]}, symmetry: [{axis: y, order: 0}]}
- {name: /table/leg2, type: leg, box_m: {min: [-0.02, 0.0, -0.02], max: [0.02, 0.4, 0.02]}, symmetry: [{axis: y, order: 0}]}
slots:
- {id: c1, parent: /table/top, child_type: leg, position_m: [0.25, 0.0, 0.0], quaternion_wxyz: [0.0, 1.0, 0.0, 0.0]}
- {id: c2, parent: /table/top, child_type: leg, position_m: [-0.25, 0.0, 0.0], quaternion_wxyz: [0.0, 1.0, 0.0, 0.0]}
"""


def _write(tmp_path: Path, text: str) -> Path:
    path = tmp_path / "product.yaml"
    path.write_text(textwrap.dedent(text), encoding="utf-8")
    return path


def test_builtin_products_are_files_and_define_the_synthetic_products():
    assert builtin_products() == ("bench", "chair", "stool", "toolbox")
    stool = load_product("stool")
    assert stool.parts == ("/stool/seating", "/stool/leg1", "/stool/leg2", "/stool/leg3")
    assert [s.child_type for s in stool.slots] == ["leg"] * 3
    # the three legs stand 120 deg apart on a 9 cm circle
    angles = sorted(math.degrees(math.atan2(s.T_root_child[2, 3], s.T_root_child[0, 3])) % 360 for s in stool.slots)
    assert angles == pytest.approx([90.0, 210.0, 330.0], abs=0.01)
    chair = resolve_product("chair")
    assert chair.study_reference == "chair" and chair.symmetries_of("back") == ()
    assert chair.symmetries_of("leg") == (Symmetry(1, 4),)


def test_a_stool_demonstration_places_its_three_legs():
    from knowledge.demonstrations.geometry import make_pose, quat_to_matrix

    demo = generate("stool", np.random.default_rng(3), realism="clean")
    final = demo.rows_clean[-1]
    assert demo.product.name == "stool"

    def T(name: str) -> np.ndarray:
        row = final[demo.sensor_names.index(name)]
        return make_pose(row[:3], quat_to_matrix(row[3:]))

    seat = np.linalg.inv(T("/stool/seating"))
    slots = [s.T_root_child[:3, 3] for s in demo.product.slots]
    for leg in ("/stool/leg1", "/stool/leg2", "/stool/leg3"):
        at = (seat @ T(leg))[:3, 3]
        assert min(float(np.linalg.norm(at - p)) for p in slots) < 0.005, leg


@pytest.mark.parametrize("old, new, code, line, at", [
    ("kind: product", "kind: plan", "PRD001", 1, "plan"),
    ("version: 1", "versoin: 1", "PRD005", 2, "versoin"),
    ("[0.0, 1.0, 0.0, 0.0]}\n- {id: c2", "[0.0, 2.0, 0.0, 0.0]}\n- {id: c2", "PRD009", 11, "[0.0, 2.0"),
    ("child_type: leg, position_m: [0.25", "child_type: lgs, position_m: [0.25", "PRD010", 11, "lgs"),
    ("order: 0}]}\n- {name: /table/leg2", "order: 1}]}\n- {name: /table/leg2", "PRD007", 8, "1}]}"),
    ("max: [0.3, 0.03, 0.2]", "max: [0.3, -0.03, 0.2]", "PRD006", 7, "{min: [-0.3"),
])
def test_bad_product_files_name_file_line_and_column(tmp_path, old, new, code, line, at):
    text = GOOD.replace(old, new, 1)
    assert text != GOOD
    path = _write(tmp_path, text)
    with pytest.raises(ProductError) as caught:
        read_product(path)
    d = caught.value.diagnostics[0]
    assert (d.code, d.line, d.file) == (code, line, str(path)), str(d)
    assert d.column == text.splitlines()[line - 1].index(at) + 1, str(d)


def test_more_slots_than_parts_is_refused(tmp_path):
    text = GOOD + "- {id: c3, parent: /table/top, child_type: leg, position_m: [0, 0, 0.1], quaternion_wxyz: [0, 1, 0, 0]}\n"
    with pytest.raises(ProductError, match="3 slots for a leg but 2 leg part"):
        read_product(_write(tmp_path, text))


def test_rotation_error_uses_the_declared_symmetry_only():
    def turned(axis: int, deg: float) -> np.ndarray:
        T = np.eye(4)
        c, s = math.cos(math.radians(deg)), math.sin(math.radians(deg))
        i, j = (axis + 1) % 3, (axis + 2) % 3
        T[i, i], T[i, j], T[j, i], T[j, j] = c, -s, s, c
        return T

    none = Slot.of("s", "/p", "back", (0, 0, 0), (1, 0, 0, 0), Dof())
    square = Slot.of("s", "/p", "leg", (0, 0, 0), (1, 0, 0, 0), Dof(), (Symmetry(1, 4),))
    round_ = Slot.of("s", "/p", "leg", (0, 0, 0), (1, 0, 0, 0), Dof(), (Symmetry(1, 0),))
    assert slot_rotation_error_deg(turned(1, 90), none) == pytest.approx(90.0)
    assert slot_rotation_error_deg(turned(1, 90), square) == pytest.approx(0.0, abs=1e-6)
    assert slot_rotation_error_deg(turned(1, 45), square) == pytest.approx(45.0)
    assert slot_rotation_error_deg(turned(1, 100), square) == pytest.approx(10.0)
    assert slot_rotation_error_deg(turned(1, 33), round_) == pytest.approx(0.0, abs=1e-6)
    assert slot_rotation_error_deg(turned(0, 12), round_) == pytest.approx(12.0)  # tilted: not a symmetry


def _chair_plan() -> Plan:
    legs = [(0.11, -0.11), (-0.11, 0.11), (-0.11, -0.11), (0.11, 0.11)]
    free_y = Dof(rotation_rpy_rad=(0.0, 0.0, -math.pi, math.pi, 0.0, 0.0))
    cons = [Constraint(f"/chair/leg{i + 1}", "/chair/seating", (x, 0.0, z), (0.0, 1.0, 0.0, 0.0), free_y)
            for i, (x, z) in enumerate(legs)]
    cons.append(Constraint("/chair/back", "/chair/seating", (0.0, 0.0, 0.125), (1.0, 0.0, 0.0, 0.0)))
    parts = (Part("/chair/seating", "seating"),) + tuple(Part(f"/chair/leg{i}", "leg") for i in range(1, 5)) + (
        Part("/chair/back", "back"),)
    return Plan("chair", "/chair/seating", parts, tuple(sorted(cons, key=lambda c: c.child)),
                tuple(f"/chair/leg{i}" for i in range(1, 5)) + ("/chair/back",))


def test_transfer_to_a_product_file_says_what_geometry_needs_the_user(tmp_path):
    plan = _chair_plan()
    spec = read_product(_write(tmp_path, GOOD.replace("position_m: [0.25, 0.0, 0.0]", "position_m: [0.11, 0.0, -0.11]")))
    target = reference_of(spec)
    parts = tuple(Part(p.name, p.type) for p in spec.parts)
    new, report = transfer(plan, spec.name, spec.root, parts, {"/chair/seating": "/table/top", "/chair/leg1": "/table/leg1",
                                                               "/chair/leg2": "/table/leg2"}, target,
                           reference_of(resolve_product("chair")))
    assert new.steps == ("/table/leg1", "/table/leg2")
    assert [(c, slot) for c, slot, _, _ in report.fits] == [("/table/leg1", "c1")]
    assert [c for c, _ in report.needs_user] == ["/table/leg2"]
    assert "from the nearest slot c2" in report.needs_user[0][1]
    assert report.empty_slots == ()
    shapes = dict(((a, b), how) for a, b, how in report.shapes)
    assert shapes[("/chair/leg1", "/table/leg1")].startswith("different shape: box 80 x 280 x 80 mm -> 40 x 400 x 40 mm")
    text = "\n".join(report.lines())
    assert "geometry carried: /table/leg1 fits the table's slot c1" in text
    assert "geometry needs the user: /table/leg2" in text
    # a chair plan with the legs only onto the chair: the back's slot is to be created
    legs_only = plan.with_(constraints=tuple(c for c in plan.constraints if c.child != "/chair/back"),
                           steps=plan.steps[:4])
    _, back = transfer(legs_only, "chair", "/chair/seating", plan.parts, None, reference_of(resolve_product("chair")))
    assert back.empty_slots == (("c0", "back"),) and len(back.fits) == 4


def test_every_builtin_product_has_a_reference():
    for name in builtin_products():
        ref = load_reference(name)
        assert ref.product == name and ref.slots and ref.tolerance_position_m > 0


def test_cobot_validate_checks_product_files(tmp_path):
    from trees.cli.validate import check_file

    assert check_file(str(_write(tmp_path, GOOD))) == []
    [d] = check_file(str(_write(tmp_path, GOOD.replace("child_type: leg, position_m: [0.25", "child_type: lgs, position_m: [0.25"))))
    assert (d.code, d.line) == ("PRD010", 11) and "did you mean 'leg'?" in d.message
