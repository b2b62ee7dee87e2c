"""Run identities, seeds, checksummed records and tables."""

from __future__ import annotations

import csv
import hashlib
import io
import json

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from uuvkit.errors import ParameterError
from uuvkit.experiments.records import (
    RunSpec,
    derive_seed,
    is_sealed,
    make_specs,
    records_table,
    seal,
    table_csv,
)

json_scalars = st.one_of(
    st.integers(-10**6, 10**6), st.floats(allow_nan=False, allow_infinity=False),
    st.text(max_size=8), st.booleans(), st.none(),
)
params_strategy = st.dictionaries(
    st.text(min_size=1, max_size=6),
    st.recursive(json_scalars, lambda inner: st.lists(inner, max_size=3)
                 | st.dictionaries(st.text(max_size=4), inner, max_size=3), max_leaves=6),
    max_size=5,
)


def test_key_is_sha256_of_canonical_json_by_hand() -> None:
    spec = RunSpec("table6", {"scene": "env2", "algorithm": "ica", "iterations": 1000}, 7)
    text = ('{"experiment":"table6","index":7,'
            '"params":{"algorithm":"ica","iterations":1000,"scene":"env2"}}')
    assert spec.key == hashlib.sha256(text.encode()).hexdigest()[:32]


@given(params_strategy, st.integers(0, 50), st.randoms())
@settings(max_examples=60, deadline=None)
def test_key_ignores_dict_order_and_container_type(params: dict, index: int, rnd) -> None:
    items = list(params.items())
    rnd.shuffle(items)
    shuffled = dict(items)
    as_tuples = {k: tuple(v) if isinstance(v, list) else v for k, v in shuffled.items()}
    assert RunSpec("e", params, index).key == RunSpec("e", as_tuples, index).key


def test_key_separates_experiment_params_and_index() -> None:
    base = RunSpec("a", {"x": 1}, 0)
    others = [RunSpec("b", {"x": 1}, 0), RunSpec("a", {"x": 2}, 0), RunSpec("a", {"x": 1}, 1),
              RunSpec("a", {"x": 1.5}, 0), RunSpec("a", {"x": "1"}, 0)]
    assert len({base.key, *(o.key for o in others)}) == 6


def test_numpy_values_become_plain_json_and_caller_dict_untouched() -> None:
    params = {"w": np.float64(0.5), "v": np.arange(3), "t": (1, 2)}
    spec = RunSpec("e", params, 0)
    assert spec.params == {"w": 0.5, "v": [0, 1, 2], "t": [1, 2]}
    assert isinstance(params["t"], tuple) and isinstance(params["v"], np.ndarray)
    assert spec.key == RunSpec("e", {"w": 0.5, "v": [0, 1, 2], "t": [1, 2]}, 0).key


@pytest.mark.parametrize(
    ("kwargs", "field"),
    [({"experiment": "", "params": {}, "index": 0}, "experiment"),
     ({"experiment": "e", "params": {"x": float("nan")}, "index": 0}, "params"),
     ({"experiment": "e", "params": {"x": object()}, "index": 0}, "params"),
     ({"experiment": "e", "params": {1: 2}, "index": 0}, "params"),
     ({"experiment": "e", "params": [1], "index": 0}, "params"),
     ({"experiment": "e", "params": {}, "index": -1}, "index"),
     ({"experiment": "e", "params": {}, "index": True}, "index")],
)
def test_bad_specs_are_refused_naming_the_field(kwargs: dict, field: str) -> None:
    with pytest.raises(ParameterError) as info:
        RunSpec(**kwargs)
    assert info.value.field == field


def test_seed_is_seedsequence_of_master_and_key_words() -> None:
    key = RunSpec("e", {"x": 1}, 3).key
    words = [int(key[i:i + 8], 16) for i in (0, 8, 16, 24)]
    state = np.random.SeedSequence(42, spawn_key=words).generate_state(1, dtype=np.uint64)[0]
    assert derive_seed(42, key) == int(state) // 2
    assert 0 <= derive_seed(42, key) < 2**63


def test_seeds_differ_between_runs_and_master_seeds() -> None:
    specs = make_specs("e", [{"x": i} for i in range(20)], repeats=5)
    seeds = [s.seed(0) for s in specs]
    assert len(set(seeds)) == 100
    assert all(s.seed(1) != s.seed(0) for s in specs)


def test_make_specs_order_and_indices() -> None:
    specs = make_specs("e", [{"a": 1}, {"a": 2}], repeats=3)
    assert [(s.params["a"], s.index) for s in specs] == [(1, 0), (1, 1), (1, 2),
                                                         (2, 0), (2, 1), (2, 2)]
    with pytest.raises(ParameterError):
        make_specs("e", [{"a": 1}], repeats=0)


@given(params_strategy, st.data())
@settings(max_examples=60, deadline=None)
def test_any_change_to_a_sealed_record_breaks_its_checksum(params: dict, data) -> None:
    record = seal({"experiment": "e", "params": params, "result": {"cost": 1.25}, "seed": 9})
    assert is_sealed(record)
    text = json.dumps(record)
    assert is_sealed(json.loads(text))  # the written text reads back sealed
    position = data.draw(st.integers(0, len(text) - 1))
    replacement = data.draw(st.characters(codec="ascii"))
    damaged = text[:position] + replacement + text[position + 1:]
    try:
        reread = json.loads(damaged)
    except json.JSONDecodeError:
        return  # unreadable: the loader treats it as damaged too
    assert is_sealed(reread) == (reread == record)


def test_seal_turns_nan_results_into_null() -> None:
    record = seal({"result": {"cost": float("nan"), "v": np.array([1.0, np.inf])}})
    assert record["result"] == {"cost": None, "v": [1.0, None]}
    assert is_sealed(record)


def test_records_table_flattens_and_prefixes_clashes() -> None:
    records = [{"experiment": "e", "index": 0, "key": "k0", "seed": 5, "status": "ok",
                "error": None, "params": {"scene": "env1", "pid": {"kp": 2.0}},
                "result": {"scene": "other", "cost": 3.5, "history": [1, 2]},
                "wall_time_s": 0.1, "host": "h", "pid": 1, "finished": "t",
                "uuvkit_version": "0"}]
    row = records_table(records)[0]
    assert row["scene"] == "env1" and row["result.scene"] == "other"
    assert row["pid.kp"] == 2.0 and row["cost"] == 3.5 and "history" not in row
    assert row["wall_time_s"] == 0.1
    stable = records_table(records, volatile=False, lists=True)[0]
    assert "wall_time_s" not in stable and "host" not in stable
    assert stable["history"] == "[1,2]"


def test_table_csv_reads_back_exact_floats_and_blank_missing() -> None:
    rows = [{"a": 0.1 + 0.2, "b": "x"}, {"a": 1e-300, "c": None}]
    back = list(csv.DictReader(io.StringIO(table_csv(rows))))
    assert [float(r["a"]) for r in back] == [0.1 + 0.2, 1e-300]
    assert list(back[0]) == ["a", "b", "c"]
    assert back[1]["b"] == "" and back[1]["c"] == ""
