"""No dead control on a page without a kernel.

A notebook's ``ipywidgets`` (the ``interact`` sliders of the course) are saved with
their state, and the widget manager would draw them on the static page: sliders that
move and redraw nothing, since only a running kernel can redraw. Each such output is
replaced here by one line that says where the live version runs (the notebook in
JupyterLab, which needs no internet) and points to the page's player (matplotlib's
``to_jshtml``, one precomputed frame per value), which works without a kernel.

A page whose widget has no player would leave the reader with nothing to move: that is
a build warning (an error under ``-W``).

The players are drawn only for this static page: :func:`setup` sets
``BERKELEY_STATIC_PAGE=1`` (``berkeley.plotting.STATIC_PAGE_ENV``) before any notebook
is executed, the kernels inherit it, and ``berkeley.plotting.book_player`` builds a
player only where it is set. In JupyterLab, where the live slider redraws, Run All
does not spend its time drawing frames.
"""

from __future__ import annotations

import os
from typing import Any

from docutils import nodes
from sphinx.application import Sphinx
from sphinx.util import logging

logger = logging.getLogger(__name__)

WIDGET_VIEW = "application/vnd.jupyter.widget-view+json"
PLAYER = 'class="anim-slider"'  # matplotlib's to_jshtml player
NOTE_CLASS = "berkeley-live-note"


def live_note(docname: str) -> str:
    """The one line that stands in for a live control on the static page."""
    return (
        f'<p class="{NOTE_CLASS}">&#9654; The live sliders of this cell need a running '
        f"Python kernel: open <code>{docname}.ipynb</code> in JupyterLab "
        "(<code>jupyter lab</code> in the course folder; no internet needed). "
        "On this page, the player nearby shows the same thing frame by frame.</p>"
    )


def replace_dead_controls(app: Sphinx, doctree: nodes.document, docname: str) -> None:
    """Put :func:`live_note` where a widget view would be drawn."""
    raws = [n for n in doctree.findall(nodes.raw) if "html" in n.get("format", "").split()]
    views = [n for n in raws if WIDGET_VIEW in n.astext()]
    if not views:
        return
    if not any(PLAYER in n.astext() for n in raws):
        logger.warning(
            "a live widget and no player on this page: a reader without a kernel has "
            "nothing to move (add a berkeley.plotting.threshold_player)",
            location=docname,
        )
    for node in views:
        node.children = [nodes.Text(live_note(docname))]


def setup(app: Sphinx) -> dict[str, Any]:
    # the kernels this build starts draw the players (berkeley.plotting.book_player)
    os.environ["BERKELEY_STATIC_PAGE"] = "1"
    # after myst-nb has turned cell outputs into raw HTML (doctree-read), before writing
    app.connect("doctree-resolved", replace_dead_controls)
    return {"parallel_read_safe": True, "parallel_write_safe": True}
