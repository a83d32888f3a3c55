#include "geodesic_tda/persistence.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>
#include <stdexcept>
#include <string>

#include "geodesic_tda/dijkstra.hpp"
#include "geodesic_tda/fmm.hpp"
#include "geodesic_tda/union_find.hpp"

namespace gtda {

namespace {

constexpr int64_t kBlock = 16;  // basepoints per scheduling block
using Dijkstra = DijkstraWorkspace;

// One run from internal vertex `source` in g's metric: Dijkstra, or fast
// marching through the same queue (fmm.hpp). `fmm` is g's FmmRelax, or null.
template <bool RecordUpper>
void run_metric(const MeshGraph& g, Dijkstra& dj, FmmRelax* fmm, int32_t source) {
    if (fmm != nullptr)
        dj.run<RecordUpper>(g, source, fmm);
    else
        dj.run<RecordUpper>(g, source);
}

// g's relaxation for run_metric (its own, as it has no state but the stencils).
std::unique_ptr<FmmRelax> relax_of(const MeshGraph& g) {
    if (g.metric != Metric::Fmm) return nullptr;
    if (!g.fmm) throw std::logic_error("a fast-marching graph without its stencils");
    return std::make_unique<FmmRelax>(*g.fmm);
}

struct Workspace {
    Dijkstra dijkstra;
    H0Workspace h0;
    std::unique_ptr<FmmRelax> fmm;  // null for the graph metric
    std::vector<double> finite;  // this basepoint's finite pairs
    std::vector<int64_t> idx;
    std::vector<double> cdf;  // the weighted distance profile's scratch
    explicit Workspace(const MeshGraph& g) : dijkstra(g), h0(g.n), fmm(relax_of(g)) {}
};

void check_basepoints(const MeshGraph& g, const std::vector<int64_t>& basepoints) {
    for (int64_t b : basepoints) {
        if (b < 0 || b >= g.n)
            throw std::out_of_range("basepoint " + std::to_string(b) + " is out of range for a mesh with " +
                                    std::to_string(g.n) + " vertices");
    }
}

// Orders the finite pairs of one diagram by birth then death, after keeping
// the `keep` most persistent ones when keep >= 0 (ties: older birth first).
void select_and_sort(std::vector<double>& pairs, std::vector<int64_t>& idx, int64_t keep) {
    const int64_t m = static_cast<int64_t>(pairs.size() / 2);
    idx.resize(static_cast<size_t>(m));
    for (int64_t i = 0; i < m; ++i) idx[i] = i;
    auto by_birth = [&](int64_t a, int64_t b) {
        if (pairs[2 * a] != pairs[2 * b]) return pairs[2 * a] < pairs[2 * b];
        return pairs[2 * a + 1] < pairs[2 * b + 1];
    };
    if (keep >= 0 && keep < m) {
        auto by_persistence = [&](int64_t a, int64_t b) {
            const double pa = pairs[2 * a + 1] - pairs[2 * a];
            const double pb = pairs[2 * b + 1] - pairs[2 * b];
            if (pa != pb) return pa > pb;
            return by_birth(a, b);
        };
        std::nth_element(idx.begin(), idx.begin() + keep, idx.end(), by_persistence);
        idx.resize(static_cast<size_t>(keep));
    }
    std::sort(idx.begin(), idx.end(), by_birth);
    std::vector<double> sorted;
    sorted.reserve(2 * idx.size());
    for (int64_t i : idx) {
        sorted.push_back(pairs[2 * i]);
        sorted.push_back(pairs[2 * i + 1]);
    }
    pairs.swap(sorted);
}

void check_levels(const std::vector<double>& levels) {
    for (double q : levels) {
        if (!(q >= 0.0 && q <= 1.0))
            throw std::invalid_argument("quantile levels must lie in [0, 1], got " + std::to_string(q));
    }
}

// The distance profile of the Dijkstra run in `ws` (before its reset): the
// quantiles at `levels` of the reached vertices' distances, then their mean.
// Unweighted (`weights` null): numpy's default "linear" quantiles. Weighted
// (`weights[v]` per internal vertex v, >= 0, positive in total over the reached
// vertices): the inverse of the weighted distribution function, as numpy's
// quantile(..., weights=w, method="inverted_cdf") computes it (the cumulative
// weight in pop order over its last value, the first entry >= the level that
// is not 0), and the weighted mean. `cdf`: scratch space.
void profile_row(const Dijkstra& ws, const std::vector<double>& levels, double* row,
                 const double* weights, std::vector<double>& cdf) {
    const std::vector<int32_t>& order = ws.order;  // non-decreasing distance
    const size_t m = order.size();                 // >= 1: the basepoint itself
    auto d = [&](size_t j) { return ws.nodes[static_cast<size_t>(order[j])].d; };
    if (weights != nullptr) {
        cdf.resize(m);
        double cum = 0.0, sum = 0.0;
        for (size_t j = 0; j < m; ++j) {
            const double w = weights[order[j]];
            cum += w;
            cdf[j] = cum;
            sum += w * d(j);
        }
        if (!(cum > 0.0)) throw std::invalid_argument("profile weights sum to 0 over the vertices a basepoint reaches");
        for (size_t j = 0; j < m; ++j) cdf[j] /= cum;
        for (size_t l = 0; l < levels.size(); ++l) {
            const double q = levels[l];
            // first j with cdf[j] >= q among the nonzero entries (binary search: cdf is non-decreasing)
            size_t j = static_cast<size_t>(std::lower_bound(cdf.begin(), cdf.end(), q) - cdf.begin());
            while (j < m && cdf[j] == 0.0) ++j;
            row[l] = d(std::min(j, m - 1));
        }
        row[levels.size()] = sum / cum;
        return;
    }
    for (size_t l = 0; l < levels.size(); ++l) {
        const double h = static_cast<double>(m - 1) * levels[l];
        const size_t lo = std::min(static_cast<size_t>(h), m - 1);
        const size_t hi = std::min(lo + 1, m - 1);
        const double t = h - static_cast<double>(lo);
        const double a = d(lo), b = d(hi);
        // numpy's lerp: exact at both ends
        row[l] = t >= 0.5 ? b - (b - a) * (1.0 - t) : a + (b - a) * t;
    }
    double sum = 0.0;
    for (size_t j = 0; j < m; ++j) sum += d(j);
    row[levels.size()] = sum / static_cast<double>(m);
}

// `weights` (original vertex order, or null) in the graph's internal order.
std::vector<double> internal_weights(const MeshGraph& g, const double* weights) {
    std::vector<double> w;
    if (weights == nullptr) return w;
    w.resize(static_cast<size_t>(g.n));
    for (int32_t v = 0; v < g.n; ++v) {
        const double x = weights[g.perm[v]];
        if (!(x >= 0.0) || !std::isfinite(x))
            throw std::invalid_argument("profile weights must be finite and >= 0, got " + std::to_string(x) +
                                        " at vertex " + std::to_string(g.perm[v]));
        w[static_cast<size_t>(v)] = x;
    }
    return w;
}

}  // namespace

DiagramBatch compute_diagrams(const MeshGraph& g, const std::vector<int64_t>& basepoints,
                              const DiagramOptions& opt, int n_threads,
                              const std::vector<double>* profile_levels, double* profile_out,
                              const double* profile_weights) {
    check_basepoints(g, basepoints);
    if (!(opt.min_persistence >= 0.0))
        throw std::invalid_argument("min_persistence must be >= 0");
    if (profile_levels != nullptr) {
        check_levels(*profile_levels);
        if (profile_out == nullptr) throw std::invalid_argument("profile_levels given without profile_out");
    }
    const size_t profile_width = profile_levels != nullptr ? profile_levels->size() + 1 : 0;
    const std::vector<double> w = internal_weights(g, profile_levels != nullptr ? profile_weights : nullptr);
    const double* wp = w.empty() ? nullptr : w.data();
    const int64_t k = static_cast<int64_t>(basepoints.size());
    const int64_t n_blocks = (k + kBlock - 1) / kBlock;
    std::vector<std::vector<double>> block_pairs(static_cast<size_t>(n_blocks));
    std::vector<int64_t> counts(static_cast<size_t>(k), 0);
    const double inf = std::numeric_limits<double>::infinity();

    parallel_blocks<Workspace>(
        k, kBlock, n_threads, [&]() { return Workspace(g); },
        [&](Workspace& ws, int64_t i) {
            const int32_t src = g.inv[static_cast<size_t>(basepoints[i])];
            run_metric<true>(g, ws.dijkstra, ws.fmm.get(), src);
            ws.finite.clear();
            const double eb = ws.h0.run(g, ws.dijkstra, opt.min_persistence, ws.finite);
            if (profile_levels != nullptr)
                profile_row(ws.dijkstra, *profile_levels, profile_out + static_cast<size_t>(i) * profile_width, wp,
                            ws.cdf);
            ws.dijkstra.reset();
            std::vector<double>& out = block_pairs[static_cast<size_t>(i / kBlock)];
            const size_t before = out.size();
            int64_t keep = opt.max_pairs;
            bool with_essential = false;
            double essential_death = inf;
            if (opt.essential == Essential::Inf) {
                with_essential = true;
            } else if (opt.essential == Essential::Finite) {
                essential_death = 0.0;
                with_essential = 0.0 - eb > opt.min_persistence;
            }
            if (with_essential && keep != 0) {
                out.push_back(eb);
                out.push_back(essential_death);
                if (keep > 0) --keep;
            }
            if (keep != 0) {
                select_and_sort(ws.finite, ws.idx, keep);
                out.insert(out.end(), ws.finite.begin(), ws.finite.end());
            }
            counts[static_cast<size_t>(i)] = static_cast<int64_t>((out.size() - before) / 2);
        });

    DiagramBatch result;
    result.offsets.resize(static_cast<size_t>(k) + 1);
    result.offsets[0] = 0;
    for (int64_t i = 0; i < k; ++i) result.offsets[i + 1] = result.offsets[i] + counts[i];
    result.pairs.resize(2 * static_cast<size_t>(result.offsets[k]));
    double* dst = result.pairs.data();
    for (auto& bp : block_pairs) {
        dst = std::copy(bp.begin(), bp.end(), dst);
        std::vector<double>().swap(bp);  // free as we go
    }
    return result;
}

void compute_distances(const MeshGraph& g, const std::vector<int64_t>& basepoints, double* out,
                       int n_threads) {
    check_basepoints(g, basepoints);
    const int64_t k = static_cast<int64_t>(basepoints.size());
    const int64_t n = g.n;
    struct State {
        Dijkstra dijkstra;
        std::unique_ptr<FmmRelax> fmm;
    };
    parallel_blocks<State>(
        k, kBlock, n_threads, [&]() { return State{Dijkstra(g.n), relax_of(g)}; },
        [&](State& ws, int64_t i) {
            run_metric<false>(g, ws.dijkstra, ws.fmm.get(), g.inv[static_cast<size_t>(basepoints[i])]);
            double* row = out + i * n;
            for (int32_t v = 0; v < g.n; ++v) row[g.perm[v]] = ws.dijkstra.nodes[v].d;
            ws.dijkstra.reset();
        });
}

void compute_distance_profiles(const MeshGraph& g, const std::vector<int64_t>& basepoints,
                               const std::vector<double>& levels, double* out, int n_threads,
                               const double* weights) {
    check_basepoints(g, basepoints);
    check_levels(levels);
    const int64_t k = static_cast<int64_t>(basepoints.size());
    const size_t width = levels.size() + 1;
    const std::vector<double> w = internal_weights(g, weights);
    const double* wp = w.empty() ? nullptr : w.data();
    struct State {
        Dijkstra dijkstra;
        std::unique_ptr<FmmRelax> fmm;
        std::vector<double> cdf;
    };
    parallel_blocks<State>(
        k, kBlock, n_threads, [&]() { return State{Dijkstra(g.n), relax_of(g), {}}; },
        [&](State& ws, int64_t i) {
            run_metric<false>(g, ws.dijkstra, ws.fmm.get(), g.inv[static_cast<size_t>(basepoints[i])]);
            profile_row(ws.dijkstra, levels, out + static_cast<size_t>(i) * width, wp, ws.cdf);
            ws.dijkstra.reset();
        });
}

}  // namespace gtda
