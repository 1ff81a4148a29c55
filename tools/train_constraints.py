#!/usr/bin/env python3
"""Train the constraint detector on synthetic demonstrations and write the model file.

    .venv/bin/python tools/train_constraints.py [--out FILE.crfsuite] [--seed N] [--iterations N]

Without ``--out`` it fills the user cache that ``cobot constraints`` uses (the default model:
fixed seed and training set, see knowledge/demonstrations/detection.py).
"""

from __future__ import annotations

import argparse
import sys
import time

from knowledge.demonstrations import detection


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--out", help="model file to write (.crfsuite; a .json is written beside it)")
    parser.add_argument("--seed", type=int, default=detection.DEFAULT_SEED)
    parser.add_argument("--iterations", type=int, default=detection.DEFAULT_MAX_ITERATIONS)
    args = parser.parse_args(argv)
    start = time.monotonic()

    def progress(message: str) -> None:
        print(f"[{time.monotonic() - start:6.1f} s] {message}", file=sys.stderr, flush=True)

    if args.out is None:
        model = detection.default_model(progress=progress)
    else:
        demos = detection.default_training_demos(args.seed)
        model = detection.train(demos, args.out, max_iterations=args.iterations,
                                training=f"seed {args.seed}, {detection.DEFAULT_TRAINING}", progress=progress)
    print(f"model: {model.crf_path}")
    print(f"threshold baseline: relative-position variance < {model.threshold_m2:.3g} m^2")
    return 0


if __name__ == "__main__":
    sys.exit(main())
