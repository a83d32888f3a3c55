"""VertexSegmenter, signatures/normalization, PersistentPoints and smoothing.

References: brute-force loops (PersistentPoints), scipy.sparse.csgraph.dijkstra
(geodesic diameter), the engine's own diagrams (normalization is a division),
and accuracy on held-out procedural humanoids.
"""

from __future__ import annotations

import numpy as np
import pytest
from reference import vertex_areas as reference_vertex_areas
from reference import vertex_folds, weighted_profile
from scipy.sparse.csgraph import dijkstra
from sklearn.base import clone
from sklearn.ensemble import ExtraTreesClassifier
from sklearn.model_selection import GridSearchCV, KFold
from sklearn.neighbors import KNeighborsClassifier
from sklearn.pipeline import make_pipeline
from strategies import strip

import geodesic_tda as gt
from geodesic_tda.datasets import make_humanoid_dataset
from geodesic_tda.persistence import MeshGraph
from geodesic_tda.segmentation import (
    PersistentPoints,
    VertexSegmenter,
    assign_branches,
    assign_regions,
    branch_counts,
    branch_layout_model,
    cotangent_laplacian,
    crease_strength,
    face_vote,
    heat_features,
    mesh_scale,
    neighbourhood_features,
    region_counts,
    remove_islands,
    signatures,
    smooth_probabilities,
)
from geodesic_tda.vectorize import DiagramSelector, Silhouette


@pytest.fixture(scope="module")
def humans():
    return make_humanoid_dataset(3, n_vertices=1500, seed=5)


def fast(**kw):
    kw.setdefault("classifier", ExtraTreesClassifier(60, random_state=0))
    kw.setdefault("train_size", 400)
    kw.setdefault("random_state", 0)
    kw.setdefault("n_jobs", 1)
    return VertexSegmenter(**kw)


# -- normalization -----------------------------------------------------------------------------
def test_mesh_scale_area_and_diameter(humans):
    lm = humans[0]
    assert mesh_scale(lm, "area") == pytest.approx(np.sqrt(lm.mesh.area()))
    assert mesh_scale(lm, "none") == 1.0
    g = MeshGraph(lm.mesh)
    ecc = dijkstra(g.to_scipy(), indices=np.arange(0, lm.n_vertices, 7)).max(axis=1)
    diam = mesh_scale(g, "diameter")
    assert diam <= ecc.max() * (1 + 1e-12) or diam <= dijkstra(g.to_scipy()).max()
    assert diam >= 0.99 * ecc.max()  # farthest-point sweeps are near the true diameter


@pytest.mark.parametrize("normalize", ["area", "diameter"])
def test_signatures_are_scale_invariant(humans, normalize):
    lm = humans[1]
    bp = [0, 10, 200]
    a = signatures(lm, bp, normalize=normalize)
    b = signatures((lm.vertices * 3.5, lm.faces), bp, normalize=normalize)
    assert np.array_equal(a.offsets, b.offsets)
    assert np.allclose(a.pairs, b.pairs)
    raw = MeshGraph(lm.mesh).diagrams(bp)
    assert np.allclose(a.pairs * a.metadata["scale"], raw.pairs)
    assert a.metadata["normalize"] == normalize


def test_normalize_errors(humans):
    with pytest.raises(ValueError, match="normalize must be one of"):
        mesh_scale(humans[0], "volume")
    with pytest.raises(ValueError, match="normalize must be one of"):
        VertexSegmenter(normalize="volume").fit(humans[:1])


# -- PersistentPoints --------------------------------------------------------------------------
def _points_brute(d, K, E):
    ess = sorted(b for b, t in d if not np.isfinite(t))
    fin = [(b, t) for b, t in d if np.isfinite(t)]
    fin = sorted(fin, key=lambda p: -(p[1] - p[0]))  # stable: ties in input order
    row = [ess[i] if i < len(ess) else 0.0 for i in range(E)]
    for i in range(K):
        row += list(fin[i]) if i < len(fin) else [0.0, 0.0]
    return row


def test_persistent_points_vs_brute_force():
    rng = np.random.default_rng(0)
    diags = []
    for m in [0, 1, 3, 12, 30]:
        b = -rng.uniform(1, 5, m)
        d = b + rng.uniform(0, 1, m)
        pts = np.column_stack([b, d])
        if m:
            pts = np.vstack([[-6.0, np.inf], pts])
        diags.append(pts)
    ds = gt.DiagramSet.from_list(diags)
    for K, E in [(1, 1), (5, 0), (20, 2)]:
        got = PersistentPoints(n_points=K, n_essential=E).fit_transform(ds)
        want = np.array([_points_brute(d, K, E) for d in diags])
        assert np.allclose(got, want)
    rel = PersistentPoints(n_points=3, relative=True).fit_transform(ds)
    assert rel.shape == (5, 14)
    assert np.allclose(rel[1:, 7:] * 6.0, rel[1:, :7])


def test_persistent_points_errors():
    with pytest.raises(ValueError, match="n_points must be an int >= 1"):
        PersistentPoints(n_points=0).fit([np.zeros((0, 2))])
    with pytest.raises(TypeError, match="relative must be True or False"):
        PersistentPoints(relative="yes").fit([np.zeros((0, 2))])
    with pytest.raises(TypeError, match="expected a DiagramSet"):
        PersistentPoints().fit(3)


# -- smoothing ---------------------------------------------------------------------------------
@pytest.mark.parametrize("method,strength", [("vote", 0.9), ("crf", 1.0)])
def test_smoothing_repairs_noisy_predictions(humans, method, strength):
    lm = humans[0]
    y = lm.vertex_labels
    rng = np.random.default_rng(1)
    noisy = y.copy()
    flip = rng.random(y.size) < 0.25
    noisy[flip] = rng.integers(0, lm.n_parts, flip.sum())
    P = np.full((y.size, lm.n_parts), 0.1)
    P[np.arange(y.size), noisy] = 0.6
    P /= P.sum(axis=1, keepdims=True)
    before = (P.argmax(1) == y).mean()
    Q = smooth_probabilities(lm, P, method=method, n_iter=20, strength=strength)
    assert np.allclose(Q.sum(axis=1), 1.0)
    after = (Q.argmax(1) == y).mean()
    assert after >= before + 0.1, (before, after)
    assert np.array_equal(smooth_probabilities(lm, P, method="none").argmax(1), P.argmax(1))


def test_smoothing_errors(humans):
    P = np.ones((humans[0].n_vertices, 3)) / 3
    with pytest.raises(ValueError, match="proba must have shape"):
        smooth_probabilities(humans[0], P[:-1])
    with pytest.raises(ValueError, match="method must be one of"):
        smooth_probabilities(humans[0], P, method="gaussian")
    with pytest.raises(ValueError, match=r"strength must be in \[0, 1\)"):
        smooth_probabilities(humans[0], P, strength=1.0)
    with pytest.raises(ValueError, match="n_iter must be an int >= 0"):
        smooth_probabilities(humans[0], P, n_iter=-1)


def _nx_islands(mesh, labels):
    """Label islands by networkx (the independent reference): list of vertex sets."""
    import networkx as nx

    g = nx.Graph()
    g.add_nodes_from(range(labels.size))
    e = MeshGraph(getattr(mesh, "mesh", mesh)).edges
    g.add_edges_from(map(tuple, e[labels[e[:, 0]] == labels[e[:, 1]]]))
    return [set(c) for c in nx.connected_components(g)]


def test_remove_islands_against_networkx(humans):
    lm = humans[0]
    rng = np.random.default_rng(3)
    noisy = 10 * lm.vertex_labels + 3  # labels need not be 0..c-1
    flip = rng.random(noisy.size) < 0.2
    noisy[flip] = 10 * rng.integers(0, lm.n_parts, flip.sum()) + 3
    threshold = 0.01 * lm.n_vertices
    out = remove_islands(lm, noisy, 0.01, max_rounds=50)
    assert out.dtype == np.int64 and set(np.unique(out)) <= set(np.unique(noisy))
    before = _nx_islands(lm, noisy)
    big = [c for c in before if len(c) >= threshold]
    assert big, "the test needs large islands"
    for c in big:  # large islands only grow
        idx = np.fromiter(c, dtype=np.int64)
        assert np.all(out[idx] == noisy[idx])
    after = _nx_islands(lm, out)
    assert all(len(c) >= threshold for c in after), sorted(len(c) for c in after)[:5]
    assert (out == 10 * lm.vertex_labels + 3).mean() > (noisy == 10 * lm.vertex_labels + 3).mean() + 0.1
    assert np.array_equal(remove_islands(lm, out, 0.01), out)  # nothing left to remove
    assert np.array_equal(remove_islands(lm, noisy, 0.0), noisy)


def test_region_counts_against_networkx(humans):
    lm = humans[0]
    rng = np.random.default_rng(5)
    lab = lm.vertex_labels.copy()
    flip = rng.random(lab.size) < 0.05
    lab[flip] = rng.integers(-1, lm.n_parts, flip.sum())
    expected = np.zeros(lm.n_parts, dtype=np.int64)
    for c in _nx_islands(lm, lab):
        v = next(iter(c))
        if len(c) >= 0.01 * lm.n_vertices and lab[v] >= 0:
            expected[lab[v]] += 1
    np.testing.assert_array_equal(region_counts(lm, lab, lm.n_parts), expected)
    with pytest.raises(ValueError, match=r"labels must lie in \[-1, 2\)"):
        region_counts(lm, lab, 2)


def _assignment_cost(size, cost, labels_of_regions, counts, penalty):
    """Cost of giving region r the label labels_of_regions[r]: the sum of its costs, plus the
    penalty on the smallest regions of each label beyond its count (the cheapest overflow)."""
    total = cost[np.arange(len(size)), labels_of_regions].sum()
    for c, cap in enumerate(counts):
        sizes = np.sort(size[labels_of_regions == c])
        total += penalty * sizes[: max(0, sizes.size - cap)].sum()
    return total


@pytest.mark.parametrize("seed", [1, 3, 6, 8, 11, 17])  # seeds whose optimum is not the argmax
def test_assign_regions_is_the_cheapest_assignment(seed):
    # brute force over every labelling of the regions of a small grid
    import itertools

    rng = np.random.default_rng(seed)
    n = 7
    v = [[i, j, 0.0] for i in range(n) for j in range(n)]
    f = [[i * n + j, (i + 1) * n + j, i * n + j + 1] for i in range(n - 1) for j in range(n - 1)] + \
        [[i * n + j + 1, (i + 1) * n + j, (i + 1) * n + j + 1] for i in range(n - 1) for j in range(n - 1)]
    # a 3 x 3 patchwork of blocks, each with its own probabilities: at most 9 regions
    block = np.array([min(i * 3 // n, 2) * 3 + min(j * 3 // n, 2) for i in range(n) for j in range(n)])
    P = rng.dirichlet(np.ones(3), 9)[block]
    counts = rng.integers(0, 2, 3)
    graph = MeshGraph(np.array(v), np.array(f))
    got = assign_regions(graph, P, counts, penalty=1.5)
    lab = P.argmax(axis=1)
    edges = graph.edges
    same = edges[lab[edges[:, 0]] == lab[edges[:, 1]]]
    import networkx as nx

    G = nx.Graph()
    G.add_nodes_from(range(n * n))
    G.add_edges_from(same.tolist())
    regions = [np.fromiter(c, dtype=np.int64) for c in nx.connected_components(G)]
    assert len(regions) <= 9
    for idx in regions:
        assert np.unique(got[idx]).size == 1  # whole regions are relabelled
    size = np.array([len(idx) for idx in regions], dtype=np.float64)
    cost = np.array([-np.log(P[idx]).sum(axis=0) for idx in regions])
    best = min(_assignment_cost(size, cost, np.array(a), counts, 1.5)
               for a in itertools.product(range(3), repeat=len(regions)))
    ours = _assignment_cost(size, cost, np.array([got[idx[0]] for idx in regions]), counts, 1.5)
    assert ours == pytest.approx(best, rel=1e-12)
    assert not np.array_equal(got, lab)  # these seeds need a relabelling: the test can fail


def test_assign_regions_errors(humans):
    lm = humans[0]
    P = np.full((lm.n_vertices, 3), 1 / 3)
    with pytest.raises(ValueError, match="counts must be 3 ints >= 0"):
        assign_regions(lm, P, [1, 1])
    with pytest.raises(ValueError, match="counts must be 3 ints >= 0"):
        assign_regions(lm, P, [1, -1, 1])
    with pytest.raises(ValueError, match="penalty must be a number >= 0"):
        assign_regions(lm, P, [1, 1, 1], penalty=-1)
    with pytest.raises(ValueError, match=r"proba must have shape \(n_vertices, n_classes\)"):
        assign_regions(lm, P[:5], [1, 1, 1])


def test_segmenter_assign_regions(humans):
    seg = fast(assign_regions=True).fit(humans[:2])
    expected = np.floor(np.median([region_counts(lm, lm.vertex_labels, lm.n_parts) for lm in humans[:2]],
                                  axis=0) + 0.5)
    np.testing.assert_array_equal(seg.region_counts_, expected)
    P = seg.predict_proba(humans[2])
    pred = seg.predict(humans[2])
    np.testing.assert_array_equal(pred, seg.classes_[P.argmax(axis=1)])
    np.testing.assert_allclose(P.sum(axis=1), 1.0)
    # the relabelling, applied to the probabilities without it, gives the same labels
    plain = fast().fit(humans[:2])
    Q = plain.predict_proba(humans[2])
    np.testing.assert_array_equal(seg.classes_[assign_regions(humans[2], Q, seg.region_counts_)], pred)
    b = fast(assign_regions=True).fit_signatures([signatures(m) for m in humans[:2]],
                                                 [m.vertex_labels for m in humans[:2]], humans[:2])
    np.testing.assert_array_equal(b.region_counts_, seg.region_counts_)
    with pytest.raises(TypeError, match="assign_regions must be True or False"):
        fast(assign_regions="yes").fit(humans[:2])
    with pytest.raises(ValueError, match="assign_regions=True counts part regions on each mesh"):
        fast(neighbourhood=(), distance_profile=0, local_shape=False, global_frame=False,
             assign_regions=True).fit_signatures([signatures(humans[0])], [humans[0].vertex_labels])


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_face_vote_against_a_loop(humans, seed):
    # the definition, one face and one vertex at a time, on smooth random probabilities
    lm = humans[seed]
    rng = np.random.default_rng(seed)
    g = MeshGraph(lm.mesh)
    P = smooth_probabilities(g, rng.dirichlet(np.ones(4), lm.n_vertices), n_iter=5, strength=0.8)
    V, F = lm.vertices, lm.faces
    face_label = [int(np.argmax(P[f].mean(axis=0))) for f in F]
    area = [0.5 * np.linalg.norm(np.cross(V[f[1]] - V[f[0]], V[f[2]] - V[f[0]])) for f in F]
    total = np.zeros((lm.n_vertices, 4))
    for f, c, a in zip(F, face_label, area):
        for v in f:
            total[v, c] += a
    expected = total.argmax(axis=1)
    got = face_vote(lm, P)
    np.testing.assert_array_equal(got, expected)
    changed = np.flatnonzero(got != P.argmax(axis=1))
    assert changed.size > 0  # the test can fail: the rule moves vertices here
    # only vertices on a boundary of the argmax labelling move
    lab = P.argmax(axis=1)
    e = g.edges
    border = np.unique(e[lab[e[:, 0]] != lab[e[:, 1]]])
    assert np.isin(changed, border).all()
    # a constant labelling stays
    Q = np.tile([0.1, 0.7, 0.2], (lm.n_vertices, 1))
    assert (face_vote(g, Q) == 1).all()


def test_face_vote_errors_and_isolated_vertices(humans):
    with pytest.raises(ValueError, match=r"proba must have shape \(n_vertices, n_classes\)"):
        face_vote(humans[0], np.ones((3, 2)))
    # vertex 3 is in no face: it keeps its own argmax
    v = [[0, 0, 0], [1, 0, 0], [0, 1, 0], [5, 5, 5]]
    with pytest.warns(gt.persistence.SeveralComponentsWarning):
        graph = MeshGraph(gt.Mesh(v, [[0, 1, 2]]))
    P = np.array([[0.9, 0.1], [0.8, 0.2], [0.3, 0.7], [0.2, 0.8]])
    assert face_vote(graph, P).tolist() == [0, 0, 0, 1]


def test_segmenter_face_vote(humans):
    seg = fast(face_vote=True).fit(humans[:2])
    P = seg.predict_proba(humans[2])
    pred = seg.predict(humans[2])
    np.testing.assert_array_equal(pred, seg.classes_[P.argmax(axis=1)])
    # the rule, applied to the probabilities without it, gives the same labels
    Q = fast(face_vote=False).fit(humans[:2]).predict_proba(humans[2])
    np.testing.assert_array_equal(pred, seg.classes_[face_vote(humans[2], Q)])
    assert np.allclose(np.sort(P, axis=1), np.sort(Q, axis=1))  # moved rows only swap two entries
    with pytest.raises(TypeError, match="face_vote must be True or False"):
        fast(face_vote=1).fit(humans[:2])


def test_align_frame_training_signs_are_a_consensus(humans):
    seg = fast(align_frame=True).fit(humans)
    cols = seg._frame_columns(seg.n_features_)
    assert cols.shape == (3, 3) and (cols[:, 1:] - cols[:, :-1] == seg.n_features_ // 3).all()
    patterns = [np.array([a, b, c]) for a in (1, -1) for b in (1, -1) for c in (1, -1)]
    cents = []
    for lm, idx, s in zip(humans, seg.train_vertices_, seg.frame_signs_):
        graph = MeshGraph(lm.mesh)
        frame = gt.shape.frame_features(graph, idx, scale=mesh_scale(graph, "diameter"))[:, :3]
        y = lm.vertex_labels[idx]
        c = np.array([frame[y == k].mean(axis=0) for k in seg.frame_classes_])
        cents.append((c, s))
    ref = np.mean([s * c for c, s in cents], axis=0)
    np.testing.assert_allclose(seg.frame_reference_, ref, atol=1e-12)
    for c, s in cents:  # each mesh's pattern is the nearest of the 8 to the mean (brute force)
        cost = [np.sum((p * c - ref) ** 2) for p in patterns]
        assert np.sum((s * c - ref) ** 2) == pytest.approx(min(cost), abs=1e-15)


def test_align_frame_undoes_flipped_axes(humans):
    seg = fast(align_frame=True).fit(humans[:2])
    graph = MeshGraph(humans[2].mesh)
    ds, columns = seg._signatures(graph)
    X = seg._features(ds, graph, columns)
    cols = seg._frame_columns(X.shape[1])
    base = seg._probabilities(X)
    plain = seg.classifier_.predict_proba(X)
    for pattern in ([1, 1, -1], [-1, 1, 1], [-1, -1, 1], [-1, -1, -1]):
        Y = X.copy()
        flip = cols[np.array(pattern) < 0].ravel()
        Y[:, flip] = -Y[:, flip]
        assert not np.allclose(seg.classifier_.predict_proba(Y), plain)  # the flip matters
        np.testing.assert_array_equal(seg._probabilities(Y), base)
    with pytest.raises(ValueError, match="align_frame=True orients the frame coordinates of global_frame"):
        fast(align_frame=True, global_frame=False).fit(humans[:2])
    with pytest.raises(TypeError, match="align_frame must be True or False"):
        fast(align_frame="yes").fit(humans[:2])


def test_branch_counts_and_assignment_brute_force(humans):
    import itertools

    from geodesic_tda.branches import branch_of

    lm = humans[0]
    g = MeshGraph(lm.mesh)
    branch = branch_of(g)
    k = int(branch.max()) + 1
    assert k == 5  # head, two arms, two legs
    counts, purity = branch_counts(g, lm.vertex_labels, lm.n_parts)
    table = np.array([np.bincount(lm.vertex_labels[branch == b], minlength=lm.n_parts) for b in range(k)])
    np.testing.assert_array_equal(counts, np.bincount(table.argmax(axis=1), minlength=lm.n_parts))
    assert purity == pytest.approx(table.max(axis=1).sum() / table.sum())
    assert 0.3 < purity < 0.8  # limbs hold several parts
    # the assignment: brute force over every labelling of the 5 branches with 3 labels
    rng = np.random.default_rng(4)
    P = rng.dirichlet(np.ones(3), lm.n_vertices)
    cap = np.array([1, 2, 0])
    got = assign_branches(g, P, cap, penalty=1.5)
    trunk = branch < 0
    np.testing.assert_array_equal(got[trunk], P[trunk].argmax(axis=1))
    size = np.bincount(branch[~trunk], minlength=k).astype(float)
    cost = np.array([-np.log(P[branch == b]).sum(axis=0) for b in range(k)])
    best = min(_assignment_cost(size, cost, np.array(a), cap, 1.5) for a in itertools.product(range(3), repeat=k))
    mine = np.array([got[branch == b][0] for b in range(k)])
    for b in range(k):
        assert np.unique(got[branch == b]).size == 1
    assert _assignment_cost(size, cost, mine, cap, 1.5) == pytest.approx(best, rel=1e-12)
    with pytest.raises(ValueError, match="counts must be 3 ints >= 0"):
        assign_branches(g, P, [1, 1])
    with pytest.raises(ValueError, match=r"labels must lie in \[-1, 2\)"):
        branch_counts(g, lm.vertex_labels, 2)


def _layout_cost(size, cost, labels_of_branches, counts, penalty, dist, mean, std, weight):
    """The assignment's cost plus the layout term, pair by pair."""
    total = _assignment_cost(size, cost, labels_of_branches, counts, penalty)
    k = len(size)
    for i in range(k):
        for j in range(i + 1, k):
            a, b = labels_of_branches[i], labels_of_branches[j]
            z = (dist[i, j] - mean[a, b]) / std[a, b] if np.isfinite(mean[a, b]) else 3.0
            total += weight * size.mean() * np.log1p(z * z / 2)
    return total


def test_branch_layout_model_brute_force(humans):
    import itertools

    from geodesic_tda.branches import branch_layout

    rng = np.random.default_rng(2)
    ys = [rng.integers(0, 4, lm.n_vertices) for lm in humans]
    ys[0][:50] = -1
    got = branch_layout_model(humans, ys, 4, spread=0.1)
    values = {}
    for lm, y in zip(humans, ys):
        branch, dist = branch_layout(lm)
        major = [np.bincount(y[(branch == b) & (y >= 0)], minlength=4).argmax() for b in range(branch.max() + 1)]
        for i, j in itertools.combinations(range(len(major)), 2):
            values.setdefault(tuple(sorted((major[i], major[j]))), []).append(dist[i, j])
    for a in range(4):
        for b in range(4):
            v = values.get(tuple(sorted((a, b))))
            if v is None:
                assert np.isnan(got[:, a, b]).all()
            else:
                assert got[0, a, b] == pytest.approx(np.mean(v), rel=1e-12)
                assert got[1, a, b] == pytest.approx(max(np.std(v), 0.1 * np.mean(v)), rel=1e-9)
    np.testing.assert_array_equal(got, got.transpose(0, 2, 1))
    with pytest.raises(ValueError, match="spread must be a number > 0"):
        branch_layout_model(humans, ys, 4, spread=0)
    with pytest.raises(ValueError, match="same length"):
        branch_layout_model(humans, ys[:2], 4)


def test_assign_branches_with_layout_brute_force(humans):
    import itertools

    from geodesic_tda.branches import branch_layout

    lm = humans[0]
    g = MeshGraph(lm.mesh)
    branch, dist = branch_layout(g)
    k = int(branch.max()) + 1
    size = np.bincount(branch[branch >= 0], minlength=k).astype(float)
    rng = np.random.default_rng(7)
    n_classes = 4
    mean = np.abs(rng.normal(1.0, 0.4, (n_classes, n_classes)))
    mean = (mean + mean.T) / 2
    mean[0, 3] = mean[3, 0] = np.nan  # a pair never seen
    std = np.where(np.isfinite(mean), 0.2, np.nan)
    layout = np.stack([mean, std])
    cap = np.array([2, 1, 1, 1])
    for seed in range(4):
        P = np.random.default_rng(seed).dirichlet(np.ones(n_classes), lm.n_vertices)
        cost = np.array([-np.log(P[branch == b]).sum(axis=0) for b in range(k)])
        for weight in (0.05, 1.0):
            got = assign_branches(g, P, cap, layout=layout, layout_weight=weight, penalty=1.5)
            mine = np.array([got[branch == b][0] for b in range(k)])
            for b in range(k):
                assert np.unique(got[branch == b]).size == 1
            np.testing.assert_array_equal(got[branch < 0], P[branch < 0].argmax(axis=1))
            every = [_layout_cost(size, cost, np.array(a), cap, 1.5, dist, mean, std, weight)
                     for a in itertools.product(range(n_classes), repeat=k)]  # 4 ** 5: exact search
            assert _layout_cost(size, cost, mine, cap, 1.5, dist, mean, std, weight) == pytest.approx(min(every), rel=1e-12)
        # no weight: the plain assignment
        np.testing.assert_array_equal(assign_branches(g, P, cap, layout=layout, layout_weight=0.0),
                                      assign_branches(g, P, cap))
    # a strong layout overrules the probabilities: the true labels' layout against swapped probabilities
    y = np.where(branch >= 0, branch % n_classes, 0)
    truth = branch_layout_model([g], [y], n_classes)
    P = np.full((lm.n_vertices, n_classes), 0.1)
    P[np.arange(lm.n_vertices), y] = 0.7
    swap = np.array([0, 2, 1, 3])  # branches of labels 1 and 2 look like each other's
    P[branch >= 0] = P[branch >= 0][:, swap]
    free = np.array([k, k, k, k])
    assert (assign_branches(g, P, free)[branch >= 0] == swap[y[branch >= 0]]).all()
    fixed = assign_branches(g, P, free, layout=truth, layout_weight=50.0)
    assert (fixed[branch >= 0] == y[branch >= 0]).all()
    # beyond the search budget (here one candidate per branch): never worse than the plain assignment
    from geodesic_tda.segmentation import _assign_groups_from_cost, _labelling_cost, _layout_search

    cost = np.array([-np.log(P[branch == b]).sum(axis=0) for b in range(k)])
    small = _layout_search(cost, size, cap, 1.5, dist, layout, 1.0, budget=1)
    plain = _assign_groups_from_cost(cost, size, cap, 1.5)
    both = _labelling_cost(np.vstack([small, plain]), cost, size, cap, 1.5, dist, layout, 1.0)
    assert both[0] <= both[1]
    with pytest.raises(ValueError, match=r"layout must be a \(2, 4, 4\) array"):
        assign_branches(g, P, free, layout=np.ones((4, 4)))
    with pytest.raises(ValueError, match="standard deviations > 0"):
        assign_branches(g, P, free, layout=np.stack([mean, np.zeros((4, 4))]))
    with pytest.raises(ValueError, match="layout_weight must be a finite number >= 0"):
        assign_branches(g, P, free, layout=layout, layout_weight=-1.0)


def test_segmenter_assign_branches(humans):
    seg = fast(assign_branches=True).fit(humans[:2])
    expected = [branch_counts(lm, lm.vertex_labels, lm.n_parts) for lm in humans[:2]]
    np.testing.assert_array_equal(seg.branch_counts_, np.floor(np.median([c for c, _ in expected], axis=0) + 0.5))
    assert seg.branch_purity_ == pytest.approx(np.mean([p for _, p in expected]))
    # bodies' branches hold several parts: below the purity bar, nothing changes
    assert seg.branch_purity_ < gt.segmentation.BRANCH_PURITY
    plain = fast().fit(humans[:2])
    np.testing.assert_array_equal(seg.predict_proba(humans[2]), plain.predict_proba(humans[2]))
    # labels where every branch is one part (head, arms, legs; trunk the torso): it acts
    lm = humans[2]
    g = MeshGraph(lm.mesh)

    def whole_branches(m):
        b = gt.branches.branch_of(m)
        return np.where(b >= 0, 1 + b % 2, 0)  # trunk 0, branches alternately 1 and 2

    ys = [whole_branches(m) for m in humans[:2]]
    seg = fast(assign_branches=True, smoothing="none", min_island=0.0, face_vote=False, assign_regions=False).fit(humans[:2], ys)
    assert seg.branch_purity_ == 1.0
    P = seg.predict_proba(g)
    pred = seg.predict(g)
    np.testing.assert_array_equal(pred, seg.classes_[P.argmax(axis=1)])
    np.testing.assert_allclose(P.sum(axis=1), 1.0)
    branch = gt.branches.branch_of(g)
    for b in range(branch.max() + 1):  # one label per branch (no smoothing to blur its base)
        assert np.unique(pred[branch == b]).size == 1
    P0 = fast(smoothing="none", min_island=0.0, face_vote=False, assign_branches=False,
              assign_regions=False).fit(humans[:2], ys).predict_proba(g)
    from geodesic_tda.segmentation import attach_branch_parts

    def expected(model, **kw):  # the assignment, then the regions detached from their branches
        lab = assign_branches(g, P0, model.branch_counts_, **kw)
        own = np.array([lab[branch == b][0] for b in range(branch.max() + 1)])
        return model.classes_[attach_branch_parts(g, lab, branch, own)]

    np.testing.assert_array_equal(pred, expected(seg, layout=seg.branch_layout_, layout_weight=0.2))
    np.testing.assert_array_equal(seg.branch_layout_, branch_layout_model(humans[:2], ys, 3))
    off = fast(assign_branches=True, smoothing="none", min_island=0.0, face_vote=False, assign_regions=False,
               branch_layout=0).fit(humans[:2], ys)
    np.testing.assert_array_equal(off.predict(g), expected(off))
    for bad in (-0.5, np.inf, "0.2", True):
        with pytest.raises(ValueError, match="branch_layout must be a finite number >= 0"):
            fast(branch_layout=bad).fit(humans[:2])
    with pytest.raises(TypeError, match="assign_branches must be True or False"):
        fast(assign_branches=1).fit(humans[:2])
    with pytest.raises(ValueError, match="assign_branches=True counts the parts of each mesh's branches"):
        fast(neighbourhood=(), distance_profile=0, local_shape=False, global_frame=False, assign_regions=False,
             assign_branches=True).fit_signatures([signatures(humans[0])], [humans[0].vertex_labels])


def test_remove_islands_keeps_a_lone_component():
    # a strip of 10 vertices with one outlier, and a separate triangle (a whole mesh component)
    v = [[i, j, 0] for i in range(5) for j in range(2)] + [[9, 0, 0], [10, 0, 0], [9, 1, 0]]
    f = [[2 * i, 2 * i + 2, 2 * i + 1] for i in range(4)] + \
        [[2 * i + 1, 2 * i + 2, 2 * i + 3] for i in range(4)] + [[10, 11, 12]]
    y = [0, 0, 0, 0, 0, 1, 0, 0, 0, 0, 2, 2, 2]
    with pytest.warns(gt.persistence.SeveralComponentsWarning):
        graph = MeshGraph(gt.Mesh(v, f))
    assert remove_islands(graph, y, 0.3).tolist() == [0] * 10 + [2, 2, 2]


def test_remove_islands_errors(humans):
    lm = humans[0]
    y = lm.vertex_labels
    with pytest.raises(ValueError, match=rf"one label per vertex, shape \({lm.n_vertices},\), got shape"):
        remove_islands(lm, y[:-1])
    with pytest.raises(TypeError, match="labels must be integer vertex labels"):
        remove_islands(lm, y + 0.5)
    with pytest.raises(ValueError, match=r"min_size must be a fraction of the vertex count in \[0, 1\)"):
        remove_islands(lm, y, 1.0)
    with pytest.raises(ValueError, match="min_size must be a fraction"):
        remove_islands(lm, y, -0.1)
    with pytest.raises(ValueError, match="max_rounds must be an int >= 0"):
        remove_islands(lm, y, 0.01, max_rounds=-1)


# -- the segmenter -----------------------------------------------------------------------------
def test_fit_predict_held_out_humanoid(humans):
    train, test = humans[:2], humans[2]
    seg = fast().fit(train)
    assert [t.size for t in seg.train_vertices_] == [400, 400]  # only these got signatures
    P = seg.predict_proba(test)
    assert P.shape == (test.n_vertices, seg.classes_.size)
    assert np.allclose(P.sum(axis=1), 1.0)
    pred = seg.predict(test)
    assert pred.shape == (test.n_vertices,)
    acc = (pred == test.vertex_labels).mean()
    assert acc > 0.7, acc  # chance (largest part) is about 0.3
    assert seg.score([test]) == pytest.approx(acc)
    assert isinstance(seg.predict([test, test]), list)


@pytest.mark.parametrize("neighbourhood", [(), (2, 5)])
def test_fit_equals_fit_signatures(humans, neighbourhood):
    a = fast(smoothing="none", neighbourhood=neighbourhood).fit(humans[:2])
    sigs = [signatures(lm) for lm in humans[:2]]
    b = fast(smoothing="none", neighbourhood=neighbourhood).fit_signatures(
        sigs, [lm.vertex_labels for lm in humans[:2]], humans[:2])
    for u, v in zip(a.train_vertices_, b.train_vertices_):
        assert np.array_equal(u, v)
    s = signatures(humans[2])
    assert np.allclose(a.predict_proba(humans[2]), b.predict_proba_signatures(s, humans[2]))
    # 21 points + 5 x 50 landscape values, then 20 quantiles and the mean of the distances,
    # then the 22 local shape columns and the 4 of the principal frame
    assert a.n_features_ == (271 + 21 + 22 + 4) * (1 + len(neighbourhood))


@pytest.mark.parametrize("neighbourhood,weights", [((), "area"), ((2, 5), "area"), ((2, 5), None)])
def test_distance_profile_features(humans, neighbourhood, weights):
    # the profile columns are the SciPy distances' quantiles and mean over the diameter, each
    # vertex counting with its area (the default) or once
    lm = humans[0]
    kw = dict(smoothing="none", neighbourhood=neighbourhood, distance_profile=4, profile_weights=weights)
    seg = fast(**kw).fit(humans[:2])
    assert seg.n_features_ == (271 + 5 + 22 + 4) * (1 + len(neighbourhood))
    graph = MeshGraph(lm.mesh)
    sig = signatures(graph)
    d = dijkstra(graph.to_scipy(), indices=np.arange(0, graph.n_vertices, 97)) / mesh_scale(lm)
    levels = [0.25, 0.5, 0.75, 1.0]
    if weights is None:
        expected = np.column_stack([np.quantile(d, levels, axis=1).T, d.mean(axis=1)])
    else:
        w = reference_vertex_areas(lm.mesh.vertices, lm.mesh.faces)
        expected = np.array([weighted_profile(row, w, levels) for row in d])
    got = seg._vectors(sig, graph)[::97, 271:276]
    np.testing.assert_allclose(got, expected, rtol=1e-12)
    b = fast(**kw).fit_signatures([signatures(m) for m in humans[:2]], [m.vertex_labels for m in humans[:2]],
                                  humans[:2])
    # fit/predict read the profiles off the diagrams' Dijkstra runs, fit_signatures and
    # predict_proba_signatures compute them apart: the same numbers
    np.testing.assert_array_equal(seg.predict_proba(humans[2]),
                                  b.predict_proba_signatures(signatures(humans[2]), humans[2]))
    assert (seg.predict(humans[2]) == humans[2].vertex_labels).mean() > 0.7


def test_area_profile_counts_stray_vertices_once(humans):
    # a vertex in no face has no area: it counts once, and the rest of the mesh as before
    lm = humans[0]
    seg = fast(smoothing="none", neighbourhood=()).fit(humans[:2])
    stray = gt.Mesh(np.vstack([lm.mesh.vertices, [[9.0, 9.0, 9.0]]]), lm.mesh.faces)
    with pytest.warns(UserWarning, match="component"):
        graph = MeshGraph(stray)
    X = seg._vectors(signatures(graph), graph)
    np.testing.assert_allclose(X[:-1], seg._vectors(signatures(lm), MeshGraph(lm.mesh)), rtol=1e-12)
    np.testing.assert_array_equal(X[-1, 271:292], 0.0)  # its own distances: all 0
    with pytest.raises(ValueError, match="profile_weights must be 'area' or None, got str 'volume'"):
        fast(profile_weights="volume").fit(humans[:1])


def _strip(xs):
    return gt.Mesh(*strip(xs))


def test_cotangent_laplacian_against_a_loop_over_the_angles(humans):
    lm = humans[0]
    V, F = lm.mesh.vertices, lm.mesh.faces
    n = lm.n_vertices
    L = np.zeros((n, n))
    for f in F:
        for k in range(3):
            i, j, o = f[k], f[(k + 1) % 3], f[(k + 2) % 3]
            a, b = V[i] - V[o], V[j] - V[o]
            angle = np.arccos(np.clip(a @ b / np.linalg.norm(a) / np.linalg.norm(b), -1, 1))
            w = 0.5 / np.tan(angle)
            L[i, j] -= w
            L[j, i] -= w
            L[i, i] += w
            L[j, j] += w
    got = cotangent_laplacian(lm).toarray()
    np.testing.assert_allclose(got, L, atol=1e-9)
    assert np.linalg.eigvalsh(got).min() > -1e-9  # positive semi-definite
    # the Dirichlet energy of a linear function on a flat strip: its gradient squared times the area
    strip = _strip(np.linspace(0, 2, 9))
    x = strip.vertices[:, 0]
    assert np.isclose(x @ (cotangent_laplacian(strip) @ x), 2.0)


def test_heat_features_against_a_dense_solve(humans):
    lm = humans[0]
    X = np.random.default_rng(0).normal(size=(lm.n_vertices, 3))
    D = mesh_scale(lm)
    got = heat_features(lm, X, (0.02, 0.1))
    M = np.diag(lm.mesh.vertex_areas())
    L = cotangent_laplacian(lm).toarray()
    want = [X] + [np.linalg.solve(M + (r * D) ** 2 / 2 * L, M @ X) for r in (0.02, 0.1)]
    np.testing.assert_allclose(got, np.hstack(want), rtol=1e-8, atol=1e-10)
    # heat is conserved: the area-weighted sum of each column stays
    m = lm.mesh.vertex_areas()
    np.testing.assert_allclose(m @ got[:, 3:6], m @ X, rtol=1e-9)
    # wider radii smooth more
    assert got[:, 6:].std(axis=0).max() < got[:, 3:6].std(axis=0).min() < X.std(axis=0).min()
    np.testing.assert_array_equal(heat_features(lm, X, ()), X)
    # radius 0.05 of twice the diameter is radius 0.1 of it
    np.testing.assert_allclose(heat_features(lm, X, (0.05,), scale=2 * D)[:, 3:],
                               np.linalg.solve(M + (0.1 * D) ** 2 / 2 * L, M @ X), rtol=1e-8, atol=1e-10)
    with pytest.raises(ValueError, match="one row per vertex"):
        heat_features(lm, X[:-1])
    with pytest.raises(ValueError, match=r"radii must be increasing numbers in \(0, 1\)"):
        heat_features(lm, X, (0.1, 0.05))
    with pytest.raises(ValueError, match=r"radii must be increasing numbers in \(0, 1\)"):
        heat_features(lm, X, (4, 16.5))
    with pytest.raises(TypeError, match="radii must be a tuple"):
        heat_features(lm, X, 0.1)
    with pytest.raises(ValueError, match="scale must be a finite number > 0"):
        heat_features(lm, X, (0.1,), scale=0.0)


def test_heat_features_see_the_surface_not_the_triangulation():
    # a strip meshed 5 times finer on its left half, and an even one: heat averages of the
    # same function at the same points agree; walk averages (a number of edges) do not
    uneven = _strip(np.r_[np.linspace(0, 1, 51), np.linspace(1, 2, 11)[1:]])
    even = _strip(np.linspace(0, 2, 21))
    points = [(x, 0.5) for x in (0.6, 0.8, 1.0, 1.2, 1.4)]

    def at(mesh, values):
        idx = [int(np.argmin(np.hypot(mesh.vertices[:, 0] - x, mesh.vertices[:, 1] - y))) for x, y in points]
        return values[idx]

    step = lambda m: (m.vertices[:, :1] > 1.0).astype(float)  # noqa: E731
    h_uneven = at(uneven, heat_features(uneven, step(uneven), (0.1,))[:, 1])
    h_even = at(even, heat_features(even, step(even), (0.1,))[:, 1])
    np.testing.assert_allclose(h_uneven, h_even, atol=0.05)
    assert h_even[0] < h_even[2] < h_even[4] and 0.02 < h_even[1] and h_even[3] < 0.98  # it spreads
    w_uneven = at(uneven, neighbourhood_features(uneven, step(uneven), (16,))[:, 1])
    w_even = at(even, neighbourhood_features(even, step(even), (16,))[:, 1])
    assert np.abs(w_uneven - w_even).max() > 0.1


def test_crease_strength_against_a_loop_over_the_edges(humans):
    lm = humans[0]
    V, F = lm.mesh.vertices, lm.mesh.faces
    D = mesh_scale(lm)
    M = np.diag(lm.mesh.vertex_areas())
    L = cotangent_laplacian(lm).toarray()
    for convex in (0.2, 1.0, 0.0):
        c = vertex_folds(V, F, convex)
        want = np.linalg.solve(M + (0.01 * D) ** 2 / 2 * L, M @ c)
        np.testing.assert_allclose(crease_strength(lm, radius=0.01, convex=convex), np.maximum(want, 0),
                                   rtol=1e-8, atol=1e-12)
    # the humanoid has concave creases (armpits, crotch, neck), and its convex folds weigh less
    assert vertex_folds(V, F, 0.0).max() > 0
    assert (crease_strength(lm, convex=0.2) <= crease_strength(lm, convex=1.0) + 1e-15).all()
    # the winding does not matter: all faces reversed, or some of them (then with convex=1, the
    # sign of the enclosed volume being changed)
    np.testing.assert_allclose(crease_strength((V, F[:, ::-1])), crease_strength(lm), rtol=1e-9, atol=1e-15)
    flip = np.random.default_rng(0).random(len(F)) < 0.2
    mixed = np.where(flip[:, None], F[:, ::-1], F)
    np.testing.assert_allclose(crease_strength((V, mixed), convex=1.0), crease_strength(lm, convex=1.0),
                               rtol=1e-9, atol=1e-15)
    np.testing.assert_allclose(crease_strength(lm, scale=2 * D, radius=0.005), crease_strength(lm, radius=0.01),
                               rtol=1e-9, atol=1e-15)


def test_crease_strength_of_a_convex_and_a_dented_sphere():
    import trimesh

    sphere = trimesh.creation.icosphere(3)
    V, F = np.array(sphere.vertices, dtype=np.float64), np.array(sphere.faces, dtype=np.int64)
    np.testing.assert_array_equal(crease_strength((V, F), convex=0.0), 0.0)  # no concave edge
    assert crease_strength((V, F), convex=1.0).min() > 0
    dent = int(np.argmax(V[:, 2]))
    V[dent] *= 0.7  # pushed in: the edges of its ring fold concavely
    c = crease_strength((V, F), convex=0.0)
    ring = np.unique(F[(F == dent).any(axis=1)])
    far = V[:, 2] < 0
    assert c[ring].min() > 100 * c[far].max()
    assert c[ring].min() > 100 * crease_strength((V, F[:, ::-1]), convex=0.0)[far].max()


def test_crease_strength_of_degenerate_faces(degenerate_mesh):
    # faces with a repeated corner, a duplicated face: every side that is no edge is skipped,
    # an edge with three faces counts no fold; the loop over the edges agrees
    V, F = degenerate_mesh.vertices, degenerate_mesh.faces
    D = mesh_scale(degenerate_mesh)
    M = np.diag(degenerate_mesh.vertex_areas())
    L = cotangent_laplacian(degenerate_mesh).toarray()
    for convex in (0.2, 1.0):
        want = np.linalg.solve(M + (0.01 * D) ** 2 / 2 * L, M @ vertex_folds(V, F, convex))
        np.testing.assert_allclose(crease_strength(degenerate_mesh, radius=0.01, convex=convex),
                                   np.maximum(want, 0), rtol=1e-8, atol=1e-12)
    # the last vertex repeated (its side's key would be past every edge's)
    last = gt.Mesh(V, np.vstack([F, [[3, 3, 1]]]))
    assert np.isfinite(crease_strength(last)).all()


def test_crease_strength_errors(humans):
    lm = humans[0]
    with pytest.raises(ValueError, match=r"convex must be a number in \[0, 1\], got float 1.5"):
        crease_strength(lm, convex=1.5)
    for radius in (2.0, 0.0, "0.1", True):
        with pytest.raises(ValueError, match=r"radius must be a number in \(0, 1\) \(a fraction of the scale\)"):
            crease_strength(lm, radius=radius)
    with pytest.raises(ValueError, match="scale must be a finite number > 0"):
        crease_strength(lm, scale=-1.0)
    P = np.full((lm.n_vertices, 2), 0.5)
    with pytest.raises(ValueError, match="crease must be a finite number >= 0, got float -1.0"):
        smooth_probabilities(lm, P, crease=-1.0)
    for bad in (np.inf, -0.5, "3", None):
        with pytest.raises(ValueError, match="smoothing_crease must be a finite number >= 0"):
            fast(smoothing_crease=bad).fit(humans[:1])


def test_smoothing_moves_a_boundary_onto_a_crease():
    # a strip folded up by 90 degrees at x = 2; the probabilities change a little off the fold:
    # with crease weights the smoothed boundary settles on the fold, without them it stays
    V, F = strip(np.linspace(0, 4, 41))
    x = V[:, 0].copy()
    V[:, 2], V[:, 0] = np.maximum(x - 2, 0), np.minimum(x, 2)
    for cut in (1.85, 2.25):
        P = np.where((x < cut)[:, None], [0.7, 0.3], [0.3, 0.7])
        start = lambda Q: x[Q.argmax(axis=1) == 1].min()  # noqa: E731
        assert np.isclose(start(smooth_probabilities((V, F), P)), cut + 0.05)
        assert start(smooth_probabilities((V, F), P, crease=3.0)) in (2.0, 2.1)
    # the weights by the definition: exp(-crease * c / mean c) on each edge, c its ends' mean
    g = MeshGraph(gt.Mesh(V, F))
    c = crease_strength(g)
    ce = 0.5 * (c[g.edges[:, 0]] + c[g.edges[:, 1]])
    w = np.exp(-3.0 * ce / ce[ce > 0].mean()) / g.edge_lengths
    W = np.zeros((len(V), len(V)))
    W[g.edges[:, 0], g.edges[:, 1]] = W[g.edges[:, 1], g.edges[:, 0]] = w
    W /= W.sum(axis=1, keepdims=True)
    Q = P.copy()
    for _ in range(20):
        Q = 0.1 * P + 0.9 * W @ Q
    np.testing.assert_allclose(smooth_probabilities(g, P, crease=3.0), Q / Q.sum(axis=1, keepdims=True),
                               rtol=1e-10)


def test_segmenter_heat_neighbourhood_columns(humans):
    # radii give heat_features of the vectors; steps the walks; the default is radii
    assert VertexSegmenter().neighbourhood == (0.016, 0.032)
    lm = humans[0]
    seg = fast(smoothing="none", neighbourhood=(0.02, 0.05)).fit(humans[:2])
    graph = MeshGraph(lm.mesh)
    sig = signatures(graph)
    X = seg._vectors(sig, graph)
    np.testing.assert_allclose(seg._features(sig, graph), heat_features(graph, X, (0.02, 0.05)), rtol=1e-12)
    walk = fast(smoothing="none", neighbourhood=(2, 5)).fit(humans[:2])
    np.testing.assert_allclose(walk._features(sig, graph), neighbourhood_features(graph, walk._vectors(sig, graph),
                                                                                    (2, 5)), rtol=1e-12)
    assert (seg.predict(humans[2]) == humans[2].vertex_labels).mean() > 0.7


def test_neighbourhood_features_against_dense_powers(humans):
    lm = humans[0]
    v, n = lm.mesh.vertices, lm.n_vertices
    e = np.unique(np.sort(lm.faces[:, [0, 1, 1, 2, 2, 0]].reshape(-1, 2), axis=1), axis=0)
    A = np.zeros((n, n))
    A[e[:, 0], e[:, 1]] = A[e[:, 1], e[:, 0]] = 1.0 / np.linalg.norm(v[e[:, 0]] - v[e[:, 1]], axis=1)
    W = A / A.sum(axis=1, keepdims=True)
    X = np.random.default_rng(0).normal(size=(n, 3))
    got = neighbourhood_features(lm, X, (1, 3))
    want = np.hstack([X, W @ X, np.linalg.matrix_power(W, 3) @ X])
    assert np.allclose(got, want)
    assert np.array_equal(neighbourhood_features(lm, X, ()), X)
    with pytest.raises(ValueError, match="one row per vertex"):
        neighbourhood_features(lm, X[:-1])
    with pytest.raises(ValueError, match="steps must be increasing ints >= 1"):
        neighbourhood_features(lm, X, (3, 1))


def test_unlabelled_vertices_are_never_trained_on(humans):
    lm = humans[0]
    y = np.full(lm.n_vertices, -1)
    keep = np.arange(0, lm.n_vertices, 5)
    y[keep] = lm.vertex_labels[keep]
    seg = fast(train_size=1.0).fit([lm], [y])
    assert np.array_equal(seg.train_vertices_[0], keep)


def test_balance_sample(humans):
    lm = humans[0]
    seg = fast(balance="sample", train_size=160).fit([lm])
    counts = np.bincount(lm.vertex_labels[seg.train_vertices_[0]], minlength=lm.n_parts)
    assert counts.max() <= 160 // lm.n_parts
    assert (counts == 160 // lm.n_parts).sum() >= lm.n_parts - 1
    fast(balance="weight").fit([lm])  # extra trees take sample_weight


def test_literature_pipeline_and_clone(humans):
    vec = make_pipeline(DiagramSelector(use=True), Silhouette(resolution=30))
    seg = VertexSegmenter(vectorizer=vec, classifier=make_pipeline(KNeighborsClassifier(5)),
                          train_size=300, random_state=0, smoothing=None, normalize="area")
    c = clone(seg)
    assert c.get_params()["vectorizer__silhouette__resolution"] == 30
    c.set_params(vectorizer__silhouette__resolution=20, smoothing_iter=5)
    assert seg.get_params()["vectorizer__silhouette__resolution"] == 30
    c.fit(humans[:1])
    # the features (and the 21 of the distance profile, the 22 of the local shape, the 4 of the
    # principal frame) and their averages at the 2 default scales
    assert c.n_features_ == (20 + 21 + 22 + 4) * 3
    assert c.vectorizer is not c.vectorizer_ and not hasattr(seg, "classifier_")


def test_grid_search(humans):
    seg = VertexSegmenter(classifier=KNeighborsClassifier(5), train_size=200, random_state=0,
                          smoothing_iter=5, n_jobs=1)
    gs = GridSearchCV(seg, {"smoothing": ["none", "vote"]}, cv=KFold(3))
    gs.fit(list(humans), [lm.vertex_labels for lm in humans])
    assert gs.best_params_["smoothing"] in ("none", "vote")
    assert np.all(np.isfinite(gs.cv_results_["mean_test_score"]))
    assert gs.cv_results_["mean_test_score"].max() > 0.5


def test_segmenter_island_removal(humans):
    # with island removal the only relabelling step, predict_proba is the smoothed
    # probabilities with the rows of remove_islands' moved vertices swapped: an invariant
    # of the post-processing, so both runs use one fitted classifier (no refit)
    lm = humans[2]
    seg = fast(min_island=0.05, assign_regions=False, assign_branches=False, face_vote=False).fit(humans[:2])
    P = seg.predict_proba(lm)
    lab = P.argmax(axis=1)
    assert np.array_equal(seg.predict(lm), seg.classes_[lab])
    assert np.array_equal(remove_islands(lm, lab, 0.05), lab)  # nothing small is left
    P0 = seg.set_params(min_island=0.0).predict_proba(lm)
    assert np.array_equal(remove_islands(lm, P0.argmax(axis=1), 0.05), lab)
    assert np.array_equal(np.sort(P, axis=1), np.sort(P0, axis=1))  # moved rows only swap two entries


def test_segmenter_relabelling_swaps_rows(humans):
    # with every relabelling step on (the defaults), each step swaps two entries of a
    # row, so the rows hold the smoothed probabilities, and predict is their argmax
    lm = humans[2]
    seg = fast().fit(humans[:2])
    P = seg.predict_proba(lm)
    assert np.array_equal(seg.predict(lm), seg.classes_[P.argmax(axis=1)])
    plain = seg.set_params(min_island=0.0, assign_regions=False, face_vote=False).predict_proba(lm)
    assert np.allclose(np.sort(P, axis=1), np.sort(plain, axis=1), rtol=0, atol=1e-12)


def test_segmenter_errors(humans):
    lm = humans[0]
    with pytest.raises(TypeError, match="wrap a single mesh in a list"):
        fast().fit(lm)
    with pytest.raises(ValueError, match="got 1 meshes but 2 label arrays"):
        fast().fit([lm], [lm.vertex_labels, lm.vertex_labels])
    with pytest.raises(ValueError, match="labels are required"):
        fast().fit([lm.mesh])
    with pytest.raises(ValueError, match=r"one label per vertex, shape \(1"):
        fast().fit([lm.mesh], [lm.vertex_labels[:-1]])
    with pytest.raises(ValueError, match="no labelled vertex"):
        fast().fit([lm.mesh], [np.full(lm.n_vertices, -1)])
    with pytest.raises(ValueError, match="train_size must be"):
        fast(train_size=0).fit([lm])
    with pytest.raises(ValueError, match="train_size must be"):
        fast(train_size=1.5).fit([lm])
    with pytest.raises(ValueError, match="balance must be"):
        fast(balance="equal").fit([lm])
    with pytest.raises(ValueError, match="smoothing must be one of"):
        fast(smoothing="median").fit([lm])
    with pytest.raises(ValueError, match=r"min_island must be a fraction of the vertex count in \[0, 1\)"):
        fast(min_island=1.5).fit([lm])
    with pytest.raises(ValueError, match="diagram_options may hold"):
        fast(diagram_options={"n_threads": 2}).fit([lm])
    with pytest.raises(ValueError, match="needs a classifier whose fit takes sample_weight"):
        fast(classifier=KNeighborsClassifier(), balance="weight").fit([lm])
    with pytest.raises(ValueError, match="was normalized with 'area'"):
        fast(neighbourhood=(), distance_profile=0, local_shape=False, global_frame=False, assign_regions=False,
             assign_branches=False).fit_signatures([signatures(lm, normalize="area")], [lm.vertex_labels])
    seg = fast(train_size=100, neighbourhood=()).fit([lm])
    with pytest.raises(ValueError, match="island removal need the signatures of every vertex"):
        seg.predict_proba_signatures(signatures(lm, [0, 1, 2]), lm)
    with pytest.raises(ValueError, match="neighbourhood must be increasing ints >= 1"):
        fast(neighbourhood=(0, 4)).fit([lm])
    for bad in [(0.05, 4), (0.05, 0.02), (0.5, 1.5)]:  # mixed, decreasing, a radius past the diameter
        with pytest.raises(ValueError, match=r"or increasing floats in \(0, 1\) \(heat diffusion radii"):
            fast(neighbourhood=bad).fit([lm])
    with pytest.raises(TypeError, match="neighbourhood must be a tuple"):
        fast(neighbourhood=4).fit([lm])
    sig = signatures(lm)
    with pytest.raises(ValueError, match="pass the meshes"):
        fast().fit_signatures([sig], [lm.vertex_labels])
    with pytest.raises(ValueError, match="1 signature sets and 2 meshes"):
        fast().fit_signatures([sig], [lm.vertex_labels], [lm, lm])
    with pytest.raises(ValueError, match="must hold the signature of every vertex"):
        fast().fit_signatures([signatures(lm, [0, 1, 2])], [lm.vertex_labels[:3]], [lm])
    seg = fast(train_size=100).fit([lm])
    with pytest.raises(ValueError, match="averages features over each mesh: pass the mesh"):
        seg.predict_proba_signatures(sig)
    with pytest.raises(ValueError, match="distance_profile must be an int >= 0"):
        fast(distance_profile=-1).fit([lm])
    with pytest.raises(ValueError, match="distance_profile must be an int >= 0"):
        fast(distance_profile=2.5).fit([lm])
    with pytest.raises(ValueError, match="distance_profile=4 reads distances on each mesh: pass the meshes"):
        fast(neighbourhood=(), distance_profile=4).fit_signatures([sig], [lm.vertex_labels])
    profiled = fast(train_size=100, neighbourhood=(), distance_profile=4).fit([lm])
    with pytest.raises(ValueError, match="distance_profile=4 reads distances on each mesh: pass the mesh"):
        profiled.predict_proba_signatures(sig)
    with pytest.raises(ValueError, match="must hold the signature of every vertex"):
        seg.predict_proba_signatures(signatures(lm, [0, 1, 2]), lm)


def _attach_reference(graph, lab, branch, own, rounds=3):
    """attach_branch_parts by a loop over the regions, one region at a time."""
    from scipy.sparse import csr_matrix
    from scipy.sparse.csgraph import connected_components

    lab = lab.copy()
    E = graph.edges
    n = lab.size
    for _ in range(rounds):
        same = E[lab[E[:, 0]] == lab[E[:, 1]]]
        _, comp = connected_components(csr_matrix((np.ones(len(same)), (same[:, 0], same[:, 1])), shape=(n, n)),
                                       directed=False)
        new = lab.copy()
        moved = False
        for k in np.unique(comp):
            members = np.flatnonzero(comp == k)
            c = lab[members[0]]
            if c not in set(own.tolist()):
                continue
            if any(branch[v] >= 0 and own[branch[v]] == c for v in members):
                continue
            inner = np.zeros(n, dtype=bool)
            inner[members] = True
            votes = [lab[b] for a, b in E if inner[a] and not inner[b]] + [lab[a] for a, b in E if inner[b] and not inner[a]]
            if votes:
                new[members] = np.bincount(votes).argmax()
                moved = True
        lab = new
        if not moved:
            break
    return lab


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_attach_branch_parts_against_a_loop(humans, seed):
    from geodesic_tda.branches import branch_of
    from geodesic_tda.segmentation import attach_branch_parts

    g = MeshGraph(humans[0].mesh)
    branch = branch_of(g)
    k = int(branch.max()) + 1
    rng = np.random.default_rng(seed)
    own = rng.permutation(6)[:k] % 5  # two branches may share a label
    # each branch its label, the trunk 5, then patches of random labels grown from random seeds
    lab = np.where(branch >= 0, own[np.maximum(branch, 0)], 5)
    for v in rng.choice(g.n_vertices, 12, replace=False):
        d = dijkstra(g.to_scipy(), indices=[v])[0]
        lab[d < np.quantile(d, 0.01)] = rng.integers(0, 6)
    got = attach_branch_parts(g, lab, branch, own)
    np.testing.assert_array_equal(got, _attach_reference(g, lab, branch, own))
    assert (got != lab).any()  # some patches were detached
    # run to the end, no region is left apart from its branches: a fixed point
    full = attach_branch_parts(g, lab, branch, own, max_rounds=50)
    np.testing.assert_array_equal(full, _attach_reference(g, lab, branch, own, rounds=50))
    np.testing.assert_array_equal(attach_branch_parts(g, full, branch, own), full)
    # and no round at all changes nothing
    np.testing.assert_array_equal(attach_branch_parts(g, lab, branch, own, max_rounds=0), lab)


def test_attach_branch_parts_errors(humans):
    from geodesic_tda.segmentation import attach_branch_parts

    g = MeshGraph(humans[0].mesh)
    n = g.n_vertices
    branch = np.full(n, -1)
    branch[:10] = 0
    lab = np.zeros(n, dtype=np.int64)
    np.testing.assert_array_equal(attach_branch_parts(g, lab, np.full(n, -1), np.zeros(0, int)), lab)
    with pytest.raises(ValueError, match="labels must be"):
        attach_branch_parts(g, lab[:-1], branch, [0])
    with pytest.raises(ValueError, match="labels must be"):
        attach_branch_parts(g, lab - 1, branch, [0])
    with pytest.raises(ValueError, match="branch must be"):
        attach_branch_parts(g, lab, branch - 1, [0])
    with pytest.raises(ValueError, match="branch_labels must be 1 integer labels"):
        attach_branch_parts(g, lab, branch, [0, 1])
    with pytest.raises(ValueError, match="max_rounds must be an int >= 0"):
        attach_branch_parts(g, lab, branch, [0], max_rounds=-1)
