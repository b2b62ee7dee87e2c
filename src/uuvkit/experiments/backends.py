"""Where runs execute: in this process, in a local process pool (joblib/loky), or on Dask.

Each backend takes the pending runs and yields one sealed record per run as it finishes, in
completion order, after the record has been written to the folder. One function,
:func:`execute_run`, runs a run and builds its record in every backend.

Records written by local runs are written by the process that ran them, the moment the run
ends, so a killed parent loses no finished run; records of Dask runs are written by this
process as their results arrive (the workers need not see the result folder).
"""

from __future__ import annotations

import json
import os
import socket
import time
import traceback
import warnings
from collections.abc import Callable, Iterator, Mapping, Sequence
from pathlib import Path
from typing import Any

from uuvkit.errors import ParameterError
from uuvkit.experiments.records import (
    RECORD_FORMAT,
    params_hash,
    record_path,
    seal,
    to_json_value,
    utc_now,
)
from uuvkit.io import atomic_write_json

#: A run function: ``fn(params, seed, index) -> dict`` of JSON-able results.
RunFunction = Callable[[dict[str, Any], int, int], Mapping[str, Any]]

#: What a worker needs to know of one run (a plain dict: cheap to send to another process).
Payload = dict[str, Any]

#: Seconds to wait for a Dask scheduler to answer before giving up.
DASK_CONNECT_TIMEOUT_S = 10


def build_record(
    payload: Payload,
    *,
    result: Mapping[str, Any] | None,
    error: BaseException | None,
    traceback_text: str | None,
    wall_time_s: float,
) -> dict[str, Any]:
    """The sealed record of one finished run (``status`` "ok" if ``error`` is None)."""
    from uuvkit import __version__

    return seal({
        "format": RECORD_FORMAT,
        "experiment": payload["experiment"],
        "key": payload["key"],
        "index": payload["index"],
        "params": payload["params"],
        "params_hash": params_hash(payload["params"]),
        "master_seed": payload["master_seed"],
        "seed": payload["seed"],
        "status": "ok" if error is None else "failed",
        "error": None if error is None else f"{type(error).__name__}: {error}",
        "traceback": traceback_text,
        "result": None if result is None else dict(result),
        "wall_time_s": wall_time_s,
        "finished": utc_now(),
        "host": socket.gethostname(),
        "pid": os.getpid(),
        "uuvkit_version": __version__,
    })


def write_record(out_dir: str | Path, record: Mapping[str, Any]) -> None:
    """Write ``record`` under its key, atomically.

    Not fsynced (that alone costs 4-15 ms a run): the rename is atomic against a killed
    process, and a record damaged by an OS crash fails its checksum and its run is repeated.
    """
    atomic_write_json(record_path(out_dir, record["key"]), record, fsync=False)


def execute_run(fn: RunFunction, payload: Payload, out_dir: str | None) -> dict[str, Any]:
    """Run one run, catching any exception it raises into a failed record.

    The run function gets its own copy of the parameters. If ``out_dir`` is given the record
    is written there at once. KeyboardInterrupt and SystemExit are not caught.
    """
    params = json.loads(json.dumps(payload["params"]))
    start = time.perf_counter()
    try:
        raw = fn(params, payload["seed"], payload["index"])
        if not isinstance(raw, Mapping):
            raise TypeError(f"the run function returned {type(raw).__name__}, not a dict")
        result = to_json_value(dict(raw), what="result")
        error: BaseException | None = None
        traceback_text = None
    except Exception as exc:
        result, error, traceback_text = None, exc, traceback.format_exc()
    record = build_record(payload, result=result, error=error, traceback_text=traceback_text,
                          wall_time_s=time.perf_counter() - start)
    if out_dir is not None:
        write_record(out_dir, record)
    return record


#: Seconds between a local worker's checks that the process that started it still lives.
PARENT_POLL_S = 0.5
_WATCHED: list[int] = []  # the parent this worker process watches (set once)


def exit_with_parent(parent: int) -> None:
    """End this worker process soon after ``parent`` (the runner) dies, even by SIGKILL.

    A daemon thread, started once per process, polls :func:`os.getppid`: a process whose parent
    dies is handed to another (init or a subreaper) at once, even while the dead parent is a
    zombie, so a changed parent means the runner is gone. Loky's workers otherwise lived on for
    their 300 s idle timeout (two of 230 MB each). Called in the runner itself, it does nothing.
    """
    import threading

    if _WATCHED or os.getpid() == parent:
        return
    _WATCHED.append(parent)
    start = os.getppid()

    def watch() -> None:
        while True:
            time.sleep(PARENT_POLL_S)
            if start == parent and os.getppid() != parent:
                os._exit(1)
            if start != parent and not _alive(parent):  # started through a helper process
                os._exit(1)

    threading.Thread(target=watch, name="uuvkit-parent-watch", daemon=True).start()


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except OSError:
        return True
    return True


def execute_local_run(fn: RunFunction, payload: Payload, out_dir: str | None,
                      parent: int) -> dict[str, Any]:
    """:func:`execute_run` in a local worker that exits when ``parent`` dies."""
    exit_with_parent(parent)
    return execute_run(fn, payload, out_dir)


def run_serial(
    fn: RunFunction, payloads: Sequence[Payload], out_dir: Path
) -> Iterator[dict[str, Any]]:
    """Run each run in this process, one after the other."""
    for payload in payloads:
        yield execute_run(fn, payload, str(out_dir))


def run_joblib(
    fn: RunFunction, payloads: Sequence[Payload], out_dir: Path, workers: int
) -> Iterator[dict[str, Any]]:
    """Run the runs on ``workers`` local processes (joblib, loky backend).

    Results come back in completion order. Closing this generator early (Ctrl-C) stops
    dispatching and terminates the workers.
    """
    from joblib import Parallel, delayed

    parallel = Parallel(n_jobs=workers, backend="loky", return_as="generator_unordered",
                        batch_size="auto")
    parent = os.getpid()
    outputs = parallel(delayed(execute_local_run)(fn, p, str(out_dir), parent)
                       for p in payloads)
    try:
        yield from outputs
    finally:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")  # joblib warns that we left its generator early
            outputs.close()


def run_dask(
    fn: RunFunction, payloads: Sequence[Payload], out_dir: Path, scheduler: str
) -> Iterator[dict[str, Any]]:
    """Run the runs on the Dask distributed cluster at ``scheduler`` (``tcp://HOST:PORT``).

    The run function must be importable on the workers (a top-level function of an
    installed module). A run whose task is lost (a worker dies, the function cannot be
    unpickled) is recorded as failed with the error Dask reports.
    """
    try:
        from distributed import Client, as_completed
    except ImportError:
        raise ParameterError(
            "running on a Dask cluster needs Dask distributed: pip install 'uuvkit[cluster]'",
            field="scheduler",
        ) from None
    try:
        client = Client(scheduler, timeout=DASK_CONNECT_TIMEOUT_S, set_as_default=False)
    except (OSError, TimeoutError, ValueError) as exc:
        raise ParameterError(f"cannot reach the Dask scheduler at {scheduler}: {exc}",
                             field="scheduler") from None
    futures: dict[Any, Payload] = {}
    try:
        for payload in payloads:
            future = client.submit(execute_run, fn, payload, None, pure=False)
            futures[future] = payload
        for future in as_completed(list(futures), loop=client.loop):
            payload = futures.pop(future)
            if future.status == "finished":
                record = future.result()
            else:  # the task itself was lost: a dead worker, an unimportable function
                record = _lost_task_record(future, payload)
            write_record(out_dir, record)
            yield record
    finally:
        if futures:
            client.cancel(list(futures))
        client.close()


def _lost_task_record(future: Any, payload: Payload) -> dict[str, Any]:
    """The failed record of a Dask task that ended in error or was cancelled."""
    if future.status == "error":
        lost: BaseException = future.exception()
        tb = "".join(traceback.format_tb(future.traceback()))
    else:
        lost, tb = RuntimeError(f"the Dask task ended {future.status}"), None
    return build_record(payload, result=None, error=lost, traceback_text=tb, wall_time_s=0.0)
