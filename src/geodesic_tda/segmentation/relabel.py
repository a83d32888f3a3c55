"""Relabelling whole regions of a predicted labelling.

A region is a connected component (over the edge graph) of vertices sharing a label.

* :func:`remove_islands`: small regions take the label around them;
* :func:`region_counts` and :func:`assign_regions`: each part keeps the number of regions it
  has in the training meshes (a min-cost assignment, :mod:`.assignment`);
* :func:`attach_branch_parts`: a region of a branch's label that touches no branch of that
  label takes the label around it;
* :func:`face_vote`: vertex labels the way per-face ground truth gives them;
* :func:`patch_vote`: a patch between sharp edges mostly of one label takes it throughout;
* :func:`keep_apart`: undoes the moves of such a step that join two regions of one label.
"""

from __future__ import annotations

import numbers
from typing import Any

import numpy as np
import scipy.sparse as sp
from scipy.sparse.csgraph import connected_components

from .._validation import as_class_labels, as_proba, describe
from ..datasets.labels import face_to_vertex_labels, vertex_to_face_labels
from ..geometry.crease import sharp_patches
from ..persistence import as_graph
from .assignment import assign_groups, check_counts

__all__ = [
    "face_vote",
    "patch_vote",
    "keep_apart",
    "label_components",
    "region_votes",
    "remove_islands",
    "region_counts",
    "split_regions",
    "median_region_counts",
    "assign_regions",
    "attach_branch_parts",
    "exclusive_labels",
    "merge_exclusive",
]


def face_vote(mesh: Any, proba: Any) -> np.ndarray:
    """Vertex labels the way per-face ground truth gives them: through the faces.

    Each face takes the argmax of the mean of its three corners'
    probabilities, then each vertex the label of the area-weighted majority
    of its incident faces (:func:`~geodesic_tda.datasets.face_to_vertex_labels`,
    the rule that turns a per-face labelling such as the Labeled PSB's into
    per-vertex labels). Only vertices on a predicted boundary can change: a
    vertex on the border of two parts takes the part that covers most of the
    area around it, as its true label does, where the argmax of its own
    probabilities is a near coin toss. A vertex that no face touches keeps
    its argmax.

    Parameters
    ----------
    mesh : Mesh, LabeledMesh, MeshGraph, trimesh.Trimesh or (vertices, faces)
    proba : array_like, shape (n_vertices, n_classes)

    Returns
    -------
    ndarray of int64, shape (n_vertices,)
        Indices into the columns of ``proba``.

    Examples
    --------
    >>> import numpy as np
    >>> from geodesic_tda.segmentation import face_vote
    >>> v = [[0, 0, 0], [1, 0, 0], [2, 0, 0], [0, 1, 0], [1, 1, 0], [4, 1, 0]]
    >>> f = [[0, 1, 3], [1, 4, 3], [1, 2, 4], [2, 5, 4]]    # the last face is large
    >>> P = np.array([[.9, .1], [.4, .6], [.1, .9], [.9, .1], [.6, .4], [.1, .9]])
    >>> P.argmax(axis=1).tolist(), face_vote((v, f), P).tolist()
    ([0, 1, 1, 0, 0, 1], [0, 0, 1, 0, 1, 1])
    """
    m = as_graph(mesh).mesh
    P = as_proba(proba, m.n_vertices, min_classes=1)
    own = P.argmax(axis=1).astype(np.int64)
    if m.n_faces == 0:
        return own
    faces = P[m.faces].mean(axis=1).argmax(axis=1)
    out = face_to_vertex_labels(m, faces, P.shape[1])
    return np.where(out >= 0, out, own)


def patch_vote(mesh: Any, labels: Any, *, angle: float = 20.0, min_share: float = 0.6,
               max_area: float = 0.3) -> np.ndarray:
    """Relabel whole patches between sharp edges that one label covers most of.

    The faces take the labels of their corners (the majority,
    :func:`~geodesic_tda.datasets.vertex_to_face_labels`), and the surface is cut
    into patches at the edges it bends over by more than ``angle`` degrees
    (:func:`~geodesic_tda.geometry.sharp_patches`). A patch of at most
    ``max_area`` of the surface's area whose faces of one label hold at least
    ``min_share`` of its area, but not all of it, gives that label to all its
    faces; the corners of those faces then take the area-weighted majority of
    their faces (:func:`~geodesic_tda.datasets.face_to_vertex_labels`). Every
    other vertex keeps its label. On a machined part the patches are the sides
    of its primitives (a box's faces, a bore's wall), each inside one part; a
    patch that covers much of the surface is the body, joined to its limbs by
    smooth blends, so ``max_area`` leaves it alone. Unlabelled vertices
    (``-1``) do not vote.

    Parameters
    ----------
    mesh : Mesh, LabeledMesh, MeshGraph, trimesh.Trimesh or (vertices, faces)
    labels : array_like of int, shape (n_vertices,)
        ``>= -1``.
    angle : float, default 20.0
        Degrees in ``[0, 180)``.
    min_share : float, default 0.6
        In ``(0.5, 1]``: a strict majority.
    max_area : float, default 0.3
        Fraction of the surface's area, in ``(0, 1]``.

    Returns
    -------
    ndarray of int64, shape (n_vertices,)

    Examples
    --------
    >>> from geodesic_tda.segmentation import patch_vote
    >>> v = [[0, 0, 0], [1, 0, 0], [0, 1, 0], [1, 1, 0], [2, 0, 1], [2, 1, 1], [3, 0, 1], [3, 1, 1],
    ...      [4, 0, 1], [4, 1, 1], [5, 0, 1], [5, 1, 1]]
    >>> f = [[0, 1, 2], [1, 3, 2], [1, 4, 3], [4, 5, 3], [4, 6, 5], [6, 7, 5], [6, 8, 7], [8, 9, 7],
    ...      [8, 10, 9], [10, 11, 9]]            # a flat square, a 45-degree fold, a flat strip
    >>> lab = [0, 0, 0, 0, 1, 1, 1, 0, 0, 1, 1, 1]  # 7 and 8 mislabelled: 4 of the strip's 6 faces are 1
    >>> patch_vote((v, f), lab, max_area=1).tolist()   # (the strip is most of this small surface)
    [0, 0, 0, 0, 1, 1, 1, 1, 1, 1, 1, 1]
    """
    m = as_graph(mesh).mesh
    lab = _vertex_labels(labels, m.n_vertices)
    lab = as_class_labels(lab, m.n_vertices, int(lab.max()) + 1 if lab.size else 0)  # >= -1
    for name, value, low in (("min_share", min_share, 0.5), ("max_area", max_area, 0.0)):
        if isinstance(value, bool) or not isinstance(value, numbers.Real) or not (low < value <= 1):
            raise ValueError(f"{name} must be a number in ({low}, 1], got {describe(value)}")
    patch = sharp_patches(m, angle)  # checks angle
    if m.n_faces == 0 or not (lab >= 0).any():
        return lab
    n_labels = int(lab.max()) + 1
    faces = vertex_to_face_labels(m, lab)
    area = m.face_areas()
    voting = faces >= 0
    n_patches = int(patch.max()) + 1
    cover = np.zeros((n_patches, n_labels))
    np.add.at(cover, (patch[voting], faces[voting]), area[voting])
    total = np.bincount(patch, area, n_patches)
    best = cover.argmax(axis=1)
    top = cover[np.arange(n_patches), best]
    # mixed: some face of the patch is not of its best label (counted, not by the area sums' rounding)
    mixed = np.bincount(patch, faces != best[patch], n_patches) > 0
    acts = (total > 0) & (total <= max_area * area.sum()) & (top >= min_share * total) & mixed
    if not acts.any():
        return lab
    moved = acts[patch]
    faces = np.where(moved, best[patch], faces)
    out = lab.copy()
    corners = np.unique(m.faces[moved])
    out[corners] = face_to_vertex_labels(m, faces, n_labels)[corners]
    return out


def _vertex_labels(labels: Any, n: int) -> np.ndarray:
    """``labels`` as int64, one integer label per vertex of ``n``; a TypeError or ValueError
    saying what it got otherwise."""
    lab = np.asarray(labels)
    if lab.dtype == np.bool_ or not np.issubdtype(lab.dtype, np.integer):
        raise TypeError(f"labels must be integer vertex labels, got {describe(lab)}")
    if lab.shape != (n,):
        raise ValueError(f"labels must have one label per vertex, shape ({n},), got shape {lab.shape}")
    return lab.astype(np.int64)


def _check_rounds(min_size, max_rounds) -> None:
    """The region size (a fraction of the vertices) and rounds of a relabelling, checked."""
    if isinstance(min_size, bool) or not isinstance(min_size, numbers.Real) or not 0 <= min_size < 1:
        raise ValueError(f"min_size must be a fraction of the vertex count in [0, 1), got {min_size!r}")
    if isinstance(max_rounds, bool) or not isinstance(max_rounds, numbers.Integral) or max_rounds < 0:
        raise ValueError(f"max_rounds must be an int >= 0, got {max_rounds!r}")


def label_components(edges: np.ndarray, labels: np.ndarray) -> tuple[int, np.ndarray]:
    """Connected components of the subgraph of the edges whose ends share a label."""
    n = labels.size
    same = edges[labels[edges[:, 0]] == labels[edges[:, 1]]]
    A = sp.csr_matrix((np.ones(len(same)), (same[:, 0], same[:, 1])), shape=(n, n))
    return connected_components(A, directed=False)


def region_votes(edges, lab, comp, n_comp, movable, into, n_labels):
    """For each region (``comp``: each vertex's, of ``n_comp``) that is ``movable``, the label
    most of its edges into regions marked ``into`` lead to (ties: the smaller label); -1 for
    a region that does not move or has no such edge."""
    a = np.concatenate([edges[:, 0], edges[:, 1]])
    b = np.concatenate([edges[:, 1], edges[:, 0]])
    cross = (comp[a] != comp[b]) & movable[comp[a]] & into[comp[b]]
    votes = sp.csr_matrix((np.ones(int(cross.sum())), (comp[a[cross]], lab[b[cross]])),
                          shape=(n_comp, n_labels)).toarray()
    return np.where(votes.sum(axis=1) > 0, votes.argmax(axis=1), -1)


def keep_apart(mesh: Any, before: Any, after: Any, *, min_size: float = 0.01, max_rounds: int = 10) -> np.ndarray:
    """``after``, a relabelling of ``before``, without the moves that join two regions of one label.

    A step that moves vertices at part boundaries (:func:`face_vote`, :func:`patch_vote`)
    can close a gap of a vertex or two between two regions of one label that the steps
    before it kept apart (a plier's two handles, either side of the pivot), and the
    benchmark's segments are connected regions. Where a region of ``after`` holds vertices
    of two or more regions of ``before`` of at least ``min_size * n_vertices`` vertices
    each, all with its label, the vertices of the region that moved take their labels in
    ``before`` back. This repeats until no region joins two (at most ``max_rounds`` times;
    what still joins then gets all of ``before`` back).

    Parameters
    ----------
    mesh : Mesh, LabeledMesh, MeshGraph, trimesh.Trimesh or (vertices, faces)
    before, after : array_like of int, shape (n_vertices,)
    min_size : float, default 0.01
        A region counts from this fraction of the vertices, in ``[0, 1)``.
    max_rounds : int, default 10

    Returns
    -------
    ndarray of int64, shape (n_vertices,)

    Examples
    --------
    >>> from geodesic_tda.segmentation import keep_apart
    >>> strip = ([[i, j, 0] for i in range(5) for j in range(2)],
    ...          [[2 * i, 2 * i + 2, 2 * i + 1] for i in range(4)]
    ...          + [[2 * i + 1, 2 * i + 2, 2 * i + 3] for i in range(4)])
    >>> before = [0, 0, 0, 0, 1, 1, 0, 0, 0, 0]    # two regions of 0 with 1 between
    >>> keep_apart(strip, before, [0, 0, 0, 0, 0, 1, 0, 0, 0, 0], min_size=0.2).tolist()
    [0, 0, 0, 0, 1, 1, 0, 0, 0, 0]
    """
    graph = as_graph(mesh)
    n = graph.n_vertices
    old = _vertex_labels(before, n)
    new = _vertex_labels(after, n).copy()
    _check_rounds(min_size, max_rounds)
    edges = graph.edges
    if n == 0 or edges.size == 0:
        return new
    n_old, comp_old = label_components(edges, old)
    big = np.bincount(comp_old, minlength=n_old) >= max(min_size * n, 1)
    for round_ in range(int(max_rounds) + 1):
        moved = new != old
        if not moved.any():
            break
        n_new, comp_new = label_components(edges, new)
        # the big regions of `before` whose unmoved vertices lie in each region of `after`
        keep = ~moved & big[comp_old]
        pairs = np.unique(np.column_stack([comp_new[keep], comp_old[keep]]), axis=0)
        joins = np.bincount(pairs[:, 0], minlength=n_new) >= 2
        undo = moved & joins[comp_new]
        if not undo.any():
            break
        if round_ == max_rounds:
            return old
        new[undo] = old[undo]
    return new


def remove_islands(mesh: Any, labels: Any, min_size: float = 0.01, max_rounds: int = 10) -> np.ndarray:
    """Relabel the small islands of a vertex labelling with the label around them.

    An island is a connected component (over the edge graph of ``mesh``) of
    vertices sharing one label. Every island of fewer than ``min_size *
    n_vertices`` vertices next to a large island takes the label most of
    its edges to large islands lead to (all small islands at once); this is
    repeated, so clusters of small islands are absorbed from outside, until
    no small island touches a large one, or ``max_rounds`` times. A small
    island that is a whole connected component of the mesh, or lies among
    small islands only, is kept.

    Parameters
    ----------
    mesh : Mesh, LabeledMesh, MeshGraph, trimesh.Trimesh or (vertices, faces)
    labels : array_like of int, shape (n_vertices,)
    min_size : float, default 0.01
        Fraction of the vertex count, in ``[0, 1)``; 0 changes nothing.
    max_rounds : int, default 10

    Returns
    -------
    ndarray of int64, shape (n_vertices,)

    Examples
    --------
    >>> from geodesic_tda.segmentation import remove_islands
    >>> strip = ([[i, j, 0] for i in range(5) for j in range(2)],
    ...          [[2 * i, 2 * i + 2, 2 * i + 1] for i in range(4)]
    ...          + [[2 * i + 1, 2 * i + 2, 2 * i + 3] for i in range(4)])
    >>> remove_islands(strip, [0, 0, 0, 0, 1, 0, 0, 0, 0, 0], min_size=0.2).tolist()
    [0, 0, 0, 0, 0, 0, 0, 0, 0, 0]
    """
    graph = as_graph(mesh)
    n = graph.n_vertices
    lab = _vertex_labels(labels, n)
    _check_rounds(min_size, max_rounds)
    edges = graph.edges
    if min_size == 0 or n == 0 or edges.size == 0:
        return lab
    values, lab = np.unique(lab, return_inverse=True)  # labels 0..c-1 while voting
    lab = lab.reshape(n)
    for _ in range(int(max_rounds)):
        n_comp, comp = label_components(edges, lab)
        small = np.bincount(comp, minlength=n_comp) < min_size * n
        new = region_votes(edges, lab, comp, n_comp, small, ~small, values.size)
        if not (new >= 0).any():
            break
        move = new[comp] >= 0
        lab[move] = new[comp[move]]
    return values[lab]


def region_counts(mesh: Any, labels: Any, n_classes: int, min_size: float = 0.01) -> np.ndarray:
    """How many regions each label forms: connected components (over the edge
    graph of ``mesh``) of vertices sharing a label, of at least ``min_size *
    n_vertices`` vertices. Labels are ``0 .. n_classes - 1``; ``-1`` (unlabelled)
    is not counted.

    Examples
    --------
    >>> from geodesic_tda.segmentation import region_counts
    >>> strip = ([[i, j, 0] for i in range(5) for j in range(2)],
    ...          [[2 * i, 2 * i + 2, 2 * i + 1] for i in range(4)]
    ...          + [[2 * i + 1, 2 * i + 2, 2 * i + 3] for i in range(4)])
    >>> region_counts(strip, [0, 0, 1, 1, 0, 0, 1, 1, 0, 0], 2).tolist()
    [3, 2]
    """
    graph = as_graph(mesh)
    lab = as_class_labels(labels, graph.n_vertices, n_classes)
    n_comp, comp = label_components(graph.edges, lab)
    size = np.bincount(comp, minlength=n_comp)
    label_of = np.empty(n_comp, dtype=np.int64)
    label_of[comp] = lab
    keep = (size >= min_size * lab.size) & (label_of >= 0)
    return np.bincount(label_of[keep], minlength=n_classes)


def split_regions(mesh: Any, proba: Any, counts: Any, *, min_size: float = 0.01, max_margin: float = 0.5,
                  n_steps: int = 40) -> np.ndarray:
    """Split regions of the argmax labelling where a label has fewer than it should.

    A label ``c`` with fewer regions of at least ``min_size * n_vertices`` vertices than
    ``counts[c]`` (:func:`region_counts` on training meshes) is missing a boundary: two parts
    of one label that touch through a thin band of vertices the classifier was unsure of (two
    handles of a plier meeting where the pivot was under-predicted, two lenses of a pair of
    glasses joined across the bridge). In each of its regions, largest first, the vertices
    are taken away in the order of their margin (``proba`` of ``c`` minus the next label's),
    up to ``max_margin``, until what is left falls apart into two parts of at least
    ``min_size``; then only the vertices taken away that join two such parts (the neck),
    with one ring of the region around them (so that the cut is wider than one vertex and
    the faces carry it), take their next label, and the rest keep ``c``. A region that does
    not fall apart under ``max_margin`` is left as it is.

    Parameters
    ----------
    mesh : Mesh, LabeledMesh, MeshGraph, trimesh.Trimesh or (vertices, faces)
    proba : array_like, shape (n_vertices, n_classes)
    counts : array_like of int, shape (n_classes,)
        Regions per label.
    min_size : float, default 0.01
        A part counts from this fraction of the vertices, in ``(0, 1)``.
    max_margin : float, default 0.5
        Vertices up to this margin may be taken away, in ``(0, 1]``.
    n_steps : int, default 40
        Margin thresholds tried per region.

    Returns
    -------
    ndarray of int64, shape (n_vertices,)
        A label (column of ``proba``) per vertex.

    Examples
    --------
    >>> import numpy as np
    >>> from geodesic_tda.segmentation import split_regions
    >>> strip = ([[i, j, 0] for i in range(7) for j in range(2)],
    ...          [[2 * i, 2 * i + 2, 2 * i + 1] for i in range(6)]
    ...          + [[2 * i + 1, 2 * i + 2, 2 * i + 3] for i in range(6)])
    >>> P = np.array([[0.9, 0.1]] * 6 + [[0.55, 0.45]] * 2 + [[0.9, 0.1]] * 6)   # a neck in the middle
    >>> split_regions(strip, P, [2, 1], min_size=0.2).tolist()  # label 0 should be two regions: cut, with a ring
    [0, 0, 0, 0, 1, 1, 1, 1, 1, 1, 0, 0, 0, 0]
    """
    graph = as_graph(mesh)
    n = graph.n_vertices
    P = as_proba(proba, n, min_classes=1)
    cap = check_counts(P, counts, 0.0)
    for name, value, low, high in (("min_size", min_size, 0.0, 1.0), ("max_margin", max_margin, 0.0, 1.0)):
        if isinstance(value, bool) or not isinstance(value, numbers.Real) or not low < value <= high or \
                (name == "min_size" and value == 1.0):
            raise ValueError(f"{name} must be a number in ({low:g}, {high:g}{')' if name == 'min_size' else ']'}, "
                             f"got {describe(value)}")
    if isinstance(n_steps, bool) or not isinstance(n_steps, numbers.Integral) or n_steps < 1:
        raise ValueError(f"n_steps must be an int >= 1, got {describe(n_steps)}")
    lab = P.argmax(axis=1).astype(np.int64)
    edges = graph.edges
    if n == 0 or edges.size == 0 or P.shape[1] < 2:
        return lab
    rows = np.arange(n)
    top2 = np.argsort(-P, axis=1, kind="stable")[:, :2]
    least = min_size * n
    for _ in range(int(cap.sum()) + 1):  # each round adds a region, or stops
        second = np.where(top2[:, 0] == lab, top2[:, 1], top2[:, 0])
        margin = P[rows, lab] - P[rows, second]
        n_comp, comp = label_components(edges, lab)
        size = np.bincount(comp, minlength=n_comp)
        label_of = np.zeros(n_comp, dtype=np.int64)
        label_of[comp] = lab
        have = np.bincount(label_of[size >= least], minlength=P.shape[1])
        short = np.flatnonzero(have < cap)
        cut = None
        for r in np.argsort(-size, kind="stable"):
            if size[r] < 2 * least:
                break
            if label_of[r] not in short:
                continue
            cut = _neck(edges, comp == r, margin, least, max_margin, n_steps)
            if cut is not None:
                break
        if cut is None:
            break
        lab[cut] = second[cut]
    return lab


def _neck(edges, region, margin, least, max_margin, n_steps):
    """The vertices of ``region`` that, taken away in the order of their margin, leave it in
    two or more parts of at least ``least`` vertices: only those that join such parts, and
    the region's vertices next to them; None if no threshold up to ``max_margin`` splits it."""
    inside = edges[region[edges[:, 0]] & region[edges[:, 1]]]
    values = margin[region]
    top = min(float(max_margin), float(values.max()))
    for t in np.unique(np.quantile(values[values <= top], np.linspace(0, 1, n_steps + 1)[1:])) if \
            (values <= top).any() else []:
        taken = region & (margin <= t)
        kept = region & ~taken
        keep_edges = inside[kept[inside[:, 0]] & kept[inside[:, 1]]]
        n_part, part = _components(keep_edges, kept)
        sizes = np.bincount(part[kept], minlength=n_part)
        big = sizes >= least
        if big.sum() < 2:
            continue
        # the taken vertices, in their own connected pieces; a piece is a neck when it touches
        # two big parts
        taken_edges = inside[taken[inside[:, 0]] & taken[inside[:, 1]]]
        n_piece, piece = _components(taken_edges, taken)
        a, b = np.concatenate([inside[:, 0], inside[:, 1]]), np.concatenate([inside[:, 1], inside[:, 0]])
        touch = taken[a] & kept[b] & big[np.maximum(part[b], 0)]
        pairs = np.unique(np.column_stack([piece[a[touch]], part[b[touch]]]), axis=0)
        necks = np.flatnonzero(np.bincount(pairs[:, 0], minlength=n_piece) >= 2)
        neck = taken & np.isin(piece, necks)
        # and one ring more inside the region (the ends of its edges at the neck), so that the
        # cut is wider than one vertex: faces (the face vote, face-based scores) carry it
        cut = neck.copy()
        cut[inside[neck[inside[:, 0]] | neck[inside[:, 1]]].ravel()] = True
        return cut
    return None


def _components(edges, members):
    """Connected components of the vertices ``members`` over ``edges`` (a component index
    per vertex, -1 outside)."""
    n = members.size
    A = sp.csr_matrix((np.ones(len(edges)), (edges[:, 0], edges[:, 1])), shape=(n, n))
    n_comp, comp = connected_components(A, directed=False)
    out = np.full(n, -1, dtype=np.int64)
    ids, out[members] = np.unique(comp[members], return_inverse=True)
    return ids.size, out


def median_region_counts(meshes: list, labels: list, n_classes: int) -> np.ndarray:
    """The median over ``meshes`` of each class's :func:`region_counts` (class indices
    ``labels``, ``-1`` unlabelled), rounded half up: the counts :func:`assign_regions` keeps."""
    counts = [region_counts(m, y, n_classes) for m, y in zip(meshes, labels)]
    return np.floor(np.median(counts, axis=0) + 0.5).astype(np.int64)


def assign_regions(mesh: Any, proba: Any, counts: Any, *, penalty: float = 2.0) -> np.ndarray:
    """Relabel the regions of the argmax labelling so that each part keeps the
    number of regions it should have.

    The regions (connected components of vertices sharing the argmax label
    of ``proba``) get one label each by a minimum-cost assignment (Hungarian
    method): giving label ``c`` to region ``r`` costs ``-sum log proba[v, c]``
    over its vertices; label ``c`` takes ``counts[c]`` regions at that cost,
    any further ones at ``penalty`` more per vertex. So two fingers predicted
    as the same finger, where the training hands had that finger once, are
    split between it and the likeliest part left over.

    Parameters
    ----------
    mesh : Mesh, LabeledMesh, MeshGraph, trimesh.Trimesh or (vertices, faces)
    proba : array_like, shape (n_vertices, n_classes)
    counts : array_like of int, shape (n_classes,)
        Regions per label (:func:`region_counts` on training meshes).
    penalty : float, default 2.0
        Nats per vertex for a region beyond its label's count.

    Returns
    -------
    ndarray of int64, shape (n_vertices,)
        A label (column of ``proba``) per vertex.

    Examples
    --------
    >>> import numpy as np
    >>> from geodesic_tda.segmentation import assign_regions
    >>> strip = ([[i, j, 0] for i in range(5) for j in range(2)],
    ...          [[2 * i, 2 * i + 2, 2 * i + 1] for i in range(4)]
    ...          + [[2 * i + 1, 2 * i + 2, 2 * i + 3] for i in range(4)])
    >>> P = np.array([[0.9, 0.1]] * 4 + [[0.2, 0.8]] * 2 + [[0.6, 0.4]] * 4)
    >>> assign_regions(strip, P, [1, 1]).tolist()  # two label-0 ends, 0 allowed once
    [0, 0, 0, 0, 1, 1, 1, 1, 1, 1]
    """
    graph = as_graph(mesh)
    P = as_proba(proba, graph.n_vertices)
    cap = check_counts(P, counts, penalty)
    lab = P.argmax(axis=1)
    if lab.size == 0:
        return lab.astype(np.int64)
    n_comp, comp = label_components(graph.edges, lab)
    return assign_groups(P, comp, n_comp, cap, penalty)[comp]


def _int_array(x, size, low, message):
    """``x`` as an integer array of shape ``(size,)`` with values ``>= low``, or a ValueError
    ``message`` saying what it got."""
    a = np.asarray(x)
    if a.dtype == np.bool_ or not np.issubdtype(a.dtype, np.integer) or a.shape != (size,) or \
            (a.size and a.min() < low):
        raise ValueError(f"{message}, got {describe(a)}")
    return a


def attach_branch_parts(mesh: Any, labels: Any, branch: Any, branch_labels: Any, *, max_rounds: int = 3) -> np.ndarray:
    """Relabel the regions of a branch's part that lie apart from every branch of that part.

    Where each branch of the shape has one part (:func:`assign_branches`), a
    region of vertices sharing a branch's label (a connected component of the
    labelling) that holds no vertex of a branch with that label is detached
    from the part: a patch of the middle finger's label at the base of the
    ring finger. Every such region takes the label most of its boundary edges
    lead to (all at once), ``max_rounds`` times or until none is left; a
    region with no boundary (a whole component of the mesh) is kept.

    Parameters
    ----------
    mesh : Mesh, LabeledMesh, MeshGraph, trimesh.Trimesh or (vertices, faces)
    labels : array_like of int, shape (n_vertices,)
        Labels ``>= 0``.
    branch : array_like of int, shape (n_vertices,)
        Each vertex's branch ``0 .. k-1``, ``-1`` for none
        (:func:`~geodesic_tda.branches.branch_of`).
    branch_labels : array_like of int, shape (k,)
        The label of each branch.
    max_rounds : int, default 3

    Returns
    -------
    ndarray of int64, shape (n_vertices,)

    Examples
    --------
    >>> from geodesic_tda.segmentation import attach_branch_parts
    >>> strip = ([[i, j, 0] for i in range(5) for j in range(2)],
    ...          [[2 * i, 2 * i + 2, 2 * i + 1] for i in range(4)]
    ...          + [[2 * i + 1, 2 * i + 2, 2 * i + 3] for i in range(4)])
    >>> branch = [0, 0, -1, -1, -1, -1, -1, -1, 1, 1]    # two branches at the ends
    >>> labels = [1, 1, 0, 0, 2, 2, 0, 0, 2, 2]          # a patch of branch 1's label in the middle
    >>> attach_branch_parts(strip, labels, branch, [1, 2]).tolist()
    [1, 1, 0, 0, 0, 0, 0, 0, 2, 2]
    """
    graph = as_graph(mesh)
    n = graph.n_vertices
    lab = _int_array(labels, n, 0, f"labels must be {n} integer labels >= 0 (one per vertex)")
    br = _int_array(branch, n, -1, f"branch must be {n} integer branch indices >= -1 (one per vertex)")
    k = int(br.max()) + 1 if br.size else 0
    own = _int_array(branch_labels, k, 0, f"branch_labels must be {k} integer labels >= 0 (one per branch)")
    if isinstance(max_rounds, bool) or not isinstance(max_rounds, numbers.Integral) or max_rounds < 0:
        raise ValueError(f"max_rounds must be an int >= 0, got {max_rounds!r}")
    lab = lab.astype(np.int64)
    if k == 0:
        return lab
    edges = graph.edges
    n_labels = int(max(lab.max(), own.max())) + 1
    branch_part = np.zeros(n_labels, dtype=bool)
    branch_part[own] = True
    inside = br >= 0
    for _ in range(int(max_rounds)):
        n_comp, comp = label_components(edges, lab)
        comp_label = np.zeros(n_comp, dtype=np.int64)
        comp_label[comp] = lab
        # a region is attached when one of its vertices lies on a branch of its own label
        attached = np.zeros(n_comp, dtype=bool)
        mine = inside & (own[np.maximum(br, 0)] == lab)
        attached[comp[mine]] = True
        stray = branch_part[comp_label] & ~attached
        new = region_votes(edges, lab, comp, n_comp, stray, np.ones(n_comp, dtype=bool), n_labels)
        if not (new >= 0).any():
            break
        lab = np.where(new[comp] >= 0, new[comp], lab)
    return lab


def exclusive_labels(labels: list, n_classes: int) -> np.ndarray:
    """Which pairs of classes never occur on one mesh: ``(n_classes, n_classes)`` bool,
    True for ``c != d`` both labelling some mesh of ``labels`` but never the same one.

    Such classes are, as far as the training meshes tell, other names for one part (a
    mechanical part's body annotated ``bigbox`` on some meshes and ``bigcylinder`` on
    others), which :func:`merge_exclusive` reads.

    Parameters
    ----------
    labels : list of array_like of int
        Per mesh, a class index per vertex (``-1`` unlabelled).
    n_classes : int

    Examples
    --------
    >>> from geodesic_tda.segmentation import exclusive_labels
    >>> exclusive_labels([[0, 0, 1], [0, 2, 2], [0, 1, -1]], 3).astype(int).tolist()
    [[0, 0, 0], [0, 0, 1], [0, 1, 0]]
    """
    if isinstance(n_classes, bool) or not isinstance(n_classes, numbers.Integral) or n_classes < 1:
        raise ValueError(f"n_classes must be an int >= 1, got {describe(n_classes)}")
    present = np.zeros((len(labels), int(n_classes)), dtype=bool)
    for i, y in enumerate(labels):
        y = np.asarray(y)
        if y.ndim != 1 or not (np.issubdtype(y.dtype, np.integer) or y.size == 0):
            raise ValueError(f"labels[{i}] must be a 1-d array of class indices, got {describe(y)}")
        y = as_class_labels(y, y.shape[0], int(n_classes))
        present[i, y[y >= 0]] = True
    seen = present.any(axis=0)
    together = (present.T.astype(np.int64) @ present.astype(np.int64)) > 0
    return ~together & seen[:, None] & seen[None, :]


def merge_exclusive(proba: Any, exclusive: Any) -> np.ndarray:
    """Probabilities with each class that has an exclusive class (:func:`exclusive_labels`)
    of more probability mass over the mesh folded into the largest such one.

    The mesh is predicted as one of the training meshes' annotations: a class never seen
    beside another on a training mesh is not predicted beside it. Classes are taken in
    increasing order of their total probability over the vertices; a class with an
    exclusive, still unmerged class of larger mass gives its column to the largest of them
    (ties: the lower index) and is zero from then on. Rows keep their sums.

    Parameters
    ----------
    proba : array_like, shape (n_vertices, n_classes)
    exclusive : array_like of bool, shape (n_classes, n_classes)

    Returns
    -------
    ndarray of float64, shape (n_vertices, n_classes)

    Examples
    --------
    >>> import numpy as np
    >>> from geodesic_tda.segmentation import merge_exclusive
    >>> P = np.array([[0.5, 0.3, 0.2], [0.2, 0.1, 0.7], [0.6, 0.3, 0.1]])
    >>> ex = np.array([[0, 0, 0], [0, 0, 1], [0, 1, 0]], dtype=bool)   # 1 and 2 never together
    >>> merge_exclusive(P, ex).round(2).tolist()   # class 2 has more mass: class 1 folds into it
    [[0.5, 0.0, 0.5], [0.2, 0.0, 0.8], [0.6, 0.0, 0.4]]
    """
    P = np.asarray(proba)
    P = as_proba(P, P.shape[0] if P.ndim == 2 else -1, min_classes=1).copy()
    k = P.shape[1]
    ex = np.asarray(exclusive)
    if ex.dtype != np.bool_ or ex.shape != (k, k):
        raise ValueError(f"exclusive must be a ({k}, {k}) bool array (one row and column per class of proba), "
                         f"got {describe(exclusive)}")
    mass = P.sum(axis=0)
    active = np.ones(k, dtype=bool)
    for c in np.argsort(mass, kind="stable"):
        into = np.flatnonzero(ex[c] & active & (mass > mass[c]))
        if into.size:
            d = into[np.argmax(mass[into])]
            P[:, d] += P[:, c]
            P[:, c] = 0.0
            mass[d] += mass[c]
            mass[c] = 0.0
            active[c] = False
    return P
