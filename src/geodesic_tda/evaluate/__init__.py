"""Scoring segmentations: metrics against the truth, and protocols that train and test
a :class:`~geodesic_tda.segmentation.VertexSegmenter` over labelled meshes.

The modules: :mod:`.metrics` (per-vertex and per-face accuracy, the confusion matrix,
and the metrics of the segmentation benchmark of Chen, Golovinskiy and Funkhouser 2009:
Rand Index error, Hamming distance, consistency errors, cut discrepancy) and
:mod:`.protocols` (within one mesh, across meshes, leave one mesh out, the per-mesh
score and the table).
"""

from .metrics import (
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
from .protocols import (
    MeshScore,
    ProtocolResult,
    across_meshes,
    format_table,
    leave_one_mesh_out,
    prepare_cached,
    score_mesh,
    within_mesh,
)

__all__ = [
    "vertex_accuracy",
    "face_accuracy",
    "confusion",
    "connected_segments",
    "rand_index_error",
    "HammingDistance",
    "hamming_distance",
    "ConsistencyErrors",
    "consistency_errors",
    "cut_discrepancy",
    "SegmentationScores",
    "segmentation_scores",
    "MeshScore",
    "ProtocolResult",
    "score_mesh",
    "prepare_cached",
    "within_mesh",
    "across_meshes",
    "leave_one_mesh_out",
    "format_table",
]
