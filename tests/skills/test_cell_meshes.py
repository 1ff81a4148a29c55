"""A part type that names a mesh: the real STL when the meshes folder exists, else its box."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pybullet
import pytest
from numpy.typing import NDArray

from knowledge.demonstrations.data import ENV_VAR
from knowledge.model import Model, load_model, load_model_text
from skills.cell import Cell
from skills.cell.meshes import find_mesh, stl_bounds_m

MESH = "chair_leg.stl"
#: The chair leg's bounding box [m] (used when the mesh is absent).
LEG_SIZE = (0.08, 0.08, 0.28)
RING_ENTRY = "  ring:   {size: [0.06, 0.18, 0.03], mass: 0.2, color: [0.85, 0.75, 0.20, 1.0]}\n"


def _model(size: tuple[float, ...] | NDArray[np.float64]) -> Model:
    """The heater model with the ring replaced by a part of the chair leg's mesh."""
    text = Path(load_model("heater").source).read_text(encoding="utf-8")
    assert RING_ENTRY in text, "the heater model's ring entry changed; update this test"
    sx, sy, sz = (round(float(s), 4) for s in size)
    entry = f"  ring:   {{size: [{sx}, {sy}, {sz}], mass: 0.46, color: [0.55, 0.35, 0.2, 1.0], mesh: {MESH}}}\n"
    model = load_model_text(text.replace(RING_ENTRY, entry), "<heater with a mesh ring>")
    assert model.parts["ring"].mesh == MESH
    return model


def _geometry_type(cell: Cell, part: str) -> int:
    return int(cell.p.getCollisionShapeData(cell.part_ids[part], -1)[0][2])


def test_mesh_part_is_the_real_mesh_and_keeps_the_bottom_centre_frame() -> None:
    path = find_mesh(MESH)
    if path is None:
        pytest.skip(f"the 3rdHand meshes folder with {MESH} is absent (set ${ENV_VAR})")
    lo, hi = stl_bounds_m(path)
    with Cell(_model(hi - lo), np.random.default_rng(0)) as cell:
        assert _geometry_type(cell, "ring") == pybullet.GEOM_MESH
        assert _geometry_type(cell, "tray") == pybullet.GEOM_BOX
        target = np.array([0.45, 0.35, 0.0])
        cell.set_part_position("ring", target)
        assert np.abs(cell.part_position("ring") - target).max() < 1e-9
        cell.hold(0.5)  # it stands on the table where it was put
        assert np.abs(cell.part_position("ring") - target).max() < 0.002
        # the mesh's bounding box sits on the table: its lowest point at z = 0
        aabb_lo, _ = cell.p.getAABB(cell.part_ids["ring"])
        assert abs(aabb_lo[2]) < 0.002


def test_mesh_part_is_its_box_without_the_meshes(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setenv(ENV_VAR, str(tmp_path))
    assert find_mesh(MESH) is None
    with Cell(_model(LEG_SIZE), np.random.default_rng(0)) as cell:
        assert _geometry_type(cell, "ring") == pybullet.GEOM_BOX
        target = np.array([0.45, 0.35, 0.0])
        cell.set_part_position("ring", target)
        cell.hold(0.5)
        assert np.abs(cell.part_position("ring") - target).max() < 0.002
