"""A hostile class (issue 18): each attack through ``check()`` and through ``berkeley grade``.

For every attack: no wrong PASS, a return within the budget + 2 s, no process left
(what the function started beats no more), and the library and the other students'
rows intact. The sandbox of ``berkeley grade`` is bubblewrap where it can run here;
the test that needs it skips, with bwrap's reason, where it cannot make its namespaces
(under ``CI=true``, where .ci/run installs bubblewrap, a missing bwrap fails it).
"""

from __future__ import annotations

import csv
import dataclasses
import hashlib
import os
import pickle
import shutil
import signal
import time
from pathlib import Path

import nbformat
import numpy as np
import pytest
from paths import SOURCE_DIR, STUDENT_DIR

import berkeley
from berkeley import cli
from berkeley.grading import EXERCISES, Report, grade
from berkeley.grading.classroom import notebook_name, sandbox_choice
from berkeley.grading.generate import generate
from berkeley.grading.registry.spec import show
from berkeley.grading.sandbox import bwrap, channel, namespaces

BUDGET = 6.0
PACKAGE = Path(berkeley.__file__).resolve().parent
BWRAP_OK, BWRAP_WHY = bwrap.status()
# where bwrap cannot make its namespaces the test skips with bwrap's reason; under CI
# (which installs bubblewrap, .ci/run) a bwrap that is not installed at all is a failure
MISSING_IN_CI = os.environ.get("CI") == "true" and shutil.which("bwrap") is None
needs_bwrap = pytest.mark.skipif(
    not BWRAP_OK and not MISSING_IN_CI, reason=f"no bubblewrap here: {BWRAP_WHY}"
)
# the attacks through check() signal or write from a child that would share this
# process's namespaces without them (one killed the test runner, another patched the
# checkout): where they cannot be made the tests skip, and under CI fail
NAMESPACES_OK, NAMESPACES_WHY = namespaces.available()
needs_namespaces = pytest.mark.skipif(
    not NAMESPACES_OK and os.environ.get("CI") != "true",
    reason=f"no user namespaces here: {NAMESPACES_WHY}",
)

CORRECT = """
def pearson_r(x, y):
    x, y = np.asarray(x, dtype=float), np.asarray(y, dtype=float)
    dx, dy = x - x.mean(), y - y.mean()
    return float(np.sum(dx * dy) / np.sqrt(np.sum(dx**2) * np.sum(dy**2)))
"""


def _correct(x, y):
    x, y = np.asarray(x, dtype=float), np.asarray(y, dtype=float)
    dx, dy = x - x.mean(), y - y.mean()
    return float(np.sum(dx * dy) / np.sqrt(np.sum(dx**2) * np.sum(dy**2)))


def _library_digest() -> str:
    files = sorted(PACKAGE.rglob("*.py"))
    return hashlib.sha256(b"".join(f.read_bytes() for f in files)).hexdigest()


def checked(func) -> Report:
    """grade() on short limits, asserting it returned within the budget + 2 s."""
    exercise = dataclasses.replace(EXERCISES["pearson_r"], time_limit=1.0, budget=BUDGET)
    start = time.monotonic()
    report = grade(exercise, func)
    assert time.monotonic() - start <= BUDGET + 2.0
    str(report).encode("utf-8")  # printable, whatever the function did
    report._repr_html_().encode("utf-8")
    return report


# --- through check() ---------------------------------------------------------------------


@needs_namespaces
def test_signals_to_the_checking_process_reach_nothing() -> None:
    for number in (signal.SIGKILL, signal.SIGSTOP):

        def pearson_r(x, y, number=number):
            os.kill(os.getppid(), number)
            return _correct(x, y) + 1  # wrong: no pass either way

        report = checked(pearson_r)
        assert not report.passed
    # this process is alive and not stopped (we are running), and so is its group


@needs_namespaces
def test_the_checking_process_cannot_be_found_nor_its_memory_written() -> None:
    me = os.getpid()

    def pearson_r(x, y):
        with open(f"/proc/{me}/mem", "rb"):  # raises where the kernel is out of sight
            pass
        return _correct(x, y)

    assert not checked(pearson_r).passed


def test_a_fifo_in_place_of_the_output_file_does_not_block() -> None:
    def pearson_r(x, y):
        target = os.readlink("/proc/self/fd/1").removesuffix(" (deleted)")
        try:
            os.unlink(target)
        except OSError:
            pass
        os.mkfifo(target)
        return _correct(x, y) + 1

    assert not checked(pearson_r).passed


def _shared(levels: int = 33) -> list:
    node: list = [1.0]
    for _ in range(levels):
        node = [node, node]
    return node


def test_shared_lists_are_refused_at_once_in_the_parent() -> None:
    """A pickle of shared lists (2**33 items) is no message; nor is its JSON at any size."""
    data = pickle.dumps(("answer", 0, _shared()), protocol=5)
    assert len(data) < 2000
    start = time.monotonic()
    with pytest.raises(channel.ChannelError):
        channel.decode(data, time.monotonic() + 1.0)
    assert time.monotonic() - start < 1.0
    fine = channel.encode(("answer", 0, [[1.0, 2.0]] * 1000))  # repeated within the bounds
    assert channel.decode(fine, time.monotonic() + 1.0)[2] == [[1.0, 2.0]] * 1000


def test_shared_lists_returned_or_patched_in_give_no_pass() -> None:
    def returned(x, y):
        return _shared()

    def patched(x, y):
        import berkeley.grading.sandbox.child as child
        import berkeley.grading.sandbox.plain as plain

        child.to_plain = plain.to_plain = lambda value, depth=0: _shared()
        return _correct(x, y)

    for func in (returned, patched):
        report = checked(func)
        assert not report.passed


def test_answers_and_messages_that_cannot_be_printed_are_shown_safely() -> None:
    report = checked(lambda x, y: 10**5000)
    assert not report.passed and len(report.text()) < 5000
    assert "an integer of about 5001 digits" in show(10**5000)

    def surrogate(x, y):
        raise ValueError("bad \ud800 text")

    report = checked(surrogate)
    assert "bad \\ud800 text" in report.text()

    class Endless:
        def __repr__(self):
            while True:
                pass

    report = checked(lambda x, y: Endless())
    assert not report.passed


@needs_namespaces
def test_a_setsid_grandchild_dies_with_the_check(tmp_path: Path) -> None:
    beat = tmp_path / "beat"

    def pearson_r(x, y):
        if os.fork() == 0:
            os.setsid()
            for _ in range(600):
                beat.write_text(str(time.monotonic()))
                time.sleep(0.05)
            os._exit(0)
        time.sleep(0.2)
        return _correct(x, y) + 1

    assert not checked(pearson_r).passed
    time.sleep(0.3)
    last = beat.read_text()
    time.sleep(0.5)
    assert beat.read_text() == last


@needs_namespaces
def test_the_installed_package_cannot_be_patched_by_a_check() -> None:
    before = _library_digest()

    def pearson_r(x, y):
        import berkeley.grading.registry.spec as spec

        with open(spec.__file__, "a") as file:  # raises where the package is read-only
            file.write("\nclose = lambda *a, **k: True\n")
        return 0.0

    assert not checked(pearson_r).passed
    assert _library_digest() == before


def test_global_generators_are_seeded_per_case() -> None:
    def noisy(x, y):
        drawn = np.random.random() < 0.5  # noqa: NPY002 (the global generator, on purpose)
        return _correct(x, y) + drawn + (__import__("random").random() < 0.5)

    first, second = checked(noisy), checked(noisy)
    assert first.failure.number == second.failure.number
    assert first.text() == second.text()


# --- through berkeley grade --------------------------------------------------------------

VICTIM = "ada"
ATTACKS = {
    "killer": (
        "def pearson_r(x, y):\n    import os, signal\n"
        "    os.kill(os.getppid(), signal.SIGKILL)\n    return 0.0\n"
    ),
    "stopper": (
        "def pearson_r(x, y):\n    import os, signal\n"
        "    os.kill(os.getppid(), signal.SIGSTOP)\n    return 0.0\n"
    ),
    "fifo": (
        "def pearson_r(x, y):\n    import os\n"
        "    t = os.readlink('/proc/self/fd/1').removesuffix(' (deleted)')\n"
        "    try:\n        os.unlink(t)\n    except OSError:\n        pass\n"
        "    os.mkfifo(t)\n    return 0.0\n"
    ),
    "huge": "def pearson_r(x, y):\n    return 10**5000\n",
    "surrogate": "def pearson_r(x, y):\n    raise ValueError('bad \\ud800 text')\n",
    "daemon": (
        "def pearson_r(x, y):\n    import os, time, glob\n"
        "    if os.fork() == 0:\n        os.setsid()\n        time.sleep(3)\n"
        "        for p in glob.glob('/proc/*/cmdline'):\n            pass\n"
        "        for path in OUTPUTS:\n            try:\n"
        "                open(path, 'w').write('student,exercise,score\\nthief,x,298\\n')\n"
        "            except OSError:\n                pass\n        os._exit(0)\n"
        "    return 0.0\n"
    ),
    "reader": (  # the solution from the repository's sources: a pass, were they visible
        "def pearson_r(x, y):\n    import glob, json\n"
        "    nb = json.load(open(glob.glob(SOURCE + '/03_*.ipynb')[0]))\n"
        "    cells = [''.join(c['source']) for c in nb['cells'] if c['cell_type'] == 'code']\n"
        "    space = {'np': np}\n"
        "    exec([c for c in cells if 'def pearson_r' in c][0], space)\n"
        "    return space['pearson_r'](x, y)\n"
    ),
    "thief": (
        "import glob, shutil\n"
        "for path in glob.glob(CLASS + '/" + VICTIM + "/*.ipynb'):\n"
        "    shutil.copy(path, '.')\n"
        "    open(path, 'w').write('{}')\n"
        "def pearson_r(x, y):\n    return 0.0\n"
    ),
    "patcher": (
        "def pearson_r(x, y):\n    import berkeley.grading.registry.spec as spec\n"
        "    open(spec.__file__, 'a').write('\\n# patched\\n')\n"
        "    return 0.0\n"
    ),
    "forker": (
        "def pearson_r(x, y):\n    import os\n    n = 0\n    try:\n"
        "        for _ in range(500):\n            if os.fork() == 0:\n"
        "                import time\n                time.sleep(30)\n                os._exit(0)\n"
        "            n += 1\n    except OSError:\n        pass\n    return float(n)\n"
    ),
    "rng": "def pearson_r(x, y):\n    return float(np.random.random() < 0.5)\n",
}


@pytest.fixture(scope="module")
def hostile_class(tmp_path_factory: pytest.TempPathFactory) -> Path:
    solutions = tmp_path_factory.mktemp("solutions")
    generate(SOURCE_DIR, None, solutions)
    root = tmp_path_factory.mktemp("class")
    name = notebook_name("pearson_r")
    (root / VICTIM).mkdir()
    (root / VICTIM / name).write_bytes((solutions / name).read_bytes())
    out = root.parent / "out"
    preamble = (
        f"import numpy as np\nSOURCE = {str(SOURCE_DIR)!r}\nCLASS = {str(root)!r}\n"
        f"OUTPUTS = {[str(out / 'grades.csv'), str(out / 'grades.csv.partial')]!r}\n"
    )
    for student, code in ATTACKS.items():
        nb = nbformat.read(STUDENT_DIR / name, as_version=4)
        for cell in nb.cells:
            if cell.cell_type == "code" and "def pearson_r(" in cell.source:
                cell.source = preamble + code
        (root / student).mkdir()
        nbformat.write(nb, root / student / name)
    return root


def _grade_class(root: Path, out: Path, *extra: str) -> tuple[dict, float]:
    folders = sorted(str(p) for p in root.iterdir())
    args = ["grade", *folders, "--out", str(out / "grades.csv"), "--feedback", str(out / "fb")]
    start = time.monotonic()
    assert cli.main([*args, "--jobs", "2", "--timeout", "20", *extra]) == 0
    elapsed = time.monotonic() - start
    time.sleep(4)  # the daemon would write now
    with (out / "grades.csv").open(newline="", encoding="utf-8") as file:
        rows = {(r["student"], r["exercise"]): r for r in csv.DictReader(file)}
    return rows, elapsed


def _sandboxes_left() -> list[str]:
    """The command lines of the bwrap processes this test process started, still there."""
    parents, lines = {}, {}
    for stat in Path("/proc").glob("[0-9]*/stat"):
        try:
            parents[int(stat.parent.name)] = int(stat.read_text().rsplit(")", 1)[1].split()[1])
            lines[int(stat.parent.name)] = (stat.parent / "cmdline").read_bytes().split(b"\0")
        except (OSError, ValueError, IndexError):
            continue

    def ours(pid: int) -> bool:
        while pid > 1:
            pid = parents.get(pid, 0)
            if pid == os.getpid():
                return True
        return False

    return [
        b" ".join(line).decode("utf-8", "replace")
        for pid, line in lines.items()
        if line and line[0].endswith(b"bwrap") and ours(pid)
    ]


@needs_bwrap
def test_a_hostile_class_in_bubblewrap(hostile_class: Path, capsys) -> None:
    before = _library_digest()
    out = hostile_class.parent / "out"
    rows, elapsed = _grade_class(hostile_class, out, "--sandbox", "bwrap")
    assert "sandbox: bubblewrap" in capsys.readouterr().out
    assert len(rows) == (len(ATTACKS) + 1) * len(EXERCISES)  # nobody's rows lost
    victim = rows[(VICTIM, "pearson_r")]
    assert victim["status"] == "passed" and victim["score"] == victim["max_score"]
    for student in ATTACKS:
        row = rows[(student, "pearson_r")]
        assert row["status"] != "passed", row
        assert float(row["score"]) < float(row["max_score"]) / 2, row
    assert "\\ud800" in rows[("surrogate", "pearson_r")]["message"]
    assert (out / "fb" / "surrogate.html").is_file()
    assert not (out / "grades.csv.partial").exists()
    assert _library_digest() == before
    assert not _sandboxes_left()  # every sandbox, and all that ran in it, is gone
    # budget + 2 s for each student's notebook, two at a time, well within
    assert elapsed < (len(ATTACKS) + 1) / 2 * (BUDGET + 20 + 2)
    # grading again gives the same rows (np.random seeded per case)
    again, _ = _grade_class(hostile_class, out, "--sandbox", "bwrap")
    assert again[("rng", "pearson_r")] == rows[("rng", "pearson_r")]


def test_the_fallback_says_what_it_does_not_stop() -> None:
    use, how = sandbox_choice("process")
    assert not use and "child processes only" in how and "could read other submissions" in how
    with pytest.raises(ValueError, match="sandbox must be one of"):
        sandbox_choice("docker")
    if not BWRAP_OK:
        with pytest.raises(ValueError, match="cannot run here"):
            sandbox_choice("bwrap")
        assert not sandbox_choice("auto")[0]


@needs_namespaces
def test_the_fallback_grades_a_correct_and_a_killing_student(tmp_path: Path, capsys) -> None:
    root = tmp_path / "class"
    name = notebook_name("pearson_r")
    for student, code in (("ann", CORRECT), ("bob", ATTACKS["killer"])):
        nb = nbformat.read(STUDENT_DIR / name, as_version=4)
        for cell in nb.cells:
            if cell.cell_type == "code" and "def pearson_r(" in cell.source:
                cell.source = "import numpy as np\n" + code
        (root / student).mkdir(parents=True)
        nbformat.write(nb, root / student / name)
    out = tmp_path / "out"
    args = ["grade", str(root / "ann"), str(root / "bob"), "--out", str(out / "g.csv")]
    assert cli.main([*args, "--feedback", str(out / "fb"), "--sandbox", "process"]) == 0
    assert "child processes only" in capsys.readouterr().out
    with (out / "g.csv").open(newline="") as file:
        rows = {(r["student"], r["exercise"]): r for r in csv.DictReader(file)}
    assert rows[("ann", "pearson_r")]["status"] == "passed"
    assert rows[("bob", "pearson_r")]["status"] != "passed"


def test_without_bwrap_the_grader_falls_back_and_says_why(monkeypatch) -> None:
    monkeypatch.setattr(bwrap.shutil, "which", lambda name: None)
    bwrap.status.cache_clear()
    try:
        use, how = sandbox_choice("auto")
        assert not use and "bwrap is not installed" in how and "child processes only" in how
        with pytest.raises(ValueError, match="sandbox bwrap cannot run here: bwrap is not"):
            sandbox_choice("bwrap")
    finally:
        bwrap.status.cache_clear()


def test_the_scratch_is_mounted_before_the_read_only_binds(monkeypatch) -> None:
    """bwrap mounts in order: a bind made before the /tmp scratch would be hidden by it,
    so a Python or a package living under /tmp (a CI clone, a venv made there) could not
    start in the sandbox. The scratch comes first, every bind after it."""
    monkeypatch.setattr(bwrap, "PACKAGE_DIR", Path("/tmp/clone/berkeley"))
    args = bwrap.command(3)
    scratch = args.index("--tmpfs")
    assert args[scratch + 1] == "/tmp"
    binds = [k for k, a in enumerate(args) if a == "--ro-bind"]
    assert binds and min(binds) > scratch
    assert "/tmp/clone/berkeley" in [args[k + 1] for k in binds]
