"""Local extrinsic shape features: the C++ kernel against a brute-force numpy definition,
invariances, known shapes, and errors."""

import numpy as np
import pytest
import trimesh
from hypothesis import given, settings
from hypothesis import strategies as st

import geodesic_tda as gt
from geodesic_tda import _core
from geodesic_tda.geometry import (
    local_shape_features,
    local_shape_names,
    surface_samples,
    vertex_normals,
)
from geodesic_tda.segmentation import VertexSegmenter, mesh_scale


def brute_force(q, n, p, pn, radii, cos_cone, facing, min_dist, n_nearest):
    """The kernel's definition, one query at a time."""
    moments = np.zeros((len(q), len(radii), 10))
    thick = np.full((len(q), 2), np.nan)
    for i in range(len(q)):
        d = p - q[i]
        r = np.linalg.norm(d, axis=1)
        for k, rad in enumerate(radii):
            dk = d[r <= rad]
            outer = np.einsum("ji,jk->ik", dk, dk)
            moments[i, k] = [len(dk), *dk.sum(0), outer[0, 0], outer[0, 1], outer[0, 2], outer[1, 1],
                             outer[1, 2], outer[2, 2]]
        u = -n[i]
        along = d @ u
        ok = (r > min_dist) & (along > 0) & (along >= cos_cone * r) & (pn @ u > facing)
        near = np.sort(r[ok])[:n_nearest]
        if near.size:
            thick[i] = near[0], np.median(near)
    return moments, thick


def unit(x):
    return x / np.linalg.norm(x, axis=1, keepdims=True)


@settings(max_examples=40, deadline=None)
@given(seed=st.integers(0, 2**31 - 1), n=st.integers(1, 30), m=st.integers(0, 300),
       n_radii=st.integers(1, 4), cone=st.floats(5, 85), n_nearest=st.integers(1, 7),
       threads=st.integers(1, 3))
def test_kernel_matches_brute_force(seed, n, m, n_radii, cone, n_nearest, threads):
    rng = np.random.default_rng(seed)
    q, p = rng.normal(size=(n, 3)), rng.normal(size=(m, 3))
    nq, npn = unit(rng.normal(size=(n, 3))), unit(rng.normal(size=(m, 3)))
    radii = np.sort(rng.uniform(0.1, 3.0, n_radii))
    radii = radii[np.concatenate([[True], np.diff(radii) > 0])]
    c = np.cos(np.radians(cone))
    mom, th = _core.local_shape(q, nq, p, npn, radii, c, 0.2, 0.05, n_nearest, threads)
    emom, eth = brute_force(q, nq, p, npn, radii, c, 0.2, 0.05, n_nearest)
    np.testing.assert_allclose(mom, emom, rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(th, eth, rtol=1e-15, equal_nan=True)
    one, _ = _core.local_shape(q, nq, p, npn, radii, c, 0.2, 0.05, n_nearest, 1)
    np.testing.assert_array_equal(mom, one)  # the thread count changes nothing


@pytest.fixture(scope="module")
def body():
    return gt.datasets.make_humanoid(n_vertices=1500, seed=3)


def test_features_are_invariant_to_rigid_motion_and_scale(body):
    X = local_shape_features(body)
    assert X.shape == (body.n_vertices, len(local_shape_names()))
    assert np.isfinite(X).all()
    rot = trimesh.transformations.random_rotation_matrix(np.random.default_rng(0).random(3))[:3, :3]
    moved = gt.Mesh(2.5 * body.vertices @ rot.T + [3.0, -1.0, 7.0], body.faces)
    np.testing.assert_allclose(local_shape_features(moved), X, atol=1e-8)
    # the faces wound inwards: the orientation comes from the enclosed volume
    flipped = gt.Mesh(body.vertices, body.faces[:, ::-1])
    np.testing.assert_allclose(local_shape_features(flipped), X, atol=1e-10)


def test_subset_rows_threads_and_seed(body):
    X = local_shape_features(body, n_threads=1)
    idx = [5, 0, 999, 5]
    np.testing.assert_array_equal(local_shape_features(body, idx, n_threads=2), X[idx])
    assert not np.array_equal(local_shape_features(body, idx, seed=1), X[idx])


def test_sphere_and_cylinder():
    # a unit sphere: the nearest sample of the 30-degree inward cone is at its edge, the chord
    # 2 cos 30; the ball centroids lie inside (convex)
    sphere = trimesh.creation.icosphere(subdivisions=4)
    X = local_shape_features((sphere.vertices, sphere.faces), radii=(0.1, 0.3), scale=1.0,
                             n_samples=20000)
    names = local_shape_names((0.1, 0.3))
    col = {k: X[:, i] for i, k in enumerate(names)}
    np.testing.assert_allclose(np.exp(col["log_thickness_min"]), 2 * np.cos(np.pi / 6), rtol=0.01)
    # a cap of height h = r^2 / 2 cut by the ball of radius r: its centroid sits h / 2 inside
    # (the faces lie slightly inside the sphere and the samples are random: on average)
    assert col["normal_offset@0.3"].mean() == pytest.approx(-0.3 / 4, rel=0.08)
    np.testing.assert_allclose(col["normal_offset@0.3"], -0.3 / 4, rtol=0.25)
    # the cap's area fraction: 2 pi h / (4 pi)
    # (about 450 of the samples: binomial noise of 5%)
    assert np.exp(col["log_area@0.3"]).mean() == pytest.approx(0.3**2 / 4, rel=0.02)
    np.testing.assert_allclose(np.exp(col["log_area@0.3"]), 0.3**2 / 4, rtol=0.25)
    # a thin long cylinder of radius 0.1: thickness 0.2 (the cone's edge: 0.2 cos 30) in the
    # middle, a line at large radii
    tube = trimesh.creation.cylinder(radius=0.1, height=4.0, sections=64)
    tube = tube.subdivide_to_size(0.25)
    mid = (np.abs(tube.vertices[:, 2]) < 1.0) & (np.hypot(tube.vertices[:, 0], tube.vertices[:, 1]) > 0.099)
    mid = np.flatnonzero(mid)[::7]
    Y = local_shape_features((tube.vertices, tube.faces), mid, radii=(1.0,), scale=1.0, n_samples=20000)
    np.testing.assert_allclose(np.exp(Y[:, 0]), 0.2 * np.cos(np.pi / 6), rtol=0.05)
    # covariance of the samples within 1 of a side point: nearly all along the axis
    assert (Y[:, 2] < 0.02).all() and (Y[:, 3] < 0.02).all()


def test_normals_and_samples(body):
    N = vertex_normals(body)
    np.testing.assert_allclose(np.linalg.norm(N, axis=1), 1.0)
    # outward: the normals point away from the centroid on average
    assert np.mean(np.einsum("ij,ij->i", N, body.vertices - body.vertices.mean(0))) > 0
    P, PN = surface_samples(body, 500, seed=4)
    assert P.shape == PN.shape == (500, 3)
    P2, _ = surface_samples(body, 500, seed=4)
    np.testing.assert_array_equal(P, P2)
    # two triangles of areas 1 and 2 in the plane z = 0: samples inside them, a third in the
    # first, normals +z
    tri = ([[0, 0, 0], [1, 0, 0], [0, 2, 0], [3, 0, 0], [3, 2, 0]], [[0, 1, 2], [1, 3, 4]])
    P, PN = surface_samples(tri, 4000, seed=1)
    np.testing.assert_array_equal(PN, np.tile([0.0, 0.0, 1.0], (4000, 1)))
    assert np.all(P[:, 2] == 0)
    first = P[:, 0] + P[:, 1] / 2 <= 1 + 1e-12
    in_second = (P[:, 0] >= 1 - 1e-12) & (P[:, 0] <= 3 + 1e-12) & (P[:, 1] <= (P[:, 0] - 1) + 1e-12)
    assert np.all(first | in_second)
    assert abs(first.mean() - 1 / 3) < 0.03


def test_segmenter_columns_are_the_shape_features(body):
    seg = VertexSegmenter(neighbourhood=(), smoothing="none", train_size=200, random_state=0,
                          n_jobs=1, distance_profile=3).fit([body])
    graph = gt.MeshGraph(body.mesh)
    columns = seg.prepare(graph).columns
    expected = local_shape_features(body, scale=mesh_scale(graph, "diameter"), n_threads=1)
    np.testing.assert_array_equal(columns[:, 4:26], expected)
    off = VertexSegmenter(neighbourhood=(), smoothing="none", train_size=200, random_state=0,
                          n_jobs=1, distance_profile=3, local_shape=False).fit([body])
    assert seg.n_features_ == off.n_features_ + expected.shape[1]
    with pytest.raises(TypeError, match="global_frame must be True or False"):
        VertexSegmenter(global_frame=1).fit([body])


def test_errors(body):
    with pytest.raises(ValueError, match="radii must be a non-empty 1-D sequence of increasing"):
        local_shape_features(body, radii=(0.2, 0.1))
    with pytest.raises(ValueError, match="radii must be"):
        local_shape_features(body, radii=())
    with pytest.raises(TypeError, match="radii must be increasing positive numbers"):
        local_shape_features(body, radii="big")
    with pytest.raises(ValueError, match=r"cone_angle must be a number of degrees in \(0, 90\), got 90"):
        local_shape_features(body, cone_angle=90)
    with pytest.raises(ValueError, match="n_samples must be >= 1, got 0"):
        local_shape_features(body, n_samples=0)
    with pytest.raises(ValueError, match="seed must be an int >= 0"):
        local_shape_features(body, seed=-1)
    with pytest.raises(ValueError, match="scale must be a finite number > 0, got 0"):
        local_shape_features(body, scale=0)
    with pytest.raises((ValueError, IndexError), match="vertices"):
        local_shape_features(body, [body.n_vertices])
    with pytest.raises(ValueError, match="no surface area"):
        local_shape_features(([[0, 0, 0], [1, 0, 0], [2, 0, 0]], [[0, 1, 2]]), scale=1.0)
    with pytest.raises(TypeError, match="local_shape must be True or False"):
        VertexSegmenter(local_shape="yes").fit([body])
    with pytest.raises(ValueError, match=r"radii must be finite, > 0 and increasing"):
        _core.local_shape(np.zeros((1, 3)), np.zeros((1, 3)), np.zeros((1, 3)), np.zeros((1, 3)),
                          np.array([1.0, 1.0]), 0.5, 0.0, 0.0, 1, 1)
    with pytest.raises(ValueError, match="normals must have one row per query"):
        _core.local_shape(np.zeros((2, 3)), np.zeros((1, 3)), np.zeros((1, 3)), np.zeros((1, 3)),
                          np.array([1.0]), 0.5, 0.0, 0.0, 1, 1)


def test_frame_features(body):
    from geodesic_tda.geometry import frame_features

    X = frame_features(body)
    assert X.shape == (body.n_vertices, 4)
    np.testing.assert_allclose(X[:, 3], np.linalg.norm(X[:, :3], axis=1))
    # rotated, moved, scaled and mirrored copies: the same coordinates
    rot = trimesh.transformations.random_rotation_matrix(np.random.default_rng(1).random(3))[:3, :3]
    mirror = np.diag([-1.0, 1.0, 1.0])
    for T in (rot, rot @ mirror):
        moved = gt.Mesh(0.5 * body.vertices @ T.T + [1.0, 2.0, 3.0], body.faces)
        np.testing.assert_allclose(frame_features(moved), X, atol=1e-9)
    # a box 4 x 2 x 1 widened towards +x (a wedge): the first axis is x by symmetry, pointing to
    # the heavier tail of the samples (here -x: the mass sits at +x, the tail reaches back), and a
    # vertex's first coordinate is its x minus the samples' mean x, signed so
    box = trimesh.creation.box(extents=(4, 2, 1)).subdivide().subdivide()
    v = box.vertices.copy()
    v[:, 1] *= 1 + 0.1 * (v[:, 0] + 2)
    F = frame_features((v, box.faces), scale=1.0, n_samples=50000)
    P, _ = surface_samples((v, box.faces), 50000, seed=0)
    skew = ((P[:, 0] - P[:, 0].mean()) ** 3).mean()
    assert skew < -0.1
    # (the axis is x up to the sampling noise of the covariance)
    np.testing.assert_allclose(F[:, 0], -(v[:, 0] - P[:, 0].mean()), atol=0.01)
    with pytest.raises(ValueError, match="scale must be a finite number > 0"):
        frame_features(body, scale=-1.0)
    with pytest.raises(ValueError, match="n_samples must be >= 1"):
        frame_features(body, n_samples=0)
    seg = VertexSegmenter(neighbourhood=(), smoothing="none", train_size=200, random_state=0, n_jobs=1,
                          distance_profile=0, local_shape=False, global_frame=True, mesh_frame=False).fit([body])
    columns = seg.prepare(gt.MeshGraph(body.mesh)).columns
    np.testing.assert_array_equal(columns, frame_features(body, scale=mesh_scale(body, "diameter")))


def test_mesh_frame_features(body):
    from geodesic_tda.geometry import mesh_frame_features

    X = mesh_frame_features(body)
    assert X.shape == (body.n_vertices, 6)
    np.testing.assert_array_equal(X[:, 3:], vertex_normals(body))
    # positions from the surface's centroid (the exact area-weighted one of the triangles, up to
    # the sampling noise of its estimate), over the geodesic diameter
    a, b, c = (body.vertices[body.faces[:, i]] for i in range(3))
    area = np.linalg.norm(np.cross(b - a, c - a), axis=1)
    centroid = (area[:, None] * (a + b + c) / 3).sum(0) / area.sum()
    np.testing.assert_allclose(X[:, :3], (body.vertices - centroid) / mesh_scale(body, "diameter"), atol=0.01)
    # a moved and scaled copy: the same columns; rotated or mirrored: rotated or mirrored
    # columns, the normals still outward; the faces wound the other way: the same
    np.testing.assert_allclose(mesh_frame_features(gt.Mesh(3.0 * body.vertices + [1.0, -2.0, 5.0], body.faces)),
                               X, atol=1e-9)
    rot = trimesh.transformations.random_rotation_matrix(np.random.default_rng(2).random(3))[:3, :3]
    for T in (rot, np.diag([-1.0, 1.0, 1.0])):
        turned = mesh_frame_features(gt.Mesh(body.vertices @ T.T, body.faces))
        np.testing.assert_allclose(turned, np.hstack([X[:, :3] @ T.T, X[:, 3:] @ T.T]), atol=1e-9)
    np.testing.assert_allclose(mesh_frame_features(gt.Mesh(body.vertices, body.faces[:, ::-1])), X, atol=1e-12)
    # the unit sphere: each normal is the vertex's direction, its position about 1 from the
    # centroid (estimated from the samples)
    sphere = trimesh.creation.icosphere(subdivisions=3)
    S = mesh_frame_features((sphere.vertices, sphere.faces), scale=1.0)
    np.testing.assert_allclose(S[:, 3:], unit(sphere.vertices), atol=0.02)
    np.testing.assert_allclose(np.linalg.norm(S[:, :3], axis=1), 1.0, atol=0.03)
    np.testing.assert_array_equal(mesh_frame_features(body, [5, 2]), X[[5, 2]])
    with pytest.raises(ValueError, match="scale must be a finite number > 0"):
        mesh_frame_features(body, scale=0.0)
    with pytest.raises(ValueError, match="n_samples must be >= 1"):
        mesh_frame_features(body, n_samples=0)
    # in the segmenter: the group after the principal frame, and only with mesh_frame
    opts = dict(neighbourhood=(), smoothing="none", train_size=200, random_state=0, n_jobs=1,
                distance_profile=0, local_shape=False)
    seg = VertexSegmenter(**opts).fit([body])
    assert [name for name, _ in seg.feature_layout_.groups][-2:] == ["frame", "mesh_frame"]
    columns = seg.prepare(gt.MeshGraph(body.mesh)).columns
    np.testing.assert_array_equal(columns[:, 4:], mesh_frame_features(body, scale=mesh_scale(body, "diameter")))
    off = VertexSegmenter(**opts, mesh_frame=False).fit([body])
    assert seg.n_features_ == off.n_features_ + 6
    assert "mesh_frame" not in [name for name, _ in off.feature_layout_.groups]
    with pytest.raises(TypeError, match="mesh_frame must be True or False"):
        VertexSegmenter(mesh_frame=1).fit([body])
