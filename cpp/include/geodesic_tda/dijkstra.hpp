// Single-source Dijkstra over a MeshGraph with a two-level queue: tentative
// distances are bucketed by floor(d / g.bucket_width) (a small fraction of the
// mean edge length) in a ring of buckets; only the current bucket lives in an
// indexed 4-ary heap, later ones are plain lists filled lazily (an improved
// vertex that changes bucket is appended again; stale entries are skipped).
// floor(d * inv) is monotone in d, so vertices still come out in exact
// non-decreasing distance order, which the H0 sweep relies on; zero or tiny
// edges just land in the current bucket's heap.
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
        const double inv = g.bucket_width > 0.0 ? 1.0 / g.bucket_width : 0.0;
        if (ring_.size() != static_cast<size_t>(g.bucket_ring))
            ring_.assign(static_cast<size_t>(g.bucket_ring), {});
        const int64_t mask = g.bucket_ring - 1;
        int64_t cur = 0;  // the current bucket, floor(d * inv), that the heap holds
        int64_t pending = 0;  // entries in the ring (some stale)
        nd[source].d = 0.0;
        push(source, 0.0, nd);
        for (;;) {
            if (n_heap_ == 0) {
                // Move on to the next non-empty bucket. An entry is live if its
                // vertex is neither finished nor queued: its distance then lies
                // in this bucket, as every earlier bucket has been emptied.
                while (n_heap_ == 0 && pending > 0) {
                    std::vector<int32_t>& b = ring_[static_cast<size_t>(++cur & mask)];
                    pending -= static_cast<int64_t>(b.size());
                    for (int32_t u : b)
                        if (nd[u].tag == kAbsent) push(u, nd[u].d, nd);
                    b.clear();
                }
                if (n_heap_ == 0) break;
            }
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
                const double du = nd[u].d;
                const int64_t bu = static_cast<int64_t>(du * inv);
                if (bu != cur) {  // a later bucket: append, heap it when it comes
                    ring_[static_cast<size_t>(bu & mask)].push_back(u);
                    ++pending;
                    continue;
                }
                const int32_t tag = nd[u].tag;
                if (tag == kAbsent)
                    push(u, du, nd);
                else
                    sift_up(static_cast<size_t>(tag), Entry{du, u}, nd);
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
    static constexpr Entry kSentinel{std::numeric_limits<double>::infinity(), -1};

    // The current bucket's heap: n_heap_ entries, then +inf sentinels so that
    // every parent has four children in the array (branch-free pops).
    std::vector<Entry> heap_ = std::vector<Entry>(64, kSentinel);
    size_t n_heap_ = 0;
    std::vector<std::vector<int32_t>> ring_;  // later buckets, lazily (stale entries skipped)
    std::vector<int32_t> improved_ = std::vector<int32_t>(64);

    void push(int32_t v, double key, Node* nd) {
        if (4 * n_heap_ + 8 > heap_.size()) heap_.resize(2 * heap_.size(), kSentinel);
        sift_up(n_heap_++, Entry{key, v}, nd);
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
        Entry* h = heap_.data();
        const size_t n = --n_heap_;
        const Entry last = h[n];
        h[n] = kSentinel;
        if (n == 0) {
            h[0] = kSentinel;
            return;
        }
        size_t i = 0;
        for (size_t c = 1; c < n; c = 4 * i + 1) {
            // index arithmetic on comparison results: no branches to mispredict;
            // a missing child is a sentinel, never the smallest
            const size_t a = c + static_cast<size_t>(h[c + 1].key < h[c].key);
            const size_t b = c + 2 + static_cast<size_t>(h[c + 3].key < h[c + 2].key);
            const size_t pick = static_cast<size_t>(h[b].key < h[a].key);
            const size_t best = a + pick * (b - a);
            h[i] = h[best];
            nd[h[i].v].tag = static_cast<int32_t>(i);
            i = best;
        }
        sift_up(i, last, nd);
    }
};


}  // namespace gtda
