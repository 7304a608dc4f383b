"""A notebook without what running it wrote: git's clean filter for the course's notebooks.

    python scripts/strip_notebook.py < run.ipynb > clean.ipynb

Reads a notebook on standard input and writes it to standard output as committed:
code cells without outputs and execution counts, and no cell metadata that JupyterLab
or jupyterlab-myst write while the notebook runs (``user_expressions``, the values of a
Markdown cell's ``{eval}`` roles; ``execution``, ``collapsed``, ``scrolled``). Tags and
everything else stay. README ("Keep your clone clean") configures it as the filter that
``.gitattributes`` names. ``jupyter nbconvert --clear-output`` is not enough: it leaves
a Markdown cell's metadata alone.
"""

from __future__ import annotations

import sys

import nbformat

RUN_METADATA = ("user_expressions", "execution", "collapsed", "scrolled")


def strip(notebook: nbformat.NotebookNode) -> nbformat.NotebookNode:
    """``notebook`` without outputs, execution counts and run-time cell metadata."""
    for cell in notebook.cells:
        if cell.cell_type == "code":
            cell.outputs, cell.execution_count = [], None
        for key in RUN_METADATA:
            cell.metadata.pop(key, None)
    return notebook


def main() -> None:
    notebook = nbformat.read(sys.stdin, as_version=nbformat.NO_CONVERT)
    sys.stdout.write(nbformat.writes(strip(notebook)) + "\n")


if __name__ == "__main__":
    main()
