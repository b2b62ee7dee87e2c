"""Nelder-Mead tuning lowers J, keeps its budget, and its files round-trip."""

from __future__ import annotations

import numpy as np
import pytest

from uuvkit.errors import InvalidInputError
from uuvkit.guidance import TuningReferenceSpec
from uuvkit.io import atomic_write_json
from uuvkit.simulation.tuning import TuningSetup, load_params, params_document, tune


@pytest.mark.parametrize("family", ["pid", "t1", "it2"])
def test_tuning_lowers_J_within_its_budget(family, tmp_path):
    setup = TuningSetup(reference=TuningReferenceSpec(duration=4.0), evaluations=40)
    result = tune(family, setup=setup)
    assert result.nfev == 40 == result.history.size
    assert result.J < result.initial_J
    assert result.J == pytest.approx(result.history.min())
    assert result.initial_J == result.history[0]
    # the best parameters really have the best J, and survive a params.json round trip
    path = atomic_write_json(tmp_path / "params.json", params_document(result, setup))
    again = tune(family, setup=TuningSetup(reference=setup.reference, evaluations=1),
                 start=load_params(path, family))
    assert again.initial_J == pytest.approx(result.J, rel=1e-12)


def test_params_files_of_another_kind_are_refused(tmp_path):
    path = tmp_path / "p.json"
    atomic_write_json(path, {"format": "uuvkit.path"})
    with pytest.raises(InvalidInputError, match="format"):
        load_params(path)
    atomic_write_json(path, {"format": "uuvkit.controller-params", "controller": "pid",
                             "params": {"surge": {"kp": -1.0}}})
    with pytest.raises(InvalidInputError, match="params"):
        load_params(path, "pid")
    with pytest.raises(InvalidInputError, match="not 't1'"):
        load_params(path, "t1")
    assert np.isfinite(TuningSetup().initial_step)
