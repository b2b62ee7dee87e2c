"""Result files to views: ``path.json``, ``track.json`` and result folders (``uuvkit view``).

What is read (other fields are ignored; scalar fields are shown in a summary table):

- a **path result** (``uuvkit plan``'s ``path.json``): ``scene`` (a scene mapping or a preset
  name), ``samples`` (the dense path, ``[[x, y, z], ...]``), optional ``control_points``;
- a **track result** (``track.json``): ``scene``, ``path_samples`` (the planned path), and the
  travelled trajectory, either inline as ``trajectory`` (``[[x, y, z], ...]``) or in a
  ``trajectory.csv`` beside it with columns ``t, x, y, z, ...``; optional ``controller``;
- a **folder**: every ``*.json`` in it that is one of the above; results on the same scene
  share one view.

A ``format`` field (``uuvkit.path``, ``uuvkit.track``), where present, says which it is;
otherwise the fields do.

Every problem is an :class:`uuvkit.errors.InvalidInputError` naming the file and the field.
"""

from __future__ import annotations

import os
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import numpy as np

from uuvkit.arrays import FloatArray
from uuvkit.errors import InvalidInputError, UuvkitError
from uuvkit.report import fields
from uuvkit.report.result_view import ResultView
from uuvkit.report.tables import Cell, read_csv
from uuvkit.scene import scene_to_mapping

#: Name of the trajectory file looked for beside a track result without an inline trajectory.
TRAJECTORY_CSV = "trajectory.csv"


def scene_mapping(value: Any) -> dict[str, Any]:
    """A scene *mapping* (what a result file holds) from a mapping, or from a preset name
    (``uuvkit.scene.preset``); :func:`uuvkit.scene.resolve_scene` is the one resolver of a
    name or file to a :class:`~uuvkit.scene.Scene`."""
    if isinstance(value, str):
        from uuvkit.scene import preset

        try:
            return dict(scene_to_mapping(preset(value)))
        except UuvkitError as exc:
            # preset() names the field "scene" already
            raise (exc if exc.field == "scene" else exc.with_prefix("scene")) from None
    if isinstance(value, Mapping):
        from uuvkit.report.view3d import read_scene

        try:
            read_scene(value)
        except UuvkitError as exc:
            raise exc.with_prefix("scene") from None
        return dict(value)
    raise InvalidInputError(
        f"must be a scene (an object) or a preset name, got {fields.describe(value)}",
        field="scene",
    )


#: ``format`` fields of the results a view reads (files without one are judged by content).
FORMATS = {"uuvkit.path": "path", "uuvkit.track": "track", "uuvkit.mission-check": "mission",
           "uuvkit.flight": "fly"}


def _kind(data: Any) -> str | None:
    """``"path"``, ``"track"`` or ``None`` (not a result a view reads)."""
    if not isinstance(data, Mapping):
        return None
    if isinstance(data.get("format"), str):
        return FORMATS.get(data["format"])
    if "samples" in data:
        return "path"
    if "path_samples" in data or "trajectory" in data:
        return "track"
    if "legs" in data and "waypoints" in data:
        return "mission"
    return None


#: Records of a result whose scalar fields the details table lists too (``record.field``).
NESTED_RECORDS = ("certification", "travel", "vehicle", "robust", "survey", "smoothness",
                  "coverage")


def _summary(data: Mapping[str, Any], prefix: str) -> list[tuple[str, Cell]]:
    out: list[tuple[str, Cell]] = []
    for k, v in data.items():
        if isinstance(v, str | int | float | bool) and k != "scene":
            out.append((f"{prefix}{k}", v))
        elif k in NESTED_RECORDS and isinstance(v, Mapping):
            out += _summary(v, f"{prefix}{k}.")
    return out


def read_trajectory_csv(path: Path) -> FloatArray:
    """Positions (n, 3), m, from the ``x, y, z`` columns of a trajectory CSV."""
    header, records = read_csv(path)
    missing = [c for c in ("x", "y", "z") if c not in header]
    if missing:
        raise InvalidInputError(
            f"needs columns x, y, z; header is {','.join(header)}", source=str(path),
            field=f"column {missing[0]}",
        )
    if len(records) < 2:
        raise InvalidInputError(f"needs at least 2 rows, got {len(records)}", source=str(path))
    columns = [header.index(c) for c in ("x", "y", "z")]
    out = np.empty((len(records), 3))
    for i, record in enumerate(records):
        for k, col in enumerate(columns):
            try:
                out[i, k] = float(record[col])
            except ValueError:
                out[i, k] = np.nan
            if not np.isfinite(out[i, k]):
                raise InvalidInputError(
                    f"must be a finite number, got {record[col]!r}", source=str(path),
                    field=f"row {i + 1} column {header[col]}",
                )
    return out


def read_result(path: str | os.PathLike[str]) -> ResultView:
    """One ``path.json`` or ``track.json`` as a view."""
    from uuvkit.io import MAX_RESULT_BYTES, read_json

    p = Path(path)
    data = read_json(p, max_bytes=MAX_RESULT_BYTES)
    kind = _kind(data)
    try:
        if kind is None:
            if not isinstance(data, Mapping):
                raise InvalidInputError(
                    f"must be a JSON object, got {fields.describe(data)}", field=None
                )
            if isinstance(data.get("format"), str):
                raise InvalidInputError(
                    f"{data['format']!r} is not a result uuvkit view draws (formats: "
                    f"{', '.join(FORMATS)})",
                    field="format",
                )
            raise InvalidInputError(
                "missing (not a path.json or track.json: it needs 'samples', or "
                "'path_samples' / 'trajectory')",
                field="samples",
            )
        scene = scene_mapping(fields.require(data, "scene", "scene", InvalidInputError))
        view = ResultView(scene=scene, summary=_summary(data, ""), sources=[str(p)], kind=kind,
                          data=dict(data))
        if kind == "path":
            fields.require(data, "samples", "samples", InvalidInputError)
            from uuvkit.report.pages.plan import path_label

            label = path_label(data, p.stem)
            view.paths[label] = fields.points(data["samples"], "samples", InvalidInputError, 2)
            if data.get("control_points") is not None:
                view.points[f"{label} control points"] = fields.points(
                    data["control_points"], "control_points", InvalidInputError, 1
                )
        elif kind == "fly":
            view.paths["mission"] = fields.points(fields.require(
                data, "waypoints", "waypoints", InvalidInputError), "waypoints",
                InvalidInputError, 2)
            track = fields.require(data, "track", "track", InvalidInputError)
            view.trajectories["flown track"] = fields.points(fields.require(
                track, "position", "track.position", InvalidInputError), "track.position",
                InvalidInputError, 2)
        elif kind == "mission":
            view.paths["mission"] = fields.points(fields.require(
                data, "waypoints", "waypoints", InvalidInputError), "waypoints",
                InvalidInputError, 2)
        else:
            _read_track(view, data, p)
    except UuvkitError as exc:
        raise exc.with_source(str(p)) from None
    return view


def _read_track(view: ResultView, data: Mapping[str, Any], p: Path) -> None:
    """Every controller of a track result: its trajectory and time series from ``track.json``
    (version 2), or from the trajectory CSVs beside it (version 1 holds the first run only)."""
    label = str(data.get("controller", p.stem))
    if data.get("path_samples") is not None:
        view.paths["planned path"] = fields.points(
            data["path_samples"], "path_samples", InvalidInputError, 2
        )
    if isinstance(data.get("trajectories"), Mapping) and data["trajectories"]:
        for name, xyz in data["trajectories"].items():
            view.trajectories[str(name)] = fields.points(xyz, f"trajectories.{name}",
                                                         InvalidInputError, 2)
    elif data.get("trajectory") is not None:
        view.trajectories[label] = fields.points(
            data["trajectory"], "trajectory", InvalidInputError, 2
        )
    else:
        csv_path = p.with_name(TRAJECTORY_CSV)
        if not csv_path.is_file():
            raise InvalidInputError(
                f"missing (neither inline nor in {TRAJECTORY_CSV} beside the file)",
                field="trajectory",
            )
        view.trajectories[label] = read_trajectory_csv(csv_path)
        view.sources.append(str(csv_path))
    if isinstance(data.get("series"), Mapping) and data["series"]:
        from uuvkit.simulation.result import TrackResult

        track = TrackResult.from_json(dict(data), source=str(p))
        view.series, view.thrust_limits = track.series, track.thrust_limits
        return
    found = data.get("runs")
    runs: Mapping[str, Any] = found if isinstance(found, Mapping) else {label: {}}
    for k, name in enumerate(runs):  # version 1: the CSVs the track command wrote beside it
        csv_path = p.with_name(TRAJECTORY_CSV if k == 0 else f"trajectory_{name}.csv")
        if csv_path.is_file():
            if name not in view.trajectories:
                view.trajectories[str(name)] = read_trajectory_csv(csv_path)
            series = series_from_csv(csv_path)
            if series is not None:
                view.series[str(name)] = series
            view.sources.append(str(csv_path))


#: Columns of a trajectory CSV that time plots need (``uuvkit track`` writes them all).
SERIES_CSV_COLUMNS = ("t", "x", "y", "z", "roll", "pitch", "yaw", "x_d", "y_d", "z_d", "roll_d",
                      "pitch_d", "yaw_d", "J")


def series_from_csv(path: Path) -> dict[str, Any] | None:
    """A run's time series (as ``track.json``'s ``series``) from its trajectory CSV, None if
    it has positions only; no saturation is known without the thrust limits."""
    header, records = read_csv(path)
    if any(name not in header for name in SERIES_CSV_COLUMNS):
        return None
    col = {name: header.index(name) for name in SERIES_CSV_COLUMNS}
    try:
        table = np.asarray(records, dtype=float)
    except ValueError as exc:
        raise InvalidInputError(f"not a trajectory CSV ({exc})", source=str(path)) from None
    if table.ndim != 2 or not np.all(np.isfinite(table)):
        raise InvalidInputError("must hold finite numbers only", source=str(path))
    thrust = table[:, col["yaw_d"] + 1:col["J"]]
    error = table[:, [col["x"], col["y"], col["z"]]] - table[:, [col["x_d"], col["y_d"],
                                                                  col["z_d"]]]
    return {"t_s": table[:, col["t"]].tolist(),
            "position_error_m": np.linalg.norm(error, axis=1).tolist(),
            "attitude_rad": table[:, [col["roll"], col["pitch"], col["yaw"]]].tolist(),
            "attitude_d_rad": table[:, [col["roll_d"], col["pitch_d"], col["yaw_d"]]].tolist(),
            "thrust_N": thrust.tolist(), "saturated": [False] * len(table)}


def read_results(path: str | os.PathLike[str]) -> list[ResultView]:
    """Views of a result file, or of every result file in a folder (one view per scene)."""
    p = Path(path)
    if not p.exists():
        raise InvalidInputError("file or folder not found", source=str(p))
    if not p.is_dir():
        return [read_result(p)]
    from uuvkit.io import MAX_RESULT_BYTES, read_json

    views: list[ResultView] = []
    for candidate in sorted(p.glob("*.json")):
        if _kind(read_json(candidate, max_bytes=MAX_RESULT_BYTES)) is None:
            continue
        _merge(views, read_result(candidate), candidate.stem)
    if not views:
        raise InvalidInputError("no path.json or track.json result in this folder",
                                source=str(p))
    return views


def _merge(views: list[ResultView], new: ResultView, stem: str) -> None:
    """Add ``new`` to the view of the same scene (names clashing get the file's stem)."""
    for view in views:
        if view.scene == new.scene:
            for mine, theirs in ((view.paths, new.paths), (view.trajectories, new.trajectories),
                                 (view.points, new.points)):
                for name, value in theirs.items():
                    key = name
                    if key in mine:
                        if np.array_equal(mine[key], value):
                            continue  # the same planned path, referenced again by a track
                        key = f"{name} ({stem})"
                    mine[key] = value
            view.summary += [(f"{stem}.{k}", v) for k, v in new.summary]
            view.sources += new.sources
            return
    new.summary = [(f"{stem}.{k}", v) for k, v in new.summary]
    views.append(new)


def view_report(views: list[ResultView], title: str | None = None) -> Any:
    """A review :class:`~uuvkit.report.document.Report` of the views (one page kind per
    result: :func:`uuvkit.report.pages.build_review`)."""
    from uuvkit.report.pages import build_review

    try:
        return build_review(views, title)
    except UuvkitError as exc:  # a bad obstacle is found drawing it: name the file
        sources = [s for v in views for s in v.sources]
        if exc.source is None and sources:
            exc = exc.with_prefix("scene").with_source(sources[0])
        raise exc from None
