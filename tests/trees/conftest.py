from __future__ import annotations

import os
import subprocess
import sys
from collections.abc import Callable
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]


def _cobot() -> list[str]:
    script = Path(sys.executable).parent / "cobot"
    return [str(script)] if script.exists() else [sys.executable, "-m", "trees.cli"]


@pytest.fixture
def cobot() -> Callable[..., subprocess.CompletedProcess[str]]:
    """Run the real command line; returns the completed process (text output)."""

    def run(*args: str, cwd: Path | None = None, stdin: str | None = None,
            timeout: float = 600) -> subprocess.CompletedProcess[str]:
        env = {**os.environ, "MPLBACKEND": "Agg"}
        return subprocess.run([*_cobot(), *args], capture_output=True, text=True, cwd=cwd or ROOT,
                              input=stdin, timeout=timeout, env=env)

    return run
