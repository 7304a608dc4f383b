"""Figures. The algorithms return data; every picture is drawn here.

Each function takes plain arrays (or the library's result objects), draws on a given
matplotlib ``Axes`` (or a new figure) and returns the figure, so notebooks and
``berkeley reproduce`` share one drawing of each of the paper's figures.

:func:`threshold_player` is the static book's stand-in for a slider: without a kernel a
slider cannot redraw, so it renders one frame per threshold value into a self-contained
HTML player (matplotlib's ``to_jshtml``); :func:`frame_player` does the same for any
sequence of frames. Both leave out the Font Awesome stylesheet that matplotlib links from
a CDN for the player's button icons: JupyterLab and the book's theme ship Font Awesome
themselves, and a page of the course loads nothing from another host.
"""

from __future__ import annotations

import importlib
import inspect
import re
from collections.abc import Callable, Mapping, Sequence

import matplotlib.pyplot as plt
import numpy as np
from matplotlib.animation import FuncAnimation
from matplotlib.patches import FancyBboxPatch, Patch, Polygon

from berkeley._validate import as_finite_1d, check_int, check_same_length
from berkeley.stimulus import N_CLASSES
from berkeley.topdown import robot_outline

CLASS_COLOURS = plt.get_cmap("viridis")(np.linspace(0, 1, N_CLASSES))


def stimulus_histogram(
    values: np.ndarray,
    classes: np.ndarray,
    bounds: Sequence[float] | None = None,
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
    fig, ax = _axes(ax, figsize=(9, 4))
    edges = np.histogram_bin_edges(values, bins=bins)
    stacks = [values[classes == k] for k in range(1, N_CLASSES + 1)]
    ax.hist(stacks, bins=edges, stacked=True, color=CLASS_COLOURS, label=_class_labels())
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
    ax.legend(title="stimulus class", ncol=2, fontsize="small", loc="upper right")
    return fig


def _class_labels() -> list[str]:
    ends = [")"] * (N_CLASSES - 1) + ["]"]
    return [f"{k}: [{(k - 1) / 10:.1f}, {k / 10:.1f}{ends[k - 1]}" for k in range(1, N_CLASSES + 1)]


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
    fig, ax = _axes(ax, figsize=(9, 3.5))
    x = np.arange(len(keys))
    ax.bar(x - 0.2, theirs, width=0.4, label="paper", color="0.6")
    ax.bar(x + 0.2, mine, width=0.4, label="ours", color="C0")
    ax.set_xticks(x, [f"{k}\n{names[k]}" if names else k for k in keys], fontsize="small")
    ax.axhline(0, color="k", lw=0.8)
    ax.set_ylabel(ylabel)
    ax.set_title(title)
    ax.legend()
    return fig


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
    fig, ax = _axes(ax, figsize=(8, 3.5))
    for name, outcome in outcomes.items():
        w = min(window, len(outcome))
        smooth = np.convolve(outcome, np.ones(w) / w, mode="valid")
        ax.plot(np.arange(w, len(outcome) + 1), smooth, label=name)
    ax.set_xlabel("episode")
    ax.set_ylabel(ylabel)
    ax.set_title(title)
    ax.legend()
    return fig


def image_row(
    images: Sequence[np.ndarray],
    captions: Sequence[str] | None = None,
    *,
    bgr: bool = True,
    title: str | None = None,
) -> plt.Figure:
    """Camera frames side by side (OpenCV BGR by default)."""
    if len(images) == 0:
        raise ValueError("images must hold at least one image")
    if captions is not None:
        check_same_length(images=images, captions=captions)
    fig, axes = plt.subplots(1, len(images), figsize=(2.2 * len(images), 2.2), squeeze=False)
    for i, (ax, image) in enumerate(zip(axes[0], images, strict=True)):
        ax.imshow(image[..., ::-1] if bgr else image)
        ax.set_xticks([])
        ax.set_yticks([])
        if captions:
            ax.set_title(captions[i], fontsize="small")
    if title:
        fig.suptitle(title)
    fig.tight_layout()
    return fig


def threshold_player(
    draw: Callable[[plt.Axes, float], None],
    values: Sequence[float],
    *,
    figsize: tuple[float, float] = (8, 3.5),
    interval_ms: int = 700,
    table: Callable[[float], tuple[Sequence[object], Sequence[Sequence[object]]]] | None = None,
) -> str:
    """A self-contained HTML player with one frame per threshold value.

    ``draw(ax, value)`` draws the frame for one value on a cleared ``ax``. With ``table``,
    ``table(value)`` returns ``(header, rows)`` of a table drawn under the plot in the
    same frame (:func:`draw_table`), so the frame shows the table the live widget prints
    (a frame is an image: the table is drawn, never raw Markdown); ``figsize`` is then
    the plot's, and the figure grows by the table's height. The result is HTML
    (matplotlib's ``to_jshtml``): display it with ``IPython.display.HTML``. It needs no
    kernel, so the static book shows each threshold's effect as a scrubbable frame.
    """
    if len(values) == 0:
        raise ValueError("values must hold at least one threshold")
    if table is None:
        fig, ax = plt.subplots(figsize=figsize, layout="constrained")
        below = None
    else:
        n_rows = len(table(values[0])[1]) + 1
        table_height = 0.25 * n_rows + 0.3
        fig, (ax, below) = plt.subplots(
            2,
            1,
            figsize=(figsize[0], figsize[1] + table_height),
            height_ratios=(figsize[1], table_height),
            layout="constrained",
        )

    def frame(i: int) -> None:
        ax.clear()
        draw(ax, values[i])
        if below is not None:
            below.clear()
            draw_table(below, *table(values[i]))

    return frame_player(fig, frame, len(values), interval_ms=interval_ms)


def draw_table(
    ax: plt.Axes,
    header: Sequence[object],
    rows: Sequence[Sequence[object]],
    *,
    fontsize: float = 8,
) -> plt.Axes:
    """Draw a table (the cells of :func:`berkeley.tables.markdown_table`) on ``ax``.

    The axes is turned off and filled by the table; the header row is bold on grey.
    Cells are ``str(cell)`` (``None`` empty). Raises ``ValueError`` for a row with
    another number of cells than ``header``.
    """
    header = [str(h) for h in header]
    cells = []
    for i, row in enumerate(rows):
        row = ["" if c is None else str(c) for c in row]
        if len(row) != len(header):
            raise ValueError(
                f"rows[{i}] must have one cell per column of the header ({len(header)}), "
                f"got {len(row)}: {row!r}"
            )
        cells.append(row)
    ax.axis("off")
    drawn = ax.table(cellText=cells or None, colLabels=header, loc="upper center", cellLoc="left")
    drawn.auto_set_font_size(False)
    drawn.set_fontsize(fontsize)
    drawn.auto_set_column_width(list(range(len(header))))
    for (row, _), cell in drawn.get_celld().items():
        if row == 0:
            cell.set_text_props(fontweight="bold")
            cell.set_facecolor("0.9")
    return ax


# The stylesheet link that matplotlib's HTML animation template starts with.
_FONT_AWESOME_LINK = re.compile(
    r"<link\b[^>]*href=[\"']https?://[^\"']*/font-awesome/[^\"']*[\"'][^>]*>\s*",
    re.IGNORECASE,
)


def frame_player(
    fig: plt.Figure, draw: Callable[[int], None], n_frames: int, *, interval_ms: int = 700
) -> str:
    """A self-contained HTML player of ``n_frames`` frames of ``fig``; closes ``fig``.

    ``draw(k)`` draws frame ``k`` (``0 <= k < n_frames``) on the figure's axes. The result
    is matplotlib's ``to_jshtml`` without its Font Awesome link to a CDN (see the module's
    docstring): display it with ``IPython.display.HTML``.
    """
    if isinstance(n_frames, bool) or not isinstance(n_frames, int) or n_frames < 1:
        plt.close(fig)
        raise ValueError(f"n_frames must be a positive int, got {n_frames!r}")
    animation = FuncAnimation(fig, draw, frames=n_frames, interval=interval_ms)
    html = animation.to_jshtml(default_mode="once")
    plt.close(fig)
    return _FONT_AWESOME_LINK.sub("", html)


# --- Figure 1: the paper's architecture as the library's modules -------------------------

# Each box: (x, y) of its centre, label, the library object that does it (its module is
# shown, read from the code), kind ("info" rounded, "process" square, as in the paper).
FIGURE1_BOXES: dict[str, tuple[float, float, str, str, str]] = {
    "image": (3.2, 4.0, "camera image", "berkeley.cameras.PinholeCamera", "info"),
    "blobs": (6.8, 4.0, "blob features\nf1..f9", "berkeley.features.blob_features", "info"),
    "select": (
        10.4,
        4.0,
        "feature selection\neq. (1)",
        "berkeley.selection.select_features",
        "process",
    ),
    "chimerge": (14.0, 4.0, "ChiMerge\neq. (2)", "berkeley.chimerge.ChiMerge", "process"),
    "states": (17.6, 4.0, "states\n(intervals of f3)", "berkeley.states.IntervalStates", "info"),
    "touch": (3.2, 2.0, "touch\n(16 sensors)", "berkeley.bumper.Bumper", "info"),
    "stimulus": (
        8.6,
        2.0,
        "discounted stimulus\ns_t = 0.9^t",
        "berkeley.stimulus.discounted_stimulus",
        "process",
    ),
    "qlearn": (17.6, 2.0, "Q-learning\neq. (3)", "berkeley.qlearning.QLearner", "process"),
    "action": (17.6, 0.0, "action a1..a5", "berkeley.robot.action_motion", "info"),
}
# The world: one tall box on the left, and the objects whose modules it names.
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
_HALF_W, _HALF_H = 1.3, 0.5  # half the size of a box
_WORLD_X, _WORLD_HALF_W = 0.0, 0.9  # the world's box spans y from -0.5 to 4.5


def module_file(path: str) -> str:
    """The file of the module that defines a library object, relative to the package,
    e.g. ``"states.py"`` for ``"berkeley.states.IntervalStates"`` and
    ``"cameras/pinhole.py"`` for ``"berkeley.cameras.PinholeCamera"`` (the defining
    module, even when ``path`` goes through a module that only imports the object)."""
    module_name, _, attribute = path.rpartition(".")
    obj = getattr(importlib.import_module(module_name), attribute)
    defining = inspect.getmodule(obj).__name__.removeprefix("berkeley.")
    return defining.replace(".", "/") + ".py"


def figure1_modules(ax: plt.Axes | None = None) -> plt.Figure:
    """The paper's Figure 1 (the loop of information and processing), each box naming the
    ``berkeley`` module that does it."""
    fig, ax = _axes(ax, figsize=(13, 4.0))
    _box(ax, _WORLD_X, 2.0, _WORLD_HALF_W, 2.5, "process")
    world_label, world_objects = FIGURE1_WORLD
    world_modules = "\n".join(module_file(p) for p in world_objects)
    _box_text(ax, _WORLD_X, 2.3, world_label, world_modules, gap=1.0)
    for x, y, label, path, kind in FIGURE1_BOXES.values():
        _box(ax, x, y, _HALF_W, _HALF_H, kind)
        _box_text(ax, x, y, label, module_file(path))
    for a, b, label in FIGURE1_ARROWS:
        start, end = _arrow_ends(a, b)
        arrow = {"arrowstyle": "-|>", "color": "0.25", "lw": 1.2, "shrinkA": 0, "shrinkB": 0}
        ax.annotate("", xy=end, xytext=start, arrowprops=arrow)
        if label:
            middle = ((start[0] + end[0]) / 2, (start[1] + end[1]) / 2 + 0.12)
            ax.text(
                *middle, label, fontsize=8.5, color="C3", ha="center", va="bottom", style="italic"
            )
    walk = module_file("berkeley.experiment.run_experiment")
    ax.text(
        9.0,
        0.1,
        "the action drives the robot's wheels",
        fontsize=8.5,
        color="0.35",
        ha="center",
        va="bottom",
    )
    ax.text(
        9.0,
        -0.1,
        f"(a random walk, {walk}, collects the data of eqs. 1 and 2)",
        fontsize=8,
        color="0.45",
        ha="center",
        va="top",
    )
    ax.set(xlim=(-1.0, 19.0), ylim=(-0.6, 4.6), aspect="equal")
    ax.axis("off")
    ax.set_title(
        "The paper's Figure 1 as berkeley's modules (rounded: information, square: processing)"
    )
    return fig


def _on_edge(centre: tuple[float, float], towards: tuple[float, float]) -> tuple[float, float]:
    """Where the line from a box's centre towards a point leaves the box."""
    dx, dy = towards[0] - centre[0], towards[1] - centre[1]
    t = min(_HALF_W / abs(dx) if dx else np.inf, _HALF_H / abs(dy) if dy else np.inf)
    return centre[0] + t * dx, centre[1] + t * dy


def _arrow_ends(a: str, b: str) -> tuple[tuple[float, float], tuple[float, float]]:
    """The two ends of the arrow from box ``a`` to box ``b``; the world's run horizontally."""
    centre = {name: box[:2] for name, box in FIGURE1_BOXES.items()}
    if a == "world":
        y = centre[b][1]
        return (_WORLD_X + _WORLD_HALF_W, y), _on_edge(centre[b], (_WORLD_X, y))
    if b == "world":
        y = centre[a][1]
        return _on_edge(centre[a], (_WORLD_X, y)), (_WORLD_X + _WORLD_HALF_W, y)
    return _on_edge(centre[a], centre[b]), _on_edge(centre[b], centre[a])


def _box(ax: plt.Axes, x: float, y: float, half_w: float, half_h: float, kind: str) -> None:
    style = "round,pad=0,rounding_size=0.45" if kind == "info" else "square,pad=0"
    face = "#e8f1fb" if kind == "info" else "#fdf1e3"
    corner = (x - half_w, y - half_h)
    ax.add_patch(
        FancyBboxPatch(
            corner, 2 * half_w, 2 * half_h, boxstyle=style, facecolor=face, edgecolor="0.3", lw=1.2
        )
    )


def _box_text(ax: plt.Axes, x: float, y: float, label: str, module: str, gap: float = 0.46) -> None:
    ax.text(x, y + 0.12, label, ha="center", va="center", fontsize=9.5)
    ax.text(
        x,
        y + 0.12 - gap,
        module,
        ha="center",
        va="center",
        fontsize=7,
        color="0.4",
        family="monospace",
    )


def _axes(ax: plt.Axes | None, figsize: tuple[float, float]) -> tuple[plt.Figure, plt.Axes]:
    if ax is not None:
        return ax.figure, ax
    fig, ax = plt.subplots(figsize=figsize, layout="constrained")
    return fig, ax


def steps_profiles(
    profiles: Mapping[str, tuple[np.ndarray, np.ndarray, np.ndarray]],
    paper_r: Mapping[str, float],
    *,
    titles: Mapping[str, str] | None = None,
    ncols: int = 3,
) -> plt.Figure:
    """Each feature's mean against the steps before the touch (t = 0 is the touching
    action's frame), with the sign Table 3 gives it: the mechanism behind each r.

    ``profiles`` maps a feature id to ``(t, mean, sem)`` from
    :func:`berkeley.fidelity.steps_profile`; ``paper_r`` to the paper's r.
    """
    names = list(profiles)
    nrows = -(-len(names) // ncols)
    fig, axes = plt.subplots(nrows, ncols, figsize=(3.6 * ncols, 2.7 * nrows), layout="constrained")
    for ax, name in zip(np.ravel(axes), names, strict=False):
        t, mean, sem = profiles[name]
        ax.fill_between(t, mean - sem, mean + sem, alpha=0.3)
        ax.plot(t, mean, marker=".")
        ax.invert_xaxis()  # time runs left to right, toward the touch
        r = paper_r[name]
        trend = "rises" if r > 0 else "falls"
        label = (titles or {}).get(name, name)
        ax.set_title(f"{label}: paper r {r:+.2f} ({trend})", fontsize="medium")
        ax.set_xlabel("steps before the touch t")
    for ax in np.ravel(axes)[len(names) :]:
        ax.axis("off")
    return fig


def pareto_plot(
    rows: Sequence[Mapping[str, object]],
    front: Sequence[Mapping[str, object]],
    keys: tuple[str, str],
    *,
    group: str = "model",
    chosen: Mapping[str, object] | None = None,
    ax: plt.Axes | None = None,
) -> plt.Figure:
    """Every screened world by its two shortfalls (0 = every target met), coloured by
    ``group``, with the Pareto front as a line and the chosen world ringed."""
    fig, ax = _axes(ax, figsize=(7, 4.5))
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
    ax.legend(fontsize="small")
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


def figure4(
    values: np.ndarray,
    classes: np.ndarray,
    bounds: Sequence[float] | None = None,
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


def merge_step(ax: plt.Axes, history, step: int, threshold: float) -> None:
    """One state of ChiMerge's merging (eq. 2): the class counts of every interval as
    stacked bars, the pair merged next ringed, each adjacent pair's chi2 above it.

    ``history`` is a :class:`berkeley.chimerge.MergeHistory` (``result.merges``).
    """
    step = check_int("step", step, minimum=0, maximum=len(history))
    state = history.state(step)
    k = len(state.bounds)
    bottom = np.zeros(k)
    for j in range(state.counts.shape[1]):  # the classes, 1..10 (or as many as counted)
        ax.bar(np.arange(k), state.counts[:, j], bottom=bottom, color=CLASS_COLOURS[j], width=0.8)
        bottom += state.counts[:, j]
    if step < len(history):
        nxt = history[step]
        i = int(np.searchsorted(state.bounds, nxt.left_bound))
        ax.bar([i, i + 1], bottom[[i, i + 1]], width=0.9, fill=False, edgecolor="C3", lw=2)
        verdict = f"next: merge at chi2 = {nxt.chi2:.2f} < {threshold:.2f}"
    else:
        verdict = f"stop: every chi2 >= {threshold:.2f}"
    if k <= 25:
        _label_pairs(ax, state, bottom.max(), threshold)
    else:
        ax.set_xticks([])
    ax.set_ylim(0, bottom.max() * 1.12)
    ax.set_xlabel("interval (its lower bound of f3, red area in px)")
    ax.set_ylabel("examples")
    ax.set_title(
        f"after {step} of {len(history)} merges: {k} intervals; {verdict}", fontsize="medium"
    )


def _label_pairs(ax: plt.Axes, state, top: float, threshold: float) -> None:
    """Each adjacent pair's chi2 between its bars (red below the threshold), bounds below."""
    for i, value in enumerate(state.chi2):
        colour = "C3" if value < threshold else "k"
        ax.text(i + 0.5, top * 1.02, f"{value:.1f}", ha="center", fontsize="x-small", color=colour)
    ticks = [f"{b:g}" for b in state.bounds]
    ax.set_xticks(np.arange(len(ticks)), ticks, rotation=90, fontsize="x-small")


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
    sizes = as_finite_1d("sizes", sizes)
    if len(counts) != len(sizes) or any(len(c) == 0 for c in counts):
        raise ValueError(f"counts must hold one non-empty list per size, got {counts!r}"[:300])
    mean = np.array([np.mean(c) for c in counts])
    low, high = np.array([min(c) for c in counts]), np.array([max(c) for c in counts])
    fig, ax = _axes(ax, figsize=(8, 4))
    label = "ours: mean, min and max over samples" if max(map(len, counts)) > 1 else "ours"
    ax.errorbar(sizes, mean, yerr=[mean - low, high - mean], fmt="o-", capsize=3, label=label)
    if paper_point is not None:
        ax.plot(*paper_point, "*", ms=14, color="C3", label="the paper (Table 4)")
    ax.set_xscale("log")
    ax.set_xlabel("examples given to ChiMerge (frames, log scale)")
    ax.set_ylabel("intervals at significance 0.95")
    ax.set_title("ChiMerge keeps more intervals the more examples it sees")
    ax.legend()
    return fig


# --- Figure 5: a learned reaching series -----------------------------------------------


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
    fig = plt.figure(figsize=(12, 4.2), layout="constrained")
    grid = fig.add_gridspec(2, len(frames) + 2)
    ax = fig.add_subplot(grid[:, :2])
    ax.imshow(top, extent=extent)
    ax.set(xlabel="x (m)", ylabel="y (m)")
    ax.set_title("from above: the path to the ball", fontsize="small")
    fig.suptitle(title)
    for k, (step, frame) in enumerate(zip(steps, frames, strict=True)):
        axk = fig.add_subplot(grid[:, k + 2])
        axk.imshow(frame)
        axk.set_title(f"camera, step {step}", fontsize="small")
        axk.axis("off")
    return fig


# --- the selection rule (eq. 1) on the paper's numbers and ours --------------------------

#: the colour of a bar: :attr:`berkeley.selection.FeatureRow.status` says why
STATUS_COLOURS = {"selected": "C2", "low variation": "C1", "r too low": "0.8"}


def selection_bars(
    theirs,
    ours,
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
    fig, ax = _axes(ax, figsize=(10, 4))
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
    ticks = [f"{row.id}\n{label}" for row, label in zip(ours.rows, labels, strict=True)]
    ax.set_xticks(x, ticks, fontsize="small")
    ax.set_ylim(-1, 1)
    ax.set_ylabel("Pearson r with the stimulus")
    ax.set_title(
        f"r-threshold {threshold:.2f} ({mode}): paper keeps {theirs.selected or 'none'}, "
        f"ours {ours.selected or 'none'}",
        fontsize="medium",
    )
    handles = [Patch(facecolor=c, edgecolor="k", label=s) for s, c in STATUS_COLOURS.items()]
    handles += [
        Patch(facecolor="w", edgecolor="k", hatch="//", label="paper"),
        Patch(facecolor="w", edgecolor="k", label="ours"),
    ]
    ax.legend(handles=handles, fontsize="x-small", ncol=5, loc="lower left")
    return fig


# --- the world's geometry: the camera from the side, a touch from above -------------------


def camera_side_view(
    config,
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
    fig, ax = _axes(ax, figsize=(11, 3.6))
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
        ax.text(x, 2 * radius + 0.02, label, ha="center", fontsize=8)
    ax.set(xlim=(-0.3, reach), ylim=(-0.05, 0.65), aspect="equal")
    ax.set(xlabel="ahead of the robot's centre (m)", ylabel="height (m)")
    ax.set_title(
        "Side view: the camera's vertical field of view (dashed) and optical axis (dotted)"
    )
    return fig


def bumper_touch(ax: plt.Axes, config, bumper, touch) -> None:
    """One contact from above (Figure 3): the robot at the moment of the touch, every
    sensor of its bumper (the fired ones red and thicker) and the ball.

    ``bumper`` is a :class:`berkeley.bumper.Bumper`, ``touch`` one of its
    :class:`berkeley.bumper.Touch` (``world.touches``).
    """
    ax.add_patch(Polygon(robot_outline(config, touch.pose), fc="0.3", ec="k"))
    for j in range(bumper.n_sensors):
        ends = np.array(bumper.span(touch.pose, j, j))
        hit = touch.first <= j <= touch.last
        style = {"color": "red", "lw": 5} if hit else {"color": "orange", "lw": 3}
        ax.plot(ends[:, 0], ends[:, 1], solid_capstyle="butt", **style)
    ax.add_patch(plt.Circle(touch.ball_xy, config.ball.radius, fc="red", alpha=0.5))
    x, y = np.mean(bumper.span(touch.pose, 0, bumper.n_sensors - 1), axis=0)  # mid front
    ax.set(xlim=(x - 0.25, x + 0.3), ylim=(y - 0.27, y + 0.27), aspect="equal")
    ax.set(xlabel="x (m)", ylabel="y (m)")
    ax.set_title(f"fired {touch.first}..{touch.last}")
