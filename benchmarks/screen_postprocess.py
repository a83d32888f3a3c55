"""Screen the segmenter's post-processing on saved raw probabilities, all 14 categories.

For each category, leave one mesh out once with the cheap screen of ``bench_segmentation.py
--screen`` (the default vectorizer fit once per category and frozen, ``--trees`` extra
trees): the classifier's raw probabilities of every held-out mesh and the fitted fold's
post-processing state are kept (``--raw DIR``, one ``.npz`` per category). Then every
variant of the post-processing parameters (``--variant NAME:PARAM=VALUE,...``, repeatable;
the defaults are always the first) is applied to the same raw probabilities, so a variant
costs a post-processing pass per mesh, not a fit. Scores: per-vertex accuracy, area-weighted
face accuracy and the benchmark's Rand Index error per category, as in bench_segmentation.

``--choose NAME,NAME,...`` adds a row that picks, for each held-out mesh, the variant among
those named with the lowest mean RI error over the category's other meshes: what an internal
cross-validation over the nine training meshes would choose, approximately (their
probabilities come from folds that trained on the held-out mesh too).

Writes ``benchmarks/results/screen_postprocess.json`` and ``.md`` (variants accumulate).
Run: ``python benchmarks/screen_postprocess.py --variant nocrease:smoothing_crease=0``.
"""

from __future__ import annotations

import argparse
import ast
import json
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

RESULTS = bench.RESULTS
FITTED = ("classes_", "region_counts_", "branch_counts_", "branch_purity_", "branch_layout_", "exclusive_",
          "classifier_")


def raw_category(cat: str, args) -> list[dict]:
    """Per held-out mesh: its raw probabilities and the fold's fitted post-processing state."""
    path = args.raw / f"{cat}.npz"
    if path.exists():
        z = np.load(path, allow_pickle=True)
        return list(z["folds"])
    meshes = load_labeled_psb(args.root, cat)
    seg = bench.segmenter({}, args.n_jobs)
    store = DiagramCache(bench.CACHE)
    prepared = [prepare_cached(seg, MeshGraph(lm.mesh), store) for lm in meshes]
    screen = bench.screening_segmenter(meshes, prepared, {}, args)
    folds = []
    for i, lm in enumerate(meshes):
        rest = [j for j in range(len(meshes)) if j != i]
        screen.fit_prepared([prepared[j] for j in rest], [meshes[j].vertex_labels for j in rest])
        P = screen.classify_prepared(prepared[i])
        state = {k: getattr(screen, k) for k in FITTED if hasattr(screen, k) and k != "classifier_"}
        folds.append({"mesh": lm.id, "proba": P, "state": state})
    args.raw.mkdir(parents=True, exist_ok=True)
    atomic_write(path, lambda fh: np.savez(fh, folds=np.array(folds, dtype=object)))
    return folds


def score_variant(cat: str, folds: list, params: dict, args) -> dict:
    from sklearn.dummy import DummyClassifier

    from geodesic_tda.segmentation import checks, exclusive_labels

    meshes = {lm.id: lm for lm in load_labeled_psb(args.root, cat)}
    scores = []
    for f in folds:
        lm = meshes[f["mesh"]]
        seg = bench.segmenter(params, args.n_jobs)
        for k, v in f["state"].items():
            setattr(seg, k, v)
        if "exclusive_" not in f["state"]:  # raw probabilities saved before merge_exclusive: from the fold's meshes
            classes = f["state"]["classes_"]
            seg.exclusive_ = exclusive_labels([checks.class_index(classes, m.vertex_labels)
                                               for m in meshes.values() if m.id != lm.id], classes.size)
        seg.classifier_ = DummyClassifier()  # post-processing needs a fitted segmenter, not its classifier
        Q = seg.postprocess(lm, f["proba"])
        scores.append(score_mesh(lm, seg.classes_[Q.argmax(axis=1)], None, str(lm.id)))
    return {"vertex_accuracy": float(np.mean([s.vertex_accuracy for s in scores])),
            "vertex_min": float(np.min([s.vertex_accuracy for s in scores])),
            "face_accuracy": float(np.mean([s.face_accuracy for s in scores])),
            "rand_index_error": 100 * float(np.mean([s.rand_index_error for s in scores])),
            "per_mesh_ri": [100 * s.rand_index_error for s in scores],
            "per_mesh_vertex": [s.vertex_accuracy for s in scores]}


def choose(report: dict, names: list[str], cat: str) -> dict:
    """Per held-out mesh, the variant of ``names`` whose mean RI error over the other meshes
    is lowest (ties: the earlier name), and that variant's scores of the held-out mesh."""
    rows = [report["variants"][n]["categories"][cat] for n in names]
    ri = np.array([r["per_mesh_ri"] for r in rows])
    vertex = np.array([r["per_mesh_vertex"] for r in rows])
    others = (ri.sum(axis=1, keepdims=True) - ri) / (ri.shape[1] - 1)
    pick = np.argmin(np.round(others, 9), axis=0)
    cols = np.arange(ri.shape[1])
    ri, vertex = ri[pick, cols], vertex[pick, cols]
    return {"vertex_accuracy": float(vertex.mean()), "rand_index_error": float(ri.mean()),
            "per_mesh_ri": ri.tolist(), "per_mesh_vertex": vertex.tolist(),
            "vertex_min": float(vertex.min()), "chosen": [names[k] for k in pick]}


def parse_variant(text: str) -> tuple[str, dict]:
    name, _, rest = text.partition(":")
    params = {}
    for item in filter(None, rest.split(",")):
        k, _, v = item.partition("=")
        params[k] = ast.literal_eval(v)
    return name, params


def markdown(report: dict) -> str:
    out = ["# Post-processing screen on saved raw probabilities", "",
           "Leave one mesh out per category with the cheap screen (vectorizer fit once per category, frozen; "
           f"{report.get('trees', 100)} extra trees), then each variant's post-processing on the same raw "
           "probabilities. Vertex accuracy / RI error (%) per category; bold where the RI error is below both "
           "references.", ""]
    cats = [c for c in bench.CATEGORIES if any(c in v["categories"] for v in report["variants"].values())]
    out.append("| variant | params | " + " | ".join(cats) + " | mean vertex (consistent) | RI below both |")
    out.append("|---|---|" + "---|" * len(cats) + "---|---|")
    for name, v in report["variants"].items():
        cells, below, cons = [], 0, []
        for c in cats:
            r = v["categories"].get(c)
            if r is None:
                cells.append("")
                continue
            ok = r["rand_index_error"] < min(bench.REFERENCES[c])
            below += ok
            if c in bench.CONSISTENT:
                cons.append(r["vertex_accuracy"])
            ri = f"{r['rand_index_error']:.2f}"
            cells.append(f"{r['vertex_accuracy']:.3f} / {'**' + ri + '**' if ok else ri}")
        out.append(f"| {name} | `{v['params']}` | " + " | ".join(cells)
                   + f" | {np.mean(cons) if cons else float('nan'):.4f} | {below} |")
    return "\n".join(out) + "\n"


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--categories", default=",".join(bench.CATEGORIES))
    p.add_argument("--variant", action="append", default=[], metavar="NAME:PARAM=VALUE,...")
    p.add_argument("--raw", type=Path, default=Path("/tmp/geodesic_tda_screen_raw"))
    p.add_argument("--trees", type=int, default=100)
    p.add_argument("--n-jobs", type=int, default=2)
    p.add_argument("--choose", metavar="NAME,NAME,...",
                   help="also pick among these variants per held-out mesh by the other meshes' RI error")
    p.add_argument("--choose-only", action="store_true",
                   help="with --choose: from the variants already in the results, scoring nothing again")
    args = p.parse_args(argv)
    args.root = psb_root()
    if args.root is None:
        print("no Labeled PSB data")
        return 0
    out = RESULTS / "screen_postprocess.json"
    report = json.loads(out.read_text()) if out.exists() else {"variants": {}, "trees": args.trees}
    variants = [("defaults", {})] + [parse_variant(v) for v in args.variant]
    for cat in args.categories.split(","):
        t0 = time.perf_counter()
        if not args.choose_only:
            folds = raw_category(cat, args)
            for name, params in variants:
                row = report["variants"].setdefault(name, {"params": params, "categories": {}})
                row["params"] = params
                row["categories"][cat] = r = score_variant(cat, folds, params, args)
                print(f"{cat:10s} {name:24s} vertex {r['vertex_accuracy']:.4f} (min {r['vertex_min']:.3f}) "
                      f"RI {r['rand_index_error']:.2f}  refs {bench.REFERENCES[cat]}", flush=True)
        if args.choose:
            names = args.choose.split(",")
            label = "chosen among " + ", ".join(names)
            row = report["variants"].setdefault(label, {"params": {"choose": names}, "categories": {}})
            row["categories"][cat] = r = choose(report, names, cat)
            print(f"{cat:10s} {label}: vertex {r['vertex_accuracy']:.4f} RI {r['rand_index_error']:.2f} "
                  f"({', '.join(r['chosen'])})", flush=True)
        atomic_write(out, lambda fh: fh.write(json.dumps(report, indent=1).encode()))
        atomic_write(RESULTS / "screen_postprocess.md", lambda fh: fh.write(markdown(report).encode()))
        print(f"{cat}: {time.perf_counter() - t0:.0f} s", flush=True)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
