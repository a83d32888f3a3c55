"""Mesh, as_mesh and load_mesh: conversions, file round trips (written by trimesh),
file order, and every unreadable-file error naming the file."""

from __future__ import annotations

import gzip

import numpy as np
import pytest
import trimesh
from conftest import PSB_ROOT, psb_mesh_path

import geodesic_tda as gt
from geodesic_tda.mesh import MeshFileWarning

# -- the container ---------------------------------------------------------------------
TRI_V = [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]]
TRI_F = [[0, 1, 2], [0, 1, 3], [0, 2, 3], [1, 2, 3]]


def _check_converted(mesh, v, f):
    assert mesh.vertices.dtype == np.float64 and mesh.faces.dtype == np.int64
    assert mesh.vertices.flags.c_contiguous and mesh.faces.flags.c_contiguous
    np.testing.assert_array_equal(mesh.vertices, np.asarray(v, dtype=np.float64))
    np.testing.assert_array_equal(mesh.faces, np.asarray(f, dtype=np.int64))


@pytest.mark.parametrize(
    "convert_v, convert_f",
    [
        (lambda v: v, lambda f: f),  # lists
        (lambda v: np.asarray(v, dtype=np.float32), lambda f: np.asarray(f, dtype=np.int32)),
        (lambda v: np.asarray(v, dtype=np.int64), lambda f: np.asarray(f, dtype=np.uint16)),
        (lambda v: np.asfortranarray(v), lambda f: np.asfortranarray(f)),
        (lambda v: np.asarray(v, dtype=np.float64)[:, ::-1][:, ::-1], lambda f: np.asarray(f)[::1]),
        (lambda v: np.repeat(np.asarray(v), 2, axis=0)[::2], lambda f: np.repeat(np.asarray(f), 2, axis=1)[:, ::2]),
        (lambda v: tuple(map(tuple, v)), lambda f: np.asarray(f, dtype=np.float64)),  # integral floats
    ],
    ids=["lists", "float32-int32", "int-uint16", "fortran", "reversed-views", "strided", "tuples-floatfaces"],
)
def test_mesh_accepts_and_converts(convert_v, convert_f):
    v, f = convert_v(TRI_V), convert_f(TRI_F)
    _check_converted(gt.Mesh(v, f), TRI_V, TRI_F)


def test_mesh_float32_values_survive():
    v = np.random.default_rng(0).normal(size=(4, 3)).astype(np.float32)
    mesh = gt.Mesh(v, TRI_F)
    np.testing.assert_array_equal(mesh.vertices, v.astype(np.float64))


def test_mesh_is_read_only_and_copies_views():
    v = np.array(TRI_V)
    mesh = gt.Mesh(v, TRI_F)
    with pytest.raises(ValueError, match="read-only"):
        mesh.vertices[0, 0] = 5.0
    with pytest.raises(ValueError, match="read-only"):
        mesh.faces[0, 0] = 1
    assert mesh.n_vertices == 4 and mesh.n_faces == 4
    assert "4 vertices, 4 faces" in repr(mesh)
    # the caller's arrays stay theirs: writable, and not followed by the mesh
    f = np.array(TRI_F, dtype=np.int64)
    mesh = gt.Mesh(v, f)
    v[0, 0] = 7.0
    f[0, 0] = 3
    assert mesh.vertices[0, 0] == TRI_V[0][0] and mesh.faces[0, 0] == TRI_F[0][0]
    assert not np.shares_memory(mesh.vertices, v) and not np.shares_memory(mesh.faces, f)


def test_mesh_keeps_degenerate_faces(degenerate_mesh):
    assert degenerate_mesh.n_faces == 7
    assert degenerate_mesh.faces[4].tolist() == [0, 0, 1]


def test_areas_match_trimesh(icosphere):
    mesh = gt.as_mesh(icosphere)
    np.testing.assert_allclose(mesh.face_areas(), icosphere.area_faces, rtol=1e-12)
    np.testing.assert_allclose(mesh.area(), icosphere.area, rtol=1e-12)
    assert gt.Mesh(TRI_V, [[0, 0, 1]]).face_areas().tolist() == [0.0]


# -- the valid range of coordinates: both ends give the unit results, scaled exactly ---------
@pytest.mark.parametrize("k", [132, -131])  # the unit icosphere: |x| <= 5.4e39, span 7.3e-40
def test_ends_of_the_range_scale_exactly(icosphere, k):
    """At both ends of the valid range every computation stays a normal float64, so a
    power-of-two scaling (exact in floating point) scales areas by 4**k and distances
    and diagrams by 2**k, bit for bit."""
    mesh = gt.as_mesh(icosphere)
    scaled = gt.Mesh(np.ldexp(mesh.vertices, k), mesh.faces)
    assert np.abs(scaled.vertices).max() <= 1e40
    assert np.ptp(scaled.vertices, axis=0).max() >= 1e-40
    np.testing.assert_array_equal(scaled.face_areas(), np.ldexp(mesh.face_areas(), 2 * k))
    np.testing.assert_array_equal(scaled.vertex_areas(), np.ldexp(mesh.vertex_areas(), 2 * k))
    assert scaled.area() == np.ldexp(mesh.area(), 2 * k)
    g, gs = gt.MeshGraph(mesh), gt.MeshGraph(scaled)
    np.testing.assert_array_equal(gs.distances(), np.ldexp(g.distances(), k))
    d, ds = g.diagrams(), gs.diagrams()
    np.testing.assert_array_equal(ds.offsets, d.offsets)
    np.testing.assert_array_equal(ds.pairs, np.ldexp(d.pairs, k))


def test_psb_mesh_with_one_far_vertex_is_refused():
    """The issue's case: PSB Human 1 with one vertex moved to 1e155 crashed the interpreter."""
    mesh = gt.load_mesh(psb_mesh_path("Human", 1))
    v, f = mesh.vertices.copy(), mesh.faces
    v[100] = [1e155, 0, 0]
    with pytest.raises(ValueError, match=r"magnitude at most 1e\+40, but vertex 100 is \[1e\+155, 0.0, 0.0\]"):
        gt.MeshGraph(v, f)


def test_as_mesh_accepts_every_form(tmp_path, icosphere):
    v, f = np.asarray(icosphere.vertices), np.asarray(icosphere.faces)
    from_trimesh = gt.as_mesh(icosphere)
    _check_converted(from_trimesh, v, f)
    assert gt.as_mesh(from_trimesh) is from_trimesh
    _check_converted(gt.as_mesh((v, f)), v, f)
    _check_converted(gt.as_mesh([v, f]), v, f)
    _check_converted(gt.as_mesh(v, f), v, f)
    path = tmp_path / "ico.ply"
    icosphere.export(path)
    np.testing.assert_allclose(gt.as_mesh(path).vertices, v, atol=1e-6)
    np.testing.assert_allclose(gt.as_mesh(str(path)).vertices, v, atol=1e-6)


def test_as_mesh_rejects_other_things():
    with pytest.raises(TypeError, match="mesh must be a geodesic_tda.Mesh.*got int"):
        gt.as_mesh(3)
    with pytest.raises(TypeError, match="got dict"):
        gt.as_mesh({"vertices": TRI_V})


def test_to_trimesh_keeps_order():
    rng = np.random.default_rng(1)
    mesh = gt.Mesh(rng.normal(size=(4, 3)), [[3, 1, 0], [2, 3, 0], [1, 2, 0], [1, 3, 2]])
    t = mesh.to_trimesh()
    assert isinstance(t, trimesh.Trimesh)
    np.testing.assert_array_equal(t.vertices, mesh.vertices)
    np.testing.assert_array_equal(t.faces, mesh.faces)


# -- files -----------------------------------------------------------------------------
@pytest.fixture
def shuffled_mesh(icosphere):
    """An icosphere with vertices and faces in random order (trimesh would reorder
    them if asked to process)."""
    rng = np.random.default_rng(7)
    perm = rng.permutation(len(icosphere.vertices))
    inverse = np.argsort(perm)
    v = np.asarray(icosphere.vertices)[perm]
    f = inverse[np.asarray(icosphere.faces)][rng.permutation(len(icosphere.faces))]
    f = np.roll(f, 1, axis=1)
    return trimesh.Trimesh(v, f, process=False)


def _write(t, path):
    ftype = path.name.split(".")[-2] if path.name.endswith(".gz") else path.suffix[1:]
    data = trimesh.exchange.export.export_mesh(t, file_obj=None, file_type=ftype)
    if isinstance(data, str):
        data = data.encode("ascii")
    path.write_bytes(gzip.compress(data) if path.name.endswith(".gz") else data)


# trimesh writes OFF/OBJ with limited digits and PLY in float32
@pytest.mark.parametrize(
    "name, atol",
    [("m.off", 1e-9), ("m.off.gz", 1e-9), ("m.obj", 1e-7), ("m.obj.gz", 1e-7), ("m.ply", 1e-6), ("m.ply.gz", 1e-6)],
)
def test_round_trip_keeps_file_order(tmp_path, shuffled_mesh, name, atol):
    path = tmp_path / name
    _write(shuffled_mesh, path)
    mesh = gt.load_mesh(path)
    assert isinstance(mesh, gt.Mesh)
    assert mesh.vertices.dtype == np.float64 and mesh.faces.dtype == np.int64
    assert mesh.vertices.shape == shuffled_mesh.vertices.shape
    np.testing.assert_allclose(mesh.vertices, shuffled_mesh.vertices, atol=atol, rtol=0)
    np.testing.assert_array_equal(mesh.faces, shuffled_mesh.faces)
    assert mesh.name == "m"
    assert gt.load_mesh(str(path)).n_vertices == mesh.n_vertices  # str paths too


def test_off_reader_details(tmp_path):
    """Comments, counts on the header line, colours after the coordinates and after
    the face indices, a repeated vertex in a face: all kept as written."""
    path = tmp_path / "detail.off"
    path.write_text(
        "OFF 4 3 0\n# a comment\n"
        "0 0 0 255 0 0\n1 0 0\n0 1 0  # trailing comment\n0 0 1\n\n"
        "3 0 1 2 0.5 0.5 0.5\n3 3 2 1\n3 0 0 3\n"
    )
    mesh = gt.load_mesh(path)
    assert mesh.vertices.tolist() == [[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1]]
    assert mesh.faces.tolist() == [[0, 1, 2], [3, 2, 1], [0, 0, 3]]


def test_file_type_override(tmp_path, shuffled_mesh):
    path = tmp_path / "noext"
    _write(shuffled_mesh, tmp_path / "tmp.off")
    path.write_bytes((tmp_path / "tmp.off").read_bytes())
    assert gt.load_mesh(path, file_type="off").n_vertices == len(shuffled_mesh.vertices)
    with pytest.raises(ValueError, match="cannot tell the format of .*noext.*file_type"):
        gt.load_mesh(path)


def test_sample_mesh_keeps_file_order():
    path = psb_mesh_path("Hand", 185)
    lines = [ln for ln in gzip.decompress(path.read_bytes()).decode().splitlines() if ln.strip()]
    n_v, n_f = map(int, lines[1].split()[:2])
    mesh = gt.load_mesh(path)
    assert (mesh.n_vertices, mesh.n_faces) == (n_v, n_f)
    np.testing.assert_array_equal(mesh.vertices[0], [float(x) for x in lines[2].split()])
    np.testing.assert_array_equal(mesh.vertices[-1], [float(x) for x in lines[1 + n_v].split()])
    assert mesh.faces[0].tolist() == [int(x) for x in lines[2 + n_v].split()[1:4]]
    assert mesh.faces[-1].tolist() == [int(x) for x in lines[-1].split()[1:4]]
    assert PSB_ROOT.is_dir()


# -- unreadable files: each message names the file ------------------------------------
GOOD_OFF = "OFF\n4 4 0\n0 0 0\n1 0 0\n0 1 0\n0 0 1\n3 0 1 2\n3 0 1 3\n3 0 2 3\n3 1 2 3\n"


def test_missing_file(tmp_path):
    with pytest.raises(FileNotFoundError, match="mesh file not found.*nothere.off'$"):
        gt.load_mesh(tmp_path / "nothere.off")
    # the gzipped file beside it is named, not read in its place
    gzip_path = tmp_path / "nothere.off.gz"
    gzip_path.write_bytes(gzip.compress(GOOD_OFF.encode()))
    with pytest.raises(FileNotFoundError, match=r"nothere.off' \('.*nothere.off.gz' exists: pass that name\)"):
        gt.load_mesh(tmp_path / "nothere.off")
    assert gt.load_mesh(gzip_path).n_faces == 4


def test_directory_is_not_a_mesh(tmp_path):
    (tmp_path / "dir.off").mkdir()
    with pytest.raises(FileNotFoundError, match="dir.off"):
        gt.load_mesh(tmp_path / "dir.off")


@pytest.mark.parametrize(
    "name, content, match",
    [
        ("empty.off", "", "empty.off.*is empty"),
        ("blank.off", "\n  \n# only a comment\n", "blank.off.*is empty"),
        ("header.off", "PLY\n4 4 0\n", r"header.off.*does not start with 'OFF'"),
        ("nocounts.off", "OFF\n", "nocounts.off.*truncated: no counts line"),
        ("counts.off", "OFF\nfour four 0\n0 0 0\n", "counts.off.*bad counts line"),
        ("negative.off", "OFF\n-4 4 0\n", "negative.off.*negative counts"),
        ("truncated.off", GOOD_OFF[: GOOD_OFF.index("3 0 2 3")], "truncated.off.*is truncated.*4 vertices and 4 faces"),
        ("vertexline.off", GOOD_OFF.replace("1 0 0\n", "1 zero 0\n"), "vertexline.off.*bad vertex line"),
        ("shortvertex.off", GOOD_OFF.replace("1 0 0\n", "1 0\n"), "shortvertex.off"),
        ("faceline.off", GOOD_OFF.replace("3 0 1 3", "3 0 x 3"), "faceline.off.*bad face line"),
        ("shortface.off", GOOD_OFF.replace("3 0 1 3", "3 0 1"), "shortface.off.*bad face line.*says 3 vertices, lists 2"),
        ("quad.off", GOOD_OFF.replace("3 0 1 3", "4 0 1 3 2"), "quad.off.*face 1 has 4 vertices.*triangle"),
        ("range.off", GOOD_OFF.replace("3 1 2 3", "3 1 2 4"), "range.off.*refer to vertex 4 but the mesh has 4 vertices"),
        ("minus.off", GOOD_OFF.replace("3 1 2 3", "3 1 -2 3"), "minus.off.*vertex indices >= 0"),
        ("nan.off", GOOD_OFF.replace("1 0 0\n", "1 nan 0\n"), "nan.off.*finite"),
        ("nofaces.off", "OFF\n3 0 0\n0 0 0\n1 0 0\n0 1 0\n", "nofaces.off.*has no faces"),
        ("novertices.off", "OFF\n0 0 0\n", "novertices.off.*has no vertices"),
    ],
)
def test_bad_off_file(tmp_path, name, content, match):
    path = tmp_path / name
    path.write_text(content)
    with pytest.raises(ValueError, match=match):
        gt.load_mesh(path)


def test_binary_off_file(tmp_path):
    path = tmp_path / "binary.off"
    path.write_bytes(b"OFF BINARY\n\xff\xfe\x00\x01")
    with pytest.raises(ValueError, match=r"binary.off' is not a text OFF file \(binary OFF is not supported\)"):
        gt.load_mesh(path)


def test_not_gzip(tmp_path):
    path = tmp_path / "plain.off.gz"
    path.write_text(GOOD_OFF)  # not compressed at all
    with pytest.raises(ValueError, match="cannot read mesh file.*plain.off.gz"):
        gt.load_mesh(path)


def test_truncated_gzip(tmp_path):
    path = tmp_path / "cut.off.gz"
    path.write_bytes(gzip.compress(GOOD_OFF.encode() * 20)[:-12])
    with pytest.raises(ValueError, match="cannot read mesh file.*cut.off.gz"):
        gt.load_mesh(path)


def test_corrupt_gzip_stream(tmp_path):
    raw = gzip.compress(GOOD_OFF.encode() * 20)
    body = bytes(b ^ 0x5A for b in raw[12:-8])  # valid header, scrambled deflate stream
    path = tmp_path / "scrambled.off.gz"
    path.write_bytes(raw[:12] + body + raw[-8:])
    with pytest.raises(ValueError, match="cannot read mesh file.*scrambled.off.gz"):
        gt.load_mesh(path)


def test_empty_gzip_content(tmp_path):
    path = tmp_path / "hollow.off.gz"
    path.write_bytes(gzip.compress(b""))
    with pytest.raises(ValueError, match="hollow.off.gz.*is empty"):
        gt.load_mesh(path)


@pytest.mark.parametrize(
    "name, content",
    [
        ("empty.obj", b""),
        ("points.obj", b"v 0 0 0\nv 1 0 0\nv 0 1 0\n"),
        ("garbage.ply", b"ply\nformat nonsense 9.9\nend_header\n\x00\x01\x02"),
        ("empty.ply", b""),
    ],
)
def test_unreadable_trimesh_formats(tmp_path, name, content):
    path = tmp_path / name
    path.write_bytes(content)
    with pytest.raises(ValueError, match=name.replace(".", r"\.")):
        gt.load_mesh(path)


def test_obj_face_out_of_range(tmp_path):
    path = tmp_path / "range.obj"
    path.write_text("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\nf 1 2 9\n")
    with pytest.raises((ValueError, IndexError), match="range.obj"):
        gt.load_mesh(path)


# -- OFF, read line by line: each bad line named --------------------------------------------
@pytest.mark.parametrize(
    "content, match",
    [
        # the totals still match: the short line took a token of the long one before
        (GOOD_OFF.replace("1 0 0\n", "1 0\n").replace("0 1 0\n", "0 1 0 0 7\n"),
         r"line 4: vertex line needs 3 numbers, got '1 0'"),
        (GOOD_OFF + "3 0 1 2\n", r"line 11: more lines than the header \(line 2\) says \(4 vertices, 4 faces\): '3 0 1 2'"),
        (GOOD_OFF.replace("OFF\n4 4 0", "OFF\n3 4 0"), r"line 10: more lines than the header"),
        (GOOD_OFF.replace("3 1 2 3", "3 1 2 3\n\n# a comment\n0 0"), r"line 13: more lines than the header"),
        (GOOD_OFF.replace("3 0 1 3", "three 0 1 3"), r"line 8: bad face line 'three' in 'three 0 1 3'"),
        (GOOD_OFF.replace("3 0 1 3", "3 0 1 3.5"), r"line 8: bad face line '3.5' in '3 0 1 3.5'"),
        (GOOD_OFF.replace("3 0 1 3", "3 0 1 3 red"), r"line 8: bad face line 'red' in '3 0 1 3 red'"),
        (GOOD_OFF.replace("3 0 1 3", "3 0 1 99999999999999999999"), r"line 8: face line '3 0 1 99999999999999999999' holds a number too large"),
        (GOOD_OFF.replace("3 0 1 3", "2 0 1"), r"line 8: face 1 has 2 vertices; only triangle meshes"),
        (GOOD_OFF.replace("0 0 1\n", "0 0 1 x\n"), r"line 6: bad vertex line 'x' in '0 0 1 x'"),
        (GOOD_OFF.replace("0 0 1\n", "0 0 inf\n"), r"line 6: vertex 3 is \[0.0, 0.0, inf\]: coordinates must be finite"),
        (GOOD_OFF.replace("0 0 1\n", "0 0 1e999\n"), r"line 6: vertex 3 is \[0.0, 0.0, inf\]"),
        (GOOD_OFF.replace("0 0 1\n", "0 0 1_0\n"), r"line 6: bad vertex line '1_0' in '0 0 1_0'"),
        (GOOD_OFF.replace("0 0 1\n", "0 0 \u0661\n"), r"line 6: bad vertex line '\u0661'"),  # an Arabic-Indic 1
        (GOOD_OFF.replace("4 4 0", "4 4 0 9"), r"line 2: bad counts line '4 4 0 9'"),
        (GOOD_OFF.replace("4 4 0", "4"), r"line 2: bad counts line '4'"),
        (GOOD_OFF.replace("4 4 0", "99999999999 4 0"), r"truncated: the header \(line 2\) says 99999999999 vertices"),
        (GOOD_OFF.replace("4 4 0", "4 9999999999999 0"), r"says 4 vertices and 9999999999999 faces, but the file ends after 4 vertices and 4 faces"),
        (GOOD_OFF.replace("OFF\n", "4OFF\n"), r"line 1: the OFF variant '4OFF' is not supported"),
        (GOOD_OFF.replace("OFF\n4 4 0", "OFF BINARY 4 4 0"), r"is a binary OFF file"),
    ],
)
def test_off_lines(tmp_path, content, match):
    path = tmp_path / "bad.off"
    path.write_text(content, encoding="utf-8")
    with pytest.raises(ValueError, match=r"mesh file '.*bad.off'.*" + match):
        gt.load_mesh(path)


def test_off_variants_with_colours_and_normals(tmp_path):
    body = GOOD_OFF.split("\n", 2)[2]
    colours = body.replace("0 0 0\n", "0 0 0 0.1 0.2 0.3 1\n")
    for header in ("COFF", "NOFF", "off"):
        path = tmp_path / f"{header}.off"
        path.write_text(f"{header}\n4 4 0\n" + colours)
        mesh = gt.load_mesh(path)
        assert mesh.vertices.tolist() == TRI_V and mesh.faces.tolist() == TRI_F


def test_off_counts_on_the_header_line_and_line_numbers_after_comments(tmp_path):
    path = tmp_path / "c.off"
    path.write_text("# made by hand\nOFF 4 4 6\n\n# vertices\n0 0 0\n1 0 0\n0 1 0\n0 0 one\n"
                    + GOOD_OFF.split("0 0 1\n")[1])
    with pytest.raises(ValueError, match=r"line 8: bad vertex line 'one' in '0 0 one'"):
        gt.load_mesh(path)


# -- OBJ: every vertex in file order --------------------------------------------------------------
def _obj(tmp_path, text, name="m.obj"):
    path = tmp_path / name
    path.write_text(text)
    return path


def test_obj_keeps_an_unreferenced_vertex(tmp_path):
    """The vertex no face uses was dropped, shifting every later vertex."""
    mesh = gt.load_mesh(_obj(tmp_path, "v 0 0 0\nv 1 0 0\nv 9 9 9\nv 0 1 0\nv 0 0 1\n"
                                       "f 1 2 4\nf 1 2 5\nf 1 4 5\nf 2 4 5\n"))
    assert mesh.vertices.tolist() == [[0, 0, 0], [1, 0, 0], [9, 9, 9], [0, 1, 0], [0, 0, 1]]
    assert mesh.faces.tolist() == [[0, 1, 3], [0, 1, 4], [0, 3, 4], [1, 3, 4]]


def test_obj_uv_seam_does_not_split_vertices(tmp_path):
    """A vertex with two texture coordinates was duplicated."""
    text = ("v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nvt 0 0\nvt 1 0\nvt 0 1\nvt 1 1\nvt 0.5 0.5\nvn 0 0 1\n"
            "f 1/1 2/2 3/3\nf 1/4 2/2 4/5\nf 1/1/1 3/3/1 4/5/1\nf 2//1 3//1 4//1\n")  # vertex 1: vt 1 and vt 4
    mesh = gt.load_mesh(_obj(tmp_path, text))
    assert mesh.vertices.tolist() == TRI_V and mesh.faces.tolist() == TRI_F


def test_obj_details(tmp_path):
    """Relative indices, colours after the coordinates, w = 1, groups, materials, lines,
    points and a continued line: all in their place or skipped."""
    text = ("mtllib a.mtl\no thing\ng part\nusemtl red\ns 1\n"
            "v 0 0 0 1.0\nv 1 0 0 0.5 0.5 0.5\nv 0 1 \\\n 0\nv 0 0 1\n"
            "f -4 -3 -2\nl 1 2\np 3\nf 1 2 4\nf 1 3 4\nf 2 3 4\n")
    mesh = gt.load_mesh(_obj(tmp_path, text))
    assert mesh.vertices.tolist() == TRI_V and mesh.faces.tolist() == TRI_F


def test_obj_matches_trimesh_on_plain_files(tmp_path, shuffled_mesh):
    path = tmp_path / "plain.obj"
    _write(shuffled_mesh, path)
    mine = gt.load_mesh(path)
    theirs = trimesh.load(path, process=False, force="mesh")
    np.testing.assert_array_equal(mine.vertices, theirs.vertices)
    np.testing.assert_array_equal(mine.faces, theirs.faces)


@pytest.mark.parametrize(
    "text, match",
    [
        ("v 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 1 0\nf 1 2 4 3\n", r"line 5: a face with 4 vertices; only triangle meshes"),
        ("v 0 0 0\nv 1 0 0\nf 1 2\n", r"line 3: a face with 2 vertices"),
        ("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 0 1 2\n", r"line 4: vertex index 0 \(OBJ counts from 1\)"),
        ("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 9\n", r"line 4: a face refers to vertex 9 but the file has 3 vertices"),
        ("v 0 0 0\nv 1 0 0\nf -1 -2 -3\nv 0 1 0\n", r"line 3: relative index '-3' points before the first vertex"),
        ("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 x\n", r"line 4: bad face corner 'x'"),
        ("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3/1/1/1\n", r"line 4: bad face corner '3/1/1/1'"),
        ("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3.0\n", r"line 4: bad face corner '3.0'"),
        ("v 0 0 0\nv 1 0\nv 0 1 0\nf 1 2 3\n", r"line 2: a vertex needs 3 coordinates, got 'v 1 0'"),
        ("v 0 0 0\nv 1 0 zero\nv 0 1 0\nf 1 2 3\n", r"line 2: bad vertex 'zero' in 'v 1 0 zero'"),
        ("v 0 0 0\nv 1 0 0 2\nv 0 1 0\nf 1 2 3\n", r"line 2: a homogeneous vertex \(w = 2\) is not supported"),
        ("v 0 0 0\nv 1 0 0 red\nv 0 1 0\nf 1 2 3\n", r"line 2: bad vertex 'red' in 'v 1 0 0 red'"),
        ("v 0 0 0\nv 1 0 nan\nv 0 1 0\nf 1 2 3\n", r"line 2: vertex 1 is \[1.0, 0.0, nan\]: coordinates must be finite"),
        ("v 0 0 0\nv 1 0 1_0\nv 0 1 0\nf 1 2 3\n", r"line 2: bad vertex '1_0' in 'v 1 0 1_0'"),
    ],
)
def test_bad_obj_lines(tmp_path, text, match):
    with pytest.raises(ValueError, match=r"mesh file '.*bad.obj', " + match):
        gt.load_mesh(_obj(tmp_path, text, "bad.obj"))


def test_binary_obj(tmp_path):
    path = tmp_path / "b.obj"
    path.write_bytes(b"v 0 0 0\n\xff\xfe\n")
    with pytest.raises(ValueError, match=r"b.obj' is not a text OBJ file"):
        gt.load_mesh(path)


# -- PLY: trimesh, checked against the header -----------------------------------------------------
_PLY_HEAD = ("ply\nformat ascii 1.0\nelement vertex 5\nproperty float x\nproperty float y\nproperty float z\n"
             "element face {m}\nproperty list uchar int vertex_indices\nend_header\n"
             "0 0 0\n1 0 0\n9 9 9\n0 1 0\n0 0 1\n")


def test_ply_keeps_an_unreferenced_vertex(tmp_path):
    path = tmp_path / "u.ply"
    path.write_text(_PLY_HEAD.format(m=2) + "3 0 1 3\n3 0 1 4\n")
    mesh = gt.load_mesh(path)
    assert mesh.vertices[2].tolist() == [9, 9, 9] and mesh.faces.tolist() == [[0, 1, 3], [0, 1, 4]]


@pytest.mark.parametrize(
    "faces, match",
    [
        ("3 0 1 3\n4 0 1 3 4\n", r"face 1 has 4 vertices; only triangle meshes"),
        # trimesh triangulated the quad and dropped the 2-gon: 3 faces, as announced
        ("3 0 1 3\n4 0 1 3 4\n2 0 1\n", r"face 1 has 4 vertices"),
        ("3 0 1 3\n2 0 1\n3 0 1 4\n", r"face 1 has 2 vertices"),
    ],
)
def test_ply_polygons_are_refused(tmp_path, faces, match):
    path = tmp_path / "p.ply"
    path.write_text(_PLY_HEAD.format(m=faces.count("\n")) + faces)
    with pytest.raises(ValueError, match=r"mesh file '.*p.ply': " + match):
        gt.load_mesh(path)


def test_ply_without_a_header(tmp_path):
    path = tmp_path / "h.ply"
    path.write_text("ply\nformat ascii 1.0\nelement vertex 3\n")
    with pytest.raises(ValueError, match=r"cannot parse mesh file '.*h.ply' as ply: no 'ply' ... 'end_header' header"):
        gt.load_mesh(path)


# -- STL: coincident corners merged ---------------------------------------------------------------
def test_stl_corners_are_merged(tmp_path, shuffled_mesh):
    """An STL loaded as triangle soup: 3 vertices per face, every face its own component."""
    path = tmp_path / "m.stl"
    _write(shuffled_mesh, path)
    with pytest.warns(MeshFileWarning, match=r"m.stl': STL stores no shared vertices; its 960 corners were "
                                                r"merged into 162 vertices"):
        mesh = gt.load_mesh(path)
    assert (mesh.n_vertices, mesh.n_faces) == (162, 320)
    # the same triangles, corner by corner (STL stores float32)
    corners = np.asarray(shuffled_mesh.vertices, dtype=np.float32).astype(np.float64)[shuffled_mesh.faces]
    np.testing.assert_array_equal(mesh.vertices[mesh.faces], corners)
    # numbered in order of first appearance
    seen = mesh.faces.ravel()[np.sort(np.unique(mesh.faces.ravel(), return_index=True)[1])]
    assert seen.tolist() == list(range(162))
    assert gt.MeshGraph(mesh).n_components == 1


def test_psb_mesh_as_stl(tmp_path):
    """The issue's case: PSB Human 9 loaded as 15,822 vertices in 5,274 components."""
    original = gt.load_mesh(psb_mesh_path("Human", 9))
    path = tmp_path / "h9.stl"
    original.to_trimesh().export(path)
    with pytest.warns(MeshFileWarning, match="15822 corners were merged into 2639 vertices"):
        mesh = gt.load_mesh(path)
    assert (mesh.n_vertices, mesh.n_faces) == (original.n_vertices, original.n_faces)
    assert gt.MeshGraph(mesh).n_components == gt.MeshGraph(original).n_components == 1


def test_other_formats_warn_about_order(tmp_path, icosphere):
    path = tmp_path / "m.glb"
    icosphere.export(path)
    with pytest.warns(MeshFileWarning, match=r"m.glb': trimesh's glb reader does not promise the file's vertex order"):
        mesh = gt.load_mesh(path)
    assert mesh.n_faces == len(icosphere.faces)
