"""The dataset cache survives its faults: unwritable folders, full disks, bad entries,
killed writes; it respects the umask; and its key changes when the simulation's code does.

Independent facts used: POSIX permissions and the umask (a new file is 0o666 less the
umask); errno's ENOSPC; the arrays a run actually produced; the source of the modules.
"""

from __future__ import annotations

import errno
import os
import shutil
import stat
import subprocess
import sys
import time
from importlib import metadata
from pathlib import Path

import numpy as np
import pytest

import berkeley
from berkeley import cache, experiment
from berkeley.cache import CacheWarning
from berkeley.config import WorldConfig
from berkeley.experiment import LIVES, Dataset, run_experiment

SMALL = LIVES * 40  # 320 actions: a second or two, a few touch-ended series
PARAMS = {"a": 1}
ARRAYS = {"x": np.arange(3)}


# every test here writes to a cache of its own (tests/conftest.py)
pytestmark = pytest.mark.usefixtures("private_cache")


@pytest.fixture(scope="module")
def reference() -> Dataset:
    return run_experiment(SMALL, seed=7, use_cache=False, n_jobs=1)


def assert_same(a: Dataset, b: Dataset) -> None:
    for name, array in a.to_arrays().items():
        np.testing.assert_array_equal(array, b.to_arrays()[name], err_msg=name)


# --- a cache that cannot be written: warn, and finish ------------------------------------


def test_a_file_where_the_folder_should_be(private_cache: Path, reference: Dataset) -> None:
    private_cache.parent.mkdir(exist_ok=True)
    private_cache.write_text("not a folder")
    with pytest.warns(CacheWarning, match="could not be written"):
        data = run_experiment(SMALL, seed=7, n_jobs=1)
    assert_same(data, reference)
    assert private_cache.read_text() == "not a folder"


def test_a_full_disk(
    private_cache: Path, reference: Dataset, monkeypatch: pytest.MonkeyPatch
) -> None:
    def full(handle, **arrays):
        handle.write(b"PK\x03\x04 the first few bytes")
        raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))

    monkeypatch.setattr(cache.np, "savez", full)
    with pytest.warns(CacheWarning, match="No space left on device"):
        data = run_experiment(SMALL, seed=7, n_jobs=1)
    assert_same(data, reference)
    assert list(private_cache.iterdir()) == []  # no entry, no temporary file left


def test_a_folder_without_write_permission(
    private_cache: Path, reference: Dataset, monkeypatch: pytest.MonkeyPatch
) -> None:
    private_cache.mkdir(parents=True)
    if os.geteuid() == 0:  # root writes anywhere: refuse the write as the OS would
        real_open = os.open

        def refused(path, flags, mode=0o777, **kwargs):
            if Path(path).parent == private_cache:
                raise PermissionError(errno.EACCES, os.strerror(errno.EACCES), str(path))
            return real_open(path, flags, mode, **kwargs)

        monkeypatch.setattr(cache.os, "open", refused)
    else:
        private_cache.chmod(0o555)
    try:
        with pytest.warns(CacheWarning, match="Permission denied"):
            data = run_experiment(SMALL, seed=7, n_jobs=1)
    finally:
        private_cache.chmod(0o755)
    assert_same(data, reference)
    assert list(private_cache.iterdir()) == []


def test_save_returns_none_when_it_cannot_write(private_cache: Path) -> None:
    private_cache.parent.mkdir(exist_ok=True)
    private_cache.write_text("")
    with pytest.warns(CacheWarning):
        assert cache.save("experiment", PARAMS, ARRAYS) is None
    assert cache.load("experiment", PARAMS) is None  # and reading is a plain miss


# --- entries that load but are not what was stored: a miss ------------------------------


def _stored_entry(private_cache: Path) -> Path:
    run_experiment(SMALL, seed=7, n_jobs=1)
    (path,) = private_cache.glob("experiment-*.npz")
    return path


def _rewrite(path: Path, change) -> None:
    with np.load(path) as data:
        arrays = {name: data[name] for name in data.files}
    change(arrays)
    with open(path, "wb") as handle:
        np.savez(handle, **arrays)


@pytest.mark.parametrize(
    "change",
    [
        lambda a: a.pop("stimulus"),
        lambda a: a.pop("counts"),
        lambda a: a.update(features=a["features"][:, :8]),
        lambda a: a.update(poses=a["poses"][:-1]),
        lambda a: a.update(series=a["series"].astype(float)),
        lambda a: a.update(touch_sensors=a["touch_sensors"][:, :3].astype(int)),
        lambda a: a.update(counts=np.array([1, 2, 3])),
        lambda a: a.update(classes=a["classes"] + 10),
    ],
    ids=[
        "no stimulus",
        "no counts",
        "8 features",
        "a pose short",
        "float series",
        "int sensors",
        "3 counts",
        "class 11+",
    ],
)
def test_a_damaged_entry_is_rebuilt(
    private_cache: Path, reference: Dataset, change, monkeypatch: pytest.MonkeyPatch
) -> None:
    path = _stored_entry(private_cache)
    _rewrite(path, change)
    calls = []
    real = experiment.run_life
    monkeypatch.setattr(experiment, "run_life", lambda *a, **k: calls.append(1) or real(*a, **k))
    data = run_experiment(SMALL, seed=7, n_jobs=1)
    assert len(calls) == LIVES  # recomputed
    assert_same(data, reference)
    assert_same(cache.load("experiment", _params(), parse=Dataset.from_arrays), reference)


RULES = {
    "wall_policy": experiment.WALL_POLICY,
    "memory": experiment.MEMORY,
    "after_touch": experiment.AFTER_TOUCH,
}


def _params() -> dict:
    return experiment._params(SMALL, 7, WorldConfig(), RULES)


def test_from_arrays_says_what_is_wrong(reference: Dataset) -> None:
    arrays = reference.to_arrays()
    del arrays["balls"]
    with pytest.raises(ValueError, match="missing balls"):
        Dataset.from_arrays(arrays)
    arrays = reference.to_arrays() | {"features": np.zeros((2, 9))}
    with pytest.raises(ValueError, match=r"features must have shape \(\d+, 9\)"):
        Dataset.from_arrays(arrays)


# --- killed writes and permissions ------------------------------------------------------


def test_orphaned_temporary_files_are_removed_by_the_next_save(private_cache: Path) -> None:
    private_cache.mkdir(parents=True)
    old = private_cache / ".experiment-0123.4321.dead.tmp"  # a write killed an hour ago
    fresh = private_cache / ".experiment-4567.8765.live.tmp"  # one still being written
    for path in (old, fresh):
        path.write_bytes(b"PK\x03\x04 half")
    an_hour_ago = time.time() - 3600
    os.utime(old, (an_hour_ago, an_hour_ago))
    other = private_cache / "notes.txt"
    other.write_text("not the cache's")
    os.utime(other, (an_hour_ago, an_hour_ago))
    cache.save("experiment", PARAMS, ARRAYS)
    assert not old.exists()
    assert fresh.exists() and other.exists()
    assert cache.ORPHAN_AGE_S < 3600


@pytest.mark.parametrize(("umask", "mode"), [(0o022, 0o644), (0o077, 0o600), (0o002, 0o664)])
def test_entries_respect_the_umask(private_cache: Path, umask: int, mode: int) -> None:
    previous = os.umask(umask)
    try:
        path = cache.save("experiment", PARAMS, ARRAYS)
    finally:
        os.umask(previous)
    assert stat.S_IMODE(path.stat().st_mode) == mode


# --- the key follows the code -----------------------------------------------------------


def test_the_key_holds_the_source_of_every_module_that_simulates() -> None:
    params = _params()
    assert params["code"] == experiment.code_hash()
    here = Path(experiment.__file__).parent

    def path(m: str) -> Path:
        base = here.joinpath(*m.split("."))
        package = base / "__init__.py"
        if package.exists():
            return package
        module = base.with_suffix(".py")
        return module if module.exists() else base.with_suffix(".c")  # a compiled kernel

    present = [m for m in experiment.SIMULATION_MODULES if path(m).exists()]
    assert {"world", "cameras.pinhole", "config", "features", "stimulus"} <= set(present)
    assert "cameras._panorama_kernel" in present  # its C source, built or not
    sources = {m: path(m).read_bytes() for m in present}
    assert {m: experiment._source(m) for m in present} == sources
    assert experiment._source("no_such_module") is None


def _key_with(monkeypatch: pytest.MonkeyPatch, module: str, edit) -> str:
    """The cache key when ``berkeley.<module>``'s source reads ``edit(source)``."""
    real = experiment._source
    monkeypatch.setattr(experiment, "_source", lambda m: edit(real(m)) if m == module else real(m))
    experiment._code_hash.cache_clear()
    try:
        return cache.cache_key(_params())
    finally:
        monkeypatch.setattr(experiment, "_source", real)
        experiment._code_hash.cache_clear()


WORLD_DOC = b'"""The simulated world'


def test_a_code_edit_changes_the_key_and_a_docstring_or_comment_edit_does_not(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    before = cache.cache_key(_params())
    assert experiment._source("world").startswith(WORLD_DOC)  # the edits below hit something
    same = {
        "a comment": lambda s: s + b"\n# a changed line\n",
        "the module's docstring": lambda s: s.replace(WORLD_DOC, WORLD_DOC + b", edited", 1),
        "a function's docstring": lambda s: s.replace(b'    """', b'    """Edited. ', 1),
        "blank lines": lambda s: s.replace(b"\n\n", b"\n\n\n\n"),
    }
    for what, edit in same.items():
        assert edit(experiment._source("world")) != experiment._source("world"), what
        assert _key_with(monkeypatch, "world", edit) == before, what
    changed = {
        "a new constant": lambda s: s + b"\nGIVE_WAY = 2e-3\n",
        "a changed number": lambda s: s.replace(b"1e-3", b"2e-3", 1),
    }
    for what, edit in changed.items():
        assert edit(experiment._source("world")) != experiment._source("world"), what
        assert _key_with(monkeypatch, "world", edit) != before, what
    assert cache.cache_key(_params()) == before  # the same code, the same key


def test_a_c_comment_edit_keeps_the_key_and_a_c_code_edit_does_not(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    kernel = "cameras._pinhole_kernel"
    before = cache.cache_key(_params())
    assert b"/*" in experiment._source(kernel) and b"#define CIRCLE 32" in experiment._source(
        kernel
    )

    def comment(s: bytes) -> bytes:
        return s.replace(b"/*", b"/* edited, and // not code\n", 1) + b"\n// more\n"

    assert _key_with(monkeypatch, kernel, comment) == before
    assert _key_with(monkeypatch, kernel, lambda s: s.replace(b"CIRCLE 32", b"CIRCLE 33")) != before
    string_edit = b'static const char *s = "/* a */";\n'
    assert _key_with(monkeypatch, kernel, lambda s: s + string_edit) != before
    assert experiment._code(string_edit, c_source=True) == string_edit.strip()  # not a comment


def test_the_key_holds_the_versions_of_pymunk_numpy_and_opencv(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    import cv2
    import pymunk

    versions = _params()["libraries"]
    assert versions == {
        "numpy": metadata.version("numpy"),
        "opencv": cv2.__version__,
        "pymunk": metadata.version("pymunk"),
    }
    before = cache.cache_key(_params())
    for module, attribute in ((pymunk, "version"), (np, "__version__"), (cv2, "__version__")):
        with monkeypatch.context() as patch:
            patch.setattr(module, attribute, "0.0.1")
            assert cache.cache_key(_params()) != before, module.__name__
    assert cache.cache_key(_params()) == before


def test_the_hash_is_computed_once_per_process(monkeypatch: pytest.MonkeyPatch) -> None:
    experiment._code_hash.cache_clear()
    calls = []
    real = experiment._source
    monkeypatch.setattr(experiment, "_source", lambda m: calls.append(m) or real(m))
    first = experiment.code_hash()
    for _ in range(3):
        assert experiment.code_hash() == first
        experiment._params(SMALL, 0, WorldConfig(), RULES)
    assert sorted(calls) == sorted(experiment.SIMULATION_MODULES)  # each read once
    experiment._code_hash.cache_clear()


_KEY_SCRIPT = """
from berkeley import cache, experiment
from berkeley.config import WorldConfig
rules = {"wall_policy": "discard", "memory": None, "after_touch": "respawn"}
print(cache.cache_key(experiment._params(800, 0, WorldConfig(), rules)))
"""


def _key_of_copy(tmp_path: Path, name: str, edit=None) -> str:
    """The key that a copy of the package (world.py's source put through ``edit``) computes."""
    copy = tmp_path / name
    shutil.copytree(Path(berkeley.__file__).parent, copy / "berkeley")
    world = copy / "berkeley" / "world.py"
    if edit:
        world.write_bytes(edit(world.read_bytes()))
    env = {**os.environ, "PYTHONPATH": str(copy)}
    out = subprocess.run(  # run from the copy: "-c" puts the working folder first on sys.path
        [sys.executable, "-c", _KEY_SCRIPT],
        cwd=copy,
        env=env,
        capture_output=True,
        text=True,
        check=True,
    )
    return out.stdout.strip()


def test_a_copy_of_the_package_with_an_edited_module_has_another_key(tmp_path: Path) -> None:
    rules = {"wall_policy": "discard", "memory": None, "after_touch": "respawn"}
    here = cache.cache_key(experiment._params(800, 0, WorldConfig(), rules))
    assert _key_of_copy(tmp_path, "plain") == here  # where the code lives does not matter
    code = _key_of_copy(tmp_path, "code", lambda s: s + b"\nGIVE_WAY = 2e-3  # changed\n")
    assert code != here


def test_a_copy_with_an_edited_docstring_and_comment_has_the_same_key(tmp_path: Path) -> None:
    rules = {"wall_policy": "discard", "memory": None, "after_touch": "respawn"}
    here = cache.cache_key(experiment._params(800, 0, WorldConfig(), rules))

    def prose(source: bytes) -> bytes:
        edited = source.replace(WORLD_DOC, WORLD_DOC + b" (edited)", 1) + b"\n# a comment\n"
        assert edited != source
        return edited

    assert _key_of_copy(tmp_path, "prose", prose) == here
