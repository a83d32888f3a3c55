// Single-source Dijkstra over a MeshGraph with an indexed 4-ary heap.
//
// A workspace holds O(V) buffers reused across sources. Per vertex it keeps
// one 16-byte Node (distance, heap tag, auxiliary word) so that relaxing an edge
// touches a single cache line; after run(), `order` lists the reached
// vertices in pop order (non-decreasing distance) and node(v).d their
// distances (internal order; inf elsewhere). The H0 sweep (union_find.hpp)
// then reuses the same nodes. reset() restores them in O(reached) time.
#pragma once

#include <cstdint>
#include <limits>
#include <vector>

#include "geodesic_tda/graph.hpp"

namespace gtda {

struct Node {
    double d;      // tentative / final distance
    int32_t tag;   // Dijkstra: heap position, kAbsent or kDone; H0: union-find parent
    int32_t aux;   // Dijkstra: mask of later-popped neighbours; H0: a root's eldest vertex
};

class DijkstraWorkspace {
  public:
    static constexpr int32_t kAbsent = -1;
    static constexpr int32_t kDone = -2;

    explicit DijkstraWorkspace(int32_t n)
        : nodes(static_cast<size_t>(n), Node{std::numeric_limits<double>::infinity(), kAbsent, 0}) {
        order.reserve(static_cast<size_t>(n));
        heap_.reserve(256);
    }

    std::vector<Node> nodes;      // internal order
    std::vector<int32_t> order;   // pop order (internal indices)

    // Runs from internal vertex `source`; call reset() before the next run.
    // With RecordUpper, each popped vertex of degree <= 32 gets in aux a bit
    // mask of its adjacency slots whose neighbour was not finished yet (the
    // neighbours popped after it, which the H0 sweep meets before it); bit
    // (deg - 1 - slot) stands for slot, as the mask is built by shifting.
    template <bool RecordUpper = false>
    void run(const MeshGraph& g, int32_t source) {
        const int64_t* row = g.row.data();
        const int32_t* col = g.col.data();
        const double* w = g.w.data();
        Node* nd = nodes.data();
        nd[source].d = 0.0;
        push(source, 0.0, nd);
        while (!heap_.empty()) {
            const int32_t v = heap_[0].v;
            const double dv = heap_[0].key;
            pop_top(nd);
            nd[v].tag = kDone;
            order.push_back(v);
            // Pass 1, branch-free: lower tentative distances, note the
            // improved neighbours (and, for H0, the unfinished ones). A
            // finished vertex u has d(u) <= dv <= dv + w, so it never improves.
            uint32_t upper = 0;
            int32_t n_improved = 0;
            const int64_t begin = row[v], end = row[v + 1];
            if (end - begin > static_cast<int64_t>(improved_.size())) improved_.resize(end - begin);
            int32_t* improved = improved_.data();
            for (int64_t e = begin; e < end; ++e) {
                const int32_t u = col[e];
                const double alt = dv + w[e];
                Node& nu = nd[u];
                if (RecordUpper) upper = (upper << 1) | static_cast<uint32_t>(nu.tag != kDone);
                const bool better = alt < nu.d;
                nu.d = better ? alt : nu.d;
                improved[n_improved] = u;
                n_improved += better;
            }
            // Pass 2: heap updates for the (few) improved neighbours.
            for (int32_t i = 0; i < n_improved; ++i) {
                const int32_t u = improved[i];
                const int32_t tag = nd[u].tag;
                if (tag == kAbsent)
                    push(u, nd[u].d, nd);
                else
                    sift_up(static_cast<size_t>(tag), Entry{nd[u].d, u}, nd);
            }
            if (RecordUpper) nd[v].aux = static_cast<int32_t>(upper);
        }
    }

    void reset() {
        const Node fresh{std::numeric_limits<double>::infinity(), kAbsent, 0};
        Node* nd = nodes.data();
        for (int32_t v : order) nd[v] = fresh;
        order.clear();
    }

  private:
    struct Entry {
        double key;
        int32_t v;
    };

    std::vector<Entry> heap_;
    std::vector<int32_t> improved_ = std::vector<int32_t>(64);

    void push(int32_t v, double key, Node* nd) {
        heap_.push_back(Entry{key, v});
        sift_up(heap_.size() - 1, Entry{key, v}, nd);
    }

    void sift_up(size_t i, Entry x, Node* nd) {
        Entry* h = heap_.data();
        while (i > 0) {
            const size_t p = (i - 1) >> 2;
            if (!(x.key < h[p].key)) break;
            h[i] = h[p];
            nd[h[i].v].tag = static_cast<int32_t>(i);
            i = p;
        }
        h[i] = x;
        nd[x.v].tag = static_cast<int32_t>(i);
    }

    // Removes the root: the hole walks down to a leaf along the smallest
    // children (a branch-free choice among four), then the last entry is
    // sifted up from there ("bottom-up" deletion: fewer comparisons).
    void pop_top(Node* nd) {
        const Entry last = heap_.back();
        heap_.pop_back();
        const size_t n = heap_.size();
        if (n == 0) return;
        Entry* h = heap_.data();
        size_t i = 0;
        for (;;) {
            const size_t c = 4 * i + 1;
            size_t best;
            if (c + 3 < n) {
                // index arithmetic on comparison results: no branches to mispredict
                const size_t a = c + static_cast<size_t>(h[c + 1].key < h[c].key);
                const size_t b = c + 2 + static_cast<size_t>(h[c + 3].key < h[c + 2].key);
                const size_t pick = static_cast<size_t>(h[b].key < h[a].key);
                best = a + pick * (b - a);
            } else {
                if (c >= n) break;
                best = c;
                for (size_t k = c + 1; k < n; ++k)
                    if (h[k].key < h[best].key) best = k;
            }
            h[i] = h[best];
            nd[h[i].v].tag = static_cast<int32_t>(i);
            i = best;
        }
        sift_up(i, last, nd);
    }
};


}  // namespace gtda
