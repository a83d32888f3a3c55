"""``geodesic-tda segment (--train A.off:A_labels.txt ... | --model MODEL) --predict B.off -o
B_labels.txt``: train a segmenter on labelled meshes, or read one that ``geodesic-tda train``
saved, and write the predicted parts of another mesh (PSB format; ``--vertex-labels``: one
part name per vertex)."""

from __future__ import annotations

import gzip
from pathlib import Path

import numpy as np

from .common import (
    Clock,
    Printer,
    UsageError,
    distinct_files,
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
from .segmenter import (
    add_segmenter_options,
    fit,
    load_model,
    make_segmenter,
    model_part_names,
    predict,
    read_training,
    segmenter_options_given,
    train_pair,
    training_files,
)

__all__ = ["add_parser", "run", "write_vertex_labels"]


def add_parser(sub, common) -> None:
    """Declare the ``segment`` command and its options."""
    p = sub.add_parser("segment", parents=[common], help="predict the parts of a mesh (training first, or with a "
                                                         "model from geodesic-tda train)",
                       description="Train a VertexSegmenter on meshes with PSB label files (--train), or read "
                                   "one saved by geodesic-tda train (--model), predict the part of every face "
                                   "of another mesh and write its PSB label file.")
    source = p.add_mutually_exclusive_group(required=True)
    source.add_argument("--train", action="append", type=train_pair, metavar="MESH:LABELS",
                        help="a training mesh and its PSB label file (repeat for several); MESH alone finds "
                             "<id>_labels.txt[.gz] next to it")
    source.add_argument("--model", metavar="MODEL",
                        help="a segmenter saved by geodesic-tda train, instead of training (loading it "
                             "unpickles it: use only model files you trust)")
    p.add_argument("--predict", required=True, metavar="MESH", help="the mesh to segment")
    p.add_argument("-o", "--output", required=True, metavar="LABELS.txt",
                   help="predicted per-face labels, PSB format (.gz to compress)")
    p.add_argument("--vertex-labels", metavar="OUT.txt",
                   help="also write the predicted part of every vertex: one part name per line, in the "
                        "mesh file's vertex order (.gz to compress)")
    p.add_argument("--png", metavar="FIG.png", help="also draw the predicted parts (beside the true ones with --truth), from both sides")
    p.add_argument("--html", metavar="PAGE.html",
                   help="also write an interactive page of the predicted parts (beside the true ones with "
                        "--truth) to turn around in a browser, offline (needs plotly: geodesic-tda[html])")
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
    p.add_argument("--seed", type=nonnegative_int, default=0,
                   help="seed of the training sample and of --sample's basepoints (default 0)")
    p.add_argument("--threads", type=threads, default=None, metavar="N", help="threads (default: all cores)")
    p.set_defaults(run=run)


def write_vertex_labels(path, vertex_labels, part_names):
    """Write one part name per line, in vertex order (gzip-compressed if ``path`` ends with
    ``.gz``), atomically; ``vertex_labels`` index ``part_names``."""
    from .._io import atomic_write

    names = np.asarray(list(part_names), dtype=object)
    data = ("\n".join(names[np.asarray(vertex_labels, dtype=np.int64)]) + "\n").encode("utf-8")
    if str(path).lower().endswith(".gz"):
        data = gzip.compress(data, mtime=0)
    return atomic_write(path, lambda fh: fh.write(data))


def _check_arguments(args) -> None:
    """The checks of the command line alone (no file read)."""
    if args.transfer is not None and args.sample is None and args.decimate is None:
        raise UsageError("--transfer needs --sample N or --decimate N")
    if args.transfer == "map" and args.sample is not None:
        raise UsageError("--transfer map is the decimation's collapse map: use it with --decimate, "
                         "or nearest/geodesic with --sample")
    if args.model is not None:
        given = segmenter_options_given(args)
        if given:
            raise UsageError(f"{', '.join(given)}: training option{'s' if len(given) > 1 else ''} of the segmenter, "
                             f"fixed in --model {args.model!r} when it was trained (geodesic-tda train)")


def run(args, out) -> int:
    """Check every input (the model file first), train or read the model, predict, write
    the labels (and the per-vertex labels, the picture, the accuracy). Nothing is written
    when a check fails."""
    from ..datasets import read_face_labels
    from ..transfer import vertex_count

    _check_arguments(args)
    say = Printer(args, out)
    clock = Clock()
    segmenter, model_path = None, Path(args.model) if args.model is not None else None
    if model_path is not None:
        with clock.step("loading") as s:
            segmenter = load_model(args.model)
        names = model_part_names(segmenter, model_path)
        if args.threads is not None:
            segmenter.set_params(n_jobs=args.threads)
        say.step(f"read the model {model_path} ({len(names)} parts: {', '.join(names)}) in {seconds(s.seconds)}")
    output = output_path(args.output, "output file")
    vertex_output = output_path(args.vertex_labels, "--vertex-labels file") if args.vertex_labels else None
    png = figure_path(args.png, "--png file") if args.png else None
    page = output_path(args.html, "--html file") if args.html else None
    if page is not None:
        import importlib.util

        if importlib.util.find_spec("plotly") is None:
            raise UsageError('--html needs plotly: pip install "geodesic-tda[html]" (or pip install "plotly>=5")')
    target_path = existing_file(args.predict, "mesh file")
    truth_path = existing_file(args.truth, "--truth labels file") if args.truth else None
    pairs = training_files(args.train) if segmenter is None else []
    inputs = [("--predict mesh", target_path), ("--truth file", truth_path),
              ("--model file", model_path)]
    inputs += [(what, f) for pair in pairs for what, f in zip(("--train mesh", "--train labels file"), pair)]
    distinct_files([("output file", output), ("--vertex-labels file", vertex_output), ("--png file", png),
                    ("--html file", page)], inputs)
    method = "sample" if args.sample is not None else "decimate" if args.decimate is not None else None
    size = args.sample if method == "sample" else args.decimate

    with clock.step("reading") as s:
        with progress(args, total=len(pairs) + 1, unit="mesh", desc="reading") as bar:
            if pairs:
                train, names = read_training(pairs, bar)
            target = load_mesh(str(target_path))
            bar.update(1)
        # the true labels are read (and checked against the target's faces) before any training
        truth, extra = None, []
        if truth_path is not None:
            truth, truth_names = read_face_labels(truth_path, target.n_faces)
            # parts the segmenter never saw get indices past the known ones: never right
            extra = [n for n in truth_names if n not in names]
            index = {n: i for i, n in enumerate(list(names) + extra)}
            truth = np.array([index[n] for n in truth_names], dtype=np.int64)[truth]
    count = vertex_count(size, target.n_vertices) if method is not None else target.n_vertices
    if method == "decimate" and count < 4:
        raise UsageError(f"--decimate {size} keeps {count} of the {target.n_vertices} vertices of "
                         f"{target_path.name}: a decimated copy needs at least 4")
    if pairs:
        say.step(f"read {len(train)} training mesh{'es' if len(train) > 1 else ''} "
                 f"({sum(m.n_vertices for m in train)} vertices, parts: {', '.join(names)}) and "
                 f"{target_path.name} ({target.n_vertices} vertices) in {seconds(s.seconds)}")
        segmenter = make_segmenter(args)
        with clock.step("training") as s:
            fit(args, segmenter, train, [mp.name for mp, _ in pairs])
        say.step(f"trained on {sum(v.size for v in segmenter.train_vertices_)} vertices in {seconds(s.seconds)}")
    else:
        say.step(f"read {target_path.name} ({target.n_vertices} vertices) in {seconds(s.seconds)}")

    with clock.step("prediction") as s:
        vertex_labels = _predict(args, segmenter, target, target_path.name, method, size)
    if method is None:
        how = ""
    elif count >= target.n_vertices:
        how = f" (--{method} {size} covers every vertex: the whole mesh signed, nothing transferred)"
    else:
        how = (f" (signing {count} sampled basepoints" if method == "sample" else
               f" (signing a decimated copy of {count} vertices") + ", labels transferred)"
    say.step(f"predicted {target.n_vertices} vertices of {target_path.name}{how} in {seconds(s.seconds)}")
    face_labels = _write_labels(say, target, vertex_labels, names, output, vertex_output)
    vertex_acc = _scores(say, target, vertex_labels, face_labels, truth, truth_path, extra)
    if png is not None:
        _draw(say, target, target_path, face_labels, names, truth, extra, vertex_acc, png)
    if page is not None:
        _page(say, target, target_path, face_labels, names, truth, extra, vertex_acc, page)
    return 0


def _predict(args, segmenter, target, name, method, size) -> np.ndarray:
    """The part label of every vertex of ``target``: through the segmenter's stages, or
    :func:`~geodesic_tda.transfer.predict_large` with ``--sample`` / ``--decimate``."""
    if method is None:
        return predict(args, segmenter, target, name)
    from ..transfer import predict_large

    with working(args, "predicting"):
        return np.asarray(predict_large(segmenter, target, method=method, size=size, transfer=args.transfer,
                                        random_state=args.seed))


def _write_labels(say, target, vertex_labels, names, output, vertex_output) -> np.ndarray:
    """Write the PSB per-face labels (and the per-vertex labels); returns the face labels."""
    from ..datasets import vertex_to_face_labels, write_face_labels

    face_labels = vertex_to_face_labels(target, vertex_labels)
    write_face_labels(output, face_labels, names)
    say.step(f"written {output} (per-face labels, PSB format)")
    if vertex_output is not None:
        write_vertex_labels(vertex_output, vertex_labels, names)
        say.step(f"written {vertex_output} (a part name per vertex)")
    return face_labels


def _page(say, target, target_path, face_labels, names, truth, extra, vertex_acc, page) -> None:
    """Write the interactive page of the predicted parts (beside the true ones with ``--truth``)."""
    from ..plotting.interactive import save_html

    title = f"{target_path.name}: predicted parts"
    if vertex_acc is not None:
        title += f" ({100 * vertex_acc:.1f}% of vertices right)"
    save_html(page, target, face_labels, truth=truth, part_names=list(names) + extra, title=title)
    say.step(f"written {page} (an interactive page: open it in a browser)")


def _scores(say, target, vertex_labels, face_labels, truth, truth_path, extra):
    """Print the accuracy against ``--truth`` (None without it); returns the per-vertex
    accuracy. Other measures of a segmentation (``--metric``) go here."""
    if truth is None:
        return None
    from ..datasets import face_to_vertex_labels

    right = face_labels == truth
    areas = target.face_areas()
    vertex_truth = face_to_vertex_labels(target, truth)
    keep = vertex_truth >= 0
    vertex_acc = float(np.mean(vertex_labels[keep] == vertex_truth[keep]))
    area_acc = float(areas[right].sum() / areas.sum()) if areas.sum() > 0 else float(np.mean(right))
    say.result(f"accuracy against {truth_path.name}: {100 * vertex_acc:.1f}% of vertices, "
               f"{100 * float(np.mean(right)):.1f}% of faces, {100 * area_acc:.1f}% of the area")
    from ..evaluate.metrics import rand_index_error

    say.result(f"Rand Index error (the segmentation benchmark's, face-based): "
               f"{100 * rand_index_error(target, truth, face_labels):.2f}%")
    if extra:
        say.result(f"  (parts not in the training labels, never predicted: {', '.join(extra)})")
    return vertex_acc


def _draw(say, target, target_path, face_labels, names, truth, extra, vertex_acc, png) -> None:
    """Draw the predicted parts (beside the true ones with ``--truth``), seen from both sides
    so that no part hides behind the shape. Another view of the result (``--html``: an
    interactive page) goes beside this one."""
    from .. import plotting

    title = f"{target_path.name}: predicted parts"
    if vertex_acc is not None:
        title += f" ({100 * vertex_acc:.1f}% of vertices right)"
    if truth is None:
        figure = plotting.plot_both_sides(target, face_labels, names, title)
    else:  # the true parts beside the predicted ones
        figure = plotting.plot_truth_and_prediction(target, truth, face_labels, list(names) + extra, title,
                                                    both_sides=True)
    plotting.save_figure(figure, png)
    say.step(f"written {png}")
