"""``geodesic-tda stability MESH``: bottleneck distances of the diagrams of nearby basepoints
and of a perturbed copy, against the bound of the stability theorem."""

from __future__ import annotations

import time
from typing import Any

import numpy as np

from .common import (
    existing_file,
    nonnegative_float,
    nonnegative_int,
    output_path,
    positive_int,
    seconds,
)

__all__ = ["add_parser", "run", "experiments"]


def add_parser(sub, common) -> None:
    """Declare the ``stability`` command and its options."""
    p = sub.add_parser("stability", parents=[common], help="stability experiments on one mesh",
                       description="Bottleneck distances of diagrams of nearby basepoints and of a perturbed "
                                   "copy, against the bound of the stability theorem.")
    p.add_argument("mesh", metavar="MESH", help="mesh file")
    p.add_argument("--pairs", type=positive_int, default=200, metavar="K", help="pairs per experiment (default 200)")
    p.add_argument("--noise", type=nonnegative_float, default=0.05,
                   help="vertex noise, in mean edge lengths (default 0.05)")
    p.add_argument("--seed", type=nonnegative_int, default=0, help="seed (default 0)")
    p.add_argument("--png", metavar="FIG.png", help="write a figure (one pair's diagrams, and the scatter)")
    p.set_defaults(run=run)


def run(args, out) -> int:
    """Run the experiments and print their report."""
    mesh = existing_file(args.mesh, "mesh file")
    figure = output_path(args.png, "--png file") if args.png else None
    t0 = time.perf_counter()
    _, text = experiments(mesh, n_pairs=args.pairs, noise=args.noise, seed=args.seed, figure=figure)
    print(text, file=out)
    print(f"({seconds(time.perf_counter() - t0)})", file=out)
    return 0


def experiments(
    mesh: Any,
    *,
    n_pairs: int = 200,
    noise: float = 0.05,
    seed: int | None = 0,
    figure: Any = None,
) -> tuple[dict, str]:
    """What ``geodesic-tda stability MESH`` does: the three experiments below,
    as a dict of summaries and a report text, and optionally a PNG figure (one
    pair's diagrams overlaid, and the scatter). Nothing is printed.

    The experiments: ``n_pairs`` random mesh-edge neighbours; ``n_pairs`` pairs
    at random distances up to a quarter of the largest distance from a random
    vertex; ``n_pairs`` basepoints on ``perturb_vertices(mesh, noise)``.

    Returns
    -------
    (dict, str)
        ``{"neighbours": summary, "distances": summary, "noise": summary}``
        and the text.
    """
    from pathlib import Path

    from .._validation import as_positive_int, as_rng
    from ..mesh import as_mesh, load_mesh
    from ..persistence import MeshGraph
    from ..plotting import save_figure, stability_figure
    from ..stability import basepoint_pairs, nearby_basepoints, nearby_shapes, perturb_vertices

    name = Path(mesh).name if isinstance(mesh, (str, Path)) else "mesh"
    m = load_mesh(mesh) if isinstance(mesh, (str, Path)) else as_mesh(mesh)
    k = as_positive_int(n_pairs, "n_pairs")
    rng = as_rng(seed, "seed")
    g = MeshGraph(m)
    neighbours = nearby_basepoints(g, basepoint_pairs(g, k, seed=rng))
    d0 = g.distances([int(rng.integers(m.n_vertices))])[0]
    far = float(d0[np.isfinite(d0)].max())
    targets = rng.uniform(0.0, 0.25 * far, size=k)
    spread = nearby_basepoints(g, basepoint_pairs(g, k, at=targets, seed=rng))
    shaped = nearby_shapes(m, perturb_vertices(m, noise, seed=rng), n_basepoints=k, seed=rng)
    out = {
        "neighbours": neighbours.summary(),
        "distances": spread.summary(),
        "noise": {**shaped.summary(), "noise": float(noise)},
    }
    text = "\n".join(
        [
            f"{name}: {m.n_vertices} vertices, {g.n_edges} edges",
            "mesh-edge neighbours:",
            indent(neighbours.to_text()),
            f"pairs at distances up to {0.25 * far:.4g}:",
            indent(spread.to_text()),
            f"same basepoints on a copy with vertex noise {noise:g} x mean edge length:",
            indent(shaped.to_text()),
        ]
    )
    if figure is not None:
        i = int(np.argmax(spread.distance))
        x, y = spread.pairs[i]
        ds = g.diagrams([x, y])
        fig = stability_figure(spread, ds[0], ds[1], title=name,
                               labels=(f"$D_{{{x}}}$", f"$D_{{{y}}}$"))
        save_figure(fig, figure)
        text += f"\nfigure written to {figure}"
    return out, text


def indent(text: str) -> str:
    """Every line of ``text`` indented by two spaces."""
    return "\n".join("  " + line for line in text.splitlines())
