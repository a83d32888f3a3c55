"""``geodesic-tda train --train A.off:A_labels.txt [--train ...] -o MODEL``: train a segmenter
on labelled meshes and keep it in a model file, for ``geodesic-tda segment --model MODEL``."""

from __future__ import annotations

from .common import (
    Clock,
    Printer,
    distinct_files,
    nonnegative_int,
    output_path,
    progress,
    seconds,
    threads,
)
from .segmenter import (
    add_segmenter_options,
    fit,
    make_segmenter,
    read_training,
    train_pair,
    training_files,
)

__all__ = ["add_parser", "run"]


def add_parser(sub, common) -> None:
    """Declare the ``train`` command and its options."""
    p = sub.add_parser("train", parents=[common], help="train a segmenter on labelled meshes, save it as a model",
                       description="Train a VertexSegmenter on meshes with PSB label files and write it to a "
                                   "model file, with the part names, for geodesic-tda segment --model.")
    p.add_argument("--train", action="append", type=train_pair, required=True, metavar="MESH:LABELS",
                   help="a training mesh and its PSB label file (repeat for several); MESH alone finds "
                        "<id>_labels.txt[.gz] next to it")
    p.add_argument("-o", "--output", required=True, metavar="MODEL",
                   help="the model file to write (any name, e.g. human.model)")
    add_segmenter_options(p, "training vertices sampled per mesh (default: the segmenter's)")
    p.add_argument("--seed", type=nonnegative_int, default=0, help="seed of the training sample (default 0)")
    p.add_argument("--threads", type=threads, default=None, metavar="N",
                   help="threads, for training and, kept in the model, for prediction (default: all cores)")
    p.set_defaults(run=run)


def run(args, out) -> int:
    """Check every input, read the training meshes, train (a bar per mesh signed), write the
    model. Nothing is written when a check fails."""
    say = Printer(args, out)
    output = output_path(args.output, "output file")
    pairs = training_files(args.train)
    inputs = [(what, f) for pair in pairs for what, f in zip(("--train mesh", "--train labels file"), pair)]
    distinct_files([("output file", output)], inputs)
    segmenter = make_segmenter(args)
    clock = Clock()
    with clock.step("reading") as s:
        with progress(args, total=len(pairs), unit="mesh", desc="reading") as bar:
            train, names = read_training(pairs, bar)
    say.step(f"read {len(train)} training mesh{'es' if len(train) > 1 else ''} "
             f"({sum(m.n_vertices for m in train)} vertices, parts: {', '.join(names)}) in {seconds(s.seconds)}")
    with clock.step("training") as s:
        fit(args, segmenter, train, [mp.name for mp, _ in pairs])
    # the part names, for the label files of segment --model; class i is names[i]
    segmenter.part_names_ = names
    say.step(f"trained on {sum(v.size for v in segmenter.train_vertices_)} vertices in {seconds(s.seconds)}")
    for (mesh_path, _), renamed in zip(pairs, segmenter.renamed_):
        if renamed:  # --harmonize-names: what this mesh's parts were trained as
            say.step(f"trained {mesh_path.name}'s " + ", ".join(f"{names[a]} as {names[b]}" for a, b in renamed.items())
                     + " (the name the other training meshes give that part)")
    say_orientation(say, segmenter, [mp.name for mp, _ in pairs])
    with clock.step("writing") as s:
        segmenter.save(output)
    say.step(f"written {output} ({output.stat().st_size / 1e6:.1f} MB) in {seconds(s.seconds)}; "
             f"use it with: geodesic-tda segment --model {output} --predict MESH -o LABELS.txt")
    return 0


def say_orientation(say, segmenter, names) -> None:
    """Say what ``orient_training`` did: the inner scores of "auto", and how far each training
    mesh (``names``) was turned."""
    from ..segmentation.alignment import rotation_angle

    scores = getattr(segmenter, "orientation_scores_", None)
    rotations = getattr(segmenter, "training_rotations_", None)
    if scores is not None:
        verdict = "turned" if rotations is not None else "kept as given"
        say.step(f"training meshes {verdict} (--orient-training auto: a held-out training mesh predicted "
                 f"{100 * scores[0]:.1f}% right with the others as given, {100 * scores[1]:.1f}% turned)")
    if rotations is not None:
        say.step("turned into one orientation: " + ", ".join(f"{n} {rotation_angle(R):.0f} deg"
                                                             for n, R in zip(names, rotations)))
