"""Accuracy cost of segmenting without signing every vertex (geodesic_tda.transfer).

1. Labeled PSB (Human, Ant, Hand, Airplane), one split per category: the
   meshes at positions 1, 4 and 7 of the category (in id order) are tested,
   the default ``VertexSegmenter`` (random_state=0) is trained on the other
   seven. On each test mesh, end to end and timed: signing every vertex
   (the baseline, ``predict_large(size=1.0)`` = ``segmenter.predict_proba``)
   vs quadric decimation to 50% / 25% / 10% of the vertices with the
   collapse map, nearest and geodesic transfer, vs 25% / 10% random
   basepoints with geodesic and nearest transfer. Training signatures come
   from the cache of ``bench_segmentation.py`` when present (not timed).
2. A ~100k-vertex ``make_humanoid`` (seed 99), segmenter trained on six 5k
   humanoids: decimation to 10k and 5k vertices and 5000 / 2000 basepoints,
   each in its own subprocess (time, peak RSS, accuracy against the known
   labels); the all-vertex baseline is extrapolated from 500 random
   basepoints (signatures only).

Writes ``benchmarks/results/bench_large.json`` and ``.md``.
Run: ``python benchmarks/bench_large.py [--quick] [--n-jobs 2] [--skip-psb] [--skip-100k]``.
"""

from __future__ import annotations

import argparse
import json
import os
import pickle
import resource
import subprocess
import sys
import tempfile
import time
import warnings
from pathlib import Path

import numpy as np

from geodesic_tda import DiagramSet, MeshGraph, SeveralComponentsWarning
from geodesic_tda.diagrams import atomic_write

ROOT = Path(__file__).resolve().parents[2] / "shared" / "data" / "labeled_psb"
if not ROOT.is_dir():
    ROOT = Path("/work/shared/data/labeled_psb")
CATEGORIES = ("Human", "Ant", "Hand", "Airplane")
TEST_POSITIONS = (1, 4, 7)
RESULTS = Path(__file__).resolve().parent / "results"
CACHE = Path(os.environ.get("GEODESIC_TDA_CACHE", "/tmp/geodesic_tda_bench_segmentation"))

VARIANTS = [("full", None, None)] + [
    ("decimate", r, t) for r in (0.5, 0.25, 0.1) for t in ("map", "nearest", "geodesic")
] + [("sample", r, t) for r in (0.25, 0.1) for t in ("geodesic", "nearest")]
BIG_VARIANTS = [("decimate", 10000, "map"), ("decimate", 5000, "map"), ("decimate", 5000, "geodesic"),
                ("sample", 5000, "geodesic"), ("sample", 2000, "geodesic")]


def variant_name(method, size, transfer):
    if method == "full":
        return "every vertex (baseline)"
    what = f"{size:.0%}" if isinstance(size, float) else f"{size}"
    return f"{method} {what}, {transfer}"


def log(msg):
    print(msg, file=sys.stderr, flush=True)


def _status_mb(key):
    for line in Path("/proc/self/status").read_text().splitlines():
        if line.startswith(key + ":"):
            return float(line.split()[1]) / 1024.0
    return float("nan")


def reset_peak_rss():
    """Reset the kernel's peak-RSS mark (Linux >= 4.0); False where unsupported."""
    try:
        Path("/proc/self/clear_refs").write_text("5")
        return True
    except OSError:
        return False


def peak_rss_mb():
    peak = _status_mb("VmHWM")
    return peak if np.isfinite(peak) else resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0


# ---------------------------------------------------------------------------------------------
def train_signatures(cat, lm, graph, normalize, n_jobs):
    from geodesic_tda.segmentation import mesh_scale

    path = CACHE / f"{cat}_{lm.id}.npz"
    ds = DiagramSet.load(path) if path.exists() else None
    if ds is None or len(ds) != lm.n_vertices:
        ds = graph.diagrams(n_threads=n_jobs)
    s = mesh_scale(graph, normalize)
    return DiagramSet(ds.pairs / s, ds.offsets, ds.basepoints, {"normalize": normalize, "scale": s})


def segmenter_params(seg):
    """The segmenter's scalar parameters (what the run used, for the record)."""
    return {k: v for k, v in seg.get_params(deep=False).items()
            if v is None or isinstance(v, (bool, int, float, str, tuple))}


def run_psb(n_jobs, quick, report):
    from geodesic_tda.datasets import load_labeled_psb
    from geodesic_tda.segmentation import VertexSegmenter
    from geodesic_tda.transfer import predict_large

    rows = []
    cats = CATEGORIES[:1] if quick else CATEGORIES
    variants = VARIANTS if not quick else [v for v in VARIANTS if v[1] in (None, 0.1)]
    for cat in cats:
        meshes = load_labeled_psb(ROOT, cat)
        test_idx = [i for i in TEST_POSITIONS if i < len(meshes)]
        train = [m for i, m in enumerate(meshes) if i not in test_idx]
        seg = VertexSegmenter(random_state=0, n_jobs=n_jobs)
        t0 = time.perf_counter()
        graphs = [MeshGraph(m.mesh) for m in train]
        sigs = [train_signatures(cat, m, g, seg.normalize, n_jobs) for m, g in zip(train, graphs)]
        seg.fit_signatures(sigs, [m.vertex_labels for m in train], graphs)
        report["psb_segmenter"] = segmenter_params(seg)
        log(f"{cat}: trained on {[m.id for m in train]} in {time.perf_counter() - t0:.0f}s")
        for i in test_idx:
            lm = meshes[i]
            y = lm.vertex_labels
            keep = y >= 0
            for method, size, transfer in variants:
                t0 = time.perf_counter()
                if method == "full":
                    pred = predict_large(seg, lm, size=1.0)
                else:
                    pred = predict_large(seg, lm, method=method, size=size, transfer=transfer, random_state=0)
                sec = time.perf_counter() - t0
                acc = float((pred[keep] == y[keep]).mean())
                rows.append({"category": cat, "mesh": lm.id, "n_vertices": lm.n_vertices,
                             "variant": variant_name(method, size, transfer), "method": method,
                             "size": size, "transfer": transfer, "accuracy": acc, "seconds": sec})
                log(f"  {cat} {lm.id} ({lm.n_vertices}) {rows[-1]['variant']}: {acc:.3f} in {sec:.1f}s")
    return rows


def summarize_psb(rows):
    out = []
    names = list(dict.fromkeys(r["variant"] for r in rows))
    cats = list(dict.fromkeys(r["category"] for r in rows))
    base = {(r["category"], r["mesh"]): r for r in rows if r["method"] == "full"}
    for name in names:
        entry = {"variant": name}
        sel = [r for r in rows if r["variant"] == name]
        for cat in cats:
            cs = [r for r in sel if r["category"] == cat]
            entry[cat] = float(np.mean([r["accuracy"] for r in cs]))
        entry["mean"] = float(np.mean([entry[c] for c in cats]))
        entry["cost"] = float(np.mean([base[(r["category"], r["mesh"])]["accuracy"] - r["accuracy"] for r in sel]))
        entry["worst cost"] = float(np.max([base[(r["category"], r["mesh"])]["accuracy"] - r["accuracy"]
                                            for r in sel]))
        entry["time ratio"] = float(np.sum([r["seconds"] for r in sel]) /
                                    np.sum([base[(r["category"], r["mesh"])]["seconds"] for r in sel]))
        entry["seconds"] = float(np.sum([r["seconds"] for r in sel]))
        out.append(entry)
    return out


# ---------------------------------------------------------------------------------------------
def big_child(args):
    """One 100k variant in a fresh process: prints a JSON line."""
    from geodesic_tda.transfer import predict_large

    with open(args.segmenter, "rb") as fh:
        seg = pickle.load(fh)
    with open(args.mesh, "rb") as fh:
        big = pickle.load(fh)
    rss0 = _status_mb("VmRSS")
    reset = reset_peak_rss()
    method, size, transfer = args.child
    size = int(size)
    t0 = time.perf_counter()
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", SeveralComponentsWarning)
        pred = predict_large(seg, big, method=method, size=size, transfer=transfer, random_state=0)
    sec = time.perf_counter() - t0
    print(json.dumps({"variant": variant_name(method, size, transfer), "seconds": sec,
                      "accuracy": float((pred == big.vertex_labels).mean()),
                      "peak_rss_mb": peak_rss_mb(), "rss_before_mb": rss0, "peak_reset": reset}))


def run_big(n_jobs, quick):
    from geodesic_tda.datasets import make_humanoid, make_humanoid_dataset
    from geodesic_tda.segmentation import VertexSegmenter, signatures

    n = 30000 if quick else 100000
    t0 = time.perf_counter()
    big = make_humanoid(n, seed=99)
    t_make = time.perf_counter() - t0
    t0 = time.perf_counter()
    seg = VertexSegmenter(random_state=0, n_jobs=n_jobs).fit(make_humanoid_dataset(6, 5000, seed=3))
    t_fit = time.perf_counter() - t0
    graph = MeshGraph(big.mesh)
    k = 500
    bp = np.random.default_rng(0).choice(big.n_vertices, k, replace=False)
    t0 = time.perf_counter()
    signatures(graph, bp, normalize=seg.normalize, n_threads=n_jobs)
    t_sig = (time.perf_counter() - t0) * big.n_vertices / k
    out = {"n_vertices": big.n_vertices, "make_seconds": t_make, "fit_seconds": t_fit,
           "segmenter": segmenter_params(seg),
           "extrapolated_all_vertex_signatures_seconds": t_sig, "extrapolated_from": k, "variants": []}
    log(f"100k: {big.n_vertices} vertices; all-vertex signatures ~{t_sig:.0f}s (from {k})")
    with tempfile.TemporaryDirectory() as tmp:
        seg_path, mesh_path = Path(tmp) / "seg.pkl", Path(tmp) / "mesh.pkl"
        seg_path.write_bytes(pickle.dumps(seg))
        mesh_path.write_bytes(pickle.dumps(big))
        for method, size, transfer in BIG_VARIANTS:
            if quick:
                size = size // 2
            cmd = [sys.executable, __file__, "--child", method, str(size), transfer,
                   "--segmenter", str(seg_path), "--mesh", str(mesh_path)]
            res = subprocess.run(cmd, capture_output=True, text=True, check=True)
            row = json.loads(res.stdout.strip().splitlines()[-1])
            out["variants"].append(row)
            log(f"  {row['variant']}: {row['accuracy']:.3f} in {row['seconds']:.1f}s, "
                f"peak RSS {row['peak_rss_mb']:.0f} MB (after loading {row['rss_before_mb']:.0f} MB)")
    return out


# ---------------------------------------------------------------------------------------------
def markdown(report) -> str:
    load = report.get("load_average")
    load = f" Load average {load[0]:.1f} before, {load[1]:.1f} after." if load else ""
    lines = ["# Segmenting big meshes: accuracy cost of not signing every vertex", "",
             f"Machine: {os.cpu_count()} cores (shared: timings are noisy), n_jobs={report['n_jobs']}. "
             f"Total {report['total_seconds']:.0f} s.{load} `geodesic_tda.transfer.predict_large`: "
             "probabilities (unsmoothed) are transferred, then smoothed once over the full mesh "
             "with the segmenter's smoothing.", ""]
    if report.get("psb_summary"):
        cats = [c for c in CATEGORIES if c in report["psb_summary"][0]]
        lines += ["## Labeled PSB", "",
                  "Protocol: per category the meshes at positions 1, 4, 7 (id order) are tested, the "
                  "default `VertexSegmenter` (random_state=0, n_jobs=2) is trained on the other 7. "
                  "Per-vertex accuracy (mean over the 3 test meshes); cost = baseline accuracy - "
                  "variant's, mean and worst over the test meshes; time = end-to-end prediction "
                  "time (signatures, decimation, features, classifier, transfer, smoothing) "
                  "relative to the baseline, summed over the test meshes.", "",
                  "| variant | " + " | ".join(cats) + " | mean | cost | worst cost | time |",
                  "|---|" + "---:|" * (len(cats) + 4)]
        for e in report["psb_summary"]:
            lines.append(f"| {e['variant']} | " + " | ".join(f"{e[c]:.3f}" for c in cats) +
                         f" | {e['mean']:.3f} | {e['cost']:+.3f} | {e['worst cost']:+.3f} | "
                         f"{e['time ratio']:.2f}x ({e['seconds']:.0f} s) |")
        rows = report["psb_rows"]
        base = {(r["category"], r["mesh"]): r for r in rows if r["method"] == "full"}
        worst = max((r for r in rows if r["method"] != "full"),
                    key=lambda r: base[(r["category"], r["mesh"])]["accuracy"] - r["accuracy"])
        b = base[(worst["category"], worst["mesh"])]
        spread = {}
        for e in report["psb_summary"]:
            key = e["variant"].rsplit(",", 1)[0]
            spread.setdefault(key, []).append(e["mean"])
        spread = max(max(v) - min(v) for v in spread.values())
        lines += ["", f"Transfers (collapse map, nearest, geodesic) of one prediction differ by at most "
                  f"{spread:.3f} in mean accuracy.", "",
                  f"Segmenter: `{report.get('psb_segmenter')}` (plus the default vectorizer and "
                  "classifier).", ""]
        lines += [f"Worst single case: {worst['category']} {worst['mesh']} ({worst['n_vertices']:,} "
                  f"vertices), {worst['variant']}: {b['accuracy']:.3f} -> {worst['accuracy']:.3f}. "
                  "Per-mesh numbers are in the json.", ""]
    elif report.get("psb_skipped"):
        lines += ["## Labeled PSB", "", report["psb_skipped"], ""]
    big = report.get("big")
    if big:
        lines += [f"## A {big['n_vertices']:,}-vertex procedural humanoid", "",
                  f"`make_humanoid(100000, seed=99)` ({big['make_seconds']:.1f} s to build); default "
                  f"segmenter trained on six 5k humanoids ({big['fit_seconds']:.0f} s). Signing every "
                  f"vertex would take ~{big['extrapolated_all_vertex_signatures_seconds']:.0f} s for the "
                  f"signatures alone (extrapolated from {big['extrapolated_from']} random basepoints), "
                  "before vectorizing and classifying 100k diagrams (bench_engine measured ~680 s on "
                  "an unloaded machine). Each variant runs in its own "
                  "process; peak RSS is that process's peak during the prediction (the mark is reset "
                  "after loading the mesh and the pickled segmenter, whose resident size is shown "
                  "apart and included).", "",
                  f"Segmenter: `{big.get('segmenter')}`.", "",
                  "| variant | accuracy (known labels) | seconds | peak RSS MB | resident before MB |",
                  "|---|---:|---:|---:|---:|"]
        for r in big["variants"]:
            lines.append(f"| {r['variant']} | {r['accuracy']:.3f} | {r['seconds']:.1f} | "
                         f"{r['peak_rss_mb']:.0f} | {r['rss_before_mb']:.0f} |")
        lines.append("")
    return "\n".join(lines)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="Human only, 10%% variants, a 30k mesh; saved in the temp folder")
    ap.add_argument("--n-jobs", type=int, default=2)
    ap.add_argument("--skip-psb", action="store_true")
    ap.add_argument("--skip-100k", action="store_true")
    ap.add_argument("--child", nargs=3, help=argparse.SUPPRESS)
    ap.add_argument("--segmenter", help=argparse.SUPPRESS)
    ap.add_argument("--mesh", help=argparse.SUPPRESS)
    args = ap.parse_args(argv)
    if args.child:
        return big_child(args)
    warnings.simplefilter("ignore", SeveralComponentsWarning)
    t_start = time.perf_counter()
    report = {"n_jobs": args.n_jobs, "quick": args.quick}
    load_before = os.getloadavg()[0]
    if not args.skip_psb:
        if not ROOT.is_dir():
            msg = f"Labeled PSB not found at {ROOT}: PSB part skipped"
            log(msg)
            report["psb_skipped"] = msg
        else:
            rows = run_psb(args.n_jobs, args.quick, report)
            report["psb_rows"] = rows
            report["psb_summary"] = summarize_psb(rows)
    if not args.skip_100k:
        report["big"] = run_big(args.n_jobs, args.quick)
    report["total_seconds"] = time.perf_counter() - t_start
    report["load_average"] = [load_before, os.getloadavg()[0]]
    out = Path(tempfile.gettempdir()) if args.quick else RESULTS  # a quick run is not a result
    out.mkdir(exist_ok=True)
    atomic_write(out / "bench_large.json", lambda f: f.write(json.dumps(report, indent=1, default=float).encode()))
    atomic_write(out / "bench_large.md", lambda f: f.write(markdown(report).encode()))
    log(f"saved {out / 'bench_large.json'} and .md ({report['total_seconds']:.0f}s)")
    print(markdown(report))


if __name__ == "__main__":
    main()
