"""The Labeled Princeton Segmentation Benchmark: its label files and its folder layout.

:func:`load_labeled_psb` reads the layout ``<root>/<Category>/<id>.off`` with
``<id>_labels.txt`` (each possibly gzip-compressed) into
:class:`~geodesic_tda.datasets.LabeledMesh` records, with the part order of
:data:`PSB_PART_NAMES`; :func:`load_labeled_mesh` reads one mesh and its label file;
:func:`read_face_labels` and :func:`write_face_labels` read and write one label file.
"""

from __future__ import annotations

import gzip
import numbers
import os
import re
from collections.abc import Iterable, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from .._io import atomic_write
from .._validation import as_positive_int
from .._validation import describe as _describe
from ..mesh import load_mesh
from .labels import LabeledMesh, as_labels, as_part_names

__all__ = [
    "HUMAN_PARTS",
    "PSB_PART_NAMES",
    "load_labeled_psb",
    "load_labeled_mesh",
    "read_face_labels",
    "write_face_labels",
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
        names = as_part_names(part_names)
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
    names = as_part_names(part_names)
    arr = np.asarray(face_labels)
    if arr.ndim != 1 or arr.shape[0] == 0:
        raise ValueError(f"face_labels must be a non-empty 1-D array, got shape {arr.shape}")
    labels = as_labels(arr, arr.shape[0], len(names), "face_labels", "faces", allow_unlabeled=False)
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
        names = as_part_names(part_names)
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
