"""The physical layer: skills as guarded py_trees behaviours, motion (kinematics, trajectory
timing, limit verification, safety) and the simulated cell (pybullet UR10, gripper, parts,
simulated human, perception).

Imports flow one way: ``knowledge`` <- ``skills`` <- ``trees``.
"""
