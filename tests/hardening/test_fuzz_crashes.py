"""Replay every input kept in ``fuzz/crashes/`` through the fuzz harness's oracle: each must now
load or be refused with one line naming the file (they all once crashed or misreported)."""

from __future__ import annotations

import importlib.util
import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

FUZZ = Path(__file__).resolve().parents[2] / "fuzz"


def _harness():
    spec = importlib.util.spec_from_file_location("fuzz_loaders", FUZZ / "fuzz_loaders.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


HARNESS = _harness()
CRASHES = sorted(p for p in (FUZZ / "crashes").iterdir() if p.is_file()
                 and not p.name.startswith("."))
SEEDS = sorted(p for p in (FUZZ / "corpus").iterdir() if p.is_file())


@pytest.mark.parametrize("path", CRASHES, ids=[p.name for p in CRASHES])
def test_kept_crash_is_handled(path):
    HARNESS.check_one(path.read_bytes())


@pytest.mark.parametrize("path", SEEDS, ids=[p.name for p in SEEDS])
def test_seed_inputs_load(path):
    """The seeds are valid files of their kind (so the fuzzer starts from deep coverage)."""
    from uuvkit.errors import UuvkitError

    data = path.read_bytes()
    assert HARNESS.target_of(data)[0] in path.name
    try:
        HARNESS._load(HARNESS.target_of(data)[0], _write(data))
    except UuvkitError as exc:  # pragma: no cover - the message is the failure report
        pytest.fail(f"seed {path.name} is refused: {exc}")


def _write(data: bytes) -> Path:
    _, suffix = HARNESS.target_of(data)
    path = HARNESS._FOLDER / f"seed{suffix}"
    path.write_bytes(data[1:])
    return path


def test_the_oracle_catches_what_it_must(monkeypatch):
    """Any exception but a UuvkitError, and a message that does not name the file first, fail
    check_one (a multi-line message cannot be made: UuvkitError escapes control characters)."""
    from uuvkit.errors import SceneError

    def crash(target, path):
        raise KeyError("x")

    def unnamed(target, path):
        raise SceneError("no file named", field="name")

    def named(target, path):
        raise SceneError("bad\nname", source=str(path), field="name")

    monkeypatch.setattr(HARNESS, "_load", crash)
    with pytest.raises(KeyError):
        HARNESS.check_one(b"sname = 1")
    monkeypatch.setattr(HARNESS, "_load", unnamed)
    with pytest.raises(AssertionError, match="does not name the file"):
        HARNESS.check_one(b"sname = 1")
    monkeypatch.setattr(HARNESS, "_load", named)
    HARNESS.check_one(b"sname = 1")


@pytest.mark.slow
def test_short_coverage_guided_fuzz_run(tmp_path):
    """fuzz/run.sh over every reader for 60 s (FUZZ_SECONDS to change it), the address space
    capped (an allocation bomb is a finding) and 10 s per input (a hang is one), finds
    nothing."""
    seconds = os.environ.get("FUZZ_SECONDS", "60")
    shutil.copytree(FUZZ, tmp_path / "fuzz", ignore=shutil.ignore_patterns("crashes"))
    (tmp_path / "fuzz" / "crashes").mkdir()
    env = {**os.environ, "PYTHON": sys.executable}
    run = subprocess.run(["sh", str(tmp_path / "fuzz" / "run.sh"), seconds], env=env,
                         capture_output=True, text=True, timeout=int(seconds) + 120)
    crashes = tmp_path / "fuzz" / "crashes"
    found = sorted(p.name for p in crashes.iterdir())
    # no tolerance: a timeout (a hang) is a finding like a crash or running out of memory
    assert found == [], (found, run.stderr[-3000:])
    assert run.returncode == 0, run.stderr[-3000:]
    assert "Done" in run.stderr and "stat::number_of_executed_units" in run.stderr
