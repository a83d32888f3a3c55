"""Geodesic H0 persistence of every vertex of a mesh (the C++ engine).

Conventions
-----------
* The edge graph has one undirected edge per distinct vertex pair of the
  faces (a face with a repeated vertex contributes its distinct pairs only),
  weighted by the Euclidean length of the edge.
* A graph's ``metric`` says how ``d_x`` is measured, for every query:
  ``"graph"`` (the default), shortest paths along the edges (Dijkstra);
  ``"fmm"``, first-order fast marching on the triangles (Kimmel-Sethian,
  with a virtual-source update and obtuse angles split by unfolding), close
  to the surface's own geodesic distance whatever the triangulation. Either
  way the diagram is that of ``-d_x`` on the edge graph's lower-star
  filtration.
* The diagram of a basepoint ``x`` is the 0-dimensional persistence diagram
  of the sublevel-set filtration of ``f = -d_x`` (vertex value ``-d_x(v)``,
  edge value the larger of its two ends), with the elder rule. Components are
  born at the far extremities and merge at saddles, so every finite point has
  ``birth < death <= 0``.
* The basepoint's component never dies: it is the essential class
  ``(-max d_x, inf)``. ``essential="inf"`` keeps it so, ``"drop"`` drops it,
  ``"finite"`` closes it at ``0.0`` (the filtration's last value).
* Pairs with ``death - birth <= min_persistence`` are dropped (at 0.0 this is
  GUDHI's rule: zero-persistence pairs are not reported).
* Vertices not reachable from the basepoint are outside its filtration.
* Within a diagram the essential class comes first, then the finite pairs by
  increasing birth, then death.
"""

from __future__ import annotations

import warnings
from collections.abc import Iterator
from typing import Any

import numpy as np

from . import _core
from ._validation import (
    as_basepoints,
    as_choice,
    as_levels,
    as_n_threads,
    as_nonnegative_float,
    as_positive_int,
)
from .diagrams import DiagramSet
from .mesh import Mesh, as_mesh

__all__ = ["MeshGraph", "as_graph", "geodesic_diagrams", "SeveralComponentsWarning", "METRICS"]

_ESSENTIAL = ("inf", "drop", "finite")
#: The metrics a :class:`MeshGraph` can measure ``d_x`` in.
METRICS = ("graph", "fmm")


class SeveralComponentsWarning(UserWarning):
    """The mesh has more than one connected component."""


class MeshGraph:
    """The edge graph of a triangle mesh, built once and queried many times.

    Parameters
    ----------
    mesh : Mesh, trimesh.Trimesh, (vertices, faces) or array
        The mesh, or its ``(n, 3)`` vertices when ``faces`` is given.
    faces : array_like, shape (m, 3), optional
        Triangles, when ``mesh`` is the vertex array.
    reorder : bool, default True
        Reorder vertices internally (reverse Cuthill-McKee) for memory
        locality; results are mapped back and do not depend on it.
    metric : {"graph", "fmm"}, default "graph"
        How every query measures the distance ``d_x``: along the edges, or
        by fast marching on the triangles (a few times slower, close to the
        surface's own geodesic distance whatever the triangulation, where
        edge paths run long by how the edges zigzag). A property of the
        graph, so that all that is built on one graph agrees.

    Examples
    --------
    >>> import numpy as np
    >>> import geodesic_tda as gt
    >>> v = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1]], dtype=float)
    >>> f = np.array([[0, 1, 2], [0, 1, 3], [0, 2, 3], [1, 2, 3]])
    >>> g = gt.MeshGraph(v, f)
    >>> g.n_vertices, g.n_edges, g.n_components
    (4, 6, 1)
    >>> g.distances([0])
    array([[0., 1., 1., 1.]])
    >>> g.diagrams([1])[0]  # vertices 2 and 3 are born together and merge at once
    array([[-1.41421356,         inf]])

    On a flat square cut into two triangles along a diagonal, the path
    between the other two corners goes round by the edges, or straight
    across the diagonal by fast marching:

    >>> sq = np.array([[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0]], dtype=float)
    >>> halves = [[0, 1, 2], [0, 2, 3]]
    >>> gt.MeshGraph(sq, halves).distances([1]).round(4)
    array([[1., 0., 1., 2.]])
    >>> gt.MeshGraph(sq, halves, metric="fmm").distances([1]).round(4)
    array([[1.    , 0.    , 1.    , 1.4142]])
    """

    def __init__(self, mesh: Any, faces: Any = None, *, reorder: bool = True, metric: str = "graph"):
        self.mesh: Mesh = as_mesh(mesh, faces)
        if not isinstance(reorder, (bool, np.bool_)):
            raise TypeError(f"reorder must be True or False, got {reorder!r}")
        self._reorder = bool(reorder)
        self._metric = _as_metric(metric)
        self._graph = _core.Graph(self.mesh.vertices, self.mesh.faces, self._reorder, self._metric)
        if self._graph.n_components > 1:
            warnings.warn(
                f"the mesh has {self._graph.n_components} connected components: each "
                "basepoint's diagram covers only the vertices of its own component",
                SeveralComponentsWarning,
                stacklevel=2,
            )

    def __reduce__(self):
        # Pickled as its mesh; the C++ graph is rebuilt on unpickling (it is
        # cheap next to any query), without repeating the components warning.
        return (_rebuild_graph, (self.mesh.vertices, self.mesh.faces, self._reorder, self._metric))

    # -- structure ---------------------------------------------------------------
    @property
    def metric(self) -> str:
        """``"graph"`` or ``"fmm"``: how every query measures distances (read-only)."""
        return self._metric

    @property
    def n_vertices(self) -> int:
        return int(self._graph.n_vertices)

    @property
    def n_edges(self) -> int:
        return int(self._graph.n_edges)

    @property
    def n_components(self) -> int:
        return int(self._graph.n_components)

    @property
    def edges(self) -> np.ndarray:
        """``(E, 2)`` int64 edges ``(i, j)`` with ``i < j``, sorted (read-only view)."""
        return self._graph.edges

    @property
    def edge_lengths(self) -> np.ndarray:
        """``(E,)`` float64 Euclidean length of each edge (read-only view)."""
        return self._graph.edge_lengths

    @property
    def components(self) -> np.ndarray:
        """``(n,)`` component label of each vertex, numbered by smallest vertex."""
        return self._graph.component.astype(np.int64)

    def to_scipy(self):
        """The symmetric weighted adjacency as a ``scipy.sparse.csr_matrix``.

        Zero-length edges are stored explicitly (SciPy's csgraph treats an
        explicit zero as an edge of weight 0 in csr input)."""
        from scipy.sparse import csr_matrix

        e, w = self.edges, self.edge_lengths
        n = self.n_vertices
        rows = np.concatenate([e[:, 0], e[:, 1]])
        cols = np.concatenate([e[:, 1], e[:, 0]])
        return csr_matrix((np.concatenate([w, w]), (rows, cols)), shape=(n, n))

    def __repr__(self) -> str:
        metric = f", metric={self._metric!r}" if self._metric != "graph" else ""
        return (
            f"MeshGraph({self.n_vertices} vertices, {self.n_edges} edges, "
            f"{self.n_components} component{'s' if self.n_components != 1 else ''}{metric})"
        )

    # -- queries -----------------------------------------------------------------
    def distances(self, basepoints: Any = None, *, n_threads: int | None = None) -> np.ndarray:
        """Geodesic distances from each basepoint, in the graph's :attr:`metric`.

        Returns a ``(k, n_vertices)`` float64 array, ``np.inf`` where a vertex
        is unreachable. ``basepoints=None`` means every vertex (beware: that is
        ``n_vertices**2`` numbers).
        """
        bp = as_basepoints(basepoints, self.n_vertices)
        return self._graph.distances(bp, as_n_threads(n_threads))

    def distance_profile(self, basepoints: Any = None, levels: Any = 20, *, weights: Any = None,
                         n_threads: int | None = None) -> np.ndarray:
        """Quantiles and mean of each basepoint's geodesic distances.

        Row ``b`` holds ``np.quantile(d, levels)`` (numpy's default "linear"
        method), then ``d.mean()``, where ``d`` are the distances from
        ``basepoints[b]`` to the vertices it reaches (itself included). It
        costs one Dijkstra run per basepoint, nothing is stored per vertex:
        the quantiles are read off Dijkstra's pop order, which is sorted.

        With ``weights`` each reached vertex counts with its weight, so that
        ``"area"`` gives the distribution of the distance over the surface,
        whatever the triangulation's density: row ``b`` is then
        ``np.quantile(d, levels, weights=w, method="inverted_cdf")`` and
        ``np.average(d, weights=w)`` (``w`` of the reached vertices).
        Distances are in the graph's :attr:`metric`.

        Parameters
        ----------
        basepoints : int or array_like of int, optional
            Vertex indices; ``None`` (default) means every vertex.
        levels : int or array_like of float, default 20
            Quantile levels in [0, 1]; an int ``N`` means ``1/N, 2/N, ..., 1``.
        weights : None, "area" or array_like of float, optional
            ``None``: every vertex counts once. ``"area"``: each vertex's share
            of the surface (:meth:`Mesh.vertex_areas`). An array: one finite
            weight >= 0 per vertex, positive in total on each basepoint's
            connected component.
        n_threads : int, optional
            Threads to spread basepoints over; default all cores.

        Returns
        -------
        numpy.ndarray
            ``(k, len(levels) + 1)`` float64.

        Examples
        --------
        >>> import numpy as np
        >>> from geodesic_tda import MeshGraph
        >>> g = MeshGraph(np.array([[0., 0, 0], [1, 0, 0], [0, 2, 0]]), np.array([[0, 1, 2]]))
        >>> g.distance_profile(0, levels=[0.0, 0.5, 1.0])
        array([[0., 1., 2., 1.]])
        >>> g.distance_profile(0, levels=[0.5], weights=[0.0, 1.0, 3.0])
        array([[2.  , 1.75]])
        """
        bp = as_basepoints(basepoints, self.n_vertices)
        w = self._profile_weights(weights, bp)
        return self._graph.distance_profiles(bp, as_levels(levels), as_n_threads(n_threads), w)

    def _profile_weights(self, weights: Any, bp: np.ndarray) -> np.ndarray | None:
        """``weights`` of :meth:`distance_profile` as ``(n,)`` float64, checked (None stays None)."""
        if weights is None:
            return None
        if isinstance(weights, str):
            if weights != "area":
                raise ValueError(f"weights must be None, 'area' or an array of per-vertex weights, got {weights!r}")
            w = self.mesh.vertex_areas()
        else:
            try:
                w = np.asarray(weights, dtype=np.float64)
            except (TypeError, ValueError):
                raise TypeError(f"weights must be None, 'area' or an array of per-vertex weights, "
                                f"got {type(weights).__name__}") from None
            if w.shape != (self.n_vertices,):
                raise ValueError(f"weights must have shape ({self.n_vertices},), one per vertex, got shape {w.shape}")
            bad = np.flatnonzero(~(np.isfinite(w) & (w >= 0)))
            if bad.size:
                raise ValueError(f"weights must be finite and >= 0, got {float(w[bad[0]])!r} at vertex {int(bad[0])}")
        comp = self.components
        total = np.bincount(comp, weights=w, minlength=int(comp.max()) + 1 if comp.size else 0)
        empty = bp[total[comp[bp]] <= 0] if bp.size else bp
        if empty.size:
            raise ValueError(f"weights sum to 0 on the connected component of basepoint {int(empty[0])}: "
                             f"its profile is undefined (give its component a positive weight)")
        return w

    def diagrams(
        self,
        basepoints: Any = None,
        *,
        n_threads: int | None = None,
        essential: str = "inf",
        min_persistence: float = 0.0,
        max_pairs: int | None = None,
    ) -> DiagramSet:
        """H0 persistence diagrams of ``-d_x`` for each basepoint ``x`` (``d_x`` in
        the graph's :attr:`metric`).

        Parameters
        ----------
        basepoints : int or array_like of int, optional
            Vertex indices; ``None`` (default) means every vertex.
        n_threads : int, optional
            Threads to spread basepoints over; default all cores. Results are
            bit-identical for every thread count.
        essential : {"inf", "drop", "finite"}
            Keep the essential class as ``(-max d_x, inf)``, drop it, or close
            it at 0.0.
        min_persistence : float, default 0.0
            Drop pairs with ``death - birth <= min_persistence``.
        max_pairs : int, optional
            Keep at most this many points per diagram, the most persistent
            (the essential class counts, and is kept first).

        Returns
        -------
        DiagramSet
        """
        return self._diagrams(basepoints, None, n_threads, essential, min_persistence, max_pairs)[0]

    def diagrams_and_profiles(
        self,
        basepoints: Any = None,
        levels: Any = 20,
        *,
        n_threads: int | None = None,
        essential: str = "inf",
        min_persistence: float = 0.0,
        max_pairs: int | None = None,
        weights: Any = None,
    ) -> tuple[DiagramSet, np.ndarray]:
        """:meth:`diagrams` and :meth:`distance_profile` together, from one Dijkstra
        run per basepoint (so in about the time of :meth:`diagrams` alone).

        Returns ``(diagrams, profiles)``, equal to ``diagrams(basepoints, ...)``
        and ``distance_profile(basepoints, levels, weights=weights)``.

        Examples
        --------
        >>> import numpy as np
        >>> from geodesic_tda import MeshGraph
        >>> g = MeshGraph(np.array([[0., 0, 0], [1, 0, 0], [0, 2, 0]]), np.array([[0, 1, 2]]))
        >>> ds, profiles = g.diagrams_and_profiles([0, 2], levels=[0.5, 1.0])
        >>> ds[1].tolist(), profiles.tolist()
        ([[-2.23606797749979, inf]], [[1.0, 2.0, 1.0], [2.0, 2.23606797749979, 1.4120226591665965]])
        """
        return self._diagrams(basepoints, as_levels(levels), n_threads, essential, min_persistence, max_pairs,
                              weights)

    def _diagrams(self, basepoints, levels, n_threads, essential, min_persistence, max_pairs, weights=None):
        bp = as_basepoints(basepoints, self.n_vertices)
        essential, min_persistence, max_pairs_c = _diagram_options(
            essential=essential, min_persistence=min_persistence, max_pairs=max_pairs
        )
        w = self._profile_weights(weights, bp) if levels is not None else None
        out = self._graph.diagrams(
            bp, as_n_threads(n_threads), essential, min_persistence, max_pairs_c, levels, w
        )
        meta = {"essential": essential, "min_persistence": min_persistence}
        if self._metric != "graph":
            meta["metric"] = self._metric
        if max_pairs is not None:
            meta["max_pairs"] = max_pairs_c
        return DiagramSet(out[0], out[1], bp, meta), (out[2] if levels is not None else None)

    def iter_diagrams(
        self, basepoints: Any = None, *, chunk_size: int = 4096, **options: Any
    ) -> Iterator[DiagramSet]:
        """Yield the diagrams of ``basepoints`` chunk by chunk (bounded memory).

        Each item is the :class:`DiagramSet` of up to ``chunk_size``
        consecutive basepoints; ``options`` are those of :meth:`diagrams`.
        Arguments are checked at the call, not at the first ``next()``.
        """
        bp = as_basepoints(basepoints, self.n_vertices)
        chunk_size = as_positive_int(chunk_size, "chunk_size")
        # fail now on a bad option, not at the first next()
        unknown = set(options) - {"n_threads", "essential", "min_persistence", "max_pairs"}
        if unknown:
            raise TypeError(f"iter_diagrams got unexpected option(s) {sorted(unknown)}")
        as_n_threads(options.get("n_threads"))
        _diagram_options(**{k: v for k, v in options.items() if k != "n_threads"})
        return self._chunks(bp, chunk_size, options)

    def _chunks(self, bp: np.ndarray, chunk_size: int, options: dict) -> Iterator[DiagramSet]:
        for lo in range(0, bp.size, chunk_size):
            yield self.diagrams(bp[lo : lo + chunk_size], **options)


def as_graph(mesh: Any, name: str = "mesh", metric: str | None = None) -> MeshGraph:
    """``mesh`` as a :class:`MeshGraph`: a graph is returned as it is, anything
    :func:`~geodesic_tda.as_mesh` takes (a :class:`Mesh`, a labelled mesh, a
    ``trimesh.Trimesh``, ``(vertices, faces)``) is built into one.

    With ``metric``, the graph measures in it: a graph of another metric is built again on
    its mesh. ``name`` is the argument's name in the error raised for anything else.

    Examples
    --------
    >>> import geodesic_tda as gt
    >>> g = gt.persistence.as_graph(([[0, 0, 0], [1, 0, 0], [0, 1, 0]], [[0, 1, 2]]))
    >>> gt.persistence.as_graph(g) is g, g.n_edges
    (True, 3)
    >>> gt.persistence.as_graph(g, metric="fmm").metric, gt.persistence.as_graph(g, metric="graph") is g
    ('fmm', True)
    """
    if metric is not None:
        metric = _as_metric(metric)
    if isinstance(mesh, MeshGraph):
        if metric is None or mesh.metric == metric:
            return mesh
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", SeveralComponentsWarning)  # said when it was built
            return MeshGraph(mesh.mesh, metric=metric)
    return MeshGraph(as_mesh(mesh, name=name), metric="graph" if metric is None else metric)


def _rebuild_graph(vertices: np.ndarray, faces: np.ndarray, reorder: bool, metric: str = "graph") -> MeshGraph:
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", SeveralComponentsWarning)
        return MeshGraph(vertices, faces, reorder=reorder, metric=metric)


def _as_metric(metric: Any) -> str:
    if not isinstance(metric, str):
        raise TypeError(f"metric must be a string, one of {', '.join(map(repr, METRICS))}; "
                        f"got {type(metric).__name__} {metric!r}")
    return as_choice(metric, METRICS, "metric")


def _diagram_options(
    essential: str = "inf", min_persistence: float = 0.0, max_pairs: int | None = None
) -> tuple[str, float, int]:
    """Validated ``(essential, min_persistence, max_pairs)``; max_pairs -1 means all."""
    essential = as_choice(essential, _ESSENTIAL, "essential")
    min_persistence = as_nonnegative_float(min_persistence, "min_persistence")
    max_pairs_c = -1 if max_pairs is None else as_positive_int(max_pairs, "max_pairs")
    return essential, min_persistence, max_pairs_c


def geodesic_diagrams(
    vertices: Any, faces: Any = None, basepoints: Any = None, *, metric: str = "graph", **options: Any
) -> DiagramSet:
    """One-shot convenience: ``MeshGraph(vertices, faces, metric=metric).diagrams(basepoints, **options)``.

    Examples
    --------
    A strip of four triangles: from an end there is one far extremity (the
    essential class); from vertex 2 both ends are extremities, and the nearer
    one dies where its branch meets the other.

    >>> import geodesic_tda as gt
    >>> v = [[0, 0, 0], [1, 1, 0], [2, 0, 0], [3, 1, 0], [4, 0, 0], [5, 1, 0]]
    >>> f = [[0, 1, 2], [1, 2, 3], [2, 3, 4], [3, 4, 5]]
    >>> dgms = gt.geodesic_diagrams(v, f, basepoints=[0, 2])
    >>> dgms.sizes
    array([1, 2])
    >>> dgms[1]
    array([[-3.41421356,         inf],
           [-2.        , -1.41421356]])
    """
    return MeshGraph(vertices, faces, metric=metric).diagrams(basepoints, **options)
