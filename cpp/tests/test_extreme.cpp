// The core on extreme coordinates, meant to run under ASan + UBSan (.ci/run).
//
// build_mesh_graph accepts exactly the valid range of graph.hpp (|x| <= 1e40;
// vertices that do not all coincide span >= 1e-40) and throws
// std::invalid_argument outside it. Inside, at both ends, results are the
// unit-scale ones scaled by a power of two bit for bit; and a fuzz of small
// meshes whose coordinates mix extreme values (0, subnormals, 1e-300, the
// bounds and their neighbours, 1e155, DBL_MAX, inf, NaN) either throws
// invalid_argument (exactly when the test's own range predicate says so) or
// gives distances within 1e-12 of the extent of a Bellman-Ford reference (on
// hypot lengths) and diagrams with finite births, birth < death <= 0, one
// essential class per basepoint whose birth is minus the largest distance.
#include <algorithm>
#include <cfloat>
#include <cmath>
#include <cstdio>
#include <limits>
#include <numeric>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include "check.hpp"
#include "geodesic_tda/graph.hpp"
#include "geodesic_tda/persistence.hpp"

namespace {

const double kInf = std::numeric_limits<double>::infinity();

struct Soup {
    std::vector<double> v;
    std::vector<int64_t> f;
    int64_t n() const { return static_cast<int64_t>(v.size() / 3); }
    int64_t m() const { return static_cast<int64_t>(f.size() / 3); }
};

// The specification of the valid range, written out independently of graph.cpp.
bool in_range(const std::vector<double>& v) {
    for (double x : v)
        if (!(x >= -1e40 && x <= 1e40)) return false;
    double extent = 0.0;
    for (int axis = 0; axis < 3; ++axis) {
        double lo = v[axis], hi = v[axis];
        for (size_t i = axis; i < v.size(); i += 3) lo = std::min(lo, v[i]), hi = std::max(hi, v[i]);
        extent = std::max(extent, hi - lo);
    }
    return extent == 0.0 || extent >= 1e-40;
}

double extent_of(const std::vector<double>& v) {
    double extent = 0.0;
    for (int axis = 0; axis < 3; ++axis) {
        double lo = v[axis], hi = v[axis];
        for (size_t i = axis; i < v.size(); i += 3) lo = std::min(lo, v[i]), hi = std::max(hi, v[i]);
        extent = std::max(extent, hi - lo);
    }
    return extent;
}

bool build_throws(const Soup& s) {
    return gtda_test::throws<std::invalid_argument>(
        [&] { gtda::build_mesh_graph(s.v.data(), s.n(), s.f.data(), s.m(), true); });
}

Soup tetrahedron(double scale) {
    return Soup{{0, 0, 0, scale, 0, 0, 0, scale, 0, 0, 0, scale}, {0, 1, 2, 0, 1, 3, 0, 2, 3, 1, 2, 3}};
}

// Bellman-Ford from every vertex over the distinct face edges, lengths by hypot
// (no intermediate overflow or underflow): the reference distances.
std::vector<double> reference_distances(const Soup& s) {
    const int64_t n = s.n();
    std::vector<double> d(static_cast<size_t>(n * n), kInf);
    for (int64_t src = 0; src < n; ++src) {
        double* row = &d[static_cast<size_t>(src * n)];
        row[src] = 0.0;
        for (int64_t round = 0; round < n; ++round) {
            bool changed = false;
            for (int64_t j = 0; j < s.m(); ++j)
                for (int k = 0; k < 3; ++k) {
                    const int64_t a = s.f[3 * j + k], b = s.f[3 * j + (k + 1) % 3];
                    if (a == b) continue;
                    const double w = std::hypot(s.v[3 * a] - s.v[3 * b], s.v[3 * a + 1] - s.v[3 * b + 1],
                                                s.v[3 * a + 2] - s.v[3 * b + 2]);
                    if (row[a] + w < row[b]) row[b] = row[a] + w, changed = true;
                    if (row[b] + w < row[a]) row[a] = row[b] + w, changed = true;
                }
            if (!changed) break;
        }
    }
    return d;
}

// -- the bounds --------------------------------------------------------------------------
void test_bounds() {
    const double above = std::nextafter(1e40, kInf), below = std::nextafter(1e-40, 0.0);
    CHECK(!build_throws(tetrahedron(1e40)), "coordinates at 1e40 are valid");
    CHECK(!build_throws(tetrahedron(-1e40)), "coordinates at -1e40 are valid");
    CHECK(build_throws(tetrahedron(above)), "a coordinate just above 1e40");
    CHECK(build_throws(tetrahedron(-above)), "a coordinate just below -1e40");
    CHECK(!build_throws(tetrahedron(1e-40)), "an extent of 1e-40 is valid");
    CHECK(build_throws(tetrahedron(below)), "an extent just below 1e-40");
    // the cases: edge lengths overflow (a crash before), or underflow to 0
    for (double s : {1e155, 1e200, DBL_MAX, -DBL_MAX, 1e-200, DBL_MIN, DBL_TRUE_MIN, kInf, -kInf})
    {
        char name[64];
        std::snprintf(name, sizeof name, "tetrahedron of scale %g", s);
        CHECK(build_throws(tetrahedron(s)), name);
    }
    CHECK(build_throws(tetrahedron(std::nan(""))), "NaN coordinates");
    // a tiny tetrahedron moved to 1e10 rounds to one point (1e10 + 1e-30 == 1e10): extent 0
    Soup offset = tetrahedron(1e-30);
    for (double& x : offset.v) x += 1e10;
    CHECK(!build_throws(offset), "coincident after rounding: extent 0 is valid");
    // all vertices at one point (extent 0) anywhere in range: valid, distances 0
    Soup point = tetrahedron(0.0);
    for (double& x : point.v) x = -1e40;
    CHECK(!build_throws(point), "one point at -1e40");
    gtda::MeshGraph g = gtda::build_mesh_graph(point.v.data(), 4, point.f.data(), 4, true);
    std::vector<double> dist(16, -1.0);
    gtda::compute_distances(g, {0, 1, 2, 3}, dist.data(), 1);
    CHECK(std::all_of(dist.begin(), dist.end(), [](double x) { return x == 0.0; }), "coincident: all 0");
    // the message names the vertex
    Soup bad = tetrahedron(1.0);
    bad.v[7] = 1e41;
    std::string what;
    try {
        gtda::build_mesh_graph(bad.v.data(), 4, bad.f.data(), 4, true);
    } catch (const std::invalid_argument& e) {
        what = e.what();
    }
    CHECK(what.find("vertex 2") != std::string::npos && what.find("1e40") != std::string::npos,
          "message: " + what);
}

// -- both ends of the range: the unit results scaled by 2^k, bit for bit ------------------
void test_scaling_is_exact() {
    std::mt19937_64 rng(2024);
    std::uniform_real_distribution<double> coord(-1.0, 1.0);
    for (int trial = 0; trial < 20; ++trial) {
        const int n = 4 + static_cast<int>(rng() % 30);
        Soup s;
        for (int i = 0; i < 3 * n; ++i) s.v.push_back(coord(rng));
        std::uniform_int_distribution<int> pick(0, n - 1);
        for (int j = 0; j < 2 * n; ++j) s.f.insert(s.f.end(), {pick(rng), pick(rng), pick(rng)});
        std::vector<int64_t> bps(static_cast<size_t>(n));
        std::iota(bps.begin(), bps.end(), 0);
        const gtda::MeshGraph g0 = gtda::build_mesh_graph(s.v.data(), n, s.f.data(), s.m(), true);
        std::vector<double> d0(static_cast<size_t>(n) * n);
        gtda::compute_distances(g0, bps, d0.data(), 1);
        const gtda::DiagramBatch b0 = gtda::compute_diagrams(g0, bps, gtda::DiagramOptions{}, 2);
        // 2^132 ~ 5.4e39 (|x| < 1e40), 2^-131 ~ 3.7e-40 (extent > 1e-40 for extent >= 0.3)
        if (extent_of(s.v) < 0.3) continue;
        for (int k : {132, -131, 60, -60}) {
            Soup t = s;
            for (double& x : t.v) x = std::ldexp(x, k);
            const gtda::MeshGraph g = gtda::build_mesh_graph(t.v.data(), n, t.f.data(), t.m(), true);
            std::vector<double> d(d0.size());
            gtda::compute_distances(g, bps, d.data(), 2);
            bool same = true;
            for (size_t i = 0; i < d.size(); ++i) same &= d[i] == std::ldexp(d0[i], k);
            CHECK(same, "distances scale exactly, k=" + std::to_string(k));
            const gtda::DiagramBatch b = gtda::compute_diagrams(g, bps, gtda::DiagramOptions{}, 1);
            same = b.offsets == b0.offsets && b.pairs.size() == b0.pairs.size();
            for (size_t i = 0; same && i < b.pairs.size(); ++i) same &= b.pairs[i] == std::ldexp(b0.pairs[i], k);
            CHECK(same, "diagrams scale exactly, k=" + std::to_string(k));
        }
    }
}

// -- the fuzz ---------------------------------------------------------------------------
double extreme_value(std::mt19937_64& rng) {
    static const double pool[] = {0.0,
                                  -0.0,
                                  DBL_TRUE_MIN,
                                  DBL_MIN,
                                  1e-300,
                                  1e-200,
                                  1e-41,
                                  std::nextafter(1e-40, 0.0),
                                  1e-40,
                                  1e-20,
                                  1.0,
                                  1e20,
                                  1e40,
                                  std::nextafter(1e40, kInf),
                                  1e41,
                                  1e155,
                                  1e200,
                                  DBL_MAX,
                                  kInf,
                                  std::numeric_limits<double>::quiet_NaN()};
    const size_t n_pool = sizeof(pool) / sizeof(pool[0]);
    const uint64_t r = rng();
    const double sign = (r & 1) ? -1.0 : 1.0;
    if ((r >> 1) % 3 == 0) return sign * pool[(r >> 3) % n_pool];
    // or a random mantissa at a random decimal exponent in [-330, 320]
    std::uniform_real_distribution<double> mant(1.0, 10.0);
    const int e = static_cast<int>((r >> 8) % 651) - 330;
    return sign * mant(rng) * std::pow(10.0, e);
}

int fuzz_checked = 0, fuzz_rejected = 0;

void fuzz_one(std::mt19937_64& rng, int trial) {
    const int n = 3 + static_cast<int>(rng() % 10);
    Soup s;
    // a base scale for the mesh, then a few extreme coordinates on top
    const double scale = std::pow(10.0, static_cast<int>(rng() % 101) - 50);
    std::uniform_real_distribution<double> coord(-1.0, 1.0);
    for (int i = 0; i < 3 * n; ++i)  // about one extreme coordinate a mesh
        s.v.push_back(rng() % (3 * n) == 0 ? extreme_value(rng) : scale * coord(rng));
    if (trial % 7 == 0)  // a mesh of one point, or nearly
        for (int i = 3; i < 3 * n; ++i) s.v[i] = s.v[i % 3] + ((rng() % 3 == 0) ? extreme_value(rng) : 0.0);
    std::uniform_int_distribution<int> pick(0, n - 1);
    const int m = 1 + static_cast<int>(rng() % (2 * n));
    for (int j = 0; j < m; ++j) s.f.insert(s.f.end(), {pick(rng), pick(rng), pick(rng)});
    const bool valid = in_range(s.v);
    const std::string where = "fuzz trial " + std::to_string(trial);
    gtda::MeshGraph g;
    try {
        g = gtda::build_mesh_graph(s.v.data(), n, s.f.data(), m, trial % 2 == 0);
    } catch (const std::invalid_argument&) {
        CHECK(!valid, where + ": a valid mesh was refused");
        ++fuzz_rejected;
        return;
    }
    CHECK(valid, where + ": an invalid mesh was accepted");  // then queried all the same
    fuzz_checked += valid;
    for (double w : g.w) CHECK(std::isfinite(w) && w >= 0.0, where + ": edge weight " + std::to_string(w));
    std::vector<int64_t> bps(static_cast<size_t>(n));
    std::iota(bps.begin(), bps.end(), 0);
    std::vector<double> dist(static_cast<size_t>(n) * n);
    gtda::compute_distances(g, bps, dist.data(), 1 + trial % 2);
    const std::vector<double> ref = reference_distances(s);
    const double tol = 1e-12 * extent_of(s.v);
    for (size_t i = 0; i < dist.size(); ++i) {
        const bool ok = ref[i] == kInf ? dist[i] == kInf : std::fabs(dist[i] - ref[i]) <= tol;
        CHECK(ok, where + ": distance " + std::to_string(dist[i]) + " vs " + std::to_string(ref[i]));
        if (!ok) break;
    }
    const std::vector<double> levels{0.0, 0.5, 1.0};
    std::vector<double> prof(static_cast<size_t>(n) * 4);
    for (gtda::Essential e : {gtda::Essential::Inf, gtda::Essential::Drop, gtda::Essential::Finite}) {
        gtda::DiagramOptions opt;
        opt.essential = e;
        const gtda::DiagramBatch b = gtda::compute_diagrams(g, bps, opt, 1 + trial % 3, &levels, prof.data());
        CHECK(b.offsets.size() == bps.size() + 1, where + ": offsets");
        for (int x = 0; x < n; ++x) {
            double far = 0.0;
            for (int v = 0; v < n; ++v)
                if (dist[static_cast<size_t>(x) * n + v] < kInf) far = std::max(far, dist[static_cast<size_t>(x) * n + v]);
            int n_essential = 0;
            for (int64_t p = b.offsets[x]; p < b.offsets[x + 1]; ++p) {
                const double birth = b.pairs[2 * p], death = b.pairs[2 * p + 1];
                CHECK(std::isfinite(birth) && -far <= birth && birth < death, where + ": pair");
                if (death == kInf) {
                    ++n_essential;
                    CHECK(birth == -far, where + ": essential birth");
                } else {
                    CHECK(death <= 0.0, where + ": death <= 0");
                }
            }
            CHECK(n_essential == (e == gtda::Essential::Inf ? 1 : 0), where + ": essential count");
            CHECK(prof[static_cast<size_t>(x) * 4 + 2] == far, where + ": profile maximum");
            for (int l = 0; l < 4; ++l)
                CHECK(std::isfinite(prof[static_cast<size_t>(x) * 4 + l]), where + ": profile finite");
        }
    }
}

void test_fuzz() {
    std::mt19937_64 rng(17);
    for (int trial = 0; trial < 4000; ++trial) fuzz_one(rng, trial);
    std::printf("fuzz: %d meshes in range checked, %d out of range refused\n", fuzz_checked, fuzz_rejected);
    CHECK(fuzz_checked > 500 && fuzz_rejected > 500, "the fuzz covers both sides");
}

}  // namespace

int main() {
    test_bounds();
    test_scaling_is_exact();
    test_fuzz();
    return gtda_test::summary();
}
