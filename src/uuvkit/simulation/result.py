"""What tracking a planned path produces, as files: ``track.json`` and ``trajectory.csv``.

:class:`TrackResult` is one path tracked by one or more controllers (the first is the headline
run); :meth:`TrackResult.to_json` / :meth:`TrackResult.from_json` are the ``track.json``
format. :func:`trajectory_csv` writes one closed-loop run as CSV, with the column names of
:data:`TRAJECTORY_COLUMNS` (built from :data:`uuvkit.frames.STATE_NAMES` and
:data:`uuvkit.frames.THRUST_NAMES`).
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

import numpy as np

from uuvkit import validation
from uuvkit.arrays import FloatArray
from uuvkit.control.params import CHANNELS
from uuvkit.errors import InvalidInputError
from uuvkit.frames import STATE_NAMES, THRUST_NAMES
from uuvkit.io import csv_text

if TYPE_CHECKING:
    from uuvkit.simulation.closed_loop import ClosedLoopResult


TRACK_FORMAT = "uuvkit.track"
#: Version 2 adds every run's trajectory and time series (``trajectories``, ``series``) and
#: the thrust range (``thrust_limits_N``); version 1 files (the first run's trajectory only)
#: are still read.
TRACK_VERSION = 2
#: Most samples of each run's time series kept in track.json; the trajectory CSVs keep every
#: sample. Saturation is kept per block of samples, so a short saturation is not lost.
SERIES_SAMPLES = 1500
#: The time series of a run in track.json: name -> columns per sample (1: a scalar).
SERIES_COLUMNS = {"t_s": 1, "position_error_m": 1, "attitude_rad": 3, "attitude_d_rad": 3,
                  "thrust_N": 0, "saturated": 1}
#: Figures of a run that :meth:`TrackResult.from_json` checks, with their ranges: J, the
#: largest jet force (N), the fraction of samples saturated and the peak yaw rate asked (rad/s).
RUN_FIGURES: tuple[tuple[str, float, float], ...] = (
    ("J", 0.0, math.inf), ("J_first_second_share", 0.0, 1.0),
    ("max_abs_thrust_N", 0.0, math.inf), ("saturated_fraction", 0.0, 1.0),
    ("peak_yaw_rate_demand_rad_s", 0.0, math.inf))
#: Columns of a trajectory CSV: time (s), the state, the desired pose (``x_d`` ... ``yaw_d``),
#: the applied thrusts (N) and the running J of eq. 48.
TRAJECTORY_COLUMNS: tuple[str, ...] = (
    "t", *STATE_NAMES, *(f"{name}_d" for name in STATE_NAMES[:6]), *THRUST_NAMES, "J")


def run_series(result: ClosedLoopResult, max_samples: int = SERIES_SAMPLES) -> dict[str, Any]:
    """A run's time series for plots, at most ``max_samples`` samples (every k-th; ends kept):
    time (s), position error (m), attitude and desired attitude (roll, pitch, yaw; rad),
    thrust per thruster (N), and whether any thruster was at its limit in the block of
    samples each kept one stands for."""
    n = result.t.size
    step = max(1, -(-n // max_samples))
    keep = np.arange(0, n, step)
    saturated = np.maximum.reduceat(result.saturated().astype(np.int8), keep).astype(bool)
    return {
        "t_s": result.t[keep].tolist(),
        "position_error_m": result.position_error()[keep].tolist(),
        "attitude_rad": result.states[keep, 3:6].tolist(),
        "attitude_d_rad": result.reference.pose()[keep, 3:6].tolist(),
        "thrust_N": result.thrusts[keep].tolist(),
        "saturated": saturated.tolist(),
    }


def trajectory_csv(result: ClosedLoopResult) -> str:
    """One closed-loop run as CSV text (header :data:`TRAJECTORY_COLUMNS`, one row a sample;
    numbers written exactly, with ``repr``)."""
    table = np.column_stack([result.t, result.states, result.reference.pose(), result.thrusts,
                             result.cost])
    header = list(TRAJECTORY_COLUMNS)
    if table.shape[1] != len(header):  # a vehicle with another number of jets
        n = result.thrusts.shape[1]
        header = ["t", *STATE_NAMES, *(f"{s}_d" for s in STATE_NAMES[:6]),
                  *(f"F_{i}" for i in range(n)), "J"]
    return csv_text(header, table.tolist())


@dataclass(frozen=True, kw_only=True)
class TrackResult:
    """A planned path tracked in closed loop by one or more controllers (``track.json``).

    Attributes
    ----------
    scene
        The scene, as its mapping (TOML schema).
    knots
        (n + 2, 3) the points the tracked spline passes through, m.
    speed
        Cruise speed V_d along the path, m/s.
    runs
        Controller name -> its headline figures
        (:meth:`~uuvkit.simulation.ClosedLoopResult.summary`: J and its share from the first
        second, errors in m, forces in N, ``max_abs_thrust_N``, ``saturated_fraction`` (of the
        samples with a jet at its limit), ``peak_yaw_rate_demand_rad_s`` (of the guidance)),
        in run order; the first is the headline run.
    trajectory
        (N, 3) world positions of the first controller's run, m.
    path_samples
        (m, 3) dense samples of the planned path, m, if the plan had them (else None).
    vehicle
        Name of the vehicle that tracked it (``VehicleParams.name``); None when read from a
        track.json written before it was recorded.
    channels_off
        The controller channels that were off because the vehicle has no thrust authority in
        their direction (``("pitch",)`` for BlueROV2; :attr:`Authority.off_axes
        <uuvkit.vehicle.allocation.Authority.off_axes>`).
    trajectories
        Controller -> (N, 3) world positions of its run, m (every run; a version-1 file read
        back holds the first run's only).
    series
        Controller -> its time series (:func:`run_series`); empty when read from a version-1
        file.
    thrust_limits
        ``(lower, upper)`` of each thruster, N, as lists (None if unknown).
    """

    scene: dict[str, Any]
    knots: FloatArray
    speed: float
    runs: dict[str, dict[str, Any]]
    trajectory: FloatArray
    path_samples: FloatArray | None = field(default=None)
    vehicle: str | None = None
    channels_off: tuple[str, ...] = ()
    trajectories: dict[str, FloatArray] = field(default_factory=dict)
    series: dict[str, dict[str, Any]] = field(default_factory=dict)
    thrust_limits: tuple[list[float], list[float]] | None = None

    @classmethod
    def from_runs(cls, *, scene: Mapping[str, Any], knots: Any, speed: float,
                  results: Mapping[str, ClosedLoopResult],
                  path_samples: Any = None, vehicle: str | None = None,
                  channels_off: tuple[str, ...] = ()) -> TrackResult:
        """Collect closed-loop ``results`` (controller -> run; the first is the headline).

        ``vehicle`` names the vehicle they ran on (None: the default preset's name, the model
        :func:`~uuvkit.simulation.track_path` uses unless given another).
        """
        if not results:
            raise InvalidInputError("needs at least one run", field="results")
        if vehicle is None:
            from uuvkit.vehicle import preset_params

            vehicle = preset_params().name
        if not isinstance(vehicle, str) or not vehicle:
            raise InvalidInputError(f"must be a non-empty name, got {vehicle!r}",
                                    field="vehicle")
        first = next(iter(results.values()))
        limits = None
        if first.thrust_lower is not None and first.thrust_upper is not None:
            limits = ([float(v) for v in first.thrust_lower],
                      [float(v) for v in first.thrust_upper])
        return cls(
            trajectories={name: np.asarray(res.states[:, :3], dtype=float)
                          for name, res in results.items()},
            series={name: run_series(res) for name, res in results.items()},
            thrust_limits=limits,
            vehicle=vehicle, channels_off=_channels(channels_off, "channels_off"),
            scene=dict(scene), knots=np.asarray(knots, dtype=float), speed=float(speed),
            runs={name: {"controller": name, **res.summary()} for name, res in results.items()},
            trajectory=np.asarray(first.states[:, :3], dtype=float),
            path_samples=None if path_samples is None else np.asarray(path_samples,
                                                                      dtype=float),
        )

    @property
    def controller(self) -> str:
        """Name of the headline (first) run's controller."""
        return next(iter(self.runs))

    def to_json(self) -> dict[str, Any]:
        """The ``track.json`` document: the headline run's figures at the top, every run's
        under ``runs``."""
        limits = None if self.thrust_limits is None else [
            [_finite_or_none(v) for v in side] for side in self.thrust_limits]
        return {
            "format": TRACK_FORMAT, "version": TRACK_VERSION, "vehicle": self.vehicle,
            "channels_off": list(self.channels_off), "scene": self.scene,
            "path_samples": None if self.path_samples is None else self.path_samples.tolist(),
            "knots": self.knots.tolist(), "speed_m_s": self.speed,
            **self.runs[self.controller], "runs": self.runs,
            "trajectory": self.trajectory.tolist(),
            "trajectories": {name: xyz.tolist() for name, xyz in self.trajectories.items()},
            "series": self.series, "thrust_limits_N": limits,
            "thrust_names": list(THRUST_NAMES),
        }

    @classmethod
    def from_json(cls, data: Any, *, source: str | None = None) -> TrackResult:
        """Read a ``track.json`` document back (inverse of :meth:`to_json`).

        Raises
        ------
        InvalidInputError
            Naming ``source`` (if given) and the field: another format, or a missing or
            malformed ``scene``, ``knots``, ``speed_m_s``, ``runs`` or ``trajectory``, a
            ``vehicle`` that is not a name, or a run's figure out of its range
            (:data:`RUN_FIGURES`: a number, thrust >= 0, saturated fraction in [0, 1]).
        """

        def bad(problem: str, name: str) -> InvalidInputError:
            return InvalidInputError(problem, source=source, field=name)

        if not isinstance(data, dict) or data.get("format") != TRACK_FORMAT:
            raise bad(f"not a uuvkit track.json (format must be {TRACK_FORMAT!r})", "format")
        validation.format_version(data, TRACK_VERSION, source)
        for name in ("scene", "knots", "speed_m_s", "runs", "trajectory"):
            if name not in data:
                raise bad("missing", name)
        if not isinstance(data["scene"], dict):
            raise bad("must be a table (the scene's mapping)", "scene")
        runs = data["runs"]
        if not isinstance(runs, dict) or not runs or not all(
                isinstance(k, str) and isinstance(v, dict) for k, v in runs.items()):
            raise bad("must map each controller to its figures", "runs")
        for name, run in runs.items():
            for key, low, high in RUN_FIGURES:
                if key not in run:
                    continue  # written before it was recorded
                value = run[key]
                if isinstance(value, bool) or not isinstance(value, int | float) or not (
                        math.isfinite(value) and low <= value <= high):
                    raise bad(f"must be a finite number in [{low:g}, {high:g}], got {value!r}",
                              f"runs.{name}.{key}")
        vehicle = data.get("vehicle")
        if vehicle is not None and (not isinstance(vehicle, str) or not vehicle):
            raise bad(f"must be the vehicle's name, got {vehicle!r}", "vehicle")
        speed = data["speed_m_s"]
        if isinstance(speed, bool) or not isinstance(speed, int | float) or not (
                math.isfinite(speed) and speed > 0):
            raise bad(f"must be a number > 0, got {speed!r}", "speed_m_s")

        def points(name: str, minimum: int) -> FloatArray:
            try:
                array = np.asarray(data[name], dtype=float)
            except (TypeError, ValueError) as exc:
                raise bad(f"malformed: {exc}", name) from None
            if array.ndim != 2 or array.shape[1] != 3 or array.shape[0] < minimum or not np.all(
                    np.isfinite(array)):
                raise bad(f"must be a list of at least {minimum} finite [x, y, z]", name)
            return array

        try:
            channels_off = _channels(data.get("channels_off", ()), "channels_off")
        except InvalidInputError as error:
            raise error.with_source(source) if source else error from None
        trajectories = _read_trajectories(data.get("trajectories"), runs, bad)
        series = _read_series(data.get("series"), runs, bad)
        limits = _read_limits(data.get("thrust_limits_N"), bad)
        return cls(vehicle=vehicle, channels_off=channels_off, trajectories=trajectories,
                   series=series, thrust_limits=limits,
                   scene=dict(data["scene"]), knots=points("knots", 2), speed=float(speed),
                   runs={k: dict(v) for k, v in runs.items()},
                   trajectory=points("trajectory", 1),
                   path_samples=None if data.get("path_samples") is None
                   else points("path_samples", 1))


def _channels(value: Any, name: str) -> tuple[str, ...]:
    """``value`` as a tuple of distinct control channel names (surge ... yaw)."""
    if isinstance(value, str) or not isinstance(value, list | tuple) or not all(
            isinstance(v, str) and v in CHANNELS for v in value) or len(set(value)) != len(value):
        raise InvalidInputError(f"must be a list of distinct channels of {', '.join(CHANNELS)}, "
                                f"got {value!r}", field=name)
    return tuple(value)


def _finite_or_none(value: float) -> float | None:
    """JSON has no infinity: an unlimited thruster's bound is written as null."""
    return float(value) if math.isfinite(value) else None


def _read_trajectories(value: Any, runs: Mapping[str, Any], bad: Any) -> dict[str, FloatArray]:
    """``trajectories`` of a version-2 file (absent in version 1: empty)."""
    if value is None:
        return {}
    if not isinstance(value, dict):
        raise bad("must map each controller to its positions", "trajectories")
    out = {}
    for name, xyz in value.items():
        if name not in runs:
            raise bad(f"{name!r} is not one of the runs", f"trajectories.{name}")
        try:
            array = np.asarray(xyz, dtype=float)
        except (TypeError, ValueError):
            array = np.empty((0, 0))
        if array.ndim != 2 or array.shape[1] != 3 or not np.all(np.isfinite(array)):
            raise bad("must be a list of finite [x, y, z]", f"trajectories.{name}")
        out[name] = array
    return out


def _read_series(value: Any, runs: Mapping[str, Any], bad: Any) -> dict[str, dict[str, Any]]:
    """``series`` of a version-2 file: every column present, as long as ``t_s``, finite."""
    if value is None:
        return {}
    if not isinstance(value, dict):
        raise bad("must map each controller to its time series", "series")
    out: dict[str, dict[str, Any]] = {}
    for name, columns in value.items():
        if name not in runs or not isinstance(columns, dict):
            raise bad("must be the time series of one of the runs", f"series.{name}")
        length = None
        for key, width in SERIES_COLUMNS.items():
            where = f"series.{name}.{key}"
            if key not in columns:
                raise bad("missing", where)
            try:
                array = np.asarray(columns[key], dtype=float)
            except (TypeError, ValueError):
                raise bad("must be a list of numbers", where) from None
            length = array.shape[0] if length is None else length
            shape_ok = array.ndim == (1 if width == 1 else 2) and array.shape[0] == length \
                and (width in (0, 1) or array.shape[1] == width)
            if not shape_ok or not np.all(np.isfinite(array)):
                raise bad(f"must be {length} finite rows of {width or 'n'} value(s)", where)
        out[name] = dict(columns)
    return out


def _read_limits(value: Any, bad: Any) -> tuple[list[float], list[float]] | None:
    """``thrust_limits_N``: [lower, upper], null for an unlimited side."""
    if value is None:
        return None
    if not (isinstance(value, list) and len(value) == 2 and all(
            isinstance(side, list) for side in value) and len(value[0]) == len(value[1])):
        raise bad("must be [lower, upper], each a list per thruster", "thrust_limits_N")
    sides = []
    for sign, side in zip((-1.0, 1.0), value, strict=True):
        row = []
        for v in side:
            if v is None:
                row.append(sign * math.inf)
            elif isinstance(v, bool) or not isinstance(v, int | float) or not math.isfinite(v):
                raise bad(f"must be numbers or null, got {v!r}", "thrust_limits_N")
            else:
                row.append(float(v))
        sides.append(row)
    return sides[0], sides[1]
