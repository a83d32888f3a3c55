"""``geodesic-tda demo``: the whole job on built-in procedural humanoids (build, sign,
train, predict, draw)."""

from __future__ import annotations

import time
from pathlib import Path

import numpy as np

from .common import (
    Clock,
    Printer,
    UsageError,
    int_at_least,
    nonnegative_int,
    output_dir,
    positive_int,
    progress,
    seconds,
    threads,
    working,
)

__all__ = ["add_parser", "run", "pictures"]

# humanoids to train on: each takes seconds to build and sign
MAX_TRAIN = 100


def add_parser(sub, common) -> None:
    """Declare the ``demo`` command and its options."""
    p = sub.add_parser("demo", parents=[common], help="the whole job on built-in procedural humanoids",
                       description="Build procedural humanoids, compute every vertex's signature, train a "
                                   "segmenter on some, predict another, and draw pictures.")
    p.add_argument("--n-vertices", type=positive_int, default=3000, metavar="N",
                   help="vertices per humanoid (default 3000)")
    p.add_argument("--n-train", type=int_at_least(1, MAX_TRAIN), default=3, metavar="M",
                   help=f"humanoids to train on, at most {MAX_TRAIN} (default 3)")
    p.add_argument("--out-dir", default=".", metavar="DIR", help="where to write the PNGs (default: here)")
    p.add_argument("--seed", type=nonnegative_int, default=0, help="seed of the humanoids (default 0)")
    p.add_argument("--threads", type=threads, default=None, metavar="N", help="threads (default: all cores)")
    p.set_defaults(run=run)


def run(args, out) -> int:
    """Build, sign, train, predict and draw; print each step and its time."""
    from .. import plotting
    from ..datasets import make_humanoid_dataset
    from ..persistence import MeshGraph
    from ..segmentation import VertexSegmenter, signatures

    # every check before any work: a failed check creates no folder
    if not 1000 <= args.n_vertices <= 200_000:
        raise UsageError(f"--n-vertices must be between 1000 and 200000 for the demo, got {args.n_vertices}")
    out_dir = output_dir(args.out_dir, "--out-dir")
    say = Printer(args, out)
    n_train = args.n_train
    clock = Clock()
    total0 = time.perf_counter()

    say.step(f"geodesic-tda demo: {n_train} + 1 procedural humanoids of about {args.n_vertices} vertices "
             f"(seed {args.seed})")
    with clock.step("meshes") as s, working(args, "building humanoids"):
        meshes = make_humanoid_dataset(n_train + 1, n_vertices=args.n_vertices, seed=args.seed)
    train, test = meshes[:n_train], meshes[n_train]
    say.step(f"  built {len(meshes)} meshes ({', '.join(str(m.n_vertices) for m in meshes)} vertices; "
             f"poses {', '.join(m.metadata.get('pose', '?') for m in meshes)}) in {seconds(s.seconds)}")

    segmenter = VertexSegmenter(random_state=args.seed, n_jobs=args.threads)
    with clock.step("signatures") as s:
        graphs = [MeshGraph(m) for m in meshes]
        sigs = []
        with progress(args, total=len(meshes), unit="mesh", desc="signatures") as bar:
            for g in graphs:
                sigs.append(signatures(g, normalize=segmenter.normalize, n_threads=args.threads))
                bar.update(1)
    n_all = sum(m.n_vertices for m in meshes)
    n_pairs = sum(ds.n_pairs for ds in sigs)
    say.step(f"  signatures: H0 diagrams of all {n_all} vertices ({n_pairs} pairs) in {seconds(s.seconds)} "
             f"({1e6 * s.seconds / n_all:.0f} us per vertex)")

    with clock.step("training") as s, working(args, "training"):
        segmenter.fit_signatures(sigs[:n_train], [m.vertex_labels for m in train], graphs[:n_train])
    n_used = sum(v.size for v in segmenter.train_vertices_)
    say.step(f"  trained a VertexSegmenter on {n_used} vertices of {n_train} mesh{'es' if n_train > 1 else ''} "
             f"in {seconds(s.seconds)}")
    with clock.step("prediction") as s, working(args, "predicting"):
        predicted = np.asarray(segmenter.predict_signatures(sigs[n_train], graphs[n_train]))
    truth = test.vertex_labels
    accuracy = float(np.mean(predicted[truth >= 0] == truth[truth >= 0]))
    say.result(f"  predicted every vertex of a new humanoid ({test.metadata.get('pose', '?')} pose, "
               f"{test.n_vertices} vertices) in {seconds(s.seconds)}: per-vertex accuracy {100 * accuracy:.1f}%")

    with clock.step("pictures") as s:
        out_dir.mkdir(parents=True, exist_ok=True)
        files = pictures(plotting, test, graphs[n_train], predicted, accuracy, out_dir, args)
    say.step(f"  pictures in {seconds(s.seconds)}:")
    for f in files:
        say.step(f"    {f}")
    say.step(f"done in {seconds(time.perf_counter() - total0)} "
             f"({', '.join(f'{name} {seconds(t)}' for name, t in clock.steps)})")
    return 0


def pictures(plotting, mesh, graph, predicted, accuracy, out_dir: Path, args) -> list[Path]:
    """The demo's three PNGs: true and predicted parts, a distance field, a diagram (with a
    progress bar over the three)."""
    from ..datasets import vertex_to_face_labels

    names = mesh.part_names
    # the basepoint: the hand vertex farthest from the centre of the body
    hand = names.index("hand") if "hand" in names else 0
    candidates = np.flatnonzero(mesh.vertex_labels == hand)
    if candidates.size == 0:
        candidates = np.arange(mesh.n_vertices)
    far = np.linalg.norm(mesh.vertices[candidates] - mesh.vertices.mean(axis=0), axis=1)
    basepoint = int(candidates[np.argmax(far)])

    files = []
    with progress(args, total=3, unit="picture", desc="pictures") as bar:
        fig = plotting.plot_truth_and_prediction(mesh, mesh.face_labels, vertex_to_face_labels(mesh, predicted),
                                                 names, f"predicted parts ({100 * accuracy:.1f}% of vertices right)")
        files.append(plotting.save_figure(fig, out_dir / "demo_segmentation.png"))
        bar.update(1)

        d = graph.distances([basepoint])[0]
        ax = plotting.plot_mesh(mesh, values=d, basepoint=basepoint, colorbar_label="geodesic distance",
                                title=f"geodesic distance from vertex {basepoint}")
        files.append(plotting.save_figure(ax, out_dir / "demo_distance.png"))
        bar.update(1)

        dgm = graph.diagrams([basepoint])
        ax = plotting.plot_diagram(dgm[0], title=f"H0 diagram of $-d_x$, x = vertex {basepoint} (hand)",
                                   label=f"{len(dgm[0])} points")
        files.append(plotting.save_figure(ax, out_dir / "demo_diagram.png"))
        bar.update(1)
    return files
