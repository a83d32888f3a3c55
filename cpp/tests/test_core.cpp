// C++-level tests of the core, independent of Python.
//
// References: Floyd-Warshall distances, and a Kruskal-style H0 (every vertex
// and edge sorted by filtration value, union-find with the elder rule): an
// algorithm independent of the reverse-Dijkstra-order sweep of the core.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <numeric>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include "check.hpp"
#include "geodesic_tda/dijkstra.hpp"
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

Soup random_soup(std::mt19937_64& rng, int n, int m, bool degenerate) {
    Soup s;
    std::uniform_real_distribution<double> coord(-1.0, 1.0);
    std::uniform_int_distribution<int> pick(0, n - 1);
    for (int i = 0; i < 3 * n; ++i) s.v.push_back(coord(rng));
    for (int j = 0; j < m; ++j) {
        int a = pick(rng), b = pick(rng), c = pick(rng);
        if (!degenerate) {
            while (b == a) b = pick(rng);
            while (c == a || c == b) c = pick(rng);
        }
        s.f.push_back(a);
        s.f.push_back(b);
        s.f.push_back(c);
    }
    return s;
}

// Floyd-Warshall over the distinct face edges, in original indices.
std::vector<double> floyd(const Soup& s) {
    const int64_t n = s.n();
    std::vector<double> d(static_cast<size_t>(n * n), kInf);
    for (int64_t i = 0; i < n; ++i) d[i * n + i] = 0.0;
    for (int64_t j = 0; j < s.m(); ++j) {
        for (int k = 0; k < 3; ++k) {
            int64_t a = s.f[3 * j + k], b = s.f[3 * j + (k + 1) % 3];
            if (a == b) continue;
            double dx = s.v[3 * a] - s.v[3 * b], dy = s.v[3 * a + 1] - s.v[3 * b + 1],
                   dz = s.v[3 * a + 2] - s.v[3 * b + 2];
            double w = std::sqrt(dx * dx + dy * dy + dz * dz);
            d[a * n + b] = std::min(d[a * n + b], w);
            d[b * n + a] = std::min(d[b * n + a], w);
        }
    }
    for (int64_t k = 0; k < n; ++k)
        for (int64_t i = 0; i < n; ++i)
            for (int64_t j = 0; j < n; ++j)
                if (d[i * n + k] + d[k * n + j] < d[i * n + j]) d[i * n + j] = d[i * n + k] + d[k * n + j];
    return d;
}

// Kruskal-style H0 of f = -dist over reachable vertices: finite pairs with
// positive persistence, sorted, and the essential birth.
std::vector<std::pair<double, double>> reference_h0(const Soup& s, const std::vector<double>& dist,
                                                    double& essential_birth) {
    const int64_t n = s.n();
    struct Simplex {
        double value;
        int dim;
        int64_t a, b;
    };
    std::vector<Simplex> simplices;
    for (int64_t i = 0; i < n; ++i)
        if (dist[i] < kInf) simplices.push_back({-dist[i], 0, i, i});
    for (int64_t j = 0; j < s.m(); ++j)
        for (int k = 0; k < 3; ++k) {
            int64_t a = s.f[3 * j + k], b = s.f[3 * j + (k + 1) % 3];
            if (a == b || dist[a] == kInf) continue;
            simplices.push_back({std::max(-dist[a], -dist[b]), 1, a, b});
        }
    std::stable_sort(simplices.begin(), simplices.end(), [](const Simplex& x, const Simplex& y) {
        return x.value != y.value ? x.value < y.value : x.dim < y.dim;
    });
    std::vector<int64_t> parent(static_cast<size_t>(n), -1);
    std::vector<double> birth(static_cast<size_t>(n), 0.0);
    auto find = [&](int64_t x) {
        while (parent[x] != x) x = parent[x];
        return x;
    };
    std::vector<std::pair<double, double>> pairs;
    for (const auto& sx : simplices) {
        if (sx.dim == 0) {
            parent[sx.a] = sx.a;
            birth[sx.a] = sx.value;
            continue;
        }
        int64_t ra = find(sx.a), rb = find(sx.b);
        if (ra == rb) continue;
        if (birth[ra] > birth[rb]) std::swap(ra, rb);  // ra elder
        if (sx.value - birth[rb] > 0) pairs.emplace_back(birth[rb], sx.value);
        parent[rb] = ra;
    }
    essential_birth = kInf;
    for (int64_t i = 0; i < n; ++i)
        if (dist[i] < kInf) essential_birth = std::min(essential_birth, -dist[i]);
    std::sort(pairs.begin(), pairs.end());
    return pairs;
}

// Distances vs Floyd-Warshall and every diagram vs the Kruskal reference.
void check_soup(const Soup& s, int trial) {
    const int n = static_cast<int>(s.n());
    {
        for (bool reorder : {false, true}) {
            gtda::MeshGraph g = gtda::build_mesh_graph(s.v.data(), s.n(), s.f.data(), s.m(), reorder);
            std::vector<double> ref = floyd(s);
            std::vector<int64_t> bps(static_cast<size_t>(n));
            std::iota(bps.begin(), bps.end(), 0);
            std::vector<double> dist(static_cast<size_t>(n) * n);
            gtda::compute_distances(g, bps, dist.data(), 1 + trial % 3);
            for (size_t i = 0; i < dist.size(); ++i) {
                bool ok = (ref[i] == kInf) ? dist[i] == kInf : std::fabs(ref[i] - dist[i]) <= 1e-12;
                CHECK(ok, "distance mismatch, trial " + std::to_string(trial));
                if (!ok) break;
            }
            // profiles: quantiles (numpy's linear rule) and mean of the sorted reached distances
            const std::vector<double> levels{0.0, 0.3, 0.5, 0.95, 1.0};
            std::vector<double> prof(static_cast<size_t>(n) * (levels.size() + 1));
            gtda::compute_distance_profiles(g, bps, levels, prof.data(), 1 + trial % 2);
            for (int b = 0; b < n; ++b) {
                std::vector<double> r;
                for (int j = 0; j < n; ++j)
                    if (ref[static_cast<size_t>(b) * n + j] < kInf) r.push_back(ref[static_cast<size_t>(b) * n + j]);
                std::sort(r.begin(), r.end());
                const double* row = &prof[static_cast<size_t>(b) * (levels.size() + 1)];
                for (size_t l = 0; l < levels.size(); ++l) {
                    const double h = levels[l] * static_cast<double>(r.size() - 1);
                    const size_t lo = static_cast<size_t>(std::floor(h));
                    const double want = lo + 1 < r.size() ? r[lo] + (h - lo) * (r[lo + 1] - r[lo]) : r[lo];
                    CHECK(std::fabs(row[l] - want) <= 1e-12, "profile quantile, trial " + std::to_string(trial));
                }
                double mean = 0.0;
                for (double x : r) mean += x;
                mean /= static_cast<double>(r.size());
                CHECK(std::fabs(row[levels.size()] - mean) <= 1e-12, "profile mean, trial " + std::to_string(trial));
            }
            // weighted profiles: first sorted distance whose running weight share reaches the
            // level (skipping leading zero weights), and the weighted mean; some weights 0, the
            // others halves of integers, so every running sum is exact in any order
            std::vector<double> w(static_cast<size_t>(n));
            for (int j = 0; j < n; ++j) w[static_cast<size_t>(j)] = (j * 7 + trial) % 5 == 0 ? 0.0 : 0.5 + (j * 13 % 11);
            std::vector<double> wprof(prof.size());
            bool weighable = true;  // every basepoint reaches some weight
            for (int b = 0; b < n && weighable; ++b) {
                double tot = 0.0;
                for (int j = 0; j < n; ++j)
                    if (ref[static_cast<size_t>(b) * n + j] < kInf) tot += w[static_cast<size_t>(j)];
                weighable = tot > 0.0;
            }
            if (weighable) {
                gtda::compute_distance_profiles(g, bps, levels, wprof.data(), 1 + trial % 2, w.data());
                for (int b = 0; b < n; ++b) {
                    std::vector<std::pair<double, double>> r;  // (distance, weight)
                    for (int j = 0; j < n; ++j)
                        if (ref[static_cast<size_t>(b) * n + j] < kInf)
                            r.emplace_back(ref[static_cast<size_t>(b) * n + j], w[static_cast<size_t>(j)]);
                    std::sort(r.begin(), r.end());
                    double tot = 0.0, mean = 0.0;
                    for (auto& [d, x] : r) tot += x, mean += x * d;
                    const double* row = &wprof[static_cast<size_t>(b) * (levels.size() + 1)];
                    for (size_t l = 0; l < levels.size(); ++l) {
                        double cum = 0.0, want = r.back().first;
                        for (auto& [d, x] : r) {
                            cum += x;
                            if (cum > 0.0 && cum / tot >= levels[l]) { want = d; break; }
                        }
                        CHECK(std::fabs(row[l] - want) <= 1e-12, "weighted profile quantile, trial " + std::to_string(trial));
                    }
                    CHECK(std::fabs(row[levels.size()] - mean / tot) <= 1e-12,
                          "weighted profile mean, trial " + std::to_string(trial));
                }
                std::vector<double> wfused(prof.size(), -1.0);
                gtda::compute_diagrams(g, bps, gtda::DiagramOptions{}, 1 + trial % 3, &levels, wfused.data(), w.data());
                CHECK(wfused == wprof, "fused weighted profiles differ, trial " + std::to_string(trial));
            }
            gtda::DiagramOptions opt;
            gtda::DiagramBatch batch = gtda::compute_diagrams(g, bps, opt, 1 + trial % 4);
            CHECK(batch.offsets.size() == bps.size() + 1, "offsets size");
            for (int b = 0; b < n; ++b) {
                std::vector<double> row(dist.begin() + static_cast<long>(b) * n,
                                        dist.begin() + static_cast<long>(b + 1) * n);
                double eb = 0;
                auto expect = reference_h0(s, row, eb);
                int64_t lo = batch.offsets[b], hi = batch.offsets[b + 1];
                CHECK(hi - lo == static_cast<int64_t>(expect.size()) + 1,
                      "pair count, trial " + std::to_string(trial) + " basepoint " + std::to_string(b));
                if (hi - lo != static_cast<int64_t>(expect.size()) + 1) continue;
                CHECK(batch.pairs[2 * lo] == eb && batch.pairs[2 * lo + 1] == kInf, "essential class first");
                std::vector<std::pair<double, double>> got;
                for (int64_t p = lo + 1; p < hi; ++p) got.emplace_back(batch.pairs[2 * p], batch.pairs[2 * p + 1]);
                CHECK(std::is_sorted(got.begin(), got.end()), "sorted by birth");
                for (size_t p = 0; p < got.size(); ++p) {
                    CHECK(got[p].first == expect[p].first && got[p].second == expect[p].second,
                          "pair mismatch, trial " + std::to_string(trial));
                    CHECK(got[p].first < got[p].second && got[p].second <= 0.0, "birth < death <= 0");
                }
            }
            // diagrams and profiles from the same runs: both identical to the separate calls
            std::vector<double> fused(prof.size(), -1.0);
            gtda::DiagramBatch both = gtda::compute_diagrams(g, bps, opt, 1 + trial % 3, &levels, fused.data());
            CHECK(both.pairs == batch.pairs && both.offsets == batch.offsets,
                  "fused diagrams differ, trial " + std::to_string(trial));
            CHECK(fused == prof, "fused profiles differ, trial " + std::to_string(trial));
        }
    }
}

void test_random_soups() {
    std::mt19937_64 rng(12345);
    for (int trial = 0; trial < 300; ++trial) {
        int n = 3 + static_cast<int>(rng() % 40);
        int m = 1 + static_cast<int>(rng() % (3 * n));
        check_soup(random_soup(rng, n, m, trial % 3 == 0), trial);
    }
}

// Soups that stress Dijkstra's bucket queue: coordinates on a coarse grid
// (many equal edge lengths and distances, zero-length edges between
// coincident vertices: big buckets, ties) and clusters of nearly coincident
// vertices (edges far shorter than a bucket: the in-bucket heap).
void test_bucket_stress() {
    std::mt19937_64 rng(99);
    for (int trial = 0; trial < 40; ++trial) {
        int n = 20 + static_cast<int>(rng() % 200);
        int m = n + static_cast<int>(rng() % (3 * n));
        Soup s = random_soup(rng, n, m, false);
        if (trial % 2 == 0) {
            for (double& x : s.v) x = std::round(2.0 * x) / 2.0;  // 5 values per axis
        } else {
            std::uniform_real_distribution<double> tiny(-1e-4, 1e-4);
            for (int64_t i = n / 2; i < n; ++i)  // the second half sits next to the first
                for (int k = 0; k < 3; ++k) s.v[3 * i + k] = s.v[3 * (i - n / 2) + k] + tiny(rng);
        }
        check_soup(s, 1000 + trial);
    }
    // all vertices at one point: zero weights, so no buckets (a plain heap)
    Soup flat = random_soup(rng, 30, 60, false);
    for (double& x : flat.v) x = 0.25;
    gtda::MeshGraph g = gtda::build_mesh_graph(flat.v.data(), flat.n(), flat.f.data(), flat.m(), true);
    CHECK(g.bucket_width == 0.0, "zero weights: one bucket");
    check_soup(flat, 2000);
}

// Meshes whose links are cycles and paths, where the H0 recording keeps one
// neighbour per run along the link (dijkstra.hpp): a torus grid (closed
// links), a flat grid (paths on the boundary, many tied distances), the same
// jittered, and a fan whose centre has 40 neighbours (a hub: no link mask).
Soup grid(int nx, int ny, bool torus, double jitter, std::mt19937_64& rng) {
    Soup s;
    std::uniform_real_distribution<double> noise(-jitter, jitter);
    const double pi = std::acos(-1.0);
    for (int j = 0; j < ny; ++j) {
        for (int i = 0; i < nx; ++i) {
            if (torus) {
                const double a = 2 * pi * i / nx, b = 2 * pi * j / ny;
                s.v.insert(s.v.end(), {(2 + 0.7 * std::cos(b)) * std::cos(a),
                                       (2 + 0.7 * std::cos(b)) * std::sin(a), 0.7 * std::sin(b)});
            } else {
                s.v.insert(s.v.end(), {i + noise(rng), j + noise(rng), 0.0});
            }
        }
    }
    const int cx = torus ? nx : nx - 1, cy = torus ? ny : ny - 1;
    for (int j = 0; j < cy; ++j) {
        for (int i = 0; i < cx; ++i) {
            const int64_t a = j * nx + i, b = j * nx + (i + 1) % nx;
            const int64_t c = ((j + 1) % ny) * nx + i, d = ((j + 1) % ny) * nx + (i + 1) % nx;
            s.f.insert(s.f.end(), {a, b, d, a, d, c});
        }
    }
    return s;
}

void test_manifolds() {
    std::mt19937_64 rng(5);
    check_soup(grid(12, 9, true, 0.0, rng), 3000);
    check_soup(grid(13, 11, false, 0.0, rng), 3001);
    check_soup(grid(13, 11, false, 0.2, rng), 3002);
    Soup fan;
    std::uniform_real_distribution<double> radius(0.5, 1.5);
    fan.v = {0.0, 0.0, 0.0};
    for (int k = 0; k < 40; ++k) {
        const double a = 2 * std::acos(-1.0) * k / 40, r = radius(rng);
        fan.v.insert(fan.v.end(), {r * std::cos(a), r * std::sin(a), 0.1 * r});
        fan.f.insert(fan.f.end(), {0, 1 + k, 1 + (k + 1) % 40});
    }
    check_soup(fan, 3003);
}

void test_options_and_threads() {
    std::mt19937_64 rng(7);
    Soup s = random_soup(rng, 200, 500, false);
    gtda::MeshGraph g = gtda::build_mesh_graph(s.v.data(), s.n(), s.f.data(), s.m(), true);
    std::vector<int64_t> bps(200);
    std::iota(bps.begin(), bps.end(), 0);
    gtda::DiagramOptions opt;
    auto one = gtda::compute_diagrams(g, bps, opt, 1);
    for (int t : {2, 3, 4, 8}) {
        auto many = gtda::compute_diagrams(g, bps, opt, t);
        CHECK(many.pairs == one.pairs && many.offsets == one.offsets, "thread count changes results");
    }
    opt.essential = gtda::Essential::Drop;
    auto dropped = gtda::compute_diagrams(g, bps, opt, 2);
    CHECK(dropped.pairs.size() + 2 * bps.size() == one.pairs.size(), "drop removes one pair each");
    opt.essential = gtda::Essential::Finite;
    auto fin = gtda::compute_diagrams(g, bps, opt, 2);
    for (size_t b = 0; b < bps.size(); ++b) {
        if (fin.offsets[b + 1] > fin.offsets[b]) {
            double d = fin.pairs[2 * fin.offsets[b] + 1];
            CHECK(d == 0.0 || one.pairs[2 * one.offsets[b]] == 0.0, "finite essential closes at 0");
        }
    }
    opt.essential = gtda::Essential::Inf;
    opt.max_pairs = 3;
    auto top = gtda::compute_diagrams(g, bps, opt, 2);
    for (size_t b = 0; b < bps.size(); ++b) CHECK(top.offsets[b + 1] - top.offsets[b] <= 3, "max_pairs");
    opt.max_pairs = -1;
    opt.min_persistence = 0.05;
    auto filt = gtda::compute_diagrams(g, bps, opt, 2);
    for (size_t p = 0; p < filt.pairs.size() / 2; ++p)
        CHECK(filt.pairs[2 * p + 1] - filt.pairs[2 * p] > 0.05, "min_persistence");
}

void test_errors() {
    std::vector<double> v = {0, 0, 0, 1, 0, 0, 0, 1, 0};
    std::vector<int64_t> f = {0, 1, 3};
    CHECK(gtda_test::throws<std::out_of_range>([&] { gtda::build_mesh_graph(v.data(), 3, f.data(), 1, true); }),
          "face out of range must throw");
    f = {0, 1, 2};
    gtda::MeshGraph g = gtda::build_mesh_graph(v.data(), 3, f.data(), 1, true);
    CHECK(gtda_test::throws<std::out_of_range>([&] { gtda::compute_diagrams(g, {5}, gtda::DiagramOptions{}, 1); }),
          "basepoint out of range must throw");
    double out[2];
    CHECK(gtda_test::throws<std::invalid_argument>([&] { gtda::compute_distance_profiles(g, {0}, {1.5}, out, 1); }),
          "quantile level outside [0, 1] must throw");
    const std::vector<double> bad{-0.5};
    CHECK(gtda_test::throws<std::invalid_argument>(
              [&] { gtda::compute_diagrams(g, {0}, gtda::DiagramOptions{}, 1, &bad, out); }),
          "fused profile level outside [0, 1] must throw");
    const std::vector<double> zero{0.0, 0.0, 0.0}, negative{1.0, -1.0, 1.0};
    CHECK(gtda_test::throws<std::invalid_argument>(
              [&] { gtda::compute_distance_profiles(g, {0}, {0.5}, out, 1, zero.data()); }),
          "profile weights summing to 0 must throw");
    CHECK(gtda_test::throws<std::invalid_argument>(
              [&] { gtda::compute_distance_profiles(g, {0}, {0.5}, out, 1, negative.data()); }),
          "negative profile weight must throw");
    CHECK(g.n_edges == 3 && g.n_components == 1, "triangle graph");
}

}  // namespace

int main() {
    test_random_soups();
    test_bucket_stress();
    test_manifolds();
    test_options_and_threads();
    test_errors();
    return gtda_test::summary();
}
