"""Record how each notebook's execution went: ``book/_build/execution.json``.

The book build is the one run of the course's notebooks in a test run (nbmake leaves
them to it; see ``conftest.py``), so the tests read here which notebooks ran, whether
they succeeded and how many seconds each took (myst-nb's own timing), without
executing them again.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

from sphinx.application import Sphinx


def write_record(app: Sphinx, exception: Exception | None) -> None:
    """Write ``{docname: {"runtime": s, "succeeded": bool, "error": str | null}}``."""
    from myst_nb.sphinx_ import NbMetadataCollector

    record = {}
    for docname, data in sorted(NbMetadataCollector.get_doc_data(app.env).items()):
        exec_data = data.get("exec_data")
        if exec_data:
            record[docname] = {
                "runtime": exec_data.get("runtime"),
                "succeeded": exec_data.get("succeeded"),
                "error": exec_data.get("error"),
            }
    out = Path(app.outdir).parent / "execution.json"
    out.write_text(json.dumps(record, indent=1) + "\n", encoding="utf8")


def setup(app: Sphinx) -> dict[str, Any]:
    app.connect("build-finished", write_record)
    return {"parallel_read_safe": True, "parallel_write_safe": True}
