"""The segmenter's parameter and input checks, and the small rules its stages share.

Each check says what was received and what was expected. ``check_params`` is the whole
parameter check :class:`~geodesic_tda.segmentation.VertexSegmenter` runs at fit and at
prepare; the rest read one parameter (``neighbourhood_steps``, ``needs_mesh``...) or check
one input (``meshes_and_labels``, ``as_label_array``, ``check_complete``).
"""

from __future__ import annotations

import numbers
from typing import Any

import numpy as np

from .._validation import as_choice, as_degrees, as_n_threads, describe
from ..datasets.labels import LabeledMesh
from ..diagrams import DiagramSet
from ..geometry.scale import NORMALIZATIONS
from ..mesh import Mesh
from ..persistence import METRICS, MeshGraph
from . import smoothing

__all__ = [
    "BOOLEAN_PARAMS", "SHAPE_COLUMNS", "state_digest", "smoothing_method", "engine_options", "check_params", "neighbourhood_steps",
    "has_columns", "needs_mesh", "shared_vocabulary", "meshes_and_labels", "as_label_array", "sample_rows",
    "check_complete", "class_index",
]

#: The segmenter's parameters that must be True or False.
BOOLEAN_PARAMS = ("merge_exclusive", "harmonize_names", "split_regions", "patch_vote", "keep_apart", "assign_regions", "local_shape", "global_frame", "mesh_frame", "face_vote", "align_frame", "branches",
                   "assign_branches", "coverage")


def state_digest(estimator) -> str | None:
    """A digest of a fitted estimator's whole state (its pickle), None if it cannot be pickled."""
    import hashlib
    import pickle

    try:
        return hashlib.sha256(pickle.dumps(estimator, protocol=4)).hexdigest()
    except Exception:  # a user's estimator holding a lambda, a lock...: no reuse
        return None


def smoothing_method(seg) -> str:
    return "none" if seg.smoothing is None else seg.smoothing


def engine_options(seg) -> dict:
    """The engine's options: ``diagram_options`` and the threads."""
    opts = dict(seg.diagram_options or {})
    bad = set(opts) - {"essential", "min_persistence", "max_pairs"}
    if bad:
        raise ValueError(f"diagram_options may hold 'essential', 'min_persistence', 'max_pairs', got {sorted(bad)}")
    opts["n_threads"] = as_n_threads(seg.n_jobs, "n_jobs")
    return opts


def check_params(seg) -> None:
    as_choice(seg.normalize, NORMALIZATIONS, "normalize")
    as_choice(smoothing_method(seg), smoothing.SMOOTHINGS, "smoothing")
    if seg.balance not in (None, "sample", "weight"):
        raise ValueError(f"balance must be None, 'sample' or 'weight', got {seg.balance!r}")
    m = seg.min_island
    if isinstance(m, bool) or not isinstance(m, numbers.Real) or not 0 <= m < 1:
        raise ValueError(f"min_island must be a fraction of the vertex count in [0, 1), got {m!r}")
    t = seg.train_size
    if isinstance(t, bool) or not isinstance(t, numbers.Real):
        raise TypeError(f"train_size must be a fraction in (0, 1] or an int >= 1, got {describe(t)}")
    if isinstance(t, numbers.Integral):
        if t < 1:
            raise ValueError(f"train_size must be an int >= 1 or a fraction in (0, 1], got {t}")
    elif not 0 < t <= 1:
        raise ValueError(f"train_size must be an int >= 1 or a fraction in (0, 1], got {t}")
    for name in BOOLEAN_PARAMS:
        if not isinstance(getattr(seg, name), (bool, np.bool_)):
            raise TypeError(f"{name} must be True or False, got {describe(getattr(seg, name))}")
    if not (isinstance(seg.orient_training, (bool, np.bool_)) or seg.orient_training == "auto"):
        raise TypeError(f"orient_training must be True, False or 'auto', got {describe(seg.orient_training)}")
    w = seg.branch_layout
    if isinstance(w, bool) or not isinstance(w, numbers.Real) or not (np.isfinite(w) and w >= 0):
        raise ValueError(f"branch_layout must be a finite number >= 0 (0 for none), got {describe(w)}")
    if seg.align_frame and not seg.global_frame:
        raise ValueError("align_frame=True orients the frame coordinates of global_frame=True; "
                         "set global_frame=True or align_frame=False")
    as_choice(seg.metric, METRICS, "metric")
    sm = seg.split_margin
    if isinstance(sm, bool) or not isinstance(sm, numbers.Real) or not 0 < sm <= 1:
        raise ValueError(f"split_margin must be a number in (0, 1], got {describe(sm)}")
    as_degrees(seg.patch_angle, "patch_angle")
    mv = seg.max_vertices
    if mv is not None and (isinstance(mv, bool) or not isinstance(mv, numbers.Integral) or mv < 4):
        raise ValueError(f"max_vertices must be an int >= 4 or None, got {describe(mv)}")
    sb = seg.signature_budget
    if sb is not None and (isinstance(sb, bool) or not isinstance(sb, numbers.Integral) or sb < 1):
        raise ValueError(f"signature_budget must be an int >= 1 or None, got {describe(sb)}")
    dp = seg.distance_profile
    if isinstance(dp, bool) or not isinstance(dp, numbers.Integral) or dp < 0:
        raise ValueError(f"distance_profile must be an int >= 0 (quantile levels; 0: off), got {dp!r}")
    c = seg.smoothing_crease
    if isinstance(c, bool) or not isinstance(c, numbers.Real) or not (np.isfinite(c) and c >= 0):
        raise ValueError(f"smoothing_crease must be a finite number >= 0 (0: off), got {describe(c)}")
    if seg.profile_weights not in ("area", None):
        raise ValueError(f"profile_weights must be 'area' or None, got {describe(seg.profile_weights)}")
    neighbourhood_steps(seg.neighbourhood)
    engine_options(seg)


def neighbourhood_steps(neighbourhood) -> tuple:
    """``neighbourhood`` checked: increasing ints (walk steps) or increasing floats in (0, 1)
    (heat radii), () for none."""
    steps = () if neighbourhood is None else neighbourhood
    if isinstance(steps, (str, bytes)) or not hasattr(steps, "__iter__"):
        raise TypeError(f"neighbourhood must be a tuple of averaging steps or heat radii, got {describe(steps)}")
    steps = tuple(steps)
    ints = all(isinstance(k, numbers.Integral) and not isinstance(k, bool) for k in steps)
    floats = all(isinstance(k, numbers.Real) and not isinstance(k, (bool, numbers.Integral)) for k in steps)
    if steps and ints and all(k >= 1 for k in steps) and list(steps) == sorted(set(steps)):
        return tuple(int(k) for k in steps)
    if steps and floats and all(0 < k < 1 for k in steps) and list(steps) == sorted(set(steps)):
        return tuple(float(k) for k in steps)
    if steps:
        raise ValueError(f"neighbourhood must be increasing ints >= 1 (steps of neighbour averaging) or "
                         f"increasing floats in (0, 1) (heat diffusion radii, fractions of the geodesic "
                         f"diameter), got {steps!r}")
    return ()


#: The switches of the column groups read off each mesh's shape (beside the distance profile).
SHAPE_COLUMNS = ("local_shape", "global_frame", "mesh_frame", "branches")


def has_columns(seg) -> bool:
    """Whether per-vertex columns follow the vectorized signatures."""
    return bool(seg.distance_profile) or any(getattr(seg, name) for name in SHAPE_COLUMNS)


def needs_mesh(seg) -> str:
    """Why the features need the mesh beside the signatures ('' if they do not)."""
    steps = neighbourhood_steps(seg.neighbourhood)
    if steps:
        return f"neighbourhood={steps!r} averages features over each mesh"
    if seg.distance_profile:
        return f"distance_profile={seg.distance_profile!r} reads distances on each mesh"
    for name in SHAPE_COLUMNS:
        if getattr(seg, name):
            return f"{name}=True reads the shape of each mesh"
    return ""


def shared_vocabulary(meshes) -> tuple[list, tuple]:
    """The vertex labels of LabeledMesh inputs over one vocabulary of part names: the first
    mesh's names, then each name another mesh adds, in order; labels remapped by name, so
    meshes that name or order their parts differently train together."""
    names = list(meshes[0].part_names)
    for m in meshes[1:]:
        names += [n for n in m.part_names if n not in names]
    index = {n: i for i, n in enumerate(names)}
    labels = []
    for m in meshes:
        own = np.array([index[n] for n in m.part_names] + [-1], dtype=np.int64)
        y = np.asarray(m.vertex_labels, dtype=np.int64)
        labels.append(own[np.where(y >= 0, y, len(m.part_names))])
    return labels, tuple(names)


def meshes_and_labels(meshes, labels):
    if isinstance(meshes, (Mesh, LabeledMesh, MeshGraph)) or (
        isinstance(meshes, tuple) and len(meshes) == 2 and not isinstance(meshes[0], (Mesh, LabeledMesh))
        and np.ndim(meshes[0]) == 2
    ):
        raise TypeError("meshes must be a list of meshes; wrap a single mesh in a list: [mesh]")
    if isinstance(meshes, (str, bytes)) or not hasattr(meshes, "__len__"):
        raise TypeError(f"meshes must be a list of meshes, got {describe(meshes)}")
    meshes = list(meshes)
    if not meshes:
        raise ValueError("meshes is empty: give at least one training mesh")
    if labels is None:
        if not all(isinstance(m, LabeledMesh) for m in meshes):
            raise ValueError("labels are required unless every mesh is a LabeledMesh")
        return (meshes, *shared_vocabulary(meshes))
    labels = list(labels)
    if len(labels) != len(meshes):
        raise ValueError(f"got {len(meshes)} meshes but {len(labels)} label arrays")
    return meshes, labels, None


def as_label_array(labels: Any, n: int, name: str) -> np.ndarray:
    arr = np.asarray(labels)
    if arr.dtype == np.bool_ or not (np.issubdtype(arr.dtype, np.integer) or arr.size == 0):
        if np.issubdtype(arr.dtype, np.floating) and np.array_equal(arr, np.round(arr)):
            arr = arr.astype(np.int64)
        else:
            raise TypeError(f"{name} must be integer part labels (-1 = unlabelled), got {describe(arr)}")
    if arr.ndim != 1 or arr.shape[0] != n:
        raise ValueError(f"{name} must have one label per vertex, shape ({n},), got shape {arr.shape}")
    arr = arr.astype(np.int64)
    if arr.size and arr.min() < -1:
        raise ValueError(f"{name} must be >= 0, or -1 for an unlabelled vertex, got {int(arr.min())}")
    return arr


def sample_rows(seg, labels: np.ndarray, rng: np.random.Generator, i: int) -> np.ndarray:
    """The training vertices of one mesh (``labels[i]``), by ``train_size`` and ``balance``."""
    labelled = np.flatnonzero(labels >= 0)
    if labelled.size == 0:
        raise ValueError(f"labels[{i}] has no labelled vertex (all are -1)")
    t = seg.train_size
    size = int(min(t, labelled.size)) if isinstance(t, numbers.Integral) else int(round(t * labelled.size))
    size = max(1, size)
    if seg.balance == "sample":
        parts = np.unique(labels[labelled])
        per = max(1, size // parts.size)
        chosen = []
        for c in parts:
            members = labelled[labels[labelled] == c]
            chosen.append(rng.choice(members, min(per, members.size), replace=False))
        return np.sort(np.concatenate(chosen))
    return np.sort(rng.choice(labelled, size, replace=False))


def check_complete(prepared, name):
    g = prepared.graph
    if not prepared.covers_mesh:
        raise ValueError(
            f"{name} must hold the signature of every vertex of its mesh "
            f"({'no mesh given' if g is None else g.n_vertices}), in vertex order, to average features over "
            f"neighbourhoods; got {len(prepared.signatures)} diagrams"
        )


def class_index(classes, y):
    """Each label of ``y`` as its index in ``classes`` (-1 for unlabelled or unknown)."""
    y = np.asarray(y)
    k = np.minimum(np.searchsorted(classes, y), classes.size - 1)
    return np.where((y >= 0) & (classes[k] == y), k, -1)


def check_signatures(seg, ds, name):
    """Raise if ``ds`` (called ``name``) is not a DiagramSet or was computed with another
    ``normalize`` or ``metric`` than the segmenter ``seg``."""
    if not isinstance(ds, DiagramSet):
        raise TypeError(f"{name} must be a DiagramSet from signatures(), got {describe(ds)}")
    got = ds.metadata.get("normalize")
    if got is not None and got != seg.normalize:
        raise ValueError(f"{name} was normalized with {got!r} but the segmenter has normalize={seg.normalize!r}")
    metric = ds.metadata.get("metric", "graph")
    if got is not None and metric != seg.metric:
        raise ValueError(f"{name} measures distances with metric={metric!r} but the segmenter has "
                         f"metric={seg.metric!r}")
