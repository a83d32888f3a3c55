"""Procedural humanoids: closed genus-0 meshes, parts, determinism, reposing."""

from __future__ import annotations

import numpy as np
import pytest
from scipy import sparse
from scipy.sparse.csgraph import connected_components

from geodesic_tda import Mesh
from geodesic_tda.datasets import (
    HUMAN_PARTS,
    HUMANOID_POSES,
    LabeledMesh,
    face_to_vertex_labels,
    make_humanoid,
    make_humanoid_dataset,
)

# ----------------------------------------------------------------------------- helpers


def _edge_components(faces: np.ndarray, n: int) -> int:
    e = np.concatenate([faces[:, [0, 1]], faces[:, [1, 2]], faces[:, [2, 0]]])
    g = sparse.coo_matrix((np.ones(len(e)), (e[:, 0], e[:, 1])), shape=(n, n))
    return connected_components(g, directed=False)[0]



# ----------------------------------------------------------------------------- humanoid


@pytest.fixture(scope="module")
def walkers():
    return [make_humanoid(2000, pose=p, seed=i) for i, p in enumerate(HUMANOID_POSES)]


def test_humanoid_is_closed_connected_genus0(walkers):
    for h in walkers:
        assert h.category == "Humanoid" and h.part_names == HUMAN_PARTS
        tm = h.mesh.to_trimesh()
        assert tm.is_watertight and tm.is_winding_consistent
        assert tm.volume > 0  # outward normals
        assert _edge_components(h.faces, h.n_vertices) == 1
        n_edges = len(tm.edges_unique)
        assert h.n_vertices - n_edges + h.n_faces == 2
        assert h.mesh.face_areas().min() > 0
        assert np.unique(np.sort(h.faces, axis=1), axis=0).shape[0] == h.n_faces  # no repeated face
        assert np.all(np.sort(h.faces, axis=1)[:, :2] != np.sort(h.faces, axis=1)[:, 1:])


def test_humanoid_parts_and_size(walkers):
    for h in walkers:
        assert abs(h.n_vertices - 2000) <= 0.15 * 2000
        assert set(h.vertex_labels.tolist()) == set(range(8))
        assert set(h.face_labels.tolist()) == set(range(8))
        lo, hi = h.vertices.min(0), h.vertices.max(0)
        assert 1.2 < hi[2] - lo[2] < 2.1  # a standing or sitting figure, z up
        # the head is on top, the feet at the bottom
        z = h.vertices[:, 2]
        if h.metadata["pose"] != "arms_up" and h.metadata["pose"] != "random":
            assert h.vertex_labels[np.argmax(z)] == HUMAN_PARTS.index("head")
        assert h.vertex_labels[np.argmin(z)] == HUMAN_PARTS.index("foot")
        # labels by construction agree with the majority conversions most of the time
        assert np.mean(face_to_vertex_labels(h, h.face_labels) == h.vertex_labels) > 0.85


@pytest.mark.parametrize("n", [1000, 4000])
def test_humanoid_vertex_count(n):
    h = make_humanoid(n, pose="tpose", seed=1)
    assert abs(h.n_vertices - n) <= 0.15 * n
    assert _edge_components(h.faces, h.n_vertices) == 1


def test_humanoid_deterministic_and_varied():
    a = make_humanoid(1500, pose="walk", seed=3)
    b = make_humanoid(1500, pose="walk", seed=3)
    c = make_humanoid(1500, pose="walk", seed=4)
    np.testing.assert_array_equal(a.vertices, b.vertices)
    np.testing.assert_array_equal(a.faces, b.faces)
    np.testing.assert_array_equal(a.vertex_labels, b.vertex_labels)
    assert a.vertices.shape != c.vertices.shape or not np.allclose(a.vertices, c.vertices)
    t1 = make_humanoid(1500, seed=1, variation=0)
    t2 = make_humanoid(1500, seed=2, variation=0)
    np.testing.assert_array_equal(t1.vertices, t2.vertices)
    m = make_humanoid(1500, seed=np.random.default_rng(0), return_labels=False)
    assert isinstance(m, Mesh)


def test_humanoid_bad_arguments():
    with pytest.raises(ValueError, match="n_vertices must be between 1000"):
        make_humanoid(10)
    with pytest.raises(TypeError, match="n_vertices must be an int"):
        make_humanoid(2000.0)
    with pytest.raises(ValueError, match="pose must be one of 'neutral'"):
        make_humanoid(2000, pose="dance")
    with pytest.raises(TypeError, match="seed must be None, an int >= 0 or a numpy Generator"):
        make_humanoid(2000, seed="x")
    with pytest.raises(ValueError, match="seed must be an int >= 0"):
        make_humanoid(2000, seed=-1)
    with pytest.raises(ValueError, match=r"variation must be a number in \[0, 2\]"):
        make_humanoid(2000, variation=-1)
    with pytest.raises(TypeError, match="return_labels must be True or False"):
        make_humanoid(2000, return_labels="yes")


def test_humanoid_dataset():
    ds = make_humanoid_dataset(3, n_vertices=1200, seed=7)
    assert [m.id for m in ds] == [0, 1, 2]
    assert [m.metadata["pose"] for m in ds] == ["neutral", "walk", "tpose"]
    again = make_humanoid_dataset(2, n_vertices=1200, seed=7)  # mesh i does not depend on n_meshes
    for x, y in zip(ds, again):
        np.testing.assert_array_equal(x.vertices, y.vertices)
    other = make_humanoid_dataset(1, n_vertices=1200, seed=8)
    assert other[0].vertices.shape != ds[0].vertices.shape or not np.allclose(other[0].vertices, ds[0].vertices)
    sit = make_humanoid_dataset(2, n_vertices=1200, seed=0, poses=["sit"])
    assert all(m.metadata["pose"] == "sit" for m in sit)
    with pytest.raises(ValueError, match="poses\\[i\\] must be one of"):
        make_humanoid_dataset(1, poses=["fly"])
    with pytest.raises(ValueError, match="poses is empty"):
        make_humanoid_dataset(1, poses=[])
    with pytest.raises(TypeError, match="poses must be a sequence"):
        make_humanoid_dataset(1, poses="sit")
    with pytest.raises(ValueError, match="n_meshes must be >= 1"):
        make_humanoid_dataset(0)
    with pytest.raises(TypeError, match="seed must be a non-negative int"):
        make_humanoid_dataset(1, seed=1.5)


# ----------------------------------------------------------------------------- reposing


@pytest.fixture(scope="module")
def standing():
    return make_humanoid(1200, pose="neutral", seed=0)


def _edge_lengths(v, faces):
    e = np.unique(np.sort(np.concatenate([faces[:, [0, 1]], faces[:, [1, 2]], faces[:, [2, 0]]]), axis=1), axis=0)
    return np.linalg.norm(v[e[:, 0]] - v[e[:, 1]], axis=1)


@pytest.mark.parametrize("pose", ["walk", "tpose", {"elbow": 40, "knee": (5, 30)}])
def test_repose_keeps_triangulation_and_labels(standing, pose):
    from geodesic_tda.datasets import repose_humanoid

    h = standing
    w = repose_humanoid(h, pose)
    assert w.n_vertices == h.n_vertices and np.array_equal(w.faces, h.faces)
    assert np.array_equal(w.vertex_labels, h.vertex_labels) and np.array_equal(w.face_labels, h.face_labels)
    assert w.part_names == h.part_names and w.category == "Humanoid" and w.id == h.id
    assert np.isfinite(w.vertices).all()
    assert np.linalg.norm(w.vertices - h.vertices, axis=1).max() > 0.15  # it moved
    # near-isometric: most edges keep their length, the area barely changes
    l0, l1 = _edge_lengths(h.vertices, h.faces), _edge_lengths(w.vertices, w.faces)
    rel = np.abs(l1 - l0) / l0
    assert np.median(rel) < 0.05 and np.quantile(rel, 0.9) < 0.25
    assert abs(w.mesh.area() / h.mesh.area() - 1) < 0.03
    assert w.mesh.face_areas().min() > 0
    assert w.metadata["reposed_from"] == "neutral"
    assert w.metadata["pose"] == (pose if isinstance(pose, str) else "custom")


def test_repose_follows_the_target_skeleton(standing):
    """The reposed vertices lie on the target pose's implicit surface about as well as
    the original ones lie on their own, and far better than the original ones do."""
    from geodesic_tda.datasets import humanoid as H
    from geodesic_tda.datasets import sdf

    h = standing
    w = H.repose_humanoid(h, "walk")
    m = w.metadata
    src, _, _ = H._build_skeleton(h.metadata["angles_deg"], m["lengths"], m["thickness"], m["toe_out_deg"])
    dst, _, _ = H._build_skeleton(m["angles_deg"], m["lengths"], m["thickness"], m["toe_out_deg"])
    on_own = np.median(np.abs(sdf.field(src, h.vertices, 0.02)))
    on_target = np.median(np.abs(sdf.field(dst, w.vertices, 0.02)))
    unmoved = np.median(np.abs(sdf.field(dst, h.vertices, 0.02)))
    assert on_target < 1.1 * on_own + 1e-3
    assert on_target < 0.5 * unmoved
    # the rest of the torso-and-head bone moves rigidly: the head keeps its shape exactly
    head = np.flatnonzero((h.vertex_labels == HUMAN_PARTS.index("head")) & (h.vertices[:, 2] > h.vertices[:, 2].max() - 0.1))
    assert head.size > 10
    d0 = np.linalg.norm(h.vertices[head, None] - h.vertices[None, head], axis=2)
    d1 = np.linalg.norm(w.vertices[head, None] - w.vertices[None, head], axis=2)
    np.testing.assert_allclose(d1, d0, atol=1e-9)


def test_repose_identity_and_determinism(standing):
    from geodesic_tda.datasets import repose_humanoid

    h = standing
    same = repose_humanoid(h, {})  # the humanoid's own angles: nothing moves
    np.testing.assert_allclose(same.vertices, h.vertices, atol=1e-12)
    a, b = repose_humanoid(h, "random", seed=3), repose_humanoid(h, "random", seed=3)
    np.testing.assert_array_equal(a.vertices, b.vertices)
    c = repose_humanoid(h, "random", seed=4)
    assert not np.allclose(a.vertices, c.vertices)
    # blending smooths the joints: without it, some edges at the joints stretch far more
    rigid = repose_humanoid(h, "walk", blend=0)
    smooth = repose_humanoid(h, "walk")
    l0 = _edge_lengths(h.vertices, h.faces)
    worst = [(np.abs(_edge_lengths(x.vertices, x.faces) - l0) / l0).max() for x in (rigid, smooth)]
    assert worst[1] < worst[0]
    again = repose_humanoid(smooth, "sit")  # a reposed humanoid can be reposed again
    assert again.metadata["reposed_from"] == "walk" and np.array_equal(again.faces, h.faces)


def test_repose_errors(standing):
    from geodesic_tda.datasets import repose_humanoid

    h = standing
    with pytest.raises(TypeError, match="humanoid must be a LabeledMesh"):
        repose_humanoid(h.mesh, "walk")
    bare = LabeledMesh(h.mesh, h.face_labels, h.part_names)
    with pytest.raises(ValueError, match="metadata lacks 'angles_deg'"):
        repose_humanoid(bare, "walk")
    with pytest.raises(ValueError, match="pose must be one of 'neutral'"):
        repose_humanoid(h, "dance")
    with pytest.raises(TypeError, match="pose must be a pose name"):
        repose_humanoid(h, 3)
    with pytest.raises(ValueError, match="unknown joint angle 'wrist'"):
        repose_humanoid(h, {"wrist": 10})
    with pytest.raises(ValueError, match=r"pose\['elbow'\] must be one angle or a \(left, right\) pair"):
        repose_humanoid(h, {"elbow": (1, 2, 3)})
    with pytest.raises(ValueError, match=r"pose\['knee'\] must be finite angles"):
        repose_humanoid(h, {"knee": float("nan")})
    with pytest.raises(ValueError, match="blend must be a finite number >= 0"):
        repose_humanoid(h, "walk", blend=-1)
