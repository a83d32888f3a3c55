"""Geodesic benchmark: the fast-marching metric (``metric="fmm"``) against edge paths.

(a) accuracy against exact geodesics (pygeodesic, the MMP algorithm) from a
    few seeded sources on Labeled PSB meshes of 5k-10k vertices: median, 95th
    percentile and largest relative error, graph vs fmm;
(b) cost per basepoint, fmm vs graph, in the same run (alternated, repeated,
    medians and minima), 1 and 2 threads; all-vertex diagrams of the 5k
    procedural mesh on 2 threads, graph build included;
(c) convergence: a jittered icosphere (great-circle distance) and a jittered
    flat Delaunay grid (Euclidean distance), mean absolute error against the
    edge length, log-log (``bench_geodesic_convergence.png``);
(d) triangulation robustness: each PSB mesh and a quadric-decimated copy
    (fast_simplification); for seeded points of the copy and their nearest
    vertices on the original, the bottleneck distance between their diagrams
    divided by the mesh's diameter in that metric, graph vs fmm
    (``bench_geodesic_robustness.png``).

Usage::

    python benchmarks/bench_geodesic.py                 # everything (a few minutes)
    python benchmarks/bench_geodesic.py --parts a,c     # some parts
    python benchmarks/bench_geodesic.py --quick         # smaller, for a smoke run

Writes ``results/bench_geodesic.json`` and ``.md`` (and the two figures).
Timings on a shared machine are noisy: the load average is recorded, graph and
fmm are alternated within one process and compared by their ratio.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import sys
import time
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))

import _meshes  # noqa: E402

import geodesic_tda as gt  # noqa: E402

RESULTS = HERE / "results"
ACCURACY_MESHES = ("Human/3", "Ant/81", "Hand/181", "Airplane/61")
TARGETS = {"median": 0.01, "p95": 0.03, "cost": 2.5, "all_5k_2t": 1.7, "robust": 0.5}


def _psb(name: str):
    root = _meshes.psb_root()
    if root is None:
        return None
    for suffix in (".off.gz", ".off"):
        p = root / (name + suffix)
        if p.exists():
            m = gt.load_mesh(p)
            return np.array(m.vertices, dtype=np.float64), np.array(m.faces, dtype=np.int64)
    return None


def _load() -> str:
    return "{:.2f} {:.2f} {:.2f}".format(*os.getloadavg())


def _relative(d, exact):
    m = exact > 1e-7  # not the source itself (arccos rounds it to ~1e-8)
    return np.abs(d[m] - exact[m]) / exact[m]


# -- (a) accuracy -------------------------------------------------------------------------
def part_accuracy(names, n_sources: int, seed: int) -> list[dict]:
    import pygeodesic.geodesic as geodesic

    rows = []
    for name in names:
        mesh = _psb(name)
        if mesh is None:
            print(f"(a) {name}: Labeled PSB mesh not found, skipped")
            continue
        v, f = mesh
        sources = np.random.default_rng(seed).choice(len(v), n_sources, replace=False)
        mmp = geodesic.PyGeodesicAlgorithmExact(v, f)
        t = time.perf_counter()
        exact = np.array([mmp.geodesicDistances(np.array([s]), None)[0] for s in sources])
        t_mmp = (time.perf_counter() - t) / n_sources
        row = {"mesh": name, "n_vertices": len(v), "sources": sources.tolist(), "mmp_s_per_source": t_mmp}
        for metric in ("graph", "fmm"):
            g = gt.MeshGraph(v, f, metric=metric)
            r = _relative(g.distances(sources), exact)
            row[metric] = {"median": float(np.median(r)), "p95": float(np.percentile(r, 95)),
                           "max": float(r.max())}
            if metric == "fmm":
                row["obtuse_corners"], row["split_corners"] = (int(x) for x in gt._core.Graph(v, f, True, "fmm").fmm_obtuse)
                row["corners"] = 3 * len(f)
        rows.append(row)
        print(f"(a) {name}: graph median {100 * row['graph']['median']:.2f}% p95 {100 * row['graph']['p95']:.2f}% | "
              f"fmm median {100 * row['fmm']['median']:.2f}% p95 {100 * row['fmm']['p95']:.2f}% "
              f"max {100 * row['fmm']['max']:.1f}% (MMP {t_mmp:.2f} s/source)")
    return rows


# -- (b) cost -----------------------------------------------------------------------------
def _time(repeats: int, fn, *args, **kwargs) -> list[float]:
    """Wall times of ``repeats`` calls of ``fn(*args, **kwargs)``."""
    out = []
    for _ in range(repeats):
        t = time.perf_counter()
        fn(*args, **kwargs)
        out.append(time.perf_counter() - t)
    return out


def _all_vertices(v, f, metric: str, n_threads: int):
    return gt.MeshGraph(v, f, metric=metric).diagrams(n_threads=n_threads)


def part_cost(cases, repeats: int, n_basepoints: int, seed: int) -> dict:
    rows = []
    for name, (v, f) in cases:
        graphs = {m: gt.MeshGraph(v, f, metric=m) for m in ("graph", "fmm")}
        k = min(n_basepoints, len(v))
        bp = np.sort(np.random.default_rng(seed).choice(len(v), k, replace=False))
        row = {"mesh": name, "n_vertices": len(v), "n_basepoints": k}
        for threads in (1, 2):
            times = {"graph": [], "fmm": []}
            for _ in range(repeats):  # alternated, so both see the same load
                for m in ("graph", "fmm"):
                    times[m] += _time(1, graphs[m].diagrams, bp, n_threads=threads)
            for m in ("graph", "fmm"):
                row[f"{m}_{threads}t_ms_per_bp"] = 1e3 * float(np.median(times[m])) / k
                row[f"{m}_{threads}t_ms_per_bp_min"] = 1e3 * float(np.min(times[m])) / k
            row[f"ratio_{threads}t"] = row[f"fmm_{threads}t_ms_per_bp"] / row[f"graph_{threads}t_ms_per_bp"]
            row[f"ratio_{threads}t_min"] = row[f"fmm_{threads}t_ms_per_bp_min"] / row[f"graph_{threads}t_ms_per_bp_min"]
        build = {m: float(np.median(_time(3, gt.MeshGraph, v, f, metric=m))) for m in ("graph", "fmm")}
        row["build_s"] = build
        rows.append(row)
        print(f"(b) {name}: fmm/graph per basepoint {row['ratio_1t']:.2f}x (1 thread, min {row['ratio_1t_min']:.2f}x), "
              f"{row['ratio_2t']:.2f}x (2 threads, min {row['ratio_2t_min']:.2f}x); "
              f"graph {row['graph_1t_ms_per_bp']:.3f} ms, fmm {row['fmm_1t_ms_per_bp']:.3f} ms; "
              f"build graph {1e3 * build['graph']:.1f} ms, fmm {1e3 * build['fmm']:.1f} ms; load {_load()}")
    v, f = _meshes.creature_of_size("5k")
    all_times = {m: [] for m in ("graph", "fmm")}
    for _ in range(repeats):
        for m in ("graph", "fmm"):
            all_times[m] += _time(1, _all_vertices, v, f, m, 2)
    all_5k = {m: float(np.median(t)) for m, t in all_times.items()}
    all_5k_min = {m: float(np.min(t)) for m, t in all_times.items()}
    print(f"(b) 5k all-vertex diagrams on 2 threads (graph built too): graph {all_5k['graph']:.2f} s, "
          f"fmm {all_5k['fmm']:.2f} s (min {all_5k_min['fmm']:.2f} s)")
    return {"rows": rows, "all_5k_2t_s": all_5k, "all_5k_2t_s_min": all_5k_min}


# -- (c) convergence ------------------------------------------------------------------------
def jittered_sphere(subdivisions: int, seed: int = 0, jitter: float = 0.25):
    import trimesh

    ico = trimesh.creation.icosphere(subdivisions=subdivisions)
    v = np.array(ico.vertices, dtype=np.float64)
    f = np.asarray(ico.faces, dtype=np.int64)
    h = float(np.mean(np.linalg.norm(v[f[:, 0]] - v[f[:, 1]], axis=1)))
    v += jitter * h * np.random.default_rng(seed).uniform(-1, 1, v.shape)
    return v / np.linalg.norm(v, axis=1, keepdims=True), f, h


def flat_irregular(n: int, seed: int = 0, jitter: float = 0.3):
    from scipy.spatial import Delaunay

    x, y = np.meshgrid(np.linspace(0, 1, n), np.linspace(0, 1, n))
    p = np.c_[x.ravel(), y.ravel()]
    inner = ((p > 0) & (p < 1)).all(axis=1)
    p[inner] += np.random.default_rng(seed).uniform(-jitter, jitter, (inner.sum(), 2)) / (n - 1)
    return np.c_[p, np.zeros(len(p))], Delaunay(p).simplices.astype(np.int64), 1.0 / (n - 1)


def part_convergence(levels_sphere, levels_flat, png: Path) -> dict:
    out = {"sphere": [], "flat": []}
    for surface, levels in (("sphere", levels_sphere), ("flat", levels_flat)):
        for lv in levels:
            v, f, h = jittered_sphere(lv) if surface == "sphere" else flat_irregular(lv)
            sources = [0, len(v) // 3, len(v) // 2]
            if surface == "sphere":
                exact = np.arccos(np.clip(v[sources] @ v.T, -1.0, 1.0))
            else:
                exact = np.linalg.norm(v[sources][:, None, :] - v[None], axis=2)
            row = {"n_vertices": len(v), "h": h}
            for metric in ("graph", "fmm"):
                d = gt.MeshGraph(v, f, metric=metric).distances(sources)
                r = _relative(d, exact)
                row[metric] = {"mean_abs": float(np.mean(np.abs(d - exact))), "median_rel": float(np.median(r)),
                               "max_rel": float(r.max())}
            out[surface].append(row)
            print(f"(c) {surface} n={len(v)} h={h:.4f}: mean abs error graph {row['graph']['mean_abs']:.2e}, "
                  f"fmm {row['fmm']['mean_abs']:.2e}")
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, 2, figsize=(9, 3.8))
    for ax, surface in zip(axes, ("sphere", "flat")):
        rows = out[surface]
        h = np.array([r["h"] for r in rows])
        for metric, style in (("graph", "o-"), ("fmm", "s-")):
            err = np.array([r[metric]["mean_abs"] for r in rows])
            ax.loglog(h, np.maximum(err, 1e-16), style, label=metric)
        if surface == "sphere":
            ref = np.array([r["fmm"]["mean_abs"] for r in rows])[0] * h / h[0]
            ax.loglog(h, ref, "k:", label="slope 1")
        else:
            ax.text(0.03, 0.5, "fmm: exact but for the float geometry\nand a few slivers", transform=ax.transAxes,
                    fontsize=8)
        ax.set_xticks(h, [f"{x:.3g}" for x in h], fontsize=7)
        ax.minorticks_off()
        ax.set_xlabel("mean edge length h")
        ax.set_ylabel("mean |d - exact|")
        ax.set_title("jittered icosphere (great circles)" if surface == "sphere" else "flat Delaunay grid (Euclidean)")
        ax.invert_xaxis()
        ax.legend()
    fig.tight_layout()
    fig.savefig(png, dpi=110)
    plt.close(fig)
    fmm = [r["fmm"]["mean_abs"] for r in out["sphere"]]
    out["sphere_fmm_ratios"] = [b / a for a, b in zip(fmm, fmm[1:])]
    return out


# -- (d) robustness -------------------------------------------------------------------------
def part_robustness(names, reduction: float, n_points: int, seed: int, png: Path) -> list[dict]:
    import fast_simplification
    import gudhi
    from scipy.spatial import cKDTree

    rows = []
    for name in names:
        mesh = _psb(name)
        if mesh is None:
            print(f"(d) {name}: Labeled PSB mesh not found, skipped")
            continue
        v, f = mesh
        v2, f2 = fast_simplification.simplify(v, f, target_reduction=reduction)
        v2, f2 = np.asarray(v2, dtype=np.float64), np.asarray(f2, dtype=np.int64)
        pts2 = np.sort(np.random.default_rng(seed).choice(len(v2), min(n_points, len(v2)), replace=False))
        offset, pts1 = cKDTree(v).query(v2[pts2])
        row = {"mesh": name, "n_vertices": len(v), "n_vertices_decimated": len(v2), "n_points": len(pts2)}
        for metric in ("graph", "fmm"):
            g1, g2 = gt.MeshGraph(v, f, metric=metric), gt.MeshGraph(v2, f2, metric=metric)
            d1, d2 = g1.diagrams(pts1), g2.diagrams(pts2)
            diameter = float(g1.distance_profile(pts1, levels=[1.0])[:, 0].max())
            b = np.array([gudhi.bottleneck_distance(d1[i], d2[i]) for i in range(len(pts2))]) / diameter
            row[metric] = {"median": float(np.median(b)), "p90": float(np.percentile(b, 90)),
                           "mean": float(b.mean()), "diameter": diameter, "values": b.tolist()}
        row["offset_over_diameter"] = float(np.median(offset) / row["fmm"]["diameter"])
        row["ratio"] = row["fmm"]["median"] / row["graph"]["median"]
        rows.append(row)
        print(f"(d) {name} ({len(v)} -> {len(v2)} vertices): median bottleneck / diameter graph "
              f"{row['graph']['median']:.4f}, fmm {row['fmm']['median']:.4f} (fmm/graph {row['ratio']:.2f})")
    if rows:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt

        fig, ax = plt.subplots(figsize=(1.9 * len(rows) + 2, 3.8))
        data, labels, colors = [], [], []
        for r in rows:
            for metric, color in (("graph", "tab:gray"), ("fmm", "tab:blue")):
                data.append(r[metric]["values"])
                labels.append(f"{r['mesh']}\n{metric}")
                colors.append(color)
        parts = ax.boxplot(data, patch_artist=True, showfliers=False)
        for patch, color in zip(parts["boxes"], colors):
            patch.set_facecolor(color)
        ax.set_xticks(range(1, len(labels) + 1), labels, fontsize=7)
        ax.set_ylabel("bottleneck / diameter")
        ax.set_title(f"one shape, two triangulations (quadric decimation {int(100 * reduction)}%)")
        fig.tight_layout()
        fig.savefig(png, dpi=110)
        plt.close(fig)
    return rows


# -- report -----------------------------------------------------------------------------------
def _markdown(res: dict) -> str:
    lines = [f"Machine: {platform.processor() or platform.machine()}, {os.cpu_count()} cores, Python "
             f"{platform.python_version()}, numpy {np.__version__}, geodesic_tda {gt.__version__}. "
             f"Load average {res['load_before']} before, {res['load_after']} after (shared machine).", ""]
    checks = []
    if res.get("accuracy"):
        lines += ["## (a) Accuracy against exact geodesics (MMP, pygeodesic)", "",
                  "| mesh | V | obtuse corners (split) | graph median | graph p95 | graph max | fmm median | fmm p95 | fmm max | MMP s/source |",
                  "|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|"]
        for r in res["accuracy"]:
            lines.append(
                f"| {r['mesh']} | {r['n_vertices']:,} | {100 * r['obtuse_corners'] / r['corners']:.1f}% "
                f"({r['split_corners']:,} of {r['obtuse_corners']:,}) | {100 * r['graph']['median']:.2f}% | "
                f"{100 * r['graph']['p95']:.2f}% | {100 * r['graph']['max']:.1f}% | {100 * r['fmm']['median']:.2f}% | "
                f"{100 * r['fmm']['p95']:.2f}% | {100 * r['fmm']['max']:.1f}% | {r['mmp_s_per_source']:.2f} |")
        worst_med = max(r["fmm"]["median"] for r in res["accuracy"])
        worst_p95 = max(r["fmm"]["p95"] for r in res["accuracy"])
        checks.append(("fmm median relative error <= 1% (worst mesh)", f"{100 * worst_med:.2f}%", worst_med <= 0.01))
        checks.append(("fmm p95 relative error <= 3% (worst mesh)", f"{100 * worst_p95:.2f}%", worst_p95 <= 0.03))
        lines.append("")
    if res.get("cost"):
        c = res["cost"]
        lines += ["## (b) Cost per basepoint (diagrams), fmm vs graph, same run", "",
                  "| mesh | V | basepoints | graph 1t ms | fmm 1t ms | fmm/graph 1t (min) | graph 2t ms | fmm 2t ms | fmm/graph 2t (min) | build graph / fmm ms |",
                  "|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|"]
        for r in c["rows"]:
            lines.append(
                f"| {r['mesh']} | {r['n_vertices']:,} | {r['n_basepoints']:,} | {r['graph_1t_ms_per_bp']:.3f} | "
                f"{r['fmm_1t_ms_per_bp']:.3f} | {r['ratio_1t']:.2f}x ({r['ratio_1t_min']:.2f}x) | "
                f"{r['graph_2t_ms_per_bp']:.3f} | {r['fmm_2t_ms_per_bp']:.3f} | {r['ratio_2t']:.2f}x "
                f"({r['ratio_2t_min']:.2f}x) | {1e3 * r['build_s']['graph']:.1f} / {1e3 * r['build_s']['fmm']:.1f} |")
        speedup = np.median([r["graph_1t_ms_per_bp"] / r["graph_2t_ms_per_bp"] for r in c["rows"]])
        if speedup < 1.5:
            lines += ["", f"- In this run 2 threads ran the graph metric only {speedup:.2f}x faster than 1 (median "
                          "over meshes): other work held the second core, so the 2-thread times are those of "
                          "about one core."]
        lines += ["", f"- 5k all-vertex diagrams on 2 threads, graph built too (median of repeats): graph "
                      f"{c['all_5k_2t_s']['graph']:.2f} s, fmm {c['all_5k_2t_s']['fmm']:.2f} s "
                      f"(fastest {c['all_5k_2t_s_min']['fmm']:.2f} s).", ""]
        worst = max(max(r["ratio_1t"], r["ratio_2t"]) for r in c["rows"])
        checks.append(("fmm per basepoint <= 2.5x graph (worst mesh, 1 or 2 threads, medians)", f"{worst:.2f}x", worst <= 2.5))
        checks.append(("5k all-vertex fmm diagrams, 2 threads < 1.7 s", f"{c['all_5k_2t_s']['fmm']:.2f} s",
                       c["all_5k_2t_s"]["fmm"] < 1.7))
    if res.get("convergence"):
        cv = res["convergence"]
        lines += ["## (c) Convergence (mean absolute error; `bench_geodesic_convergence.png`)", "",
                  "| surface | V | h | graph mean abs | fmm mean abs | fmm median rel | fmm max rel |",
                  "|---|---:|---:|---:|---:|---:|---:|"]
        for surface in ("sphere", "flat"):
            for r in cv[surface]:
                lines.append(f"| {surface} | {r['n_vertices']:,} | {r['h']:.4f} | {r['graph']['mean_abs']:.2e} | "
                             f"{r['fmm']['mean_abs']:.2e} | {r['fmm']['median_rel']:.1e} | {r['fmm']['max_rel']:.1e} |")
        lines += ["", "- sphere, fmm error ratio per halving of h: "
                  + ", ".join(f"{x:.2f}" for x in cv["sphere_fmm_ratios"]) + " (first order: 0.5).", ""]
    if res.get("robustness"):
        lines += ["## (d) One shape, two triangulations (`bench_geodesic_robustness.png`)", "",
                  "Bottleneck distance between the diagrams of a point of the decimated copy and of its nearest "
                  "vertex on the original, over the original's diameter in that metric.", "",
                  "| mesh | V -> V' | points | nearest-vertex offset / diam | graph median | graph p90 | fmm median | fmm p90 | fmm/graph |",
                  "|---|---:|---:|---:|---:|---:|---:|---:|---:|"]
        for r in res["robustness"]:
            lines.append(f"| {r['mesh']} | {r['n_vertices']:,} -> {r['n_vertices_decimated']:,} | {r['n_points']} | "
                         f"{r['offset_over_diameter']:.4f} | {r['graph']['median']:.4f} | {r['graph']['p90']:.4f} | "
                         f"{r['fmm']['median']:.4f} | {r['fmm']['p90']:.4f} | {r['ratio']:.2f} |")
        worst = max(r["ratio"] for r in res["robustness"])
        checks.append(("fmm cuts the median normalized bottleneck at least in half (worst mesh)", f"{worst:.2f}", worst <= 0.5))
        lines.append("")
    if checks:
        lines += ["## Targets", "", "| target | measured | pass |", "|---|---:|:---:|"]
        lines += [f"| {t} | {m} | {'yes' if ok else 'no'} |" for t, m, ok in checks]
    return "\n".join(lines) + "\n"


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--parts", default="a,b,c,d", help="comma-separated parts among a, b, c, d (default all)")
    p.add_argument("--quick", action="store_true", help="smaller runs")
    p.add_argument("--repeats", type=int, default=5)
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--out", type=Path, default=RESULTS / "bench_geodesic.json")
    args = p.parse_args(argv)
    parts = set(args.parts.split(","))
    out_dir = args.out.parent
    out_dir.mkdir(parents=True, exist_ok=True)
    res: dict = {}
    if parts != {"a", "b", "c", "d"} and args.out.exists():  # some parts: keep the others' results
        res = json.loads(args.out.read_text())
    res.update({"load_before": _load(), "targets": TARGETS})
    names = ACCURACY_MESHES[:2] if args.quick else ACCURACY_MESHES
    if "a" in parts:
        res["accuracy"] = part_accuracy(names, 1 if args.quick else 3, args.seed)
    if "b" in parts:
        cases = [(s, _meshes.creature_of_size(s)) for s in (("2k", "5k") if args.quick else ("2k", "5k", "20k"))]
        for key, path in _meshes.psb_meshes().items():
            if key == "psb-human-1":
                m = gt.load_mesh(path)
                cases.append((key, (np.array(m.vertices), np.array(m.faces))))
        for name in names:
            mesh = _psb(name)
            if mesh is not None:
                cases.append((f"psb-{name.lower().replace('/', '-')}", mesh))
        res["cost"] = part_cost(cases, 2 if args.quick else args.repeats, 500 if args.quick else 2000, args.seed)
    if "c" in parts:
        res["convergence"] = part_convergence([1, 2, 3] if args.quick else [1, 2, 3, 4, 5],
                                              [9, 17, 33] if args.quick else [9, 17, 33, 65, 129],
                                              out_dir / "bench_geodesic_convergence.png")
    if "d" in parts:
        res["robustness"] = part_robustness(names, 0.5, 40 if args.quick else 200, args.seed,
                                            out_dir / "bench_geodesic_robustness.png")
    res["load_after"] = _load()
    args.out.write_text(json.dumps(res, indent=1) + "\n")
    md = _markdown(res)
    args.out.with_suffix(".md").write_text(md)
    print(md)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
