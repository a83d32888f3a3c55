"""Scoring segmentations: metrics against the truth, and protocols that train and test
a :class:`~geodesic_tda.segmentation.VertexSegmenter` over labelled meshes.

The modules: :mod:`.protocols` (within one mesh, across meshes, leave one mesh out,
the per-mesh score and the table).
"""

from .protocols import (
    MeshScore,
    ProtocolResult,
    across_meshes,
    confusion,
    face_accuracy,
    format_table,
    leave_one_mesh_out,
    score_mesh,
    vertex_accuracy,
    within_mesh,
)

__all__ = [
    "vertex_accuracy",
    "face_accuracy",
    "confusion",
    "MeshScore",
    "ProtocolResult",
    "score_mesh",
    "within_mesh",
    "across_meshes",
    "leave_one_mesh_out",
    "format_table",
]
