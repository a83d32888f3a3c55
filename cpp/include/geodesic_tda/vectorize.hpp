// Batch vectorizations of persistence diagrams: landscapes, silhouettes and
// persistence images of many diagrams at once.
//
// Every function takes a ragged set of diagrams as flat pairs (N, 2)
// row-major (birth, death) and offsets (k + 1): diagram g is the pairs
// offsets[g] .. offsets[g + 1] - 1. Outputs are (k, ...) row-major and are
// fully overwritten. The formulas are those of gudhi.representations, so the
// results agree with it to rounding. Diagrams are independent: each output
// row is computed by the same sequential code whatever `n_threads` is, so
// results are bit-identical for any thread count.
#pragma once

#include <cstdint>

namespace gtda {

// Checks that offsets (k + 1 entries) start at 0, never decrease and end at
// n_pairs; throws std::invalid_argument otherwise.
void check_offsets(const int64_t* offsets, int64_t k, int64_t n_pairs);

// Persistence landscapes: out[g, r, i] (shape (k, K, R)) is sqrt(2) times the
// (r + 1)-th largest of max(h - |grid[i] - c|, 0) over the points of diagram
// g, with c = (b + d) / 2 and h = (d - b) / 2 (0 when there are fewer than
// r + 1 points). `grid` must be non-decreasing and free of nan (infinite
// values are allowed and sample 0). A point with a non-finite coordinate has
// no tent (gudhi's would be nan): it is skipped.
void landscapes(const double* pairs, const int64_t* offsets, int64_t k, const double* grid,
                int64_t R, int64_t K, double* out, int n_threads);

// Persistence silhouettes: out[g, i] (shape (k, R)) is sqrt(2) times
// sum_j w_j max(h_j - |grid[i] - c_j|, 0) / sum_j w_j over the points j of
// diagram g, and 0 for a diagram whose weights sum to 0. `weights` has one
// entry per pair; `grid` as for landscapes. A point with a non-finite
// coordinate adds its weight to the total but no tent.
void silhouettes(const double* pairs, const int64_t* offsets, int64_t k, const double* weights,
                 const double* grid, int64_t R, double* out, int n_threads);

// Persistence images in (birth, persistence) coordinates: out[g, y, x]
// (shape (k, ny, nx)) is
//   sum_j w_j / (2 pi s^2) exp(-((b_j - xs[x])^2 + (p_j - ys[y])^2) / (2 s^2))
// with p_j = d_j - b_j and s = bandwidth: a Gaussian density sampled at the
// pixel centres, as gudhi.representations.PersistenceImage does. Points with
// a non-finite death or a zero weight contribute nothing.
void persistence_images(const double* pairs, const int64_t* offsets, int64_t k,
                        const double* weights, const double* xs, int64_t nx, const double* ys,
                        int64_t ny, double bandwidth, double* out, int n_threads);

}  // namespace gtda
