"""Segmentation with either metric, on the meshes themselves and on remeshed copies.

For each category (default Human, Ant, Hand, Airplane) and each metric (``graph``, ``fmm``):
leave one mesh out with the cheap screen of ``bench_segmentation.py --screen`` (the default
vectorizer fit once per category and metric, frozen; ``--trees`` extra trees), training on
the nine original meshes, then predicting the held-out mesh twice: the mesh itself, and a
remeshed copy (quadric decimation to ``--fraction`` of its vertices, a new triangulation of
the same shape), whose labels are brought back to the original vertices through the collapse
map and scored against the original truth. So the copy's score says how well a model trained
on one triangulation carries to another; its drop from the original's is the triangulation's
effect on the metric.

Writes ``benchmarks/results/bench_remeshed.json`` and ``.md``.
Run: ``python benchmarks/bench_remeshed.py [--categories Human,Hand] [--fraction 0.5]``.
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))

import bench_segmentation as bench  # noqa: E402
from _meshes import psb_root  # noqa: E402

from geodesic_tda import MeshGraph  # noqa: E402
from geodesic_tda._io import atomic_write  # noqa: E402
from geodesic_tda.cache import DiagramCache  # noqa: E402
from geodesic_tda.datasets import load_labeled_psb  # noqa: E402
from geodesic_tda.evaluate import prepare_cached, score_mesh  # noqa: E402
from geodesic_tda.geometry.decimate import decimate  # noqa: E402

RESULTS = bench.RESULTS
METRICS = ("graph", "fmm")


def run_category(cat: str, metric: str, args, store) -> dict:
    meshes = load_labeled_psb(args.root, cat)
    base = bench.segmenter({"metric": metric}, args.n_jobs)
    prepared = [prepare_cached(base, MeshGraph(lm.mesh, metric=metric), store) for lm in meshes]
    copies = [decimate(lm.mesh, max(4, int(round(args.fraction * lm.n_vertices)))) for lm in meshes]
    prepared_copies = [prepare_cached(base, MeshGraph(c.mesh, metric=metric), store) for c in copies]
    screen = bench.screening_segmenter(meshes, prepared, {"metric": metric}, args)
    rows = []
    for i, lm in enumerate(meshes):
        rest = [j for j in range(len(meshes)) if j != i]
        screen.fit_prepared([prepared[j] for j in rest], [meshes[j].vertex_labels for j in rest])
        own = screen.classes_[screen.predict_proba_prepared(prepared[i]).argmax(axis=1)]
        on_copy = screen.classes_[screen.predict_proba_prepared(prepared_copies[i]).argmax(axis=1)]
        back = on_copy[copies[i].vertex_map]
        a, b = score_mesh(lm, own, None, str(lm.id)), score_mesh(lm, back, None, str(lm.id))
        rows.append({"mesh": lm.id, "n_vertices": lm.n_vertices, "copy_vertices": copies[i].n_vertices,
                     "vertex": a.vertex_accuracy, "ri": 100 * a.rand_index_error,
                     "copy_vertex": b.vertex_accuracy, "copy_ri": 100 * b.rand_index_error})
        bench.log(f"{cat} {metric} {lm.id}: own {a.vertex_accuracy:.3f} / {100 * a.rand_index_error:.2f}, "
                  f"copy {b.vertex_accuracy:.3f} / {100 * b.rand_index_error:.2f}")
    mean = {k: float(np.mean([r[k] for r in rows])) for k in ("vertex", "ri", "copy_vertex", "copy_ri")}
    return {"meshes": rows, **mean}


def markdown(report: dict) -> str:
    out = ["# Segmentation on remeshed copies, graph and fmm metrics", "",
           f"Leave one mesh out with the cheap screen ({report['trees']} extra trees, vectorizer frozen per "
           "category and metric), trained on the nine original meshes; each held-out mesh predicted as it "
           f"is and as a quadric-decimated copy of {report['fraction']:.0%} of its vertices (labels brought "
           "back through the collapse map, scored against the original truth). Mean per-vertex accuracy "
           "/ Rand Index error (%).", "",
           "| category | graph: mesh | graph: copy | fmm: mesh | fmm: copy |", "|---|---|---|---|---|"]
    for cat, by_metric in report["categories"].items():
        cells = []
        for metric in METRICS:
            r = by_metric.get(metric)
            cells += (["", ""] if r is None else
                      [f"{r['vertex']:.3f} / {r['ri']:.2f}", f"{r['copy_vertex']:.3f} / {r['copy_ri']:.2f}"])
        out.append(f"| {cat} | " + " | ".join(cells) + " |")
    return "\n".join(out) + "\n"


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--categories", default="Human,Ant,Hand,Airplane")
    p.add_argument("--metrics", default=",".join(METRICS))
    p.add_argument("--fraction", type=float, default=0.5)
    p.add_argument("--trees", type=int, default=100)
    p.add_argument("--n-jobs", type=int, default=2)
    args = p.parse_args(argv)
    args.root = psb_root()
    if args.root is None:
        print("no Labeled PSB data")
        return 0
    out = RESULTS / "bench_remeshed.json"
    report = json.loads(out.read_text()) if out.exists() else {}
    if report.get("fraction") != args.fraction or report.get("trees") != args.trees:
        report = {"fraction": args.fraction, "trees": args.trees, "categories": {}}
    store = DiagramCache(bench.CACHE)
    for cat in args.categories.split(","):
        for metric in args.metrics.split(","):
            if metric in report["categories"].get(cat, {}):
                continue
            t0 = time.perf_counter()
            report["categories"].setdefault(cat, {})[metric] = r = run_category(cat, metric, args, store)
            r["seconds"] = time.perf_counter() - t0
            r["load_average"] = os.getloadavg()[0]
            atomic_write(out, lambda fh: fh.write(json.dumps(report, indent=1).encode()))
            atomic_write(RESULTS / "bench_remeshed.md", lambda fh: fh.write(markdown(report).encode()))
    print(markdown(report))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
