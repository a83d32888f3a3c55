"""Local extrinsic shape of a mesh around each vertex.

The topological signatures read the intrinsic (geodesic) structure of a shape:
where its extremities are and how they merge. Two things they cannot see are
how thick the solid is at a point (a wing and the fuselage it joins have the
same geodesic structure at the root, not the same thickness) and how the
surface bends around it. :func:`local_shape_features` measures both, from a
cloud of points sampled uniformly on the surface (a fixed seed, so the
features are a deterministic function of the mesh):

- thickness: the distance from the vertex, along its inward normal, to the
  opposite side of the solid (the samples in a cone around the inward normal
  whose own normals face away from the vertex; the nearest one, and the
  median of the five nearest: on a round section of diameter t the nearest
  is at ``t cos(cone_angle)``), a shape-diameter estimate in the spirit of
  Shapira, Shamir, Cohen-Or, "Consistent mesh partitioning and skeletonisation
  using the shape diameter function" (2008);
- local PCA at growing radii: the eigenvalues of the covariance of the
  samples within each ball (as fractions of their sum: line-like, sheet-like
  or blob-like), the spread relative to the radius, the offset of the ball's
  centroid along the normal (convex or concave around the vertex) and the
  fraction of the surface inside the ball.

Lengths are divided by the mesh's geodesic diameter (``scale``), so the
features do not change under rotation, translation or uniform scaling. The
surface must be consistently oriented (the sign of the enclosed volume picks
outward normals); on an open or inconsistently oriented mesh the thickness
can miss the opposite side, where it reads as 2 diameters.
"""

from __future__ import annotations

import numbers
from typing import Any

import numpy as np

from .. import _core
from .._validation import as_basepoints, as_n_threads, as_positive_int, describe
from ..mesh import as_mesh
from .scale import diameter_or

__all__ = ["frame_features", "local_shape_features", "local_shape_names", "mesh_frame_features",
           "surface_samples", "vertex_normals"]

DEFAULT_RADII = (0.02, 0.05, 0.1, 0.2)
NO_HIT = 2.0  # thickness, in diameters, of a vertex whose inward cone meets no sample


def _orientation(m) -> float:
    """+1 if the faces wind outwards (positive enclosed volume), -1 if inwards."""
    a, b, c = (m.vertices[m.faces[:, i]] for i in range(3))
    volume = np.einsum("ij,ij->", a, np.cross(b, c)) / 6.0
    return -1.0 if volume < 0 else 1.0


def vertex_normals(mesh: Any) -> np.ndarray:
    """Unit outward normals at the vertices, ``(n, 3)``: the area-weighted mean of the
    incident faces' normals, oriented by the sign of the enclosed volume (a vertex
    with no face of positive area gets 0)."""
    m = as_mesh(mesh)
    a, b, c = (m.vertices[m.faces[:, i]] for i in range(3))
    fn = np.cross(b - a, c - a) * _orientation(m)  # twice the area times the unit normal
    N = np.zeros_like(m.vertices)
    for i in range(3):
        np.add.at(N, m.faces[:, i], fn)
    norm = np.linalg.norm(N, axis=1, keepdims=True)
    return np.divide(N, norm, out=np.zeros_like(N), where=norm > 0)


def surface_samples(mesh: Any, n_samples: int = 6000, seed: int = 0) -> tuple[np.ndarray, np.ndarray]:
    """``n_samples`` points uniform on the surface (faces drawn by area, uniform
    barycentric coordinates) and their faces' unit outward normals, both ``(n_samples, 3)``."""
    m = as_mesh(mesh)
    n_samples = as_positive_int(n_samples, "n_samples")
    if isinstance(seed, bool) or not isinstance(seed, numbers.Integral) or seed < 0:
        raise ValueError(f"seed must be an int >= 0, got {seed!r}")
    a, b, c = (m.vertices[m.faces[:, i]] for i in range(3))
    cross = np.cross(b - a, c - a)
    area = np.linalg.norm(cross, axis=1)
    # positions from each face's corners in index order, so that the samples do not
    # depend on the winding (the normals do, through the orientation)
    a, b, c = (m.vertices[np.sort(m.faces, axis=1)[:, i]] for i in range(3))
    total = area.sum()
    if not np.isfinite(total) or total <= 0:
        raise ValueError(f"mesh has no surface area to sample (total face area {total})")
    rng = np.random.default_rng(seed)
    face = rng.choice(area.size, size=n_samples, p=area / total)
    u, v = rng.random(n_samples), rng.random(n_samples)
    flip = u + v > 1
    u[flip], v[flip] = 1 - u[flip], 1 - v[flip]
    points = a[face] + u[:, None] * (b - a)[face] + v[:, None] * (c - a)[face]
    normals = cross[face] / area[face, None] * _orientation(m)
    return np.ascontiguousarray(points), np.ascontiguousarray(normals)


def frame_features(mesh: Any, vertices: Any = None, *, n_samples: int = 20000,
                   scale: float | None = None, seed: int = 0) -> np.ndarray:
    """Coordinates of ``vertices`` in the shape's own principal frame.

    The frame: the centroid and the principal axes (decreasing variance) of
    ``n_samples`` points uniform on the surface, each axis pointing towards
    the heavier tail of the samples (positive third moment along it). A
    rotated, moved, uniformly scaled or mirrored copy of a mesh gives its
    vertices the same coordinates, so the mirror images of a left and a right
    hand agree. It is global and depends on the pose: for a category whose
    meshes share a posture (hands, airplanes) it says where a vertex sits in
    the whole shape; on a symmetric axis (third moment near 0) its sign is
    arbitrary.

    Returns
    -------
    ndarray, shape (len(vertices), 4)
        The three coordinates over ``scale`` (default the geodesic diameter)
        and the distance to the centroid over ``scale``.
    """
    m = as_mesh(mesh)
    idx = as_basepoints(vertices, m.n_vertices, "vertices")
    scale = diameter_or(m, scale)
    P, _ = surface_samples(m, n_samples, seed)
    centre = P.mean(axis=0)
    _, axes = np.linalg.eigh(np.cov((P - centre).T))
    axes = axes[:, ::-1]
    skew = (((P - centre) @ axes) ** 3).mean(axis=0)
    axes = axes * np.where(skew < 0, -1.0, 1.0)
    X = (m.vertices[idx] - centre) @ axes / scale
    return np.column_stack([X, np.linalg.norm(X, axis=1)])


def mesh_frame_features(mesh: Any, vertices: Any = None, *, n_samples: int = 20000,
                        scale: float | None = None, seed: int = 0) -> np.ndarray:
    """Positions and outward normals of ``vertices`` in the mesh's own axes.

    The position is taken from the centroid of ``n_samples`` points uniform on
    the surface (as in :func:`frame_features`) and divided by ``scale``. The
    normal is :func:`vertex_normals`. A moved or uniformly scaled copy of a
    mesh gives the same columns, but a rotated copy does not. So these columns
    carry what the principal frame cannot: which way is up, or front, where a
    set of meshes shares that convention (upright scans, the meshes of one
    benchmark). A vase that is as wide as it is tall has no principal axis
    along its height, yet its opening still points up. On meshes of mixed
    orientations the columns say nothing consistent about the parts.

    Returns
    -------
    ndarray, shape (len(vertices), 6)
        The three coordinates over ``scale`` (default the geodesic diameter),
        then the three components of the unit outward normal.
    """
    m = as_mesh(mesh)
    idx = as_basepoints(vertices, m.n_vertices, "vertices")
    scale = diameter_or(m, scale)
    P, _ = surface_samples(m, n_samples, seed)
    X = (m.vertices[idx] - P.mean(axis=0)) / scale
    return np.column_stack([X, vertex_normals(m)[idx]])


def local_shape_names(radii: Any = DEFAULT_RADII) -> list[str]:
    """The column names of :func:`local_shape_features` for these ``radii``."""
    names = ["log_thickness_min", "log_thickness_median"]
    for r in radii:
        names += [f"{k}@{r:g}" for k in ("pca_mid", "pca_low", "spread", "normal_offset", "log_area")]
    return names


def _as_radii(radii: Any) -> np.ndarray:
    try:
        r = np.asarray(radii, dtype=np.float64)
    except (TypeError, ValueError):
        raise TypeError(f"radii must be increasing positive numbers, got {describe(radii)}") from None
    if r.ndim != 1 or r.size == 0 or not np.all(np.isfinite(r)) or np.any(r <= 0) or np.any(np.diff(r) <= 0):
        raise ValueError(f"radii must be a non-empty 1-D sequence of increasing numbers > 0, got {radii!r}")
    return r


def local_shape_features(mesh: Any, vertices: Any = None, *, radii: Any = DEFAULT_RADII,
                         n_samples: int = 6000, cone_angle: float = 30.0, scale: float | None = None,
                         seed: int = 0, n_threads: int | None = None) -> np.ndarray:
    """Thickness and local PCA shape at ``vertices`` of ``mesh`` (see the module notes).

    Parameters
    ----------
    mesh : Mesh, LabeledMesh, MeshGraph, trimesh.Trimesh or (vertices, faces)
    vertices : array_like of int, optional
        The vertices to describe; default every vertex.
    radii : sequence of float, default (0.02, 0.05, 0.1, 0.2)
        Ball radii, in units of ``scale``, increasing.
    n_samples : int, default 6000
        Surface samples. The cost is ``len(vertices) * n_samples`` (C++,
        threads over vertices).
    cone_angle : float, default 30
        Half-angle in degrees, in ``(0, 90)``, of the inward cone that finds
        the opposite side.
    scale : float, optional
        The unit of length; default the mesh's geodesic diameter
        (:func:`~geodesic_tda.geometry.mesh_scale`).
    seed : int, default 0
        Seeds the surface samples.
    n_threads : int, optional

    Returns
    -------
    ndarray, shape (len(vertices), 2 + 5 * len(radii))
        Columns :func:`local_shape_names`: the logs of the thickness (nearest
        and median of the 5 nearest in the cone, in units of ``scale``; 2
        when the cone meets nothing), then for each radius the middle and
        smallest eigenvalue of the ball's covariance over their sum, the
        square root of that sum over the radius, the centroid's offset along
        the outward normal over the radius (negative: the surface bends away,
        a convex point) and the log of the fraction of the samples in the ball.

    Examples
    --------
    >>> import numpy as np
    >>> from geodesic_tda.datasets import make_humanoid
    >>> from geodesic_tda.geometry import local_shape_features
    >>> body = make_humanoid(n_vertices=2000, seed=0)
    >>> X = local_shape_features(body)
    >>> X.shape == (body.n_vertices, 22)
    True
    >>> bool(np.isfinite(X).all())
    True
    """
    m = as_mesh(mesh)
    idx = as_basepoints(vertices, m.n_vertices, "vertices")
    r = _as_radii(radii)
    if isinstance(cone_angle, bool) or not isinstance(cone_angle, numbers.Real) or not 0 < cone_angle < 90:
        raise ValueError(f"cone_angle must be a number of degrees in (0, 90), got {cone_angle!r}")
    threads = as_n_threads(n_threads, "n_threads")
    scale = diameter_or(m, scale)
    points, point_normals = surface_samples(m, n_samples, seed)
    normals = vertex_normals(m)[idx]
    R = r * scale
    moments, thick = _core.local_shape(
        np.ascontiguousarray(m.vertices[idx]), np.ascontiguousarray(normals), points, point_normals, R,
        float(np.cos(np.radians(cone_angle))), 0.3, 1e-3 * scale, 5, threads,
    )
    thick = np.where(np.isnan(thick), NO_HIT * scale, thick) / scale
    cols = [np.log(thick[:, 0]), np.log(thick[:, 1])]
    count = moments[:, :, 0]
    safe = np.maximum(count, 1.0)
    mean = moments[:, :, 1:4] / safe[:, :, None]
    second = moments[:, :, [4, 5, 6, 5, 7, 8, 6, 8, 9]].reshape(*count.shape, 3, 3) / safe[:, :, None, None]
    cov = second - mean[:, :, :, None] * mean[:, :, None, :]
    ev = np.linalg.eigvalsh(cov)[..., ::-1].clip(min=0)  # decreasing
    total = ev.sum(axis=2)
    frac = np.divide(ev, total[:, :, None], out=np.zeros_like(ev), where=total[:, :, None] > 0)
    offset = np.einsum("nkj,nj->nk", mean, normals)
    for k in range(r.size):
        cols += [frac[:, k, 1], frac[:, k, 2], np.sqrt(total[:, k]) / R[k], offset[:, k] / R[k],
                 np.log(count[:, k] / n_samples + 1e-6)]
    return np.column_stack(cols)
