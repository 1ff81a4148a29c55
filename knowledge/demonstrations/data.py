"""Where the real 3rdHand recordings and reference geometry live.

They are read in place, never copied into the repository: from ``$COBOT_3RDHAND_DATA`` when
set, else ``../shared/data/3rdhand`` relative to the repository root.
"""

from __future__ import annotations

import os
from pathlib import Path

ENV_VAR = "COBOT_3RDHAND_DATA"
REPO_ROOT = Path(__file__).resolve().parents[2]


def data_dir() -> Path:
    """The 3rdHand data folder (it may not exist)."""
    value = os.environ.get(ENV_VAR)
    return Path(value) if value else (REPO_ROOT / ".." / "shared" / "data" / "3rdhand").resolve()


def constraints_file() -> Path | None:
    """``chair_bench_constraints.yaml`` if present, else None."""
    path = data_dir() / "chair_bench_constraints.yaml"
    return path if path.is_file() else None


def toolbox_recording() -> Path | None:
    """The real ``toolbox_coop_4`` recording folder if present, else None."""
    path = data_dir() / "toolbox_coop_4"
    return path if (path / "poses.dat").is_file() else None
