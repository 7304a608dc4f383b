"""Figures and players: what the notebooks draw through the library."""

from __future__ import annotations

import inspect
import math
import re
import struct
from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np
import pytest

from berkeley import plotting
from berkeley.config import WorldConfig
from berkeley.topdown import robot_outline

BERKELEY = Path(plotting.__file__).parent
# what a browser would fetch from another host: src=, <link href=>, url(), @import
EXTERNAL_LOAD = re.compile(
    r"""(?:\bsrc\s*=\s*["']?|<link\b[^>]*\bhref\s*=\s*["']?|url\(\s*["']?|@import\s+["'])"""
    r"""(?:https?:)?//""",
    re.IGNORECASE,
)


def test_threshold_player_has_one_frame_per_value_and_loads_nothing_from_elsewhere() -> None:
    html = plotting.threshold_player(lambda ax, v: ax.plot([0, 1], [0, v]), [0.1, 0.5, 0.9])
    assert 'class="anim-slider"' in html
    assert len(re.findall(r"frames\[\d+\] = ", html)) == 3
    assert not EXTERNAL_LOAD.search(html)
    assert "fa-play" in html  # the buttons keep their icons (the host's Font Awesome)


def test_threshold_player_opens_on_start_and_shows_each_values_table_with_its_frame() -> None:
    asked = []

    def table(value: float) -> tuple[list[str], list[list[str]]]:
        asked.append(value)
        return ["value", "why"], [[f"{value:g}", "r < 0.5"]]

    html = plotting.threshold_player(
        lambda ax, v: ax.plot([0, v]), [0.1, 0.5, 0.9], start=0.5, table=table
    )
    frames = re.findall(r"frames\[\d+\] = \"data:image/png;base64,([^\"]+)\"", html)
    assert len(frames) == 3 and len(set(frames)) == 3
    assert asked == [0.1, 0.5, 0.9]  # each value's own table
    texts = re.findall(r'<div class="berkeley-frame-text"( hidden)?>(.*?)</div>', html, re.S)
    assert [bool(hidden) for hidden, _ in texts] == [True, False, True]  # frame 1 shown
    assert "<td" in texts[1][1] and "0.5" in texts[1][1] and "r &lt; 0.5" in texts[1][1]
    assert "anim.set_frame(1);" in html  # the player opens on start's frame
    with pytest.raises(ValueError, match="start must be one of the values"):
        plotting.threshold_player(lambda ax, v: None, [0.1, 0.5], start=0.3)


def test_frame_player_refuses_a_text_per_frame_of_another_length() -> None:
    fig, _ = plt.subplots()
    with pytest.raises(ValueError, match=r"below must hold one fragment per frame \(2\)"):
        plotting.frame_player(fig, lambda k: None, 2, below=["only one"])


def test_book_player_is_built_only_on_a_static_page(monkeypatch: pytest.MonkeyPatch) -> None:
    built = []

    def make() -> str:
        built.append(1)
        return "<p>player</p>"

    monkeypatch.delenv(plotting.STATIC_PAGE_ENV, raising=False)
    assert plotting.book_player(make).data == plotting.IN_THE_BOOK and built == []
    monkeypatch.setenv(plotting.STATIC_PAGE_ENV, "1")
    assert plotting.book_player(make).data == "<p>player</p>" and built == [1]


def test_the_book_build_sets_the_static_page_variable() -> None:
    # book/_ext/live.py sets it for the kernels the build starts; one name in both places
    live = (BERKELEY.parent / "book" / "_ext" / "live.py").read_text()
    assert f'os.environ["{plotting.STATIC_PAGE_ENV}"] = "1"' in live


def test_matplotlib_still_links_font_awesome_so_the_filter_is_needed() -> None:
    # If matplotlib stops linking a CDN, frame_player's filter can go.
    from matplotlib.animation import FuncAnimation

    fig, ax = plt.subplots()
    raw = FuncAnimation(fig, lambda k: None, frames=2).to_jshtml()
    plt.close(fig)
    assert EXTERNAL_LOAD.search(raw)


def test_frame_player_draws_every_frame_and_closes_its_figure() -> None:
    fig, ax = plt.subplots()
    drawn = []
    html = plotting.frame_player(fig, drawn.append, 4, interval_ms=100)
    assert drawn == [0, 1, 2, 3]  # each frame drawn once, in order
    assert not plt.fignum_exists(fig.number)
    assert "interval" in html and not EXTERNAL_LOAD.search(html)


@pytest.mark.parametrize("n_frames", [0, -1, 2.0, True])
def test_frame_player_refuses_a_bad_frame_count(n_frames: object) -> None:
    fig, _ = plt.subplots()
    with pytest.raises(ValueError, match="n_frames must be a positive int"):
        plotting.frame_player(fig, lambda k: None, n_frames)


def test_figure1_names_a_module_that_exists_for_every_box() -> None:
    paths = [box[3] for box in plotting.FIGURE1_BOXES.values()] + list(plotting.FIGURE1_WORLD[1])
    files = [plotting.module_file(p) for p in paths]
    assert all((BERKELEY / f).is_file() for f in files), files
    assert plotting.module_file("berkeley.chimerge.pair_chi2") == "chimerge.py"
    fig = plotting.figure1_modules()
    shown = {t.get_text() for t in fig.axes[0].texts}
    plt.close(fig)
    assert set(files) <= shown | {f for text in shown for f in text.split("\n")}


def test_robot_outline_by_hand() -> None:
    config = WorldConfig()
    hl, hw = config.robot.length / 2, config.robot.width / 2
    facing_x = robot_outline(config, (1.0, 1.0, 0.0))
    expected = [[1 + hl, 1 - hw], [1 + hl, 1 + hw], [1 - hl, 1 + hw], [1 - hl, 1 - hw]]
    np.testing.assert_allclose(facing_x, expected)
    # turned a quarter to the left: the front edge is now at y = 1 + hl, right end at +x
    facing_y = robot_outline(config, (1.0, 1.0, math.pi / 2))
    expected = [[1 + hw, 1 + hl], [1 - hw, 1 + hl], [1 - hw, 1 - hl], [1 + hw, 1 - hl]]
    np.testing.assert_allclose(facing_y, expected, atol=1e-12)


def test_robot_outline_names_bad_input() -> None:
    with pytest.raises(TypeError, match="config must be a WorldConfig"):
        robot_outline(None, (0, 0, 0))
    with pytest.raises(ValueError, match="pose"):
        robot_outline(WorldConfig(), (0, 0))


# --- the figures reproduce and the notebooks share --------------------------------------


def test_log_bins_keep_zero_apart_and_cover_the_largest_value() -> None:
    edges = plotting.log_bins(np.array([0.0, 3.0, 999.0]), n=3)
    np.testing.assert_allclose(edges, [0, 1, 10, 100, 1000])  # by hand: geomspace(1, 1000, 4)
    values = np.array([0.0, 0.0, 5.0, 999.0])
    counts, _ = np.histogram(values, bins=edges)
    assert counts[0] == 2 and counts.sum() == 4  # the zeros alone in the first bin


def _rectangles(ax) -> list[tuple[float, float, float, float]]:
    """(x0, x1, bottom, top) of every rectangle of the stacked bars (one collection)."""
    [bars] = ax.collections
    boxes = [path.vertices for path in bars.get_paths()]
    return [(b[0, 0], b[1, 0], b[0, 1], b[2, 1]) for b in boxes]


def test_figure4_stacks_every_example_on_a_log_axis() -> None:
    values = np.array([0.0, 2.0, 40.0, 300.0, 300.0])
    classes = np.array([1, 2, 10, 10, 3])
    fig = plotting.figure4(values, classes, [0.0, 30.0], title="t")
    ax = fig.axes[0]
    rectangles = _rectangles(ax)
    assert sum(top - bottom for _, _, bottom, top in rectangles) == len(values)
    # the two examples at 300 (classes 3 and 10) are stacked in one bin: 0-1, then 1-2
    last_bin = sorted((b, t) for x0, x1, b, t in rectangles if x0 <= 300 < x1)
    assert last_bin == [(0, 1), (1, 2)]
    assert ax.get_xscale() == "symlog" and ax.get_title() == "t: 2 intervals"
    plt.close(fig)


def test_stacked_bars_by_hand() -> None:
    fig, ax = plt.subplots()
    tops = plotting.stacked_bars(ax, np.array([0, 1]), np.array([1, 2]), [[2, 0, 1], [0, 3, 0]])
    assert tops.tolist() == [3, 3]
    assert sorted(_rectangles(ax)) == [(0, 1, 0, 2), (0, 1, 2, 3), (1, 2, 0, 3)]  # no empty one
    plt.close(fig)


def test_intervals_vs_examples_draws_the_mean_and_the_range() -> None:
    fig = plotting.intervals_vs_examples([100, 1000], [[3, 5, 4], [9]], (2381, 14))
    ax = fig.axes[0]
    line = ax.lines[0]
    np.testing.assert_allclose(line.get_ydata(), [4, 9])  # the means
    star = ax.lines[-1]
    assert list(star.get_xdata()) == [2381] and list(star.get_ydata()) == [14]
    plt.close(fig)
    with pytest.raises(ValueError, match="counts must hold one non-empty list per size"):
        plotting.intervals_vs_examples([100, 1000], [[3]])


def test_selection_bars_draw_each_r_and_an_undefined_one_as_zero() -> None:
    from berkeley.selection import select_from_summary

    theirs = select_from_summary({"f1": 0.6, "f2": -0.2}, {"f1": 4.0, "f2": 1.0})
    ours = select_from_summary({"f1": math.nan, "f2": 0.7}, {"f1": 4.0, "f2": 1.0})
    fig = plotting.selection_bars(theirs, ours)
    heights = [p.get_height() for p in fig.axes[0].patches[:4]]
    assert heights == pytest.approx([0.6, -0.2, 0.0, 0.7])
    plt.close(fig)
    other = select_from_summary({"f3": 0.6}, {"f3": 4.0})
    with pytest.raises(ValueError, match="the same features"):
        plotting.selection_bars(theirs, other)


def test_merge_step_rings_the_pair_merged_next() -> None:
    from berkeley.chimerge import chimerge

    values = np.array([1.0, 2.0, 3.0, 4.0, 5.0, 6.0])
    classes = np.array([1, 1, 1, 2, 2, 2])
    result = chimerge(values, classes, threshold=2.0)
    fig, ax = plt.subplots()
    plotting.merge_step(ax, result.merges, 0, result.threshold)
    assert ax.get_title().startswith(f"after 0 of {len(result.merges)} merges: 6 intervals")
    ax.clear()
    plotting.merge_step(ax, result.merges, len(result.merges), result.threshold)
    assert "stop: every chi2 >= 2.00" in ax.get_title()
    plt.close(fig)
    with pytest.raises(ValueError, match="step"):
        plotting.merge_step(ax, result.merges, len(result.merges) + 1, 2.0)


def test_the_topdown_extent_matches_the_image() -> None:
    from berkeley.topdown import MARGIN_M, extent, render_topdown

    config = WorldConfig()
    left, right, bottom, top = extent(config)
    assert (left, bottom) == (-MARGIN_M, -MARGIN_M)
    image = render_topdown(config, (1.0, 1.0, 0.0), (2.0, 2.0))
    # one scale in both directions: the image's aspect is the extent's
    assert image.shape[1] / image.shape[0] == pytest.approx((right - left) / (top - bottom), 0.01)


def test_the_topdown_extent_follows_the_field(first_version_field) -> None:
    from berkeley.config import BallConfig
    from berkeley.topdown import extent

    ball = BallConfig(wall_margin=0.6, robot_clearance=0.5)  # fits the smaller field
    config = WorldConfig(field=first_version_field, ball=ball)
    # by hand: 3.0 x 2.4 m with 0.1 m of surround on every side
    assert extent(config) == pytest.approx((-0.1, 3.1, -0.1, 2.5))


# --- one style: every figure the library draws is legible at the book's width ------------


def _selections():
    from berkeley import paper
    from berkeley.selection import paper_scales, select_from_summary

    theirs = select_from_summary(
        paper.TABLE3, paper.TABLE2, names=paper.FEATURE_NAMES, scale=paper_scales((32, 24))
    )
    ours = select_from_summary(
        {**paper.TABLE3, "f3": 0.47}, paper.TABLE2, names=paper.FEATURE_NAMES
    )
    return theirs, ours


def _merges():
    from berkeley import paper
    from berkeley.chimerge import chimerge

    return chimerge(*paper.table4_examples(), 16.92, max_intervals=1).merges


def _touch():
    from berkeley.bumper import Bumper, Touch

    config = WorldConfig()
    pose = (1.0, 1.0, 0.3)
    ball = (1.0 + config.robot.length / 2 + config.ball.radius, 1.0)
    return config, Bumper(config.robot), Touch("ball", 6, 9, pose, ball)


RNG = np.random.default_rng(0)
IMAGE = RNG.integers(0, 255, (24, 32, 3), dtype=np.uint8)
VALUES, CLASSES = RNG.gamma(2.0, 60.0, 500), RNG.integers(1, 11, 500)


def _on_axes(draw, height: float = 3.4):
    """A drawing on a page-wide axes, as a notebook would place it."""
    fig, ax = plotting.subplots(height=height)
    draw(ax)
    return fig


# Every function of plotting that draws, with the inputs a page gives it. A player is
# read through the figure of its first frame (the player closes it; it still draws).
FIGURES = {
    "stimulus_histogram": lambda: plotting.stimulus_histogram(VALUES, CLASSES, [0.0, 50.0]),
    "paper_beside_ours": lambda: plotting.paper_beside_ours(
        {"f1": 0.1, "f3": 0.5}, {"f1": 0.0, "f3": 0.6}, names={"f1": "red x", "f3": "red area"}
    ),
    "learning_curves": lambda: plotting.learning_curves({"f3": (RNG.random(300) > 0.5) * 1.0}),
    "image_row": lambda: plotting.image_row(
        [IMAGE] * 8, [f"t={t}, f3={t * 40}, f2={t}" for t in range(8)], title="eight frames"
    ),
    "figure1_modules": lambda: plotting.figure1_modules(),
    "steps_profiles": lambda: plotting.steps_profiles(
        {f: (np.arange(10), RNG.random(10), RNG.random(10) / 10) for f in ("f2", "f3", "f6")},
        {"f2": 0.62, "f3": 0.6, "f6": -0.5},
        titles={"f2": "f2 red y", "f3": "f3 red area", "f6": "f6 green area"},
    ),
    "pareto_plot": lambda: plotting.pareto_plot(
        [{"model": "pinhole", "a_shortfall": 0.3, "b_shortfall": 2.0}] * 3,
        [{"model": "pinhole", "a_shortfall": 0.3, "b_shortfall": 2.0}],
        ("a_shortfall", "b_shortfall"),
    ),
    "figure4": lambda: plotting.figure4(VALUES, CLASSES, [0.0, 30.0, 90.0]),
    "merge_step": lambda: _on_axes(lambda ax: plotting.merge_step(ax, _merges(), 0, 16.92)),
    "intervals_vs_examples": lambda: plotting.intervals_vs_examples(
        [100, 1000], [[3, 5], [9, 10]], (2381, 14)
    ),
    "figure5": lambda: plotting.figure5(
        RNG.random((300, 400, 3)),
        (0, 4, 0, 3),
        [IMAGE] * 5,
        [0, 5, 10, 15, 20],
        "Figure 5 (ours): start 7, reaches the ball in 21 actions",
    ),  # fmt: skip
    "selection_bars": lambda: plotting.selection_bars(*_selections()),
    "camera_side_view": lambda: plotting.camera_side_view(
        WorldConfig(), 40.0, {"1.6 m": 1.9, "0.6 m": 0.9, "0 m": 0.3}
    ),
    "bumper_touch": lambda: _on_axes(lambda ax: plotting.bumper_touch(ax, *_touch()), 4.0),
    "threshold_player": "player",
    "frame_player": "player",
    "subplots": lambda: plotting.subplots(1, 2)[0],
    "stacked_bars": lambda: _on_axes(
        lambda ax: plotting.stacked_bars(ax, np.arange(3), np.arange(3) + 0.8, np.eye(3))
    ),
}
# plotting's functions that draw nothing themselves
NOT_DRAWING = {
    "module_file", "log_bins", "shown_font_sizes", "styled", "use_style", "on_static_page",
    "book_player", "live", "either_side", "selections_side_by_side", "show",
}  # fmt: skip


def test_every_drawing_function_of_plotting_is_checked_for_legibility() -> None:
    public = {
        name
        for name, f in inspect.getmembers(plotting, inspect.isfunction)
        if f.__module__ == plotting.__name__ and not name.startswith("_")
    }
    assert public - NOT_DRAWING == set(FIGURES), "add each new figure to FIGURES"


@pytest.mark.parametrize("name", sorted(FIGURES))
def test_every_text_is_at_least_9_pt_at_the_width_the_book_shows_it(name: str) -> None:
    if FIGURES[name] == "player":  # the figure of its frames (closed, it still draws)
        figures = []

        def frame(ax, value):
            figures.append(ax.figure)
            plotting.selection_bars(*_selections(), ax=ax)

        if name == "threshold_player":
            plotting.threshold_player(frame, [0.3, 0.5])
        else:
            fig, ax = plotting.subplots()
            plotting.frame_player(fig, lambda k: frame(ax, k), 2)
        fig, tight = figures[0], False  # a frame is the whole canvas
    else:
        fig, tight = FIGURES[name](), True  # inline: cropped to what is drawn
    sizes = plotting.shown_font_sizes(fig, tight=tight)
    plt.close(fig)
    assert sizes, f"{name} drew no text"
    small = [(text, round(pt, 1)) for text, pt in sizes if pt < plotting.MIN_FONT_PT - 1e-9]
    assert not small, f"{name}: text below {plotting.MIN_FONT_PT} pt on the page: {small[:6]}"


def test_shown_font_sizes_shrink_a_figure_wider_than_the_page() -> None:
    # by hand: 14.4 in at 100 dpi is 1,440 px, shown at 720 px: half size
    fig = plt.figure(figsize=(14.4, 2), dpi=100)
    fig.text(0.5, 0.5, "ten points", fontsize=10)
    [(text, shown)] = plotting.shown_font_sizes(fig, tight=False)
    assert text == "ten points" and shown == pytest.approx(5.0)
    fig.set_size_inches(7.2, 2)  # the page's width: shown as it is
    assert plotting.shown_font_sizes(fig, tight=False)[0][1] == pytest.approx(10.0)
    plt.close(fig)


def test_the_style_draws_at_a_resolution_where_a_point_is_no_smaller_than_on_screen() -> None:
    # a CSS pixel is 1/96 in: at 96 dpi or more a figure's point is at least a page's point
    assert plotting.STYLE["figure.dpi"] >= 96 and plotting.DPI == plotting.STYLE["figure.dpi"]
    # a page-wide figure, with the margins the inline backend adds, fits the page
    with_margins = (plotting.PAGE_WIDTH_IN + 2 * plotting.PAD_IN) * plotting.DPI
    assert with_margins == pytest.approx(plotting.PAGE_WIDTH_PX)


def test_selections_side_by_side_puts_each_features_verdicts_and_reasons_in_one_row() -> None:
    from berkeley.selection import select_from_summary

    theirs = select_from_summary({"f1": 0.6, "f2": 0.2}, {"f1": 4.0, "f2": 1.0})
    ours = select_from_summary({"f1": 0.4, "f2": math.nan}, {"f1": 4.0, "f2": 1.0})
    header, rows = plotting.selections_side_by_side(theirs, ours)
    assert header == plotting.SIDE_BY_SIDE_HEADER
    assert rows == [
        ["f1 f1", "+0.60", "selected: r = +0.60 >= 0.5 and variation 2 >= 0.05",
         "+0.40", "not selected: r = +0.40 < 0.5"],
        ["f2 f2", "+0.20", "not selected: r = +0.20 < 0.5", "undefined",
         "not selected: constant: r undefined"],
    ]  # fmt: skip
    with pytest.raises(ValueError, match="the same features"):
        plotting.selections_side_by_side(theirs, select_from_summary({"f3": 0.6}, {"f3": 4.0}))


def test_show_displays_the_whole_canvas_once_and_closes_the_figure(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    import IPython.display

    shown = []
    monkeypatch.setattr(IPython.display, "display", shown.append)
    fig, _ = plotting.subplots(height=2.0)
    plotting.show(fig)
    [image] = shown
    assert image.format == "png" and not plt.fignum_exists(fig.number)
    width, height = struct.unpack(">II", image.data[16:24])
    assert (width, height) == (round(plotting.PAGE_WIDTH_IN * plotting.DPI), 200)  # uncropped
