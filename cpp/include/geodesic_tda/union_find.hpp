// 0-dimensional persistence of f = -d over the reached part of a MeshGraph.
//
// Vertices are swept in the reverse of Dijkstra's pop order, i.e. by
// increasing f = -d, so no sort is needed. The sweep reuses the Dijkstra
// workspace's nodes: a node's tag becomes its union-find parent once the
// vertex enters the filtration (tags < 0 mean "not yet"), and a root's aux is
// the eldest vertex of its component, whose value is the component's birth.
// Union by rank with path halving; the elder rule decides which component
// dies at a merge. A vertex joining an existing component is pointed straight
// at its root, so most finds take one step.
#pragma once

#include <cstdint>
#include <vector>

#include "geodesic_tda/dijkstra.hpp"
#include "geodesic_tda/graph.hpp"

namespace gtda {

class H0Workspace {
  public:
    explicit H0Workspace(int32_t n) : rank_(static_cast<size_t>(n), 0) {}

    // Appends the (birth, death) pairs with death - birth > min_persistence to
    // `out` (interleaved) and returns the birth of the essential class. Must be
    // called after DijkstraWorkspace::run<true> and before its reset().
    template <class DJ>
    double run(const MeshGraph& g, DJ& dj, double min_persistence,
               std::vector<double>& out) {
        const int64_t* row = g.row.data();
        const int32_t* col = g.col.data();
        Node* nd = dj.nodes.data();
        uint8_t* rank = rank_.data();
        const std::vector<int32_t>& order = dj.order;
        for (size_t k = order.size(); k-- > 0;) {
            const int32_t v = order[k];
            const int64_t begin = row[v];
            const int64_t deg = row[v + 1] - begin;
            int32_t rv = -1;  // root of v's component once v has joined one
            if (deg <= 32) {
                // Neighbours already in the filtration (popped after v), as a
                // mask from Dijkstra: bit b stands for slot deg - 1 - b.
                uint32_t upper = static_cast<uint32_t>(nd[v].aux);
                const int32_t* last = col + begin + deg - 1;
                if (upper) {
                    rv = find(nd, nd[last[-__builtin_ctz(upper)]].tag);
                    nd[v].tag = rv;  // v joins that component; its own dies at once
                    upper &= upper - 1;
                    while (upper) {
                        const int32_t p = nd[last[-__builtin_ctz(upper)]].tag;
                        upper &= upper - 1;
                        if (p != rv) rv = meet(nd, rank, p, v, rv, min_persistence, out);
                    }
                }
            } else {
                for (int64_t e = begin; e < begin + deg; ++e) {
                    const int32_t p = nd[col[e]].tag;
                    if (p < 0 || p == rv) continue;
                    if (rv < 0) {
                        rv = find(nd, p);
                        nd[v].tag = rv;
                    } else {
                        rv = meet(nd, rank, p, v, rv, min_persistence, out);
                    }
                }
            }
            if (rv < 0) {  // a component is born at v
                nd[v].tag = v;
                nd[v].aux = v;
                rank[v] = 0;
            }
        }
        return order.empty() ? 0.0 : -nd[order.back()].d;
    }

  private:
    std::vector<uint8_t> rank_;  // meaningful for roots only (set at birth)

    // v, already in the component of root rv, meets a neighbour whose parent
    // is p (p != rv). If that neighbour is in another component, the two merge
    // at f(v) and the younger one (larger birth) dies. Returns the root of
    // v's component afterwards. Rare: kept out of the sweep's inner loop.
    __attribute__((noinline)) static int32_t meet(Node* nd, uint8_t* rank, int32_t p, int32_t v,
                                                  int32_t rv, double min_persistence,
                                                  std::vector<double>& out) {
        const int32_t ru = find(nd, p);
        if (ru == rv) return rv;
        const double fv = -nd[v].d;
        const int32_t eu = nd[ru].aux, ev = nd[rv].aux;
        const double bu = -nd[eu].d, bv = -nd[ev].d;
        const bool u_elder = bu < bv || (bu == bv && eu < ev);
        const double b_young = u_elder ? bv : bu;
        if (fv - b_young > min_persistence) {
            out.push_back(b_young);
            out.push_back(fv);
        }
        int32_t root = ru, child = rv;
        if (rank[ru] < rank[rv]) {
            root = rv;
            child = ru;
        } else if (rank[ru] == rank[rv]) {
            ++rank[ru];
        }
        nd[child].tag = root;
        nd[root].aux = u_elder ? eu : ev;
        nd[v].tag = root;
        return root;
    }

    // Root of the tree holding a vertex whose parent is p (path halving).
    static int32_t find(Node* nd, int32_t p) {
        int32_t x = p;
        while (nd[x].tag != x) {
            const int32_t gp = nd[nd[x].tag].tag;
            nd[x].tag = gp;
            x = gp;
        }
        return x;
    }
};

}  // namespace gtda
