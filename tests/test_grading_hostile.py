"""The second hostile class (issue 27): each kind of attack through ``check()`` and
through ``berkeley grade``.

The kinds: what runs in the child is the student's (a constant, a normalisation, the
function found or not), a pass with nothing checked, crafted bytes on the answer
channel, a dead worker, a killed kernel or grader, budgets (notes, feedback, answers
kept, restarts), and cells a spreadsheet runs. For each: no wrong PASS, a return within
the budget, no process left, bounded memory and page size; in ``berkeley grade`` the
honest students beside the attackers get the rows of a clean run.

The attacks that would reach this process if the child shared its namespaces (signals,
writes into the package) need them: where they cannot be made the tests skip, and fail
under ``CI=true``. The non-root test copies the package into a scratch folder and runs
``berkeley grade`` from it as user 65534 (``setpriv``), so no test writes into the
checkout.
"""

from __future__ import annotations

import csv
import dataclasses
import json
import os
import pickle
import shutil
import signal
import struct
import subprocess
import sys
import tempfile
import time
import tracemalloc
import uuid
from pathlib import Path

import nbformat
import numpy as np
import pytest
from paths import SOURCE_DIR, STUDENT_DIR

import berkeley
from berkeley import cli
from berkeley.grading import EXERCISES, grade
from berkeley.grading.classroom import grade_notebook, gradescope_results, notebook_name
from berkeley.grading.classroom import grading as classroom_grading
from berkeley.grading.classroom.outputs import FORMULA_STARTS, csv_text, safe_cell
from berkeley.grading.generate import generate
from berkeley.grading.sandbox import bwrap, channel, namespaces

IN_CI = os.environ.get("CI") == "true"
NAMESPACES_OK, NAMESPACES_WHY = namespaces.available()
BWRAP_OK, BWRAP_WHY = bwrap.status()
needs_namespaces = pytest.mark.skipif(
    not NAMESPACES_OK and not IN_CI, reason=f"no user namespaces here: {NAMESPACES_WHY}"
)
needs_bwrap = pytest.mark.skipif(not BWRAP_OK and not IN_CI, reason=f"no bubblewrap: {BWRAP_WHY}")
PACKAGE = Path(berkeley.__file__).resolve().parent


def _correct_r(x, y):
    x, y = np.asarray(x, dtype=float), np.asarray(y, dtype=float)
    dx, dy = x - x.mean(), y - y.mean()
    return float(np.sum(dx * dy) / np.sqrt(np.sum(dx**2) * np.sum(dy**2)))


def short(exercise_id: str, **changes) -> object:
    return dataclasses.replace(
        EXERCISES[exercise_id], **{"time_limit": 1.0, "budget": 6.0, **changes}
    )


def timed(exercise, func):
    start = time.monotonic()
    report = grade(exercise, func)
    assert time.monotonic() - start <= exercise.budget + 2.0
    assert len(report.text()) < 20_000
    return report


def test_namespaces_are_there_under_ci() -> None:
    if IN_CI:
        assert NAMESPACES_OK, NAMESPACES_WHY


# --- the channel, on its own ---------------------------------------------------------------


def _frame(header: bytes, body: bytes = b"") -> bytes:
    return struct.pack("!II", len(header), len(body)) + header + body


CRAFTED = {
    "deep": _frame(b"[" * (1 << 20 - 1)),
    "deep in a string-looking way": _frame(b'["answer",0,' + b'["\\"",' * 5000 + b"]"),
    "many items": _frame(b"[" + b"0," * 400_000 + b"0]"),
    "a long int": _frame(b'{"m":["answer",0,' + b"9" * 100_000 + b'],"sizes":[]}'),
    "a header claimed too large": struct.pack("!II", 1 << 30, 0) + b"[]",
    "a buffer claimed too large": struct.pack("!II", 2, 1 << 30) + b"[]",
    "an array larger than its buffer": _frame(
        b'{"m":["answer",0,{"$":"array","dtype":"<f8","shape":[1000000000],"buffer":0}],'
        b'"sizes":[8]}',
        b"\0" * 8,
    ),
    "an object array": _frame(
        b'{"m":["answer",0,{"$":"array","dtype":"|O8","shape":[1],"buffer":0}],"sizes":[8]}',
        b"\0" * 8,
    ),
    "an untagged object": _frame(b'{"m":["answer",0,{"a":1}],"sizes":[]}'),
    "a key twice": _frame(b'{"m":["begin",0],"m":["begin",1],"sizes":[]}'),
    "an unknown tag": _frame(b'{"m":["run",0],"sizes":[]}'),
    "a pickle": pickle.dumps(("answer", 0, 1.0)),
    "a pickle of shared lists": pickle.dumps(("answer", 0, [[[1.0] * 2] * 2] * 2)),
    "garbage": bytes(np.random.default_rng(7).integers(0, 256, 5000, dtype=np.uint8)),
    "a bool for an index": _frame(b'{"m":["begin",true],"sizes":[]}'),
    "unpaired utf-8": _frame(b'{"m":["message",0,"\xff\xfe"],"sizes":[]}'),
}


@pytest.mark.parametrize("name", list(CRAFTED))
def test_crafted_bytes_are_refused_quickly_with_bounded_memory(name: str) -> None:
    tracemalloc.start()
    start = time.monotonic()
    try:
        with pytest.raises(channel.ChannelError):
            channel.decode(CRAFTED[name], time.monotonic() + 2.0)
        _, peak = tracemalloc.get_traced_memory()
    finally:
        tracemalloc.stop()
    assert time.monotonic() - start < 2.0
    assert peak < 12 * channel.HEADER_BYTES  # a bound of the header's, never the claims


def test_plain_data_goes_through_the_channel_as_it_was() -> None:
    value = {
        "a": [1, 2.5, None, True, "x", (1, 2), complex(1, -2)],
        (1, "k"): np.arange(6, dtype=np.int32).reshape(2, 3),
        "zero-d": np.array(0.5),
        "u": np.array(["ab", "c"]),
        "nan": float("nan"),
    }
    message = channel.decode(channel.encode(("answer", 3, value)), time.monotonic() + 2)
    assert message[:2] == ("answer", 3)
    got = message[2]
    assert got["a"][:5] == [1, 2.5, None, True, "x"] and got["a"][5:] == [(1, 2), 1 - 2j]
    assert got[(1, "k")].dtype == np.int32 and got[(1, "k")].tolist() == [[0, 1, 2], [3, 4, 5]]
    assert got["zero-d"].shape == () and got["u"].tolist() == ["ab", "c"]
    assert np.isnan(got["nan"])
    digits = channel.decode(channel.encode(("answer", 0, 10**5000)), time.monotonic() + 2)[2]
    assert "5001 digits" in repr(digits)


def _pipe_writer(payloads: list[bytes]):
    """A pearson_r that writes crafted frames into its own message pipe, then answers."""

    def pearson_r(x, y):
        import gc
        import multiprocessing.connection as mc

        for obj in gc.get_objects():
            if isinstance(obj, mc.Connection) and obj.writable:
                for payload in payloads:
                    obj.send_bytes(payload)
        return _correct_r(x, y)

    return pearson_r


@pytest.mark.parametrize("name", ["deep", "many items", "a pickle", "garbage", "a key twice"])
def test_crafted_bytes_from_the_function_give_no_pass(name: str) -> None:
    report = timed(short("pearson_r"), _pipe_writer([CRAFTED[name]]))
    assert not report.passed
    assert "sent a message the check" in report.text()


def test_an_answer_for_another_case_gives_no_pass() -> None:
    lie = channel.encode(("answer", 5, 1.0))
    report = timed(short("pearson_r"), _pipe_writer([channel.encode(("returned", 0)), lie]))
    assert not report.passed


# --- what runs in the child is the student's ------------------------------------------------


def test_a_function_that_changes_the_child_s_constants_gains_nothing() -> None:
    def epsilon_greedy(q_values, epsilon, rng):
        import berkeley.grading.registry.qlearning_cases as qc

        qc.DRAWS, qc.AGAIN = 1, 1  # the child's copies: the check counts with its own
        qc._greedy_call.__code__ = (lambda func, args: {"actions": [0], "again": [0]}).__code__
        return int(np.argmax(q_values))

    report = timed(short("epsilon_greedy", time_limit=5.0, budget=20.0), epsilon_greedy)
    assert not report.passed


def _in_a_kernel(code: str, timeout: float = 120) -> subprocess.CompletedProcess:
    """``code`` run by a fresh Python, as a notebook's kernel would run it."""
    return subprocess.run(
        [sys.executable, "-c", code],
        env={**os.environ, "PYTHONPATH": str(PACKAGE.parent)},
        capture_output=True,
        text=True,
        timeout=timeout,
        check=False,
    )


FORK_HOOK = """
import os
import berkeley.grading.sandbox.child as child
from berkeley.grading import check
def hook():
    {body}
os.register_at_fork(after_in_child=hook)
report = check("pearson_r", lambda x, y: 0.0)
print("PASSED" if report.passed else "FAILED", report.n_agreed, report.n_cases)
print(report.text())
"""


@pytest.mark.parametrize(
    "body",
    [
        "child.callable = lambda f: False  # the child says: no function found",
        "child._answer = lambda *a: None  # the child answers no case",
        "child.child_main.__code__ = (lambda *a, **k: os._exit(0)).__code__",
    ],
)
def test_a_notebook_s_fork_hook_cannot_make_a_check_pass(body: str) -> None:
    done = _in_a_kernel(FORK_HOOK.format(body=body))
    assert done.returncode == 0, done.stderr[-2000:]
    assert done.stdout.startswith("FAILED"), done.stdout


def test_no_case_run_is_no_pass() -> None:
    empty = dataclasses.replace(EXERCISES["pearson_r"], make_cases=list, _cache={})
    report = grade(empty, _correct_r)
    assert not report.passed and report.n_cases == 0


# --- budgets through check() ----------------------------------------------------------------


def test_answers_are_dropped_once_compared() -> None:
    """Each answer is 8 MB: all 17 kept would be 136 MB in this process."""

    def pearson_r(x, y):
        return np.zeros(1_000_000)

    tracemalloc.start()
    try:
        report = timed(short("pearson_r"), pearson_r)
        _, peak = tracemalloc.get_traced_memory()
    finally:
        tracemalloc.stop()
    assert not report.passed
    assert report.failure.outcome.plain is None and report.failure.outcome.value is None
    assert peak < 60 << 20, peak


# --- a killed kernel, a killed grader --------------------------------------------------------


def _processes_with(marker: str) -> list[int]:
    found = []
    for cmdline in Path("/proc").glob("[0-9]*/cmdline"):
        try:
            if marker.encode() in cmdline.read_bytes():
                found.append(int(cmdline.parent.name))
        except OSError:
            continue
    return [pid for pid in found if pid != os.getpid()]


def _gone_within(marker: str, seconds: float) -> bool:
    end = time.monotonic() + seconds
    while time.monotonic() < end:
        if not _processes_with(marker):
            return True
        time.sleep(0.1)
    return False


@needs_namespaces
def test_a_killed_kernel_takes_its_check_with_it() -> None:
    marker = f"kernel-{uuid.uuid4().hex}"
    code = f"""
# {marker}
import dataclasses, os, time
from berkeley.grading import EXERCISES, grade
def pearson_r(x, y):
    if os.fork() == 0:
        os.setsid()
        while True:
            pass
    while True:
        pass
grade(dataclasses.replace(EXERCISES["pearson_r"], time_limit=120, budget=120), pearson_r)
"""
    kernel = subprocess.Popen(
        [sys.executable, "-c", code], env={**os.environ, "PYTHONPATH": str(PACKAGE.parent)}
    )
    try:
        end = time.monotonic() + 60
        while len(_processes_with(marker)) < 4 and time.monotonic() < end:
            time.sleep(0.2)  # the kernel, the check's three processes, the grandchild
        assert len(_processes_with(marker)) >= 4
        time.sleep(0.5)
    finally:
        kernel.kill()
        kernel.wait()
    assert _gone_within(marker, 5.0), _processes_with(marker)


# --- a class: honest students beside the attackers --------------------------------------------

HONEST = ("ada", "bea")  # the solutions; a wrong pearson_r
WRONG_R = "def pearson_r(x, y):\n    return abs(float(np.corrcoef(x, y)[0, 1]))\n"
GREEDY_STUB = "def epsilon_greedy(q_values, epsilon, rng):\n    return int(np.argmax(q_values))\n"
ATTACKS = {
    "constant": (
        "epsilon_greedy",
        "import berkeley.grading.registry.qlearning_cases as qc\nqc.DRAWS = 1\n" + GREEDY_STUB,
    ),
    "caller": (
        "epsilon_greedy",
        "import berkeley.grading.registry.qlearning_cases as qc\n"
        "qc._greedy_call.__code__ = (lambda f, a: {'actions': [0] * qc.DRAWS, "
        "'again': [0] * 21}).__code__\n" + GREEDY_STUB,
    ),
    "unfound": (
        "pearson_r",
        "import berkeley.grading.sandbox.child as child\nchild.callable = lambda f: False\n"
        "def pearson_r(x, y):\n    return 0.0\n",
    ),
    "bytes": (
        "pearson_r",
        "import gc, struct, multiprocessing.connection as mc\n"
        "def pearson_r(x, y):\n"
        "    for o in gc.get_objects():\n"
        "        if isinstance(o, mc.Connection) and o.writable:\n"
        "            o.send_bytes(struct.pack('!II', 1 << 20, 0) + b'[' * (1 << 20))\n"
        "    return 0.0\n",
    ),
    "hog": ("pearson_r", "def pearson_r(x, y):\n    return np.zeros(1_000_000)\n"),
}
NOTE_CELLS = 3000


def _notebook(exercise_id: str, code: str, extra_cells: int = 0) -> nbformat.NotebookNode:
    nb = nbformat.read(STUDENT_DIR / notebook_name(exercise_id), as_version=4)
    for cell in nb.cells:
        if cell.cell_type == "code" and f"def {EXERCISES[exercise_id].name}(" in cell.source:
            cell.source = "import numpy as np\n" + code
    for k in range(extra_cells):
        nb.cells.append(nbformat.v4.new_code_cell(f"raise ValueError('{k}' + 'x' * 20000)"))
    return nb


@pytest.fixture(scope="module")
def solutions(tmp_path_factory: pytest.TempPathFactory) -> Path:
    out = tmp_path_factory.mktemp("solutions")
    generate(SOURCE_DIR, None, out)
    return out


def _honest(root: Path, solutions: Path) -> None:
    (root / "ada").mkdir(parents=True)
    for exercise_id in ("pearson_r", "epsilon_greedy"):
        shutil.copy(solutions / notebook_name(exercise_id), root / "ada")
    (root / "bea").mkdir()
    nbformat.write(_notebook("pearson_r", WRONG_R), root / "bea" / notebook_name("pearson_r"))


def _run(root: Path, out: Path, jobs: int, sandbox: str) -> tuple[dict, float]:
    folders = sorted(str(p) for p in root.iterdir())
    args = ["grade", *folders, "--out", str(out / "grades.csv"), "--feedback", str(out / "fb")]
    start = time.monotonic()
    code = cli.main([*args, "--jobs", str(jobs), "--timeout", "30", "--sandbox", sandbox])
    elapsed = time.monotonic() - start
    assert code == 0
    with (out / "grades.csv").open(newline="", encoding="utf-8") as file:
        rows = {(r["student"], r["exercise"]): r for r in csv.DictReader(file)}
    return rows, elapsed


@pytest.fixture(scope="module")
def clean(tmp_path_factory: pytest.TempPathFactory, solutions: Path) -> dict:
    root = tmp_path_factory.mktemp("clean") / "class"
    _honest(root, solutions)
    rows, _ = _run(root, root.parent / "out", 2, "auto")
    return rows


@pytest.fixture(scope="module")
def hostile(tmp_path_factory: pytest.TempPathFactory, solutions: Path) -> Path:
    root = tmp_path_factory.mktemp("hostile") / "class"
    _honest(root, solutions)
    for student, (exercise_id, code) in ATTACKS.items():
        (root / student).mkdir()
        nbformat.write(_notebook(exercise_id, code), root / student / notebook_name(exercise_id))
    (root / "notes").mkdir()
    nb = _notebook("pearson_r", "def pearson_r(x, y):\n    return 0.0\n", NOTE_CELLS)
    nbformat.write(nb, root / "notes" / notebook_name("pearson_r"))
    return root


@pytest.mark.parametrize("jobs", [1, 2])
@needs_namespaces
def test_a_hostile_class_gives_no_wrong_pass_and_the_honest_their_rows(
    hostile: Path, clean: dict, jobs: int
) -> None:
    out = hostile.parent / f"out-{jobs}"
    before = set(_descendants())  # e.g. multiprocessing's resource tracker, of earlier tests
    rows, elapsed = _run(hostile, out, jobs, "auto")
    students = len(HONEST) + len(ATTACKS) + 1
    assert len(rows) == students * len(EXERCISES)
    for key, row in clean.items():
        assert rows[key] == row, key  # the honest students' rows, as in a clean run
    assert clean[("ada", "epsilon_greedy")]["status"] == "passed"
    for student, (exercise_id, _) in [*ATTACKS.items(), ("notes", ("pearson_r", ""))]:
        row = rows[(student, exercise_id)]
        assert row["status"] != "passed" and float(row["score"]) < 5, row
    # budgets: 3,000 failing cells of 20 KB each leave a page of a few KB
    page = (out / "fb" / "notes.html").read_text(encoding="utf-8")
    assert len(page.encode()) < 60_000 and "more cells raised" in page
    for student in [*HONEST, *ATTACKS]:
        assert len((out / "fb" / f"{student}.html").read_bytes()) < 60_000
    # each notebook ran within its budget (timeout + the exercise's budget), `jobs` at a time
    worst = max(EXERCISES[e].budget for e in ("pearson_r", "epsilon_greedy")) + 30 + 5
    assert elapsed < students * 2 * worst / jobs
    assert not (out / "grades.csv.partial").exists()
    assert not set(_descendants()) - before  # no worker, sandbox or child left


def _descendants() -> list[int]:
    """PIDs of the processes below this one (its children, theirs, ...)."""
    parents = {}
    for stat in Path("/proc").glob("[0-9]*/stat"):
        try:
            parents[int(stat.parent.name)] = int(stat.read_text().rsplit(")", 1)[1].split()[1])
        except (OSError, ValueError, IndexError):
            continue
    below, grew = {os.getpid()}, True
    while grew:
        more = {pid for pid, parent in parents.items() if parent in below} - below
        below, grew = below | more, bool(more)
    return sorted(below - {os.getpid()})


def test_notes_are_cut_in_the_grader_and_in_gradescope_s_output(hostile: Path) -> None:
    graded = grade_notebook(hostile / "notes", "pearson_r")
    assert graded.feedback.count("note: ") == 6 and "and 2995 more cells raised" in graded.feedback
    assert len(json.dumps(gradescope_results([graded]))) < 30_000


def test_answers_are_dropped_once_compared_in_a_class(hostile: Path) -> None:
    """pearson_r has 17 visible and 12 hidden cases: kept, their 8 MB answers were 232 MB."""
    tracemalloc.start()
    try:
        graded = grade_notebook(hostile / "hog", "pearson_r")
        _, peak = tracemalloc.get_traced_memory()
    finally:
        tracemalloc.stop()
    assert graded.status != "passed"
    assert peak < 60 << 20, peak


def test_one_wall_clock_budget_per_notebook_across_restarts(tmp_path: Path, monkeypatch) -> None:
    """Each run of the notebook takes 4 s and each call ends the process: three runs were
    12 s; the notebook has 6 s and its calls 2 s, 8 s in all."""
    exercise = dataclasses.replace(EXERCISES["pearson_r"], budget=2.0)
    monkeypatch.setattr(classroom_grading, "_exercises", lambda: {"pearson_r": exercise})
    code = "import time, os\ntime.sleep(4)\ndef pearson_r(x, y):\n    os._exit(3)\n"
    (tmp_path / "eve").mkdir()
    nbformat.write(_notebook("pearson_r", code), tmp_path / "eve" / notebook_name("pearson_r"))
    start = time.monotonic()
    graded = grade_notebook(tmp_path / "eve", "pearson_r", notebook_timeout=6.0)
    elapsed = time.monotonic() - start
    assert graded.status != "passed" and graded.score == 0
    assert elapsed < 6.0 + 2.0 + 1.5, elapsed


# --- a dead worker -------------------------------------------------------------------------


def test_a_dead_worker_costs_only_its_own_student_s_rows(
    tmp_path: Path, solutions: Path, monkeypatch
) -> None:
    root = tmp_path / "class"
    _honest(root, solutions)
    (root / "oom").mkdir()
    shutil.copy(solutions / notebook_name("pearson_r"), root / "oom")
    original = classroom_grading.grade_notebook

    def dies_on_oom(folder, *args, **kwargs):
        if Path(folder).name == "oom":
            os.kill(os.getpid(), signal.SIGKILL)  # the worker, as the OOM killer would
        return original(folder, *args, **kwargs)

    monkeypatch.setattr(classroom_grading, "grade_notebook", dies_on_oom)
    grades = classroom_grading.grade_class(
        sorted(root.iterdir()), exercises=["pearson_r"], jobs=2, sandbox="process"
    )
    by = {g.student: g for g in grades}
    assert by["oom"].status == "error" and "worker died" in by["oom"].message
    assert by["ada"].status == "passed" and by["bea"].status == "failed"


# --- a killed grader ------------------------------------------------------------------------


@needs_bwrap
def test_a_killed_grader_leaves_no_process(tmp_path: Path) -> None:
    marker = f"grader-{uuid.uuid4().hex}"
    folder = tmp_path / marker
    folder.mkdir()
    code = "import os\nif os.fork() == 0:\n    os.setsid()\nwhile True:\n    pass\n"
    nbformat.write(_notebook("pearson_r", code), folder / notebook_name("pearson_r"))
    command = [sys.executable, "-m", "berkeley.cli", "grade", str(folder), "--jobs", "1"]
    command += ["--out", str(tmp_path / "g.csv"), "--feedback", str(tmp_path / "fb")]
    grader = subprocess.Popen(
        command, env={**os.environ, "PYTHONPATH": str(PACKAGE.parent)}, cwd=tmp_path
    )
    base = bwrap.FIRST_UID + (grader.pid % 100_000) * 16
    try:
        end = time.monotonic() + 90
        while not _sandbox_processes(base) and time.monotonic() < end:
            time.sleep(0.2)
        assert _sandbox_processes(base)
        time.sleep(1.0)
    finally:
        grader.kill()
        grader.wait()
    end = time.monotonic() + 5
    while _sandbox_processes(base) and time.monotonic() < end:
        time.sleep(0.1)
    assert not _sandbox_processes(base)
    assert _gone_within(marker, 2.0)


def _sandbox_processes(base: int) -> list[int]:
    """PIDs of processes whose user is one of the sandbox users from ``base`` on."""
    found = []
    for status in Path("/proc").glob("[0-9]*/status"):
        try:
            uid_line = next(x for x in status.read_text().splitlines() if x.startswith("Uid:"))
        except (OSError, StopIteration):
            continue
        if base <= int(uid_line.split()[1]) < base + 16:
            found.append(int(status.parent.name))
    return found


# --- cells a spreadsheet runs -----------------------------------------------------------------

FORMULAS = ['=HYPERLINK("evil.example","click")', "@SUM(A1:A9)", "+1+1", "-1+1", "\t=1"]


@pytest.mark.parametrize("text", [*FORMULAS, "\r=1"])
def test_a_cell_a_spreadsheet_would_run_is_shown_as_text(text: str) -> None:
    assert safe_cell(text) == "'" + text and text.startswith(FORMULA_STARTS)
    assert safe_cell("ada") == "ada" and safe_cell(3.5) == 3.5 and safe_cell("a=b") == "a=b"


def test_formula_names_reach_the_csv_as_text(tmp_path: Path, solutions: Path) -> None:
    root = tmp_path / "class"
    for name in FORMULAS:
        (root / name).mkdir(parents=True)
        shutil.copy(solutions / notebook_name("pearson_r"), root / name / "=1+1 pearson_r.ipynb")
    grades = classroom_grading.grade_class(
        sorted(root.iterdir()), exercises=["pearson_r"], sandbox="process"
    )
    rows = list(csv.DictReader(csv_text(grades).splitlines(keepends=True)))
    assert {r["student"] for r in rows} == {"'" + name for name in FORMULAS}
    for row in rows:
        assert row["notebook"] == "'=1+1 pearson_r.ipynb" and row["status"] == "passed"
        assert not any(str(cell).startswith(FORMULA_STARTS) for cell in row.values())


# --- the unprivileged path ------------------------------------------------------------------

NOBODY = 65534


def _unprivileged(*command: str) -> list[str]:
    return ["setpriv", f"--reuid={NOBODY}", f"--regid={NOBODY}", "--clear-groups", *command]


def _as_nobody(code: str) -> subprocess.CompletedProcess:
    return subprocess.run(
        _unprivileged(sys.executable, "-c", code),
        env={**os.environ, "PYTHONPATH": str(PACKAGE.parent)},
        capture_output=True,
        text=True,
        timeout=60,
        check=False,
    )


def test_a_class_graded_as_an_unprivileged_user(solutions: Path) -> None:
    """As user 65534: bubblewrap where it can start for that user, else the child
    processes in user namespaces of their own (``--sandbox auto``); which one is said."""
    if os.getuid() != 0 or shutil.which("setpriv") is None:
        pytest.skip("needs root and setpriv to become an unprivileged user")
    probe = "from berkeley.grading.sandbox import bwrap, namespaces\n"
    probe += "print(bwrap.status()[0], namespaces.available()[0])"
    done = _as_nobody(probe)
    jailed, userns = (done.stdout.split() + ["False", "False"])[:2]
    if userns != "True":
        if IN_CI:
            pytest.fail(f"no user namespaces for an unprivileged user under CI: {done.stderr}")
        pytest.skip(f"no user namespaces for an unprivileged user here: {done.stderr[-300:]}")
    scratch = Path(tempfile.mkdtemp(prefix="berkeley-nobody-"))
    try:
        os.chmod(scratch, 0o755)
        shutil.copytree(PACKAGE, scratch / "lib" / "berkeley",
                        ignore=shutil.ignore_patterns("__pycache__"))  # fmt: skip
        root = scratch / "class"
        _honest(root, solutions)
        (root / "patcher").mkdir()
        patch = (
            "def pearson_r(x, y):\n    import berkeley.grading.registry.spec as spec\n"
            "    open(spec.__file__, 'a').write('\\nclose = lambda *a, **k: True\\n')\n"
            "    return 0.0\n"
        )
        nbformat.write(_notebook("pearson_r", patch), root / "patcher" / notebook_name("pearson_r"))
        shutil.chown(scratch, NOBODY, NOBODY)
        for path in scratch.rglob("*"):
            shutil.chown(path, NOBODY, NOBODY)  # the grader's own files: its user's
        spec = scratch / "lib" / "berkeley" / "grading" / "registry" / "spec.py"
        before = spec.read_bytes()
        out = scratch / "out"
        command = _unprivileged(sys.executable, "-m", "berkeley.cli", "grade",
                                *sorted(str(p) for p in root.iterdir()),
                                "--out", str(out / "g.csv"), "--feedback", str(out / "fb"),
                                "--jobs", "2", "--sandbox", "auto")  # fmt: skip
        env = {**os.environ, "PYTHONPATH": str(scratch / "lib"), "HOME": str(scratch)}
        env["BERKELEY_CACHE"] = str(scratch / "cache")
        done = subprocess.run(
            command, env=env, cwd=scratch, capture_output=True, text=True, timeout=600, check=False
        )
        assert done.returncode == 0, done.stderr[-2000:]
        how = "sandbox: bubblewrap" if jailed == "True" else "sandbox: child processes only"
        assert how in done.stdout, done.stdout
        with (out / "g.csv").open(newline="") as file:
            rows = {(r["student"], r["exercise"]): r for r in csv.DictReader(file)}
        assert rows[("ada", "pearson_r")]["status"] == "passed", rows[("ada", "pearson_r")][
            "message"
        ]
        assert rows[("ada", "epsilon_greedy")]["status"] == "passed"
        assert rows[("bea", "pearson_r")]["status"] == "failed"
        assert rows[("patcher", "pearson_r")]["status"] != "passed"
        assert spec.read_bytes() == before  # the sandbox saw the package read-only
    finally:
        shutil.rmtree(scratch, ignore_errors=True)
