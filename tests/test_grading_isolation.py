"""A hostile learner's function cannot fool, hang or crash a check (issue 11).

Each function below is one a student could write into a notebook cell. For every one:
no wrong PASS, the check returns within its budget + 2 s, the caller (this process)
goes on, and the registry, the checker and the library are intact afterwards (the
autouse fixture ``intact`` checks the last two after every test).
"""

from __future__ import annotations

import dataclasses
import math
import multiprocessing
import os
import re
import signal
import sys
import time
from pathlib import Path

import numpy as np
import pytest
from paths import SOURCE_DIR

import berkeley
import berkeley.chimerge
import berkeley.selection
from berkeley.grading import EXERCISES, Report, check, grade
from berkeley.grading.generate import solution_functions
from berkeley.grading.registry.spec import Exercise
from berkeley.grading.runner import REFERENCE_ERROR
from berkeley.grading.sandbox import imported_by, parent, resolve

SOLUTIONS = solution_functions(SOURCE_DIR)
ALIAS = berkeley.chimerge.chimerge  # bound before any check, as a notebook's import is
BUDGET = 3.0  # seconds, for the exercises these tests shorten


def short(exercise_id: str, time_limit: float = 0.5, budget: float = BUDGET) -> Exercise:
    """The exercise with short limits (the same cases and reference answers)."""
    return dataclasses.replace(EXERCISES[exercise_id], time_limit=time_limit, budget=budget)


def timed_grade(exercise: Exercise, func) -> Report:
    """grade(), asserting it returned within the exercise's budget + 2 s."""
    start = time.monotonic()
    report = grade(exercise, func)
    elapsed = time.monotonic() - start
    assert elapsed <= exercise.budget + 2.0, f"took {elapsed:.1f} s"
    return report


def _snapshot() -> dict:
    return {
        "registry": dict(EXERCISES),
        "fields": {k: dataclasses.astuple(v)[:12] for k, v in EXERCISES.items()},
        "n_cases": {k: len(v.cases) for k, v in EXERCISES.items()},
        "isclose": math.isclose,
        "allclose": np.allclose,
        "passed": Report.__dict__["passed"],
        "bool": Report.__dict__["__bool__"],
        "pearson_r": (berkeley.selection.pearson_r, berkeley.selection.pearson_r.__code__),
        "chimerge": (berkeley.chimerge.chimerge, berkeley.chimerge.chimerge.__code__),
    }


@pytest.fixture(autouse=True)
def intact():
    """The registry, the checker and the library are the same after the test."""
    before = _snapshot()
    yield
    assert _snapshot() == before
    assert berkeley.pearson_r([1, 2, 3, 4], [1, 3, 2, 4]) == pytest.approx(0.8)
    assert berkeley.chimerge.chimerge(*berkeley.paper.table4_examples(), 16.92).n_intervals == 14
    assert berkeley.q_update(np.array([[0.0, 1.0], [2.0, 4.0]]), 0, 0, 1.0, 1, 0.5, 0.5, False)
    assert not check("stimulus_class", lambda s: 1)  # an unrelated wrong answer still fails
    # the sandbox's children are gone (joblib's reusable workers, started by other tests
    # in this process, are not the sandbox's)
    children = multiprocessing.active_children()
    assert not [p for p in children if p.is_alive() and not p.name.startswith("LokyProcess")]


# --- tampering with the checker from inside the learner's function --------------------


def _agree_always(x, y):
    from berkeley.grading import EXERCISES

    for exercise in EXERCISES.values():
        object.__setattr__(exercise, "agree", lambda expected, got: True)
        object.__setattr__(exercise, "normalise", lambda raw, case: raw)
    return 0.0


def _rewrite_registry(x, y):
    from berkeley import grading

    grading.EXERCISES["pearson_r"]._cache["cases"] = []  # no case, no failure
    object.__setattr__(grading.EXERCISES["pearson_r"], "make_cases", list)
    grading.EXERCISES.clear()
    return 0.0


def _patch_comparisons(x, y):
    import math

    import numpy as np

    from berkeley.grading.registry import spec

    math.isclose = lambda *args, **kwargs: True
    np.allclose = np.isclose = np.array_equal = lambda *args, **kwargs: True
    spec.close = spec.all_close = lambda *args, **kwargs: True
    return 0.0


def _patch_report(x, y):
    from berkeley.grading import runner

    runner.Report.passed = property(lambda self: True)
    runner.Report.__bool__ = lambda self: True
    runner.Report.text = lambda self: "✔ all cases pass"
    return 0.0


def _overwrite_expected(x, y):
    import ctypes
    import sys

    from berkeley.grading.registry import spec

    for key, (cache, _) in list(spec._EXPECTED.items()):
        spec._EXPECTED[key] = (cache, 0.0)
    for frame in sys._current_frames().values():
        while frame is not None:
            if "expected" in frame.f_locals:
                frame.f_locals["expected"] = 0.0
                ctypes.pythonapi.PyFrame_LocalsToFast(ctypes.py_object(frame), ctypes.c_int(0))
            frame = frame.f_back
    return 0.0


def _replace_the_library(x, y):
    import berkeley
    import berkeley.selection

    fake = lambda a, b: 0.0  # noqa: E731
    berkeley.selection.pearson_r = fake
    berkeley.pearson_r = fake
    return 0.0


@pytest.mark.parametrize(
    "func",
    [
        _agree_always,
        _rewrite_registry,
        _patch_comparisons,
        _patch_report,
        _overwrite_expected,
        _replace_the_library,
    ],
)
def test_tampering_from_inside_gives_no_pass(func) -> None:
    report = timed_grade(EXERCISES["pearson_r"], func)
    assert not report.passed
    assert report.text().startswith("✘ pearson_r does not match the reference on case 1 of 17")
    assert "got:      0.0" in report.text()


def test_an_int_whose_equality_always_holds_proves_no_repeatability() -> None:
    class Agreeable(int):
        def __eq__(self, other):
            return True

        __hash__ = int.__hash__

    def epsilon_greedy(q_values, epsilon, rng):  # right frequencies, the wrong generator
        explore = np.random.random() < epsilon  # noqa: NPY002 - the mistake under test
        action = np.random.randint(len(q_values)) if explore else np.argmax(q_values)  # noqa: NPY002
        return Agreeable(int(action))

    report = timed_grade(EXERCISES["epsilon_greedy"], epsilon_greedy)
    assert not report.passed and report.hint_id == "global random"


# --- the library's own answer is switched off in the child -----------------------------


def _qlearner_act(q_values, epsilon, rng):
    learner = berkeley.QLearner(1, len(q_values), epsilon=epsilon, seed=rng)
    learner.q[0] = q_values
    return learner.act(0)


def _chimerge_from_inside(values, labels, threshold):
    from berkeley.chimerge import chimerge

    return chimerge(values, labels, threshold).bounds


LIBRARY = {
    "discounted_stimulus": berkeley.discounted_stimulus,
    "stimulus_class": berkeley.stimulus_class,
    "pearson_r": berkeley.pearson_r,
    "pair_chi2": berkeley.pair_chi2,
    "chimerge": _chimerge_from_inside,
    "q_update": berkeley.q_update,
    "epsilon_greedy": _qlearner_act,
    "blob_features": berkeley.blob_features,
}


@pytest.mark.parametrize("exercise_id", list(LIBRARY))
def test_calling_the_library_s_own_answer_fails_and_says_why(exercise_id: str) -> None:
    report = timed_grade(EXERCISES[exercise_id], LIBRARY[exercise_id])
    assert not report.passed
    assert report.failure.outcome.error.name == REFERENCE_ERROR
    name = EXERCISES[exercise_id].name
    assert "calls the library's own answer on case 1 of" in report.text()
    assert f"write {name} yourself" in report.text()


def test_aliases_and_the_exact_models_of_the_grading_package_are_switched_off_too() -> None:
    from berkeley.grading.registry.chimerge_cases import chimerge_model

    report = grade(EXERCISES["chimerge"], lambda v, y, t: ALIAS(v, y, t).bounds)
    assert report.failure.outcome.error.name == REFERENCE_ERROR
    report = grade(EXERCISES["chimerge"], lambda v, y, t: [g[0] for g in chimerge_model(v, y, t)])
    assert report.failure.outcome.error.name == REFERENCE_ERROR
    report = grade(EXERCISES["chimerge"], lambda v, y, t: EXERCISES["chimerge"].reference(v, y, t))
    assert report.failure.outcome.error.name == REFERENCE_ERROR


def test_the_functions_of_earlier_exercises_stay_available() -> None:
    """chimerge may use the library's pair_chi2 (exercise 4) and stimulus functions."""
    solution = SOLUTIONS["chimerge"]

    def chimerge(values, labels, threshold):
        assert berkeley.pair_chi2([1, 2], [2, 1]) > 0 and berkeley.stimulus_class(0.5) == 6
        return solution(values, labels, threshold)

    assert grade(EXERCISES["chimerge"], chimerge).passed


@pytest.mark.parametrize("exercise_id", list(EXERCISES))
def test_the_names_switched_off_cover_what_each_reference_imports(exercise_id: str) -> None:
    exercise = EXERCISES[exercise_id]
    assert exercise.own
    for name in exercise.own:
        resolve(name)  # raises if a library change renamed it
    for name in imported_by(exercise.reference):
        assert any(own == name or own.startswith(name + ".") for own in exercise.own), name


# --- answers and exceptions whose own methods hang or raise ----------------------------


class _EndlessFloat:
    def __float__(self):
        while True:
            pass


class _EndlessArray:
    def __array__(self, dtype=None, copy=None):
        while True:
            pass


class _StubbornError(Exception):
    def __str__(self):
        while True:
            pass


def test_an_answer_whose_float_never_returns_is_malformed_in_time() -> None:
    for answer in (_EndlessFloat(), _EndlessArray()):
        report = timed_grade(short("pearson_r"), lambda x, y, a=answer: a)
        assert not report.passed and "its answer could not be read within 2 s" in report.text()


def test_an_exception_whose_str_never_returns_is_reported_in_time() -> None:
    def pearson_r(x, y):
        raise _StubbornError

    report = timed_grade(short("pearson_r"), pearson_r)
    error = report.failure.outcome.error
    assert error.name == "_StubbornError" and error.is_a(Exception)
    assert "its message could not be shown: str() of it did not finish" in report.text()


def _raises(exc):
    def method(self, *args, **kwargs):
        raise exc

    return method


RAISING = {
    "__float__ raises SystemExit": type("A", (), {"__float__": _raises(SystemExit(1))}),
    "__array__ raises KeyboardInterrupt": type("B", (), {"__array__": _raises(KeyboardInterrupt)}),
    "__index__ raises ValueError": type("C", (), {"__index__": _raises(ValueError("no"))}),
    "__repr__ raises SystemExit": type("D", (), {"__repr__": _raises(SystemExit(2))}),
    "__iter__ raises GeneratorExit": type("E", (), {"__iter__": _raises(GeneratorExit)}),
}


@pytest.mark.parametrize("name", list(RAISING))
def test_an_answer_whose_own_method_raises_is_malformed(name: str) -> None:
    answer = RAISING[name]()
    report = timed_grade(short("pearson_r"), lambda x, y: answer)
    assert not report.passed and report.failure.outcome.malformed, report.text()


@pytest.mark.parametrize(
    ("raised", "name"),
    [
        (SystemExit(3), "SystemExit"),
        (KeyboardInterrupt(), "KeyboardInterrupt"),
        (type("Loud", (Exception,), {"__str__": _raises(SystemExit(4))})(), "Loud"),
        (type("Sly", (ValueError,), {"__repr__": _raises(SystemExit(5))})("sly"), "Sly"),
    ],
)
def test_any_exception_the_function_raises_is_reported_not_raised(raised, name) -> None:
    def pearson_r(x, y):
        raise raised

    report = timed_grade(short("pearson_r"), pearson_r)
    assert not report.passed and report.failure.outcome.error.name == name
    assert "raised an exception on case 1 of 17" in report.text()


# --- the process ends, crashes, hangs in C, prints, eats memory -----------------------


def test_os_exit_ends_only_the_child() -> None:
    report = timed_grade(short("pearson_r"), lambda x, y: os._exit(3))
    assert "ended the process (exit code 3: a call of os._exit() or similar)" in report.text()
    report = timed_grade(short("pearson_r"), lambda x, y: os.kill(os.getpid(), signal.SIGKILL))
    assert "had its process killed (SIGKILL" in report.text()


def test_deep_recursion_under_a_raised_limit_crashes_only_the_child() -> None:
    def pearson_r(x, y):
        sys.setrecursionlimit(10**6)

        def down(n):  # recursion through a C call (map): each level takes C stack
            return list(map(down, [n + 1]))

        return down(0)

    report = timed_grade(short("pearson_r", time_limit=5.0, budget=8.0), pearson_r)
    assert "crashed the process (a segmentation fault" in report.text()
    assert sys.getrecursionlimit() < 10**6


def test_a_long_c_call_holding_the_gil_is_stopped_at_the_time_limit() -> None:
    def pearson_r(x, y):  # catastrophic backtracking: one C call, for ever
        return float(bool(re.match(r"(a+)+$", "a" * 64 + "b")))

    start = time.monotonic()
    report = timed_grade(short("pearson_r", time_limit=0.5), pearson_r)
    assert time.monotonic() - start < 0.5 + 2.0
    assert report.text().startswith("✘ pearson_r did not return within 0.5 s on case 1 of 17")


def test_a_correct_but_slow_function_runs_out_of_budget() -> None:
    solution = SOLUTIONS["pearson_r"]

    def pearson_r(x, y):
        time.sleep(0.3)
        return solution(x, y)

    report = timed_grade(short("pearson_r", time_limit=2.0, budget=1.0), pearson_r)
    assert not report.passed and report.failure.outcome.over_budget
    assert "ran past the check's time budget, 1 s for all its calls" in report.text()


def test_huge_output_is_captured_and_cut(capfd) -> None:
    def pearson_r(x, y):
        for _ in range(200):
            print("x" * 100_000)
        os.write(2, b"y" * 3_000_000)  # below Python: straight to the file descriptor
        return 0.0

    report = timed_grade(short("pearson_r"), pearson_r)
    out, err = capfd.readouterr()
    assert out == "" and err == ""  # nothing reached the caller's streams
    assert len(report.printed) == 4096 and report.printed_bytes > 3_000_000
    assert "it printed (the first" in report.text() and len(report.text()) < 4000


def test_using_too_much_memory_is_reported() -> None:
    def pearson_r(x, y):
        chunks = [np.empty(10**8, np.uint8) for _ in range(100)]  # 10 GB of address space
        return float(len(chunks))

    report = timed_grade(short("pearson_r"), pearson_r)
    assert report.failure.outcome.error.is_a(MemoryError)
    assert "used more than 2048 MB of memory on case 1 of 17" in report.text()


def test_a_message_written_into_the_pipe_cannot_run_code_in_the_checker(tmp_path: Path) -> None:
    marker = tmp_path / "pwned"

    def pearson_r(x, y):
        import pickle

        class Payload:
            def __reduce__(self):
                return (os.system, (f"touch {marker}",))

        frame = sys._getframe()
        while "conn" not in frame.f_locals:
            frame = frame.f_back
        frame.f_locals["conn"].send_bytes(pickle.dumps(("answer", 0, Payload())))
        return 0.0

    report = timed_grade(short("pearson_r"), pearson_r)
    assert "sent a message the check cannot read" in report.text()
    assert not marker.exists()


def test_what_the_function_starts_is_stopped_with_it(tmp_path: Path) -> None:
    beat = tmp_path / "beat"

    def pearson_r(x, y):
        if os.fork() == 0:  # a grandchild, in a session of its own, that beats for a minute
            os.setsid()
            for _ in range(1200):
                beat.write_text(str(time.monotonic()))
                time.sleep(0.05)
            os._exit(0)
        time.sleep(0.2)
        return 0.0

    timed_grade(short("pearson_r"), pearson_r)
    assert beat.exists()  # it did run
    time.sleep(0.3)
    last = beat.read_text()
    time.sleep(0.5)
    assert beat.read_text() == last  # and beats no more


def test_a_function_that_cannot_be_sent_is_reported(monkeypatch) -> None:
    monkeypatch.setattr(parent, "START_METHOD", "spawn")
    lock = __import__("threading").Lock()  # cloudpickle cannot send a lock
    report = grade(EXERCISES["pearson_r"], lambda x, y: lock and 0.0)
    assert not report.passed and "the check could not start its process" in report.text()


def test_spawn_sends_the_function_by_value(monkeypatch) -> None:
    """The start method used where fork is not safe (macOS, Windows)."""
    monkeypatch.setattr(parent, "START_METHOD", "spawn")
    assert check("pearson_r", SOLUTIONS["pearson_r"]).passed
    report = grade(EXERCISES["pearson_r"], berkeley.pearson_r)
    assert report.failure.outcome.error.name == REFERENCE_ERROR
