"""How tight is the stability bound for geodesic diagrams?

On a few meshes (Labeled PSB Human 1, Ant 81, Hand 181, Airplane 61 when the
data is present; two procedural "creatures" otherwise, or in addition):

* **nearby basepoints**: ``--pairs`` random mesh-edge neighbours, and
  ``--pairs`` pairs at random geodesic distances up to a quarter of the largest
  distance from a random vertex: the bottleneck distance ``d_B(D_x, D_y)``
  against the bound ``d(x, y)`` (and the intermediate ``||d_x - d_y||_inf``);
* **nearby shapes**: the same ``--pairs`` basepoints on a copy of the mesh with
  its vertices moved (white noise of 0.05 and 0.2 mean edge lengths, and a
  smooth deformation of 0.5 mean edge lengths): ``d_B(D_x, D'_x)`` against
  ``||d_x - d'_x||_inf``;
* **two poses of one body**: a procedural humanoid (``make_humanoid``, 5000
  vertices, neutral pose) and the same triangulation moved into other poses
  by skeletal skinning (``repose_humanoid``: walk, sit, arms up, and elbows
  bent to 40 degrees), the same ``--pairs`` basepoints: ``d_B(D_x, D'_x)``
  against ``||d_x - d'_x||_inf``. (Remeshed copies through a correspondence:
  not done yet.)

Reported per experiment: the number of violations (must be 0: a theorem), the
distribution of the ratio ``d_B / bound`` (quantiles, share of pairs with ratio
> 0.99) and the wall time. Distances in the figure are divided by
``sqrt(surface area)`` so the meshes share one scale.

Writes ``benchmarks/results/bench_stability.json`` and ``bench_stability.png``.

Usage::

    python benchmarks/bench_stability.py           # well under a minute
    python benchmarks/bench_stability.py --pairs 100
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

from _meshes import creature, psb_root  # noqa: E402

import geodesic_tda as gt  # noqa: E402
from geodesic_tda.datasets import make_humanoid  # noqa: E402
from geodesic_tda.diagrams import atomic_write  # noqa: E402
from geodesic_tda.plotting import plot_diagram_overlay  # noqa: E402
from geodesic_tda.stability import (  # noqa: E402
    basepoint_pairs,
    nearby_basepoints,
    nearby_poses,
    nearby_remesh,
    nearby_shapes,
    perturb_vertices,
)

PSB = {"Human 1": ("Human", 1), "Ant 81": ("Ant", 81), "Hand 181": ("Hand", 181), "Airplane 61": ("Airplane", 61)}
PERTURBATIONS = (("noise 0.05", 0.05, False), ("noise 0.2", 0.2, False), ("smooth 0.5", 0.5, True))
POSES = (("elbows 40", {"elbow": 40}), ("walk", "walk"), ("sit", "sit"), ("arms up", "arms_up"))
HUMANOID_VERTICES = 5000


def meshes() -> dict[str, gt.Mesh]:
    out = {}
    root = psb_root()
    if root is None:
        print("bench_stability: Labeled PSB data not found; using procedural meshes only")
    else:
        for name, (cat, i) in PSB.items():
            for fn in (f"{i}.off.gz", f"{i}.off"):
                if (root / cat / fn).is_file():
                    out[name] = gt.load_mesh(root / cat / fn)
                    break
    for f in (14, 22):
        v, faces = creature(f)
        out[f"creature {len(v)}"] = gt.Mesh(v, faces)
    return out


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--pairs", type=int, default=300)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--out", type=Path, default=HERE / "results" / "bench_stability.json")
    args = ap.parse_args(argv)

    results, reports = {}, {}
    for name, mesh in meshes().items():
        rng = np.random.default_rng(args.seed)
        g = gt.MeshGraph(mesh)
        scale = float(np.sqrt(mesh.area()))
        entry = {"n_vertices": mesh.n_vertices, "n_edges": g.n_edges, "sqrt_area": scale}
        t = time.perf_counter()
        rep_edges = nearby_basepoints(g, basepoint_pairs(g, args.pairs, seed=rng))
        entry["neighbours"] = {**rep_edges.summary(), "wall_s": time.perf_counter() - t}
        d0 = g.distances([int(rng.integers(mesh.n_vertices))])[0]
        far = 0.25 * float(d0[np.isfinite(d0)].max())
        t = time.perf_counter()
        rep_far = nearby_basepoints(g, basepoint_pairs(g, args.pairs, at=rng.uniform(0, far, args.pairs), seed=rng))
        entry["distances"] = {**rep_far.summary(), "max_target": far, "wall_s": time.perf_counter() - t}
        entry["shapes"] = {}
        shape_reports = {}
        for label, noise, smooth in PERTURBATIONS:
            t = time.perf_counter()
            other = perturb_vertices(mesh, noise, seed=rng, smooth=smooth)
            rep = nearby_shapes(mesh, other, n_basepoints=args.pairs, seed=rng)
            entry["shapes"][label] = {**rep.summary(), "wall_s": time.perf_counter() - t}
            shape_reports[label] = rep
        t = time.perf_counter()
        rep_rm = nearby_remesh(mesh, n_basepoints=args.pairs, seed=rng)
        entry["remesh"] = {**rep_rm.summary(), "wall_s": time.perf_counter() - t,
                           "remesh": "every triangle split in four at its edge midpoints"}
        results[name] = entry
        reports[name] = (g, scale, rep_edges, rep_far, shape_reports)
        viol = entry["neighbours"]["n_violations"] + entry["distances"]["n_violations"] + sum(
            s["n_violations"] for s in entry["shapes"].values()) + entry["remesh"]["n_violations"]
        print(
            f"{name:>16} ({mesh.n_vertices} v): violations {viol}; d_B/d(x,y) median "
            f"neighbours {entry['neighbours']['ratio_median']:.3f} "
            f"(tight {100 * entry['neighbours']['fraction_tight']:.0f}%), "
            f"spread {entry['distances']['ratio_median']:.3f}; d_B/||d_x-d'_x|| median "
            + ", ".join(f"{k} {v['ratio_median']:.3f}" for k, v in entry["shapes"].items())
            + f", subdivided copy {entry['remesh']['ratio_median']:.3f}"
        )

    # two poses of one body
    human = make_humanoid(HUMANOID_VERTICES, pose="neutral", seed=args.seed)
    hscale = float(np.sqrt(human.mesh.area()))
    poses = {"n_vertices": human.n_vertices, "sqrt_area": hscale, "from": "neutral", "results": {}}
    pose_reports = {}
    rng = np.random.default_rng(args.seed)
    l0 = _edge_lengths(human.vertices, human.faces)
    for label, pose in POSES:
        t = time.perf_counter()
        rep, other = nearby_poses(human, pose, n_basepoints=args.pairs, seed=rng)
        rel = np.abs(_edge_lengths(other.vertices, other.faces) - l0) / l0
        poses["results"][label] = {
            **rep.summary(), "wall_s": time.perf_counter() - t, "pose": pose,
            "max_displacement": float(np.linalg.norm(other.vertices - human.vertices, axis=1).max()),
            "edge_change_median": float(np.median(rel)), "edge_change_q90": float(np.quantile(rel, 0.9)),
            "mean_bound_over_sqrt_area": float(rep.bound.mean() / hscale),
        }
        pose_reports[label] = rep
    print(f"{'humanoid':>16} ({human.n_vertices} v), two poses: violations "
          f"{sum(r['n_violations'] for r in poses['results'].values())}; d_B/||d_x-d'_x|| median "
          + ", ".join(f"{k} {v['ratio_median']:.3f}" for k, v in poses["results"].items()))

    out = {
        "benchmark": "bench_stability",
        "n_pairs": args.pairs,
        "seed": args.seed,
        "bound": "d_B(D_x, D_y) <= ||d_x - d_y||_inf <= d(x, y); d_B(D_x, D'_x) <= ||d_x - d'_x||_inf",
        "diagrams": "essential class kept (essential='inf'); bottleneck with essential births matched",
        "perturbations": {k: {"noise_in_mean_edge_lengths": n, "smooth": s} for k, n, s in PERTURBATIONS},
        "remesh": "subdivided copy (1-to-4 midpoint split); bound over all its vertices against the "
                  "original distance extended linearly to the midpoints (same diagram, same complex)",
        "results": results,
        "poses": poses,
        "machine": {"python": platform.python_version(), "platform": platform.platform()},
    }
    args.out.parent.mkdir(parents=True, exist_ok=True)
    atomic_write(args.out, lambda fh: fh.write(json.dumps(out, indent=2).encode()))
    figure(reports, args.out.with_suffix(".png"), (hscale, pose_reports))
    print(f"wrote {args.out} and {args.out.with_suffix('.png')}")
    return 0


def _scaled(rep, scale):
    from dataclasses import replace

    return replace(rep, distance=rep.distance / scale, bound=rep.bound / scale, sup_norm=rep.sup_norm / scale)


def _edge_lengths(v, f):
    e = np.unique(np.sort(np.concatenate([f[:, [0, 1]], f[:, [1, 2]], f[:, [2, 0]]]), axis=1), axis=0)
    return np.linalg.norm(v[e[:, 0]] - v[e[:, 1]], axis=1)


def _shape_panel(ax, shapes, scale, label_format, title):
    """Bottleneck distance against the sup-norm bound for nearby shapes, one colour per perturbation."""
    top = max(float(max(r.bound.max(), r.distance.max())) / scale for r in shapes.values()) * 1.05
    ax.plot([0, top], [0, top], color="k", lw=1, label="$y = x$ (the bound)")
    for label, rep in shapes.items():
        sc = _scaled(rep, scale)
        ax.scatter(sc.bound, sc.distance, s=8, alpha=0.5,
                   label=f"{label_format.format(label)} (median ratio {sc.summary()['ratio_median']:.2f})")
    ax.legend(fontsize=8, loc="upper left")
    ax.set_aspect("equal")
    ax.set_xlim(0, top)
    ax.set_ylim(0, top)
    ax.set_xlabel("$\\|d_x - d'_x\\|_\\infty$ / sqrt(area)")
    ax.set_ylabel("$d_B(D_x, D'_x)$ / sqrt(area)")
    ax.set_title(title, fontsize=10)


def figure(reports: dict, path: Path, poses) -> None:
    from matplotlib.figure import Figure

    fig = Figure(figsize=(20.0, 5.0), layout="constrained")
    a0, a1, a2, a3 = fig.subplots(1, 4)
    # one pair of diagrams: the farthest-apart pair of the first mesh
    name = next(iter(reports))
    g, scale, _, rep_far, _ = reports[name]
    i = int(np.argmax(rep_far.bound))
    x, y = rep_far.pairs[i]
    ds = g.diagrams([x, y])
    plot_diagram_overlay(ds[0], ds[1], ax=a0, labels=(f"$D_{{{x}}}$", f"$D_{{{y}}}$"),
                         title=f"{name}: two basepoints at d(x, y) = {rep_far.bound[i]:.3f}, "
                               f"$d_B$ = {rep_far.distance[i]:.3f}")
    for nm, (_, s, _, far, _) in reports.items():
        sc = _scaled(far, s)
        a1.scatter(sc.bound, sc.distance, s=8, alpha=0.5, label=f"{nm} (median ratio {sc.summary()['ratio_median']:.2f})")
    top = max(a1.get_xlim()[1], a1.get_ylim()[1])
    a1.plot([0, top], [0, top], color="k", lw=1, label="$y = x$")
    a1.set_xlim(0, top)
    a1.set_ylim(0, top)
    a1.set_aspect("equal")
    a1.set_xlabel("d(x, y) / sqrt(area)")
    a1.set_ylabel("$d_B(D_x, D_y)$ / sqrt(area)")
    a1.set_title("nearby basepoints: bottleneck distance against the bound", fontsize=10)
    a1.legend(fontsize=7, loc="upper left")
    # nearby shapes on the first mesh, every perturbation
    _shape_panel(a2, reports[name][4], scale, "{}",
                 f"{name}, perturbed copies (noise in mean edge lengths)")
    # two poses of one humanoid
    hscale, pose_reports = poses
    _shape_panel(a3, pose_reports, hscale, "neutral -> {}",
                 "two poses of one humanoid (same triangulation, skinned)")
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=110)
    atomic_write(path, lambda fh: fh.write(buf.getvalue()))


if __name__ == "__main__":
    raise SystemExit(main())
