"""Mesh-level computations that several layers use: the mesh's scale, operators on the
surface, creases, local shape and the principal frame, and the shape's branches.

The modules, each importing only those above it in this list:

* :mod:`.scale`: :func:`mesh_scale` (geodesic diameter or ``sqrt(area)``);
* :mod:`.laplacian`: :func:`walk_matrix`, :func:`neighbourhood_features`,
  :func:`cotangent_laplacian`, :func:`heat_operator`, :func:`heat_features`;
* :mod:`.crease`: :func:`crease_strength`, :func:`crease_log_factor`, :func:`sharp_patches`;
* :mod:`.decimate`: :func:`decimate` (quadric edge collapse, with the map of each vertex);
* :mod:`.sampling`: :func:`spread_sample` (vertices spread over the surface),
  :func:`geodesic_voronoi` and :func:`nearest_seed` (each vertex's nearest of them);
* :mod:`.shape`: :func:`local_shape_features`, :func:`frame_features`,
  :func:`mesh_frame_features`, surface samples and normals;
* :mod:`.branches`: the shape as a trunk with branches seen from its centre
  (:func:`branch_labels`, :func:`branch_of`, :func:`branch_layout`, :func:`branch_features`).
"""

from .branches import (
    BRANCH_NAMES,
    branch_features,
    branch_labels,
    branch_layout,
    branch_names,
    branch_of,
    shape_centre,
)
from .crease import crease_log_factor, crease_strength, sharp_patches
from .decimate import DECIMATION_BACKENDS, Decimation, decimate, vertex_count
from .laplacian import (
    TINY_WEIGHT,
    as_heat_radii,
    cotangent_laplacian,
    heat_features,
    heat_operator,
    neighbourhood_features,
    walk_matrix,
)
from .sampling import geodesic_voronoi, nearest_seed, spread_sample
from .scale import NORMALIZATIONS, diameter_or, geodesic_diameter, mesh_scale
from .shape import (
    frame_features,
    local_shape_features,
    local_shape_names,
    mesh_frame_features,
    surface_samples,
    vertex_normals,
)

__all__ = [
    "NORMALIZATIONS",
    "geodesic_diameter",
    "mesh_scale",
    "diameter_or",
    "TINY_WEIGHT",
    "walk_matrix",
    "neighbourhood_features",
    "cotangent_laplacian",
    "heat_features",
    "heat_operator",
    "as_heat_radii",
    "DECIMATION_BACKENDS",
    "Decimation",
    "decimate",
    "vertex_count",
    "spread_sample",
    "geodesic_voronoi",
    "nearest_seed",
    "crease_strength",
    "crease_log_factor",
    "sharp_patches",
    "frame_features",
    "local_shape_features",
    "local_shape_names",
    "mesh_frame_features",
    "surface_samples",
    "vertex_normals",
    "BRANCH_NAMES",
    "branch_features",
    "branch_labels",
    "branch_layout",
    "branch_names",
    "branch_of",
    "shape_centre",
]
