"""Screen: what a category loses to its meshes not all having every part (an oracle, not a method).

Leave one mesh out with ``VertexSegmenter``'s defaults (prepared meshes kept in the cache of
``bench_segmentation.py``). The held-out mesh's classifier probabilities are post-processed
twice: as ``predict`` does ("as is"), and after the columns of the parts its TRUE labels lack
are set to zero and each row renormalised ("label set"). The second uses the held-out mesh's
truth, so it is an upper bound on what knowing which parts a new mesh has could give, not
something ``predict`` can do. It also prints each mesh's raw accuracy (the classifier's argmax)
and the confusions above 3% of its vertices.

Where every mesh of a category has every part the two arms are the same. Run:
``python benchmarks/screen_label_set_oracle.py Vase`` (about 6 minutes a category on 2 cores,
after the meshes are prepared). Prints a markdown table; the results are kept in
``benchmarks/results/label_set_oracle.md``.
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))

from _meshes import psb_root  # noqa: E402
from bench_segmentation import CACHE  # noqa: E402

from geodesic_tda import MeshGraph  # noqa: E402
from geodesic_tda.cache import DiagramCache  # noqa: E402
from geodesic_tda.datasets import load_labeled_psb  # noqa: E402
from geodesic_tda.evaluate import confusion, prepare_cached, score_mesh  # noqa: E402
from geodesic_tda.segmentation import VertexSegmenter  # noqa: E402


def confusions(names, truth, pred, share=0.03) -> str:
    """The (true -> predicted) part pairs that take more than ``share`` of the vertices."""
    k = len(names)
    C = confusion(truth, pred, k)
    return "; ".join(f"{names[a]}->{names[b]} {C[a, b] / len(truth):.2f}"
                     for a in range(k) for b in range(k) if a != b and C[a, b] > share * len(truth))


def screen(category: str) -> list:
    meshes = load_labeled_psb(psb_root(), category)
    store = DiagramCache(CACHE)
    prepared = [prepare_cached(VertexSegmenter(random_state=0), MeshGraph(lm.mesh), store) for lm in meshes]
    rows = []
    for i, lm in enumerate(meshes):
        rest = [j for j in range(len(meshes)) if j != i]
        seg = VertexSegmenter(random_state=0, n_jobs=2).fit_prepared(
            [prepared[j] for j in rest], [meshes[j].vertex_labels for j in rest])
        P = seg.classify_prepared(prepared[i])
        present = np.isin(seg.classes_, lm.vertex_labels)
        arms = []
        kept = np.where(present, P, 0.0)
        total = kept.sum(axis=1, keepdims=True)
        for Q in (P, kept / np.where(total > 0, total, 1.0)):  # as predict does; the truth's parts only
            pred = seg.classes_[seg.postprocess(prepared[i].mesh_graph, Q).argmax(axis=1)]
            s = score_mesh(lm, pred, None, str(lm.id), {})
            arms.append((s.vertex_accuracy, 100 * s.rand_index_error))
        raw = seg.classes_[P.argmax(axis=1)]
        rows.append((lm.id, float(np.mean(raw == lm.vertex_labels)), *arms[0], *arms[1],
                     confusions(lm.part_names, lm.vertex_labels, raw)))
        print(f"{category} {lm.id}: raw {rows[-1][1]:.3f}, as is {arms[0][0]:.3f} / {arms[0][1]:.2f}, "
              f"label set {arms[1][0]:.3f} / {arms[1][1]:.2f}; {rows[-1][-1]}", flush=True)
    return rows


def main(categories: list) -> None:
    lines = ["| category | mesh | raw vertex | as is: vertex / RI % | label set: vertex / RI % | raw confusions > 3% |",
             "|---|---|---|---|---|---|"]
    for category in categories:
        rows = screen(category)
        for mid, raw, a, ra, b, rb, conf in rows:
            lines.append(f"| {category} | {mid} | {raw:.3f} | {a:.3f} / {ra:.2f} | {b:.3f} / {rb:.2f} | {conf} |")
        m = np.mean([r[1:6] for r in rows], axis=0)
        lines.append(f"| **{category}** | mean | {m[0]:.3f} | {m[1]:.3f} / {m[2]:.2f} | {m[3]:.3f} / {m[4]:.2f} | |")
    print("\n".join(lines))


if __name__ == "__main__":
    main(sys.argv[1:] or ["Vase"])
