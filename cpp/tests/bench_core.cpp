// Micro-benchmark of the core without Python: all-vertex Dijkstra alone and
// Dijkstra + H0, on a bumpy torus grid or an ASCII OFF file.
//   bench_core [nu nv | file.off] [threads]
// Environment: REPS (best of, default 5), NBP (that many basepoints, evenly
// strided, instead of all), MODE=d (distances only) or c
// (diagrams only) to profile one side under callgrind; METRIC=fmm for the
// fast-marching metric.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <numeric>
#include <string>
#include <vector>

#include "geodesic_tda/fmm.hpp"
#include "geodesic_tda/graph.hpp"
#include "geodesic_tda/persistence.hpp"

static void torus(int nu, int nv, std::vector<double>& v, std::vector<int64_t>& f) {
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
}

static bool read_off(const std::string& path, std::vector<double>& v, std::vector<int64_t>& f) {
    std::ifstream in(path);
    std::string magic;
    long nv = 0, nf = 0, ne = 0;
    if (!(in >> magic >> nv >> nf >> ne) || magic != "OFF") return false;
    v.resize(3 * nv);
    for (auto& x : v) in >> x;
    for (long j = 0; j < nf; ++j) {
        int k;
        int64_t a, b, c;
        in >> k >> a >> b >> c;
        f.insert(f.end(), {a, b, c});
    }
    return static_cast<bool>(in);
}

int main(int argc, char** argv) {
    std::vector<double> v;
    std::vector<int64_t> f;
    int threads = 1;
    if (argc > 1 && std::string(argv[1]).find(".off") != std::string::npos) {
        if (!read_off(argv[1], v, f)) {
            std::fprintf(stderr, "cannot read %s\n", argv[1]);
            return 2;
        }
        threads = argc > 2 ? std::atoi(argv[2]) : 1;
    } else {
        int nu = argc > 1 ? std::atoi(argv[1]) : 100, nv = argc > 2 ? std::atoi(argv[2]) : 50;
        threads = argc > 3 ? std::atoi(argv[3]) : 1;
        torus(nu, nv, v, f);
    }
    const int reps = std::getenv("REPS") ? std::atoi(std::getenv("REPS")) : 5;
    const char* mode_env = std::getenv("MODE");
    const char mode = mode_env ? mode_env[0] : 'b';
    auto t0 = std::chrono::steady_clock::now();
    gtda::MeshGraph g = gtda::build_mesh_graph(v.data(), static_cast<int64_t>(v.size() / 3), f.data(),
                                               static_cast<int64_t>(f.size() / 3), true);
    if (const char* metric = std::getenv("METRIC"); metric && std::string(metric) == "fmm")
        gtda::enable_fmm(g, v.data(), f.data(), static_cast<int64_t>(f.size() / 3));
    auto t1 = std::chrono::steady_clock::now();
    std::vector<int64_t> bps(static_cast<size_t>(g.n));
    std::iota(bps.begin(), bps.end(), 0);
    if (const char* nbp = std::getenv("NBP")) {  // an evenly strided subset, for callgrind
        const size_t k = std::min(bps.size(), static_cast<size_t>(std::max(1, std::atoi(nbp))));
        for (size_t i = 0; i < k; ++i) bps[i] = static_cast<int64_t>(i * bps.size() / k);
        bps.resize(k);
    }
    std::vector<double> dist(static_cast<size_t>(16) * g.n);
    auto s = [](auto a, auto b) { return std::chrono::duration<double>(b - a).count(); };
    double best_d = 1e300, best_h = 1e300;
    size_t n_pairs = 0;
    for (int rep = 0; rep < reps; ++rep) {  // best of reps: the machine is shared
        auto t2 = std::chrono::steady_clock::now();
        if (mode != 'c') {
            for (size_t lo = 0; lo < bps.size(); lo += 16) {  // chunks of 16 bound the memory
                std::vector<int64_t> chunk(bps.begin() + lo, bps.begin() + std::min(bps.size(), lo + 16));
                gtda::compute_distances(g, chunk, dist.data(), threads);
            }
        }
        auto t3 = std::chrono::steady_clock::now();
        if (mode != 'd') n_pairs = gtda::compute_diagrams(g, bps, gtda::DiagramOptions{}, threads).pairs.size() / 2;
        auto t4 = std::chrono::steady_clock::now();
        best_d = std::min(best_d, s(t2, t3));
        best_h = std::min(best_h, s(t3, t4));
    }
    std::printf("n=%d edges=%lld build=%.3fs dijkstra=%.3fs diagrams=%.3fs ratio=%.3f pairs=%zu\n", g.n,
                static_cast<long long>(g.n_edges), s(t0, t1), best_d, best_h, best_h / best_d, n_pairs);
    return 0;
}
