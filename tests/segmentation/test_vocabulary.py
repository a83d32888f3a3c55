"""The training meshes' part names made one vocabulary (segmentation.vocabulary)."""

import itertools

import numpy as np
import pytest


def _harmonize_brute(labels, predicted, known, min_share, min_agreement):
    """Brute force, per mesh: every one-to-one renaming of some of its parts into names it
    never uses, each renamed part predicted as its new name on more than ``min_share`` of its
    rows by a predictor that knew the old name, is tried; the one whose shares sorted from the top are largest (lexicographic:
    the largest share first, then the next; longer beats a prefix) is proposed. Then a
    mesh's proposal goes where its other rows agree less than ``min_agreement``, and a
    renaming goes where another mesh is proposed its opposite."""
    present = [set(np.unique(np.asarray(y)[np.asarray(y) >= 0]).tolist()) for y in labels]
    names = set().union(*present)
    proposed = []
    for y, p, mine, seen in zip(labels, predicted, present, known):
        y, p = np.asarray(y), np.asarray(p)

        def share(a, b, y=y, p=p):
            return float(np.mean(p[y == a] == b))

        pairs = [(a, b) for a in sorted(mine) for b in sorted(names - mine) if a in seen and share(a, b) > min_share]
        best, best_key = {}, ()
        for r in range(len(pairs) + 1):
            for chosen in itertools.combinations(pairs, r):
                if len({a for a, _ in chosen}) < r or len({b for _, b in chosen}) < r:
                    continue
                key = tuple(sorted((share(a, b) for a, b in chosen), reverse=True))
                if key > best_key:
                    best, best_key = dict(chosen), key
        rest = [v for v in range(y.size) if y[v] >= 0 and y[v] not in best]
        if best and rest and np.mean([p[v] == y[v] for v in rest]) < min_agreement:
            best = {}
        proposed.append(best)
    return [{a: b for a, b in r.items() if not any(q.get(b) == a for q in proposed)} for r in proposed]


def _random_vocabularies(rng, k=5):
    """Meshes with random subsets of k names, each part a distinct prime number of rows, its
    first row predicted as itself and the others as one favourite name or at random: no two
    parts' shares of a name tie."""
    primes = [7, 11, 13, 17, 19, 23, 29, 31]
    labels, predicted = [], []
    for _ in range(rng.integers(2, 6)):
        names = rng.choice(k, size=rng.integers(1, k + 1), replace=False)
        sizes = rng.choice(primes, size=names.size, replace=False)
        y = np.concatenate([np.full(n, a) for a, n in zip(names, sizes)] + [np.full(rng.integers(0, 3), -1)])
        p = y.copy()
        start = 0
        for n in sizes:
            fav = rng.integers(0, k)
            p[start + 1:start + n] = np.where(rng.random(n - 1) < rng.random(), fav, rng.integers(0, k, n - 1))
            start += n
        labels.append(y)
        predicted.append(p)
    return labels, predicted


@pytest.mark.parametrize("seed", range(12))
def test_harmonize_names_against_brute_force(seed):
    from geodesic_tda.segmentation import harmonize_names

    rng = np.random.default_rng(seed)
    labels, predicted = _random_vocabularies(rng)
    everything = [set(range(5))] * len(labels)
    some = [set(rng.choice(5, size=3, replace=False).tolist()) for _ in labels]
    for share, agreement, known in ((0.5, 0.5, None), (0.7, 0.5, None), (0.5, 0.0, None), (0.5, 0.9, None),
                                    (0.5, 0.0, some), (0.5, 0.5, some)):
        got = harmonize_names(labels, predicted, known, min_share=share, min_agreement=agreement)
        assert got == _harmonize_brute(labels, predicted, everything if known is None else known, share, agreement)
        for y, renaming in zip(labels, got):
            mine = set(np.unique(y[y >= 0]).tolist())
            assert set(renaming) <= mine and not set(renaming.values()) & mine  # only into names the mesh lacks
            assert len(set(renaming.values())) == len(renaming)  # no two parts merge
            assert -1 not in renaming


def test_harmonize_names_renames_somewhere_in_the_random_cases():
    """The brute-force comparison above is not vacuous: its cases do rename."""
    from geodesic_tda.segmentation import harmonize_names

    rng = np.random.default_rng(0)
    renamed = sum(bool(r) for _ in range(12) for r in harmonize_names(*_random_vocabularies(rng), min_agreement=0.0))
    assert renamed >= 3


def test_harmonize_names_distrusts_a_mispredicted_mesh_and_opposite_renamings():
    from geodesic_tda.segmentation import harmonize_names

    # mesh 2 lacks name 0; its part 2 is predicted 0, but so is most of its part 1
    labels = [[0, 0, 1, 1], [0, 0, 1, 1], [1, 1, 1, 2, 2]]
    predicted = [[0, 0, 1, 1], [0, 0, 1, 1], [0, 0, 1, 0, 0]]
    assert harmonize_names(labels, predicted) == [{}, {}, {}]
    assert harmonize_names(labels, predicted, min_agreement=0.3) == [{}, {}, {2: 0}]
    # mesh 0 lacks 2 and mesh 1 lacks 1; each is predicted the other's name: neither is renamed
    labels = [[0, 0, 1, 1], [0, 0, 2, 2], [0, 0, 1, 2]]
    predicted = [[0, 0, 2, 2], [0, 0, 1, 1], [0, 0, 1, 2]]
    assert harmonize_names(labels, predicted) == [{}, {}, {}]


def test_harmonize_names_is_a_no_op_when_every_mesh_uses_every_name():
    from geodesic_tda.segmentation import harmonize_names

    rng = np.random.default_rng(0)
    labels = [np.concatenate([[0, 1, 2], rng.integers(0, 3, 50)]) for _ in range(4)]
    predicted = [rng.integers(0, 3, y.size) for y in labels]  # however wrong the predictions
    assert harmonize_names(labels, predicted) == [{}, {}, {}, {}]


def test_harmonize_names_renames_a_part_the_others_name_otherwise():
    from geodesic_tda.segmentation import harmonize_names, rename_labels

    # meshes 0 and 1 call the shoulders 0 and the neck 1; mesh 2 calls its shoulders 1 and has no 0
    labels = [[0, 0, 0, 1, 2, 2], [0, 0, 1, 1, 2, 2], [1, 1, 1, 1, 2, 2]]
    predicted = [[0, 0, 0, 1, 2, 2], [0, 0, 1, 1, 2, 2], [0, 0, 0, 1, 2, 2]]
    maps = harmonize_names(labels, predicted)
    assert maps == [{}, {}, {1: 0}]
    assert rename_labels(labels[2], maps[2]).tolist() == [0, 0, 0, 0, 2, 2]
    # two parts predicted as one missing name: only the larger share takes it
    maps = harmonize_names([[0, 1, 2], [3, 3, 3, 4, 4, 4, 4]], [[0, 1, 2], [0, 0, 0, 0, 0, 0, 4]],
                           min_agreement=0.2)
    assert maps == [{}, {3: 0}]


def test_harmonize_names_keeps_a_part_its_predictor_never_saw():
    from geodesic_tda.segmentation import harmonize_names

    # mesh 2's part 3 is a part of its own: no other mesh has it, so it can only have been
    # predicted as something else, and it keeps its name
    labels = [[0, 0, 1, 1], [0, 0, 1, 1], [0, 0, 3, 3]]
    predicted = [[0, 0, 1, 1], [0, 0, 1, 1], [0, 0, 1, 1]]
    assert harmonize_names(labels, predicted, [{0, 1, 3}, {0, 1, 3}, {0, 1}]) == [{}, {}, {}]
    assert harmonize_names(labels, predicted, [{0, 1, 3}, {0, 1, 3}, {0, 1, 3}]) == [{}, {}, {3: 1}]


def test_harmonize_names_errors():
    from geodesic_tda.segmentation import harmonize_names

    with pytest.raises(ValueError, match="min_share must be a float in"):
        harmonize_names([[0]], [[0]], min_share=0.4)
    with pytest.raises(ValueError, match="min_share must be a float in"):
        harmonize_names([[0]], [[0]], min_share=1.0)
    with pytest.raises(ValueError, match="min_agreement must be a float in"):
        harmonize_names([[0]], [[0]], min_agreement=1.5)
    with pytest.raises(ValueError, match=r"known must hold one set of labels per mesh \(1\), got 2"):
        harmonize_names([[0]], [[0]], [{0}, {0}])
    with pytest.raises(ValueError, match="one array per mesh"):
        harmonize_names([[0], [1]], [[0]])
    with pytest.raises(ValueError, match=r"labels\[0\] and predicted\[0\] must be 1-d int arrays of one shape"):
        harmonize_names([[0, 1]], [[0]])
    with pytest.raises(ValueError, match=r"labels\[0\] and predicted\[0\] must be 1-d int arrays of one shape"):
        harmonize_names([[0.5]], [[0]])


def test_rename_labels_renames_all_at_once():
    from geodesic_tda.segmentation import rename_labels

    y = np.array([0, 1, 2, 1, -1])
    assert rename_labels(y, {1: 2, 2: 1}).tolist() == [0, 2, 1, 2, -1]  # a swap, not a chain
    assert rename_labels(y, {}).tolist() == y.tolist()
    assert y.tolist() == [0, 1, 2, 1, -1]  # the input is left alone


class _Memo:
    """A classifier that predicts, for each row, the label it saw for that exact row in
    training, and -7 for a row it never saw: tells which meshes a fit has seen."""

    def fit(self, X, y):
        self.seen_ = {tuple(r): int(c) for r, c in zip(np.asarray(X), y)}
        return self

    def predict(self, X):
        return np.array([self.seen_.get(tuple(r), -7) for r in np.asarray(X)])

    def get_params(self, deep=True):
        return {}

    def set_params(self, **params):
        return self


@pytest.mark.parametrize("n_meshes, n_folds", [(2, 3), (3, 3), (7, 3), (5, 2), (4, 4)])
def test_cross_predict_never_predicts_a_mesh_with_itself(n_meshes, n_folds):
    from geodesic_tda.segmentation import cross_predict

    # every mesh holds the same rows; mesh i labels them all i, so a prediction tells
    # which training mesh the row's label came from
    rows = np.arange(12, dtype=float).reshape(6, 2)
    blocks = [rows.copy() for _ in range(n_meshes)]
    labels = [np.full(6, i) for i in range(n_meshes)]
    out, known = cross_predict(_Memo(), blocks, labels, n_folds=n_folds)
    k = min(n_folds, n_meshes)
    for i, p in enumerate(out):
        assert p.shape == (6,)
        source = int(p[0])
        assert (p == source).all()
        assert source != i and source % k != i % k  # fitted on other folds only
        assert known[i] == {j for j in range(n_meshes) if j % k != i % k}
    # the folds are dealt in turn: a fold's meshes all see the same training set
    for i, j in itertools.combinations(range(n_meshes), 2):
        if i % k == j % k:
            assert (out[i] == out[j]).all()


def test_cross_predict_errors():
    from geodesic_tda.segmentation import cross_predict

    X = np.zeros((3, 2))
    with pytest.raises(ValueError, match="n_folds must be an int >= 2"):
        cross_predict(_Memo(), [X, X], [np.zeros(3, int)] * 2, n_folds=1)
    with pytest.raises(ValueError, match="at least 2 meshes"):
        cross_predict(_Memo(), [X], [np.zeros(3, int)])
    with pytest.raises(ValueError, match="same nonzero length"):
        cross_predict(_Memo(), [X, X], [np.zeros(3, int)])
    with pytest.raises(ValueError, match=r"blocks\[1\] must be 2-d with one row per label"):
        cross_predict(_Memo(), [X, X[:2]], [np.zeros(3, int)] * 2)
    with pytest.raises(ValueError, match=r"labels\[0\] must be a 1-d array of int labels"):
        cross_predict(_Memo(), [X, X], [np.zeros(3), np.zeros(3, int)])
