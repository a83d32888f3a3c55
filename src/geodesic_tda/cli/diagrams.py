"""``geodesic-tda diagrams MESH -o OUT.npz``: the H0 diagrams of a mesh's basepoints, saved
as a :class:`~geodesic_tda.DiagramSet`."""

from __future__ import annotations

import time

import numpy as np

from .common import (
    Printer,
    UsageError,
    basepoint_list,
    existing_file,
    load_mesh,
    nonnegative_float,
    nonnegative_int,
    output_path,
    positive_int,
    progress,
    seconds,
    threads,
)

__all__ = ["add_parser", "run"]


def add_parser(sub, common) -> None:
    """Declare the ``diagrams`` command and its options."""
    p = sub.add_parser("diagrams", parents=[common], help="persistence diagrams of a mesh's vertices -> .npz",
                       description="Compute the H0 diagram of -d_x for basepoints x of a mesh and save them "
                                   "as a DiagramSet (.npz; load with geodesic_tda.DiagramSet.load).")
    p.add_argument("mesh", metavar="MESH", help="mesh file (.off, .obj, .ply, ... possibly .gz)")
    p.add_argument("--basepoints", type=basepoint_list, metavar="LIST",
                   help="vertex indices, e.g. 0,17,42 or 0-99 (default: every vertex)")
    p.add_argument("--n-basepoints", type=positive_int, metavar="K", help="K random distinct basepoints")
    p.add_argument("--seed", type=nonnegative_int, default=0, help="seed for --n-basepoints (default 0)")
    p.add_argument("--essential", choices=("inf", "drop", "finite"), default="inf",
                   help="the basepoint's class: keep as (-max d, inf), drop it, or close it at 0 (default inf)")
    p.add_argument("--min-persistence", type=nonnegative_float, default=0.0, metavar="X",
                   help="drop pairs with death - birth <= X (default 0)")
    p.add_argument("--metric", choices=("graph", "fmm"), default="graph",
                   help="geodesic distances along the edges, or by fast marching on the triangles (default graph)")
    p.add_argument("--threads", type=threads, default=None, metavar="N", help="threads (default: all cores)")
    p.add_argument("-o", "--output", required=True, metavar="OUT.npz", help="output file")
    p.set_defaults(run=run)


def run(args, out) -> int:
    """Compute and save the diagrams; print what was done."""
    from ..diagrams import DiagramSet
    from ..persistence import MeshGraph

    say = Printer(args, out)
    mesh_path = existing_file(args.mesh, "mesh file")
    output = output_path(args.output, "output file")
    if args.basepoints is not None and args.n_basepoints is not None:
        raise UsageError("give --basepoints or --n-basepoints, not both")
    t0 = time.perf_counter()
    mesh = load_mesh(str(mesh_path))
    graph = MeshGraph(mesh, metric=args.metric)
    t_graph = time.perf_counter() - t0
    n = graph.n_vertices
    if args.basepoints is not None:
        bad = args.basepoints.first_at_least(n)
        if bad is not None:
            raise UsageError(
                f"--basepoints: vertex {bad} is out of range: {mesh_path.name} has {n} "
                f"vertices (valid indices are 0..{n - 1})"
            )
        basepoints = args.basepoints.indices()
    elif args.n_basepoints is not None:
        if args.n_basepoints > n:
            raise UsageError(f"--n-basepoints {args.n_basepoints} is more than the {n} vertices of {mesh_path.name}")
        rng = np.random.default_rng(args.seed)
        basepoints = np.sort(rng.choice(n, size=args.n_basepoints, replace=False)).astype(np.int64)
    else:
        basepoints = np.arange(n, dtype=np.int64)
    say.step(
        f"{mesh_path.name}: {n} vertices, {graph.n_edges} edges, {graph.n_components} "
        f"component{'s' if graph.n_components != 1 else ''} (read and graph built in {seconds(t_graph)})"
    )
    k = basepoints.size
    chunk = int(min(4096, max(256, -(-k // 100))))
    options = dict(essential=args.essential, min_persistence=args.min_persistence, n_threads=args.threads)
    t1 = time.perf_counter()
    parts = []
    with progress(args, total=k, unit="basepoint", desc="diagrams") as bar:
        for ds in graph.iter_diagrams(basepoints, chunk_size=chunk, **options):
            parts.append(ds)
            bar.update(len(ds))
    result = DiagramSet.concatenate(parts)
    t_diagrams = time.perf_counter() - t1
    result.metadata.update(mesh=str(mesh_path), n_vertices=n, n_edges=graph.n_edges, metric=graph.metric)
    result.save(output)
    finite = int(np.isfinite(result.pairs[:, 1]).sum())
    say.step(
        f"{k} basepoint{'s' if k != 1 else ''}: {result.n_pairs} pairs ({finite} finite, "
        f"essential={args.essential}, min_persistence={args.min_persistence:g}) in {seconds(t_diagrams)}"
    )
    say.step(f"written {output}")
    return 0
