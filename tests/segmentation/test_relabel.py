"""Relabelling regions: islands, region counts and assignment, the face vote, detached branch parts."""

from __future__ import annotations

import numpy as np
import pytest
from reference import assert_argmax_off_ties, assignment_cost, near_ties
from scipy.sparse.csgraph import dijkstra

import geodesic_tda as gt
from geodesic_tda.persistence import MeshGraph
from geodesic_tda.segmentation import (
    assign_regions,
    face_vote,
    region_counts,
    remove_islands,
    smooth_probabilities,
)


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
    best = min(assignment_cost(size, cost, np.array(a), counts, 1.5)
               for a in itertools.product(range(3), repeat=len(regions)))
    ours = assignment_cost(size, cost, np.array([got[idx[0]] for idx in regions]), counts, 1.5)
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


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_face_vote_against_a_loop(humans, seed):
    # the definition, one face and one vertex at a time, on smooth random probabilities
    lm = humans[seed]
    rng = np.random.default_rng(seed)
    g = MeshGraph(lm.mesh)
    P = smooth_probabilities(g, rng.dirichlet(np.ones(4), lm.n_vertices), n_iter=5, strength=0.8)
    V, F = lm.vertices, lm.faces
    face_mean = np.array([P[f].mean(axis=0) for f in F])
    face_label = face_mean.argmax(axis=1)
    area = [0.5 * np.linalg.norm(np.cross(V[f[1]] - V[f[0]], V[f[2]] - V[f[0]])) for f in F]
    total = np.zeros((lm.n_vertices, 4))
    for f, c, a in zip(F, face_label, area):
        for v in f:
            total[v, c] += a
    got = face_vote(lm, P)
    # the loop's areas and sums round apart from the code's: labels are compared away from
    # near-ties, of a face's mean probabilities or of a vertex's areas (none on these meshes)
    assert not near_ties(face_mean).any()
    assert_argmax_off_ties(got, total, what="area-weighted vote")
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
    from geodesic_tda.geometry import branch_of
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


def _two_lobes(n=24):
    """A flat strip of n columns: label 0 sure at both ends, unsure (a neck) in the two
    middle columns, label 1 second everywhere."""
    from strategies import strip as make_strip

    V, F = make_strip(np.arange(n, dtype=float), ny=5)
    P = np.tile([0.9, 0.1], (len(V), 1))
    x = V[:, 0]
    mid = np.abs(x - (n - 1) / 2) < 1.0
    P[mid] = [0.6, 0.4]
    P[0] = [0.55, 0.45]  # unsure, but away from the neck: it must keep its label
    return (V, F), P, mid


def test_split_regions_cuts_the_neck_only():
    from geodesic_tda import MeshGraph
    from geodesic_tda.segmentation import region_counts, split_regions

    mesh, P, mid = _two_lobes()
    got = split_regions(mesh, P, [2, 1], min_size=0.1)
    edges = MeshGraph(*mesh).edges
    near = mid.copy()  # the neck and one ring around it
    near[edges[mid[edges[:, 0]] | mid[edges[:, 1]]].ravel()] = True
    moved = got != 0
    assert set(np.flatnonzero(moved)) <= set(np.flatnonzero(near))  # only the neck and its ring move
    assert moved[mid].all() and moved[near & ~mid].all()  # the cut is three columns wide
    assert got[0] == 0
    assert (got[mid] == 1).any() and region_counts(mesh, got, 2, min_size=0.1)[0] == 2
    # nothing to do: the label already has its regions, or the neck is surer than max_margin
    np.testing.assert_array_equal(split_regions(mesh, P, [1, 1], min_size=0.1), P.argmax(axis=1))
    np.testing.assert_array_equal(split_regions(mesh, P, [2, 1], min_size=0.1, max_margin=0.1), P.argmax(axis=1))
    # both sides must be big enough: at min_size 0.5 no cut leaves two such parts
    np.testing.assert_array_equal(split_regions(mesh, P, [2, 1], min_size=0.5), P.argmax(axis=1))


@pytest.mark.parametrize("seed", [0, 1, 2, 3])
def test_split_regions_invariants(humans, seed):
    # on random probabilities over a humanoid: a changed vertex takes its second label, has a
    # margin <= max_margin, and the short labels do not lose regions
    from geodesic_tda.segmentation import region_counts, smooth_probabilities, split_regions

    lm = humans[seed % 3]
    rng = np.random.default_rng(seed)
    P = smooth_probabilities(lm, rng.dirichlet(np.ones(4) * 0.5, lm.n_vertices), n_iter=30, strength=0.95)
    lab = P.argmax(axis=1)
    before = region_counts(lm, lab, 4)
    counts = before + 1
    got = split_regions(lm, P, counts, max_margin=0.5)
    moved = np.flatnonzero(got != lab)
    srt = np.sort(P, axis=1)
    second = np.argsort(-P, axis=1)[:, 1]
    assert (got[moved] == second[moved]).all()
    assert (srt[moved, -1] - srt[moved, -2] <= 0.5 + 1e-12).all()
    after = region_counts(lm, got, 4)
    assert after.sum() >= before.sum()


def test_split_regions_errors(humans):
    from geodesic_tda.segmentation import split_regions

    lm = humans[0]
    P = np.full((lm.n_vertices, 2), 0.5)
    with pytest.raises(ValueError, match="counts must be 2 ints >= 0"):
        split_regions(lm, P, [1])
    with pytest.raises(ValueError, match=r"min_size must be a number in \(0, 1\)"):
        split_regions(lm, P, [1, 1], min_size=0)
    with pytest.raises(ValueError, match=r"max_margin must be a number in \(0, 1\]"):
        split_regions(lm, P, [1, 1], max_margin=2)
    with pytest.raises(ValueError, match="n_steps must be an int >= 1"):
        split_regions(lm, P, [1, 1], n_steps=0)


def _exclusive_brute(labels, k):
    """Pairs of classes that each label some mesh but no mesh together, by loops."""
    ex = np.zeros((k, k), dtype=bool)
    for c in range(k):
        for d in range(k):
            has_c = [c in set(np.asarray(y).tolist()) for y in labels]
            has_d = [d in set(np.asarray(y).tolist()) for y in labels]
            ex[c, d] = c != d and any(has_c) and any(has_d) and not any(a and b for a, b in zip(has_c, has_d))
    return ex


@pytest.mark.parametrize("seed", range(6))
def test_exclusive_labels_against_loops(seed):
    from geodesic_tda.segmentation import exclusive_labels

    rng = np.random.default_rng(seed)
    k = 5
    labels = [rng.choice(rng.choice(np.arange(-1, k), size=rng.integers(1, 4), replace=False), size=rng.integers(0, 30))
              for _ in range(rng.integers(1, 6))]
    got = exclusive_labels(labels, k)
    assert got.dtype == np.bool_ and got.shape == (k, k)
    np.testing.assert_array_equal(got, _exclusive_brute(labels, k))
    assert (got == got.T).all() and not got.diagonal().any()


def test_exclusive_labels_errors():
    from geodesic_tda.segmentation import exclusive_labels

    with pytest.raises(ValueError, match="n_classes must be an int >= 1"):
        exclusive_labels([[0]], 0)
    with pytest.raises(ValueError, match=r"labels must lie in \[-1, 2\)"):
        exclusive_labels([[0, 2]], 2)
    with pytest.raises(ValueError, match=r"labels\[1\] must be a 1-d array of class indices"):
        exclusive_labels([[0], [0.5]], 2)


@pytest.mark.parametrize("seed", range(6))
def test_merge_exclusive_invariants(seed):
    from geodesic_tda.segmentation import merge_exclusive

    rng = np.random.default_rng(seed)
    n, k = 40, 5
    P = rng.dirichlet(np.ones(k), size=n)
    ex = rng.random((k, k)) < 0.4
    ex = (ex | ex.T) & ~np.eye(k, dtype=bool)
    Q = merge_exclusive(P, ex)
    np.testing.assert_allclose(Q.sum(axis=1), P.sum(axis=1), rtol=0, atol=1e-12)  # rows keep their sums
    alive = Q.sum(axis=0) > 0
    assert not (ex & alive[:, None] & alive[None, :]).any()  # no two exclusive classes left together
    for c in np.flatnonzero(~alive):  # a folded class went to an exclusive one that survived or folded on
        assert ex[c].any()
    # each surviving column is its own plus whole columns of classes folded into it
    for d in np.flatnonzero(alive):
        extra = Q[:, d] - P[:, d]
        assert (extra >= -1e-12).all()
    np.testing.assert_array_equal(merge_exclusive(P, np.zeros((k, k), dtype=bool)), P)  # nothing exclusive


def test_merge_exclusive_folds_the_smaller_into_the_larger():
    from geodesic_tda.segmentation import merge_exclusive

    P = np.array([[0.7, 0.2, 0.1], [0.1, 0.3, 0.6], [0.2, 0.1, 0.7]])
    ex = np.zeros((3, 3), dtype=bool)
    ex[0, 1] = ex[1, 0] = True  # mass: 1.0, 0.6, 1.4 -> class 1 into class 0
    np.testing.assert_allclose(merge_exclusive(P, ex), [[0.9, 0.0, 0.1], [0.4, 0.0, 0.6], [0.3, 0.0, 0.7]])
    with pytest.raises(ValueError, match=r"exclusive must be a \(3, 3\) bool array"):
        merge_exclusive(P, ex[:2])
    with pytest.raises(ValueError, match=r"exclusive must be a \(3, 3\) bool array"):
        merge_exclusive(P, ex.astype(int))
    with pytest.raises(ValueError, match="proba must be finite"):
        merge_exclusive(np.full((2, 3), np.nan), ex)


# -- keep_apart ----------------------------------------------------------------------------
def _joins(mesh, before, after, min_size):
    """Brute force (networkx): the regions of ``after`` holding unmoved vertices of two or
    more regions of ``before`` of at least ``min_size * n`` vertices (vertex sets)."""
    n = len(before)
    old = [c for c in _nx_islands(mesh, before) if len(c) >= max(min_size * n, 1)]
    owner = {v: i for i, c in enumerate(old) for v in c}
    out = []
    for region in _nx_islands(mesh, after):
        held = {owner[v] for v in region if v in owner and before[v] == after[v]}
        if len(held) >= 2:
            out.append(region)
    return out


@pytest.mark.parametrize("seed", range(6))
def test_keep_apart_against_networkx(humans, seed):
    from geodesic_tda.segmentation import keep_apart

    lm = humans[seed % 2]
    rng = np.random.default_rng(seed)
    before = remove_islands(lm, lm.vertex_labels, 0.01)
    # a relabelling that moves random boundary vertices to a neighbour's label, and lays a
    # bridge of one label's vertices along a shortest path between two of its regions
    e = MeshGraph(lm.mesh).edges
    cross = e[before[e[:, 0]] != before[e[:, 1]]]
    pick = cross[rng.random(len(cross)) < 0.3]
    after = before.copy()
    after[pick[:, 0]] = before[pick[:, 1]]
    regions = [sorted(c) for c in _nx_islands(lm, before) if len(c) >= 0.01 * len(before)]
    label = [before[r[0]] for r in regions]
    twins = [(i, j) for i in range(len(regions)) for j in range(i) if label[i] == label[j]]
    assert twins  # a label with two regions (left and right limbs)
    i, j = twins[rng.integers(len(twins))]
    n = len(before)
    import scipy.sparse as sp

    A = sp.csr_matrix((np.ones(2 * len(e)), (np.r_[e[:, 0], e[:, 1]], np.r_[e[:, 1], e[:, 0]])), shape=(n, n))
    src = regions[i][rng.integers(len(regions[i]))]
    _, pred = dijkstra(A, indices=src, unweighted=True, return_predecessors=True)
    v = regions[j][rng.integers(len(regions[j]))]
    while v != src:  # the path from region j back to region i, all given the label
        after[v] = label[i]
        v = pred[v]
    assert _joins(lm, before, after, 0.01)  # the moves join regions here: the test can fail
    got = keep_apart(lm, before, after, min_size=0.01)
    assert got.dtype == np.int64
    assert not _joins(lm, before, got, 0.01)  # no region joins two
    moved = after != before
    kept = got == after
    assert (kept | (got == before)).all()  # each vertex has its label of after or of before
    undone = np.flatnonzero(moved & ~kept)
    # what is undone lies in regions of after that join two; the moves elsewhere all stay
    assert len(undone) and set(undone) <= set().union(*_joins(lm, before, after, 0.01))
    # no region joins two in after: after comes back whole
    harmless = before.copy()
    inner = np.flatnonzero(~np.isin(np.arange(len(before)), cross.ravel()))[:5]
    harmless[inner] = (before[inner] + 1) % lm.n_parts  # specks inside regions join nothing
    np.testing.assert_array_equal(keep_apart(lm, before, harmless, min_size=0.01), harmless)


def test_keep_apart_undoes_a_bridge_only():
    from geodesic_tda.segmentation import keep_apart

    mesh, P, mid = _two_lobes()
    before = np.where(mid, 1, 0)  # two regions of 0, a band of 1 between
    after = before.copy()
    band = np.flatnonzero(mid)
    V = np.asarray(mesh[0])
    row = band[V[band, 1] == V[band, 1].min()]  # the band's bottom row, across it
    assert len(row) == 2
    after[row] = 0  # a bridge of 0 across the band
    after[0] = 1  # and a move elsewhere, which joins nothing
    got = keep_apart(mesh, before, after, min_size=0.1)
    np.testing.assert_array_equal(got[band], before[band])  # the bridge is undone
    assert got[0] == 1  # the other move stays
    # small regions do not count: with min_size 0.5 neither side is a region that joins
    np.testing.assert_array_equal(keep_apart(mesh, before, after, min_size=0.5), after)


def test_keep_apart_errors(humans):
    from geodesic_tda.segmentation import keep_apart

    lm = humans[0]
    y = lm.vertex_labels
    with pytest.raises(ValueError, match="min_size must be a fraction"):
        keep_apart(lm, y, y, min_size=1.0)
    with pytest.raises(ValueError, match="max_rounds must be an int >= 0"):
        keep_apart(lm, y, y, max_rounds=-1)
    with pytest.raises(ValueError, match="labels must have one label per vertex"):
        keep_apart(lm, y, y[:-1])
    with pytest.raises(TypeError, match="labels must be integer vertex labels"):
        keep_apart(lm, y.astype(float), y)
