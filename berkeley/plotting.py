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
from matplotlib.patches import FancyBboxPatch

from berkeley._validate import as_finite_1d, check_int, check_same_length
from berkeley.stimulus import N_CLASSES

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
) -> str:
    """A self-contained HTML player with one frame per threshold value.

    ``draw(ax, value)`` draws the frame for one value on a cleared ``ax``. The result is
    HTML (matplotlib's ``to_jshtml``): display it with ``IPython.display.HTML``. It needs
    no kernel, so the static book shows each threshold's effect as a scrubbable frame.
    """
    if len(values) == 0:
        raise ValueError("values must hold at least one threshold")
    fig, ax = plt.subplots(figsize=figsize, layout="constrained")

    def frame(i: int) -> None:
        ax.clear()
        draw(ax, values[i])

    return frame_player(fig, frame, len(values), interval_ms=interval_ms)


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
    """The file of the module that defines a library object, e.g. ``"states.py"`` for
    ``"berkeley.states.IntervalStates"`` (the defining module, even when ``path`` goes
    through a module that only imports the object)."""
    module_name, _, attribute = path.rpartition(".")
    obj = getattr(importlib.import_module(module_name), attribute)
    return inspect.getmodule(obj).__name__.rpartition(".")[2] + ".py"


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
