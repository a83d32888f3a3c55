"""Many meshes, big meshes: parallel, distributed, chunked-to-disk and cached diagrams.

* :func:`compute_dataset` computes the diagram sets (and optionally the
  features) of many meshes, in input order, with joblib on one machine or on
  a Dask cluster. Every mesh is cut into chunks of basepoints, so one big
  mesh spreads over several workers; the pieces are put back in order, and
  the result is identical (``np.array_equal``) to
  ``MeshGraph(mesh).diagrams(basepoints, **options)``: the engine's result
  for a basepoint does not depend on what else is computed with it.
* :func:`compute_to_disk` writes the diagrams of one (big) mesh chunk by
  chunk, one atomic ``.npz`` per chunk plus a manifest; an interrupted run is
  resumed by calling it again. :class:`DiagramStore` reads the chunks back
  lazily.

Workers never receive a :class:`~geodesic_tda.persistence.MeshGraph` (its
C++ graph is not picklable): they receive the mesh arrays, once per mesh and
worker with Dask (``client.scatter``), and rebuild the graph, which each
worker process keeps in a small cache for the next chunks of the same mesh.
"""

from __future__ import annotations

import json
import os
import threading
import warnings
from collections import OrderedDict
from collections.abc import Iterator, Sequence
from pathlib import Path
from typing import Any, NamedTuple

import numpy as np

from ._io import atomic_write
from ._validation import (
    as_basepoints,
    as_choice,
    as_n_threads,
    as_nonnegative_float,
    as_positive_int,
)
from .cache import DiagramCache, array_hash, cache_key, library_version, mesh_hash
from .diagrams import DiagramSet
from .mesh import Mesh, as_mesh
from .persistence import METRICS, MeshGraph, SeveralComponentsWarning

__all__ = ["compute_dataset", "DatasetResult", "compute_to_disk", "DiagramStore"]

_ESSENTIAL = ("inf", "drop", "finite")
_DIAGRAM_OPTIONS = ("essential", "min_persistence", "max_pairs")
_STORE_FORMAT = "geodesic_tda.DiagramStore"
_STORE_VERSION = 1
_MANIFEST = "manifest.json"


class DatasetResult(NamedTuple):
    """What :func:`compute_dataset` returns when given a ``vectorizer``.

    Attributes
    ----------
    diagrams : list of DiagramSet
        One set per mesh, in input order.
    features : list of ndarray
        ``vectorizer.transform(diagrams[i])`` for each mesh, in input order
        (``np.vstack(features)`` is the design matrix of every vertex).
    vectorizer : estimator
        The fitted vectorizer that made the features: the one given if it was
        already fitted, else a clone of it fitted on all the diagrams.
    """

    diagrams: list
    features: list
    vectorizer: Any


# ------------------------------------------------------------------------------- options
def _diagram_options(options: dict) -> dict:
    """Validate and normalize the diagram options; unknown names raise TypeError."""
    unknown = sorted(set(options) - set(_DIAGRAM_OPTIONS))
    if unknown:
        raise TypeError(
            f"unknown diagram option(s) {', '.join(map(repr, unknown))}; "
            f"expected some of {', '.join(_DIAGRAM_OPTIONS)}"
        )
    out = {
        "essential": as_choice(options.get("essential", "inf"), _ESSENTIAL, "essential"),
        "min_persistence": as_nonnegative_float(
            options.get("min_persistence", 0.0), "min_persistence"
        ),
    }
    if options.get("max_pairs") is not None:
        out["max_pairs"] = as_positive_int(options["max_pairs"], "max_pairs")
    return out


def _metric_option(options: dict) -> str | None:
    """Pop and check ``options["metric"]`` (None when absent)."""
    if "metric" not in options:
        return None
    metric = options.pop("metric")
    if not isinstance(metric, str):
        raise TypeError(f"metric must be a string, one of {', '.join(map(repr, METRICS))}; "
                        f"got {type(metric).__name__} {metric!r}")
    return as_choice(metric, METRICS, "metric")


def _metric_of(graph_metric: str | None, option: str | None, what: str) -> str:
    """The metric of one mesh: its graph's, the ``metric`` option's, or "graph"."""
    if graph_metric is not None and option is not None and graph_metric != option:
        raise ValueError(f"{what} is a MeshGraph with metric={graph_metric!r} but metric={option!r} "
                         "was given: give one or the other")
    return graph_metric or option or "graph"


def _keyed(params: dict, metric: str) -> dict:
    """Cache-key parameters with the metric (left out for "graph": keys made before it existed stay valid)."""
    return params if metric == "graph" else {**params, "metric": metric}


def _check_flag(value: Any, name: str) -> bool:
    if not isinstance(value, (bool, np.bool_)):
        raise TypeError(f"{name} must be True or False, got {value!r}")
    return bool(value)


# ------------------------------------------------------------------------- worker side
class _MeshData:
    """What a worker needs to rebuild a mesh's graph: its arrays and metric."""

    __slots__ = ("key", "vertices", "faces", "metric")

    def __init__(self, key: str, vertices: np.ndarray, faces: np.ndarray, metric: str = "graph"):
        self.key = key  # unique per mesh and metric
        self.vertices = vertices
        self.faces = faces
        self.metric = metric

    def __getstate__(self):
        return (self.key, self.vertices, self.faces, self.metric)

    def __setstate__(self, state):
        self.key, self.vertices, self.faces, self.metric = state


_GRAPHS: OrderedDict[str, MeshGraph] = OrderedDict()
_GRAPHS_LOCK = threading.Lock()
_GRAPHS_MAX = 4


def _graph_for(data: _MeshData) -> MeshGraph:
    """The MeshGraph of ``data``, built once per process and kept for its next chunks."""
    with _GRAPHS_LOCK:
        graph = _GRAPHS.get(data.key)
        if graph is not None:
            _GRAPHS.move_to_end(data.key)
            return graph
        with warnings.catch_warnings():
            # reported once per mesh by the caller, from the returned n_components
            warnings.simplefilter("ignore", SeveralComponentsWarning)
            graph = MeshGraph(Mesh(data.vertices, data.faces), metric=data.metric)
        _GRAPHS[data.key] = graph
        while len(_GRAPHS) > _GRAPHS_MAX:
            _GRAPHS.popitem(last=False)
        return graph


def _compute_chunk(data: _MeshData, basepoints: np.ndarray, options: dict, n_threads: int):
    """One task: the diagrams of a chunk of basepoints of one mesh, and its component count."""
    graph = _graph_for(data)
    return graph.diagrams(basepoints, n_threads=n_threads, **options), graph.n_components


# ----------------------------------------------------------------------------- planning
class _Job:
    """One mesh of the dataset: its data, its basepoints, its cache keys, its pieces."""

    __slots__ = ("index", "data", "basepoints", "key", "chunks", "parts", "n_components")

    def __init__(self, index, data, basepoints, key, chunk_size):
        self.index = index
        self.data = data
        self.basepoints = basepoints
        self.key = key
        self.chunks = [
            basepoints[lo : lo + chunk_size] for lo in range(0, basepoints.size, chunk_size)
        ]
        self.parts: dict[int, DiagramSet] = {}
        self.n_components = 1

    @property
    def done(self) -> bool:
        return len(self.parts) == len(self.chunks)

    def result(self) -> DiagramSet:
        parts = [self.parts[i] for i in range(len(self.chunks))]
        return parts[0] if len(parts) == 1 else DiagramSet.concatenate(parts)


def _as_mesh_list(meshes_or_paths: Any) -> tuple[list[Mesh], list[str | None]]:
    """The meshes, and the metric of those given as a MeshGraph (None for the others)."""
    single = (str, os.PathLike, Mesh, MeshGraph)
    if isinstance(meshes_or_paths, single) or hasattr(meshes_or_paths, "faces"):
        raise TypeError(
            "meshes_or_paths must be a sequence of meshes or paths, got a single "
            f"{type(meshes_or_paths).__name__}: wrap it in a list"
        )
    if isinstance(meshes_or_paths, np.ndarray) or not hasattr(meshes_or_paths, "__iter__"):
        raise TypeError(
            "meshes_or_paths must be a sequence of meshes (Mesh, trimesh, (vertices, faces), "
            f"MeshGraph) or mesh file paths, got {type(meshes_or_paths).__name__}"
        )
    out, metrics = [], []
    for i, m in enumerate(meshes_or_paths):
        metrics.append(m.metric if isinstance(m, MeshGraph) else None)
        if isinstance(m, MeshGraph):
            out.append(m.mesh)
            continue
        try:
            out.append(as_mesh(m, name=f"meshes_or_paths[{i}]"))
        except (TypeError, ValueError, FileNotFoundError) as exc:
            raise type(exc)(f"meshes_or_paths[{i}]: {exc}") from None
    if not out:
        raise ValueError("meshes_or_paths is empty: give at least one mesh")
    return out, metrics


def _per_mesh_basepoints(basepoints: Any, meshes: list[Mesh]) -> list[np.ndarray]:
    if basepoints is None:
        return [np.arange(m.n_vertices, dtype=np.int64) for m in meshes]
    if isinstance(basepoints, (str, bytes)) or not isinstance(basepoints, (Sequence, np.ndarray)):
        raise TypeError(
            "basepoints must be None (every vertex of every mesh) or a sequence with one "
            f"entry per mesh, got {type(basepoints).__name__}"
        )
    if len(basepoints) != len(meshes):
        raise ValueError(
            f"basepoints must have one entry per mesh ({len(meshes)} meshes), got "
            f"{len(basepoints)} entries"
        )
    return [
        as_basepoints(b, m.n_vertices, name=f"basepoints[{i}]")
        for i, (b, m) in enumerate(zip(basepoints, meshes))
    ]


def _default_n_threads(n_jobs: Any, distributed: bool) -> int:
    """Threads per task: 1 when tasks run side by side, all cores when they run one by one."""
    if distributed:
        return 1
    import joblib

    workers = joblib.effective_n_jobs(n_jobs)
    return max(1, (os.cpu_count() or 1) // max(1, workers))


def _progress(total: int, desc: str, unit: str, enabled: bool, position: int):
    from tqdm.auto import tqdm

    return tqdm(total=total, desc=desc, unit=unit, disable=not enabled, position=position,
                leave=position == 0, dynamic_ncols=True)


# ------------------------------------------------------------------------------ runners
def _run_joblib(tasks, n_jobs, backend, on_result):
    import joblib

    if backend in ("threads", "processes"):
        kwargs = {"prefer": backend}  # a soft hint: joblib.parallel_backend(...) overrides it
    else:
        kwargs = {"backend": backend}
    parallel = joblib.Parallel(n_jobs=n_jobs, return_as="generator", **kwargs)
    results = parallel(joblib.delayed(_compute_chunk)(*args) for _, args in tasks)
    for (tag, _), res in zip(tasks, results):
        on_result(tag, res)


def _run_dask(client, tasks, on_result, max_in_flight):
    """Submit the chunks to a Dask cluster, at most ``max_in_flight`` at a time."""
    from distributed import as_completed

    remaining: dict[int, int] = {}
    for (job, _), _args in tasks:
        remaining[job.index] = remaining.get(job.index, 0) + 1
    scattered: dict[int, Any] = {}  # job index -> future of its _MeshData, while chunks remain
    live: dict[str, tuple] = {}  # future key -> (future, tag)
    queue = iter(tasks)
    pending = as_completed()

    def submit_next() -> bool:
        for tag, (data, bp, options, n_threads) in queue:
            job = tag[0]
            if job.index not in scattered:
                scattered[job.index] = client.scatter(data, hash=False)
            fut = client.submit(_compute_chunk, scattered[job.index], bp, options, n_threads,
                                pure=False)
            live[fut.key] = (fut, tag)
            pending.add(fut)
            return True
        return False

    try:
        for _ in range(max_in_flight):
            if not submit_next():
                break
        for fut in pending:
            _, tag = live.pop(fut.key)
            res = fut.result()  # a worker's exception is raised here
            fut.release()
            job = tag[0]
            remaining[job.index] -= 1
            if remaining[job.index] == 0:
                scattered.pop(job.index).release()
            on_result(tag, res)
            submit_next()
    except BaseException:
        if live:
            client.cancel([f for f, _ in live.values()])
        raise
    finally:
        for f in scattered.values():
            f.release()


# --------------------------------------------------------------------------- public API
def compute_dataset(
    meshes_or_paths: Any,
    *,
    basepoints: Any = None,
    n_jobs: int | None = None,
    client: Any = None,
    backend: str = "threads",
    chunk_size: int = 2048,
    n_threads: int | None = None,
    vectorizer: Any = None,
    cache_dir: str | os.PathLike | None = None,
    progress: bool = True,
    **diagram_options: Any,
):
    """Diagram sets (and features) of many meshes, in parallel, in input order.

    Each mesh's basepoints are cut into chunks of ``chunk_size``; chunks are
    the tasks, so a big mesh spreads over several workers. Results are
    identical to ``MeshGraph(mesh, metric=metric).diagrams(basepoints,
    **diagram_options)`` whatever the backend, ``n_jobs``, ``chunk_size`` or
    ``n_threads``.

    Parameters
    ----------
    meshes_or_paths : sequence
        Meshes (:class:`~geodesic_tda.mesh.Mesh`, ``trimesh.Trimesh``,
        ``(vertices, faces)``, :class:`~geodesic_tda.persistence.MeshGraph`,
        whose metric it keeps) or mesh file paths. All are loaded (and
        checked) before any work.
    basepoints : sequence, optional
        ``None`` (default): every vertex of every mesh. Otherwise one entry per
        mesh, each ``None``, a vertex index or an array of them.
    n_jobs : int, optional
        joblib workers across chunks (``-1``: all cores). ``None`` means 1
        (one task at a time, each using every core through ``n_threads``),
        unless inside ``joblib.parallel_backend(...)``, which then decides.
    client : dask.distributed.Client, optional
        Run the chunks on this Dask cluster (``n_jobs`` and ``backend`` are
        then unused). Each mesh is scattered once; workers rebuild its graph
        once and keep it for its next chunks.
    backend : {"threads", "processes"} or str, default "threads"
        ``"threads"``/``"processes"`` are joblib's ``prefer=`` hints (the
        engine releases the GIL, so threads are the cheap choice);
        ``joblib.parallel_backend("dask")`` and the like override them. Any
        other string is passed as joblib's ``backend=``.
    chunk_size : int, default 2048
        Basepoints per task.
    n_threads : int, optional
        Engine threads per task; default: all cores divided by the number of
        joblib workers, 1 on Dask.
    vectorizer : scikit-learn transformer, optional
        Turns each mesh's DiagramSet into a feature array (e.g. a
        :class:`~geodesic_tda.vectorize.Landscape`). Used as is if fitted,
        else a clone is fitted on the diagrams of all the meshes.
    cache_dir : str or path-like, optional
        Cache diagram sets (and features) here, keyed by mesh content,
        basepoints, options and library version: a rerun skips finished
        meshes; unreadable or foreign entries are recomputed.
    progress : bool, default True
        Show tqdm bars over meshes and chunks.
    **diagram_options
        ``essential``, ``min_persistence``, ``max_pairs``: as in
        :meth:`MeshGraph.diagrams <geodesic_tda.persistence.MeshGraph.diagrams>`;
        ``metric`` (``"graph"`` or ``"fmm"``): as in
        :class:`~geodesic_tda.persistence.MeshGraph`, for the meshes not
        given as a graph (default ``"graph"``).

    Returns
    -------
    list of DiagramSet, or DatasetResult
        Without ``vectorizer``, one DiagramSet per mesh in input order. With
        it, a :class:`DatasetResult` ``(diagrams, features, vectorizer)``.

    Warns
    -----
    SeveralComponentsWarning
        Once per mesh with more than one connected component.

    Examples
    --------
    >>> import numpy as np
    >>> import geodesic_tda as gt
    >>> from geodesic_tda.parallel import compute_dataset
    >>> v = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1]], dtype=float)
    >>> f = np.array([[0, 1, 2], [0, 1, 3], [0, 2, 3], [1, 2, 3]])
    >>> sets = compute_dataset([(v, f), (2 * v, f)], chunk_size=3, progress=False)
    >>> [len(s) for s in sets]
    [4, 4]
    >>> sets[1] == gt.MeshGraph(2 * v, f).diagrams()
    True
    """
    diagram_options = dict(diagram_options)
    metric_option = _metric_option(diagram_options)
    options = _diagram_options(diagram_options)
    chunk_size = as_positive_int(chunk_size, "chunk_size")
    progress = _check_flag(progress, "progress")
    if not isinstance(backend, str):
        raise TypeError(f"backend must be a string such as 'threads' or 'processes', got {backend!r}")
    if client is not None and not (hasattr(client, "submit") and hasattr(client, "scatter")):
        raise TypeError(
            f"client must be a dask.distributed.Client, got {type(client).__name__}"
        )
    if n_jobs is not None:
        if isinstance(n_jobs, bool) or not isinstance(n_jobs, (int, np.integer)) or n_jobs == 0:
            raise ValueError(f"n_jobs must be a non-zero int or None, got {n_jobs!r}")
    if vectorizer is not None and not hasattr(vectorizer, "transform"):
        raise TypeError(
            f"vectorizer must be a scikit-learn transformer (with transform), got "
            f"{type(vectorizer).__name__}"
        )
    if n_threads is None:
        n_threads = _default_n_threads(n_jobs, client is not None)
    else:
        n_threads = as_n_threads(n_threads)
    cache = DiagramCache(cache_dir) if cache_dir is not None else None

    meshes, graph_metrics = _as_mesh_list(meshes_or_paths)
    metrics = [_metric_of(gm, metric_option, f"meshes_or_paths[{i}]") for i, gm in enumerate(graph_metrics)]
    bps = _per_mesh_basepoints(basepoints, meshes)

    jobs: list[_Job] = []
    results: list[DiagramSet | None] = [None] * len(meshes)
    hashes = []
    for i, (m, bp, metric) in enumerate(zip(meshes, bps, metrics)):
        h = mesh_hash(m.vertices, m.faces)
        hashes.append(h)
        key = None
        if cache is not None:
            key = cache_key("diagrams", h, _keyed({**options, "basepoints": array_hash(bp)}, metric))
            hit = cache.load_diagrams(key)
            if hit is not None:
                results[i] = hit
                continue
        data_key = h if metric == "graph" else f"{h}:{metric}"
        jobs.append(_Job(i, _MeshData(data_key, m.vertices, m.faces, metric), bp, key, chunk_size))

    tasks = [
        ((job, c), (job.data, bp, options, n_threads))
        for job in jobs
        for c, bp in enumerate(job.chunks)
    ]
    mesh_bar = _progress(len(meshes), "meshes", "mesh", progress, 0)
    chunk_bar = _progress(len(tasks), "chunks", "chunk", progress and bool(tasks), 1)
    mesh_bar.update(len(meshes) - len(jobs))

    def on_result(tag, res):
        job, c = tag
        ds, n_components = res
        job.parts[c] = ds
        job.n_components = n_components
        chunk_bar.update(1)
        if job.done:
            full = job.result()
            if cache is not None:
                cache.save_diagrams(job.key, full)
            results[job.index] = full
            job.parts.clear()
            mesh_bar.update(1)

    try:
        if tasks:
            if client is not None:
                workers = sum(client.nthreads().values()) or 1
                _run_dask(client, tasks, on_result, max_in_flight=4 * workers)
            else:
                _run_joblib(tasks, n_jobs, backend, on_result)
    finally:
        chunk_bar.close()
        mesh_bar.close()
        if client is None:  # graphs built in this process are not kept after the call
            with _GRAPHS_LOCK:
                for job in jobs:
                    _GRAPHS.pop(job.data.key, None)

    for job in jobs:
        if job.n_components > 1:
            warnings.warn(
                f"mesh {job.index} has {job.n_components} connected components: each "
                "basepoint's diagram covers only the vertices of its own component",
                SeveralComponentsWarning,
                stacklevel=2,
            )
    if vectorizer is None:
        return results
    return _vectorize(results, hashes, bps, options, vectorizer, cache, metrics)


def _vectorize(results, hashes, bps, options, vectorizer, cache, metrics):
    import joblib
    from sklearn.base import clone
    from sklearn.exceptions import NotFittedError
    from sklearn.utils.validation import check_is_fitted

    try:
        check_is_fitted(vectorizer)
        fitted = vectorizer
    except NotFittedError:
        fitted = clone(vectorizer).fit(DiagramSet.concatenate(results))
    except TypeError:  # not a scikit-learn estimator: trust it as it is
        fitted = vectorizer
    fingerprint = joblib.hash(fitted)
    features = []
    for ds, h, bp, metric in zip(results, hashes, bps, metrics):
        key = X = None
        if cache is not None:
            key = cache_key(
                "features", h,
                _keyed({**options, "basepoints": array_hash(bp), "vectorizer": fingerprint}, metric),
            )
            X = cache.load_features(key)
        if X is None:
            X = np.asarray(fitted.transform(ds))
            if cache is not None:
                cache.save_features(key, X)
        features.append(X)
    return DatasetResult(results, features, fitted)


# ------------------------------------------------------------------------ big meshes: disk
def _chunk_name(i: int) -> str:
    return f"chunk_{i:06d}.npz"


def compute_to_disk(
    mesh: Any,
    out_dir: str | os.PathLike,
    *,
    basepoints: Any = None,
    chunk_size: int = 4096,
    n_threads: int | None = None,
    progress: bool = True,
    overwrite: bool = False,
    max_chunks: int | None = None,
    **diagram_options: Any,
) -> DiagramStore:
    """Compute the diagrams of one (big) mesh chunk by chunk into ``out_dir``.

    Memory stays bounded by one chunk: each chunk's DiagramSet is written
    atomically to ``out_dir/chunk_NNNNNN.npz`` as soon as it is computed, and
    ``out_dir/manifest.json`` describes the run. Calling again with the same
    mesh and parameters resumes: chunks already on disk (and readable, and
    of this run) are skipped.

    Parameters
    ----------
    mesh : Mesh, MeshGraph, trimesh, (vertices, faces) or path
        The mesh.
    out_dir : str or path-like
        Created if missing.
    basepoints : array_like of int, optional
        Default: every vertex.
    chunk_size : int, default 4096
        Basepoints per file.
    n_threads : int, optional
        Engine threads (default all cores).
    progress : bool, default True
        A tqdm bar over chunks.
    overwrite : bool, default False
        If ``out_dir`` holds a run for another mesh or other parameters,
        replace it instead of raising ``ValueError``.
    max_chunks : int, optional
        Compute at most this many missing chunks, then return (the store is
        then incomplete until a later call finishes it): a big run can be cut
        into time-limited sessions, e.g. batch jobs with a wall-time limit.
    **diagram_options
        ``essential``, ``min_persistence``, ``max_pairs`` of
        :meth:`MeshGraph.diagrams <geodesic_tda.persistence.MeshGraph.diagrams>`;
        ``metric`` as in :class:`~geodesic_tda.persistence.MeshGraph` when
        ``mesh`` is not a graph (a graph keeps its own).

    Returns
    -------
    DiagramStore
        Lazy reader of the chunks.

    Examples
    --------
    >>> import tempfile, numpy as np
    >>> import geodesic_tda as gt
    >>> from geodesic_tda.parallel import compute_to_disk
    >>> v = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1]], dtype=float)
    >>> f = np.array([[0, 1, 2], [0, 1, 3], [0, 2, 3], [1, 2, 3]])
    >>> store = compute_to_disk((v, f), tempfile.mkdtemp(), chunk_size=3, progress=False)
    >>> len(store), store.n_diagrams, store.complete
    (2, 4, True)
    >>> store.load() == gt.MeshGraph(v, f).diagrams()
    True
    """
    diagram_options = dict(diagram_options)
    metric_option = _metric_option(diagram_options)
    options = _diagram_options(diagram_options)
    chunk_size = as_positive_int(chunk_size, "chunk_size")
    n_threads = as_n_threads(n_threads)
    progress = _check_flag(progress, "progress")
    overwrite = _check_flag(overwrite, "overwrite")
    if max_chunks is not None:
        max_chunks = as_positive_int(max_chunks, "max_chunks")
    if not isinstance(out_dir, (str, os.PathLike)):
        raise TypeError(f"out_dir must be a path, got {type(out_dir).__name__}")
    if isinstance(mesh, MeshGraph):
        _metric_of(mesh.metric, metric_option, "mesh")
        graph = mesh
    else:
        graph = MeshGraph(as_mesh(mesh), metric=metric_option or "graph")
    bp = as_basepoints(basepoints, graph.n_vertices)
    out = Path(out_dir)
    if out.exists() and not out.is_dir():
        raise ValueError(f"out_dir {str(out)!r} exists and is not a directory")
    out.mkdir(parents=True, exist_ok=True)

    h = mesh_hash(graph.mesh.vertices, graph.mesh.faces)
    params = _keyed({**options, "basepoints": array_hash(bp), "chunk_size": chunk_size}, graph.metric)
    key = cache_key("store", h, params)
    n_chunks = -(-bp.size // chunk_size)
    manifest = {
        "format": _STORE_FORMAT,
        "format_version": _STORE_VERSION,
        "key": key,
        "mesh_sha256": h,
        "n_vertices": graph.n_vertices,
        "n_diagrams": int(bp.size),
        "chunk_size": chunk_size,
        "n_chunks": n_chunks,
        "options": _keyed(options, graph.metric),
        "version": library_version(),
        "chunks": [_chunk_name(i) for i in range(n_chunks)],
        "complete": False,
    }
    mpath = out / _MANIFEST
    if mpath.exists():
        try:
            old = _read_manifest(out)
        except ValueError:
            if not overwrite:
                raise
            old = None
        if old is not None and old["key"] != key:
            if not overwrite:
                raise ValueError(
                    f"out_dir {str(out)!r} holds diagrams of another mesh or other parameters "
                    "(the manifest's key differs): use an empty directory, or overwrite=True"
                )
            for name in old.get("chunks", []):
                (out / name).unlink(missing_ok=True)
    _write_json(mpath, manifest)

    store = DiagramStore(out)
    todo = [i for i in range(n_chunks) if not store._valid(i)]
    bar = _progress(n_chunks, "chunks", "chunk", progress, 0)
    bar.update(n_chunks - len(todo))
    finished = max_chunks is None or len(todo) <= max_chunks
    todo = todo if max_chunks is None else todo[:max_chunks]
    try:
        for i in todo:
            ds = graph.diagrams(bp[i * chunk_size : (i + 1) * chunk_size], n_threads=n_threads,
                                **options)
            tagged = DiagramSet(ds.pairs, ds.offsets, ds.basepoints,
                                {**ds.metadata, "store_key": key, "chunk": i})
            tagged.save(out / _chunk_name(i))
            del ds, tagged
            bar.update(1)
    finally:
        bar.close()
    if finished:
        manifest["complete"] = True
        _write_json(mpath, manifest)
    return DiagramStore(out)


def _write_json(path: Path, record: dict) -> None:
    text = json.dumps(record, indent=1, sort_keys=True).encode()
    atomic_write(path, lambda fh: fh.write(text))


def _read_manifest(directory: Path) -> dict:
    p = directory / _MANIFEST
    if not p.is_file():
        raise FileNotFoundError(
            f"no {_MANIFEST} in {str(directory)!r}: not a directory written by compute_to_disk"
        )
    try:
        record = json.loads(p.read_text())
    except (OSError, UnicodeDecodeError, json.JSONDecodeError) as exc:
        raise ValueError(f"{str(p)!r} is not a readable manifest: {exc}") from None
    if not isinstance(record, dict) or record.get("format") != _STORE_FORMAT:
        raise ValueError(f"{str(p)!r} is not a geodesic_tda DiagramStore manifest")
    if int(record.get("format_version", 0)) > _STORE_VERSION:
        raise ValueError(
            f"{str(p)!r} has format version {record['format_version']}; this geodesic_tda reads "
            f"up to {_STORE_VERSION}: upgrade the package"
        )
    for field in ("key", "n_chunks", "chunks", "n_diagrams", "complete"):
        if field not in record:
            raise ValueError(f"{str(p)!r} is corrupt: no {field!r} field")
    return record


class DiagramStore(Sequence):
    """The chunks written by :func:`compute_to_disk`, read lazily.

    ``store[i]`` loads chunk ``i`` (a :class:`~geodesic_tda.diagrams.DiagramSet`),
    iteration yields the chunks in order, :meth:`load` joins them all.

    Parameters
    ----------
    directory : str or path-like
        A directory written by :func:`compute_to_disk`.

    Attributes
    ----------
    manifest : dict
        The run's description (mesh hash, options, chunk size, ...).
    """

    def __init__(self, directory: str | os.PathLike):
        self.directory = Path(directory)
        self.manifest = _read_manifest(self.directory)

    @property
    def complete(self) -> bool:
        """Whether the run finished (every chunk written)."""
        return bool(self.manifest["complete"])

    @property
    def n_diagrams(self) -> int:
        return int(self.manifest["n_diagrams"])

    def __len__(self) -> int:
        return int(self.manifest["n_chunks"])

    def _load(self, i: int) -> DiagramSet:
        p = self.directory / self.manifest["chunks"][i]
        ds = DiagramSet.load(p)  # ValueError if corrupt, FileNotFoundError if missing
        meta = dict(ds.metadata)
        if meta.pop("store_key", None) != self.manifest["key"] or meta.pop("chunk", None) != i:
            raise ValueError(f"{str(p)!r} belongs to another run than {str(self.directory)!r}")
        return DiagramSet(ds.pairs, ds.offsets, ds.basepoints, meta)

    def _valid(self, i: int) -> bool:
        try:
            self._load(i)
        except (ValueError, FileNotFoundError):
            return False
        return True

    def missing(self) -> list[int]:
        """Indices of the chunks not (validly) on disk; resume with :func:`compute_to_disk`."""
        return [i for i in range(len(self)) if not self._valid(i)]

    def __getitem__(self, index):
        if isinstance(index, slice):
            return [self[i] for i in range(len(self))[index]]
        n = len(self)
        i = int(index)
        if i < -n or i >= n:
            raise IndexError(f"chunk index {index} out of range for a store of {n} chunks")
        i %= n
        try:
            return self._load(i)
        except FileNotFoundError:
            raise FileNotFoundError(
                f"chunk {i} of {str(self.directory)!r} is missing: the run was interrupted; "
                "call compute_to_disk again with the same arguments to resume"
            ) from None

    def __iter__(self) -> Iterator[DiagramSet]:
        for i in range(len(self)):
            yield self[i]

    def load(self) -> DiagramSet:
        """All the diagrams as one DiagramSet (needs the memory of all of them)."""
        return DiagramSet.concatenate(list(self))

    def __repr__(self) -> str:
        state = "complete" if self.complete else "incomplete"
        return (
            f"DiagramStore({str(self.directory)!r}: {self.n_diagrams} diagrams in "
            f"{len(self)} chunks, {state})"
        )
