"""uuvkit.io: input files are data only and bounded; the output-folder guard."""

from __future__ import annotations

import json
import os
import threading
import time

import pytest

from uuvkit import io
from uuvkit.errors import InvalidInputError, ResultsConflictError
from uuvkit.experiments import run_experiment


def refused(fn, *args, match: str):
    with pytest.raises(InvalidInputError, match=match) as info:
        fn(*args)
    assert "\n" not in str(info.value)
    return info.value


# ------------------------------------------------------------------ reading


def test_only_regular_files_are_read(tmp_path):
    fifo = tmp_path / "pipe.toml"
    os.mkfifo(fifo)
    started = time.perf_counter()
    error = refused(io.read_toml, fifo, match="not a regular file")
    assert error.source == str(fifo)
    assert time.perf_counter() - started < 5.0  # refused, not blocked waiting for a writer
    refused(io.read_json, "/dev/zero", match="not a regular file")  # never ends: never read
    refused(io.read_toml, tmp_path, match="is a folder")
    refused(io.read_toml, tmp_path / "none.toml", match="file not found")


def test_size_limits_are_checked_before_parsing(tmp_path):
    big = tmp_path / "big.toml"
    big.write_bytes(b"#" * (io.MAX_TOML_BYTES + 1))
    started = time.perf_counter()
    refused(io.read_toml, big, match=f"{io.MAX_TOML_BYTES + 1} bytes")
    assert time.perf_counter() - started < 5.0  # refused by size, not parsed
    ok = tmp_path / "ok.toml"
    ok.write_bytes(b"a = 1\n" + b"#" * (io.MAX_TOML_BYTES - 7) + b"\n")
    assert ok.stat().st_size == io.MAX_TOML_BYTES and io.read_toml(ok) == {"a": 1}
    huge = tmp_path / "huge.json"
    with open(huge, "wb") as fh:  # a sparse file: 1 GB on paper, nothing on disk
        fh.truncate(1 << 30)
    refused(io.read_json, huge, match="1073741824 bytes")


def test_max_bytes_holds_while_reading(tmp_path, monkeypatch):
    """A file that grows between the size check and the read is cut off, not read whole."""
    path = tmp_path / "grow.json"
    path.write_bytes(b"[" + b" " * 98 + b"]")
    real_stat = type(path).stat

    class Small:  # what stat said before the file grew to 100 bytes
        def __init__(self, result):
            self.st_mode, self.st_size = result.st_mode, 2

    monkeypatch.setattr(type(path), "stat", lambda self, **kw: Small(real_stat(self, **kw)))
    with pytest.raises(InvalidInputError, match="grew"):
        io.read_bytes(path, max_bytes=50)
    assert len(io.read_bytes(path, max_bytes=100)) == 100


def test_text_must_be_utf8_without_nul(tmp_path):
    path = tmp_path / "x.toml"
    path.write_bytes("a = 'é'".encode("latin-1"))
    assert "byte 5" in str(refused(io.read_toml, path, match="not UTF-8"))
    path.write_bytes("a = 1".encode("utf-16"))
    refused(io.read_toml, path, match="UTF-16")
    path.write_bytes(b"a = 1\x00")
    refused(io.read_toml, path, match="NUL")
    path.write_bytes(b"\xef\xbb\xbfa = 1\n")  # the UTF-8 byte-order mark of Windows editors
    assert io.read_toml(path) == {"a": 1}


@pytest.mark.parametrize("depth", [io.MAX_NESTING + 1, 5000, 200_000])
def test_deep_nesting_is_refused_not_a_recursion_error(tmp_path, depth):
    toml_file, json_file = tmp_path / "d.toml", tmp_path / "d.json"
    toml_file.write_text("a = " + "[" * depth + "]" * depth)
    json_file.write_text("[" * depth + "]" * depth)
    refused(io.read_toml, toml_file, match="nested more than 64 levels")
    refused(io.read_json, json_file, match="nested more than 64 levels")


def test_nesting_at_the_limit_is_read(tmp_path):
    path = tmp_path / "d.json"
    path.write_text("[" * io.MAX_NESTING + "]" * io.MAX_NESTING)
    value = io.read_json(path)
    for _ in range(io.MAX_NESTING - 1):
        value = value[0]
    assert value == []


def test_numbers_are_bounded(tmp_path):
    toml_file, json_file = tmp_path / "n.toml", tmp_path / "n.json"
    toml_file.write_text("a = [1, 2, " + "9" * 5000 + "]")
    refused(io.read_toml, toml_file, match="malformed TOML")  # > 4300 digits
    toml_file.write_text("[t]\na = [1, " + str(2**63) + "]")
    error = refused(io.read_toml, toml_file, match="64-bit")
    assert error.field == "t.a[1]"
    toml_file.write_text("a = " + str(-(2**63)))
    assert io.read_toml(toml_file) == {"a": -(2**63)}
    for literal in ("NaN", "Infinity", "-Infinity", "1e999", "-2.5e400"):
        json_file.write_text(f'{{"x": [1.0, {literal}]}}')
        refused(io.read_json, json_file, match="malformed JSON")
    json_file.write_text('{"x": 1.7976931348623157e308}')
    assert io.read_json(json_file) == {"x": 1.7976931348623157e308}


def test_json_keys_and_strings(tmp_path):
    path = tmp_path / "s.json"
    path.write_text('{"a": 1, "b": {"c": 2, "c": 3}}')
    refused(io.read_json, path, match="duplicated key 'c'")
    path.write_text('{"a": ["ok", "\\udc00"]}')
    assert refused(io.read_json, path, match="surrogate").field == "a[1]"
    path.write_text('{"\\ud83d": 1}')
    refused(io.read_json, path, match="surrogate")
    path.write_text('{"emoji": "\\ud83d\\ude00"}')  # a proper pair is one character
    assert io.read_json(path) == {"emoji": "\U0001f600"}


def test_parsers_never_run_code(tmp_path, monkeypatch):
    """TOML/JSON are data: a file naming a module or a pickle opcode is read as text only."""
    import builtins

    imported = []
    real_import = builtins.__import__
    monkeypatch.setattr(builtins, "__import__", lambda name, *a, **k: (
        imported.append(name), real_import(name, *a, **k))[1])
    path = tmp_path / "x.json"
    path.write_text(json.dumps({"__class__": "os.system", "py/object": "subprocess.Popen",
                                "!!python/object": "os.system", "c": "cos\nsystem\n(S'ls'\ntR."}))
    assert io.read_json(path)["py/object"] == "subprocess.Popen"
    assert not {"subprocess", "pickle", "os.system"} & set(imported)


def test_a_grown_toml_scene_is_refused_fast(tmp_path):
    """Ten million obstacles cannot even be written in 2 MB: the size check refuses them at
    once (10 001 obstacles in a small file: test_cli_corpus's "too many obstacles")."""
    from uuvkit.scene import load_scene

    line = '{type = "sphere", center = [5.0, 4.0, -9.0], radius = 0.1}, '
    path = tmp_path / "many.toml"
    head = 'name = "m"\nstart = [0, 0, -1]\ngoal = [1, 1, -1]\n' \
           "bounds = { min = [-1, -1, -10], max = [10, 10, 0] }\nobstacles = ["
    with open(path, "w", encoding="utf-8") as fh:  # sparse: 600 MB on paper, 4 kB on disk
        fh.write(head + line * 10)
        fh.truncate(len(line) * 10_000_000)
    started = time.perf_counter()
    with pytest.raises(InvalidInputError, match="bytes"):
        load_scene(path)
    assert time.perf_counter() - started < 5.0  # refused by size, not parsed


# ------------------------------------------------------------------ the output-folder guard


def marker(folder):
    return json.loads((folder / io.OUTPUT_MARKER).read_text())


def test_prepare_output_dir_claims_a_new_or_empty_folder(tmp_path):
    out = tmp_path / "a" / "b"
    io.check_output_dir(out, "plan")
    assert not out.exists()  # checking writes nothing
    assert io.prepare_output_dir(out, "plan") == out
    assert marker(out) == {"format": "uuvkit.output", "version": 1, "kind": "plan"}
    (out / "path.json").write_text("{}")
    io.prepare_output_dir(out, "plan")  # rerunning the same command into its folder is fine
    empty = tmp_path / "empty"
    empty.mkdir()
    io.prepare_output_dir(empty, "track")
    assert marker(empty)["kind"] == "track"


def test_another_kind_or_other_files_are_refused_unless_forced(tmp_path):
    out = tmp_path / "out"
    io.prepare_output_dir(out, "plan")
    (out / "path.json").write_text("{}")
    with pytest.raises(ResultsConflictError, match="holds uuvkit plan results, not track") as e:
        io.prepare_output_dir(out, "track")
    assert e.value.source == str(out) and "--force" in str(e.value)
    assert marker(out)["kind"] == "plan"
    io.prepare_output_dir(out, "track", True)
    assert marker(out)["kind"] == "track" and (out / "path.json").exists()

    mine = tmp_path / "thesis"
    mine.mkdir()
    for name in ("chapter1.tex", "chapter2.tex", "figures", "notes.txt"):
        (mine / name).write_text("x") if "." in name else (mine / name).mkdir()
    with pytest.raises(ResultsConflictError, match=r"other files \(chapter1.tex, chapter2.tex, "
                                                   r"figures and 1 more\)"):
        io.check_output_dir(mine, "plan")
    assert not (mine / io.OUTPUT_MARKER).exists()

    experiment = tmp_path / "table6"
    run_experiment("sweep", _one_run, [{"a": 1}], out_dir=experiment, workers=1,
                   progress=False)
    with pytest.raises(ResultsConflictError,
                       match="holds uuvkit experiment results, not plan results"):
        io.prepare_output_dir(experiment, "plan")
    (experiment / io.OUTPUT_MARKER).unlink()  # a runner's folder without its marker: still
    with pytest.raises(ResultsConflictError, match=r"other files \(experiment.json, runs\)"):
        io.prepare_output_dir(experiment, "plan")


def _one_run(params, seed, index):
    return {"a": params["a"]}


def test_a_broken_marker_or_a_file_is_refused(tmp_path):
    out = tmp_path / "out"
    out.mkdir()
    (out / io.OUTPUT_MARKER).write_text("{not json")
    with pytest.raises(ResultsConflictError, match="unreadable"):
        io.check_output_dir(out, "plan")
    (out / io.OUTPUT_MARKER).write_text('{"format": "other", "kind": "plan"}')
    with pytest.raises(ResultsConflictError, match="not a uuvkit output marker"):
        io.check_output_dir(out, "plan")
    io.check_output_dir(out, "plan", force=True)
    file = tmp_path / "file"
    file.write_text("x")
    with pytest.raises(InvalidInputError, match="is a file"):
        io.check_output_dir(file, "plan", force=True)


def _dead_pid() -> int:
    """The id of a process that has exited (and been reaped)."""
    import subprocess
    import sys

    proc = subprocess.Popen([sys.executable, "-c", "pass"])
    proc.wait()
    return proc.pid


def test_prepare_output_dir_removes_temporaries_of_killed_writers_only(tmp_path):
    out = io.prepare_output_dir(tmp_path / "out", "plan")
    dead, alive = _dead_pid(), os.getppid()
    (out / f".path.json.{dead}.abc12345.uuvkit.tmp").write_text('{"half": ')
    (out / f".path.json.{alive}.abc12345.uuvkit.tmp").write_text('{"being written')
    (out / ".hidden-note").write_text("kept")
    (out / ".backup.tmp").write_text("the user's")
    io.prepare_output_dir(out, "plan", force=True)
    assert sorted(p.name for p in out.iterdir()) == sorted([
        ".hidden-note", ".backup.tmp", io.OUTPUT_MARKER,
        f".path.json.{alive}.abc12345.uuvkit.tmp"])  # the live writer's file is its own
    assert (out / ".backup.tmp").read_text() == "the user's"


def test_a_folder_of_a_users_tmp_files_is_not_empty(tmp_path):
    # issue 27: `echo x > u/.backup.tmp; uuvkit plan ... --out u` deleted it, exit 0
    out = tmp_path / "u"
    out.mkdir()
    (out / ".backup.tmp").write_text("x\n")
    with pytest.raises(ResultsConflictError, match=r"other files \(.backup.tmp\)"):
        io.prepare_output_dir(out, "plan")
    assert (out / ".backup.tmp").read_text() == "x\n"


def test_the_output_folder_is_checked_writable_before_any_work(tmp_path):
    file = tmp_path / "file"
    file.write_text("x")
    with pytest.raises(InvalidInputError, match="is below the file"):
        io.check_output_dir(file / "sub" / "out", "plan")
    with pytest.raises(InvalidInputError, match="cannot write into /proc"):
        io.check_output_dir("/proc/uuvkit-out", "plan")
    assert not list(tmp_path.glob(".probe*"))
    io.check_output_dir(tmp_path / "new" / "deeper", "plan")  # a folder that can be made
    assert sorted(p.name for p in tmp_path.iterdir()) == ["file"]


def test_the_experiment_runner_refuses_a_folder_of_another_command(tmp_path):
    from uuvkit.experiments.folder import check_manifest

    out = io.prepare_output_dir(tmp_path / "out", "plan")
    with pytest.raises(ResultsConflictError, match="plan results, not experiment"):
        check_manifest(out, {"experiment": "table6"}, force=False)
    assert check_manifest(out, {"experiment": "table6"}, force=True) is None


# ------------------------------------------------------------------ atomic writes


def test_an_interrupted_write_leaves_the_old_file_and_no_temporary(tmp_path, monkeypatch):
    target = tmp_path / "r.json"
    io.atomic_write_json(target, {"v": 1})

    def interrupted(src, dst):
        raise KeyboardInterrupt

    monkeypatch.setattr(os, "replace", interrupted)
    with pytest.raises(KeyboardInterrupt):
        io.atomic_write_json(target, {"v": 2})
    assert json.loads(target.read_text()) == {"v": 1}
    assert sorted(p.name for p in tmp_path.iterdir()) == ["r.json"]


def test_concurrent_readers_never_see_a_partial_file(tmp_path):
    """A reader polling the file while it is rewritten sees the old or the new content whole."""
    target = tmp_path / "big.json"
    payloads = [json.dumps({"n": n, "pad": "x" * 200_000}) + "\n" for n in range(2)]
    io.atomic_write_text(target, payloads[0], fsync=False)
    seen, stop = set(), threading.Event()

    def read():
        while not stop.is_set():
            seen.add(target.read_text())

    reader = threading.Thread(target=read)
    reader.start()
    for k in range(60):
        io.atomic_write_text(target, payloads[k % 2], fsync=False)
    stop.set()
    reader.join()
    assert seen <= set(payloads) and seen


def test_json_output_turns_non_finite_numbers_into_null_and_keeps_every_other_value(tmp_path):
    import numpy as np

    # two paths through atomic_write_json: with a non-finite float somewhere, and without
    clean = {"a": np.arange(3.0), "b": np.float64(0.1), "c": np.int64(7), "s": "x", "t": (1, 2)}
    dirty = {**clean, "bad": [1.0, float("nan"), np.inf, -np.inf]}
    for obj, indent in ((clean, 2), (dirty, 2), (clean, None), (dirty, None)):
        path = io.atomic_write_json(tmp_path / "r.json", obj, indent=indent)
        text = path.read_text()
        back = json.loads(text)
        assert back["a"] == [0.0, 1.0, 2.0] and back["b"] == 0.1 and back["c"] == 7
        assert back["s"] == "x" and back["t"] == [1, 2]
        assert back.get("bad", [1.0, None, None, None]) == [1.0, None, None, None]
        assert ("\n  " in text) == (indent == 2) and text.endswith("\n")


def test_csv_text_writes_every_float_exactly():
    import csv
    import io as text_io

    import numpy as np

    table = np.random.default_rng(3).normal(size=(50, 4)) * 10.0 ** np.arange(-150, 150, 75)
    text = io.csv_text(("a", "b", "c", "d"), table.tolist())
    rows = list(csv.reader(text_io.StringIO(text)))
    assert rows[0] == ["a", "b", "c", "d"] and len(rows) == 51
    np.testing.assert_array_equal(np.array(rows[1:], dtype=float), table)
    assert text.endswith("\n") and not text.endswith("\n\n")
