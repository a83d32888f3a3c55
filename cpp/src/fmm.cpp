#include "geodesic_tda/fmm.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <stdexcept>
#include <utility>

namespace gtda {

namespace {

// Unfolding gives up after this many triangles (Kimmel and Sethian find the
// corner within a few on reasonable meshes).
constexpr int kMaxUnfold = 12;

struct Vec {
    double x, y, z;
};
inline Vec operator+(Vec p, Vec q) { return {p.x + q.x, p.y + q.y, p.z + q.z}; }
inline Vec operator-(Vec p, Vec q) { return {p.x - q.x, p.y - q.y, p.z - q.z}; }
inline Vec operator*(double t, Vec p) { return {t * p.x, t * p.y, t * p.z}; }
inline double dot(Vec p, Vec q) { return p.x * q.x + p.y * q.y + p.z * q.z; }
inline Vec cross(Vec p, Vec q) {
    return {p.y * q.z - p.z * q.y, p.z * q.x - p.x * q.z, p.x * q.y - p.y * q.x};
}
inline double norm(Vec p) { return std::sqrt(dot(p, p)); }

// Everything below is written so that exchanging the two corners A and B of
// a triangle (C; A, B) gives bitwise the same numbers: sums and products of
// two terms commute exactly, a negated vector has the same norm, and
// (-t)(-u) = t u.

class Builder {
  public:
    Builder(const MeshGraph& g, const double* vertices, const int64_t* faces, int64_t n_faces) : g_(g) {
        const size_t n = static_cast<size_t>(g.n);
        pos_.resize(n);
        for (size_t v = 0; v < n; ++v) {
            const double* p = vertices + 3 * static_cast<size_t>(g.perm[v]);
            pos_[v] = {p[0], p[1], p[2]};
        }
        for (int64_t f = 0; f < n_faces; ++f) {
            const int32_t a = g.inv[static_cast<size_t>(faces[3 * f])];
            const int32_t b = g.inv[static_cast<size_t>(faces[3 * f + 1])];
            const int32_t c = g.inv[static_cast<size_t>(faces[3 * f + 2])];
            if (a == b || b == c || a == c) continue;
            faces_.push_back({a, b, c});
        }
        edge_faces_.reserve(3 * faces_.size());
        for (size_t f = 0; f < faces_.size(); ++f)
            for (int k = 0; k < 3; ++k)
                edge_faces_.emplace_back(key(faces_[f][k], faces_[f][(k + 1) % 3]), static_cast<int64_t>(f));
        std::sort(edge_faces_.begin(), edge_faces_.end());
    }

    FmmStencils build(double& reach) {
        const size_t n = static_cast<size_t>(g_.n);
        FmmStencils out;
        out.tri.assign(2 * g_.col.size(), FmmCorner{0.0f, 0.0f});
        out.masks.assign(n, 0);
        std::vector<std::pair<int32_t, FmmExtra>> extra;  // (vertex, update), laid out by vertex below
        reach = 0.0;
        // The updates of C from (C; P, Q), P and Q at pp and qp (unfolded
        // places for a virtual corner): at Q for when Q pops after P, at P
        // for the reverse. Degenerate triangles make none.
        auto emit = [&](int32_t c, int32_t p, int32_t q, Vec pp, Vec qp, bool real) {
            const Vec cv = pos_[static_cast<size_t>(c)];
            const Vec pq = qp - pp;
            const double len = norm(pq);
            if (!(len > 0.0)) return;
            const double hc = norm(cross(pp - cv, qp - cv)) / len;
            const Vec u = (1.0 / len) * pq;
            const double q0 = dot(cv - 0.5 * (pp + qp), u);  // towards Q
            if (!(hc > 0.0) || !(hc < 1e300) || !(std::fabs(q0) < 1e300)) return;
            // len: the bits of the edge's g.w (the same sums), which the table's updates use
            const FmmTriangle towards_q{0.5 * len, {static_cast<float>(q0), static_cast<float>(hc)}};
            FmmTriangle towards_p = towards_q;
            towards_p.c.q0 = static_cast<float>(-q0);
            place(out, extra, q, c, p, towards_q, real);
            place(out, extra, p, c, q, towards_p, real);
            reach = std::max({reach, norm(pp - cv), norm(qp - cv)});
        };
        for (size_t f = 0; f < faces_.size(); ++f) {
            for (int k = 0; k < 3; ++k) {
                const int32_t c = faces_[f][k], a = faces_[f][(k + 1) % 3], b = faces_[f][(k + 2) % 3];
                const Vec cv = pos_[static_cast<size_t>(c)], av = pos_[static_cast<size_t>(a)],
                          bv = pos_[static_cast<size_t>(b)];
                if (dot(av - cv, bv - cv) >= 0.0) {
                    emit(c, a, b, av, bv, true);
                    continue;
                }
                ++out.n_obtuse;
                int32_t d = -1;
                Vec dv{};
                if (unfold(static_cast<int64_t>(f), c, a, b, d, dv)) {
                    ++out.n_split;
                    emit(c, a, d, av, dv, false);
                    emit(c, d, b, dv, bv, false);
                    const double len = norm(dv - cv);  // the virtual edge D -> C
                    extra.emplace_back(d, FmmExtra{c, -1, FmmTriangle{len, {0.0f, 0.0f}}});
                    reach = std::max(reach, len);
                } else {
                    emit(c, a, b, av, bv, true);
                }
            }
        }
        out.extra_row.assign(n + 1, 0);
        for (const auto& e : extra) ++out.extra_row[static_cast<size_t>(e.first) + 1];
        for (size_t v = 0; v < n; ++v) out.extra_row[v + 1] += out.extra_row[v];
        out.extra.resize(extra.size());
        std::vector<int64_t> fill(out.extra_row.begin(), out.extra_row.end() - 1);
        for (const auto& e : extra) out.extra[static_cast<size_t>(fill[static_cast<size_t>(e.first)]++)] = e.second;
        return out;
    }

  private:
    const MeshGraph& g_;
    std::vector<Vec> pos_;                       // internal order
    std::vector<std::array<int32_t, 3>> faces_;  // proper faces, internal indices
    std::vector<std::pair<uint64_t, int64_t>> edge_faces_;  // (edge key, face), sorted

    // Files the update of c at s (popped after `other`): in s's triangle
    // table when it is from a real face (s, other, c) of s's link (row of
    // <= 16), else in its list (a virtual corner's update never takes a
    // real face's place, even where the same three vertices make one).
    void place(FmmStencils& out, std::vector<std::pair<int32_t, FmmExtra>>& extra, int32_t s, int32_t c,
               int32_t other, const FmmTriangle& t, bool real) const {
        const int64_t b = g_.row[static_cast<size_t>(s)], deg = g_.row[static_cast<size_t>(s) + 1] - b;
        if (real && deg <= 16) {
            int64_t ic = -1, io = -1;
            for (int64_t i = 0; i < deg; ++i) {
                const int32_t u = g_.col[static_cast<size_t>(b + i)];
                if (u == c) ic = i;
                if (u == other) io = i;
            }
            const uint32_t link = g_.link[static_cast<size_t>(s)];
            auto prev = [&](int64_t i) { return i == 0 ? deg - 1 : i - 1; };
            if (ic >= 0 && io >= 0 && io == prev(ic) && (link >> ic & 1u)) {  // c = nb[i], other = nb[i - 1]
                out.tri[static_cast<size_t>(2 * (b + ic))] = t.c;
                out.masks[static_cast<size_t>(s)] |= 1u << ic;
                return;
            }
            if (ic >= 0 && io >= 0 && ic == prev(io) && (link >> io & 1u)) {  // c = nb[i - 1], other = nb[i]
                out.tri[static_cast<size_t>(2 * (b + io) + 1)] = t.c;
                out.masks[static_cast<size_t>(s)] |= 1u << (16 + io);
                return;
            }
        }
        extra.emplace_back(s, FmmExtra{c, other, t});
    }

    static uint64_t key(int32_t a, int32_t b) {
        if (a > b) std::swap(a, b);
        return (static_cast<uint64_t>(static_cast<uint32_t>(a)) << 32) | static_cast<uint32_t>(b);
    }

    // The face across edge (p, q) from face `from`, if the edge has exactly two.
    int64_t across(int32_t p, int32_t q, int64_t from) const {
        const uint64_t k = key(p, q);
        auto lo = std::lower_bound(edge_faces_.begin(), edge_faces_.end(), std::make_pair(k, int64_t{-1}));
        if (lo == edge_faces_.end() || lo->first != k) return -1;
        auto hi = lo + 1;
        if (hi == edge_faces_.end() || hi->first != k) return -1;  // a boundary edge
        if (hi + 1 != edge_faces_.end() && (hi + 1)->first == k) return -1;  // non-manifold
        if (lo->second == from) return hi->second;
        if (hi->second == from) return lo->second;
        return -1;
    }

    // For the obtuse corner C of face f = (C, A, B): unfolds the triangles
    // across AB into C's plane until one's far corner D lies in the cone of
    // directions within 90 degrees of CA and CB; D and its unfolded place.
    bool unfold(int64_t f, int32_t c, int32_t a, int32_t b, int32_t& d, Vec& dv) const {
        const Vec cv = pos_[static_cast<size_t>(c)];
        const Vec ca = pos_[static_cast<size_t>(a)] - cv, cb = pos_[static_cast<size_t>(b)] - cv;
        int32_t p = a, q = b;  // the edge crossed next, p on A's side of the cone
        Vec pu = pos_[static_cast<size_t>(a)], qu = pos_[static_cast<size_t>(b)];  // unfolded
        int64_t from = f;
        for (int step = 0; step < kMaxUnfold; ++step) {
            const int64_t h = across(p, q, from);
            if (h < 0) return false;
            const auto& fh = faces_[static_cast<size_t>(h)];
            const int32_t r = fh[0] != p && fh[0] != q ? fh[0] : (fh[1] != p && fh[1] != q ? fh[1] : fh[2]);
            if (r == c) return false;
            // r in its own face's frame: along (p, q) from their midpoint, and off it
            const Vec pr = pos_[static_cast<size_t>(p)], qr = pos_[static_cast<size_t>(q)];
            const Vec mid = 0.5 * (pr + qr), pq = qr - pr;
            const double lpq = norm(pq);
            if (!(lpq > 0.0)) return false;
            const Vec u = (1.0 / lpq) * pq;
            const Vec rm = pos_[static_cast<size_t>(r)] - mid;
            const double along = dot(rm, u);
            const double off = norm(rm - along * u);
            // the same in C's plane, away from C
            const Vec midu = 0.5 * (pu + qu), pqu = qu - pu;
            const double lu = norm(pqu);
            if (!(off > 0.0) || !(lu > 0.0)) return false;
            const Vec uu = (1.0 / lu) * pqu;
            const Vec w = midu - cv;
            const Vec perp = w - dot(w, uu) * uu;
            const double lp = norm(perp);
            if (!(lp > 0.0)) return false;
            const Vec ru = midu + along * uu + (off / lp) * perp;
            const double ta = dot(ru - cv, ca), tb = dot(ru - cv, cb);
            if (ta >= 0.0 && tb >= 0.0) {
                if (r == a || r == b) return false;
                d = r;
                dv = ru;
                return true;
            }
            if (ta < 0.0 && tb < 0.0) return false;
            if (tb < 0.0) {  // on A's side of the cone: the cone crosses (r, q)
                p = r;
                pu = ru;
            } else {
                q = r;
                qu = ru;
            }
            from = h;
        }
        return false;
    }
};

}  // namespace

void enable_fmm(MeshGraph& g, const double* vertices, const int64_t* faces, int64_t n_faces) {
    double reach = 0.0;
    auto st = std::make_shared<FmmStencils>(Builder(g, vertices, faces, n_faces).build(reach));
    // an update made at a popped vertex lies within `reach` of its value: the
    // ring must span that (with a bucket to spare for rounding)
    if (g.bucket_width > 0.0) {
        const double need = std::floor(reach / g.bucket_width) + 6;
        if (!(need <= double(1 << 22))) {
            g.bucket_width = 0.0;  // one bucket: a plain heap
            g.bucket_ring = 1;
        } else {
            while (g.bucket_ring < need) g.bucket_ring *= 2;
        }
    }
    g.fmm = std::move(st);
    g.metric = Metric::Fmm;
}

}  // namespace gtda
