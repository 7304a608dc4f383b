"""No figure of ours typed by hand: every number in the prose is accounted for.

The course's prose (the Markdown cells of the notebooks and the exercises, and the pages
that are not executed: the book's intro, instructor and reference pages, the README and
the exercises' README) may hold a number only when it is one of these:

- a **reference**: an equation, table, figure, section, notebook, exercise, step or
  stimulus class number ("eq. (2)", "Tables 2-4", "notebook 03", "class 10"), a feature
  or action id (f1..f9, a1..a5), or a link's text to a notebook or exercise;
- a **paper number**: a value :mod:`berkeley.paper` holds (Tables 2-4, the experiment's
  size, the significance and its chi2, Table 4's row and column sums and shares),
  compared at the digits the prose shows (0.60 is Table 3's 0.6; 3.6 % is Table 4's
  first share), and only in a paragraph (or under a heading) that names the paper, a
  table, a figure or a section; a signed number only with its sign (+0.47 is not
  Table 3's -0.47); a small whole number only an equal one (3 is not Table 2's 3.3);
- a **year** (1700-2030, written without a thousands separator);
- a **library default** the prose names, compared with the library's current value and
  only beside the words that name it (:data:`DEFAULTS`; the stimulus's 0.9 and ten
  classes of the paper's section 3.1 among them): change a default and the page fails
  until it follows;
- on the short allow-list below, each with its reason.

Figures of a run (an r, a count of intervals, a success rate) are none of these: in an
executed notebook they come through MyST's ``{eval}`` role (:mod:`berkeley.story`), whose
contents are not scanned, and the pages that are not executed must not state them.
Code (fenced blocks and inline spans) is not prose and is not scanned.
"""

from __future__ import annotations

import json
import math
import re
from pathlib import Path

import numpy as np
import pytest
from paths import ROOT, SOURCE_DIR

from berkeley import experiment, fidelity, paper
from berkeley.chimerge import pair_chi2
from berkeley.config import PINHOLE_CAMERA, WorldConfig
from berkeley.reaching import ReachSettings
from berkeley.selection import MIN_VARIATION, R_THRESHOLD, table3_band
from berkeley.stimulus import GAMMA, N_CLASSES

NOTEBOOKS = sorted((ROOT / "notebooks").glob("*.ipynb"))
EXERCISES = sorted(SOURCE_DIR.glob("*.ipynb"))
PAGES = [ROOT / p for p in ("book/intro.md", "book/instructors.md", "book/references.md")]
PAGES += [ROOT / "exercises" / "README.md"]
# The README's own sections about the course; its install, test, build and benchmark
# sections (the package's) report measurements of the tools, not of a run.
README_SECTIONS = ("", "## Work through the course", "## What the paper leaves open")

#: reviewed: numbers that are neither references nor the paper's, with their reason
ALLOWED = {
    "0": "zero: an empty class, a bound at 0, 'no ball' (f3 = 0)",
    "1": "one: a unit, the stimulus at the touch, a first step",
    "2": "two: a pair of intervals, a square, degrees of freedom of a 2 x k table",
    "16": "the bumper's 16 sensors (section 4, Figure 3)",
    "255": "an 8-bit image's full value (a 0/255 mask)",
}

CT = WorldConfig().camera
Q = ReachSettings()
#: library defaults the prose may name: their current values, and the words that must
#: stand in the same paragraph (so that a stale figure equal to some default by chance,
#: "about 18 actions", is not taken for the interval range's 18)
DEFAULTS = {
    # the paper's section 3.1 defines these: the stimulus 0.9^t and its ten classes
    "stimulus.GAMMA": (GAMMA, r"stimulus|s_t|s_0|\\gamma|γ|gamma|discount"),
    **{f"class {k}": (k, r"class") for k in range(1, N_CLASSES + 1)},
    **{f"class edge {k}": (k / N_CLASSES, r"class|s_t") for k in range(1, N_CLASSES)},
    "experiment.MEMORY": (experiment.MEMORY, r"remember|memory|credits the"),
    "BallConfig.wall_margin": (WorldConfig().ball.wall_margin, r"wall"),
    **{
        f"PINHOLE_CAMERA {k}": (getattr(PINHOLE_CAMERA, k), r"PINHOLE_CAMERA")
        for k in ("width_px", "height_px", "hfov_deg", "height", "tilt_deg")
    },
    "R_THRESHOLD": (R_THRESHOLD, r"threshold"),
    "MIN_VARIATION": (MIN_VARIATION, r"variation"),
    "camera width_px": (CT.width_px, r"px|pixel|image"),
    "camera height_px": (CT.height_px, r"px|pixel|image|rows"),
    "camera hfov_deg": (CT.hfov_deg, r"degree|°|wide"),
    "ReachSettings.episodes": (Q.episodes, r"episode"),
    "ReachSettings.eval_starts": (Q.eval_starts, r"start"),
    "ReachSettings.max_steps": (
        Q.max_steps,
        r"actions per episode|action limit|at most|within|failure",
    ),
    "ReachSettings.alpha": (Q.alpha, r"alpha|α"),
    "ReachSettings.gamma": (Q.gamma, r"gamma|γ"),
    "ReachSettings.epsilon": (Q.epsilon, r"epsilon|ε|explor"),
    "ReachSettings.epsilon_final": (Q.epsilon_final, r"epsilon|ε|explor"),
    "fidelity.MAX_TVD": (fidelity.MAX_TVD, r"TVD"),
    "fidelity.FIRST_FACTOR": (fidelity.FIRST_FACTOR, r"factor"),
    "fidelity.RATIO_FACTOR": (fidelity.RATIO_FACTOR, r"factor|ratio"),
    "fidelity.STRENGTH": (fidelity.STRENGTH, r"strength"),
    "fidelity.NEAR_ZERO_LIMIT": (fidelity.NEAR_ZERO_LIMIT, r"zero"),
    "fidelity.MIN_BALL_VISIBLE": (fidelity.MIN_BALL_VISIBLE, r"in view|visib"),
    "fidelity.INTERVAL_DRAWS": (fidelity.INTERVAL_DRAWS, r"draw"),
}


def paper_values() -> list[float]:
    """Every value the paper prints, and a few read off its tables (shares, ratios, the
    bands of Table 3, Table 4's first chi2 under Kerber's convention)."""
    t4 = paper.TABLE4
    values = [paper.RANDOM_ACTIONS, paper.TOUCH_SERIES, paper.SIGNIFICANCE]
    values += [paper.CHI2_THRESHOLD, paper.TABLE4_EXAMPLES, len(t4.bounds), N_CLASSES - 1]
    values += [*paper.TABLE2.values(), *paper.TABLE3.values(), *t4.bounds, *t4.chi2]
    values += [*t4.counts.sum(axis=1), *t4.counts.sum(axis=0), t4.counts.sum()]
    shares = [
        *(t4.counts.sum(axis=1) / t4.counts.sum()),
        *(t4.counts.sum(axis=0) / t4.counts.sum()),
    ]
    ratios = [
        paper.TABLE2[a] / paper.TABLE2[b] for a, b in (("f2", "f1"), ("f5", "f4"), ("f8", "f7"))
    ]
    values += [*shares, *ratios, *table3_band(), *table3_band("absolute")]
    # Table 4's first pair under Kerber's convention for an empty class (E = 0.1)
    values.append(pair_chi2(t4.counts[0], t4.counts[1], empty="kerber"))
    return [float(v) for v in values]


PAPER = paper_values()

# --- what is not prose, and what is a reference ---------------------------------------

CODE = re.compile(r"```.*?```|`[^`]*`", re.S)
EVAL = re.compile(r"\{eval\}`[^`]*`")
LINK_TARGET = re.compile(r"(?<=\])\([^)]*\)")
HTML_TAG = re.compile(r"<[^>]+>")
REF_WORDS = (
    r"eqs?\.|equations?|tables?|figures?|sections?|notebooks?|exercises?|chapters?|"
    r"steps?|class(?:es)?|items?|§"
)
NUM_REF = r"\(?\d+(?:\.\d+)*\)?"
REFERENCE = re.compile(
    rf"\b(?:{REF_WORDS})[-\s]*{NUM_REF}(?:\s*(?:-|–|,|and|or|to|\.\.)\s*{NUM_REF})*", re.I
)
IDS = re.compile(r"\b[fa]\d\b|\bf1\.\.f9\b|\ba1\.\.a5\b")
# numbered headings and list items, notebook numbers (00..10 written with two digits)
NUMBERING = re.compile(r"^\s*(?:#+\s*)?\d+\.(?=\s)|\b\d\d?(?=\s*·)|\b0\d\b", re.M)
# a lesson plan's minutes and a tool's limits (seconds, memory): not figures of a run
DURATION = re.compile(
    r"\b\d+(?:\.\d+)?(?:\s*[–-]\s*\d+(?:\.\d+)?)?\s*(?:min|minutes|s|ms|GB|MB|KB)\b"
)
# a bibliography's volumes, pages and identifiers
CITATION = re.compile(
    "|".join(
        (
            r"\*\s+\d+(?:\(\d+(?:[–-]\d+)?\))?,\s*\d+[–-]\d+",  # *Journal* 9(3), 90–95
            r"Python \d+\.\d+",
            r"AAAI-\d+",
            r"pp\.\s*\d+\s*[–-]\s*\d+",
            r"\b\d+\(\d+(?:[–-]\d+)?\)",
            r"arXiv:[\d.]+",
            r"\d+[–-]\d+\.",
            r"\[\d+\]",
        )
    )
)
NOTEBOOK_LINK = re.compile(r"\[\d\d(?:[-–]\d\d)?(?:(?: · |_)[^\]]*)?\]")
NUMBER = re.compile(r"(?<![\w.])[+\-−]?\d(?:[\d,]*\d)?(?:\.\d+)?(?:\s?%)?")
# a paper number counts as one only where its sentence says whose it is
PAPERS = re.compile(r"paper|table|figure|kerber|section|berkeley", re.I)
PARAGRAPH = re.compile(r"\n\s*\n|\n(?=\|)")


def strip(text: str) -> str:
    """The prose of ``text``: no code, no {eval} roles, no link targets or tags, no
    references or ids."""
    for pattern in (
        EVAL,
        CODE,
        LINK_TARGET,
        HTML_TAG,
        NOTEBOOK_LINK,
        CITATION,
        DURATION,
        REFERENCE,
        IDS,
        NUMBERING,
    ):
        text = pattern.sub(" ", text)
    return text


def _matches(token: str, value: float) -> bool:
    """``token`` shows ``value`` at its digits; a small whole number only an equal one
    (3 is not Table 2's 3.3)."""
    if value < 0:
        return False
    digits = len(token.split(".")[1]) if "." in token else 0
    if digits == 0 and abs(value) < 100 and value != round(value):
        return False
    return math.isclose(round(value, digits), float(token), abs_tol=1e-9)


def accounted(token: str, papers: bool = True, context: str = "") -> bool:
    """Whether one number of the prose (``"0.60"``, ``"+0.60"``, ``"3.6 %"``,
    ``"58,223"``) is a paper number (only where ``papers``: its sentence names the
    paper), a year, a library default or allowed. A signed number is compared with
    signed values, so +0.47 is not Table 3's -0.47."""
    is_share = token.endswith("%")
    signed = token[0] in "+-−"
    bare = token.rstrip("% ").replace(",", "").lstrip("+-−")
    if bare in ALLOWED or (bare.rstrip("0").rstrip(".") in ALLOWED and "." in bare):
        return True
    if "," not in token and not is_share and bare.isdigit() and 1700 <= int(bare) <= 2030:
        return True
    named = [
        v for v, words in DEFAULTS.values() if v is not None and re.search(words, context, re.I)
    ]
    candidates = (PAPER if papers else []) + [float(v) for v in named]
    if signed:
        sign = -1.0 if token[0] in "-−" else 1.0
        candidates = [sign * v for v in candidates]
    else:
        candidates = [abs(v) for v in candidates]
    scaled = [100 * v for v in candidates] if is_share else candidates
    return any(_matches(bare, v) for v in scaled)


def unaccounted(text: str) -> list[str]:
    """The numbers of ``text``'s prose that are none of the allowed kinds, in order."""
    out = []
    headed = any(PAPERS.search(line) for line in text.splitlines() if line.startswith("#"))
    for paragraph in PARAGRAPH.split(text):
        papers = headed or bool(PAPERS.search(paragraph))
        found = NUMBER.finditer(strip(paragraph))
        out += [m.group().strip() for m in found if not accounted(m.group(), papers, paragraph)]
    return out


# --- the sources ------------------------------------------------------------------------


def _markdown_cells(path: Path) -> list[tuple[str, str]]:
    cells = json.loads(path.read_text())["cells"]
    return [(c.get("id", str(i)), "".join(c["source"])) for i, c in enumerate(cells)
            if c["cell_type"] == "markdown"]  # fmt: skip


def _page(path: Path) -> str:
    """A page's text; the instructor page without its threat model (the grader's: the
    sandbox's limits, no figure of a run)."""
    if path.name == "README.md" and path.parent == ROOT:
        return _readme()
    text = path.read_text()
    if path.name == "instructors.md":
        start, end = text.index("## Threat model"), text.index("## Teaching notes")
        text = text[:start] + text[end:]
    return text


def _readme() -> str:
    parts = re.split(r"^(## .*)$", (ROOT / "README.md").read_text(), flags=re.M)
    sections = {"": parts[0], **{parts[k]: parts[k + 1] for k in range(1, len(parts), 2)}}
    return "\n".join(sections.get(s, "") for s in README_SECTIONS)


def _name(path: Path) -> str:
    return str(path.relative_to(ROOT))


# Pages whose figures are not yet computed: strict, so each mark must go once its page
# passes (issue 25; the report to the lead lists them).
NOT_YET: set[str] = set()


def _param(path: Path):
    marks = [pytest.mark.xfail(strict=True, reason="figures typed by hand")]
    return pytest.param(path, id=_name(path), marks=marks if _name(path) in NOT_YET else [])


@pytest.mark.parametrize("path", [_param(p) for p in NOTEBOOKS + EXERCISES])
def test_markdown_cells_state_no_figure_of_ours_by_hand(path: Path) -> None:
    found = {cid: bad for cid, text in _markdown_cells(path) if (bad := unaccounted(text))}
    assert not found, f"{_name(path)}: numbers typed by hand (use {{eval}}): {found}"


@pytest.mark.parametrize("path", [_param(p) for p in [*PAGES, ROOT / "README.md"]])
def test_pages_not_executed_state_no_figure_of_ours(path: Path) -> None:
    bad = unaccounted(_page(path))
    assert not bad, f"{_name(path)}: numbers that are no reference, paper number or default: {bad}"


def test_exercises_have_no_eval_roles() -> None:
    # the exercises are not executed in the book: an {eval} there would show as a role
    found = [p.name for p in EXERCISES if any(EVAL.search(t) for _, t in _markdown_cells(p))]
    assert not found, found


# --- the test can fail: planted figures ------------------------------------------------


@pytest.mark.parametrize(
    "stale",
    [
        "On our data f3 correlates with r = +0.47.",
        "ChiMerge cuts f3 into 10 intervals on our sample.",
        "The paper's state reached the ball in 16.1 actions on average.",
        "It reached the ball from 99.5 % of the starts.",
        "The paper's state reached the ball from 100 % of the starts.",
        "about 18 actions",
        "The paper's state: 58,223 actions, and ours 10 intervals at +0.47.",
    ],
)
def test_a_planted_stale_figure_is_caught(stale: str) -> None:
    assert unaccounted(stale), stale


@pytest.mark.parametrize(
    "fine",
    [
        "Table 3 gives f2 r = 0.62 and f3 0.60; eq. (1), section 4.3, notebooks 04 and 05.",
        "In the paper 58,223 random actions gave 459 series; its first interval holds 3.6 %.",
        "Berkeley (1709) and Kerber (1992); ChiMerge at 0.95, threshold 16.92, 14 intervals.",
        "Our r is {eval}`said.r_f3` and `run_experiment(seed=1)` is code.",
        "a1 pivots left; f1..f9; [03 · stimulus](03_selection.ipynb); class 10 holds 1.",
    ],
)
def test_references_paper_numbers_years_and_eval_pass(fine: str) -> None:
    assert not unaccounted(fine), unaccounted(fine)


def test_a_changed_default_fails_the_page() -> None:
    # the prose may name R_THRESHOLD's value only while it is the library's
    text = f"The r-threshold is {R_THRESHOLD:g}."
    assert not unaccounted(text)
    assert unaccounted(text.replace(f"{R_THRESHOLD:g}", "0.45"))


def test_paper_values_hold_the_papers_own_numbers() -> None:
    # independent of the scan: a few the prose quotes, as the paper prints them
    for value in (58223, 459, 0.62, 0.6, 2.9, 16.92, 2381, 14, 85, 161):
        assert any(math.isclose(value, v) for v in PAPER), value
    assert np.isclose(paper.TABLE4.counts[0].sum() / paper.TABLE4.counts.sum(), 0.0357, atol=5e-4)
