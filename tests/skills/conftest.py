"""Shared fixtures of the skills tests: one pinocchio model per session (cheap to share)."""

from __future__ import annotations

import pytest

from skills.cell import GRIPPER
from skills.motion import Kinematics, Limits


@pytest.fixture(scope="session")
def kin() -> Kinematics:
    return Kinematics(tcp_offset_m=GRIPPER.tcp_offset)


@pytest.fixture(scope="session")
def limits(kin: Kinematics) -> Limits:
    return kin.limits()
