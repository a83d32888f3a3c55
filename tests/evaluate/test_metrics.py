"""Metrics against independent references: scikit-learn and explicit loops for the
per-part scores; for the benchmark's metrics, definitions written out here over all
pairs of faces, over faces and segments, and all-pairs shortest paths."""

from __future__ import annotations

import itertools
import math

import numpy as np
import pytest
from conftest import PSB_ROOT
from hypothesis import given
from hypothesis import strategies as st
from sklearn.metrics import confusion_matrix
from strategies import meshes, strip

import geodesic_tda as gt
from geodesic_tda.datasets import make_humanoid, vertex_to_face_labels
from geodesic_tda.evaluate import (
    ConsistencyErrors,
    HammingDistance,
    SegmentationScores,
    confusion,
    connected_segments,
    consistency_errors,
    cut_discrepancy,
    face_accuracy,
    hamming_distance,
    rand_index_error,
    segmentation_scores,
    vertex_accuracy,
)


@pytest.fixture(scope="module")
def human():
    return make_humanoid(1000, seed=11)


# ---------------------------------------------------------------------------------------------
# per-part scores (moved from tests/test_evaluate.py)
# ---------------------------------------------------------------------------------------------
def test_confusion_vs_sklearn():
    rng = np.random.default_rng(0)
    t = rng.integers(-1, 5, 300)
    p = rng.integers(0, 5, 300)
    keep = t >= 0
    assert np.array_equal(confusion(t, p, 6), confusion_matrix(t[keep], p[keep], labels=range(6)))
    assert confusion(t, p).shape == (5, 5)


def test_vertex_accuracy_mask_and_unlabelled():
    t = np.array([0, 1, 2, -1, 2])
    p = np.array([0, 2, 2, 1, 0])
    assert vertex_accuracy(t, p) == pytest.approx(2 / 4)
    assert vertex_accuracy(t, p, mask=[0, 1, 3]) == pytest.approx(1 / 2)
    assert vertex_accuracy(t, p, mask=np.array([0, 0, 1, 1, 0], bool)) == 1.0
    assert np.isnan(vertex_accuracy([-1], [0]))


def test_face_accuracy_vs_loop(human):
    lm = human
    rng = np.random.default_rng(2)
    pred = lm.vertex_labels.copy()
    flip = rng.random(pred.size) < 0.3
    pred[flip] = rng.integers(0, lm.n_parts, flip.sum())
    fp = vertex_to_face_labels(lm, pred)
    areas = lm.mesh.face_areas()
    right = total = 0.0
    for f in range(lm.n_faces):
        total += areas[f]
        if fp[f] == lm.face_labels[f]:
            right += areas[f]
    assert face_accuracy(lm, lm.face_labels, pred) == pytest.approx(right / total)
    assert face_accuracy(lm, lm.face_labels, lm.vertex_labels) > 0.9


def test_metric_errors(human):
    with pytest.raises(ValueError, match="same length"):
        vertex_accuracy([0, 1], [0])
    with pytest.raises(TypeError, match="y_true must be integer labels"):
        vertex_accuracy([0.5, 1], [0, 1])
    with pytest.raises(ValueError, match="n_labels is 2"):
        confusion([0, 3], [0, 1], n_labels=2)
    with pytest.raises(ValueError, match="one label per face"):
        face_accuracy(human, [0, 1], human.vertex_labels)
    with pytest.raises(ValueError, match="one label per vertex"):
        face_accuracy(human, human.face_labels, [0, 1])


# ---------------------------------------------------------------------------------------------
# brute-force definitions (loops; nothing from the code under test)
# ---------------------------------------------------------------------------------------------
def ref_face_neighbours(faces):
    """For each face, the faces sharing an edge (two distinct vertices) with it."""
    around = {}
    for f, tri in enumerate(faces.tolist()):
        for u, v in ((tri[0], tri[1]), (tri[1], tri[2]), (tri[2], tri[0])):
            if u != v:
                around.setdefault((min(u, v), max(u, v)), set()).add(f)
    nb = [set() for _ in range(len(faces))]
    for fs in around.values():
        for f in fs:
            nb[f] |= fs - {f}
    return nb, around


def ref_segments(faces, labels):
    """Segments as lists of faces: flood fill over edge-neighbours with one label."""
    nb, _ = ref_face_neighbours(faces)
    seen = [False] * len(faces)
    out = []
    for start in range(len(faces)):
        if seen[start]:
            continue
        seg, stack = [], [start]
        seen[start] = True
        while stack:
            f = stack.pop()
            seg.append(f)
            for g in nb[f]:
                if not seen[g] and labels[g] == labels[f]:
                    seen[g] = True
                    stack.append(g)
        out.append(sorted(seg))
    return out


def ref_classes(labels):
    """Segments as lists of faces: one per label value."""
    return [sorted(np.flatnonzero(labels == v).tolist()) for v in np.unique(labels)]


def ref_of_face(segments, n):
    """Segment index of each face."""
    out = [None] * n
    for k, seg in enumerate(segments):
        for f in seg:
            out[f] = k
    return out


def ref_rand_error(s1, s2, n):
    a, b = ref_of_face(s1, n), ref_of_face(s2, n)
    if n < 2:
        return 0.0
    disagree = sum((a[i] == a[j]) != (b[i] == b[j]) for i, j in itertools.combinations(range(n), 2))
    return disagree / math.comb(n, 2)


def ref_directional_hamming(s_from, s_to, areas):
    """sum over the segments R of s_to of area(R minus the segment of s_from overlapping R most)."""
    total = 0.0
    for r in s_to:
        rset = set(r)
        best = max(sum(areas[f] for f in rset & set(q)) for q in s_from)
        total += sum(areas[f] for f in r) - best
    return total


def ref_hamming(truth, pred, areas):
    area = float(sum(areas))
    rm = ref_directional_hamming(pred, truth, areas) / area
    rf = ref_directional_hamming(truth, pred, areas) / area
    return (rm + rf) / 2, rm, rf


def ref_consistency(s1, s2, n):
    a, b = ref_of_face(s1, n), ref_of_face(s2, n)
    e12 = [len(set(s1[a[f]]) - set(s2[b[f]])) / len(s1[a[f]]) for f in range(n)]
    e21 = [len(set(s2[b[f]]) - set(s1[a[f]])) / len(s2[b[f]]) for f in range(n)]
    gce = min(sum(e12), sum(e21)) / n
    lce = sum(min(x, y) for x, y in zip(e12, e21)) / n
    return gce, lce


def ref_all_pairs(vertices, faces):
    """All-pairs edge-graph distances (Floyd-Warshall)."""
    n = len(vertices)
    d = np.full((n, n), np.inf)
    np.fill_diagonal(d, 0.0)
    for tri in faces.tolist():
        for u, v in ((tri[0], tri[1]), (tri[1], tri[2]), (tri[2], tri[0])):
            if u != v:
                w = float(np.linalg.norm(vertices[u] - vertices[v]))
                d[u, v] = d[v, u] = min(d[u, v], w)
    for k in range(n):
        d = np.minimum(d, d[:, k : k + 1] + d[k : k + 1, :])
    return d


def ref_cut_vertices(faces, labels):
    _, around = ref_face_neighbours(faces)
    cut = set()
    for (u, v), fs in around.items():
        if len({labels[f] for f in fs}) > 1:
            cut |= {u, v}
    return sorted(cut)


def ref_average_radius(vertices, faces):
    areas, cents = [], []
    for tri in faces.tolist():
        p = vertices[tri]
        areas.append(0.5 * np.linalg.norm(np.cross(p[1] - p[0], p[2] - p[0])))
        cents.append(p.mean(axis=0))
    areas, cents = np.array(areas), np.array(cents)
    center = sum(w * c for w, c in zip(areas, cents)) / areas.sum()
    return sum(w * np.linalg.norm(c - center) for w, c in zip(areas, cents)) / areas.sum()


def ref_cut_discrepancy(vertices, faces, truth, pred):
    c1, c2 = ref_cut_vertices(faces, truth), ref_cut_vertices(faces, pred)
    if not c1 and not c2:
        return 0.0
    if not c1 or not c2:
        return float("nan")
    d = ref_all_pairs(vertices, faces)
    dist = [min(d[v, c] for c in c1) for v in c2] + [min(d[v, c] for c in c2) for v in c1]
    return sum(dist) / len(dist) / ref_average_radius(vertices, faces)


def same(a, b, rel=1e-9, abs=1e-12):
    """Equal floats, with nan == nan and inf == inf."""
    if math.isnan(b):
        return math.isnan(a)
    if math.isinf(b):
        return a == b
    return a == pytest.approx(b, rel=rel, abs=abs)


# ---------------------------------------------------------------------------------------------
# the benchmark's metrics against the definitions
# ---------------------------------------------------------------------------------------------
@st.composite
def labelled_meshes(draw):
    """A mesh (spheres, tori, unions, degenerate faces) and two face labelings: random
    per face (many small segments) or bands of a coordinate (a few large ones)."""
    v, f = draw(meshes())
    rng = np.random.default_rng(draw(st.integers(0, 2**32 - 1)))

    def labeling():
        k = draw(st.integers(1, 4))
        if draw(st.booleans()):
            return rng.integers(0, k, f.shape[0])
        x = v[f].mean(axis=1) @ rng.normal(size=3)
        cuts = np.sort(rng.uniform(x.min(), x.max(), k - 1))
        return np.searchsorted(cuts, x) * 3 + 1  # label values need not be 0..k-1

    return v, f, labeling(), labeling()


@given(labelled_meshes())
def test_segments_rand_and_consistency_vs_definitions(case):
    v, f, t, p = case
    n = f.shape[0]
    st_, sp = ref_segments(f, t), ref_segments(f, p)
    # connected_segments: the same partition as the flood fill, numbered by first face
    seg = connected_segments((v, f), t)
    assert seg.tolist() == ref_of_face(sorted(st_, key=min), n)
    assert rand_index_error((v, f), t, p) == pytest.approx(ref_rand_error(st_, sp, n), abs=1e-12)
    gce, lce = consistency_errors((v, f), t, p)
    want = ref_consistency(st_, sp, n)
    assert gce == pytest.approx(want[0], abs=1e-12) and lce == pytest.approx(want[1], abs=1e-12)
    assert lce <= gce + 1e-12
    # connected=False: each label value is one segment
    ct, cp = ref_classes(t), ref_classes(p)
    assert rand_index_error((v, f), t, p, connected=False) == pytest.approx(ref_rand_error(ct, cp, n), abs=1e-12)
    assert consistency_errors((v, f), t, p, connected=False) == pytest.approx(ref_consistency(ct, cp, n), abs=1e-12)


@given(labelled_meshes())
def test_hamming_vs_definition(case):
    v, f, t, p = case
    areas = gt.Mesh(v, f).face_areas().tolist()
    got = hamming_distance((v, f), t, p)
    assert isinstance(got, HammingDistance)
    assert got == pytest.approx(ref_hamming(ref_segments(f, t), ref_segments(f, p), areas), abs=1e-12)
    got = hamming_distance((v, f), t, p, connected=False)
    assert got == pytest.approx(ref_hamming(ref_classes(t), ref_classes(p), areas), abs=1e-12)


@given(labelled_meshes())
def test_cut_discrepancy_vs_definition(case):
    v, f, t, p = case
    want = ref_cut_discrepancy(v, f, t, p)
    assert same(cut_discrepancy((v, f), t, p), want)
    assert same(cut_discrepancy((v, f), p, t), want)


@given(labelled_meshes())
def test_scores_symmetries_and_relabelling(case):
    v, f, t, p = case
    s = segmentation_scores((v, f), t, p)
    r = segmentation_scores((v, f), p, t)
    assert r.rand_index_error == s.rand_index_error
    assert (r.gce, r.lce) == pytest.approx((s.gce, s.lce), abs=1e-12)
    assert (r.missing_rate, r.false_alarm_rate) == pytest.approx((s.false_alarm_rate, s.missing_rate), abs=1e-12)
    assert same(r.cut_discrepancy, s.cut_discrepancy)
    # the one-call scores are the single metrics
    assert s.rand_index_error == rand_index_error((v, f), t, p)
    assert (s.hamming_distance, s.missing_rate, s.false_alarm_rate) == tuple(hamming_distance((v, f), t, p))
    assert (s.gce, s.lce) == tuple(consistency_errors((v, f), t, p))
    assert same(s.cut_discrepancy, cut_discrepancy((v, f), t, p), rel=0, abs=0)
    assert s.n_truth_segments == len(ref_segments(f, t))
    # label values only name segments: renaming them changes nothing
    rename = np.random.default_rng(0).permutation(100)
    q = segmentation_scores((v, f), rename[t], rename[p] + 7)
    assert q.as_dict() == pytest.approx(s.as_dict(), nan_ok=True)
    # identical segmentations: no error
    z = segmentation_scores((v, f), t, t.copy())
    assert (z.rand_index_error, z.hamming_distance, z.gce, z.lce, z.cut_discrepancy) == (0, 0, 0, 0, 0)


# ---------------------------------------------------------------------------------------------
# cases computed by hand
# ---------------------------------------------------------------------------------------------
TETRAHEDRON = (np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1]], float),
               np.array([[0, 1, 2], [0, 1, 3], [0, 2, 3], [1, 2, 3]]))


def test_tetrahedron_by_hand():
    # every two faces of a tetrahedron share an edge, so segments are label classes
    t, p = [0, 0, 1, 1], [0, 1, 1, 1]
    # pairs (0,1), (1,2), (1,3) disagree; (0,2), (0,3), (2,3) agree
    assert rand_index_error(TETRAHEDRON, t, p) == 0.5
    # faces 0, 1, 2 have area 1/2, face 3 sqrt(3)/2; total A = 3/2 + sqrt(3)/2
    A = 1.5 + math.sqrt(3) / 2
    # truth {0,1}: best pred {1,2,3} or {0} overlap 1/2 -> 1/2 missing; truth {2,3}: inside {1,2,3}
    # pred {0}: inside {0,1}; pred {1,2,3}: best truth {2,3}, face 1 (1/2) is a false alarm
    hd = hamming_distance(TETRAHEDRON, t, p)
    assert hd == pytest.approx((0.5 / A, 0.5 / A, 0.5 / A))
    # E(T, P, f): face 0: {0,1}\{0} -> 1/2; face 1: {0,1}\{1,2,3} -> 1/2; faces 2, 3: 0
    # E(P, T, f): face 0: 0; face 1: {1,2,3}\{0,1} -> 2/3; faces 2, 3: {1,2,3}\{2,3} -> 1/3
    gce, lce = consistency_errors(TETRAHEDRON, t, p)
    assert gce == pytest.approx(min(1.0, 4 / 3) / 4)
    assert lce == pytest.approx((0 + 0.5 + 0 + 0) / 4)


def test_one_segment_against_every_face_its_own():
    v, f = strip(np.linspace(0, 1, 6), ny=5)
    m = gt.Mesh(v, f)
    n = m.n_faces
    one, each = np.zeros(n, dtype=int), np.arange(n)
    assert connected_segments(m, each).tolist() == list(range(n))
    assert connected_segments(m, one).tolist() == [0] * n
    assert rand_index_error(m, one, each) == 1.0  # every pair of faces disagrees
    assert rand_index_error(m, one, one) == 0.0 and rand_index_error(m, each, each) == 0.0
    # truth one segment, prediction every face: the truth's segment is covered best by the
    # largest face, the rest is missed (Rm); each predicted face lies inside the truth's
    # segment (Rf = 0). Swapped, the rates swap.
    hd = hamming_distance(m, one, each)
    areas = m.face_areas()
    assert hd.missing_rate == pytest.approx(1 - areas.max() / areas.sum())
    assert hd.false_alarm_rate == 0.0
    assert hamming_distance(m, each, one) == pytest.approx((hd.distance, 0.0, hd.missing_rate))
    assert consistency_errors(m, one, each) == (0.0, 0.0)  # one refines the other
    assert math.isnan(cut_discrepancy(m, one, each))  # the truth has no cut
    assert cut_discrepancy(m, one, one) == 0.0


def test_cut_discrepancy_of_two_parallel_cuts():
    # columns of vertices at x = 0, 0.25, ..., 1; the truth cuts at x = 0.5, the prediction
    # at x = 0.75: each cut vertex is 0.25 from the other cut along a grid edge
    xs = np.linspace(0, 1, 5)
    v, f = strip(xs, ny=5)
    x = v[f].mean(axis=1)[:, 0]
    truth, pred = (x > 0.5).astype(int), (x > 0.75).astype(int)
    # a unit square: the mean distance from its points to its center, by the face loop
    r = ref_average_radius(v, f)
    assert cut_discrepancy((v, f), truth, pred) == pytest.approx(0.25 / r)
    assert cut_discrepancy(gt.MeshGraph(v, f), truth, pred) == pytest.approx(0.25 / r)


def test_connected_splits_a_label_on_two_pieces():
    v, f = strip(np.linspace(0, 1, 7), ny=4)
    x = v[f].mean(axis=1)[:, 0]
    band = np.digitize(x, [1 / 3, 2 / 3])  # 0 | 1 | 2
    truth = np.where(band == 2, 0, band)  # 0 | 1 | 0: label 0 on two pieces
    assert np.unique(connected_segments((v, f), truth)).size == 3
    # as segments, the bands 0 | 1 | 2 are the same partition as 0 | 1 | 0
    assert rand_index_error((v, f), truth, band) == 0.0
    assert hamming_distance((v, f), truth, band) == (0.0, 0.0, 0.0)
    # as label classes they are not: 0 | 1 | 2 splits the class 0
    assert rand_index_error((v, f), truth, band, connected=False) > 0.1
    assert consistency_errors((v, f), truth, band, connected=False) == (0.0, 0.0)  # a refinement


def test_cut_discrepancy_infinite_across_components():
    # two separate strips: the truth cuts both, the prediction only the first
    v1, f1 = strip(np.linspace(0, 1, 5), ny=3)
    v = np.vstack([v1, v1 + [5.0, 0, 0]])
    f = np.vstack([f1, f1 + len(v1)])
    x = v[f].mean(axis=1)[:, 0]
    truth = ((x % 5) > 0.5).astype(int) + 2 * (x > 3)
    pred = np.where(x > 3, 9, (x > 0.5).astype(int))
    assert cut_discrepancy((v, f), truth, pred) == math.inf
    assert ref_cut_discrepancy(v, f, truth, pred) == math.inf


def test_scores_dataclass():
    s = segmentation_scores(TETRAHEDRON, [0, 0, 1, 1], [0, 1, 1, 1])
    assert isinstance(s, SegmentationScores)
    d = s.as_dict()
    assert d["rand_index_error"] == 0.5 and d["n_truth_segments"] == 2 and d["n_predicted_segments"] == 2
    assert set(d) == {"rand_index_error", "hamming_distance", "missing_rate", "false_alarm_rate",
                      "gce", "lce", "cut_discrepancy", "n_truth_segments", "n_predicted_segments"}
    assert all(type(x) in (float, int) for x in d.values())
    assert isinstance(consistency_errors(TETRAHEDRON, [0, 0, 1, 1], [0, 1, 1, 1]), ConsistencyErrors)


# ---------------------------------------------------------------------------------------------
# bad input
# ---------------------------------------------------------------------------------------------
METRICS = [rand_index_error, hamming_distance, consistency_errors, cut_discrepancy, segmentation_scores]


@pytest.mark.parametrize("metric", METRICS, ids=lambda m: m.__name__)
def test_bad_labels(metric):
    good = [0, 0, 1, 1]
    with pytest.raises(ValueError, match=r"truth_faces must have one label per face of the mesh \(4 faces\), got 3"):
        metric(TETRAHEDRON, [0, 0, 1], good)
    with pytest.raises(ValueError, match=r"predicted_faces must have one label per face .* got 6 labels"):
        metric(TETRAHEDRON, good, [0] * 6)
    with pytest.raises(TypeError, match="predicted_faces must be integer labels"):
        metric(TETRAHEDRON, good, [0.0, 0.5, 1.0, 1.0])
    with pytest.raises(TypeError, match="truth_faces must be integer labels"):
        metric(TETRAHEDRON, np.array([True, False, True, True]), good)
    with pytest.raises(TypeError, match="truth_faces must be an array of integer labels"):
        metric(TETRAHEDRON, None, good)
    with pytest.raises(ValueError, match=r"truth_faces must be 1-D .* shape \(2, 2\)"):
        metric(TETRAHEDRON, [[0, 0], [1, 1]], good)
    with pytest.raises(ValueError, match=r"predicted_faces must be labels >= 0, got -1 on 2 face"):
        metric(TETRAHEDRON, good, [0, -1, -1, 1])
    with pytest.raises(TypeError, match="mesh must be a geodesic_tda.Mesh"):
        metric(42, good, good)


def test_labels_of_another_mesh(human):
    import trimesh

    sphere = gt.as_mesh(trimesh.creation.icosphere(subdivisions=1))
    with pytest.raises(ValueError, match=r"\(80 faces\), got .* labels \(labels of another mesh"):
        segmentation_scores(sphere, human.face_labels, human.face_labels)
    with pytest.raises(ValueError, match="per-vertex labels"):
        rand_index_error(human, human.vertex_labels, human.face_labels)


def test_bad_options_and_zero_area():
    good = [0, 0, 1, 1]
    with pytest.raises(TypeError, match="connected must be True or False"):
        rand_index_error(TETRAHEDRON, good, good, connected="yes")
    with pytest.raises(TypeError, match="face_labels must be integer labels"):
        connected_segments(TETRAHEDRON, [0.5] * 4)
    flat = ([[0, 0, 0], [1, 0, 0], [2, 0, 0]], [[0, 1, 2], [0, 2, 1]])
    with pytest.raises(ValueError, match="zero area: the Hamming distance"):
        hamming_distance(flat, [0, 1], [0, 0])
    with pytest.raises(ValueError, match="zero area: the cut discrepancy"):
        cut_discrepancy(flat, [0, 1], [1, 0])
    # counts need no area
    assert rand_index_error(flat, [0, 1], [0, 0]) == 1.0


# ---------------------------------------------------------------------------------------------
# a real mesh
# ---------------------------------------------------------------------------------------------
def test_psb_label_file_against_itself():
    from geodesic_tda.datasets import load_labeled_psb

    if not (PSB_ROOT / "Human").is_dir():
        pytest.skip(f"Labeled PSB data not found under {PSB_ROOT}")
    lm = load_labeled_psb(PSB_ROOT, "Human", ids=[1])[0]
    s = segmentation_scores(lm, lm.face_labels, lm.face_labels)
    assert (s.rand_index_error, s.hamming_distance, s.missing_rate, s.false_alarm_rate,
            s.gce, s.lce, s.cut_discrepancy) == (0, 0, 0, 0, 0, 0, 0)
    # the two arms, legs, hands and feet share labels but are separate segments
    assert s.n_truth_segments > lm.n_parts
    # a slightly moved boundary: small errors, and ordered as their definitions say
    pred = vertex_to_face_labels(lm, lm.vertex_labels)
    e = segmentation_scores(lm, lm.face_labels, pred)
    assert 0 < e.rand_index_error < 0.05 and 0 < e.cut_discrepancy < 0.05
    assert 0 <= e.lce <= e.gce < 0.05
