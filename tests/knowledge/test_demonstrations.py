"""The recording reader (real and malformed files) and the synthetic generator."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from knowledge.demonstrations import data, generate, read_recording
from knowledge.demonstrations.recording import body_poses
from knowledge.errors import DemonstrationError

REAL = data.toolbox_recording()
needs_real = pytest.mark.skipif(
    REAL is None, reason=f"3rdHand data not found in {data.data_dir()} (set ${data.ENV_VAR})"
)


@needs_real
def test_real_recording_frames_sensors_gaps_and_reset():
    assert REAL is not None
    rec = read_recording(REAL)
    assert rec.n_frames == 6375
    assert rec.rows_per_frame == 12
    assert len(rec.sensor_names) == 11
    assert "/toolbox/side_left" in rec.sensor_names and "/human/th/middle" in rec.sensor_names
    assert rec.sensor_rows[rec.sensor_names.index("/human/th/thumb")] == 9
    assert 0.19 < rec.missing_fraction < 0.22
    gaps = rec.gaps("/toolbox/side_left")
    lengths = np.array([b - a + 1 for a, b in gaps])
    assert np.mean(lengths == 1) > 0.6  # mostly single-frame gaps
    reset_s = rec.times_s[rec.reset_frame] - rec.times_s[0]
    assert 1.7 <= reset_s <= 2.5
    assert not rec.valid[: rec.reset_frame].any()
    bodies = body_poses(rec)
    assert bodies.names == ("/human/lh", "/human/rh", "/human/th", "/toolbox/side_left", "/toolbox/side_front")


def _write(folder: Path, poses: str, times: str | None = None, meta: str | None = None) -> Path:
    folder.mkdir(parents=True, exist_ok=True)
    (folder / "poses.dat").write_text(poses)
    n = poses.count("[")
    (folder / "poses.dat.times").write_text(times if times is not None else "".join(f"{i + 1} {i * 0.01:.3f}\n" for i in range(n)))
    (folder / "meta.kvg").write_text(meta if meta is not None else
                                     "agents {\n}\nobjects {\n  /box/a = { type = a, rn = 0 }\n  /box/b = { type = b, rn = 1 }\n}\n")
    return folder


GOOD_ROW = "0.1 0.2 0.3 1 0 0 0"


def _error(folder: Path) -> str:
    with pytest.raises(DemonstrationError) as info:
        read_recording(folder)
    return str(info.value)


def test_good_small_recording(tmp_path):
    rec = read_recording(_write(tmp_path, f"[ {GOOD_ROW}\n  0 0 0 0 0 0 0 ]\n[ {GOOD_ROW}\n  {GOOD_ROW} ]\n"))
    assert rec.n_frames == 2 and rec.present.tolist() == [[True, False], [True, True]]
    assert rec.reset_frame == 0


def test_wrong_column_count(tmp_path):
    folder = _write(tmp_path, f"[ {GOOD_ROW}\n  0.1 0.2 0.3 1 0 0 ]\n")
    assert _error(folder) == f"{folder / 'poses.dat'}:2:3: DEM003: expected 7 numbers 'x y z qw qx qy qz', got 6"


def test_not_a_number(tmp_path):
    folder = _write(tmp_path, f"[ {GOOD_ROW}\n  0.1 abc 0.3 1 0 0 0 ]\n")
    assert _error(folder) == f"{folder / 'poses.dat'}:2:7: DEM005: expected a number, got 'abc'"


def test_unclosed_frame(tmp_path):
    folder = _write(tmp_path, f"[ {GOOD_ROW}\n  {GOOD_ROW}\n[ {GOOD_ROW} ]\n")
    assert _error(folder) == (f"{folder / 'poses.dat'}:3:1: DEM002: '[' opens a new frame before the frame "
                              "opened on line 1 was closed with ']'")


def test_row_count_changes(tmp_path):
    folder = _write(tmp_path, f"[ {GOOD_ROW}\n  {GOOD_ROW} ]\n[ {GOOD_ROW} ]\n")
    assert _error(folder) == f"{folder / 'poses.dat'}:3:1: DEM004: frame 1 has 1 rows, expected 2 as in frame 0"


def test_bad_quaternion(tmp_path):
    folder = _write(tmp_path, f"[ {GOOD_ROW}\n  0.1 0.2 0.3 2 0 0 0 ]\n")
    assert "DEM006: quaternion 'qw qx qy qz' has norm 2" in _error(folder)


def test_times_count_and_order(tmp_path):
    poses = f"[ {GOOD_ROW}\n  {GOOD_ROW} ]\n[ {GOOD_ROW}\n  {GOOD_ROW} ]\n"
    folder = _write(tmp_path / "a", poses, times="1 0.5\n")
    assert _error(folder) == f"{folder / 'poses.dat.times'}:1:1: DEM011: 1 timestamps for 2 frames of poses.dat"
    folder = _write(tmp_path / "b", poses, times="1 0.5\n2 0.4\n")
    assert _error(folder) == (f"{folder / 'poses.dat.times'}:2:3: DEM012: timestamp 0.4 s does not increase "
                              "(previous 0.5 s)")
    folder = _write(tmp_path / "c", poses, times="1 0.5\n2\n")
    assert "poses.dat.times:2:1: DEM010" in _error(folder)


def test_meta_errors(tmp_path):
    poses = f"[ {GOOD_ROW}\n  {GOOD_ROW} ]\n"
    folder = _write(tmp_path / "a", poses, meta="objects {\n  /box/a = { type = a, rn = 0 }\n  /box/b = { type = b, rn = 0 }\n}\n")
    assert _error(folder) == f"{folder / 'meta.kvg'}:3:3: DEM021: /box/b: sensor '/box/b' has rn = 0, already used by '/box/a'"
    folder = _write(tmp_path / "b", poses, meta="objects {\n  /box/a = { type = a, rn = 5 }\n}\n")
    assert "meta.kvg:2:1: DEM021: /box/a: sensor '/box/a' has rn = 5, but poses.dat has 2 rows" in _error(folder)
    folder = _write(tmp_path / "c", poses, meta="objects {\n  what is this\n}\n")
    assert "meta.kvg:2:1: DEM020" in _error(folder)


def test_missing_files(tmp_path):
    assert _error(tmp_path).count("DEM001") == 3
    assert f"{tmp_path / 'poses.dat'}:1:1: DEM001: missing file 'poses.dat'" in _error(tmp_path)


@pytest.mark.parametrize("product", ["chair", "bench", "toolbox"])
def test_generator_is_seeded_and_recorded_like_the_real_system(product):
    a = generate(product, np.random.default_rng(3))
    b = generate(product, np.random.default_rng(3))
    assert np.array_equal(a.rows, b.rows)
    rec = a.recording()
    step = np.median(np.diff(rec.times_s))
    assert 0.009 < step < 0.011 and 90 < (rec.n_frames - 1) / (rec.times_s[-1] - rec.times_s[0]) < 100
    assert 0.15 < rec.missing_fraction < 0.25
    # the tracker reset is found from the data, within a few frames of the truth
    assert abs(rec.reset_frame - a.truth.reset_frame) <= 15
    expected = {"chair": 5, "bench": 4, "toolbox": 1}[product]
    assert len(a.truth.attachments) == expected
    # every part ends up rigidly joined to the root
    root = a.product.root
    for part in a.product.parts[1:]:
        from knowledge.demonstrations.synthetic import pair_key

        spans = a.truth.intervals[pair_key(part, root)]
        assert spans and spans[-1][1] == a.n_frames - 1


def test_synthetic_recording_roundtrips_through_the_real_format(tmp_path):
    demo = generate("toolbox", np.random.default_rng(4))
    rec = read_recording(demo.write(tmp_path / "rec"))
    assert rec.n_frames == demo.n_frames
    assert np.array_equal(rec.present, demo.present)
    assert np.allclose(rec.poses[rec.present][:, :3], demo.rows[demo.present][:, :3], atol=1e-5)


def test_demonstrations_are_human_by_default_and_clean_on_request():
    from knowledge.demonstrations.geometry import rotation_angle

    def placement(demo):
        slots = {s.slot: s.T_root_child for s in demo.product.slots}
        out = []
        for a in demo.truth.attachments:
            T = np.linalg.inv(slots[a.slot]) @ a.T_parent_child
            if a.child.endswith("back"):
                out.append((np.linalg.norm(T[:3, 3]), np.degrees(rotation_angle(T[:3, :3]))))
            else:  # a leg turns freely about its own (y) axis: compare the axis and the position
                out.append((np.linalg.norm(T[:3, 3]), np.degrees(np.arccos(np.clip(T[1, 1], -1, 1)))))
        return np.array(out)

    rng = np.random.default_rng(8)
    human = [generate("chair", rng) for _ in range(8)]
    errors = np.concatenate([placement(d) for d in human])
    assert 0.010 <= np.mean(errors[:, 0]) <= 0.020, np.mean(errors[:, 0])  # a person's placement
    assert 3.0 <= np.mean(errors[:, 1]) <= 12.0, np.mean(errors[:, 1])
    orders = [[a.child.rsplit("/", 1)[1].rstrip("0123456789") for a in d.truth.attachments] for d in human]
    assert any(o[-1] != "back" and "back" in o for o in orders)  # the back before the last legs
    import dataclasses

    from knowledge.demonstrations.synthetic import HUMAN

    forgetful = generate("chair", np.random.default_rng(8), realism=dataclasses.replace(HUMAN, forget_rate=1.0))
    assert len(forgetful.truth.attachments) == 4  # a forgotten part (at HUMAN.forget_rate by default)
    clean = placement(generate("chair", np.random.default_rng(8), realism="clean"))
    assert np.max(clean[:, 0]) < 0.006 and len(clean) == 5
