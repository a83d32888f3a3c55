"""Triangle meshes: a validated container and a loader that keeps file order."""

from __future__ import annotations

import gzip
import io
import os
import re
import warnings
import zlib
from pathlib import Path
from typing import Any

import numpy as np

from ._validation import as_faces, as_vertices, gz_hint

__all__ = ["Mesh", "load_mesh", "as_mesh", "MeshFileWarning"]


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


class MeshFileWarning(UserWarning):
    """A mesh file was read with a caveat: coincident corners merged into shared
    vertices (STL), or a format whose reader does not promise the file's vertex order."""


def load_mesh(path: str | os.PathLike, file_type: str | None = None) -> Mesh:
    """Read a triangle mesh from OFF, OBJ, PLY or STL (each possibly gzipped, ``.gz``),
    or another format trimesh reads.

    The file's vertex and face order is kept, because label files refer to it: every
    vertex the file lists, used by a face or not, in its place, and one face per face
    of the file. Files are read strictly: a line with a wrong number of numbers, more
    or fewer data than the header announces, a polygon that is not a triangle, a face
    index out of range or a non-finite coordinate raise a ``ValueError`` naming the
    file (and, for OFF and OBJ, the line). What each format reader does:

    * OFF and OBJ: read by this module, line by line. An OFF vertex line may carry
      colour or normal numbers after its coordinates (COFF, NOFF, STOFF too); an OBJ
      face's texture and normal indices (``f 1/4/2 ...``) are ignored, so a UV seam
      does not split a vertex; ``vt``, ``vn``, groups and materials are skipped.
    * PLY: trimesh, checked against the header's vertex and face counts (and the
      length of every face's index list).
    * STL, which stores each triangle's corners and no shared vertices: the corners
      at exactly equal coordinates are merged into one vertex, numbered in order of
      first appearance (a :class:`MeshFileWarning` says how many).
    * Any other format trimesh reads (``"glb"``, ``"3mf"``, ...): trimesh with
      ``process=False``, with a :class:`MeshFileWarning`, as those readers do not
      promise the file's vertex order.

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

    Examples
    --------
    >>> import tempfile
    >>> from pathlib import Path
    >>> from geodesic_tda import load_mesh
    >>> p = Path(tempfile.mkdtemp()) / "t.obj"
    >>> _ = p.write_text("v 0 0 0\\nv 1 0 0\\nv 5 5 5\\nv 0 1 0\\nf 1 2 4\\n")
    >>> m = load_mesh(p)  # the unused vertex 3 keeps its place
    >>> m.n_vertices, m.faces.tolist()
    (4, [[0, 1, 3]])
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
    file_type = str(file_type).lower()
    try:
        raw = p.read_bytes()
        if compressed:
            raw = gzip.decompress(raw)
    except (OSError, EOFError, gzip.BadGzipFile, zlib.error) as exc:
        raise ValueError(f"cannot read mesh file {str(p)!r}: {exc}") from None
    where = f"mesh file {str(p)!r}"
    if file_type == "off":
        v, f = _parse_off(raw, where)
    elif file_type == "obj":
        v, f = _parse_obj(raw, where)
    else:
        v, f = _trimesh_load(raw, file_type, where)
    v, f = _checked(v, where, "vertices"), _checked(f, where, "faces")
    try:
        return Mesh(v, f, name=Path(stem).stem)
    except (ValueError, TypeError) as exc:  # e.g. a face index past the last vertex
        raise type(exc)(f"{where}: {exc}") from None


def _checked(arr, where, what):
    """Name the file when it holds no vertices or faces (Mesh validates the rest)."""
    a = np.asarray(arr)
    if a.size == 0:
        raise ValueError(f"{where} has no {what}")
    return a


_TRIANGULATE = "only triangle meshes are supported (triangulate it first, keeping the vertex order)"


# -- OFF and OBJ: read here, line by line -------------------------------------------------------
# Tokens as the slow (per-line) paths accept them; np.loadtxt, the fast path, is as strict
# (float() alone would take '1_0' as 10, and digits of other scripts).
_INT = re.compile(r"[+-]?[0-9]+\Z")
_FLOAT = re.compile(r"[+-]?([0-9]+\.?[0-9]*|\.[0-9]+)([eE][+-]?[0-9]+)?\Z|[+-]?(inf|infinity|nan)\Z", re.I)


class _Text:
    """A text mesh file's data lines (comments and blank lines dropped), which can say
    the file's line number of each."""

    def __init__(self, raw: bytes, where: str, fmt: str):
        try:
            self.text = raw.decode("utf-8")
        except UnicodeDecodeError:
            raise ValueError(f"{where} is not a text {fmt} file (binary {fmt} is not supported)") from None
        self.where = where
        split = self.text.splitlines()
        if "#" in self.text:
            split = [line.split("#", 1)[0] for line in split]
        self.lines = [line for line in (raw_line.strip() for raw_line in split) if line]
        self._numbers: list[int] | None = None

    def number(self, k: int) -> int:
        """The file's (1-based) line number of data line ``k``."""
        if self._numbers is None:
            self._numbers = [i for i, line in enumerate(self.text.splitlines(), 1)
                             if line.split("#", 1)[0].strip()]
        return self._numbers[k]

    def error(self, k: int, message: str) -> ValueError:
        return ValueError(f"{self.where}, line {self.number(k)}: {message}")


def _token_error(text: _Text, k: int, tokens: list[str], pattern, what: str) -> ValueError | None:
    for t in tokens:
        if not pattern.match(t):
            return text.error(k, f"bad {what} {t!r} in {text.lines[k][:60]!r}")
    return None


def _parse_rows(text: _Text, first: int, rows: list[str], width: int, extra: bool, dtype, what: str,
                check=None) -> np.ndarray:
    """Rows of ``width`` numbers (then, if ``extra``, any further numbers, ignored) from
    data lines ``first, first + 1, ...``: at once with np.loadtxt when every row has the same
    columns, else line by line, naming the first bad line (``check(k, tokens)`` first)."""
    if not rows:
        return np.empty((0, width), dtype=dtype)
    try:
        block = np.loadtxt(rows, dtype=dtype, ndmin=2, comments=None)
        if block.shape[0] == len(rows) and (block.shape[1] == width or (extra and block.shape[1] > width)):
            return np.ascontiguousarray(block[:, :width])
    except ValueError:
        pass
    pattern = _INT if dtype == np.int64 else _FLOAT
    out = np.empty((len(rows), width), dtype=dtype)
    for i, row in enumerate(rows):
        tokens = row.split()
        if check is not None:
            check(first + i, tokens)
        if len(tokens) < width or (len(tokens) > width and not extra):
            raise text.error(first + i, f"{what} needs {width} numbers, got {row[:60]!r}")
        bad = _token_error(text, first + i, tokens[:width], pattern, what) or _token_error(
            text, first + i, tokens[width:], _FLOAT, what)
        if bad is not None:
            raise bad
        try:
            out[i] = [dtype(t) if dtype == np.float64 else int(t) for t in tokens[:width]]
        except OverflowError:
            raise text.error(first + i, f"{what} {row[:60]!r} holds a number too large") from None
    return out


def _finite(text: _Text, first: int, vertices: np.ndarray) -> np.ndarray:
    bad = ~np.isfinite(vertices).all(axis=1)
    if bad.any():
        i = int(np.argmax(bad))
        raise text.error(first + i, f"vertex {i} is {vertices[i].tolist()}: coordinates must be finite")
    return vertices


_OFF_KEYWORDS = ("OFF", "COFF", "NOFF", "CNOFF", "NCOFF", "STOFF", "STCOFF", "STNOFF", "STCNOFF")


def _parse_off(raw: bytes, where: str) -> tuple[np.ndarray, np.ndarray]:
    """OFF, strictly: a header, the counts, exactly that many vertex and face lines."""
    text = _Text(raw, where, "OFF")
    lines = text.lines
    if not lines:
        raise ValueError(f"{where} is empty")
    tokens = lines[0].split()
    keyword = tokens[0].upper()
    if keyword not in _OFF_KEYWORDS:
        if keyword.endswith("OFF"):
            raise text.error(0, f"the OFF variant {tokens[0]!r} is not supported (3 coordinates per vertex only)")
        raise ValueError(f"{where} does not start with 'OFF' (got {lines[0][:20]!r})")
    if len(tokens) > 1 and tokens[1].upper() == "BINARY":
        raise ValueError(f"{where} is a binary OFF file: only text OFF is supported")
    # the counts: on the header line after the keyword, or the next line
    at = 0 if len(tokens) > 1 else 1
    if at >= len(lines):
        raise ValueError(f"{where} is truncated: no counts line")
    counts = tokens[1:] if at == 0 else lines[1].split()
    if len(counts) not in (2, 3) or not all(_INT.match(c) for c in counts):
        raise text.error(at, f"bad counts line {' '.join(counts)!r} (expected the numbers of vertices, "
                             "faces and optionally edges)")
    n_v, n_f = int(counts[0]), int(counts[1])
    if n_v < 0 or n_f < 0:
        raise text.error(at, f"negative counts {n_v}, {n_f}")
    first = at + 1  # the first vertex line
    n_body = len(lines) - first
    if n_body < n_v + n_f:
        got = f"{n_body} vertices" if n_body < n_v else f"{n_v} vertices and {n_body - n_v} faces"
        raise ValueError(f"{where} is truncated: the header (line {text.number(at)}) says {n_v} vertices and "
                         f"{n_f} faces, but the file ends after {got}")
    if n_body > n_v + n_f:
        k = first + n_v + n_f
        raise text.error(k, f"more lines than the header (line {text.number(at)}) says ({n_v} vertices, "
                            f"{n_f} faces): {lines[k][:40]!r}")
    vertices = _parse_rows(text, first, lines[first : first + n_v], 3, True, np.float64, "vertex line")
    vertices = _finite(text, first, vertices)
    first += n_v
    face_lines = lines[first:]

    def polygon(k, tokens):  # a face line's own errors first: its size, then its length
        if _INT.match(tokens[0]) and int(tokens[0]) != 3:
            raise text.error(k, f"face {k - first} has {tokens[0]} vertices; {_TRIANGULATE}")
        if _INT.match(tokens[0]) and len(tokens) < 4:
            raise text.error(k, f"bad face line {' '.join(tokens)!r} (says 3 vertices, lists {len(tokens) - 1})")

    faces = _parse_rows(text, first, face_lines, 4, True, np.int64, "face line", polygon)
    sizes = faces[:, 0]
    if (sizes != 3).any():
        j = int(np.argmax(sizes != 3))
        raise text.error(first + j, f"face {j} has {sizes[j]} vertices; {_TRIANGULATE}")
    return vertices, np.ascontiguousarray(faces[:, 1:])


def _parse_obj(raw: bytes, where: str) -> tuple[np.ndarray, np.ndarray]:
    """OBJ's ``v`` and ``f`` statements in file order (texture and normal indices ignored)."""
    text = _Text(raw.replace(b"\\\r\n", b" ").replace(b"\\\n", b" "), where, "OBJ")
    v_rows, v_at, f_rows, f_at = [], [], [], []
    for k, line in enumerate(text.lines):
        key = line.split(None, 1)[0]
        if key == "v":
            v_rows.append(line[2:])
            v_at.append(k)
        elif key == "f":
            f_rows.append(line[2:])
            f_at.append(k)
        # vt, vn, vp, g, o, s, usemtl, mtllib, l, p, ...: nothing to do with the mesh
    vertices = np.empty((len(v_rows), 3))
    try:
        if not all(row.strip() for row in v_rows):  # "v" alone (np.loadtxt would skip it)
            raise ValueError
        block = np.loadtxt(v_rows, dtype=np.float64, ndmin=2, comments=None) if v_rows else vertices
        if block.shape != (len(v_rows), 3) and block.shape != (len(v_rows), 6):  # x y z, or x y z r g b
            raise ValueError
        vertices = np.ascontiguousarray(block[:, :3])
    except ValueError:
        for i, (row, k) in enumerate(zip(v_rows, v_at)):
            tokens = row.split()
            if len(tokens) < 3:
                raise text.error(k, f"a vertex needs 3 coordinates, got {text.lines[k][:60]!r}") from None
            bad = _token_error(text, k, tokens, _FLOAT, "vertex")
            if bad is not None:
                raise bad from None
            if len(tokens) == 4 and float(tokens[3]) != 1.0:
                raise text.error(k, f"a homogeneous vertex (w = {tokens[3]}) is not supported") from None
            vertices[i] = [float(t) for t in tokens[:3]]
    for i, k in enumerate(v_at):  # names the line of a non-finite vertex
        if not np.isfinite(vertices[i]).all():
            raise text.error(k, f"vertex {i} is {vertices[i].tolist()}: coordinates must be finite")
    faces = np.empty((len(f_rows), 3), dtype=np.int64)
    n_before = np.searchsorted(v_at, f_at)  # vertices defined before each face (relative indices)
    for j, (row, k) in enumerate(zip(f_rows, f_at)):
        corners = row.split()
        if len(corners) != 3:
            raise text.error(k, f"a face with {len(corners)} vertices; {_TRIANGULATE}")
        for c, corner in enumerate(corners):
            parts = corner.split("/")
            if len(parts) > 3 or not _INT.match(parts[0]) or not all(_INT.match(x) for x in parts[1:] if x):
                raise text.error(k, f"bad face corner {corner!r} (expected v, v/vt, v/vt/vn or v//vn)")
            index = int(parts[0])
            if index == 0:
                raise text.error(k, "vertex index 0 (OBJ counts from 1)")
            if index < 0:  # relative: -1 is the last vertex so far
                index += int(n_before[j]) + 1
                if index < 1:
                    raise text.error(k, f"relative index {corner!r} points before the first vertex")
            if index > len(v_rows):
                raise text.error(k, f"a face refers to vertex {index} but the file has {len(v_rows)} vertices")
            faces[j, c] = index - 1
    return vertices, faces


# -- other formats: trimesh, checked -----------------------------------------------------------
def _trimesh_load(raw: bytes, file_type: str, where: str) -> tuple[np.ndarray, np.ndarray]:
    import trimesh  # only for formats other than OFF and OBJ (importing it takes a second)

    header = _ply_header(raw, where) if file_type == "ply" else None
    try:
        loaded = trimesh.load(io.BytesIO(raw), file_type=file_type, process=False, force="mesh")
    except Exception as exc:  # trimesh raises many kinds
        raise ValueError(f"cannot parse {where} as {file_type}: {exc}") from None
    v = np.asarray(getattr(loaded, "vertices", np.empty((0, 3))))
    f = np.asarray(getattr(loaded, "faces", np.empty((0, 3))))
    if file_type == "ply":
        _check_ply(loaded, header, v, f, where)
    elif file_type == "stl":
        v, f = _merge_corners(v, f, where)
    else:
        warnings.warn(f"{where}: trimesh's {file_type} reader does not promise the file's vertex order; "
                      "label files may not match (OFF, OBJ and PLY keep it)", MeshFileWarning, stacklevel=3)
    return v, f


def _ply_header(raw: bytes, where: str) -> dict[str, int]:
    """The element counts a PLY header announces (its header is text even in binary files),
    checked against the file's size: every property of every element takes a byte at least,
    so a corrupt count cannot make the reader allocate what it says."""
    end = raw.find(b"end_header")
    if not raw.startswith(b"ply") or end < 0:
        raise ValueError(f"cannot parse {where} as ply: no 'ply' ... 'end_header' header")
    counts: dict[str, int] = {}
    properties: dict[str, int] = {}
    element = None
    for line in raw[:end].decode("ascii", errors="replace").splitlines():
        tokens = line.split()
        if len(tokens) == 3 and tokens[0] == "element":
            if not _INT.match(tokens[2]) or int(tokens[2]) < 0:
                raise ValueError(f"cannot parse {where} as ply: bad element line {line!r}")
            element = tokens[1]
            counts[element] = int(tokens[2])
            properties[element] = 0
        elif tokens[:1] == ["property"] and element is not None:
            properties[element] += 1
    need = sum(counts[e] * max(properties[e], 1) for e in counts)
    if need > len(raw) - end:
        raise ValueError(f"cannot parse {where} as ply: the header announces {counts} elements, more than "
                         f"its {len(raw) - end} bytes of data can hold")
    return counts


def _check_ply(loaded, header: dict[str, int], v: np.ndarray, f: np.ndarray, where: str) -> None:
    """trimesh triangulates polygons and drops faces of fewer than 3 vertices without a
    word: refuse both, and any difference from the header's counts."""
    sizes = _ply_face_sizes(loaded)
    if sizes is not None and (sizes != 3).any():
        j = int(np.argmax(sizes != 3))
        raise ValueError(f"{where}: face {j} has {sizes[j]} vertices; {_TRIANGULATE}")
    for what, got in (("vertex", len(v)), ("face", len(f))):
        if header.get(what, 0) != got:
            raise ValueError(f"{where}: the header announces {header.get(what, 0)} {what} elements "
                             f"but {got} were read; the file's order cannot be kept")


def _ply_face_sizes(loaded) -> np.ndarray | None:
    """The length of each face's index list as trimesh read it (its raw PLY data, kept in
    ``metadata["_ply_raw"]``), or None if that is not at hand."""
    raw = (getattr(loaded, "metadata", None) or {}).get("_ply_raw") or {}
    data = raw.get("face", {}).get("data") if isinstance(raw.get("face"), dict) else None
    for key in ("vertex_indices", "vertex_index"):
        try:
            lists = data[key]
        except (KeyError, ValueError, TypeError, IndexError):
            continue
        if isinstance(lists, np.ndarray) and lists.dtype.names:  # binary: (count, indices) records
            return np.asarray(lists[lists.dtype.names[0]]).astype(np.int64)
        if isinstance(lists, np.ndarray) and lists.dtype == object:  # lists of several lengths
            return np.array([len(x) for x in lists], dtype=np.int64)
        if isinstance(lists, np.ndarray) and lists.ndim == 2:
            return np.full(lists.shape[0], lists.shape[1], dtype=np.int64)
    return None


def _merge_corners(v: np.ndarray, f: np.ndarray, where: str) -> tuple[np.ndarray, np.ndarray]:
    """STL lists each triangle's corners: merge corners at exactly equal coordinates into
    one vertex, numbered in order of first appearance."""
    if v.size == 0 or f.size == 0:
        return v, f
    v = np.asarray(v, dtype=np.float64) + 0.0  # -0.0 and 0.0 are one point
    _, first, inverse = np.unique(v, axis=0, return_index=True, return_inverse=True)
    order = np.argsort(first, kind="stable")  # unique rows in order of first appearance
    rank = np.empty_like(order)
    rank[order] = np.arange(order.size)
    merged = v[first[order]]
    faces = rank[inverse.ravel()][np.asarray(f, dtype=np.int64)]
    warnings.warn(f"{where}: STL stores no shared vertices; its {len(v)} corners were merged into "
                  f"{len(merged)} vertices at equal coordinates (numbered in order of first appearance)",
                  MeshFileWarning, stacklevel=4)
    return merged, faces
