// 0-dimensional persistence of f = -d over the reached part of a MeshGraph.
//
// Vertices are processed in the reverse of Dijkstra's pop order, i.e. by
// increasing f = -d, so no sort is needed. Union-find with path halving and
// union by rank; each root remembers the birth of its component, and the
// elder rule decides which component dies at a merge.
#pragma once

#include <cstdint>
#include <limits>
#include <vector>

#include "geodesic_tda/graph.hpp"

namespace gtda {

class H0Workspace {
  public:
    explicit H0Workspace(int32_t n)
        : parent_(static_cast<size_t>(n), -1), rank_(static_cast<size_t>(n), 0),
          birth_(static_cast<size_t>(n), 0.0) {}

    // Appends (birth, death) pairs of positive persistence (> min_persistence)
    // to `out` (interleaved), and returns the birth of the essential class.
    // `dist` and `order` come from DijkstraWorkspace::run on the same graph.
    double run(const MeshGraph& g, const std::vector<double>& dist,
               const std::vector<int32_t>& order, double min_persistence,
               std::vector<double>& out) {
        const int64_t* row = g.row.data();
        const int32_t* col = g.col.data();
        int32_t* parent = parent_.data();
        uint8_t* rank = rank_.data();
        double* birth = birth_.data();
        const double* d = dist.data();
        for (size_t k = order.size(); k-- > 0;) {
            const int32_t v = order[k];
            const double fv = -d[v];
            int32_t rv = -1;  // root of v's component once v joined one
            for (int64_t e = row[v], end = row[v + 1]; e < end; ++e) {
                const int32_t u = col[e];
                if (parent[u] < 0) continue;  // not yet in the filtration
                const int32_t ru = find(parent, u);
                if (rv < 0) {  // v joins u's component: its own dies at birth
                    parent[v] = ru;
                    rv = ru;
                    continue;
                }
                if (ru == rv) continue;
                // Merge: the younger component (larger birth) dies at fv.
                int32_t elder = ru, younger = rv;
                if (birth[rv] < birth[ru] || (birth[rv] == birth[ru] && rv < ru)) {
                    elder = rv;
                    younger = ru;
                }
                const double b = birth[younger];
                if (fv - b > min_persistence) {
                    out.push_back(b);
                    out.push_back(fv);
                }
                const double eb = birth[elder];
                if (rank[elder] < rank[younger]) {
                    parent[elder] = younger;
                    birth[younger] = eb;
                    rv = younger;
                } else {
                    parent[younger] = elder;
                    if (rank[elder] == rank[younger]) ++rank[elder];
                    rv = elder;
                }
            }
            if (rv < 0) {  // a new component is born at v
                parent[v] = v;
                rank[v] = 0;
                birth[v] = fv;
            }
        }
        const double essential_birth = order.empty() ? 0.0 : -d[order.back()];
        for (int32_t v : order) {
            parent[v] = -1;
            rank[v] = 0;
        }
        return essential_birth;
    }

  private:
    std::vector<int32_t> parent_;
    std::vector<uint8_t> rank_;
    std::vector<double> birth_;

    static int32_t find(int32_t* parent, int32_t x) {
        while (parent[x] != x) {
            const int32_t gp = parent[parent[x]];
            parent[x] = gp;
            x = gp;
        }
        return x;
    }
};

}  // namespace gtda
