"""Bad input: one test per case, each a clear exception naming the argument, what
was received and what was expected (never a crash, hang or silent garbage).

Mesh checks run for every entry point that takes a mesh (``Mesh``,
``MeshGraph``, ``geodesic_diagrams``); basepoint and option checks for every
query (``diagrams``, ``distances``, ``geodesic_diagrams``).
"""

from __future__ import annotations

import re

import numpy as np
import pytest

import geodesic_tda as gt
from geodesic_tda import _core

V = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1]], dtype=np.float64)
F = np.array([[0, 1, 2], [0, 1, 3], [0, 2, 3], [1, 2, 3]], dtype=np.int64)

BUILDERS = {
    "Mesh": lambda v, f: gt.Mesh(v, f),
    "MeshGraph": lambda v, f: gt.MeshGraph(v, f),
    "geodesic_diagrams": lambda v, f: gt.geodesic_diagrams(v, f),
}
builders = pytest.mark.parametrize("build", list(BUILDERS.values()), ids=list(BUILDERS))


@pytest.fixture(scope="module")
def graph() -> gt.MeshGraph:
    return gt.MeshGraph(V, F)


# -- vertices ----------------------------------------------------------------------------
@builders
def test_vertices_1d(build):
    with pytest.raises(ValueError, match=r"vertices must have shape \(n, 3\), got shape \(12,\)"):
        build(V.ravel(), F)


@builders
def test_vertices_two_columns(build):
    with pytest.raises(ValueError, match=r"vertices must have shape \(n, 3\), got shape \(4, 2\)$"):
        build(V[:, :2], F)


@builders
def test_vertices_transposed(build):
    with pytest.raises(ValueError, match=r"got shape \(3, 4\) \(did you mean to transpose\?\)"):
        build(V.T, F)


@builders
def test_vertices_3d(build):
    with pytest.raises(ValueError, match=r"vertices must have shape \(n, 3\), got shape \(4, 3, 1\)"):
        build(V[:, :, None], F)


@builders
def test_vertices_nan(build):
    v = V.copy()
    v[2, 1] = np.nan
    with pytest.raises(ValueError, match=r"vertices must be finite, but vertex 2 is \[0.0, nan, 0.0\] \(1 non-finite"):
        build(v, F)


@builders
def test_vertices_inf(build):
    v = V.copy()
    v[3, 0] = -np.inf
    v[1, 2] = np.inf
    with pytest.raises(ValueError, match=r"vertices must be finite, but vertex 1 is .*\(2 non-finite vertices"):
        build(v, F)


@builders
def test_vertices_empty(build):
    with pytest.raises(ValueError, match="vertices is empty: a mesh needs at least one vertex"):
        build(np.empty((0, 3)), F)


@builders
def test_vertices_string(build):
    with pytest.raises(TypeError, match=r"vertices must be an \(n, 3\) array of floats, got str"):
        build("mesh.off", F)


@builders
def test_vertices_none(build):
    with pytest.raises(TypeError, match=r"vertices must be an \(n, 3\) array of floats, got NoneType"):
        build(None, F)


@builders
def test_vertices_ragged(build):
    with pytest.raises(TypeError, match=r"vertices must be an \(n, 3\) array of floats"):
        build([[0, 0, 0], [1, 0], [0, 1, 0], [0, 0, 1]], F)


@builders
def test_vertices_text(build):
    with pytest.raises(TypeError, match=r"vertices must be an \(n, 3\) array of floats, got an array .*dtype <U1"):
        build(np.full((4, 3), "a"), F)


@builders
def test_vertices_complex(build):
    with pytest.raises(TypeError, match=r"vertices must be an \(n, 3\) array of floats.*complex"):
        build(V + 1j, F)


@builders
def test_vertices_boolean(build):
    with pytest.raises(TypeError, match="vertices must be an .* got booleans"):
        build(V.astype(bool), F)


# -- the valid range of coordinates (|x| <= 1e40, extent 0 or >= 1e-40) ----------------------
@builders
@pytest.mark.parametrize("scale", [1e155, 1e200, -1e300, np.finfo(np.float64).max])
def test_vertices_too_large(build, scale):
    """Edge lengths overflowed to inf and the H0 sweep then read unreached vertices (exit 139)."""
    v = V.copy()
    v[1, 0] = scale
    with pytest.raises(ValueError, match=r"vertices must have coordinates of magnitude at most 1e\+40, "
                                         r"but vertex 1 is .*\(1 such vertices in all\): rescale the mesh"):
        build(v, F)


@builders
@pytest.mark.parametrize("scale", [1e-200, 1e-41, 5e-324])
def test_vertices_too_small(build, scale):
    """Squared lengths underflowed: every distance was 0, silently."""
    with pytest.raises(ValueError, match=r"vertices span only .* below the smallest supported extent 1e-40.*"
                                         r"multiply it by 2.0\*\*\d+"):
        build(V * scale, F)


def test_vertices_range_is_inclusive():
    above, below = np.nextafter(1e40, np.inf), np.nextafter(1e-40, 0.0)
    for scale in (1e40, -1e40, 1e-40):
        assert gt.MeshGraph(V * scale, F).n_edges == 6
    for bad in (V * above, V * below):
        with pytest.raises(ValueError, match="rescale the mesh"):
            gt.Mesh(bad, F)
    # all vertices at one point (extent 0) is valid anywhere in range: distances 0
    point = np.full((4, 3), -1e40)
    assert (gt.MeshGraph(point, F).distances() == 0.0).all()


def test_rescale_hint_brings_the_mesh_in_range():
    with pytest.raises(ValueError, match=r"2.0\*\*(\d+)") as info:
        gt.Mesh(V * 1e-200, F)
    k = int(re.search(r"2.0\*\*(\d+)", str(info.value)).group(1))
    assert gt.MeshGraph(V * 1e-200 * 2.0**k, F).distances([0])[0, 1] == pytest.approx(1e-200 * 2.0**k)


@pytest.mark.parametrize(
    "v, match",
    [(V * 1e200, "vertex 1 has a coordinate of magnitude above 1e40"),
     (V * np.nextafter(1e40, np.inf), "vertex 1 has a coordinate of magnitude above 1e40"),
     (V * 1e-200, "the vertices span less than 1e-40"),
     (V * np.nextafter(1e-40, 0.0), "the vertices span less than 1e-40"),
     (np.where(V == 1, np.nan, V), "vertex 1 has a non-finite coordinate")],
)
def test_core_checks_the_range_too(v, match):
    """The C++ builder refuses what the Python check refuses (same bounds), with ValueError."""
    with pytest.raises(ValueError, match=match):
        _core.Graph(np.ascontiguousarray(v), F, True)
    assert _core.Graph(V * 1e40, F, True).n_edges == 6
    assert _core.Graph(V * 1e-40, F, True).n_edges == 6


# -- faces -----------------------------------------------------------------------------------
@builders
def test_faces_quads(build):
    with pytest.raises(ValueError, match=r"faces must have shape \(m, 3\) \(triangles\), got shape \(1, 4\)"):
        build(V, [[0, 1, 2, 3]])


@builders
def test_faces_1d(build):
    with pytest.raises(ValueError, match=r"faces must have shape \(m, 3\) \(triangles\), got shape \(12,\)"):
        build(V, F.ravel())


@builders
def test_faces_transposed(build):
    with pytest.raises(ValueError, match=r"got shape \(3, 4\) \(did you mean to transpose\?\)"):
        build(V, F.T)


@builders
def test_faces_non_integer(build):
    with pytest.raises(TypeError, match=r"faces must hold integer vertex indices, got non-integer values \(dtype float64\)"):
        build(V, F + 0.5)


@builders
def test_faces_nan(build):
    f = F.astype(float)
    f[0, 0] = np.nan
    with pytest.raises(TypeError, match="faces must hold integer vertex indices, got non-integer"):
        build(V, f)


@builders
def test_faces_negative(build):
    f = F.copy()
    f[2, 1] = -1
    with pytest.raises(ValueError, match=r"faces must hold vertex indices >= 0, but face 2 is \[0, -1, 3\]"):
        build(V, f)


@builders
def test_faces_out_of_range(build):
    rng = np.random.default_rng(0)
    v = rng.normal(size=(5000, 3))
    f = rng.integers(0, 5000, size=(100, 3))
    f[37] = [1, 5012, 2]
    with pytest.raises(ValueError, match=r"faces refer to vertex 5012 but the mesh has 5000 vertices \(valid indices are 0\.\.4999"):
        build(v, f)


@builders
def test_faces_one_based(build):
    with pytest.raises(ValueError, match=r"refer to vertex 4 but the mesh has 4 vertices.*are the faces 1-based\?"):
        build(V, F + 1)


@builders
def test_faces_empty(build):
    with pytest.raises(ValueError, match="faces is empty: a mesh needs at least one triangle"):
        build(V, np.empty((0, 3), dtype=np.int64))


@builders
def test_faces_empty_list(build):
    with pytest.raises(ValueError, match=r"faces must have shape \(m, 3\) \(triangles\), got shape \(0,\)"):
        build(V, [])


@builders
def test_faces_string(build):
    with pytest.raises(TypeError, match=r"faces must be an \(m, 3\) array of integers, got str"):
        build(V, "faces")


@builders
def test_faces_text_array(build):
    with pytest.raises(TypeError, match=r"faces must be an \(m, 3\) array of integers, got an array"):
        build(V, F.astype(str))


@builders
def test_faces_boolean(build):
    with pytest.raises(TypeError, match=r"faces must be an \(m, 3\) array of integers, got an array .*bool"):
        build(V, F.astype(bool))


@builders
def test_faces_too_large(build):
    f = F.astype(np.uint64)
    f[0, 0] = np.iinfo(np.uint64).max
    with pytest.raises(ValueError, match="faces holds indices too large for int64"):
        build(V, f)


def test_faces_missing():
    with pytest.raises(TypeError, match=r"faces must be an \(m, 3\) array of integers, got NoneType"):
        gt.Mesh(V, None)
    with pytest.raises(TypeError, match="mesh must be a geodesic_tda.Mesh, a trimesh.Trimesh, a path"):
        gt.MeshGraph(V)  # vertices alone are not a mesh


def test_mesh_of_wrong_type():
    with pytest.raises(TypeError, match="mesh must be a geodesic_tda.Mesh.*got int"):
        gt.MeshGraph(42)
    with pytest.raises(FileNotFoundError, match="mesh file not found.*no_such.off"):
        gt.MeshGraph("no_such.off")


def test_reorder_not_bool():
    with pytest.raises(TypeError, match="reorder must be True or False, got 'yes'"):
        gt.MeshGraph(V, F, reorder="yes")


# -- basepoints -----------------------------------------------------------------------------
QUERIES = {
    "diagrams": lambda g, bp: g.diagrams(bp),
    "distances": lambda g, bp: g.distances(bp),
    "iter_diagrams": lambda g, bp: next(g.iter_diagrams(bp)),
    "geodesic_diagrams": lambda g, bp: gt.geodesic_diagrams(V, F, basepoints=bp),
}
queries = pytest.mark.parametrize("query", list(QUERIES.values()), ids=list(QUERIES))


@queries
def test_basepoint_too_large(graph, query):
    with pytest.raises(IndexError, match=r"basepoints must be in 0\.\.3 \(the mesh has 4 vertices\), got 4$"):
        query(graph, [0, 4])


@queries
def test_basepoint_negative(graph, query):
    with pytest.raises(IndexError, match=r"basepoints must be in 0\.\.3 \(the mesh has 4 vertices\), got -1$"):
        query(graph, [-1])


@queries
def test_basepoint_scalar_out_of_range(graph, query):
    with pytest.raises(IndexError, match="got 10$"):
        query(graph, 10)


@queries
def test_basepoint_non_integer(graph, query):
    with pytest.raises(TypeError, match="basepoints must be integer vertex indices, got an array .*float64"):
        query(graph, [0, 1.5])


@queries
def test_basepoint_nan(graph, query):
    with pytest.raises(TypeError, match="basepoints must be integer vertex indices"):
        query(graph, [np.nan])


@queries
def test_basepoints_empty(graph, query):
    with pytest.raises(ValueError, match="basepoints is empty: give at least one vertex index, or None for all"):
        query(graph, [])


@queries
def test_basepoints_empty_int_array(graph, query):
    with pytest.raises(ValueError, match="basepoints is empty"):
        query(graph, np.array([], dtype=np.int64))


@queries
def test_basepoints_2d(graph, query):
    with pytest.raises(ValueError, match=r"basepoints must be 1-D, got shape \(2, 2\)"):
        query(graph, [[0, 1], [2, 3]])


@queries
def test_basepoints_string(graph, query):
    with pytest.raises(TypeError, match="basepoints must be integers, got str '0'"):
        query(graph, "0")


@queries
def test_basepoints_text_array(graph, query):
    with pytest.raises(TypeError, match="basepoints must be integer vertex indices, got an array"):
        query(graph, ["a", "b"])


@queries
def test_basepoints_boolean_mask(graph, query):
    with pytest.raises(TypeError, match=r"basepoints must be vertex indices, got a boolean array \(use np.flatnonzero"):
        query(graph, [True, False, True, False])


@queries
def test_basepoint_bool_scalar(graph, query):
    with pytest.raises(TypeError, match="got a boolean array"):
        query(graph, True)


# -- options ----------------------------------------------------------------------------------
OPTION_QUERIES = {
    "diagrams": lambda g, **kw: g.diagrams([0], **kw),
    "iter_diagrams": lambda g, **kw: next(g.iter_diagrams([0], **kw)),
    "geodesic_diagrams": lambda g, **kw: gt.geodesic_diagrams(V, F, basepoints=[0], **kw),
}
option_queries = pytest.mark.parametrize("query", list(OPTION_QUERIES.values()), ids=list(OPTION_QUERIES))


@option_queries
@pytest.mark.parametrize("value", ["none", "INF", "", None, 0])
def test_unknown_essential(graph, query, value):
    with pytest.raises(ValueError, match=r"essential must be one of 'inf', 'drop', 'finite', got " + re.escape(repr(value))):
        query(graph, essential=value)


@option_queries
def test_negative_min_persistence(graph, query):
    with pytest.raises(ValueError, match="min_persistence must be a finite number >= 0, got -0.1"):
        query(graph, min_persistence=-0.1)


@option_queries
@pytest.mark.parametrize("value", [np.nan, np.inf])
def test_non_finite_min_persistence(graph, query, value):
    with pytest.raises(ValueError, match=f"min_persistence must be a finite number >= 0, got {value}"):
        query(graph, min_persistence=value)


@option_queries
@pytest.mark.parametrize("value", ["0.1", None, True, [0.1]])
def test_min_persistence_wrong_type(graph, query, value):
    with pytest.raises(TypeError, match="min_persistence must be a number >= 0, got"):
        query(graph, min_persistence=value)


@option_queries
def test_n_threads_zero(graph, query):
    with pytest.raises(ValueError, match=r"n_threads must be >= 1, or -1/None for all cores, got 0"):
        query(graph, n_threads=0)


@option_queries
def test_n_threads_negative(graph, query):
    with pytest.raises(ValueError, match="n_threads must be >= 1, or -1/None for all cores, got -3"):
        query(graph, n_threads=-3)


@option_queries
@pytest.mark.parametrize("value", [2.0, "2", True])
def test_n_threads_wrong_type(graph, query, value):
    with pytest.raises(TypeError, match="n_threads must be an int >= 1, or -1/None for all cores, got"):
        query(graph, n_threads=value)


def test_distances_n_threads(graph):
    with pytest.raises(ValueError, match="n_threads must be >= 1"):
        graph.distances([0], n_threads=0)
    with pytest.raises(TypeError, match="n_threads must be an int"):
        graph.distances([0], n_threads=1.5)


@option_queries
def test_max_pairs_zero(graph, query):
    with pytest.raises(ValueError, match="max_pairs must be >= 1, got 0"):
        query(graph, max_pairs=0)


@option_queries
def test_max_pairs_wrong_type(graph, query):
    with pytest.raises(TypeError, match="max_pairs must be an int >= 1, got float 2.5"):
        query(graph, max_pairs=2.5)


def test_chunk_size(graph):
    with pytest.raises(ValueError, match="chunk_size must be >= 1, got 0"):
        next(graph.iter_diagrams(chunk_size=0))
    with pytest.raises(TypeError, match="chunk_size must be an int >= 1"):
        next(graph.iter_diagrams(chunk_size="big"))


def test_unknown_keyword(graph):
    with pytest.raises(TypeError, match="essentials"):
        graph.diagrams([0], essentials="inf")


def test_numpy_scalars_are_accepted(graph):
    d = graph.diagrams(
        np.array([0, 1], dtype=np.int32), n_threads=np.int64(2), min_persistence=np.float32(0.0)
    )
    assert d == graph.diagrams([0, 1])


# -- the C++ core re-checks (second line of defence: an exception, never a crash) ---------------
def test_core_rechecks_faces():
    with pytest.raises(IndexError, match="refers to vertex 9 but the mesh has 4 vertices"):
        _core.Graph(V, np.array([[0, 1, 9]], dtype=np.int64), True)
    with pytest.raises(IndexError, match="refers to vertex -1"):
        _core.Graph(V, np.array([[0, 1, -1]], dtype=np.int64), True)
    with pytest.raises(ValueError, match=r"vertices must have shape \(n, 3\)"):
        _core.Graph(V[:, :2].copy(), F, True)
    v = V.copy()
    v[0, 2] = np.nan
    with pytest.raises(ValueError, match="non-finite"):
        _core.Graph(v, F, True)


def test_core_rechecks_queries():
    g = _core.Graph(V, F, True)
    for bp in ([4], [-1]):
        with pytest.raises(IndexError, match="out of range for a mesh with 4 vertices"):
            g.diagrams(np.array(bp, dtype=np.int64), 1, "inf", 0.0, -1)
        with pytest.raises(IndexError, match="out of range for a mesh with 4 vertices"):
            g.distances(np.array(bp, dtype=np.int64), 1)
    with pytest.raises(ValueError, match="essential must be"):
        g.diagrams(np.array([0], dtype=np.int64), 1, "bogus", 0.0, -1)
    with pytest.raises(ValueError, match="min_persistence must be >= 0"):
        g.diagrams(np.array([0], dtype=np.int64), 1, "inf", -1.0, -1)


# -- the validators themselves --------------------------------------------------------------
def test_validators_return_converted_copies():
    from geodesic_tda import _validation as val

    v = val.as_vertices(np.asfortranarray(V.astype(np.float32)))
    assert v.dtype == np.float64 and v.flags.c_contiguous
    f = val.as_faces(F.astype(np.int32)[:, ::-1], 4)
    assert f.dtype == np.int64 and f.flags.c_contiguous
    assert val.as_basepoints(None, 3).tolist() == [0, 1, 2]
    assert val.as_basepoints(np.int16(2), 3).tolist() == [2]
    assert val.as_basepoints([2.0], 3).dtype == np.int64
    assert val.as_n_threads(None) >= 1 and val.as_n_threads(-1) == val.as_n_threads(None)
    assert val.as_n_threads(3) == 3
    assert val.as_choice("drop", ("inf", "drop"), "essential") == "drop"
    assert val.as_nonnegative_float(np.float32(0.5), "x") == 0.5
    assert val.as_positive_int(np.int8(3), "x") == 3
