"""`uuvkit scenes` and `uuvkit scene show|check`."""

from __future__ import annotations

import click

from uuvkit.scene import scene_to_toml


def _solid_lines(sc) -> list[str]:  # type: ignore[no-untyped-def]
    """The seabed's extent, depth range and resolution, each mesh's triangles and box, each
    layer's kind and label, and the current's extent, depth levels, time span and largest
    speed."""
    from uuvkit.scene.terrain.solid import terrain_summary

    lines = []
    if sc.origin is not None:
        lines.append(f"origin: {sc.origin.latitude} N, {sc.origin.longitude} E (WGS 84, ENU)")
    if sc.terrain is not None:
        lines.append(f"terrain: {sc.terrain.file}: " + terrain_summary(
            sc.terrain.data, sc.origin, sc.bounds_min, sc.bounds_max))
    for j, mesh in enumerate(sc.meshes):
        lines.append(f"mesh {j}: {mesh.file}: {mesh.summary()}")
    for j, layer in enumerate(sc.layers):  # a registered kind's solid (docs/DEVELOPING.md)
        lines.append(f"layers[{j}]: {layer.solid_kind}: {layer.label}")
    if sc.current is not None:
        where = f"{sc.current.file}: " if sc.current.file else ""
        lines.append(f"current: {where}{sc.current.summary()}")
    return lines


@click.command("scenes")
def scenes() -> None:
    """List the preset scenes (the paper's three environments) and the example scenes."""
    from uuvkit.scene import ALIASES, presets
    from uuvkit.scene.examples import EXAMPLES, example_path

    aliases: dict[str, list[str]] = {}
    for alias, name in ALIASES.items():
        aliases.setdefault(name, []).append(alias)
    for name, sc in presets().items():
        also = f" (alias {', '.join(aliases[name])})" if name in aliases else ""
        click.echo(f"{name}{also}: {len(sc.obstacles)} obstacle(s); {sc.description}")
    for name, (_, text) in EXAMPLES.items():
        click.echo(f"{name} (example, {example_path(name)}): {text}")


@click.group("scene")
def scene() -> None:
    """Show or check a scene: a preset name or a TOML file."""


@scene.command("show")
@click.argument("scene_ref", metavar="NAME|FILE")
def show(scene_ref: str) -> None:
    """Print a scene as TOML (valid input for every command that takes a scene)."""
    from uuvkit.scene import resolve_scene

    sc = resolve_scene(scene_ref)
    click.echo(scene_to_toml(sc), nl=False)
    for line in _solid_lines(sc):
        click.echo(f"# {line}")


@scene.command("check")
@click.argument("scene_ref", metavar="NAME|FILE")
def check(scene_ref: str) -> None:
    """Validate a scene; exit 0 and print a one-line summary when it is valid."""
    from uuvkit.scene import resolve_scene

    sc = resolve_scene(scene_ref)
    meshes = f" and {len(sc.meshes)} mesh(es)" if sc.meshes else ""
    click.echo(f"{scene_ref}: valid scene {sc.name!r} with {len(sc.obstacles)} obstacle(s)"
               f"{meshes}")
    for line in _solid_lines(sc):
        click.echo(f"  {line}")
