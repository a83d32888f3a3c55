// Micro-benchmark of the core without Python: all-vertex Dijkstra alone and
// Dijkstra + H0 on a bumpy torus grid. Usage: bench_core [nu nv threads]
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <numeric>
#include <vector>

#include "geodesic_tda/graph.hpp"
#include "geodesic_tda/persistence.hpp"

int main(int argc, char** argv) {
    int nu = argc > 1 ? std::atoi(argv[1]) : 100, nv = argc > 2 ? std::atoi(argv[2]) : 50;
    int threads = argc > 3 ? std::atoi(argv[3]) : 1;
    std::vector<double> v;
    std::vector<int64_t> f;
    for (int i = 0; i < nu; ++i)
        for (int j = 0; j < nv; ++j) {
            double a = 2 * M_PI * i / nu, b = 2 * M_PI * j / nv;
            double r = 1.0 + 0.3 * std::sin(5 * a) * std::cos(3 * b);
            v.push_back((3 + r * std::cos(b)) * std::cos(a));
            v.push_back((3 + r * std::cos(b)) * std::sin(a));
            v.push_back(r * std::sin(b));
        }
    for (int i = 0; i < nu; ++i)
        for (int j = 0; j < nv; ++j) {
            int64_t p = i * nv + j, q = ((i + 1) % nu) * nv + j, r = i * nv + (j + 1) % nv,
                    s = ((i + 1) % nu) * nv + (j + 1) % nv;
            f.insert(f.end(), {p, q, s, p, s, r});
        }
    auto t0 = std::chrono::steady_clock::now();
    gtda::MeshGraph g = gtda::build_mesh_graph(v.data(), nu * nv, f.data(), 2 * nu * nv, true);
    auto t1 = std::chrono::steady_clock::now();
    std::vector<int64_t> bps(static_cast<size_t>(g.n));
    std::iota(bps.begin(), bps.end(), 0);
    std::vector<double> dist(static_cast<size_t>(16) * g.n);
    // distances in chunks of 16 to bound memory
    auto t2 = std::chrono::steady_clock::now();
    for (size_t lo = 0; lo < bps.size(); lo += 16) {
        std::vector<int64_t> chunk(bps.begin() + lo, bps.begin() + std::min(bps.size(), lo + 16));
        gtda::compute_distances(g, chunk, dist.data(), threads);
    }
    auto t3 = std::chrono::steady_clock::now();
    auto batch = gtda::compute_diagrams(g, bps, gtda::DiagramOptions{}, threads);
    auto t4 = std::chrono::steady_clock::now();
    auto s = [](auto a, auto b) { return std::chrono::duration<double>(b - a).count(); };
    std::printf("n=%d edges=%lld build=%.3fs dijkstra=%.3fs diagrams=%.3fs ratio=%.3f pairs=%zu\n", g.n,
                static_cast<long long>(g.n_edges), s(t0, t1), s(t2, t3), s(t3, t4), s(t3, t4) / s(t2, t3),
                batch.pairs.size() / 2);
    return 0;
}
