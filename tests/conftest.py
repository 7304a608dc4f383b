"""Shared fixtures: a default world, the geometry helpers its tests place things with, a
private dataset cache, and the field of the library's first version."""

from __future__ import annotations

import os
import re
from collections.abc import Iterator
from pathlib import Path

import numpy as np
import pytest

from berkeley.config import FieldConfig, WorldConfig
from berkeley.world import World, ball_ahead

# The robot's heading in the middle of the field: off the axes, so that no test relies on
# an axis-aligned robot.
CENTRE_HEADING = 0.7


@pytest.fixture
def config() -> WorldConfig:
    return WorldConfig()


@pytest.fixture
def world(config: WorldConfig) -> World:
    """A default world with its own seeded generator (for the wall reflex)."""
    w = World(config)
    w.reset(np.random.default_rng(0))
    return w


@pytest.fixture
def centre_pose(config: WorldConfig) -> tuple[float, float, float]:
    """The robot's centre in the middle of ``config``'s field, heading ``CENTRE_HEADING``."""
    return (config.field.length / 2, config.field.width / 2, CENTRE_HEADING)


def _ball_touching(
    config: WorldConfig, pose: tuple[float, float, float], y: float, gap: float = 0.0
) -> tuple[float, float]:
    """The ball's centre so that it touches the front edge at robot-frame ``y``
    (``gap`` > 0 leaves that much space between ball and edge)."""
    return ball_ahead(config, pose, gap=gap, side=y)


@pytest.fixture
def ball_touching():
    """``ball_touching(config, pose, y, gap=0.0)``: where a ball touches the front at ``y``."""
    return _ball_touching


@pytest.fixture
def private_cache(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> Path:
    """A dataset cache of the test's own (``$BERKELEY_CACHE`` in ``tmp_path``; not yet made)."""
    folder = tmp_path / "cache"
    monkeypatch.setenv("BERKELEY_CACHE", str(folder))
    return folder


@pytest.fixture(scope="session")
def first_version_field() -> FieldConfig:
    """The field of the library's first version: 3.0 x 2.4 m with 0.4 m walls."""
    return FieldConfig(length=3.0, width=2.4, wall_height=0.4)


# --- Markdown tables, read as GitHub-flavoured Markdown reads them -----------------------

_DELIMITER_ROW = re.compile(r"^\|?\s*:?-+:?\s*(\|\s*:?-+:?\s*)*\|?$")


def split_markdown_row(line: str) -> list[str]:
    """The cells of one Markdown table row, as GFM splits it.

    A ``|`` preceded by an odd number of backslashes is escaped: it belongs to the cell
    (and loses that one backslash); any other ``|`` separates cells. One leading and one
    trailing separator are optional.
    """
    text = line.strip()
    cells, cell, backslashes, separator_last = [], "", 0, False
    for ch in text:
        separator_last = ch == "|" and backslashes % 2 == 0
        if separator_last:
            cells.append(cell)
            cell = ""
        elif ch == "|":
            cell = cell[:-1] + "|"
        else:
            cell += ch
        backslashes = backslashes + 1 if ch == "\\" else 0
    if not separator_last:
        cells.append(cell)
    if text.startswith("|"):
        cells = cells[1:]
    return [c.strip() for c in cells]


def markdown_tables(text: str) -> list[tuple[list[str], list[list[str]]]]:
    """Every table in a Markdown text: ``(header cells, [row cells, ...])`` each.

    A table is a line of cells followed by a delimiter row (``|---|:---:|``), then every
    following line that starts with ``|``.
    """
    lines = text.splitlines()
    tables = []
    i = 0
    while i + 1 < len(lines):
        if "|" in lines[i] and _DELIMITER_ROW.match(lines[i + 1].strip()):
            header = split_markdown_row(lines[i])
            rows, i = [], i + 2
            while i < len(lines) and lines[i].strip().startswith("|"):
                rows.append(split_markdown_row(lines[i]))
                i += 1
            tables.append((header, rows))
        else:
            i += 1
    return tables


@pytest.fixture(scope="session")
def read_markdown_tables():
    """``read_markdown_tables(text)``: every Markdown table in ``text`` as (header, rows)."""
    return markdown_tables


# --- one headless Chromium for every browser test in a process --------------------------
# Playwright's sync API runs one event loop per thread, so two sessions cannot be open in
# one xdist worker at once: the book's pages and JupyterLab's share this browser.
CHROMIUM = Path("/usr/bin/chromium")
CHROMIUM_ARGS = [
    "--headless",
    "--no-sandbox",
    "--disable-gpu",
    "--disable-quic",
    "--no-first-run",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
]


@pytest.fixture(scope="session")
def browser() -> Iterator[object]:
    """The system's headless Chromium through playwright (skipped without it, except
    under ``CI=true``, where a missing browser is a failure)."""
    if not CHROMIUM.is_file():
        reason = f"{CHROMIUM} not found (Debian: apt-get install chromium)"
        if os.environ.get("CI", "").lower() == "true":
            pytest.fail(reason)
        pytest.skip(reason)
    from playwright.sync_api import sync_playwright

    with sync_playwright() as playwright:
        chromium = playwright.chromium.launch(
            executable_path=str(CHROMIUM), headless=True, args=CHROMIUM_ARGS
        )
        yield chromium
        chromium.close()
