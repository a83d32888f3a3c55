"""Fingerprints of the segmenter's behaviour: sha256 of predicted labels and probabilities.

A restructuring that claims "behaviour unchanged" takes fingerprints before the first
move and compares them after the last::

    python benchmarks/fingerprint.py --save before.json      # on the old code
    python benchmarks/fingerprint.py --check before.json     # on the new code: exit 1 if any differs

Cases: the demo's job (``geodesic-tda demo``: three procedural humanoids of 3000 vertices,
seed 0, train on three, predict the fourth), and ``VertexSegmenter(random_state=0)``
trained on Labeled PSB Human 1-9 predicting 10, Hand 181-189 predicting 190 and Airplane
61-69 predicting 70 (skipped when the data set is absent). The hashes are of the exact
bytes, so they compare runs of one machine and one set of package versions: BLAS kernels
and library releases may change the last bits of the probabilities elsewhere.
"""

from __future__ import annotations

import argparse
import hashlib
import json
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))

from _meshes import psb_root  # noqa: E402

import geodesic_tda as gt  # noqa: E402

PSB_CASES = {"Human": (range(1, 10), 10), "Hand": (range(181, 190), 190), "Airplane": (range(61, 70), 70)}


def _sha(a: np.ndarray) -> str:
    return hashlib.sha256(np.ascontiguousarray(a).tobytes()).hexdigest()


def _entry(labels: np.ndarray, proba: np.ndarray, truth: np.ndarray, seconds: float) -> dict:
    keep = truth >= 0
    return {"labels": _sha(np.asarray(labels, dtype=np.int64)), "proba": _sha(np.asarray(proba, dtype=np.float64)),
            "accuracy": float(np.mean(labels[keep] == truth[keep])), "seconds": round(seconds, 2)}


def demo_case() -> dict:
    """The demo's job, as ``geodesic-tda demo`` runs it with its defaults."""
    from geodesic_tda.datasets import make_humanoid_dataset

    t = time.perf_counter()
    meshes = make_humanoid_dataset(4, n_vertices=3000, seed=0)
    seg = gt.VertexSegmenter(random_state=0).fit(meshes[:3])
    proba = seg.predict_proba(meshes[3])
    labels = seg.predict(meshes[3])
    return _entry(labels, proba, meshes[3].vertex_labels, time.perf_counter() - t)


def psb_case(root: Path, category: str) -> dict:
    train_ids, test_id = PSB_CASES[category]
    t = time.perf_counter()
    meshes = gt.datasets.load_labeled_psb(root, category, list(train_ids) + [test_id])
    seg = gt.VertexSegmenter(random_state=0).fit(meshes[:-1])
    proba = seg.predict_proba(meshes[-1])
    labels = seg.predict(meshes[-1])
    return _entry(labels, proba, meshes[-1].vertex_labels, time.perf_counter() - t)


def fingerprints(cases: list[str]) -> dict:
    root = psb_root()
    out = {}
    for name in cases:
        if name == "demo":
            out[name] = demo_case()
        elif root is None:
            print(f"  {name}: skipped (no Labeled PSB data)", file=sys.stderr)
            continue
        else:
            out[name] = psb_case(root, name)
        print(f"  {name}: {out[name]}", file=sys.stderr)
    return out


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--save", metavar="FILE", help="write the fingerprints to FILE (JSON)")
    p.add_argument("--check", metavar="FILE", help="compare with the fingerprints in FILE; exit 1 on a difference")
    p.add_argument("--cases", default="demo,Human,Hand,Airplane", help="comma-separated (default: all)")
    args = p.parse_args(argv)
    got = fingerprints(args.cases.split(","))
    if args.save:
        Path(args.save).write_text(json.dumps(got, indent=2) + "\n")
    if args.check:
        want = json.loads(Path(args.check).read_text())
        bad = [k for k in got if k in want and (got[k]["labels"], got[k]["proba"]) != (want[k]["labels"], want[k]["proba"])]
        for k in got:
            state = "DIFFERS" if k in bad else ("same" if k in want else "not in the reference")
            print(f"{k:10s} {state}  accuracy {got[k]['accuracy']:.4f}"
                  + (f" (reference {want[k]['accuracy']:.4f})" if k in want else ""))
        return 1 if bad else 0
    if not args.save:
        print(json.dumps(got, indent=2))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
