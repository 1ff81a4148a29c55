"""Learning from demonstrations, part 1: recordings, synthetic demonstrations, rigid-constraint
detection and constraint symbols (see ``docs/demonstrations.md``).

This package uses numpy, python-crfsuite and scikit-learn; it knows nothing of pybullet or
py_trees.
"""

from knowledge.demonstrations.detection import (
    ConstraintModel,
    PairConstraint,
    RelativeTransform,
    default_model,
    detect,
    load_model,
    train,
)
from knowledge.demonstrations.recording import (
    Bodies,
    Recording,
    body_poses,
    read_recording,
    write_recording,
)
from knowledge.demonstrations.symbols import (
    ConstraintInstance,
    Symbol,
    cluster,
    direct_constraints,
    read_symbols,
    write_symbols,
)
from knowledge.demonstrations.synthetic import GroundTruth, SyntheticDemo, generate, load_product

__all__ = [
    "Bodies",
    "ConstraintInstance",
    "ConstraintModel",
    "GroundTruth",
    "PairConstraint",
    "Recording",
    "RelativeTransform",
    "Symbol",
    "SyntheticDemo",
    "body_poses",
    "cluster",
    "default_model",
    "detect",
    "direct_constraints",
    "generate",
    "load_model",
    "load_product",
    "read_recording",
    "read_symbols",
    "train",
    "write_recording",
    "write_symbols",
]
