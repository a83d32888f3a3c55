// Single-source Dijkstra over a MeshGraph with a two-level queue: tentative
// distances are bucketed by floor(d / g.bucket_width) (a small fraction of the
// mean edge length) in a ring of buckets, later ones plain lists filled
// lazily (an improved vertex that changes bucket is appended again; stale
// entries are skipped). When the queue reaches a bucket, its live entries are
// sorted (branch-free sorting networks: buckets hold a handful) and popped in
// order. A vertex that enters or improves within the current bucket after
// that (only across edges shorter than a bucket) goes to a small indexed
// 4-ary heap, merged with the sorted list at each pop. floor(d * inv) is
// monotone in d, so vertices come out in exact non-decreasing distance order,
// which the H0 sweep relies on; zero or tiny edges just take the heap path.
//
// A workspace holds O(V + E) buffers reused across sources. Per vertex it
// keeps one 16-byte Node (distance, heap tag; for H0 an unfinished flag and
// the vertex's link mask) so that relaxing an edge touches a single cache
// line; after run(), `order` lists the reached vertices in pop order
// (non-decreasing distance) and node(v).d their distances (internal order; inf
// elsewhere). run<true> also writes, for the H0 sweep (union_find.hpp), the
// edge stream `upper`: per popped vertex v, a 4-byte record u for a neighbour
// u not finished yet in each run of them along v's link, or v itself if there
// is none; the high bit marks v's last record. reset() restores the nodes in
// O(reached) time.
#pragma once

#include <algorithm>
#include <cstdint>
#include <limits>
#include <memory>
#include <type_traits>
#include <vector>

#include "geodesic_tda/graph.hpp"

namespace gtda {

struct Node {
    double d;       // tentative / final distance
    int32_t tag;    // heap position, kAbsent, kInBucket or kDone
    uint16_t open;  // 1 until popped (for run<true>)
    uint16_t link;  // the graph's link mask of the vertex (a copy, at hand when it pops)
};

// Dijkstra's own relaxation: along the edges. run() takes another through
// its `relax` argument (fmm.hpp's triangle updates), which then does all the
// work at a popped vertex v: lowering tentative values (never below d(v):
// the queue pops in order only then), queueing what it lowered, and the H0
// records (record_runs) when asked.
struct EdgeRelax {};

class DijkstraWorkspace {
  public:
    static constexpr int32_t kAbsent = -1;
    static constexpr int32_t kDone = -2;
    static constexpr int32_t kInBucket = -3;  // listed in the current bucket

    // For distances (run<false>) on graphs of n vertices.
    explicit DijkstraWorkspace(int32_t n)
        : nodes(static_cast<size_t>(n), Node{std::numeric_limits<double>::infinity(), kAbsent, 1, 0}),
          bucket_(64) {
        order.reserve(static_cast<size_t>(n));
    }
    // For H0 too (run<true>), on graph g only: its link masks are copied into
    // the nodes, and kept by reset(), as reading g.link when a vertex pops
    // misses the cache on large meshes (~6 ns a vertex at 100k, measured).
    // (Without them, run<true> takes every unfinished neighbour for a run of
    // its own: still right, only longer.)
    explicit DijkstraWorkspace(const MeshGraph& g) : DijkstraWorkspace(g.n) {
        for (size_t v = 0; v < nodes.size(); ++v) nodes[v].link = g.link[v];
        with_links_ = true;
    }

    std::vector<Node> nodes;      // internal order
    std::vector<int32_t> order;   // pop order (internal indices)
    // With RecordUpper: in pop order of v, records u for neighbours u of v
    // popped after it (not finished when v was popped: the ones the H0 sweep
    // meets before v), one for each run of them joined in turn along v's link
    // (so the sweep needs no other: the rest of a run is connected to it
    // already), or v itself if it has no such neighbour (a component is born
    // there); kLast (the high bit) is set on v's last record, so a backward
    // reader meets it first and knows a new vertex begins: the next of
    // `order`, read backwards. An edge appears at most once, at its
    // earlier-popped end; upper_end records are used.
    static constexpr uint32_t kLast = 0x80000000u;
    const uint32_t* upper() const { return upper_.get(); }
    size_t upper_end = 0;

    // The H0 records of a popped vertex v whose row nb[0 .. deg) (1 <= deg <=
    // 16) has the unfinished neighbours `open` (bit i: nb[i]) and the link
    // mask `link` (graph.hpp): one record for the first of each run of
    // unfinished neighbours joined in turn along v's link (the sweep finds
    // the rest of a run connected to it already, as they all entered before
    // v, with the edges between them). A closed link all unfinished is one
    // run; no unfinished neighbour, a birth: v itself. The first record is
    // written without a branch (most rows hold one run): an empty mask reads
    // the row's last entry. Returns the stream's new end.
    static uint32_t* record_runs(uint64_t open, int64_t deg, uint16_t link, const int32_t* nb, int32_t v,
                                 uint32_t* up) {
        const uint64_t before = (open << 1) | (open >> (deg - 1));  // bit i: neighbour i - 1's
        uint64_t first = open & ~(before & link);
        first |= open & (0 - open) & (0 - static_cast<uint64_t>(first == 0));
        constexpr uint64_t kTop = uint64_t{1} << 63;
        const int64_t i0 = std::min<int64_t>(__builtin_ctzll(first | kTop), deg - 1);
        *up++ = first != 0 ? static_cast<uint32_t>(nb[i0]) : static_cast<uint32_t>(v);
        for (uint64_t more = first & (first - 1); more != 0; more &= more - 1)
            *up++ = static_cast<uint32_t>(nb[__builtin_ctzll(more)]);
        up[-1] |= kLast;
        return up;
    }

    // Runs from internal vertex `source`; call reset() before the next run.
    // `relax`: see EdgeRelax (null: along the edges).
    template <bool RecordUpper = false, class Relax = EdgeRelax>
    void run(const MeshGraph& g, int32_t source, Relax* relax = nullptr) {
        const int64_t* row = g.row.data();
        const int32_t* col = g.col.data();
        const double* w = g.w.data();
        Node* nd = nodes.data();
        const double inv = g.bucket_width > 0.0 ? 1.0 / g.bucket_width : 0.0;
        if (ring_.size() != static_cast<size_t>(g.bucket_ring))
            ring_.assign(static_cast<size_t>(g.bucket_ring), {});
        const int64_t mask = g.bucket_ring - 1;
        int64_t cur = 0;  // the current bucket, floor(d * inv): the sorted list and the heap
        int64_t pending = 0;  // entries in the ring (some stale)
        // the stream holds at most each edge once plus one record per vertex
        // (a hub writes all its neighbours before keeping the upper ones).
        // Not initialised: only what a run writes is read.
        if (RecordUpper && upper_capacity_ < g.col.size() + static_cast<size_t>(g.n) + 1) {
            upper_capacity_ = g.col.size() + static_cast<size_t>(g.n) + 1;
            upper_.reset(new uint32_t[upper_capacity_]);
        }
        uint32_t* up = RecordUpper ? upper_.get() : nullptr;
        nd[source].d = 0.0;
        nd[source].tag = kInBucket;
        Entry* cb = bucket_.data();  // the current bucket, sorted by distance
        size_t pos = 0, n_cb = 1;
        cb[0] = Entry{0.0, source};
        for (;;) {
            // The next vertex is the nearer of the current bucket's next live
            // entry and the heap's top (the heap holds what entered or moved
            // within this bucket after it was sorted: rare, short edges).
            while (pos < n_cb && nd[cb[pos].v].tag != kInBucket) ++pos;  // moved to the heap
            int32_t v;
            double dv;
            if (pos < n_cb && (n_heap_ == 0 || !(heap_[0].key < cb[pos].key))) {
                v = cb[pos].v;
                dv = cb[pos].key;
                ++pos;
            } else if (n_heap_ != 0) {
                v = heap_[0].v;
                dv = heap_[0].key;
                pop_top(nd);
            } else {
                // Move on to the next non-empty bucket. An entry is live if its
                // vertex is neither finished nor listed: its distance then lies
                // in this bucket, as every earlier bucket has been emptied.
                n_cb = 0;
                pos = 0;
                while (n_cb == 0 && pending > 0) {
                    std::vector<int32_t>& bk = ring_[static_cast<size_t>(++cur & mask)];
                    pending -= static_cast<int64_t>(bk.size());
                    if (bk.size() + 8 > bucket_.size()) {  // room for the entries and padding
                        bucket_.resize(std::max(2 * bucket_.size(), bk.size() + 8));
                        cb = bucket_.data();
                    }
                    for (int32_t u : bk) {  // branch-free: skip stale or already listed ones
                        const int32_t tag = nd[u].tag;
                        const bool live = tag == kAbsent;
                        cb[n_cb] = Entry{nd[u].d, u};
                        n_cb += live;
                        nd[u].tag = tag + static_cast<int32_t>(live) * (kInBucket - kAbsent);
                    }
                    bk.clear();
                }
                if (n_cb == 0) break;
                sort_bucket(cb, n_cb);
                continue;
            }
            nd[v].tag = kDone;
            order.push_back(v);
            // Pass 1, branch-free: lower tentative distances, note the
            // improved neighbours (and, for H0, the unfinished ones). A
            // finished vertex u has d(u) <= dv <= dv + w, so it never improves.
            // Pass 2 then updates the queue for the (few) improved ones.
            auto enqueue = [&](int32_t u) {
                const double du = nd[u].d;
                const int64_t bu = static_cast<int64_t>(du * inv);
                if (bu != cur) {  // a later bucket: append, heap it when it comes
                    ring_[static_cast<size_t>(bu & mask)].push_back(u);
                    ++pending;
                    return;
                }
                // into the heap (a listed entry of the current bucket goes
                // stale: its tag no longer says kInBucket), or up in the heap
                const int32_t tag = nd[u].tag;
                if (tag < 0)
                    push(u, du, nd);
                else
                    sift_up(static_cast<size_t>(tag), Entry{du, u}, nd);
            };
            if constexpr (!std::is_same_v<Relax, EdgeRelax>) {
                // with the vertex likely to pop next (the bucket's next entry), for prefetching
                relax->template step<RecordUpper>(g, v, dv, nd, enqueue, up, pos < n_cb ? cb[pos].v : v);
                continue;
            }
            const int64_t begin = row[v], end = row[v + 1], deg = end - begin;
            if (!RecordUpper || deg > 16 || deg == 0) {  // the improved ones listed
                // (and, for H0 at a hub or an isolated source, every
                // unfinished neighbour recorded)
                int64_t n_improved = 0, n_upper = 0;
                if (deg > static_cast<int64_t>(improved_.size())) improved_.resize(deg);
                int32_t* improved = improved_.data();
                for (int64_t e = begin; e < end; ++e) {
                    const int32_t u = col[e];
                    const double alt = dv + w[e];
                    Node& nu = nd[u];
                    if (RecordUpper) {
                        up[n_upper] = static_cast<uint32_t>(u);
                        n_upper += nu.open;
                    }
                    const bool better = alt < nu.d;
                    nu.d = better ? alt : nu.d;
                    improved[n_improved] = u;
                    n_improved += better;
                }
                for (int64_t i = 0; i < n_improved; ++i) enqueue(improved[i]);
                if (RecordUpper) {
                    nd[v].open = 0;
                    up[n_upper] = static_cast<uint32_t>(v);  // kept only for a birth
                    n_upper += n_upper == 0;
                    up[n_upper - 1] |= kLast;
                    up += n_upper;
                }
                continue;
            }
            // With the H0 stream (rows of up to 16), the improved and the
            // unfinished neighbours are bit masks: fewer stores, which a
            // cache-missing Dijkstra is short of.
            nd[v].open = 0;
            uint64_t improved = 0, open = 0;
            for (int64_t e = begin; e < end; ++e) {
                const int32_t u = col[e];
                const double alt = dv + w[e];
                Node& nu = nd[u];
                open |= static_cast<uint64_t>(nu.open) << (e - begin);
                const bool better = alt < nu.d;
                nu.d = better ? alt : nu.d;
                improved |= static_cast<uint64_t>(better) << (e - begin);
            }
            up = record_runs(open, deg, nd[v].link, col + begin, v, up);
            for (; improved != 0; improved &= improved - 1)
                enqueue(col[begin + __builtin_ctzll(improved)]);
        }
        if (RecordUpper) upper_end = static_cast<size_t>(up - upper_.get());
    }

    void reset() {
        Node* nd = nodes.data();
        const double inf = std::numeric_limits<double>::infinity();
        if (with_links_) {
            for (int32_t v : order) {  // the link copy stays
                nd[v].d = inf;
                nd[v].tag = kAbsent;
                nd[v].open = 1;
            }
        } else {  // one store each: three cost distances-only runs ~2% (measured)
            const Node fresh{inf, kAbsent, 1, 0};
            for (int32_t v : order) nd[v] = fresh;
        }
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
    std::vector<Entry> bucket_;  // the current bucket's entries (each vertex once), + 8 spare
    bool with_links_ = false;            // nodes hold the graph's link masks
    std::unique_ptr<uint32_t[]> upper_;  // the H0 edge stream (see upper())
    size_t upper_capacity_ = 0;

    // Sorts a bucket by distance: branch-free sorting networks (4 or 8
    // inputs, padded with +inf sentinels) for the usual handful of entries,
    // std::sort beyond.
    static void order2(Entry& a, Entry& b) {
        const double ka = a.key, kb = b.key;
        const int32_t va = a.v, vb = b.v;
        const int32_t flip = (va ^ vb) & -static_cast<int32_t>(kb < ka);  // arithmetic select:
        a.key = std::min(ka, kb);                                          // compilers keep it
        b.key = std::max(ka, kb);                                          // branch-free
        a.v = va ^ flip;
        b.v = vb ^ flip;
    }
    static void sort_bucket(Entry* b, size_t n) {
        if (n <= 4) {
            b[n] = b[n + 1] = b[n + 2] = kSentinel;
            order2(b[0], b[1]);
            order2(b[2], b[3]);
            order2(b[0], b[2]);
            order2(b[1], b[3]);
            order2(b[1], b[2]);
        } else if (n <= 8) {
            for (size_t i = 0; i < 7; ++i) b[n + i] = kSentinel;
            static constexpr unsigned char kNet[19][2] = {
                {0, 2}, {1, 3}, {4, 6}, {5, 7}, {0, 4}, {1, 5}, {2, 6}, {3, 7}, {0, 1}, {2, 3},
                {4, 5}, {6, 7}, {2, 4}, {3, 5}, {1, 4}, {3, 6}, {1, 2}, {3, 4}, {5, 6}};
            for (const auto& c : kNet) order2(b[c[0]], b[c[1]]);
        } else {
            std::sort(b, b + n, [](const Entry& x, const Entry& y) { return x.key < y.key; });
        }
    }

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
