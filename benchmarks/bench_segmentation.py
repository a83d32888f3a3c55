"""Segmentation benchmark on the Labeled PSB sample: 14 categories, the literature's metrics.

For every category (10 meshes each): leave one mesh out (train on 9, predict the 10th) with
``VertexSegmenter``'s defaults, or with parameters changed by ``--option NAME=VALUE``
(repeatable). Scores per mesh: per-vertex accuracy, area-weighted face accuracy, and the
benchmark's Rand Index error (Chen, Golovinskiy, Funkhouser 2009; face-based, segments
connected, ``gt.evaluate.segmentation_scores``), with Hamming distance, consistency errors and
cut discrepancy beside it. Within-mesh 5% on Human (``--within``). The whole job on a 25k-vertex
Armadillo and fitting on nine of them (``--whole-job``).

Every mesh is prepared once (signatures and per-vertex columns) and kept on disk through
``gt.cache`` (``$GEODESIC_TDA_CACHE`` or ``/tmp/geodesic_tda_bench_segmentation``), so a rerun,
or another option that prepares meshes alike, starts from the cache. Results are written after
each category to ``benchmarks/results/bench_segmentation.json`` (and ``.md``), under a run label
(``defaults``, or the options); a rerun skips the categories its label already has with the same
parameters (``--fresh`` recomputes them), so an interrupted run resumes.

Reference columns: Rand Index error (%) of the SGP 2015 paper's table as reproduced in
Carriere's PhD thesis (second-hand): "S5+PDs", 5 training meshes with a subset of Kalogerakis'
features plus the topological signatures; "SB19", Kalogerakis et al. 2010 trained on 19 meshes.

Run: ``python benchmarks/bench_segmentation.py [--categories Human,Cup] [--within] [--whole-job]``.
"""

from __future__ import annotations

import argparse
import ast
import json
import os
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))

from _meshes import psb_root  # noqa: E402

from geodesic_tda import MeshGraph  # noqa: E402
from geodesic_tda._io import atomic_write  # noqa: E402
from geodesic_tda.cache import DiagramCache  # noqa: E402
from geodesic_tda.datasets import load_labeled_psb  # noqa: E402
from geodesic_tda.evaluate import format_table, leave_one_mesh_out, prepare_cached, within_mesh  # noqa: E402
from geodesic_tda.segmentation import VertexSegmenter  # noqa: E402

RESULTS = Path(__file__).resolve().parent / "results"
CACHE = Path(os.environ.get("GEODESIC_TDA_CACHE", "/tmp/geodesic_tda_bench_segmentation"))
CATEGORIES = ("Human", "Cup", "Glasses", "Airplane", "Ant", "Chair", "Table", "Hand", "Plier", "Armadillo",
              "Bust", "Mech", "Bearing", "Vase")
#: the categories whose meshes name their parts consistently (per-vertex accuracy is defined there)
CONSISTENT = tuple(c for c in CATEGORIES if c not in ("Bust", "Mech", "Bearing"))
#: Rand Index error in %: (S5+PDs, SB19), second-hand from Carriere's thesis
REFERENCES = {"Human": (11.3, 11.9), "Cup": (10.1, 9.9), "Glasses": (25.0, 13.7), "Airplane": (9.3, 7.9),
              "Ant": (1.5, 1.9), "Chair": (7.3, 5.4), "Table": (2.5, 6.2), "Hand": (12.0, 10.4),
              "Plier": (9.2, 5.4), "Armadillo": (8.3, 8.0), "Bust": (22.0, 21.4), "Mech": (17.0, 10.0),
              "Bearing": (11.2, 9.7), "Vase": (17.8, 16.0)}
#: leave-one-mesh-out per-vertex accuracy of the session-9 defaults (the table these must not fall below)
SESSION9 = {"Human": 0.905, "Ant": 0.984, "Hand": 0.926, "Airplane": 0.932}


def log(*a):
    print(*a, flush=True)


def parse_options(options: list[str]) -> dict:
    params = {}
    for option in options:
        name, _, value = option.partition("=")
        try:
            params[name] = ast.literal_eval(value)
        except (ValueError, SyntaxError):
            raise SystemExit(f"--option wants NAME=VALUE with a Python literal VALUE, got {option!r}") from None
    return params


def segmenter(params: dict, n_jobs: int) -> VertexSegmenter:
    return VertexSegmenter(random_state=0, n_jobs=n_jobs).set_params(**params)


def load_results() -> dict:
    path = RESULTS / "bench_segmentation.json"
    return json.loads(path.read_text()) if path.exists() else {"runs": {}}


def write_results(report: dict) -> None:
    RESULTS.mkdir(exist_ok=True)
    atomic_write(RESULTS / "bench_segmentation.json",
                 lambda f: f.write(json.dumps(report, indent=1, default=float).encode()))
    atomic_write(RESULTS / "bench_segmentation.md", lambda f: f.write(markdown(report).encode()))


def category_row(result, seconds: float) -> dict:
    d = result.as_dict()
    meshes = d["meshes"]
    seg = [m["segmentation"] for m in meshes]
    return {
        "vertex_accuracy": result.mean, "vertex_min": result.min, "face_accuracy": result.mean_face,
        "rand_index_error": 100 * result.mean_rand_index_error,
        "hamming_distance": 100 * float(np.mean([s["hamming_distance"] for s in seg])),
        "gce": 100 * float(np.mean([s["gce"] for s in seg])), "lce": 100 * float(np.mean([s["lce"] for s in seg])),
        "cut_discrepancy": 100 * float(np.nanmean([s["cut_discrepancy"] for s in seg])),
        "per_mesh": [{"mesh": m["mesh"], "n_vertices": m["n_vertices"], "vertex_accuracy": m["vertex_accuracy"],
                      "face_accuracy": m["face_accuracy"], "rand_index_error": 100 * m["segmentation"]["rand_index_error"],
                      "times": m["times"]} for m in meshes],
        "part_names": d["part_names"], "seconds": seconds,
    }


def screening_segmenter(meshes, prepared, params: dict, args) -> VertexSegmenter:
    """The cheap screen's segmenter: the default vectorizer fit once on 300 vertices of every
    mesh of the category and frozen (so each mesh's feature rows are computed once, not per
    fold), and ``--trees`` extra trees."""
    from sklearn.ensemble import ExtraTreesClassifier
    from sklearn.frozen import FrozenEstimator

    from geodesic_tda import DiagramSet
    from geodesic_tda.segmentation import default_vectorizer

    rng = np.random.default_rng(0)
    sample = [p.signatures.subset(np.sort(rng.choice(len(p.signatures), min(300, len(p.signatures)), replace=False)))
              for p in prepared]
    vectorizer = params.get("vectorizer") or default_vectorizer()
    vectorizer.fit(DiagramSet.concatenate(sample))
    return segmenter({**params, "vectorizer": FrozenEstimator(vectorizer),
                      "classifier": ExtraTreesClassifier(args.trees, n_jobs=args.n_jobs, random_state=0)}, args.n_jobs)


def run_categories(args, report: dict, label: str, params: dict) -> None:
    recorded = {**params, **({"screen": True, "trees": args.trees} if args.screen else {})}
    run = report["runs"].setdefault(label, {"params": recorded, "categories": {}})
    if run.get("params") != recorded:
        run.clear()
        run.update({"params": recorded, "categories": {}})
    store = DiagramCache(CACHE)
    for cat in args.categories:
        if cat in run["categories"] and not args.fresh:
            log(f"{cat}: in the results already ({label}), skipped")
            continue
        t0 = time.perf_counter()
        meshes = load_labeled_psb(args.root, cat)
        seg = segmenter(params, args.n_jobs)
        prepared = [prepare_cached(seg, MeshGraph(lm.mesh), store) for lm in meshes]  # kept on disk
        t_prep = time.perf_counter() - t0
        if args.screen:
            seg = screening_segmenter(meshes, prepared, params, args)
        r = leave_one_mesh_out(meshes, seg, cache=store)
        log(format_table(r))
        row = category_row(r, time.perf_counter() - t0)
        row["prepare_seconds"] = t_prep
        run["categories"][cat] = row
        run["load_average"] = os.getloadavg()[0]
        write_results(report)
        log(f"{cat}: vertex {row['vertex_accuracy']:.3f}, RI error {row['rand_index_error']:.2f}% "
            f"(references {REFERENCES[cat]}), {row['seconds']:.0f} s (preparing {t_prep:.0f} s)")


def run_within(args, report: dict, label: str, params: dict) -> None:
    meshes = load_labeled_psb(args.root, "Human")
    seg = segmenter(params, args.n_jobs)
    r = within_mesh(meshes, seg, train_fraction=0.05, random_state=0, cache=DiagramCache(CACHE))
    log(format_table(r))
    report["runs"].setdefault(label, {"params": params, "categories": {}})["within_human"] = {
        "mean": r.mean, "min": r.min, "per_mesh": [s.vertex_accuracy for s in r.scores],
        "rand_index_error": 100 * r.mean_rand_index_error}
    write_results(report)


def whole_job(lm, seg) -> dict:
    """Every stage of segmenting one mesh with the fitted segmenter ``seg``, timed."""
    t, t0 = {}, time.perf_counter()
    graph = MeshGraph(lm.mesh)
    prepared = seg.prepare(graph)
    t["prepare (signatures, profiles, local shape, frame)"] = time.perf_counter() - t0
    t0 = time.perf_counter()
    X = seg.features(prepared)
    t["features (vectorize, neighbourhood)"] = time.perf_counter() - t0
    t0 = time.perf_counter()
    P = seg.classify(X)
    if prepared.vertex_map is not None:  # max_vertices: rows of a decimated copy, to every vertex
        P = P[prepared.vertex_map]
    t["classify"] = time.perf_counter() - t0
    t0 = time.perf_counter()
    labels = seg.postprocess(graph, P).argmax(axis=1)
    t["postprocess: " + ", ".join(seg.acting_steps())] = time.perf_counter() - t0
    t["total"] = sum(t.values())
    t0 = time.perf_counter()
    pred = seg.predict(lm)
    t["predict() end to end"] = time.perf_counter() - t0
    assert np.array_equal(pred, seg.classes_[labels])
    return {"mesh": f"{lm.category} {lm.id}", "n_vertices": lm.n_vertices,
            "signed_vertices": len(prepared.signatures),
            "accuracy": float((pred == lm.vertex_labels).mean()), "seconds": t}


def run_whole_job(args, report: dict, label: str, params: dict) -> None:
    """Fit on nine Armadillos (timed, twice: the median), the whole job on the tenth (three times)."""
    meshes = load_labeled_psb(args.root, "Armadillo")
    job_mesh = max(meshes, key=lambda m: m.n_vertices)
    train = [m for m in meshes if m is not job_mesh][:9]
    fits, jobs = [], []
    for _ in range(2):
        t0 = time.perf_counter()
        seg = segmenter(params, args.n_jobs).fit(train)
        fits.append(time.perf_counter() - t0)
        log(f"fit on nine Armadillos: {fits[-1]:.1f} s")
    for _ in range(3):
        jobs.append(whole_job(job_mesh, seg))
        log("whole job: " + ", ".join(f"{k} {v:.2f}s" for k, v in jobs[-1]["seconds"].items()))
    total = [j["seconds"]["total"] for j in jobs]
    best = jobs[int(np.argsort(total)[len(total) // 2])]
    report["runs"].setdefault(label, {"params": params, "categories": {}})["whole_job"] = {
        "fit_nine_seconds": float(np.median(fits)), "fits": fits, "job": best, "totals": total,
        "load_average": os.getloadavg()[0]}
    write_results(report)


def summary(run: dict) -> dict:
    cats = run.get("categories", {})
    below = [c for c in cats if cats[c]["rand_index_error"] < min(REFERENCES[c])]
    consistent = [cats[c]["vertex_accuracy"] for c in CONSISTENT if c in cats]
    return {"n": len(cats), "below_both": below,
            "mean_vertex_consistent": float(np.mean(consistent)) if consistent else float("nan"),
            "min_vertex_consistent": float(np.min(consistent)) if consistent else float("nan"),
            "mean_ri": float(np.mean([cats[c]["rand_index_error"] for c in cats])) if cats else float("nan")}


def markdown(report: dict) -> str:
    out = ["# Segmentation benchmark: Labeled PSB, 14 categories", "",
           "Leave one mesh out per category (train on 9 meshes, predict the 10th), `VertexSegmenter` with "
           "`random_state=0`. Vertex: mean per-vertex accuracy (min over meshes); face: area-weighted per-face "
           "accuracy; RI err: 1 - Rand Index in %, face-based with connected segments as the benchmark's "
           "segEval computes it; HD, GCE, LCE, CD: Hamming distance, global and local consistency errors, cut "
           "discrepancy (%). References (Rand Index error %, second-hand from Carrière's thesis): S5+PDs (SGP "
           "2015: 5 training meshes, Kalogerakis features + signatures) and SB19 (Kalogerakis et al. 2010, 19 "
           "training meshes). Bold: below both references. Bust, Mech and Bearing name their parts "
           "inconsistently across meshes (per-vertex accuracy is not well defined there).", ""]
    for label, run in report["runs"].items():
        cats = run.get("categories", {})
        out += [f"## {label}", "", f"Parameters: `{run.get('params', {})}`", ""]
        if cats:
            out += ["| category | vertex | min | face | RI err | S5+PDs | SB19 | HD | GCE | LCE | CD | seconds |",
                    "|---|---|---|---|---|---|---|---|---|---|---|---|"]
            for c in CATEGORIES:
                if c not in cats:
                    continue
                r = cats[c]
                ri = f"{r['rand_index_error']:.2f}"
                if r["rand_index_error"] < min(REFERENCES[c]):
                    ri = f"**{ri}**"
                out.append(f"| {c}{'' if c in CONSISTENT else ' (names inconsistent)'} | {r['vertex_accuracy']:.3f} | "
                           f"{r['vertex_min']:.3f} | {r['face_accuracy']:.3f} | {ri} | {REFERENCES[c][0]} | "
                           f"{REFERENCES[c][1]} | {r['hamming_distance']:.1f} | {r['gce']:.1f} | {r['lce']:.1f} | "
                           f"{r['cut_discrepancy']:.1f} | {r['seconds']:.0f} |")
            s = summary(run)
            out += ["", f"{s['n']} categories: RI error below both references on {len(s['below_both'])} "
                        f"({', '.join(s['below_both'])}); mean RI error {s['mean_ri']:.2f}%; per-vertex accuracy over the "
                        f"consistent categories: mean {s['mean_vertex_consistent']:.3f}, lowest "
                        f"{s['min_vertex_consistent']:.3f}."]
            kept = [f"{c} {cats[c]['vertex_accuracy']:.3f} (session 9: {v})" for c, v in SESSION9.items() if c in cats]
            if kept:
                out.append("Against the session-9 table: " + ", ".join(kept) + ".")
            out.append("")
        w = run.get("within_human")
        if w:
            out += [f"Within-mesh 5%, Human: mean {w['mean']:.3f}, worst mesh {w['min']:.3f} "
                    f"({', '.join(f'{v:.3f}' for v in w['per_mesh'])}); RI error {w['rand_index_error']:.2f}%.", ""]
        j = run.get("whole_job")
        if j:
            job = j["job"]
            out += [f"Whole job on {job['mesh']} ({job['n_vertices']} vertices), median of {len(j['totals'])}: "
                    f"{np.median(j['totals']):.2f} s (" + ", ".join(f"{k} {v:.2f} s" for k, v in job["seconds"].items()
                                                                   if k != "total") + f"); fit on nine Armadillos "
                    f"{j['fit_nine_seconds']:.0f} s (median of {len(j['fits'])}); load average {j['load_average']:.1f}.", ""]
    if report.get("notes"):
        out += ["## Notes", "", report["notes"]]
    return "\n".join(out) + "\n"


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--categories", default=",".join(CATEGORIES), help="comma-separated (default: all 14)")
    p.add_argument("--option", action="append", default=[], metavar="NAME=VALUE",
                   help="a VertexSegmenter parameter changed from the defaults (repeatable)")
    p.add_argument("--label", help="the run's name in the results (default: 'defaults' or the options)")
    p.add_argument("--within", action="store_true", help="also within-mesh 5%% on Human")
    p.add_argument("--whole-job", action="store_true", help="also time fit and the whole job on Armadillo")
    p.add_argument("--no-loo", action="store_true", help="skip leave-one-mesh-out")
    p.add_argument("--fresh", action="store_true", help="recompute categories the results already have")
    p.add_argument("--screen", action="store_true",
                   help="a cheap screen: the vectorizer fit once per category (frozen), --trees extra trees")
    p.add_argument("--trees", type=int, default=100, help="trees of the screen's classifier (default 100)")
    p.add_argument("--notes", type=Path, help="a markdown file whose text becomes the results' notes")
    p.add_argument("--n-jobs", type=int, default=2)
    args = p.parse_args(argv)
    root = psb_root()
    if root is None:
        print("bench_segmentation: no Labeled PSB data (../shared/data/labeled_psb or $GTDA_PSB); nothing to do")
        return 0
    args.root = root
    args.categories = [c for c in args.categories.split(",") if c]
    unknown = set(args.categories) - set(CATEGORIES)
    if unknown:
        raise SystemExit(f"unknown categories {sorted(unknown)}; expected some of {', '.join(CATEGORIES)}")
    params = parse_options(args.option)
    label = args.label or (", ".join(f"{k}={v!r}" for k, v in params.items()) if params else "defaults")
    if args.screen and not args.label:
        label = f"screen ({args.trees} trees): {label}"
    report = load_results()
    if args.notes:
        report["notes"] = args.notes.read_text()
    if not args.no_loo:
        run_categories(args, report, label, params)
    if args.within:
        run_within(args, report, label, params)
    if args.whole_job:
        run_whole_job(args, report, label, params)
    write_results(report)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
