// First-order fast marching on a triangle mesh, run by Dijkstra's queue
// (dijkstra.hpp) with a relaxation of its own (Kimmel & Sethian, "Computing
// geodesic paths on manifolds", PNAS 1998, for the scheme and the splitting
// of obtuse angles; the update is the virtual point source of Novotni &
// Klein, "Computing geodesic distances on triangular meshes", WSCG 2002).
//
// A vertex C is updated from a triangle (C; A, B) once A and B are final:
// unfolded into the triangle's plane, the point S on the far side of AB from
// C with |SA| = T(A) and |SB| = T(B) is where the distance would come from if
// it came from one point, and T(C) = |SC| where the segment SC crosses AB.
// Elsewhere (and where no such S exists) the answer is an edge update, which
// every popped vertex also makes along its edges. Exact where the surface is
// flat around the source, this is first order on curved surfaces as the
// planar wave of Kimmel and Sethian is (which measured 3 to 10 times less
// accurate on scanned meshes: benchmarks/results/bench_geodesic.md).
//
// An angle of C larger than 90 degrees would let the distance reach C before
// the later of A and B, so such a triangle is split by a virtual corner D:
// the triangles across AB are unfolded into C's plane until one's far corner
// D falls in the cone of the directions at C within 90 degrees of both CA and
// CB, and C is updated from (C; A, D) and (C; D, B) instead, and along the
// virtual edge DC. Where no D is found within a few triangles (a boundary, a
// non-manifold edge), the obtuse triangle itself is kept. What no split
// mends: a sliver whose nearly flat corner C is nearer the source than the
// corner across its long side gets no causal update, hence an edge update
// (measured: a few percent at worst on a flat grid, locally).
//
// Every update is stored at the vertex whose pop makes it: (C; A, B) at A,
// to be made when A pops after B, and at B for the other order. It never
// returns less than T(B), the value being popped: accepted values stay
// non-decreasing (which the H0 sweep and the queue rely on) even where
// rounding or an unsplit obtuse angle would make an update non-causal. The
// update is a symmetric function of its two corners when their values are
// equal, and the geometry is computed symmetrically in the corners, so
// results depend neither on the order of vertices, faces or a face's
// corners, nor on which of two tied vertices pops first.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <vector>

#include "geodesic_tda/dijkstra.hpp"
#include "geodesic_tda/graph.hpp"

namespace gtda {

// The geometry of the update of C from (C; A, B), A the earlier-popped
// corner, in the frame of AB: origin at its midpoint, axis towards B. In
// floats: a relative 6e-8 of the triangle's size, far below the scheme's
// error, for half the memory the queue's runs read.
struct FmmCorner {
    float q0;  // C's coordinate along the axis
    float hc;  // C's distance from line AB (> 0)
};
struct FmmTriangle {
    double half;  // |AB| / 2, bitwise half the edge's g.w (a virtual edge: its length)
    FmmCorner c;
};

// An update kept in a list: (C; A, B) with A = `other`, or with other = -1 a
// virtual edge B -> C of length tri.half.
struct FmmExtra {
    int32_t target;
    int32_t other;
    FmmTriangle tri;
};

struct FmmStencils {
    // The updates at v from the triangles (v, nb[i - 1], nb[i]) of its link
    // (graph.hpp; rows of up to 16): tri[2 (row[v] + i)] updates nb[i] (when
    // nb[i - 1] is final), tri[2 (row[v] + i) + 1] updates nb[i - 1]; bit i
    // of the low (high) half of masks[v] says the first (second) is there.
    // |AB| is the edge's length (g.w), read with it.
    std::vector<FmmCorner> tri;
    std::vector<uint32_t> masks;
    // Every other update at v: extra[extra_row[v] .. extra_row[v + 1]).
    std::vector<int64_t> extra_row;
    std::vector<FmmExtra> extra;
    int64_t n_obtuse = 0;  // obtuse corners of proper faces
    int64_t n_split = 0;   // ... of which split by an unfolded corner
};

// Gives g the fast-marching metric: builds its stencils from the mesh
// (`vertices` n x 3, `faces` m x 3, as given to build_mesh_graph) and
// widens its queue's ring if a virtual corner reaches farther than an edge.
void enable_fmm(MeshGraph& g, const double* vertices, const int64_t* faces, int64_t n_faces);

// T(C) from T(A) = da <= T(B) = db: |SC| where SC crosses AB, at least db;
// +inf where it does not or there is no S (an edge update is then the
// answer). Branch-free: whether SC crosses AB is as good as random.
inline double fmm_update(double half, FmmCorner t, double da, double db) {
    const double m = (db - da) * (da + db) * (0.25 / half);  // -(S's coordinate)
    const double hs2 = (da - half + m) * (da + half - m);
    const double hs = std::sqrt(std::max(hs2, 0.0)), hc = t.hc;
    const double q = static_cast<double>(t.q0) + m;  // C's coordinate - S's
    const double h = hs + hc;                         // > 0
    // SC meets the axis at q hs / h - m: inside the segment?
    const bool through = hs2 >= 0.0 && std::fabs(q * hs - m * h) <= half * h;
    const double d = std::max(std::sqrt(q * q + h * h), db);
    // through ? d : inf, as bit operations (compilers branch on the ternary)
    uint64_t bits, inf;
    const double infinity = std::numeric_limits<double>::infinity();
    std::memcpy(&bits, &d, sizeof bits);
    std::memcpy(&inf, &infinity, sizeof inf);
    const uint64_t keep = 0 - static_cast<uint64_t>(through);
    bits = (bits & keep) | (inf & ~keep);
    double out;
    std::memcpy(&out, &bits, sizeof out);
    return out;
}
inline double fmm_update(const FmmTriangle& t, double da, double db) {
    return fmm_update(t.half, t.c, da, db);
}

// The relaxation of a popped vertex for DijkstraWorkspace::run (EdgeRelax):
// edge updates, the triangle updates whose other corner is final and whose
// target is not, then the H0 records.
class FmmRelax {
  public:
    explicit FmmRelax(const FmmStencils& st) : st_(&st), fire_(16) {}

    template <bool RecordUpper, class Enqueue>
    void step(const MeshGraph& g, int32_t v, double dv, Node* nd, Enqueue& enqueue, uint32_t*& up, int32_t next) {
        using DJ = DijkstraWorkspace;
        const int64_t begin = g.row[v], end = g.row[v + 1], deg = end - begin;
        const int32_t* nb = g.col.data() + begin;
        const double* w = g.w.data() + begin;
        nd[v].open = 0;  // the triangle updates read it in every run
        const FmmCorner* tri = st_->tri.data() + 2 * begin;
        {  // what the likely next vertex reads (the tables are read out of cache on big meshes)
            const int64_t nx = g.row[next];
            const char* t = reinterpret_cast<const char*>(st_->tri.data() + 2 * nx);
            __builtin_prefetch(t);
            __builtin_prefetch(t + 64);
            __builtin_prefetch(g.col.data() + nx);
            __builtin_prefetch(g.w.data() + nx);
            __builtin_prefetch(st_->extra.data() + st_->extra_row[next]);
        }
        if (deg <= 64) {  // improved and unfinished neighbours as bit masks
            uint64_t improved = 0, open = 0;
            for (int64_t i = 0; i < deg; ++i) {
                Node& nu = nd[nb[i]];
                const double alt = dv + w[i];
                open |= static_cast<uint64_t>(nu.open) << i;
                const bool better = alt < nu.d;
                nu.d = better ? alt : nu.d;
                improved |= static_cast<uint64_t>(better) << i;
            }
            if (deg >= 2 && deg <= 16) {  // a triangle needs two neighbours
                const uint32_t mk = st_->masks[static_cast<size_t>(v)];
                const uint64_t before = (open << 1) | (open >> (deg - 1));  // bit i: nb[i - 1] unfinished
                for (uint64_t f = open & ~before & (mk & 0xFFFFu); f != 0; f &= f - 1) {
                    const int64_t i = __builtin_ctzll(f), j = i == 0 ? deg - 1 : i - 1;
                    const double t = fmm_update(0.5 * w[j], tri[2 * i], nd[nb[j]].d, dv);
                    Node& nc = nd[nb[i]];
                    const bool better = t < nc.d;
                    nc.d = better ? t : nc.d;
                    improved |= static_cast<uint64_t>(better) << i;
                }
                for (uint64_t f = before & ~open & (mk >> 16); f != 0; f &= f - 1) {
                    const int64_t i = __builtin_ctzll(f), j = i == 0 ? deg - 1 : i - 1;
                    const double t = fmm_update(0.5 * w[i], tri[2 * i + 1], nd[nb[i]].d, dv);
                    Node& nc = nd[nb[j]];
                    const bool better = t < nc.d;
                    nc.d = better ? t : nc.d;
                    improved |= static_cast<uint64_t>(better) << j;
                }
            }
            extras(v, dv, nd, enqueue);
            if (RecordUpper) {
                if (deg == 0) {
                    *up++ = static_cast<uint32_t>(v) | DJ::kLast;
                } else if (deg <= 16) {
                    up = DJ::record_runs(open, deg, nd[v].link, nb, v, up);
                } else {  // a record for each unfinished neighbour, or v's birth
                    uint32_t* first = up;
                    for (uint64_t m = open; m != 0; m &= m - 1)
                        *up++ = static_cast<uint32_t>(nb[__builtin_ctzll(m)]);
                    if (up == first) *up++ = static_cast<uint32_t>(v);
                    up[-1] |= DJ::kLast;
                }
            }
            for (; improved != 0; improved &= improved - 1) enqueue(nb[__builtin_ctzll(improved)]);
            return;
        }
        // a hub: a record for each unfinished neighbour; the improved queued as they come
        uint32_t* first = up;
        for (int64_t i = 0; i < deg; ++i) {
            Node& nu = nd[nb[i]];
            if (RecordUpper && nu.open) *up++ = static_cast<uint32_t>(nb[i]);
            const double alt = dv + w[i];
            if (alt < nu.d) {
                nu.d = alt;
                enqueue(nb[i]);
            }
        }
        if (RecordUpper) {
            if (up == first) *up++ = static_cast<uint32_t>(v);
            up[-1] |= DJ::kLast;
        }
        extras(v, dv, nd, enqueue);
    }

  private:
    const FmmStencils* st_;

    std::vector<int32_t> fire_;  // extras(): the updates to make

    // The listed updates of v whose target is unfinished and whose other
    // corner is final: picked without a branch (as good as random), then made.
    template <class Enqueue>
    void extras(int32_t v, double dv, Node* nd, Enqueue& enqueue) {
        const int64_t lo = st_->extra_row[static_cast<size_t>(v)], hi = st_->extra_row[static_cast<size_t>(v) + 1];
        if (lo == hi) return;
        const FmmExtra* e = st_->extra.data() + lo;
        const size_t count = static_cast<size_t>(hi - lo);
        if (fire_.size() < count) fire_.resize(count);
        int32_t* fire = fire_.data();
        size_t n_fire = 0;
        for (size_t k = 0; k < count; ++k) {
            const int32_t o = e[k].other;
            const bool ready = (o < 0) | (nd[o < 0 ? v : o].open == 0);  // v itself is finished
            fire[n_fire] = static_cast<int32_t>(k);
            n_fire += static_cast<size_t>(ready & (nd[e[k].target].open != 0));
        }
        for (size_t k = 0; k < n_fire; ++k) {
            const FmmExtra& x = e[fire[k]];
            Node& nc = nd[x.target];
            const double t = x.other >= 0 ? fmm_update(x.tri, nd[x.other].d, dv) : dv + x.tri.half;
            if (t < nc.d) {
                nc.d = t;
                enqueue(x.target);
            }
        }
    }
};

}  // namespace gtda
