"""How often a headless notebook execution stalls between two cells, per 1,000 cells.

The symptom (the book build, nbmake, ``jupyter nbconvert --execute``): the kernel answers
a cell at once, yet the client only sees the answer when its poll times out, so the run
waits one whole cell timeout (or for ever, with none) and then goes on.

The script builds one notebook of many short cells, in a seeded order: trivial ones
(``x = 1``), printed lines, ``IPython.display`` Markdown, matplotlib figures (inline) and
ipywidgets (a slider with ``interact``, as notebook 04 shows), each cell sleeping a seeded
few milliseconds. nbclient executes it ``--runs`` times, each in a fresh kernel, with a
short cell timeout (``--timeout``, 5 s). A cell *stalls* when the client waited at least
half the timeout longer than the kernel says it worked (the kernel's own timestamps,
``metadata.execution``: from ``iopub.status.busy`` to ``shell.execute_reply``); a cell
that fails with a timeout counts as a stall too.

Printed: the versions that matter (pyzmq, libzmq, jupyter_client, nbclient, ipykernel,
tornado), the machine's load, cells executed, stalls, stalls per 1,000 cells, and the
client's median wall time per cell as a ratio to the kernel's.

``--wake``: the same runs with ``berkeley.book.wake_after_send`` installed (the kernel
client reads the shell socket's events after each send, so a reply that landed during
the send wakes it), as the book build and nbmake have it.

Measured 2026-12-20 (2 cores, load 2.5-3.1; ``--runs 20 --cells 60 --seed 100``,
1,200 cells, about 240 of them widgets): every stall was a widget cell waiting exactly
the 5 s timeout. ipykernel 6.31.0, jupyter_client 8.10.0, nbclient 0.11.0:

- pyzmq 27.3.0 (libzmq 4.3.5): 12 stalls, 10.0 per 1,000 cells; with ``--wake``: 0;
- pyzmq 26.4.0 (libzmq 4.3.5), 720 cells: 8.3 per 1,000; pyzmq 25.1.2 (libzmq 4.3.4),
  720 cells: 9.7 per 1,000 (so no pyzmq pin helps);
- ipykernel 7.4.0 (pyzmq 27.3.0), 720 cells: 9.7 per 1,000; with ``--wake``, 1,920
  cells (seeds 100 and 200): 0.

Run: ``python benchmarks/bench_notebook_stalls.py [--runs 10] [--cells 60] [--timeout 5]
[--seed 0] [--wake]``. Any Python with nbclient, ipykernel, matplotlib and
ipywidgets runs it (a scratch venv of other pyzmq versions, say); it needs nothing else of
the library unless ``--wake``.
"""

from __future__ import annotations

import argparse
import os
import random
import statistics
import sys
import time
from datetime import datetime
from importlib import metadata

import nbformat
from nbclient import NotebookClient
from nbclient.exceptions import CellTimeoutError

# The kinds of cell, each a template taking the cell's index and its sleep in seconds.
CELL_KINDS: dict[str, str] = {
    "trivial": "import time; time.sleep({sleep}); x_{i} = {i}",
    "print": "import time; time.sleep({sleep}); print('cell {i}', list(range(5)))",
    "markdown": (
        "import time; from IPython.display import Markdown, display; time.sleep({sleep})\n"
        "display(Markdown('| a | b |\\n|---|---|\\n| {i} | {i} |'))"
    ),
    "plot": (
        "import time; import matplotlib.pyplot as plt; time.sleep({sleep})\n"
        "fig, ax = plt.subplots(figsize=(3, 2)); ax.plot(range({i} % 7 + 2)); plt.show()"
    ),
    "widget": (
        "import time; import ipywidgets as w; time.sleep({sleep})\n"
        "w.interact(lambda t={i} % 10: print(t), t=w.IntSlider(0, 0, 10, "
        "continuous_update=False));"
    ),
}
SETUP = "%matplotlib inline\nimport matplotlib\nmatplotlib.use('module://matplotlib_inline.backend_inline')"
VERSIONS = ("pyzmq", "jupyter_client", "nbclient", "ipykernel", "tornado")


def make_notebook(cells: int, seed: int) -> nbformat.NotebookNode:
    """A notebook of ``cells`` short cells, kinds and sleeps drawn from ``seed``."""
    if cells < 1:
        raise ValueError(f"cells must be a positive integer, got {cells}")
    rng = random.Random(seed)
    kinds = sorted(CELL_KINDS)
    new_cell = nbformat.v4.new_code_cell
    notebook_cells = [new_cell(SETUP, metadata={"kind": "setup"})]
    for i in range(cells - 1):
        kind = rng.choice(kinds)
        sleep = round(rng.uniform(0.0, 0.03), 4)
        source = CELL_KINDS[kind].format(i=i, sleep=sleep)
        notebook_cells.append(new_cell(source, metadata={"kind": kind}))
    return nbformat.v4.new_notebook(cells=notebook_cells)


def _kernel_seconds(cell: nbformat.NotebookNode) -> float | None:
    """Seconds the kernel says it spent on ``cell`` (busy to reply), if it said."""
    timing = cell.get("metadata", {}).get("execution", {})
    start, end = timing.get("iopub.status.busy"), timing.get("shell.execute_reply")
    if start is None or end is None:
        return None
    parse = datetime.fromisoformat
    return (parse(end.replace("Z", "+00:00")) - parse(start.replace("Z", "+00:00"))).total_seconds()


def run_once(cells: int, seed: int, timeout: float) -> tuple[list[float], list[float], list[str]]:
    """Execute the notebook once; return each cell's client wall time, kernel time, kind."""
    nb = make_notebook(cells, seed)
    started: dict[int, float] = {}
    walls: dict[int, float] = {}

    client = NotebookClient(nb, timeout=timeout, kernel_name="python3", record_timing=True)
    client.on_cell_execute = lambda cell, cell_index: started.__setitem__(
        cell_index, time.monotonic()
    )
    client.on_cell_executed = lambda cell, cell_index, execute_reply: walls.__setitem__(
        cell_index, time.monotonic() - started[cell_index]
    )
    try:
        client.execute()
    except CellTimeoutError:
        index = max(started)
        walls[index] = time.monotonic() - started[index]
        nb.cells[index].setdefault("metadata", {})["execution"] = {}  # no kernel time: a stall
    wall_list, kernel_list, kinds = [], [], []
    for index, wall in sorted(walls.items()):
        kernel = _kernel_seconds(nb.cells[index])
        kinds.append(nb.cells[index].metadata["kind"])
        wall_list.append(wall)
        kernel_list.append(float("inf") if kernel is None else kernel)
    return wall_list, kernel_list, kinds


def versions() -> str:
    """The versions that matter, one line."""
    import zmq

    found = [f"{name} {metadata.version(name)}" for name in VERSIONS]
    return ", ".join(found + [f"libzmq {zmq.zmq_version()}", f"python {sys.version.split()[0]}"])


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--runs", type=int, default=10)
    parser.add_argument("--cells", type=int, default=60)
    parser.add_argument("--timeout", type=float, default=5.0)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--wake", action="store_true", help="berkeley.book.wake_after_send")
    args = parser.parse_args(argv)
    if args.wake:
        from berkeley.book import wake_after_send

        wake_after_send()
    print(versions())
    print(
        f"load {os.getloadavg()[0]:.2f}; wake_after_send {'on' if args.wake else 'off'}; "
        f"runs {args.runs} x {args.cells} cells; timeout {args.timeout:g} s; seed {args.seed}",
        flush=True,
    )
    cells = stalls = 0
    ratios: list[float] = []
    began = time.monotonic()
    for run in range(args.runs):
        walls, kernels, kinds = run_once(args.cells, args.seed + run, args.timeout)
        stalled = [
            f"{i}:{kinds[i]}:{w:.1f}s"
            for i, (w, k) in enumerate(zip(walls, kernels, strict=True))
            if k == float("inf") or w - k >= args.timeout / 2
        ]
        run_stalls = len(stalled)
        cells += len(walls)
        stalls += run_stalls
        ratios += [w / k for w, k in zip(walls, kernels, strict=True) if 0 < k < float("inf")]
        print(
            f"  run {run}: {len(walls)} cells, {run_stalls} stalls, {sum(walls):.1f} s",
            *stalled,
            flush=True,
        )
    print(
        f"cells {cells}, stalls {stalls}, stalls per 1,000 cells {1000 * stalls / cells:.1f}; "
        f"median client/kernel time per cell {statistics.median(ratios):.2f}; "
        f"{time.monotonic() - began:.0f} s in all; load {os.getloadavg()[0]:.2f}"
    )
    return 0


if __name__ == "__main__":
    sys.exit(main())
