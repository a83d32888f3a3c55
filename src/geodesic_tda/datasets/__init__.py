"""Labelled meshes: the Labeled PSB reader, label conversions, procedural humanoids.

The modules, bottom to top:

* :mod:`.labels`: :class:`LabeledMesh`, and :func:`face_to_vertex_labels` /
  :func:`vertex_to_face_labels`, which convert per-face labels to per-vertex labels and
  back, so results can be scored both ways;
* :mod:`.psb`: :func:`load_labeled_psb` reads the Labeled Princeton Segmentation
  Benchmark layout (``<root>/<Category>/<id>.off`` with ``<id>_labels.txt``, each
  possibly gzip-compressed) into :class:`LabeledMesh` records; :func:`read_face_labels`
  and :func:`write_face_labels` read and write one label file;
* :mod:`.sdf`: signed-distance modelling and marching tetrahedra (rounded cones, their
  smooth union, its triangulation);
* :mod:`.humanoid`: :func:`make_humanoid` and :func:`make_humanoid_dataset` build closed,
  labelled, human-like meshes procedurally, the built-in example of the demo and of the
  tests, which need no external data; :func:`repose_humanoid` moves one into another pose.

The part names of the humanoid are those of the Labeled PSB ``Human`` category, in the
same order (:data:`HUMAN_PARTS`), so the label indices of a humanoid and of a PSB human
mean the same part.

Every name loads its module on first use: ``from geodesic_tda.datasets import
LabeledMesh`` (or ``from geodesic_tda.datasets.labels import LabeledMesh``) reads neither
the humanoid nor the PSB reader.
"""

from importlib import import_module as _import_module

_SUBMODULES = ("labels", "psb", "sdf", "humanoid")
# name -> the module that defines it
_LAZY_NAMES = {
    "LabeledMesh": "labels",
    "HUMAN_PARTS": "psb",
    "PSB_PART_NAMES": "psb",
    "HUMANOID_POSES": "humanoid",
    "load_labeled_psb": "psb",
    "load_labeled_mesh": "psb",
    "read_face_labels": "psb",
    "write_face_labels": "psb",
    "face_to_vertex_labels": "labels",
    "vertex_to_face_labels": "labels",
    "make_humanoid": "humanoid",
    "make_humanoid_dataset": "humanoid",
    "repose_humanoid": "humanoid",
}

__all__ = list(_LAZY_NAMES)


def __getattr__(name: str):
    if name in _LAZY_NAMES:
        value = getattr(_import_module(f".{_LAZY_NAMES[name]}", __name__), name)
    elif name in _SUBMODULES:
        value = _import_module(f".{name}", __name__)
    else:
        raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
    globals()[name] = value
    return value


def __dir__():
    return sorted(set(globals()) | set(__all__) | set(_SUBMODULES))
