"""Segment meshes into parts from the topological signatures of their vertices.

:class:`VertexSegmenter` learns the part label of a vertex from its feature row (its
vectorized signature, Carriere, Oudot and Ovsjanikov, SGP 2015, beside per-vertex
columns of the surface) and post-processes the predictions over the mesh. The modules,
each importing only those before it in this list:

* :mod:`.features`: the feature row's columns and their named layout
  (:class:`~.features.FeatureLayout`), :class:`~.features.PreparedMesh`, the default
  vectorizer;
* :mod:`.smoothing`: :func:`smooth_probabilities`;
* :mod:`.coverage`: each part within the share of the surface it covers on the training
  meshes (:func:`coverage_ranges`, :func:`fit_coverage`);
* :mod:`.assignment`: min-cost assignment of labels to regions and branches
  (:func:`assign_branches`, :func:`branch_counts`, :func:`branch_layout_model`);
* :mod:`.relabel`: :func:`remove_islands`, :func:`region_counts`, :func:`split_regions`, :func:`assign_regions`,
  :func:`attach_branch_parts`, :func:`face_vote`, :func:`patch_vote`, :func:`keep_apart`;
* :mod:`.alignment`: orienting the principal frame and the training meshes' own axes by the parts;
* :mod:`.vocabulary`: one name per part across the training meshes (:func:`cross_predict`,
  :func:`harmonize_names`, :func:`rename_labels`);
* :mod:`.training`: fitting the segmenter on the sampled rows of its training meshes,
  :func:`default_max_features`;
* :mod:`.persist`: :func:`save_segmenter`, :func:`load_segmenter` (a fitted model in a file);
* :mod:`.estimator`: :class:`VertexSegmenter`.

The scale normalization (:func:`mesh_scale`, :func:`signatures`) and the surface operators
(:func:`heat_features`, :func:`neighbourhood_features`, :func:`cotangent_laplacian`,
:func:`crease_strength`) live in :mod:`geodesic_tda.geometry` and
:mod:`geodesic_tda.normalization`, and are re-exported here.

Examples
--------
>>> from geodesic_tda.datasets import make_humanoid_dataset
>>> from geodesic_tda.segmentation import VertexSegmenter
>>> from sklearn.ensemble import ExtraTreesClassifier
>>> train = make_humanoid_dataset(2, n_vertices=1000, seed=1)
>>> test = make_humanoid_dataset(3, n_vertices=1000, seed=1)[2]
>>> seg = VertexSegmenter(classifier=ExtraTreesClassifier(50, random_state=0),
...                       train_size=300, random_state=0).fit(train)
>>> pred = seg.predict(test)
>>> pred.shape == (test.n_vertices,)
True
>>> bool((pred == test.vertex_labels).mean() > 0.6)
True
"""

from ..geometry.crease import crease_strength
from ..geometry.laplacian import cotangent_laplacian, heat_features, neighbourhood_features
from ..geometry.scale import NORMALIZATIONS, mesh_scale
from ..normalization import signatures
from .assignment import (
    BRANCH_PURITY,
    UNSEEN_PAIR_Z,
    assign_branches,
    branch_counts,
    branch_layout_model,
)
from .coverage import coverage_ranges, fit_coverage
from .estimator import VertexSegmenter, signed_count
from .features import FeatureLayout, PersistentPoints, PreparedMesh, default_vectorizer
from .persist import load_segmenter, save_segmenter
from .relabel import (
    assign_regions,
    attach_branch_parts,
    exclusive_labels,
    face_vote,
    keep_apart,
    merge_exclusive,
    patch_vote,
    region_counts,
    remove_islands,
    split_regions,
)
from .smoothing import SMOOTHINGS, smooth_probabilities
from .training import default_max_features
from .vocabulary import cross_predict, harmonize_names, rename_labels

__all__ = [
    "NORMALIZATIONS",
    "SMOOTHINGS",
    "BRANCH_PURITY",
    "UNSEEN_PAIR_Z",
    "mesh_scale",
    "signatures",
    "PersistentPoints",
    "default_vectorizer",
    "FeatureLayout",
    "PreparedMesh",
    "smooth_probabilities",
    "coverage_ranges",
    "fit_coverage",
    "crease_strength",
    "remove_islands",
    "region_counts",
    "split_regions",
    "exclusive_labels",
    "merge_exclusive",
    "cross_predict",
    "harmonize_names",
    "rename_labels",
    "assign_regions",
    "face_vote",
    "keep_apart",
    "patch_vote",
    "assign_branches",
    "attach_branch_parts",
    "branch_counts",
    "branch_layout_model",
    "neighbourhood_features",
    "heat_features",
    "cotangent_laplacian",
    "VertexSegmenter",
    "signed_count",
    "default_max_features",
    "save_segmenter",
    "load_segmenter",
]
