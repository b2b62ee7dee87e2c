"""One way to name things (issue 26, section 4): every stage is reachable from the root, the
two seams are exported by their packages, one vehicle resolver, one scene resolver, and the
vehicle presets are the files of ``uuvkit/data/*.toml`` (no list of them anywhere else)."""

from __future__ import annotations

import ast
from pathlib import Path

import pytest
from click.testing import CliRunner

import uuvkit
from uuvkit import vehicle
from uuvkit.errors import ParameterError

SRC = Path(uuvkit.__file__).resolve().parent


def _stages() -> list[str]:
    return sorted(p.name for p in SRC.iterdir() if (p / "__init__.py").is_file())


@pytest.mark.parametrize("stage", _stages())
def test_every_stage_package_is_an_attribute_of_the_root(stage: str) -> None:
    assert getattr(uuvkit, stage).__name__ == f"uuvkit.{stage}"
    assert stage in dir(uuvkit)


def test_export_is_reachable_from_the_root_without_an_attribute_error() -> None:
    assert uuvkit.export.certified_waypoints.__module__ == "uuvkit.export.waypoints"


def test_the_two_seams_are_exported_by_their_packages() -> None:
    from uuvkit.scene import DistanceField, preset
    from uuvkit.scene.field import DistanceField as Defined
    from uuvkit.vehicle import Vehicle
    from uuvkit.vehicle.interface import Vehicle as Declared

    assert DistanceField is Defined and Vehicle is Declared
    assert "DistanceField" in uuvkit.scene.__all__ and "Vehicle" in vehicle.__all__
    assert isinstance(preset("env3").field(), DistanceField)
    assert isinstance(vehicle.preset("BlueROV2"), Vehicle)
    assert not isinstance(object(), Vehicle)


def test_the_cli_resolves_a_vehicle_through_the_package_resolver(monkeypatch) -> None:
    from uuvkit.cli.options import load_vehicle_model

    seen = []
    monkeypatch.setattr(vehicle, "resolve_vehicle", lambda ref: seen.append(ref) or "model")
    assert load_vehicle_model("whatever.toml") == "model" and seen == ["whatever.toml"]
    monkeypatch.undo()
    assert load_vehicle_model("BlueROV2") is vehicle.resolve_vehicle("BlueROV2")
    with pytest.raises(ParameterError) as api:
        vehicle.resolve_vehicle("Nautilus")
    with pytest.raises(ParameterError) as cli:
        load_vehicle_model("Nautilus")
    assert (api.value.field, cli.value.field) == ("vehicle", "--vehicle")
    assert cli.value.problem == api.value.problem  # the same words, the option's name


def _defined(name: str) -> list[str]:
    found = []
    for path in sorted(SRC.rglob("*.py")):
        for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
            if isinstance(node, ast.FunctionDef) and node.name == name:
                found.append(str(path.relative_to(SRC)))
    return found


def test_there_is_one_resolve_scene_and_one_resolve_vehicle() -> None:
    assert _defined("resolve_scene") == ["scene/presets.py"]
    assert _defined("resolve_vehicle") == ["vehicle/__init__.py"]


def test_the_vehicle_presets_are_the_toml_files_of_the_data_folder() -> None:
    stems = sorted(p.stem for p in (SRC / "data").glob("*.toml"))
    assert sorted(vehicle.preset_names()) == stems and len(stems) >= 3
    assert vehicle.preset_names()[0] == vehicle.DEFAULT_VEHICLE == "mUUV-WJ-1"
    for name in stems:
        assert vehicle.preset(name).params.name  # each file reads as a vehicle
    # no source file lists them as names (the CLI's help asks the package when it is shown)
    listed = [str(path.relative_to(SRC)) for path in SRC.rglob("*.py")
              if set(stems) <= _string_constants(path)]
    assert listed == []


def _string_constants(path: Path) -> set[str]:
    return {node.value for node in ast.walk(ast.parse(path.read_text(encoding="utf-8")))
            if isinstance(node, ast.Constant) and isinstance(node.value, str)}


def test_the_vehicle_option_help_lists_every_preset() -> None:
    from uuvkit.cli.main import cli

    result = CliRunner().invoke(cli, ["vehicle", "show", "--help"])
    assert result.exit_code == 0
    text = " ".join(result.output.split())
    assert f"Vehicle preset ({', '.join(vehicle.preset_names())}) or TOML file." in text


def test_numpy_style_docstrings_of_public_functions_say_what_they_return() -> None:
    """Every function a stage exports (its ``__all__``) whose docstring has a Parameters
    section and which returns something has a Returns section; the top-level entry points all
    have both."""
    import importlib
    import inspect

    entry_points = ("plan", "track", "simulate", "tune", "survey", "fly")
    for name in entry_points:
        doc = inspect.getdoc(getattr(uuvkit, name)) or ""
        assert "\nParameters\n----------\n" in doc and "\nReturns\n-------\n" in doc, name
    missing = []
    for stage in _stages():
        package = importlib.import_module(f"uuvkit.{stage}")
        for name in getattr(package, "__all__", ()):
            function = getattr(package, name)
            if not inspect.isfunction(function):
                continue
            doc = inspect.getdoc(function) or ""
            returns = inspect.signature(function).return_annotation
            if "\nParameters\n" in doc and returns not in (None, "None") \
                    and "\nReturns\n-------\n" not in doc:
                missing.append(f"{stage}.{name}")
    assert missing == []
