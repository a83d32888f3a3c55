"""Scale benchmark: a whole data set on joblib and Dask, a 100k-vertex mesh in bounded memory.

Two parts, each run in fresh subprocesses (so peak memory is that run's own):

* ``psb``: every vertex of every mesh of the shared Labeled PSB subset (40
  meshes, 2.5k-15k vertices) with :func:`geodesic_tda.parallel.compute_dataset`:
  serially (one process, one engine thread), with joblib (2 threads across
  chunks), and on a ``dask.distributed.LocalCluster`` of 2 single-threaded
  worker processes. Wall time, speedup over serial, peak RSS of the client and
  of each worker, and a check that every run's diagrams equal the serial ones
  (sha256 of all pairs, offsets and basepoints).
* ``big``: every vertex of the procedural 100k-vertex creature
  (``_meshes.creature_of_size("100k")``) with
  :func:`geodesic_tda.parallel.compute_to_disk` (chunks of 4096 basepoints
  written to disk, one chunk per call with ``max_chunks=1``): time per
  chunk, peak RSS after every chunk (flat = bounded by one chunk), pairs,
  bytes on disk.

Peak RSS is the kernel's high-water mark (``VmHWM``) of each process.

Usage::

    python benchmarks/bench_scale.py            # both parts (several minutes of 2 cores)
    python benchmarks/bench_scale.py --quick    # 4 small PSB meshes and a 20k mesh
    python benchmarks/bench_scale.py --part big # one part; results are merged into the JSON
    python benchmarks/bench_scale.py --part big --big-budget 600  # a 10-minute session

The big run keeps its chunks in ``--big-dir`` (default ``$TMPDIR/gtda_bench_scale_100k``):
an interrupted or time-limited session is resumed by the next one.
"""

from __future__ import annotations

import argparse
import hashlib
import json
import os
import platform
import subprocess
import sys
import tempfile
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
RESULTS = HERE / "results"
sys.path.insert(0, str(HERE))


def _hwm_kib(pid: int | str = "self") -> int:
    """Peak resident set size (VmHWM) of a process, KiB."""
    with open(f"/proc/{pid}/status") as fh:
        for line in fh:
            if line.startswith("VmHWM:"):
                return int(line.split()[1])
    return -1


def _digest(sets) -> str:
    h = hashlib.sha256()
    for ds in sets:
        for a in (ds.pairs, ds.offsets, ds.basepoints):
            h.update(a.tobytes())
    return h.hexdigest()


# ----------------------------------------------------------------------------- workers
def worker_psb(cfg: dict) -> dict:
    from geodesic_tda.parallel import compute_dataset

    paths = cfg["paths"]
    mode = cfg["mode"]
    out: dict = {"mode": mode}
    t0 = time.perf_counter()
    if mode == "serial":
        sets = compute_dataset(paths, n_jobs=1, n_threads=1, progress=False)
    elif mode == "joblib-threads":
        sets = compute_dataset(paths, n_jobs=2, backend="threads", progress=False)
    elif mode == "dask":
        import logging

        from distributed import Client, LocalCluster

        logging.getLogger("distributed").setLevel(logging.ERROR)
        t_start = time.perf_counter()
        with LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                          dashboard_address=None) as cluster, Client(cluster) as client:
            out["cluster_start_s"] = time.perf_counter() - t_start
            t0 = time.perf_counter()
            sets = compute_dataset(paths, client=client, progress=False)
            out["wall_s"] = time.perf_counter() - t0
            peaks = client.run(_hwm_kib)
            out["worker_peak_rss_mib"] = sorted(v / 1024 for v in peaks.values())
    else:
        raise ValueError(mode)
    out.setdefault("wall_s", time.perf_counter() - t0)
    out["client_peak_rss_mib"] = _hwm_kib() / 1024
    out["digest"] = _digest(sets)
    out["n_diagrams"] = int(sum(len(s) for s in sets))
    out["n_pairs"] = int(sum(s.n_pairs for s in sets))
    return out


def worker_big(cfg: dict) -> dict:
    """One session of the resumable 100k run: chunks until done or out of time."""
    import _meshes

    from geodesic_tda.parallel import compute_to_disk

    t0 = time.perf_counter()
    v, f = _meshes.creature_of_size(cfg["size"])
    t_mesh = time.perf_counter() - t0
    out_dir = Path(cfg["out_dir"])
    chunk_s, hwm = [], []
    t_start = time.perf_counter()
    while True:
        t0 = time.perf_counter()
        store = compute_to_disk((v, f), out_dir, chunk_size=cfg["chunk_size"],
                                n_threads=cfg["n_threads"], progress=False, max_chunks=1)
        chunk_s.append(time.perf_counter() - t0)
        hwm.append(_hwm_kib() / 1024)  # peak RSS so far: flat = bounded by one chunk
        if store.complete or time.perf_counter() - t_start > cfg["budget_s"]:
            break
    done = len(store) - len(store.missing())
    res = {
        "n_vertices": int(v.shape[0]),
        "n_faces": int(f.shape[0]),
        "mesh_build_s": t_mesh,
        "session_wall_s": time.perf_counter() - t_start,
        "chunk_wall_s": chunk_s,
        "peak_rss_mib_after_each_chunk": hwm,
        "peak_rss_mib": _hwm_kib() / 1024,
        "n_threads": cfg["n_threads"],
        "chunk_size": cfg["chunk_size"],
        "n_chunks": len(store),
        "chunks_done": done,
        "complete": store.complete,
        "n_diagrams": store.n_diagrams,
    }
    if store.complete:
        n_pairs, sizes_max = 0, 0
        for ds in store:  # read back lazily, one chunk at a time
            n_pairs += ds.n_pairs
            sizes_max = max(sizes_max, int(ds.sizes.max()))
        res.update(
            n_pairs=n_pairs,
            mean_pairs_per_diagram=n_pairs / store.n_diagrams,
            max_pairs_per_diagram=sizes_max,
            in_memory_pairs_mib=n_pairs * 16 / 2**20,
            disk_mib=sum(p.stat().st_size for p in out_dir.iterdir()) / 2**20,
            peak_rss_mib=_hwm_kib() / 1024,
        )
    return res


def _spawn(kind: str, cfg: dict) -> dict:
    cmd = [sys.executable, __file__, "--worker", kind, json.dumps(cfg)]
    res = subprocess.run(cmd, capture_output=True, text=True)
    if res.returncode != 0:
        raise RuntimeError(f"worker {kind} failed:\n{res.stderr[-4000:]}")
    return json.loads(res.stdout.strip().splitlines()[-1])


# ----------------------------------------------------------------------------- parts
def part_psb(quick: bool, save=lambda info: None) -> dict | None:
    import _meshes

    root = _meshes.psb_root()
    if root is None:
        print("psb: the Labeled PSB subset is absent (../shared/data/labeled_psb): skipped")
        return None
    paths = sorted(str(p) for p in root.glob("*/*.off.gz")) + sorted(
        str(p) for p in root.glob("*/*.off")
    )
    counts = {p: _meshes._off_vertex_count(Path(p)) for p in paths}
    if quick:
        paths = sorted(paths, key=lambda p: counts[p])[:4]
    n = [counts[p] for p in paths]
    info = {
        "n_meshes": len(paths),
        "n_vertices_total": int(sum(n)),
        "n_vertices_range": [int(min(n)), int(max(n))],
        "runs": [],
    }
    serial = None
    for mode in ("serial", "joblib-threads", "dask"):
        r = _spawn("psb", {"paths": paths, "mode": mode})
        if mode == "serial":
            serial = r
        r["speedup"] = serial["wall_s"] / r["wall_s"]
        r["identical_to_serial"] = r["digest"] == serial["digest"]
        info["runs"].append(r)
        print(f"psb {mode:15s} {r['wall_s']:8.1f} s  x{r['speedup']:.2f}  "
              f"client {r['client_peak_rss_mib']:.0f} MiB  "
              f"workers {r.get('worker_peak_rss_mib', '-')}  identical={r['identical_to_serial']}",
              flush=True)
        save(info)  # a partial table survives an interrupted run
    return info


def part_big(quick: bool, budget_s: float, out_dir: str, previous: dict | None) -> dict:
    """The all-vertex run of the big mesh, resumable: sessions accumulate in the JSON."""
    cfg = {"size": "20k" if quick else "100k", "chunk_size": 4096, "n_threads": 2,
           "budget_s": budget_s, "out_dir": out_dir}
    r = _spawn("big", cfg)
    # earlier sessions count only if this one resumed their chunks (not after a fresh start)
    resumed = r["chunks_done"] > len(r["chunk_wall_s"])
    sessions = list((previous or {}).get("sessions", [])) if resumed and previous and (
        previous.get("n_vertices") == r["n_vertices"]) else []
    sessions.append({k: r[k] for k in ("session_wall_s", "chunk_wall_s",
                                       "peak_rss_mib_after_each_chunk", "peak_rss_mib",
                                       "chunks_done")})
    r["sessions"] = sessions
    r["peak_rss_mib"] = max(s["peak_rss_mib"] for s in sessions)
    times = [t for s in sessions for t in s["chunk_wall_s"]]
    r["compute_wall_s"] = sum(times)
    print(f"big {r['n_vertices']} vertices: {r['chunks_done']}/{r['n_chunks']} chunks of "
          f"{r['chunk_size']} done, {r['compute_wall_s']:.0f} s of chunk time so far, "
          f"peak RSS {r['peak_rss_mib']:.0f} MiB, complete={r['complete']}", flush=True)
    return r


def _markdown(results: dict) -> str:
    lines = ["# bench_scale", ""]
    m = results.get("machine", {})
    lines.append(f"{m.get('cpus')} cores, Python {m.get('python')}, "
                 f"geodesic-tda {m.get('version')}; quick={results.get('quick')}. "
                 "The machine is shared: times are single runs under load.")
    lines.append("")
    psb = results.get("psb")
    if psb:
        lines += [
            f"## Labeled PSB subset: {psb['n_meshes']} meshes, {psb['n_vertices_total']} vertices "
            f"({psb['n_vertices_range'][0]}-{psb['n_vertices_range'][1]}), every vertex",
            "",
            "| run | wall (s) | speedup | client peak RSS (MiB) | worker peak RSS (MiB) | identical |",
            "|---|---:|---:|---:|---:|---|",
        ]
        for r in psb["runs"]:
            w = r.get("worker_peak_rss_mib")
            ws = ", ".join(f"{x:.0f}" for x in w) if w else "-"
            lines.append(f"| {r['mode']} | {r['wall_s']:.1f} | {r['speedup']:.2f} | "
                         f"{r['client_peak_rss_mib']:.0f} | {ws} | {r['identical_to_serial']} |")
        lines.append("")
    big = results.get("big")
    if big:
        state = "complete" if big["complete"] else (
            f"INCOMPLETE: {big['chunks_done']}/{big['n_chunks']} chunks (rerun to resume)")
        per_chunk = big["compute_wall_s"] / max(1, sum(len(s["chunk_wall_s"]) for s in big["sessions"]))
        lines += [
            f"## {big['n_vertices']}-vertex procedural mesh, every vertex, compute_to_disk ({state})",
            "",
            "| chunks done | chunk size | threads | sessions | chunk time (s) | s/chunk | peak RSS (MiB) | pairs | on disk (MiB) |",
            "|---:|---:|---:|---:|---:|---:|---:|---:|---:|",
            f"| {big['chunks_done']}/{big['n_chunks']} | {big['chunk_size']} | {big['n_threads']} | "
            f"{len(big['sessions'])} | {big['compute_wall_s']:.0f} | {per_chunk:.0f} | "
            f"{big['peak_rss_mib']:.0f} | {big.get('n_pairs', '-')} | "
            f"{big['disk_mib']:.0f} |" if big["complete"] else
            f"| {big['chunks_done']}/{big['n_chunks']} | {big['chunk_size']} | {big['n_threads']} | "
            f"{len(big['sessions'])} | {big['compute_wall_s']:.0f} | {per_chunk:.0f} | "
            f"{big['peak_rss_mib']:.0f} | - | - |",
            "",
            "Peak RSS after each chunk (MiB): "
            + ", ".join(f"{x:.0f}" for s in big["sessions"] for x in s["peak_rss_mib_after_each_chunk"]),
            "",
        ]
    return "\n".join(lines) + "\n"


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--quick", action="store_true", help="4 small PSB meshes and a 20k mesh")
    ap.add_argument("--part", choices=("psb", "big", "all"), default="all")
    ap.add_argument("--big-budget", type=float, default=float("inf"),
                    help="seconds of the big-mesh session (chunks done are kept; rerun resumes)")
    ap.add_argument("--big-dir", default=os.path.join(tempfile.gettempdir(), "gtda_bench_scale_{size}"),
                    help="where the big run's chunks live (kept between runs to resume)")
    ap.add_argument("--worker", nargs=2, help=argparse.SUPPRESS)
    args = ap.parse_args(argv)
    if args.worker:
        kind, cfg = args.worker[0], json.loads(args.worker[1])
        out = worker_psb(cfg) if kind == "psb" else worker_big(cfg)
        print(json.dumps(out))
        return 0

    from geodesic_tda.cache import library_version

    RESULTS.mkdir(exist_ok=True)
    name = "bench_scale_quick" if args.quick else "bench_scale"
    jpath = RESULTS / f"{name}.json"
    results = json.loads(jpath.read_text()) if jpath.exists() else {}
    results["quick"] = args.quick
    results["machine"] = {"cpus": os.cpu_count(), "python": platform.python_version(),
                          "version": library_version()}
    from geodesic_tda.diagrams import atomic_write

    def save(key=None, value=None):
        if key is not None:
            results[key] = value
        text = json.dumps(results, indent=1)
        atomic_write(jpath, lambda fh: fh.write(text.encode()))
        md = _markdown(results)
        atomic_write(RESULTS / f"{name}.md", lambda fh: fh.write(md.encode()))
        return md

    if args.part in ("big", "all"):
        big_dir = args.big_dir.format(size="20k" if args.quick else "100k")
        save("big", part_big(args.quick, args.big_budget, big_dir, results.get("big")))
    if args.part in ("psb", "all"):
        save("psb", part_psb(args.quick, save=lambda info: save("psb", info)))
    print(save())
    return 0


if __name__ == "__main__":
    sys.exit(main())
