"""Vectorizers: geodesic_tda.vectorize against gudhi.representations, same data, same run.

The diagrams are the all-vertex diagrams of a ~10k-vertex mesh: Labeled PSB
Human 2 (10,050 vertices) when ``../shared/data/labeled_psb`` is there,
otherwise the procedural creature of ``benchmarks/_meshes.py``; with
``--synthetic`` (or when the engine cannot be imported) a synthetic set of
10,000 diagrams shaped like the engine's (one ``(b, inf)`` point and 5-60
finite points with birth < death <= 0 each). As a GUDHI user would, the finite
parts are taken with ``DiagramSelector(use=True)`` (GUDHI's on the list of
arrays, ours on the DiagramSet), then each vectorizer runs ``fit_transform``
at GUDHI's default parameters. GUDHI and geodesic_tda alternate within each
repeat, so both see the same machine load; the table shows medians. For the
vectorizers with C++ kernels (Landscape, Silhouette, PersistenceImage) the
numpy stand-ins that run without the compiled extension are timed too, in the
same alternation (column "numpy").

    python benchmarks/bench_vectorize.py [--repeats 3] [--synthetic] [--quick]

Writes ``benchmarks/results/bench_vectorize.json``.
"""

from __future__ import annotations

import argparse
import contextlib
import io
import json
import os
import platform
import sys
import time
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))
sys.path.insert(0, str(HERE.parent / "src"))

import geodesic_tda  # noqa: E402
from geodesic_tda import DiagramSet  # noqa: E402
from geodesic_tda import vectorize as V  # noqa: E402
from geodesic_tda.diagrams import atomic_write  # noqa: E402
from geodesic_tda.vectorize import batch  # noqa: E402

PSB = Path(os.environ.get("GTDA_PSB_ROOT", HERE.parent.parent / "shared" / "data" / "labeled_psb"))


def synthetic_diagrams(n: int = 10_000, seed: int = 0) -> DiagramSet:
    """``n`` diagrams like the engine's: one essential point, 5-60 finite points, d <= 0."""
    rng = np.random.default_rng(seed)
    sizes = rng.integers(5, 61, size=n)
    m = int(sizes.sum())
    deaths = -0.3 * rng.exponential(1.0, size=m)
    births = deaths - 0.3 * rng.exponential(1.0, size=m)
    seg = np.repeat(np.arange(n), sizes)
    lowest = np.full(n, np.inf)
    np.minimum.at(lowest, seg, births)
    ecc = lowest - rng.random(n)
    pairs = np.empty((m + n, 2))
    offsets = np.zeros(n + 1, dtype=np.int64)
    np.cumsum(sizes + 1, out=offsets[1:])
    first = offsets[:-1]
    pairs[first] = np.column_stack([ecc, np.full(n, np.inf)])
    rest = np.setdiff1d(np.arange(m + n), first)
    pairs[rest] = np.column_stack([births, deaths])
    return DiagramSet(pairs, offsets, metadata={"source": f"synthetic n={n} seed={seed}"})


def mesh_diagrams(quick: bool) -> DiagramSet | None:
    if not hasattr(geodesic_tda, "MeshGraph"):
        return None
    if (PSB / "Human" / "2.off.gz").exists() and not quick:
        mesh, source = geodesic_tda.load_mesh(PSB / "Human" / "2.off.gz"), "Labeled PSB Human/2"
    else:
        import _meshes

        size = "2k" if quick else "20k"
        v, f = _meshes.creature_of_size(size) if hasattr(_meshes, "creature_of_size") else _meshes.creature(size)
        mesh, source = geodesic_tda.Mesh(v, f), f"procedural creature {size}"
    t = time.perf_counter()
    ds = geodesic_tda.MeshGraph(mesh).diagrams()
    ds.metadata["source"] = f"{source}, {mesh.vertices.shape[0]} vertices, all-vertex diagrams"
    ds.metadata["engine_seconds"] = time.perf_counter() - t
    return ds


def median_time(fn, repeats: int) -> tuple[float, list[float], object]:
    times, out = [], None
    for _ in range(repeats):
        t = time.perf_counter()
        out = fn()
        times.append(time.perf_counter() - t)
    return float(np.median(times)), times, out


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--synthetic", action="store_true", help="synthetic diagrams, no engine")
    ap.add_argument("--quick", action="store_true", help="small mesh / 2,000 diagrams (smoke run)")
    ap.add_argument("--out", default=str(HERE / "results" / "bench_vectorize.json"))
    args = ap.parse_args(argv)

    try:
        import gudhi
        import gudhi.representations as G
    except ImportError:
        print("gudhi is not installed: nothing to compare against")
        return 1

    ds = None if args.synthetic else mesh_diagrams(args.quick)
    if ds is None:
        ds = synthetic_diagrams(2_000 if args.quick else 10_000)
    as_list = [np.array(d) for d in ds]
    print(f"diagrams: {ds.metadata['source']}: {len(ds)} diagrams, {ds.n_pairs} pairs "
          f"(median {np.median(ds.sizes):.0f} per diagram)")

    t_g, _, g_finite = median_time(lambda: G.DiagramSelector(use=True).fit_transform(as_list), args.repeats)
    t_o, _, o_finite = median_time(lambda: V.DiagramSelector(use=True).fit_transform(ds), args.repeats)
    rows = [{"name": "DiagramSelector", "gudhi_s": t_g, "ours_s": t_o, "ratio": t_g / t_o, "max_abs_diff": 0.0}]

    cases = ["Landscape", "Silhouette", "PersistenceImage", "BettiCurve", "TopologicalVector"]
    kernels = batch.KERNELS
    with_cpp = {"Landscape", "Silhouette", "PersistenceImage"} if kernels is not None else set()
    for name in cases:
        g_times, o_times, n_times = [], [], []
        for _ in range(args.repeats):  # alternate, so both see the same load
            with contextlib.redirect_stdout(io.StringIO()):  # gudhi prints in some cases
                t = time.perf_counter()
                g_out = getattr(G, name)().fit_transform(g_finite)
                g_times.append(time.perf_counter() - t)
            t = time.perf_counter()
            o_out = getattr(V, name)().fit_transform(o_finite)
            o_times.append(time.perf_counter() - t)
            if name in with_cpp:
                batch.KERNELS = None
                try:
                    t = time.perf_counter()
                    n_out = getattr(V, name)().fit_transform(o_finite)
                    n_times.append(time.perf_counter() - t)
                finally:
                    batch.KERNELS = kernels
        diff = float(np.max(np.abs(np.asarray(g_out, float) - o_out))) if o_out.size else 0.0
        note = "" if name != "TopologicalVector" else "gudhi's is order dependent; ours follows the definition"
        tg, to = float(np.median(g_times)), float(np.median(o_times))
        row = {"name": name, "kernel": "C++" if name in with_cpp else "numpy",
               "gudhi_s": tg, "ours_s": to, "ratio": tg / to,
               "gudhi_times": g_times, "ours_times": o_times, "max_abs_diff": diff,
               "output_shape": list(o_out.shape), "note": note}
        if n_times:
            tn = float(np.median(n_times))
            n_diff = float(np.max(np.abs(np.asarray(g_out, float) - n_out))) if n_out.size else 0.0
            row.update({"numpy_s": tn, "numpy_ratio": tg / tn, "numpy_times": n_times,
                        "numpy_max_abs_diff": n_diff})
        rows.append(row)

    print(f"\n{'vectorizer':<18} {'gudhi (s)':>10} {'ours (s)':>10} {'ratio':>8} {'max |diff|':>11}"
          f" {'numpy (s)':>10} {'ratio':>8}")
    for r in rows:
        extra = f" {r['numpy_s']:>10.4f} {r['numpy_ratio']:>7.1f}x" if "numpy_s" in r else ""
        print(f"{r['name']:<18} {r['gudhi_s']:>10.4f} {r['ours_s']:>10.4f} {r['ratio']:>7.1f}x "
              f"{r['max_abs_diff']:>11.2e}{extra}")
    print("(TopologicalVector differs on purpose: see the class docstring)")

    result = {
        "benchmark": "bench_vectorize",
        "date": time.strftime("%Y-%m-%d %H:%M:%S"),
        "diagrams": {"source": ds.metadata["source"], "n_diagrams": len(ds), "n_pairs": ds.n_pairs,
                     "n_finite_pairs": o_finite.n_pairs,
                     "engine_seconds": ds.metadata.get("engine_seconds")},
        "parameters": "gudhi.representations defaults for every vectorizer",
        "kernels": (f"C++ geodesic_tda._core for {sorted(with_cpp)}, "
                    f"{batch.n_threads(len(o_finite))} threads" if with_cpp else "numpy only"),
        "repeats": args.repeats,
        "machine": {"python": platform.python_version(), "numpy": np.__version__,
                    "gudhi": gudhi.__version__, "cpus": os.cpu_count(),
                    "load_average": list(os.getloadavg()) if hasattr(os, "getloadavg") else None},
        "rows": rows,
    }
    out = Path(args.out)
    out.parent.mkdir(parents=True, exist_ok=True)
    atomic_write(out, lambda fh: fh.write(json.dumps(result, indent=2).encode()))
    print(f"saved {out}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
