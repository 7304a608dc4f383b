"""The world search as several workers on one study in PostgreSQL (Debian's
``postgresql``; ``.ci/run`` installs it): both workers fill one study, a worker killed
mid-trial costs nothing finished, and the search resumes where it stopped.

The workers are ``scripts/world_search.py screen`` itself, run as a command.
"""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time

import pytest
from paths import ROOT
from postgres_server import local_postgres, server_binaries

optuna = pytest.importorskip("optuna", reason="the world search's extra: pip install '.[search]'")
pytest.importorskip("psycopg2", reason="PostgreSQL's driver: pip install psycopg2-binary")
if server_binaries() is None and os.environ.get("CI") != "true":
    pytest.skip("PostgreSQL's server (apt-get install postgresql)", allow_module_level=True)

SCRIPT = ROOT / "scripts" / "world_search.py"
STUDY = "two-workers"
ACTIONS = "25000"  # enough frames for Table 4's sample: every trial measures a real world


def _screen(url: str, trials: int, workers: int) -> subprocess.Popen:
    command = [sys.executable, str(SCRIPT), "screen", "--storage", url, "--study", STUDY]
    command += ["--trials", str(trials), "--workers", str(workers), "--actions", ACTIONS]
    command += ["--heartbeat", "1"]
    return subprocess.Popen(command, cwd=ROOT, start_new_session=True)


def _trials(url: str) -> list:
    return optuna.load_study(study_name=STUDY, storage=url).get_trials(deepcopy=False)


def _children(pid: int) -> list[int]:
    found = subprocess.run(["pgrep", "-P", str(pid)], capture_output=True, text=True)
    return [int(x) for x in found.stdout.split()]


def _wait(condition, timeout: float, what: str) -> None:
    deadline = time.monotonic() + timeout
    while not condition():
        if time.monotonic() > deadline:
            raise AssertionError(f"timed out after {timeout} s waiting for {what}")
        time.sleep(0.5)


def test_two_workers_share_a_study_survive_a_kill_and_resume() -> None:
    state = optuna.trial.TrialState
    with local_postgres() as url:
        first = _screen(url, trials=3, workers=2)
        try:
            _wait(lambda: len(_children(first.pid)) == 2, 60, "two worker processes")
            running = lambda: [t for t in _trials(url) if t.state == state.RUNNING]  # noqa: E731
            _wait(lambda: len(running()) == 2, 120, "both workers to start a trial")
            victim = _children(first.pid)[0]
            os.kill(victim, signal.SIGKILL)  # one machine dies mid-trial
            assert first.wait(timeout=600) == 0  # the other worker finishes the screen
        finally:
            if first.poll() is None:
                os.killpg(first.pid, signal.SIGKILL)
        trials = _trials(url)
        complete = [t for t in trials if t.state == state.COMPLETE]
        assert len(complete) >= 3
        assert len({t.number for t in trials}) == len(trials)  # one study, no clash
        # the dead worker's trial: still running (its heartbeat stopped) or failed by
        # the survivor's heartbeat check, never counted as complete
        orphans = [t for t in trials if t.state in (state.RUNNING, state.FAIL)]
        assert len(orphans) == 1

        again = _screen(url, trials=len(complete) + 1, workers=1)  # resume
        assert again.wait(timeout=600) == 0
        trials = _trials(url)
        assert len([t for t in trials if t.state == state.COMPLETE]) == len(complete) + 1
        failed = [t for t in trials if t.state == state.FAIL]
        assert [t.number for t in failed] == [orphans[0].number]  # failed once, by heartbeat
        retried = [t for t in trials if t.system_attrs.get("failed_trial") == failed[0].number]
        assert len(retried) == 1 and retried[0].params == failed[0].params
        for t in trials:
            if t.state == state.COMPLETE:
                assert len(t.values) == 2  # both shortfalls, measured or the error's 100s
                # its figures or the error that stopped them, never both, never neither
                assert ("seed0" in t.user_attrs) != ("error" in t.user_attrs), t.user_attrs
