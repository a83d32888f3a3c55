"""Screen: what a category's meshes lose by not sharing one orientation (an oracle, not a method).

The ``mesh_frame`` columns (position and outward normal in the mesh's own axes) say where a
vertex sits only when the meshes of a category are given in one orientation. This screen turns
every mesh of a category by the proper rotation that brings its parts' centroids (each taken
from the mesh's centroid, over the extent of its bounding box) nearest the other meshes' (Kabsch,
weighted by the square root of the part's vertex count, iterated to a common frame from the first
mesh's), using the TRUE labels of every mesh, the held-out one included. That is an upper bound
on what finding the orientation at prediction could give; it is not something ``predict`` can
do. Then leave one mesh out with the defaults, except a cheaper classifier (100 extra trees,
``max_features=0.05``), on the meshes as given and on the turned ones.

Run: ``python benchmarks/screen_orientation_oracle.py Bust Vase`` (about 3 minutes a category and
arm on 2 cores). Prints a markdown table; the results are kept in
``benchmarks/results/orientation_screen.md``.
"""

from __future__ import annotations

import sys
import time
from pathlib import Path

import numpy as np
from sklearn.ensemble import ExtraTreesClassifier

sys.path.insert(0, str(Path(__file__).resolve().parent))

from _meshes import psb_root  # noqa: E402

from geodesic_tda import Mesh  # noqa: E402
from geodesic_tda.datasets import LabeledMesh, load_labeled_psb  # noqa: E402
from geodesic_tda.evaluate import leave_one_mesh_out  # noqa: E402
from geodesic_tda.segmentation import VertexSegmenter  # noqa: E402
from geodesic_tda.segmentation.alignment import part_rotation  # noqa: E402
from geodesic_tda.segmentation.alignment import rotation_angle as angle  # noqa: E402


def part_centroids(lm: LabeledMesh) -> dict:
    """Each part's centroid from the mesh's centroid, over the bounding box's diagonal, and
    the part's vertex count."""
    V = lm.mesh.vertices
    scale = np.linalg.norm(V.max(axis=0) - V.min(axis=0))
    out = {}
    for k, name in enumerate(lm.part_names):
        sel = lm.vertex_labels == k
        if sel.any():
            out[name] = ((V[sel].mean(axis=0) - V.mean(axis=0)) / scale, int(sel.sum()))
    return out


def oracle_rotations(meshes: list, rounds: int = 10) -> list:
    """Rotations that bring every mesh's part centroids nearest the mean of all (true labels)."""
    cents = [part_centroids(lm) for lm in meshes]
    names = sorted(set().union(*cents))
    ref = {n: v for n, (v, _) in cents[0].items()}
    rotations = [np.eye(3)] * len(meshes)
    for _ in range(rounds):
        rotations = []
        for c in cents:
            common = [n for n in c if n in ref]
            rotations.append(part_rotation(np.array([c[n][0] for n in common]), np.array([ref[n] for n in common]),
                                            np.sqrt([c[n][1] for n in common])))
        ref = {n: np.mean([R @ c[n][0] for R, c in zip(rotations, cents) if n in c], axis=0) for n in names}
    return rotations


def turned(meshes: list, rotations: list) -> list:
    return [LabeledMesh(Mesh(lm.mesh.vertices @ R.T, lm.mesh.faces), lm.face_labels, lm.part_names,
                        vertex_labels=lm.vertex_labels, id=lm.id, category=lm.category)
            for lm, R in zip(meshes, rotations)]


def main(argv=None) -> int:
    categories = (argv if argv is not None else sys.argv[1:]) or ["Bust", "Vase"]
    root = psb_root()
    if root is None:
        print("no Labeled PSB data (see benchmarks/_meshes.py); nothing to screen")
        return 0
    rows = []
    for cat in categories:
        meshes = load_labeled_psb(root, cat)
        rotations = oracle_rotations(meshes)
        print(cat, "oracle rotations (degrees):", [round(angle(R)) for R in rotations], flush=True)
        for arm, ms in (("as given", meshes), ("turned by the truth", turned(meshes, rotations))):
            seg = VertexSegmenter(random_state=0, classifier=ExtraTreesClassifier(
                100, max_features=0.05, n_jobs=2, random_state=0))
            t = time.perf_counter()
            r = leave_one_mesh_out(ms, seg)
            per_mesh = " ".join(f"{s.mesh} {s.vertex_accuracy:.3f}/{100 * s.rand_index_error:.1f}" for s in r.scores)
            rows.append(f"| {cat} | {arm} | {r.mean:.3f} | {100 * r.mean_rand_index_error:.2f} | {per_mesh} |")
            print(rows[-1], f"({time.perf_counter() - t:.0f} s)", flush=True)
    print("\n| category | meshes | vertex | RI err % | per mesh: vertex / RI err % |\n|---|---|---:|---:|---|")
    print("\n".join(rows))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
