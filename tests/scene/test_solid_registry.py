"""The registry of solid kinds (issue 26): a new kind is its own module plus one registry line,
and an unknown kind raises instead of being taken for another.

The toy kind is ``toy_solid.py`` beside this file (a floor, solid below ``z = height``); the
checks go through the compiled field the planners use (value, collision test) and the
certificate, against the floor's analytic distance.
"""

from __future__ import annotations

import numpy as np
import pytest
import toy_solid

from uuvkit.errors import UnknownKindError
from uuvkit.planning.certify import certify_curve
from uuvkit.scene import Sphere
from uuvkit.scene.field import CompiledField
from uuvkit.scene.kernels import field_distance, planes_hits
from uuvkit.scene.scene_field import SceneField
from uuvkit.scene.solids import SOLIDS, SolidKind, register_solid, scene_tables, solid_kind

LOWER, UPPER = (-10.0, -10.0, -10.0), (10.0, 10.0, 0.0)
FLOOR = -6.0


@pytest.fixture
def toy_kind():
    """The toy kind registered for one test (one line), removed afterwards."""
    register_solid(toy_solid.KIND, SolidKind(compiled=toy_solid.CompiledFloor,
                                             distance=toy_solid.floor_min,
                                             collision=toy_solid.floor_mark, order=0))
    yield
    SOLIDS.unregister(toy_solid.KIND)


def _field(clearance: float = 0.25) -> SceneField:
    return SceneField(obstacles=(Sphere(center=(0.0, 0.0, -3.0), radius=1.5),),
                      clearance=clearance, lower=LOWER, upper=UPPER,
                      solids=(toy_solid.FloorField(height=FLOOR),))


def _analytic(points: np.ndarray, clearance: float) -> np.ndarray:
    """The field written out: sphere, floor and box distances, each by hand."""
    sphere = np.linalg.norm(points - [0.0, 0.0, -3.0], axis=-1) - 1.5
    floor = points[..., 2] - FLOOR
    box = np.minimum(np.min(points - LOWER, axis=-1), np.min(np.subtract(UPPER, points), axis=-1))
    return np.minimum(np.minimum(sphere, floor) - clearance, box)


def test_the_shipped_kinds_are_registered_with_their_compiled_types() -> None:
    assert SOLIDS.names() == ("terrain", "land", "primitives", "mesh")
    types = {name: SOLIDS.get(name).compiled_type().__name__ for name in SOLIDS}
    assert types == {"terrain": "CompiledTerrain", "land": "CompiledLand",
                     "primitives": "CompiledPrimitives", "mesh": "CompiledMesh"}
    # the collision pass runs the cheap kinds first
    assert sorted(SOLIDS, key=lambda name: SOLIDS.get(name).order) == list(SOLIDS.names())
    # a scene file names the seabed by its table and meshes by their obstacle type; land comes
    # with [current] and the primitives are the obstacles themselves
    tables = {name: SOLIDS.get(name).table for name in SOLIDS}
    assert tables["land"] is None and tables["primitives"] is None
    assert (tables["terrain"].key, tables["terrain"].in_obstacles, tables["terrain"].slot) \
        == ("terrain", False, "terrain")
    assert (tables["mesh"].key, tables["mesh"].in_obstacles, tables["mesh"].slot) \
        == ("mesh", True, "meshes")
    assert scene_tables() == (tables["terrain"], tables["mesh"])


def test_a_toy_kind_registered_in_one_line_works_through_the_compiled_field(toy_kind) -> None:
    field = _field()
    points = np.random.default_rng(7).uniform(-11.0, 1.0, size=(4000, 3))
    expected = _analytic(points, 0.25)
    np.testing.assert_allclose(field.signed_distance(points), expected, rtol=0, atol=1e-12)
    np.testing.assert_allclose(field(points), expected, rtol=0, atol=1e-12)  # compiled
    assert solid_kind(field.compiled().solids[0]) is SOLIDS.get(toy_solid.KIND)
    # the paper cost's collision test (OF, eq. 62) on (nop, 3, pop) planes
    planes = np.ascontiguousarray(points.reshape(40, 100, 3).transpose(0, 2, 1))
    hits = planes_hits(field.compiled(), planes)
    inside = ((np.linalg.norm(points - [0.0, 0.0, -3.0], axis=-1) < 1.75)
              | (points[:, 2] - FLOOR < 0.25)
              | np.any((points < LOWER) | (points > UPPER), axis=-1))
    np.testing.assert_array_equal(hits, inside.reshape(40, 100))
    assert 0 < inside.sum() < inside.size


def test_a_path_over_the_toy_floor_is_certified_by_its_true_gap(toy_kind) -> None:
    # a straight, level pass 2 m over the floor, well clear of the sphere and the box
    knots = np.array([[-8.0, 6.0, FLOOR + 2.0], [0.0, 6.0, FLOOR + 2.0],
                      [8.0, 6.0, FLOOR + 2.0]])
    field = _field(clearance=0.0)
    assert certify_curve(knots, field, margin=1.9).clear
    assert not certify_curve(knots, field, margin=2.1).clear


def test_an_unknown_kind_raises_and_is_never_taken_for_a_mesh() -> None:
    unknown = toy_solid.CompiledFloor(height=0.0)  # its kind is not registered here
    field = CompiledField(codes=np.zeros(0, dtype=np.int64), params=np.zeros((0, 9)),
                          clearance=0.0, lower=np.full(3, -1.0), upper=np.full(3, 1.0),
                          solids=(unknown,))
    with pytest.raises(UnknownKindError, match=r"kind: unknown solid kind 'toy-floor'; "
                                                r"known: terrain, land, primitives, mesh"):
        field_distance(field, np.zeros((1, 3)))
    with pytest.raises(UnknownKindError, match="must be a CompiledMesh, got CompiledFloor"):
        solid_kind(toy_solid.CompiledFloor(height=0.0, kind="mesh"))
    with pytest.raises(UnknownKindError, match="registered already"):
        register_solid("mesh", SOLIDS.get("mesh"))
