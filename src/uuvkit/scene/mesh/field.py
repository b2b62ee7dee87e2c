"""Closed triangle meshes as solids: checks, pseudonormals, and their exact distance field.

A :class:`Mesh` is vertices ``(n, 3)`` (m, local frame) and triangles ``(t, 3)`` (vertex
indices), made of one or more closed bodies, each consistently oriented with outward normals
(:func:`check_closed` refuses anything else, naming the body). Its solid is the inside.

:class:`MeshField` is the exact signed distance to that solid (a
:class:`~uuvkit.scene.field.DistanceField`, ``Guarantee.exact()``), evaluated by the compiled BVH
of :mod:`uuvkit.scene.mesh.kernels`. :func:`brute_signed_distance` is the plain numpy
definition (every triangle; the sign from the generalised winding number, an independent
inside test), against which the tests check the compiled one.

Why our own BVH and not coal or python-fcl: see ``docs/scenes.md`` (measured there: the
libraries answer one point per Python call, tens of microseconds each; the planners ask for
millions of points per second inside compiled loops).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any, NamedTuple

import numpy as np
from numpy.typing import ArrayLike, NDArray

from uuvkit.arrays import FloatArray
from uuvkit.errors import SceneError
from uuvkit.scene.field import Guarantee
from uuvkit.scene.primitives.obstacles import as_points

IntArray = NDArray[np.int64]

#: Most triangles in one scene's meshes (memory: about 250 bytes per triangle once prepared).
MAX_TRIANGLES = 2_000_000
#: Largest vertex coordinate (m) once placed: 100 000 km, beyond any survey, and far enough
#: from the float range that the kernels' squared distances and triple products stay finite
#: (a mesh scaled by 1e300 gave NaN distances).
MAX_COORDINATE = 1e8
#: Voxels of the distance-bound grid of a mesh (two float64 each: 16 MB at most).
VOXELS = 1_000_000
#: Upper bound of sd in a voxel wholly inside (the smallest float above 0: every point of it is
#: strictly inside, so it is hit at any clearance >= 0).
INSIDE = 5e-324
#: Outside voxels within this many voxel edges of a near one get the exact distance of their
#: centre (:func:`voxel_bounds`); farther ones a distance-transform bound, ``(e - sqrt 3) h``,
#: which from 2 voxels on already exceeds 0.27 h (measured: 3 costs 40 % more preparation for
#: no faster paper cost at the bench's 0.5 m clearance and 0.6 m voxels).
BAND_VOXELS = 2.0
#: A triangle whose area is below this fraction of its longest edge squared is degenerate.
DEGENERATE_RATIO = 1e-12


class CompiledMesh(NamedTuple):
    """A mesh as arrays for :mod:`uuvkit.scene.mesh.kernels` (BVH order).

    Attributes
    ----------
    tri
        ``(t, 3, 3)`` float64 triangle corners, m, in leaf order.
    normals
        ``(t, 7, 3)`` float64 pseudonormals: face, vertices a b c, edges ab bc ca.
    lo, hi
        ``(N, 3)`` node boxes, m.
    left, right, start, sizes
        ``(N,)`` int64 node links (``left < 0``: a leaf of triangles ``start .. start + sizes``).
    origin, size, voxels
        A voxel grid over the root box (corner ``origin`` (3,), edge ``size`` m) holding for
        each voxel ``(nx, ny, nz, 2)`` a lower and an upper bound (m) of the signed distance
        over its points (:func:`voxel_bounds`).
    bricks
        ``(bx, by, bz)`` the smallest lower bound over each brick of
        :data:`~uuvkit.scene.mesh.kernels.BRICK` ^ 3 voxels (``+inf`` past the grid's edge).
    """

    tri: FloatArray
    normals: FloatArray
    lo: FloatArray
    hi: FloatArray
    left: IntArray
    right: IntArray
    start: IntArray
    sizes: IntArray
    origin: FloatArray
    size: float
    voxels: FloatArray
    bricks: FloatArray
    kind: str = "mesh"


@dataclass(frozen=True, kw_only=True, eq=False)
class Mesh:
    """Triangles of one or more closed bodies.

    Parameters
    ----------
    vertices
        ``(n, 3)`` positions, m.
    triangles
        ``(t, 3)`` vertex indices, counter-clockwise seen from outside.
    name
        What the errors call it (a file name).
    """

    vertices: FloatArray
    triangles: IntArray
    name: str = "mesh"

    def __post_init__(self) -> None:
        vertices = np.ascontiguousarray(self.vertices, dtype=np.float64)
        triangles = np.ascontiguousarray(self.triangles, dtype=np.int64)
        if vertices.ndim != 2 or vertices.shape[1] != 3 or not np.all(np.isfinite(vertices)):
            raise SceneError("vertices must be finite (n, 3)", field=self.name)
        if vertices.size and float(np.max(np.abs(vertices))) > MAX_COORDINATE:
            raise SceneError(f"vertices must be within {MAX_COORDINATE:g} m of the origin once "
                             f"placed, got {float(np.max(np.abs(vertices))):.3g} m",
                             field=self.name)
        if triangles.ndim != 2 or triangles.shape[1] != 3 or triangles.shape[0] == 0:
            raise SceneError("must hold at least one triangle", field=self.name)
        if triangles.shape[0] > MAX_TRIANGLES:
            raise SceneError(f"at most {MAX_TRIANGLES} triangles, got {triangles.shape[0]}",
                             field=self.name)
        if triangles.min() < 0 or triangles.max() >= vertices.shape[0]:
            raise SceneError("triangle indices out of range", field=self.name)
        object.__setattr__(self, "vertices", vertices)
        object.__setattr__(self, "triangles", triangles)

    @property
    def corners(self) -> FloatArray:
        """``(t, 3, 3)`` triangle corners, m."""
        return self.vertices[self.triangles]

    @property
    def bounding_box(self) -> tuple[FloatArray, FloatArray]:
        """Lower and upper corners ``(3,)`` of the vertices, m."""
        used = self.vertices[np.unique(self.triangles)]
        return used.min(axis=0), used.max(axis=0)

    def bodies(self) -> list[IntArray]:
        """Triangle indices of each body (triangles connected through shared vertices)."""
        from scipy.sparse import coo_matrix
        from scipy.sparse.csgraph import connected_components

        t = self.triangles.shape[0]
        rows = np.repeat(np.arange(t), 3)
        # triangles and vertices as one bipartite graph
        n_v = self.vertices.shape[0]
        big = coo_matrix((np.ones(3 * t), (rows, t + self.triangles.ravel())),
                         shape=(t + n_v, t + n_v))
        _, labels = connected_components(big, directed=False)
        tri_labels = labels[:t]
        _, inverse = np.unique(tri_labels, return_inverse=True)
        return [np.flatnonzero(inverse == k) for k in range(int(inverse.max()) + 1)]


def _edges(triangles: IntArray) -> IntArray:
    """Directed edges ``(3 t, 2)``: ab, bc, ca of each triangle."""
    return np.stack([triangles, np.roll(triangles, -1, axis=1)], axis=-1).reshape(-1, 2)


#: The smallest mesh accepted, m across (its largest axis extent).
MIN_EXTENT = 1e-3


def check_closed(mesh: Mesh) -> Mesh:
    """Refuse degenerate triangles and bodies that are not closed and consistently oriented.

    Each directed edge must appear once and its reverse once (a closed, oriented 2-manifold);
    an edge with no partner is open. Bodies with inward normals (negative volume) are flipped.
    Returns the mesh (possibly with flipped bodies).
    """
    corners = mesh.corners
    extent = float(np.max(np.ptp(mesh.vertices, axis=0)))
    if not extent >= MIN_EXTENT:  # a units mistake: no structure is under a millimetre, and
        # the voxel cover's edge (extent / 400) would underflow (scale 1e-28 divided by zero)
        raise SceneError(f"the mesh is {extent:.3g} m across, under {MIN_EXTENT:g} m: wrong "
                         "units? check its scale key", field=mesh.name)
    ab, ac = corners[:, 1] - corners[:, 0], corners[:, 2] - corners[:, 0]
    area2 = np.linalg.norm(np.cross(ab, ac), axis=1)
    longest = np.max(np.linalg.norm(corners - np.roll(corners, 1, axis=1), axis=2), axis=1)
    bad = np.flatnonzero(~(area2 > DEGENERATE_RATIO * longest**2) | (longest == 0.0))
    bodies = mesh.bodies()
    body_of = np.empty(mesh.triangles.shape[0], dtype=np.int64)
    for k, members in enumerate(bodies):
        body_of[members] = k
    if bad.size:
        raise SceneError(f"body {int(body_of[bad[0]])} has {bad.size} degenerate (zero-area) "
                         f"triangle(s), the first is triangle {int(bad[0])}", field=mesh.name)
    edges = _edges(mesh.triangles)
    n = mesh.vertices.shape[0]
    directed = edges[:, 0] * n + edges[:, 1]
    reverse = edges[:, 1] * n + edges[:, 0]
    keys, counts = np.unique(directed, return_counts=True)
    repeated = np.isin(directed, keys[counts > 1])
    matched = np.isin(reverse, directed)
    open_edge = ~matched | repeated
    if np.any(open_edge):
        edge_body = body_of[np.arange(edges.shape[0]) // 3]
        worst = np.bincount(edge_body[open_edge], minlength=len(bodies))
        k = int(np.argmax(worst))
        raise SceneError(f"body {k} is not closed: {int(worst[k])} open edge(s) (every edge must "
                         "join exactly two triangles of opposite orientation)", field=mesh.name)
    triangles = mesh.triangles.copy()
    for members in bodies:
        a, b, c = (mesh.vertices[triangles[members, k]] for k in range(3))
        if np.einsum("ij,ij->i", a, np.cross(b, c)).sum() < 0.0:
            triangles[members] = triangles[members][:, ::-1]
    return Mesh(vertices=mesh.vertices, triangles=triangles, name=mesh.name)


def pseudonormals(vertices: FloatArray, triangles: IntArray) -> FloatArray:
    """Angle-weighted pseudonormals ``(t, 7, 3)``: face, vertices a b c, edges ab bc ca."""
    corners = vertices[triangles]
    face = np.cross(corners[:, 1] - corners[:, 0], corners[:, 2] - corners[:, 0])
    face /= np.linalg.norm(face, axis=1)[:, None]
    out = np.empty((triangles.shape[0], 7, 3))
    out[:, 0] = face
    vertex_sum = np.zeros_like(vertices)
    for k in range(3):
        u = corners[:, (k + 1) % 3] - corners[:, k]
        w = corners[:, (k + 2) % 3] - corners[:, k]
        cos = np.einsum("ij,ij->i", u, w) / (np.linalg.norm(u, axis=1) * np.linalg.norm(w, axis=1))
        angle = np.arccos(np.clip(cos, -1.0, 1.0))
        np.add.at(vertex_sum, triangles[:, k], angle[:, None] * face)
    for k in range(3):
        out[:, 1 + k] = vertex_sum[triangles[:, k]]
    edges = _edges(triangles)
    n = vertices.shape[0]
    key = np.minimum(edges[:, 0], edges[:, 1]) * n + np.maximum(edges[:, 0], edges[:, 1])
    _, inverse = np.unique(key, return_inverse=True)
    edge_sum = np.zeros((int(inverse.max()) + 1, 3))
    np.add.at(edge_sum, inverse, np.repeat(face, 3, axis=0))
    out[:, 4:7] = edge_sum[inverse].reshape(-1, 3, 3)
    return out


def compile_mesh(mesh: Mesh) -> CompiledMesh:
    """The BVH, pseudonormals and voxel bounds of a closed mesh (:class:`CompiledMesh`)."""
    from uuvkit.scene.mesh.kernels import LEAF_SIZE, build_bvh

    corners = mesh.corners
    normals = pseudonormals(mesh.vertices, mesh.triangles)
    order, lo, hi, left, right, start, count = build_bvh(
        np.ascontiguousarray(corners.min(axis=1)), np.ascontiguousarray(corners.max(axis=1)),
        LEAF_SIZE)
    tri = np.ascontiguousarray(corners[order])
    normals = np.ascontiguousarray(normals[order])
    origin, size, voxels = voxel_bounds(tri, normals, (lo, hi, left, right, start, count))
    return CompiledMesh(tri=tri, normals=normals, lo=lo, hi=hi, left=left, right=right,
                        start=start, sizes=count, origin=origin, size=size, voxels=voxels,
                        bricks=brick_bounds(voxels[..., 0]))


def brick_bounds(low: FloatArray) -> FloatArray:
    """The smallest of ``low (nx, ny, nz)`` over each brick of ``BRICK^3`` voxels."""
    from uuvkit.scene.mesh.kernels import BRICK

    shape = tuple(-(-n // BRICK) * BRICK for n in low.shape)
    padded = np.full(shape, math.inf)
    padded[:low.shape[0], :low.shape[1], :low.shape[2]] = low
    bx, by, bz = (n // BRICK for n in shape)
    return np.ascontiguousarray(
        padded.reshape(bx, BRICK, by, BRICK, bz, BRICK).min(axis=(1, 3, 5)))


def voxel_bounds(tri: FloatArray, normals: FloatArray, bvh: tuple[Any, ...],
                 budget: int = VOXELS, band: float = BAND_VOXELS
                 ) -> tuple[FloatArray, float, FloatArray]:
    """Bounds of the signed distance over each voxel of the BVH's root box padded by two voxels.

    Returns ``origin (3,)``, the edge ``size`` (m) and ``voxels (nx, ny, nz, 2)``: a lower and
    an upper bound (m) of sd over every point of each voxel.

    Voxels touched by a triangle's box are *near*. The others fall into face-connected
    components that the surface cannot cross (it lies in near voxels only), so a component
    touching the padded border is outside and any other is inside. Near voxels and outside
    ones within ``band`` voxels of one (by the distance transform) get the exact signed
    distance d of their centre through the BVH and hold ``(d - r, d + r)``, r the half
    diagonal (sd is 1-Lipschitz). Farther outside voxels hold
    ``((e - sqrt 3) h, +inf)``, with e the distance in voxels from the centre to the nearest near
    voxel's centre and h the edge (each surface point lies within ``h sqrt(3) / 2`` of its voxel's
    centre); inside voxels that are not near hold ``(-inf, -INSIDE)`` (certainly strictly
    inside, hit at any clearance; no distance known).
    """
    from scipy import ndimage

    from uuvkit.scene.mesh.kernels import centre_bounds, touch_voxels

    lo, hi = bvh[0], bvh[1]
    lower, upper = lo[0], hi[0]
    extent = np.maximum(upper - lower, 1e-9)
    size = float(np.cbrt(np.prod(extent + 1e-9) / budget))
    size = max(size, float(np.max(extent)) / 400.0)
    origin = (lower - 2.0 * size).astype(np.float64)
    shape = tuple(int(v) for v in np.ceil((upper - origin) / size).astype(np.int64) + 2)
    near = np.zeros(shape, dtype=bool)
    touch_voxels(tri, origin, size, near)
    labels, _ = ndimage.label(~near)
    border = np.unique(np.concatenate([labels[0].ravel(), labels[-1].ravel(),
                                       labels[:, 0].ravel(), labels[:, -1].ravel(),
                                       labels[:, :, 0].ravel(), labels[:, :, -1].ravel()]))
    outside = np.isin(labels, border[border > 0])
    gap = ndimage.distance_transform_edt(~near)
    voxels = np.empty(shape + (2,))
    voxels[..., 0] = np.where(outside, np.maximum(gap - math.sqrt(3.0), 0.0) * size, -math.inf)
    voxels[..., 1] = np.where(outside, math.inf, -INSIDE)
    # inside voxels are hit at any clearance already: the exact centres only where it pays
    cells = np.argwhere(near | (outside & (gap <= band)))
    exact: Any = centre_bounds  # a numba dispatcher: mypy cannot see its signature
    exact(tri, normals, *bvh, origin, size, np.ascontiguousarray(cells), voxels)
    return origin, size, voxels


def mesh_distance(compiled: CompiledMesh, points: ArrayLike) -> FloatArray:
    """Compiled signed distance (m) to a compiled mesh at points ``(..., 3)`` -> ``(...)``."""
    from uuvkit.scene.mesh.kernels import mesh_min

    array = as_points(points)
    xyz = np.ascontiguousarray(array.reshape(-1, 3).T)
    out = np.full(xyz.shape[1], math.inf)
    mesh_min(xyz[0], xyz[1], xyz[2], *compiled[:-1], 0.0, out)
    return out.reshape(array.shape[:-1])


def winding_number(vertices: FloatArray, triangles: IntArray, points: FloatArray) -> FloatArray:
    """Generalised winding number ``(m,)`` of points ``(m, 3)`` (1 inside a closed outward mesh,
    0 outside): the solid angles of the triangles (Van Oosterom and Strackee) over 4 pi."""
    corners = vertices[triangles]
    total = np.zeros(points.shape[0])
    for chunk in range(0, points.shape[0], 256):
        p = points[chunk:chunk + 256, None, None, :]
        r = corners[None] - p  # (m, t, 3, 3)
        length = np.linalg.norm(r, axis=-1)
        a, b, c = r[..., 0, :], r[..., 1, :], r[..., 2, :]
        la, lb, lc = length[..., 0], length[..., 1], length[..., 2]
        numerator = np.einsum("...i,...i->...", a, np.cross(b, c))
        denominator = (la * lb * lc + np.einsum("...i,...i->...", a, b) * lc
                       + np.einsum("...i,...i->...", b, c) * la
                       + np.einsum("...i,...i->...", c, a) * lb)
        total[chunk:chunk + 256] = np.sum(2.0 * np.arctan2(numerator, denominator), axis=1)
    return total / (4.0 * math.pi)


def brute_signed_distance(mesh: Mesh, points: ArrayLike) -> FloatArray:
    """Signed distance (m) by brute force: every triangle's closest point (vectorised
    barycentric clamping), sign by the winding number. The definition; slow."""
    array = as_points(points)
    p = array.reshape(-1, 3)
    corners = mesh.corners
    best = np.full(p.shape[0], math.inf)
    for k0 in range(0, p.shape[0], 128):
        q = p[k0:k0 + 128, None, :]
        best[k0:k0 + 128] = np.sqrt(np.min(_triangle_distance2(q, corners), axis=1))
    inside = winding_number(mesh.vertices, mesh.triangles, p) > 0.5
    return np.where(inside, -best, best).reshape(array.shape[:-1])


def _triangle_distance2(q: FloatArray, corners: FloatArray) -> FloatArray:
    """Squared distances ``(m, t)`` from points ``q (m, 1, 3)`` to triangles ``(t, 3, 3)``:
    the minimum over the plane projection when it falls inside, and the three edges."""
    a, b, c = corners[:, 0], corners[:, 1], corners[:, 2]
    normal = np.cross(b - a, c - a)
    unit = normal / np.linalg.norm(normal, axis=1)[:, None]
    height = np.einsum("mti,ti->mt", q - a, unit)
    foot = q - height[..., None] * unit
    # inside test of the foot by the signs of the three edge cross products
    inside = np.ones(height.shape, dtype=bool)
    for u, v in ((a, b), (b, c), (c, a)):
        inside &= np.einsum("mti,ti->mt", np.cross(v - u, foot - u), normal) >= 0.0
    best = np.where(inside, height**2, np.inf)
    for u, v in ((a, b), (b, c), (c, a)):
        edge = v - u
        t = np.clip(np.einsum("mti,ti->mt", q - u, edge) / np.einsum("ti,ti->t", edge, edge),
                    0.0, 1.0)
        closest = u + t[..., None] * edge
        best = np.minimum(best, np.sum((q - closest) ** 2, axis=-1))
    return best


@dataclass(frozen=True, kw_only=True, eq=False)
class MeshField:
    """Exact signed distance (m) to a closed mesh, minus ``clearance``: negative inside.

    Parameters
    ----------
    mesh
        A closed mesh (:func:`check_closed`).
    clearance
        Margin subtracted from the distance, m (>= 0).
    """

    mesh: Mesh
    clearance: float = 0.0
    _compiled: CompiledMesh | None = field(default=None, repr=False)

    def __post_init__(self) -> None:
        if self._compiled is None:
            object.__setattr__(self, "_compiled", compile_mesh(self.mesh))

    @property
    def guarantee(self) -> Guarantee:
        """Exact: the Euclidean distance to the triangles, signed by the pseudonormal test."""
        return Guarantee.exact()

    def signed_distance(self, points: ArrayLike) -> FloatArray:
        """The definition (numpy, every triangle): ``(..., 3)`` -> ``(...)``."""
        return brute_signed_distance(self.mesh, points) - self.clearance

    def __call__(self, points: ArrayLike) -> FloatArray:
        """The compiled value (BVH): ``(..., 3)`` -> ``(...)``."""
        return mesh_distance(self.compiled(), points) - self.clearance

    def compiled(self) -> CompiledMesh:
        """The BVH arrays (shared; read them only)."""
        assert self._compiled is not None
        return self._compiled


def transform(vertices: FloatArray, *, translate: Any = (0.0, 0.0, 0.0),
              rotate_deg: Any = (0.0, 0.0, 0.0), scale: float = 1.0) -> FloatArray:
    """``translate + R(yaw, pitch, roll) (scale * v)``; ``rotate_deg = [roll, pitch, yaw]``
    degrees applied Z-Y-X (yaw about z first in the matrix product R = Rz Ry Rx)."""
    roll, pitch, yaw = (math.radians(float(a)) for a in rotate_deg)
    cr, sr, cp, sp, cy, sy = (math.cos(roll), math.sin(roll), math.cos(pitch), math.sin(pitch),
                              math.cos(yaw), math.sin(yaw))
    rz = np.array([[cy, -sy, 0.0], [sy, cy, 0.0], [0.0, 0.0, 1.0]])
    ry = np.array([[cp, 0.0, sp], [0.0, 1.0, 0.0], [-sp, 0.0, cp]])
    rx = np.array([[1.0, 0.0, 0.0], [0.0, cr, -sr], [0.0, sr, cr]])
    rotation = rz @ ry @ rx
    return (float(scale) * vertices) @ rotation.T + np.asarray(translate, dtype=np.float64)
