"""What the segmenter's classifier sees: each vertex's feature row, and its named layout.

A feature row is the vectorized signature (the ``vectorizer``, default
:func:`default_vectorizer`) beside the vertex's own columns, in this order, each group
when it is on:

* ``"profile"``: the distance profile, quantiles and mean of the geodesic distance from the
  vertex over the surface (:meth:`~geodesic_tda.MeshGraph.distance_profile`, divided by the
  mesh's scale);
* ``"local_shape"``: thickness and local PCA (:func:`~geodesic_tda.geometry.local_shape_features`);
* ``"frame"``: coordinates in the principal frame (:func:`~geodesic_tda.geometry.frame_features`);
* ``"mesh_frame"``: position and outward normal in the mesh's own axes
  (:func:`~geodesic_tda.geometry.mesh_frame_features`);
* ``"branches"``: the branch the vertex is on (:func:`~geodesic_tda.geometry.branch_features`);

then the same block averaged over growing neighbourhoods of the vertex, once per scale.
:class:`FeatureLayout` names the column groups, so code that needs a group (the frame
alignment) finds it by name. :class:`PreparedMesh` carries a mesh's graph, its normalized
signatures and their per-vertex columns between the segmenter's stages.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np
from sklearn.pipeline import FeatureUnion, make_pipeline

from ..diagrams import DiagramSet
from ..geometry.branches import BRANCH_NAMES, branch_features
from ..geometry.scale import mesh_scale
from ..geometry.shape import (
    frame_features,
    local_shape_features,
    local_shape_names,
    mesh_frame_features,
)
from ..persistence import MeshGraph
from ..vectorize import DiagramSelector, Landscape, PersistentPoints

__all__ = [
    "majority_labels",
    "default_vectorizer",
    "FeatureLayout",
    "PreparedMesh",
    "COLUMN_GROUPS",
    "profile_weight_values",
    "vertex_columns",
    "sampled_averages",
]

#: The per-vertex column groups, in the order they follow the vectorized signature.
COLUMN_GROUPS = ("profile", "local_shape", "frame", "mesh_frame", "branches")


def default_vectorizer() -> FeatureUnion:
    """The vectorizer :class:`VertexSegmenter` uses by default.

    The union of :class:`PersistentPoints` (``n_points=10``: the eccentricity
    and the ten most persistent points) and the first 5 persistence
    landscapes at resolution 50 of the finite points
    (``DiagramSelector(use=True)`` then :class:`~geodesic_tda.vectorize.Landscape`),
    the best combination of the benchmark's grid.
    """
    return FeatureUnion([
        ("points", PersistentPoints(n_points=10)),
        ("landscape", make_pipeline(DiagramSelector(use=True), Landscape(num_landscapes=5, resolution=50))),
    ])



@dataclass(frozen=True)
class FeatureLayout:
    """The column groups of a feature row: ``groups`` is ``((name, width), ...)`` of the
    vertex's own block (``"signature"`` first, then the :data:`COLUMN_GROUPS` that are on),
    repeated ``1 + n_scales`` times: the block itself, then its average over each
    neighbourhood scale.

    Examples
    --------
    >>> from geodesic_tda.segmentation.features import FeatureLayout
    >>> lay = FeatureLayout((("signature", 3), ("frame", 4)), n_scales=1)
    >>> lay.width, lay.n_features, lay.columns("frame", scale=1).tolist()
    (7, 14, [10, 11, 12, 13])
    """

    groups: tuple
    n_scales: int = 0

    @property
    def width(self) -> int:
        """Columns of one block."""
        return int(sum(w for _, w in self.groups))

    @property
    def n_features(self) -> int:
        """Columns of the whole row."""
        return self.width * (1 + self.n_scales)

    def names(self) -> tuple:
        """The group names of one block, in order."""
        return tuple(name for name, _ in self.groups)

    def columns(self, name: str, scale: int = 0) -> np.ndarray:
        """Column indices of group ``name`` in block ``scale`` (0: the vertex's own values)."""
        start = 0
        for group, w in self.groups:
            if group == name:
                return np.arange(w) + start + scale * self.width
            start += w
        raise KeyError(f"no column group {name!r} in this layout (groups: {', '.join(self.names())})")


@dataclass(frozen=True)
class PreparedMesh:
    """A mesh ready for a segmenter's feature stage.

    Attributes
    ----------
    graph : MeshGraph or None
        The mesh's graph; None only where no stage needs the mesh.
    signatures : DiagramSet
        Normalized signatures of ``signatures.basepoints`` (metadata ``normalize``, ``scale``).
    columns : ndarray of shape (len(signatures), c), or None
        The per-vertex columns of those basepoints (the groups of :data:`COLUMN_GROUPS`
        that are on), None when none is.
    groups : tuple of (str, int)
        The names and widths of the column groups, in order.
    source : MeshGraph or None
        When the segmenter worked on a decimated copy of a big mesh (its ``max_vertices``):
        the graph of the mesh itself; ``graph`` is then the copy's.
    vertex_map : ndarray of int64, or None
        With ``source``: the vertex of the copy each vertex of the mesh went to. Without
        (the segmenter's ``signature_budget``: a sample of the vertices signed): the row of
        each vertex's nearest signed vertex.
    operators : dict
        Operators a segmenter set up on this mesh (the neighbourhood averages' factorized
        systems), kept for the next use; not part of the data (not compared, not copied by
        :meth:`subset`).
    """

    graph: MeshGraph | None
    signatures: DiagramSet
    columns: np.ndarray | None = None
    groups: tuple = ()
    source: MeshGraph | None = None
    vertex_map: np.ndarray | None = field(default=None, compare=False)
    operators: dict = field(default_factory=dict, compare=False, repr=False)

    @property
    def mesh_graph(self) -> MeshGraph | None:
        """The graph of the mesh itself: ``source`` when the rows are of a decimated copy."""
        return self.graph if self.source is None else self.source

    @property
    def sampled(self) -> bool:
        """Whether the rows are a sample of the mesh's own vertices, ``vertex_map`` giving
        each vertex its nearest one."""
        return self.source is None and self.vertex_map is not None

    @property
    def covers_mesh(self) -> bool:
        """Whether the rows stand for every vertex of the mesh: :attr:`complete`, or
        :attr:`sampled` (each vertex through its nearest signed vertex)."""
        return self.complete or (self.sampled and self.graph is not None)

    @property
    def basepoints(self) -> np.ndarray:
        """The vertices whose rows these are."""
        return self.signatures.basepoints

    @property
    def complete(self) -> bool:
        """Whether the rows are every vertex of the graph, in vertex order."""
        g = self.graph
        return g is not None and len(self.signatures) == g.n_vertices and bool(
            np.array_equal(self.signatures.basepoints, np.arange(g.n_vertices)))

    def subset(self, index: Any) -> PreparedMesh:
        """The rows ``index`` (positions into the basepoints)."""
        index = np.asarray(index)
        return PreparedMesh(self.graph, self.signatures.subset(index),
                            None if self.columns is None else self.columns[index], self.groups, self.source,
                            self.vertex_map)


def majority_labels(labels: np.ndarray, vertex_map: np.ndarray, n: int) -> np.ndarray:
    """The label of each of ``n`` small vertices from the labels of the vertices that went to
    it (``vertex_map``: each original vertex's small vertex): the most common one, ties to
    the smaller label; ``-1`` where none of them is labelled.

    Examples
    --------
    >>> import numpy as np
    >>> from geodesic_tda.segmentation.features import majority_labels
    >>> majority_labels(np.array([2, 2, 1, -1, -1, 0, 1]), np.array([0, 0, 0, 1, 1, 2, 2]), 3).tolist()
    [2, -1, 0]
    """
    keep = labels >= 0
    if not keep.any():
        return np.full(n, -1, dtype=np.int64)
    k = int(labels[keep].max()) + 1
    votes = np.zeros((n, k), dtype=np.int64)
    np.add.at(votes, (vertex_map[keep], labels[keep]), 1)
    return np.where(votes.sum(axis=1) > 0, votes.argmax(axis=1), -1).astype(np.int64)


def profile_weight_values(graph: MeshGraph, profile_weights: str | None) -> np.ndarray | None:
    """The distance profile's per-vertex weights: None for ``profile_weights=None``; for
    ``"area"``, each vertex's share of the surface (:meth:`Mesh.vertex_areas`), where a
    component without area (stray vertices in no face) counts its vertices once each."""
    if profile_weights is None:
        return None
    w = graph.mesh.vertex_areas()
    comp = graph.components
    flat = np.bincount(comp, weights=w)[comp] <= 0
    w[flat] = 1.0
    return w


def vertex_columns(graph: MeshGraph, basepoints: Any, scale: float, *, profile: np.ndarray | None,
                   local_shape: bool, global_frame: bool, mesh_frame: bool, branches: bool, normalize: str,
                   n_threads: int) -> tuple[np.ndarray | None, tuple]:
    """The per-vertex columns of ``basepoints`` (None: every vertex) and their groups.

    ``profile`` (the distance profiles already divided by ``scale``, or None), then
    :func:`~geodesic_tda.geometry.local_shape_features` with ``local_shape``,
    :func:`~geodesic_tda.geometry.frame_features` with ``global_frame``,
    :func:`~geodesic_tda.geometry.mesh_frame_features` with ``mesh_frame`` and
    :func:`~geodesic_tda.geometry.branch_features` with ``branches``, side by side, their
    lengths over the geodesic diameter (``scale`` itself when ``normalize`` is
    ``"diameter"``). Returns ``(columns or None, ((name, width), ...))``.
    """
    parts, groups = [], []
    if profile is not None:
        parts.append(profile)
        groups.append(("profile", profile.shape[1]))
    if local_shape or global_frame or mesh_frame or branches:
        diameter = scale if normalize == "diameter" else mesh_scale(graph, "diameter")
        if local_shape:
            parts.append(local_shape_features(graph, basepoints, scale=diameter, n_threads=n_threads))
            groups.append(("local_shape", len(local_shape_names())))
        if global_frame:
            parts.append(frame_features(graph, basepoints, scale=diameter))
            groups.append(("frame", 4))
        if mesh_frame:
            parts.append(mesh_frame_features(graph, basepoints, scale=diameter))
            groups.append(("mesh_frame", 6))
        if branches:
            parts.append(branch_features(graph, basepoints, scale=diameter))
            groups.append(("branches", len(BRANCH_NAMES)))
    return (np.hstack(parts) if parts else None), tuple(groups)


#: Feature columns averaged over the whole mesh at a time by :func:`sampled_averages`.
AVERAGE_BLOCK = 64


def sampled_averages(average, X: np.ndarray, rows: np.ndarray, signed: np.ndarray,
                     block: int = AVERAGE_BLOCK) -> np.ndarray:
    """``average(X[rows])[signed]``, a block of ``block`` columns of ``X`` at a time.

    ``X`` holds the rows of a mesh's signed vertices, ``rows`` gives each vertex of the
    mesh its row and ``signed`` the vertices of the rows. ``average`` maps an
    ``(n_vertices, w)`` array to ``[X, A_1 X, ..., A_s X]`` (``w`` columns each, every
    column averaged on its own), as the segmenter's neighbourhood averaging does. The
    whole mesh then holds only ``block`` columns at a time, times ``1 + s``; the result,
    ``(len(signed), X.shape[1] * (1 + s))``, is laid out as ``average`` lays it out.
    """
    X = np.asarray(X, dtype=np.float64)
    width = X.shape[1]
    if width <= block:
        return average(X[rows])[signed]
    out = None
    for lo in range(0, width, block):
        w = min(block, width - lo)
        part = average(X[rows, lo:lo + w])[signed]
        if out is None:  # the column groups average lays out: X and its averages
            n_groups = part.shape[1] // w
            out = np.empty((len(signed), width * n_groups))
        for i in range(n_groups):
            out[:, i * width + lo: i * width + lo + w] = part[:, i * w:(i + 1) * w]
    return out
