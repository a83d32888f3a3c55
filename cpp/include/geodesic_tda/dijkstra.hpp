// Single-source Dijkstra over a MeshGraph with a two-level queue: tentative
// distances are bucketed by floor(d / g.bucket_width) (a small fraction of the
// mean edge length) in a ring of buckets; only the current bucket lives in an
// indexed 4-ary heap, later ones are plain lists filled lazily (an improved
// vertex that changes bucket is appended again; stale entries are skipped).
// floor(d * inv) is monotone in d, so vertices still come out in exact
// non-decreasing distance order, which the H0 sweep relies on; zero or tiny
// edges just land in the current bucket's heap.
//
// A workspace holds O(V + E) buffers reused across sources. Per vertex it
// keeps one 16-byte Node (distance, heap tag) so that relaxing an edge touches
// a single cache line; after run(), `order` lists the reached vertices in pop
// order (non-decreasing distance) and node(v).d their distances (internal
// order; inf elsewhere). run<true> also writes, for the H0 sweep
// (union_find.hpp), the edge stream `upper`: per popped vertex v, one record
// (v, u) for each neighbour u not finished yet, or (v, v) if there is none.
// reset() restores the nodes in O(reached) time.
#pragma once

#include <cstdint>
#include <limits>
#include <vector>

#include "geodesic_tda/graph.hpp"

namespace gtda {

struct Node {
    double d;      // tentative / final distance
    int32_t tag;   // heap position, kAbsent or kDone
    int32_t aux;   // unused (padding to 16 bytes)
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
    // With RecordUpper: in pop order of v, a record for each neighbour u of v
    // popped after it (not finished when v was popped: the ones the H0 sweep
    // meets before v), v in the high 32 bits and u in the low ones, or v in
    // both if v has no such neighbour (a component is born there). Every edge
    // of the reached part appears once, at its earlier-popped end; upper_end
    // records are used.
    std::vector<uint64_t> upper;
    size_t upper_end = 0;

    static uint64_t record(int32_t v, int32_t u) {
        return (static_cast<uint64_t>(static_cast<uint32_t>(v)) << 32) | static_cast<uint32_t>(u);
    }

    // Runs from internal vertex `source`; call reset() before the next run.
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
        // the stream holds each edge once plus at most one record per vertex;
        // a vertex writes all its neighbours before keeping the upper ones
        if (RecordUpper && upper.size() < g.col.size() + static_cast<size_t>(g.n) + 1)
            upper.resize(g.col.size() + static_cast<size_t>(g.n) + 1);
        uint64_t* up = RecordUpper ? upper.data() : nullptr;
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
            int64_t n_upper = 0;
            int64_t n_improved = 0;
            const uint64_t high = record(v, 0);
            const int64_t begin = row[v], end = row[v + 1];
            if (end - begin > static_cast<int64_t>(improved_.size())) improved_.resize(end - begin);
            int32_t* improved = improved_.data();
            for (int64_t e = begin; e < end; ++e) {
                const int32_t u = col[e];
                const double alt = dv + w[e];
                Node& nu = nd[u];
                if (RecordUpper) {
                    up[n_upper] = high | static_cast<uint32_t>(u);
                    n_upper += nu.tag != kDone;
                }
                const bool better = alt < nu.d;
                nu.d = better ? alt : nu.d;
                improved[n_improved] = u;
                n_improved += better;
            }
            // Pass 2: heap updates for the (few) improved neighbours.
            for (int64_t i = 0; i < n_improved; ++i) {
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
            if (RecordUpper) {
                up[n_upper] = high | static_cast<uint32_t>(v);  // kept only for a birth
                up += n_upper + (n_upper == 0);
            }
        }
        if (RecordUpper) upper_end = static_cast<size_t>(up - upper.data());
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
