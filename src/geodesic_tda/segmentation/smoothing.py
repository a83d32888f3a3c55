"""Smoothing per-vertex class probabilities over the mesh.

:func:`smooth_probabilities`: iterated neighbourhood voting (label spreading) or the
mean-field inference of a Potts random field, over the edge graph, optionally weighted
against crossing concave creases (:func:`~geodesic_tda.geometry.crease_log_factor`).
"""

from __future__ import annotations

import numbers
from typing import Any

import numpy as np

from .._validation import as_choice, as_proba, describe
from ..geometry.crease import crease_log_factor
from ..geometry.laplacian import walk_matrix
from ..persistence import as_graph

__all__ = ["SMOOTHINGS", "smooth_probabilities"]

#: The methods of :func:`smooth_probabilities`.
SMOOTHINGS = ("vote", "crf", "none")


def smooth_probabilities(mesh: Any, proba: Any, *, method: str = "vote", n_iter: int = 20,
                         strength: float = 0.9, crease: float = 0.0) -> np.ndarray:
    """Smooth per-vertex class probabilities over the edge graph of ``mesh``.

    ``"vote"``: iterated neighbourhood voting, ``Q <- (1 - s) P + s W Q``
    ``n_iter`` times from ``Q = P`` (``W`` averages the neighbours of a vertex
    with weights ``1 / edge length``; ``s = strength``). It is the
    fixed-point iteration of label spreading: as ``n_iter`` grows, ``Q``
    minimises ``(1 - s) |Q - P|^2 + s`` times the weighted disagreement
    between neighbours.

    ``"crf"``: mean-field inference of a Potts conditional random field whose
    unary term is ``-log P`` and whose pairwise term costs ``strength`` per
    unit of (normalized) edge weight between differently labelled
    neighbours: ``Q <- softmax(log P + strength * n_neighbours * W Q)``.

    With ``crease > 0`` each edge's weight in ``W`` is multiplied by
    ``exp(-crease * c / mean c)``, ``c`` the mean :func:`crease_strength` of
    its ends (the mean over the edges with ``c > 0``): less is averaged
    across concave creases, where parts tend to meet, so a predicted
    boundary moves to the crease near it.

    Parameters
    ----------
    mesh : Mesh, LabeledMesh, MeshGraph, trimesh.Trimesh or (vertices, faces)
    proba : array_like, shape (n_vertices, n_classes)
    method : {"vote", "crf", "none"}
    n_iter : int, default 20
    strength : float, default 0.9
        In ``[0, 1)`` for ``"vote"``; ``>= 0`` for ``"crf"``.
    crease : float, default 0.0
        ``>= 0``; 0 weighs the edges by length only.

    Returns
    -------
    ndarray, shape (n_vertices, n_classes)
        Rows sum to 1.

    Examples
    --------
    >>> import numpy as np
    >>> from geodesic_tda.segmentation import smooth_probabilities
    >>> strip = ([[i, j, 0] for i in range(5) for j in range(2)],
    ...          [[2 * i, 2 * i + 2, 2 * i + 1] for i in range(4)]
    ...          + [[2 * i + 1, 2 * i + 2, 2 * i + 3] for i in range(4)])
    >>> P = np.tile([[0.9, 0.1]], (10, 1)); P[4] = [0.2, 0.8]   # one outlier
    >>> smooth_probabilities(strip, P).argmax(axis=1).tolist()
    [0, 0, 0, 0, 0, 0, 0, 0, 0, 0]
    """
    method = as_choice(method, SMOOTHINGS, "method")
    graph = as_graph(mesh)
    P = as_proba(proba, graph.n_vertices)
    if isinstance(n_iter, bool) or not isinstance(n_iter, numbers.Integral) or n_iter < 0:
        raise ValueError(f"n_iter must be an int >= 0, got {n_iter!r}")
    if isinstance(strength, bool) or not isinstance(strength, numbers.Real) or not np.isfinite(strength):
        raise TypeError(f"strength must be a number, got {describe(strength)}")
    if method == "vote" and not 0 <= strength < 1:
        raise ValueError(f"strength must be in [0, 1) for method='vote', got {strength}")
    if method == "crf" and strength < 0:
        raise ValueError(f"strength must be >= 0 for method='crf', got {strength}")
    if isinstance(crease, bool) or not isinstance(crease, numbers.Real) or not (np.isfinite(crease) and crease >= 0):
        raise ValueError(f"crease must be a finite number >= 0, got {describe(crease)}")
    if method == "none" or n_iter == 0 or strength == 0:
        return P / np.maximum(P.sum(axis=1, keepdims=True), 1e-300)
    W = walk_matrix(graph, crease_log_factor(graph, crease))
    if method == "vote":
        Q = P.copy()
        for _ in range(int(n_iter)):
            Q = (1.0 - strength) * P + strength * (W @ Q)
    else:
        logP = np.log(np.maximum(P, 1e-6))
        degree = np.diff(W.indptr).astype(np.float64)[:, None]
        Q = P
        for _ in range(int(n_iter)):
            Z = logP + strength * degree * (W @ Q)
            Z -= Z.max(axis=1, keepdims=True)
            Q = np.exp(Z)
            Q /= Q.sum(axis=1, keepdims=True)
    return Q / np.maximum(Q.sum(axis=1, keepdims=True), 1e-300)

