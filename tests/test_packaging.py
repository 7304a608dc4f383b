"""The package as pip and a new user see it: metadata, version, dependencies, kernels, builds.

Independent facts used: ``pyproject.toml`` as written, Python's list of its standard
library (``sys.stdlib_module_names``), the environment's own map from import names to
distributions (``importlib.metadata.packages_distributions``), and what pip and
PyPA's ``build`` actually produce (the wheel's file name and tag, the sdist's listing).
The builds fetch setuptools from PyPI as a user's pip does, so they are in the slow tier.
"""

from __future__ import annotations

import ast
import importlib.metadata
import os
import re
import shutil
import subprocess
import sys
import tarfile
import zipfile
from pathlib import Path

import pytest
from paths import ROOT

import berkeley
from berkeley import _build_info
from berkeley.cli import main

try:
    import tomllib
except ImportError:  # Python 3.10: pytest's own dependency
    import tomli as tomllib

PYPROJECT = tomllib.loads((ROOT / "pyproject.toml").read_text("utf-8"))
PROJECT = PYPROJECT["project"]
# Declared, not imported by the library: the course's notebooks run in JupyterLab on
# an IPython kernel, with ipywidgets' sliders (README: `jupyter lab notebooks/...`).
COURSE_ONLY = {"jupyterlab", "ipykernel", "jupyterlab-myst"}


def _name(requirement: str) -> str:
    """The normalised distribution name of a requirement (PEP 503)."""
    return re.sub(r"[-_.]+", "-", re.match(r"[A-Za-z0-9._-]+", requirement)[0]).lower()


# --- metadata ----------------------------------------------------------------------------


def test_licence_is_an_spdx_expression_with_its_file() -> None:
    assert PROJECT["license"] == "MIT"
    assert PROJECT["license-files"] == ["LICENSE"]
    assert (ROOT / "LICENSE").read_text().startswith("MIT License")
    # PEP 639: with an expression, a licence classifier is an error
    assert not [c for c in PROJECT["classifiers"] if c.startswith("License ::")]


def test_build_requires_a_setuptools_that_reads_the_licence_and_stops_below_a_major() -> None:
    requires = PYPROJECT["build-system"]["requires"]
    (setuptools,) = [r for r in requires if r.startswith("setuptools")]
    low = re.search(r">=\s*(\d+)", setuptools)
    high = re.search(r"<\s*(\d+)", setuptools)
    assert low and high, setuptools
    assert int(low[1]) >= 77  # 77.0: license as an SPDX expression, license-files
    assert int(high[1]) > int(low[1])


def test_the_pythons_of_the_classifiers_run_from_the_minimum_up() -> None:
    versions = [
        c.rsplit(" ", 1)[1] for c in PROJECT["classifiers"] if re.search(r"Python :: 3\.\d+$", c)
    ]
    minimum = re.fullmatch(r">=3\.(\d+)", PROJECT["requires-python"])[1]
    assert versions == [f"3.{m}" for m in range(int(minimum), int(minimum) + len(versions))]


def test_project_urls_name_one_repository() -> None:
    urls = PROJECT["urls"]
    assert {"Homepage", "Repository", "Issues", "Changelog", "Documentation"} <= set(urls)
    repository = urls["Repository"]
    assert urls["Issues"].startswith(repository) and urls["Changelog"].startswith(repository)
    citation = (ROOT / "CITATION.cff").read_text()
    assert f"repository-code: {repository}" in citation


# --- the test workflow ------------------------------------------------------------------

WORKFLOW = ROOT / ".github" / "workflows" / "tests.yml"


def _jobs() -> dict:
    yaml = pytest.importorskip("yaml")
    return yaml.safe_load(WORKFLOW.read_text("utf-8"))["jobs"]


def test_the_workflow_lints_runs_the_fast_tier_everywhere_and_the_slow_tier_once() -> None:
    jobs = _jobs()
    runs = {name: " ".join(s.get("run", "") for s in job["steps"]) for name, job in jobs.items()}
    assert "ruff check" in runs["lint"] and "ruff format --check" in runs["lint"]
    assert 'pytest -n 2 -m "not slow"' in runs["fast"]
    assert "pytest -n 2 -m slow" in runs["slow"] and "strategy" not in jobs["slow"]
    for needed in ("bubblewrap", "postgresql", "/usr/bin/chromium"):  # as .ci/run's
        assert needed in runs["slow"], needed
    matrix = jobs["fast"]["strategy"]["matrix"]["python-version"]
    assert matrix == [c.rsplit(" ", 1)[1] for c in PROJECT["classifiers"]
                      if re.search(r"Python :: 3\.\d+$", c)]  # fmt: skip
    for job in jobs.values():  # every action pinned to a commit
        for step in job["steps"]:
            if "uses" in step:
                assert re.fullmatch(r"[\w-]+/[\w-]+@[0-9a-f]{40}", step["uses"]), step["uses"]


def test_the_workflow_passes_zizmor() -> None:
    zizmor = shutil.which("zizmor", path=str(Path(sys.executable).parent)) or shutil.which("zizmor")
    if zizmor is None:
        pytest.fail("zizmor not found: pip install -e '.[test]'")
    done = subprocess.run(
        [zizmor, "--offline", "--persona", "pedantic", "--no-progress", str(WORKFLOW)],
        capture_output=True,
        text=True,
    )
    assert done.returncode == 0, done.stdout + done.stderr


# --- launching: Binder's environment, the book's buttons ---------------------------------


def test_binder_installs_the_course_on_a_supported_python() -> None:
    runtime = (ROOT / "binder" / "runtime.txt").read_text().strip()
    assert (
        f"Programming Language :: Python :: {runtime.removeprefix('python-')}"
        in (PROJECT["classifiers"])
    )
    post_build = ROOT / "binder" / "postBuild"
    assert os.access(post_build, os.X_OK)  # repo2docker runs it only if executable
    commands = [line for line in post_build.read_text().splitlines() if line[:1] not in "#"]
    assert "python -m pip install --no-cache-dir ." in commands


def test_the_books_launch_buttons_name_the_projects_repository() -> None:
    yaml = pytest.importorskip("yaml")
    config = yaml.safe_load((ROOT / "book" / "_config.yml").read_text("utf-8"))
    assert config["repository"]["url"] == PROJECT["urls"]["Repository"]
    # the book's pages are the repository's paths (book/notebooks -> ../notebooks)
    assert config["repository"]["path_to_book"] == ""
    for name in ("notebooks", "exercises"):
        assert os.readlink(ROOT / "book" / name) == f"../{name}"
    buttons = config["launch_buttons"]
    assert all(
        buttons[f"{k}_url"].startswith("https://") for k in ("binderhub", "jupyterhub", "colab")
    )


# --- one version -------------------------------------------------------------------------


def test_the_version_has_one_source() -> None:
    assert "version" not in PROJECT and "version" in PROJECT["dynamic"]
    dynamic = PYPROJECT["tool"]["setuptools"]["dynamic"]["version"]
    assert dynamic == {"attr": "berkeley.__version__"}
    assert re.fullmatch(r"\d+\.\d+\.\d+", berkeley.__version__)
    assert f"## {berkeley.__version__}" in (ROOT / "CHANGELOG.md").read_text()


def test_berkeley_version_prints_it(capsys: pytest.CaptureFixture[str]) -> None:
    with pytest.raises(SystemExit) as done:
        main(["--version"])
    assert done.value.code == 0
    assert capsys.readouterr().out == f"berkeley {berkeley.__version__}\n"


def test_python_m_berkeley_is_the_command() -> None:
    env = {
        **os.environ,
        "PYTHONPATH": os.pathsep.join([str(ROOT), os.environ.get("PYTHONPATH", "")]),
    }
    done = subprocess.run(
        [sys.executable, "-m", "berkeley", "--version"], capture_output=True, text=True, env=env
    )
    assert (done.returncode, done.stdout) == (0, f"berkeley {berkeley.__version__}\n")
    bare = subprocess.run(
        [sys.executable, "-m", "berkeley"], capture_output=True, text=True, env=env
    )
    assert bare.returncode == 2 and "required: command" in bare.stderr


# --- dependencies: what the library imports ----------------------------------------------


# the build step pip runs (setup.py loads it by path): its imports are build requirements
BUILD_STEP = ("berkeley/_kernel_build.py",)


def library_imports(build: bool = False) -> dict[str, set[str]]:
    """Top-level names of every non-stdlib import in ``berkeley/`` -> files importing them;
    the build step's (:data:`BUILD_STEP`) only, with ``build``."""
    found: dict[str, set[str]] = {}
    for path in sorted((ROOT / "berkeley").rglob("*.py")):
        if (str(path.relative_to(ROOT)) in BUILD_STEP) != build:
            continue
        for node in ast.walk(ast.parse(path.read_text("utf-8"))):
            if isinstance(node, ast.Import):
                names = [alias.name for alias in node.names]
            elif isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
                names = [node.module]
            else:
                continue
            for top in {name.split(".")[0] for name in names}:
                if top not in sys.stdlib_module_names and top not in {"berkeley", "__future__"}:
                    found.setdefault(top, set()).add(str(path.relative_to(ROOT)))
    return found


def test_the_runtime_dependencies_are_what_the_library_imports() -> None:
    imports = library_imports()
    assert {"numpy", "cv2", "sklearn", "pymunk"} <= set(imports)  # the walk does see them
    declared = {_name(r) for r in PROJECT["dependencies"]}
    distributions = importlib.metadata.packages_distributions()
    undeclared, used = [], set()
    for module, files in sorted(imports.items()):
        candidates = {_name(d) for d in distributions.get(module, [])}
        if not candidates & declared:
            undeclared.append(f"{module} ({', '.join(sorted(files))}): {sorted(candidates)}")
        used |= candidates & declared
    assert undeclared == [], "imported, not in [project] dependencies:\n" + "\n".join(undeclared)
    assert declared - used == COURSE_ONLY


def test_the_build_step_imports_only_what_the_build_requires() -> None:
    requires = {_name(r) for r in PYPROJECT["build-system"]["requires"]}
    assert set(library_imports(build=True)) == {"setuptools"} <= requires


def test_the_test_tools_are_in_the_test_extra_only() -> None:
    extras = PROJECT["optional-dependencies"]
    runtime = {_name(r) for r in PROJECT["dependencies"]}
    for tool in ("pytest", "nbmake", "playwright", "ruff", "mypy"):
        assert tool in {_name(r) for r in extras["test"]}, tool
        assert tool not in runtime and tool not in {_name(r) for r in extras["book"]}, tool


# --- the compiled kernels ----------------------------------------------------------------


def test_info_knows_every_kernel_pyproject_declares() -> None:
    declared = [m["name"] for m in PYPROJECT["tool"]["berkeley"]["kernels"]]
    assert sorted(_build_info.KERNELS) == sorted(declared)
    assert all(m["optional"] for m in PYPROJECT["tool"]["berkeley"]["kernels"])


def test_info_says_which_kernels_load_and_whether_the_sandbox_runs(
    monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    before = _build_info.kernels()
    missing = "berkeley._chimerge_kernel"
    monkeypatch.setitem(sys.modules, missing, None)  # an import of it now fails
    after = _build_info.kernels()
    assert after == {**before, missing: False}
    assert main(["info"]) == 0
    out = capsys.readouterr().out
    assert out.startswith(f"berkeley {berkeley.__version__} ")
    assert f"compiled kernels: {sum(after.values())} of 4 loaded" in out
    assert re.search(rf"{re.escape(missing)} +not built: the Python path", out)
    assert re.search(r"^sandbox: bubblewrap (works here|cannot run here)", out, re.MULTILINE)


# --- what pip builds (slow: setuptools comes from PyPI) ----------------------------------


def _run(*command: str | Path, cwd: Path, env: dict | None = None) -> str:
    done = subprocess.run(
        [str(c) for c in command], cwd=cwd, capture_output=True, text=True,
        env={**os.environ, **(env or {})}, timeout=600,
    )  # fmt: skip
    assert done.returncode == 0, done.stdout[-3000:] + done.stderr[-3000:]
    return done.stdout + done.stderr


@pytest.fixture(scope="module")
def sdist(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """The sdist PyPA's build makes of this checkout, unpacked; its top folder."""
    out = tmp_path_factory.mktemp("sdist")
    log = _run(sys.executable, "-m", "build", "--sdist", "--outdir", out, ROOT, cwd=out)
    assert not re.search(r"deprecat", log, re.IGNORECASE), log
    (archive,) = out.glob("berkeley-*.tar.gz")
    with tarfile.open(archive) as tar:
        tar.extractall(out / "unpacked", filter="data")
    (top,) = (out / "unpacked").iterdir()
    return top


@pytest.mark.slow
def test_the_sdist_ships_the_package_and_no_test(sdist: Path) -> None:
    files = {p.relative_to(sdist).as_posix() for p in sdist.rglob("*") if p.is_file()}
    assert not [f for f in files if f.startswith("tests/") or f.endswith("conftest.py")]
    for name in ("pyproject.toml", "setup.py", "LICENSE", "README.md", "CHANGELOG.md"):
        assert name in files, name
    library = {p.relative_to(ROOT).as_posix() for p in (ROOT / "berkeley").rglob("*.py")}
    library |= {f"berkeley/{m['sources'][0].split('/', 1)[1]}" for m in
                PYPROJECT["tool"]["berkeley"]["kernels"]}  # fmt: skip
    assert library - files == set()


def _wheel(source: Path, out: Path, **env: str) -> tuple[str, set[str]]:
    log = _run(sys.executable, "-m", "pip", "wheel", "--no-deps", "-v", "-w", out, ".",
               cwd=source, env=env)  # fmt: skip
    assert not re.search(r"deprecat", log, re.IGNORECASE)
    (wheel,) = out.glob("berkeley-*.whl")
    with zipfile.ZipFile(wheel) as z:
        return wheel.name, set(z.namelist())


@pytest.mark.slow
def test_a_wheel_without_a_compiler_is_pure_python(sdist: Path, tmp_path: Path) -> None:
    name, files = _wheel(sdist, tmp_path, CC="false")  # every kernel's compile fails
    assert name == f"berkeley-{berkeley.__version__}-py3-none-any.whl"
    assert not [f for f in files if f.endswith((".so", ".pyd"))]
    assert "berkeley/chimerge.py" in files


@pytest.mark.slow
def test_a_wheel_with_the_kernels_is_tagged_for_this_python_and_packs_no_stale_build(
    sdist: Path, tmp_path: Path
) -> None:
    stale = sdist / "build" / "lib" / "berkeley"  # what an earlier setuptools build left
    stale.mkdir(parents=True)
    (stale / "deleted_module.py").write_text("LEFT = 'by an old build'\n")
    name, files = _wheel(sdist, tmp_path)
    if not any(f.endswith(".so") for f in files):
        pytest.skip("no kernel could be built here (no C compiler or Python headers)")
    tag = f"cp{sys.version_info.major}{sys.version_info.minor}"
    assert name.startswith(f"berkeley-{berkeley.__version__}-{tag}-{tag}-")
    assert "berkeley/deleted_module.py" not in files
    assert sorted(_build_info.KERNELS) == sorted(
        f.split(".")[0].replace("/", ".") for f in files if f.endswith(".so")
    )


# --- the book's tool takes its folder ----------------------------------------------------


def test_berkeley_book_works_on_the_folder_it_is_given(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    book = tmp_path / "my-book"
    (book / "_build" / "html").mkdir(parents=True)
    (book / "_config.yml").write_text("title: mine\n")
    (book / "_build" / "html" / "index.html").write_text("<p>mine</p>")
    assert main(["book", "--book", str(book), "--no-build", "--zip"]) == 0
    archive = book / "_build" / "berkeley-book.zip"
    assert f"wrote {archive}" in capsys.readouterr().out
    with zipfile.ZipFile(archive) as z:
        assert z.read("berkeley-book/index.html") == b"<p>mine</p>"
    assert main(["book", "--book", str(tmp_path / "none"), "--no-build"]) == 2
    assert "book must be a folder with a _config.yml" in capsys.readouterr().err
