"""Repository-wide pytest set-up.

The tests, the notebooks nbmake executes, and the book build all share one dataset
cache inside the checkout (``.cache/berkeley``, git-ignored), so a test run never reads
a cache a user's own runs left in ``~/.cache`` and the notebooks reuse each other's
experiment. A ``BERKELEY_CACHE`` already set is respected.
"""

from __future__ import annotations

import os
from pathlib import Path

# scikit-learn's array-API checks (of ChiMerge among its conventions) run only when SciPy
# was imported with its array-API support on: before anything imports scipy or sklearn.
os.environ["SCIPY_ARRAY_API"] = "1"

import pytest
from hypothesis import settings

from berkeley.book import wake_after_send

# Property tests: no per-example deadline (CI's two cores are shared with notebooks and
# the book build) and a fixed example stream, so a run is as repeatable as the rest.
settings.register_profile("berkeley", deadline=None, derandomize=True)
settings.load_profile("berkeley")

os.environ.setdefault(
    "BERKELEY_CACHE", str(Path(__file__).resolve().parent / ".cache" / "berkeley")
)

# nbmake executes notebooks in this process: without this, a cell with an Output widget
# sometimes waits the whole --nbmake-timeout for a reply that came at once (berkeley/book.py).
wake_after_send()

# Jupyter kernels talk over localhost TCP ports that each client picks for itself; two
# kernels started at the same moment in two xdist workers can pick the same port, and a
# client then waits for ever on a kernel that rejects its messages. Everything that
# starts kernels (nbmake's notebooks, the exercise runs, the book build, JupyterLab's
# browser test) therefore runs in one xdist group, one after another, while the other
# worker takes the unit tests.
KERNEL_TESTS = {"test_book.py", "test_exercises.py", "test_jupyterlab.py"}

# The slow tier (``pytest -m "not slow"`` leaves it out; the README's developer section):
# everything that starts a kernel or a browser, every notebook nbmake executes, and the
# class-grading runs (a class of notebooks, each in its own child process), and the world
# search's workers sharing one study in PostgreSQL.
SLOW_TESTS = KERNEL_TESTS | {"test_grading_class.py", "test_world_search_storage.py"}


# A course notebook is executed once per run: by the book build when
# tests/test_book.py::test_course_notebook_runs_in_the_book_build covers it in this run
# (that test reads the build's record), else by nbmake, as when one notebook is run alone.
BOOK_RUNS_NOTEBOOK = "test_course_notebook_runs_in_the_book_build"


@pytest.hookimpl(tryfirst=True)  # before -m reads the marks
def pytest_collection_modifyitems(config: pytest.Config, items: list[pytest.Item]) -> None:
    """Mark the slow tier and the kernels' xdist group."""
    for item in items:
        notebook = item.path.suffix == ".ipynb"
        if notebook or item.path.name in KERNEL_TESTS:
            item.add_marker(pytest.mark.xdist_group("kernels"))
        if notebook or item.path.name in SLOW_TESTS:
            item.add_marker(pytest.mark.slow)


class _BookRunsTheNotebooks:
    """Leave to the book build the course notebooks it executes in this run."""

    @pytest.hookimpl(trylast=True)  # after -k / -m have deselected what they deselect
    def pytest_collection_modifyitems(
        self, config: pytest.Config, items: list[pytest.Item]
    ) -> None:
        _leave_notebooks_to_the_book(config, items)


def pytest_configure(config: pytest.Config) -> None:
    config.pluginmanager.register(_BookRunsTheNotebooks(), "book-runs-the-notebooks")


def _leave_notebooks_to_the_book(config: pytest.Config, items: list[pytest.Item]) -> None:
    in_book = {
        item.callspec.params["notebook"]
        for item in items
        if getattr(item, "originalname", None) == BOOK_RUNS_NOTEBOOK
    }
    left_to_book = [
        item
        for item in items
        if item.path.suffix == ".ipynb"
        and item.path.parent.name == "notebooks"
        and item.path.stem in in_book
    ]
    if left_to_book:
        config.hook.pytest_deselected(items=left_to_book)
        items[:] = [item for item in items if item not in left_to_book]
