"""Figures. The algorithms return data; every picture is drawn here.

Each function takes plain arrays (or the library's result objects), draws on a given
matplotlib ``Axes`` (or a new figure) and returns the figure, so notebooks and
``berkeley reproduce`` share one drawing of each of the paper's figures.

**One style.** Every figure is drawn in :data:`STYLE` (the decorator :func:`styled`):
100 dpi, text no smaller than :data:`MIN_FONT_PT` (9 pt) and figures at most
:data:`PAGE_WIDTH_IN` wide, so the book, whose content column shows an image at most
:data:`PAGE_WIDTH_PX` wide, never shrinks a figure's text below 9 pt.
:func:`shown_font_sizes` gives the size each text of a figure appears at on that page
(its point size times the page's shrink, ``PAGE_WIDTH_PX / (W * D)`` for a figure ``W``
inches wide at ``D`` dpi, or 1). :func:`use_style` puts the style on a notebook's own
figures too.

**Players.** :func:`threshold_player` is the static book's stand-in for a slider:
without a kernel a slider cannot redraw, so it renders one frame per threshold value
into a self-contained HTML player (matplotlib's ``to_jshtml``), which opens on a chosen
frame (the paper's value) and can show an HTML table per frame under the picture;
:func:`frame_player` does the same for any sequence of frames. Both leave out the Font
Awesome stylesheet that matplotlib links from a CDN for the player's button icons:
JupyterLab and the book's theme ship Font Awesome themselves, and a page of the course
loads nothing from another host. A player only the book needs is built only there:
:func:`book_player` draws it when :func:`on_static_page` (the book build sets
:data:`STATIC_PAGE_ENV`), and in JupyterLab, where the live slider beside it redraws,
shows one line instead. :func:`live` adds to a live widget the note a student needs
after a kernel restart.
"""

from __future__ import annotations

import functools
import importlib
import inspect
import io
import os
import re
import struct
import tempfile
from collections.abc import Callable, Mapping, Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any, ParamSpec, TypeVar

import matplotlib as mpl
import matplotlib.pyplot as plt
import numpy as np
from matplotlib.animation import HTMLWriter
from matplotlib.collections import PolyCollection
from matplotlib.font_manager import FontProperties
from matplotlib.patches import FancyBboxPatch, Patch, Polygon
from matplotlib.text import Text

from berkeley._validate import as_finite_1d, check_int, check_same_length
from berkeley.stimulus import N_CLASSES
from berkeley.tables import html_table
from berkeley.topdown import robot_outline

if TYPE_CHECKING:  # only the annotations use these
    import ipywidgets
    from IPython.display import HTML
    from matplotlib.axes._base import _AxesBase  # an Axes, or its child_axes
    from matplotlib.typing import RcKeyType  # matplotlib >= 3.8

    from berkeley.bumper import Bumper, Touch
    from berkeley.chimerge import MergeHistory, Snapshot
    from berkeley.config import WorldConfig
    from berkeley.selection import SelectionResult

P = ParamSpec("P")
R = TypeVar("R")

CLASS_COLOURS = plt.get_cmap("viridis")(np.linspace(0, 1, N_CLASSES))

# --- one style for every figure ------------------------------------------------------------

#: the widest an image is shown in the book's content column (px); wider ones are shrunk
PAGE_WIDTH_PX = 720
#: the resolution every figure is drawn (and saved inline) at
DPI = 100
#: the margin the inline backend adds around a figure it crops (``bbox_inches="tight"``)
PAD_IN = 0.1
#: the widest figure that the book shows at its own size (inches): the page less margins
PAGE_WIDTH_IN = PAGE_WIDTH_PX / DPI - 2 * PAD_IN
#: the smallest text on a page (points, at the size the page shows the figure)
MIN_FONT_PT = 9.0
#: the rcParams of every figure: with a base of 11 pt, "small" (ticks, legends) is 9.2 pt
STYLE: dict[RcKeyType, Any] = {
    "figure.dpi": DPI,
    "savefig.dpi": DPI,
    "savefig.pad_inches": PAD_IN,
    "figure.figsize": (PAGE_WIDTH_IN, 3.4),
    "font.size": 11.0,
    "axes.titlesize": "medium",
    "axes.labelsize": "medium",
    "xtick.labelsize": "small",
    "ytick.labelsize": "small",
    "legend.fontsize": "small",
    "legend.title_fontsize": "small",
    "figure.titlesize": "medium",
    "axes.titleweight": "normal",
}


def _points(size: str | float) -> float:
    """A font size (``"small"`` or points) in points, under the current rcParams."""
    return FontProperties(size=size).get_size_in_points()


def _keep_tick_size(axes: Sequence[_AxesBase]) -> None:
    """Fix the tick labels' size on ``axes`` (ticks made later take it, not the
    rcParams of the moment they are drawn)."""
    for ax in axes:
        ax.tick_params(labelsize=_points(STYLE["xtick.labelsize"]))


def styled(draw: Callable[P, R]) -> Callable[P, R]:
    """Decorate a drawing function: it runs in :data:`STYLE`, and the tick labels of
    the axes it drew on (the figure it returns, or the ``Axes`` it was given) keep the
    style's size."""

    @functools.wraps(draw)
    def in_style(*args: P.args, **kwargs: P.kwargs) -> R:
        with mpl.rc_context(STYLE):
            result = draw(*args, **kwargs)
            drawn = result[0] if isinstance(result, tuple) else result
            given = [a for a in (*args, *kwargs.values()) if isinstance(a, plt.Axes)]
            _keep_tick_size(drawn.axes if isinstance(drawn, plt.Figure) else given)
        return result

    return in_style


def use_style() -> None:
    """Put :data:`STYLE` on every figure drawn from now on (a notebook's own figures)."""
    mpl.rcParams.update(STYLE)


@styled
def subplots(
    nrows: int = 1, ncols: int = 1, *, height: float = 3.4, **kwargs: Any
) -> tuple[plt.Figure, Any]:
    """``plt.subplots`` in :data:`STYLE`: :data:`PAGE_WIDTH_IN` wide, ``height`` inches
    high, constrained layout; other keywords go to ``plt.subplots``."""
    fig, axes = plt.subplots(
        nrows, ncols, figsize=(PAGE_WIDTH_IN, height), layout="constrained", **kwargs
    )
    return fig, axes


def show(fig: plt.Figure) -> None:
    """Display ``fig`` as one PNG and close it: what ``plt.show()`` shows inline, drawn
    once. The inline backend crops a figure (``bbox_inches="tight"``), which draws it
    twice; a figure of :func:`subplots` fills its canvas, so a slider's redraw skips
    that (a third of 04's redraw)."""
    from IPython.display import Image, display

    buffer = io.BytesIO()
    fig.savefig(buffer, format="png")
    plt.close(fig)
    display(Image(buffer.getvalue()))


def _png_width(fig: plt.Figure, tight: bool) -> int:
    """The width in pixels of the PNG the figure saves to (``bbox_inches="tight"`` as
    IPython's inline backend saves it, or the whole canvas as a player's frame)."""
    buffer = io.BytesIO()
    fig.savefig(buffer, format="png", bbox_inches="tight" if tight else None)
    return struct.unpack(">I", buffer.getvalue()[16:20])[0]  # IHDR: width, height


def shown_font_sizes(
    fig: plt.Figure, *, page_px: int = PAGE_WIDTH_PX, tight: bool = True
) -> list[tuple[str, float]]:
    """``(text, points)`` of every visible, non-empty text of ``fig`` at the size the
    book shows it: the font's size times ``min(1, page_px / width)``, ``width`` the
    figure's PNG in pixels (at its dpi; ``tight`` as the inline backend crops it).

    A figure of 7.2 in at 100 dpi (720 px) is shown as it is; one of 13 in (1,300 px)
    is shrunk to 720 px, so its 9 pt text appears at about 5 pt.
    """
    shrink = min(1.0, page_px / _png_width(fig, tight))
    fig.canvas.draw()
    texts = [t for t in fig.findobj(Text) if t.get_visible() and t.get_text().strip()]
    return [(t.get_text(), t.get_fontproperties().get_size_in_points() * shrink) for t in texts]


@styled
def stimulus_histogram(
    values: np.ndarray,
    classes: np.ndarray,
    bounds: Sequence[float] | np.ndarray | None = None,
    *,
    feature_name: str = "f3 (red area, px)",
    bins: int | np.ndarray = 60,
    ax: plt.Axes | None = None,
    title: str = "Stimulus classes over the feature (Figure 4)",
) -> plt.Figure:
    """The paper's Figure 4: a stacked histogram of the stimulus classes over a feature,
    with ChiMerge's interval boundaries as arrows."""
    values = as_finite_1d("values", values)
    classes = as_finite_1d("classes", classes)
    check_same_length(values=values, classes=classes)
    fig, ax = _axes(ax, height=3.6)
    edges = np.histogram_bin_edges(values, bins=bins)
    counts = [np.histogram(values[classes == k], edges)[0] for k in range(1, N_CLASSES + 1)]
    tops = stacked_bars(ax, edges[:-1], edges[1:], np.column_stack(counts))
    ax.set_ylim(0, max(float(tops.max()), 1.0) * 1.05)
    if bounds is not None:
        top = ax.get_ylim()[1]
        for b in list(bounds)[1:]:
            ax.annotate(
                "", xy=(b, 0), xytext=(b, top * 0.25), arrowprops={"arrowstyle": "->", "color": "k"}
            )
        ax.set_title(f"{title}: {len(bounds)} intervals")
    else:
        ax.set_title(title)
    ax.set_xlabel(feature_name)
    ax.set_ylabel("examples")
    handles = [Patch(color=c, label=s) for c, s in zip(CLASS_COLOURS, _class_labels(), strict=True)]
    ax.legend(handles=handles, title="stimulus class", ncol=2, loc="upper right")
    return fig


def stacked_bars(
    ax: plt.Axes, left: np.ndarray, right: np.ndarray, counts: np.ndarray
) -> np.ndarray:
    """Stacked bars from ``left[i]`` to ``right[i]``, one per row of ``counts`` (its
    columns the stimulus classes, coloured by :data:`CLASS_COLOURS`), drawn as one
    collection: ChiMerge's first merges show thousands of rectangles, too many to draw
    as one artist each. Returns each bar's top."""
    counts = np.asarray(counts, dtype=float)
    tops = np.cumsum(counts, axis=1)
    i, j = np.nonzero(counts > 0)
    low, high = tops[i, j] - counts[i, j], tops[i, j]
    x0, x1 = np.asarray(left, dtype=float)[i], np.asarray(right, dtype=float)[i]
    corners = np.stack(
        [np.column_stack(c) for c in ((x0, low), (x1, low), (x1, high), (x0, high))], 1
    )
    # an (n, 4, 2) array, which matplotlib takes as it is (its stubs say a sequence)
    polygons = PolyCollection(corners, facecolors=CLASS_COLOURS[j], edgecolors="none")  # type: ignore[arg-type]
    ax.add_collection(polygons)
    ax.autoscale_view()
    return tops[:, -1] if len(tops) else np.zeros(0)


def _class_labels() -> list[str]:
    ends = [")"] * (N_CLASSES - 1) + ["]"]
    return [f"{k}: [{(k - 1) / 10:.1f}, {k / 10:.1f}{ends[k - 1]}" for k in range(1, N_CLASSES + 1)]


@styled
def paper_beside_ours(
    ours: Mapping[str, float],
    paper: Mapping[str, float],
    *,
    names: Mapping[str, str] | None = None,
    ylabel: str = "r",
    title: str = "Ours beside the paper's",
    ax: plt.Axes | None = None,
) -> plt.Figure:
    """Paired bars, one pair per feature: our value beside the paper's (Tables 2, 3)."""
    keys = list(paper)
    theirs = as_finite_1d("paper", [paper[k] for k in keys], allow_nan=True)
    mine = as_finite_1d("ours", [ours.get(k, np.nan) for k in keys], allow_nan=True)
    fig, ax = _axes(ax, height=3.4)
    x = np.arange(len(keys))
    ax.bar(x - 0.2, theirs, width=0.4, label="paper", color="0.6")
    ax.bar(x + 0.2, mine, width=0.4, label="ours", color="C0")
    ax.set_xticks(x, [_two_lines(k, names[k]) if names else k for k in keys])
    ax.axhline(0, color="k", lw=0.8)
    ax.set_ylabel(ylabel)
    ax.set_title(title)
    ax.legend()
    return fig


def _two_lines(key: str, name: str) -> str:
    """A feature's tick label: its id over its name, one word a line (``"f3\\nred\\narea"``)."""
    return "\n".join([key, *name.split()])


@styled
def learning_curves(
    curves: Mapping[str, np.ndarray],
    *,
    window: int = 50,
    ylabel: str = "success rate (moving average)",
    title: str = "Q-learning: learning curves",
    ax: plt.Axes | None = None,
) -> plt.Figure:
    """Moving averages of per-episode outcomes, one line per state space (or seed)."""
    window = check_int("window", window, minimum=1)
    outcomes = {name: as_finite_1d(f"curves[{name!r}]", c) for name, c in curves.items()}
    fig, ax = _axes(ax, height=3.4)
    for name, outcome in outcomes.items():
        w = min(window, len(outcome))
        smooth = np.convolve(outcome, np.ones(w) / w, mode="valid")
        ax.plot(np.arange(w, len(outcome) + 1), smooth, label=name)
    ax.set_xlabel("episode")
    ax.set_ylabel(ylabel)
    ax.set_title(title)
    ax.legend()
    return fig


@styled
def image_row(
    images: Sequence[np.ndarray],
    captions: Sequence[str] | None = None,
    *,
    bgr: bool = True,
    title: str | None = None,
    per_row: int = 4,
) -> plt.Figure:
    """Camera frames side by side (OpenCV BGR by default), at most ``per_row`` to a row
    (the page's width holds four with a legible caption each)."""
    if len(images) == 0:
        raise ValueError("images must hold at least one image")
    if captions is not None:
        check_same_length(images=images, captions=captions)
    per_row = check_int("per_row", per_row, minimum=1)
    ncols = min(per_row, len(images))
    nrows = -(-len(images) // ncols)
    height, width = np.shape(images[0])[:2]
    panel = PAGE_WIDTH_IN / ncols  # inches per frame, its caption above it
    fig, axes = plt.subplots(
        nrows,
        ncols,
        figsize=(PAGE_WIDTH_IN, nrows * (panel * height / width + 0.45) + 0.4 * bool(title)),
        squeeze=False,
        layout="constrained",
    )
    for i, ax in enumerate(axes.flat):
        ax.set_xticks([])
        ax.set_yticks([])
        if i >= len(images):
            ax.remove()  # fig.axes: one per image, in order
            continue
        ax.imshow(images[i][..., ::-1] if bgr else images[i])
        if captions:
            ax.set_title(captions[i], fontsize="small")
    if title:
        fig.suptitle(title)
    return fig


def threshold_player(
    draw: Callable[[plt.Axes, float], None],
    values: Sequence[float],
    *,
    height: float = 3.4,
    start: float | None = None,
    interval_ms: int = 700,
    table: Callable[[float], tuple[Sequence[object], Sequence[Sequence[object]]]] | None = None,
) -> str:
    """A self-contained HTML player with one frame per threshold value.

    ``draw(ax, value)`` draws the frame for one value on a cleared ``ax`` of a figure
    :data:`PAGE_WIDTH_IN` wide and ``height`` high, in :data:`STYLE`. The player opens
    on the frame of ``start`` (one of ``values``; default the first), e.g. the paper's
    value. With ``table``, ``table(value)`` returns ``(header, rows)`` of an HTML table
    shown under the picture for that frame (:func:`berkeley.tables.html_table`: real
    text, which the page wraps and a reader can select). The result is HTML: display it
    with ``IPython.display.HTML``. It needs no kernel, so the static book shows each
    threshold's effect as a scrubbable frame.
    """
    if len(values) == 0:
        raise ValueError("values must hold at least one threshold")
    first = 0 if start is None else _index_of("start", start, values)
    with mpl.rc_context(STYLE):
        fig, ax = plt.subplots(figsize=(PAGE_WIDTH_IN, height), layout="constrained")

    def frame(i: int) -> None:
        with mpl.rc_context(STYLE):
            ax.clear()
            draw(ax, values[i])
            _keep_tick_size([ax, *ax.child_axes])

    below = None if table is None else [html_table(*table(v)) for v in values]
    return frame_player(fig, frame, len(values), interval_ms=interval_ms, start=first, below=below)


def either_side(grid: Sequence[float], points: Sequence[float], step: float = 0.01) -> list[float]:
    """A player's values: ``grid`` and, for each of ``points``, the multiple of ``step``
    at or just below it and the one above, sorted, each once (rounded to ``step``): the
    frames on both sides of a value where the picture changes (a feature's r, where the
    r-threshold stops selecting it).

    >>> either_side([0.1, 0.5], [0.4712, 0.49])
    [0.1, 0.47, 0.48, 0.49, 0.5]
    """
    digits = max(0, -int(np.floor(np.log10(step))))
    values = {round(float(v), digits) for v in grid}
    for point in as_finite_1d("points", points):
        below = np.floor(point / step + 1e-9) * step
        values |= {round(float(below), digits), round(float(below) + step, digits)}
    return sorted(values)


#: the columns of :func:`selections_side_by_side`
SIDE_BY_SIDE_HEADER = ("feature", "paper: r", "paper: verdict", "ours: r", "ours: verdict")


def selections_side_by_side(
    theirs: SelectionResult, ours: SelectionResult
) -> tuple[tuple[str, ...], list[list[str]]]:
    """``(header, rows)`` of two selections (:class:`berkeley.selection.SelectionResult`
    of the same features), one row per feature: its r and verdict with the reason
    (``FeatureRow.reason``) on the paper's numbers, then on ours."""
    if [r.id for r in theirs.rows] != [r.id for r in ours.rows]:
        raise ValueError("theirs and ours must rate the same features, in the same order")
    rows = []
    for paper_row, our_row in zip(theirs.rows, ours.rows, strict=True):
        cells = []
        for row in (paper_row, our_row):
            verdict = "selected" if row.selected else "not selected"
            cells += [row.cells()[3], f"{verdict}: {row.reason}"]
        rows.append([f"{our_row.id} {our_row.name}", *cells])
    return SIDE_BY_SIDE_HEADER, rows


def _index_of(name: str, value: float, values: Sequence[float]) -> int:
    """Where ``value`` is in ``values`` (to 1e-9), or a ValueError naming ``name``."""
    near = [i for i, v in enumerate(values) if abs(float(v) - float(value)) <= 1e-9]
    if not near:
        raise ValueError(f"{name} must be one of the values {list(values)!r}, got {value!r}")
    return near[0]


# The stylesheet link that matplotlib's HTML animation template starts with.
_FONT_AWESOME_LINK = re.compile(
    r"<link\b[^>]*href=[\"']https?://[^\"']*/font-awesome/[^\"']*[\"'][^>]*>\s*",
    re.IGNORECASE,
)
_PLAYER_ID = re.compile(r'id="_anim_img(\w+)"')
#: the class of the per-frame text under a player's picture
FRAME_TEXT_CLASS = "berkeley-frame-text"
# After matplotlib's player is made (its own setTimeout), open it on a frame and show
# each frame's text with it. {id}: the player's, {start}: the frame to open on.
_PLAYER_SCRIPT = """<script>
(function() {{
  setTimeout(function() {{
    var anim = window["anim{id}"];
    var texts = document.querySelectorAll('[data-player="{id}"] > .{cls}');
    var plain = anim.set_frame;
    anim.set_frame = function(frame) {{
      plain.call(this, frame);
      texts.forEach(function(text, i) {{ text.hidden = (i !== frame); }});
    }};
    anim.set_frame({start});
  }}, 0);
}})();
</script>"""


def frame_player(
    fig: plt.Figure,
    draw: Callable[[int], None],
    n_frames: int,
    *,
    interval_ms: int = 700,
    start: int = 0,
    below: Sequence[str] | None = None,
) -> str:
    """A self-contained HTML player of ``n_frames`` frames of ``fig``; closes ``fig``.

    ``draw(k)`` draws frame ``k`` (``0 <= k < n_frames``) on the figure's axes. The
    player opens on frame ``start``; ``below`` holds one HTML fragment per frame, shown
    under the picture with its frame (a table, a line of text). The result is
    matplotlib's ``to_jshtml`` without its Font Awesome link to a CDN (see the module's
    docstring), and a short script of ours: display it with ``IPython.display.HTML``.
    """
    if isinstance(n_frames, bool) or not isinstance(n_frames, int) or n_frames < 1:
        plt.close(fig)
        raise ValueError(f"n_frames must be a positive int, got {n_frames!r}")
    start = check_int("start", start, minimum=0, maximum=n_frames - 1)
    if below is not None and len(below) != n_frames:
        plt.close(fig)
        raise ValueError(f"below must hold one fragment per frame ({n_frames}), got {len(below)}")
    try:
        player = _FONT_AWESOME_LINK.sub("", _drawn_frames(fig, draw, n_frames, interval_ms))
    finally:
        plt.close(fig)
    found = _PLAYER_ID.search(player)
    if found is None:
        raise RuntimeError("matplotlib's HTMLWriter made a player without an id")
    key = found[1]
    texts = [
        f'<div class="{FRAME_TEXT_CLASS}"{"" if k == start else " hidden"}>{fragment}</div>'
        for k, fragment in enumerate(below or [])
    ]
    script = _PLAYER_SCRIPT.format(id=key, start=start, cls=FRAME_TEXT_CLASS)
    return f'{player}<div data-player="{key}">{"".join(texts)}</div>{script}'


def _drawn_frames(
    fig: plt.Figure, draw: Callable[[int], None], n_frames: int, interval_ms: int
) -> str:
    """matplotlib's HTML player (``HTMLWriter``, the writer of ``to_jshtml``) of the
    frames ``draw`` makes, each drawn once. ``FuncAnimation`` drew each frame three
    times (its own draw, an idle redraw, the frame's PNG); the layout (constrained) is
    computed on the first frame and kept for the others, whose axes are redrawn in place."""
    # a rate in frames per second, not only a whole one: HTMLWriter shows each frame
    # for 1000 / fps ms, interval_ms exactly
    rate = 1000 / interval_ms
    writer = HTMLWriter(fps=rate, embed_frames=True, default_mode="once")  # type: ignore[arg-type]
    with tempfile.TemporaryDirectory() as folder:
        path = Path(folder) / "player.html"
        with writer.saving(fig, path, dpi=fig.dpi):
            for k in range(n_frames):
                draw(k)
                writer.grab_frame()
                fig.set_layout_engine("none")  # the first frame's layout, for every frame
        return path.read_text()


#: the environment variable the book build sets: its notebooks run for a static page
STATIC_PAGE_ENV = "BERKELEY_STATIC_PAGE"
#: what a notebook in JupyterLab shows where the book has a player
IN_THE_BOOK = (
    "<p><i>The book shows a player here: the frames of the slider above, for a page "
    "without a kernel. With a kernel the slider above redraws; nothing is drawn here "
    f"(the book build sets <code>{STATIC_PAGE_ENV}=1</code>).</i></p>"
)


def on_static_page() -> bool:
    """Whether this kernel runs a notebook for the static book (:data:`STATIC_PAGE_ENV`
    is ``"1"``), where no kernel will be there to redraw a slider."""
    return os.environ.get(STATIC_PAGE_ENV) == "1"


def book_player(make: Callable[[], str]) -> HTML:
    """``IPython.display.HTML`` of the player ``make()`` builds, on a static page
    (:func:`on_static_page`); elsewhere one line (:data:`IN_THE_BOOK`), and ``make``
    is never called: in JupyterLab the live slider does the player's work."""
    from IPython.display import HTML

    return HTML(make() if on_static_page() else IN_THE_BOOK)


#: under a live widget: what a moved control that redraws nothing means
RESTART_NOTE = (
    "<small>Moved a control and nothing redraws? After a kernel restart (or on a page "
    "opened with saved output) these controls are no longer connected to Python: run "
    "this cell again.</small>"
)


def live(function: Callable[..., None], /, **controls: Any) -> ipywidgets.VBox:
    """``ipywidgets.interactive(function, **controls)`` with :data:`RESTART_NOTE` under
    it, as one widget to display."""
    import ipywidgets as widgets

    interactive = widgets.interactive(function, **controls)
    return widgets.VBox([interactive, widgets.HTML(RESTART_NOTE)])


# --- Figure 1: the paper's architecture as the library's modules -------------------------

# Each box: (x, y) of its centre (inches on the figure's page-wide axes), label, the
# library object that does it (its module is shown, read from the code), kind ("info"
# rounded, "process" square, as in the paper). Four columns and three rows: the vision
# path along the top, the touch path under it, the learning loop back to the world.
_COLUMNS, _ROWS = (0.8, 2.65, 4.5, 6.35), (2.75, 1.55, 0.35)
FIGURE1_BOXES: dict[str, tuple[float, float, str, str, str]] = {
    "image": (_COLUMNS[0], _ROWS[0], "camera image", "berkeley.cameras.PinholeCamera", "info"),
    "blobs": (
        _COLUMNS[1],
        _ROWS[0],
        "blob features\nf1..f9",
        "berkeley.features.blob_features",
        "info",
    ),
    "select": (
        _COLUMNS[2],
        _ROWS[0],
        "feature selection\neq. (1)",
        "berkeley.selection.select_features",
        "process",
    ),
    "chimerge": (
        _COLUMNS[3],
        _ROWS[0],
        "ChiMerge\neq. (2)",
        "berkeley.chimerge.ChiMerge",
        "process",
    ),
    "touch": (_COLUMNS[1], _ROWS[1], "touch\n(16 sensors)", "berkeley.bumper.Bumper", "info"),
    "stimulus": (
        _COLUMNS[2],
        _ROWS[1],
        "discounted stimulus\ns_t = 0.9^t",
        "berkeley.stimulus.discounted_stimulus",
        "process",
    ),
    "states": (
        _COLUMNS[3],
        _ROWS[1],
        "states\n(intervals of f3)",
        "berkeley.states.IntervalStates",
        "info",
    ),
    "qlearn": (
        _COLUMNS[3],
        _ROWS[2],
        "Q-learning\neq. (3)",
        "berkeley.qlearning.QLearner",
        "process",
    ),
    "action": (_COLUMNS[1], _ROWS[2], "action a1..a5", "berkeley.robot.action_motion", "info"),
}
# The world: one tall box in the first column, under the image, and the objects whose
# modules it names.
FIGURE1_WORLD = (
    "world\n(field, walls,\nball, robot)",
    ("berkeley.world.World", "berkeley.env.BallReachEnv"),
)
# Arrows: (from, to, label on the arrow)
FIGURE1_ARROWS: tuple[tuple[str, str, str], ...] = (
    ("world", "image", ""),
    ("image", "blobs", ""),
    ("blobs", "select", ""),
    ("select", "chimerge", "f3"),
    ("chimerge", "states", "bounds"),
    ("states", "qlearn", ""),
    ("world", "touch", ""),
    ("touch", "stimulus", ""),
    ("stimulus", "select", "r"),
    ("stimulus", "chimerge", "classes"),
    ("qlearn", "action", ""),
    ("action", "world", ""),
)
_HALF_W, _HALF_H = 0.78, 0.38  # half the size of a box (inches)
# the world's box: centre and half sizes, over the second and third rows
_WORLD = (_COLUMNS[0], (_ROWS[1] + _ROWS[2]) / 2, 0.62, (_ROWS[1] - _ROWS[2]) / 2 + _HALF_H)
_LABEL_PT, _MODULE_PT = 10.0, 9.0  # a box's label, its module's file
_FIGURE1_WIDTH = 7.2  # the axes' width in its units (about inches: it fills the page)


def module_file(path: str) -> str:
    """The file of the module that defines a library object, relative to the package,
    e.g. ``"states.py"`` for ``"berkeley.states.IntervalStates"`` and
    ``"cameras/pinhole.py"`` for ``"berkeley.cameras.PinholeCamera"`` (the defining
    module, even when ``path`` goes through a module that only imports the object)."""
    module_name, _, attribute = path.rpartition(".")
    obj = getattr(importlib.import_module(module_name), attribute)
    module = inspect.getmodule(obj)
    if module is None:
        raise ValueError(f"path must name an object defined in a module, got {path!r}")
    defining = module.__name__.removeprefix("berkeley.")
    return defining.replace(".", "/") + ".py"


@styled
def figure1_modules(ax: plt.Axes | None = None) -> plt.Figure:
    """The paper's Figure 1 (the loop of information and processing), each box naming the
    ``berkeley`` module that does it."""
    fig, ax = _axes(ax, height=4.1)
    x, y, half_w, half_h = _WORLD
    _box(ax, x, y, half_w, half_h, "process")
    world_label, world_objects = FIGURE1_WORLD
    world_modules = "\n".join(module_file(p) for p in world_objects)
    _box_text(ax, x, y + 0.2, world_label, world_modules, gap=0.62)
    for x, y, label, path, kind in FIGURE1_BOXES.values():
        _box(ax, x, y, _HALF_W, _HALF_H, kind)
        _box_text(ax, x, y, label, module_file(path))
    for a, b, label in FIGURE1_ARROWS:
        start, end = _arrow_ends(a, b)
        arrow = {"arrowstyle": "-|>", "color": "0.25", "lw": 1.2, "shrinkA": 0, "shrinkB": 0}
        ax.annotate("", xy=end, xytext=start, arrowprops=arrow)
        if label:  # above a level arrow, right of one that climbs or falls
            level = abs(end[1] - start[1]) < 1e-9
            middle = ((start[0] + end[0]) / 2, (start[1] + end[1]) / 2)
            at = (middle[0], middle[1] + 0.04) if level else (middle[0] + 0.08, middle[1])
            ha, va = ("center", "bottom") if level else ("left", "top")
            ax.text(*at, label, color="C3", style="italic", ha=ha, va=va)
    walk = module_file("berkeley.experiment.run_experiment")
    ax.text(
        (_COLUMNS[1] + _COLUMNS[3]) / 2,
        _ROWS[2] + 0.06,
        "the action drives\nthe robot's wheels",
        color="0.35",
        ha="center",
        va="bottom",
        fontsize="small",
    )
    ax.text(
        _FIGURE1_WIDTH / 2,
        -0.2,
        f"A random walk ({walk}) collects the data of eqs. 1 and 2.",
        color="0.35",
        ha="center",
        va="top",
        fontsize="small",
    )
    ax.set(xlim=(0, _FIGURE1_WIDTH), ylim=(-0.55, _ROWS[0] + _HALF_H + 0.05), aspect="equal")
    ax.axis("off")
    ax.set_title(
        "The paper's Figure 1 as berkeley's modules\n(rounded: information, square: processing)"
    )
    return fig


def _on_edge(
    centre: tuple[float, float], towards: tuple[float, float], half: tuple[float, float]
) -> tuple[float, float]:
    """Where the line from a box's centre towards a point leaves the box (half sizes
    ``half``)."""
    dx, dy = towards[0] - centre[0], towards[1] - centre[1]
    t = min(half[0] / abs(dx) if dx else np.inf, half[1] / abs(dy) if dy else np.inf)
    return centre[0] + t * dx, centre[1] + t * dy


def _arrow_ends(a: str, b: str) -> tuple[tuple[float, float], tuple[float, float]]:
    """The two ends of the arrow from box ``a`` to box ``b``. An arrow to or from the
    world runs straight from the other box: vertically when that box is above the world,
    else horizontally."""
    centre = {name: box[:2] for name, box in FIGURE1_BOXES.items()}
    half = (_HALF_W, _HALF_H)
    if "world" not in (a, b):
        return _on_edge(centre[a], centre[b], half), _on_edge(centre[b], centre[a], half)
    other = centre[b if a == "world" else a]
    wx, wy, whw, whh = _WORLD
    if abs(other[0] - wx) < whw:  # above the world: a vertical arrow
        at_world, at_other = (other[0], wy + whh), _on_edge(other, (other[0], wy), half)
    else:
        at_world, at_other = (wx + whw, other[1]), _on_edge(other, (wx, other[1]), half)
    return (at_world, at_other) if a == "world" else (at_other, at_world)


def _box(ax: plt.Axes, x: float, y: float, half_w: float, half_h: float, kind: str) -> None:
    style = "round,pad=0,rounding_size=0.15" if kind == "info" else "square,pad=0"
    face = "#e8f1fb" if kind == "info" else "#fdf1e3"
    corner = (x - half_w, y - half_h)
    ax.add_patch(
        FancyBboxPatch(
            corner, 2 * half_w, 2 * half_h, boxstyle=style, facecolor=face, edgecolor="0.3", lw=1.2
        )
    )


def _box_text(ax: plt.Axes, x: float, y: float, label: str, module: str, gap: float = 0.27) -> None:
    ax.text(x, y + 0.08, label, ha="center", va="center", fontsize=_LABEL_PT)
    ax.text(
        x,
        y + 0.08 - gap,
        module,
        ha="center",
        va="center",
        fontsize=_MODULE_PT,
        color="0.35",
        family="monospace",
    )


def _axes(ax: plt.Axes | None, height: float) -> tuple[plt.Figure, plt.Axes]:
    """``ax`` and its figure (the whole one, where ``ax`` is on a subfigure), or a new
    page-wide figure ``height`` inches high."""
    if ax is not None:
        fig = ax.figure
        return (fig if isinstance(fig, plt.Figure) else fig.figure), ax
    fig, ax = plt.subplots(figsize=(PAGE_WIDTH_IN, height), layout="constrained")
    return fig, ax


@styled
def steps_profiles(
    profiles: Mapping[str, tuple[np.ndarray, np.ndarray, np.ndarray]],
    paper_r: Mapping[str, float],
    *,
    titles: Mapping[str, str] | None = None,
    ncols: int = 2,
) -> plt.Figure:
    """Each feature's mean against the steps before the touch (t = 0 is the touching
    action's frame), with the sign Table 3 gives it: the mechanism behind each r.

    ``profiles`` maps a feature id to ``(t, mean, sem)`` from
    :func:`berkeley.fidelity.steps_profile`; ``paper_r`` to the paper's r.
    """
    names = list(profiles)
    nrows = -(-len(names) // ncols)
    fig, axes = plt.subplots(
        nrows, ncols, figsize=(PAGE_WIDTH_IN, 2.4 * nrows), layout="constrained", squeeze=False
    )
    for ax, name in zip(np.ravel(axes), names, strict=False):
        t, mean, sem = profiles[name]
        ax.fill_between(t, mean - sem, mean + sem, alpha=0.3)
        ax.plot(t, mean, marker=".")
        ax.invert_xaxis()  # time runs left to right, toward the touch
        r = paper_r[name]
        trend = "rises" if r > 0 else "falls"
        label = (titles or {}).get(name, name)
        ax.set_title(f"{label}: paper r {r:+.2f} ({trend})")
        ax.set_xlabel("steps before the touch t")
    for ax in np.ravel(axes)[len(names) :]:
        ax.axis("off")
    return fig


@styled
def pareto_plot(
    rows: Sequence[Mapping[str, Any]],
    front: Sequence[Mapping[str, Any]],
    keys: tuple[str, str],
    *,
    group: str = "model",
    chosen: Mapping[str, Any] | None = None,
    ax: plt.Axes | None = None,
) -> plt.Figure:
    """Every screened world by its two shortfalls (0 = every target met), coloured by
    ``group``, with the Pareto front as a line and the chosen world ringed."""
    fig, ax = _axes(ax, height=4.2)
    a, b = keys
    for value in sorted({str(row[group]) for row in rows}):
        mine = [row for row in rows if str(row[group]) == value]
        ax.scatter([r[a] for r in mine], [r[b] for r in mine], s=14, alpha=0.6, label=value)
    ax.plot([r[a] for r in front], [r[b] for r in front], "k-", lw=1, label="Pareto front")
    if chosen is not None:
        ax.scatter([chosen[a]], [chosen[b]], s=160, facecolors="none", edgecolors="r", lw=2,
                   label="chosen")  # fmt: skip
    ax.set_xscale("symlog", linthresh=0.1)
    ax.set_yscale("symlog", linthresh=0.1)
    ax.set_xlabel(a.replace("_", " "))
    ax.set_ylabel(b.replace("_", " "))
    ax.legend()
    return fig


# --- Figure 4, the merges behind it, and the intervals against the examples -------------


def log_bins(values: np.ndarray, n: int = 50) -> np.ndarray:
    """Histogram edges for a feature that spans orders of magnitude (an area in px):
    one bin for 0 (the colour out of view), then ``n`` bins of equal width on a log axis
    from 1 to the largest value + 1.

    Examples
    --------
    >>> log_bins(np.array([0.0, 99.0]), n=2).tolist()
    [0.0, 1.0, 10.0, 100.0]
    """
    values = as_finite_1d("values", values)
    n = check_int("n", n, minimum=1)
    top = max(float(values.max()), 0.0) + 1 if len(values) else 2.0
    return np.concatenate([[0.0], np.geomspace(1, top, n + 1)])


@styled
def figure4(
    values: np.ndarray,
    classes: np.ndarray,
    bounds: Sequence[float] | np.ndarray | None = None,
    *,
    title: str = "Figure 4 on our data, significance 0.95",
    feature_name: str = "f3, red area",
    ax: plt.Axes | None = None,
) -> plt.Figure:
    """The paper's Figure 4 for an area feature: :func:`stimulus_histogram` on
    :func:`log_bins`, on a log axis that keeps 0 (the ball out of view) in its own bin."""
    bins = log_bins(values)
    fig = stimulus_histogram(values, classes, bounds, bins=bins, ax=ax, title=title)
    ax = fig.axes[0] if ax is None else ax
    ax.set_xscale("symlog", linthresh=1)
    ax.set_xlim(0, bins[-1])
    ax.set_xlabel(f"{feature_name} (px; log scale; 0, where present: out of view)")
    return fig


@styled
def merge_step(ax: plt.Axes, history: MergeHistory, step: int, threshold: float) -> None:
    """One state of ChiMerge's merging (eq. 2): the class counts of every interval as
    stacked bars, the pair merged next ringed, each adjacent pair's chi2 above it.

    ``history`` is a :class:`berkeley.chimerge.MergeHistory` (``result.merges``); on a
    history that goes on past ``threshold`` (merged down to one interval),
    ``step = history.merges_at(threshold)`` shows where ChiMerge stops at it.
    """
    step = check_int("step", step, minimum=0, maximum=len(history))
    state = history.state(step)
    k = len(state.bounds)
    bottom = stacked_bars(ax, np.arange(k) - 0.4, np.arange(k) + 0.4, state.counts)
    if step < len(history) and history[step].chi2 < threshold:
        nxt = history[step]
        i = int(np.searchsorted(state.bounds, nxt.left_bound))
        ax.bar([i, i + 1], bottom[[i, i + 1]], width=0.9, fill=False, edgecolor="C3", lw=2)
        verdict = f"next: merge at chi2 = {nxt.chi2:.2f} < {threshold:.2f}"
    else:  # the end of the history, or (on a longer one) where this threshold stops
        verdict = f"stop: every chi2 >= {threshold:.2f}"
    if k <= 16:  # what the page's width holds at 9 pt
        _label_pairs(ax, state, bottom.max(), threshold)
    else:
        ax.set_xticks([])
    ax.set_ylim(0, bottom.max() * 1.12)
    ax.set_xlabel("interval (its lower bound of f3, red area in px)")
    ax.set_ylabel("examples")
    ax.set_title(f"after {step} of {len(history)} merges: {k} intervals\n{verdict}")


def _label_pairs(ax: plt.Axes, state: Snapshot, top: float, threshold: float) -> None:
    """Each adjacent pair's chi2 between its bars (red below the threshold), bounds below."""
    for i, value in enumerate(state.chi2):
        colour = "C3" if value < threshold else "k"
        ax.text(i + 0.5, top * 1.02, f"{value:.1f}", ha="center", fontsize="small", color=colour)
    ticks = [f"{b:g}" for b in state.bounds]
    ax.set_xticks(np.arange(len(ticks)), ticks, rotation=90)


@styled
def intervals_vs_examples(
    sizes: Sequence[int],
    counts: Sequence[Sequence[int]],
    paper_point: tuple[int, int] | None = None,
    *,
    ax: plt.Axes | None = None,
) -> plt.Figure:
    """ChiMerge's interval count against the number of examples it sees: per size the
    mean over its samples, with bars from the fewest to the most; the paper's Table 4 as
    a star (``paper_point = (examples, intervals)``)."""
    examples = as_finite_1d("sizes", sizes)
    if len(counts) != len(examples) or any(len(c) == 0 for c in counts):
        raise ValueError(f"counts must hold one non-empty list per size, got {counts!r}"[:300])
    mean = np.array([np.mean(c) for c in counts])
    low, high = np.array([min(c) for c in counts]), np.array([max(c) for c in counts])
    fig, ax = _axes(ax, height=3.6)
    label = "ours: mean, min and max over samples" if max(map(len, counts)) > 1 else "ours"
    ax.errorbar(examples, mean, yerr=[mean - low, high - mean], fmt="o-", capsize=3, label=label)
    if paper_point is not None:
        ax.plot(*paper_point, "*", ms=14, color="C3", label="the paper (Table 4)")
    ax.set_xscale("log")
    ax.set_xlabel("examples given to ChiMerge (frames, log scale)")
    ax.set_ylabel("intervals at significance 0.95")
    ax.set_title("ChiMerge keeps more intervals the more examples it sees")
    ax.legend()
    return fig


# --- Figure 5: a learned reaching series -----------------------------------------------


@styled
def figure5(
    top: np.ndarray,
    extent: tuple[float, float, float, float],
    frames: Sequence[np.ndarray],
    steps: Sequence[int],
    title: str,
) -> plt.Figure:
    """The paper's Figure 5: a reaching series from above (RGB image ``top`` of the field
    spanning ``extent`` in m, as :func:`berkeley.topdown.extent` gives it) beside the
    camera's view (RGB ``frames``) at ``steps``."""
    check_same_length(frames=frames, steps=steps)
    n = max(len(frames), 1)
    frame_height = (
        PAGE_WIDTH_IN / n * np.shape(frames[0])[0] / np.shape(frames[0])[1] if frames else 0
    )
    fig = plt.figure(figsize=(PAGE_WIDTH_IN, 3.4 + frame_height + 0.6), layout="constrained")
    grid = fig.add_gridspec(2, n, height_ratios=(3.4, frame_height + 0.3))
    ax = fig.add_subplot(grid[0, :])
    ax.imshow(top, extent=extent)
    ax.set(xlabel="x (m)", ylabel="y (m)")
    ax.set_title("from above: the path to the ball; below, what the camera saw")
    fig.suptitle(title)
    for k, (step, frame) in enumerate(zip(steps, frames, strict=True)):
        axk = fig.add_subplot(grid[1, k])
        axk.imshow(frame)
        axk.set_title(f"step {step}", fontsize="small")
        axk.axis("off")
    return fig


# --- the selection rule (eq. 1) on the paper's numbers and ours --------------------------

#: the colour of a bar: :attr:`berkeley.selection.FeatureRow.status` says why
STATUS_COLOURS = {"selected": "C2", "low variation": "C1", "r too low": "0.8"}


@styled
def selection_bars(
    theirs: SelectionResult,
    ours: SelectionResult,
    *,
    names: Sequence[str] | None = None,
    ax: plt.Axes | None = None,
) -> plt.Figure:
    """Two selections side by side, one pair of bars per feature (the paper's hatched):
    each feature's r (eq. 1; an undefined r as 0), coloured by why it is (not) selected,
    with the rule's r-threshold as a dashed line (both signs in ``"absolute"`` mode).

    ``theirs`` and ``ours`` are :class:`berkeley.selection.SelectionResult` of the same
    features and rule, e.g. from ``select_from_summary`` and ``select_features``.
    """
    if [r.id for r in theirs.rows] != [r.id for r in ours.rows]:
        raise ValueError("theirs and ours must rate the same features, in the same order")
    fig, ax = _axes(ax, height=3.8)
    x = np.arange(len(ours.rows))
    for offset, result, hatch in ((-0.2, theirs, "//"), (0.2, ours, "")):
        heights = [0.0 if np.isnan(row.r) else row.r for row in result.rows]
        colours = [STATUS_COLOURS[row.status] for row in result.rows]
        ax.bar(x + offset, heights, width=0.4, color=colours, hatch=hatch, edgecolor="k", lw=0.5)
    threshold, mode = ours.r_threshold, ours.mode
    for sign in (1, -1) if mode == "absolute" else (1,):
        ax.axhline(sign * threshold, color="C3", ls="--")
    ax.axhline(0, color="k", lw=0.8)
    labels = names or [row.name for row in ours.rows]
    ticks = [_two_lines(row.id, label) for row, label in zip(ours.rows, labels, strict=True)]
    ax.set_xticks(x, ticks)
    ax.set_ylim(-1, 1)
    ax.set_ylabel("Pearson r with the stimulus")
    ax.set_title(
        f"r-threshold {threshold:.2f} ({mode}): paper keeps {theirs.selected or 'none'}, "
        f"ours {ours.selected or 'none'}"
    )
    handles = [Patch(facecolor=c, edgecolor="k", label=s) for s, c in STATUS_COLOURS.items()]
    handles += [
        Patch(facecolor="w", edgecolor="k", hatch="//", label="paper"),
        Patch(facecolor="w", edgecolor="k", label="ours"),
    ]
    ax.legend(handles=handles, ncol=3, loc="lower left")
    return fig


# --- the world's geometry: the camera from the side, a touch from above -------------------


@styled
def camera_side_view(
    config: WorldConfig,
    vfov_deg: float,
    balls: Mapping[str, float],
    *,
    reach: float = 2.2,
    ax: plt.Axes | None = None,
) -> plt.Figure:
    """The camera's vertical field of view from the side (robot frame, m): its edges
    dashed, its optical axis dotted, the robot and balls at ``balls`` (label -> x of the
    ball's centre ahead of the robot's centre, e.g. :func:`berkeley.world.ball_ahead`)."""
    cam, radius = config.camera, config.ball.radius
    fig, ax = _axes(ax, height=2.6)
    half, tilt = np.radians(vfov_deg / 2), np.radians(cam.tilt_deg)
    for angle, style in ((tilt - half, "--"), (tilt, ":"), (tilt + half, "--")):
        # a ray pitched down by `angle`, drawn until it meets the floor or leaves the plot
        run = reach if angle <= 0 else min(reach, cam.height / np.tan(angle))
        ends = ([cam.forward, cam.forward + run], [cam.height, cam.height - run * np.tan(angle)])
        ax.plot(*ends, style, color="0.3", lw=1)
    ax.axhline(0, color="green", lw=3)
    front = config.robot.length / 2
    ax.add_patch(plt.Rectangle((-front, 0.02), 2 * front, cam.height - 0.02, fc="0.35"))
    ax.plot(cam.forward, cam.height, "o", color="k")
    for label, x in balls.items():
        ax.add_patch(plt.Circle((x, radius), radius, fc="red", alpha=0.6))
        ax.text(x, 2 * radius + 0.02, label, ha="center", fontsize="small")
    ax.set(xlim=(-0.3, reach), ylim=(-0.05, 0.65), aspect="equal")
    ax.set(xlabel="ahead of the robot's centre (m)", ylabel="height (m)")
    ax.set_title("Side view: the camera's field of view (dashed), its axis (dotted)")
    return fig


@styled
def bumper_touch(ax: plt.Axes, config: WorldConfig, bumper: Bumper, touch: Touch) -> None:
    """One contact from above (Figure 3): the robot at the moment of the touch, every
    sensor of its bumper (the fired ones red and thicker) and the ball.

    ``bumper`` is a :class:`berkeley.bumper.Bumper`, ``touch`` one of its
    :class:`berkeley.bumper.Touch` (``world.touches``).
    """
    ax.add_patch(Polygon(robot_outline(config, touch.pose), fc="0.3", ec="k"))
    for j in range(bumper.n_sensors):
        ends = np.array(bumper.span(touch.pose, j, j))
        hit = touch.first <= j <= touch.last
        colour, width = ("red", 5) if hit else ("orange", 3)
        ax.plot(ends[:, 0], ends[:, 1], color=colour, lw=width, solid_capstyle="butt")
    ax.add_patch(plt.Circle(touch.ball_xy, config.ball.radius, fc="red", alpha=0.5))
    x, y = np.mean(bumper.span(touch.pose, 0, bumper.n_sensors - 1), axis=0)  # mid front
    ax.set(xlim=(x - 0.25, x + 0.3), ylim=(y - 0.27, y + 0.27), aspect="equal")
    ax.set(xlabel="x (m)", ylabel="y (m)")
    ax.set_title(f"fired {touch.first}..{touch.last}")
