"""Signed-distance modelling and marching tetrahedra: closed surfaces from rounded cones.

A shape is the smooth union (:func:`smooth_min`) of :class:`Piece` s, rounded cones
(:func:`round_cone`, the exact distance to the convex hull of two balls), each possibly
flattened along one axis. :func:`polygonise` samples the union on a grid
(:func:`field_grid`), triangulates its zero set by marching tetrahedra on the Kuhn split
of the cubes (:func:`marching_tets`, whose spacing is tuned by :func:`vertex_count`),
evens out the triangles (:func:`relax`) and checks the result is one closed genus-0
surface (:func:`topology_ok`). :mod:`.humanoid` builds its figures with it.

Examples
--------
>>> import numpy as np
>>> from geodesic_tda.datasets.sdf import Piece, field
>>> capsule = Piece([0, 0, 0], [0, 0, 1], 0.5, 0.5, part="body")
>>> capsule.sdf(np.array([[2.0, 0.0, 0.5], [0.0, 0.0, 2.0]]))
array([1.5, 0.5])
>>> pair = [capsule, Piece([3, 0, 0], [3, 0, 1], 0.5, 0.5, part="other")]
>>> field(pair, np.array([[1.0, 0.0, 0.5], [1.5, 0.0, 0.5]]), k=0.02)  # midway, the blend dips
array([0.5  , 0.995])
"""

from __future__ import annotations

import math

import numpy as np

__all__ = [
    "Piece",
    "smooth_min",
    "round_cone",
    "field",
    "field_grid",
    "marching_tets",
    "vertex_count",
    "relax",
    "topology_ok",
    "polygonise",
]


def smooth_min(a: np.ndarray, b: np.ndarray, k: float) -> np.ndarray:
    """Polynomial smooth minimum (blends surfaces within distance ``k``)."""
    h = np.clip(0.5 + 0.5 * (b - a) / k, 0.0, 1.0)
    return b + (a - b) * h - k * h * (1.0 - h)


class Piece:
    """A rounded cone from ``a`` (radius ``ra``) to ``b`` (radius ``rb``), optionally
    flattened by ``flat`` along the unit direction ``axis``; ``part`` is its label."""

    __slots__ = ("a", "b", "ra", "rb", "axis", "flat", "part")

    def __init__(self, a, b, ra, rb, part, axis=None, flat=1.0):
        self.a, self.b = np.asarray(a, float), np.asarray(b, float)
        self.ra, self.rb, self.part = float(ra), float(rb), part
        self.axis = None if axis is None else np.asarray(axis, float) / np.linalg.norm(axis)
        self.flat = float(flat)

    def inflated(self, r_min: float) -> Piece:
        """The same piece with every radius (after flattening) at least ``r_min``."""
        ra, rb = max(self.ra, r_min), max(self.rb, r_min)
        flat = min(1.0, max(self.flat, r_min / min(ra, rb)))
        return Piece(self.a, self.b, ra, rb, self.part, self.axis, flat)

    def bounds(self):
        r = max(self.ra, self.rb)
        lo = np.minimum(self.a, self.b) - r
        hi = np.maximum(self.a, self.b) + r
        return lo, hi

    def sdf(self, p: np.ndarray) -> np.ndarray:
        """Distance-like field of the piece at points ``p`` (..., 3)."""
        q = p - self.a
        if self.axis is not None and self.flat != 1.0:
            along = q @ self.axis
            q = q + ((1.0 / self.flat) - 1.0) * along[..., None] * self.axis
        d = round_cone(q, self.b - self.a, self.ra, self.rb)
        return d * self.flat if self.flat < 1.0 else d


def round_cone(q: np.ndarray, ba: np.ndarray, r1: float, r2: float) -> np.ndarray:
    """Exact distance to the convex hull of two balls (centres 0 and ``ba``)."""
    l2 = float(ba @ ba)
    rr = r1 - r2
    a2 = l2 - rr * rr
    il2 = 1.0 / l2
    y = q @ ba
    z = y - l2
    x2 = np.maximum(l2 * (l2 * np.einsum("...i,...i->...", q, q) - y * y), 0.0)  # |q l2 - y ba|^2
    y2 = y * y * l2
    z2 = z * z * l2
    k = math.copysign(1.0, rr) * rr * rr * x2
    side = np.sqrt(np.maximum(x2 * a2 * il2, 0.0))
    d = (side + y * rr) * il2 - r1
    cap_b = np.sign(z) * a2 * z2 > k
    cap_a = np.sign(y) * a2 * y2 < k
    d = np.where(cap_a, np.sqrt(x2 + y2) * il2 - r1, d)
    d = np.where(cap_b, np.sqrt(x2 + z2) * il2 - r2, d)
    return d


def field(pieces: list[Piece], p: np.ndarray, k: float) -> np.ndarray:
    """The smooth union of ``pieces`` (:func:`smooth_min` of their fields, blending
    distance ``k``) at points ``p`` (..., 3): negative inside."""
    out = None
    for piece in pieces:
        d = piece.sdf(p)
        out = d if out is None else smooth_min(out, d, k)
    return out


def field_grid(pieces: list[Piece], origin: np.ndarray, h: float, shape: tuple[int, int, int],
               k: float) -> np.ndarray:
    """Sample the smooth union on a grid, each piece only near its bounding box."""
    margin = k + 3.0 * h
    F = np.full(shape, margin, dtype=np.float64)
    axes = [origin[i] + h * np.arange(shape[i]) for i in range(3)]
    for piece in pieces:
        lo, hi = piece.bounds()
        sl = []
        for i in range(3):
            a = max(int(math.floor((lo[i] - margin - origin[i]) / h)), 0)
            b = min(int(math.ceil((hi[i] + margin - origin[i]) / h)) + 1, shape[i])
            sl.append(slice(a, b))
        X, Y, Z = np.meshgrid(axes[0][sl[0]], axes[1][sl[1]], axes[2][sl[2]], indexing="ij")
        d = piece.sdf(np.stack([X, Y, Z], axis=-1))
        F[tuple(sl)] = smooth_min(F[tuple(sl)], d, k)
    return F


# --------------------------------------------------------------------------- marching tetrahedra

# Kuhn (Freudenthal) split of the unit cube into 6 tetrahedra, one per axis
# permutation: 0 -> e_p0 -> e_p0 + e_p1 -> (1, 1, 1). The split is the same in
# every cube, so the piecewise-linear field is continuous and its zero set is a
# closed 2-manifold when no grid value is exactly 0.
_PERMS = ((0, 1, 2), (0, 2, 1), (1, 0, 2), (1, 2, 0), (2, 0, 1), (2, 1, 0))
_PERM_SIGN = (1, -1, -1, 1, 1, -1)


def _tet_corners() -> np.ndarray:
    """(6, 4, 3) integer corner offsets of the Kuhn tetrahedra."""
    out = np.zeros((6, 4, 3), dtype=np.int64)
    for t, p in enumerate(_PERMS):
        out[t, 1, p[0]] = 1
        out[t, 2, p[0]] = out[t, 2, p[1]] = 1
        out[t, 3] = 1
    return out


def _case_table() -> list[list[tuple[tuple[int, int], ...]]]:
    """For each of the 16 inside/outside patterns of a positively oriented tet,
    its triangles as triples of crossing edges (i, j), oriented so that the
    normal points to the outside (positive) corners."""
    ref = np.array([[0, 0, 0], [1, 0, 0], [1, 1, 0], [1, 1, 1]], dtype=float)
    table = []
    for case in range(16):
        neg = [i for i in range(4) if case >> i & 1]
        pos = [i for i in range(4) if not case >> i & 1]
        if not neg or not pos:
            table.append([])
            continue
        if len(neg) == 1 or len(pos) == 1:
            apex = neg[0] if len(neg) == 1 else pos[0]
            others = [i for i in range(4) if i != apex]
            tris = [tuple((min(apex, o), max(apex, o)) for o in others)]
        else:
            a, b = neg
            c, d = pos
            ring = [(a, c), (a, d), (b, d), (b, c)]
            ring = [tuple(sorted(e)) for e in ring]
            tris = [(ring[0], ring[1], ring[2]), (ring[0], ring[2], ring[3])]
        fixed = []
        out_pt = ref[pos].mean(axis=0)
        for tri in tris:
            pts = [0.5 * (ref[i] + ref[j]) for i, j in tri]
            n = np.cross(pts[1] - pts[0], pts[2] - pts[0])
            if n @ (out_pt - pts[0]) < 0:
                tri = (tri[0], tri[2], tri[1])
            fixed.append(tri)
        table.append(fixed)
    return table


_TETS = _tet_corners()
_CASES = _case_table()


def marching_tets(F: np.ndarray, origin: np.ndarray, h: float) -> tuple[np.ndarray, np.ndarray]:
    """Triangulate the zero set of grid values ``F`` (negative inside)."""
    nx, ny, nz = F.shape
    strides = np.array([ny * nz, nz, 1], dtype=np.int64)
    neg = F < 0
    # cubes with a sign change among their 8 corners
    c = neg[:-1, :-1, :-1].astype(np.int8)
    s = np.zeros_like(c)
    for dx in (0, 1):
        for dy in (0, 1):
            for dz in (0, 1):
                s += neg[dx:nx - 1 + dx, dy:ny - 1 + dy, dz:nz - 1 + dz]
    active = np.argwhere((s > 0) & (s < 8))  # (q, 3) cube origins
    flatF = F.ravel()
    all_tris = []
    for t in range(6):
        corner_idx = (active[:, None, :] + _TETS[t][None, :, :]) @ strides  # (q, 4) grid indices
        vals = flatF[corner_idx]
        case = ((vals < 0) * np.array([1, 2, 4, 8])).sum(axis=1)
        for cs in range(1, 15):
            sel = np.flatnonzero(case == cs)
            if not sel.size:
                continue
            ci = corner_idx[sel]
            for tri in _CASES[cs]:
                if _PERM_SIGN[t] < 0:
                    tri = (tri[0], tri[2], tri[1])
                keys = []
                for i, j in tri:  # edge key: lower corner * 8 + direction code
                    lo, hi = ci[:, i], ci[:, j]  # corners are ordered: hi - lo is a 0/1 offset
                    diff = hi - lo
                    code = (diff // strides[0]) * 4 + ((diff % strides[0]) // strides[1]) * 2 + (diff % strides[1])
                    keys.append(lo * 8 + code)
                all_tris.append(np.stack(keys, axis=1))
    tri_keys = np.concatenate(all_tris, axis=0)
    uniq, inv = np.unique(tri_keys, return_inverse=True)
    faces = inv.reshape(-1, 3).astype(np.int64)
    lo = uniq // 8
    code = uniq % 8
    off = np.stack([(code >> 2) & 1, (code >> 1) & 1, code & 1], axis=1)
    hi = lo + off @ strides
    fa, fb = flatF[lo], flatF[hi]
    tpar = fa / (fa - fb)
    ijk = np.stack(np.unravel_index(lo, F.shape), axis=1).astype(np.float64)
    verts = origin + h * (ijk + tpar[:, None] * off)
    return verts, faces


def vertex_count(F: np.ndarray) -> int:
    """Number of Kuhn-lattice edges with a sign change (= vertices of the mesh)."""
    neg = F < 0
    nx, ny, nz = F.shape
    total = 0
    for code in range(1, 8):
        dx, dy, dz = (code >> 2) & 1, (code >> 1) & 1, code & 1
        a = neg[: nx - dx, : ny - dy, : nz - dz]
        b = neg[dx:, dy:, dz:]
        total += int(np.count_nonzero(a != b))
    return total


def _near(pieces: list[Piece], p: np.ndarray, margin: float) -> list[np.ndarray]:
    """For each piece, the indices of the points within ``margin`` of its bounding box."""
    out = []
    for piece in pieces:
        lo, hi = piece.bounds()
        out.append(np.flatnonzero(np.all((p >= lo - margin) & (p <= hi + margin), axis=1)))
    return out


def _field_near(pieces, near, p, k, margin):
    """:func:`field` evaluated only where each piece can matter (elsewhere it is > margin)."""
    out = np.full(p.shape[0], margin)
    for piece, idx in zip(pieces, near):
        if idx.size:
            out[idx] = smooth_min(out[idx], piece.sdf(p[idx]), k)
    return out


def relax(verts, faces, pieces, k, h, iterations=4):
    """Even out the marching-tets triangles: tangential Laplacian steps, each
    followed by a Newton projection back onto the implicit surface."""
    from scipy import sparse

    n = verts.shape[0]
    e = np.concatenate([faces[:, [0, 1]], faces[:, [1, 2]], faces[:, [2, 0]]])
    A = sparse.coo_matrix((np.ones(len(e)), (e[:, 0], e[:, 1])), shape=(n, n)).tocsr()
    A = ((A + A.T) > 0).astype(np.float64)
    A = sparse.diags(1.0 / np.asarray(A.sum(axis=1)).ravel()) @ A  # neighbour average
    margin = k + 3.0 * h  # vertices move less than h in all
    near = _near(pieces, verts, margin)
    eps = 1e-4 * h
    basis = np.eye(3) * eps
    v = verts.copy()
    g = g2 = None
    for _ in range(iterations + 1):
        if g is not None:
            disp = A @ v - v
            disp -= (np.einsum("ij,ij->i", disp, g) / g2)[:, None] * g  # tangential part only
            v = v + 0.5 * disp
        f0 = _field_near(pieces, near, v, k, margin)
        g = np.stack([(_field_near(pieces, near, v + o, k, margin) - f0) / eps for o in basis], axis=1)
        g2 = np.maximum(np.einsum("ij,ij->i", g, g), 1e-12)
        step = (f0 / g2)[:, None] * g  # Newton step towards the zero set
        length = np.linalg.norm(step, axis=1)
        step *= np.minimum(1.0, 0.3 * h / np.maximum(length, 1e-300))[:, None]
        v = v - step
    return v


def topology_ok(verts, faces) -> bool:
    """Closed, manifold, one component, genus 0 (Euler characteristic 2)."""
    from scipy import sparse
    from scipy.sparse.csgraph import connected_components

    n = verts.shape[0]
    e = np.sort(np.concatenate([faces[:, [0, 1]], faces[:, [1, 2]], faces[:, [2, 0]]]), axis=1)
    keys, counts = np.unique(e[:, 0] * n + e[:, 1], return_counts=True)
    if not np.all(counts == 2):  # every edge in exactly two faces
        return False
    edges = np.stack([keys // n, keys % n], axis=1)
    g = sparse.coo_matrix((np.ones(len(edges)), (edges[:, 0], edges[:, 1])), shape=(n, n))
    n_comp, _ = connected_components(g, directed=False)
    if n_comp != 1:
        return False
    used = np.zeros(n, bool)
    used[faces.ravel()] = True
    return bool(used.all() and n - len(edges) + len(faces) == 2)


def polygonise(pieces: list[Piece], n_vertices: int, r_min: float):
    """Mesh the smooth union of ``pieces`` with about ``n_vertices`` vertices.

    Returns ``(vertices, faces, pieces_used)`` or None when a check fails.
    Pieces thinner than the grid allows are thickened to ``r_min * h``. The blending
    distance (0.02) and the first guess of the grid spacing are sized for a figure
    about 1.75 tall (:func:`~geodesic_tda.datasets.make_humanoid`).
    """
    k = 0.02  # blending distance of the smooth union
    # the vertex count is ~ 4.5 area / h^2 (Kuhn lattice edges crossing a surface):
    # guess h from a typical area, then correct it from the measured count
    h = math.sqrt(4.5 * 2.0 / n_vertices)
    for _ in range(5):
        used = [p.inflated(r_min * h) for p in pieces]
        lo = np.min([p.bounds()[0] for p in used], axis=0)
        hi = np.max([p.bounds()[1] for p in used], axis=0)
        origin = lo - 2 * h - k
        shape = tuple(int(x) for x in np.ceil((hi - lo + 4 * h + 2 * k) / h) + 1)
        F = field_grid(used, origin, h, shape, k)
        F[np.abs(F) < 1e-6 * h] = 1e-6 * h  # no exact zeros: the zero set stays a manifold
        count = vertex_count(F)
        if abs(count - n_vertices) <= 0.05 * n_vertices:
            break
        h_used = h
        h = h * math.sqrt(count / n_vertices)
    else:
        h = h_used
    verts, faces = marching_tets(F, origin, h)
    verts = relax(verts, faces, used, k, h)
    if not topology_ok(verts, faces):
        return None
    p = verts[faces]
    area = 0.5 * np.linalg.norm(np.cross(p[:, 1] - p[:, 0], p[:, 2] - p[:, 0]), axis=1)
    if area.min() <= 1e-6 * h * h:
        return None
    return verts, faces, used
