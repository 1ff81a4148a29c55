"""The synthetic products: parts, their types and the slots where the children go.

Every product is a product file (``knowledge/demonstrations/products/*.yaml``, see
:mod:`knowledge.demonstrations.productfile`): ``chair`` (seating + 4 legs + back), ``bench``
(seating + 4 legs), ``stool`` (seating + 3 legs) and ``toolbox`` (two sides joined in an L).
A product whose file names a ``study_reference`` (the chair, the bench) takes its slots from
``chair_bench_constraints.yaml`` in the 3rdHand data folder when it is present (read at run
time), else from the approximate geometry of its file.
"""

from __future__ import annotations

import os
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import yaml

from knowledge.demonstrations import data
from knowledge.demonstrations.geometry import (
    FloatArray,
    make_pose,
    quat_to_matrix,
)
from knowledge.demonstrations.productfile import ProductData, builtin_products, resolve_product

PRODUCTS = ("chair", "bench", "toolbox")  #: the products of the detection figures (every built-in: builtin_products())


@dataclass(frozen=True)
class Slot:
    """Where a child part goes on the root part: ``T_root_child`` [m]."""

    slot: str  # reference id, e.g. "c1"
    child_type: str  # e.g. "leg"
    T_root_child: FloatArray


@dataclass(frozen=True)
class Product:
    name: str
    root: str  # e.g. "/chair/seating"
    parts: tuple[str, ...]  # all part names, root first
    part_types: tuple[str, ...]
    slots: tuple[Slot, ...]
    source: str  # the file its slots were read from (the product file or the study's constraints file)


# ----------------------------------------------------------------------------- products


def _pose_wxyz(position: Sequence[float], q_wxyz: Sequence[float]) -> FloatArray:
    return make_pose(np.asarray(position, float), quat_to_matrix(np.asarray(q_wxyz, float)))


def _file_slots(spec: ProductData) -> list[Slot]:
    """The slots written in the product file (children of the root)."""
    return [Slot(s.id, s.child_type, _pose_wxyz(s.position_m, s.quaternion_wxyz)) for s in spec.slots]


def load_product(name: str | os.PathLike[str], constraints_path: str | Path | None = None) -> Product:
    """The product ``name`` (a built-in product, see :func:`builtin_products`, or a product
    file's path) with its slots.

    For a product with a ``study_reference`` (the chair, the bench) the slots are read from
    ``constraints_path`` (default: the 3rdHand data folder's ``chair_bench_constraints.yaml``)
    when that file exists, else from the product file.
    """
    if str(name) not in builtin_products() and not str(name).endswith((".yaml", ".yml")):
        raise ValueError(f"unknown product '{name}', expected one of {', '.join(builtin_products())} or a product file")
    spec = resolve_product(name)
    slots: list[Slot] = []
    source = spec.path
    path = Path(constraints_path) if constraints_path else data.constraints_file()
    if spec.study_reference and path is not None and path.is_file():
        document = yaml.safe_load(path.read_text(encoding="utf-8"))
        for entry in document[spec.study_reference]["constraints"]:
            child = str(entry["child"])
            child_type = "leg" if "/leg" in child else child.rsplit("/", 1)[1]
            slots.append(Slot(str(entry["ref_id"]), child_type,
                              _pose_wxyz(entry["position_m"], entry["quaternion_wxyz"])))
        source = str(path)
    else:
        slots = _file_slots(spec)
    others = [p for p in spec.parts if p.name != spec.root]
    return Product(spec.name, spec.root, tuple([spec.root] + [p.name for p in others]),
                   tuple([spec.part(spec.root).type] + [p.type for p in others]),
                   tuple(sorted(slots, key=lambda s: s.slot)), source)
