"""``geodesic-tda evaluate --root DIR --category Human``: the segmentation protocols
(within each mesh, leave-one-mesh-out, across meshes) on a Labeled PSB category."""

from __future__ import annotations

import time
from pathlib import Path

from .common import (
    Printer,
    UsageError,
    id_list,
    nonnegative_int,
    output_path,
    probability,
    seconds,
    threads,
    working,
)
from .segmenter import add_segmenter_options, make_segmenter

__all__ = ["add_parser", "run"]


def add_parser(sub, common) -> None:
    """Declare the ``evaluate`` command and its options."""
    p = sub.add_parser("evaluate", parents=[common], help="segmentation protocols on a Labeled PSB category",
                       description="Score a VertexSegmenter on the Labeled PSB meshes of one category: within "
                                   "each mesh, leave-one-mesh-out, or train on some meshes and test on others.")
    p.add_argument("--root", required=True, metavar="DIR", help="the Labeled PSB root (holding Human/, Ant/, ...)")
    p.add_argument("--category", required=True, help="Human, Ant, Hand, Airplane, ...")
    p.add_argument("--protocol", choices=("within", "loo", "across"), default="loo",
                   help="within: train on a fraction of each mesh's vertices, test on the rest; loo: "
                        "leave one mesh out; across: train on the others, test on --test-ids (default loo)")
    p.add_argument("--ids", type=id_list, metavar="LIST", help="meshes to use, e.g. 1-10 (default: all)")
    p.add_argument("--test-ids", type=id_list, metavar="LIST", help="for --protocol across: the test meshes")
    p.add_argument("--train-fraction", type=probability, metavar="F",
                   help="for --protocol within: fraction of the vertices to train on (default 0.05)")
    add_segmenter_options(p, "training vertices per mesh for loo/across (default: the segmenter's)")
    p.add_argument("--confusion", action="store_true", help="also print the per-part confusion matrix")
    p.add_argument("--json", metavar="OUT.json", help="write the scores as JSON")
    p.add_argument("--seed", type=nonnegative_int, default=0, help="seed (default 0)")
    p.add_argument("--threads", type=threads, default=None, metavar="N", help="threads (default: all cores)")
    p.set_defaults(run=run)


def run(args, out) -> int:
    """Read the category, run the protocol, print the table (and write the JSON)."""
    import json

    from .._io import atomic_write
    from ..datasets import load_labeled_psb
    from ..evaluate import format_table

    root = Path(args.root)
    if not root.is_dir():
        raise UsageError(f"--root {args.root!r} is not a directory (the Labeled PSB root, holding Human/, Ant/...)")
    json_path = output_path(args.json, "--json file") if args.json else None
    if args.protocol == "across" and not args.test_ids:
        raise UsageError("--protocol across needs --test-ids (the meshes to test on; the others train)")
    if args.protocol != "across" and args.test_ids:
        raise UsageError("--test-ids is only for --protocol across")
    if args.protocol != "within" and args.train_fraction is not None:
        raise UsageError("--train-fraction is only for --protocol within (use --train-size for the others)")
    say = Printer(args, out)
    t0 = time.perf_counter()
    ids = args.ids
    if ids is not None and args.test_ids:
        ids = sorted(set(ids) | set(args.test_ids))
    with working(args, "reading"):
        meshes = load_labeled_psb(root, args.category, ids=ids)
    say.step(f"read {len(meshes)} {meshes[0].category} meshes (ids {', '.join(str(m.id) for m in meshes)}) "
             f"in {seconds(time.perf_counter() - t0)}")
    if args.protocol == "loo" and len(meshes) < 2:
        raise UsageError(f"--protocol loo needs at least 2 meshes, got {len(meshes)}")
    train = test = None
    if args.protocol == "across":
        test_ids = set(args.test_ids)
        missing = sorted(test_ids - {m.id for m in meshes})
        if missing:
            raise UsageError(f"--test-ids {', '.join(map(str, missing))} not among the meshes read")
        train = [m for m in meshes if m.id not in test_ids]
        test = [m for m in meshes if m.id in test_ids]
        if not train:
            raise UsageError("--protocol across: every mesh is a test mesh; leave some to train on")
    segmenter = make_segmenter(args)
    t1 = time.perf_counter()
    with working(args, f"protocol {args.protocol}"):
        result = _protocol(args, meshes, segmenter, train, test)
    say.result(format_table(result, confusion_matrix=args.confusion))
    say.step(f"({seconds(time.perf_counter() - t1)})")
    if json_path is not None:
        data = json.dumps(result.as_dict(), indent=2, default=str).encode()
        atomic_write(json_path, lambda fh: fh.write(data))
        say.step(f"written {json_path}")
    return 0


def _protocol(args, meshes, segmenter, train, test):
    """The result of the protocol ``args.protocol`` (``train``/``test``: for ``across``)."""
    from ..evaluate import across_meshes, leave_one_mesh_out, within_mesh

    if args.protocol == "within":
        return within_mesh(meshes, segmenter, train_fraction=args.train_fraction or 0.05, random_state=args.seed)
    if args.protocol == "loo":
        return leave_one_mesh_out(meshes, segmenter)
    return across_meshes(train, test, segmenter)
