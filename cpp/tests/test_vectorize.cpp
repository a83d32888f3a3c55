// C++-level tests of the batch vectorizers, independent of Python.
//
// References: direct evaluation of the definitions, one diagram at a time:
// every tent at every sample point, sorted (landscapes) or weighted and
// summed (silhouettes); the two-dimensional Gaussian evaluated as one
// exponential per pixel and point (images). Also: thread-count invariance
// (bit-identical), empty diagrams, degenerate and infinite grids, errors.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>
#include <limits>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include "check.hpp"
#include "geodesic_tda/vectorize.hpp"

namespace {


const double kInf = std::numeric_limits<double>::infinity();
const double kPi = 3.14159265358979323846;

struct Diagrams {
    std::vector<double> pairs;  // 2 N
    std::vector<int64_t> offsets{0};
    int64_t k() const { return static_cast<int64_t>(offsets.size()) - 1; }
    int64_t n() const { return static_cast<int64_t>(pairs.size() / 2); }
};

// Random diagrams, birth < death, some empty; `essential` adds (b, inf) points.
Diagrams random_diagrams(std::mt19937_64& rng, int k, int max_points, bool essential) {
    Diagrams D;
    std::normal_distribution<double> normal(0.0, 1.0);
    std::exponential_distribution<double> expo(1.0);
    for (int g = 0; g < k; ++g) {
        int m = (rng() % 5 == 0) ? 0 : 1 + static_cast<int>(rng() % max_points);
        for (int j = 0; j < m; ++j) {
            double b = normal(rng);
            // a few exact duplicates and zero-persistence points
            double d = (j % 7 == 3) ? b : b + expo(rng);
            if (j % 5 == 4 && j > 0) {
                b = D.pairs[D.pairs.size() - 2];
                d = D.pairs[D.pairs.size() - 1];
            }
            if (essential && j == 0) d = kInf;
            D.pairs.push_back(b);
            D.pairs.push_back(d);
        }
        D.offsets.push_back(D.n());
    }
    return D;
}

std::vector<double> linspace(double a, double b, int n) {
    std::vector<double> v(static_cast<size_t>(n));
    for (int i = 0; i < n; ++i) v[i] = n == 1 ? a : a + (b - a) * i / (n - 1);
    return v;
}

double tent(double b, double d, double x) {
    return std::max((d - b) / 2.0 - std::fabs(x - (b + d) / 2.0), 0.0);
}

std::vector<double> naive_landscapes(const Diagrams& D, const std::vector<double>& grid, int K) {
    const int64_t R = static_cast<int64_t>(grid.size());
    std::vector<double> out;
    for (int64_t g = 0; g < D.k(); ++g)
        for (int r = 0; r < K; ++r)
            for (int64_t i = 0; i < R; ++i) {
                std::vector<double> t;
                for (int64_t j = D.offsets[g]; j < D.offsets[g + 1]; ++j)
                    t.push_back(tent(D.pairs[2 * j], D.pairs[2 * j + 1], grid[i]));
                while (static_cast<int>(t.size()) < K) t.push_back(0.0);
                std::sort(t.begin(), t.end(), std::greater<double>());
                out.push_back(std::sqrt(2.0) * t[r]);
            }
    return out;
}

std::vector<double> naive_silhouettes(const Diagrams& D, const std::vector<double>& w,
                                      const std::vector<double>& grid) {
    std::vector<double> out;
    for (int64_t g = 0; g < D.k(); ++g) {
        double total = 0.0;
        for (int64_t j = D.offsets[g]; j < D.offsets[g + 1]; ++j) total += w[j];
        for (double x : grid) {
            double s = 0.0;
            for (int64_t j = D.offsets[g]; j < D.offsets[g + 1]; ++j)
                s += w[j] / total * tent(D.pairs[2 * j], D.pairs[2 * j + 1], x);
            out.push_back(total == 0.0 ? 0.0 : std::sqrt(2.0) * s);
        }
    }
    return out;
}

std::vector<double> naive_images(const Diagrams& D, const std::vector<double>& w,
                                 const std::vector<double>& xs, const std::vector<double>& ys,
                                 double s) {
    std::vector<double> out;
    for (int64_t g = 0; g < D.k(); ++g)
        for (double y : ys)
            for (double x : xs) {
                double v = 0.0;
                for (int64_t j = D.offsets[g]; j < D.offsets[g + 1]; ++j) {
                    const double b = D.pairs[2 * j], p = D.pairs[2 * j + 1] - b;
                    if (!std::isfinite(p)) continue;
                    const double q = (b - x) * (b - x) + (p - y) * (p - y);
                    v += w[j] * std::exp(-q / (2 * s * s)) / (2 * kPi * s * s);
                }
                out.push_back(v);
            }
    return out;
}

double max_rel_diff(const std::vector<double>& a, const std::vector<double>& b) {
    if (a.size() != b.size()) return kInf;
    double m = 0.0;
    for (size_t i = 0; i < a.size(); ++i)
        m = std::max(m, std::fabs(a[i] - b[i]) / std::max(1.0, std::fabs(b[i])));
    return m;
}

void test_landscapes() {
    std::mt19937_64 rng(7);
    for (int trial = 0; trial < 60; ++trial) {
        Diagrams D = random_diagrams(rng, 1 + trial % 9, 1 + trial % 25, false);
        const int K = 1 + trial % 7;
        const int R = 1 + static_cast<int>(rng() % 40);
        std::vector<double> grid = linspace(-3.0 + 0.01 * trial, 3.0, R);
        if (trial % 10 == 9) grid.assign(static_cast<size_t>(R), 0.25);  // degenerate grid
        if (trial % 10 == 8) {                                            // infinite ends
            grid.front() = -kInf;
            grid.back() = kInf;
        }
        std::vector<double> want = naive_landscapes(D, grid, K);
        for (int threads : {1, 3}) {
            std::vector<double> got(static_cast<size_t>(D.k() * K * R), -1.0);
            gtda::landscapes(D.pairs.data(), D.offsets.data(), D.k(), grid.data(), R, K,
                             got.data(), threads);
            CHECK(max_rel_diff(got, want) < 1e-13,
                  "landscapes trial " + std::to_string(trial) + " threads " +
                      std::to_string(threads));
        }
    }
}

void test_silhouettes() {
    std::mt19937_64 rng(8);
    std::uniform_real_distribution<double> unif(0.0, 2.0);
    for (int trial = 0; trial < 60; ++trial) {
        Diagrams D = random_diagrams(rng, 1 + trial % 9, 1 + trial % 25, false);
        std::vector<double> w(static_cast<size_t>(D.n()));
        for (auto& x : w) x = trial % 3 == 0 ? 1.0 : unif(rng);
        if (trial % 4 == 1 && D.n() > 0) w.assign(w.size(), 0.0);  // zero total weight
        const int R = 1 + static_cast<int>(rng() % 40);
        std::vector<double> grid = linspace(-3.0, 3.0 - 0.01 * trial, R);
        if (trial % 10 == 8) grid.back() = kInf;
        std::vector<double> want = naive_silhouettes(D, w, grid);
        for (int threads : {1, 3}) {
            std::vector<double> got(static_cast<size_t>(D.k() * R), -1.0);
            gtda::silhouettes(D.pairs.data(), D.offsets.data(), D.k(), w.data(), grid.data(), R,
                              got.data(), threads);
            CHECK(max_rel_diff(got, want) < 1e-13,
                  "silhouettes trial " + std::to_string(trial));
        }
    }
}

void test_images() {
    std::mt19937_64 rng(9);
    std::uniform_real_distribution<double> unif(0.0, 2.0);
    for (int trial = 0; trial < 40; ++trial) {
        Diagrams D = random_diagrams(rng, 1 + trial % 9, 1 + trial % 25, trial % 2 == 1);
        std::vector<double> w(static_cast<size_t>(D.n()));
        for (auto& x : w) x = trial % 3 == 0 ? 1.0 : unif(rng);
        // sizes past the re-anchoring period of the recurrence, a decreasing axis, a
        // non-arithmetic one, and a bandwidth small enough to underflow
        const int nx = 1 + static_cast<int>(rng() % 45), ny = 1 + static_cast<int>(rng() % 45);
        const double s = trial % 4 == 0 ? 0.05 : 0.7;
        std::vector<double> xs = linspace(-2.0, 2.0, nx), ys = linspace(0.0, 3.0, ny);
        if (trial % 5 == 2) xs = linspace(2.0, -2.5, nx);
        if (trial % 5 == 3)
            for (size_t i = 0; i < ys.size(); ++i) ys[i] = 0.01 * static_cast<double>(i * i);
        std::vector<double> want = naive_images(D, w, xs, ys, s);
        for (int threads : {1, 3}) {
            std::vector<double> got(static_cast<size_t>(D.k() * nx * ny), -1.0);
            gtda::persistence_images(D.pairs.data(), D.offsets.data(), D.k(), w.data(), xs.data(),
                                     nx, ys.data(), ny, s, got.data(), threads);
            CHECK(max_rel_diff(got, want) < 1e-12, "images trial " + std::to_string(trial));
        }
    }
}

// Tiny values, relative to themselves: grid steps far larger than the bandwidth, points
// outside the image range on either side, increasing and decreasing axes.
void test_image_tails() {
    const double s = 0.04;
    std::vector<double> pairs, w;
    std::vector<int64_t> offsets{0};
    for (double b : {-3.3, -2.4, -2.05, -0.3, 0.0, 1.7, 2.02, 2.3, 2.9}) {
        pairs.push_back(b);
        pairs.push_back(b + 0.5);
        w.push_back(1.0);
        offsets.push_back(static_cast<int64_t>(w.size()));
    }
    Diagrams D;
    D.pairs = pairs;
    D.offsets = offsets;
    for (int reversed = 0; reversed < 2; ++reversed) {
        std::vector<double> xs = reversed ? linspace(2.0, -2.0, 9) : linspace(-2.0, 2.0, 9);
        std::vector<double> ys{0.5};
        std::vector<double> want = naive_images(D, w, xs, ys, s);
        std::vector<double> got(want.size(), -1.0);
        gtda::persistence_images(D.pairs.data(), D.offsets.data(), D.k(), w.data(), xs.data(), 9,
                                 ys.data(), 1, s, got.data(), 1);
        double worst = 0.0;
        for (size_t i = 0; i < want.size(); ++i) {
            if (want[i] > 1e-290)
                worst = std::max(worst, std::fabs(got[i] - want[i]) / want[i]);
            else
                worst = std::max(worst, got[i] > 1e-290 ? 1.0 : 0.0);
        }
        CHECK(worst < 1e-11, "image tails, reversed " + std::to_string(reversed) + ": " +
                                 std::to_string(worst));
    }
}

void test_thread_invariance() {
    std::mt19937_64 rng(10);
    Diagrams all = random_diagrams(rng, 3000, 40, false);
    std::vector<double> w(static_cast<size_t>(all.n()), 1.0);
    std::vector<double> grid = linspace(-3.0, 3.0, 50), ys = linspace(0.0, 3.0, 20);
    auto run = [&](int threads) {
        std::vector<double> a(static_cast<size_t>(all.k() * 5 * 50));
        std::vector<double> b(static_cast<size_t>(all.k() * 50));
        std::vector<double> c(static_cast<size_t>(all.k() * 50 * 20));
        gtda::landscapes(all.pairs.data(), all.offsets.data(), all.k(), grid.data(), 50, 5,
                         a.data(), threads);
        gtda::silhouettes(all.pairs.data(), all.offsets.data(), all.k(), w.data(), grid.data(),
                          50, b.data(), threads);
        gtda::persistence_images(all.pairs.data(), all.offsets.data(), all.k(), w.data(),
                                 grid.data(), 50, ys.data(), 20, 0.3, c.data(), threads);
        a.insert(a.end(), b.begin(), b.end());
        a.insert(a.end(), c.begin(), c.end());
        return a;
    };
    const std::vector<double> one = run(1);
    for (int threads : {2, 4, 7}) CHECK(run(threads) == one, "threads " + std::to_string(threads));
}

void test_empty_and_errors() {
    // no diagrams at all, and only empty diagrams
    std::vector<int64_t> none{0}, empties{0, 0, 0};
    std::vector<double> grid = linspace(0.0, 1.0, 4), out(3 * 4 * 2, -1.0), w;
    gtda::landscapes(nullptr, none.data(), 0, grid.data(), 4, 3, out.data(), 2);
    gtda::landscapes(nullptr, empties.data(), 2, grid.data(), 4, 3, out.data(), 2);
    CHECK(std::all_of(out.begin(), out.end(), [](double v) { return v == 0.0; }), "empty");
    std::fill(out.begin(), out.end(), -1.0);
    gtda::silhouettes(nullptr, empties.data(), 2, w.data(), grid.data(), 4, out.data(), 1);
    CHECK(std::all_of(out.begin(), out.begin() + 8, [](double v) { return v == 0.0; }), "empty");
    std::fill(out.begin(), out.end(), -1.0);
    gtda::persistence_images(nullptr, empties.data(), 2, w.data(), grid.data(), 4, grid.data(), 3,
                             1.0, out.data(), 1);
    CHECK(std::all_of(out.begin(), out.end(), [](double v) { return v == 0.0; }), "empty");

    std::vector<double> pairs{0.0, 1.0, 0.5, 2.0}, ones{1.0, 1.0};
    std::vector<int64_t> offs{0, 2};

    // a point at infinite death has no tent: landscapes skip it, silhouettes count its weight
    {
        std::vector<double> with_inf{0.0, 1.0, -1.0, kInf, 0.5, 2.0}, w3{1.0, 2.0, 1.0};
        std::vector<int64_t> offs3{0, 3};
        std::vector<double> a(3 * 4), b(3 * 4), s3(4), s2(4);
        gtda::landscapes(with_inf.data(), offs3.data(), 1, grid.data(), 4, 3, a.data(), 1);
        gtda::landscapes(pairs.data(), offs.data(), 1, grid.data(), 4, 3, b.data(), 1);
        CHECK(a == b, "landscapes skip (b, inf)");
        gtda::silhouettes(with_inf.data(), offs3.data(), 1, w3.data(), grid.data(), 4, s3.data(),
                          1);
        gtda::silhouettes(pairs.data(), offs.data(), 1, ones.data(), grid.data(), 4, s2.data(), 1);
        bool scaled = true;
        for (int i = 0; i < 4; ++i) scaled = scaled && std::fabs(s3[i] * 4.0 - s2[i] * 2.0) < 1e-15;
        CHECK(scaled, "silhouettes: (b, inf) weighs but adds no tent");
    }
    std::vector<double> bad_grid{0.0, 1.0, 0.5};
    CHECK(gtda_test::throws<std::invalid_argument>([&] {
              gtda::landscapes(pairs.data(), offs.data(), 1, bad_grid.data(), 3, 1, out.data(), 1);
          }),
          "unsorted grid");
    std::vector<double> nan_grid{0.0, std::nan("")};
    CHECK(gtda_test::throws<std::invalid_argument>([&] {
              gtda::silhouettes(pairs.data(), offs.data(), 1, ones.data(), nan_grid.data(), 2,
                                out.data(), 1);
          }),
          "nan grid");
    CHECK(gtda_test::throws<std::invalid_argument>([&] {
              gtda::landscapes(pairs.data(), offs.data(), 1, grid.data(), 4, 0, out.data(), 1);
          }),
          "K = 0");
    CHECK(gtda_test::throws<std::invalid_argument>([&] {
              gtda::persistence_images(pairs.data(), offs.data(), 1, ones.data(), grid.data(), 2,
                                       grid.data(), 2, 0.0, out.data(), 1);
          }),
          "bandwidth 0");
    std::vector<int64_t> bad1{1, 2}, bad2{0, 3}, bad3{0, 2, 1, 2};
    CHECK(gtda_test::throws<std::invalid_argument>([&] { gtda::check_offsets(bad1.data(), 1, 2); }), "offsets[0] != 0");
    CHECK(gtda_test::throws<std::invalid_argument>([&] { gtda::check_offsets(bad2.data(), 1, 2); }), "offsets[-1] != N");
    CHECK(gtda_test::throws<std::invalid_argument>([&] { gtda::check_offsets(bad3.data(), 3, 2); }), "decreasing offsets");
    gtda::check_offsets(offs.data(), 1, 2);
}

}  // namespace

int main() {
    test_landscapes();
    test_silhouettes();
    test_images();
    test_image_tails();
    test_thread_invariance();
    test_empty_and_errors();
    return gtda_test::summary();
}
