"""The ``berkeley`` command.

    berkeley reproduce [--actions N] [--seed S] [--scenario NAME] [--out DIR] [--jobs J]
                       [--no-cache]
    berkeley exercises [--source DIR] [--student DIR] [--solutions DIR] [--check]
    berkeley grade SUBMISSION... [--out grades.csv] [--feedback DIR]
                   [--gradescope results.json] [--canvas FILE] [--jobs N] [--timeout S]
                   [--sandbox auto|bwrap|process]
    berkeley book [--book DIR] [--serve [--port P]] [--zip [PATH]] [--no-build]
    berkeley gradescope --zip PATH [--source DIR]
    berkeley info
    berkeley --version

``reproduce`` runs the paper end to end (see :mod:`berkeley.reproduce`); ``exercises``
regenerates the student notebooks (and the solutions, for instructors) from their
sources (see :mod:`berkeley.grading.generate`); ``grade`` grades a class's notebooks
(see :mod:`berkeley.grading.classroom`); ``gradescope`` writes Gradescope's autograder
zip (:mod:`berkeley.grading.classroom.gradescope`); ``book`` builds the static book, serves it
or writes it as one archive that opens from disk (see :mod:`berkeley.book`); ``info``
says which version, dependencies and compiled kernels this install has and whether the
grader's sandbox runs here (see :mod:`berkeley._build_info`). ``python -m berkeley`` is
the same command.
"""

from __future__ import annotations

import argparse
from collections.abc import Callable, Sequence
from pathlib import Path


def _positive_int(text: str) -> int:
    value = int(text)
    if value < 1:
        raise argparse.ArgumentTypeError(f"expected an integer >= 1, got {text}")
    return value


def _int_at_least(minimum: int, what: str = "") -> Callable[[str], int]:
    """An argparse type: an integer >= ``minimum``; else exit 2 saying what is allowed."""

    def parse(text: str) -> int:
        try:
            value = int(text)
        except ValueError:
            value = None
        if value is None or value < minimum:
            raise argparse.ArgumentTypeError(f"expected an integer >= {minimum}{what}, got {text}")
        return value

    return parse


def _actions(text: str) -> int:
    """``--actions``: at least reproduce's minimum (imported only when the option is given)."""
    from berkeley.paper import RANDOM_ACTIONS
    from berkeley.reproduce import MIN_ACTIONS

    return _int_at_least(MIN_ACTIONS, f" (the paper's run: {RANDOM_ACTIONS})")(text)


def _scenario(text: str) -> str:
    """``--scenario``: the name of a stored scenario (:mod:`berkeley.scenario`)."""
    from berkeley.scenario import stored

    names = sorted(stored())
    if text not in names:
        raise argparse.ArgumentTypeError(f"must be one of {', '.join(names)}, got {text!r}")
    return text


def _parser() -> argparse.ArgumentParser:
    from berkeley import __version__

    parser = argparse.ArgumentParser(prog="berkeley", description="Touch teaches vision.")
    parser.add_argument("--version", action="version", version=f"berkeley {__version__}")
    commands = parser.add_subparsers(dest="command", required=True)

    rep = commands.add_parser("reproduce", help="reproduce the paper: tables, figures, behaviour")
    rep.add_argument("--actions", type=_actions, default=None, help="random actions (58223)")
    rep.add_argument(
        "--seed", type=_int_at_least(0), default=0, help="the seed of every random draw (0)"
    )
    rep.add_argument("--scenario", type=_scenario, default=None,
                     help="a stored world and its rules (default: the library's)")  # fmt: skip
    rep.add_argument("--out", type=Path, default=Path("results"), help="output folder (results)")
    rep.add_argument("--jobs", type=_positive_int, default=None, help="worker processes (cores)")
    rep.add_argument("--no-cache", action="store_true", help="recompute the dataset")
    rep.add_argument("--quiet", action="store_true", help="no progress bars")

    ex = commands.add_parser("exercises", help="write the student (and solution) notebooks")
    ex.add_argument("--source", type=Path, default=Path("exercises/source"), metavar="DIR",
                    help="the sources NN_name.ipynb (exercises/source)")  # fmt: skip
    ex.add_argument("--student", type=Path, default=Path("exercises"), metavar="DIR",
                    help="the student versions go here (exercises)")  # fmt: skip
    ex.add_argument("--solutions", type=Path, default=None, metavar="DIR",
                    help="also write the solution versions here (none unless given)")  # fmt: skip
    ex.add_argument("--check", action="store_true",
                    help="write nothing; exit 1 if a student version is out of date")  # fmt: skip

    gr = commands.add_parser("grade", help="grade a class: one folder of notebooks per student")
    gr.add_argument("submissions", nargs="+", type=Path, metavar="SUBMISSION",
                    help="a student's folder, named after the student")  # fmt: skip
    gr.add_argument("--out", type=Path, default=Path("grades.csv"), help="the CSV (grades.csv)")
    gr.add_argument("--feedback", type=Path, default=Path("feedback"),
                    help="a feedback page per student goes here (feedback/)")  # fmt: skip
    gr.add_argument("--gradescope", type=Path, default=None, metavar="RESULTS_JSON",
                    help="also write Gradescope's results.json (one SUBMISSION)")  # fmt: skip
    gr.add_argument("--canvas", type=Path, default=None, metavar="CSV",
                    help="also write the grades as a Canvas gradebook import")  # fmt: skip
    gr.add_argument("--jobs", type=_positive_int, default=None, help="worker processes (cores)")
    gr.add_argument("--timeout", type=_positive_float, default=60.0,
                    help="seconds a notebook's own code may run (60)")  # fmt: skip
    gr.add_argument("--sandbox", choices=("auto", "bwrap", "process"), default="auto",
                    help="bubblewrap per student (bwrap), child processes only (process), "
                    "or bwrap where it runs (auto)")  # fmt: skip
    gs = commands.add_parser("gradescope", help="write Gradescope's autograder zip")
    gs.add_argument("--zip", type=Path, required=True, metavar="PATH", help="the zip to write")
    gs.add_argument("--source", type=Path, default=Path("."),
                    help="the project's checkout (the current folder)")  # fmt: skip
    _book_parser(commands)
    commands.add_parser(
        "info", help="versions, compiled kernels, and whether the grading sandbox runs here"
    )
    return parser


def _exercises(args: argparse.Namespace) -> int:
    """``berkeley exercises``: write the versions, or (``--check``) compare them."""
    import sys

    from berkeley.grading import generate

    try:
        generate.sources(args.source)
    except ValueError:
        print(
            f"berkeley exercises: --source {args.source} holds no exercise sources "
            "NN_name.ipynb (the default is relative to the working folder): run from the "
            "course's repository, or give --source DIR, its exercises/source",
            file=sys.stderr,
        )
        return 2
    try:
        if args.check:
            names = generate.stale(args.source, args.student)
            for name in names:
                print(f"out of date: {args.student / name}", file=sys.stderr)
            return 1 if names else 0
        written = generate.generate(args.source, args.student, args.solutions)
    except (ValueError, OSError) as exc:
        print(f"berkeley exercises: {exc}", file=sys.stderr)
        return 2
    for path in written:
        print(f"wrote {path}")
    return 0


def _book_parser(commands: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    bk = commands.add_parser("book", help="build the static book; serve it or zip it")
    bk.add_argument("--book", type=Path, default=Path("book"), metavar="DIR",
                    help="the book's folder, with its _config.yml (book)")  # fmt: skip
    bk.add_argument("--serve", action="store_true", help="then serve it on localhost")
    bk.add_argument("--port", type=_int_at_least(0), default=8000,
                    help="the port --serve listens on (8000; 0: a free one)")  # fmt: skip
    bk.add_argument("--zip", nargs="?", type=Path, const=True, default=None, metavar="PATH",
                    help="then write the site as one archive that opens from disk "
                    "(DIR/_build/berkeley-book.zip)")  # fmt: skip
    bk.add_argument("--no-build", action="store_true",
                    help="serve or zip the last build as it is")  # fmt: skip


def _book(args: argparse.Namespace) -> int:
    """``berkeley book``: build (unless --no-build), then zip and/or serve."""
    import sys

    from berkeley import book

    try:
        html = book.html_of(args.book)
        if not args.no_build:
            code = book.build(args.book)
            if code != 0:
                return code
        if args.zip is not None:
            out = book.zip_site(html, out=None if args.zip is True else args.zip)
            print(f"wrote {out}: unpack it and open berkeley-book/index.html")
        if args.serve:
            book.serve(html, port=args.port)
    except book.BookError as exc:
        print(f"berkeley book: {exc}", file=sys.stderr)
        return 2
    return 0


def _positive_float(text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        value = float("nan")
    if not 0 < value < float("inf"):
        raise argparse.ArgumentTypeError(f"expected a number of seconds > 0, got {text}")
    return value


def _grade(args: argparse.Namespace) -> int:
    """``berkeley grade``: grade, then write the CSV, the feedback pages, Gradescope's file."""
    import os
    import sys
    import time

    from berkeley.grading import classroom

    if args.gradescope is not None and len(args.submissions) != 1:
        print("berkeley grade: --gradescope takes one SUBMISSION", file=sys.stderr)
        return 2
    try:
        _, how = classroom.sandbox_choice(args.sandbox)
    except ValueError as exc:
        print(f"berkeley grade: {exc}", file=sys.stderr)
        return 2
    print(how)
    start = time.perf_counter()
    rows = classroom.RowLog(args.out)  # each row as soon as it is known

    def progress(grade: classroom.Grade) -> None:
        rows(grade)
        print(f"{grade.student}: {grade.exercise} {grade.status}", file=sys.stderr)

    try:
        grades = classroom.grade_class(
            args.submissions,
            jobs=args.jobs or os.cpu_count() or 1,
            notebook_timeout=args.timeout,
            progress=progress,
            sandbox=args.sandbox,
        )
    except ValueError as exc:
        rows.finish()
        print(f"berkeley grade: {exc}", file=sys.stderr)
        return 2
    seconds = time.perf_counter() - start
    print(f"wrote {classroom.write_csv(grades, args.out)}")
    rows.finish()
    pages = classroom.write_feedback(grades, args.feedback)
    print(f"wrote {len(pages)} feedback pages into {args.feedback}")
    if args.gradescope is not None:
        print(f"wrote {classroom.write_gradescope(grades, args.gradescope, seconds)}")
    if args.canvas is not None:
        from berkeley.grading.classroom.canvas import write_canvas

        print(f"wrote {write_canvas(grades, args.canvas)}")
    print(classroom.summary_line(grades, seconds))
    return 0


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of the console script."""
    args = _parser().parse_args(argv)
    if args.command == "reproduce":
        import matplotlib

        matplotlib.use("Agg")  # figures go to files; no window, whatever the display
        from berkeley.paper import RANDOM_ACTIONS
        from berkeley.reproduce import reproduce
        from berkeley.scenario import DEFAULT

        reproduce(
            actions=args.actions or RANDOM_ACTIONS,
            seed=args.seed,
            scenario=args.scenario or DEFAULT,
            out=args.out,
            n_jobs=args.jobs,
            use_cache=not args.no_cache,
            progress=not args.quiet,
        )
    elif args.command == "exercises":
        return _exercises(args)
    elif args.command == "grade":
        return _grade(args)
    elif args.command == "book":
        return _book(args)
    elif args.command == "gradescope":
        return _gradescope(args)
    elif args.command == "info":
        from berkeley._build_info import info_lines

        print(*info_lines(), sep="\n")
    return 0


def _gradescope(args: argparse.Namespace) -> int:
    """``berkeley gradescope --zip PATH``: see :mod:`berkeley.grading.classroom.gradescope`."""
    import sys

    from berkeley.grading.classroom.gradescope import write_zip

    try:
        print(f"wrote {write_zip(args.source, args.zip)}")
    except ValueError as exc:
        print(f"berkeley gradescope: {exc}", file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
