// Batch computation over many basepoints, spread over threads.
//
// Results are bit-identical whatever the thread count: every basepoint is
// computed independently by the same sequential code, and results are laid
// out in basepoint order.
#pragma once

#include <cstdint>
#include <vector>

#include "geodesic_tda/graph.hpp"

namespace gtda {

enum class Essential { Inf, Drop, Finite };

struct DiagramOptions {
    Essential essential = Essential::Inf;
    double min_persistence = 0.0;  // pairs with death - birth <= this are dropped
    int64_t max_pairs = -1;        // keep at most this many (most persistent first); -1: all
};

struct DiagramBatch {
    std::vector<double> pairs;     // 2 * N, (birth, death) interleaved
    std::vector<int64_t> offsets;  // k + 1
};

// Diagrams of the given basepoints (original vertex indices). Inside each
// diagram, pairs are sorted by birth, then death (so the essential class,
// the oldest, comes first). With `profile_levels` (non-null), also the
// distance profile of each basepoint (as compute_distance_profiles, with
// `profile_weights` or none), read off the same Dijkstra run, into
// `profile_out` (k * (levels + 1) entries).
DiagramBatch compute_diagrams(const MeshGraph& g, const std::vector<int64_t>& basepoints,
                              const DiagramOptions& opt, int n_threads,
                              const std::vector<double>* profile_levels = nullptr,
                              double* profile_out = nullptr, const double* profile_weights = nullptr);

// Geodesic distances, row b = distances from basepoints[b] to every vertex,
// in original vertex order; inf where unreachable. `out` has k * n entries.
void compute_distances(const MeshGraph& g, const std::vector<int64_t>& basepoints,
                       double* out, int n_threads);

// Distance profile of each basepoint x: the quantiles of d_x over the
// vertices x reaches at the given levels (in [0, 1], numpy's "linear"
// definition), then their mean. Read off Dijkstra's pop order, which is
// sorted by distance, so a profile costs a Dijkstra run and O(levels) more.
// With `weights` (n entries in original vertex order, finite, >= 0), each
// reached vertex counts with its weight: the quantiles invert the weighted
// distribution function (numpy's method="inverted_cdf" with weights), the
// mean is weighted; a basepoint whose reached vertices weigh 0 in all throws.
// `out` has k * (levels.size() + 1) entries, row b for basepoints[b].
void compute_distance_profiles(const MeshGraph& g, const std::vector<int64_t>& basepoints,
                               const std::vector<double>& levels, double* out, int n_threads,
                               const double* weights = nullptr);

// Runs fn(index) for index in [0, count) on n_threads threads, in blocks of
// `block` consecutive indices handed out dynamically; `make_state` builds one
// per-thread state passed to fn. Rethrows the first exception.
template <class State, class MakeState, class Fn>
void parallel_blocks(int64_t count, int64_t block, int n_threads, MakeState make_state, Fn fn);

}  // namespace gtda

#include "geodesic_tda/parallel_impl.hpp"
