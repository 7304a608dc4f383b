"""What the isolation of a check costs, and how long a class takes to grade.

1. **One check.** For each exercise, the best of a few runs of ``grade(exercise,
   solution)`` (the learner's function in a child process) against the same work done
   in this process without isolation: the same calls on fresh copies, the same
   conversion to plain data, normalising and comparison, with the reference answers
   cached in both. The difference is the isolation's overhead. Target: <= 1 s for a
   typical check.
2. **In a kernel** (``--kernel``): the same two timings inside a real Jupyter kernel
   (nbclient), where the child is forked from the kernel process itself.
3. **A class.** 30 student folders of one notebook per exercise (10) (the solutions, with some
   students handing in the notebooks as given out, wrong, crashing or endless
   functions, or a notebook that ends its own process), graded by
   :func:`berkeley.grading.classroom.grade_class` with ``--jobs`` workers (2), each
   student in a bubblewrap sandbox (``--sandbox bwrap``, the default; ``process``:
   child processes only). Target: <= 120 s on 2 cores with the sandbox on. With
   ``--reference`` the class is graded again with child processes only, in the same
   run, and the sandbox's cost is printed as the ratio of the two.

The machine's load average is printed beside the figures: the cores may be shared.

Run: ``python benchmarks/bench_grade.py [--kernel] [--jobs N] [--students N]
[--sandbox bwrap|process] [--reference]``.
"""

from __future__ import annotations

import argparse
import os
import statistics
import sys
import tempfile
import time
from pathlib import Path

import matplotlib

matplotlib.use("Agg")

import nbformat  # noqa: E402

from berkeley.grading import EXERCISES, grade  # noqa: E402
from berkeley.grading.classroom import grade_class, notebook_name, summary_line  # noqa: E402
from berkeley.grading.generate import generate, solution_functions  # noqa: E402
from berkeley.grading.registry.spec import Outcome, fresh  # noqa: E402
from berkeley.grading.runner import settle  # noqa: E402
from berkeley.grading.sandbox.plain import to_plain  # noqa: E402

REPEATS = 5
# the checkout's exercises, found from this script (the package never looks for them)
STUDENT_DIR = Path(__file__).resolve().parents[1] / "exercises"
SOURCE_DIR = STUDENT_DIR / "source"


def direct(exercise, func) -> bool:
    """The check's work without a child process: calls, plain data, comparison."""
    ok = True
    for number, case in enumerate(exercise.cases, start=1):
        plain = to_plain(exercise.call(func, fresh(case.args)))
        expected = exercise.expected(number)
        ok &= settle(exercise, case, expected, Outcome(plain=plain))[1]
    return ok


def best(func, repeats: int = REPEATS) -> float:
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        func()
        times.append(time.perf_counter() - start)
    return min(times)


def load() -> str:
    one, five, _ = os.getloadavg()
    return f"load average {one:.1f} (1 min), {five:.1f} (5 min) on {os.cpu_count()} cores"


def bench_checks() -> None:
    print(f"== one check, isolated vs in-process (best of {REPEATS}); {load()}")
    solutions = solution_functions(SOURCE_DIR)
    overheads = []
    print(f"{'exercise':20s} {'cases':>5s} {'in-process':>11s} {'isolated':>9s} {'overhead':>9s}")
    for exercise_id, exercise in EXERCISES.items():
        func = solutions[exercise_id]
        assert direct(exercise, func) and grade(exercise, func).passed  # warm caches
        inside = best(lambda e=exercise, f=func: direct(e, f))
        isolated = best(lambda e=exercise, f=func: grade(e, f))
        overheads.append(isolated - inside)
        print(
            f"{exercise_id:20s} {len(exercise.cases):5d} {inside * 1e3:9.1f} ms "
            f"{isolated * 1e3:6.1f} ms {(isolated - inside) * 1e3:6.1f} ms"
        )
    print(
        f"overhead of one check: median {statistics.median(overheads) * 1e3:.0f} ms, "
        f"largest {max(overheads) * 1e3:.0f} ms (target <= 1000 ms)"
    )


KERNEL_CODE = """
import statistics, time
import matplotlib
matplotlib.use("Agg")
from berkeley.grading import EXERCISES, grade
from berkeley.grading.generate import solution_functions
import bench_grade
solutions = solution_functions(bench_grade.SOURCE_DIR)
rows = []
for exercise_id, exercise in EXERCISES.items():
    f = solutions[exercise_id]
    grade(exercise, f)
    inside = bench_grade.best(lambda: bench_grade.direct(exercise, f))
    isolated = bench_grade.best(lambda: grade(exercise, f))
    rows.append((exercise_id, inside, isolated))
print(repr(rows))
"""


def bench_kernel() -> None:
    from nbclient import NotebookClient

    print(f"== one check inside a Jupyter kernel; {load()}")
    nb = nbformat.v4.new_notebook()
    nb.cells = [nbformat.v4.new_code_cell(KERNEL_CODE)]
    here = str(Path(__file__).resolve().parent)
    NotebookClient(
        nb, timeout=600, kernel_name="python3", resources={"metadata": {"path": here}}
    ).execute()
    text = "".join(o.get("text", "") for o in nb.cells[0].outputs if o.output_type == "stream")
    rows = eval(text.strip().splitlines()[-1])  # noqa: S307 - our own repr
    for exercise_id, inside, isolated in rows:
        print(
            f"{exercise_id:20s} in-process {inside * 1e3:7.1f} ms, isolated {isolated * 1e3:7.1f}"
            f" ms, overhead {(isolated - inside) * 1e3:6.1f} ms"
        )
    overheads = [isolated - inside for _, inside, isolated in rows]
    print(f"overhead of one check in a kernel: median {statistics.median(overheads) * 1e3:.0f} ms")


WRONG = {
    "pearson_r": "def pearson_r(x, y):\n    return abs(float(np.corrcoef(x, y)[0, 1]))\n",
    "stimulus_class": "def stimulus_class(s):\n    return min(round(10 * s), 9) + 1\n",
    "discounted_stimulus": (
        "def discounted_stimulus(length, gamma=0.9):\n    return gamma ** np.arange(length)\n"
    ),
}
CRASHING = "def pearson_r(x, y):\n    return 1 / (len(x) - len(x))\n"
ENDLESS = "def stimulus_class(s):\n    while True:\n        pass\n"


def _notebook(source: Path, replace: dict[str, str], top: str = "") -> nbformat.NotebookNode:
    nb = nbformat.read(source, as_version=4)
    for cell in nb.cells:
        for name, code in replace.items():
            if cell.cell_type == "code" and f"def {name}(" in cell.source:
                cell.source = code
    if top:
        nb.cells.insert(1, nbformat.v4.new_code_cell(top))
    return nb


def make_class(root: Path, n_students: int) -> list[Path]:
    """``n_students`` folders: mostly solutions, some stubs, wrong, crashing, endless."""
    solutions = root / "_solutions"
    generate(SOURCE_DIR, None, solutions)
    folders = []
    for k in range(n_students):
        folder = root / f"student{k:02d}"
        folder.mkdir()
        kind = ("stub", "wrong", "crash", "endless", "exits")[k % 5] if k % 3 == 0 else "good"
        for exercise_id in EXERCISES:
            name = notebook_name(exercise_id)
            if kind == "stub":
                nb = nbformat.read(STUDENT_DIR / name, as_version=4)
            elif kind == "wrong":
                nb = _notebook(solutions / name, WRONG)
            elif kind == "crash":
                nb = _notebook(solutions / name, {"pearson_r": CRASHING})
            elif kind == "endless":
                nb = _notebook(solutions / name, {"stimulus_class": ENDLESS})
            elif kind == "exits" and exercise_id == "chimerge":
                nb = _notebook(solutions / name, {}, top="import os\nos._exit(1)")
            else:
                nb = nbformat.read(solutions / name, as_version=4)
            nbformat.write(nb, folder / name)
        folders.append(folder)
    return folders


def bench_class(n_students: int, jobs: int, sandbox: str, reference: bool) -> None:
    with tempfile.TemporaryDirectory() as tmp:
        folders = make_class(Path(tmp), n_students)
        runs = [sandbox, "process"] if reference and sandbox != "process" else [sandbox]
        seconds = {}
        for how in runs:
            print(f"== a class of {n_students} x {len(EXERCISES)} notebooks, {jobs} jobs, "
                  f"sandbox {how}; {load()}")  # fmt: skip
            start = time.perf_counter()
            grades = grade_class(folders, jobs=jobs, sandbox=how)
            seconds[how] = time.perf_counter() - start
            print(summary_line(grades, seconds[how]) + " (target <= 120 s on 2 cores)")
        if len(seconds) == 2:
            ratio = seconds[sandbox] / seconds["process"]
            print(f"sandbox {sandbox} / child processes only: {ratio:.2f}")
        print(f"after: {load()}")


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--kernel", action="store_true", help="also time checks in a kernel")
    parser.add_argument("--jobs", type=int, default=2, help="workers for the class (2)")
    parser.add_argument("--students", type=int, default=30, help="students in the class (30)")
    parser.add_argument("--sandbox", choices=("bwrap", "process", "auto"), default="bwrap",
                        help="how each student is isolated (bwrap)")  # fmt: skip
    parser.add_argument("--reference", action="store_true",
                        help="also grade with child processes only, for the ratio")  # fmt: skip
    parser.add_argument("--no-class", action="store_true", help="only the checks")
    args = parser.parse_args(argv)
    bench_checks()
    if args.kernel:
        bench_kernel()
    if not args.no_class:
        bench_class(args.students, args.jobs, args.sandbox, args.reference)
    return 0


if __name__ == "__main__":
    sys.exit(main())
