"""Engine benchmark: geodesic H0 diagrams for every vertex of a mesh.

Compares, on the same meshes in the same run:

(a) the straightforward script a researcher writes today: a networkx graph of
    the mesh edges, ``nx.single_source_dijkstra_path_length`` per basepoint and
    a ``gudhi.SimplexTree`` built per basepoint (vertices at -d, edges at the
    larger end), ``persistence()``;
(b) the fastest honest composite of existing libraries: one CSR matrix and
    ``scipy.sparse.csgraph.dijkstra`` (single source or batched, whichever the
    calibration measures faster), and ONE ``gudhi.SimplexTree`` holding every
    vertex and edge, whose filtration is reset and reassigned per basepoint with
    GUDHI's batch calls (the faster of two recipes), then ``compute_persistence``;
(c) this library, ``MeshGraph(mesh).diagrams(basepoints, n_threads=...)`` with
    one thread (c1) and all cores (c2);
(d) this library's Dijkstra alone, ``MeshGraph(mesh).distances(...)`` (one
    thread), called in chunks of basepoints so its dense (k, n) output stays
    bounded.

Every case runs in a fresh subprocess, which reports its own peak resident
memory. The slow baselines are timed on a seeded random sample of basepoints
and extrapolated to all vertices (marked as such); this library's all-vertex
times are measured directly (on the 100k mesh, on a sample too, plus one
streamed all-vertex run with all cores).

Usage::

    python benchmarks/bench_engine.py                 # full run (several minutes)
    python benchmarks/bench_engine.py --quick         # smoke run, < 1 minute
    python benchmarks/bench_engine.py --sizes 2k,5k --repeats 3 --out /tmp/b.json

Timings on a shared 2-core machine are noisy: medians of repeats are reported,
with the load average before and after the run.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import resource
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
DEFAULT_OUT = HERE / "results" / "bench_engine.json"
RESULT_TAG = "BENCH_RESULT "

# -- helpers shared by the worker cases ------------------------------------------------


def _mesh_edges(vertices: np.ndarray, faces: np.ndarray):
    """Distinct undirected edges (u < v) of the faces and their Euclidean lengths."""
    e = np.concatenate([faces[:, [0, 1]], faces[:, [1, 2]], faces[:, [2, 0]]], axis=0)
    e.sort(axis=1)
    e = e[e[:, 0] != e[:, 1]]
    e = np.unique(e, axis=0)
    w = np.linalg.norm(vertices[e[:, 0]] - vertices[e[:, 1]], axis=1)
    return e, w


def _atomic_write(path: Path, write) -> None:
    """Write a file atomically (temporary file in the same folder, then rename):
    ``geodesic_tda.diagrams.atomic_write``, or the same few lines when the package
    is not importable (the baselines-only mode)."""
    try:
        from geodesic_tda.diagrams import atomic_write
    except ImportError:
        pass
    else:
        atomic_write(path, write)
        return
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
    try:
        with os.fdopen(fd, "wb") as fh:
            write(fh)
            fh.flush()
            os.fsync(fh.fileno())
        os.replace(tmp, path)
    except BaseException:
        if os.path.exists(tmp):
            os.unlink(tmp)
        raise


def _sorted_pairs(d) -> np.ndarray:
    d = np.asarray(d, dtype=np.float64).reshape(-1, 2)
    return d[np.lexsort((d[:, 1], d[:, 0]))]


def _same_diagram(x, y, tol=1e-9) -> bool:
    x, y = _sorted_pairs(x), _sorted_pairs(y)
    if x.shape != y.shape:
        return False
    fx, fy = np.isfinite(x), np.isfinite(y)
    if not np.array_equal(fx, fy):
        return False
    return bool(np.all(np.abs(x[fx] - y[fy]) <= tol))


def _peak_rss_mb() -> float:
    """Peak resident set of this process (VmHWM), in MB."""
    try:
        with open("/proc/self/status") as fh:
            for line in fh:
                if line.startswith("VmHWM:"):
                    return int(line.split()[1]) / 1024.0
    except OSError:
        pass
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0


def _current_rss_mb() -> float:
    try:
        with open("/proc/self/status") as fh:
            for line in fh:
                if line.startswith("VmRSS:"):
                    return int(line.split()[1]) / 1024.0
    except OSError:
        pass
    return float("nan")


def _sample(n: int, k: int, seed: int) -> np.ndarray:
    rng = np.random.default_rng([seed, n])
    return np.sort(rng.choice(n, size=min(k, n), replace=False)).astype(np.int64)


def _cpu_s() -> float:
    r = resource.getrusage(resource.RUSAGE_SELF)
    return r.ru_utime + r.ru_stime


def _busy_cpu_s() -> float:
    """CPU seconds spent busy by the whole machine since boot (from /proc/stat)."""
    try:
        with open("/proc/stat") as fh:
            fields = [int(x) for x in fh.readline().split()[1:]]
    except (OSError, ValueError):
        return float("nan")
    idle = fields[3] + (fields[4] if len(fields) > 4 else 0)  # idle + iowait
    return (sum(fields[:8]) - idle) / os.sysconf("SC_CLK_TCK")


def _median(xs) -> float:
    return float(np.median(np.asarray(xs, dtype=np.float64)))


# -- baseline (a): networkx + a SimplexTree per basepoint ------------------------------


class NetworkxGudhi:
    """What a researcher writes today."""

    def __init__(self, vertices, faces):
        import networkx as nx

        e, w = _mesh_edges(vertices, faces)
        g = nx.Graph()
        g.add_nodes_from(range(vertices.shape[0]))
        g.add_weighted_edges_from(zip(e[:, 0].tolist(), e[:, 1].tolist(), w.tolist()))
        self.graph = g

    def diagram(self, basepoint: int) -> np.ndarray:
        import gudhi
        import networkx as nx

        dist = nx.single_source_dijkstra_path_length(self.graph, int(basepoint))
        st = gudhi.SimplexTree()
        for v, d in dist.items():
            st.insert([v], -d)
        for u, v in self.graph.edges():
            if u in dist and v in dist:
                st.insert([u, v], max(-dist[u], -dist[v]))
        st.persistence()
        return st.persistence_intervals_in_dimension(0)


# -- baseline (b): scipy Dijkstra + one reused SimplexTree ------------------------------


class ScipyGudhi:
    """The fastest composite of existing libraries we could write.

    ``recipe="reset"``: reset every filtration to +inf, lower the vertices to
    -d with ``insert_batch``, reset the edges to -inf and let
    ``make_filtration_non_decreasing`` raise each edge to the larger end.
    ``recipe="insert"``: reset to +inf, ``insert_batch`` the vertices at -d and
    the edges at the max of their ends (computed with numpy).
    """

    def __init__(self, vertices, faces, recipe: str = "reset"):
        import gudhi
        import scipy.sparse as sp

        n = vertices.shape[0]
        e, w = _mesh_edges(vertices, faces)
        self.edges = e
        self.csr = sp.csr_matrix(
            (np.r_[w, w], (np.r_[e[:, 0], e[:, 1]], np.r_[e[:, 1], e[:, 0]])), shape=(n, n)
        )
        # NB: gudhi 3.13's insert_batch silently does nothing when given a
        # stride-0 view such as arange(n)[None, :]: pass owned C-contiguous arrays.
        self.vertex_array = np.ascontiguousarray(np.arange(n, dtype=np.intc).reshape(1, n))
        self.edge_array = np.ascontiguousarray(e.T.astype(np.intc))
        st = gudhi.SimplexTree()
        st.insert_batch(self.vertex_array, np.zeros(n))
        st.insert_batch(self.edge_array, np.zeros(e.shape[0]))
        self.st = st
        self.recipe = recipe

    def distances(self, basepoints) -> np.ndarray:
        from scipy.sparse.csgraph import dijkstra

        return dijkstra(self.csr, directed=False, indices=basepoints)

    def persistence(self, dist_row: np.ndarray) -> np.ndarray:
        st = self.st
        f = -dist_row  # unreachable vertices would be -inf: the benchmark meshes are connected
        st.reset_filtration(np.inf, 0)
        st.insert_batch(self.vertex_array, f)
        if self.recipe == "reset":
            st.reset_filtration(-np.inf, 1)
            st.make_filtration_non_decreasing()
        else:
            e = self.edges
            st.insert_batch(self.edge_array, np.maximum(f[e[:, 0]], f[e[:, 1]]))
        st.compute_persistence()
        return st.persistence_intervals_in_dimension(0)

    def diagram(self, basepoint: int) -> np.ndarray:
        return self.persistence(self.distances(int(basepoint)))


# -- worker cases ----------------------------------------------------------------------


def _load_cached(spec):
    with np.load(spec["mesh_file"]) as z:
        return np.array(z["vertices"]), np.array(z["faces"])


def case_a(spec, v, f):
    t0 = time.perf_counter()
    base = NetworkxGudhi(v, f)
    build = time.perf_counter() - t0
    bps = _sample(v.shape[0], spec["sample"], spec["seed"])
    times = []
    for bp in bps:
        t0 = time.perf_counter()
        base.diagram(bp)
        times.append(time.perf_counter() - t0)
    return {"build_s": build, "basepoints": len(bps), "per_bp_s": times}


def case_b(spec, v, f):
    t0 = time.perf_counter()
    base = ScipyGudhi(v, f)
    build = time.perf_counter() - t0
    n = v.shape[0]
    bps = _sample(n, spec["sample"], spec["seed"])
    # calibration on a few other basepoints: Dijkstra one at a time vs batched,
    # and the two filtration recipes
    cal = _sample(n, min(16, n), spec["seed"] + 1)
    base.persistence(base.distances(int(cal[0])))  # warm-up (first calls pay set-up costs)
    t0 = time.perf_counter()
    for bp in cal:
        base.distances(int(bp))
    single = (time.perf_counter() - t0) / len(cal)
    t0 = time.perf_counter()
    rows = base.distances(cal)
    batched = (time.perf_counter() - t0) / len(cal)
    recipe_times = {}
    for recipe in ("reset", "insert"):
        base.recipe = recipe
        t0 = time.perf_counter()
        for r in rows:
            base.persistence(r)
        recipe_times[recipe] = (time.perf_counter() - t0) / len(cal)
    base.recipe = min(recipe_times, key=recipe_times.get)
    mode = "batched" if batched < single else "single"
    # the measured run: all sample basepoints, time per basepoint
    times = []
    if mode == "single":
        for bp in bps:
            t0 = time.perf_counter()
            base.diagram(bp)
            times.append(time.perf_counter() - t0)
    else:
        batch = max(1, int(32e6 // (8 * n)))  # rows of at most ~32 MB
        for s in range(0, len(bps), batch):
            chunk = bps[s : s + batch]
            t0 = time.perf_counter()
            rows = base.distances(chunk)
            for r in rows:
                base.persistence(r)
            per = (time.perf_counter() - t0) / len(chunk)
            times += [per] * len(chunk)
    return {
        "build_s": build,
        "basepoints": len(bps),
        "per_bp_s": times,
        "dijkstra_mode": mode,
        "recipe": base.recipe,
        "calibration_ms": {
            "dijkstra_single": single * 1e3,
            "dijkstra_batched": batched * 1e3,
            **{f"gudhi_{k}": t * 1e3 for k, t in recipe_times.items()},
        },
    }


def _engine():
    from geodesic_tda import Mesh
    from geodesic_tda.persistence import MeshGraph

    return Mesh, MeshGraph


def _build_graph(v, f, repeats):
    Mesh, MeshGraph = _engine()
    times = []
    graph = None
    for _ in range(max(1, repeats)):
        t0 = time.perf_counter()
        graph = MeshGraph(Mesh(v, f))
        times.append(time.perf_counter() - t0)
    return graph, times


def _latency(graph, bps, n_threads):
    times = []
    for bp in bps:
        t0 = time.perf_counter()
        graph.diagrams([int(bp)], n_threads=n_threads)
        times.append(time.perf_counter() - t0)
    return times


def case_c(spec, v, f):
    """Diagrams with ``n_threads`` threads: all vertices (or a sample), repeated."""
    n_threads = spec["n_threads"]
    graph, build = _build_graph(v, f, spec["repeats"])
    n = v.shape[0]
    bps = None if spec["all"] else _sample(n, spec["sample"], spec["seed"])
    k = n if bps is None else len(bps)
    graph.diagrams(_sample(n, 8, spec["seed"] + 2), n_threads=n_threads)  # warm-up
    times, n_pairs = [], None
    cpu0 = _cpu_s()
    for _ in range(spec["repeats"]):
        t0 = time.perf_counter()
        ds = graph.diagrams(bps, n_threads=n_threads)
        times.append(time.perf_counter() - t0)
        n_pairs = ds.n_pairs
        del ds
    cpu = _cpu_s() - cpu0
    out = {
        "cores_used": cpu / sum(times),
        "build_s": build,
        "basepoints": k,
        "all_vertices": bps is None,
        "runs_s": times,
        "n_pairs": int(n_pairs),
    }
    if spec.get("latency"):
        lat_bps = _sample(n, spec["latency"], spec["seed"] + 3)
        out["latency_s"] = _latency(graph, lat_bps, n_threads)
    return out


def case_d(spec, v, f):
    """Distances only (one thread), in chunks of basepoints."""
    graph, build = _build_graph(v, f, 1)
    n = v.shape[0]
    bps = np.arange(n, dtype=np.int64) if spec["all"] else _sample(n, spec["sample"], spec["seed"])
    chunk = max(1, int(spec.get("chunk_bytes", 32e6) // (8 * n)))
    graph.distances(bps[:8], n_threads=1)  # warm-up
    times = []
    cpu0 = _cpu_s()
    for _ in range(spec["repeats"]):
        t0 = time.perf_counter()
        for s in range(0, len(bps), chunk):
            d = graph.distances(bps[s : s + chunk], n_threads=1)
            del d
        times.append(time.perf_counter() - t0)
    return {
        "cores_used": (_cpu_s() - cpu0) / sum(times),
        "build_s": build,
        "basepoints": int(len(bps)),
        "all_vertices": bool(spec["all"]),
        "chunk": chunk,
        "runs_s": times,
    }


def case_shuffle(spec, v, f):
    """All-vertex diagrams (one thread), file order vs shuffled order, interleaved."""
    import _meshes

    vs, fs, perm = _meshes.shuffled(v, f, seed=spec["seed"])
    g_file, _ = _build_graph(v, f, 1)
    g_shuf, _ = _build_graph(vs, fs, 1)
    n = v.shape[0]
    g_file.diagrams([0, 1], n_threads=1)
    g_shuf.diagrams([0, 1], n_threads=1)
    t_file, t_shuf = [], []
    ds_file = ds_shuf = None
    for _ in range(spec["repeats"]):
        t0 = time.perf_counter()
        ds_file = g_file.diagrams(None, n_threads=1)
        t_file.append(time.perf_counter() - t0)
        t0 = time.perf_counter()
        ds_shuf = g_shuf.diagrams(None, n_threads=1)
        t_shuf.append(time.perf_counter() - t0)
    # new vertex i is old vertex perm[i]: its diagram must equal the original one
    check = _sample(n, 50, spec["seed"] + 4)
    same = all(_same_diagram(ds_shuf[i], ds_file[int(perm[i])]) for i in check)
    return {"file_runs_s": t_file, "shuffled_runs_s": t_shuf, "diagrams_equal": bool(same)}


def case_big_all(spec, v, f):
    """All vertices of a big mesh, all threads, streamed in chunks (output dropped
    after counting), optionally with min_persistence."""
    graph, build = _build_graph(v, f, 1)
    n = v.shape[0]
    chunk = spec["chunk"]
    limit = spec.get("limit") or n
    bps = np.arange(min(n, limit), dtype=np.int64)
    n_pairs = 0
    biggest = 0
    cpu0 = _cpu_s()
    t0 = time.perf_counter()
    for ds in graph.iter_diagrams(bps, chunk_size=chunk, n_threads=spec["n_threads"],
                                  min_persistence=spec["min_persistence"]):
        n_pairs += ds.n_pairs
        biggest = max(biggest, int(ds.sizes.max()) if len(ds) else 0)
        del ds
    elapsed = time.perf_counter() - t0
    return {
        "cores_used": (_cpu_s() - cpu0) / elapsed,
        "build_s": [build[0]],
        "basepoints": int(len(bps)),
        "chunk": chunk,
        "min_persistence": spec["min_persistence"],
        "elapsed_s": elapsed,
        "n_pairs": int(n_pairs),
        "pairs_MB": n_pairs * 16 / 1e6,
        "largest_diagram": biggest,
    }


def case_check(spec, v, f):
    """(a) == (b) (== engine, when importable), sorted pairs to 1e-9; distances
    of the engine == scipy to 1e-12."""
    bps = _sample(v.shape[0], spec["sample"], spec["seed"] + 5)
    a = NetworkxGudhi(v, f)
    b = ScipyGudhi(v, f)
    b2 = ScipyGudhi(v, f, recipe="insert")
    res = {"basepoints": bps.tolist(), "a_eq_b": True, "a_eq_b_insert": True}
    da = [a.diagram(bp) for bp in bps]
    for x, bp in zip(da, bps):
        res["a_eq_b"] &= _same_diagram(x, b.diagram(bp))
        res["a_eq_b_insert"] &= _same_diagram(x, b2.diagram(bp))
    res["points_per_diagram"] = [int(np.asarray(x).shape[0]) for x in da]
    try:
        Mesh, MeshGraph = _engine()
    except ImportError as exc:
        res["engine"] = f"not importable: {exc}"
        return res
    g = MeshGraph(Mesh(v, f))
    for threads in (1, 2):
        ds = g.diagrams(bps, n_threads=threads)
        res[f"a_eq_engine_t{threads}"] = all(_same_diagram(x, y) for x, y in zip(da, ds))
    ref = b.distances(bps)
    ours = g.distances(bps, n_threads=1)
    res["distances_max_abs_diff"] = float(np.max(np.abs(ours - ref)))
    res["distances_eq_scipy"] = res["distances_max_abs_diff"] <= 1e-12
    return res


CASES = {
    "a": case_a,
    "b": case_b,
    "c": case_c,
    "d": case_d,
    "shuffle": case_shuffle,
    "big_all": case_big_all,
    "check": case_check,
}


def worker_main(spec_json: str) -> None:
    spec = json.loads(spec_json)
    v, f = _load_cached(spec)
    rss0 = _current_rss_mb()
    load0 = os.getloadavg()[0]
    busy0, own0, wall0 = _busy_cpu_s(), _cpu_s(), time.perf_counter()
    out = CASES[spec["case"]](spec, v, f)
    busy1, own1, wall1 = _busy_cpu_s(), _cpu_s(), time.perf_counter()
    out["loadavg_1min_at_start"] = load0
    # cores kept busy by other processes while this case ran (noise indicator)
    out["other_cores_busy"] = max(0.0, ((busy1 - busy0) - (own1 - own0)) / (wall1 - wall0))
    out["peak_rss_MB"] = _peak_rss_mb()
    out["rss_before_case_MB"] = rss0
    sys.stdout.write(RESULT_TAG + json.dumps(out) + "\n")
    sys.stdout.flush()


# -- the driver ------------------------------------------------------------------------


def run_case(spec: dict, timeout: float) -> dict:
    cmd = [sys.executable, str(Path(__file__).resolve()), "--worker", json.dumps(spec)]
    t0 = time.perf_counter()
    try:
        proc = subprocess.run(cmd, capture_output=True, text=True, timeout=timeout)
    except subprocess.TimeoutExpired:
        return {"error": f"timed out after {timeout:.0f} s"}
    wall = time.perf_counter() - t0
    for line in proc.stdout.splitlines():
        if line.startswith(RESULT_TAG):
            out = json.loads(line[len(RESULT_TAG):])
            out["wall_s"] = wall
            return out
    tail = (proc.stderr or proc.stdout).strip().splitlines()[-3:]
    return {"error": f"exit code {proc.returncode}: " + " | ".join(tail)}


def machine_info() -> dict:
    info = {
        "python": platform.python_version(),
        "platform": platform.platform(),
        "cpu_count": os.cpu_count(),
        "cpu_model": platform.processor() or "unknown",
    }
    try:
        with open("/proc/cpuinfo") as fh:
            for line in fh:
                if line.startswith("model name"):
                    info["cpu_model"] = line.split(":", 1)[1].strip()
                    break
    except OSError:
        pass
    try:
        with open("/proc/meminfo") as fh:
            info["mem_total_MB"] = int(fh.readline().split()[1]) // 1024
    except (OSError, ValueError, IndexError):
        pass
    versions = {}
    for mod in ("numpy", "scipy", "gudhi", "networkx", "trimesh", "geodesic_tda"):
        try:
            versions[mod] = __import__(mod).__version__
        except Exception as exc:  # pragma: no cover - informative only
            versions[mod] = f"unavailable ({type(exc).__name__})"
    info["versions"] = versions
    return info


def engine_available() -> bool:
    code = "import geodesic_tda.persistence as p; p.MeshGraph"
    return subprocess.run([sys.executable, "-c", code], capture_output=True).returncode == 0


class Plan:
    """How much work each case does, by mesh size (full or quick)."""

    def __init__(self, quick: bool, repeats: int | None):
        self.quick = quick
        self.repeats = repeats

    def reps(self, n: int) -> int:
        if self.repeats is not None:
            return self.repeats
        if self.quick:
            return 1
        return 5 if n <= 6000 else (3 if n <= 12000 else 1)

    def sample_a(self, n: int) -> int:
        if self.quick:
            return 5
        return 40 if n <= 6000 else (20 if n <= 25000 else 3)

    def sample_b(self, n: int) -> int:
        if self.quick:
            return 20
        return 200 if n <= 6000 else (80 if n <= 25000 else 20)

    def engine_all(self, n: int) -> bool:
        return n <= 25000

    def sample_engine(self, n: int) -> int:
        return 200 if self.quick else 1000


def bench_mesh(name, mesh_file, n, n_edges, plan, args, has_engine, log):
    res = {"name": name, "n_vertices": n, "n_edges": n_edges}
    base = {"mesh_file": str(mesh_file), "seed": args.seed}
    reps = plan.reps(n)
    ncpu = os.cpu_count() or 1
    timeout = args.timeout

    def go(label, **spec):
        log(f"  {name}: {label} ...")
        t0 = time.perf_counter()
        out = run_case({**base, **spec}, timeout)
        log(f"  {name}: {label} done in {time.perf_counter() - t0:.1f} s"
            + (f"  ERROR {out['error']}" if "error" in out else ""))
        return out

    if n <= 25000:
        res["check"] = go("check (a) == (b) == engine, distances == scipy", case="check",
                          sample=3 if plan.quick else 4)
    res["a"] = go("(a) networkx + SimplexTree per basepoint", case="a", sample=plan.sample_a(n))
    res["b"] = go("(b) scipy + one reused SimplexTree", case="b", sample=plan.sample_b(n))
    if has_engine:
        all_v = plan.engine_all(n)
        common = dict(all=all_v, sample=plan.sample_engine(n), repeats=reps)
        res["c1"] = go("(c1) engine, 1 thread", case="c", n_threads=1, latency=20, **common)
        res["c2"] = go(f"(c2) engine, {ncpu} threads", case="c", n_threads=ncpu, latency=20, **common)
        res["d"] = go("(d) engine distances only, 1 thread", case="d", **common)
        if name == args.shuffle_mesh:
            res["shuffle"] = go("(c1) file order vs shuffled", case="shuffle",
                                repeats=1 if plan.quick else 3)
        if not all_v and args.big_all != "skip":
            limit = None if args.big_all == "full" else max(1, args.big_all_basepoints)
            if plan.quick:
                limit = min(limit or n, 500)
            res["big_all"] = go(
                f"all vertices streamed, {ncpu} threads", case="big_all", n_threads=ncpu,
                chunk=args.big_chunk, min_persistence=args.big_min_persistence, limit=limit,
            )
    return res


def summarize(res: dict) -> dict:
    """Per-mesh derived numbers: ms per basepoint, all-vertex seconds, ratios, memory."""
    n = res["n_vertices"]
    s = {"name": res["name"], "n_vertices": n, "n_edges": res["n_edges"]}
    for key in ("a", "b"):
        r = res.get(key, {})
        if "per_bp_s" in r:
            per = float(np.mean(r["per_bp_s"]))
            s[key] = {
                "ms_per_bp": per * 1e3,
                "ms_per_bp_median": _median(r["per_bp_s"]) * 1e3,
                "all_vertices_s": r["build_s"] + per * n,
                "extrapolated": True,
                "sample": r["basepoints"],
                "build_s": r["build_s"],
                "peak_MB": r["peak_rss_MB"],
            }
            s[key]["other_cores_busy"] = r.get("other_cores_busy")
            if key == "b":
                s[key]["config"] = f"{r['dijkstra_mode']} dijkstra, '{r['recipe']}' recipe"
    for key in ("c1", "c2", "d"):
        r = res.get(key, {})
        if "runs_s" in r:
            run = _median(r["runs_s"])
            per = run / r["basepoints"]
            build = _median(r["build_s"])
            s[key] = {
                "ms_per_bp": per * 1e3,
                "all_vertices_s": build + (run if r["all_vertices"] else per * n),
                "extrapolated": not r["all_vertices"],
                "sample": r["basepoints"],
                "build_s": build,
                "peak_MB": r["peak_rss_MB"],
            }
            if "latency_s" in r:
                s[key]["latency_ms"] = _median(r["latency_s"]) * 1e3
            if "n_pairs" in r:
                s[key]["pairs_per_diagram"] = r["n_pairs"] / r["basepoints"]
            s[key]["cores_used"] = r.get("cores_used")
            s[key]["other_cores_busy"] = r.get("other_cores_busy")

    def ratio(x, y):
        if x in s and y in s:
            return s[x]["ms_per_bp"] / s[y]["ms_per_bp"]
        return None

    s["ratios"] = {
        "a/c1": ratio("a", "c1"),
        "b/c1": ratio("b", "c1"),
        "c1/c2": ratio("c1", "c2"),
        "c1/d": ratio("c1", "d"),
    }
    if "c1" in s:
        s["all_vertex_speedup"] = {
            k: s[k]["all_vertices_s"] / s["c1"]["all_vertices_s"] for k in ("a", "b") if k in s
        }
    chk = res.get("check", {})
    if chk and "error" not in chk:
        keys = [k for k in chk if k.startswith(("a_eq_", "distances_eq"))]
        s["check"] = {"all_equal": all(bool(chk[k]) for k in keys), "basepoints": len(chk["basepoints"]),
                      **{k: chk[k] for k in keys}}
    elif chk:
        s["check"] = {"all_equal": False, "error": chk["error"]}
    sh = res.get("shuffle", {})
    if "file_runs_s" in sh:
        s["shuffle"] = {
            "file_s": _median(sh["file_runs_s"]),
            "shuffled_s": _median(sh["shuffled_runs_s"]),
            "ratio": _median(sh["shuffled_runs_s"]) / _median(sh["file_runs_s"]),
            "diagrams_equal": sh["diagrams_equal"],
        }
    ba = res.get("big_all", {})
    if "elapsed_s" in ba:
        s["big_all"] = {
            "basepoints": ba["basepoints"],
            "complete": ba["basepoints"] == n,
            "elapsed_s": ba["elapsed_s"],
            "extrapolated_all_s": ba["elapsed_s"] * n / ba["basepoints"],
            "peak_MB": ba["peak_rss_MB"],
            "pairs_MB_if_kept": ba["pairs_MB"] * n / ba["basepoints"],
            "chunk": ba["chunk"],
            "min_persistence": ba["min_persistence"],
        }
    return s


def targets(summaries: list[dict], ncpu: int) -> list[dict]:
    by = {s["name"]: s for s in summaries}
    out = []

    def add(what, value, ok, fmt):
        out.append({"target": what, "value": value, "pass": None if value is None else bool(ok),
                    "shown": "n/a" if value is None else fmt.format(value)})

    s5 = by.get("5k")
    if s5 and "c1" in s5:
        sp = s5.get("all_vertex_speedup", {})
        add("5k all-vertex: >= 80x faster than (a), 1 thread", sp.get("a"),
            sp.get("a", 0) >= 80, "{:.0f}x")
        add("5k all-vertex: >= 18x faster than (b), 1 thread", sp.get("b"),
            sp.get("b", 0) >= 18, "{:.2f}x")
        c2 = s5.get("c2", {}).get("all_vertices_s")
        add(f"5k all-vertex with {ncpu} threads < 0.8 s", c2, c2 is not None and c2 < 0.8, "{:.2f} s")
        sh = s5.get("shuffle", {}).get("ratio")
        add("5k shuffled / file order <= 1.10 (1 thread)", sh, sh is not None and sh <= 1.10, "{:.2f}")
    proc = [s for s in summaries if s["name"] in ("2k", "5k", "20k", "100k")]
    worst = [s["ratios"]["c1/d"] for s in proc if s["ratios"].get("c1/d") is not None]
    add("persistence overhead c1/d <= 1.2 (worst procedural mesh)", max(worst) if worst else None,
        worst and max(worst) <= 1.2, "{:.2f}")
    sp2 = [s["ratios"]["c1/c2"] for s in proc if s["ratios"].get("c1/c2") is not None]
    add(f"{ncpu} threads >= 1.8x one thread (worst procedural mesh)", min(sp2) if sp2 else None,
        sp2 and min(sp2) >= 1.8, "{:.2f}x")
    s100 = by.get("100k")
    lat = s100.get("c1", {}).get("latency_ms") if s100 else None
    add("100k single basepoint < 15 ms (1 thread)", lat, lat is not None and lat < 15, "{:.1f} ms")
    return out


def _fmt(x, digits=2, extrap=False):
    if x is None:
        return "–"
    if x >= 100:
        s = f"{x:,.0f}"
    elif x >= 10:
        s = f"{x:.1f}"
    else:
        s = f"{x:.{digits}f}"
    return f"~{s}" if extrap else s


def markdown(report: dict) -> str:
    sums = report["summaries"]
    ncpu = report["machine"]["cpu_count"]
    lines = []
    m = report["machine"]
    lines.append(
        f"Machine: {m['cpu_model']}, {ncpu} cores, Python {m['python']}, "
        f"numpy {m['versions'].get('numpy')}, scipy {m['versions'].get('scipy')}, "
        f"gudhi {m['versions'].get('gudhi')}, networkx {m['versions'].get('networkx')}. "
        f"Load average {report['loadavg_before'][0]:.2f} before, {report['loadavg_after'][0]:.2f} after "
        "(shared machine: timings are noisy)."
    )
    lines.append("")
    lines.append(
        "(a) networkx Dijkstra + a gudhi.SimplexTree per basepoint; (b) scipy.sparse.csgraph.dijkstra "
        "+ one reused SimplexTree (filtrations reset and reassigned per basepoint); "
        f"(c1)/(c2) geodesic_tda `MeshGraph.diagrams` on 1/{ncpu} threads; (d) geodesic_tda "
        "`MeshGraph.distances` alone, 1 thread. `~` = extrapolated from a seeded random sample "
        "of basepoints (count in brackets); other all-vertex times are measured. All-vertex "
        "times include building the graph."
    )
    lines.append("")
    lines.append("| mesh | V | E | (a) ms/bp | (b) ms/bp | (c1) ms/bp | (c2) ms/bp | (d) ms/bp "
                 "| (a) all s | (b) all s | (c1) all s | (c2) all s | (d) all s |")
    lines.append("|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|")
    for s in sums:
        row = [s["name"], f"{s['n_vertices']:,}", f"{s['n_edges']:,}"]
        for k in ("a", "b", "c1", "c2", "d"):
            x = s.get(k)
            row.append(_fmt(x["ms_per_bp"], 3) if x else "–")
        for k in ("a", "b", "c1", "c2", "d"):
            x = s.get(k)
            if not x:
                row.append("–")
            else:
                cell = _fmt(x["all_vertices_s"], 2, x["extrapolated"])
                if x["extrapolated"]:
                    cell += f" [{x['sample']}]"
                row.append(cell)
        lines.append("| " + " | ".join(row) + " |")
    lines.append("")
    lines.append("| mesh | a/c1 | b/c1 | c1/c2 | cores busy in (c2) | other load in (c1) / (c2), cores "
                 "| c1/d | 1-bp latency c1 ms | pairs/diagram | peak MB (a / b / c1 / c2 / d) |")
    lines.append("|---|---:|---:|---:|---:|---:|---:|---:|---:|---|")
    for s in sums:
        r = s["ratios"]
        c1 = s.get("c1", {})
        mem = " / ".join(_fmt(s[k]["peak_MB"], 0) if k in s else "–" for k in ("a", "b", "c1", "c2", "d"))
        lines.append("| " + " | ".join([
            s["name"],
            _fmt(r["a/c1"], 0) + ("x" if r["a/c1"] else ""),
            _fmt(r["b/c1"], 1) + ("x" if r["b/c1"] else ""),
            _fmt(r["c1/c2"], 2) + ("x" if r["c1/c2"] else ""),
            _fmt(s.get("c2", {}).get("cores_used"), 2),
            " / ".join(_fmt(s.get(k, {}).get("other_cores_busy"), 2) for k in ("c1", "c2")),
            _fmt(r["c1/d"], 2),
            _fmt(c1.get("latency_ms"), 2),
            _fmt(c1.get("pairs_per_diagram"), 1),
            mem,
        ]) + " |")
    extra = []
    for s in sums:
        if "shuffle" in s:
            sh = s["shuffle"]
            extra.append(
                f"- Vertex order ({s['name']}, 1 thread, all vertices): file order {sh['file_s']:.2f} s, "
                f"shuffled {sh['shuffled_s']:.2f} s, ratio {sh['ratio']:.2f} "
                f"(diagrams equal after relabelling: {sh['diagrams_equal']})."
            )
        if "big_all" in s:
            b = s["big_all"]
            what = "all" if b["complete"] else f"the first {b['basepoints']:,} (extrapolated ~{b['extrapolated_all_s']:.0f} s for all)"
            extra.append(
                f"- {s['name']}: {what} {s['n_vertices']:,} vertices as basepoints on {ncpu} threads, "
                f"streamed in chunks of {b['chunk']} (min_persistence={b['min_persistence']}): "
                f"{b['elapsed_s']:.1f} s, peak memory {b['peak_MB']:.0f} MB; keeping every "
                f"diagram would take ~{b['pairs_MB_if_kept']:.0f} MB of pairs."
            )
    checked = [s for s in sums if "check" in s]
    if checked:
        ok = all(s["check"]["all_equal"] for s in checked)
        extra.append(
            "- Cross-check on " + ", ".join(f"{s['name']} ({s['check'].get('basepoints', 0)} basepoints)" for s in checked)
            + ": (a), (b) and this library (1 and 2 threads) give "
            + ("identical diagrams (sorted pairs, 1e-9) and distances equal to SciPy's (1e-12)." if ok
               else "DIFFERENT results: see `check` in the JSON.")
        )
    if extra:
        lines.append("")
        lines += extra
    if report.get("targets"):
        lines.append("")
        lines.append("| target | measured | pass |")
        lines.append("|---|---:|:---:|")
        for t in report["targets"]:
            mark = "n/a" if t["pass"] is None else ("yes" if t["pass"] else "NO")
            lines.append(f"| {t['target']} | {t['shown']} | {mark} |")
    return "\n".join(lines) + "\n"


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0],
                                formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--sizes", default=None,
                   help="comma-separated meshes: 2k,5k,20k,100k and/or psb (the Labeled PSB "
                        "meshes, when present); default all (quick: 2k,5k)")
    p.add_argument("--repeats", type=int, default=None,
                   help="repeats per timed case (default 5 up to 6k vertices, 3 up to 12k, 1 above)")
    p.add_argument("--quick", action="store_true", help="smoke run in under a minute")
    p.add_argument("--out", default=str(DEFAULT_OUT),
                   help="JSON output (a .md table is written next to it)")
    p.add_argument("--seed", type=int, default=2015)
    p.add_argument("--shuffle-mesh", default="5k", help="mesh for the vertex-order test")
    p.add_argument("--big-all", choices=("full", "sample", "skip"), default="sample",
                   help="streamed all-vertex run on meshes above 25k vertices: every vertex "
                        "(100k: many minutes), the first --big-all-basepoints (extrapolated), or none")
    p.add_argument("--big-all-basepoints", type=int, default=2048)
    p.add_argument("--big-chunk", type=int, default=1024, help="basepoints per streamed chunk")
    p.add_argument("--big-min-persistence", type=float, default=0.0)
    p.add_argument("--timeout", type=float, default=1200.0, help="seconds per case")
    p.add_argument("--worker", help=argparse.SUPPRESS)
    args = p.parse_args(argv)
    if args.worker:
        worker_main(args.worker)
        return 0

    import _meshes

    if args.sizes is None:
        args.sizes = "2k,5k" if args.quick else "2k,5k,20k,100k,psb"
    names = [s.strip() for s in args.sizes.split(",") if s.strip()]
    for s in names:
        if s not in _meshes.SIZES and s != "psb":
            p.error(f"--sizes: unknown mesh {s!r}; expected some of {', '.join(_meshes.SIZES)}, psb")
    out_path = Path(args.out)
    if not out_path.parent.is_dir():
        p.error(f"--out: directory {str(out_path.parent)!r} does not exist")
    plan = Plan(args.quick, args.repeats)
    has_engine = engine_available()

    def log(msg):
        print(msg, file=sys.stderr, flush=True)

    if not has_engine:
        log("geodesic_tda.persistence is not importable: running the baselines only")
    t_start = time.perf_counter()
    load_before = os.getloadavg()
    meshes = []
    for s in names:
        if s == "psb":
            found = _meshes.psb_meshes()
            if not found:
                log("Labeled PSB data not found: skipping the psb meshes")
            meshes += list(found)
        else:
            meshes.append(s)
    report = {"machine": machine_info(), "options": {k: v for k, v in vars(args).items() if k != "worker"},
              "engine_available": has_engine, "loadavg_before": list(load_before)}
    results, summaries = [], []
    with tempfile.TemporaryDirectory(prefix="gtda_bench_") as tmp:
        files = {}
        for name in meshes:
            v, f = _meshes.load(name)
            files[name] = Path(tmp) / f"{name}.npz"
            np.savez(files[name], vertices=v, faces=f)
        for name in meshes:
            v, f = _meshes.load(name)
            n_edges = int(_mesh_edges(v, f)[0].shape[0])
            log(f"{name}: {v.shape[0]} vertices, {n_edges} edges")
            res = bench_mesh(name, files[name], int(v.shape[0]), n_edges, plan, args, has_engine, log)
            results.append(res)
            summaries.append(summarize(res))
    report["loadavg_after"] = list(os.getloadavg())
    report["total_wall_s"] = time.perf_counter() - t_start
    report["results"] = results
    report["summaries"] = summaries
    report["targets"] = targets(summaries, os.cpu_count() or 1) if has_engine else []
    md = markdown(report)

    _atomic_write(out_path, lambda fh: fh.write(json.dumps(report, indent=1).encode()))
    _atomic_write(out_path.with_suffix(".md"), lambda fh: fh.write(md.encode()))
    print(md)
    log(f"wrote {out_path} and {out_path.with_suffix('.md')} in {report['total_wall_s']:.0f} s")
    return 0


if __name__ == "__main__":
    sys.exit(main())
