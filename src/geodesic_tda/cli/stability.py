"""``geodesic-tda stability MESH``: bottleneck distances of the diagrams of nearby basepoints
and of a perturbed copy, against the bound of the stability theorem."""

from __future__ import annotations

import time
import warnings
from typing import Any

import numpy as np

from .common import (
    Printer,
    existing_file,
    figure_path,
    int_at_least,
    load_mesh,
    nonnegative_float,
    nonnegative_int,
    progress,
    seconds,
)

__all__ = ["add_parser", "run", "experiments", "largest_component"]

# each pair is a bottleneck matching: more than this is a typo
MAX_PAIRS = 100_000


def add_parser(sub, common) -> None:
    """Declare the ``stability`` command and its options."""
    p = sub.add_parser("stability", parents=[common], help="stability experiments on one mesh",
                       description="Bottleneck distances of diagrams of nearby basepoints and of a perturbed "
                                   "copy, against the bound of the stability theorem.")
    p.add_argument("mesh", metavar="MESH", help="mesh file")
    p.add_argument("--pairs", type=int_at_least(1, MAX_PAIRS), default=200, metavar="K",
                   help=f"pairs per experiment, at most {MAX_PAIRS} (default 200)")
    p.add_argument("--noise", type=nonnegative_float, default=0.05,
                   help="vertex noise, in mean edge lengths (default 0.05)")
    p.add_argument("--seed", type=nonnegative_int, default=0, help="seed (default 0)")
    p.add_argument("--png", metavar="FIG.png", help="write a figure (one pair's diagrams, and the scatter)")
    p.set_defaults(run=run)


def run(args, out) -> int:
    """Run the experiments and print their report."""
    say = Printer(args, out)
    mesh = existing_file(args.mesh, "mesh file")
    figure = figure_path(args.png, "--png file") if args.png else None
    t0 = time.perf_counter()
    with progress(args, total=4 if figure is not None else 3, unit="step", desc="stability") as bar:
        _, text = experiments(mesh, n_pairs=args.pairs, noise=args.noise, seed=args.seed, figure=figure, bar=bar)
    say.result(text)
    if figure is not None:
        say.step(f"figure written to {figure}")
    say.step(f"({seconds(time.perf_counter() - t0)})")
    return 0


def largest_component(mesh):
    """``(graph, sub_mesh, vertices)``: the graph of ``mesh``, its largest connected component
    as a mesh of its own, and the original index of each vertex of that component
    (``(graph, mesh, None)`` when the mesh is connected)."""
    from ..mesh import Mesh
    from ..persistence import MeshGraph, SeveralComponentsWarning

    with warnings.catch_warnings():
        warnings.simplefilter("ignore", SeveralComponentsWarning)
        graph = MeshGraph(mesh)
    if graph.n_components == 1:
        return graph, mesh, None
    component = graph.components
    biggest = int(np.argmax(np.bincount(component)))
    keep = np.flatnonzero(component == biggest)
    new_index = np.full(mesh.n_vertices, -1, dtype=np.int64)
    new_index[keep] = np.arange(keep.size)
    faces = mesh.faces[component[mesh.faces[:, 0]] == biggest]  # a face lies in one component
    return graph, Mesh(mesh.vertices[keep], new_index[faces], name=mesh.name), keep


def experiments(
    mesh: Any,
    *,
    n_pairs: int = 200,
    noise: float = 0.05,
    seed: int | None = 0,
    figure: Any = None,
    bar: Any = None,
) -> tuple[dict, str]:
    """What ``geodesic-tda stability MESH`` does: the three experiments below,
    as a dict of summaries and a report text, and optionally a PNG figure (one
    pair's diagrams overlaid, and the scatter). Nothing is printed.

    The experiments: ``n_pairs`` random mesh-edge neighbours; ``n_pairs`` pairs
    at random distances up to a quarter of the largest distance from a random
    vertex; ``n_pairs`` basepoints on ``perturb_vertices(mesh, noise)``. On a mesh
    with several connected components they run on the largest one (the text says
    so; vertex numbers stay the mesh's own): a pair of vertices in two components
    has no distance to bound.

    ``bar``, if given, has ``update(1)`` called after each experiment and the figure.

    Returns
    -------
    (dict, str)
        ``{"neighbours": summary, "distances": summary, "noise": summary}``
        and the text.
    """
    from pathlib import Path

    from .._validation import as_positive_int, as_rng
    from ..mesh import as_mesh
    from ..persistence import MeshGraph
    from ..plotting import save_figure, stability_figure
    from ..stability import basepoint_pairs, nearby_basepoints, nearby_shapes, perturb_vertices

    def step():
        if bar is not None:
            bar.update(1)

    name = Path(mesh).name if isinstance(mesh, (str, Path)) else "mesh"
    whole = load_mesh(str(mesh)) if isinstance(mesh, (str, Path)) else as_mesh(mesh)
    k = as_positive_int(n_pairs, "n_pairs")
    rng = as_rng(seed, "seed")
    whole_graph, m, original = largest_component(whole)
    g = whole_graph if original is None else MeshGraph(m)
    neighbours = nearby_basepoints(g, basepoint_pairs(g, k, seed=rng))
    step()
    d0 = g.distances([int(rng.integers(m.n_vertices))])[0]
    far = float(d0[np.isfinite(d0)].max())
    targets = rng.uniform(0.0, 0.25 * far, size=k)
    spread = nearby_basepoints(g, basepoint_pairs(g, k, at=targets, seed=rng))
    step()
    shaped = nearby_shapes(m, perturb_vertices(m, noise, seed=rng), n_basepoints=k, seed=rng)
    step()
    out = {
        "neighbours": neighbours.summary(),
        "distances": spread.summary(),
        "noise": {**shaped.summary(), "noise": float(noise)},
    }
    lines = [f"{name}: {whole.n_vertices} vertices, {whole_graph.n_edges} edges"]
    if original is not None:
        lines.append(f"  {whole_graph.n_components} connected components: the experiments run on the largest "
                     f"({m.n_vertices} vertices, {g.n_edges} edges; vertex numbers are the mesh's own)")
    lines += [
        "mesh-edge neighbours:",
        indent(neighbours.to_text()),
        f"pairs at distances up to {0.25 * far:.4g}:",
        indent(spread.to_text()),
        f"same basepoints on a copy with vertex noise {noise:g} x mean edge length:",
        indent(shaped.to_text()),
    ]
    text = "\n".join(lines)
    if figure is not None:
        i = int(np.argmax(spread.distance))
        x, y = spread.pairs[i]
        ds = g.diagrams([x, y])
        shown = (x, y) if original is None else (int(original[x]), int(original[y]))
        fig = stability_figure(spread, ds[0], ds[1], title=name,
                               labels=(f"$D_{{{shown[0]}}}$", f"$D_{{{shown[1]}}}$"),
                               experiment=f"pairs at distances up to {0.25 * far:.4g}")
        save_figure(fig, figure)
        step()
    return out, text


def indent(text: str) -> str:
    """Every line of ``text`` indented by two spaces."""
    return "\n".join("  " + line for line in text.splitlines())
