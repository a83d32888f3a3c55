"""The ragged container for many persistence diagrams.

A diagram is a float64 ``(m, 2)`` array of (birth, death) pairs; the empty
diagram is ``(0, 2)``; a class that never dies has death ``np.inf``. A
:class:`DiagramSet` holds many diagrams as one flat ``(N, 2)`` array of pairs
plus ``(k + 1,)`` int64 offsets, so diagram ``i`` is
``pairs[offsets[i]:offsets[i + 1]]`` (a view, no copy).
"""

from __future__ import annotations

import os
import zipfile
import zlib
from collections.abc import Iterable, Iterator, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from ._io import atomic_write
from ._validation import describe

__all__ = ["DiagramSet", "atomic_write"]

_FORMAT = "geodesic_tda.DiagramSet"
_FORMAT_VERSION = 1


def _read_only(a: np.ndarray) -> np.ndarray:
    """A read-only view of ``a`` (the caller's array itself stays writable)."""
    view = a.view()
    view.flags.writeable = False
    return view


def _check_pairs(pairs: np.ndarray, offsets: np.ndarray, first: int = 0) -> None:
    """Refuse NaN, infinite births and deaths at -inf, naming the diagram (numbered from
    ``first``), the pair and the point."""
    # births finite, deaths finite or +inf: `> -inf` is False for NaN and -inf alike
    bad = ~np.isfinite(pairs[:, 0]) | ~(pairs[:, 1] > -np.inf)
    if bad.any():
        p = int(np.argmax(bad))
        d = int(np.searchsorted(offsets, p, side="right")) - 1
        raise ValueError(
            f"diagram {first + d} has the point {pairs[p].tolist()} (pair {p - int(offsets[d])}); "
            "births must be finite and deaths finite or +inf (no nan)"
        )


class DiagramSet(Sequence):
    """Many persistence diagrams in one flat container.

    Parameters
    ----------
    pairs : array_like, shape (N, 2)
        All (birth, death) pairs, diagram after diagram.
    offsets : array_like of int, shape (k + 1,)
        ``offsets[0] == 0``, non-decreasing, ``offsets[-1] == N``.
    basepoints : array_like of int, shape (k,), optional
        The vertex each diagram belongs to (default ``0..k-1``).
    metadata : dict, optional
        Options the diagrams were computed with (kept by :meth:`save`).

    Pairs must have no NaN, finite births and deaths that are finite or ``+inf``;
    basepoints are vertex indices ``>= 0``. The set is immutable: :attr:`pairs`,
    :attr:`offsets`, :attr:`basepoints` and each diagram ``ds[i]`` are read-only
    views (no copies; ``ds[i].copy()`` gives a writable array).

    Examples
    --------
    >>> import numpy as np
    >>> from geodesic_tda import DiagramSet
    >>> ds = DiagramSet.from_list([np.array([[-2.0, np.inf], [-1.5, -1.0]]), np.empty((0, 2))])
    >>> len(ds), ds.n_pairs
    (2, 2)
    >>> ds[0]
    array([[-2. ,  inf],
           [-1.5, -1. ]])
    >>> ds[1].shape
    (0, 2)
    """

    __slots__ = ("_pairs", "_offsets", "_basepoints", "metadata")

    def __init__(self, pairs: Any, offsets: Any, basepoints: Any = None, metadata: dict | None = None):
        pairs = np.asarray(pairs, dtype=np.float64)
        if pairs.size == 0:
            pairs = pairs.reshape(0, 2)
        if pairs.ndim != 2 or pairs.shape[1] != 2:
            raise ValueError(f"pairs must have shape (N, 2), got shape {pairs.shape}")
        offsets = np.asarray(offsets)
        if offsets.ndim != 1 or offsets.size < 1 or not np.issubdtype(offsets.dtype, np.integer):
            raise ValueError(
                f"offsets must be a 1-D integer array of length k + 1 >= 1, got "
                f"shape {offsets.shape} and dtype {offsets.dtype}"
            )
        if np.issubdtype(offsets.dtype, np.unsignedinteger) and offsets.max() > np.iinfo(np.int64).max:
            raise ValueError(f"offsets must end at len(pairs) = {pairs.shape[0]}, got {offsets.max()}")
        offsets = offsets.astype(np.int64, copy=False)
        if offsets[0] != 0 or offsets[-1] != pairs.shape[0] or np.any(np.diff(offsets) < 0):
            raise ValueError(
                "offsets must start at 0, be non-decreasing and end at len(pairs) "
                f"= {pairs.shape[0]}, got offsets[0]={offsets[0]}, offsets[-1]={offsets[-1]}"
            )
        k = offsets.size - 1
        if basepoints is None:
            basepoints = np.arange(k, dtype=np.int64)
        basepoints = np.asarray(basepoints)
        if basepoints.ndim != 1 or basepoints.size != k or (
            k and not np.issubdtype(basepoints.dtype, np.integer)
        ):
            raise ValueError(
                f"basepoints must be a 1-D integer array of length {k} (one per diagram), "
                f"got shape {basepoints.shape} and dtype {basepoints.dtype}"
            )
        basepoints = basepoints.astype(np.int64, copy=False)
        if k and basepoints.min() < 0:
            i = int(np.argmax(basepoints < 0))
            raise ValueError(f"basepoints must be vertex indices >= 0, but basepoint {i} is {basepoints[i]}")
        _check_pairs(pairs, offsets)
        self._pairs = _read_only(pairs)
        self._offsets = _read_only(offsets)
        self._basepoints = _read_only(basepoints)
        self.metadata = dict(metadata or {})

    # -- construction -------------------------------------------------------------
    @classmethod
    def from_list(
        cls, diagrams: Iterable[Any], basepoints: Any = None, metadata: dict | None = None
    ) -> DiagramSet:
        """Build a set from a list of ``(m_i, 2)`` arrays (empty ones allowed)."""
        arrays = []
        for i, d in enumerate(diagrams):
            try:
                a = np.asarray(d, dtype=np.float64)
            except (TypeError, ValueError) as exc:
                raise TypeError(f"diagram {i} is not an array of numbers: {exc}") from None
            if a.size == 0:
                a = a.reshape(0, 2)
            if a.ndim != 2 or a.shape[1] != 2:
                raise ValueError(f"diagram {i} must have shape (m, 2), got shape {a.shape}")
            _check_pairs(a, np.array([0, a.shape[0]]), first=i)
            arrays.append(a)
        offsets = np.zeros(len(arrays) + 1, dtype=np.int64)
        if arrays:
            np.cumsum([a.shape[0] for a in arrays], out=offsets[1:])
            pairs = np.concatenate(arrays, axis=0)
        else:
            pairs = np.empty((0, 2))
        return cls(pairs, offsets, basepoints, metadata)

    @classmethod
    def concatenate(cls, sets: Sequence[DiagramSet]) -> DiagramSet:
        """Join several sets, in order, into one (metadata of the first is kept)."""
        sets = list(sets)
        if not sets:
            return cls(np.empty((0, 2)), np.zeros(1, dtype=np.int64))
        pairs = np.concatenate([s.pairs for s in sets], axis=0)
        sizes = np.concatenate([np.diff(s.offsets) for s in sets])
        offsets = np.zeros(sizes.size + 1, dtype=np.int64)
        np.cumsum(sizes, out=offsets[1:])
        basepoints = np.concatenate([s.basepoints for s in sets])
        return cls(pairs, offsets, basepoints, sets[0].metadata)

    # -- access ----------------------------------------------------------------------
    @property
    def pairs(self) -> np.ndarray:
        """Flat ``(N, 2)`` float64 array of every (birth, death) pair."""
        return self._pairs

    @property
    def offsets(self) -> np.ndarray:
        """``(k + 1,)`` int64 offsets into :attr:`pairs`."""
        return self._offsets

    @property
    def basepoints(self) -> np.ndarray:
        """``(k,)`` int64 basepoint of each diagram."""
        return self._basepoints

    @property
    def sizes(self) -> np.ndarray:
        """Number of pairs of each diagram, ``(k,)`` int64."""
        return np.diff(self._offsets)

    @property
    def n_pairs(self) -> int:
        return int(self._pairs.shape[0])

    @property
    def diagram_index(self) -> np.ndarray:
        """For each pair, the index of the diagram it belongs to (``(N,)`` int64)."""
        return np.repeat(np.arange(len(self), dtype=np.int64), self.sizes)

    def __len__(self) -> int:
        return int(self._offsets.size - 1)

    def __getitem__(self, index):
        if isinstance(index, slice):
            return self.subset(np.arange(len(self))[index])
        if isinstance(index, (list, np.ndarray)):
            return self.subset(index)
        i = int(index)
        n = len(self)
        if i < -n or i >= n:
            raise IndexError(f"diagram index {index} out of range for a set of {n} diagrams")
        i %= n
        return self._pairs[self._offsets[i] : self._offsets[i + 1]]  # a read-only view

    def __iter__(self) -> Iterator[np.ndarray]:
        for i in range(len(self)):
            yield self._pairs[self._offsets[i] : self._offsets[i + 1]]

    def __repr__(self) -> str:
        return f"DiagramSet({len(self)} diagrams, {self.n_pairs} pairs)"

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, DiagramSet):
            return NotImplemented
        return (
            np.array_equal(self._offsets, other._offsets)
            and np.array_equal(self._basepoints, other._basepoints)
            and np.array_equal(self._pairs, other._pairs)
        )

    __hash__ = None  # mutable arrays inside

    def subset(self, indices: Any) -> DiagramSet:
        """A new set with the diagrams at ``indices`` (positions, not basepoints)."""
        idx = np.asarray(indices)
        if idx.dtype == np.bool_:
            idx = np.flatnonzero(idx)
        idx = idx.astype(np.int64, copy=False).ravel()
        n = len(self)
        if idx.size and (idx.min() < -n or idx.max() >= n):
            raise IndexError(f"diagram indices out of range for a set of {n} diagrams")
        idx = idx % max(n, 1)
        sizes = self.sizes[idx]
        offsets = np.zeros(idx.size + 1, dtype=np.int64)
        np.cumsum(sizes, out=offsets[1:])
        if idx.size:
            starts = self._offsets[idx]
            gather = np.repeat(starts - offsets[:-1], sizes) + np.arange(offsets[-1])
            pairs = self._pairs[gather]
        else:
            pairs = np.empty((0, 2))
        return DiagramSet(pairs, offsets, self._basepoints[idx], self.metadata)

    # -- conversions -----------------------------------------------------------------
    def to_list(self) -> list[np.ndarray]:
        """List of ``(m_i, 2)`` arrays (views), as ``gudhi.representations`` takes them."""
        return list(iter(self))

    def finite(self) -> DiagramSet:
        """The same diagrams without their points at infinite death."""
        return self._filtered(np.isfinite(self._pairs[:, 1]))

    def essential(self) -> DiagramSet:
        """Only the points with infinite death."""
        return self._filtered(~np.isfinite(self._pairs[:, 1]))

    def _filtered(self, keep: np.ndarray) -> DiagramSet:
        # kept[i] = number of kept pairs among the first i; empty diagrams anywhere are fine
        # (np.add.reduceat fails on trailing empty diagrams and misreads empty ones)
        kept = np.zeros(self.n_pairs + 1, dtype=np.int64)
        np.cumsum(keep, out=kept[1:])
        offsets = kept[self._offsets]
        return DiagramSet(self._pairs[keep], offsets, self._basepoints, self.metadata)

    def to_padded(self, fill: float = np.nan) -> np.ndarray:
        """A ``(k, max_m, 2)`` array padded with ``fill`` (giotto-tda's layout without
        its homology-dimension column)."""
        k = len(self)
        m = int(self.sizes.max()) if k else 0
        out = np.full((k, m, 2), fill, dtype=np.float64)
        if self.n_pairs:
            pos = np.arange(self.n_pairs) - np.repeat(self._offsets[:-1], self.sizes)
            out[self.diagram_index, pos] = self._pairs
        return out

    # -- files -----------------------------------------------------------------------
    def save(self, path: str | os.PathLike) -> Path:
        """Save to a ``.npz`` file, atomically (temporary file, then rename).

        Examples
        --------
        >>> import tempfile, os, numpy as np
        >>> from geodesic_tda import DiagramSet
        >>> ds = DiagramSet.from_list([np.array([[-1.0, np.inf]])], basepoints=[7])
        >>> p = os.path.join(tempfile.mkdtemp(), "d.npz")
        >>> DiagramSet.load(ds.save(p)) == ds
        True
        """
        import json

        meta = json.dumps(self.metadata, default=str)

        def write(fh):
            np.savez(
                fh,
                format=np.array(_FORMAT),
                format_version=np.array(_FORMAT_VERSION),
                pairs=self._pairs,
                offsets=self._offsets,
                basepoints=self._basepoints,
                metadata=np.array(meta),
            )

        return atomic_write(path, write)

    @classmethod
    def load(cls, path: str | os.PathLike) -> DiagramSet:
        """Load a set written by :meth:`save`.

        A file that is not one (another archive, a text file, a truncated or corrupt
        one) raises ``ValueError`` naming it; so do arrays of the wrong kind, pairs
        with NaN or an infinite birth, negative basepoints and inconsistent offsets.
        """
        import json

        path = Path(path)
        if not path.exists():
            raise FileNotFoundError(f"no such diagram file: {str(path)!r}")
        if path.is_dir():
            raise IsADirectoryError(f"{str(path)!r} is a directory, not a DiagramSet file")
        not_ours = f"{str(path)!r} is not a geodesic_tda DiagramSet file"
        try:
            with open(path, "rb") as fh:
                start = fh.read(4)
                if start not in (b"PK\x03\x04", b"PK\x05\x06"):
                    raise _NotOurs(f"{not_ours} (not a .npz archive: it starts with {start!r})")
                fh.seek(0)
                arrays = _read_npz(fh, ("format", "format_version", "pairs", "offsets", "basepoints"),
                                   ("metadata",), not_ours)
        except _NotOurs as exc:
            raise ValueError(str(exc)) from None
        except (OSError, EOFError, zipfile.BadZipFile, zlib.error, ValueError, KeyError,
                NotImplementedError, RuntimeError) as exc:  # zipfile: unknown compression, encryption
            raise ValueError(f"{str(path)!r} is not a readable DiagramSet file: {exc}") from None
        if arrays["format"].dtype.kind != "U" or str(arrays["format"]) != _FORMAT:
            raise ValueError(not_ours)
        version = arrays["format_version"]
        if version.shape != () or version.dtype.kind not in "iu":
            raise ValueError(f"{str(path)!r} is corrupt: format_version is {describe(version)}")
        if int(version) > _FORMAT_VERSION:
            raise ValueError(
                f"{str(path)!r} has format version {int(version)}; this geodesic_tda "
                f"reads up to {_FORMAT_VERSION}: upgrade the package"
            )
        pairs = arrays["pairs"]
        if pairs.dtype != np.float64:
            raise ValueError(f"{str(path)!r} is corrupt: pairs are {describe(pairs)}, expected float64")
        metadata = {}
        if "metadata" in arrays:
            try:
                metadata = json.loads(str(arrays["metadata"]))
            except ValueError as exc:
                raise ValueError(f"{str(path)!r} is corrupt: its metadata is not JSON: {exc}") from None
            if not isinstance(metadata, dict):
                raise ValueError(f"{str(path)!r} is corrupt: its metadata is {describe(metadata)}, expected a dict")
        try:
            return cls(pairs, arrays["offsets"], arrays["basepoints"], metadata)
        except ValueError as exc:
            raise ValueError(f"{str(path)!r} is corrupt: {exc}") from None


class _NotOurs(Exception):
    """Raised inside :meth:`DiagramSet.load` for a file that is not a DiagramSet file."""


def _read_npz(fh, required: tuple[str, ...], optional: tuple[str, ...], not_ours: str) -> dict:
    """The named arrays of an ``.npz`` archive, each read only after its header has been
    checked against the member's size (so a corrupt header cannot ask for terabytes) and
    its dtype found free of Python objects."""
    out = {}
    with zipfile.ZipFile(fh) as zf:
        members = set(zf.namelist())
        for name in required + optional:
            member = name + ".npy"
            if member not in members:
                if name in optional:
                    continue
                if name == "format":
                    raise _NotOurs(not_ours)
                raise ValueError(f"it has no {name!r} array")
            info = zf.getinfo(member)
            with zf.open(info) as m:
                version = np.lib.format.read_magic(m)
                if version == (1, 0):
                    shape, _, dtype = np.lib.format.read_array_header_1_0(m)
                elif version in ((2, 0), (3, 0)):
                    shape, _, dtype = np.lib.format.read_array_header_2_0(m)
                else:
                    raise ValueError(f"array {name!r} has npy version {version}")
                if dtype.hasobject:
                    raise ValueError(f"array {name!r} holds Python objects")
                if int(np.prod(shape, dtype=np.float64)) * dtype.itemsize > info.file_size:
                    raise ValueError(f"array {name!r} says shape {shape} but its member has only "
                                     f"{info.file_size} bytes")
            with zf.open(info) as m:
                out[name] = np.lib.format.read_array(m, allow_pickle=False)
    return out
