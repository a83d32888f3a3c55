// The only file that includes pybind11: numpy in, gtda core, numpy out.
//
// Inputs are read with the GIL held, the computation runs with the GIL
// released, and results are moved into capsule-owned numpy arrays (no copy).
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "geodesic_tda/fmm.hpp"
#include "geodesic_tda/graph.hpp"
#include "geodesic_tda/persistence.hpp"
#include "geodesic_tda/shape.hpp"
#include "geodesic_tda/vectorize.hpp"

namespace py = pybind11;
using gtda::MeshGraph;

namespace {

using DoubleArray = py::array_t<double, py::array::c_style | py::array::forcecast>;
using IndexArray = py::array_t<int64_t, py::array::c_style | py::array::forcecast>;

// Moves a vector into a numpy array of the given shape that owns it.
template <class T>
py::array_t<T> to_numpy(std::vector<T>&& v, std::vector<py::ssize_t> shape) {
    auto* heap = new std::vector<T>(std::move(v));
    py::capsule owner(heap, [](void* p) { delete static_cast<std::vector<T>*>(p); });
    return py::array_t<T>(shape, heap->data(), owner);
}

// A view of a vector owned by a shared graph (keeps the graph alive).
template <class T>
py::array_t<T> view_of(const std::shared_ptr<MeshGraph>& g, const std::vector<T>& v,
                        std::vector<py::ssize_t> shape) {
    auto* keep = new std::shared_ptr<MeshGraph>(g);
    py::capsule owner(keep, [](void* p) { delete static_cast<std::shared_ptr<MeshGraph>*>(p); });
    py::array_t<T> a(shape, v.data(), owner);
    py::detail::array_proxy(a.ptr())->flags &= ~py::detail::npy_api::NPY_ARRAY_WRITEABLE_;
    return a;
}

std::vector<int64_t> read_basepoints(const IndexArray& basepoints) {
    if (basepoints.ndim() != 1)
        throw std::invalid_argument("basepoints must be 1-D, got " +
                                    std::to_string(basepoints.ndim()) + " dimensions");
    auto r = basepoints.unchecked<1>();
    std::vector<int64_t> out(static_cast<size_t>(r.shape(0)));
    for (py::ssize_t i = 0; i < r.shape(0); ++i) out[i] = r(i);
    return out;
}

std::vector<double> read_levels(const DoubleArray& levels, const std::string& name) {
    if (levels.ndim() != 1)
        throw std::invalid_argument(name + " must be one-dimensional, got " + std::to_string(levels.ndim()) +
                                    " dimensions");
    return std::vector<double>(levels.data(), levels.data() + levels.size());
}

// Per-vertex weights (n,) of the graph's vertices, or empty for none.
std::vector<double> read_weights(const std::optional<DoubleArray>& weights, const MeshGraph& g) {
    if (!weights) return {};
    if (weights->ndim() != 1 || weights->shape(0) != g.n)
        throw std::invalid_argument("weights must have shape (" + std::to_string(g.n) + ",)");
    return std::vector<double>(weights->data(), weights->data() + weights->size());
}

gtda::Essential parse_essential(const std::string& s) {
    if (s == "inf") return gtda::Essential::Inf;
    if (s == "drop") return gtda::Essential::Drop;
    if (s == "finite") return gtda::Essential::Finite;
    throw std::invalid_argument("essential must be 'inf', 'drop' or 'finite', got '" + s + "'");
}

gtda::Metric parse_metric(const std::string& s) {
    if (s == "graph") return gtda::Metric::Graph;
    if (s == "fmm") return gtda::Metric::Fmm;
    throw std::invalid_argument("metric must be 'graph' or 'fmm', got '" + s + "'");
}

std::shared_ptr<MeshGraph> build(const DoubleArray& vertices, const IndexArray& faces,
                                 bool reorder, const std::string& metric) {
    const gtda::Metric which = parse_metric(metric);
    if (vertices.ndim() != 2 || vertices.shape(1) != 3)
        throw std::invalid_argument("vertices must have shape (n, 3)");
    if (faces.ndim() != 2 || faces.shape(1) != 3)
        throw std::invalid_argument("faces must have shape (m, 3)");
    const double* v = vertices.data();
    const int64_t* f = faces.data();
    const int64_t n = vertices.shape(0), m = faces.shape(0);
    py::gil_scoped_release release;
    auto g = std::make_shared<MeshGraph>(gtda::build_mesh_graph(v, n, f, m, reorder));
    if (which == gtda::Metric::Fmm) gtda::enable_fmm(*g, v, f, m);
    return g;
}

}  // namespace

PYBIND11_MODULE(_core, m) {
    m.doc() = "C++ core of geodesic_tda: mesh edge graph, Dijkstra, H0 persistence.";

    py::class_<MeshGraph, std::shared_ptr<MeshGraph>>(m, "Graph",
                                                      "Edge graph of a triangle mesh (C++).")
        .def(py::init(&build), py::arg("vertices"), py::arg("faces"), py::arg("reorder") = true,
             py::arg("metric") = "graph")
        .def_property_readonly(
            "metric", [](const MeshGraph& g) { return g.metric == gtda::Metric::Fmm ? "fmm" : "graph"; },
            "The metric of every query: 'graph' (edge paths) or 'fmm' (fast marching on the triangles).")
        .def_property_readonly(
            "fmm_obtuse",
            [](const MeshGraph& g) {
                const int64_t obtuse = g.fmm ? g.fmm->n_obtuse : 0, split = g.fmm ? g.fmm->n_split : 0;
                return py::make_tuple(obtuse, split);
            },
            "(obtuse corners, of which split by an unfolded corner) of the fast-marching triangles.")
        .def_property_readonly("n_vertices", [](const MeshGraph& g) { return g.n; })
        .def_property_readonly("n_edges", [](const MeshGraph& g) { return g.n_edges; })
        .def_property_readonly("n_components", [](const MeshGraph& g) { return g.n_components; })
        .def_property_readonly(
            "edges",
            [](const std::shared_ptr<MeshGraph>& g) {
                return view_of(g, g->edges, {static_cast<py::ssize_t>(g->n_edges), 2});
            },
            "(E, 2) int64 edges (i < j) in original vertex indices, sorted.")
        .def_property_readonly(
            "edge_lengths",
            [](const std::shared_ptr<MeshGraph>& g) {
                return view_of(g, g->edge_length, {static_cast<py::ssize_t>(g->n_edges)});
            },
            "(E,) float64 Euclidean edge lengths.")
        .def_property_readonly(
            "component",
            [](const std::shared_ptr<MeshGraph>& g) {
                return view_of(g, g->component, {static_cast<py::ssize_t>(g->n)});
            },
            "(n,) int32 component label of each vertex.")
        .def_property_readonly(
            "permutation",
            [](const std::shared_ptr<MeshGraph>& g) {
                return view_of(g, g->perm, {static_cast<py::ssize_t>(g->n)});
            },
            "(n,) int32 internal order: permutation[k] is the original index of internal vertex k.")
        .def(
            "distances",
            [](const MeshGraph& g, const IndexArray& basepoints, int n_threads) {
                std::vector<int64_t> bp = read_basepoints(basepoints);
                const auto k = static_cast<py::ssize_t>(bp.size());
                py::array_t<double> out({k, static_cast<py::ssize_t>(g.n)});
                double* dst = out.mutable_data();
                {
                    py::gil_scoped_release release;
                    gtda::compute_distances(g, bp, dst, n_threads);
                }
                return out;
            },
            py::arg("basepoints"), py::arg("n_threads") = 1,
            "Geodesic distances, (k, n) float64, inf where unreachable.")
        .def(
            "distance_profiles",
            [](const MeshGraph& g, const IndexArray& basepoints, const DoubleArray& levels, int n_threads,
               const std::optional<DoubleArray>& weights) {
                std::vector<int64_t> bp = read_basepoints(basepoints);
                std::vector<double> lv = read_levels(levels, "levels");
                std::vector<double> w = read_weights(weights, g);
                const auto k = static_cast<py::ssize_t>(bp.size());
                py::array_t<double> out({k, static_cast<py::ssize_t>(lv.size() + 1)});
                double* dst = out.mutable_data();
                {
                    py::gil_scoped_release release;
                    gtda::compute_distance_profiles(g, bp, lv, dst, n_threads, weights ? w.data() : nullptr);
                }
                return out;
            },
            py::arg("basepoints"), py::arg("levels"), py::arg("n_threads") = 1, py::arg("weights") = py::none(),
            "Quantiles of d_x over the reached vertices at `levels`, then their mean: (k, L + 1); with "
            "`weights` (n,), weighted (inverted-cdf quantiles, weighted mean).")
        .def(
            "diagrams",
            [](const MeshGraph& g, const IndexArray& basepoints, int n_threads,
               const std::string& essential, double min_persistence, int64_t max_pairs,
               const std::optional<DoubleArray>& profile_levels, const std::optional<DoubleArray>& profile_weights) {
                std::vector<int64_t> bp = read_basepoints(basepoints);
                std::vector<double> w = read_weights(profile_weights, g);
                gtda::DiagramOptions opt;
                opt.essential = parse_essential(essential);
                opt.min_persistence = min_persistence;
                opt.max_pairs = max_pairs;
                std::vector<double> lv;
                py::array_t<double> profiles;
                double* profile_dst = nullptr;
                if (profile_levels) {
                    lv = read_levels(*profile_levels, "profile_levels");
                    profiles = py::array_t<double>({static_cast<py::ssize_t>(bp.size()),
                                                    static_cast<py::ssize_t>(lv.size() + 1)});
                    profile_dst = profiles.mutable_data();
                }
                gtda::DiagramBatch batch;
                {
                    py::gil_scoped_release release;
                    batch = gtda::compute_diagrams(g, bp, opt, n_threads, profile_levels ? &lv : nullptr,
                                                   profile_dst, profile_weights ? w.data() : nullptr);
                }
                const auto n_pairs = static_cast<py::ssize_t>(batch.pairs.size() / 2);
                const auto k = static_cast<py::ssize_t>(batch.offsets.size());
                py::object pairs = to_numpy(std::move(batch.pairs), {n_pairs, 2});
                py::object offsets = to_numpy(std::move(batch.offsets), {k});
                if (profile_levels) return py::tuple(py::make_tuple(pairs, offsets, profiles));
                return py::tuple(py::make_tuple(pairs, offsets));
            },
            py::arg("basepoints"), py::arg("n_threads") = 1, py::arg("essential") = "inf",
            py::arg("min_persistence") = 0.0, py::arg("max_pairs") = -1,
            py::arg("profile_levels") = py::none(), py::arg("profile_weights") = py::none(),
            "H0 diagrams of -d_x for each basepoint: (pairs (N, 2), offsets (k + 1,)), and with "
            "profile_levels the distance profiles (k, L + 1) of the same Dijkstra runs.");

    // --- vectorizers ---
    // Diagrams travel as flat pairs (N, 2) and offsets (k + 1,); outputs are allocated here,
    // filled with the GIL released.
    auto check_diagrams = [](const DoubleArray& pairs, const IndexArray& offsets) {
        if (pairs.ndim() != 2 || pairs.shape(1) != 2)
            throw std::invalid_argument(
                "pairs must have shape (N, 2), got " + std::to_string(pairs.ndim()) +
                " dimensions" +
                (pairs.ndim() == 2 ? " of shape (" + std::to_string(pairs.shape(0)) + ", " +
                                         std::to_string(pairs.shape(1)) + ")"
                                   : std::string()));
        if (offsets.ndim() != 1 || offsets.shape(0) < 1)
            throw std::invalid_argument("offsets must have shape (k + 1,) with k >= 0");
        const int64_t k = static_cast<int64_t>(offsets.shape(0)) - 1;
        gtda::check_offsets(offsets.data(), k, static_cast<int64_t>(pairs.shape(0)));
        return k;
    };
    auto check_vector = [](const DoubleArray& a, const char* name) {
        if (a.ndim() != 1)
            throw std::invalid_argument(std::string(name) + " must be 1-D, got " +
                                        std::to_string(a.ndim()) + " dimensions");
        return static_cast<int64_t>(a.shape(0));
    };
    m.def(
        "landscapes",
        [=](const DoubleArray& pairs, const IndexArray& offsets, const DoubleArray& grid,
            int64_t num_landscapes, int n_threads) {
            const int64_t k = check_diagrams(pairs, offsets);
            const int64_t R = check_vector(grid, "grid");
            if (num_landscapes < 1)
                throw std::invalid_argument("num_landscapes must be >= 1, got " +
                                            std::to_string(num_landscapes));
            py::array_t<double> out({static_cast<py::ssize_t>(k),
                                     static_cast<py::ssize_t>(num_landscapes * R)});
            double* dst = out.mutable_data();
            {
                py::gil_scoped_release release;
                gtda::landscapes(pairs.data(), offsets.data(), k, grid.data(), R, num_landscapes,
                                 dst, n_threads);
            }
            return out;
        },
        py::arg("pairs"), py::arg("offsets"), py::arg("grid"), py::arg("num_landscapes"),
        py::arg("n_threads") = 1,
        "Landscapes (times sqrt 2) on a non-decreasing grid: (k, num_landscapes * R) float64.");
    m.def(
        "silhouettes",
        [=](const DoubleArray& pairs, const IndexArray& offsets, const DoubleArray& weights,
            const DoubleArray& grid, int n_threads) {
            const int64_t k = check_diagrams(pairs, offsets);
            const int64_t R = check_vector(grid, "grid");
            if (check_vector(weights, "weights") != static_cast<int64_t>(pairs.shape(0)))
                throw std::invalid_argument("weights must have one entry per pair");
            py::array_t<double> out({static_cast<py::ssize_t>(k), static_cast<py::ssize_t>(R)});
            double* dst = out.mutable_data();
            {
                py::gil_scoped_release release;
                gtda::silhouettes(pairs.data(), offsets.data(), k, weights.data(), grid.data(), R,
                                  dst, n_threads);
            }
            return out;
        },
        py::arg("pairs"), py::arg("offsets"), py::arg("weights"), py::arg("grid"),
        py::arg("n_threads") = 1,
        "Weighted silhouettes (times sqrt 2) on a non-decreasing grid: (k, R) float64.");
    m.def(
        "persistence_images",
        [=](const DoubleArray& pairs, const IndexArray& offsets, const DoubleArray& weights,
            const DoubleArray& xs, const DoubleArray& ys, double bandwidth, int n_threads) {
            const int64_t k = check_diagrams(pairs, offsets);
            const int64_t nx = check_vector(xs, "xs"), ny = check_vector(ys, "ys");
            if (check_vector(weights, "weights") != static_cast<int64_t>(pairs.shape(0)))
                throw std::invalid_argument("weights must have one entry per pair");
            py::array_t<double> out(
                {static_cast<py::ssize_t>(k), static_cast<py::ssize_t>(ny * nx)});
            double* dst = out.mutable_data();
            {
                py::gil_scoped_release release;
                gtda::persistence_images(pairs.data(), offsets.data(), k, weights.data(),
                                         xs.data(), nx, ys.data(), ny, bandwidth, dst, n_threads);
            }
            return out;
        },
        py::arg("pairs"), py::arg("offsets"), py::arg("weights"), py::arg("xs"), py::arg("ys"),
        py::arg("bandwidth"), py::arg("n_threads") = 1,
        "Gaussian persistence images in (birth, persistence) coordinates: (k, ny * nx) float64,"
        " rows of persistence ys, columns of birth xs.");

    // --- local shape ---
    m.def(
        "local_shape",
        [](const DoubleArray& queries, const DoubleArray& normals, const DoubleArray& points,
           const DoubleArray& point_normals, const DoubleArray& radii, double cos_cone,
           double facing, double min_dist, int64_t n_nearest, int n_threads) {
            auto check3 = [](const DoubleArray& a, const char* name) {
                if (a.ndim() != 2 || a.shape(1) != 3)
                    throw std::invalid_argument(std::string(name) + " must have shape (n, 3)");
                return static_cast<int64_t>(a.shape(0));
            };
            const int64_t n = check3(queries, "queries"), m = check3(points, "points");
            if (check3(normals, "normals") != n)
                throw std::invalid_argument("normals must have one row per query");
            if (check3(point_normals, "point_normals") != m)
                throw std::invalid_argument("point_normals must have one row per point");
            const std::vector<double> r = read_levels(radii, "radii");
            const int64_t R = static_cast<int64_t>(r.size());
            py::array_t<double> moments({static_cast<py::ssize_t>(n), static_cast<py::ssize_t>(R),
                                         static_cast<py::ssize_t>(10)});
            py::array_t<double> thickness({static_cast<py::ssize_t>(n), static_cast<py::ssize_t>(2)});
            double* mo = moments.mutable_data();
            double* th = thickness.mutable_data();
            {
                py::gil_scoped_release release;
                gtda::local_shape(queries.data(), normals.data(), n, points.data(),
                                  point_normals.data(), m, r.data(), R, cos_cone, facing, min_dist,
                                  n_nearest, mo, th, n_threads);
            }
            return py::make_tuple(moments, thickness);
        },
        py::arg("queries"), py::arg("normals"), py::arg("points"), py::arg("point_normals"),
        py::arg("radii"), py::arg("cos_cone"), py::arg("facing"), py::arg("min_dist"),
        py::arg("n_nearest"), py::arg("n_threads") = 1,
        "Ball moments (n, R, 10) of the samples around each query and inward-cone thickness "
        "(n, 2: nearest, median of the n_nearest nearest; NaN if none).");
}
