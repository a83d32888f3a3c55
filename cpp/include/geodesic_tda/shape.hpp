// Local extrinsic shape around surface points, from a cloud of surface samples:
// the moments of the samples within growing balls (local PCA) and the
// thickness of the solid along the inward normal (a shape-diameter estimate).
#pragma once

#include <cstdint>

namespace gtda {

// For each query point q_i (queries (n, 3), unit outward normals (n, 3)) and
// the samples p_j (points (m, 3), unit outward normals (m, 3)):
//
// moments (n, n_radii, 10): for each radius r_k (`radii` increasing, > 0), over
//   the samples with |p_j - q_i| <= r_k, with d = p_j - q_i: the count, the
//   sums of d (x, y, z) and of d d^T (xx, xy, xz, yy, yz, zz);
// thickness (n, 2): over the samples "in the inward cone" of q_i -- the angle
//   between d and -n_i at most acos(cos_cone) (cos_cone in (0, 1]), the sample's own normal facing
//   along -n_i (n_j . -n_i > facing), and |d| > min_dist -- the distance to
//   the nearest one, and the median of the distances to the `n_nearest`
//   nearest ones (of those there are); NaN when the cone holds none.
//
// Each query is computed by the same sequential code whatever n_threads is,
// so results are bit-identical for any thread count. Throws
// std::invalid_argument for bad sizes or parameters.
void local_shape(const double* queries, const double* normals, int64_t n, const double* points,
                 const double* point_normals, int64_t m, const double* radii, int64_t n_radii,
                 double cos_cone, double facing, double min_dist, int64_t n_nearest,
                 double* moments, double* thickness, int n_threads);

}  // namespace gtda
