// The local-shape kernel against its definition computed naively, thread
// invariance, the empty cases and bad parameters.
#include <algorithm>
#include <cmath>
#include <random>
#include <stdexcept>
#include <vector>

#include "check.hpp"
#include "geodesic_tda/shape.hpp"

namespace {

void unit(std::vector<double>& v) {
    for (size_t i = 0; i < v.size(); i += 3) {
        const double n = std::sqrt(v[i] * v[i] + v[i + 1] * v[i + 1] + v[i + 2] * v[i + 2]);
        for (int c = 0; c < 3; ++c) v[i + c] /= n;
    }
}

void test_against_definition() {
    std::mt19937_64 rng(11);
    std::normal_distribution<double> g;
    for (int round = 0; round < 30; ++round) {
        const int64_t n = 1 + round % 7, m = round * 13;
        std::vector<double> q(3 * n), nq(3 * n), p(3 * m), np_(3 * m);
        for (auto* v : {&q, &nq, &p, &np_})
            for (auto& x : *v) x = g(rng);
        unit(nq), unit(np_);
        const std::vector<double> radii = {0.5, 1.0, 2.5};
        const double cos_cone = 0.7, facing = 0.1, min_dist = 0.05;
        const int64_t keep = 1 + round % 4;
        std::vector<double> mom(n * 3 * 10), th(n * 2);
        gtda::local_shape(q.data(), nq.data(), n, p.data(), np_.data(), m, radii.data(), 3,
                          cos_cone, facing, min_dist, keep, mom.data(), th.data(), 2);
        for (int64_t i = 0; i < n; ++i) {
            std::vector<double> near;
            for (int k = 0; k < 3; ++k) {
                double e[10] = {0};
                for (int64_t j = 0; j < m; ++j) {
                    double d[3];
                    for (int c = 0; c < 3; ++c) d[c] = p[3 * j + c] - q[3 * i + c];
                    if (std::sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]) > radii[k]) continue;
                    e[0] += 1;
                    for (int c = 0; c < 3; ++c) e[1 + c] += d[c];
                    e[4] += d[0] * d[0], e[5] += d[0] * d[1], e[6] += d[0] * d[2];
                    e[7] += d[1] * d[1], e[8] += d[1] * d[2], e[9] += d[2] * d[2];
                }
                for (int c = 0; c < 10; ++c)
                    CHECK(std::abs(mom[(i * 3 + k) * 10 + c] - e[c]) <= 1e-9 * (1 + std::abs(e[c])),
                          "moment " + std::to_string(c) + " of radius " + std::to_string(k));
            }
            for (int64_t j = 0; j < m; ++j) {
                double d[3], along = 0, face = 0;
                for (int c = 0; c < 3; ++c) {
                    d[c] = p[3 * j + c] - q[3 * i + c];
                    along -= d[c] * nq[3 * i + c];
                    face -= np_[3 * j + c] * nq[3 * i + c];
                }
                const double r = std::sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
                if (r > min_dist && along > 0 && along >= cos_cone * r && face > facing) near.push_back(r);
            }
            std::sort(near.begin(), near.end());
            if (near.size() > static_cast<size_t>(keep)) near.resize(keep);
            if (near.empty()) {
                CHECK(std::isnan(th[2 * i]) && std::isnan(th[2 * i + 1]), "no cone sample: NaN");
            } else {
                const size_t h = near.size();
                const double med = h % 2 ? near[h / 2] : 0.5 * (near[h / 2 - 1] + near[h / 2]);
                CHECK(th[2 * i] == near[0], "nearest cone sample");
                CHECK(std::abs(th[2 * i + 1] - med) <= 1e-15 * med, "median of the nearest");
            }
        }
        std::vector<double> mom1(mom.size()), th1(th.size());
        gtda::local_shape(q.data(), nq.data(), n, p.data(), np_.data(), m, radii.data(), 3,
                          cos_cone, facing, min_dist, keep, mom1.data(), th1.data(), 1);
        CHECK(mom1 == mom, "thread count changes the moments");
        for (size_t i = 0; i < th.size(); ++i)
            CHECK(th1[i] == th[i] || (std::isnan(th1[i]) && std::isnan(th[i])), "thread count");
    }
}

void test_errors() {
    const double pt[3] = {0, 0, 0}, nrm[3] = {0, 0, 1};
    double mom[20], th[2];
    const double good[2] = {1.0, 2.0}, equal[2] = {1.0, 1.0}, neg[1] = {-1.0};
    auto run = [&](const double* radii, int64_t R, double cos_cone, int64_t keep) {
        gtda::local_shape(pt, nrm, 1, pt, nrm, 1, radii, R, cos_cone, 0.0, 0.0, keep, mom, th, 1);
    };
    CHECK(!gtda_test::throws<std::invalid_argument>([&] { run(good, 2, 0.5, 1); }), "valid call");
    CHECK(gtda_test::throws<std::invalid_argument>([&] { run(equal, 2, 0.5, 1); }), "equal radii");
    CHECK(gtda_test::throws<std::invalid_argument>([&] { run(neg, 1, 0.5, 1); }), "negative radius");
    CHECK(gtda_test::throws<std::invalid_argument>([&] { run(good, 0, 0.5, 1); }), "no radius");
    CHECK(gtda_test::throws<std::invalid_argument>([&] { run(good, 2, 0.0, 1); }), "cos_cone 0");
    CHECK(gtda_test::throws<std::invalid_argument>([&] { run(good, 2, 0.5, 0); }), "n_nearest 0");
    // no samples: empty balls, no thickness
    gtda::local_shape(pt, nrm, 1, pt, nrm, 0, good, 2, 0.5, 0.0, 0.0, 3, mom, th, 1);
    CHECK(mom[0] == 0 && mom[10] == 0 && std::isnan(th[0]), "no samples");
}

}  // namespace

int main() {
    test_against_definition();
    test_errors();
    return gtda_test::summary();
}
