"""MMD two-sample tests between shapes of the Labeled PSB, and the permutation timing.

The experiment of the 2015 reproduction: draw a family of basepoint diagrams on
each mesh and ask the MMD permutation test whether the two families come from
one distribution. For every pair of categories (Human, Ant, Hand, Airplane:
the first mesh of each), within each category (its first two meshes), and as a
control where the null hypothesis is true, one mesh against itself (two
independent draws of basepoints), the p-value with

* ``--basepoints`` random basepoints per mesh (default 100; area-weighted
  sampling, seeded), diagrams with the essential class closed at 0
  (``essential="finite"``, so the basepoint's eccentricity is a point), every
  diagram divided by ``sqrt(surface area)`` of its mesh (scale normalization);
* ``--permutations`` relabellings (default 1000), unbiased MMD^2;
* two kernels: Gaussian on persistence landscapes (5 landscapes x 100 samples,
  fitted on the pooled sample; median-heuristic bandwidth) and the sliced
  Wasserstein kernel (10 directions, median heuristic);
* the reproduction's point-level variant (the points of ONE diagram per mesh,
  the first basepoint, pooled and permuted), for comparison.

Each test is repeated over ``--seeds`` seeds (different basepoints and
permutations); the tables give the median p-value over seeds and how many
seeds rejected at 0.05.

Timing: ``mmd_test`` with 1000 permutations of two families of 500 diagrams
(500 basepoints on Human 1 and Human 2): the permutation engine alone on a
precomputed Gram matrix, the whole test from vectors, and the whole test from
diagrams (including the landscape vectorization). Median of ``--repeats``.

Writes ``benchmarks/results/bench_mmd.json`` and ``bench_mmd.png``.

Usage::

    python benchmarks/bench_mmd.py            # about a minute or two
    python benchmarks/bench_mmd.py --quick    # fewer seeds and repeats
"""

from __future__ import annotations

import argparse
import io
import json
import platform
import sys
import time
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))

from _meshes import psb_root  # noqa: E402

import geodesic_tda as gt  # noqa: E402
from geodesic_tda.diagrams import atomic_write  # noqa: E402
from geodesic_tda.stats import diagram_family, mmd_point_test, mmd_test  # noqa: E402

CATEGORIES = {"Human": (1, 2), "Ant": (81, 82), "Hand": (181, 182), "Airplane": (61, 62)}
KERNELS = ("landscape-gaussian", "sliced_wasserstein")


def load(root: Path, category: str, mesh_id: int) -> gt.Mesh:
    for name in (f"{mesh_id}.off.gz", f"{mesh_id}.off"):
        p = root / category / name
        if p.is_file():
            return gt.load_mesh(p)
    raise FileNotFoundError(f"{category}/{mesh_id}.off(.gz) not found under {root}")


def run_test(fa, fb, kernel: str, B: int, seed: int):
    k = "gaussian" if kernel == "landscape-gaussian" else kernel
    return mmd_test(fa, fb, kernel=k, n_permutations=B, random_state=seed)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--basepoints", type=int, default=100)
    ap.add_argument("--permutations", type=int, default=1000)
    ap.add_argument("--seeds", type=int, default=5)
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--quick", action="store_true")
    ap.add_argument("--out", type=Path, default=HERE / "results" / "bench_mmd.json")
    args = ap.parse_args(argv)
    if args.quick:
        args.seeds, args.repeats = 2, 2

    root = psb_root()
    if root is None:
        print("bench_mmd: Labeled PSB data not found (../shared/data/labeled_psb or $GTDA_PSB); skipping")
        return 0

    t_start = time.perf_counter()
    meshes = {}
    for cat, ids in CATEGORIES.items():
        for i in ids:
            meshes[(cat, i)] = load(root, cat, i)
    graphs = {key: gt.MeshGraph(m) for key, m in meshes.items()}

    def family(key, n, seed):
        return diagram_family(meshes[key], n, seed=seed, normalize=True, essential="finite",
                              graph=graphs[key])

    # the pairs: every pair of categories (first meshes) and within each category
    cats = list(CATEGORIES)
    pairs = []
    for a in range(len(cats)):
        for b in range(a, len(cats)):
            ka = (cats[a], CATEGORIES[cats[a]][0])
            kb = (cats[b], CATEGORIES[cats[b]][1 if a == b else 0])
            pairs.append((ka, kb))
    # controls, where the null hypothesis is true: two independent draws of basepoints on one mesh
    for c in cats:
        pairs.append(((c, CATEGORIES[c][0]), (c, CATEGORIES[c][0])))

    results = []
    for ka, kb in pairs:
        row = {"a": f"{ka[0]} {ka[1]}", "b": f"{kb[0]} {kb[1]}", "category_a": ka[0], "category_b": kb[0],
               "same_mesh": ka == kb}
        for kernel in KERNELS + ("point-level",):
            ps, stats = [], []
            for s in range(args.seeds):
                fa = family(ka, args.basepoints, 1000 + s)
                fb = family(kb, args.basepoints, 2000 + s)
                if kernel == "point-level":
                    r = mmd_point_test(fa[0], fb[0], n_permutations=args.permutations, random_state=s)
                else:
                    r = run_test(fa, fb, kernel, args.permutations, s)
                ps.append(r.p_value)
                stats.append(r.statistic)
            row[kernel] = {
                "p_values": ps,
                "median_p": float(np.median(ps)),
                "rejections_at_0.05": int(np.sum(np.array(ps) <= 0.05)),
                "statistics": stats,
            }
        results.append(row)
        print(f"{row['a']:>12} vs {row['b']:<12}  " + "  ".join(
            f"{k}: median p {row[k]['median_p']:.4f} ({row[k]['rejections_at_0.05']}/{args.seeds} reject)"
            for k in KERNELS + ("point-level",)))
    t_tests = time.perf_counter() - t_start

    # -- timing: 1000 permutations, two families of 500 diagrams --------------------------------
    fa = family(("Human", 1), 500, 0)
    fb = family(("Human", 2), 500, 1)
    from geodesic_tda.vectorize import Landscape

    finite = [d[np.isfinite(d[:, 1])] for d in list(fa) + list(fb)]
    V = Landscape(num_landscapes=5, resolution=100).fit(finite).transform(finite)
    sq = np.sum(V**2, axis=1)
    D2 = np.maximum(sq[:, None] + sq[None, :] - 2 * V @ V.T, 0)
    h = np.median(np.sqrt(D2[np.triu_indices(1000, 1)]))
    K = np.exp(-D2 / (2 * h * h))
    labels = np.repeat([0, 1], 500)

    def timed(fn):
        times = []
        for r in range(args.repeats):
            t = time.perf_counter()
            fn(r)
            times.append(time.perf_counter() - t)
        return {"median_s": float(np.median(times)), "times_s": times}

    timing = {
        "sizes": [500, 500],
        "n_permutations": 1000,
        "precomputed_gram": timed(lambda r: mmd_test(K, kernel="precomputed", labels=labels,
                                                     n_permutations=1000, random_state=r)),
        "from_vectors": timed(lambda r: mmd_test(V[:500], V[500:], n_permutations=1000, random_state=r)),
        "from_diagrams": timed(lambda r: mmd_test(fa, fb, n_permutations=1000, random_state=r)),
        "vector_dimension": int(V.shape[1]),
    }
    print(
        "1000 permutations, 500 + 500 diagrams: "
        f"permutations on a precomputed Gram {timing['precomputed_gram']['median_s']:.3f} s, "
        f"from vectors {timing['from_vectors']['median_s']:.3f} s, "
        f"from diagrams (with landscapes) {timing['from_diagrams']['median_s']:.3f} s"
    )

    out = {
        "benchmark": "bench_mmd",
        "data": "Labeled PSB (first meshes of each category; within a category its first two)",
        "n_basepoints": args.basepoints,
        "n_permutations": args.permutations,
        "n_seeds": args.seeds,
        "sampling": "area-weighted basepoints, seeds 1000+s and 2000+s",
        "normalization": "every diagram divided by sqrt(surface area) of its mesh",
        "diagrams": "essential class closed at 0 (essential='finite')",
        "kernels": {
            "landscape-gaussian": "Gaussian on Landscape(5, 100), median-heuristic bandwidth",
            "sliced_wasserstein": "exp(-SW/h), 10 directions, median-heuristic h",
            "point-level": "the reproduction's variant: finite points of one diagram per mesh "
                           "(first basepoint), Gaussian kernel on R^2",
        },
        "unbiased": True,
        "results": results,
        "timing": timing,
        "tests_wall_time_s": t_tests,
        "machine": {"python": platform.python_version(), "platform": platform.platform(),
                    "numpy": np.__version__},
    }
    args.out.parent.mkdir(parents=True, exist_ok=True)
    atomic_write(args.out, lambda fh: fh.write(json.dumps(out, indent=2).encode()))
    examples = {
        "Human 1": family(("Human", 1), args.basepoints, 1000),
        "Human 2": family(("Human", 2), args.basepoints, 2000),
        "Hand 181": family(("Hand", 181), args.basepoints, 2000),
    }
    figure(out, examples, args.out.with_suffix(".png"))
    print(f"wrote {args.out} and {args.out.with_suffix('.png')}")
    return 0


def figure(out: dict, examples: dict, path: Path) -> None:
    from matplotlib.figure import Figure

    cats = list(CATEGORIES)
    fig = Figure(figsize=(19.0, 4.6), layout="constrained")
    axes = fig.subplots(1, 4, width_ratios=[1, 1, 1, 1.15])
    for ax, kernel in zip(axes[:3], KERNELS + ("point-level",)):
        M = np.full((4, 5), np.nan)  # last column: the control (one mesh, two draws)
        for row in out["results"]:
            i, j = cats.index(row["category_a"]), cats.index(row["category_b"])
            if row["same_mesh"]:
                M[i, 4] = row[kernel]["median_p"]
            else:
                M[i, j] = row[kernel]["median_p"]
                if j < 4:
                    M[j, i] = M[i, j]
        im = ax.imshow(np.log10(M), vmin=np.log10(1 / (out["n_permutations"] + 1)), vmax=0, cmap="viridis")
        for i in range(4):
            for j in range(5):
                ax.text(j, i, f"{M[i, j]:.3f}", ha="center", va="center",
                        color="w" if M[i, j] < 0.05 else "k", fontsize=9)
        ax.axvline(3.5, color="w", lw=3)
        ax.set_xticks(range(5), cats + ["same\nmesh"])
        ax.set_yticks(range(4), cats)
        what = "one diagram per mesh" if kernel == "point-level" else f"{out['n_basepoints']} diagrams per mesh"
        ax.set_title(f"median p-value, {kernel}\n({what}; diagonal: two meshes of a category)", fontsize=9)
    fig.colorbar(im, ax=axes[:3], label="log10 p-value", shrink=0.8)
    # the null distribution of one pair: Human 1 vs Hand 181
    ax = axes[3]
    B = out["n_permutations"]
    r = mmd_test(examples["Human 1"], examples["Hand 181"], n_permutations=B, random_state=0)
    s = mmd_test(examples["Human 1"], examples["Human 2"], n_permutations=B, random_state=0)
    ax.hist(r.null_distribution, bins=40, alpha=0.6, label="null, Human 1 vs Hand 181")
    ax.axvline(r.statistic, color="tab:blue", lw=2, label=f"observed (p = {r.p_value:.3f})")
    ax.hist(s.null_distribution, bins=40, alpha=0.6, color="tab:orange", label="null, Human 1 vs Human 2")
    ax.axvline(s.statistic, color="tab:orange", lw=2, ls="--", label=f"observed (p = {s.p_value:.3f})")
    ax.set_xlabel("unbiased MMD$^2$ (landscapes, Gaussian)")
    ax.set_ylabel("permutations")
    ax.legend(fontsize=8)
    ax.set_title(f"{out['n_basepoints']} basepoints per mesh, {out['n_permutations']} permutations", fontsize=10)
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=110)
    atomic_write(path, lambda fh: fh.write(buf.getvalue()))


if __name__ == "__main__":
    raise SystemExit(main())
