// Single-source Dijkstra over a MeshGraph with an indexed 4-ary heap.
//
// A workspace holds O(V) buffers and is reused across sources; after run()
// `dist` holds the distances of the reached vertices (internal order, inf
// elsewhere) and `order` the vertices in pop order (non-decreasing distance).
// reset() restores the buffers in O(reached) time.
#pragma once

#include <cstdint>
#include <limits>
#include <vector>

#include "geodesic_tda/graph.hpp"

namespace gtda {

class DijkstraWorkspace {
  public:
    explicit DijkstraWorkspace(int32_t n)
        : dist(static_cast<size_t>(n), std::numeric_limits<double>::infinity()),
          pos_(static_cast<size_t>(n), kAbsent) {
        order.reserve(static_cast<size_t>(n));
        heap_.reserve(64);
    }

    std::vector<double> dist;     // internal order
    std::vector<int32_t> order;   // pop order (internal indices)

    // Runs from internal vertex `source`; call reset() before the next run.
    void run(const MeshGraph& g, int32_t source) {
        const int64_t* row = g.row.data();
        const int32_t* col = g.col.data();
        const double* w = g.w.data();
        double* d = dist.data();
        int32_t* pos = pos_.data();
        d[source] = 0.0;
        push(source, 0.0, pos);
        while (!heap_.empty()) {
            const Entry top = heap_[0];
            pop_top(pos);
            const int32_t v = top.v;
            const double dv = top.key;
            pos[v] = kDone;
            order.push_back(v);
            for (int64_t e = row[v], end = row[v + 1]; e < end; ++e) {
                const int32_t u = col[e];
                const int32_t pu = pos[u];
                if (pu == kDone) continue;
                const double nd = dv + w[e];
                if (nd < d[u]) {
                    d[u] = nd;
                    if (pu == kAbsent)
                        push(u, nd, pos);
                    else
                        sift_up(static_cast<size_t>(pu), Entry{nd, u}, pos);
                }
            }
        }
    }

    void reset() {
        const double inf = std::numeric_limits<double>::infinity();
        for (int32_t v : order) {
            dist[v] = inf;
            pos_[v] = kAbsent;
        }
        order.clear();
    }

  private:
    struct Entry {
        double key;
        int32_t v;
    };
    static constexpr int32_t kAbsent = -1;
    static constexpr int32_t kDone = -2;

    std::vector<int32_t> pos_;   // heap position, kAbsent or kDone
    std::vector<Entry> heap_;

    void push(int32_t v, double key, int32_t* pos) {
        heap_.push_back(Entry{key, v});
        sift_up(heap_.size() - 1, Entry{key, v}, pos);
    }

    void sift_up(size_t i, Entry x, int32_t* pos) {
        Entry* h = heap_.data();
        while (i > 0) {
            size_t p = (i - 1) >> 2;
            if (!(x.key < h[p].key)) break;
            h[i] = h[p];
            pos[h[i].v] = static_cast<int32_t>(i);
            i = p;
        }
        h[i] = x;
        pos[x.v] = static_cast<int32_t>(i);
    }

    void pop_top(int32_t* pos) {
        const Entry last = heap_.back();
        heap_.pop_back();
        const size_t n = heap_.size();
        if (n == 0) return;
        Entry* h = heap_.data();
        size_t i = 0;
        for (;;) {
            size_t c = 4 * i + 1;
            if (c >= n) break;
            size_t best = c;
            double bk = h[c].key;
            const size_t cend = c + 4 < n ? c + 4 : n;
            for (size_t k = c + 1; k < cend; ++k) {
                if (h[k].key < bk) {
                    bk = h[k].key;
                    best = k;
                }
            }
            if (!(bk < last.key)) break;
            h[i] = h[best];
            pos[h[i].v] = static_cast<int32_t>(i);
            i = best;
        }
        h[i] = last;
        pos[last.v] = static_cast<int32_t>(i);
    }
};

}  // namespace gtda
