"""What the commands that train a segmenter share (``segment``, ``evaluate``, and any later
``train``): the ``--train MESH:LABELS`` pairs, the label files found next to a mesh, the
part names of several label files in one order, and the segmenter's options."""

from __future__ import annotations

import argparse
from pathlib import Path

from .common import UsageError, int_at_least, nonnegative_float, positive_int

__all__ = ["train_pair", "labels_next_to", "part_order", "add_segmenter_options", "make_segmenter"]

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


def make_segmenter(args):
    """The VertexSegmenter of the segment and evaluate commands' options."""
    from ..segmentation import VertexSegmenter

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
