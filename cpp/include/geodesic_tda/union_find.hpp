// 0-dimensional persistence of f = -d over the reached part of a MeshGraph.
//
// Vertices are swept in the reverse of Dijkstra's pop order, i.e. by
// increasing f = -d, so no sort is needed: Dijkstra's edge stream (`upper`),
// read backwards, gives each vertex v of its neighbours already in the
// filtration one per run along v's link, which is all union-find needs (the
// others are connected to those already). Union-find on a compact parent
// array: union by rank, path halving; the elder rule decides which component
// dies at a merge. A vertex joining an existing component is pointed straight
// at its root, so most finds take one step, and the common case (the
// neighbour's parent is a root, and the one v already joined) runs without an
// unpredictable branch. The arrays need no reset between runs: a vertex's
// entries are written when it enters, before anything reads them.
#pragma once

#include <cstdint>
#include <memory>
#include <vector>

#include "geodesic_tda/dijkstra.hpp"
#include "geodesic_tda/graph.hpp"

namespace gtda {

class H0Workspace {
  public:
    // Not initialised: a vertex's entries are written before they are read.
    explicit H0Workspace(int32_t n)
        : parent_(new int32_t[static_cast<size_t>(n)]),
          eldest_(new int32_t[static_cast<size_t>(n)]),
          rank_(new uint8_t[static_cast<size_t>(n)]) {}

    // Appends the (birth, death) pairs with death - birth > min_persistence to
    // `out` (interleaved) and returns the birth of the essential class. Must be
    // called after DijkstraWorkspace::run<true> and before its reset().
    template <class DJ>
    double run(const MeshGraph&, DJ& dj, double min_persistence, std::vector<double>& out) {
        const Node* nd = dj.nodes.data();
        int32_t* parent = parent_.get();
        const uint32_t* rec = dj.upper();
        const int32_t* order = dj.order.data();
        size_t k = dj.order.size();  // order[k] is the vertex of the current records
        uint32_t rv = ~0u;           // the root of its component
        // unsigned indices: no sign extensions in the loop
        for (size_t m = dj.upper_end; m-- > 0;) {
            const uint32_t x = rec[m];
            const bool first = (x & DJ::kLast) != 0;  // v's first record in this order
            k -= first;
            const uint32_t v = static_cast<uint32_t>(order[k]);
            const uint32_t u = x & ~DJ::kLast;
            if (u == v) {  // a component is born at v (rare)
                parent[v] = static_cast<int32_t>(v);
                eldest_[v] = static_cast<int32_t>(v);
                rank_[v] = 0;
                rv = v;
                continue;
            }
            const uint32_t p = static_cast<uint32_t>(parent[u]);
            // common case: p is a root, and it is the root v joined already
            // (or v meets its first neighbour): no merge, no find
            if ((static_cast<uint32_t>(parent[p]) == p) & (first | (p == rv))) {
                rv = p;
                parent[v] = static_cast<int32_t>(p);
            } else if (first) {  // v joins that component; its own dies at once
                rv = static_cast<uint32_t>(find(parent, static_cast<int32_t>(p)));
                parent[v] = static_cast<int32_t>(rv);
            } else {
                rv = static_cast<uint32_t>(meet(nd, static_cast<int32_t>(p), static_cast<int32_t>(v),
                                                static_cast<int32_t>(rv), min_persistence, out));
            }
        }
        return dj.order.empty() ? 0.0 : -nd[dj.order.back()].d;
    }

  private:
    std::unique_ptr<int32_t[]> parent_;  // union-find parent (vertices in the filtration)
    std::unique_ptr<int32_t[]> eldest_;  // a root's eldest vertex, whose value is its birth
    std::unique_ptr<uint8_t[]> rank_;    // meaningful for roots only

    // v, already in the component of root rv, meets a neighbour whose parent
    // is p (p != rv). If that neighbour is in another component, the two merge
    // at f(v) and the younger one (larger birth) dies. Returns the root of
    // v's component afterwards. Rare: kept out of the sweep's inner loop.
    __attribute__((noinline)) int32_t meet(const Node* nd, int32_t p, int32_t v, int32_t rv,
                                           double min_persistence, std::vector<double>& out) {
        int32_t* parent = parent_.get();
        uint8_t* rank = rank_.get();
        const int32_t ru = find(parent, p);
        if (ru == rv) return rv;
        const double fv = -nd[v].d;
        const int32_t eu = eldest_[static_cast<size_t>(ru)], ev = eldest_[static_cast<size_t>(rv)];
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
        parent[child] = root;
        eldest_[static_cast<size_t>(root)] = u_elder ? eu : ev;
        parent[v] = root;
        return root;
    }

    // Root of the tree holding a vertex whose parent is p (path halving).
    static int32_t find(int32_t* parent, int32_t p) {
        int32_t x = p;
        while (parent[x] != x) {
            const int32_t gp = parent[parent[x]];
            parent[x] = gp;
            x = gp;
        }
        return x;
    }
};

}  // namespace gtda
