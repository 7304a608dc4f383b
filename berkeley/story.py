"""A run's figures for the prose of the notebooks: each one computed, never typed.

A notebook's Markdown states a figure of ours only through MyST's inline role
``{eval}`name```: the book (MyST-NB, ``nb_eval_name_regex`` in ``book/_config.yml``) and
JupyterLab (jupyterlab-myst) evaluate ``name`` in the notebook's kernel and put its text
in the sentence, so a changed default changes the page. The values come from here:
:class:`Text` (a string whose repr is itself, so no quotes show), :func:`said` (a
namespace of them) and a few formatters that print numbers as the prose writes them.
``tests/test_prose_figures.py`` fails when a Markdown cell or a page holds a figure of
ours typed by hand.
"""

from __future__ import annotations

import math
from types import SimpleNamespace
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from berkeley.scenario import Scenario

__all__ = [
    "MODULES",
    "Text",
    "count",
    "first_sentence",
    "module_rows",
    "percent",
    "r_text",
    "said",
    "world_words",
]


class Text(str):
    """A string that shows as itself where the kernel returns its repr (``{eval}``).

    >>> Text("+0.47")
    +0.47
    """

    def __repr__(self) -> str:
        return str(self)


def said(**values: object) -> SimpleNamespace:
    """A namespace of :class:`Text`, one per keyword (``str`` of each value): what a
    notebook's prose reads as ``{eval}`said.name```.

    >>> said(intervals=10, r=r_text(0.4712)).r
    +0.47
    """
    return SimpleNamespace(**{k: Text(v) for k, v in values.items()})


def world_words(scenario: Scenario | None = None) -> SimpleNamespace:
    """A scenario's numbers as the prose writes them: ``size`` ("48 x 36"), ``hfov``
    (degrees, whole), ``memory`` (the frames a touch credits, or "every") and
    ``wall_margin`` (m); the library's default scenario when ``scenario`` is None.

    >>> from berkeley.config import PinholeConfig, WorldConfig
    >>> from berkeley.scenario import DEFAULT, SeriesRules
    >>> world = WorldConfig(camera=PinholeConfig(width_px=64, height_px=48))
    >>> rules = SeriesRules(wall_policy="keep", memory=50, after_touch="respawn")
    >>> words = world_words(DEFAULT.replace(world=world, rules=rules))
    >>> words.size, words.memory
    (64 x 48, 50)
    """
    from berkeley.config import PanoramaConfig, PinholeConfig
    from berkeley.scenario import DEFAULT

    scenario = DEFAULT if scenario is None else scenario
    camera, memory = scenario.world.camera, scenario.rules.memory
    if not isinstance(camera, PinholeConfig | PanoramaConfig):
        raise TypeError(f"scenario's camera has no field of view: {type(camera).__name__}")
    return said(
        size=f"{camera.width_px} x {camera.height_px}",
        hfov=f"{camera.hfov_deg:.0f}",
        memory="every" if memory is None else memory,
        wall_margin=f"{scenario.world.ball.wall_margin:g}",
    )


def r_text(r: float) -> str:
    """A correlation as the tables print it: signed, two decimals; "undefined" for NaN.

    >>> r_text(0.6), r_text(-0.048), r_text(float("nan"))
    ('+0.60', '-0.05', 'undefined')
    """
    return "undefined" if math.isnan(r) else f"{r:+.2f}"


def percent(share: float, digits: int = 0) -> str:
    """A share as a percentage: ``percent(0.995, 1)`` is ``'99.5 %'``.

    >>> percent(1.0), percent(0.0357, 1)
    ('100 %', '3.6 %')
    """
    return f"{100 * share:.{digits}f} %"


def count(n: int) -> str:
    """A count with thousands separators: ``count(58223)`` is ``'58,223'``.

    >>> count(58223)
    '58,223'
    """
    return f"{int(n):,}"


# --- notebook 00's map of the library -------------------------------------------------

#: the library's modules in the paper's order (notebook 00's table); any other public
#: module follows them (:func:`module_rows`)
MODULES = (
    "config", "world", "robot", "bumper", "cameras", "topdown", "features", "env",
    "stimulus", "selection", "chimerge", "qlearning", "states", "experiment", "frames",
    "paper", "reaching", "fidelity", "reproduce", "report", "results", "story",
    "world_search", "plotting", "explorers", "tables",
)  # fmt: skip


def module_rows() -> list[list[str]]:
    """``[["`berkeley.name`", summary], ...]``: each public module of the library with the
    first sentence of its docstring, read from its source without importing it, its
    reStructuredText roles and literals as plain code (:func:`first_sentence`)."""
    import ast
    import importlib.util
    import pkgutil
    from pathlib import Path

    import berkeley

    public = [m.name for m in pkgutil.iter_modules(berkeley.__path__) if not m.name.startswith("_")]
    names = [m for m in MODULES if m in public]
    names += sorted(m for m in public if m not in MODULES and m not in ("cli", "book", "grading"))
    rows = []
    for name in names:
        spec = importlib.util.find_spec(f"berkeley.{name}")
        if spec is None or spec.origin is None:  # a listed module that cannot be found
            raise ModuleNotFoundError(f"berkeley.{name} has no source to read")
        origin = spec.origin
        docstring = ast.get_docstring(ast.parse(Path(origin).read_text())) or ""
        rows.append([f"`berkeley.{name}`", first_sentence(docstring)])
    return rows


def first_sentence(docstring: str) -> str:
    """The first sentence of a docstring (up to the first full stop that ends one, or
    its first paragraph), with ``:func:`x``` and ````x```` written as Markdown's `` `x` ``.

    >>> first_sentence("The report of one ``berkeley reproduce`` run: ``results.json``,\\n"
    ...                "the figures, from :class:`Results`. More here.")
    'The report of one `berkeley reproduce` run: `results.json`, the figures, from `Results`.'
    """
    import re

    paragraph = docstring.strip().split("\n\n")[0]
    text = " ".join(line.strip() for line in paragraph.splitlines())
    text = re.sub(r":[a-z]+:`~?([^`]+)`", r"`\1`", text)
    text = re.sub(r"``([^`]+)``", r"`\1`", text)
    match = re.search(r"^.*?\.(?=\s+[A-Z]|$)", text)
    return match.group() if match else text
