"""What the commands that train or use a segmenter share (``train``, ``segment``,
``evaluate``): the ``--train MESH:LABELS`` pairs, the label files found next to a mesh, the
part names of several label files in one order, the segmenter's options, training and
prediction through the segmenter's stages (so that a bar can count the meshes), and the
model files of ``train -o`` and ``segment --model``."""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np

from .common import (
    UsageError,
    count_or_all,
    degrees,
    existing_file,
    int_at_least,
    live_progress,
    load_mesh,
    nonnegative_float,
    positive_int,
    unit_float,
    working,
)

__all__ = [
    "train_pair",
    "training_files",
    "labels_next_to",
    "part_order",
    "read_training",
    "add_segmenter_options",
    "segmenter_options_given",
    "make_segmenter",
    "fit",
    "predict",
    "load_model",
    "model_part_names",
]

# quantile levels of the distance profile: a feature column each
MAX_PROFILE = 1000


def train_pair(text: str) -> tuple[str, str | None]:
    """``MESH:LABELS`` -> (mesh, labels); ``MESH`` alone -> (mesh, None): labels found next to it."""
    if ":" in text:
        mesh, labels = text.rsplit(":", 1)
        if not mesh or not labels:
            raise argparse.ArgumentTypeError(f"must be MESH:LABELS, e.g. 1.off:1_labels.txt, got {text!r}")
        return mesh, labels
    return text, None


def training_files(train) -> list[tuple[Path, Path]]:
    """The ``--train`` pairs as checked (mesh file, labels file) paths."""
    pairs = []
    for mesh_text, labels_text in train:
        mp = existing_file(mesh_text, "mesh file")
        lp = existing_file(labels_text, "labels file") if labels_text else labels_next_to(mp)
        pairs.append((mp, lp))
    return pairs


def labels_next_to(mesh_path: Path) -> Path:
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


def part_order(names_seen: list[tuple[str, ...]]) -> tuple[str, ...]:
    """The union of the part names, in a known PSB category's order when they all belong to one."""
    from ..datasets import PSB_PART_NAMES

    union = tuple(dict.fromkeys(n for names in names_seen for n in names))
    for canonical in PSB_PART_NAMES.values():
        if set(union) <= set(canonical):
            return tuple(n for n in canonical if n in union)
    return union


def read_training(pairs, bar=None):
    """The training meshes of ``pairs`` as LabeledMesh, their labels indices into one list of
    part names (:func:`part_order`); ``bar`` is advanced by one per mesh read.

    Returns
    -------
    (list of LabeledMesh, tuple of str)
    """
    from ..datasets import LabeledMesh, read_face_labels

    meshes, parsed = [], []
    for mp, lp in pairs:
        m = load_mesh(str(mp))
        meshes.append(m)
        parsed.append(read_face_labels(lp, m.n_faces))
        if bar is not None:
            bar.update(1)
    names = part_order([nm for _, nm in parsed])
    train = []
    for m, (fl, nm) in zip(meshes, parsed):
        remap = np.array([names.index(n) for n in nm], dtype=np.int64)
        train.append(LabeledMesh(m, remap[fl], names))
    return train, names


def add_segmenter_options(p, train_size_help: str) -> None:
    """The options of the segment and evaluate commands that :func:`make_segmenter` reads."""
    p.add_argument("--train-size", type=positive_int, metavar="N", help=train_size_help)
    p.add_argument("--distance-profile", type=int_at_least(0, MAX_PROFILE), metavar="N",
                   help="the N quantiles and the mean of each vertex's geodesic distances in its features "
                        f"(VertexSegmenter distance_profile; default: the segmenter's, 20; 0: off; at most "
                        f"{MAX_PROFILE})")
    p.add_argument("--no-area-profile", dest="area_profile", action="store_false",
                   help="count each vertex once in the distance profile, not with its share of the "
                        "surface (VertexSegmenter profile_weights=None)")
    p.add_argument("--no-local-shape", dest="local_shape", action="store_false",
                   help="leave out the local shape (thickness and local PCA) from the features "
                        "(VertexSegmenter local_shape=False)")
    p.add_argument("--no-global-frame", dest="global_frame", action="store_false",
                   help="leave out the coordinates in the shape's principal frame from the features "
                        "(VertexSegmenter global_frame=False)")
    p.add_argument("--no-mesh-frame", dest="mesh_frame", action="store_false",
                   help="leave out the position and normal in the mesh's own axes from the features, for "
                        "meshes that share no orientation (VertexSegmenter mesh_frame=False)")
    p.add_argument("--no-assign-regions", dest="assign_regions", action="store_false",
                   help="do not relabel whole regions so that each part has as many regions as in the "
                        "training meshes (VertexSegmenter assign_regions=False)")
    p.add_argument("--no-assign-branches", dest="assign_branches", action="store_false",
                   help="do not give each branch of the shape (a finger) one label where the training "
                        "meshes' branches are single parts (VertexSegmenter assign_branches=False)")
    p.add_argument("--branch-layout", type=nonnegative_float, metavar="W",
                   help="weight of where the branches sit around the trunk (the thumb next to the index "
                        "finger) in that assignment (VertexSegmenter branch_layout; default: the "
                        "segmenter's, 0.2; 0: off)")
    p.add_argument("--crease", type=nonnegative_float, metavar="C",
                   help="how much less the smoothing averages across concave creases, where parts tend "
                        "to meet (VertexSegmenter smoothing_crease; default: the segmenter's, 3; 0: off)")
    p.add_argument("--no-face-vote", dest="face_vote", action="store_false",
                   help="label vertices by their own probabilities, not through their faces' "
                        "(VertexSegmenter face_vote=False)")
    p.add_argument("--no-split-regions", dest="split_regions", action="store_false",
                   help="do not cut, where a part has fewer regions than in the training meshes, its "
                        "regions at their least confident neck (VertexSegmenter split_regions=False)")
    p.add_argument("--split-margin", type=unit_float, metavar="M",
                   help="how unsure (probability margin, 0 to 1) the vertices of a neck that is cut "
                        "may be (VertexSegmenter split_margin; default: the segmenter's, 0.5)")
    p.add_argument("--no-merge-exclusive", dest="merge_exclusive", action="store_false",
                   help="do not fold a part into one it never occurs beside on a training mesh (the same "
                        "part under two names) (VertexSegmenter merge_exclusive=False)")
    p.add_argument("--harmonize-names", dest="harmonize_names", action="store_true",
                   help="before training, give a mesh's part the name the other training meshes use for it "
                        "where this mesh never uses that name (VertexSegmenter harmonize_names=True)")
    p.add_argument("--orient-training", choices=("auto", "always", "off"), metavar="auto|always|off",
                   help="turn the training meshes' own axes so that their parts sit alike: where a "
                        "cross-validation over them says it helps to predict a mesh as given (auto), "
                        "always, or never (VertexSegmenter orient_training; default: the segmenter's, auto)")
    p.add_argument("--no-coverage", dest="coverage", action="store_false",
                   help="do not keep a part that every training mesh has within the share of the surface "
                        "it covers on them (VertexSegmenter coverage=False)")
    p.add_argument("--no-patch-vote", dest="patch_vote", action="store_false",
                   help="do not relabel whole patches between sharp edges that one part covers most of "
                        "(VertexSegmenter patch_vote=False)")
    p.add_argument("--no-keep-apart", dest="keep_apart", action="store_false",
                   help="let the face vote and the patch vote join two regions of one part that the steps "
                        "before them kept apart (VertexSegmenter keep_apart=False)")
    p.add_argument("--patch-angle", type=degrees, metavar="A",
                   help="the bend in degrees over which an edge is sharp, for the patch vote "
                        "(VertexSegmenter patch_angle; default: the segmenter's, 20)")
    p.add_argument("--metric", choices=("graph", "fmm"),
                   help="geodesic distances along the edges (graph) or across the triangles by fast "
                        "marching (fmm) (VertexSegmenter metric; default: the segmenter's, graph)")
    p.add_argument("--max-vertices", type=int_at_least(4, 2**31 - 1), metavar="N",
                   help="sign and classify a mesh of more than N vertices on a quadric-decimated copy of "
                        "N vertices, post-processed on the mesh itself (VertexSegmenter max_vertices)")
    p.add_argument("--signature-budget", type=count_or_all, metavar="N|all",
                   help="sign a mesh of n > N vertices at N*N/n vertices spread over it (the cost of "
                        "signing every vertex of an N-vertex mesh), each vertex taking the row of its "
                        "nearest signed vertex; 'all' signs every vertex (VertexSegmenter "
                        "signature_budget; default: the segmenter's)")


# the options of add_segmenter_options: (dest, flag, value when not given)
_OPTIONS = (("train_size", "--train-size", None), ("distance_profile", "--distance-profile", None),
            ("area_profile", "--no-area-profile", True), ("local_shape", "--no-local-shape", True),
            ("global_frame", "--no-global-frame", True), ("mesh_frame", "--no-mesh-frame", True),
            ("assign_regions", "--no-assign-regions", True),
            ("assign_branches", "--no-assign-branches", True), ("branch_layout", "--branch-layout", None),
            ("crease", "--crease", None), ("face_vote", "--no-face-vote", True),
            ("split_regions", "--no-split-regions", True), ("split_margin", "--split-margin", None),
            ("merge_exclusive", "--no-merge-exclusive", True), ("harmonize_names", "--harmonize-names", False),
            ("orient_training", "--orient-training", None), ("coverage", "--no-coverage", True),
            ("patch_vote", "--no-patch-vote", True),
            ("keep_apart", "--no-keep-apart", True), ("patch_angle", "--patch-angle", None),
            ("metric", "--metric", None), ("max_vertices", "--max-vertices", None),
            ("signature_budget", "--signature-budget", None))


def segmenter_options_given(args) -> list[str]:
    """The segmenter options (:func:`add_segmenter_options`) given on the command line."""
    return [flag for dest, flag, unset in _OPTIONS if getattr(args, dest) != unset]


def make_segmenter(args):
    """The VertexSegmenter of the segment and evaluate commands' options."""
    from ..segmentation import VertexSegmenter

    options = dict(random_state=args.seed, n_jobs=args.threads, assign_regions=args.assign_regions,
                   local_shape=args.local_shape, global_frame=args.global_frame, mesh_frame=args.mesh_frame,
                   assign_branches=args.assign_branches, face_vote=args.face_vote,
                   split_regions=args.split_regions, merge_exclusive=args.merge_exclusive,
                   harmonize_names=args.harmonize_names, coverage=args.coverage,
                   patch_vote=args.patch_vote, keep_apart=args.keep_apart,
                   profile_weights="area" if args.area_profile else None)
    if args.train_size is not None:
        options["train_size"] = args.train_size
    if args.distance_profile is not None:
        options["distance_profile"] = args.distance_profile
    if args.branch_layout is not None:
        options["branch_layout"] = args.branch_layout
    if args.crease is not None:
        options["smoothing_crease"] = args.crease
    for name in ("split_margin", "patch_angle", "metric", "max_vertices"):
        if getattr(args, name) is not None:
            options[name] = getattr(args, name)
    if args.signature_budget is not None:
        options["signature_budget"] = None if args.signature_budget == "all" else args.signature_budget
    if args.orient_training is not None:
        options["orient_training"] = {"auto": "auto", "always": True, "off": False}[args.orient_training]
    return VertexSegmenter(**options)


def fit(args, segmenter, train, names=None):
    """Fit ``segmenter`` on the LabeledMesh list ``train`` as ``segmenter.fit(train)`` does,
    through its stages: a bar counts the meshes signed (:meth:`VertexSegmenter.prepare`),
    then :meth:`VertexSegmenter.fit_prepared`. ``names`` (one per mesh) label the bar.
    Without neighbourhood averages, ``fit`` signs only the sampled vertices: then it is
    called as it is, under an indeterminate bar.

    Returns
    -------
    segmenter
    """
    if not segmenter.neighbourhood:
        with working(args, "training"):
            return segmenter.fit(train)
    prepared = []
    with live_progress(args, total=len(train), unit="mesh", desc="signing training meshes") as bar:
        for i, m in enumerate(train):
            if names is not None:
                bar.set_postfix_str(str(names[i]))
            prepared.append(segmenter.prepare(m))
            bar.update(1)
    with working(args, "fitting the classifier"):
        return segmenter.fit_prepared(prepared, [m.vertex_labels for m in train])


def predict(args, segmenter, mesh, name: str = "") -> np.ndarray:
    """The part label of every vertex of ``mesh``, as ``segmenter.predict(mesh)``, through
    its stages under a bar of two steps: the signatures
    (:meth:`VertexSegmenter.prepare`), then classification and post-processing
    (:meth:`VertexSegmenter.predict_proba_prepared`)."""
    desc = f"predicting {name}" if name else "predicting"
    with live_progress(args, total=2, unit="step", desc=desc) as bar:
        bar.set_postfix_str("signatures", refresh=False)
        prepared = segmenter.prepare(mesh)
        bar.update(1)
        bar.set_postfix_str("classification and post-processing")
        proba = segmenter.predict_proba_prepared(prepared)
        bar.update(1)
    return np.asarray(segmenter.classes_)[proba.argmax(axis=1)]


def load_model(path: str):
    """The segmenter of the model file ``path`` (``geodesic-tda train -o``), checked: a
    :class:`UsageError` when there is no such file, a ModelFormatError (a ValueError) when
    it is not a model this version reads."""
    from ..segmentation.persist import load_segmenter

    p = existing_file(path, "model file")
    segmenter = load_segmenter(p)
    model_part_names(segmenter, p)
    return segmenter


def model_part_names(segmenter, path=None) -> tuple[str, ...]:
    """The name of each class index of a segmenter: its ``part_names_`` (set by ``train``),
    or the class numbers themselves for a model saved without names."""
    from ..datasets.labels import as_part_names

    classes = np.asarray(segmenter.classes_)
    names = getattr(segmenter, "part_names_", None)
    if names is None:
        return tuple(str(i) for i in range(int(classes.max()) + 1))
    where = f"model file {str(path)!r}" if path is not None else "the segmenter"
    try:
        names = as_part_names(names)
    except (TypeError, ValueError) as exc:
        raise UsageError(f"{where} has bad part names: {exc}") from None
    if not np.issubdtype(classes.dtype, np.integer) or classes.min() < 0 or classes.max() >= len(names):
        raise UsageError(f"{where} has classes {classes.tolist()} but {len(names)} part names")
    return names
