"""A sweep killed with SIGKILL (or stopped with Ctrl-C) resumes to the uninterrupted result."""

from __future__ import annotations

import os
import signal
import subprocess
import time
from pathlib import Path

import pytest
from runner_helpers import PYTHON, clean_env, stable_table, sweep_params, sweep_script

from uuvkit.experiments._selftest import random_sum
from uuvkit.experiments.records import RunSpec, read_record, record_path
from uuvkit.experiments.runner import run_experiment

RUNS = 40
DELAY = 0.06  # s per run: 40 runs on 2 workers take about 1.2 s


def _as_from_a_shell() -> None:
    """In the child before exec: Ctrl-C's default disposition, as a shell gives a foreground
    command. An ignored SIGINT is inherited across exec and Python then keeps ignoring it, so
    a sweep started from a pytest worker that ignores SIGINT (something earlier in the suite
    can leave it so) would run to its end and exit 0."""
    signal.signal(signal.SIGINT, signal.SIG_DFL)


def start_sweep(out_dir: Path) -> subprocess.Popen:
    """The sweep in its own process group (like a command started from a shell)."""
    return subprocess.Popen([PYTHON, "-c", sweep_script(out_dir, RUNS, DELAY, workers=2)],
                            env=clean_env(), start_new_session=True,
                            preexec_fn=_as_from_a_shell,
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)


def wait_for_records(out_dir: Path, count: int, proc: subprocess.Popen) -> None:
    deadline = time.monotonic() + 60
    while len(list((out_dir / "runs").glob("*.json"))) < count:
        assert proc.poll() is None, proc.communicate()
        assert time.monotonic() < deadline, "the sweep never got going"
        time.sleep(0.01)


def _stat(stat: Path) -> list[str] | None:
    """The fields of a ``/proc/PID/stat`` after the command name (state, ppid, pgrp, ...),
    None when the process ended while we looked."""
    try:
        return stat.read_text().rsplit(")", 1)[1].split()
    except (OSError, IndexError):
        return None


def _living(field: int, value: int) -> list[int]:
    """PIDs whose stat field ``field`` (1: parent, 2: process group) is ``value``, zombies
    awaiting their reaper left out."""
    found = []
    for stat in Path("/proc").glob("[0-9]*/stat"):
        fields = _stat(stat)
        if fields is not None and int(fields[field]) == value and fields[0] != "Z":
            found.append(int(stat.parent.name))
    return found


def live_members(pgid: int) -> list[int]:
    """Processes of group ``pgid`` that still run (zombies awaiting their reaper left out)."""
    return _living(2, pgid)


def group_gone(pgid: int, timeout: float = 10.0) -> bool:
    """True once no process of the group runs any more (pool workers included)."""
    deadline = time.monotonic() + timeout
    while live_members(pgid):
        if time.monotonic() > deadline:
            return False
        time.sleep(0.02)
    return True


def intact_ok(out_dir: Path) -> set[str]:
    keys = set()
    for path in (out_dir / "runs").glob("*.json"):
        record = read_record(path)
        if record is not None and record["status"] == "ok":
            keys.add(record["key"])
    return keys


@pytest.fixture(scope="module")
def uninterrupted(tmp_path_factory: pytest.TempPathFactory) -> list[dict]:
    out = tmp_path_factory.mktemp("uninterrupted")
    result = run_experiment("sweep", random_sum, sweep_params(RUNS, delay=DELAY), out_dir=out,
                            workers=2, progress=False)
    assert result.done == RUNS
    return stable_table(result.records)


@pytest.mark.slow
def test_sigkill_halfway_then_rerun_equals_uninterrupted(tmp_path: Path, uninterrupted) -> None:
    out = tmp_path / "killed"
    proc = start_sweep(out)
    wait_for_records(out, RUNS // 2, proc)
    os.killpg(proc.pid, signal.SIGKILL)
    proc.wait(timeout=10)
    assert proc.returncode == -signal.SIGKILL
    assert group_gone(proc.pid)
    before = intact_ok(out)
    assert RUNS // 2 <= len(before) < RUNS  # really killed halfway
    resumed = run_experiment("sweep", random_sum, sweep_params(RUNS, delay=DELAY),
                             out_dir=out, workers=2, progress=False)
    assert resumed.skipped == len(before)
    assert resumed.done == RUNS - len(before) and resumed.failed == 0
    assert {r["key"] for r in resumed.records if r["key"] in before} == before
    keys = [r["key"] for r in resumed.records]
    assert len(set(keys)) == RUNS
    assert sorted(p.stem for p in (out / "runs").glob("*.json")) == sorted(keys)
    assert not list((out / "runs").glob(".*.tmp"))
    assert stable_table(resumed.records) == uninterrupted


@pytest.mark.slow
def test_ctrl_c_stops_cleanly_keeps_finished_runs_and_resumes(tmp_path: Path,
                                                              uninterrupted) -> None:
    out = tmp_path / "interrupted"
    proc = start_sweep(out)
    wait_for_records(out, RUNS // 4, proc)
    os.killpg(proc.pid, signal.SIGINT)  # what a terminal's Ctrl-C does
    _, stderr = proc.communicate(timeout=30)
    assert proc.returncode == 130, stderr
    assert group_gone(proc.pid, timeout=10.0), "the worker pool was left running"
    kept = intact_ok(out)
    assert f"{out}: interrupted: {len(kept)} of {RUNS} runs finished and kept" in stderr
    assert len(kept) < RUNS
    assert "Traceback" not in stderr
    resumed = run_experiment("sweep", random_sum, sweep_params(RUNS, delay=DELAY),
                             out_dir=out, workers=1, progress=False)
    assert (resumed.skipped, resumed.done) == (len(kept), RUNS - len(kept))
    assert stable_table(resumed.records) == uninterrupted
    for spec in (RunSpec("sweep", p, 0) for p in sweep_params(RUNS, delay=DELAY)):
        assert read_record(record_path(out, spec.key)) is not None


def _children(pid: int) -> list[int]:
    return _living(1, pid)


def _running(pid: int) -> bool:
    fields = _stat(Path(f"/proc/{pid}/stat"))
    return fields is not None and fields[0] != "Z"


@pytest.mark.slow
def test_workers_exit_when_the_main_process_is_killed(tmp_path: Path) -> None:
    # issue 27: kill -9 of the main process alone (not its group) left both workers alive
    # for about 5 minutes (loky's idle timeout)
    out = tmp_path / "killed-main"
    proc = start_sweep(out)
    wait_for_records(out, 2, proc)
    workers = [p for p in _children(proc.pid) if _running(p)]
    assert len(workers) >= 2, workers  # the pool (and loky's resource tracker) is up
    os.kill(proc.pid, signal.SIGKILL)
    proc.wait(timeout=10)
    deadline = time.monotonic() + 10.0
    while any(_running(p) for p in workers) and time.monotonic() < deadline:
        time.sleep(0.05)
    alive = [p for p in workers if _running(p)]
    for pid in alive:  # leave nothing behind even when the test fails
        os.kill(pid, signal.SIGKILL)
    assert alive == [], alive
