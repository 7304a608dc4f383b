"""The widgets as a student meets them: notebooks 03 and 04 in JupyterLab, in a browser.

The module fixture starts JupyterLab (``jupyter lab``, no browser of its own) on a free
localhost port with a random token, in a temporary folder that holds a copy of the
two notebooks, and stops it (and its kernels) at the end. Each test opens one notebook
in Debian's headless Chromium, driven by playwright, runs all its cells from the menu
command, then moves the widgets as a student would and checks what they redraw:

- 03: the r-threshold (0.5 -> 0.3, signed; then absolute; then 0.5 again) changes the
  features selected on the paper's numbers, and the whole table under the figure, to
  exactly what :func:`berkeley.selection.select_from_summary` gives for that rule (so
  every reason, ``|r| = ...`` included, stays in its "why" cell); the selection on our
  data can only grow as the threshold falls.
- 04: the significance from 0.95 to 0.5 (dragged, one redraw on release) lowers the
  printed chi2 threshold to ``scipy.stats.chi2.ppf(0.5, 9)`` and gives more intervals;
  only the slider that "set by" chooses is shown; a chi2 of 60 gives fewer intervals,
  and the slider's largest value leaves one interval of ours and of the paper's (the
  threshold where merging stops is within its reach).

Opening a notebook must leave it unmodified (its metadata is what JupyterLab writes),
and each widget carries the note on what a kernel restart does
(``berkeley.plotting.RESTART_NOTE``).

Every page must show no widget error ("Error displaying widget", "Model not found"),
log no console error, make no request that fails or goes to another host. The time from
each move to the redrawn output is printed (``pytest -s``), and a screenshot of each
notebook is saved in the test's temporary folder.

Chromium missing: skipped with the reason, except with ``CI=true``, where it fails.
"""

from __future__ import annotations

import json
import os
import re
import shutil
import signal
import socket
import subprocess
import sys
import time
import urllib.request
import uuid
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path

import pytest
import scipy.stats
from browser_pages import PageProblems
from paths import ROOT as REPO

from berkeley import paper
from berkeley.config import WorldConfig
from berkeley.selection import TABLE_HEADER, paper_scales, select_from_summary

pytestmark = pytest.mark.browser

IMAGE_SIZE = (WorldConfig().camera.width_px, WorldConfig().camera.height_px)
NOTEBOOKS = ("03_selection.ipynb", "04_chimerge.ipynb")
SERVER_START_S = 60
RUN_ALL_MS = 90_000  # one notebook's cells (the experiment is read from the cache)
REDRAW_MS = 30_000  # one slider move until its output is redrawn
WIDGET_ERRORS = ("Error displaying widget", "Model not found")
# User settings of the temporary JupyterLab: no news toast over the widgets.
SETTINGS = {"@jupyterlab/apputils-extension/notification": {"fetchNews": "false"}}


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


@dataclass
class Lab:
    url: str  # http://127.0.0.1:port/
    token: str
    root: Path  # the folder JupyterLab serves


@pytest.fixture(scope="module")
def lab(tmp_path_factory: pytest.TempPathFactory) -> Iterator[Lab]:
    """JupyterLab on a free port with a token, serving a copy of the notebooks."""
    base = tmp_path_factory.mktemp("jupyterlab")
    root = base / "notebooks"
    root.mkdir()
    for name in NOTEBOOKS:
        shutil.copy(REPO / "notebooks" / name, root / name)
    settings = base / "settings"
    for plugin, values in SETTINGS.items():
        path = settings / f"{plugin}.jupyterlab-settings"
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(json.dumps(values))
    port, token = _free_port(), uuid.uuid4().hex
    env = {
        **os.environ,
        "JUPYTERLAB_SETTINGS_DIR": str(settings),
        "JUPYTERLAB_WORKSPACES_DIR": str(base / "workspaces"),
        "JUPYTER_RUNTIME_DIR": str(base / "runtime"),
        "PYTHONPATH": os.pathsep.join(filter(None, [str(REPO), os.environ.get("PYTHONPATH")])),
    }
    log = open(base / "jupyterlab.log", "w")  # noqa: SIM115 (closed at teardown)
    server = subprocess.Popen(
        [
            sys.executable,
            "-m",
            "jupyterlab",
            "--no-browser",
            f"--port={port}",
            "--ServerApp.port_retries=0",
            "--ServerApp.ip=127.0.0.1",
            f"--ServerApp.root_dir={root}",
            f"--IdentityProvider.token={token}",
            "--LabApp.expose_app_in_browser=True",
            "--LabApp.extension_manager=readonly",  # never asks PyPI for extensions
            "--allow-root",  # CI runs as root
        ],
        cwd=root,
        env=env,
        stdout=log,
        stderr=subprocess.STDOUT,
        start_new_session=True,  # its own process group: the kernels go with it
    )
    url = f"http://127.0.0.1:{port}/"
    try:
        _wait_for_server(url, token, server, base / "jupyterlab.log")
        yield Lab(url, token, root)
    finally:
        _stop(server)
        log.close()


def _wait_for_server(url: str, token: str, server: subprocess.Popen, log: Path) -> None:
    deadline = time.monotonic() + SERVER_START_S
    while time.monotonic() < deadline:
        if server.poll() is not None:
            pytest.fail(f"JupyterLab exited with {server.returncode}:\n{log.read_text()[-3000:]}")
        try:
            with urllib.request.urlopen(f"{url}api/status?token={token}", timeout=2) as reply:
                if reply.status == 200:
                    return
        except OSError:
            time.sleep(0.3)
    pytest.fail(f"JupyterLab did not answer within {SERVER_START_S} s:\n{log.read_text()[-3000:]}")


def _stop(server: subprocess.Popen) -> None:
    """SIGTERM to JupyterLab's process group (it shuts its kernels down), then SIGKILL."""
    for sig, wait_s in ((signal.SIGTERM, 15), (signal.SIGKILL, 5)):
        if server.poll() is not None:
            return
        try:
            os.killpg(server.pid, sig)
        except ProcessLookupError:
            return
        try:
            server.wait(wait_s)
        except subprocess.TimeoutExpired:
            continue


# --- one notebook in the page -------------------------------------------------------------


# The notebook panel of a path, in the page's JupyterLab (exposed as window.jupyterapp).
PANEL = """(path) => Array.from(window.jupyterapp ? window.jupyterapp.shell.widgets('main') : [])
    .find(w => w.context && w.context.path === path)"""


def open_and_run(browser: object, lab: Lab, name: str) -> tuple[object, PageProblems]:
    """Open a notebook in JupyterLab, run all its cells, wait until the kernel is idle."""
    page = browser.new_page(viewport={"width": 1400, "height": 1000})
    page.set_default_timeout(REDRAW_MS)
    problems = PageProblems(page, lab.url)
    # a workspace of its own, so no tab of another notebook is restored beside it
    page.goto(f"{lab.url}lab/workspaces/{Path(name).stem}/tree/{name}?token={lab.token}")
    page.wait_for_function(
        f"""(path) => {{
            const w = ({PANEL})(path);
            const kernel = w && w.sessionContext.session && w.sessionContext.session.kernel;
            return kernel && kernel.connectionStatus === 'connected' && kernel.status === 'idle';
        }}""",
        arg=name,
        timeout=SERVER_START_S * 1000,
    )
    page.wait_for_timeout(500)  # the kernel's language_info is written on connection
    dirty = page.evaluate(f"(path) => ({PANEL})(path).context.model.dirty", name)
    assert dirty is False, f"{name} is marked modified as soon as it is opened"
    started = time.perf_counter()
    page.evaluate(
        f"""(path) => {{
            window.jupyterapp.shell.activateById(({PANEL})(path).id);
            return window.jupyterapp.commands.execute('notebook:run-all-cells');
        }}""",
        name,
    )
    page.wait_for_function(
        f"""(path) => {{
            const w = ({PANEL})(path);
            const code = w.content.widgets.filter(c => c.model.type === 'code');
            return w.sessionContext.session.kernel.status === 'idle'
                && code.every(c => c.model.executionCount !== null);
        }}""",
        arg=name,
        timeout=RUN_ALL_MS,
        polling=250,
    )
    errors = page.evaluate(
        f"""(path) => ({PANEL})(path).content.widgets
            .filter(c => c.model.type === 'code')
            .flatMap(c => c.model.outputs.toJSON())
            .filter(o => o.output_type === 'error')
            .map(o => o.ename + ': ' + o.evalue)""",
        name,
    )
    assert errors == [], f"{name}: cells raised {errors}"
    print(f"{name}: all cells ran in {time.perf_counter() - started:.1f} s")
    return page, problems


def close(page: object, name: str) -> None:
    """Shut the notebook's kernel down (it would take a core's share for nothing), close."""
    page.evaluate(f"(path) => ({PANEL})(path).sessionContext.shutdown()", name)
    page.close()


def interact_with(page: object, label: str) -> object:
    """The interact box (controls and output) that holds the control labelled ``label``."""
    control = page.locator(".widget-label", has_text=re.compile(f"^{label}$"))
    page.locator(
        ".widget-interact .widget-label", has_text=re.compile(f"^{label}$")
    ).first.wait_for(state="attached")
    box = page.locator(".widget-interact", has=control).first
    box.scroll_into_view_if_needed()  # as a student scrolls to it; off screen it is not drawn
    return box


def slider(box: object, label: str) -> object:
    label_el = box.page.locator(".widget-label", has_text=re.compile(f"^{label}$"))
    return box.locator(".widget-slider", has=label_el).first


def wait_for_output(box: object, pattern: str, started: float) -> tuple[re.Match, float]:
    """Wait until the box's output matches ``pattern``; return the match and the seconds
    since ``started`` (``time.perf_counter()`` when the widget was moved)."""
    output = box.locator(".widget-output").first
    output.page.wait_for_function(
        "([el, pattern]) => new RegExp(pattern).test(el.textContent)",
        arg=[output.element_handle(), pattern.replace("(?P<", "(?<")],
        timeout=REDRAW_MS,
        polling="raf",
    )
    elapsed = time.perf_counter() - started
    return re.search(pattern, output.text_content()), elapsed


def type_into_readout(control: object, value: str) -> float:
    """Set a FloatSlider through its editable readout, as a student can; return when."""
    readout = control.locator(".widget-readout")
    readout.click()
    readout.press("Control+a")
    readout.type(value)
    started = time.perf_counter()
    readout.press("Enter")
    return started


def drag_to_left_end(control: object) -> float:
    """Drag a slider's handle past the left end of its track and let go; return when."""
    handle = control.locator(".noUi-handle").first
    track = control.locator(".noUi-target").first
    page = control.page
    control.scroll_into_view_if_needed()
    h, t = handle.bounding_box(), track.bounding_box()
    page.mouse.move(h["x"] + h["width"] / 2, h["y"] + h["height"] / 2)
    page.mouse.down()
    for fraction in (0.66, 0.33, 0.0):  # through the intermediate values, slowly
        page.mouse.move(t["x"] + fraction * t["width"] - 20 * (fraction == 0), h["y"] + 4)
        page.wait_for_timeout(150)
    started = time.perf_counter()
    page.mouse.up()
    return started


# Known and harmless, JupyterLab's own: its cell toolbar measures whether a rendered
# Markdown cell overlaps it (_markdownOverlapsToolbar) and throws on the cells that
# jupyterlab-myst renders (the notebooks' {eval} prose needs it; seen with JupyterLab 4.5
# and 4.7, jupyterlab-myst 2.7.0). Nothing on the page changes: the toolbar only skips
# moving itself. Any other uncaught error still fails.
KNOWN_LAB_ERROR = (
    "uncaught: Cannot read properties of undefined (reading 'node')",
    "_markdownOverlapsToolbar)",
)


def known(item: str) -> bool:
    """The one known error above (its thrower's name, whatever the minifier prefixed)."""
    return item.startswith(KNOWN_LAB_ERROR[0]) and item.endswith(KNOWN_LAB_ERROR[1])


def assert_page_clean(page: object, problems: PageProblems, name: str) -> None:
    text = page.locator("body").text_content()  # off screen too (not drawn, still there)
    assert "run this cell again" in text, f"{name}: no kernel-restart note by the widget"
    shown = [e for e in WIDGET_ERRORS if e in text]
    assert shown == [], f"{name}: the page shows {shown}"
    unknown = [item for item in problems.items if not known(item)]
    assert unknown == [], f"{name}:\n" + "\n".join(unknown)


def screenshot(page: object, box: object, path: Path) -> None:
    box.scroll_into_view_if_needed()
    page.screenshot(path=str(path))
    print(f"screenshot: {path}")


def _selected(match: re.Match, group: str) -> list[str]:
    found = match.group(group).strip()
    return [] if found == "none" else [f.strip() for f in found.split(",")]


SELECTED = (
    r"Selected at r-threshold (?P<t>[\d.]+) \((?P<mode>\w+), minimum variation [\d.]+\): "
    r"on the paper's numbers (?P<paper>[^;]+); on ours (?P<ours>[^.]+)\."
)
INTERVALS = r"(?P<n>\d+) intervals at chi2 threshold (?P<t>[\d.]+)"
# one interval of ours and one of the paper's: merging has stopped
ALL_MERGED = r"\b1 intervals at chi2 threshold (?P<t>[\d.]+),.*the paper's Table 4: 1 intervals"


# --- the tests ----------------------------------------------------------------------------


def test_selection_widget_in_notebook_03(browser: object, lab: Lab, tmp_path: Path) -> None:
    page, problems = open_and_run(browser, lab, "03_selection.ipynb")
    try:
        box = interact_with(page, "r-threshold")
        wait_for_output(box, _selected_at(0.5, "signed"), 0.0)
        ours_at = {}
        moves = [  # (what the student does, r-threshold and comparison afterwards)
            ("r-threshold 0.5 -> 0.3", 0.3, "signed"),
            ("compare signed -> absolute", 0.3, "absolute"),
            ("r-threshold 0.3 -> 0.5", 0.5, "absolute"),
        ]
        for what, r_threshold, mode in moves:
            if what.startswith("compare"):
                started = time.perf_counter()
                box.locator("button", has_text=re.compile(f"^{mode}$")).click()
            else:
                started = type_into_readout(slider(box, "r-threshold"), f"{r_threshold}")
            shown, seconds = wait_for_output(box, _selected_at(r_threshold, mode), started)
            print(f"03 {what}: output redrawn after {seconds:.2f} s")
            expected = select_from_summary(
                paper.TABLE3,
                paper.TABLE2,
                names=paper.FEATURE_NAMES,
                r_threshold=r_threshold,
                mode=mode,
                scale=paper_scales(IMAGE_SIZE),  # as the notebook reads Table 2
            )
            assert _selected(shown, "paper") == expected.selected, what
            assert _table_rows(box) == [row.cells() for row in expected.rows], what
            ours_at[r_threshold, mode] = set(_selected(shown, "ours"))
        assert ours_at[0.5, "absolute"] <= ours_at[0.3, "absolute"]
        screenshot(page, box, tmp_path / "03_selection.png")
        assert_page_clean(page, problems, "03_selection")
    finally:
        close(page, "03_selection.ipynb")


def _selected_at(r_threshold: float, mode: str) -> str:
    return SELECTED.replace("(?P<t>[\\d.]+)", f"{r_threshold:.2f}").replace("(?P<mode>\\w+)", mode)


def _table_rows(box: object) -> list[list[str]]:
    """The cells of the table under the figure, as the page shows them (header checked)."""
    table = box.locator(".widget-output table").first
    table.locator("tbody tr").last.wait_for()  # the table comes after the line above it
    header = table.locator("th").all_inner_texts()
    assert header == list(TABLE_HEADER), header
    return [row.locator("td").all_inner_texts() for row in table.locator("tbody tr").all()]


def test_threshold_widget_in_notebook_04(browser: object, lab: Lab, tmp_path: Path) -> None:
    page, problems = open_and_run(browser, lab, "04_chimerge.ipynb")
    try:
        box = interact_with(page, "significance")
        level, chi2 = slider(box, "significance"), slider(box, "chi2")
        start, _ = wait_for_output(box, INTERVALS, 0.0)
        assert start.group("t") == f"{scipy.stats.chi2.ppf(0.95, 9):.2f}"
        assert level.is_visible() and not chi2.is_visible(), "only the acting slider is shown"
        # every text the output shows from now on, to count the redraws of one drag
        box.locator(".widget-output").first.evaluate(
            """el => { window.__seen = [];
                new MutationObserver(() => window.__seen.push(el.textContent))
                    .observe(el, {childList: true, subtree: true, characterData: true}); }"""
        )

        started = drag_to_left_end(level)
        low = f"{scipy.stats.chi2.ppf(0.5, 9):.2f}"
        moved, seconds = wait_for_output(box, INTERVALS.replace("(?P<t>[\\d.]+)", low), started)
        print(f"04 significance 0.95 -> 0.5 (drag): output redrawn after {seconds:.2f} s")
        assert int(moved.group("n")) > int(start.group("n"))
        page.wait_for_timeout(1000)  # a redraw for an intermediate value would come late
        thresholds = {
            m[1]
            for t in page.evaluate("window.__seen")
            for m in re.finditer(r"intervals at chi2 threshold ([\d.]+)", t)
        }
        assert thresholds <= {start.group("t"), low}, f"redrawn for {thresholds} in one drag"

        started = time.perf_counter()
        box.locator("button", has_text=re.compile("^threshold$")).click()
        back, seconds = wait_for_output(box, INTERVALS.replace("(?P<t>[\\d.]+)", "16.92"), started)
        print(f"04 set by significance -> threshold: output redrawn after {seconds:.2f} s")
        assert chi2.is_visible() and not level.is_visible(), "only the acting slider is shown"

        started = type_into_readout(chi2, "60")
        high, seconds = wait_for_output(box, INTERVALS.replace("(?P<t>[\\d.]+)", "60.00"), started)
        print(f"04 chi2 16.92 -> 60: output redrawn after {seconds:.2f} s")
        assert int(high.group("n")) < int(back.group("n"))

        started = type_into_readout(chi2, "100000")  # past the end: the slider's largest
        top, seconds = wait_for_output(box, ALL_MERGED, started)
        print(f"04 chi2 60 -> its largest ({top.group('t')}): output redrawn after {seconds:.2f} s")
        screenshot(page, box, tmp_path / "04_chimerge.png")
        assert_page_clean(page, problems, "04_chimerge")
    finally:
        close(page, "04_chimerge.ipynb")
