"""Trained segmenters kept on disk: :func:`save_segmenter` and :func:`load_segmenter`.

A model file is three pieces, so that everything is checked before anything is unpickled:

1. the line ``geodesic-tda model`` (:data:`MAGIC`);
2. a header, one line of JSON: the format (:data:`FORMAT`, :data:`FORMAT_VERSION`), the
   versions of geodesic-tda, numpy, scikit-learn, joblib and Python that saved it, the
   class, the classes and the number of feature columns;
3. the fitted :class:`~geodesic_tda.segmentation.VertexSegmenter`, pickled by joblib
   (zlib level 3), followed by one line ``end <sha256> <bytes>`` of it.

Loading reads the header and the last line, checks the format, the versions, the length
and the SHA-256 of the pickle, and only then unpickles it. Unpickling runs code named by
the file, so load only model files you trust: the checks find a file that is not a model,
damaged or from another version, not one built to do harm.
"""

from __future__ import annotations

import hashlib
import io
import json
import os
import platform
import re
import warnings
from pathlib import Path
from typing import Any

import joblib
import numpy as np
import sklearn
from sklearn.exceptions import NotFittedError
from sklearn.utils.validation import check_is_fitted

from .. import __version__
from .._io import atomic_write
from .._validation import describe

__all__ = [
    "MAGIC",
    "FORMAT",
    "FORMAT_VERSION",
    "SEGMENTER_CLASS",
    "ModelFormatError",
    "ModelVersionError",
    "ModelVersionWarning",
    "save_segmenter",
    "load_segmenter",
    "read_model_header",
]

#: the first line of every model file
MAGIC = b"geodesic-tda model\n"
#: the format's name and version, in the header
FORMAT = "geodesic-tda segmenter"
FORMAT_VERSION = 9
#: the class a model holds (by name: this module sits below the estimator it stores)
SEGMENTER_CLASS = "geodesic_tda.segmentation.estimator.VertexSegmenter"
#: what a fitted segmenter has
FITTED = ("classifier_", "vectorizer_", "classes_", "n_features_", "feature_layout_")

_COMPRESS = ("zlib", 3)  # about 6x smaller than raw, as fast to write and to read
_MAX_HEADER = 1 << 16  # bytes: a longer first line is not a header
_TRAILER = re.compile(rb"\nend ([0-9a-f]{64}) ([0-9]{20})\n\Z")
_TRAILER_BYTES = len(b"\nend ") + 64 + 1 + 20 + 1


class ModelFormatError(ValueError):
    """A file that is not a model :func:`load_segmenter` can read: not a model file, damaged,
    of another format version, or holding something other than a fitted segmenter."""


class ModelVersionError(ModelFormatError):
    """A model saved by another version of geodesic-tda (or of the format)."""


class ModelVersionWarning(UserWarning):
    """A model saved with other versions of numpy, scikit-learn or joblib."""


def _versions() -> dict:
    return {"geodesic_tda": __version__, "numpy": np.__version__, "scikit-learn": sklearn.__version__,
            "joblib": joblib.__version__, "python": platform.python_version()}


def _class_name(cls) -> str:
    return f"{cls.__module__}.{cls.__qualname__}"


def _is_segmenter(obj) -> bool:
    return any(_class_name(c) == SEGMENTER_CLASS for c in type(obj).__mro__)


class _Hashing(io.RawIOBase):
    """A writer passing bytes to ``fh`` and counting and hashing them on the way."""

    def __init__(self, fh):
        self.fh, self.size, self.sha = fh, 0, hashlib.sha256()

    def writable(self) -> bool:
        return True

    def write(self, b) -> int:
        b = memoryview(b).cast("B")
        self.fh.write(b)
        self.sha.update(b)
        self.size += b.nbytes
        return b.nbytes

    def tell(self) -> int:
        return self.size


class _Window(io.RawIOBase):
    """``length`` bytes of ``fh`` from ``start``, as a file of their own (joblib reads the
    pickle to its end and peeks at its first bytes)."""

    def __init__(self, fh, start: int, length: int):
        self.fh, self.start, self.length, self.pos = fh, start, length, 0

    def readable(self) -> bool:
        return True

    def readinto(self, b) -> int:
        n = min(len(b), self.length - self.pos)
        if n <= 0:
            return 0
        self.fh.seek(self.start + self.pos)
        data = self.fh.read(n)
        b[: len(data)] = data
        self.pos += len(data)
        return len(data)


def save_segmenter(segmenter, path: str | os.PathLike) -> Path:
    """Write a fitted segmenter to ``path`` (atomically: an existing file is replaced only
    once the new one is complete).

    Parameters
    ----------
    segmenter : VertexSegmenter
        Fitted; everything it holds is kept (parameters, the fitted vectorizer and
        classifier, the counts of the post-processing, and any attribute set on it, such
        as ``part_names_``).
    path : str or path-like
        The model file; any name (``human.model``, say). Its directory must exist.

    Returns
    -------
    Path
        ``path``.

    Raises
    ------
    TypeError
        ``segmenter`` is not a VertexSegmenter.
    ValueError
        ``segmenter`` is not fitted.

    Examples
    --------
    >>> import tempfile, pathlib
    >>> import numpy as np
    >>> from sklearn.ensemble import ExtraTreesClassifier
    >>> from geodesic_tda.datasets import make_humanoid_dataset
    >>> from geodesic_tda.segmentation import VertexSegmenter
    >>> from geodesic_tda.segmentation.persist import load_segmenter, save_segmenter
    >>> train, test = make_humanoid_dataset(2, n_vertices=1000, seed=1)
    >>> seg = VertexSegmenter(classifier=ExtraTreesClassifier(20, random_state=0),
    ...                       train_size=200, random_state=0, n_jobs=1).fit([train])
    >>> path = save_segmenter(seg, pathlib.Path(tempfile.mkdtemp()) / "humanoid.model")
    >>> again = load_segmenter(path)
    >>> bool(np.array_equal(again.predict_proba(test), seg.predict_proba(test)))
    True
    """
    if not _is_segmenter(segmenter):
        raise TypeError(f"segmenter must be a VertexSegmenter, got {describe(segmenter)}")
    try:
        check_is_fitted(segmenter, list(FITTED))
    except NotFittedError:
        raise ValueError("segmenter is not fitted: call fit(meshes) before saving it") from None
    header = {"format": FORMAT, "format_version": FORMAT_VERSION, "versions": _versions(),
              "class": _class_name(type(segmenter)),
              "classes": np.asarray(segmenter.classes_).tolist(), "n_features": int(segmenter.n_features_)}
    head = MAGIC + json.dumps(header, separators=(",", ":")).encode() + b"\n"

    def write(fh):
        fh.write(head)
        payload = _Hashing(fh)
        joblib.dump(segmenter, payload, compress=_COMPRESS)
        fh.write(b"\nend %s %020d\n" % (payload.sha.hexdigest().encode(), payload.size))

    return atomic_write(path, write)


def read_model_header(path: str | os.PathLike) -> dict:
    """The header of a model file, read without unpickling anything, its format checked.

    Parameters
    ----------
    path : str or path-like

    Returns
    -------
    dict
        ``format``, ``format_version``, ``versions`` (``geodesic_tda``, ``numpy``,
        ``scikit-learn``, ``joblib``, ``python`` at save time), ``class``, ``classes``,
        ``n_features``.

    Raises
    ------
    FileNotFoundError
        No such file.
    ModelFormatError
        Not a model file, or a damaged header.
    ModelVersionError
        A model of another format version.
    """
    header, _, _ = _read_header(Path(path))
    return header


def _read_header(path: Path):
    """(header, offset of the pickle, file size)."""
    where = f"model file {str(path)!r}"
    if not path.exists():
        raise FileNotFoundError(f"{where} not found")
    if path.is_dir():
        raise ModelFormatError(f"{where} is a directory, not a model file")
    size = path.stat().st_size
    with open(path, "rb") as fh:
        start = fh.read(len(MAGIC))
        line = fh.readline(_MAX_HEADER)
    if start != MAGIC:
        pickled = start[:1] == b"\x80" or start[:2] in (b"x\x01", b"x^", b"x\x9c", b"x\xda", b"\x1f\x8b")
        hint = (" (a zip or numpy .npz archive)" if start.startswith(b"PK\x03\x04") else
                " (a plain pickle or joblib file: models are written by VertexSegmenter.save)" if pickled else "")
        raise ModelFormatError(f"{where} is not a geodesic-tda model: its first bytes are {start[:16]!r}{hint}, "
                               f"a model's are {MAGIC!r}")
    try:
        header = json.loads(line) if line.endswith(b"\n") else None
    except (UnicodeDecodeError, json.JSONDecodeError):
        header = None
    if not isinstance(header, dict):
        raise ModelFormatError(f"{where} has a damaged header (truncated or overwritten): save the model again")
    if header.get("format") != FORMAT:
        raise ModelFormatError(f"{where} holds a {header.get('format')!r}, not a {FORMAT!r}")
    got = header.get("format_version")
    if got != FORMAT_VERSION:
        raise ModelVersionError(
            f"{where} is a model of format version {got!r}; this geodesic-tda ({__version__}) reads format "
            f"version {FORMAT_VERSION}: load it with the geodesic-tda that saved it "
            f"({header.get('versions', {}).get('geodesic_tda', 'unknown')}), or train it again")
    return header, len(MAGIC) + len(line), size


def load_segmenter(path: str | os.PathLike):
    """Read a segmenter written by :func:`save_segmenter` (or ``VertexSegmenter.save``).

    Loading unpickles the file (joblib), which can run any code the file names: load only
    model files you trust. Before unpickling, the header, the versions and the length and
    SHA-256 of the pickle are checked, so a file that is not a model, a truncated or damaged
    one, or one from another version is refused with a :class:`ModelFormatError`.

    Parameters
    ----------
    path : str or path-like

    Returns
    -------
    VertexSegmenter
        Fitted, predicting exactly as the saved one did (same library versions, same machine).

    Raises
    ------
    FileNotFoundError
        No such file.
    ModelFormatError
        Not a model file, truncated or damaged, unreadable by this scikit-learn, or holding
        something other than a fitted VertexSegmenter.
    ModelVersionError
        Saved by another version of geodesic-tda, or in another format version: the
        features a model expects are computed by the library's code, not stored in the
        model, so a model from another version could predict wrongly without an error.

    Warns
    -----
    ModelVersionWarning
        Saved with other versions of numpy, scikit-learn or joblib (their pickles are
        meant to load across versions; scikit-learn warns as well).
    """
    path = Path(path)
    where = f"model file {str(path)!r}"
    header, start, size = _read_header(path)
    saved = header.get("versions") if isinstance(header.get("versions"), dict) else {}
    if saved.get("geodesic_tda") != __version__:
        raise ModelVersionError(
            f"{where} was saved by geodesic-tda {saved.get('geodesic_tda', 'unknown')}, this is {__version__}: "
            "train it again with this version (its features are computed by the library's code)")
    now = _versions()
    other = [f"{k} {saved.get(k, 'unknown')} (now {now[k]})" for k in ("numpy", "scikit-learn", "joblib")
             if saved.get(k) != now[k]]
    if other:
        warnings.warn(f"{where} was saved with {', '.join(other)}; it should load, but retrain it if "
                      "predictions look wrong", ModelVersionWarning, stacklevel=2)
    with open(path, "rb") as fh:
        fh.seek(max(start, size - _TRAILER_BYTES))
        m = _TRAILER.search(fh.read())
        length = int(m.group(2)) if m else -1
        if not m or start + length + _TRAILER_BYTES != size:
            raise ModelFormatError(f"{where} is truncated or has bytes added ({size} bytes): save the model again")
        sha = hashlib.sha256()
        fh.seek(start)
        left = length
        while left:
            chunk = fh.read(min(left, 1 << 20))
            sha.update(chunk)
            left -= len(chunk)
        if sha.hexdigest() != m.group(1).decode():
            raise ModelFormatError(f"{where} is damaged (its checksum does not match): save the model again")
        try:
            obj = joblib.load(io.BufferedReader(_Window(fh, start, length)))
        except Exception as exc:  # e.g. a class this scikit-learn no longer has
            raise ModelFormatError(
                f"{where} could not be unpickled ({type(exc).__name__}: {exc}); it was saved with "
                f"{', '.join(f'{k} {saved.get(k)}' for k in ('numpy', 'scikit-learn', 'joblib'))}") from exc
    return _checked(obj, where)


def _checked(obj: Any, where: str):
    if not _is_segmenter(obj):
        raise ModelFormatError(f"{where} holds {describe(obj)}, not a VertexSegmenter")
    try:
        check_is_fitted(obj, list(FITTED))
    except NotFittedError:
        raise ModelFormatError(f"{where} holds an unfitted VertexSegmenter: fit it before saving") from None
    # a parameter this version's class has and the model lacks: saved by other code
    missing = [p for p in type(obj)().get_params(deep=False) if p not in vars(obj)]
    if missing:
        raise ModelVersionError(f"{where} holds a VertexSegmenter without the parameters {missing} of this "
                                f"version's: train it again with this version")
    return obj
