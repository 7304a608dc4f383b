"""How long each live slider of the course notebooks takes to redraw, in the kernel.

A student's slider move in JupyterLab runs the widget's callback in the kernel: the
computation, the figure, its PNG (the inline backend) and the printed lines or tables.
The script runs a notebook's code cells in an in-process IPython shell (the inline
backend, as a kernel has it) up to the cell that displays the widget, then calls that
widget's callback for a sequence of moves a student makes and times each call.

Printed per slider: the median and the largest time of a move, and the median as a
ratio to a reference measured in the same run: a blank page-wide figure drawn and
encoded as PNG (the floor of any redraw). The browser adds the round trip and the
drawing of the PNG (``tests/test_jupyterlab.py`` prints the whole time from a move to
the redrawn output). The target is 0.5 s a move.

Run: ``python benchmarks/bench_sliders.py [--repeat 3] [NOTEBOOK ...]`` from the
repository (``BERKELEY_CACHE`` as usual: the first run of a notebook fills it).
"""

from __future__ import annotations

import argparse
import functools
import json
import os
import statistics
import sys
import time
from collections.abc import Callable
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]

# notebook -> (callback the widget calls, the moves: keyword arguments of each call)
SLIDERS: dict[str, list[tuple[str, list[dict[str, object]]]]] = {
    "00_idea.ipynb": [("show_stimulus", [{"gamma": g} for g in (0.5, 0.75, 0.9, 0.99)])],
    "02_camera.ipynb": [("show_frame", [{"gap": g} for g in (1.6, 0.8, 0.4, 0.0)])],
    "03_selection.ipynb": [
        (
            "explore",
            [
                {"r_threshold": 0.3, "min_variation": 0.05, "mode": "signed", "data": "paper"},
                {"r_threshold": 0.3, "min_variation": 0.05, "mode": "absolute", "data": "paper"},
                {"r_threshold": 0.5, "min_variation": 0.05, "mode": "absolute", "data": "paper"},
                {"r_threshold": 0.5, "min_variation": 0.05, "mode": "signed", "data": "ours"},
                {"r_threshold": 0.5, "min_variation": 0.1, "mode": "signed", "data": "ours"},
            ],
        )
    ],
    "04_chimerge.ipynb": [
        ("show_merge_step", [{"step": s} for s in (0, 10, 20, 30)]),
        (
            "explore_threshold",
            [
                {"by": "significance", "significance": 0.5},
                {"by": "significance", "significance": 0.999},
                {"by": "threshold", "threshold": 16.92},
                {"by": "threshold", "threshold": 60.0},
                {"by": "threshold", "threshold": 400.0},
            ],
        ),
    ],
}


def code_cells_until(path: Path, names: list[str]) -> list[str]:
    """The code cells of a notebook up to the last one that defines one of ``names``."""
    cells = json.loads(path.read_text())["cells"]
    code = ["".join(c["source"]) for c in cells if c["cell_type"] == "code"]
    defined = [i for i, src in enumerate(code) for n in names if f"def {n}(" in src]
    missing = [n for n in names if not any(f"def {n}(" in src for src in code)]
    if missing:
        raise SystemExit(f"{path.name} defines no {', '.join(missing)}: mend SLIDERS")
    return code[: max(defined) + 1]


def shell_running(cells: list[str], folder: Path):
    """An in-process IPython shell that has run ``cells`` (inline backend, quietly)."""
    from IPython.utils.capture import capture_output

    shell = _shell_class().instance()
    shell.reset()
    os.chdir(folder)
    with capture_output():
        for src in cells:
            result = shell.run_cell(src)
            if not result.success:
                raise RuntimeError(f"a cell failed: {result.error_in_exec!r}\n{src[:300]}")
    return shell


@functools.cache
def _shell_class() -> type:
    from IPython.core.interactiveshell import InteractiveShell

    class Shell(InteractiveShell):
        def enable_gui(self, gui: str | None = None) -> None:
            """The inline backend needs no event loop (a kernel's shell does the same)."""

    return Shell


def timed(call: Callable[[], object], repeat: int) -> list[float]:
    from IPython.utils.capture import capture_output

    seconds = []
    for _ in range(repeat):
        with capture_output():
            started = time.perf_counter()
            call()
            seconds.append(time.perf_counter() - started)
    return seconds


def reference(shell) -> Callable[[], object]:
    """A blank page-wide figure (7 x 3.4 in), shown through the inline backend."""
    shell.run_cell("import matplotlib.pyplot as plt")
    return lambda: shell.run_cell("fig, ax = plt.subplots(figsize=(7, 3.4))\nplt.show()")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("notebooks", nargs="*", default=list(SLIDERS))
    parser.add_argument("--repeat", type=int, default=3, help="calls of each move")
    args = parser.parse_args()
    print(f"load average {os.getloadavg()[0]:.1f} on {os.cpu_count()} cores; target 0.5 s a move")
    for name in args.notebooks:
        sliders = SLIDERS[Path(name).name]
        path = REPO / "notebooks" / Path(name).name
        started = time.perf_counter()
        shell = shell_running(code_cells_until(path, [n for n, _ in sliders]), path.parent)
        print(f"{path.name}: cells up to the widgets ran in {time.perf_counter() - started:.1f} s")
        floor = statistics.median(timed(reference(shell), args.repeat * 3))
        print(f"  reference (blank page-wide figure): {floor:.3f} s")
        for callback, moves in sliders:
            function = shell.user_ns[callback]
            times = [
                t for kw in moves for t in timed(lambda f=function, kw=kw: f(**kw), args.repeat)
            ]
            median = statistics.median(times)
            print(
                f"  {callback}: median {median:.3f} s, largest {max(times):.3f} s over "
                f"{len(times)} moves; {median / floor:.1f} x the reference"
            )


if __name__ == "__main__":
    sys.path.insert(0, str(REPO))
    main()
