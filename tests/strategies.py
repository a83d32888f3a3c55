"""Hypothesis strategies for triangle meshes.

Every strategy draws a ``(vertices, faces)`` pair of numpy arrays: float64
``(n, 3)`` and int64 ``(m, 3)``. Sizes come from hypothesis; the geometry from
a numpy generator seeded by hypothesis, so every example is reproducible.
Vertex positions are randomly displaced, so distance ties (which make the
diagram depend on the last bits of floating sums) have probability zero.
"""

from __future__ import annotations

import numpy as np
from hypothesis import strategies as st
from scipy.spatial import ConvexHull

__all__ = [
    "sphere_meshes",
    "torus_meshes",
    "mesh_unions",
    "with_degenerate_faces",
    "meshes",
    "connected_meshes",
    "permute_vertices",
]

_seeds = st.integers(min_value=0, max_value=2**32 - 1)


def _compact(vertices: np.ndarray, faces: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Drop vertices no face uses and renumber the faces."""
    used = np.unique(faces)
    new_index = np.full(vertices.shape[0], -1, dtype=np.int64)
    new_index[used] = np.arange(used.size)
    return vertices[used].copy(), new_index[faces].astype(np.int64)


def permute_vertices(
    vertices: np.ndarray, faces: np.ndarray, perm: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """Relabel vertices: old vertex ``perm[i]`` becomes new vertex ``i``.

    Returns the new ``(vertices, faces)``; old vertex ``v`` is new vertex
    ``np.argsort(perm)[v]``.
    """
    inverse = np.argsort(perm)
    return vertices[perm].copy(), inverse[faces].astype(np.int64)


@st.composite
def sphere_meshes(draw, min_vertices: int = 6, max_vertices: int = 60):
    """The convex hull of random points on the unit sphere, then each vertex
    pushed radially by a random factor and the whole shape stretched: a random
    triangulated sphere with random vertex positions (and a random vertex order)."""
    n = draw(st.integers(min_value=min_vertices, max_value=max_vertices))
    rng = np.random.default_rng(draw(_seeds))
    points = rng.normal(size=(n, 3))
    points /= np.linalg.norm(points, axis=1, keepdims=True)
    faces = ConvexHull(points).simplices.astype(np.int64)
    vertices, faces = _compact(points, faces)
    radial = draw(st.floats(min_value=0.0, max_value=0.6))
    vertices *= rng.uniform(1.0 - radial, 1.0 + radial, size=(vertices.shape[0], 1))
    vertices *= rng.uniform(0.3, 3.0, size=3)  # anisotropic stretch
    vertices += rng.normal(scale=1e-3, size=vertices.shape)
    return vertices, faces


@st.composite
def torus_meshes(draw, max_grid: int = 10):
    """A grid triangulation of a torus (``nu x nv`` quads, each split along a random
    diagonal) with random radii and random noise on every vertex."""
    nu = draw(st.integers(min_value=3, max_value=max_grid))
    nv = draw(st.integers(min_value=3, max_value=max_grid))
    rng = np.random.default_rng(draw(_seeds))
    big = draw(st.floats(min_value=1.0, max_value=4.0))
    small = big * draw(st.floats(min_value=0.1, max_value=0.8))
    noise = small * draw(st.floats(min_value=1e-3, max_value=0.2))
    u = 2 * np.pi * np.arange(nu) / nu
    w = 2 * np.pi * np.arange(nv) / nv
    uu, ww = np.meshgrid(u, w, indexing="ij")
    vertices = np.stack(
        [
            (big + small * np.cos(ww)) * np.cos(uu),
            (big + small * np.cos(ww)) * np.sin(uu),
            small * np.sin(ww),
        ],
        axis=-1,
    ).reshape(-1, 3)
    vertices += rng.normal(scale=noise, size=vertices.shape)

    def vid(i, j):
        return (i % nu) * nv + (j % nv)

    faces = []
    for i in range(nu):
        for j in range(nv):
            a, b, c, d = vid(i, j), vid(i + 1, j), vid(i + 1, j + 1), vid(i, j + 1)
            if rng.random() < 0.5:
                faces += [[a, b, c], [a, c, d]]
            else:
                faces += [[a, b, d], [b, c, d]]
    faces = np.array(faces, dtype=np.int64)
    perm = rng.permutation(vertices.shape[0])
    return permute_vertices(vertices, faces, perm)


_components = st.one_of(sphere_meshes(max_vertices=30), torus_meshes(max_grid=6))


@st.composite
def mesh_unions(draw, min_components: int = 2, max_components: int = 3):
    """Several disjoint meshes in one, their vertices interleaved in random order
    (a component is not a contiguous block of indices)."""
    parts = draw(st.lists(_components, min_size=min_components, max_size=max_components))
    rng = np.random.default_rng(draw(_seeds))
    vertices, faces, start = [], [], 0
    for k, (v, f) in enumerate(parts):
        vertices.append(v + [20.0 * k, 0.0, 0.0])
        faces.append(f + start)
        start += v.shape[0]
    vertices, faces = np.vstack(vertices), np.vstack(faces)
    return permute_vertices(vertices, faces, rng.permutation(vertices.shape[0]))


@st.composite
def with_degenerate_faces(draw, base):
    """Add faces with a repeated vertex ([a, a, b], [a, b, b], [a, a, a]) and
    duplicated faces (vertices in another order), then shuffle the faces. The
    edge graph is unchanged: degenerate faces only contribute their distinct edges."""
    vertices, faces = draw(base)
    rng = np.random.default_rng(draw(_seeds))
    extra = []
    for _ in range(draw(st.integers(min_value=1, max_value=5))):
        f = faces[rng.integers(faces.shape[0])]
        a, b = f[0], f[1]
        extra.append(rng.choice([[a, a, b], [a, b, b], [b, a, a], [a, a, a]]))
    for _ in range(draw(st.integers(min_value=0, max_value=3))):
        extra.append(rng.permutation(faces[rng.integers(faces.shape[0])]))
    faces = np.vstack([faces, np.array(extra, dtype=np.int64)])
    return vertices, faces[rng.permutation(faces.shape[0])]


def connected_meshes():
    """Spheres and tori (one component each), possibly with degenerate faces."""
    base = st.one_of(sphere_meshes(), torus_meshes())
    return st.one_of(base, with_degenerate_faces(base))


def meshes():
    """Any of the above: spheres, tori, unions of components, degenerate faces."""
    base = st.one_of(sphere_meshes(), torus_meshes(), mesh_unions())
    return st.one_of(base, with_degenerate_faces(base))


def strip(xs, ny: int = 11) -> tuple[np.ndarray, np.ndarray]:
    """A flat strip over ``[0, 1]`` in y, with columns of vertices at ``xs``, each square of the
    grid cut into two triangles: ``(vertices, faces)``."""
    ys = np.linspace(0, 1, ny)
    V = np.array([[x, y, 0.0] for x in xs for y in ys])
    F = []
    for i in range(len(xs) - 1):
        for j in range(ny - 1):
            a, b, c, e = i * ny + j, (i + 1) * ny + j, (i + 1) * ny + j + 1, i * ny + j + 1
            F += [[a, b, c], [a, c, e]]
    return V, np.array(F)


def knife_sheet(n: int = 30, h: float = 1e-3):
    """A closed, double-sided square sheet of side 1 and thickness ``h``: a top and a bottom
    grid of ``n x n`` vertices that share their boundary, so the whole rim is a knife edge
    (a fold of nearly 180 degrees, as at a cup's rim). Returns ``(vertices, faces)``,
    outward-wound."""
    xs = np.linspace(0.0, 1.0, n)
    X, Y = np.meshgrid(xs, xs, indexing="ij")
    border = (X == 0) | (X == 1) | (Y == 0) | (Y == 1)
    top = np.column_stack([X.ravel(), Y.ravel(), (16 * h * X * (1 - X) * Y * (1 - Y)).ravel()])
    inner = ~border.ravel()
    idx_top = np.arange(n * n).reshape(n, n)
    idx_bot = idx_top.ravel().copy()
    idx_bot[inner] = n * n + np.arange(inner.sum())
    idx_bot = idx_bot.reshape(n, n)
    faces = []
    for i in range(n - 1):
        for j in range(n - 1):
            a, b, c, d = idx_top[i, j], idx_top[i + 1, j], idx_top[i + 1, j + 1], idx_top[i, j + 1]
            faces += [[a, b, c], [a, c, d]]
            a, b, c, d = idx_bot[i, j], idx_bot[i + 1, j], idx_bot[i + 1, j + 1], idx_bot[i, j + 1]
            faces += [[a, c, b], [a, d, c]]
    return np.vstack([top, top[inner] * [1.0, 1.0, -1.0]]), np.array(faces, dtype=np.int64)



def bumpy_sphere():
    """An icosphere with a few long bumps: distinct, non-symmetric diagrams (a ``gt.Mesh``)."""
    import pytest

    import geodesic_tda as gt

    trimesh = pytest.importorskip("trimesh")
    s = trimesh.creation.icosphere(subdivisions=3)
    v = np.asarray(s.vertices)
    r = np.ones(len(v))
    for direction, h, w in (((0, 0, 1), 1.2, 0.2), ((1, 0, 0.2), 0.8, 0.15), ((-0.5, 0.7, -0.4), 1.5, 0.1)):
        u = np.asarray(direction, float) / np.linalg.norm(direction)
        r += h * np.exp(-(1 - v @ u) / w)
    return gt.Mesh(v * r[:, None], np.asarray(s.faces))
