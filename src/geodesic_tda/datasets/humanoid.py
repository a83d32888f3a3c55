"""Labelled meshes: the Labeled PSB reader, label conversions, procedural humanoids.

Three things live here:

* :func:`load_labeled_psb` reads the Labeled Princeton Segmentation Benchmark
  layout (``<root>/<Category>/<id>.off`` with ``<id>_labels.txt``, each possibly
  gzip-compressed) into :class:`LabeledMesh` records; :func:`read_face_labels`
  and :func:`write_face_labels` read and write one label file.
* :func:`face_to_vertex_labels` and :func:`vertex_to_face_labels` convert
  per-face labels to per-vertex labels and back, so results can be scored
  both ways.
* :func:`make_humanoid` and :func:`make_humanoid_dataset` build closed,
  labelled, human-like meshes procedurally: the built-in example of the demo
  and of the tests, which need no external data.

The part names of the humanoid are those of the Labeled PSB ``Human``
category, in the same order (:data:`HUMAN_PARTS`), so the label indices of a
humanoid and of a PSB human mean the same part.
"""

from __future__ import annotations

import gzip
import math
import numbers
import os
import re
from collections.abc import Iterable, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from .._io import atomic_write
from .._validation import as_choice, as_positive_int
from .._validation import describe as _describe
from ..mesh import Mesh, as_mesh, load_mesh

__all__ = [
    "LabeledMesh",
    "HUMAN_PARTS",
    "PSB_PART_NAMES",
    "HUMANOID_POSES",
    "load_labeled_psb",
    "load_labeled_mesh",
    "read_face_labels",
    "write_face_labels",
    "face_to_vertex_labels",
    "vertex_to_face_labels",
    "make_humanoid",
    "make_humanoid_dataset",
    "repose_humanoid",
]

#: Part names of the Labeled PSB ``Human`` category, in the order used for label indices.
HUMAN_PARTS: tuple[str, ...] = (
    "head", "torso", "upperarm", "lowerarm", "hand", "upperleg", "lowerleg", "foot",
)

#: Canonical part orders of the Labeled PSB categories known to this module. A
#: category loaded by :func:`load_labeled_psb` numbers its parts in this order
#: (names not listed here come after, sorted), so label ``i`` means the same
#: part in every mesh of the category, whichever meshes are loaded.
PSB_PART_NAMES: dict[str, tuple[str, ...]] = {
    "Human": HUMAN_PARTS,
    "Airplane": ("body", "wing", "stabilizer", "rudder", "engine"),
    "Ant": ("head", "antenna", "torso", "back", "leg"),
    "Hand": ("hand", "thumb", "finger1", "finger2", "finger3", "finger4"),
}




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
        names = _as_part_names(part_names)
        fl = _as_labels(face_labels, self.mesh.n_faces, len(names), "face_labels", "faces", allow_unlabeled=False)
        if vertex_labels is None:
            vl = face_to_vertex_labels(self.mesh, fl, n_labels=len(names))
        else:
            vl = _as_labels(vertex_labels, self.mesh.n_vertices, len(names), "vertex_labels", "vertices", allow_unlabeled=True)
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


def _as_part_names(part_names: Any) -> tuple[str, ...]:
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


def _as_labels(labels: Any, size: int, n_labels: int | None, name: str, what: str,
               allow_unlabeled: bool) -> np.ndarray:
    """Validate an int label array of length ``size`` with values in 0..n_labels-1 (or -1)."""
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


# --------------------------------------------------------------------------- label files


def _read_text(path: Path) -> str:
    try:
        raw = path.read_bytes()
        if path.name.lower().endswith(".gz"):
            raw = gzip.decompress(raw)
    except (OSError, EOFError, gzip.BadGzipFile) as exc:
        raise ValueError(f"cannot read labels file {str(path)!r}: {exc}") from None
    try:
        return raw.decode("utf-8")
    except UnicodeDecodeError:
        raise ValueError(f"labels file {str(path)!r} is not a text file") from None


_INT_TOKEN = re.compile(r"^[+-]?\d+$")


def _parse_label_file(path: Path) -> list[tuple[str, np.ndarray]]:
    """Return the (part name, 1-based face indices) pairs of a label file, in file order."""
    lines = _read_text(path).splitlines()
    while lines and not lines[-1].strip():
        lines.pop()
    if not lines:
        raise ValueError(f"labels file {str(path)!r} is empty")
    if len(lines) % 2:
        raise ValueError(
            f"labels file {str(path)!r} has an odd number of lines ({len(lines)}): expected "
            "pairs of lines, a part name then its 1-based face indices"
        )
    parts = []
    for k in range(0, len(lines), 2):
        name = lines[k].strip()
        if not name or len(name.split()) != 1:
            raise ValueError(
                f"labels file {str(path)!r}, line {k + 1}: expected a part name (one word), got {lines[k][:60]!r}"
            )
        if _INT_TOKEN.match(name):
            raise ValueError(
                f"labels file {str(path)!r}, line {k + 1}: expected a part name, got the number {name!r} "
                "(are the name and index lines out of step?)"
            )
        tokens = lines[k + 1].split()
        try:
            idx = np.array([int(t) for t in tokens], dtype=np.int64)
        except ValueError:
            bad = next(t for t in tokens if not _INT_TOKEN.match(t))
            raise ValueError(
                f"labels file {str(path)!r}, line {k + 2} (faces of part {name!r}): "
                f"{bad[:30]!r} is not an integer face index"
            ) from None
        parts.append((name, idx))
    return parts


def _check_cover(path: Path, parts: list[tuple[str, np.ndarray]], n_faces: int) -> None:
    """Every face 1..n_faces must appear exactly once."""
    where = f"labels file {str(path)!r}"
    for name, idx in parts:
        if idx.size and (idx.min() < 1 or idx.max() > n_faces):
            bad = idx[(idx < 1) | (idx > n_faces)]
            raise ValueError(
                f"{where} refers to face {int(bad[0])} (part {name!r}) but the mesh has {n_faces} faces "
                f"(indices are 1-based, 1..{n_faces}); {bad.size} out-of-range indices in that part"
            )
    all_idx = np.concatenate([idx for _, idx in parts]) if parts else np.empty(0, np.int64)
    counts = np.bincount(all_idx, minlength=n_faces + 1)[1:]
    repeated = np.flatnonzero(counts > 1)
    if repeated.size:
        first = int(repeated[0]) + 1
        owners = [name for name, idx in parts if (idx == first).any()]
        raise ValueError(
            f"{where} assigns {repeated.size} of {n_faces} faces more than once "
            f"(first: face {first}, 1-based, listed {int(counts[first - 1])} times, in parts "
            f"{', '.join(repr(o) for o in dict.fromkeys(owners))})"
        )
    missing = np.flatnonzero(counts == 0)
    if missing.size:
        raise ValueError(
            f"{where} leaves {missing.size} of {n_faces} faces without a label "
            f"(first: face {int(missing[0]) + 1}, 1-based); every face must belong to exactly one part"
        )


def read_face_labels(path: str | os.PathLike, n_faces: int, part_names: Sequence[str] | None = None):
    """Read a PSB label file: pairs of lines, a part name then its 1-based faces.

    Parameters
    ----------
    path : str or path-like
        ``<id>_labels.txt`` or ``<id>_labels.txt.gz``.
    n_faces : int
        The number of faces of the mesh it labels: every face ``1..n_faces``
        must appear exactly once.
    part_names : sequence of str, optional
        The label order to use; every name in the file must be in it. By
        default the order of first appearance in the file. A part listed
        twice is merged.

    Returns
    -------
    face_labels : ndarray of int64, shape (n_faces,)
        Index into ``part_names`` of each face (0-based face order).
    part_names : tuple of str

    Raises
    ------
    FileNotFoundError
        The file does not exist.
    ValueError
        The file is malformed (odd number of lines, a non-integer index) or
        does not label every face exactly once; the message names the file
        and the counts.

    Examples
    --------
    >>> import tempfile, pathlib
    >>> from geodesic_tda.datasets import read_face_labels
    >>> p = pathlib.Path(tempfile.mkdtemp()) / "t_labels.txt"
    >>> _ = p.write_text("top\\n1 3\\nbottom\\n2\\n")
    >>> read_face_labels(p, n_faces=3)
    (array([0, 1, 0]), ('top', 'bottom'))
    """
    p = Path(path)
    if not p.is_file():
        raise FileNotFoundError(f"labels file not found: {str(p)!r}")
    n_faces = as_positive_int(n_faces, "n_faces")
    parts = _parse_label_file(p)
    _check_cover(p, parts, n_faces)
    if part_names is None:
        names = tuple(dict.fromkeys(name for name, _ in parts))
    else:
        names = _as_part_names(part_names)
        unknown = [name for name, _ in parts if name not in names]
        if unknown:
            raise ValueError(
                f"labels file {str(p)!r} has part {unknown[0]!r}, which is not in part_names "
                f"({', '.join(names)})"
            )
    index = {n: i for i, n in enumerate(names)}
    labels = np.empty(n_faces, dtype=np.int64)
    for name, idx in parts:
        labels[idx - 1] = index[name]
    return labels, names


def write_face_labels(path: str | os.PathLike, face_labels: Any, part_names: Sequence[str]) -> Path:
    """Write per-face labels as a PSB label file (gzip-compressed if ``path`` ends with ``.gz``).

    Parts are written in ``part_names`` order; a part with no face is left
    out. The file is written atomically.

    Examples
    --------
    >>> import tempfile, pathlib
    >>> from geodesic_tda.datasets import read_face_labels, write_face_labels
    >>> p = pathlib.Path(tempfile.mkdtemp()) / "t_labels.txt"
    >>> _ = write_face_labels(p, [0, 1, 0], ("top", "bottom"))
    >>> print(p.read_text(), end="")
    top
    1 3
    bottom
    2
    """
    names = _as_part_names(part_names)
    arr = np.asarray(face_labels)
    if arr.ndim != 1 or arr.shape[0] == 0:
        raise ValueError(f"face_labels must be a non-empty 1-D array, got shape {arr.shape}")
    labels = _as_labels(arr, arr.shape[0], len(names), "face_labels", "faces", allow_unlabeled=False)
    lines = []
    for i, name in enumerate(names):
        idx = np.flatnonzero(labels == i) + 1
        if idx.size:
            lines.append(name)
            lines.append(" ".join(map(str, idx.tolist())))
    data = ("\n".join(lines) + "\n").encode("utf-8")
    p = Path(path)
    if p.name.lower().endswith(".gz"):
        data = gzip.compress(data, mtime=0)
    return atomic_write(p, lambda fh: fh.write(data))


def load_labeled_mesh(mesh_path: str | os.PathLike, labels_path: str | os.PathLike,
                      part_names: Sequence[str] | None = None, id: Any = None,
                      category: str | None = None) -> LabeledMesh:
    """Read one mesh file and its PSB label file into a :class:`LabeledMesh`.

    The mesh is read by :func:`geodesic_tda.load_mesh` (file order kept,
    ``.gz`` accepted); ``part_names`` as in :func:`read_face_labels`.
    """
    mesh = load_mesh(mesh_path)
    labels, names = read_face_labels(labels_path, mesh.n_faces, part_names)
    return LabeledMesh(mesh, labels, names, id=id, category=category,
                       metadata={"mesh_file": str(mesh_path), "labels_file": str(labels_path)})


def _find(directory: Path, stem: str) -> Path | None:
    """``stem`` or ``stem.gz`` in ``directory`` (the plain file wins)."""
    for name in (stem, stem + ".gz"):
        p = directory / name
        if p.is_file():
            return p
    return None


def _available_ids(directory: Path) -> list[int]:
    ids = set()
    for p in directory.iterdir():
        m = re.fullmatch(r"(\d+)\.off(\.gz)?", p.name, flags=re.IGNORECASE)
        if m and p.is_file():
            ids.add(int(m.group(1)))
    return sorted(ids)


def _compact(ids: list[int]) -> str:
    """'1-10, 12' for a sorted list of ints."""
    out, i = [], 0
    while i < len(ids):
        j = i
        while j + 1 < len(ids) and ids[j + 1] == ids[j] + 1:
            j += 1
        out.append(str(ids[i]) if i == j else f"{ids[i]}-{ids[j]}")
        i = j + 1
    return ", ".join(out) if out else "none"


def load_labeled_psb(root: str | os.PathLike, category: str, ids: Any = None,
                     part_names: Sequence[str] | None = None) -> list[LabeledMesh]:
    """Read meshes of one Labeled PSB category with their per-face part labels.

    The layout is ``<root>/<category>/<id>.off`` and ``<id>_labels.txt``, each
    possibly gzip-compressed (``.off.gz``, ``_labels.txt.gz``; when both a
    plain and a compressed file exist, the plain one is read). Meshes are
    read in file order, which the label files refer to.

    Parameters
    ----------
    root : str or path-like
        The directory holding the category folders.
    category : str
        ``"Human"``, ``"Ant"``, ``"Hand"``, ``"Airplane"``... (the folder
        name; matched case-insensitively when unambiguous).
    ids : int or iterable of int, optional
        Which meshes; by default every ``<id>.off[.gz]`` of the folder.
    part_names : sequence of str, optional
        The label order. By default the canonical order of the category
        (:data:`PSB_PART_NAMES`, e.g. :data:`HUMAN_PARTS` for ``Human``)
        followed by any other name found, sorted; for an unknown category, the
        sorted union of the names found. All returned meshes share it, so a
        label index means the same part in each.

    Returns
    -------
    list of LabeledMesh
        Sorted by numeric id; ``vertex_labels`` are the area-weighted majority
        of the incident faces (:func:`face_to_vertex_labels`).

    Raises
    ------
    FileNotFoundError
        ``root`` is not a directory, or a mesh has no label file.
    ValueError
        Unknown category or id (the message lists those that exist), or a
        label file that does not label each face exactly once.

    Examples
    --------
    >>> import tempfile, pathlib
    >>> from geodesic_tda.datasets import load_labeled_psb
    >>> root = pathlib.Path(tempfile.mkdtemp())
    >>> (root / "Toy").mkdir()
    >>> _ = (root / "Toy" / "7.off").write_text("OFF\\n3 1 0\\n0 0 0\\n1 0 0\\n0 1 0\\n3 0 1 2\\n")
    >>> _ = (root / "Toy" / "7_labels.txt").write_text("body\\n1\\n")
    >>> [m] = load_labeled_psb(root, "Toy")
    >>> m
    LabeledMesh Toy 7(3 vertices, 1 faces, 1 parts: body)
    >>> m.vertex_labels
    array([0, 0, 0])
    """
    base = Path(root)
    if not base.is_dir():
        raise FileNotFoundError(f"Labeled PSB root directory not found: {str(base)!r}")
    if not isinstance(category, str):
        raise TypeError(f"category must be a string such as 'Human', got {_describe(category)}")
    folders = sorted(p.name for p in base.iterdir() if p.is_dir() and not p.name.startswith("."))
    if category in folders:
        folder = category
    else:
        matches = [f for f in folders if f.lower() == category.lower()]
        if len(matches) != 1:
            raise ValueError(
                f"category {category!r} not found in {str(base)!r}; categories there: "
                f"{', '.join(folders) if folders else 'none'}"
            )
        folder = matches[0]
    directory = base / folder
    available = _available_ids(directory)
    if ids is None:
        wanted = available
        if not wanted:
            raise ValueError(f"no <id>.off or <id>.off.gz mesh files in {str(directory)!r}")
    else:
        if isinstance(ids, numbers.Integral) and not isinstance(ids, bool):
            ids = [ids]
        if isinstance(ids, (str, bytes)) or not isinstance(ids, Iterable):
            raise TypeError(f"ids must be an int or an iterable of ints, got {_describe(ids)}")
        wanted = []
        for i in ids:
            if isinstance(i, bool) or not isinstance(i, numbers.Integral):
                raise TypeError(f"ids must be integers, got {_describe(i)}")
            wanted.append(int(i))
        if not wanted:
            raise ValueError("ids is empty: give at least one mesh id, or None for all")
        missing = sorted(set(wanted) - set(available))
        if missing:
            raise ValueError(
                f"{folder} has no mesh with id {', '.join(map(str, missing))} in {str(directory)!r}; "
                f"ids there: {_compact(available)}"
            )
        wanted = sorted(set(wanted))
    records = []
    for i in wanted:
        mesh_path = _find(directory, f"{i}.off")
        labels_path = _find(directory, f"{i}_labels.txt")
        if labels_path is None:
            raise FileNotFoundError(
                f"mesh {str(mesh_path)!r} has no label file: expected {str(directory / f'{i}_labels.txt')!r} "
                "or the same with .gz"
            )
        mesh = load_mesh(mesh_path)
        parts = _parse_label_file(labels_path)
        _check_cover(labels_path, parts, mesh.n_faces)
        records.append((i, mesh, parts, mesh_path, labels_path))
    if part_names is None:
        found = {name for record in records for name, _ in record[2]}
        canonical = PSB_PART_NAMES.get(folder, ())
        names = tuple(canonical) + tuple(sorted(found - set(canonical)))
    else:
        names = _as_part_names(part_names)
    index = {n: k for k, n in enumerate(names)}
    out = []
    for i, mesh, parts, mesh_path, labels_path in records:
        labels = np.empty(mesh.n_faces, dtype=np.int64)
        for name, idx in parts:
            if name not in index:
                raise ValueError(
                    f"labels file {str(labels_path)!r} has part {name!r}, which is not in part_names "
                    f"({', '.join(names)})"
                )
            labels[idx - 1] = index[name]
        out.append(LabeledMesh(mesh, labels, names, id=i, category=folder,
                               metadata={"mesh_file": str(mesh_path), "labels_file": str(labels_path)}))
    return out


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
    labels = _as_labels(face_labels, m.n_faces, None, "face_labels", "faces", allow_unlabeled=True)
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
    labels = _as_labels(vertex_labels, m.n_vertices, None, "vertex_labels", "vertices", allow_unlabeled=True)
    fl = labels[m.faces]  # (m, 3)
    votes = (fl[:, :, None] == fl[:, None, :]).sum(axis=2)  # how many corners share my label
    votes = np.where(fl >= 0, votes, 0)
    key = votes * 10.0 + _face_angles(m)  # angles are < pi < 10
    winner = np.argmax(key, axis=1)
    out = fl[np.arange(fl.shape[0]), winner]
    out[votes.max(axis=1) == 0] = -1
    return out


# --------------------------------------------------------------------------- humanoid: geometry

#: Poses known to :func:`make_humanoid` (``"random"`` draws joint angles at random).
HUMANOID_POSES: tuple[str, ...] = ("neutral", "tpose", "walk", "arms_up", "sit", "random")

# Base joint angles in degrees: arm abduction (from hanging down, outwards), arm
# flexion (forwards), elbow bend, leg abduction, hip flexion, knee bend, torso
# lean (forwards). One value for both sides, or (left, right).
_POSES: dict[str, dict[str, Any]] = {
    "neutral": dict(arm_abd=36, arm_flex=0, elbow=12, leg_abd=7, hip_flex=0, knee=3, lean=0),
    "tpose": dict(arm_abd=88, arm_flex=0, elbow=2, leg_abd=7, hip_flex=0, knee=0, lean=0),
    "walk": dict(arm_abd=22, arm_flex=(-28, 28), elbow=(18, 30), leg_abd=4,
                 hip_flex=(24, -16), knee=(6, 35), lean=4),
    "arms_up": dict(arm_abd=150, arm_flex=8, elbow=10, leg_abd=8, hip_flex=0, knee=2, lean=0),
    "sit": dict(arm_abd=25, arm_flex=55, elbow=25, leg_abd=15, hip_flex=80, knee=80, lean=-4),
}
_RANDOM_RANGES = dict(arm_abd=(22, 150), arm_flex=(-35, 45), elbow=(0, 70), leg_abd=(5, 25),
                      hip_flex=(-20, 60), knee=(0, 70), lean=(-5, 10))


def _smin(a: np.ndarray, b: np.ndarray, k: float) -> np.ndarray:
    """Polynomial smooth minimum (blends surfaces within distance ``k``)."""
    h = np.clip(0.5 + 0.5 * (b - a) / k, 0.0, 1.0)
    return b + (a - b) * h - k * h * (1.0 - h)


class _Piece:
    """A rounded cone from ``a`` (radius ``ra``) to ``b`` (radius ``rb``), optionally
    flattened by ``flat`` along the unit direction ``axis``; ``part`` is its label."""

    __slots__ = ("a", "b", "ra", "rb", "axis", "flat", "part")

    def __init__(self, a, b, ra, rb, part, axis=None, flat=1.0):
        self.a, self.b = np.asarray(a, float), np.asarray(b, float)
        self.ra, self.rb, self.part = float(ra), float(rb), part
        self.axis = None if axis is None else np.asarray(axis, float) / np.linalg.norm(axis)
        self.flat = float(flat)

    def inflated(self, r_min: float) -> _Piece:
        """The same piece with every radius (after flattening) at least ``r_min``."""
        ra, rb = max(self.ra, r_min), max(self.rb, r_min)
        flat = min(1.0, max(self.flat, r_min / min(ra, rb)))
        return _Piece(self.a, self.b, ra, rb, self.part, self.axis, flat)

    def bounds(self):
        r = max(self.ra, self.rb)
        lo = np.minimum(self.a, self.b) - r
        hi = np.maximum(self.a, self.b) + r
        return lo, hi

    def sdf(self, p: np.ndarray) -> np.ndarray:
        """Distance-like field of the piece at points ``p`` (..., 3)."""
        q = p - self.a
        if self.axis is not None and self.flat != 1.0:
            along = q @ self.axis
            q = q + ((1.0 / self.flat) - 1.0) * along[..., None] * self.axis
        d = _round_cone(q, self.b - self.a, self.ra, self.rb)
        return d * self.flat if self.flat < 1.0 else d


def _round_cone(q: np.ndarray, ba: np.ndarray, r1: float, r2: float) -> np.ndarray:
    """Exact distance to the convex hull of two balls (centres 0 and ``ba``)."""
    l2 = float(ba @ ba)
    rr = r1 - r2
    a2 = l2 - rr * rr
    il2 = 1.0 / l2
    y = q @ ba
    z = y - l2
    x2 = np.maximum(l2 * (l2 * np.einsum("...i,...i->...", q, q) - y * y), 0.0)  # |q l2 - y ba|^2
    y2 = y * y * l2
    z2 = z * z * l2
    k = math.copysign(1.0, rr) * rr * rr * x2
    side = np.sqrt(np.maximum(x2 * a2 * il2, 0.0))
    d = (side + y * rr) * il2 - r1
    cap_b = np.sign(z) * a2 * z2 > k
    cap_a = np.sign(y) * a2 * y2 < k
    d = np.where(cap_a, np.sqrt(x2 + y2) * il2 - r1, d)
    d = np.where(cap_b, np.sqrt(x2 + z2) * il2 - r2, d)
    return d


def _rot(axis: np.ndarray, angle: float) -> np.ndarray:
    """Rotation matrix about ``axis`` by ``angle`` radians (Rodrigues)."""
    a = np.asarray(axis, float)
    a = a / np.linalg.norm(a)
    K = np.array([[0, -a[2], a[1]], [a[2], 0, -a[0]], [-a[1], a[0], 0]])
    return np.eye(3) + math.sin(angle) * K + (1 - math.cos(angle)) * (K @ K)


def _bend_rot(u: np.ndarray, toward: np.ndarray, angle: float) -> np.ndarray:
    """The rotation that turns unit vector ``u`` by ``angle`` radians toward ``toward``."""
    axis = np.cross(u, toward)
    if np.linalg.norm(axis) < 1e-6:
        axis = np.cross(u, [1.0, 0.0, 0.0])
    return _rot(axis, angle)


def _bend(u: np.ndarray, toward: np.ndarray, angle: float) -> np.ndarray:
    """Rotate unit vector ``u`` by ``angle`` radians toward direction ``toward``."""
    return _bend_rot(u, toward, angle) @ u


def _side(value, i):
    return value[i] if isinstance(value, (tuple, list)) else value


_ANGLE_KEYS = ("arm_abd", "arm_flex", "elbow", "leg_abd", "hip_flex", "knee")
_ANGLE_MIN = {"elbow": 0.0, "knee": 0.0, "arm_abd": 20.0, "leg_abd": 3.0}  # others: -90

#: The rigid bones of the humanoid skeleton, for :func:`repose_humanoid`: the torso
#: (with neck and head), then on each side (``_l`` is ``-x``, ``_r`` is ``+x``)
#: the six limb segments.
_BONES: tuple[str, ...] = ("torso",) + tuple(
    f"{b}_{s}" for s in ("l", "r") for b in ("upperarm", "lowerarm", "hand", "upperleg", "lowerleg", "foot")
)


def _skeleton(rng: np.random.Generator | None, pose: str, variation: float) -> tuple[list[_Piece], dict]:
    """The pieces of a humanoid about 1.75 tall (``z`` up, facing ``+y``), and its parameters."""

    def jit(scale):  # a random factor around 1 (exactly 1 without rng)
        return 1.0 + (variation * scale * rng.uniform(-1, 1) if rng is not None else 0.0)

    def jit_deg(value, spread):
        return value + (variation * spread * rng.uniform(-1, 1) if rng is not None else 0.0)

    if pose == "random":
        if rng is None:
            raise ValueError("pose='random' needs random numbers: use variation > 0")
        angles = _random_angles(rng)
    else:
        angles = dict(_POSES[pose])
    ang = {}
    for key in _ANGLE_KEYS:
        lo = _ANGLE_MIN.get(key, -90.0)
        ang[key] = tuple(float(max(lo, jit_deg(_side(angles[key], s), 8.0))) for s in (0, 1))
    ang["lean"] = float(jit_deg(angles["lean"], 3.0))

    # lengths and thicknesses (left and right share them)
    L = dict(
        torso=0.48 * jit(0.06), shoulder=0.20 * jit(0.08), hip=0.095 * jit(0.08),
        upperarm=0.30 * jit(0.10), lowerarm=0.26 * jit(0.10), hand=0.15 * jit(0.10),
        upperleg=0.41 * jit(0.08), lowerleg=0.41 * jit(0.08), foot=0.22 * jit(0.08),
        neck=0.08 * jit(0.15), head=0.10 * jit(0.08),
    )
    T = dict(torso=jit(0.12), arm=jit(0.15), leg=jit(0.12), head=jit(0.08))
    toe_out = tuple(float(jit_deg(8.0, 6.0)) for _ in (0, 1))  # feet turned out, degrees
    pieces, _, _ = _build_skeleton(ang, L, T, toe_out)
    params = {"pose": pose, "angles_deg": ang, "lengths": L, "thickness": T, "toe_out_deg": toe_out}
    return pieces, params


def _random_angles(rng: np.random.Generator) -> dict[str, Any]:
    angles = {k: (float(rng.uniform(*r)), float(rng.uniform(*r))) for k, r in _RANDOM_RANGES.items()}
    angles["lean"] = angles["lean"][0]
    return angles


def _build_skeleton(ang: dict, L: dict, T: dict, toe_out: Sequence[float]):
    """The pieces of a humanoid with joint angles ``ang`` (degrees), lengths ``L``,
    thicknesses ``T`` and feet turned out by ``toe_out`` (degrees, left and right).

    Returns ``(pieces, piece_bone, frames)``: ``piece_bone[j]`` is the index in
    :data:`_BONES` of the bone that carries piece ``j``, and ``frames[b]`` is the
    ``(origin, rotation)`` of bone ``b``: its joint, and the rotation that takes
    the bone from its rest orientation (limbs hanging straight down, feet
    forwards, torso upright) to this pose.
    """
    up = np.array([0.0, 0.0, 1.0])
    fwd = np.array([0.0, 1.0, 0.0])
    lateral = np.array([1.0, 0.0, 0.0])
    pelvis = np.array([0.0, 0.0, L["upperleg"] + L["lowerleg"] + 0.13])
    lean = _rot(lateral, math.radians(ang["lean"]))  # tilts +z towards +y
    spine, front = lean @ up, lean @ fwd
    chest = pelvis + L["torso"] * spine  # the shoulder line
    waist = pelvis + 0.3 * L["torso"] * spine
    tt = T["torso"]
    pieces = [
        _Piece(pelvis - 0.04 * spine, waist, 0.15 * tt, 0.13 * tt, "torso", axis=front, flat=0.7),
        _Piece(waist, chest - 0.07 * spine, 0.13 * tt, 0.16 * tt, "torso", axis=front, flat=0.66),
        _Piece(chest - 0.6 * L["shoulder"] * lateral - 0.04 * spine,
               chest + 0.6 * L["shoulder"] * lateral - 0.04 * spine,
               0.075 * tt, 0.075 * tt, "torso", axis=front, flat=0.8),
    ]
    th = T["head"]
    neck_top = chest + L["neck"] * spine
    pieces.append(_Piece(chest - 0.03 * spine, neck_top, 0.05 * th, 0.047 * th, "head"))
    head_c = neck_top + 0.9 * L["head"] * spine
    pieces.append(_Piece(head_c - 0.2 * L["head"] * spine, head_c + 0.25 * L["head"] * spine,
                         L["head"] * th, 0.93 * L["head"] * th, "head", axis=lateral, flat=0.85))
    piece_bone = [0] * len(pieces)
    frames: list[tuple[np.ndarray, np.ndarray]] = [(pelvis, lean)]
    ta, tl = T["arm"], T["leg"]
    for i, s in enumerate((-1.0, 1.0)):
        b0 = 1 + 6 * i
        # arm: hangs down, abducts outwards, flexes forwards; the elbow bends forwards
        abd, flex, elbow = (math.radians(ang[k][i]) for k in ("arm_abd", "arm_flex", "elbow"))
        d = lean @ (_rot(lateral, flex) @ np.array([s * math.sin(abd), 0.0, -math.cos(abd)]))
        R1 = lean @ _rot(lateral, flex) @ _rot(fwd, -s * abd)  # R1 @ (0, 0, -1) == d
        sh = chest + s * L["shoulder"] * lateral - 0.03 * spine
        el = sh + L["upperarm"] * d
        R2 = _bend_rot(d, front, elbow) @ R1
        d2 = _bend(d, front, elbow)  # == R2 @ (0, 0, -1)
        wr = el + L["lowerarm"] * d2
        pieces.append(_Piece(sh, el, 0.052 * ta, 0.042 * ta, "upperarm"))
        pieces.append(_Piece(el, wr, 0.041 * ta, 0.031 * ta, "lowerarm"))
        palm = np.cross(d2, front)
        if np.linalg.norm(palm) < 0.3:
            palm = np.cross(d2, lateral)
        pieces.append(_Piece(wr + 0.015 * d2, wr + 0.7 * L["hand"] * d2, 0.042 * ta, 0.036 * ta,
                             "hand", axis=palm, flat=0.65))
        frames += [(sh, R1), (el, R2), (wr, R2)]
        # leg: abducts outwards, the hip flexes forwards, the knee bends backwards
        abd, flex, knee = (math.radians(ang[k][i]) for k in ("leg_abd", "hip_flex", "knee"))
        d = _rot(lateral, flex) @ np.array([s * math.sin(abd), 0.0, -math.cos(abd)])
        R4 = _rot(lateral, flex) @ _rot(fwd, -s * abd)
        hp = pelvis + s * L["hip"] * lateral - 0.03 * up
        kn = hp + L["upperleg"] * d
        R5 = _bend_rot(d, -fwd, knee) @ R4
        d2 = _bend(d, -fwd, knee)
        an = kn + L["lowerleg"] * d2
        pieces.append(_Piece(hp, kn, 0.088 * tl, 0.06 * tl, "upperleg"))
        pieces.append(_Piece(kn, an, 0.058 * tl, 0.04 * tl, "lowerleg"))
        # foot: from the heel forwards, square to the lower leg, toes slightly out
        fdir = _rot(up, -math.radians(s * toe_out[i])) @ fwd
        fdir = fdir - (fdir @ d2) * d2
        fdir /= np.linalg.norm(fdir)
        heel = an - 0.04 * fdir + 0.035 * d2
        pieces.append(_Piece(heel, heel + 0.8 * L["foot"] * fdir, 0.045 * tl, 0.038 * tl, "foot",
                             axis=d2 - (d2 @ fdir) * fdir, flat=0.7))
        # the foot's frame: (toe direction, sideways, -down) against the rest (fwd, x, up)
        side = np.cross(fdir, -d2)
        frames += [(hp, R4), (kn, R5), (an, np.column_stack([side, fdir, -d2]))]
        piece_bone += [b0, b0 + 1, b0 + 2, b0 + 3, b0 + 4, b0 + 5]
    return pieces, piece_bone, frames


def _field(pieces: list[_Piece], p: np.ndarray, k: float) -> np.ndarray:
    out = None
    for piece in pieces:
        d = piece.sdf(p)
        out = d if out is None else _smin(out, d, k)
    return out


def _field_grid(pieces: list[_Piece], origin: np.ndarray, h: float, shape: tuple[int, int, int],
                k: float) -> np.ndarray:
    """Sample the smooth union on a grid, each piece only near its bounding box."""
    margin = k + 3.0 * h
    F = np.full(shape, margin, dtype=np.float64)
    axes = [origin[i] + h * np.arange(shape[i]) for i in range(3)]
    for piece in pieces:
        lo, hi = piece.bounds()
        sl = []
        for i in range(3):
            a = max(int(math.floor((lo[i] - margin - origin[i]) / h)), 0)
            b = min(int(math.ceil((hi[i] + margin - origin[i]) / h)) + 1, shape[i])
            sl.append(slice(a, b))
        X, Y, Z = np.meshgrid(axes[0][sl[0]], axes[1][sl[1]], axes[2][sl[2]], indexing="ij")
        d = piece.sdf(np.stack([X, Y, Z], axis=-1))
        F[tuple(sl)] = _smin(F[tuple(sl)], d, k)
    return F


# --------------------------------------------------------------------------- marching tetrahedra

# Kuhn (Freudenthal) split of the unit cube into 6 tetrahedra, one per axis
# permutation: 0 -> e_p0 -> e_p0 + e_p1 -> (1, 1, 1). The split is the same in
# every cube, so the piecewise-linear field is continuous and its zero set is a
# closed 2-manifold when no grid value is exactly 0.
_PERMS = ((0, 1, 2), (0, 2, 1), (1, 0, 2), (1, 2, 0), (2, 0, 1), (2, 1, 0))
_PERM_SIGN = (1, -1, -1, 1, 1, -1)


def _tet_corners() -> np.ndarray:
    """(6, 4, 3) integer corner offsets of the Kuhn tetrahedra."""
    out = np.zeros((6, 4, 3), dtype=np.int64)
    for t, p in enumerate(_PERMS):
        out[t, 1, p[0]] = 1
        out[t, 2, p[0]] = out[t, 2, p[1]] = 1
        out[t, 3] = 1
    return out


def _case_table() -> list[list[tuple[tuple[int, int], ...]]]:
    """For each of the 16 inside/outside patterns of a positively oriented tet,
    its triangles as triples of crossing edges (i, j), oriented so that the
    normal points to the outside (positive) corners."""
    ref = np.array([[0, 0, 0], [1, 0, 0], [1, 1, 0], [1, 1, 1]], dtype=float)
    table = []
    for case in range(16):
        neg = [i for i in range(4) if case >> i & 1]
        pos = [i for i in range(4) if not case >> i & 1]
        if not neg or not pos:
            table.append([])
            continue
        if len(neg) == 1 or len(pos) == 1:
            apex = neg[0] if len(neg) == 1 else pos[0]
            others = [i for i in range(4) if i != apex]
            tris = [tuple((min(apex, o), max(apex, o)) for o in others)]
        else:
            a, b = neg
            c, d = pos
            ring = [(a, c), (a, d), (b, d), (b, c)]
            ring = [tuple(sorted(e)) for e in ring]
            tris = [(ring[0], ring[1], ring[2]), (ring[0], ring[2], ring[3])]
        fixed = []
        out_pt = ref[pos].mean(axis=0)
        for tri in tris:
            pts = [0.5 * (ref[i] + ref[j]) for i, j in tri]
            n = np.cross(pts[1] - pts[0], pts[2] - pts[0])
            if n @ (out_pt - pts[0]) < 0:
                tri = (tri[0], tri[2], tri[1])
            fixed.append(tri)
        table.append(fixed)
    return table


_TETS = _tet_corners()
_CASES = _case_table()


def _marching_tets(F: np.ndarray, origin: np.ndarray, h: float) -> tuple[np.ndarray, np.ndarray]:
    """Triangulate the zero set of grid values ``F`` (negative inside)."""
    nx, ny, nz = F.shape
    strides = np.array([ny * nz, nz, 1], dtype=np.int64)
    neg = F < 0
    # cubes with a sign change among their 8 corners
    c = neg[:-1, :-1, :-1].astype(np.int8)
    s = np.zeros_like(c)
    for dx in (0, 1):
        for dy in (0, 1):
            for dz in (0, 1):
                s += neg[dx:nx - 1 + dx, dy:ny - 1 + dy, dz:nz - 1 + dz]
    active = np.argwhere((s > 0) & (s < 8))  # (q, 3) cube origins
    flatF = F.ravel()
    all_tris = []
    for t in range(6):
        corner_idx = (active[:, None, :] + _TETS[t][None, :, :]) @ strides  # (q, 4) grid indices
        vals = flatF[corner_idx]
        case = ((vals < 0) * np.array([1, 2, 4, 8])).sum(axis=1)
        for cs in range(1, 15):
            sel = np.flatnonzero(case == cs)
            if not sel.size:
                continue
            ci = corner_idx[sel]
            for tri in _CASES[cs]:
                if _PERM_SIGN[t] < 0:
                    tri = (tri[0], tri[2], tri[1])
                keys = []
                for i, j in tri:  # edge key: lower corner * 8 + direction code
                    lo, hi = ci[:, i], ci[:, j]  # corners are ordered: hi - lo is a 0/1 offset
                    diff = hi - lo
                    code = (diff // strides[0]) * 4 + ((diff % strides[0]) // strides[1]) * 2 + (diff % strides[1])
                    keys.append(lo * 8 + code)
                all_tris.append(np.stack(keys, axis=1))
    tri_keys = np.concatenate(all_tris, axis=0)
    uniq, inv = np.unique(tri_keys, return_inverse=True)
    faces = inv.reshape(-1, 3).astype(np.int64)
    lo = uniq // 8
    code = uniq % 8
    off = np.stack([(code >> 2) & 1, (code >> 1) & 1, code & 1], axis=1)
    hi = lo + off @ strides
    fa, fb = flatF[lo], flatF[hi]
    tpar = fa / (fa - fb)
    ijk = np.stack(np.unravel_index(lo, F.shape), axis=1).astype(np.float64)
    verts = origin + h * (ijk + tpar[:, None] * off)
    return verts, faces


def _vertex_count(F: np.ndarray) -> int:
    """Number of Kuhn-lattice edges with a sign change (= vertices of the mesh)."""
    neg = F < 0
    nx, ny, nz = F.shape
    total = 0
    for code in range(1, 8):
        dx, dy, dz = (code >> 2) & 1, (code >> 1) & 1, code & 1
        a = neg[: nx - dx, : ny - dy, : nz - dz]
        b = neg[dx:, dy:, dz:]
        total += int(np.count_nonzero(a != b))
    return total


def _near(pieces: list[_Piece], p: np.ndarray, margin: float) -> list[np.ndarray]:
    """For each piece, the indices of the points within ``margin`` of its bounding box."""
    out = []
    for piece in pieces:
        lo, hi = piece.bounds()
        out.append(np.flatnonzero(np.all((p >= lo - margin) & (p <= hi + margin), axis=1)))
    return out


def _field_near(pieces, near, p, k, margin):
    """:func:`_field` evaluated only where each piece can matter (elsewhere it is > margin)."""
    out = np.full(p.shape[0], margin)
    for piece, idx in zip(pieces, near):
        if idx.size:
            out[idx] = _smin(out[idx], piece.sdf(p[idx]), k)
    return out


def _relax(verts, faces, pieces, k, h, iterations=4):
    """Even out the marching-tets triangles: tangential Laplacian steps, each
    followed by a Newton projection back onto the implicit surface."""
    from scipy import sparse

    n = verts.shape[0]
    e = np.concatenate([faces[:, [0, 1]], faces[:, [1, 2]], faces[:, [2, 0]]])
    A = sparse.coo_matrix((np.ones(len(e)), (e[:, 0], e[:, 1])), shape=(n, n)).tocsr()
    A = ((A + A.T) > 0).astype(np.float64)
    A = sparse.diags(1.0 / np.asarray(A.sum(axis=1)).ravel()) @ A  # neighbour average
    margin = k + 3.0 * h  # vertices move less than h in all
    near = _near(pieces, verts, margin)
    eps = 1e-4 * h
    basis = np.eye(3) * eps
    v = verts.copy()
    g = g2 = None
    for _ in range(iterations + 1):
        if g is not None:
            disp = A @ v - v
            disp -= (np.einsum("ij,ij->i", disp, g) / g2)[:, None] * g  # tangential part only
            v = v + 0.5 * disp
        f0 = _field_near(pieces, near, v, k, margin)
        g = np.stack([(_field_near(pieces, near, v + o, k, margin) - f0) / eps for o in basis], axis=1)
        g2 = np.maximum(np.einsum("ij,ij->i", g, g), 1e-12)
        step = (f0 / g2)[:, None] * g  # Newton step towards the zero set
        length = np.linalg.norm(step, axis=1)
        step *= np.minimum(1.0, 0.3 * h / np.maximum(length, 1e-300))[:, None]
        v = v - step
    return v


def _topology_ok(verts, faces) -> bool:
    """Closed, manifold, one component, genus 0 (Euler characteristic 2)."""
    from scipy import sparse
    from scipy.sparse.csgraph import connected_components

    n = verts.shape[0]
    e = np.sort(np.concatenate([faces[:, [0, 1]], faces[:, [1, 2]], faces[:, [2, 0]]]), axis=1)
    keys, counts = np.unique(e[:, 0] * n + e[:, 1], return_counts=True)
    if not np.all(counts == 2):  # every edge in exactly two faces
        return False
    edges = np.stack([keys // n, keys % n], axis=1)
    g = sparse.coo_matrix((np.ones(len(edges)), (edges[:, 0], edges[:, 1])), shape=(n, n))
    n_comp, _ = connected_components(g, directed=False)
    if n_comp != 1:
        return False
    used = np.zeros(n, bool)
    used[faces.ravel()] = True
    return bool(used.all() and n - len(edges) + len(faces) == 2)


def _as_rng(seed: Any) -> np.random.Generator:
    if isinstance(seed, np.random.Generator):
        return seed
    if seed is None or (isinstance(seed, numbers.Integral) and not isinstance(seed, bool)):
        if seed is not None and seed < 0:
            raise ValueError(f"seed must be a non-negative int, a numpy Generator or None, got {seed}")
        return np.random.default_rng(seed)
    if isinstance(seed, np.random.SeedSequence):
        return np.random.default_rng(seed)
    raise TypeError(f"seed must be an int, a numpy Generator or None, got {_describe(seed)}")


_R_MIN = 0.9  # thinnest radius, in grid spacings (more on a redraw)
_MIN_VERTICES = 1000
_MAX_VERTICES = 2_000_000


def make_humanoid(n_vertices: int = 5000, pose: str = "neutral", seed: Any = None,
                  variation: float = 1.0, return_labels: bool = True):
    """A procedural, closed, labelled human figure.

    The figure (height about 1.75, ``z`` up, facing ``+y``) is the smooth
    union of rounded cones along a skeleton (torso, neck and head, and on each
    side upper arm, lower arm, hand, upper leg, lower leg, foot), polygonised
    by marching tetrahedra on a grid whose spacing is chosen so the mesh has
    about ``n_vertices`` vertices, then relaxed (Laplacian steps projected
    back onto the surface). The result is one closed, manifold, genus-0
    triangle surface (this is checked; a failed draw is redrawn).

    Each vertex (face) takes the label of the skeleton piece whose field is
    smallest at the vertex (at the face centroid); the neck counts as head.
    Part names and label order are those of the Labeled PSB ``Human``
    category (:data:`HUMAN_PARTS`); left and right share a label, as in PSB.

    Parameters
    ----------
    n_vertices : int, default 5000
        Target vertex count (1000 to 2,000,000); the result is within about
        10%. The grid spacing ``h`` follows from it, and pieces thinner than
        ``0.9 h`` (wrists, hands, feet below about 3000 vertices) are
        thickened to ``0.9 h`` so that the surface stays in one piece.
    pose : str, default "neutral"
        One of :data:`HUMANOID_POSES`: ``"neutral"`` (arms slightly spread),
        ``"tpose"``, ``"walk"``, ``"arms_up"``, ``"sit"`` or ``"random"``
        (joint angles drawn at random, each side independently).
    seed : int, numpy Generator or None
        Randomness of the proportions (limb lengths and thicknesses, within
        about 10-15%) and of the joint angles (about 8 degrees around the
        pose). The same int gives the same mesh; ``None`` draws fresh
        randomness.
    variation : float, default 1.0
        Scale of the random variation; ``0`` gives the exact template (then
        the seed does not matter, except for ``pose="random"``).
    return_labels : bool, default True
        Return a :class:`LabeledMesh` (category ``"Humanoid"``); if False,
        only the :class:`~geodesic_tda.Mesh`.

    Returns
    -------
    LabeledMesh or Mesh

    Examples
    --------
    >>> from geodesic_tda.datasets import make_humanoid
    >>> h = make_humanoid(n_vertices=1500, pose="walk", seed=0)
    >>> h.part_names
    ('head', 'torso', 'upperarm', 'lowerarm', 'hand', 'upperleg', 'lowerleg', 'foot')
    >>> abs(h.n_vertices - 1500) < 0.15 * 1500, sorted(set(h.vertex_labels.tolist()))
    (True, [0, 1, 2, 3, 4, 5, 6, 7])
    """
    if isinstance(n_vertices, bool) or not isinstance(n_vertices, numbers.Integral):
        raise TypeError(f"n_vertices must be an int, got {_describe(n_vertices)}")
    n_vertices = int(n_vertices)
    if not _MIN_VERTICES <= n_vertices <= _MAX_VERTICES:
        raise ValueError(
            f"n_vertices must be between {_MIN_VERTICES} and {_MAX_VERTICES} (thinner limbs "
            f"need at least {_MIN_VERTICES} vertices to stay connected), got {n_vertices}"
        )
    pose = as_choice(pose, HUMANOID_POSES, "pose")
    if isinstance(variation, bool) or not isinstance(variation, numbers.Real) or not (0 <= variation <= 2):
        raise ValueError(f"variation must be a number in [0, 2], got {variation!r}")
    if not isinstance(return_labels, (bool, np.bool_)):
        raise TypeError(f"return_labels must be True or False, got {_describe(return_labels)}")
    rng = _as_rng(seed)
    for attempt in range(8):
        use_rng = rng if (variation > 0 or pose == "random") else None
        pieces, params = _skeleton(use_rng, pose, float(variation))
        # a new draw of the variation, or (without variation) thicker thin parts
        r_min = _R_MIN + (0.0 if use_rng is not None else 0.1 * attempt)
        result = _polygonise(pieces, n_vertices, r_min=r_min)
        if result is not None:
            break
    else:  # pragma: no cover - never seen: of 144 meshes (6 poses x 8 seeds x 1k, 2k, 5k vertices) none needed more than 3 draws
        raise RuntimeError(f"could not build a closed humanoid with pose {pose!r} in 8 draws")
    verts, faces, pieces = result
    mesh = Mesh(verts, faces, name=f"humanoid-{pose}")
    if not return_labels:
        return mesh
    names = HUMAN_PARTS
    part_index = np.array([names.index(p.part) for p in pieces])
    vl = part_index[np.argmin(np.stack([p.sdf(verts) for p in pieces], axis=1), axis=1)]
    cent = verts[faces].mean(axis=1)
    fl = part_index[np.argmin(np.stack([p.sdf(cent) for p in pieces], axis=1), axis=1)]
    params["attempts"] = attempt + 1
    return LabeledMesh(mesh, fl, names, vertex_labels=vl,
                       id=seed if isinstance(seed, numbers.Integral) else None,
                       category="Humanoid", metadata=params)


def _polygonise(pieces: list[_Piece], n_vertices: int, r_min: float = _R_MIN):
    """Mesh the smooth union of ``pieces`` with about ``n_vertices`` vertices.

    Returns ``(vertices, faces, pieces_used)`` or None when a check fails.
    Pieces thinner than the grid allows are thickened to ``r_min * h``.
    """
    k = 0.02  # blending distance of the smooth union
    # the vertex count is ~ 4.5 area / h^2 (Kuhn lattice edges crossing a surface):
    # guess h from a typical area, then correct it from the measured count
    h = math.sqrt(4.5 * 2.0 / n_vertices)
    for _ in range(5):
        used = [p.inflated(r_min * h) for p in pieces]
        lo = np.min([p.bounds()[0] for p in used], axis=0)
        hi = np.max([p.bounds()[1] for p in used], axis=0)
        origin = lo - 2 * h - k
        shape = tuple(int(x) for x in np.ceil((hi - lo + 4 * h + 2 * k) / h) + 1)
        F = _field_grid(used, origin, h, shape, k)
        F[np.abs(F) < 1e-6 * h] = 1e-6 * h  # no exact zeros: the zero set stays a manifold
        count = _vertex_count(F)
        if abs(count - n_vertices) <= 0.05 * n_vertices:
            break
        h_used = h
        h = h * math.sqrt(count / n_vertices)
    else:
        h = h_used
    verts, faces = _marching_tets(F, origin, h)
    verts = _relax(verts, faces, used, k, h)
    if not _topology_ok(verts, faces):
        return None
    p = verts[faces]
    area = 0.5 * np.linalg.norm(np.cross(p[:, 1] - p[:, 0], p[:, 2] - p[:, 0]), axis=1)
    if area.min() <= 1e-6 * h * h:
        return None
    return verts, faces, used


def make_humanoid_dataset(n_meshes: int, n_vertices: int = 5000, seed: Any = 0,
                          poses: Sequence[str] | None = None, variation: float = 1.0) -> list[LabeledMesh]:
    """Varied labelled humanoids for training and testing.

    Mesh ``i`` has pose ``poses[i % len(poses)]`` and its own random
    proportions and joint angles, drawn from an independent stream spawned
    from ``seed`` (the same seed gives the same list; mesh ``i`` does not
    depend on ``n_meshes``). Ids are ``0..n_meshes-1``.

    Parameters
    ----------
    n_meshes : int
    n_vertices : int, default 5000
        Target vertex count of each mesh (see :func:`make_humanoid`).
    seed : int or None, default 0
    poses : sequence of str, optional
        Default ``("neutral", "walk", "tpose", "arms_up", "sit", "random")``.
    variation : float, default 1.0

    Examples
    --------
    >>> from geodesic_tda.datasets import make_humanoid_dataset
    >>> ms = make_humanoid_dataset(2, n_vertices=1000, seed=1)
    >>> [m.metadata["pose"] for m in ms], [m.id for m in ms]
    (['neutral', 'walk'], [0, 1])
    """
    n_meshes = as_positive_int(n_meshes, "n_meshes")
    if poses is None:
        poses = ("neutral", "walk", "tpose", "arms_up", "sit", "random")
    if isinstance(poses, str) or not isinstance(poses, Iterable):
        raise TypeError(f"poses must be a sequence of pose names, got {_describe(poses)}")
    poses = tuple(poses)
    if not poses:
        raise ValueError("poses is empty: give at least one pose name")
    for p in poses:
        as_choice(p, HUMANOID_POSES, "poses[i]")
    if seed is not None and (isinstance(seed, bool) or not isinstance(seed, numbers.Integral) or seed < 0):
        raise TypeError(f"seed must be a non-negative int or None, got {_describe(seed)}")
    children = np.random.SeedSequence(seed).spawn(n_meshes)
    out = []
    for i in range(n_meshes):
        h = make_humanoid(n_vertices, pose=poses[i % len(poses)], seed=np.random.default_rng(children[i]),
                          variation=variation)
        h.id = i
        out.append(h)
    return out


# --------------------------------------------------------------------------- humanoid: reposing


def _target_angles(current: dict, pose: Any, seed: Any) -> tuple[str, dict]:
    """The joint angles (degrees, per side) of ``pose``, from the humanoid's ``current`` ones."""
    if isinstance(pose, str):
        pose = as_choice(pose, HUMANOID_POSES, "pose")
        base = _random_angles(_as_rng(seed)) if pose == "random" else _POSES[pose]
        name = pose
    elif isinstance(pose, dict):
        unknown = sorted(set(pose) - set(_ANGLE_KEYS) - {"lean"})
        if unknown:
            raise ValueError(
                f"pose has unknown joint angle {unknown[0]!r}: expected keys among "
                f"{', '.join(repr(k) for k in _ANGLE_KEYS + ('lean',))}"
            )
        base = {**current, **pose}
        name = "custom"
    else:
        raise TypeError(
            f"pose must be a pose name ({', '.join(repr(p) for p in HUMANOID_POSES)}) or a dict of "
            f"joint angles in degrees, got {_describe(pose)}"
        )
    ang = {}
    for key in _ANGLE_KEYS + ("lean",):
        value = base[key]
        sides = tuple(value) if isinstance(value, (tuple, list, np.ndarray)) else (value, value)
        if key == "lean":
            sides = sides[:1]
        elif len(sides) != 2:
            raise ValueError(f"pose[{key!r}] must be one angle or a (left, right) pair, got {value!r}")
        for v in sides:
            if isinstance(v, bool) or not isinstance(v, numbers.Real) or not np.isfinite(v):
                raise ValueError(f"pose[{key!r}] must be finite angles in degrees, got {value!r}")
        lo = _ANGLE_MIN.get(key, -90.0)
        ang[key] = float(sides[0]) if key == "lean" else tuple(float(max(lo, v)) for v in sides)
    return name, ang


def _skin_weights(verts: np.ndarray, faces: np.ndarray, vertex_labels: np.ndarray, pieces: list[_Piece],
                  piece_bone: Sequence[int], blend: float) -> np.ndarray:
    """(n, n_bones) skinning weights: each vertex's bone, diffused over the mesh graph."""
    from scipy import sparse

    n = verts.shape[0]
    part = np.array([HUMAN_PARTS.index(p.part) for p in pieces])
    sdf = np.stack([p.sdf(verts) for p in pieces], axis=1)  # (n, pieces)
    own = (part[None, :] == vertex_labels[:, None]) | (vertex_labels[:, None] < 0)
    sdf = np.where(own, sdf, np.inf)  # the nearest piece of the vertex's own part
    bone = np.asarray(piece_bone)[np.argmin(sdf, axis=1)]
    W = np.zeros((n, len(_BONES)))
    W[np.arange(n), bone] = 1.0
    e = np.concatenate([faces[:, [0, 1]], faces[:, [1, 2]], faces[:, [2, 0]]])
    A = sparse.coo_matrix((np.ones(len(e)), (e[:, 0], e[:, 1])), shape=(n, n)).tocsr()
    A = ((A + A.T) > 0).astype(np.float64)
    P = sparse.diags(1.0 / np.maximum(np.asarray(A.sum(axis=1)).ravel(), 1.0)) @ A
    edge = float(np.linalg.norm(verts[e[:, 0]] - verts[e[:, 1]], axis=1).mean())
    # a lazy random walk of t steps spreads over about edge * sqrt(t / 2)
    steps = int(min(500, math.ceil(2.0 * (blend / edge) ** 2))) if blend > 0 else 0
    for _ in range(steps):
        W = 0.5 * (W + P @ W)
    return W / W.sum(axis=1, keepdims=True)


def repose_humanoid(humanoid: LabeledMesh, pose: Any, seed: Any = None, blend: float = 0.04) -> LabeledMesh:
    """The same humanoid in another pose: same vertices, faces and labels, moved by skinning.

    :func:`make_humanoid` polygonises every pose afresh, so two of its poses
    have different triangulations. This function instead moves the vertices of
    an existing humanoid: it rebuilds the humanoid's skeleton (from the
    proportions and joint angles kept in ``humanoid.metadata``) in its pose and
    in the new one, and moves every vertex by linear blend skinning,
    ``v' = sum_b w_b(v) (R'_b R_b^T (v - o_b) + o'_b)`` over the 13 rigid bones
    (torso with head, and on each side upper arm, lower arm, hand, upper leg,
    lower leg, foot; ``o_b`` is the bone's joint and ``R_b`` its rotation).
    A vertex starts with weight 1 on the bone of the nearest skeleton piece of
    its own part; the weights are then diffused over the mesh graph over a
    distance of about ``blend``, so the surface bends smoothly at the joints.
    Vertex ``i`` of the result corresponds to vertex ``i`` of ``humanoid``:
    the pair is a "nearby shape" for :func:`geodesic_tda.stability.nearby_shapes`.

    Parameters
    ----------
    humanoid : LabeledMesh
        A mesh from :func:`make_humanoid` (or from this function).
    pose : str or dict
        A pose name of :data:`HUMANOID_POSES` (its template joint angles,
        without random variation; ``"random"`` draws them from ``seed``), or a
        dict of joint angles in degrees that replace the humanoid's own:
        keys ``"arm_abd"``, ``"arm_flex"``, ``"elbow"``, ``"leg_abd"``,
        ``"hip_flex"``, ``"knee"`` (one angle or a ``(left, right)`` pair) and
        ``"lean"`` (one angle), e.g. ``{"elbow": 40, "knee": (5, 30)}``.
    seed : int, numpy Generator or None
        Used only by ``pose="random"``.
    blend : float, default 0.04
        Width of the blending zone around the joints (the figure is about 1.75
        tall); ``0`` moves every vertex rigidly with its bone (then the surface
        tears at the joints).

    Returns
    -------
    LabeledMesh
        Same faces, labels, part names, id and category; ``metadata`` has the
        new ``"pose"`` (``"custom"`` for a dict) and ``"angles_deg"``, and
        ``"reposed_from"``, the pose of ``humanoid``.

    Raises
    ------
    ValueError
        ``humanoid`` lacks the skeleton metadata of :func:`make_humanoid`, or
        ``pose`` is not a known pose or valid angles.
    TypeError
        ``humanoid`` is not a LabeledMesh, or ``pose`` neither str nor dict.

    Examples
    --------
    >>> import numpy as np
    >>> from geodesic_tda.datasets import make_humanoid, repose_humanoid
    >>> h = make_humanoid(1200, pose="neutral", seed=0)
    >>> w = repose_humanoid(h, "walk")
    >>> np.array_equal(w.faces, h.faces), np.array_equal(w.vertex_labels, h.vertex_labels)
    (True, True)
    >>> w.metadata["pose"], w.metadata["reposed_from"]
    ('walk', 'neutral')
    """
    if not isinstance(humanoid, LabeledMesh):
        raise TypeError(f"humanoid must be a LabeledMesh from make_humanoid, got {_describe(humanoid)}")
    meta = humanoid.metadata
    missing = [k for k in ("angles_deg", "lengths", "thickness", "toe_out_deg") if k not in meta]
    if missing or humanoid.part_names != HUMAN_PARTS:
        raise ValueError(
            "humanoid must come from make_humanoid (its metadata holds the skeleton), but "
            + (f"its metadata lacks {', '.join(repr(k) for k in missing)}" if missing
               else f"its part names are {humanoid.part_names}")
        )
    if isinstance(blend, bool) or not isinstance(blend, numbers.Real) or not (np.isfinite(blend) and blend >= 0):
        raise ValueError(f"blend must be a finite number >= 0, got {blend!r}")
    name, ang = _target_angles(meta["angles_deg"], pose, seed)
    L, T, toe = meta["lengths"], meta["thickness"], meta["toe_out_deg"]
    pieces, piece_bone, src = _build_skeleton(meta["angles_deg"], L, T, toe)
    _, _, dst = _build_skeleton(ang, L, T, toe)
    v = humanoid.vertices
    W = _skin_weights(v, humanoid.faces, humanoid.vertex_labels, pieces, piece_bone, float(blend))
    out = np.zeros_like(v)
    for b, ((o, R), (o2, R2)) in enumerate(zip(src, dst)):
        sel = np.flatnonzero(W[:, b] > 1e-12)
        if sel.size:
            moved = (v[sel] - o) @ (R2 @ R.T).T + o2
            out[sel] += W[sel, b, None] * moved
    metadata = {**meta, "pose": name, "angles_deg": ang, "reposed_from": meta.get("pose")}
    mesh = Mesh(out, humanoid.faces, name=f"humanoid-{name}")
    return LabeledMesh(mesh, humanoid.face_labels, humanoid.part_names, vertex_labels=humanoid.vertex_labels,
                       id=humanoid.id, category=humanoid.category, metadata=metadata)
