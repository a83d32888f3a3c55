"""The ``geodesic-tda`` command line.

Subcommands::

    geodesic-tda diagrams MESH [--basepoints 0,17,... | --n-basepoints K --seed S]
                          [--essential inf|drop|finite] [--min-persistence X]
                          [--threads N] -o OUT.npz
    geodesic-tda demo [--n-vertices 3000] [--out-dir DIR] [--seed S]
    geodesic-tda segment --train A.off:A_labels.txt [--train ...] --predict B.off -o B_labels.txt
                         [--png B.png] [--truth B_labels.txt]
                         [--sample N | --decimate N] [--transfer map|nearest|geodesic]
    geodesic-tda evaluate --root DIR --category Human [--protocol within|loo|across] [--ids 1-10]
    geodesic-tda mmd A.off B.off [--basepoints 100] [--permutations 1000]
    geodesic-tda stability MESH [--pairs 200] [--noise 0.05] [--png FIG.png]
    geodesic-tda --version

A mistake of the user (a missing file, a malformed option, a vertex index out
of range) prints one line ``geodesic-tda <command>: error: ...`` on stderr and
exits with status 2, without a traceback. Progress bars (tqdm, on stderr) are
shown on long steps when stderr is a terminal, unless ``--quiet``.
"""

from __future__ import annotations

import argparse
import os
import re
import sys
import time
import warnings
from collections.abc import Sequence
from pathlib import Path

import numpy as np

__all__ = ["main"]

PROG = "geodesic-tda"


class UsageError(Exception):
    """A mistake in the command line (exit status 2)."""


class _Parser(argparse.ArgumentParser):
    """An ArgumentParser whose errors are raised, so ``main`` prints them on one line."""

    def error(self, message: str):  # noqa: D102 - argparse's hook
        raise UsageError(f"{message} (see {self.prog} --help)")


# -- argument types -------------------------------------------------------------------------------


def _basepoint_list(text: str) -> np.ndarray:
    """``"0,17,42"`` or ``"0-99,200"`` -> int64 array (ranges are inclusive)."""
    out: list[int] = []
    for part in text.split(","):
        part = part.strip()
        m = re.fullmatch(r"(\d+)(?:-(\d+))?", part)
        if not m:
            raise argparse.ArgumentTypeError(
                f"must be comma-separated vertex indices such as 0,17,42 or a range 0-99, got {text!r}"
            )
        lo = int(m.group(1))
        hi = int(m.group(2)) if m.group(2) is not None else lo
        if hi < lo:
            raise argparse.ArgumentTypeError(f"range {part!r} is empty: write it low-high, e.g. 0-99")
        out.extend(range(lo, hi + 1))
    return np.asarray(out, dtype=np.int64)


def _id_list(text: str) -> list[int]:
    """``"1-5,8"`` -> [1, 2, 3, 4, 5, 8] (mesh ids)."""
    try:
        return _basepoint_list(text).tolist()
    except argparse.ArgumentTypeError:
        raise argparse.ArgumentTypeError(f"must be comma-separated mesh ids such as 1,2,5 or a range 1-10, got {text!r}") from None


def _int_at_least(minimum: int):
    """An argparse type: an integer >= minimum."""

    def parse(text: str) -> int:
        try:
            v = int(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"must be an integer >= {minimum}, got {text!r}") from None
        if v < minimum:
            raise argparse.ArgumentTypeError(f"must be an integer >= {minimum}, got {text!r}")
        return v

    return parse


_positive_int = _int_at_least(1)
_nonnegative_int = _int_at_least(0)


def _nonnegative_float(text: str) -> float:
    try:
        v = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"must be a number >= 0, got {text!r}") from None
    if not np.isfinite(v) or v < 0:
        raise argparse.ArgumentTypeError(f"must be a finite number >= 0, got {text!r}")
    return v


def _probability(text: str) -> float:
    try:
        v = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"must be a number in (0, 1), got {text!r}") from None
    if not 0.0 < v < 1.0:
        raise argparse.ArgumentTypeError(f"must be a number in (0, 1), got {text!r}")
    return v


def _vertex_budget(text: str) -> int | float:
    """A count of vertices (an integer >= 1) or a fraction of the mesh's (a number in (0, 1])."""
    message = f"must be a vertex count >= 1 or a fraction in (0, 1], got {text!r}"
    try:
        v = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(message) from None
    if v.is_integer() and v >= 1:
        return int(v)
    if 0.0 < v < 1.0:
        return v
    raise argparse.ArgumentTypeError(message)


def _threads(text: str) -> int:
    try:
        v = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"must be an integer >= 1 (or -1 for all cores), got {text!r}") from None
    if v < 1 and v != -1:
        raise argparse.ArgumentTypeError(f"must be an integer >= 1 (or -1 for all cores), got {text!r}")
    return v


# -- helpers --------------------------------------------------------------------------------------


def _existing_file(path: str, what: str) -> Path:
    p = Path(path)
    if not p.is_file():
        from ._validation import gz_hint

        raise UsageError(f"{what} not found: {path!r}{gz_hint(p)}")
    return p


def _output_path(path: str, what: str) -> Path:
    """Check, before any long computation, that ``path`` can be written."""
    p = Path(path)
    parent = p.parent if str(p.parent) else Path(".")
    if p.is_dir():
        raise UsageError(f"{what} {path!r} is a directory: give a file name")
    if not parent.is_dir():
        raise UsageError(f"cannot write {what} {path!r}: directory {str(parent)!r} does not exist")
    if not os.access(parent, os.W_OK):
        raise UsageError(f"cannot write {what} {path!r}: directory {str(parent)!r} is not writable")
    return p


def _progress(args, **kwargs):
    from tqdm import tqdm

    quiet = getattr(args, "quiet", False) or not sys.stderr.isatty()
    return tqdm(disable=quiet, file=sys.stderr, leave=False, dynamic_ncols=True, **kwargs)


class _Clock:
    """Times named steps: ``with clock.step(name) as s: ...`` then ``s.seconds``."""

    def __init__(self):
        self.steps: list[tuple[str, float]] = []

    def step(self, name: str):
        clock = self

        class _Step:
            def __enter__(self):
                self.t0 = time.perf_counter()
                return self

            def __exit__(self, exc_type, exc, tb):
                if exc_type is None:
                    dt = time.perf_counter() - self.t0
                    clock.steps.append((name, dt))
                    self.seconds = dt

        return _Step()


def _seconds(t: float) -> str:
    return f"{t * 1000:.0f} ms" if t < 1 else f"{t:.2f} s"


def _load_mesh(path: str):
    from .mesh import load_mesh

    return load_mesh(_existing_file(path, "mesh file"))


# -- diagrams -------------------------------------------------------------------------------------


def _cmd_diagrams(args, out) -> int:
    from .diagrams import DiagramSet
    from .persistence import MeshGraph

    mesh_path = _existing_file(args.mesh, "mesh file")
    output = _output_path(args.output, "output file")
    if args.basepoints is not None and args.n_basepoints is not None:
        raise UsageError("give --basepoints or --n-basepoints, not both")
    t0 = time.perf_counter()
    mesh = _load_mesh(str(mesh_path))
    graph = MeshGraph(mesh, metric=args.metric)
    t_graph = time.perf_counter() - t0
    n = graph.n_vertices
    if args.basepoints is not None:
        basepoints = args.basepoints
        bad = basepoints[basepoints >= n]
        if bad.size:
            raise UsageError(
                f"--basepoints: vertex {int(bad[0])} is out of range: {mesh_path.name} has {n} "
                f"vertices (valid indices are 0..{n - 1})"
            )
    elif args.n_basepoints is not None:
        if args.n_basepoints > n:
            raise UsageError(f"--n-basepoints {args.n_basepoints} is more than the {n} vertices of {mesh_path.name}")
        rng = np.random.default_rng(args.seed)
        basepoints = np.sort(rng.choice(n, size=args.n_basepoints, replace=False)).astype(np.int64)
    else:
        basepoints = np.arange(n, dtype=np.int64)
    k = basepoints.size
    chunk = int(min(4096, max(256, -(-k // 100))))
    options = dict(essential=args.essential, min_persistence=args.min_persistence, n_threads=args.threads)
    t1 = time.perf_counter()
    parts = []
    with _progress(args, total=k, unit="basepoint", desc="diagrams") as bar:
        for ds in graph.iter_diagrams(basepoints, chunk_size=chunk, **options):
            parts.append(ds)
            bar.update(len(ds))
    result = DiagramSet.concatenate(parts)
    t_diagrams = time.perf_counter() - t1
    result.metadata.update(mesh=str(mesh_path), n_vertices=n, n_edges=graph.n_edges, metric=graph.metric)
    result.save(output)
    finite = int(np.isfinite(result.pairs[:, 1]).sum())
    print(
        f"{mesh_path.name}: {n} vertices, {graph.n_edges} edges, {graph.n_components} "
        f"component{'s' if graph.n_components != 1 else ''} (read and graph built in {_seconds(t_graph)})",
        file=out,
    )
    print(
        f"{k} basepoint{'s' if k != 1 else ''}: {result.n_pairs} pairs ({finite} finite, "
        f"essential={args.essential}, min_persistence={args.min_persistence:g}) in {_seconds(t_diagrams)}",
        file=out,
    )
    print(f"written {output}", file=out)
    return 0


# -- demo -----------------------------------------------------------------------------------------


def _cmd_demo(args, out) -> int:
    from . import plotting
    from .datasets import make_humanoid_dataset
    from .persistence import MeshGraph
    from .segmentation import VertexSegmenter, signatures

    out_dir = Path(args.out_dir)
    if out_dir.exists() and not out_dir.is_dir():
        raise UsageError(f"--out-dir {args.out_dir!r} exists and is not a directory")
    out_dir.mkdir(parents=True, exist_ok=True)
    if not 1000 <= args.n_vertices <= 200_000:
        raise UsageError(f"--n-vertices must be between 1000 and 200000 for the demo, got {args.n_vertices}")
    n_train = args.n_train
    clock = _Clock()
    total0 = time.perf_counter()

    print(f"geodesic-tda demo: {n_train} + 1 procedural humanoids of about {args.n_vertices} vertices "
          f"(seed {args.seed})", file=out)
    with clock.step("meshes") as s:
        meshes = make_humanoid_dataset(n_train + 1, n_vertices=args.n_vertices, seed=args.seed)
    train, test = meshes[:n_train], meshes[n_train]
    print(f"  built {len(meshes)} meshes ({', '.join(str(m.n_vertices) for m in meshes)} vertices; "
          f"poses {', '.join(m.metadata.get('pose', '?') for m in meshes)}) in {_seconds(s.seconds)}", file=out)

    segmenter = VertexSegmenter(random_state=args.seed, n_jobs=args.threads)
    with clock.step("signatures") as s:
        graphs = [MeshGraph(m) for m in meshes]
        sigs = []
        with _progress(args, total=len(meshes), unit="mesh", desc="signatures") as bar:
            for g in graphs:
                sigs.append(signatures(g, normalize=segmenter.normalize, n_threads=args.threads))
                bar.update(1)
    n_all = sum(m.n_vertices for m in meshes)
    n_pairs = sum(ds.n_pairs for ds in sigs)
    print(f"  signatures: H0 diagrams of all {n_all} vertices ({n_pairs} pairs) in {_seconds(s.seconds)} "
          f"({1e6 * s.seconds / n_all:.0f} us per vertex)", file=out)

    with clock.step("training") as s:
        segmenter.fit_signatures(sigs[:n_train], [m.vertex_labels for m in train], graphs[:n_train])
    n_used = sum(v.size for v in segmenter.train_vertices_)
    print(f"  trained a VertexSegmenter on {n_used} vertices of {n_train} mesh{'es' if n_train > 1 else ''} "
          f"in {_seconds(s.seconds)}", file=out)
    with clock.step("prediction") as s:
        predicted = np.asarray(segmenter.predict_signatures(sigs[n_train], graphs[n_train]))
    truth = test.vertex_labels
    accuracy = float(np.mean(predicted[truth >= 0] == truth[truth >= 0]))
    print(f"  predicted every vertex of a new humanoid ({test.metadata.get('pose', '?')} pose, "
          f"{test.n_vertices} vertices) in {_seconds(s.seconds)}: per-vertex accuracy {100 * accuracy:.1f}%",
          file=out)

    with clock.step("pictures") as s:
        files = _demo_pictures(plotting, test, graphs[n_train], predicted, accuracy, out_dir)
    print(f"  pictures in {_seconds(s.seconds)}:", file=out)
    for f in files:
        print(f"    {f}", file=out)
    print(f"done in {_seconds(time.perf_counter() - total0)} "
          f"({', '.join(f'{name} {_seconds(t)}' for name, t in clock.steps)})", file=out)
    return 0


def _demo_pictures(plotting, mesh, graph, predicted, accuracy, out_dir: Path) -> list[Path]:
    from .datasets import vertex_to_face_labels

    files = []
    names = mesh.part_names
    # the basepoint: the hand vertex farthest from the centre of the body
    hand = names.index("hand") if "hand" in names else 0
    candidates = np.flatnonzero(mesh.vertex_labels == hand)
    if candidates.size == 0:
        candidates = np.arange(mesh.n_vertices)
    far = np.linalg.norm(mesh.vertices[candidates] - mesh.vertices.mean(axis=0), axis=1)
    basepoint = int(candidates[np.argmax(far)])

    fig = _truth_and_prediction(mesh, mesh.face_labels, vertex_to_face_labels(mesh, predicted), names,
                                f"predicted parts ({100 * accuracy:.1f}% of vertices right)")
    files.append(plotting.save_figure(fig, out_dir / "demo_segmentation.png"))

    d = graph.distances([basepoint])[0]
    ax = plotting.plot_mesh(mesh, values=d, basepoint=basepoint, colorbar_label="geodesic distance",
                            title=f"geodesic distance from vertex {basepoint}")
    files.append(plotting.save_figure(ax, out_dir / "demo_distance.png"))

    dgm = graph.diagrams([basepoint])
    ax = plotting.plot_diagram(dgm[0], title=f"H0 diagram of $-d_x$, x = vertex {basepoint} (hand)",
                               label=f"{len(dgm[0])} points")
    files.append(plotting.save_figure(ax, out_dir / "demo_diagram.png"))
    return files


# -- segment --------------------------------------------------------------------------------------


def _train_pair(text: str) -> tuple[str, str | None]:
    """``MESH:LABELS`` -> (mesh, labels); ``MESH`` alone -> (mesh, None): labels found next to it."""
    if ":" in text:
        mesh, labels = text.rsplit(":", 1)
        if not mesh or not labels:
            raise argparse.ArgumentTypeError(f"must be MESH:LABELS, e.g. 1.off:1_labels.txt, got {text!r}")
        return mesh, labels
    return text, None


def _labels_next_to(mesh_path: Path) -> Path:
    """``<id>_labels.txt[.gz]`` next to ``<id>.off[.gz]`` (the Labeled PSB layout)."""
    name = mesh_path.name
    stem = name[:-3] if name.lower().endswith(".gz") else name
    stem = Path(stem).stem
    for candidate in (f"{stem}_labels.txt", f"{stem}_labels.txt.gz"):
        p = mesh_path.with_name(candidate)
        if p.is_file():
            return p
    raise UsageError(
        f"--train {str(mesh_path)!r}: no labels given and no {stem}_labels.txt[.gz] next to it "
        "(write --train MESH:LABELS)"
    )


def _part_order(names_seen: list[tuple[str, ...]]) -> tuple[str, ...]:
    """The union of the part names, in a known PSB category's order when they all belong to one."""
    from .datasets import PSB_PART_NAMES

    union = tuple(dict.fromkeys(n for names in names_seen for n in names))
    for canonical in PSB_PART_NAMES.values():
        if set(union) <= set(canonical):
            return tuple(n for n in canonical if n in union)
    return union


def _add_segmenter_options(p, train_size_help: str) -> None:
    """The options of the segment and evaluate commands that :func:`_segmenter` reads."""
    p.add_argument("--train-size", type=_positive_int, metavar="N", help=train_size_help)
    p.add_argument("--distance-profile", type=_nonnegative_int, metavar="N",
                   help="the N quantiles and the mean of each vertex's geodesic distances in its features "
                        "(VertexSegmenter distance_profile; default: the segmenter's, 20; 0: off)")
    p.add_argument("--no-area-profile", dest="area_profile", action="store_false",
                   help="count each vertex once in the distance profile, not with its share of the "
                        "surface (VertexSegmenter profile_weights=None)")
    p.add_argument("--no-local-shape", dest="local_shape", action="store_false",
                   help="leave out the local shape (thickness and local PCA) from the features "
                        "(VertexSegmenter local_shape=False)")
    p.add_argument("--no-global-frame", dest="global_frame", action="store_false",
                   help="leave out the coordinates in the shape's principal frame from the features "
                        "(VertexSegmenter global_frame=False)")
    p.add_argument("--no-assign-regions", dest="assign_regions", action="store_false",
                   help="do not relabel whole regions so that each part has as many regions as in the "
                        "training meshes (VertexSegmenter assign_regions=False)")
    p.add_argument("--no-assign-branches", dest="assign_branches", action="store_false",
                   help="do not give each branch of the shape (a finger) one label where the training "
                        "meshes' branches are single parts (VertexSegmenter assign_branches=False)")
    p.add_argument("--branch-layout", type=_nonnegative_float, metavar="W",
                   help="weight of where the branches sit around the trunk (the thumb next to the index "
                        "finger) in that assignment (VertexSegmenter branch_layout; default: the "
                        "segmenter's, 0.2; 0: off)")
    p.add_argument("--crease", type=_nonnegative_float, metavar="C",
                   help="how much less the smoothing averages across concave creases, where parts tend "
                        "to meet (VertexSegmenter smoothing_crease; default: the segmenter's, 3; 0: off)")
    p.add_argument("--no-face-vote", dest="face_vote", action="store_false",
                   help="label vertices by their own probabilities, not through their faces' "
                        "(VertexSegmenter face_vote=False)")


def _segmenter(args):
    """The VertexSegmenter of the segment and evaluate commands' options."""
    from .segmentation import VertexSegmenter

    options = dict(random_state=args.seed, n_jobs=args.threads, assign_regions=args.assign_regions,
                   local_shape=args.local_shape, global_frame=args.global_frame,
                   assign_branches=args.assign_branches, face_vote=args.face_vote,
                   profile_weights="area" if args.area_profile else None)
    if args.train_size is not None:
        options["train_size"] = args.train_size
    if args.distance_profile is not None:
        options["distance_profile"] = args.distance_profile
    if args.branch_layout is not None:
        options["branch_layout"] = args.branch_layout
    if args.crease is not None:
        options["smoothing_crease"] = args.crease
    return VertexSegmenter(**options)


def _cmd_segment(args, out) -> int:
    from . import plotting
    from .datasets import (
        LabeledMesh,
        face_to_vertex_labels,
        read_face_labels,
        vertex_to_face_labels,
        write_face_labels,
    )
    from .mesh import load_mesh
    from .transfer import _size, predict_large

    if args.transfer is not None and args.sample is None and args.decimate is None:
        raise UsageError("--transfer needs --sample N or --decimate N")
    if args.transfer == "map" and args.sample is not None:
        raise UsageError("--transfer map is the decimation's collapse map: use it with --decimate, "
                         "or nearest/geodesic with --sample")
    output = _output_path(args.output, "output file")
    png = _output_path(args.png, "--png file") if args.png else None
    target_path = _existing_file(args.predict, "mesh file")
    truth_path = _existing_file(args.truth, "--truth labels file") if args.truth else None
    pairs = []
    for mesh_text, labels_text in args.train:
        mp = _existing_file(mesh_text, "mesh file")
        lp = _existing_file(labels_text, "labels file") if labels_text else _labels_next_to(mp)
        pairs.append((mp, lp))
    clock = _Clock()

    with clock.step("reading") as s:
        meshes, parsed = [], []
        for mp, lp in pairs:
            m = load_mesh(mp)
            meshes.append(m)
            parsed.append(read_face_labels(lp, m.n_faces))
        names = _part_order([nm for _, nm in parsed])
        train = []
        for m, (fl, nm) in zip(meshes, parsed):
            remap = np.array([names.index(n) for n in nm], dtype=np.int64)
            train.append(LabeledMesh(m, remap[fl], names))
        target = load_mesh(target_path)
    print(f"read {len(train)} training mesh{'es' if len(train) > 1 else ''} "
          f"({sum(m.n_vertices for m in train)} vertices, parts: {', '.join(names)}) and "
          f"{target_path.name} ({target.n_vertices} vertices) in {_seconds(s.seconds)}", file=out)

    segmenter = _segmenter(args)
    with clock.step("training") as s:
        segmenter.fit(train)
    print(f"trained on {sum(v.size for v in segmenter.train_vertices_)} vertices in {_seconds(s.seconds)}",
          file=out)
    method = "sample" if args.sample is not None else "decimate" if args.decimate is not None else None
    with clock.step("prediction") as s:
        if method is None:
            vertex_labels = np.asarray(segmenter.predict(target))
        else:
            size = args.sample if method == "sample" else args.decimate
            vertex_labels = predict_large(segmenter, target, method=method, size=size,
                                          transfer=args.transfer, random_state=args.seed)
        face_labels = vertex_to_face_labels(target, vertex_labels)
    if method is None:
        how = ""
    else:
        count = _size(size, target.n_vertices)
        how = (f" (signing {count} sampled basepoints" if method == "sample" else
               f" (signing a decimated copy of {count} vertices") + ", labels transferred)"
    print(f"predicted {target.n_vertices} vertices of {target_path.name}{how} in {_seconds(s.seconds)}",
          file=out)
    write_face_labels(output, face_labels, names)
    print(f"written {output} (per-face labels, PSB format)", file=out)

    title = f"{target_path.name}: predicted parts"
    if truth_path is not None:
        truth, truth_names = read_face_labels(truth_path, target.n_faces)
        # parts the training meshes never had get indices past the known ones: never right
        extra = [n for n in truth_names if n not in names]
        index = {n: i for i, n in enumerate(list(names) + extra)}
        truth = np.array([index[n] for n in truth_names], dtype=np.int64)[truth]
        right = face_labels == truth
        areas = target.face_areas()
        vertex_truth = face_to_vertex_labels(target, truth)
        keep = vertex_truth >= 0
        vertex_acc = float(np.mean(vertex_labels[keep] == vertex_truth[keep]))
        area_acc = float(areas[right].sum() / areas.sum()) if areas.sum() > 0 else float(np.mean(right))
        print(f"accuracy against {truth_path.name}: {100 * vertex_acc:.1f}% of vertices, "
              f"{100 * float(np.mean(right)):.1f}% of faces, {100 * area_acc:.1f}% of the area", file=out)
        if extra:
            print(f"  (parts not in the training labels, never predicted: {', '.join(extra)})", file=out)
        title += f" ({100 * vertex_acc:.1f}% of vertices right)"
    if png is not None:
        if truth_path is None:
            figure = plotting.plot_mesh(target, labels=face_labels, part_names=names, title=title)
        else:  # the true parts beside the predicted ones
            figure = _truth_and_prediction(target, truth, face_labels, list(names) + extra, title)
        plotting.save_figure(figure, png)
        print(f"written {png}", file=out)
    return 0


def _truth_and_prediction(mesh, truth, predicted, part_names, title):
    """A figure of the true parts (left, with the legend) beside the predicted ones (right),
    both per-face labels coloured alike."""
    from matplotlib.figure import Figure

    from . import plotting

    fig = Figure(figsize=(10.0, 5.5))
    left = fig.add_subplot(1, 2, 1, projection="3d")
    right = fig.add_subplot(1, 2, 2, projection="3d")
    fig.subplots_adjust(left=0, right=1, bottom=0, top=0.92, wspace=0)
    plotting.plot_mesh(mesh, labels=truth, part_names=part_names, ax=left, title="true parts")
    plotting.plot_mesh(mesh, labels=predicted, part_names=part_names, ax=right, legend=False, title=title)
    return fig


# -- evaluate -------------------------------------------------------------------------------------


def _cmd_evaluate(args, out) -> int:
    import json

    from ._io import atomic_write
    from .datasets import load_labeled_psb
    from .evaluate import across_meshes, format_table, leave_one_mesh_out, within_mesh

    root = Path(args.root)
    if not root.is_dir():
        raise UsageError(f"--root {args.root!r} is not a directory (the Labeled PSB root, holding Human/, Ant/...)")
    json_path = _output_path(args.json, "--json file") if args.json else None
    if args.protocol == "across" and not args.test_ids:
        raise UsageError("--protocol across needs --test-ids (the meshes to test on; the others train)")
    if args.protocol != "across" and args.test_ids:
        raise UsageError("--test-ids is only for --protocol across")
    if args.protocol != "within" and args.train_fraction is not None:
        raise UsageError("--train-fraction is only for --protocol within (use --train-size for the others)")
    t0 = time.perf_counter()
    ids = args.ids
    if ids is not None and args.test_ids:
        ids = sorted(set(ids) | set(args.test_ids))
    meshes = load_labeled_psb(root, args.category, ids=ids)
    print(f"read {len(meshes)} {meshes[0].category} meshes (ids {', '.join(str(m.id) for m in meshes)}) "
          f"in {_seconds(time.perf_counter() - t0)}", file=out)
    segmenter = _segmenter(args)
    t1 = time.perf_counter()
    if args.protocol == "within":
        result = within_mesh(meshes, segmenter, train_fraction=args.train_fraction or 0.05, random_state=args.seed)
    elif args.protocol == "loo":
        if len(meshes) < 2:
            raise UsageError(f"--protocol loo needs at least 2 meshes, got {len(meshes)}")
        result = leave_one_mesh_out(meshes, segmenter)
    else:
        test_ids = set(args.test_ids)
        missing = sorted(test_ids - {m.id for m in meshes})
        if missing:
            raise UsageError(f"--test-ids {', '.join(map(str, missing))} not among the meshes read")
        train = [m for m in meshes if m.id not in test_ids]
        test = [m for m in meshes if m.id in test_ids]
        if not train:
            raise UsageError("--protocol across: every mesh is a test mesh; leave some to train on")
        result = across_meshes(train, test, segmenter)
    print(format_table(result, confusion_matrix=args.confusion), file=out)
    print(f"({_seconds(time.perf_counter() - t1)})", file=out)
    if json_path is not None:
        data = json.dumps(result.as_dict(), indent=2, default=str).encode()
        atomic_write(json_path, lambda fh: fh.write(data))
        print(f"written {json_path}", file=out)
    return 0


# -- mmd, stability -------------------------------------------------------------------------------


def _cmd_mmd(args, out) -> int:
    from .stats import run_mmd_cli

    a = _existing_file(args.mesh_a, "mesh file")
    b = _existing_file(args.mesh_b, "mesh file")
    t0 = time.perf_counter()
    _, text = run_mmd_cli(
        a, b, basepoints=args.basepoints, permutations=args.permutations, seed=args.seed,
        alpha=args.alpha, normalize=not args.no_normalize, kernel=args.kernel,
    )
    print(text, file=out)
    print(f"  ({_seconds(time.perf_counter() - t0)})", file=out)
    return 0


def _cmd_stability(args, out) -> int:
    from .stability import run_stability_cli

    mesh = _existing_file(args.mesh, "mesh file")
    figure = _output_path(args.png, "--png file") if args.png else None
    t0 = time.perf_counter()
    _, text = run_stability_cli(mesh, n_pairs=args.pairs, noise=args.noise, seed=args.seed, figure=figure)
    print(text, file=out)
    print(f"({_seconds(time.perf_counter() - t0)})", file=out)
    return 0


# -- parser ---------------------------------------------------------------------------------------


def _version() -> str:
    from . import __version__

    return __version__


def build_parser() -> argparse.ArgumentParser:
    """The argument parser of ``geodesic-tda`` (for documentation and tests)."""
    parser = _Parser(
        prog=PROG,
        description="Geodesic H0 persistence diagrams of mesh vertices, and what to do with them.",
    )
    parser.add_argument("--version", action="version", version=f"{PROG} {_version()}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=_Parser)

    common = _Parser(add_help=False)
    common.add_argument("-q", "--quiet", action="store_true", help="no progress bars")

    p = sub.add_parser("diagrams", parents=[common], help="persistence diagrams of a mesh's vertices -> .npz",
                       description="Compute the H0 diagram of -d_x for basepoints x of a mesh and save them "
                                   "as a DiagramSet (.npz; load with geodesic_tda.DiagramSet.load).")
    p.add_argument("mesh", metavar="MESH", help="mesh file (.off, .obj, .ply, ... possibly .gz)")
    p.add_argument("--basepoints", type=_basepoint_list, metavar="LIST",
                   help="vertex indices, e.g. 0,17,42 or 0-99 (default: every vertex)")
    p.add_argument("--n-basepoints", type=_positive_int, metavar="K", help="K random distinct basepoints")
    p.add_argument("--seed", type=_nonnegative_int, default=0, help="seed for --n-basepoints (default 0)")
    p.add_argument("--essential", choices=("inf", "drop", "finite"), default="inf",
                   help="the basepoint's class: keep as (-max d, inf), drop it, or close it at 0 (default inf)")
    p.add_argument("--min-persistence", type=_nonnegative_float, default=0.0, metavar="X",
                   help="drop pairs with death - birth <= X (default 0)")
    p.add_argument("--metric", choices=("graph", "fmm"), default="graph",
                   help="distances along the edges, or by fast marching on the triangles (default graph)")
    p.add_argument("--threads", type=_threads, default=None, metavar="N", help="threads (default: all cores)")
    p.add_argument("-o", "--output", required=True, metavar="OUT.npz", help="output file")
    p.set_defaults(run=_cmd_diagrams)

    p = sub.add_parser("demo", parents=[common], help="the whole job on built-in procedural humanoids",
                       description="Build procedural humanoids, compute every vertex's signature, train a "
                                   "segmenter on some, predict another, and draw pictures.")
    p.add_argument("--n-vertices", type=_positive_int, default=3000, metavar="N",
                   help="vertices per humanoid (default 3000)")
    p.add_argument("--n-train", type=_positive_int, default=3, metavar="M",
                   help="humanoids to train on (default 3)")
    p.add_argument("--out-dir", default=".", metavar="DIR", help="where to write the PNGs (default: here)")
    p.add_argument("--seed", type=_nonnegative_int, default=0, help="seed of the humanoids (default 0)")
    p.add_argument("--threads", type=_threads, default=None, metavar="N", help="threads (default: all cores)")
    p.set_defaults(run=_cmd_demo)

    p = sub.add_parser("segment", parents=[common], help="train on labelled meshes, predict the parts of another",
                       description="Train a VertexSegmenter on meshes with PSB label files, predict the part "
                                   "of every face of another mesh and write its PSB label file.")
    p.add_argument("--train", action="append", type=_train_pair, required=True, metavar="MESH:LABELS",
                   help="a training mesh and its PSB label file (repeat for several); MESH alone finds "
                        "<id>_labels.txt[.gz] next to it")
    p.add_argument("--predict", required=True, metavar="MESH", help="the mesh to segment")
    p.add_argument("-o", "--output", required=True, metavar="LABELS.txt",
                   help="predicted per-face labels, PSB format (.gz to compress)")
    p.add_argument("--png", metavar="FIG.png", help="also draw the predicted parts")
    p.add_argument("--truth", metavar="LABELS.txt", help="the true labels of the predicted mesh: print the accuracy")
    _add_segmenter_options(p, "training vertices sampled per mesh (default: the segmenter's)")
    big = p.add_mutually_exclusive_group()
    big.add_argument("--sample", type=_vertex_budget, metavar="N",
                     help="big meshes: sign only N random basepoints (a count, or a fraction such as 0.1) "
                          "and transfer their labels to every vertex (the most accurate shortcut)")
    big.add_argument("--decimate", type=_vertex_budget, metavar="N",
                     help="big meshes: predict on a quadric-decimated copy of N vertices (the fastest)")
    p.add_argument("--transfer", choices=("map", "nearest", "geodesic"), default=None,
                   help="how --sample/--decimate results reach every vertex (default: geodesic voting for "
                        "--sample, the decimation's collapse map for --decimate)")
    p.add_argument("--seed", type=_nonnegative_int, default=0, help="seed (default 0)")
    p.add_argument("--threads", type=_threads, default=None, metavar="N", help="threads (default: all cores)")
    p.set_defaults(run=_cmd_segment)

    p = sub.add_parser("evaluate", parents=[common], help="segmentation protocols on a Labeled PSB category",
                       description="Score a VertexSegmenter on the Labeled PSB meshes of one category: within "
                                   "each mesh, leave-one-mesh-out, or train on some meshes and test on others.")
    p.add_argument("--root", required=True, metavar="DIR", help="the Labeled PSB root (holding Human/, Ant/, ...)")
    p.add_argument("--category", required=True, help="Human, Ant, Hand, Airplane, ...")
    p.add_argument("--protocol", choices=("within", "loo", "across"), default="loo",
                   help="within: train on a fraction of each mesh's vertices, test on the rest; loo: "
                        "leave one mesh out; across: train on the others, test on --test-ids (default loo)")
    p.add_argument("--ids", type=_id_list, metavar="LIST", help="meshes to use, e.g. 1-10 (default: all)")
    p.add_argument("--test-ids", type=_id_list, metavar="LIST", help="for --protocol across: the test meshes")
    p.add_argument("--train-fraction", type=_probability, metavar="F",
                   help="for --protocol within: fraction of the vertices to train on (default 0.05)")
    _add_segmenter_options(p, "training vertices per mesh for loo/across (default: the segmenter's)")
    p.add_argument("--confusion", action="store_true", help="also print the per-part confusion matrix")
    p.add_argument("--json", metavar="OUT.json", help="write the scores as JSON")
    p.add_argument("--seed", type=_nonnegative_int, default=0, help="seed (default 0)")
    p.add_argument("--threads", type=_threads, default=None, metavar="N", help="threads (default: all cores)")
    p.set_defaults(run=_cmd_evaluate)

    p = sub.add_parser("mmd", parents=[common], help="MMD two-sample test between two meshes' diagram families",
                       description="Do two shapes have the same distribution of basepoint diagrams? "
                                   "A kernel (MMD) permutation test on random diagram families.")
    p.add_argument("mesh_a", metavar="A", help="first mesh file")
    p.add_argument("mesh_b", metavar="B", help="second mesh file")
    p.add_argument("--basepoints", type=_positive_int, default=100, metavar="K",
                   help="random basepoints (diagrams) per mesh (default 100)")
    p.add_argument("--permutations", type=_positive_int, default=1000, metavar="B",
                   help="permutations of the test (default 1000)")
    p.add_argument("--seed", type=_nonnegative_int, default=0, help="seed (default 0)")
    p.add_argument("--alpha", type=_probability, default=0.05, help="level of the test (default 0.05)")
    p.add_argument("--kernel", choices=("gaussian", "sliced_wasserstein"), default="gaussian",
                   help="kernel (default gaussian on persistence landscapes)")
    p.add_argument("--no-normalize", action="store_true",
                   help="do not scale diagrams by 1/sqrt(surface area)")
    p.set_defaults(run=_cmd_mmd)

    p = sub.add_parser("stability", parents=[common], help="stability experiments on one mesh",
                       description="Bottleneck distances of diagrams of nearby basepoints and of a perturbed "
                                   "copy, against the bound of the stability theorem.")
    p.add_argument("mesh", metavar="MESH", help="mesh file")
    p.add_argument("--pairs", type=_positive_int, default=200, metavar="K", help="pairs per experiment (default 200)")
    p.add_argument("--noise", type=_nonnegative_float, default=0.05,
                   help="vertex noise, in mean edge lengths (default 0.05)")
    p.add_argument("--seed", type=_nonnegative_int, default=0, help="seed (default 0)")
    p.add_argument("--png", metavar="FIG.png", help="write a figure (one pair's diagrams, and the scatter)")
    p.set_defaults(run=_cmd_stability)
    return parser


# -- entry point ----------------------------------------------------------------------------------


def _one_line(exc: BaseException) -> str:
    return " ".join(str(exc).split()) or type(exc).__name__


def main(argv: Sequence[str] | None = None) -> int:
    """Run the command line; returns the exit status (0 ok, 2 usage or input error).

    Examples
    --------
    >>> from geodesic_tda.cli import main
    >>> main(["--version"])  # doctest: +ELLIPSIS
    geodesic-tda ...
    0
    """
    parser = build_parser()
    argv = list(sys.argv[1:] if argv is None else argv)
    where = PROG
    out = sys.stdout
    try:
        args = parser.parse_args(argv)
        if args.command is None:
            parser.print_help(out)
            return 2
        where = f"{PROG} {args.command}"

        def show(message, category, filename, lineno, file=None, line=None):
            print(f"{where}: warning: {' '.join(str(message).split())}", file=sys.stderr)

        with warnings.catch_warnings():
            # the library's warnings (UserWarning, e.g. a mesh with several components)
            # are shown once each, as one line
            warnings.simplefilter("default", UserWarning)
            warnings.showwarning = show
            return int(args.run(args, out))
    except SystemExit as exc:  # --help, --version
        return int(exc.code or 0) if not isinstance(exc.code, str) else 2
    except UsageError as exc:
        if where == PROG and argv:
            command = next((a for a in argv if not a.startswith("-")), None)
            if command in ("diagrams", "demo", "segment", "evaluate", "mmd", "stability"):
                where = f"{PROG} {command}"
        print(f"{where}: error: {_one_line(exc)}", file=sys.stderr)
        return 2
    except (ValueError, TypeError, IndexError, OSError) as exc:  # the library's input errors
        print(f"{where}: error: {_one_line(exc)}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print(f"{where}: interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
