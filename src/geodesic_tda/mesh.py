"""Triangle meshes: a validated container and a loader that keeps file order."""

from __future__ import annotations

import gzip
import io
import os
import zlib
from pathlib import Path
from typing import Any

import numpy as np

from ._validation import as_faces, as_vertices, gz_hint

__all__ = ["Mesh", "load_mesh", "as_mesh"]


def _own(array: np.ndarray, given: Any) -> np.ndarray:
    """``array``, copied if it is (a view of) the caller's ``given``, which the mesh then
    would freeze (its arrays are read-only) and follow."""
    if isinstance(given, np.ndarray) and np.shares_memory(array, given):
        return array.copy()
    return array


class Mesh:
    """A triangle mesh: float64 ``(n, 3)`` vertices and int64 ``(m, 3)`` faces.

    Inputs are validated and converted once (float32, int32, lists and
    non-contiguous arrays are accepted). Faces with a repeated vertex are kept;
    the edge graph uses their distinct edges.

    Coordinates must lie in the valid range: every ``|x| <= 1e40``, and the
    vertices, unless they all coincide, span at least ``1e-40`` (the largest
    side of their bounding box); a ``ValueError`` says how to rescale otherwise.
    Within it squared lengths, areas and path lengths neither overflow nor
    underflow, so results are accurate relative to the mesh's size and scale
    with it (exactly, for a power of two).

    Examples
    --------
    >>> from geodesic_tda import Mesh
    >>> m = Mesh([[0, 0, 0], [1, 0, 0], [0, 1, 0]], [[0, 1, 2]])
    >>> m.n_vertices, m.n_faces, m.vertices.dtype, m.faces.dtype
    (3, 1, dtype('float64'), dtype('int64'))
    """

    __slots__ = ("vertices", "faces", "name")

    def __init__(self, vertices: Any, faces: Any, name: str | None = None):
        v = _own(as_vertices(vertices), vertices)
        self.vertices = v
        self.faces = _own(as_faces(faces, v.shape[0]), faces)
        self.name = name
        self.vertices.flags.writeable = False
        self.faces.flags.writeable = False

    @property
    def n_vertices(self) -> int:
        return int(self.vertices.shape[0])

    @property
    def n_faces(self) -> int:
        return int(self.faces.shape[0])

    def face_areas(self) -> np.ndarray:
        """Area of each face, ``(m,)`` float64."""
        a, b, c = (self.vertices[self.faces[:, i]] for i in range(3))
        return 0.5 * np.linalg.norm(np.cross(b - a, c - a), axis=1)

    def vertex_areas(self) -> np.ndarray:
        """Each vertex's share of the surface, ``(n,)`` float64: a third of the area of
        every face it is a corner of (the lumped mass matrix; 0 for a vertex in no face).
        They sum to :meth:`area`."""
        w = np.zeros(self.n_vertices)
        np.add.at(w, self.faces.ravel(), np.repeat(self.face_areas() / 3.0, 3))
        return w

    def area(self) -> float:
        """Total surface area."""
        return float(self.face_areas().sum())

    def to_trimesh(self):
        """A ``trimesh.Trimesh`` with the same vertex and face order."""
        import trimesh

        return trimesh.Trimesh(self.vertices.copy(), self.faces.copy(), process=False)

    def __repr__(self) -> str:
        label = f" {self.name!r}" if self.name else ""
        return f"Mesh{label}({self.n_vertices} vertices, {self.n_faces} faces)"


def as_mesh(mesh: Any, faces: Any = None, name: str = "mesh") -> Mesh:
    """Turn a :class:`Mesh`, a ``trimesh.Trimesh``, a ``(vertices, faces)`` pair
    or ``vertices, faces`` given separately into a :class:`Mesh`; a labelled mesh
    or a :class:`~geodesic_tda.MeshGraph` gives the :class:`Mesh` it holds."""
    if faces is not None:
        return Mesh(mesh, faces)
    if isinstance(mesh, Mesh):
        return mesh
    inner = getattr(mesh, "mesh", None)  # LabeledMesh, MeshGraph
    if isinstance(inner, Mesh):
        return inner
    if hasattr(mesh, "vertices") and hasattr(mesh, "faces"):  # trimesh.Trimesh and alike
        return Mesh(np.asarray(mesh.vertices), np.asarray(mesh.faces))
    if isinstance(mesh, (str, os.PathLike)):
        return load_mesh(mesh)
    if isinstance(mesh, (tuple, list)) and len(mesh) == 2:
        return Mesh(mesh[0], mesh[1])
    raise TypeError(
        f"{name} must be a geodesic_tda.Mesh, a trimesh.Trimesh, a path or a "
        f"(vertices, faces) pair, got {type(mesh).__name__}"
    )


def load_mesh(path: str | os.PathLike, file_type: str | None = None) -> Mesh:
    """Read a triangle mesh from any format trimesh reads, plus gzip (``.gz``).

    The file's vertex and face order is kept (``trimesh`` with
    ``process=False``), because label files refer to it.

    Parameters
    ----------
    path : str or path-like
        The file, e.g. ``"human.off"`` or ``"human.off.gz"``.
    file_type : str, optional
        Format (``"off"``, ``"obj"``, ``"ply"``, ``"stl"``...); by default the
        extension, ignoring a trailing ``.gz``.

    Raises
    ------
    FileNotFoundError
        The file does not exist.
    ValueError
        The file cannot be parsed as a triangle mesh (the message names it).
    """
    p = Path(path)
    if not p.is_file():
        raise FileNotFoundError(f"mesh file not found: {str(p)!r}{gz_hint(p)}")
    name = p.name
    compressed = name.lower().endswith(".gz")
    stem = name[:-3] if compressed else name
    if file_type is None:
        suffix = Path(stem).suffix.lower().lstrip(".")
        if not suffix:
            raise ValueError(f"cannot tell the format of {str(p)!r}: give file_type='off' or similar")
        file_type = suffix
    try:
        raw = p.read_bytes()
        if compressed:
            raw = gzip.decompress(raw)
    except (OSError, EOFError, gzip.BadGzipFile, zlib.error) as exc:
        raise ValueError(f"cannot read mesh file {str(p)!r}: {exc}") from None
    if file_type == "off":
        v, f = _parse_off(raw, p)
    else:
        import trimesh  # only for formats other than OFF (importing it takes a second)

        try:
            loaded = trimesh.load(io.BytesIO(raw), file_type=file_type, process=False, force="mesh")
        except Exception as exc:  # trimesh raises many kinds
            raise ValueError(f"cannot parse mesh file {str(p)!r} as {file_type}: {exc}") from None
        v, f = np.asarray(getattr(loaded, "vertices", [])), np.asarray(getattr(loaded, "faces", []))
    v, f = _checked(v, p, "vertices"), _checked(f, p, "faces")
    try:
        return Mesh(v, f, name=Path(stem).stem)
    except (ValueError, TypeError) as exc:  # e.g. a face index past the last vertex
        raise type(exc)(f"mesh file {str(p)!r}: {exc}") from None


def _checked(arr, path, what):
    """Name the file when it holds no vertices or faces (Mesh validates the rest)."""
    a = np.asarray(arr)
    if a.size == 0:
        raise ValueError(f"mesh file {str(path)!r} has no {what}")
    return a


def _fast_block(lines: list[str], width: int, dtype) -> np.ndarray | None:
    """Parse lines of exactly ``width`` numbers at once; None if they are not so."""
    if not lines:
        return np.empty((0, width), dtype=dtype)
    tokens = " ".join(lines).split()
    if len(tokens) != width * len(lines):
        return None
    try:
        return np.array(tokens, dtype=dtype).reshape(len(lines), width)
    except ValueError:
        return None


def _parse_off(raw: bytes, path: Path) -> tuple[np.ndarray, np.ndarray]:
    """A strict OFF reader: keeps order, checks counts, triangulates nothing."""
    try:
        text = raw.decode("ascii", errors="strict")
    except UnicodeDecodeError:
        raise ValueError(f"mesh file {str(path)!r} is not an ASCII OFF file") from None
    lines = []
    for line in text.splitlines():
        line = line.split("#", 1)[0].strip()
        if line:
            lines.append(line)
    if not lines:
        raise ValueError(f"mesh file {str(path)!r} is empty")
    header = lines[0]
    rest = lines[1:]
    if header.upper().startswith("OFF"):
        tail = header[3:].split()
        if tail:
            rest = [" ".join(tail)] + rest
    else:
        raise ValueError(f"mesh file {str(path)!r} does not start with 'OFF' (got {header[:20]!r})")
    if not rest:
        raise ValueError(f"mesh file {str(path)!r} is truncated: no counts line")
    try:
        counts = [int(x) for x in rest[0].split()]
        n_v, n_f = counts[0], counts[1]
    except (ValueError, IndexError):
        raise ValueError(f"mesh file {str(path)!r}: bad counts line {rest[0]!r}") from None
    if n_v < 0 or n_f < 0:
        raise ValueError(f"mesh file {str(path)!r}: negative counts {n_v}, {n_f}")
    body = rest[1:]
    if len(body) < n_v + n_f:
        raise ValueError(
            f"mesh file {str(path)!r} is truncated: header says {n_v} vertices and {n_f} "
            f"faces, but only {len(body)} data lines follow"
        )
    vertices = _fast_block(body[:n_v], 3, np.float64)
    if vertices is None:  # lines with extra columns (colours...) or bad tokens
        try:
            vertices = np.array(
                [[float(x) for x in body[i].split()[:3]] for i in range(n_v)], dtype=np.float64
            )
        except ValueError as exc:
            raise ValueError(f"mesh file {str(path)!r}: bad vertex line: {exc}") from None
    if n_v and vertices.shape != (n_v, 3):
        raise ValueError(f"mesh file {str(path)!r}: every vertex line needs 3 coordinates")
    block = _fast_block(body[n_v : n_v + n_f], 4, np.int64)
    if block is not None and np.all(block[:, 0] == 3):
        return vertices, np.ascontiguousarray(block[:, 1:])
    faces = np.empty((n_f, 3), dtype=np.int64)
    for j in range(n_f):
        parts = body[n_v + j].split()
        try:
            k = int(parts[0])
            idx = [int(x) for x in parts[1 : 1 + k]]
        except (ValueError, IndexError):
            raise ValueError(f"mesh file {str(path)!r}: bad face line {body[n_v + j]!r}") from None
        if len(idx) != k:
            raise ValueError(
                f"mesh file {str(path)!r}: bad face line {body[n_v + j]!r} "
                f"(says {k} vertices, lists {len(idx)})"
            )
        if k != 3:
            raise ValueError(
                f"mesh file {str(path)!r}: face {j} has {k} vertices; only triangle meshes are "
                "supported (triangulate it first, e.g. trimesh with process=True)"
            )
        faces[j] = idx
    return vertices, faces
