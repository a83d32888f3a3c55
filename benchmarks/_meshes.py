"""Benchmark meshes: deterministic procedural "creatures" and Labeled PSB meshes.

The procedural meshes are geodesic spheres (class-I subdivisions of the
icosahedron, ``10 f^2 + 2`` vertices for frequency ``f``) whose radius is
modulated by a few smooth bumps, so they have a body, a head, four limbs and a
tail: the geodesic distance from a point has several far-away local maxima
(the limb tips), which gives diagrams with several long-lived points plus many
short ones from a low ripple, as on scanned shapes. Everything is computed from
integers and fixed constants, so the same call gives the same mesh, bit for bit,
on every run.

Vertex order is the order of first appearance while walking the 20 faces of the
icosahedron (locally coherent, like a mesh exported by a modeller).
"""

from __future__ import annotations

import gzip
import os
from pathlib import Path

import numpy as np

__all__ = [
    "SIZES",
    "creature",
    "creature_of_size",
    "psb_root",
    "psb_meshes",
    "shuffled",
]

#: Named sizes -> icosphere frequency (vertex count 10 f^2 + 2).
SIZES = {"2k": 14, "5k": 22, "20k": 45, "100k": 100}

# Bumps: (direction, height, angular width). A body elongated along z, a head,
# two arms, two legs and a tail.
_BUMPS = (
    ((0.0, 0.0, 1.0), 0.9, 0.30),  # head
    ((0.95, 0.0, 0.3), 1.6, 0.18),  # right arm
    ((-0.95, 0.0, 0.3), 1.6, 0.18),  # left arm
    ((0.35, 0.15, -1.0), 1.9, 0.16),  # right leg
    ((-0.35, 0.15, -1.0), 1.9, 0.16),  # left leg
    ((0.0, -1.0, -0.35), 1.1, 0.12),  # tail
)


def _icosahedron():
    t = (1.0 + 5.0**0.5) / 2.0
    v = np.array(
        [
            [-1, t, 0], [1, t, 0], [-1, -t, 0], [1, -t, 0],
            [0, -1, t], [0, 1, t], [0, -1, -t], [0, 1, -t],
            [t, 0, -1], [t, 0, 1], [-t, 0, -1], [-t, 0, 1],
        ],
        dtype=np.float64,
    )
    f = np.array(
        [
            [0, 11, 5], [0, 5, 1], [0, 1, 7], [0, 7, 10], [0, 10, 11],
            [1, 5, 9], [5, 11, 4], [11, 10, 2], [10, 7, 6], [7, 1, 8],
            [3, 9, 4], [3, 4, 2], [3, 2, 6], [3, 6, 8], [3, 8, 9],
            [4, 9, 5], [2, 4, 11], [6, 2, 10], [8, 6, 7], [9, 8, 1],
        ],
        dtype=np.int64,
    )
    return v / np.linalg.norm(v, axis=1, keepdims=True), f


def geodesic_sphere(frequency: int) -> tuple[np.ndarray, np.ndarray]:
    """Unit geodesic sphere with ``10 f^2 + 2`` vertices and ``20 f^2`` faces.

    Each icosahedron face is cut into an ``f x f`` triangular grid; grid points
    shared between faces are merged by their exact integer barycentric key.
    """
    f = int(frequency)
    if f < 1:
        raise ValueError(f"frequency must be >= 1, got {frequency}")
    base_v, base_f = _icosahedron()
    # grid points (i, j), i + j <= f: weights (f - i - j, i, j) on the face's corners
    ii, jj = np.meshgrid(np.arange(f + 1), np.arange(f + 1), indexing="ij")
    keep = ii + jj <= f
    gi, gj = ii[keep], jj[keep]
    npts = gi.size
    local = -np.ones((f + 1, f + 1), dtype=np.int64)
    local[gi, gj] = np.arange(npts)
    # local triangles of the grid, oriented like (A, B, C)
    up_i, up_j = np.nonzero(ii + jj <= f - 1)
    up = np.stack([local[up_i, up_j], local[up_i + 1, up_j], local[up_i, up_j + 1]], axis=1)
    dn_i, dn_j = np.nonzero(ii + jj <= f - 2)
    dn = np.stack(
        [local[dn_i + 1, dn_j], local[dn_i + 1, dn_j + 1], local[dn_i, dn_j + 1]], axis=1
    )
    local_tris = np.concatenate([up, dn], axis=0)

    keys = np.zeros((20 * npts, 12), dtype=np.int32)  # weight on each icosahedron vertex
    pos = np.empty((20 * npts, 3))
    w = np.stack([f - gi - gj, gi, gj], axis=1)
    for k, (a, b, c) in enumerate(base_f):
        rows = slice(k * npts, (k + 1) * npts)
        keys[rows, a] += w[:, 0]
        keys[rows, b] += w[:, 1]
        keys[rows, c] += w[:, 2]
        pos[rows] = (w[:, :1] * base_v[a] + w[:, 1:2] * base_v[b] + w[:, 2:] * base_v[c]) / f
    _, first, inverse = np.unique(keys, axis=0, return_index=True, return_inverse=True)
    inverse = inverse.ravel()
    # renumber unique points by first appearance (face-walk order)
    order = np.argsort(first, kind="stable")
    rank = np.empty_like(order)
    rank[order] = np.arange(order.size)
    vertex_of_point = rank[inverse]
    vertices = pos[first[order]]
    vertices /= np.linalg.norm(vertices, axis=1, keepdims=True)
    faces = np.concatenate(
        [vertex_of_point[k * npts + local_tris] for k in range(20)], axis=0
    ).astype(np.int64)
    return vertices, faces


def _radius(u: np.ndarray) -> np.ndarray:
    """Radial profile: elongated body + smooth bumps + a low ripple."""
    r = 1.0 + 0.15 * u[:, 2] ** 2
    for direction, height, width in _BUMPS:
        c = np.asarray(direction, dtype=np.float64)
        c /= np.linalg.norm(c)
        ang = np.arccos(np.clip(u @ c, -1.0, 1.0))
        r += height * np.exp(-((ang / width) ** 2))
    r += 0.02 * np.sin(9.0 * u[:, 0]) * np.sin(7.0 * u[:, 1]) * np.sin(8.0 * u[:, 2])
    return r


def _hash_uniform(n: int, stream: int) -> np.ndarray:
    """``n`` deterministic uniforms in [-1, 1) from a splitmix64 hash of
    ``(index, stream)`` (bit-exact on every platform, unlike library RNG streams)."""
    x = np.arange(n, dtype=np.uint64) * np.uint64(3) + np.uint64(stream)
    x = x + np.uint64(0x9E3779B97F4A7C15)
    x = (x ^ (x >> np.uint64(30))) * np.uint64(0xBF58476D1CE4E5B9)
    x = (x ^ (x >> np.uint64(27))) * np.uint64(0x94D049BB133111EB)
    x = x ^ (x >> np.uint64(31))
    return (x >> np.uint64(11)).astype(np.float64) / 2.0**52 - 1.0


def creature(frequency: int, jitter: float = 0.4) -> tuple[np.ndarray, np.ndarray]:
    """A closed genus-0 "creature" mesh with ``10 f^2 + 2`` vertices.

    ``jitter`` moves every vertex by up to that fraction of its mean incident
    edge length along each axis (deterministic hash noise): a regular
    subdivision has unusually few local maxima of the graph distance, a
    jittered one gives diagrams about as large as scanned meshes' (tens of
    points). Returns float64 ``(n, 3)`` vertices and int64 ``(m, 3)`` faces.
    """
    u, faces = geodesic_sphere(frequency)
    v = u * _radius(u)[:, None]
    if jitter:
        e = np.concatenate([faces[:, [0, 1]], faces[:, [1, 2]], faces[:, [2, 0]]], axis=0)
        length = np.linalg.norm(v[e[:, 0]] - v[e[:, 1]], axis=1)
        n = v.shape[0]
        # every edge appears once in each direction in a closed oriented mesh
        mean_len = np.bincount(e[:, 0], weights=length, minlength=n) / np.bincount(e[:, 0], minlength=n)
        noise = np.stack([_hash_uniform(n, k) for k in range(3)], axis=1)
        v = v + jitter * mean_len[:, None] * noise
    return v, faces


def creature_of_size(size: str | int) -> tuple[np.ndarray, np.ndarray]:
    """The creature for a named size (``"2k"``, ``"5k"``, ``"20k"``, ``"100k"``) or
    the frequency whose vertex count ``10 f^2 + 2`` is closest to an integer."""
    if isinstance(size, str):
        if size not in SIZES:
            raise ValueError(f"size must be one of {sorted(SIZES)} or an int, got {size!r}")
        return creature(SIZES[size])
    n = int(size)
    if n < 12:
        raise ValueError(f"size must be >= 12 vertices, got {size}")
    f = max(1, int(round(((n - 2) / 10.0) ** 0.5)))
    return creature(f)


def shuffled(vertices: np.ndarray, faces: np.ndarray, seed: int = 0):
    """The same mesh with vertices and faces in a random (seeded) order.

    Returns ``(vertices, faces, perm)`` where new vertex ``i`` is old vertex
    ``perm[i]``.
    """
    rng = np.random.default_rng(seed)
    perm = rng.permutation(vertices.shape[0])
    inv = np.empty_like(perm)
    inv[perm] = np.arange(perm.size)
    new_faces = inv[faces][rng.permutation(faces.shape[0])]
    return vertices[perm], new_faces, perm


# -- Labeled PSB ------------------------------------------------------------------------
def psb_root() -> Path | None:
    """The Labeled PSB folder (``$GTDA_PSB`` or ``../shared/data/labeled_psb``), or None."""
    candidates = []
    if os.environ.get("GTDA_PSB"):
        candidates.append(Path(os.environ["GTDA_PSB"]))
    here = Path(__file__).resolve().parent
    candidates += [here.parent.parent / "shared" / "data" / "labeled_psb",
                   Path("/work/shared/data/labeled_psb")]
    for c in candidates:
        if c.is_dir():
            return c
    return None


def _off_vertex_count(path: Path) -> int:
    opener = gzip.open if path.name.endswith(".gz") else open
    with opener(path, "rt") as fh:
        tokens: list[str] = []
        for line in fh:
            line = line.split("#", 1)[0].split()
            tokens += line
            if len(tokens) >= 2 and tokens[0].upper().startswith("OFF"):
                rest = tokens[1:] if tokens[0].upper() == "OFF" else [tokens[0][3:]] + tokens[1:]
                rest = [t for t in rest if t]
                if rest:
                    return int(rest[0])
    raise ValueError(f"no OFF header in {path}")


def psb_meshes(root: Path | None = None) -> dict[str, Path]:
    """Paths of the PSB benchmark meshes: ``{"psb-human-1": ..., "psb-largest-<id>": ...}``.

    Empty when the data set is absent. The "largest" mesh is the one with the
    most vertices over every category present.
    """
    root = psb_root() if root is None else Path(root)
    if root is None or not root.is_dir():
        return {}
    files = sorted(root.glob("*/*.off.gz")) + sorted(root.glob("*/*.off"))
    if not files:
        return {}
    out: dict[str, Path] = {}
    humans = sorted(root.glob("Human/1.off*"))
    if humans:
        out["psb-human-1"] = humans[0]
    counts = {p: _off_vertex_count(p) for p in files}
    largest = max(files, key=lambda p: (counts[p], str(p)))
    stem = largest.name.split(".")[0]
    key = f"psb-{largest.parent.name.lower()}-{stem}"
    if largest not in out.values():
        out[key] = largest
    return out


def load(name: str):
    """(vertices, faces) for a procedural size name or a PSB key from :func:`psb_meshes`."""
    if name in SIZES:
        return creature_of_size(name)
    paths = psb_meshes()
    if name in paths:
        from geodesic_tda.mesh import load_mesh

        m = load_mesh(paths[name])
        return np.array(m.vertices), np.array(m.faces)
    raise ValueError(f"unknown benchmark mesh {name!r}; known: {sorted(SIZES) + sorted(paths)}")
