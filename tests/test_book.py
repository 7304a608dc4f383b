"""The static book, built once per test run and read in a real browser.

The session fixture runs ``python scripts/build_book.py`` (into the usual
``book/_build``), serves ``book/_build/html`` on a localhost port, and every page of
``book/_toc.yml`` is opened in Debian's headless Chromium, driven by playwright. A page
passes when it logs no console error, every request it makes succeeds and stays on
localhost, its math is typeset by MathJax, every image has loaded, and every widget has
been drawn. A threshold player (matplotlib's ``to_jshtml``) must show another frame when
its slider is moved. A static scan checks that no page names another host for anything
it loads.

Chromium missing: skipped with the reason, except with ``CI=true``, where it fails.
"""

from __future__ import annotations

import fcntl
import functools
import http.server
import os
import re
import subprocess
import sys
import threading
import uuid
from collections.abc import Iterator
from pathlib import Path

import pytest
import yaml
from browser_pages import PageProblems

pytestmark = pytest.mark.browser

REPO = Path(__file__).resolve().parents[1]
BOOK = REPO / "book"
BUILD = BOOK / "_build"
HTML = BUILD / "html"
# The pages of the course, as the issue names them (book/_toc.yml must list exactly these).
COURSE_NOTEBOOKS = [
    "notebooks/00_idea",
    "notebooks/01_world",
    "notebooks/02_camera",
    "notebooks/03_selection",
    "notebooks/04_chimerge",
    "notebooks/05_qlearning",
    "notebooks/06_beyond",
]
# every student version the generator wrote (exercises/NN_name.ipynb), none of the sources
STUDENT_EXERCISES = [
    f"exercises/{p.stem}" for p in sorted((REPO / "exercises").glob("[0-9][0-9]_*.ipynb"))
]
# What a browser would fetch: src= of any element, href= of <link>, CSS url() and @import.
EXTERNAL_LOAD = re.compile(
    r"""(?:\bsrc\s*=\s*["']?|<link\b[^>]*\bhref\s*=\s*["']?|url\(\s*["']?|@import\s+["'])"""
    r"""(?P<url>(?:https?:)?//[^"'\s)>]+)""",
    re.IGNORECASE,
)
PAGE_TIMEOUT_MS = 60_000


def _entries(node: dict) -> Iterator[str]:
    """Yield the ``file:`` entries under one toc node, depth first, in reading order."""
    if "file" in node:
        yield node["file"]
    for key in ("parts", "chapters", "sections"):
        for child in node.get(key, []):
            yield from _entries(child)


def toc_pages() -> list[str]:
    """Return the book's pages (docnames, no suffix) in the order of ``book/_toc.yml``."""
    toc = yaml.safe_load((BOOK / "_toc.yml").read_text(encoding="utf8"))
    return [toc["root"], *(re.sub(r"\.(md|ipynb)$", "", f) for f in _entries(toc))]


def source_of(page: str) -> Path | None:
    """Return the source file of a toc page, or ``None`` if it is not written yet."""
    found = [p for p in (BOOK / f"{page}.md", BOOK / f"{page}.ipynb") if p.is_file()]
    return found[0] if found else None


PAGES = toc_pages()


# --- the table of contents (no browser needed) -------------------------------------------


def test_toc_lists_every_notebook_and_exercise_and_no_solution() -> None:
    pages = toc_pages()
    assert pages[0] == "intro"
    assert [p for p in pages if p.startswith("notebooks/")] == COURSE_NOTEBOOKS
    assert [p for p in pages if p.startswith("exercises/")] == STUDENT_EXERCISES
    assert "references" in pages
    assert not [p for p in pages if "source" in p or "_build" in p]


def test_notebooks_and_exercises_are_reached_through_symlinks() -> None:
    # A toc entry that points outside book/ is silently dropped, so the book reaches the
    # course folders through these two links instead of copies.
    for name in ("notebooks", "exercises"):
        link = BOOK / name
        assert link.is_symlink(), f"book/{name} must be a symlink"
        assert os.readlink(link) == f"../{name}"


# --- the build, once per run (shared between pytest-xdist workers) -----------------------


def _run_id() -> str:
    """Return an id shared by every xdist worker of this run (one per plain run)."""
    return os.environ.get("PYTEST_XDIST_TESTRUNUID") or _PLAIN_RUN_ID


_PLAIN_RUN_ID = uuid.uuid4().hex


@pytest.fixture(scope="session")
def built_html() -> Path:
    """Build the book once for this run; return ``book/_build/html``.

    Skips while none of the course notebooks the toc lists exists yet (they land after
    the book). Workers of one run share the build through a lock and a stamp file.
    """
    notebooks = [p for p in PAGES if p.startswith("notebooks/")]
    if notebooks and all(source_of(p) is None for p in notebooks):
        pytest.skip("the course notebooks the toc lists are not written yet")
    BUILD.mkdir(exist_ok=True)
    stamp, log = BUILD / ".test-run", BUILD / "build.log"
    with open(BUILD / ".test-build.lock", "w") as lock:
        fcntl.flock(lock, fcntl.LOCK_EX)
        if not (stamp.is_file() and stamp.read_text().split()[0] == _run_id()):
            with open(log, "w") as out:
                code = subprocess.run(
                    [sys.executable, str(REPO / "scripts" / "build_book.py")],
                    cwd=REPO,
                    stdout=out,
                    stderr=subprocess.STDOUT,
                ).returncode
            stamp.write_text(f"{_run_id()} {code}\n")
    code = int(stamp.read_text().split()[1])
    if code != 0:
        tail = "\n".join(log.read_text(errors="replace").splitlines()[-40:])
        pytest.fail(f"the book build failed (exit {code}); full log {log}:\n{tail}")
    return HTML


class _QuietHandler(http.server.SimpleHTTPRequestHandler):
    def log_message(self, format: str, *args: object) -> None:
        """Keep the test output free of one line per request."""


@pytest.fixture(scope="session")
def site(built_html: Path) -> Iterator[str]:
    """Serve the built book on a free localhost port; yield its base URL."""
    handler = functools.partial(_QuietHandler, directory=str(built_html))
    server = http.server.ThreadingHTTPServer(("127.0.0.1", 0), handler)
    thread = threading.Thread(target=server.serve_forever, daemon=True)
    thread.start()
    yield f"http://127.0.0.1:{server.server_address[1]}/"
    server.shutdown()
    server.server_close()


def open_page(browser: object, site: str, page_name: str) -> tuple[object, PageProblems]:
    """Open one book page, wait until it and its scripts are idle; return it and its log."""
    page = browser.new_page()
    page.set_default_timeout(PAGE_TIMEOUT_MS)
    problems = PageProblems(page, site)
    page.goto(site + page_name + ".html", wait_until="networkidle")
    # Every <img> is fetched now, even one the theme marks loading="lazy" further down.
    page.evaluate(
        """() => Promise.all([...document.images].map(img => {
               img.loading = "eager";
               return img.complete ? null : new Promise(done => {
                   img.addEventListener("load", done); img.addEventListener("error", done);
               });
           }))"""
    )
    return page, problems


# --- every page in the browser -----------------------------------------------------------


@pytest.mark.parametrize("page_name", PAGES)
def test_page_loads_cleanly_with_math_figures_and_widgets(
    browser: object, site: str, page_name: str
) -> None:
    page, problems = open_page(browser, site, page_name)
    try:
        math = page.locator(".math").count()
        if math:
            page.wait_for_function(
                "() => window.MathJax && MathJax.startup && MathJax.startup.promise"
            )
            page.evaluate("() => MathJax.startup.promise")
            typeset = page.locator(".math mjx-container").count()
            assert typeset >= math, f"MathJax typeset {typeset} of {math} math elements"
            assert page.locator("mjx-merror").count() == 0, "MathJax reported a TeX error"
        broken = page.evaluate(
            "() => [...document.images].filter(i => !(i.complete && i.naturalWidth > 0))"
            ".map(i => i.id || i.src.slice(0, 80))"
        )
        assert broken == [], f"images that did not load: {broken}"
        views = page.locator('script[type="application/vnd.jupyter.widget-view+json"]').count()
        if views:
            # The manager draws each view into a <div class="widget-subarea"> of its own.
            page.wait_for_selector(".widget-subarea > .jupyter-widgets", state="attached")
            drawn = page.locator(".widget-subarea > .jupyter-widgets").count()
            assert drawn >= views, f"{drawn} of {views} widgets drawn"
        assert problems.items == [], "\n".join(problems.items)
    finally:
        page.close()


def _pages_with_players(html: Path) -> list[str]:
    return [
        p
        for p in PAGES
        if (html / f"{p}.html").is_file()
        and 'class="anim-slider"' in (html / f"{p}.html").read_text(encoding="utf8")
    ]


def test_threshold_players_change_frame_when_scrubbed(
    browser: object, site: str, built_html: Path
) -> None:
    players = _pages_with_players(built_html)
    assert players, "no page has a threshold player (matplotlib to_jshtml)"
    for page_name in players:
        page, problems = open_page(browser, site, page_name)
        try:
            sliders = page.locator("input.anim-slider")
            for index in range(sliders.count()):
                slider = sliders.nth(index)
                frame = page.locator(
                    "#" + slider.get_attribute("id").replace("_anim_slider", "_anim_img")
                )
                page.wait_for_function("(s) => Number(s.max) > 0", arg=slider.element_handle())
                before = frame.get_attribute("src")
                target = slider.get_attribute("max")
                if slider.input_value() == target:
                    target = slider.get_attribute("min")
                slider.evaluate(
                    "(s, v) => { s.value = v; s.dispatchEvent(new Event('input')); }", target
                )
                after = frame.get_attribute("src")
                assert before and after, f"{page_name}: player {index} shows no frame"
                assert after != before, f"{page_name}: player {index} frame did not change"
            assert problems.items == [], "\n".join(problems.items)
        finally:
            page.close()


def test_no_page_names_another_host_for_what_it_loads(built_html: Path) -> None:
    offenders = []
    files = [*built_html.rglob("*.html"), *built_html.rglob("*.css")]
    for path in files:
        if "_sources" in path.parts:
            continue
        for match in EXTERNAL_LOAD.finditer(path.read_text(encoding="utf8", errors="replace")):
            offenders.append(f"{path.relative_to(built_html)}: {match.group('url')}")
    assert files, "the build wrote no HTML"
    assert offenders == [], "\n".join(offenders)
