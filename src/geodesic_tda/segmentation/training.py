"""Fitting :class:`~.estimator.VertexSegmenter`: the rows a fit samples, the vectorizer and the
classifier fitted on them, and the counts the post-processing learns from the training meshes.

The segmenter's ``fit``, ``fit_prepared`` and ``fit_signatures`` check their inputs and hand
the prepared meshes here; :func:`fit_rows` samples each mesh's labelled rows and
:func:`fit_samples` sets the fitted attributes on the segmenter.
"""

from __future__ import annotations

import numpy as np
from sklearn.base import clone
from sklearn.ensemble import ExtraTreesClassifier
from sklearn.utils.validation import has_fit_parameter

from .._validation import as_n_threads, as_rng, describe
from ..diagrams import DiagramSet
from . import alignment, assignment, checks, coverage, features, relabel, vocabulary
from .features import FeatureLayout, PreparedMesh

__all__ = ["default_max_features", "fit_rows", "fit_samples", "orient_training"]

#: ``orient_training="auto"`` turns the training meshes where that raises the inner
#: cross-validated accuracy (:func:`~.alignment.orientation_scores`) by more than this.
ORIENT_MARGIN = 0.01


def default_max_features(n_features: int) -> int:
    """How many columns the default classifier's extra trees draw at each split: a
    twentieth of the ``n_features`` columns, or their square root (scikit-learn's default)
    where that is more, as it is below 400 columns.

    Examples
    --------
    >>> from geodesic_tda.segmentation import default_max_features
    >>> default_max_features(960), default_max_features(100)
    (48, 10)
    """
    n = int(n_features)
    return max(1, int(np.sqrt(n)), n // 20)


def orient_training(seg, blocks, labels):
    """The feature rows ``blocks`` of the training meshes (``labels``: their rows' labels)
    with the ``mesh_frame`` columns turned into one orientation
    (:func:`~.alignment.orient_training_meshes`), where ``seg.orient_training`` says so: True
    always; "auto" where that helps, by more than :data:`ORIENT_MARGIN`, to predict a mesh
    taken as given (:func:`~.alignment.orientation_scores`, three folds of the training
    meshes, 30 extra trees seeded 0, 500 rows a mesh; ``orientation_scores_``). Sets
    ``training_rotations_`` where the meshes are turned."""
    turned = [b.copy() for b in blocks]
    rotations = alignment.orient_training_meshes(turned, labels, seg.feature_layout_)
    if seg.orient_training == "auto":
        width = blocks[0].shape[1]
        # seeded on its own, so that where the meshes are kept as given the fit is the same,
        # bit for bit, as with orient_training=False
        inner = ExtraTreesClassifier(n_estimators=30, max_features=default_max_features(width),
                                     n_jobs=as_n_threads(seg.n_jobs, "n_jobs"), random_state=0)
        seg.orientation_scores_ = alignment.orientation_scores(inner, blocks, turned, labels, max_rows=500)
        given, turned_score = seg.orientation_scores_
        if not turned_score > given + ORIENT_MARGIN:
            return blocks
    seg.training_rotations_ = rotations
    return turned


def fit_rows(seg, prepared, labels, name):
    """Sample the labelled rows of each prepared mesh (``name``: how the errors call the
    i-th), complete their per-vertex columns where missing, and fit the segmenter ``seg``
    on them (:func:`fit_samples`); returns ``seg``."""
    if not prepared or len(prepared) != len(labels):
        raise ValueError(f"got {len(prepared)} prepared meshes and {len(labels)} label arrays")
    steps = checks.neighbourhood_steps(seg.neighbourhood)
    rng = as_rng(seg.random_state)
    samples, chosen, ys = [], [], []
    for i, (prep, y) in enumerate(zip(prepared, labels)):
        if not isinstance(prep, PreparedMesh):
            raise TypeError(f"{name.format(i)} must be a PreparedMesh (VertexSegmenter.prepare), got {describe(prep)}")
        checks.check_signatures(seg, prep.signatures, name.format(i))
        if prep.vertex_map is None:
            y = y_rows = checks.as_label_array(y, len(prep.signatures), f"labels[{i}]")
        elif prep.sampled:  # the rows are a sample of the vertices: their own labels
            y = checks.as_label_array(y, len(prep.vertex_map), f"labels[{i}]")
            y_rows = y[prep.basepoints]
        else:  # the rows are a decimated copy's: each takes the majority label of its vertices
            y = checks.as_label_array(y, len(prep.vertex_map), f"labels[{i}]")
            y_rows = features.majority_labels(y, prep.vertex_map, len(prep.signatures))
        idx = checks.sample_rows(seg, y_rows, rng, i)
        if steps:
            checks.check_complete(prep, name.format(i))
        else:
            prep = prep.subset(idx)
        if prep.columns is None and checks.has_columns(seg):
            prep = seg.prepare_signatures(prep.signatures, prep.graph)
        samples.append((prep, y_rows[idx], idx if steps else None))
        chosen.append(prep.basepoints[idx] if steps else prep.basepoints)
        ys.append(y)
    return fit_samples(seg, samples, rng, chosen, ys)


def fit_samples(seg, samples, rng, chosen, labels):
    """Fit the segmenter ``seg``'s vectorizer, classifier and post-processing counts on
    ``samples``: (prepared mesh, labels of the sample, its row indices, or None when the
    prepared mesh holds just the sample). ``chosen``: each mesh's sampled vertices;
    ``labels``: each mesh's labels of every vertex. Sets the fitted attributes on ``seg``
    and returns it."""
    steps = checks.neighbourhood_steps(seg.neighbourhood)
    ys_rows = [s[1] for s in samples]
    y = np.concatenate(ys_rows)
    sample = DiagramSet.concatenate([p.signatures if idx is None else p.signatures.subset(idx)
                                     for p, _, idx in samples])
    seg.vectorizer_ = features.default_vectorizer() if seg.vectorizer is None else clone(seg.vectorizer)
    seg.vectorizer_.fit(sample, y)
    if steps:
        blocks = [seg.features(p)[idx] for p, _, idx in samples]
    elif checks.has_columns(seg):
        blocks = [seg.vectors(p) for p, _, _ in samples]
    else:
        blocks = [np.asarray(seg.vectorizer_.transform(sample), dtype=np.float64)]
    groups = (("signature", blocks[0].shape[1] // (1 + len(steps))
               - sum(w for _, w in samples[0][0].groups)),) + samples[0][0].groups
    seg.feature_layout_ = FeatureLayout(groups, len(steps))
    for stale in ("training_rotations_", "orientation_scores_"):  # an earlier fit's
        seg.__dict__.pop(stale, None)
    if seg.orient_training is not False and seg.mesh_frame:
        blocks = orient_training(seg, blocks, ys_rows)
    if seg.align_frame:
        seg.frame_classes_, seg.frame_reference_, seg.frame_signs_ = alignment.align_training_frames(
            blocks, ys_rows, alignment.frame_columns(seg.feature_layout_))
    X = np.vstack(blocks)
    if seg.classifier is None:
        clf = ExtraTreesClassifier(n_estimators=300, max_features=default_max_features(X.shape[1]),
                                   n_jobs=as_n_threads(seg.n_jobs, "n_jobs"),
                                   random_state=int(rng.integers(2**31)))
    else:
        clf = clone(seg.classifier)
    seg.renamed_ = [{} for _ in samples]
    if seg.harmonize_names and len(samples) > 1 and len({frozenset(np.unique(r)) for r in ys_rows}) > 1:
        # the meshes' vocabularies differ: rename a part to the name the others give it
        inner = clone(clf).set_params(n_estimators=100) if seg.classifier is None else clf
        seg.renamed_ = vocabulary.harmonize_names(ys_rows, *vocabulary.cross_predict(inner, blocks, ys_rows))
        labels = [vocabulary.rename_labels(y, r) for y, r in zip(labels, seg.renamed_)]
        y = np.concatenate([vocabulary.rename_labels(rows, r) for rows, r in zip(ys_rows, seg.renamed_)])
    fit_params = {}
    if seg.balance == "weight":
        if not has_fit_parameter(clf, "sample_weight"):
            raise ValueError(
                f"balance='weight' needs a classifier whose fit takes sample_weight; "
                f"{type(clf).__name__} does not (use balance='sample')"
            )
        from sklearn.utils.class_weight import compute_sample_weight

        fit_params["sample_weight"] = compute_sample_weight("balanced", y)
    clf.fit(X, y, **fit_params)
    seg.classifier_ = clf
    seg.classes_ = np.asarray(clf.classes_)
    seg.n_features_ = X.shape[1]
    seg.train_vertices_ = chosen
    graphs = [p.mesh_graph for p, _, _ in samples]
    index = [checks.class_index(seg.classes_, y) for y in labels]
    if seg.assign_regions or seg.split_regions:
        seg.region_counts_ = relabel.median_region_counts(graphs, index, seg.classes_.size)
    if seg.merge_exclusive:
        seg.exclusive_ = relabel.exclusive_labels(index, seg.classes_.size)
    seg.coverage_ = coverage.coverage_ranges(  # always: coverage can be turned on after the fit
        [g.mesh.vertex_areas() for g in graphs], index, seg.classes_.size)
    if seg.assign_branches:
        seg.branch_counts_, seg.branch_purity_, seg.branch_layout_ = assignment.branch_model(
            graphs, index, seg.classes_.size)
    return seg
