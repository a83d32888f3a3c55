"""Operators on the surface: neighbour averaging along edges and heat diffusion.

* :func:`walk_matrix`: the row-stochastic averaging over each vertex's neighbours, edge
  weights ``1 / length`` (optionally times a factor per edge), and its powers in
  :func:`neighbourhood_features`;
* :func:`cotangent_laplacian` and :func:`heat_operator`: one implicit step of the heat
  equation, ``(M + t L)^-1 M``, whose reach is a length on the surface rather than a
  number of edges (:func:`heat_features`).
"""

from __future__ import annotations

import numbers
from typing import Any

import numpy as np
import scipy.sparse as sp

from .._validation import as_scale, describe
from ..mesh import as_mesh
from ..persistence import MeshGraph, as_graph
from .scale import mesh_scale

__all__ = ["TINY_WEIGHT", "walk_matrix", "neighbourhood_features", "cotangent_laplacian", "heat_features", "heat_operator",
           "as_heat_radii"]


#: A row of :func:`walk_matrix` whose weights all lie below this is normalized in the log domain.
TINY_WEIGHT = 1e-250


def walk_matrix(graph: MeshGraph, log_factor: np.ndarray | None = None) -> sp.csr_matrix:
    """Row-stochastic neighbour averaging: each vertex averages its neighbours with edge
    weights ``1 / length``, times ``exp(log_factor)`` per edge when given.

    A row normalizes its own weights, so a factor common to a vertex's edges cancels.
    Where every weight of a row would be smaller than :data:`TINY_WEIGHT` (a vertex all of
    whose edges lie on a sharp crease, factors down to ``exp(-900)``), the row is
    normalized in the log domain instead (its largest log-weight subtracted first), which
    gives the same averages as exact arithmetic where floating point would underflow to
    0 / 0. A vertex without edges keeps a zero row.

    Examples
    --------
    >>> import numpy as np
    >>> from geodesic_tda.geometry import walk_matrix
    >>> path = ([[0, 0, 0], [1, 0, 0], [3, 0, 0], [1, 1, 0]], [[0, 1, 3], [1, 2, 3]])
    >>> W = walk_matrix(path, log_factor=np.full(5, -2000.0))   # exp(-2000) == 0.0 in floating point
    >>> bool(np.allclose(W.sum(axis=1), 1.0)), bool(np.allclose(W.toarray(), walk_matrix(path).toarray()))
    (True, True)
    """
    graph = as_graph(graph)
    e, w = graph.edges, graph.edge_lengths
    n = graph.n_vertices
    positive = w[w > 0]
    floor = positive.min() if positive.size else 1.0
    inv = 1.0 / np.maximum(w, floor)
    rows, cols = np.concatenate([e[:, 0], e[:, 1]]), np.concatenate([e[:, 1], e[:, 0]])
    if log_factor is None:
        vals = np.concatenate([inv, inv])
    else:
        log_factor = np.asarray(log_factor, dtype=np.float64)
        if log_factor.shape != (len(e),) or np.isnan(log_factor).any() or (log_factor == np.inf).any():
            raise ValueError(f"log_factor must hold one number < inf per edge, shape ({len(e)},), "
                             f"got {describe(log_factor)}")
        weighted = inv * np.exp(log_factor)
        vals = np.concatenate([weighted, weighted])
        top = np.zeros(n)
        np.maximum.at(top, rows, vals)
        weak = top < TINY_WEIGHT
        weak[np.bincount(rows, minlength=n) == 0] = False
        if weak.any():
            logs = np.concatenate([np.log(inv) + log_factor] * 2)
            peak = np.full(n, -np.inf)
            np.maximum.at(peak, rows, logs)
            redo = weak[rows]
            vals[redo] = np.exp(logs[redo] - peak[rows[redo]])
    W = sp.csr_matrix((vals, (rows, cols)), shape=(n, n))
    deg = np.asarray(W.sum(axis=1)).ravel()
    deg[deg == 0] = 1.0
    return sp.diags(1.0 / deg) @ W


def neighbourhood_features(mesh: Any, X: Any, steps: Any = (4, 16)) -> np.ndarray:
    """Multi-scale features: ``X`` next to its averages over growing neighbourhoods.

    ``[X, W^k1 X, W^k2 X, ...]`` for ``steps = (k1, k2, ...)``, with ``W`` the
    neighbour averaging of :func:`walk_matrix` (weights ``1 / edge
    length``): ``W^k X`` averages the signature vectors of a vertex's
    geodesic neighbourhood of about ``sqrt(k)`` edges, so a vertex also sees
    the signatures around it (the same smoothing, done in feature space).

    Parameters
    ----------
    mesh : Mesh, LabeledMesh, MeshGraph, trimesh.Trimesh or (vertices, faces)
    X : array_like, shape (n_vertices, n_features)
    steps : sequence of int, default (4, 16)
        Increasing numbers of averaging steps; empty gives ``X``.

    Returns
    -------
    ndarray, shape (n_vertices, n_features * (1 + len(steps)))

    Examples
    --------
    >>> import numpy as np
    >>> from geodesic_tda.geometry import neighbourhood_features
    >>> path = ([[0, 0, 0], [1, 0, 0], [2, 0, 0], [2, 1, 0]], [[0, 1, 3], [1, 2, 3]])
    >>> neighbourhood_features(path, np.eye(4)[:, :1], steps=(1,)).round(3).tolist()
    [[1.0, 0.0], [0.0, 0.369], [0.0, 0.0], [0.0, 0.208]]
    """
    graph = as_graph(mesh)
    X = np.asarray(X, dtype=np.float64)
    if X.ndim != 2 or X.shape[0] != graph.n_vertices:
        raise ValueError(f"X must have one row per vertex, shape ({graph.n_vertices}, n_features), "
                         f"got shape {X.shape}")
    steps = tuple(steps)
    if any(isinstance(k, bool) or not isinstance(k, numbers.Integral) or k < 1 for k in steps) or \
            list(steps) != sorted(set(steps)):
        raise ValueError(f"steps must be increasing ints >= 1, got {steps!r}")
    out, Y, done = [X], X, 0
    W = walk_matrix(graph) if steps else None
    for k in steps:
        for _ in range(int(k) - done):
            Y = W @ Y
        done = int(k)
        out.append(Y)
    return np.hstack(out)


def cotangent_laplacian(mesh: Any) -> sp.csr_matrix:
    """The cotangent Laplacian ``L`` of a triangle mesh, ``(n, n)``, symmetric positive
    semi-definite: ``L[i, j] = -(cot a + cot b) / 2`` over the angles facing edge ``ij``,
    rows summing to 0 (the stiffness matrix of linear finite elements). Faces of no area
    (their angles' sines vanish) add nothing."""
    m = as_mesh(mesh)
    V, F = m.vertices, m.faces
    n = m.n_vertices
    rows, cols, vals = [], [], []
    for k in range(3):
        i, j, o = F[:, k], F[:, (k + 1) % 3], F[:, (k + 2) % 3]
        a, b = V[i] - V[o], V[j] - V[o]
        cross = np.linalg.norm(np.cross(a, b), axis=1)
        dot = np.einsum("ij,ij->i", a, b)
        ok = cross > 1e-12 * np.linalg.norm(a, axis=1) * np.linalg.norm(b, axis=1)
        c = np.where(ok, 0.5 * dot / np.where(ok, cross, 1.0), 0.0)
        rows += [i, j]
        cols += [j, i]
        vals += [c, c]
    W = sp.csr_matrix((np.concatenate(vals), (np.concatenate(rows), np.concatenate(cols))), shape=(n, n))
    return (sp.diags(np.asarray(W.sum(axis=1)).ravel()) - W).tocsr()


def heat_features(mesh: Any, X: Any, radii: Any = (0.016, 0.032), *, scale: float | None = None) -> np.ndarray:
    """Multi-scale features: ``X`` next to its heat-diffused averages at growing radii.

    ``[X, H_1 X, H_2 X, ...]`` with ``H = (M + t L)^-1 M`` one implicit step of the
    heat equation on the surface (``L`` the :func:`cotangent_laplacian`, ``M`` the
    lumped mass, :meth:`Mesh.vertex_areas`), ``t = (r scale)^2 / 2`` so that ``r`` is
    about the reach in units of ``scale`` (default the geodesic diameter). Unlike
    :func:`neighbourhood_features`, whose reach is a number of edges, the average
    covers the same piece of surface on a coarse or fine, even or uneven
    triangulation. Vertices in no face keep their own row.

    Parameters
    ----------
    mesh : Mesh, LabeledMesh, MeshGraph, trimesh.Trimesh or (vertices, faces)
    X : array_like, shape (n_vertices, n_features)
    radii : sequence of float, default (0.016, 0.032)
        Increasing radii in ``(0, 1)``, in units of ``scale``; empty gives ``X``.
    scale : float, optional
        Default :func:`mesh_scale` (the geodesic diameter).

    Returns
    -------
    ndarray, shape (n_vertices, n_features * (1 + len(radii)))

    Examples
    --------
    >>> import numpy as np
    >>> from geodesic_tda.datasets import make_humanoid
    >>> from geodesic_tda.geometry import heat_features
    >>> lm = make_humanoid(1000, seed=0)
    >>> H = heat_features(lm, np.ones((lm.n_vertices, 1)), (0.05,))
    >>> H.shape == (lm.n_vertices, 2), bool(np.allclose(H, 1.0))  # averages of a constant
    (True, True)
    """
    graph = as_graph(mesh)
    X = np.asarray(X, dtype=np.float64)
    if X.ndim != 2 or X.shape[0] != graph.n_vertices:
        raise ValueError(f"X must have one row per vertex, shape ({graph.n_vertices}, n_features), "
                         f"got shape {X.shape}")
    radii = as_heat_radii(radii, "radii")
    scale = as_scale(scale)
    return heat_operator(graph, radii, scale)(X) if radii else X


def heat_operator(graph: MeshGraph, radii: tuple, scale: float | None = None):
    """The function ``X -> heat_features(graph, X, radii, scale=scale)``, each radius'
    system factorized once, for many right-hand sides (``radii`` as checked by
    :func:`as_heat_radii`; ``scale`` default the geodesic diameter)."""
    from scipy.sparse.linalg import splu

    if scale is None:
        scale = mesh_scale(graph, "diameter")
    m = graph.mesh.vertex_areas()
    mass = np.where(m > 0, m, 1.0)  # a vertex in no face: its own row, kept
    L = cotangent_laplacian(graph.mesh)
    solvers = [splu((sp.diags(mass) + (r * float(scale)) ** 2 / 2.0 * L).tocsc(), permc_spec="COLAMD")
               for r in radii]

    def apply(X):
        X = np.asarray(X, dtype=np.float64)
        return np.hstack([X] + [lu.solve(mass[:, None] * X) for lu in solvers])

    return apply


def as_heat_radii(radii: Any, name: str) -> tuple:
    """``radii`` checked: increasing numbers in ``(0, 1)`` (fractions of the scale), as floats;
    ``name`` is the argument's name in the error."""
    if isinstance(radii, (str, bytes)) or not hasattr(radii, "__iter__"):
        raise TypeError(f"{name} must be a tuple of radii, got {describe(radii)}")
    radii = tuple(radii)
    if any(isinstance(r, bool) or not isinstance(r, numbers.Real) or not 0 < r < 1 for r in radii) or \
            list(radii) != sorted(set(radii)):
        raise ValueError(f"{name} must be increasing numbers in (0, 1) (fractions of the diameter), got {radii!r}")
    return tuple(float(r) for r in radii)

