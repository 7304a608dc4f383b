"""Gradescope as it runs there, and ``berkeley exercises`` from a non-editable install.

``exercises/gradescope/run_autograder`` runs in a scratch tree laid out as Gradescope's
(``autograder/submission``, ``autograder/results/results.json``) on an upload as
students make them (nested, renamed); ``results.json`` is checked against Gradescope's
documented format, with ``test_output_format`` set and nothing visible before
publication that tells the hidden cases' points.
"""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest
from paths import ROOT, SOURCE_DIR, STUDENT_DIR

from berkeley.grading import EXERCISES
from berkeley.grading.classroom import notebook_name
from berkeley.grading.generate import generate

GRADESCOPE = STUDENT_DIR / "gradescope"
VISIBILITIES = {"hidden", "after_due_date", "after_published", "visible"}
FORMATS = {"text", "html", "simple_format", "md", "ansi"}


def _env(tree: Path, berkeley: str) -> dict[str, str]:
    return {
        **os.environ,
        "AUTOGRADER_ROOT": str(tree),
        "BERKELEY": berkeley,
        "PYTHONPATH": str(ROOT),
    }


@pytest.fixture(scope="module")
def autograded(tmp_path_factory: pytest.TempPathFactory) -> dict:
    solutions = tmp_path_factory.mktemp("solutions")
    generate(SOURCE_DIR, None, solutions)
    tree = tmp_path_factory.mktemp("gradescope") / "autograder"
    upload = tree / "submission" / "homework"  # nested, as a zip of a folder arrives
    upload.mkdir(parents=True)
    shutil.copy(solutions / notebook_name("pearson_r"), upload / "04_pearson_r (1).ipynb")
    shutil.copy(STUDENT_DIR / notebook_name("stimulus_class"), upload / "stimulus_class.ipynb")
    command = f"{sys.executable} -m berkeley.cli"
    done = subprocess.run(
        ["bash", str(GRADESCOPE / "run_autograder")],
        env=_env(tree, command),
        capture_output=True,
        text=True,
        timeout=600,
        check=False,
    )
    assert done.returncode == 0, done.stderr
    return json.loads((tree / "results" / "results.json").read_text())


def test_results_follow_gradescopes_format(autograded: dict) -> None:
    assert autograded["test_output_format"] in FORMATS
    assert autograded["visibility"] in VISIBILITIES
    assert autograded["stdout_visibility"] in VISIBILITIES
    assert isinstance(autograded["execution_time"], int)
    for test in autograded["tests"]:
        assert {"name", "score", "max_score", "status", "output", "visibility"} == set(test)
        assert test["visibility"] in VISIBILITIES and test["status"] in ("passed", "failed")
        assert 0 <= test["score"] <= test["max_score"]
    assert sum(t["max_score"] for t in autograded["tests"]) == pytest.approx(
        sum(e.max_score for e in EXERCISES.values())
    )


def test_the_renamed_nested_notebooks_are_graded_and_said_so(autograded: dict) -> None:
    tests = {t["name"]: t for t in autograded["tests"]}
    r_title, class_title = EXERCISES["pearson_r"].title, EXERCISES["stimulus_class"].title
    assert tests[f"{r_title}: visible cases"]["status"] == "passed"
    assert tests[f"{r_title}: hidden cases"]["status"] == "passed"
    assert "graded homework/04_pearson_r (1).ipynb" in tests[f"{r_title}: visible cases"]["output"]
    assert "not written yet" in tests[f"{class_title}: visible cases"]["output"]


def test_nothing_visible_before_publication_tells_the_hidden_points(autograded: dict) -> None:
    assert "score" not in autograded  # Gradescope adds up the tests
    visible = [t for t in autograded["tests"] if t["visibility"] == "visible"]
    hidden = [t for t in autograded["tests"] if t["visibility"] == "after_published"]
    assert hidden and all(t["name"].endswith("hidden cases") for t in hidden)
    shown = sum(t["score"] for t in visible)
    total = shown + sum(t["score"] for t in hidden)
    assert f"{total:g} of" not in autograded["output"]
    assert f"Visible cases: {shown:g} of" in autograded["output"]
    for test in visible:
        assert "Hidden cases" not in test["output"]


def test_a_grader_that_fails_still_leaves_a_result(tmp_path: Path) -> None:
    tree = tmp_path / "autograder"
    (tree / "submission").mkdir(parents=True)
    done = subprocess.run(
        ["bash", str(GRADESCOPE / "run_autograder")],
        env=_env(tree, "false"),
        capture_output=True,
        timeout=60,
        check=False,
    )
    assert done.returncode == 0
    results = json.loads((tree / "results" / "results.json").read_text())
    assert results["score"] == 0 and "could not grade" in results["output"]


COPY_IGNORES = (".git", ".venv", "build", "_build", "*.egg-info", "__pycache__", "*.so")
COPY_IGNORES += ("node_modules", ".pytest_cache", ".ruff_cache", ".ipynb_checkpoints")


def test_exercises_from_a_non_editable_install(tmp_path: Path) -> None:
    """pip builds a copy of the checkout (never the checkout itself: an in-tree build
    writes ``build/`` and ``*.egg-info`` there) in its own isolated build environment,
    with the setuptools pyproject.toml asks for (this venv's may be older). Without an
    index to fetch it from the test skips; under ``CI=true`` any failure is a failure."""
    source = tmp_path / "source"
    shutil.copytree(ROOT, source, ignore=shutil.ignore_patterns(*COPY_IGNORES))
    target = tmp_path / "site"
    _pip_target(source, target)
    env = {**os.environ, "PYTHONPATH": str(target)}
    code = "import sys; from berkeley.cli import main; sys.exit(main(sys.argv[1:]))"

    def berkeley(*args: str) -> subprocess.CompletedProcess:
        return subprocess.run(
            [sys.executable, "-c", code, *args],
            env=env,
            cwd=tmp_path,
            capture_output=True,
            text=True,
            timeout=120,
            check=False,
        )

    done = berkeley("exercises")
    assert done.returncode == 2 and "Traceback" not in done.stderr
    assert "give --source DIR" in done.stderr
    out = tmp_path / "handout"
    done = berkeley("exercises", "--source", str(SOURCE_DIR), "--student", str(out))
    assert done.returncode == 0, done.stderr
    assert sorted(p.name for p in out.glob("*.ipynb")) == sorted(
        notebook_name(e) for e in EXERCISES
    )
    # the installed package holds every part of the grader
    for part in ("registry", "sandbox", "classroom"):
        assert (target / "berkeley" / "grading" / part / "__init__.py").is_file()


def _pip_target(project: Path, target: Path) -> None:
    """``pip install --target`` of ``project`` (isolated build); skip (fail under CI) if it
    cannot build here."""
    install = [sys.executable, "-m", "pip", "install", "-q", "--no-deps", "--target"]
    done = subprocess.run(
        [*install, str(target), str(project)],
        capture_output=True,
        text=True,
        timeout=600,
        check=False,
    )
    if done.returncode != 0:
        if os.environ.get("CI") == "true":
            pytest.fail(f"pip could not build the package: {done.stderr[-2000:]}")
        pytest.skip(f"pip could not build the package here: {done.stderr[-300:]}")


def test_the_autograder_zip_unpacked_grades_a_solution_and_a_stub(tmp_path: Path) -> None:
    """``berkeley gradescope --zip``: unpacked as Gradescope does (``/autograder/source``),
    the copy of the project installs as ``setup.sh`` installs it (pip, from
    ``source/berkeley``; here into a folder, not a venv of its own), and its own
    ``run_autograder`` grades a solution and a stub."""
    from zipfile import ZipFile

    from berkeley import cli

    archive = tmp_path / "autograder.zip"
    assert cli.main(["gradescope", "--zip", str(archive), "--source", str(ROOT)]) == 0
    with ZipFile(archive) as zipped:
        names = zipped.namelist()
        modes = {i.filename: i.external_attr >> 16 for i in zipped.infolist()}
        tree = tmp_path / "scratch" / "autograder"
        zipped.extractall(tree / "source")
    assert names[:2] == ["setup.sh", "run_autograder"] and modes["run_autograder"] & 0o111
    assert "berkeley/pyproject.toml" in names and "berkeley/berkeley/grading/runner.py" in names
    assert not [n for n in names if n.endswith((".so", ".pyc")) or "__pycache__" in n]
    assert '"$SOURCE/berkeley"' in (tree / "source" / "setup.sh").read_text()
    site = tmp_path / "site"
    _pip_target(tree / "source" / "berkeley", site)
    solutions = tmp_path / "solutions"
    generate(SOURCE_DIR, None, solutions)
    results = {}
    for kind, folder in (("solution", solutions), ("stub", STUDENT_DIR)):
        submission = tree / "submission"
        shutil.rmtree(submission, ignore_errors=True)
        submission.mkdir(parents=True)
        for exercise_id in ("pearson_r", "stimulus_class"):
            shutil.copy(folder / notebook_name(exercise_id), submission)
        env = {**os.environ, "AUTOGRADER_ROOT": str(tree), "PYTHONPATH": str(site)}
        env["BERKELEY"] = f"{sys.executable} -m berkeley.cli"
        done = subprocess.run(
            ["bash", str(tree / "source" / "run_autograder")],
            env=env,
            cwd=tmp_path,
            capture_output=True,
            text=True,
            timeout=600,
            check=False,
        )
        assert done.returncode == 0, done.stderr[-2000:]
        results[kind] = json.loads((tree / "results" / "results.json").read_text())
    r_title = EXERCISES["pearson_r"].title
    for kind, status in (("solution", "passed"), ("stub", "failed")):
        tests = {t["name"]: t for t in results[kind]["tests"]}
        assert tests[f"{r_title}: visible cases"]["status"] == status, kind
        assert sum(t["max_score"] for t in tests.values()) == pytest.approx(
            sum(e.max_score for e in EXERCISES.values())
        )
    stub_score = sum(t["score"] for t in results["stub"]["tests"])
    assert stub_score == 0 < sum(t["score"] for t in results["solution"]["tests"])
