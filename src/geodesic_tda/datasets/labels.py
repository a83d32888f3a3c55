"""Labelled meshes and the conversions between per-face and per-vertex labels.

:class:`LabeledMesh` holds a mesh with a part label on every face and every vertex;
:func:`face_to_vertex_labels` and :func:`vertex_to_face_labels` convert per-face labels
to per-vertex labels and back, so results can be scored both ways. :func:`as_labels` and
:func:`as_part_names` are the checks of label arrays and part names that the readers
(:mod:`.psb`) share. Nothing here knows the humanoid or the PSB files.
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from typing import Any

import numpy as np

from .._validation import as_positive_int
from .._validation import describe as _describe
from ..mesh import Mesh, as_mesh

__all__ = [
    "LabeledMesh",
    "face_to_vertex_labels",
    "vertex_to_face_labels",
    "as_labels",
    "as_part_names",
]


# --------------------------------------------------------------------------- records


class LabeledMesh:
    """A mesh with a part label on every face and every vertex.

    Parameters
    ----------
    mesh : Mesh, trimesh.Trimesh or (vertices, faces)
        The surface.
    face_labels : array_like of int, shape (m,)
        Index into ``part_names`` of each face's part.
    part_names : sequence of str
        The name of each label index (distinct).
    vertex_labels : array_like of int, shape (n,), optional
        Per-vertex labels; by default computed from ``face_labels`` with
        :func:`face_to_vertex_labels` (area-weighted majority).
    id : int or str, optional
        The mesh's identifier (the PSB number for :func:`load_labeled_psb`).
    category : str, optional
        ``"Human"``, ``"Ant"``... or ``"Humanoid"`` for :func:`make_humanoid`.
    metadata : dict, optional
        Anything else (source files, pose parameters...).

    Attributes
    ----------
    mesh : Mesh
    face_labels : ndarray of int64, shape (m,), read-only
    vertex_labels : ndarray of int64, shape (n,), read-only
        ``-1`` for a vertex no face touches.
    part_names : tuple of str
    id, category, metadata

    A ``LabeledMesh`` has ``vertices`` and ``faces`` attributes, so every
    function that takes a mesh (``as_mesh``) takes it too.

    Examples
    --------
    >>> from geodesic_tda.datasets import LabeledMesh
    >>> lm = LabeledMesh(([[0, 0, 0], [1, 0, 0], [0, 1, 0], [1, 1, 0]],
    ...                   [[0, 1, 2], [1, 3, 2]]), [0, 1], ("left", "right"))
    >>> lm.face_labels, lm.vertex_labels.tolist(), lm.part_names
    (array([0, 1]), [0, 0, 0, 1], ('left', 'right'))
    >>> lm.label_names(lm.vertex_labels).tolist()
    ['left', 'left', 'left', 'right']
    """

    __slots__ = ("mesh", "face_labels", "vertex_labels", "part_names", "id", "category", "metadata")

    def __init__(
        self,
        mesh: Any,
        face_labels: Any,
        part_names: Sequence[str],
        vertex_labels: Any = None,
        id: Any = None,
        category: str | None = None,
        metadata: dict | None = None,
    ):
        self.mesh = as_mesh(mesh)
        names = as_part_names(part_names)
        fl = as_labels(face_labels, self.mesh.n_faces, len(names), "face_labels", "faces", allow_unlabeled=False)
        if vertex_labels is None:
            vl = face_to_vertex_labels(self.mesh, fl, n_labels=len(names))
        else:
            vl = as_labels(vertex_labels, self.mesh.n_vertices, len(names), "vertex_labels", "vertices", allow_unlabeled=True)
        fl.flags.writeable = False
        vl.flags.writeable = False
        self.face_labels = fl
        self.vertex_labels = vl
        self.part_names = names
        self.id = id
        self.category = category
        self.metadata = dict(metadata) if metadata else {}

    @property
    def vertices(self) -> np.ndarray:
        return self.mesh.vertices

    @property
    def faces(self) -> np.ndarray:
        return self.mesh.faces

    @property
    def n_vertices(self) -> int:
        return self.mesh.n_vertices

    @property
    def n_faces(self) -> int:
        return self.mesh.n_faces

    @property
    def n_parts(self) -> int:
        return len(self.part_names)

    def label_names(self, labels: Any) -> np.ndarray:
        """Part names of an array of label indices (``-1`` becomes ``""``)."""
        arr = np.asarray(labels)
        if not np.issubdtype(arr.dtype, np.integer):
            raise TypeError(f"labels must be integer label indices, got {_describe(arr)}")
        if arr.size and (arr.min() < -1 or arr.max() >= self.n_parts):
            raise ValueError(
                f"labels must be in -1..{self.n_parts - 1} ({self.n_parts} parts), "
                f"got values {int(arr.min())}..{int(arr.max())}"
            )
        table = np.array(list(self.part_names) + [""], dtype=object)
        return table[np.where(arr < 0, self.n_parts, arr)]

    def __repr__(self) -> str:
        what = " ".join(str(x) for x in (self.category, self.id) if x is not None)
        what = f" {what}" if what else ""
        return (
            f"LabeledMesh{what}({self.n_vertices} vertices, {self.n_faces} faces, "
            f"{self.n_parts} parts: {', '.join(self.part_names)})"
        )


def as_part_names(part_names: Any) -> tuple[str, ...]:
    """``part_names`` as a tuple of distinct, non-empty strings without spaces (TypeError or
    ValueError naming ``part_names`` otherwise)."""
    if isinstance(part_names, str) or not isinstance(part_names, Iterable):
        raise TypeError(f"part_names must be a sequence of strings, got {_describe(part_names)}")
    names = tuple(part_names)
    if not names:
        raise ValueError("part_names is empty: give at least one part name")
    for n in names:
        if not isinstance(n, str) or not n or any(c.isspace() for c in n):
            raise ValueError(f"part_names must be non-empty strings without spaces, got {n!r}")
    if len(set(names)) != len(names):
        dup = next(n for n in names if names.count(n) > 1)
        raise ValueError(f"part_names must be distinct, but {dup!r} appears {names.count(dup)} times")
    return names


def as_labels(labels: Any, size: int, n_labels: int | None, name: str, what: str,
              allow_unlabeled: bool) -> np.ndarray:
    """Validate an int label array of length ``size`` with values in 0..n_labels-1 (or -1).

    ``labels`` as a C-contiguous int64 array (integral floats are accepted), or TypeError /
    ValueError naming ``name`` and, for a wrong length, the ``size`` ``what`` (``"faces"``,
    ``"vertices"``) of the mesh; ``n_labels=None`` sets no upper bound, and
    ``allow_unlabeled`` admits ``-1``.
    """
    if isinstance(labels, (str, bytes)) or labels is None:
        raise TypeError(f"{name} must be a 1-D array of integer labels, got {_describe(labels)}")
    arr = np.asarray(labels)
    if arr.dtype == np.bool_ or not (np.issubdtype(arr.dtype, np.integer) or np.issubdtype(arr.dtype, np.floating)):
        raise TypeError(f"{name} must be a 1-D array of integer labels, got {_describe(arr)}")
    if np.issubdtype(arr.dtype, np.floating):
        if not np.isfinite(arr).all() or not np.array_equal(arr, np.round(arr)):
            raise TypeError(f"{name} must hold integer labels, got non-integer values (dtype {arr.dtype})")
    if arr.ndim != 1:
        raise ValueError(f"{name} must be 1-D, got shape {arr.shape}")
    if arr.shape[0] != size:
        raise ValueError(f"{name} has {arr.shape[0]} entries but the mesh has {size} {what}")
    arr = np.ascontiguousarray(arr, dtype=np.int64)
    lowest = -1 if allow_unlabeled else 0
    if arr.size and arr.min() < lowest:
        i = int(np.argmax(arr < lowest))
        extra = " (-1 marks an unlabelled element)" if allow_unlabeled else ""
        raise ValueError(f"{name} must be >= {lowest}{extra}, but entry {i} is {int(arr[i])}")
    if n_labels is not None and arr.size and arr.max() >= n_labels:
        i = int(np.argmax(arr >= n_labels))
        raise ValueError(
            f"{name} must be < {n_labels} (the number of parts), but entry {i} is {int(arr[i])}"
        )
    return arr


# --------------------------------------------------------------------------- label conversions

_TIE_RTOL = 1e-9


def face_to_vertex_labels(mesh: Any, face_labels: Any, n_labels: int | None = None) -> np.ndarray:
    """Per-vertex labels from per-face labels: area-weighted majority of the incident faces.

    Each vertex takes the label whose incident faces have the largest total
    area. Tie rule: labels whose totals are equal up to a relative ``1e-9``
    are tied; among them the label owning the largest single incident face
    wins, and if that is tied too, the smallest label index. A vertex whose
    incident faces all have zero area uses face counts instead of areas
    (ties: smallest index). A vertex that no labelled face touches gets
    ``-1``. Faces labelled ``-1`` are ignored.

    Parameters
    ----------
    mesh : Mesh, LabeledMesh, trimesh.Trimesh or (vertices, faces)
    face_labels : array_like of int, shape (m,)
        Values in ``0..n_labels-1``, or ``-1`` for an unlabelled face.
    n_labels : int, optional
        Number of labels (default ``max(face_labels) + 1``).

    Returns
    -------
    ndarray of int64, shape (n,)

    Examples
    --------
    >>> from geodesic_tda.datasets import face_to_vertex_labels
    >>> v = [[0, 0, 0], [1, 0, 0], [2, 0, 0], [0, 1, 0], [1, 1, 0], [5, 5, 5]]
    >>> f = [[0, 1, 3], [1, 4, 3], [1, 2, 4]]
    >>> face_to_vertex_labels((v, f), [0, 1, 1]).tolist()   # vertex 5 is isolated
    [0, 1, 1, 0, 1, -1]
    """
    m = as_mesh(mesh)
    labels = as_labels(face_labels, m.n_faces, None, "face_labels", "faces", allow_unlabeled=True)
    top = int(labels.max()) + 1 if labels.size else 0
    if n_labels is None:
        n_labels = max(top, 1)
    else:
        n_labels = as_positive_int(n_labels, "n_labels")
        if top > n_labels:
            raise ValueError(f"face_labels holds label {top - 1} but n_labels is {n_labels}")
    n, L = m.n_vertices, n_labels
    keep = labels >= 0
    faces = m.faces[keep]
    lab = labels[keep]
    area = m.face_areas()[keep]
    flat = (faces * L + lab[:, None]).ravel()  # (vertex, label) cell of each incidence
    w = np.repeat(area, 3)
    total = np.bincount(flat, weights=w, minlength=n * L).reshape(n, L)
    count = np.bincount(flat, minlength=n * L).reshape(n, L).astype(np.float64)
    biggest = np.zeros(n * L)
    np.maximum.at(biggest, flat, w)
    biggest = biggest.reshape(n, L)
    best = total.max(axis=1)
    degenerate = (best <= 0) & (count.max(axis=1) > 0)  # all incident faces have zero area
    if degenerate.any():
        total[degenerate] = count[degenerate]
        biggest[degenerate] = 0.0
        best = total.max(axis=1)
    tied = (total >= best[:, None] * (1.0 - _TIE_RTOL)) & (total > 0)
    score = np.where(tied, biggest, -1.0)
    out = np.argmax(score, axis=1).astype(np.int64)  # first maximum: smallest label index
    out[best <= 0] = -1
    return out


def _face_angles(m: Mesh) -> np.ndarray:
    """Interior angle of each face at each of its 3 corners, ``(m, 3)``."""
    p = m.vertices[m.faces]
    out = np.empty(m.faces.shape, dtype=np.float64)
    for i in range(3):
        u = p[:, (i + 1) % 3] - p[:, i]
        v = p[:, (i + 2) % 3] - p[:, i]
        out[:, i] = np.arctan2(np.linalg.norm(np.cross(u, v), axis=1), np.einsum("ij,ij->i", u, v))
    return out


def vertex_to_face_labels(mesh: Any, vertex_labels: Any) -> np.ndarray:
    """Per-face labels from per-vertex labels: majority of each face's 3 vertices.

    Vertices labelled ``-1`` do not vote. Tie rule (the three labelled
    vertices all differ, or two differ and the third is ``-1``): the label of
    the vertex with the largest interior angle in that face, and if the
    angles are equal, of the first such vertex in the face's order. A face
    whose three vertices are all ``-1`` gets ``-1``.

    Parameters
    ----------
    mesh : Mesh, LabeledMesh, trimesh.Trimesh or (vertices, faces)
    vertex_labels : array_like of int, shape (n,)
        Values ``>= 0``, or ``-1`` for unlabelled.

    Returns
    -------
    ndarray of int64, shape (m,)

    Examples
    --------
    >>> from geodesic_tda.datasets import vertex_to_face_labels
    >>> v = [[0, 0, 0], [1, 0, 0], [0, 2, 0], [1, 1, 0]]
    >>> f = [[0, 1, 2], [1, 3, 2]]
    >>> vertex_to_face_labels((v, f), [0, 1, 1, 2]).tolist()  # face 1: 1, 2, 1 -> 1
    [1, 1]
    >>> vertex_to_face_labels((v, f), [0, 1, 2, 2]).tolist()  # face 0 tied: right angle at vertex 0
    [0, 2]
    """
    m = as_mesh(mesh)
    labels = as_labels(vertex_labels, m.n_vertices, None, "vertex_labels", "vertices", allow_unlabeled=True)
    fl = labels[m.faces]  # (m, 3)
    votes = (fl[:, :, None] == fl[:, None, :]).sum(axis=2)  # how many corners share my label
    votes = np.where(fl >= 0, votes, 0)
    key = votes * 10.0 + _face_angles(m)  # angles are < pi < 10
    winner = np.argmax(key, axis=1)
    out = fl[np.arange(fl.shape[0]), winner]
    out[votes.max(axis=1) == 0] = -1
    return out
