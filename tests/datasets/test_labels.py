"""LabeledMesh and the label conversions, against brute-force definitions."""

from __future__ import annotations

import numpy as np
import pytest

from geodesic_tda.datasets import (
    LabeledMesh,
    face_to_vertex_labels,
    make_humanoid,
    vertex_to_face_labels,
)

# ----------------------------------------------------------------------------- helpers


def _brute_face_to_vertex(vertices, faces, labels, n_labels):
    v, f = np.asarray(vertices, float), np.asarray(faces)
    out = []
    for x in range(len(v)):
        total = [0.0] * n_labels
        count = [0] * n_labels
        biggest = [0.0] * n_labels
        for j, face in enumerate(f):
            if x in face and labels[j] >= 0:
                a, b, c = v[face]
                area = 0.5 * np.linalg.norm(np.cross(b - a, c - a))
                total[labels[j]] += area
                count[labels[j]] += 1
                biggest[labels[j]] = max(biggest[labels[j]], area)
        if sum(count) == 0:
            out.append(-1)
            continue
        if max(total) <= 0:
            total, biggest = [float(c) for c in count], [0.0] * n_labels
        best = max(total)
        tied = [lab for lab in range(n_labels) if total[lab] > 0 and total[lab] >= best * (1 - 1e-9)]
        top = max(biggest[lab] for lab in tied)
        out.append(min(lab for lab in tied if biggest[lab] == top))
    return np.array(out)


def _brute_vertex_to_face(vertices, faces, vlabels):
    v = np.asarray(vertices, float)
    out = []
    for face in np.asarray(faces):
        labs = [int(vlabels[i]) for i in face]
        angles = []
        for i in range(3):
            p, q, r = v[face[i]], v[face[(i + 1) % 3]], v[face[(i + 2) % 3]]
            u, w = q - p, r - p
            angles.append(np.arctan2(np.linalg.norm(np.cross(u, w)), u @ w))
        votes = [labs.count(lab) if lab >= 0 else 0 for lab in labs]
        if max(votes) == 0:
            out.append(-1)
            continue
        best = max(votes)
        cands = [i for i in range(3) if votes[i] == best]
        winner = max(cands, key=lambda i: (angles[i], -i))
        out.append(labs[winner])
    return np.array(out)


def _grid_mesh(nx=6, ny=5, jitter=0.0, seed=0):
    rng = np.random.default_rng(seed)
    xs, ys = np.meshgrid(np.arange(nx, dtype=float), np.arange(ny, dtype=float), indexing="ij")
    v = np.stack([xs.ravel(), ys.ravel(), np.zeros(nx * ny)], axis=1)
    v[:, :2] += jitter * rng.uniform(-1, 1, size=(nx * ny, 2))
    f = []
    for i in range(nx - 1):
        for j in range(ny - 1):
            a, b, c, d = i * ny + j, (i + 1) * ny + j, (i + 1) * ny + j + 1, i * ny + j + 1
            f += [[a, b, c], [a, c, d]]
    return v, np.array(f)


def test_labeled_mesh_validation():
    v, f = _grid_mesh(3, 3)
    with pytest.raises(ValueError, match="face_labels has 3 entries but the mesh has 8 faces"):
        LabeledMesh((v, f), [0, 1, 0], ("a", "b"))
    with pytest.raises(ValueError, match="face_labels must be < 2"):
        LabeledMesh((v, f), [0] * 7 + [2], ("a", "b"))
    with pytest.raises(ValueError, match="face_labels must be >= 0"):
        LabeledMesh((v, f), [0] * 7 + [-1], ("a", "b"))
    with pytest.raises(TypeError, match="integer labels"):
        LabeledMesh((v, f), [0.5] * 8, ("a", "b"))
    with pytest.raises(ValueError, match="distinct"):
        LabeledMesh((v, f), [0] * 8, ("a", "a"))
    with pytest.raises(TypeError, match="part_names must be a sequence"):
        LabeledMesh((v, f), [0] * 8, "ab")
    with pytest.raises(ValueError, match="vertex_labels has 2 entries but the mesh has 9 vertices"):
        LabeledMesh((v, f), [0] * 8, ("a",), vertex_labels=[0, 0])
    lm = LabeledMesh((v, f), [0] * 8, ("a",))
    with pytest.raises(ValueError):
        lm.face_labels[0] = 1  # read-only
    assert lm.label_names([0, -1]).tolist() == ["a", ""]
    with pytest.raises(ValueError, match=r"labels must be in -1..0"):
        lm.label_names([1])


# ----------------------------------------------------------------------------- label conversions


@pytest.mark.parametrize("seed", range(4))
def test_face_to_vertex_matches_brute_force(seed):
    rng = np.random.default_rng(seed)
    v, f = _grid_mesh(7, 6, jitter=0.3 * (seed % 2), seed=seed)
    labels = rng.integers(-1 if seed == 3 else 0, 4, size=len(f))
    v = np.vstack([v, [[10.0, 10.0, 10.0]]])  # an isolated vertex -> -1
    got = face_to_vertex_labels((v, f), labels, n_labels=4)
    np.testing.assert_array_equal(got, _brute_face_to_vertex(v, f, labels, 4))
    assert got[-1] == -1


def test_face_to_vertex_tie_rules():
    # regular grid: every interior vertex has equal-area faces, so ties are common
    v, f = _grid_mesh(4, 4)
    labels = np.arange(len(f)) % 2
    got = face_to_vertex_labels((v, f), labels)
    np.testing.assert_array_equal(got, _brute_face_to_vertex(v, f, labels, 2))
    # equal totals: label owning the biggest single face wins over a smaller index
    v2 = [[0, 0, 0], [2, 0, 0], [0, 2, 0], [-1, 0, 0], [0, -1, 0], [-1, -1, 0]]
    f2 = [[0, 1, 2], [0, 3, 4], [3, 5, 4]]  # areas 2, 0.5, 0.5 -> vertex 0: label 1 (2) vs label 0 (0.5 + ...)
    assert face_to_vertex_labels((v2, f2), [1, 0, 0]).tolist()[0] == 1
    # two labels with total 1 each at vertex 0; label 1 has one face of area 1, label 0 two of 0.5
    v3 = [[0, 0, 0], [1, 0, 0], [0, 2, 0], [-1, 0, 0], [0, -1, 0], [1, -1, 0]]
    f3 = [[0, 1, 2], [0, 3, 4], [0, 4, 5]]
    assert face_to_vertex_labels((v3, f3), [1, 0, 0]).tolist()[0] == 1
    # full tie (same areas): smallest label index
    v4 = [[0, 0, 0], [1, 0, 0], [0, 1, 0], [-1, 0, 0]]
    f4 = [[0, 1, 2], [0, 2, 3]]
    assert face_to_vertex_labels((v4, f4), [1, 0]).tolist()[0] == 0
    # zero-area faces fall back to counts
    v5 = [[0, 0, 0], [1, 0, 0], [2, 0, 0]]
    assert face_to_vertex_labels((v5, [[0, 1, 2], [0, 1, 2], [0, 1, 2]]), [2, 1, 2]).tolist() == [2, 2, 2]


def test_face_to_vertex_errors():
    v, f = _grid_mesh(3, 3)
    with pytest.raises(ValueError, match="holds label 3 but n_labels is 2"):
        face_to_vertex_labels((v, f), [3] + [0] * 7, n_labels=2)
    with pytest.raises(ValueError, match="face_labels has 2 entries"):
        face_to_vertex_labels((v, f), [0, 1])
    with pytest.raises(ValueError, match=r">= -1"):
        face_to_vertex_labels((v, f), [-2] + [0] * 7)
    with pytest.raises(TypeError, match="n_labels must be an int"):
        face_to_vertex_labels((v, f), [0] * 8, n_labels=2.5)
    with pytest.raises(TypeError, match="geodesic_tda.Mesh"):
        face_to_vertex_labels(42, [0] * 8)


@pytest.mark.parametrize("seed", range(4))
def test_vertex_to_face_matches_brute_force(seed):
    rng = np.random.default_rng(seed)
    v, f = _grid_mesh(6, 6, jitter=0.3, seed=seed)
    labels = rng.integers(-1, 3, size=len(v))
    got = vertex_to_face_labels((v, f), labels)
    np.testing.assert_array_equal(got, _brute_vertex_to_face(v, f, labels))
    # rotating each face's vertex order changes nothing (no exact angle ties here)
    np.testing.assert_array_equal(vertex_to_face_labels((v, f[:, [1, 2, 0]]), labels), got)


def test_vertex_to_face_rules_and_errors():
    v = [[0, 0, 0], [1, 0, 0], [0, 2, 0]]
    f = [[0, 1, 2]]
    assert vertex_to_face_labels((v, f), [4, 4, 1]).tolist() == [4]
    assert vertex_to_face_labels((v, f), [0, 1, 2]).tolist() == [0]  # right angle at vertex 0
    assert vertex_to_face_labels((v, f), [-1, 1, 2]).tolist() == [1]  # angle at 1 > angle at 2
    assert vertex_to_face_labels((v, f), [-1, -1, -1]).tolist() == [-1]
    assert vertex_to_face_labels((v, f), [-1, -1, 5]).tolist() == [5]
    with pytest.raises(ValueError, match="vertex_labels has 2 entries but the mesh has 3 vertices"):
        vertex_to_face_labels((v, f), [0, 1])
    with pytest.raises(ValueError, match=">= -1"):
        vertex_to_face_labels((v, f), [0, 1, -3])


def test_round_trip_on_psb_like_labels():
    h = make_humanoid(1500, seed=5)
    back = vertex_to_face_labels(h, face_to_vertex_labels(h, h.face_labels))
    assert np.mean(back == h.face_labels) > 0.9

