"""Exact capsule distances and enclosing capsules (:mod:`skills.safety.capsules`), and the
robot's capsules (:mod:`skills.simworld.robot_capsules`): they enclose every link's collision
geometry, so a distance to them never exceeds pybullet's distance to the robot."""

from __future__ import annotations

import tempfile
from pathlib import Path

import numpy as np
import pybullet
import pytest

from skills.cell.gripper import write_robot_urdf
from skills.safety.capsules import (
    box_corners,
    capsule_distances,
    enclosing_capsule,
    segment_closest,
)
from skills.simworld.robot_capsules import fit_link_capsules


def _brute(p1, q1, p2, q2, n=801):
    s = np.linspace(0.0, 1.0, n)
    a = p1 + s[:, None] * (q1 - p1)
    b = p2 + s[:, None] * (q2 - p2)
    return float(np.linalg.norm(a[:, None, :] - b[None, :, :], axis=-1).min())


def test_segment_distances_match_hand_cases_and_a_dense_search():
    cases = [  # (p1, q1, p2, q2, distance by hand)
        ((0, 0, 0), (1, 0, 0), (0, 1, 0), (1, 1, 0), 1.0),        # parallel
        ((0, 0, 0), (1, 0, 0), (0.5, -1, 2), (0.5, 1, 2), 2.0),   # crossing, above
        ((0, 0, 0), (1, 0, 0), (3, 0, 0), (4, 0, 0), 2.0),        # collinear, apart
        ((0, 0, 0), (0, 0, 0), (0, 3, 4), (0, 3, 4), 5.0),        # two points
        ((2, 1, 0), (2, 1, 0), (0, 0, 0), (4, 0, 0), 1.0),        # point and segment
    ]
    for p1, q1, p2, q2, want in cases:
        c1, c2 = segment_closest(*(np.array(v, float) for v in (p1, q1, p2, q2)))
        assert float(np.linalg.norm(c1 - c2)) == pytest.approx(want, abs=1e-12)
    rng = np.random.default_rng(3)
    p1, q1, p2, q2 = (rng.uniform(-1, 1, (40, 3)) for _ in range(4))
    c1, c2 = segment_closest(p1, q1, p2, q2)
    got = np.linalg.norm(c1 - c2, axis=1)
    for i in range(40):
        want = _brute(p1[i], q1[i], p2[i], q2[i])
        assert want - 2e-3 <= got[i] <= want + 1e-12  # exact: never more than any sampled pair


def test_capsule_distances_give_surface_points_and_overlap():
    d, pa, pb, u = capsule_distances(np.array([[0.0, 0, 0]]), np.array([[1.0, 0, 0]]), np.array([0.1]),
                                     np.array([[0.5, 0, 0.5], [0.5, 0, 0.15]]),
                                     np.array([[0.5, 0, 0.5], [0.5, 0, 0.15]]), np.array([0.2, 0.1]))
    assert d[0] == pytest.approx([0.2, -0.05])
    assert pa[0, 0] == pytest.approx([0.5, 0, 0.1]) and pb[0, 0] == pytest.approx([0.5, 0, 0.3])
    assert u[0, 0] == pytest.approx([0, 0, -1])


def test_enclosing_capsule_contains_every_point_and_is_tight_for_a_segment():
    rng = np.random.default_rng(0)
    for pts in (rng.normal(size=(200, 3)) * [0.3, 0.05, 0.02], box_corners((0.4, 0.1, 0.05), (1, 2, 3)),
                rng.uniform(-0.1, 0.1, (50, 3))):
        a, b, r = enclosing_capsule(pts)
        c1, _ = segment_closest(np.broadcast_to(a, pts.shape), np.broadcast_to(b, pts.shape), pts, pts)
        assert float(np.linalg.norm(pts - c1, axis=1).max()) <= r + 1e-12
    a, b, r = enclosing_capsule(np.array([[0.0, 0, 0], [1.0, 0, 0]]))
    assert r < 1e-6 and float(np.linalg.norm(b - a)) == pytest.approx(1.0, abs=1e-6)


def test_robot_capsules_enclose_the_links_distance_never_overestimated():
    cid = pybullet.connect(pybullet.DIRECT)
    try:
        with tempfile.TemporaryDirectory() as tmp:
            urdf = write_robot_urdf(Path(tmp), visual=False)
            robot = pybullet.loadURDF(str(urdf), useFixedBase=True, physicsClientId=cid)

            class P:  # the explicit client, as the cell passes its own
                def __getattr__(self, name):
                    f = getattr(pybullet, name)
                    return lambda *a, **k: f(*a, physicsClientId=cid, **k)

            caps = fit_link_capsules(P(), robot)
        assert {c.name for c in caps} >= {"upper_arm_link", "forearm_link", "wrist_3_link", "gripper_palm",
                                          "finger_left", "finger_right"}
        arm = [j for j in range(pybullet.getNumJoints(robot, physicsClientId=cid))
               if pybullet.getJointInfo(robot, j, physicsClientId=cid)[2] == pybullet.JOINT_REVOLUTE]
        probe = pybullet.createMultiBody(0, pybullet.createCollisionShape(pybullet.GEOM_SPHERE, radius=0.02,
                                                                          physicsClientId=cid),
                                         -1, [0, 0, 0], physicsClientId=cid)
        rng = np.random.default_rng(1)
        tight = []
        for _ in range(30):
            for j, q in zip(arm, rng.uniform(-np.pi, np.pi, 6), strict=True):
                pybullet.resetJointState(robot, j, q, physicsClientId=cid)
            centre = rng.uniform([-1.0, -1.0, 0.0], [1.0, 1.0, 1.5])
            pybullet.resetBasePositionAndOrientation(probe, centre.tolist(), [0, 0, 0, 1], physicsClientId=cid)
            for c in caps:
                st = pybullet.getLinkState(robot, c.link, computeForwardKinematics=True, physicsClientId=cid)
                rot = np.array(pybullet.getMatrixFromQuaternion(st[5])).reshape(3, 3)
                a, b = np.asarray(st[4]) + rot @ c.a, np.asarray(st[4]) + rot @ c.b
                d = float(capsule_distances(a[None], b[None], np.array([c.radius]), centre[None], centre[None],
                                            np.array([0.02]))[0][0, 0])
                pts = pybullet.getClosestPoints(robot, probe, 5.0, linkIndexA=c.link, physicsClientId=cid)
                real = min(p[8] for p in pts)
                assert d <= real + 1e-6, (c.name, d, real)
                tight.append(real - d)
        # conservative but not useless: on average within a few centimetres of the real geometry
        assert float(np.median(tight)) < 0.05
    finally:
        pybullet.disconnect(cid)
