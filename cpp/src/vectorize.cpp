// Landscapes, silhouettes and persistence images of many diagrams.
//
// A tent max(h - |x - c|, 0) is positive only for b < x < d, so each point
// visits only the sample points of [b, d] (found in O(1) on an arithmetic
// grid) and evaluates there exactly gudhi's expression. A persistence image
// is separable: per point, one row of Gaussian factors along each axis (a few
// exponentials and a product recurrence on an arithmetic axis) and an outer
// product, accumulated with the image's columns held in registers.
#include "geodesic_tda/vectorize.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

#include "geodesic_tda/persistence.hpp"  // parallel_blocks

namespace gtda {

namespace {

const double kSqrt2 = std::sqrt(2.0);
const double kPi = 3.14159265358979323846;
constexpr int64_t kBlock = 32;  // diagrams handed to a thread at a time

void check_grid(const double* grid, int64_t R, const char* name) {
    if (R < 0) throw std::invalid_argument(std::string(name) + " must not have a negative size");
    for (int64_t i = 0; i < R; ++i) {
        if (std::isnan(grid[i]))
            throw std::invalid_argument(std::string(name) + " contains nan at index " +
                                        std::to_string(i));
        if (i > 0 && grid[i] < grid[i - 1])
            throw std::invalid_argument(std::string(name) + " must be non-decreasing, but " +
                                        name + "[" + std::to_string(i) + "] < " + name + "[" +
                                        std::to_string(i - 1) + "]");
    }
}

// The step h if v[i] = v[0] + i h (h != 0, to rounding, every value finite), else 0.
double arithmetic_step(const double* v, int64_t n) {
    if (n < 2 || !std::isfinite(v[0]) || !std::isfinite(v[n - 1]) || v[n - 1] == v[0]) return 0.0;
    const double h = (v[n - 1] - v[0]) / static_cast<double>(n - 1);
    for (int64_t i = 0; i < n; ++i)
        if (!(std::fabs(v[i] - (v[0] + static_cast<double>(i) * h)) <= 1e-6 * std::fabs(h)))
            return 0.0;
    return h;
}

// A non-decreasing grid, with O(1) searches when it is arithmetic: the index is guessed
// from the step, then corrected against the actual values, so the answer is exactly
// std::lower_bound / std::upper_bound's.
class SortedGrid {
   public:
    SortedGrid(const double* v, int64_t n) : v_(v), n_(n) {
        const double step = arithmetic_step(v, n);
        arithmetic_ = step > 0.0;
        inv_step_ = arithmetic_ ? 1.0 / step : 0.0;
    }
    // First index i with v[i] >= x.
    int64_t lower(double x) const {
        if (!arithmetic_) return std::lower_bound(v_, v_ + n_, x) - v_;
        int64_t i = guess(x);
        while (i > 0 && v_[i - 1] >= x) --i;
        while (i < n_ && v_[i] < x) ++i;
        return i;
    }
    // First index i with v[i] > x.
    int64_t upper(double x) const {
        if (!arithmetic_) return std::upper_bound(v_, v_ + n_, x) - v_;
        int64_t i = guess(x);
        while (i > 0 && v_[i - 1] > x) --i;
        while (i < n_ && v_[i] <= x) ++i;
        return i;
    }

   private:
    int64_t guess(double x) const {
        const double e = std::ceil((x - v_[0]) * inv_step_);
        if (!(e > 0.0)) return 0;  // also nan
        if (e > static_cast<double>(n_)) return n_;
        return static_cast<int64_t>(e);
    }
    const double* v_;
    int64_t n_;
    double inv_step_;
    bool arithmetic_;
};

// One axis of a persistence image: samples v[0..n) and the Gaussian exponent factor inv < 0.
// On an arithmetic axis (step h), with u = t - v[p] at the sample p nearest to t,
//   exp(inv (u -+ s h)^2) = exp(inv u^2) * r^s * C[s],  r = exp(inv (h^2 -+ 2 u h)),
//   C[s] = exp(inv h^2 s (s - 1)),
// so a row costs three exponentials and a few products a sample (r^s by repeated products:
// relative error about s ulps); C is tabulated once. Going outwards from p both r^s and C[s]
// decrease, so values are flushed to 0 once below the smallest normal double (the exact
// ones are smaller still), which also keeps the products away from slow subnormals.
class GaussianAxis {
   public:
    GaussianAxis(const double* v, int64_t n, double inv)
        : v_(v), n_(n), inv_(inv), h_(arithmetic_step(v, n)) {
        if (h_ == 0.0 || n_ < 4) {
            h_ = 0.0;
            return;
        }
        c_ = std::exp(2.0 * h_ * h_ * inv_);
        table_.assign(static_cast<size_t>(n_), 0.0);
        for (int64_t s = 0; s < n_; ++s) {
            const double cs = std::exp(inv_ * h_ * h_ * static_cast<double>(s * (s - 1)));
            if (!(cs >= kTiny)) break;
            table_[s] = cs;
        }
    }

    // out[i] = scale * exp(inv (t - v[i])^2) for i < n.
    void row(double t, double scale, double* out) const {
        if (h_ == 0.0 || std::isnan(t)) {
            for (int64_t i = 0; i < n_; ++i) {
                const double u = t - v_[i];
                out[i] = std::exp(u * u * inv_) * scale;
            }
            return;
        }
        const double e = std::nearbyint((t - v_[0]) / h_);
        const int64_t p = !(e > 0.0) ? 0 : e >= static_cast<double>(n_ - 1) ? n_ - 1
                                                                          : static_cast<int64_t>(e);
        const double u = t - v_[p];
        const double g0 = std::exp(u * u * inv_);
        if (!(g0 >= kTiny)) {  // the largest value of the row
            std::fill(out, out + n_, 0.0 * scale);
            return;
        }
        const double right = std::exp(inv_ * (h_ * h_ - 2.0 * u * h_));
        // exp(inv (h^2 + 2 u h)) = c / right when right is in [c, 1] (p inside the range of t)
        const double left = right > 1e-200 && right <= 1.0
                                ? c_ / right
                                : std::exp(inv_ * (h_ * h_ + 2.0 * u * h_));
        const double peak = g0 * scale;
        out[p] = peak;
        run(peak, right, out + p, n_ - 1 - p, 1);
        run(peak, left, out + p, p, -1);
    }

   private:
    static constexpr double kTiny = std::numeric_limits<double>::min();

    // out[dir * s] = peak * r^s * C[s] for s = 1..len.
    void run(double peak, double r, double* out, int64_t len, int64_t dir) const {
        double power = 1.0;
        int64_t s = 1;
        for (; s <= len; ++s) {
            power *= r;
            const double f = power * table_[s];
            if (!(f >= kTiny)) break;
            out[dir * s] = peak * f;
        }
        for (; s <= len; ++s) out[dir * s] = 0.0 * peak;
    }

    const double* v_;
    int64_t n_;
    double inv_;
    double h_;
    double c_ = 0.0;
    std::vector<double> table_;
};

// img[y * nx + x] = sum_j gy[j * ny + y] * gx[j * nx + x] over j < m, for blocks of kWidth
// columns kept in registers.
template <int kWidth>
void outer_sums(const double* gx, const double* gy, int64_t m, int64_t nx, int64_t ny,
                int64_t x0, double* img) {
    for (int64_t y = 0; y < ny; ++y) {
        double acc[kWidth] = {};
        for (int64_t j = 0; j < m; ++j) {
            const double a = gy[j * ny + y];
            const double* src = gx + j * nx + x0;
            for (int q = 0; q < kWidth; ++q) acc[q] += a * src[q];
        }
        for (int q = 0; q < kWidth; ++q) img[y * nx + x0 + q] = acc[q];
    }
}

void image_of(const double* gx, const double* gy, int64_t m, int64_t nx, int64_t ny,
              double* img) {
    int64_t x0 = 0;
    for (; x0 + 8 <= nx; x0 += 8) outer_sums<8>(gx, gy, m, nx, ny, x0, img);
    for (; x0 + 2 <= nx; x0 += 2) outer_sums<2>(gx, gy, m, nx, ny, x0, img);
    if (x0 < nx) outer_sums<1>(gx, gy, m, nx, ny, x0, img);
}

// level[i], tent[i] = max, min of (level[i], tent[i]) for i < n (branch free); whether a
// value moved down is > 0 (if not, the levels below, all >= 0, would not change).
inline bool merge_level(double* __restrict level, double* __restrict tent, int64_t n) {
    double moved = 0.0;
    for (int64_t i = 0; i < n; ++i) {
        const double a = level[i], t = tent[i];
        const double down = std::min(a, t);
        level[i] = std::max(a, t);
        tent[i] = down;
        moved = std::max(moved, down);
    }
    return moved > 0.0;
}

}  // namespace

void check_offsets(const int64_t* offsets, int64_t k, int64_t n_pairs) {
    if (k < 0) throw std::invalid_argument("offsets must have at least one entry");
    if (offsets[0] != 0)
        throw std::invalid_argument("offsets[0] must be 0, got " + std::to_string(offsets[0]));
    for (int64_t g = 0; g < k; ++g)
        if (offsets[g + 1] < offsets[g])
            throw std::invalid_argument("offsets must be non-decreasing, but offsets[" +
                                        std::to_string(g + 1) + "] < offsets[" +
                                        std::to_string(g) + "]");
    if (offsets[k] != n_pairs)
        throw std::invalid_argument("offsets[-1] must be the number of pairs " +
                                    std::to_string(n_pairs) + ", got " +
                                    std::to_string(offsets[k]));
}

void landscapes(const double* pairs, const int64_t* offsets, int64_t k, const double* grid,
                int64_t R, int64_t K, double* out, int n_threads) {
    if (K < 1) throw std::invalid_argument("the number of landscapes must be >= 1");
    check_grid(grid, R, "grid");
    const SortedGrid sorted(grid, R);
    const int64_t width = K * R;
    parallel_blocks<std::vector<double>>(
        k, kBlock, n_threads, [&] { return std::vector<double>(static_cast<size_t>(R)); },
        [&](std::vector<double>& buffer, int64_t g) {
            // row[r * R + i]: the (r + 1)-th largest tent at grid point i (levels start at 0)
            double* row = out + g * width;
            std::fill(row, row + width, 0.0);
            double* tent = buffer.data();
            for (int64_t j = offsets[g]; j < offsets[g + 1]; ++j) {
                const double b = pairs[2 * j], d = pairs[2 * j + 1];
                if (!std::isfinite(b) || !std::isfinite(d)) continue;  // its tents are nan
                const double c = (b + d) / 2.0, h = (d - b) / 2.0;
                const int64_t lo = sorted.lower(b), hi = sorted.upper(d);
                if (lo >= hi) continue;
                for (int64_t i = lo; i < hi; ++i) tent[i] = h - std::fabs(grid[i] - c);
                // merge the tents into the levels, one level at a time: the larger stays,
                // the smaller moves down
                for (int64_t r = 0; r < K; ++r)
                    if (!merge_level(row + r * R + lo, tent + lo, hi - lo)) break;
            }
            for (int64_t i = 0; i < width; ++i) row[i] = kSqrt2 * row[i];
        });
}

void silhouettes(const double* pairs, const int64_t* offsets, int64_t k, const double* weights,
                 const double* grid, int64_t R, double* out, int n_threads) {
    check_grid(grid, R, "grid");
    const SortedGrid sorted(grid, R);
    parallel_blocks<int>(
        k, kBlock, n_threads, [] { return 0; },
        [&](int&, int64_t g) {
            double* row = out + g * R;
            std::fill(row, row + R, 0.0);
            double total = 0.0;
            for (int64_t j = offsets[g]; j < offsets[g + 1]; ++j) {
                const double b = pairs[2 * j], d = pairs[2 * j + 1], w = weights[j];
                total += w;
                const double c = (b + d) / 2.0, h = (d - b) / 2.0;
                const int64_t hi = sorted.upper(d);
                for (int64_t i = sorted.lower(b); i < hi; ++i) {
                    const double t = h - std::fabs(grid[i] - c);
                    if (t > 0.0) row[i] += w * t;
                }
            }
            if (total == 0.0) {
                std::fill(row, row + R, 0.0);
            } else {
                for (int64_t i = 0; i < R; ++i) row[i] = row[i] / total * kSqrt2;
            }
        });
}

void persistence_images(const double* pairs, const int64_t* offsets, int64_t k,
                        const double* weights, const double* xs, int64_t nx, const double* ys,
                        int64_t ny, double bandwidth, double* out, int n_threads) {
    if (nx < 0 || ny < 0) throw std::invalid_argument("image sizes must not be negative");
    if (!(bandwidth > 0.0) || !std::isfinite(bandwidth))
        throw std::invalid_argument("bandwidth must be a finite number > 0, got " +
                                    std::to_string(bandwidth));
    const double inv = -1.0 / (2.0 * bandwidth * bandwidth);
    const double norm = 2.0 * kPi * bandwidth * bandwidth;
    const int64_t size = nx * ny;
    const GaussianAxis xaxis(xs, nx, inv), yaxis(ys, ny, inv);
    struct Buffers {
        std::vector<double> gx, gy;  // (m, nx), (m, ny) factors of the points of a diagram
    };
    parallel_blocks<Buffers>(
        k, kBlock, n_threads, [] { return Buffers{}; },
        [&](Buffers& buf, int64_t g) {
            double* img = out + g * size;  // img[y * nx + x]
            int64_t m = 0;
            for (int64_t j = offsets[g]; j < offsets[g + 1]; ++j) {
                const double b = pairs[2 * j], d = pairs[2 * j + 1];
                const double w = weights[j] / norm;
                if (!std::isfinite(d) || w == 0.0) continue;
                if (buf.gx.size() < static_cast<size_t>((m + 1) * nx) ||
                    buf.gy.size() < static_cast<size_t>((m + 1) * ny)) {
                    buf.gx.resize(static_cast<size_t>(2 * (m + 1) * nx));
                    buf.gy.resize(static_cast<size_t>(2 * (m + 1) * ny));
                }
                xaxis.row(b, 1.0, buf.gx.data() + m * nx);
                yaxis.row(d - b, w, buf.gy.data() + m * ny);
                ++m;
            }
            image_of(buf.gx.data(), buf.gy.data(), m, nx, ny, img);
        });
}

}  // namespace gtda
