"""``geodesic-tda mmd A.off B.off``: do two shapes have the same distribution of basepoint
diagrams? A kernel (MMD) permutation test on random diagram families."""

from __future__ import annotations

import time
from pathlib import Path
from typing import Any

from .common import (
    Printer,
    existing_file,
    int_at_least,
    load_mesh,
    nonnegative_int,
    positive_int,
    probability,
    seconds,
    working,
)

__all__ = ["add_parser", "run", "compare_files"]

# p-values finer than 1 / 10^7 need no more permutations
MAX_PERMUTATIONS = 10_000_000


def add_parser(sub, common) -> None:
    """Declare the ``mmd`` command and its options."""
    p = sub.add_parser("mmd", parents=[common], help="MMD two-sample test between two meshes' diagram families",
                       description="Do two shapes have the same distribution of basepoint diagrams? "
                                   "A kernel (MMD) permutation test on random diagram families.")
    p.add_argument("mesh_a", metavar="A", help="first mesh file")
    p.add_argument("mesh_b", metavar="B", help="second mesh file")
    p.add_argument("--basepoints", type=positive_int, default=100, metavar="K",
                   help="random basepoints (diagrams) per mesh (default 100)")
    p.add_argument("--permutations", type=int_at_least(1, MAX_PERMUTATIONS), default=1000, metavar="B",
                   help=f"permutations of the test, at most {MAX_PERMUTATIONS} (default 1000)")
    p.add_argument("--seed", type=nonnegative_int, default=0, help="seed (default 0)")
    p.add_argument("--alpha", type=probability, default=0.05, help="level of the test (default 0.05)")
    p.add_argument("--kernel", choices=("gaussian", "sliced_wasserstein"), default="gaussian",
                   help="kernel (default gaussian on persistence landscapes)")
    p.add_argument("--no-normalize", action="store_true",
                   help="do not scale diagrams by 1/sqrt(surface area)")
    p.set_defaults(run=run)


def run(args, out) -> int:
    """Run the test and print its report."""
    a = existing_file(args.mesh_a, "mesh file")
    b = existing_file(args.mesh_b, "mesh file")
    say = Printer(args, out)
    t0 = time.perf_counter()
    with working(args, "diagram families and permutations"):
        _, text = compare_files(
            a, b, basepoints=args.basepoints, permutations=args.permutations, seed=args.seed,
            alpha=args.alpha, normalize=not args.no_normalize, kernel=args.kernel,
        )
    say.result(text)
    say.step(f"  ({seconds(time.perf_counter() - t0)})")
    return 0


def compare_files(
    path_a: Any,
    path_b: Any,
    *,
    basepoints: int = 100,
    permutations: int = 1000,
    seed: int | None = 0,
    alpha: float = 0.05,
    normalize: bool = True,
    kernel: str = "gaussian",
):
    """What ``geodesic-tda mmd A.off B.off`` does: load both meshes (paths, or meshes as
    they are), compare their diagram families, and return the
    :class:`~geodesic_tda.stats.MMDResult` with its report text. Nothing is printed."""
    from ..stats import compare_meshes, format_mmd_report

    if not 0.0 < float(alpha) < 1.0:
        raise ValueError(f"alpha must be in (0, 1), got {alpha!r}")
    meshes = [load_mesh(str(p)) if isinstance(p, (str, Path)) else p for p in (path_a, path_b)]
    names = tuple(Path(p).name if isinstance(p, (str, Path)) else f"mesh {i}" for i, p in enumerate((path_a, path_b)))
    result = compare_meshes(
        meshes[0],
        meshes[1],
        n_basepoints=basepoints,
        n_permutations=permutations,
        seed=seed,
        normalize=normalize,
        kernel=kernel,
    )
    text = format_mmd_report(result, names=names, alpha=alpha)
    if normalize:
        text += "\n  (diagrams scaled by 1/sqrt(surface area))"
    return result, text
