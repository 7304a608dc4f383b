"""Keep the book self-contained: no page may load anything from another host.

The theme and the JavaScript the book vendors (``book/vendor/``) are all local. What is
left is what notebook cells print as HTML. Matplotlib's ``Animation.to_jshtml()``, the
threshold players of the course, links Font Awesome 4 from a CDN for its button icons;
that link is dropped here, because the theme already ships Font Awesome (its script draws
``<i class="fa fa-play">`` as an inline SVG). Any other reference to another host that a
cell's HTML would load fails the build (a warning, an error under ``-W``) with the page's
name, so it is fixed in the notebook instead of silently breaking offline reading.
"""

from __future__ import annotations

import re
from typing import Any

from docutils import nodes
from sphinx.application import Sphinx
from sphinx.util import logging

logger = logging.getLogger(__name__)

# The stylesheet link that matplotlib's HTML animation template starts with.
MATPLOTLIB_FONT_AWESOME = re.compile(
    r"<link\b[^>]*href=[\"']https?://[^\"']*/font-awesome/[^\"']*[\"'][^>]*>\s*",
    re.IGNORECASE,
)
# What a browser would fetch: src= of any element, href= of <link>, CSS url() / @import.
EXTERNAL_LOAD = re.compile(
    r"""(?:\bsrc\s*=\s*["']?|<link\b[^>]*\bhref\s*=\s*["']?|url\(\s*["']?|@import\s+["'])"""
    r"""(?P<url>(?:https?:)?//[^"'\s)>]+)""",
    re.IGNORECASE,
)


def strip_external_loads(app: Sphinx, doctree: nodes.document, docname: str) -> None:
    """Drop matplotlib's Font Awesome link from raw HTML; warn on any other external load."""
    for node in doctree.findall(nodes.raw):
        if "html" not in node.get("format", "").split():
            continue
        html = MATPLOTLIB_FONT_AWESOME.sub("", node.astext())
        for match in EXTERNAL_LOAD.finditer(html):
            logger.warning(
                "cell output loads %s from another host; the book must work offline "
                "(serve it from the book or drop it)",
                match.group("url"),
                location=(docname, node.line),
            )
        node.children = [nodes.Text(html)]


def setup(app: Sphinx) -> dict[str, Any]:
    """Register the filter on every resolved page."""
    app.connect("doctree-resolved", strip_external_loads)
    return {"parallel_read_safe": True, "parallel_write_safe": True}
