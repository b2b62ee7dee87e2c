"""The same runs on a real Dask cluster (a scheduler and two workers on 127.0.0.1)."""

from __future__ import annotations

import os
import shutil
import signal
import socket
import subprocess
from collections.abc import Iterator
from pathlib import Path

import pytest
from runner_helpers import DASK, clean_env, stable_table, sweep_params

from uuvkit.experiments._selftest import random_sum
from uuvkit.experiments.records import record_path
from uuvkit.experiments.runner import run_experiment

READY_TIMEOUT_S = 60


def free_port() -> int:
    with socket.socket() as sock:
        sock.bind(("127.0.0.1", 0))
        return sock.getsockname()[1]


def stop(procs: list[subprocess.Popen]) -> None:
    """Terminate each process group, then kill whatever is still there."""
    for proc in procs:
        if proc.poll() is None:
            os.killpg(proc.pid, signal.SIGTERM)
    for proc in procs:
        try:
            proc.wait(timeout=10)
        except subprocess.TimeoutExpired:
            os.killpg(proc.pid, signal.SIGKILL)
            proc.wait(timeout=10)


@pytest.fixture(scope="module")
def scheduler(tmp_path_factory: pytest.TempPathFactory) -> Iterator[str]:
    """Address of a scheduler with two single-threaded workers, each its own process."""
    from distributed import Client

    port = free_port()
    address = f"tcp://127.0.0.1:{port}"
    workdir = tmp_path_factory.mktemp("dask")  # not the repo: workers must import uuvkit
    logs = [open(workdir / f"{name}.log", "w") for name in ("scheduler", "worker1", "worker2")]
    commands = [[DASK, "scheduler", "--host", "127.0.0.1", "--port", str(port),
                 "--no-dashboard"]]
    commands += [[DASK, "worker", address, "--nworkers", "1", "--nthreads", "1",
                  "--no-dashboard", "--local-directory", str(workdir / f"w{i}")]
                 for i in (1, 2)]
    procs: list[subprocess.Popen] = []
    try:
        for command, log in zip(commands, logs, strict=True):
            procs.append(subprocess.Popen(command, cwd=workdir, env=clean_env(),
                                          stdout=log, stderr=subprocess.STDOUT,
                                          start_new_session=True))
        with Client(address, timeout=READY_TIMEOUT_S) as client:
            client.wait_for_workers(2, timeout=READY_TIMEOUT_S)
        yield address
    finally:
        stop(procs)
        for log in logs:
            log.close()


@pytest.mark.slow
def test_cluster_results_equal_the_serial_run(tmp_path: Path, scheduler: str) -> None:
    params = sweep_params(12, delay=0.05, fail=[5])
    serial = run_experiment("sweep", random_sum, params, out_dir=tmp_path / "serial",
                            workers=1, progress=False, master_seed=7)
    remote = run_experiment("sweep", random_sum, params, out_dir=tmp_path / "dask",
                            scheduler=scheduler, progress=False, master_seed=7)
    assert stable_table(remote.records) == stable_table(serial.records)
    assert (remote.done, remote.failed) == (11, 1)
    assert remote.records[5]["error"] == "ValueError: self-test failure requested for run 0"
    pids = {r["pid"] for r in remote.records}
    assert os.getpid() not in pids and len(pids) == 2  # both workers ran runs


@pytest.mark.slow
def test_cluster_resumes_a_folder_started_locally(tmp_path: Path, scheduler: str) -> None:
    params = sweep_params(10)
    local = run_experiment("sweep", random_sum, params, out_dir=tmp_path / "local",
                           workers=1, progress=False)
    mixed = tmp_path / "mixed"
    (mixed / "runs").mkdir(parents=True)
    shutil.copy(tmp_path / "local" / "experiment.json", mixed / "experiment.json")
    for record in local.records[:4]:
        shutil.copy(record_path(tmp_path / "local", record["key"]), mixed / "runs")
    resumed = run_experiment("sweep", random_sum, params, out_dir=mixed, scheduler=scheduler,
                             progress=False)
    assert (resumed.skipped, resumed.done) == (4, 6)
    assert stable_table(resumed.records) == stable_table(local.records)


def _not_importable_on_workers(params: dict, seed: int, index: int) -> dict:
    return {"seed": seed}


@pytest.mark.slow
def test_a_function_the_workers_cannot_import_gives_failed_records(tmp_path: Path,
                                                                    scheduler: str) -> None:
    result = run_experiment("lost", _not_importable_on_workers, [{"a": 1}, {"a": 2}],
                            out_dir=tmp_path, scheduler=scheduler, progress=False)
    assert result.failed == 2 and not result.ok
    assert all("deserialization" in r["error"] for r in result.records)
