"""The file loaders on bad input: a corpus of bad files (tests/data/bad, one note each in
its NOTES) and hypothesis mutations of valid OFF, OBJ, PLY, STL and .npz bytes.

Every input either loads or raises a ValueError, TypeError or OSError whose message
names the file; nothing else (no crash, no IndexError or MemoryError, no stray warning).
A mutated OFF or OBJ file that loads must load as an independent reference reader,
written here from the format's rules, reads it; a mutated PLY, STL or .npz that loads
must give a valid mesh or DiagramSet. The example budget is small by default
(``GTDA_FUZZ_EXAMPLES``, default 120 per format); run
``GTDA_FUZZ_EXAMPLES=5000 python -m pytest tests/test_fuzz_loaders.py -s`` for a long search
(the last test prints how many inputs were tried and refused).
"""

from __future__ import annotations

import gzip
import io
import os
import re
import warnings
from collections import Counter
from pathlib import Path

import numpy as np
import pytest
import trimesh
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import geodesic_tda as gt
from geodesic_tda.mesh import MeshFileWarning

BAD = Path(__file__).resolve().parent / "data" / "bad"
CLEAN = (ValueError, TypeError, OSError)
TRIED: Counter = Counter()  # (format, "loaded" | "refused") -> inputs


def _load(path: Path):
    """Load ``path`` as its extension says; STL's merge warning is expected, any other
    warning fails (pytest turns it into an error)."""
    with warnings.catch_warnings():
        warnings.filterwarnings("ignore", category=MeshFileWarning, message=".*STL stores no shared vertices")
        if path.suffix == ".npz":
            return gt.DiagramSet.load(path)
        return gt.load_mesh(path)


def _outcome(path: Path, fmt: str):
    """The loaded object, or None after a clean exception naming the file."""
    try:
        result = _load(path)
    except CLEAN as exc:
        assert type(exc) not in (IndexError, KeyError), f"{type(exc).__name__}: {exc}"
        assert path.name in str(exc), f"the message does not name the file: {exc}"
        TRIED[fmt, "refused"] += 1
        return None
    TRIED[fmt, "loaded"] += 1
    return result


# -- the corpus --------------------------------------------------------------------------------
def _notes() -> dict[str, str]:
    notes = {}
    for line in (BAD / "NOTES").read_text().splitlines():
        if line and not line.startswith("#"):
            name, note = line.split(": ", 1)
            notes[name] = note
    return notes


def test_every_corpus_file_has_a_note():
    files = {p.name for p in BAD.iterdir() if p.name != "NOTES"}
    assert files == set(_notes()), "tests/data/bad and its NOTES disagree"
    assert len(files) >= 50


@pytest.mark.parametrize("name", sorted(_notes()))
def test_corpus_file_is_refused(name):
    path = BAD / name
    assert _outcome(path, "corpus") is None, f"{name} loaded, but: {_notes()[name]}"


# binary bad files, built here (no binaries in the repository)
def _binary_stl(n_declared: int, n_written: int) -> bytes:
    tri = np.zeros(12, dtype="<f4").tobytes() + b"\x00\x00"
    return b"\x00" * 80 + np.uint32(n_declared).tobytes() + tri * n_written


def _npz(**arrays) -> bytes:
    base = {"format": np.array("geodesic_tda.DiagramSet"), "format_version": np.array(1),
            "pairs": np.array([[-2.0, np.inf], [-1.0, -0.5]]), "offsets": np.array([0, 2]),
            "basepoints": np.array([3]), "metadata": np.array("{}")}
    base.update(arrays)
    buf = io.BytesIO()
    np.savez(buf, **{k: v for k, v in base.items() if v is not None})
    return buf.getvalue()


BINARY = {
    "stl_count_too_large.stl": lambda: _binary_stl(1000, 2),
    "stl_count_zero.stl": lambda: _binary_stl(0, 0),
    "off_not_gzip.off.gz": lambda: (BAD / "off_extra_face_line.off").read_bytes(),
    "off_truncated_gzip.off.gz": lambda: gzip.compress(b"OFF\n4 4 0\n" * 50)[:-10],
    "off_gzip_of_bad.off.gz": lambda: gzip.compress((BAD / "off_short_vertex_line.off").read_bytes()),
    "off_latin1.off": lambda: b"OFF\n# caf\xe9\n4 4 0\n",
    "npz_truncated.npz": lambda: _npz()[:300],
    "npz_nan_pair.npz": lambda: _npz(pairs=np.array([[-2.0, np.inf], [np.nan, -0.5]])),
    "npz_inf_birth.npz": lambda: _npz(pairs=np.array([[-np.inf, np.inf], [-1.0, -0.5]])),
    "npz_negative_basepoint.npz": lambda: _npz(basepoints=np.array([-1])),
    "npz_bad_offsets.npz": lambda: _npz(offsets=np.array([0, 5])),
    "npz_float_offsets.npz": lambda: _npz(offsets=np.array([0.0, 2.0])),
    "npz_string_pairs.npz": lambda: _npz(pairs=np.array([["-2", "inf"], ["-1", "-0.5"]])),
    "npz_missing_offsets.npz": lambda: _npz(offsets=None),
    "npz_foreign.npz": lambda: _npz(format=np.array("something.else")),
    "npz_bare_npy.npz": lambda: _npy(np.arange(3)),
}


def _npy(a) -> bytes:
    buf = io.BytesIO()
    np.save(buf, a)
    return buf.getvalue()


@pytest.mark.parametrize("name", sorted(BINARY))
def test_binary_bad_file_is_refused(tmp_path, name):
    path = tmp_path / name
    path.write_bytes(BINARY[name]())
    assert _outcome(path, "corpus") is None


# -- mutations of valid files ----------------------------------------------------------------------
def _examples() -> int:
    return int(os.environ.get("GTDA_FUZZ_EXAMPLES", "120"))


def _octahedron():
    v = np.array([[1, 0, 0], [-1, 0, 0], [0, 1, 0], [0, -1, 0], [0, 0, 1], [0, 0, -1]], dtype=float) * [1.0, 0.5, 0.25]
    f = np.array([[0, 2, 4], [2, 1, 4], [1, 3, 4], [3, 0, 4], [2, 0, 5], [1, 2, 5], [3, 1, 5], [0, 3, 5]])
    return v, f


def _seed(fmt: str) -> bytes:
    v, f = _octahedron()
    if fmt == "off":
        lines = ["OFF", "# an octahedron", f"{len(v)} {len(f)} 12"]
        lines += [" ".join(repr(float(x)) for x in row) + (" 255 0 0" if i == 2 else "") for i, row in enumerate(v)]
        lines += ["3 " + " ".join(map(str, row)) for row in f]
        return ("\n".join(lines) + "\n").encode()
    if fmt == "obj":
        lines = ["# an octahedron", "o thing"] + [f"v {x!r} {y!r} {z!r}" for x, y, z in v.tolist()]
        lines += ["vt 0 0", "vt 1 0", "vn 0 0 1", "g part"]
        lines += [f"f {a + 1}/1 {b + 1}/2/1 {c + 1}//1" for a, b, c in f.tolist()]
        return ("\n".join(lines) + "\n").encode()
    if fmt in ("ply", "ply-binary"):
        return trimesh.exchange.ply.export_ply(
            trimesh.Trimesh(v, f, process=False), encoding="ascii" if fmt == "ply" else "binary")
    if fmt in ("stl", "stl-ascii"):
        data = trimesh.exchange.export.export_mesh(trimesh.Trimesh(v, f, process=False), file_obj=None,
                                                   file_type="stl" if fmt == "stl" else "stl_ascii")
        return data.encode() if isinstance(data, str) else data
    if fmt == "npz":
        return _npz(pairs=np.array([[-2.0, np.inf], [-1.0, -0.5], [-3.0, np.inf]]), offsets=np.array([0, 2, 2, 3]),
                    basepoints=np.array([0, 5, 9]))
    raise AssertionError(fmt)


_TOKENS = [b"nan", b"inf", b"-inf", b"1e999", b"1e200", b"1e-200", b"-1", b"0", b"3", b"4", b"2", b"7",
           b"99999999999999999999", b"1_0", b"3.5", b"x", b"", b"\x00", b"#", b"\xd9\xa1", b"1/2/3/4",
           b"-7", b"+1", b".5", b"1e", b"\n", b"  ", b"\t", b"OFF", b"v", b"f", b"end_header"]

mutation = st.one_of(
    st.tuples(st.just("flip"), st.floats(0, 1, exclude_max=True), st.integers(0, 255)),
    st.tuples(st.just("insert"), st.floats(0, 1), st.binary(min_size=1, max_size=8)),
    st.tuples(st.just("delete"), st.floats(0, 1, exclude_max=True), st.integers(1, 16)),
    st.tuples(st.just("truncate"), st.floats(0, 1, exclude_max=True), st.just(0)),
    st.tuples(st.just("token"), st.floats(0, 1, exclude_max=True), st.sampled_from(_TOKENS)),
    st.tuples(st.just("line"), st.floats(0, 1, exclude_max=True), st.sampled_from(["dup", "drop", "swap"])),
)


def _mutate(data: bytes, ops) -> bytes:
    for op, where, arg in ops:
        if not data:
            data = b" "
        at = min(int(where * len(data)), len(data) - 1)
        if op == "flip":
            data = data[:at] + bytes([arg]) + data[at + 1 :]
        elif op == "insert":
            data = data[:at] + arg + data[at:]
        elif op == "delete":
            data = data[:at] + data[at + arg :]
        elif op == "truncate":
            data = data[:at]
        elif op == "token":  # replace the whitespace-separated token around `at`
            spans = [m.span() for m in re.finditer(rb"\S+", data)]
            if spans:
                a, b = min(spans, key=lambda s: abs(s[0] - at))
                data = data[:a] + arg + data[b:]
        else:  # whole lines
            lines = data.split(b"\n")
            i = min(int(where * len(lines)), len(lines) - 1)
            if arg == "dup":
                lines.insert(i, lines[i])
            elif arg == "drop":
                del lines[i]
            elif i + 1 < len(lines):
                lines[i], lines[i + 1] = lines[i + 1], lines[i]
            data = b"\n".join(lines)
    return data


def _fuzz(tmp_path_factory, fmt: str, ext: str, data: bytes, check):
    path = tmp_path_factory.mktemp("fuzz") / f"m{ext}"
    path.write_bytes(data)
    result = _outcome(path, fmt)
    check(data, result)


# the reference readers: the documented rules, written out plainly ------------------------------
_INT = re.compile(rb"[+-]?[0-9]+")
_FLOAT = re.compile(rb"[+-]?([0-9]+\.?[0-9]*|\.[0-9]+)([eE][+-]?[0-9]+)?|[+-]?(inf|infinity|nan)", re.I)


def _data_lines(data: bytes):
    try:
        text = data.decode("utf-8")
    except UnicodeDecodeError:
        return None
    return [ln.split("#", 1)[0].strip() for ln in text.splitlines() if ln.split("#", 1)[0].strip()]


def _num(token: str, pattern):
    t = token.encode("utf-8", "surrogatepass")
    if not pattern.fullmatch(t):
        raise ValueError(token)
    return int(token) if pattern is _INT else float(token)


def _in_range(v) -> bool:
    v = np.asarray(v, dtype=float).reshape(-1, 3)
    if not len(v) or not np.isfinite(v).all() or np.abs(v).max() > 1e40:
        return False
    extent = float((v.max(axis=0) - v.min(axis=0)).max())
    return extent == 0.0 or extent >= 1e-40


def reference_off(data: bytes):
    """(vertices, faces) of a valid OFF file, or None."""
    lines = _data_lines(data)
    if not lines:
        return None
    tokens = lines[0].split()
    if tokens[0].upper() not in ("OFF", "COFF", "NOFF", "CNOFF", "NCOFF", "STOFF", "STCOFF", "STNOFF", "STCNOFF"):
        return None
    if len(tokens) > 1:
        counts, body = tokens[1:], lines[1:]
    elif len(lines) > 1:
        counts, body = lines[1].split(), lines[2:]
    else:
        return None
    try:
        if len(counts) not in (2, 3):
            return None
        n_v, n_f = (_num(c, _INT) for c in counts[:2])
        _num(counts[-1], _INT)
        if n_v < 1 or n_f < 1 or len(body) != n_v + n_f:
            return None
        v = []
        for line in body[:n_v]:
            t = line.split()
            if len(t) < 3:
                return None
            nums = [_num(x, _FLOAT) for x in t]
            v.append(nums[:3])
        f = []
        for line in body[n_v:]:
            t = line.split()
            if len(t) < 4 or _num(t[0], _INT) != 3:
                return None
            idx = [_num(x, _INT) for x in t[1:4]]
            [_num(x, _FLOAT) for x in t[4:]]
            if min(idx) < 0 or max(idx) >= n_v:
                return None
            f.append(idx)
    except (ValueError, OverflowError):
        return None
    return (np.array(v), np.array(f)) if _in_range(v) else None


def reference_obj(data: bytes):
    """(vertices, faces) of a valid OBJ file (triangles, texture/normal indices ignored), or None."""
    data = data.replace(b"\\\r\n", b" ").replace(b"\\\n", b" ")
    lines = _data_lines(data)
    if lines is None:
        return None
    v, f = [], []
    try:
        for line in lines:
            t = line.split()
            if t[0] == "v":
                if len(t) < 4:
                    return None
                nums = [_num(x, _FLOAT) for x in t[1:]]
                if len(nums) == 4 and nums[3] != 1.0:
                    return None
                v.append(nums[:3])
            elif t[0] == "f":
                if len(t) != 4:
                    return None
                face = []
                for corner in t[1:]:
                    parts = corner.split("/")
                    if len(parts) > 3 or any(p and not _INT.fullmatch(p.encode()) for p in parts[1:]):
                        return None
                    i = _num(parts[0], _INT)
                    if i == 0:
                        return None
                    i = i - 1 if i > 0 else len(v) + i
                    if i < 0:
                        return None
                    face.append(i)
                f.append(face)
    except (ValueError, OverflowError):
        return None
    if not v or not f or max(max(face) for face in f) >= len(v):
        return None
    return (np.array(v), np.array(f)) if _in_range(v) else None


def _agrees(reference):
    def check(data, mesh):
        expected = reference(data)
        if expected is None:
            assert mesh is None, "loaded a file the reference reader refuses"
        else:
            assert mesh is not None, "refused a file the reference reader reads"
            np.testing.assert_array_equal(mesh.vertices, expected[0])
            np.testing.assert_array_equal(mesh.faces, expected[1])
    return check


def _valid_mesh(data, mesh):
    if mesh is not None:  # Mesh validated it; the fuzz asks that nothing else happened
        assert isinstance(mesh, gt.Mesh) and mesh.n_faces >= 1
        assert np.isfinite(mesh.vertices).all() and np.abs(mesh.vertices).max() <= 1e40


def _valid_set(data, ds):
    if ds is not None:
        assert isinstance(ds, gt.DiagramSet)
        assert not np.isnan(ds.pairs).any() and np.isfinite(ds.pairs[:, 0]).all()
        assert (ds.basepoints >= 0).all() and ds.offsets[-1] == ds.n_pairs


_SETTINGS = dict(deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture, HealthCheck.too_slow])


def test_seeds_load():
    """The unmutated seeds load, as the references read them."""
    v, f = _octahedron()
    for fmt in ("off", "obj"):
        ref = (reference_off if fmt == "off" else reference_obj)(_seed(fmt))
        np.testing.assert_array_equal(ref[0], v)
        np.testing.assert_array_equal(ref[1], f)


@pytest.mark.parametrize(
    "fmt, ext, check",
    [("off", ".off", _agrees(reference_off)), ("obj", ".obj", _agrees(reference_obj)),
     ("ply", ".ply", _valid_mesh), ("ply-binary", ".ply", _valid_mesh), ("stl", ".stl", _valid_mesh),
     ("stl-ascii", ".stl", _valid_mesh), ("npz", ".npz", _valid_set)],
)
def test_mutations(tmp_path_factory, fmt, ext, check):
    seed = _seed(fmt)

    @settings(max_examples=_examples(), **_SETTINGS)
    @given(st.lists(mutation, min_size=1, max_size=4))
    def run(ops):
        _fuzz(tmp_path_factory, fmt, ext, _mutate(seed, ops), check)

    run()


@settings(max_examples=_examples(), **_SETTINGS)
@given(st.binary(max_size=300), st.sampled_from([".off", ".obj", ".ply", ".stl", ".npz", ".off.gz"]))
def test_random_bytes(tmp_path_factory, data, ext):
    path = tmp_path_factory.mktemp("fuzz") / f"r{ext}"
    path.write_bytes(data)
    _outcome(path, "random")


def test_report_counts():
    """How many inputs the fuzz tried (printed with -s); both outcomes must occur."""
    print("\nloader fuzz:", ", ".join(f"{fmt} {what} {n}" for (fmt, what), n in sorted(TRIED.items())))
    print("loader fuzz: refused in all", sum(n for (_, what), n in TRIED.items() if what == "refused"),
          "of", sum(TRIED.values()))
    if TRIED:  # when run alone, the other tests did not run
        assert TRIED["corpus", "refused"] >= 50 and TRIED["corpus", "loaded"] == 0
