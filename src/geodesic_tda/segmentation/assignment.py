"""Min-cost assignment of labels to groups of vertices: regions, and the shape's branches.

A group of vertices (a region of one predicted label, a branch of the shape) takes one
label; label ``c`` may take ``counts[c]`` groups at a cost of ``-sum log proba[v, c]``
over the group's vertices, further ones at a penalty per vertex; the Hungarian method
(``scipy.optimize.linear_sum_assignment``) finds the cheapest labelling
(:func:`assign_groups`). For branches, :func:`assign_branches` adds where the branches sit
around the trunk (:func:`branch_layout_model` of training meshes) and searches the
labellings exhaustively within a budget.
"""

from __future__ import annotations

import numbers
from typing import Any

import numpy as np

from .._validation import as_class_labels, as_proba, describe
from ..geometry.branches import branch_layout, branch_of
from ..persistence import as_graph

__all__ = [
    "BRANCH_PURITY",
    "UNSEEN_PAIR_Z",
    "BRANCH_PENALTY",
    "BRANCH_PERSISTENCE",
    "check_counts",
    "assign_groups",
    "group_costs",
    "assign_groups_from_cost",
    "branch_summary",
    "branch_counts",
    "branch_layout_model",
    "layout_model",
    "branch_model",
    "assign_branches",
    "branch_assignment",
]


#: ``assign_branches`` acts when the training meshes' branches are at least this pure.
BRANCH_PURITY = 0.95


#: In the layout term of ``assign_branches``, two branches whose labels were never seen
#: together cost as much as a pair lying this many standard deviations off.
UNSEEN_PAIR_Z = 3.0
#: The segmenter's branch assignment: nats per vertex of a branch beyond its label's count.
BRANCH_PENALTY = 2.0
#: The segmenter's branches: the persistence threshold of :func:`~geodesic_tda.geometry.branch_of`.
BRANCH_PERSISTENCE = 0.05


def check_counts(P, counts, penalty):
    """``counts`` checked as ``P.shape[1]`` ints >= 0 (groups per label), and ``penalty`` as a
    number >= 0; returns the counts."""
    cap = np.asarray(counts)
    if cap.shape != (P.shape[1],) or not np.issubdtype(cap.dtype, np.integer) or (cap < 0).any():
        raise ValueError(f"counts must be {P.shape[1]} ints >= 0 (regions per label), got {describe(cap)}")
    if isinstance(penalty, bool) or not isinstance(penalty, numbers.Real) or not penalty >= 0:
        raise ValueError(f"penalty must be a number >= 0, got {penalty!r}")
    return cap


def assign_groups(P, group, n_groups, cap, penalty):
    """A label for each group ``0..n_groups-1`` of vertices (``group``: each vertex's, -1 for
    none), by the min-cost assignment of :func:`assign_regions`: label ``c`` to group ``g``
    costs ``-sum log P[v, c]`` over its vertices; ``cap[c]`` groups per label at that cost,
    more at ``penalty`` per vertex."""
    return assign_groups_from_cost(*group_costs(P, group, n_groups), cap, penalty)


def group_costs(P, group, n_groups):
    """``(cost, size)``: each group's ``-sum log P`` per label and its vertex count."""
    inside = group >= 0
    cost = np.zeros((n_groups, P.shape[1]))
    np.add.at(cost, group[inside], -np.log(np.maximum(P[inside], 1e-12)))
    return cost, np.bincount(group[inside], minlength=n_groups).astype(np.float64)


def assign_groups_from_cost(cost, size, cap, penalty):
    """:func:`assign_groups` from each group's cost per label and size."""
    from scipy.optimize import linear_sum_assignment

    n_groups, n_labels = cost.shape
    # columns: each label's counted slots, then n_groups overflow slots each (enough for any assignment)
    slots = np.concatenate([np.repeat(np.arange(n_labels), cap),
                            np.repeat(np.arange(n_labels), n_groups)])
    extra = np.concatenate([np.zeros(int(cap.sum())), np.ones(n_labels * n_groups)])
    matrix = cost[:, slots] + penalty * size[:, None] * extra[None, :]
    rows, cols = linear_sum_assignment(matrix)
    new = np.empty(n_groups, dtype=np.int64)
    new[rows] = slots[cols]
    return new


def branch_summary(graph, lab, n_classes, persistence):
    """(branch labelling, its base distances, each branch's majority class or -1, purity)."""
    branch, dist = branch_layout(graph, persistence=persistence)
    keep = (branch >= 0) & (lab >= 0)
    table = np.zeros((int(branch.max()) + 1 if branch.size else 0, n_classes), dtype=np.int64)
    np.add.at(table, (branch[keep], lab[keep]), 1)
    seen = table.sum(axis=1) > 0
    major = np.where(seen, table.argmax(axis=1), -1)
    purity = float(table.max(axis=1).sum() / table.sum()) if table.sum() else 0.0
    return branch, dist, major, purity


def branch_counts(mesh: Any, labels: Any, n_classes: int, *, persistence: float = 0.05) -> tuple[np.ndarray, float]:
    """How many branches of the shape (:func:`~geodesic_tda.geometry.branch_of`) each label
    is the majority of, and how pure the branches are: the fraction of branch vertices
    (``-1`` labels left out) whose label is their branch's majority.

    Returns
    -------
    counts : ndarray of int64, shape (n_classes,)
    purity : float
        1 when every branch is one part (fingers of a hand); about 0.5 on bodies, whose
        limbs hold several parts.
    """
    graph = as_graph(mesh)
    lab = as_class_labels(labels, graph.n_vertices, n_classes)
    _, _, major, purity = branch_summary(graph, lab, n_classes, persistence)
    return np.bincount(major[major >= 0], minlength=n_classes).astype(np.int64), purity


def branch_layout_model(meshes: Any, labels: Any, n_classes: int, *, persistence: float = 0.05,
                        spread: float = 0.1) -> np.ndarray:
    """How far apart the branches of each pair of labels lie, learnt from labelled meshes.

    For each mesh, each branch takes its majority label and each pair of
    branches gives the distance between their bases
    (:func:`~geodesic_tda.geometry.branch_layout`: geodesic, over the
    mesh's median base distance). For labels ``a`` and ``b`` the model holds
    the mean of those distances over every mesh and pair of branches
    labelled ``a`` and ``b``, and their standard deviation, at least
    ``spread`` times the mean (one hand does not tell how much another
    varies).

    Parameters
    ----------
    meshes : list of Mesh, LabeledMesh, MeshGraph, trimesh.Trimesh or (vertices, faces)
    labels : list of array_like of int
        Per-vertex labels ``0 .. n_classes-1`` of each mesh (``-1`` for none).
    n_classes : int
    persistence : float, default 0.05
    spread : float, default 0.1

    Returns
    -------
    ndarray of float64, shape (2, n_classes, n_classes)
        The means and standard deviations, symmetric; NaN for pairs never seen.
    """
    if len(meshes) != len(labels):
        raise ValueError(f"meshes and labels must have the same length, got {len(meshes)} and {len(labels)}")
    if isinstance(spread, bool) or not isinstance(spread, numbers.Real) or not spread > 0:
        raise ValueError(f"spread must be a number > 0, got {spread!r}")
    summaries = []
    for m, y in zip(meshes, labels):
        graph = as_graph(m)
        summaries.append(branch_summary(graph, as_class_labels(y, graph.n_vertices, n_classes),
                                         n_classes, persistence))
    return layout_model([(d, major) for _, d, major, _ in summaries], n_classes, spread)


def branch_model(meshes: list, labels: list, n_classes: int, *,
                 persistence: float = BRANCH_PERSISTENCE) -> tuple[np.ndarray, float, np.ndarray]:
    """What :func:`assign_branches` learns from labelled ``meshes`` (class indices
    ``labels``, ``-1`` unlabelled): the median over meshes of the branches each class is
    the majority of (rounded half up), the mean purity of the branches (:func:`branch_counts`)
    and :func:`branch_layout_model`."""
    summaries = [branch_summary(as_graph(m), y, n_classes, persistence) for m, y in zip(meshes, labels)]
    counts = [np.bincount(major[major >= 0], minlength=n_classes) for _, _, major, _ in summaries]
    median = np.floor(np.median(counts, axis=0) + 0.5).astype(np.int64)
    purity = float(np.mean([p for _, _, _, p in summaries]))
    return median, purity, layout_model([(d, major) for _, d, major, _ in summaries], n_classes)


def layout_model(layouts, n_classes, spread=0.1):
    """:func:`branch_layout_model` from each mesh's (base distances, majority class per branch)."""
    total = np.zeros((n_classes, n_classes))
    square = np.zeros((n_classes, n_classes))
    count = np.zeros((n_classes, n_classes))
    for d, major in layouts:
        i, j = np.triu_indices(major.size, 1)
        ok = (major[i] >= 0) & (major[j] >= 0) & np.isfinite(d[i, j])
        a, b, v = major[i[ok]], major[j[ok]], d[i[ok], j[ok]]
        flat = np.minimum(a, b) * n_classes + np.maximum(a, b)  # upper triangle, mirrored below
        np.add.at(total.reshape(-1), flat, v)
        np.add.at(square.reshape(-1), flat, v * v)
        np.add.at(count.reshape(-1), flat, 1.0)
    for t in (total, square, count):
        t += np.triu(t, 1).T
    with np.errstate(invalid="ignore", divide="ignore"):
        mean = total / count
        std = np.sqrt(np.maximum(square / count - mean * mean, 0.0))
    std = np.maximum(std, np.maximum(spread * mean, 1e-9))
    return np.stack([mean, std])


def _check_layout(layout, n_classes, weight):
    L = np.asarray(layout, dtype=np.float64)
    if L.shape != (2, n_classes, n_classes):
        raise ValueError(f"layout must be a (2, {n_classes}, {n_classes}) array (branch_layout_model), "
                         f"got {describe(layout)}")
    seen = np.isfinite(L[0])
    if (np.isfinite(L[1]) != seen).any() or (L[1][seen] <= 0).any() or (L[0][seen] < 0).any():
        raise ValueError("layout must hold means >= 0 and standard deviations > 0, NaN in both for unseen pairs")
    if isinstance(weight, bool) or not isinstance(weight, numbers.Real) or not (np.isfinite(weight) and weight >= 0):
        raise ValueError(f"layout_weight must be a finite number >= 0, got {weight!r}")
    return L


def _layout_search(U, size, cap, penalty, dist, layout, weight, budget=50_000):
    """The labelling of the branches (rows of ``U``: ``-sum log p`` per label) of least
    unary + overflow + layout cost, over every labelling drawn from each branch's ``k``
    cheapest labels, ``k`` as large as ``budget`` labellings allow; the assignment
    without the layout term is a candidate too, so the result never costs more than it."""
    nb, n_classes = U.shape
    hung = assign_groups_from_cost(U, size, cap, penalty)
    k = 1
    while k < n_classes and (k + 1) ** nb <= budget:
        k += 1
    cand = np.argsort(U, axis=1, kind="stable")[:, :k]
    combos = np.indices((k,) * nb).reshape(nb, -1).T
    lab = np.vstack([cand[np.arange(nb), combos], hung[None, :]])
    cost = _labelling_cost(lab, U, size, cap, penalty, dist, layout, weight)
    return lab[int(np.argmin(cost))]


def _labelling_cost(lab, U, size, cap, penalty, dist, layout, weight):
    """Cost of each row of ``lab`` (a label per branch): ``sum U``, ``penalty`` per vertex of
    the smallest branches beyond each label's ``cap``, and ``weight`` times the mean branch
    size times ``sum log(1 + z^2 / 2)`` over pairs of branches with ``z`` the base distance's
    deviation from the layout's mean for their labels in standard deviations (``UNSEEN_PAIR_Z``
    for labels never seen together)."""
    nb = U.shape[0]
    rows = np.arange(nb)[None, :]
    cost = U[rows, lab].sum(axis=1)
    for c in np.flatnonzero(cap < nb):
        on = lab == c
        excess = on.sum(axis=1) - cap[c]
        if not (excess > 0).any():
            continue
        sizes = np.where(on, size[None, :], 0.0)
        largest = np.sort(sizes, axis=1)[:, ::-1]  # label c's branches first, largest first
        kept = largest[:, :cap[c]].sum(axis=1)  # cap[c] branches at no penalty, the largest
        cost += np.where(excess > 0, penalty * (sizes.sum(axis=1) - kept), 0.0)
    if weight > 0 and nb > 1:
        mean, std = layout
        scale = weight * float(size.mean())
        for i, j in zip(*np.triu_indices(nb, 1)):
            if not np.isfinite(dist[i, j]):
                continue
            mu, sd = mean[lab[:, i], lab[:, j]], std[lab[:, i], lab[:, j]]
            ok = np.isfinite(mu)
            z = np.where(ok, (dist[i, j] - np.where(ok, mu, 0.0)) / np.where(ok, sd, 1.0), UNSEEN_PAIR_Z)
            cost += scale * np.log1p(0.5 * z * z)
    return cost


def assign_branches(mesh: Any, proba: Any, counts: Any, *, layout: Any = None, layout_weight: float = 0.2,
                    penalty: float = 2.0, persistence: float = 0.05) -> np.ndarray:
    """One label per branch of the shape, by the assignment of :func:`assign_regions`.

    The branches (:func:`~geodesic_tda.geometry.branch_of`: the fingers of a hand
    above where they meet, seen from the shape's centre) take one label each, label
    ``c`` at most ``counts[c]`` of them at ``-sum log proba`` over their vertices, more
    at ``penalty`` nats per vertex; the trunk keeps the argmax. Where every branch is
    one part, this settles which finger is which as a whole: two fingers cannot both
    be the thumb.

    With a ``layout`` (:func:`branch_layout_model` of training meshes), the labelling
    must also put the branches where the training meshes had them: each pair of
    branches adds ``layout_weight`` times the mean branch size (in vertices) times
    ``log(1 + z^2 / 2)``, ``z`` the deviation of their base distance
    (:func:`~geodesic_tda.geometry.branch_layout`) from the layout's mean for their
    labels, in its standard deviations (a robust cost: one odd pair cannot outweigh
    the rest; labels never seen together count as ``UNSEEN_PAIR_Z`` = 3 deviations). So a finger between the middle and the little finger is the ring
    finger even where the classifier's probabilities say index. The search is exact
    over every labelling when ``n_classes ** n_branches`` is at most 50,000 (a hand:
    6 ** 6 = 46,656); beyond, each branch's candidates are its cheapest labels, as many as
    fit in that budget, and the plain assignment is always a candidate.

    Returns
    -------
    ndarray of int64, shape (n_vertices,)
        A label (column of ``proba``) per vertex.
    """
    graph = as_graph(mesh)
    P = as_proba(proba, graph.n_vertices)
    return branch_assignment(graph, P, counts, layout, layout_weight, penalty, persistence)[0]


def branch_assignment(graph, P, counts, layout, layout_weight, penalty, persistence):
    """(:func:`assign_branches`' labels, the branch of each vertex, the label of each branch)."""
    cap = check_counts(P, counts, penalty)
    lab = P.argmax(axis=1).astype(np.int64)
    if layout is None:
        branch = branch_of(graph, persistence=persistence)
    else:
        model = _check_layout(layout, P.shape[1], layout_weight)
        branch, dist = branch_layout(graph, persistence=persistence)
    if not (branch >= 0).any():
        return lab, branch, np.zeros(0, dtype=np.int64)
    nb = int(branch.max()) + 1
    inside = branch >= 0
    U, size = group_costs(P, branch, nb)
    if layout is None or layout_weight == 0:
        new = assign_groups_from_cost(U, size, cap, penalty)
    else:
        new = _layout_search(U, size, cap, penalty, dist, model, float(layout_weight))
    return np.where(inside, new[np.maximum(branch, 0)], lab), branch, new

