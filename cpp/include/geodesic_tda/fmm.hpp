// First-order fast marching on a triangle mesh (Kimmel & Sethian, "Computing
// geodesic paths on manifolds", PNAS 1998), run by Dijkstra's queue
// (dijkstra.hpp) with a relaxation of its own.
//
// A vertex C is updated from a triangle (C; A, B) once A and B are final:
// the smallest value over the segment AB of T(P) + |PC|, T linear between
// T(A) and T(B) (a planar wave through A and B), where that minimum lies
// inside the segment; at an end it is an edge update, which every popped
// vertex also makes along its edges. An angle of C larger than 90 degrees
// would let the wave reach C before the later of A and B, so such a
// triangle is split by a virtual corner D: the triangles across AB are
// unfolded into C's plane until one's far corner D falls in the cone of the
// directions at C within 90 degrees of both CA and CB, and C is updated from
// (C; A, D) and (C; D, B) instead. Where no D is found within a few
// triangles (a boundary, a non-manifold edge), the obtuse triangle itself is
// kept.
//
// Every update is stored at the vertex whose pop makes it (a "stencil"):
// (C; A, B) at A, to be made when A pops after B, and at B for the other
// order. It is computed from the earlier-popped corner's value T(A) and the
// difference T(B) - T(A) >= 0 (shift invariant, so well conditioned far
// from the source), and never returns less than T(B), the value being
// popped: accepted values stay non-decreasing (what the H0 sweep and the
// queue rely on) even where rounding or an unsplit obtuse angle would make
// an update non-causal. Equal values give the same number from both stencils
// of a triangle (the formula is then symmetric in its corners) and the
// geometry is computed symmetrically in the corners too, so results do not
// depend on the order of vertices, faces or a face's corners, nor on which of
// two tied vertices pops first.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <vector>

#include "geodesic_tda/dijkstra.hpp"
#include "geodesic_tda/graph.hpp"

namespace gtda {

// The update of `target` C from (C; A, B) made when B (the vertex whose list
// holds it) pops after A (`other`). With L = |AB| and lengths relative to
// L^2: a = (A - C).(A - B), c = (B - C).(B - A), x = (A - C).(B - C), b =
// twice the area of ABC. For delta = T(B) - T(A) in [0, L), the wave gives
// T(C) = T(A) + s with s = a delta + b sqrt(L^2 - delta^2), valid when it
// comes through the segment: c s + x delta >= 0 and a s - (a + x) delta >= 0.
//
// A stencil with other = -1 is a virtual edge instead: the update of C by
// T(B) + l2, l2 then the unfolded length |CB|.
struct FmmStencil {
    int32_t target;  // C (internal index)
    int32_t other;   // A (internal index), or -1
    double l2;       // L^2 (or a virtual edge's length)
    float a, b, c, x;
    int32_t pos;  // C's position in B's row when B has at most 64 neighbours, else -1
};

struct FmmStencils {
    std::vector<int64_t> row;         // stencils of internal vertex v: s[row[v] .. row[v+1])
    std::vector<FmmStencil> s;
    int64_t n_obtuse = 0;             // obtuse corners of proper faces
    int64_t n_split = 0;              // ... of which split by an unfolded corner
};

// Gives g the fast-marching metric: builds its stencils from the mesh
// (`vertices` n x 3, `faces` m x 3, as given to build_mesh_graph) and
// widens its queue's ring if a virtual corner reaches farther than an edge.
void enable_fmm(MeshGraph& g, const double* vertices, const int64_t* faces, int64_t n_faces);

// The update of one stencil for T(A) = da, T(B) = db >= da: the planar
// wave's value where it comes through AB, at least db; +inf where it does
// not (an edge update is then the answer).
inline double fmm_update(const FmmStencil& st, double da, double db) {
    const double delta = db - da;
    const double rest = st.l2 - delta * delta;
    if (!(rest > 0.0)) return std::numeric_limits<double>::infinity();
    const double a = st.a, c = st.c, x = st.x;
    const double s = a * delta + static_cast<double>(st.b) * std::sqrt(rest);
    if (c * s + x * delta < 0.0 || a * s - (a + x) * delta < 0.0) return std::numeric_limits<double>::infinity();
    return std::max(da + s, db);
}

inline int g_fmm_kind = 0;  // EXPERIMENT
inline double fmm_update_circle(const FmmStencil& st, double da, double db) {
    const double inf = std::numeric_limits<double>::infinity();
    const double delta = db - da;
    const double L = std::sqrt(st.l2);
    const double half = 0.5 * L;
    const double m = delta * (2.0 * da + delta) / (2.0 * L);
    const double hs2 = (da - half + m) * (da + half - m);
    if (!(hs2 >= 0.0)) return inf;
    const double hs = std::sqrt(hs2);
    const double hc = static_cast<double>(st.b) * L;
    const double q = 0.5 * (static_cast<double>(st.a) - static_cast<double>(st.c)) * L + m;
    const double xm = q * (hs / (hs + hc)) - m;
    if (!(std::fabs(xm) <= half)) return inf;
    const double hh = hc + hs;
    return std::max(std::sqrt(q * q + hh * hh), db);
}

// The relaxation of a popped vertex for DijkstraWorkspace::run (EdgeRelax):
// edge updates, then the stencils of the vertex, then the H0 records.
class FmmRelax {
  public:
    explicit FmmRelax(const FmmStencils& st) : st_(&st) {}

    template <bool RecordUpper, class Enqueue>
    void step(const MeshGraph& g, int32_t v, double dv, Node* nd, Enqueue& enqueue, uint32_t*& up) {
        using DJ = DijkstraWorkspace;
        const int64_t begin = g.row[v], end = g.row[v + 1], deg = end - begin;
        const int32_t* nb = g.col.data() + begin;
        const double* w = g.w.data() + begin;
        if (RecordUpper) nd[v].open = 0;
        const FmmStencil* s = st_->s.data() + st_->row[v];
        const FmmStencil* s_end = st_->s.data() + st_->row[v + 1];
        if (deg <= 64) {  // improved and unfinished neighbours as bit masks
            uint64_t improved = 0, open = 0;
            for (int64_t i = 0; i < deg; ++i) {
                Node& nu = nd[nb[i]];
                const double alt = dv + w[i];
                if (RecordUpper) open |= static_cast<uint64_t>(nu.open) << i;
                const bool better = alt < nu.d;
                nu.d = better ? alt : nu.d;
                improved |= static_cast<uint64_t>(better) << i;
            }
            for (; s != s_end; ++s) {
                double t;
                if (s->other >= 0) {
                    const Node& na = nd[s->other];
                    if (na.tag != DJ::kDone) continue;
                    t = g_fmm_kind ? fmm_update_circle(*s, na.d, dv) : fmm_update(*s, na.d, dv);
                } else {
                    t = dv + s->l2;  // along a virtual edge
                }
                Node& nc = nd[s->target];
                if (!(t < nc.d)) continue;  // a finished target has d <= dv <= t
                nc.d = t;
                if (s->pos >= 0)
                    improved |= uint64_t{1} << s->pos;
                else
                    enqueue(s->target);
            }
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
        // a hub: records for each unfinished neighbour; improved ones queued as they come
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
        for (; s != s_end; ++s) {
            double t;
            if (s->other >= 0) {
                const Node& na = nd[s->other];
                if (na.tag != DJ::kDone) continue;
                t = g_fmm_kind ? fmm_update_circle(*s, na.d, dv) : fmm_update(*s, na.d, dv);
            } else {
                t = dv + s->l2;
            }
            Node& nc = nd[s->target];
            if (!(t < nc.d)) continue;
            nc.d = t;
            enqueue(s->target);
        }
    }

  private:
    const FmmStencils* st_;
};

}  // namespace gtda
