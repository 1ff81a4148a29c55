"""Synthetic demonstrations with ground truth: a kinematic simulated human assembling a product.

The simulated human has two hands (``/human/rh``, ``/human/lh``), each tracked by three finger
sensors (thumb, index, middle).  It picks parts lying on a table, carries them with
minimum-jerk motions, fits them onto the root part held by the other hand, releases, turns
the growing assembly, and finally puts it down.  The recording imitates the real tracker:
about 95 Hz with irregular steps, white tracking noise, missing sensor-frames (about 20 %,
mostly single-frame gaps, a hand's three fingers and the parts of one product missing
together, as in the real recording), and an initial tracker reset (frames in another
coordinate frame, then placeholder rows at the origin).

Products: ``chair`` (seating + 4 legs + back), ``bench`` (seating + 4 legs) and ``toolbox``
(two sides joined in an L).  The chair and bench child poses come from
``chair_bench_constraints.yaml`` in the 3rdHand data folder when it is present (read at run
time), else from a built-in approximate geometry.

Ground truth (:class:`GroundTruth`): for every pair of bodies (hand-part and part-part), the
frame intervals in which they are rigidly connected (directly or through other bodies), and
the direct attachments (which child joined which parent, when, with which transform).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from knowledge.demonstrations.geometry import (
    FloatArray,
    axis_angle,
    make_pose,
    pose_to_7,
    rotation_vector,
)
from knowledge.demonstrations.products import PRODUCTS, Product, Slot, load_product
from knowledge.demonstrations.recording import (
    Recording,
    assemble_recording,
    write_recording,
)
from knowledge.demonstrations.scene import (
    CLEAN,
    FINGERS,
    HANDS,
    HUMAN,
    REALISM,
    Attachment,
    Realism,
    _Scene,
)
from knowledge.demonstrations.tracker import (
    MEAN_GAP_FRAMES,
    MISSING_FRACTION,
    POSITION_NOISE_M,
    ROTATION_NOISE_RAD,
    SENSOR_SKEW_S,
    _corrupt,
    _missing,
    _skew,
    _tracker_reset,
)
from knowledge.demonstrations.truth import GroundTruth, _truth, pair_key, truth_transforms

#: Bumped when the generated demonstrations change (invalidates cached models).
GENERATOR_VERSION = 3

__all__ = [
    "Attachment",
    "CLEAN",
    "FINGERS",
    "GroundTruth",
    "HANDS",
    "HUMAN",
    "MEAN_GAP_FRAMES",
    "MISSING_FRACTION",
    "POSITION_NOISE_M",
    "PRODUCTS",
    "Product",
    "REALISM",
    "ROTATION_NOISE_RAD",
    "Realism",
    "SENSOR_SKEW_S",
    "Slot",
    "SyntheticDemo",
    "generate",
    "load_product",
    "pair_key",
    "truth_transforms",
]


@dataclass(frozen=True)
class SyntheticDemo:
    product: Product
    times_s: FloatArray
    sensor_names: tuple[str, ...]
    rows_clean: FloatArray  # (F, S, 7) noise-free poses in the true frame
    rows: FloatArray  # (F, S, 7) as recorded (noise, reset), zeros where missing
    present: np.ndarray  # (F, S)
    truth: GroundTruth

    @property
    def n_frames(self) -> int:
        return int(self.rows.shape[0])

    def recording(self) -> Recording:
        """The demonstration as a :class:`Recording`, as :func:`read_recording` would return it."""
        kinds = tuple("digit" if n.startswith("/human/") else "object" for n in self.sensor_names)
        rows = np.where(self.present[:, :, None], self.rows, 0.0)
        return assemble_recording(
            f"<synthetic {self.product.name}>", self.times_s, self.sensor_names,
            tuple(range(len(self.sensor_names))), kinds, rows, len(self.sensor_names),
        )

    def write(self, directory: str | Path) -> Path:
        """Write the recording in the 3rdHand format (poses.dat, .times, meta.kvg)."""
        return write_recording(directory, self.times_s, self.sensor_names, self.rows, self.present)


# ----------------------------------------------------------------------------- the script


def _sample_times(rng: np.random.Generator, duration_s: float) -> FloatArray:
    """Irregular sample times [s]: mostly 10 ms steps, now and then a longer one (~95 Hz)."""
    n = int(duration_s / 0.0105) + 10
    steps = np.full(n, 0.010) + rng.normal(0, 4e-4, n)
    late = rng.random(n) < 0.04
    steps[late] += rng.uniform(0.005, 0.045, late.sum())
    steps = np.clip(steps, 0.001, None)
    return np.concatenate([[0.0], np.cumsum(steps)[:-1]])


def generate(
    product: str | Product,
    rng: np.random.Generator,
    *,
    constraints_path: str | Path | None = None,
    missing_fraction: float = MISSING_FRACTION,
    position_noise_m: float = POSITION_NOISE_M,
    rotation_noise_rad: float = ROTATION_NOISE_RAD,
    reset: bool = True,
    realism: str | Realism = "human",
) -> SyntheticDemo:
    """One synthetic demonstration of ``product`` (a name of :data:`PRODUCTS`).

    ``realism``: ``"human"`` (default, :data:`HUMAN`), ``"clean"`` (:data:`CLEAN`) or a
    :class:`Realism`.  All randomness comes from ``rng``; the same seed gives the same
    demonstration.
    """
    spec = product if isinstance(product, Product) else load_product(product, constraints_path)
    how = realism if isinstance(realism, Realism) else REALISM[realism]
    times = _sample_times(rng, 240.0)
    reset_s = rng.uniform(1.7, 2.5) if reset else 0.0
    start = int(np.searchsorted(times, reset_s))
    scene = _Scene(spec, rng, times, 0)
    scene.realism = how
    scene.wait(reset_s + rng.uniform(0.4, 0.8))
    scene.keep_still(rng.uniform(0.5, 3.0))
    if spec.name == "toolbox":
        _script_toolbox(scene, spec)
    else:
        _script_furniture(scene, spec)
    scene.wait(rng.uniform(0.8, 1.2))
    n = scene.k
    times = times[:n]
    sensors = [f"{h}/{f}" for h in ("/human/rh", "/human/lh") for f in FINGERS] + list(spec.parts)
    T_all = np.empty((n, len(sensors), 4, 4))
    for f in range(n):
        for i, h in enumerate(("/human/rh", "/human/lh")):
            T_all[f, 3 * i : 3 * i + 3] = scene.log_fingers[f][h]
        for j, part in enumerate(spec.parts):
            T_all[f, 6 + j] = scene.log_T[f][part]
    clean = pose_to_7(T_all)
    rows = _corrupt(_skew(clean, times, rng), rng, position_noise_m, rotation_noise_rad)
    groups = [0, 0, 0, 1, 1, 1] + [2] * len(spec.parts)
    present = _missing(rng, n, groups, missing_fraction)
    if start:
        rows = _tracker_reset(rows, rng, times, start)
    truth = _truth(scene, spec, n, start)
    return SyntheticDemo(spec, times, tuple(sensors), clean, rows, present, truth)


def _script_furniture(scene: _Scene, spec: Product) -> None:
    rng = scene.rng
    lh, rh = "/human/lh", "/human/rh"
    scene.grasp(lh, spec.root)
    hold = make_pose(np.array([-0.05, 0.0, 0.25]) + rng.uniform(-0.04, 0.04, 3),
                     axis_angle(rng.normal(size=3), rng.uniform(0.1, 0.4)) @ axis_angle([1, 0, 0], np.pi / 2))
    scene.carry(lh, spec.root, hold, rng.uniform(1.0, 1.4))
    children = list(spec.parts[1:])
    legs = [c for c in children if "/leg" in c]
    others = [c for c in children if "/leg" not in c]
    rng.shuffle(legs)
    leg_slots = [s for s in spec.slots if s.child_type == "leg"]
    rng.shuffle(leg_slots)  # type: ignore[arg-type]
    plan = list(zip(legs, leg_slots, strict=True))
    for c in others:  # the back last, or (now and then) before the last legs
        kind = spec.part_types[spec.parts.index(c)]
        slot_c = next(s for s in spec.slots if s.child_type == kind)
        at = len(plan) if rng.random() >= scene.realism.out_of_order_rate else int(rng.integers(1, max(len(plan), 2)))
        plan.insert(at, (c, slot_c))
    if len(plan) > 1 and rng.random() < scene.realism.forget_rate:
        del plan[int(rng.integers(0, len(plan)))]  # a forgotten part stays on the table
    for i, (child, slot) in enumerate(plan):
        if rng.random() < scene.realism.rest_beside_rate:
            scene.rest_beside(rh, child)
        scene.grasp(rh, child)
        scene.lift(rh, 0.12)
        _fit(scene, rh, child, spec.root, slot)
        scene.release(rh)
        if rng.random() < 0.35:
            scene.keep_still(rng.uniform(1.5, 6.0))
        if i < len(plan) - 1 and rng.random() < 0.7:  # turn the assembly to present the next slot
            turn = scene.base[lh] @ make_pose(rng.uniform(-0.03, 0.03, 3),
                                              axis_angle(rng.normal(size=3), rng.uniform(0.3, 0.8)))
            scene.move({lh: turn}, rng.uniform(1.0, 1.6))
    # put the finished assembly down and let go
    down = scene.base[lh].copy()
    down[:3, 3] += [rng.uniform(-0.1, 0.1), 0.1, -0.1]
    scene.move({lh: down}, rng.uniform(1.0, 1.5))
    scene.release(lh)
    scene.keep_still(rng.uniform(1.0, 4.0))


def _fit(scene: _Scene, hand: str, child: str, parent: str, slot: Slot) -> None:
    """Carry ``child`` to its slot on ``parent``: approach, slow insertion, join."""
    rng = scene.rng
    how = scene.realism
    error = make_pose(rng.normal(0, how.placement_position_m, 3),
                      rotation_vector(np.radians(rng.normal(0, how.placement_rotation_deg, 3))))
    spin = axis_angle([0, 1, 0], math.radians(rng.normal(0, 4.0))) if slot.child_type == "leg" else np.eye(3)
    T_parent_child = slot.T_root_child @ make_pose(np.zeros(3), spin) @ error
    approach = T_parent_child.copy()
    approach[:3, 3] += 0.06 * T_parent_child[:3, 1]
    scene.carry(hand, child, scene.pose[parent] @ approach, rng.uniform(1.2, 1.8))
    if rng.random() < how.pause_holding_rate:
        scene.keep_still(rng.uniform(0.5, 2.5))  # looks before inserting, holding the part
    scene.carry(hand, child, scene.pose[parent] @ T_parent_child, rng.uniform(0.5, 0.9))
    scene.join(child, parent, slot.slot)


def _script_toolbox(scene: _Scene, spec: Product) -> None:
    rng = scene.rng
    lh, rh = "/human/lh", "/human/rh"
    left, front = spec.parts
    slot = spec.slots[0]
    scene.grasp(lh, left)
    scene.grasp(rh, front)
    scene.lift(lh, 0.1)
    scene.lift(rh, 0.1)
    hold = make_pose(np.array([-0.1, 0.0, 0.2]) + rng.uniform(-0.04, 0.04, 3),
                     axis_angle(rng.normal(size=3), rng.uniform(0.1, 0.4)))
    scene.carry(lh, left, hold, rng.uniform(1.0, 1.4))
    _fit(scene, rh, front, left, slot)
    scene.keep_still(rng.uniform(3.0, 10.0))
    for _ in range(int(rng.integers(2, 4))):  # hold, release, re-grasp the joined corner
        turn = scene.base[lh] @ make_pose(rng.uniform(-0.05, 0.05, 3), axis_angle(rng.normal(size=3), rng.uniform(0.3, 0.8)))
        scene.move({lh: turn}, rng.uniform(1.0, 1.6))
        scene.release(rh)
        turn = scene.base[lh] @ make_pose(rng.uniform(-0.05, 0.05, 3), axis_angle(rng.normal(size=3), rng.uniform(0.3, 0.8)))
        scene.move({lh: turn}, rng.uniform(1.0, 1.6))
        scene.grasp(rh, front)
    scene.release(rh)
    down = scene.base[lh].copy()
    down[:3, 3] += [0.0, 0.1, -0.12]
    scene.move({lh: down}, rng.uniform(1.0, 1.5))
    scene.release(lh)
    scene.keep_still(rng.uniform(1.0, 4.0))
