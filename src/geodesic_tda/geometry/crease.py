"""How sharply the surface folds: concave creases, where parts of a shape tend to meet.

:func:`crease_strength` measures the fold around each vertex (concave folds first), and
:func:`crease_log_factor` turns it into per-edge (log) weights for averaging that should not cross a
crease (the segmenter's smoothing).
"""

from __future__ import annotations

import numbers
from typing import Any, NamedTuple

import numpy as np
import scipy.sparse as sp
from scipy.sparse.csgraph import connected_components

from .._validation import as_degrees, as_scale, describe
from ..persistence import MeshGraph, as_graph
from .laplacian import heat_operator

__all__ = ["crease_strength", "crease_log_factor", "sharp_patches"]


class _FacePairs(NamedTuple):
    """The manifold interior edges of a mesh (two face sides each), with their two faces."""

    edge: np.ndarray     # index into graph.edges
    f1: np.ndarray       # the two faces
    f2: np.ndarray
    a: np.ndarray        # a corner of the edge (f1's side starts there)
    far: np.ndarray      # f2's corner off the edge
    cos: np.ndarray      # n1 . n2, f2's normal turned where the pair is wound inconsistently
    proper: np.ndarray   # both faces have a nonzero area
    normals: np.ndarray  # unit face normals (0 for a degenerate face), per face


def _face_pairs(graph: MeshGraph) -> _FacePairs:
    n, m = graph.n_vertices, graph.mesh
    E = graph.edges
    V, F = m.vertices, m.faces
    N = np.cross(V[F[:, 1]] - V[F[:, 0]], V[F[:, 2]] - V[F[:, 0]])
    norm = np.linalg.norm(N, axis=1)
    N = N / np.where(norm > 0, norm, 1.0)[:, None]
    # every side of every face, with the edge it lies on
    A, B, far = F.ravel(), F[:, [1, 2, 0]].ravel(), F[:, [2, 0, 1]].ravel()
    face = np.repeat(np.arange(len(F)), 3)
    real = A != B  # a face with a repeated corner has a side that is no edge
    A, B, far, face = A[real], B[real], far[real], face[real]
    ekey = np.minimum(E[:, 0], E[:, 1]) * n + np.maximum(E[:, 0], E[:, 1])
    order = np.argsort(ekey)
    side = order[np.searchsorted(ekey[order], np.minimum(A, B) * n + np.maximum(A, B))]
    s = np.argsort(side, kind="stable")
    count = np.bincount(side, minlength=len(E))
    first = s[np.r_[True, side[s][1:] != side[s][:-1]]] if side.size else s
    first = first[count[side[first]] == 2]  # manifold interior edges: two sides in a row
    second = s[np.searchsorted(side[s], side[first]) + 1]
    f1, f2 = face[first], face[second]
    n2 = np.where((A[first] == A[second])[:, None], -N[f2], N[f2])  # same direction: wound apart
    return _FacePairs(side[first], f1, f2, A[first], far[second], (N[f1] * n2).sum(axis=1),
                      (norm[f1] > 0) & (norm[f2] > 0), N)


def crease_strength(mesh: Any, *, radius: float = 0.005, convex: float = 0.2,
                    scale: float | None = None) -> np.ndarray:
    """How sharply the surface folds around each vertex, concave folds first.

    Each interior edge between two faces with unit normals ``n1``, ``n2``
    counts ``1 - n1 . n2`` (0 on a flat edge, 2 on a folded-back one), times
    ``convex`` where the fold is convex (the far corner of one face lies
    below the other face's plane, outward normals by the sign of the enclosed
    volume); each vertex takes the length-weighted mean over its edges, and
    the values are averaged by heat diffusion over ``radius`` (in units of
    ``scale``, default the geodesic diameter; :func:`heat_features`), so a
    crease is a band a few edges wide on any triangulation. Parts of a shape
    tend to meet along concave creases (the minima rule: Hoffman and
    Richards 1984; Katz and Tal's angular distance 2003 also discounts convex
    edges). A pair of faces wound inconsistently is read as if they were
    consistent; a boundary or non-manifold edge, and a degenerate face,
    count 0.

    Parameters
    ----------
    mesh : Mesh, LabeledMesh, MeshGraph, trimesh.Trimesh or (vertices, faces)
    radius : float, default 0.005
        In ``(0, 1)``; the heat radius (:func:`heat_features`).
    convex : float, default 0.2
        Weight of convex folds against concave ones, in ``[0, 1]``.
    scale : float, optional
        Default :func:`mesh_scale` (the geodesic diameter).

    Returns
    -------
    ndarray, shape (n_vertices,)
        ``>= 0``.

    Examples
    --------
    >>> import numpy as np
    >>> from geodesic_tda.geometry import crease_strength
    >>> v = [[0, 0, 0], [1, 0, 0], [0, 1, 0], [1, 1, 0], [2, 0, 1], [2, 1, 1]]
    >>> f = [[0, 1, 2], [1, 3, 2], [1, 4, 3], [4, 5, 3]]   # a flat square, then a fold up
    >>> c = crease_strength((v, f), radius=0.01)
    >>> bool(c[[1, 3]].min() > 10 * c[[0, 2, 4, 5]].max())   # on the fold, not beside it
    True
    """
    graph = as_graph(mesh)
    if isinstance(convex, bool) or not isinstance(convex, numbers.Real) or not 0 <= convex <= 1:
        raise ValueError(f"convex must be a number in [0, 1], got {describe(convex)}")
    if isinstance(radius, bool) or not isinstance(radius, numbers.Real) or not 0 < radius < 1:
        raise ValueError(f"radius must be a number in (0, 1) (a fraction of the scale), got {describe(radius)}")
    scale = as_scale(scale)
    n, m = graph.n_vertices, graph.mesh
    E = graph.edges
    V, F = m.vertices, m.faces
    pairs = _face_pairs(graph)
    fold = 1.0 - np.clip(pairs.cos, -1.0, 1.0)
    height = ((V[pairs.far] - V[pairs.a]) * pairs.normals[pairs.f1]).sum(axis=1)
    volume = np.einsum("ij,ij->", V[F[:, 0]], np.cross(V[F[:, 1]], V[F[:, 2]]))
    concave = height * (1.0 if volume >= 0 else -1.0) > 0
    fold = np.where(concave, 1.0, float(convex)) * fold
    fold[~pairs.proper] = 0.0
    d = np.zeros(len(E))
    d[pairs.edge] = fold
    length = graph.edge_lengths
    total = np.bincount(E.ravel(), np.repeat(d * length, 2), n)
    weight = np.bincount(E.ravel(), np.repeat(length, 2), n)
    c = total / np.where(weight > 0, weight, 1.0)
    return np.maximum(heat_operator(graph, (float(radius),), scale)(c[:, None])[:, 1], 0.0)


def crease_log_factor(graph: MeshGraph, crease: float) -> np.ndarray | None:
    """Per edge ``-crease * c / mean c``, ``c`` the mean :func:`crease_strength` of its two
    ends (the mean over the edges with ``c > 0``): the log of the factor by which
    :func:`~geodesic_tda.geometry.walk_matrix` weakens the edge. None when ``crease`` is 0
    or the surface has no crease. A log, because on a knife edge (a cup's rim) ``c`` reaches
    hundreds of times its mean and the factor itself underflows to 0."""
    if crease == 0:
        return None
    c = crease_strength(graph)
    ce = 0.5 * (c[graph.edges[:, 0]] + c[graph.edges[:, 1]])
    positive = ce[ce > 0]
    if not positive.size:
        return None
    return -float(crease) * ce / positive.mean()


def sharp_patches(mesh: Any, angle: float = 20.0) -> np.ndarray:
    """The patches of a surface between its sharp edges: each face's patch index.

    Two faces are in one patch when a chain of faces joins them, each across an edge the
    surface bends over by at most ``angle`` degrees (the angle between the two faces' unit
    normals; a pair wound inconsistently is read as if it were consistent). Boundary and
    non-manifold edges, and the edges of a degenerate face (zero area), join nothing. On a
    machined part the patches are the faces of its primitives (a box's sides, a cylinder's
    wall); on a smooth shape, meshed finely enough, one patch.

    Parameters
    ----------
    mesh : Mesh, LabeledMesh, MeshGraph, trimesh.Trimesh or (vertices, faces)
    angle : float, default 20.0
        Degrees, in ``[0, 180)``.

    Returns
    -------
    ndarray of int64, shape (n_faces,)
        Patch indices ``0 .. n_patches - 1``, numbered by their first face.

    Examples
    --------
    >>> from geodesic_tda.geometry import sharp_patches
    >>> v = [[0, 0, 0], [1, 0, 0], [0, 1, 0], [1, 1, 0], [2, 0, 1], [2, 1, 1]]
    >>> f = [[0, 1, 2], [1, 3, 2], [1, 4, 3], [4, 5, 3]]   # a flat square, then a 45-degree fold
    >>> sharp_patches((v, f), angle=30).tolist(), sharp_patches((v, f), angle=50).tolist()
    ([0, 0, 1, 1], [0, 0, 0, 0])
    """
    graph = as_graph(mesh)
    angle = as_degrees(angle, "angle")
    n_faces = graph.mesh.n_faces
    pairs = _face_pairs(graph)
    join = pairs.proper & (pairs.cos >= np.cos(np.radians(angle)))
    A = sp.csr_matrix((np.ones(int(join.sum())), (pairs.f1[join], pairs.f2[join])), shape=(n_faces, n_faces))
    _, patch = connected_components(A, directed=False)
    # number the patches by their first face (connected_components' own order, made explicit)
    first = np.full(patch.max() + 1 if n_faces else 0, n_faces, dtype=np.int64)
    np.minimum.at(first, patch, np.arange(n_faces))
    rank = np.empty_like(first)
    rank[np.argsort(first, kind="stable")] = np.arange(first.size)
    return rank[patch].astype(np.int64)
