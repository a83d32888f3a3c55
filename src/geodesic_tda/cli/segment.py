"""``geodesic-tda segment --train A.off:A_labels.txt --predict B.off -o B_labels.txt``: train a
segmenter on labelled meshes and write the predicted parts of another mesh (PSB format)."""

from __future__ import annotations

import numpy as np

from .common import (
    Clock,
    Printer,
    UsageError,
    existing_file,
    figure_path,
    load_mesh,
    nonnegative_int,
    output_path,
    progress,
    seconds,
    threads,
    vertex_budget,
    working,
)
from .segmenter import add_segmenter_options, labels_next_to, make_segmenter, part_order, train_pair

__all__ = ["add_parser", "run"]


def add_parser(sub, common) -> None:
    """Declare the ``segment`` command and its options."""
    p = sub.add_parser("segment", parents=[common], help="train on labelled meshes, predict the parts of another",
                       description="Train a VertexSegmenter on meshes with PSB label files, predict the part "
                                   "of every face of another mesh and write its PSB label file.")
    p.add_argument("--train", action="append", type=train_pair, required=True, metavar="MESH:LABELS",
                   help="a training mesh and its PSB label file (repeat for several); MESH alone finds "
                        "<id>_labels.txt[.gz] next to it")
    p.add_argument("--predict", required=True, metavar="MESH", help="the mesh to segment")
    p.add_argument("-o", "--output", required=True, metavar="LABELS.txt",
                   help="predicted per-face labels, PSB format (.gz to compress)")
    p.add_argument("--png", metavar="FIG.png", help="also draw the predicted parts")
    p.add_argument("--truth", metavar="LABELS.txt", help="the true labels of the predicted mesh: print the accuracy")
    add_segmenter_options(p, "training vertices sampled per mesh (default: the segmenter's)")
    big = p.add_mutually_exclusive_group()
    big.add_argument("--sample", type=vertex_budget, metavar="N",
                     help="big meshes: sign only N random basepoints (a count such as 500, or a fraction "
                          "written with a point, such as 0.1; 1.0 is every vertex) and transfer their labels to "
                          "every vertex (the most accurate shortcut)")
    big.add_argument("--decimate", type=vertex_budget, metavar="N",
                     help="big meshes: predict on a quadric-decimated copy of N vertices (a count, or a "
                          "fraction such as 0.2; the fastest)")
    p.add_argument("--transfer", choices=("map", "nearest", "geodesic"), default=None,
                   help="how --sample/--decimate results reach every vertex (default: geodesic voting for "
                        "--sample, the decimation's collapse map for --decimate)")
    p.add_argument("--seed", type=nonnegative_int, default=0, help="seed (default 0)")
    p.add_argument("--threads", type=threads, default=None, metavar="N", help="threads (default: all cores)")
    p.set_defaults(run=run)


def run(args, out) -> int:
    """Read and check every input, train, predict, write the labels (and the picture, the
    accuracy). Nothing is written when a check fails."""
    from .. import plotting
    from ..datasets import (
        LabeledMesh,
        face_to_vertex_labels,
        read_face_labels,
        vertex_to_face_labels,
        write_face_labels,
    )
    from ..transfer import predict_large, vertex_count

    if args.transfer is not None and args.sample is None and args.decimate is None:
        raise UsageError("--transfer needs --sample N or --decimate N")
    if args.transfer == "map" and args.sample is not None:
        raise UsageError("--transfer map is the decimation's collapse map: use it with --decimate, "
                         "or nearest/geodesic with --sample")
    say = Printer(args, out)
    output = output_path(args.output, "output file")
    png = figure_path(args.png, "--png file") if args.png else None
    target_path = existing_file(args.predict, "mesh file")
    truth_path = existing_file(args.truth, "--truth labels file") if args.truth else None
    pairs = []
    for mesh_text, labels_text in args.train:
        mp = existing_file(mesh_text, "mesh file")
        lp = existing_file(labels_text, "labels file") if labels_text else labels_next_to(mp)
        pairs.append((mp, lp))
    method = "sample" if args.sample is not None else "decimate" if args.decimate is not None else None
    size = args.sample if method == "sample" else args.decimate
    clock = Clock()

    with clock.step("reading") as s:
        meshes, parsed = [], []
        with progress(args, total=len(pairs) + 1, unit="mesh", desc="reading") as bar:
            for mp, lp in pairs:
                m = load_mesh(str(mp))
                meshes.append(m)
                parsed.append(read_face_labels(lp, m.n_faces))
                bar.update(1)
            target = load_mesh(str(target_path))
            bar.update(1)
        names = part_order([nm for _, nm in parsed])
        train = []
        for m, (fl, nm) in zip(meshes, parsed):
            remap = np.array([names.index(n) for n in nm], dtype=np.int64)
            train.append(LabeledMesh(m, remap[fl], names))
        # the true labels are read (and checked against the target's faces) before any training
        truth, extra = None, []
        if truth_path is not None:
            truth, truth_names = read_face_labels(truth_path, target.n_faces)
            # parts the training meshes never had get indices past the known ones: never right
            extra = [n for n in truth_names if n not in names]
            index = {n: i for i, n in enumerate(list(names) + extra)}
            truth = np.array([index[n] for n in truth_names], dtype=np.int64)[truth]
    count = vertex_count(size, target.n_vertices) if method is not None else target.n_vertices
    if method == "decimate" and count < 4:
        raise UsageError(f"--decimate {size} keeps {count} of the {target.n_vertices} vertices of "
                         f"{target_path.name}: a decimated copy needs at least 4")
    say.step(f"read {len(train)} training mesh{'es' if len(train) > 1 else ''} "
             f"({sum(m.n_vertices for m in train)} vertices, parts: {', '.join(names)}) and "
             f"{target_path.name} ({target.n_vertices} vertices) in {seconds(s.seconds)}")

    segmenter = make_segmenter(args)
    with clock.step("training") as s, working(args, "training"):
        segmenter.fit(train)
    say.step(f"trained on {sum(v.size for v in segmenter.train_vertices_)} vertices in {seconds(s.seconds)}")
    with clock.step("prediction") as s, working(args, "predicting"):
        if method is None:
            vertex_labels = np.asarray(segmenter.predict(target))
        else:
            vertex_labels = predict_large(segmenter, target, method=method, size=size,
                                          transfer=args.transfer, random_state=args.seed)
        face_labels = vertex_to_face_labels(target, vertex_labels)
    if method is None:
        how = ""
    elif count >= target.n_vertices:
        how = f" (--{method} {size} covers every vertex: the whole mesh signed, nothing transferred)"
    else:
        how = (f" (signing {count} sampled basepoints" if method == "sample" else
               f" (signing a decimated copy of {count} vertices") + ", labels transferred)"
    say.step(f"predicted {target.n_vertices} vertices of {target_path.name}{how} in {seconds(s.seconds)}")
    write_face_labels(output, face_labels, names)
    say.step(f"written {output} (per-face labels, PSB format)")

    title = f"{target_path.name}: predicted parts"
    if truth is not None:
        right = face_labels == truth
        areas = target.face_areas()
        vertex_truth = face_to_vertex_labels(target, truth)
        keep = vertex_truth >= 0
        vertex_acc = float(np.mean(vertex_labels[keep] == vertex_truth[keep]))
        area_acc = float(areas[right].sum() / areas.sum()) if areas.sum() > 0 else float(np.mean(right))
        say.result(f"accuracy against {truth_path.name}: {100 * vertex_acc:.1f}% of vertices, "
                   f"{100 * float(np.mean(right)):.1f}% of faces, {100 * area_acc:.1f}% of the area")
        if extra:
            say.result(f"  (parts not in the training labels, never predicted: {', '.join(extra)})")
        title += f" ({100 * vertex_acc:.1f}% of vertices right)"
    if png is not None:
        if truth is None:
            figure = plotting.plot_mesh(target, labels=face_labels, part_names=names, title=title)
        else:  # the true parts beside the predicted ones
            figure = plotting.plot_truth_and_prediction(target, truth, face_labels, list(names) + extra, title)
        plotting.save_figure(figure, png)
        say.step(f"written {png}")
    return 0
