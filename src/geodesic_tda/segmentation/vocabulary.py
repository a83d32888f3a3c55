"""One name per part across the training meshes: a mesh's part that the other meshes
call by a name this mesh never uses takes that name before the classifier is fitted.

Annotators of one category do not always share a vocabulary: the Labeled PSB busts call
the shoulders ``background`` on six meshes and ``neck`` on two, which also have no
``background``. A classifier trained on both names learns two answers for one part.
:func:`cross_predict` predicts each training mesh from a classifier fitted on the others,
and :func:`harmonize_names` renames a part of a mesh to a name that mesh never uses when
most of the part is predicted as it. A name that only one mesh uses (a mechanical part's
body, ``bigcylinder`` on one mesh and ``bigbox`` on the others) is left alone: no
classifier that has not seen that mesh knows it. At prediction,
:func:`~geodesic_tda.segmentation.merge_exclusive` keeps such a pair from being predicted together.
"""

from __future__ import annotations

import numbers
from typing import Any

import numpy as np
from sklearn.base import clone

from .._validation import describe

__all__ = ["cross_predict", "harmonize_names", "rename_labels"]


def _check_groups(blocks, labels):
    if len(blocks) != len(labels) or not blocks:
        raise ValueError(f"blocks and labels must be two lists of the same nonzero length, "
                         f"got {len(blocks)} and {len(labels)}")
    out = []
    for i, (X, y) in enumerate(zip(blocks, labels)):
        y = np.asarray(y)
        if y.ndim != 1 or not np.issubdtype(y.dtype, np.integer):
            raise ValueError(f"labels[{i}] must be a 1-d array of int labels, got {describe(y)}")
        if np.ndim(X) != 2 or np.shape(X)[0] != y.shape[0]:
            raise ValueError(f"blocks[{i}] must be 2-d with one row per label of labels[{i}] ({y.shape[0]}), "
                             f"got shape {np.shape(X)}")
        out.append(y)
    return out


def cross_predict(classifier: Any, blocks: list, labels: list, n_folds: int = 3) -> tuple[list, list]:
    """Each mesh's rows predicted by ``classifier`` (cloned) fitted on the other meshes' rows,
    and the labels that classifier was fitted on.

    The meshes are dealt into ``n_folds`` folds in turn (mesh ``i`` in fold ``i % n_folds``);
    each fold is predicted by a clone fitted on the other folds.

    Parameters
    ----------
    classifier : scikit-learn classifier
    blocks : list of array_like, shape (n_rows_i, n_features)
        Per mesh, its feature rows.
    labels : list of array_like of int, shape (n_rows_i,)
        Per mesh, the label of each row.
    n_folds : int, default 3
        At least 2; at most the number of meshes (fewer meshes: one fold each).

    Returns
    -------
    predicted : list of ndarray, shape (n_rows_i,)
        Per mesh, the predicted label of each row.
    known : list of set
        Per mesh, the labels of the rows its predictor was fitted on: the only labels it
        could predict.
    """
    labels = _check_groups(blocks, labels)
    if isinstance(n_folds, bool) or not isinstance(n_folds, numbers.Integral) or n_folds < 2:
        raise ValueError(f"n_folds must be an int >= 2, got {describe(n_folds)}")
    if len(blocks) < 2:
        raise ValueError(f"cross_predict needs at least 2 meshes, got {len(blocks)}")
    k = min(int(n_folds), len(blocks))
    fold = np.arange(len(blocks)) % k
    out: list = [None] * len(blocks)
    known: list = [None] * len(blocks)
    for f in range(k):
        train = np.flatnonzero(fold != f)
        y = np.concatenate([labels[i] for i in train])
        clf = clone(classifier).fit(np.vstack([blocks[i] for i in train]), y)
        seen = set(np.unique(y).tolist())
        for i in np.flatnonzero(fold == f):
            out[i] = np.asarray(clf.predict(blocks[i]))
            known[i] = seen
    return out, known


def harmonize_names(labels: list, predicted: list, known: list | None = None, min_share: float = 0.5,
                    min_agreement: float = 0.5) -> list:
    """Per mesh, the renaming ``{old: new}`` that gives its parts the names the other
    meshes use for them.

    A part ``a`` of mesh ``i`` is proposed for renaming ``b`` when ``b`` labels some other
    mesh but not mesh ``i``, and more than ``min_share`` of ``a``'s rows are predicted ``b``
    (``predicted``: each mesh predicted by a classifier that has not seen it,
    :func:`cross_predict`) by a classifier that knew ``a`` (``known``): a part no other mesh
    names ``a`` is a part of its own, not another name for ``b``. Each name ``b`` is
    proposed for at most one part of a mesh (the one with the largest share), so no two
    parts of a mesh merge. The proposals are then kept only where they can be trusted:

    * the mesh's other rows (of the parts not proposed) are predicted as their own labels
      at least ``min_agreement`` of the time: a mesh the classifier gets wrong everywhere
      (one lying on its side, say) is not renamed by it;
    * no other mesh is proposed the opposite renaming ``b -> a``: two meshes that each
      lack the other's name do not say which name is the others'.

    Where every mesh uses every name, nothing is renamed.

    Parameters
    ----------
    labels : list of array_like of int
        Per mesh, the label of each row (``-1``: unlabelled, never renamed).
    predicted : list of array_like of int
        Per mesh, the cross-predicted label of each row.
    known : list of sets, optional
        Per mesh, the labels its predictor was fitted on (:func:`cross_predict`'s second
        output); default: every label of ``labels``.
    min_share : float in [0.5, 1), default 0.5
    min_agreement : float in [0, 1], default 0.5

    Returns
    -------
    list of dict
        Per mesh, ``{old label: new label}`` (empty when nothing is renamed).

    Examples
    --------
    >>> from geodesic_tda.segmentation import harmonize_names
    >>> labels = [[0, 0, 1, 1], [0, 0, 1, 1], [0, 0, 2, 2]]        # mesh 2 calls part 1 "2"
    >>> predicted = [[0, 0, 1, 1], [0, 0, 1, 1], [0, 0, 1, 2]]
    >>> harmonize_names(labels, predicted, min_share=0.5)          # half is not more than half
    [{}, {}, {}]
    >>> harmonize_names(labels, [[0, 0, 1, 1], [0, 0, 1, 1], [0, 0, 1, 1]])
    [{}, {}, {2: 1}]
    >>> harmonize_names(labels, [[0, 0, 1, 1], [0, 0, 1, 1], [0, 0, 1, 1]], known=[{0, 1, 2}, {0, 1, 2}, {0, 1}])
    [{}, {}, {}]
    >>> harmonize_names(labels, [[0, 0, 1, 1], [0, 0, 1, 1], [1, 1, 1, 1]])   # its 0 mispredicted too
    [{}, {}, {}]
    """
    if len(predicted) != len(labels):
        raise ValueError(f"labels and predicted must have one array per mesh, got {len(labels)} and {len(predicted)}")
    if isinstance(min_share, bool) or not isinstance(min_share, numbers.Real) or not 0.5 <= min_share < 1:
        raise ValueError(f"min_share must be a float in [0.5, 1), got {describe(min_share)}")
    if isinstance(min_agreement, bool) or not isinstance(min_agreement, numbers.Real) or not 0 <= min_agreement <= 1:
        raise ValueError(f"min_agreement must be a float in [0, 1], got {describe(min_agreement)}")
    ys, ps = [], []
    for i, (y, p) in enumerate(zip(labels, predicted)):
        y, p = np.asarray(y), np.asarray(p)
        if y.ndim != 1 or p.shape != y.shape or not (np.issubdtype(y.dtype, np.integer) or y.size == 0):
            raise ValueError(f"labels[{i}] and predicted[{i}] must be 1-d int arrays of one shape, "
                             f"got {describe(y)} and {describe(p)}")
        ys.append(y.astype(np.int64))
        ps.append(p.astype(np.int64))
    present = [set(np.unique(y[y >= 0]).tolist()) for y in ys]
    names = set().union(*present)
    if known is None:
        known = [names] * len(ys)
    elif len(known) != len(ys):
        raise ValueError(f"known must hold one set of labels per mesh ({len(ys)}), got {len(known)}")
    proposed = []
    for y, p, mine, seen in zip(ys, ps, present, known):
        candidates = []
        for a in sorted(mine & set(seen)):
            rows = p[y == a]
            for b in sorted(names - mine):
                share = float(np.mean(rows == b))
                if share > min_share:
                    candidates.append((-share, a, b))
        taken, renamed = set(), {}
        for _, a, b in sorted(candidates):
            if a not in renamed and b not in taken:
                renamed[a] = b
                taken.add(b)
        rest = (y >= 0) & ~np.isin(y, list(renamed))
        if renamed and rest.any() and float(np.mean(p[rest] == y[rest])) < min_agreement:
            renamed = {}
        proposed.append(renamed)
    pairs = {(a, b) for r in proposed for a, b in r.items()}
    return [{a: b for a, b in r.items() if (b, a) not in pairs} for r in proposed]


def rename_labels(labels: Any, renaming: dict) -> np.ndarray:
    """``labels`` with each ``old`` of ``renaming`` replaced by its ``new`` (all at once).

    >>> from geodesic_tda.segmentation import rename_labels
    >>> rename_labels([0, 1, 2, -1], {1: 2, 2: 1}).tolist()
    [0, 2, 1, -1]
    """
    y = np.asarray(labels)
    out = y.copy()
    for old, new in renaming.items():
        out[y == old] = new
    return out
