"""An on-disk cache of diagram sets and features, keyed by mesh content and parameters.

An entry's key is the sha256 of the mesh content (vertex and face bytes), the
parameters that change the result and the library version, so a rerun finds
the meshes it already did and a change of mesh, parameter or version misses.
Entries are written atomically (a temporary file renamed over the entry,
:func:`~geodesic_tda._io.atomic_write`): an interrupted run never
leaves a partial entry. An entry that cannot be read, is not of this
library's format, or carries another key inside it is ignored (and later
overwritten), never trusted.

This module sits on the ground floor: it knows arrays and
:class:`~geodesic_tda.diagrams.DiagramSet`, not meshes or the engine.
"""

from __future__ import annotations

import hashlib
import json
import os
import zipfile
from pathlib import Path
from typing import Any

import numpy as np

from ._io import atomic_write
from .diagrams import DiagramSet

__all__ = ["DiagramCache", "mesh_hash", "cache_key", "library_version"]

_FEATURES_FORMAT = "geodesic_tda.features"
_KEY_FORMAT = 1


def library_version() -> str:
    """The installed geodesic-tda version (``"0+unknown"`` in a bare source tree)."""
    from importlib import metadata

    try:
        return metadata.version("geodesic-tda")
    except metadata.PackageNotFoundError:
        return "0+unknown"


def mesh_hash(vertices: Any, faces: Any) -> str:
    """sha256 (hex) of a mesh's content: float64 vertices and int64 faces, in order.

    Two meshes hash equal exactly when their vertex coordinates and faces are
    bit-identical (same order); the dtype of the input does not matter.

    Examples
    --------
    >>> from geodesic_tda.cache import mesh_hash
    >>> v = [[0, 0, 0], [1, 0, 0], [0, 1, 0]]
    >>> mesh_hash(v, [[0, 1, 2]]) == mesh_hash(v, [[0, 1, 2]])
    True
    >>> mesh_hash(v, [[0, 1, 2]]) == mesh_hash(v, [[0, 2, 1]])
    False
    """
    v = np.ascontiguousarray(vertices, dtype=np.float64)
    f = np.ascontiguousarray(faces, dtype=np.int64)
    h = hashlib.sha256(b"geodesic_tda.mesh.v1")
    for a in (v, f):
        h.update(np.asarray(a.shape, dtype=np.int64).tobytes())
        h.update(a.tobytes())
    return h.hexdigest()


def array_hash(array: Any) -> str:
    """sha256 (hex) of an int64 array's shape and bytes (used for basepoint lists)."""
    a = np.ascontiguousarray(array, dtype=np.int64)
    h = hashlib.sha256(b"geodesic_tda.array.v1")
    h.update(np.asarray(a.shape, dtype=np.int64).tobytes())
    h.update(a.tobytes())
    return h.hexdigest()


def cache_key(kind: str, mesh_sha256: str, params: dict) -> str:
    """The key of an entry: sha256 of its kind, the mesh hash, the parameters and the version.

    ``params`` must be JSON-serializable; key order does not matter.

    Examples
    --------
    >>> from geodesic_tda.cache import cache_key
    >>> a = cache_key("diagrams", "ab" * 32, {"essential": "inf", "min_persistence": 0.0})
    >>> a == cache_key("diagrams", "ab" * 32, {"min_persistence": 0.0, "essential": "inf"})
    True
    >>> a == cache_key("diagrams", "ab" * 32, {"essential": "drop", "min_persistence": 0.0})
    False
    """
    record = {
        "key_format": _KEY_FORMAT,
        "kind": kind,
        "mesh": mesh_sha256,
        "params": params,
        "version": library_version(),
    }
    text = json.dumps(record, sort_keys=True, separators=(",", ":"))
    return hashlib.sha256(text.encode()).hexdigest()


class DiagramCache:
    """A folder of cached diagram sets and feature arrays.

    Parameters
    ----------
    directory : str or path-like
        Created (with parents) if missing.

    Attributes
    ----------
    hits, misses, rejected : int
        Lookups answered from disk, lookups that found no entry, and entries
        found but not trusted (unreadable, foreign, or another key inside).

    Examples
    --------
    >>> import tempfile, numpy as np
    >>> from geodesic_tda import DiagramSet
    >>> from geodesic_tda.cache import DiagramCache
    >>> cache = DiagramCache(tempfile.mkdtemp())
    >>> ds = DiagramSet.from_list([np.array([[-1.0, np.inf]])])
    >>> cache.load_diagrams("k" * 64) is None
    True
    >>> _ = cache.save_diagrams("k" * 64, ds)
    >>> cache.load_diagrams("k" * 64) == ds
    True
    """

    def __init__(self, directory: str | os.PathLike):
        if not isinstance(directory, (str, os.PathLike)):
            raise TypeError(f"cache_dir must be a path, got {type(directory).__name__}")
        self.directory = Path(directory)
        if self.directory.exists() and not self.directory.is_dir():
            raise ValueError(f"cache_dir {str(self.directory)!r} exists and is not a directory")
        self.directory.mkdir(parents=True, exist_ok=True)
        self.hits = 0
        self.misses = 0
        self.rejected = 0

    def path(self, key: str, kind: str = "diagrams") -> Path:
        """Where the entry ``key`` of ``kind`` (``"diagrams"`` or ``"features"``) lives."""
        return self.directory / f"{key}.{kind}.npz"

    # -- diagrams --------------------------------------------------------------------------
    def load_diagrams(self, key: str) -> DiagramSet | None:
        """The cached set of ``key``, or ``None`` if absent or not trustworthy."""
        p = self.path(key, "diagrams")
        if not p.is_file():
            self.misses += 1
            return None
        try:
            ds = DiagramSet.load(p)
        except ValueError:  # corrupt, truncated or foreign
            self.rejected += 1
            return None
        meta = dict(ds.metadata)
        if meta.pop("cache_key", None) != key:  # a file copied or renamed from another entry
            self.rejected += 1
            return None
        self.hits += 1
        return DiagramSet(ds.pairs, ds.offsets, ds.basepoints, meta)

    def save_diagrams(self, key: str, ds: DiagramSet) -> Path:
        """Store ``ds`` under ``key`` (atomically); the key is also written inside the file."""
        tagged = DiagramSet(ds.pairs, ds.offsets, ds.basepoints, {**ds.metadata, "cache_key": key})
        return tagged.save(self.path(key, "diagrams"))

    # -- features --------------------------------------------------------------------------
    def load_features(self, key: str) -> np.ndarray | None:
        """The cached feature array of ``key``, or ``None`` if absent or not trustworthy."""
        p = self.path(key, "features")
        if not p.is_file():
            self.misses += 1
            return None
        try:
            with open(p, "rb") as fh:
                z = np.load(fh, allow_pickle=False)
                if not isinstance(z, np.lib.npyio.NpzFile):
                    raise ValueError("not an npz file")
                with z:
                    if str(z["format"]) != _FEATURES_FORMAT or str(z["key"]) != key:
                        raise ValueError("foreign file")
                    X = z["features"]
        except (ValueError, OSError, KeyError, EOFError, zipfile.BadZipFile):
            self.rejected += 1
            return None
        self.hits += 1
        return X

    def save_features(self, key: str, features: Any) -> Path:
        """Store a feature array under ``key`` (atomically)."""
        X = np.asarray(features)

        def write(fh):
            np.savez(fh, format=np.array(_FEATURES_FORMAT), key=np.array(key), features=X)

        return atomic_write(self.path(key, "features"), write)

    def __repr__(self) -> str:
        return f"DiagramCache({str(self.directory)!r})"
