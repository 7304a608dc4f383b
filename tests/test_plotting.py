"""Figures and players: what the notebooks draw through the library."""

from __future__ import annotations

import math
import re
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


def test_draw_table_shows_every_cell_in_its_place() -> None:
    fig, ax = plt.subplots()
    plotting.draw_table(ax, ["feature", "why"], [["f3", "r = +0.60 >= 0.5"], ["f2", None]])
    cells = {key: cell.get_text().get_text() for key, cell in ax.tables[0].get_celld().items()}
    plt.close(fig)
    assert cells == {
        (0, 0): "feature", (0, 1): "why",
        (1, 0): "f3", (1, 1): "r = +0.60 >= 0.5",
        (2, 0): "f2", (2, 1): "",
    }  # fmt: skip
    with pytest.raises(ValueError, match=r"rows\[0\] must have one cell per column"):
        plotting.draw_table(plt.subplots()[1], ["a", "b"], [["only"]])
    plt.close("all")


def test_threshold_player_with_a_table_draws_each_values_table_in_its_frame() -> None:
    asked = []

    def table(value: float) -> tuple[list[str], list[list[str]]]:
        asked.append(value)
        return ["value"], [[f"{value:g}"]]

    html = plotting.threshold_player(lambda ax, v: ax.plot([0, v]), [0.1, 0.5], table=table)
    frames = re.findall(r"frames\[\d+\] = \"data:image/png;base64,([^\"]+)\"", html)
    assert len(frames) == 2 and frames[0] != frames[1]
    assert {0.1, 0.5} <= set(asked)  # every frame asked for its own value's table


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
    assert sorted(set(drawn)) == [0, 1, 2, 3]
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


def test_figure4_stacks_every_example_on_a_log_axis() -> None:
    values = np.array([0.0, 2.0, 40.0, 300.0, 300.0])
    classes = np.array([1, 2, 10, 10, 3])
    fig = plotting.figure4(values, classes, [0.0, 30.0], title="t")
    ax = fig.axes[0]
    # the top of the stacked bars over all bins counts every example once
    tops = {}
    for patch in ax.patches:
        if patch.get_height() > 0:
            x = round(patch.get_x(), 9)
            tops[x] = max(tops.get(x, 0), patch.get_y() + patch.get_height())
    assert sum(tops.values()) == len(values)
    assert ax.get_xscale() == "symlog" and ax.get_title() == "t: 2 intervals"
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
