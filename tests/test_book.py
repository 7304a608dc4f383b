"""The static book, built once per test run and read in a real browser.

The session fixture runs ``berkeley book`` (:func:`berkeley.book.build`, into the usual
``book/_build``). That build is the one execution of the course's notebooks in a test
run: nbmake leaves them to it (``conftest.py``) and one test per notebook reads how its
execution went from the build's record (``book/_build/execution.json``).

The site is served on a localhost port by :func:`berkeley.book.make_server` (the code of
``berkeley book --serve``), and every page of ``book/_toc.yml`` is opened in Debian's
headless Chromium, driven by playwright. A page passes when it logs no console error,
every request it makes succeeds and stays on localhost, its math is typeset by MathJax,
every image has loaded, and it shows no control that needs a kernel (a widget would be
a dead slider; the build puts one line there saying where the live version runs). A
threshold player (matplotlib's ``to_jshtml``) must show another frame when its slider
is moved. The zipped site (``berkeley book --zip``) is unpacked into a scratch folder
and read from disk (``file://``) the same way, with no request leaving the machine. A
static scan checks that no page names another host for anything it loads, and zizmor,
a linter for GitHub workflows, checks the Pages workflow, which cannot run here.

Chromium missing: the browser tests are skipped with the reason, except with
``CI=true``, where they fail.
"""

from __future__ import annotations

import fcntl
import json
import os
import re
import shutil
import subprocess
import sys
import threading
import urllib.error
import urllib.parse
import urllib.request
import uuid
import zipfile
from collections.abc import Iterator
from pathlib import Path

import pytest
import yaml
from browser_pages import PageProblems
from paths import ROOT as REPO
from paths import STUDENT_DIR

from berkeley import book

browser_test = pytest.mark.browser

BOOK = REPO / "book"
BUILD = BOOK / "_build"
HTML = BUILD / "html"
# The course's notebooks, as the files on disk give them: book/_toc.yml, the course's one
# manifest, must list exactly these (and the exercises below), in this order.
COURSE_NOTEBOOKS = [
    f"notebooks/{p.stem}" for p in sorted((REPO / "notebooks").glob("[0-9][0-9]_*.ipynb"))
]
# every student version the generator wrote (exercises/NN_name.ipynb), none of the sources
STUDENT_EXERCISES = [f"exercises/{p.stem}" for p in sorted(STUDENT_DIR.glob("[0-9][0-9]_*.ipynb"))]
# What a browser would fetch: src= of any element, href= of <link>, CSS url() and @import.
EXTERNAL_LOAD = re.compile(
    r"""(?:\bsrc\s*=\s*["']?|<link\b[^>]*\bhref\s*=\s*["']?|url\(\s*["']?|@import\s+["'])"""
    r"""(?P<url>(?:https?:)?//[^"'\s)>]+)""",
    re.IGNORECASE,
)
PAGE_TIMEOUT_MS = 60_000
WORKFLOW = REPO / ".github" / "workflows" / "book.yml"
# A control of ipywidgets as the HTML manager draws it (a player's range input is not one).
WIDGET_CONTROL = ".jupyter-widgets input, .jupyter-widgets button, .jupyter-widgets select"
LIVE_NOTE = ".berkeley-live-note"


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


def test_the_readme_names_the_course_as_the_toc_does() -> None:
    # the README's table of the four parts: "`notebooks/00_idea` ... `06_beyond`"
    first, last = COURSE_NOTEBOOKS[0], Path(COURSE_NOTEBOOKS[-1]).name
    assert f"`{first}` ... `{last}`" in (REPO / "README.md").read_text()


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
    """Build the book once for this run (``berkeley book``); return ``book/_build/html``.

    Fails when a page the toc lists has no source (a book without its notebooks is a
    broken book, not a skipped test). Workers of one run share the build through a lock
    and a stamp file.
    """
    missing = [p for p in PAGES if source_of(p) is None]
    if missing:
        pytest.fail(f"pages the toc lists have no source (.md or .ipynb): {missing}")
    BUILD.mkdir(exist_ok=True)
    stamp, log = BUILD / ".test-run", BUILD / "build.log"
    with open(BUILD / ".test-build.lock", "w") as lock:
        fcntl.flock(lock, fcntl.LOCK_EX)
        if not (stamp.is_file() and stamp.read_text().split()[0] == _run_id()):
            with open(log, "w") as out:
                code = subprocess.run(
                    [sys.executable, "-m", "berkeley.cli", "book", "--book", str(BOOK)],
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


@pytest.fixture(scope="session")
def site(built_html: Path) -> Iterator[str]:
    """Serve the built book as ``berkeley book --serve`` does, on a free localhost port."""
    server = book.make_server(built_html, port=0, quiet=True)
    thread = threading.Thread(target=server.serve_forever, daemon=True)
    thread.start()
    yield f"http://127.0.0.1:{server.server_address[1]}/"
    server.shutdown()
    server.server_close()


@pytest.fixture(scope="session")
def unzipped(built_html: Path, tmp_path_factory: pytest.TempPathFactory) -> Path:
    """The archive of ``berkeley book --zip``, unpacked in a scratch folder; its top folder."""
    scratch = tmp_path_factory.mktemp("classroom")
    archive = book.zip_site(built_html, scratch / "book.zip")
    with zipfile.ZipFile(archive) as z:
        z.extractall(scratch / "unpacked")
    return scratch / "unpacked" / book.ZIP_FOLDER


def open_page(browser: object, site: str, page_name: str) -> tuple[object, PageProblems]:
    """Open one book page, wait until it and its scripts are idle; return it and its log.

    ``site`` is the server's URL or the ``file://`` URL of an unpacked archive. Every
    request to the network that is not the site's own server is refused before it
    leaves (playwright's routing) and listed among the page's problems.
    """
    page = browser.new_page()
    page.set_default_timeout(PAGE_TIMEOUT_MS)
    problems = PageProblems(page, site)
    own = site if site.startswith("http") else None

    def refuse(route: object) -> None:
        problems.items.append(f"refused, would leave the machine: {route.request.url}")
        route.abort()

    page.route(
        lambda url: (
            url.startswith(("http:", "https:", "ws:", "wss:")) and not (own and url.startswith(own))
        ),
        refuse,
    )
    page.goto(f"{site}{page_name}.html", wait_until="networkidle")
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


def check_page(page: object, problems: PageProblems) -> None:
    """Math typeset, every image loaded, no dead control, nothing wrong in the log."""
    math = page.locator(".math").count()
    if math:
        page.wait_for_function("() => window.MathJax && MathJax.startup && MathJax.startup.promise")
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
    controls = page.locator(WIDGET_CONTROL).count()
    assert views == 0 and controls == 0, (
        f"{views} widget views, {controls} widget controls on a page without a kernel"
    )
    notes = page.locator(LIVE_NOTE).count()
    if notes:  # where a live widget was, one line, and a player that works here
        assert page.locator("input.anim-slider").count() >= 1, "a live note, no player"
        assert "JupyterLab" in page.locator(LIVE_NOTE).first.text_content()
    cut = page.evaluate(
        "() => [...document.querySelectorAll('article pre')]"
        ".filter(p => p.scrollWidth > p.clientWidth + 1)"
        ".map(p => p.textContent.trim().slice(0, 60))"
    )
    assert cut == [], f"code boxes whose lines run past the page's edge: {cut}"
    assert problems.items == [], "\n".join(problems.items)


@browser_test
@pytest.mark.parametrize("page_name", PAGES)
def test_page_loads_cleanly_with_math_figures_and_no_dead_control(
    browser: object, site: str, page_name: str
) -> None:
    page, problems = open_page(browser, site, page_name)
    try:
        check_page(page, problems)
    finally:
        page.close()


def _pages_with_players(html: Path) -> list[str]:
    return [
        p
        for p in PAGES
        if (html / f"{p}.html").is_file()
        and 'class="anim-slider"' in (html / f"{p}.html").read_text(encoding="utf8")
    ]


def scrub_players(page: object, page_name: str) -> None:
    """Move every player's slider; each must show another frame."""
    sliders = page.locator("input.anim-slider")
    for index in range(sliders.count()):
        slider = sliders.nth(index)
        frame = page.locator("#" + slider.get_attribute("id").replace("_anim_slider", "_anim_img"))
        page.wait_for_function("(s) => Number(s.max) > 0", arg=slider.element_handle())
        before = frame.get_attribute("src")
        target = slider.get_attribute("max")
        if slider.input_value() == target:
            target = slider.get_attribute("min")
        slider.evaluate("(s, v) => { s.value = v; s.dispatchEvent(new Event('input')); }", target)
        after = frame.get_attribute("src")
        assert before and after, f"{page_name}: player {index} shows no frame"
        assert after != before, f"{page_name}: player {index} frame did not change"


@browser_test
def test_threshold_players_change_frame_when_scrubbed(
    browser: object, site: str, built_html: Path
) -> None:
    players = _pages_with_players(built_html)
    assert players, "no page has a threshold player (matplotlib to_jshtml)"
    for page_name in players:
        page, problems = open_page(browser, site, page_name)
        try:
            scrub_players(page, page_name)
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


# --- the notebooks: executed once, by the book build -------------------------------------

COURSE_STEMS = [Path(p).name for p in COURSE_NOTEBOOKS]


@pytest.mark.parametrize("notebook", COURSE_STEMS)
def test_course_notebook_runs_in_the_book_build(built_html: Path, notebook: str) -> None:
    # nbmake leaves the course's notebooks to this test when it is collected (conftest.py)
    record = json.loads(book.execution_record(BOOK).read_text(encoding="utf8"))
    ran = record.get(f"notebooks/{notebook}")
    assert ran is not None, f"the book build did not execute {notebook}: {sorted(record)}"
    assert ran["succeeded"], f"{notebook} failed in the book build: {ran['error']}"
    assert not (built_html / "reports" / f"{notebook}.err.log").exists()
    print(f"{notebook}: executed in {ran['runtime']:.1f} s")


def test_the_book_executes_no_exercise(built_html: Path) -> None:
    # the student versions are published as students get them: stubs, no outputs
    record = json.loads(book.execution_record(BOOK).read_text(encoding="utf8"))
    assert not [d for d in record if d.startswith("exercises/")]


# --- the launch buttons: each notebook page opens its own notebook ---------------------


def launch_links(html: Path) -> dict[str, str]:
    """The page's launch menu: provider (Binder, JupyterHub, Colab) -> the link's URL."""
    text = html.read_text(encoding="utf8")
    found = re.findall(r'<a href="([^"]+)"[^>]*?title="Launch on ([^"]+)"', text, re.DOTALL)
    return {provider: urllib.parse.unquote(url.replace("&amp;", "&")) for url, provider in found}


def expected_launch_links(page: str) -> dict[str, str]:
    """What each provider must open for ``page``: the notebook the page was built from,
    at its own path in the repository (the book reaches it through a symlink)."""
    config = yaml.safe_load((BOOK / "_config.yml").read_text(encoding="utf8"))
    notebook = (BOOK / f"{page}.ipynb").resolve().relative_to(REPO).as_posix()
    repo, branch = config["repository"]["url"], config["repository"]["branch"]
    owner_name = repo.removeprefix("https://github.com/")
    urls = {k: config["launch_buttons"][f"{k}_url"] for k in ("binderhub", "jupyterhub", "colab")}
    folder = repo.rsplit("/", 1)[1]  # where nbgitpuller clones the course
    pull = f"repo={repo}&urlpath=lab/tree/{folder}/{notebook}&branch={branch}"
    return {
        "Binder": f"{urls['binderhub']}/v2/gh/{owner_name}/{branch}?urlpath=lab/tree/{notebook}",
        "JupyterHub": f"{urls['jupyterhub']}/hub/user-redirect/git-pull?{pull}",
        "Colab": f"{urls['colab']}/github/{owner_name}/blob/{branch}/{notebook}",
    }


@pytest.mark.parametrize("page", PAGES)
def test_each_notebook_page_launches_its_own_notebook(built_html: Path, page: str) -> None:
    links = launch_links(built_html / f"{page}.html")
    if source_of(page) is None or source_of(page).suffix != ".ipynb":
        assert links == {}, f"{page} is no notebook, yet has launch links"
        return
    assert links == expected_launch_links(page)
    # the path the links name is a file of the repository, not a way through book/'s links
    notebook = REPO / links["Colab"].split("/blob/", 1)[1].split("/", 1)[1]
    assert notebook.is_file() and not notebook.parent.is_symlink()
    assert notebook.parent.parent == REPO


# --- publishing: the server, the archive, the workflow -----------------------------------


def test_server_answers_a_missing_page_with_the_404_page(site: str, built_html: Path) -> None:
    with pytest.raises(urllib.error.HTTPError) as missing:
        urllib.request.urlopen(site + "notebooks/no_such_page.html", timeout=30)
    assert missing.value.code == 404
    body = missing.value.read().decode("utf8")
    assert body == (built_html / "404.html").read_text(encoding="utf8")
    assert "Page not found" in body and not EXTERNAL_LOAD.search(body)
    with urllib.request.urlopen(site + "notebooks/03_selection.html", timeout=30) as found:
        assert found.status == 200


def test_zip_holds_every_page_under_one_folder_and_no_build_bookkeeping(
    built_html: Path, tmp_path: Path
) -> None:
    archive = book.zip_site(built_html, tmp_path / "book.zip")
    with zipfile.ZipFile(archive) as z:
        names = z.namelist()
        assert z.testzip() is None
    assert all(n.startswith(f"{book.ZIP_FOLDER}/") for n in names)
    inside = {n.removeprefix(f"{book.ZIP_FOLDER}/") for n in names}
    for page in [*PAGES, "404", "search"]:
        assert f"{page}.html" in inside, f"{page}.html missing from the archive"
    assert not [n for n in inside if n == ".buildinfo" or n.startswith(".doctrees")]
    assert "_static/mathjax/tex-mml-chtml.js" in inside


def test_berkeley_book_zip_writes_the_archive_of_the_last_build(
    built_html: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    from berkeley.cli import main

    out = tmp_path / "for-the-lab.zip"
    assert main(["book", "--book", str(BOOK), "--no-build", "--zip", str(out)]) == 0
    assert f"wrote {out}" in capsys.readouterr().out
    with zipfile.ZipFile(out) as z:
        assert f"{book.ZIP_FOLDER}/index.html" in z.namelist()


def test_berkeley_book_rejects_a_bad_port(capsys: pytest.CaptureFixture[str]) -> None:
    from berkeley.cli import main

    with pytest.raises(SystemExit) as exit_:
        main(["book", "--serve", "--port", "-1"])
    assert exit_.value.code == 2
    assert "--port: expected an integer >= 0, got -1" in capsys.readouterr().err


def test_zip_is_refused_without_a_built_site(tmp_path: Path) -> None:
    with pytest.raises(book.BookError, match="html must be a built site"):
        book.zip_site(tmp_path, tmp_path / "book.zip")


def test_pages_workflow_builds_with_berkeley_book_and_publishes_the_html() -> None:
    workflow = yaml.safe_load(WORKFLOW.read_text(encoding="utf8"))
    steps = [s for job in workflow["jobs"].values() for s in job["steps"]]
    runs = [s.get("run", "") for s in steps]
    uses = [s.get("uses", "").split("@")[0] for s in steps]
    assert "berkeley book" in runs
    upload = next(s for s in steps if s.get("uses", "").startswith("actions/upload-pages"))
    assert upload["with"]["path"] == "book/_build/html"
    assert "actions/deploy-pages" in uses
    assert workflow["jobs"]["deploy"]["needs"] == "build"


def test_pages_workflow_passes_zizmor() -> None:
    zizmor = shutil.which("zizmor", path=str(Path(sys.executable).parent)) or shutil.which("zizmor")
    if zizmor is None:
        pytest.fail("zizmor not found: pip install -e '.[test]'")
    result = subprocess.run(
        [zizmor, "--offline", "--persona", "pedantic", "--no-progress", str(WORKFLOW)],
        capture_output=True,
        text=True,
    )
    assert result.returncode == 0, result.stdout + result.stderr


def test_zizmor_finds_what_the_workflow_avoids(tmp_path: Path) -> None:
    # the linter does look: the same workflow with an unpinned action fails it
    text = WORKFLOW.read_text(encoding="utf8")
    bad = tmp_path / "book.yml"
    bad.write_text(re.sub(r"actions/checkout@[0-9a-f]{40}", "actions/checkout@v4", text))
    zizmor = shutil.which("zizmor", path=str(Path(sys.executable).parent)) or "zizmor"
    result = subprocess.run(
        [zizmor, "--offline", "--persona", "pedantic", "--no-progress", str(bad)],
        capture_output=True,
        text=True,
    )
    assert result.returncode != 0 and "unpinned-uses" in result.stdout + result.stderr


# --- the archive, opened from disk in the browser ----------------------------------------

ZIPPED_PAGES = ["index", "notebooks/03_selection", "notebooks/04_chimerge", "instructors", "404"]


@browser_test
@pytest.mark.parametrize("page_name", ZIPPED_PAGES)
def test_zipped_site_opens_from_disk_with_nothing_from_the_network(
    browser: object, unzipped: Path, page_name: str
) -> None:
    # open_page refuses (and lists) any request to the network: from disk, all of them
    page, problems = open_page(browser, unzipped.as_uri() + "/", page_name)
    try:
        assert page.url.startswith("file://")
        check_page(page, problems)
        scrub_players(page, page_name)
        if page_name == "index":  # the sidebar leads to the course's pages, on disk
            href = page.locator("nav a[href*='03_selection']").first.get_attribute("href")
            assert not href.startswith(("http:", "https:", "/"))
        assert problems.items == [], "\n".join(problems.items)
    finally:
        page.close()
