// Fast marching (fmm.hpp) on its own, independent of Python.
//
// References: the Euclidean distance on flat meshes (the update is exact for
// a point source there), the graph metric as an upper bound, and a
// Kruskal-style H0 (every vertex and edge sorted by filtration value,
// union-find with the elder rule) fed the fast-marching values. Properties:
// accepted values never decrease, results do not change by a bit with the
// thread count or the order of vertices, faces and a face's corners.
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <limits>
#include <numeric>
#include <random>
#include <string>
#include <vector>

#include "check.hpp"
#include "geodesic_tda/dijkstra.hpp"
#include "geodesic_tda/fmm.hpp"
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

gtda::MeshGraph fmm_graph(const Soup& s, bool reorder = true) {
    gtda::MeshGraph g = gtda::build_mesh_graph(s.v.data(), s.n(), s.f.data(), s.m(), reorder);
    gtda::enable_fmm(g, s.v.data(), s.f.data(), s.m());
    return g;
}

std::vector<double> distances(const gtda::MeshGraph& g, const std::vector<int64_t>& bps, int threads = 1) {
    std::vector<double> d(bps.size() * static_cast<size_t>(g.n));
    gtda::compute_distances(g, bps, d.data(), threads);
    return d;
}

std::vector<int64_t> all_vertices(int64_t n) {
    std::vector<int64_t> b(static_cast<size_t>(n));
    std::iota(b.begin(), b.end(), 0);
    return b;
}

// An nx x ny grid of unit squares in the plane z = 0 (or bent into a
// half-cylinder), each cut along a diagonal chosen at random, the interior
// points moved by up to `jitter` of a cell.
Soup grid(int nx, int ny, double jitter, std::mt19937_64& rng) {
    Soup s;
    std::uniform_real_distribution<double> noise(-jitter, jitter);
    std::bernoulli_distribution flip(0.5);
    for (int j = 0; j < ny; ++j)
        for (int i = 0; i < nx; ++i) {
            const bool inside = i > 0 && j > 0 && i < nx - 1 && j < ny - 1;
            s.v.insert(s.v.end(), {i + (inside ? noise(rng) : 0.0), j + (inside ? noise(rng) : 0.0), 0.0});
        }
    for (int j = 0; j + 1 < ny; ++j)
        for (int i = 0; i + 1 < nx; ++i) {
            const int64_t a = j * nx + i, b = a + 1, c = a + nx, d = c + 1;
            if (flip(rng))
                s.f.insert(s.f.end(), {a, b, d, a, d, c});
            else
                s.f.insert(s.f.end(), {a, b, c, b, d, c});
        }
    return s;
}

Soup random_soup(std::mt19937_64& rng, int n, int m) {
    Soup s;
    std::uniform_real_distribution<double> coord(-1.0, 1.0);
    std::uniform_int_distribution<int> pick(0, n - 1);
    for (int i = 0; i < 3 * n; ++i) s.v.push_back(coord(rng));
    for (int j = 0; j < m; ++j) s.f.insert(s.f.end(), {pick(rng), pick(rng), pick(rng)});  // repeats too
    return s;
}

// A closed, bumpy sphere: an octahedron subdivided k times, pushed out to
// radii that vary smoothly (so many triangles are obtuse somewhere).
Soup bumpy_sphere(int k, std::mt19937_64& rng) {
    Soup s;
    s.v = {1, 0, 0, -1, 0, 0, 0, 1, 0, 0, -1, 0, 0, 0, 1, 0, 0, -1};
    s.f = {0, 2, 4, 2, 1, 4, 1, 3, 4, 3, 0, 4, 2, 0, 5, 1, 2, 5, 3, 1, 5, 0, 3, 5};
    for (int r = 0; r < k; ++r) {
        std::vector<int64_t> nf;
        std::vector<std::array<int64_t, 3>> mids;  // (a, b, mid), a < b
        auto mid = [&](int64_t a, int64_t b) {
            if (a > b) std::swap(a, b);
            for (const auto& e : mids)
                if (e[0] == a && e[1] == b) return e[2];
            const int64_t id = s.n();
            for (int c = 0; c < 3; ++c) s.v.push_back(0.5 * (s.v[3 * a + c] + s.v[3 * b + c]));
            mids.push_back({a, b, id});
            return id;
        };
        for (int64_t t = 0; t < s.m(); ++t) {
            const int64_t a = s.f[3 * t], b = s.f[3 * t + 1], c = s.f[3 * t + 2];
            const int64_t ab = mid(a, b), bc = mid(b, c), ca = mid(c, a);
            nf.insert(nf.end(), {a, ab, ca, ab, b, bc, ca, bc, c, ab, bc, ca});
        }
        s.f.swap(nf);
    }
    std::uniform_real_distribution<double> jitter(-0.3, 0.3);
    for (int64_t i = 0; i < s.n(); ++i) {
        double* p = &s.v[3 * i];
        const double len = std::sqrt(p[0] * p[0] + p[1] * p[1] + p[2] * p[2]);
        const double r = (1.0 + 0.3 * std::sin(3 * p[0]) * std::cos(2 * p[1])) / len;
        for (int c = 0; c < 3; ++c) p[c] = p[c] * r + jitter(rng) / (1 << k);
    }
    return s;
}

// Kruskal-style H0 of f = -d over the vertices with finite d: the finite
// pairs with positive persistence, sorted, and the essential birth.
std::vector<std::pair<double, double>> reference_h0(const Soup& s, const double* d, double& essential_birth) {
    const int64_t n = s.n();
    struct Simplex {
        double value;
        int64_t a, b;  // b = -1 for a vertex
    };
    std::vector<Simplex> simplices;
    for (int64_t v = 0; v < n; ++v)
        if (std::isfinite(d[v])) simplices.push_back({-d[v], v, -1});
    for (int64_t t = 0; t < s.m(); ++t)
        for (int k = 0; k < 3; ++k) {
            const int64_t a = s.f[3 * t + k], b = s.f[3 * t + (k + 1) % 3];
            if (a != b && std::isfinite(d[a]) && std::isfinite(d[b]))
                simplices.push_back({std::max(-d[a], -d[b]), a, b});
        }
    std::stable_sort(simplices.begin(), simplices.end(), [](const Simplex& x, const Simplex& y) {
        if (x.value != y.value) return x.value < y.value;
        return (x.b < 0) > (y.b < 0);  // vertices before edges of the same value
    });
    std::vector<int64_t> parent(static_cast<size_t>(n), -1);
    std::vector<double> birth(static_cast<size_t>(n), kInf);
    auto find = [&](int64_t x) {
        while (parent[x] != x) x = parent[x];
        return x;
    };
    std::vector<std::pair<double, double>> pairs;
    for (const auto& sx : simplices) {
        if (sx.b < 0) {
            parent[sx.a] = sx.a;
            birth[sx.a] = sx.value;
            continue;
        }
        int64_t ra = find(sx.a), rb = find(sx.b);
        if (ra == rb) continue;
        if (birth[ra] > birth[rb] || (birth[ra] == birth[rb] && ra > rb)) std::swap(ra, rb);  // ra elder
        if (sx.value - birth[rb] > 0) pairs.emplace_back(birth[rb], sx.value);
        parent[rb] = ra;
    }
    essential_birth = kInf;
    for (int64_t v = 0; v < n; ++v)
        if (std::isfinite(d[v])) essential_birth = std::min(essential_birth, -d[v]);
    std::sort(pairs.begin(), pairs.end());
    return pairs;
}

// Everything an fmm run promises, on one mesh: accepted values never
// decrease and end as the distances; no value above the graph metric's;
// diagrams equal to the reference H0 of the same values; profiles read off
// the same run; nothing changes with the thread count.
void check_mesh(const Soup& s, const std::string& what) {
    const gtda::MeshGraph g = fmm_graph(s);
    const gtda::MeshGraph e = gtda::build_mesh_graph(s.v.data(), s.n(), s.f.data(), s.m(), true);
    const std::vector<int64_t> bps = all_vertices(s.n());
    const std::vector<double> d = distances(g, bps), de = distances(e, bps);
    const int64_t n = s.n();
    {
        gtda::DijkstraWorkspace dj(g);
        gtda::FmmRelax relax(*g.fmm);
        bool monotone = true, same = true;
        for (int64_t b = 0; b < n; ++b) {
            dj.run<true>(g, g.inv[static_cast<size_t>(b)], &relax);
            double last = 0.0;
            for (int32_t v : dj.order) {
                monotone = monotone && dj.nodes[static_cast<size_t>(v)].d >= last;
                last = dj.nodes[static_cast<size_t>(v)].d;
                same = same && last == d[static_cast<size_t>(b * n + g.perm[static_cast<size_t>(v)])];
            }
            dj.reset();
        }
        CHECK(monotone, what + ": accepted values decrease");
        CHECK(same, what + ": the fused run's values differ from distances()");
    }
    bool bounded = true, reach = true;
    for (size_t i = 0; i < d.size(); ++i) {
        bounded = bounded && d[i] <= de[i] && d[i] >= 0.0;
        reach = reach && std::isfinite(d[i]) == std::isfinite(de[i]);
    }
    CHECK(bounded, what + ": fmm above the edge-path distance (or negative)");
    CHECK(reach, what + ": fmm reaches other vertices than the graph");

    const gtda::DiagramBatch batch = gtda::compute_diagrams(g, bps, gtda::DiagramOptions{}, 1);
    bool match = true;
    for (int64_t b = 0; b < n && match; ++b) {
        double eb;
        const auto ref = reference_h0(s, d.data() + b * n, eb);
        const int64_t lo = batch.offsets[b], hi = batch.offsets[b + 1];
        match = hi - lo == static_cast<int64_t>(ref.size()) + 1 && batch.pairs[2 * lo] == eb &&
                std::isinf(batch.pairs[2 * lo + 1]);
        std::vector<std::pair<double, double>> got;
        for (int64_t p = lo + 1; p < hi; ++p) got.emplace_back(batch.pairs[2 * p], batch.pairs[2 * p + 1]);
        match = match && got == ref;
        if (!match) std::fprintf(stderr, "  %s: basepoint %lld\n", what.c_str(), static_cast<long long>(b));
    }
    CHECK(match, what + ": diagrams differ from the reference H0 of the fmm values");

    const std::vector<double> levels{0.0, 0.25, 0.5, 0.9, 1.0};
    std::vector<double> prof(bps.size() * 6), fused(bps.size() * 6);
    gtda::compute_distance_profiles(g, bps, levels, prof.data(), 2);
    gtda::compute_diagrams(g, bps, gtda::DiagramOptions{}, 2, &levels, fused.data());
    bool profiles = prof == fused;
    for (int64_t b = 0; b < n; ++b) {
        std::vector<double> row;
        for (int64_t v = 0; v < n; ++v)
            if (std::isfinite(d[b * n + v])) row.push_back(d[b * n + v]);
        std::sort(row.begin(), row.end());
        profiles = profiles && prof[b * 6] == row.front() && prof[b * 6 + 4] == row.back();
    }
    CHECK(profiles, what + ": profiles do not match the fmm values");

    for (int t : {2, 3, 8}) {
        const gtda::DiagramBatch many = gtda::compute_diagrams(g, bps, gtda::DiagramOptions{}, t);
        CHECK(many.pairs == batch.pairs && many.offsets == batch.offsets, what + ": thread count changes diagrams");
        CHECK(distances(g, bps, t) == d, what + ": thread count changes distances");
    }
}

// Relabelled vertices, shuffled faces, rotated and flipped corners, and the
// graph's internal order: the same distances, bit for bit.
void check_order_free(const Soup& s, std::mt19937_64& rng, const std::string& what) {
    const int64_t n = s.n();
    std::vector<int64_t> perm(static_cast<size_t>(n));  // new vertex i is old perm[i]
    std::iota(perm.begin(), perm.end(), 0);
    std::shuffle(perm.begin(), perm.end(), rng);
    std::vector<int64_t> inv(static_cast<size_t>(n));
    for (int64_t i = 0; i < n; ++i) inv[perm[i]] = i;
    Soup t;
    for (int64_t i = 0; i < n; ++i)
        for (int c = 0; c < 3; ++c) t.v.push_back(s.v[3 * perm[i] + c]);
    std::vector<int64_t> order(static_cast<size_t>(s.m()));
    std::iota(order.begin(), order.end(), 0);
    std::shuffle(order.begin(), order.end(), rng);
    std::uniform_int_distribution<int> roll(0, 2);
    std::bernoulli_distribution flip(0.5);
    for (int64_t j : order) {
        std::array<int64_t, 3> c{inv[s.f[3 * j]], inv[s.f[3 * j + 1]], inv[s.f[3 * j + 2]]};
        std::rotate(c.begin(), c.begin() + roll(rng), c.end());
        if (flip(rng)) std::swap(c[1], c[2]);
        t.f.insert(t.f.end(), c.begin(), c.end());
    }
    const std::vector<int64_t> bps = all_vertices(n);
    const std::vector<double> d = distances(fmm_graph(s), bps);
    const std::vector<double> d_kept = distances(fmm_graph(s, false), bps);
    CHECK(d_kept == d, what + ": the internal order changes fmm distances");
    std::vector<int64_t> bps_t(static_cast<size_t>(n));
    for (int64_t i = 0; i < n; ++i) bps_t[i] = inv[i];
    const std::vector<double> dt = distances(fmm_graph(t), bps_t);
    bool same = true;
    for (int64_t b = 0; b < n; ++b)
        for (int64_t v = 0; v < n; ++v) same = same && dt[b * n + inv[v]] == d[b * n + v];
    CHECK(same, what + ": relabelling vertices, reordering faces or their corners changes fmm distances");
}

void test_flat_grids() {
    std::mt19937_64 rng(11);
    for (double jitter : {0.0, 0.15, 0.3}) {
        const Soup s = grid(14, 11, jitter, rng);
        const gtda::MeshGraph g = fmm_graph(s);
        const std::vector<int64_t> bps{0, 7 * 14 + 6, 13 * 1 + 10 * 14};
        const std::vector<double> d = distances(g, bps);
        double worst = 0.0;
        size_t exact = 0, count = 0;
        for (size_t b = 0; b < bps.size(); ++b)
            for (int64_t v = 0; v < s.n(); ++v) {
                const double* p = &s.v[3 * bps[b]];
                const double* q = &s.v[3 * v];
                const double euclid = std::hypot(p[0] - q[0], p[1] - q[1]);
                if (euclid == 0.0) continue;
                const double rel = (d[b * s.n() + v] - euclid) / euclid;
                worst = std::max(worst, std::fabs(rel));
                exact += std::fabs(rel) < 1e-6;  // the geometry is kept in floats
                ++count;
            }
        // a point source in the plane: exact but where an update cannot be
        // causal (a sliver whose flat corner C is nearer the source than the
        // corner across its long side; a few percent at worst)
        CHECK(worst < 0.05, "flat grid: fmm far from Euclidean, jitter " + std::to_string(jitter) + ", worst " +
                                std::to_string(worst));
        CHECK(exact >= count * 9 / 10, "flat grid: fewer than 90% exact, jitter " + std::to_string(jitter) + ": " +
                                           std::to_string(exact) + " of " + std::to_string(count));
        check_mesh(s, "flat grid " + std::to_string(jitter));
        check_order_free(s, rng, "flat grid " + std::to_string(jitter));
    }
}

void test_obtuse_splitting() {
    // an obtuse angle (120 degrees at vertex 2) between two acute fans: split
    // through vertex 3, which lies in its cone across the long edge
    Soup s;
    s.v = {0, 0, 0, 2, 0, 0, 1, 0.3, 0, 1, -1.5, 0, 1, 2, 0};
    s.f = {0, 1, 2, 1, 0, 3, 0, 2, 4, 2, 1, 4};
    const gtda::MeshGraph g = fmm_graph(s);
    CHECK(g.fmm->n_obtuse >= 1 && g.fmm->n_split >= 1, "the obtuse corner is split");
    const std::vector<double> d = distances(g, {3});
    const double euclid = std::hypot(0.0, 0.3 + 1.5);
    CHECK(std::fabs(d[2] - euclid) < 1e-12, "the split corner gets the straight distance, got " + std::to_string(d[2]));
    check_mesh(s, "obtuse fan");
}

void test_curved_and_odd_meshes() {
    std::mt19937_64 rng(5);
    for (int k : {1, 2, 3}) {
        const Soup s = bumpy_sphere(k, rng);
        check_mesh(s, "bumpy sphere " + std::to_string(k));
        check_order_free(s, rng, "bumpy sphere " + std::to_string(k));
    }
    for (int trial = 0; trial < 30; ++trial) {  // random faces: non-manifold, degenerate, repeated
        const Soup s = random_soup(rng, 4 + trial % 17, 3 + trial % 23);
        check_mesh(s, "random soup " + std::to_string(trial));
        check_order_free(s, rng, "random soup " + std::to_string(trial));
    }
    Soup dup = grid(5, 4, 0.2, rng);  // duplicate faces and a zero-length edge
    dup.f.insert(dup.f.end(), dup.f.begin(), dup.f.begin() + 6);
    dup.v.insert(dup.v.end(), dup.v.begin() + 3 * 6, dup.v.begin() + 3 * 7);  // a copy of vertex 6
    dup.f.insert(dup.f.end(), {6, 7, dup.n() - 1});
    check_mesh(dup, "duplicates");
    Soup bare;  // no faces at all
    bare.v = {0, 0, 0, 1, 0, 0};
    check_mesh(bare, "no faces");
}

}  // namespace

int main() {
    test_flat_grids();
    test_obtuse_splitting();
    test_curved_and_odd_meshes();
    return gtda_test::summary();
}
