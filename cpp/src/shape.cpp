#include "geodesic_tda/shape.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

#include "geodesic_tda/parallel_impl.hpp"

namespace gtda {

namespace {
struct Scratch {
    std::vector<double> nearest;  // the n_nearest smallest cone distances so far, sorted
};
}  // namespace

void local_shape(const double* queries, const double* normals, int64_t n, const double* points,
                 const double* point_normals, int64_t m, const double* radii, int64_t n_radii,
                 double cos_cone, double facing, double min_dist, int64_t n_nearest,
                 double* moments, double* thickness, int n_threads) {
    if (n < 0 || m < 0) throw std::invalid_argument("local_shape: negative sizes");
    if (n_radii < 1) throw std::invalid_argument("local_shape: at least one radius is needed");
    for (int64_t k = 0; k < n_radii; ++k) {
        if (!(radii[k] > 0) || !std::isfinite(radii[k]) || (k > 0 && !(radii[k] > radii[k - 1])))
            throw std::invalid_argument("local_shape: radii must be finite, > 0 and increasing");
    }
    if (!(cos_cone > 0 && cos_cone <= 1))
        throw std::invalid_argument("local_shape: cos_cone must be in (0, 1]");
    if (!(facing >= -1 && facing <= 1))
        throw std::invalid_argument("local_shape: facing must be in [-1, 1]");
    if (!(min_dist >= 0) || !std::isfinite(min_dist))
        throw std::invalid_argument("local_shape: min_dist must be finite and >= 0");
    if (n_nearest < 1) throw std::invalid_argument("local_shape: n_nearest must be >= 1");
    std::vector<double> r2(static_cast<size_t>(n_radii));
    for (int64_t k = 0; k < n_radii; ++k) r2[k] = radii[k] * radii[k];
    const double min2 = min_dist * min_dist, cos2 = cos_cone * cos_cone;
    const double nan = std::numeric_limits<double>::quiet_NaN();
    const size_t keep = static_cast<size_t>(n_nearest);

    parallel_blocks<Scratch>(
        n, 64, n_threads, [] { return Scratch{}; },
        [&](Scratch& s, int64_t i) {
            const double qx = queries[3 * i], qy = queries[3 * i + 1], qz = queries[3 * i + 2];
            const double ux = -normals[3 * i], uy = -normals[3 * i + 1], uz = -normals[3 * i + 2];
            double* mom = moments + i * n_radii * 10;
            std::fill(mom, mom + n_radii * 10, 0.0);
            s.nearest.clear();
            for (int64_t j = 0; j < m; ++j) {
                const double dx = points[3 * j] - qx, dy = points[3 * j + 1] - qy,
                             dz = points[3 * j + 2] - qz;
                const double d2 = dx * dx + dy * dy + dz * dz;
                // the first ball holding the sample: summed into that bin, the bins are
                // accumulated outwards below
                int64_t k = 0;
                while (k < n_radii && d2 > r2[k]) ++k;
                if (k < n_radii) {
                    double* b = mom + k * 10;
                    b[0] += 1.0;
                    b[1] += dx, b[2] += dy, b[3] += dz;
                    b[4] += dx * dx, b[5] += dx * dy, b[6] += dx * dz;
                    b[7] += dy * dy, b[8] += dy * dz, b[9] += dz * dz;
                }
                if (d2 <= min2) continue;
                const double along = dx * ux + dy * uy + dz * uz;
                if (along <= 0 || along * along < cos2 * d2) continue;
                const double face = point_normals[3 * j] * ux + point_normals[3 * j + 1] * uy +
                                    point_normals[3 * j + 2] * uz;
                if (!(face > facing)) continue;
                const double d = std::sqrt(d2);
                auto& near = s.nearest;
                if (near.size() < keep) {
                    near.insert(std::upper_bound(near.begin(), near.end(), d), d);
                } else if (d < near.back()) {
                    near.pop_back();
                    near.insert(std::upper_bound(near.begin(), near.end(), d), d);
                }
            }
            for (int64_t k = 1; k < n_radii; ++k)
                for (int c = 0; c < 10; ++c) mom[k * 10 + c] += mom[(k - 1) * 10 + c];
            const auto& near = s.nearest;
            if (near.empty()) {
                thickness[2 * i] = thickness[2 * i + 1] = nan;
            } else {
                const size_t h = near.size();
                thickness[2 * i] = near[0];
                thickness[2 * i + 1] = h % 2 ? near[h / 2] : 0.5 * (near[h / 2 - 1] + near[h / 2]);
            }
        });
}

}  // namespace gtda
