"""The ``berkeley`` command.

    berkeley reproduce [--actions N] [--seed S] [--out DIR] [--jobs J] [--no-cache]
    berkeley exercises [--solutions DIR]

``reproduce`` runs the paper end to end (see :mod:`berkeley.reproduce`); ``exercises``
regenerates the student notebooks (and the solutions, for instructors) from their
sources (see :mod:`berkeley.grading.generate`).
"""

from __future__ import annotations

import argparse
from collections.abc import Sequence
from pathlib import Path


def _positive_int(text: str) -> int:
    value = int(text)
    if value < 1:
        raise argparse.ArgumentTypeError(f"expected an integer >= 1, got {text}")
    return value


def _parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="berkeley", description="Touch teaches vision.")
    commands = parser.add_subparsers(dest="command", required=True)

    rep = commands.add_parser("reproduce", help="reproduce the paper: tables, figures, behaviour")
    rep.add_argument("--actions", type=_positive_int, default=None, help="random actions (58223)")
    rep.add_argument("--seed", type=int, default=0, help="the seed of every random draw (0)")
    rep.add_argument("--out", type=Path, default=Path("results"), help="output folder (results)")
    rep.add_argument("--jobs", type=_positive_int, default=None, help="worker processes (cores)")
    rep.add_argument("--no-cache", action="store_true", help="recompute the dataset")
    rep.add_argument("--quiet", action="store_true", help="no progress bars")

    ex = commands.add_parser("exercises", help="regenerate student (and solution) notebooks")
    ex.add_argument("--solutions", type=Path, default=None, help="also write solutions here")
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of the console script."""
    args = _parser().parse_args(argv)
    if args.command == "reproduce":
        import matplotlib

        matplotlib.use("Agg")  # figures go to files; no window, whatever the display
        from berkeley.reproduce import PAPER_ACTIONS, reproduce

        reproduce(
            actions=args.actions or PAPER_ACTIONS,
            seed=args.seed,
            out=args.out,
            n_jobs=args.jobs,
            use_cache=not args.no_cache,
            progress=not args.quiet,
        )
    elif args.command == "exercises":
        from berkeley.grading.generate import main as generate

        return generate([] if args.solutions is None else ["--solutions", str(args.solutions)])
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
