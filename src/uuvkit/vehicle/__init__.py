"""6-DOF vehicle models: parameters, dynamics, thrust allocation and an RK4 integrator.

Presets: ``mUUV-WJ-1`` (the paper's, section 2), ``BlueROV2-Heavy`` (von Benzon et al. 2022,
Table A1) and ``BlueROV2`` (Wu 2018 via the OsloMet-OceanLab model); docs/vehicles/.

>>> from uuvkit import vehicle
>>> model = vehicle.preset("mUUV-WJ-1")
>>> model.derivative(state, thrusts)          # state (12,), thrusts (6,) N -> (12,)

Submodules: :mod:`~uuvkit.vehicle.params` (VehicleParams, TOML), :mod:`~uuvkit.vehicle.model`
(VehicleModel), :mod:`~uuvkit.vehicle.allocation` (eq. 37-38), :mod:`~uuvkit.vehicle.paper`
(eq. 30), :mod:`~uuvkit.vehicle.integrate` (RK4) and :mod:`~uuvkit.vehicle.kernels` (numba).
Importing this package does not import numba: the kernels load on first use.
"""

from __future__ import annotations

import os
from functools import cache
from importlib import resources

from uuvkit.errors import ParameterError
from uuvkit.vehicle.allocation import Allocation
from uuvkit.vehicle.current import CurrentModel
from uuvkit.vehicle.integrate import (
    DEFAULT_DT,
    Envelope,
    OpenLoopResult,
    rk4_step,
    simulate_open_loop,
)
from uuvkit.vehicle.interface import Vehicle
from uuvkit.vehicle.model import PackedModel, VehicleModel
from uuvkit.vehicle.params import Thruster, VehicleParams, load_vehicle, save_vehicle
from uuvkit.vehicle.uncertainty import ParameterFactors, perturbed_params

#: The package's default vehicle (the paper's).
DEFAULT_VEHICLE = "mUUV-WJ-1"


@cache
def _preset_files() -> dict[str, str]:
    """Preset name -> TOML file: every ``uuvkit/data/*.toml`` is a vehicle preset named by its
    stem (the default first, then by name), so a new preset is one file and no list."""
    names = sorted(entry.name for entry in resources.files("uuvkit").joinpath("data").iterdir()
                   if entry.name.endswith(".toml"))
    files = {name.removesuffix(".toml"): name for name in names}
    return {DEFAULT_VEHICLE: files.pop(DEFAULT_VEHICLE),
            **files}


def presets() -> dict[str, VehicleModel]:
    """The shipped vehicle presets by name (as :func:`uuvkit.scene.presets` gives scenes)."""
    return {name: preset(name) for name in _preset_files()}


def preset_names() -> tuple[str, ...]:
    """Names of the shipped vehicle presets."""
    return tuple(_preset_files())


def recorded_preset(name: str | None) -> str:
    """The vehicle a plan or mission records (its vehicle's ``name``) when that is a preset,
    else :data:`DEFAULT_VEHICLE`: a name that is no preset (a vehicle file's) is not guessed
    at. What ``track`` and ``fly`` fly without a vehicle given."""
    return name if name is not None and name in preset_names() else DEFAULT_VEHICLE


@cache
def preset_params(name: str = DEFAULT_VEHICLE) -> VehicleParams:
    """The parameters of a shipped preset (read from ``uuvkit/data/<name>.toml``)."""
    files = _preset_files()
    if name not in files:
        raise ParameterError(
            f"unknown vehicle preset {name!r}; known: {', '.join(files)}", field="name"
        )
    resource = resources.files("uuvkit").joinpath("data", files[name])
    with resources.as_file(resource) as path:
        return load_vehicle(path)


def preset(name: str = DEFAULT_VEHICLE) -> VehicleModel:
    """The model of a shipped preset vehicle (Tables 2 and 3 of the paper for mUUV-WJ-1)."""
    return _preset_model(name)


@cache
def _preset_model(name: str) -> VehicleModel:
    return VehicleModel(preset_params(name))


def resolve_vehicle(ref: str | VehicleModel | None) -> VehicleModel:
    """A preset name, a vehicle TOML file or a model -> VehicleModel (None: mUUV-WJ-1).

    Raises
    ------
    ParameterError
        For a name that is no preset and no ``.toml`` file (field ``vehicle``).
    """
    if ref is None:
        return preset()
    if isinstance(ref, VehicleModel):
        return ref
    if isinstance(ref, str) and ref in _preset_files():
        return preset(ref)
    if isinstance(ref, str | os.PathLike) and str(ref).endswith(".toml"):
        return VehicleModel(load_vehicle(ref))
    raise ParameterError(f"unknown vehicle {ref!r}: not a preset ({', '.join(preset_names())}) "
                         "and not a .toml file", field="vehicle")


__all__ = [
    "DEFAULT_DT",
    "DEFAULT_VEHICLE",
    "Allocation",
    "CurrentModel",
    "Envelope",
    "OpenLoopResult",
    "PackedModel",
    "ParameterFactors",
    "Thruster",
    "Vehicle",
    "VehicleModel",
    "VehicleParams",
    "load_vehicle",
    "perturbed_params",
    "preset",
    "preset_names",
    "preset_params",
    "presets",
    "recorded_preset",
    "resolve_vehicle",
    "rk4_step",
    "save_vehicle",
    "simulate_open_loop",
]
