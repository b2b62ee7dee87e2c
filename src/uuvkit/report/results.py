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
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from uuvkit.arrays import FloatArray
from uuvkit.errors import InvalidInputError, UuvkitError
from uuvkit.report import fields
from uuvkit.report.tables import Cell, read_csv
from uuvkit.scene import scene_to_mapping

#: Name of the trajectory file looked for beside a track result without an inline trajectory.
TRAJECTORY_CSV = "trajectory.csv"


@dataclass
class ResultView:
    """What one view shows: a scene and the paths, trajectories and points drawn in it.

    Attributes
    ----------
    scene
        Scene mapping (file schema).
    paths, trajectories, points
        Polylines / point sets by name, each (n, 3), m.
    summary
        ``(field, value)`` pairs of the scalar fields of the results, for a table.
    sources
        The result files read.
    """

    scene: dict[str, Any]
    paths: dict[str, FloatArray] = field(default_factory=dict)
    trajectories: dict[str, FloatArray] = field(default_factory=dict)
    points: dict[str, FloatArray] = field(default_factory=dict)
    summary: list[tuple[str, Cell]] = field(default_factory=list)
    sources: list[str] = field(default_factory=list)

    @property
    def name(self) -> str:
        """The scene's name."""
        name = self.scene.get("name")
        return name if isinstance(name, str) and name else "scene"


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
FORMATS = {"uuvkit.path": "path", "uuvkit.track": "track"}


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
    return None


def _summary(data: Mapping[str, Any], prefix: str) -> list[tuple[str, Cell]]:
    return [
        (f"{prefix}{k}", v) for k, v in data.items()
        if isinstance(v, str | int | float | bool) and k != "scene"
    ]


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
        view = ResultView(scene=scene, summary=_summary(data, ""), sources=[str(p)])
        if kind == "path":
            fields.require(data, "samples", "samples", InvalidInputError)
            label = str(data.get("algorithm", p.stem))
            view.paths[label] = fields.points(data["samples"], "samples", InvalidInputError, 2)
            if data.get("control_points") is not None:
                view.points[f"{label} control points"] = fields.points(
                    data["control_points"], "control_points", InvalidInputError, 1
                )
        else:
            label = str(data.get("controller", p.stem))
            if data.get("path_samples") is not None:
                view.paths["planned path"] = fields.points(
                    data["path_samples"], "path_samples", InvalidInputError, 2
                )
            if data.get("trajectory") is not None:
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
    except UuvkitError as exc:
        raise exc.with_source(str(p)) from None
    return view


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
    """A :class:`~uuvkit.report.document.Report` with one 3-D view (and summary) per scene."""
    from uuvkit.report.document import Report
    from uuvkit.report.view3d import scene_figure

    names = ", ".join(v.name for v in views)
    report = Report(title or f"uuvkit view: {names}",
                    introduction="Read from " + ", ".join(s for v in views for s in v.sources))
    for view in views:
        try:
            figure = scene_figure(view.scene, view.paths, view.trajectories, view.points)
        except UuvkitError as exc:  # a bad obstacle is found drawing it: name the file
            if exc.source is None and view.sources:
                exc = exc.with_prefix("scene").with_source(view.sources[0])
            raise exc from None
        report.add_view(figure, view.name, caption=str(view.scene.get("description", "")))
    for view in views:
        if view.summary:
            report.add_table(
                f"Summary: {view.name}" if len(views) > 1 else "Summary",
                [{"field": k, "value": v} for k, v in view.summary],
            )
    return report
