"""Segmentation benchmark on the Labeled PSB sample (Human, Ant, Hand, Airplane).

1. Signatures: all-vertex diagrams of every mesh (timed; cached in
   ``$GEODESIC_TDA_CACHE`` or ``/tmp/geodesic_tda_bench_segmentation`` so grid
   runs and reruns do not recompute them).
4. Grid, leave-one-mesh-out per category: normalization x vectorizer x
   classifier, each fit scored with every smoothing (smoothing is applied to
   the same predicted probabilities, so it costs no refit). Cheaper settings
   than the final run (``--grid-train-size`` vertices per training mesh).
2. The defaults of ``VertexSegmenter`` (the grid's winner) through
   ``gt.evaluate``: within-mesh 5% on every Human mesh and leave-one-mesh-out
   on every category.
3. The whole job on a ~10k-vertex mesh (Human 2): signatures, vectorization,
   classification, smoothing, timed.

5. ``--option NAME=VALUE [--categories ...]``: instead of all the above,
   leave-one-mesh-out with the defaults but one parameter changed (e.g.
   ``distance_profile=20``; repeat ``--option`` to change several), added to the
   previous results file's options table.

Writes ``benchmarks/results/bench_segmentation.json`` and ``.md``.
Run: ``python benchmarks/bench_segmentation.py [--quick] [--n-jobs 2]``.
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import time
from pathlib import Path

import numpy as np
from sklearn.ensemble import ExtraTreesClassifier, RandomForestClassifier
from sklearn.neighbors import KNeighborsClassifier
from sklearn.pipeline import FeatureUnion, make_pipeline
from sklearn.preprocessing import StandardScaler

from geodesic_tda import DiagramSet, MeshGraph
from geodesic_tda.datasets import load_labeled_psb
from geodesic_tda.diagrams import atomic_write
from geodesic_tda.evaluate import format_table, leave_one_mesh_out, within_mesh
from geodesic_tda.segmentation import (
    PersistentPoints,
    VertexSegmenter,
    default_vectorizer,
    mesh_scale,
    remove_islands,
    smooth_probabilities,
)
from geodesic_tda.vectorize import BettiCurve, DiagramSelector, Landscape, Silhouette

ROOT = Path(__file__).resolve().parents[2] / "shared" / "data" / "labeled_psb"
if not ROOT.is_dir():
    ROOT = Path("/work/shared/data/labeled_psb")
CATEGORIES = ("Human", "Ant", "Hand", "Airplane")
RESULTS = Path(__file__).resolve().parent / "results"
CACHE = Path(os.environ.get("GEODESIC_TDA_CACHE", "/tmp/geodesic_tda_bench_segmentation"))

TARGETS = {"within Human (every mesh)": 0.95, "Human": 0.90, "Hand": 0.90, "Airplane": 0.90, "Ant": 0.97}
REFERENCES = {  # per-vertex accuracy on unseen meshes: SW-kernel SVM 2017 / plain pipeline
    "Human": (0.74, 0.80), "Airplane": (0.73, 0.80), "Ant": (0.92, 0.94), "Hand": (None, 0.81),
}


def vectorizers() -> dict:
    finite = lambda est: make_pipeline(DiagramSelector(use=True), est)  # noqa: E731
    return {
        "landscape 5x100": finite(Landscape(num_landscapes=5, resolution=100)),
        "silhouette 100": finite(Silhouette(resolution=100)),
        "points 10": PersistentPoints(n_points=10),
        "points 10 + landscape 5x50 (default)": default_vectorizer(),
        "points 20 + landscape 5x50 + betti 50": FeatureUnion([
            ("points", PersistentPoints(n_points=20)),
            ("landscape", finite(Landscape(num_landscapes=5, resolution=50))),
            ("betti", finite(BettiCurve(resolution=50))),
        ]),
    }


def classifiers(n_jobs: int) -> dict:
    return {
        "extra trees 300 (default)": ExtraTreesClassifier(300, n_jobs=n_jobs, random_state=0),
        "random forest 300": RandomForestClassifier(300, n_jobs=n_jobs, random_state=0),
        "kNN 15 (scaled)": make_pipeline(StandardScaler(), KNeighborsClassifier(15, n_jobs=n_jobs)),
    }


SMOOTHINGS = {  # (smooth_probabilities options, min_island)
    "none": (dict(method="none"), 0.0),
    "vote 20 x 0.9": (dict(method="vote", n_iter=20, strength=0.9), 0.0),
    "vote 20 x 0.9 + islands 0.01": (dict(method="vote", n_iter=20, strength=0.9), 0.01),
    "vote 20 x 0.9, crease 3 + islands 0.01 (default)": (dict(method="vote", n_iter=20, strength=0.9,
                                                              crease=3.0), 0.01),
    "vote 100 x 0.98": (dict(method="vote", n_iter=100, strength=0.98), 0.0),
    "crf 10 x 1.0": (dict(method="crf", n_iter=10, strength=1.0), 0.0),
}


def grid_configs(quick: bool) -> list:
    """(normalize, vectorizer, classifier) triples of the grid (not the full product)."""
    base = "points 10 + landscape 5x50 (default)"
    rows = [("area", "landscape 5x100", "random forest 300"),  # the plain pipeline of the issue
            ("area", base, "extra trees 300 (default)"),
            ("diameter", base, "extra trees 300 (default)")]
    if not quick:
        rows += [("none", base, "extra trees 300 (default)"),
                 ("area", base, "random forest 300"),
                 ("area", base, "kNN 15 (scaled)"),
                 ("area", "silhouette 100", "extra trees 300 (default)"),
                 ("area", "points 10", "extra trees 300 (default)"),
                 ("area", "points 20 + landscape 5x50 + betti 50", "extra trees 300 (default)")]
    return rows


# ---------------------------------------------------------------------------------------------
def load_all(categories, n_jobs):
    """Meshes, graphs and raw all-vertex diagrams (cached on disk), with the engine's time."""
    CACHE.mkdir(parents=True, exist_ok=True)
    data, times = {}, []
    for cat in categories:
        meshes = load_labeled_psb(ROOT, cat)
        entries = []
        for lm in meshes:
            path = CACHE / f"{cat}_{lm.id}.npz"
            graph = MeshGraph(lm.mesh)
            if path.exists():
                ds = DiagramSet.load(path)
                t = np.nan
            else:
                t0 = time.perf_counter()
                ds = graph.diagrams(n_threads=n_jobs)
                t = time.perf_counter() - t0
                ds.save(path)
            if len(ds) != lm.n_vertices:  # a stale cache
                ds = graph.diagrams(n_threads=n_jobs)
                ds.save(path)
            times.append({"category": cat, "mesh": lm.id, "n_vertices": lm.n_vertices,
                          "n_pairs": int(ds.n_pairs), "seconds": t})
            entries.append((lm, graph, ds))
        data[cat] = entries
    return data, times


def normalized(graph, ds, normalize):
    s = mesh_scale(graph, normalize)
    return DiagramSet(ds.pairs / s, ds.offsets, ds.basepoints, {"normalize": normalize, "scale": s})


def run_grid(data, configs, train_size, n_jobs, log):
    vecs, clfs = vectorizers(), classifiers(n_jobs)
    rows = []
    for normalize, vname, cname in configs:
        for cat, entries in data.items():
            sigs = [normalized(g, ds, normalize) for _, g, ds in entries]
            labels = [lm.vertex_labels for lm, _, _ in entries]
            acc = {s: [] for s in SMOOTHINGS}
            t_fit = t_pred = 0.0
            for i in range(len(entries)):
                seg = VertexSegmenter(vectorizer=vecs[vname], classifier=clfs[cname], normalize=normalize,
                                      train_size=train_size, random_state=0, n_jobs=n_jobs,
                                      smoothing="none", min_island=0.0)
                t0 = time.perf_counter()
                seg.fit_signatures(sigs[:i] + sigs[i + 1:], labels[:i] + labels[i + 1:],
                                   [e[1] for e in entries[:i] + entries[i + 1:]])
                t1 = time.perf_counter()
                P = seg.predict_proba_signatures(sigs[i], entries[i][1]) if seg.neighbourhood else \
                    seg.predict_proba_signatures(sigs[i])
                t_pred += time.perf_counter() - t1
                t_fit += t1 - t0
                for sname, (kw, min_island) in SMOOTHINGS.items():
                    pred = smooth_probabilities(entries[i][1], P, **kw).argmax(1)
                    if min_island:
                        pred = remove_islands(entries[i][1], pred, min_island)
                    acc[sname].append(float((seg.classes_[pred] == labels[i]).mean()))
            for sname, a in acc.items():
                rows.append({"category": cat, "normalize": normalize, "vectorizer": vname,
                             "classifier": cname, "smoothing": sname, "mean": float(np.mean(a)),
                             "min": float(np.min(a)), "per_mesh": a,
                             "fit_seconds": t_fit / len(entries), "predict_seconds": t_pred / len(entries)})
            best = max(acc, key=lambda s: np.mean(acc[s]))
            log(f"  grid {cat:9s} {normalize:8s} {vname[:28]:28s} {cname[:18]:18s} "
                f"none {np.mean(acc['none']):.3f}  best {best} {np.mean(acc[best]):.3f}  "
                f"fit {t_fit / len(entries):.1f}s")
    return rows


def whole_job(lm, seg):
    """Time every stage of segmenting one mesh with the fitted segmenter ``seg``."""
    t = {}
    t0 = time.perf_counter()
    graph = MeshGraph(lm.mesh)
    prepared = seg.prepare(graph)  # with the distance profiles and the local shape when on
    t["signatures" + (" + distance profiles" if seg.distance_profile else "")
      + (" + local shape" if seg.local_shape else "")] = time.perf_counter() - t0
    t0 = time.perf_counter()
    X = seg.features(prepared)
    t["vectorize" + (" + neighbourhood" if seg.neighbourhood else "")] = time.perf_counter() - t0
    t0 = time.perf_counter()
    P = seg.classify(X)
    t["classify"] = time.perf_counter() - t0
    t0 = time.perf_counter()
    labels = seg.postprocess(graph, P).argmax(axis=1)
    t[", ".join(seg.acting_steps())] = time.perf_counter() - t0
    t["total"] = sum(t.values())
    t0 = time.perf_counter()
    pred = seg.predict(lm)
    t["predict() end to end"] = time.perf_counter() - t0
    assert np.array_equal(pred, seg.classes_[labels])
    return {"mesh": f"{lm.category} {lm.id}", "n_vertices": lm.n_vertices,
            "accuracy": float((pred == lm.vertex_labels).mean()), "seconds": t}


def profile_cost(lm, n_jobs, train, seg, repeats=3):
    """predict() end to end of ``seg`` (fitted on ``train``; one with distance_profile=20 if it
    has none), the profiles read off the diagrams' Dijkstra runs (the library's path), against
    computing them in a second pass (the path before, still that of predict_proba_signatures)
    and against distance_profile=0, and against local_shape=False; medians of interleaved repeats."""
    from geodesic_tda.segmentation import signatures

    if not seg.distance_profile:
        seg = VertexSegmenter(random_state=0, n_jobs=n_jobs, distance_profile=20).fit(train)
    levels = seg.distance_profile
    plain = VertexSegmenter(random_state=0, n_jobs=n_jobs, distance_profile=0).fit(train)
    flat = VertexSegmenter(random_state=0, n_jobs=n_jobs, local_shape=False).fit(train)
    graph = MeshGraph(lm.mesh)
    fused, separate, without, shapeless = [], [], [], []
    for _ in range(repeats):
        t0 = time.perf_counter()
        a = seg.predict_proba(graph)
        fused.append(time.perf_counter() - t0)
        t0 = time.perf_counter()
        b = seg.predict_proba_signatures(signatures(graph, normalize=seg.normalize, n_threads=n_jobs), graph)
        separate.append(time.perf_counter() - t0)
        assert np.array_equal(a, b)
        t0 = time.perf_counter()
        plain.predict_proba(graph)
        without.append(time.perf_counter() - t0)
        t0 = time.perf_counter()
        flat.predict_proba(graph)
        shapeless.append(time.perf_counter() - t0)
    return {"levels": levels, "fused": float(np.median(fused)), "second pass": float(np.median(separate)),
            "without": float(np.median(without)), "without local shape": float(np.median(shapeless)),
            "repeats": repeats}


def _timed_job(entries, mesh_id, n_jobs, log):
    """The whole job on mesh ``mesh_id`` of ``entries``, the default segmenter trained on three
    other meshes of them, with the load it ran under: (job, mesh, training meshes, segmenter)."""
    lm_job = next(e[0] for e in entries if e[0].id == mesh_id)
    train = [e[0] for e in entries if e[0].id != mesh_id][:3]
    seg = VertexSegmenter(random_state=0, n_jobs=n_jobs).fit(train)
    job = whole_job(lm_job, seg)
    job["load_average"] = os.getloadavg()[0]
    log(f"whole job on {job['mesh']} ({job['n_vertices']} vertices): "
        + ", ".join(f"{k} {v:.2f}s" for k, v in job["seconds"].items()))
    return job, lm_job, train, seg


def timed_whole_job(humans, n_jobs, log) -> dict:
    """The whole job on Human 2, trained on three other Human meshes, with the load it ran under;
    and predict() with distance profiles, both ways."""
    job, lm_job, train, seg = _timed_job(humans, 2, n_jobs, log)
    job["distance_profile"] = p = profile_cost(lm_job, n_jobs, train, seg)
    log(f"predict() with distance_profile={p['levels']}: {p['fused']:.2f}s (profiles in a second "
        f"Dijkstra pass: {p['second pass']:.2f}s; distance_profile=0: {p['without']:.2f}s; "
        f"local_shape=False: {p['without local shape']:.2f}s)")
    return job


def timed_hand_job(hands, n_jobs, log) -> dict:
    """The whole job on Hand 182 (10,283 vertices), trained on three other hands: where the
    branch assignment and its layout search act (on Human 2 they do not)."""
    return _timed_job(hands, 182, n_jobs, log)[0]


def previous_report(previous, args, flag):
    """The previous results file (its notes replaced by --notes), or None if it is missing."""
    if not previous.exists():
        print(f"{flag} needs a previous results file, {previous} is missing")
        return None
    report = json.loads(previous.read_text())
    if args.notes is not None:
        report["notes"] = args.notes.read_text()
    return report


def run_option(args, previous, log) -> int:
    """Leave-one-mesh-out with one parameter changed from the defaults; merged into the previous results."""
    import ast

    report = previous_report(previous, args, "--option")
    if report is None:
        return 1
    params = {}
    for option in args.option:
        name, _, value = option.partition("=")
        try:
            params[name] = ast.literal_eval(value)
        except (ValueError, SyntaxError):
            print(f"--option wants NAME=VALUE with a Python literal VALUE, got {option!r}")
            return 1
    seg = VertexSegmenter(random_state=0, n_jobs=args.n_jobs).set_params(**params)
    data, _ = load_all(args.categories.split(","), args.n_jobs)
    label = ", ".join(f"{k}={v!r}" for k, v in params.items())
    row = report.setdefault("options", {}).setdefault(label, {})
    for cat, entries in data.items():
        t0 = time.perf_counter()
        r = leave_one_mesh_out([e[0] for e in entries], seg, diagrams=[e[2] for e in entries])
        log(format_table(r))
        row[cat] = {"mean": r.mean, "min": r.min,
                    "per_mesh": [m["vertex_accuracy"] for m in r.as_dict()["meshes"]],
                    "seconds": time.perf_counter() - t0}
        write_results(report)
    return 0


def write_results(report) -> None:
    """bench_segmentation.json and .md under benchmarks/results, atomically."""
    RESULTS.mkdir(exist_ok=True)
    atomic_write(RESULTS / "bench_segmentation.json",
                 lambda f: f.write(json.dumps(report, indent=1, default=float).encode()))
    atomic_write(RESULTS / "bench_segmentation.md", lambda f: f.write(markdown(report).encode()))


def markdown(report) -> str:
    out = ["# Segmentation benchmark (Labeled PSB sample)", "",
           f"Machine: {os.cpu_count()} cores (shared), n_jobs={report['n_jobs']}. "
           f"Per-vertex accuracy. Defaults of `VertexSegmenter`: {report['defaults']}.", ""]
    if not report.get("complete"):
        out += ["**Partial run** (interrupted): only the stages below were measured.", ""]
    w = report["within_mesh"] or {"meshes": [], "mean_vertex_accuracy": float("nan"),
                                  "min_vertex_accuracy": float("nan"), "mean_face_accuracy": float("nan")}
    out += ["## Within-mesh, 5% training vertices (Human)", "",
            "| mesh | vertices | vertex acc. | face acc. (area) |", "|---|---|---|---|"]
    for s in w["meshes"]:
        out.append(f"| {s['mesh']} | {s['n_vertices']} | {s['vertex_accuracy']:.3f} | {s['face_accuracy']:.3f} |")
    out += [f"| **mean / min** | | **{w['mean_vertex_accuracy']:.3f} / {w['min_vertex_accuracy']:.3f}** | "
            f"{w['mean_face_accuracy']:.3f} |", "", "target: >= 0.95 on every mesh (reference 0.92)", ""]
    out += ["## Leave-one-mesh-out (defaults)", "",
            "| category | mean | min | face (area) | target | references (SW-SVM 2017 / plain pipeline) |",
            "|---|---|---|---|---|---|"]
    for cat, r in report["leave_one_mesh_out"].items():
        ref = REFERENCES.get(cat, (None, None))
        refs = " / ".join("-" if x is None else f"{x:.2f}" for x in ref)
        out.append(f"| {cat} | {r['mean_vertex_accuracy']:.3f} | {r['min_vertex_accuracy']:.3f} | "
                   f"{r['mean_face_accuracy']:.3f} | {TARGETS.get(cat, float('nan')):.2f} | {refs} |")
    if report.get("options"):
        cats = list(report["leave_one_mesh_out"])
        out += ["", "## Options (leave-one-mesh-out, the defaults with some parameters changed)", "",
                "Mean per-vertex accuracy (difference to the defaults above); `--option NAME=VALUE`, "
                "repeated to change several.", "",
                "| option | " + " | ".join(cats) + " |", "|---|" + "---|" * len(cats)]
        for label, row in report["options"].items():
            cells = []
            for cat in cats:
                if cat not in row:
                    cells.append("")
                    continue
                base = report["leave_one_mesh_out"][cat]["mean_vertex_accuracy"]
                cells.append(f"{row[cat]['mean']:.3f} ({row[cat]['mean'] - base:+.3f})")
            out.append(f"| {label} | " + " | ".join(cells) + " |")
    if report.get("notes"):
        out += ["", report["notes"].strip()]
    out += ["", f"## Grid (leave-one-mesh-out, {report['grid_train_size']} training vertices per mesh)", "",
            *([report["grid_note"], ""] if report.get("grid_note") else []),
            "| category | normalize | vectorizer | classifier | smoothing | mean | min |", "|---|---|---|---|---|---|---|"]
    for r in report["grid"]:
        out.append(f"| {r['category']} | {r['normalize']} | {r['vectorizer']} | {r['classifier']} | "
                   f"{r['smoothing']} | {r['mean']:.3f} | {r['min']:.3f} |")
    j = report["whole_job"]
    if j is None:
        return "\n".join(out)
    out += ["", f"## Whole job on one mesh ({j['mesh']}, {j['n_vertices']} vertices)", "",
            "| stage | seconds |", "|---|---|"]
    out += [f"| {k} | {v:.2f} |" for k, v in j["seconds"].items()]
    if "distance_profile" in j:
        p = j["distance_profile"]
        out += [f"| predict() end to end with distance_profile={p['levels']} | {p['fused']:.2f} |",
                f"| same, profiles in a second Dijkstra pass (before) | {p['second pass']:.2f} |"]
        if "without" in p:
            out.append(f"| predict() end to end with distance_profile=0 | {p['without']:.2f} |")
        if "without local shape" in p:
            out.append(f"| predict() end to end with local_shape=False | {p['without local shape']:.2f} |")
    load = f" (1-min load average {j['load_average']:.1f} when it ran)" if "load_average" in j else ""
    out += ["", f"target: < 10 s{load}", ""]
    h = report.get("whole_job_hand")
    if h:
        out += [f"## Whole job where the branch assignment acts ({h['mesh']}, {h['n_vertices']} vertices, "
                "trained on 3 other hands)", "", "| stage | seconds |", "|---|---|"]
        out += [f"| {k} | {v:.2f} |" for k, v in h["seconds"].items()]
        out += ["", f"1-min load average {h['load_average']:.1f} when it ran", ""]
    return "\n".join(out)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="3 grid rows instead of 9")
    ap.add_argument("--n-jobs", type=int, default=2)
    ap.add_argument("--grid-train-size", type=int, default=500)
    ap.add_argument("--no-grid", action="store_true",
                    help="skip the grid and keep the grid of the previous results file")
    ap.add_argument("--notes", type=Path, default=None,
                    help="a markdown file (e.g. a screening of settings) to include in the results; "
                         "kept from the previous results file when not given")
    ap.add_argument("--whole-job-only", action="store_true",
                    help="only time the whole job again (e.g. on a quiet machine); keep the accuracy "
                         "tables of the previous results file")
    ap.add_argument("--option", action="append", default=None, metavar="NAME=VALUE",
                    help="only leave-one-mesh-out with this VertexSegmenter parameter changed (a Python "
                         "literal; repeat to change several at once), added to the options table of the "
                         "previous results file")
    ap.add_argument("--categories", default=",".join(CATEGORIES),
                    help="with --option: comma-separated categories (default all)")
    args = ap.parse_args(argv)
    if not ROOT.is_dir():
        print(f"skipped: the Labeled PSB sample is not at {ROOT}")
        return 0
    log = lambda s: print(s, flush=True)  # noqa: E731
    t_start = time.perf_counter()
    previous = RESULTS / "bench_segmentation.json"
    if args.whole_job_only:
        report = previous_report(previous, args, "--whole-job-only")
        if report is None:
            return 1
        data, _ = load_all(["Human", "Hand"], args.n_jobs)
        report["whole_job"] = timed_whole_job(data["Human"], args.n_jobs, log)
        report["whole_job_hand"] = timed_hand_job(data["Hand"], args.n_jobs, log)
        # a full run stopped at the whole job is complete now
        report["complete"] = report.get("within_mesh") is not None and \
            set(report["leave_one_mesh_out"]) == set(CATEGORIES)
        write_results(report)
        return 0
    if args.option is not None:
        return run_option(args, previous, log)
    data, sig_times = load_all(CATEGORIES, args.n_jobs)
    log(f"signatures ready ({time.perf_counter() - t_start:.0f}s; cache {CACHE})")
    seg = VertexSegmenter(random_state=0, n_jobs=args.n_jobs)
    defaults = {k: v for k, v in seg.get_params(deep=False).items() if k not in ("vectorizer", "classifier")}
    defaults = ", ".join(f"{k}={v!r}" for k, v in defaults.items()) + \
        ", vectorizer=default_vectorizer(), classifier=ExtraTrees(300)"
    report = {"n_jobs": args.n_jobs, "defaults": defaults, "grid_train_size": args.grid_train_size,
              "signature_times": sig_times, "grid": [], "within_mesh": None,
              "leave_one_mesh_out": {}, "whole_job": None, "targets": TARGETS, "complete": False}
    if args.no_grid and previous.exists():  # keep the grid measured by an earlier run
        old = json.loads(previous.read_text())
        report["grid"], report["grid_train_size"] = old.get("grid", []), old.get("grid_train_size")
        report["grid_note"] = "grid from an earlier run (--no-grid): its 'default' labels are the defaults of then"
    if args.notes is not None:
        report["notes"] = args.notes.read_text()
    elif previous.exists():
        report["notes"] = json.loads(previous.read_text()).get("notes")

    def save():  # after every stage, so an interrupted run keeps what it measured
        report["total_seconds"] = time.perf_counter() - t_start
        write_results(report)

    humans = data["Human"]
    w = within_mesh([e[0] for e in humans], seg, train_fraction=0.05, random_state=0,
                    diagrams=[e[2] for e in humans])
    log(format_table(w))
    report["within_mesh"] = w.as_dict()
    save()
    for cat, entries in data.items():
        r = leave_one_mesh_out([e[0] for e in entries], seg, diagrams=[e[2] for e in entries])
        log(format_table(r))
        report["leave_one_mesh_out"][cat] = r.as_dict()
        save()
    report["whole_job"] = timed_whole_job(humans, args.n_jobs, log)
    report["whole_job_hand"] = timed_hand_job(data["Hand"], args.n_jobs, log)
    save()
    if not args.no_grid:
        for config in grid_configs(args.quick):
            report["grid"] += run_grid(data, [config], args.grid_train_size, args.n_jobs, log)
            save()
    report["complete"] = True
    save()
    log(f"saved {RESULTS / 'bench_segmentation.json'} and .md ({report['total_seconds']:.0f}s)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
