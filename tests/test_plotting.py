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
