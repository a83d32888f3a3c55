#include "geodesic_tda/graph.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <stdexcept>
#include <string>

namespace gtda {

namespace {

int32_t find_root(std::vector<int32_t>& parent, int32_t x) {
    while (parent[x] != x) {
        parent[x] = parent[parent[x]];
        x = parent[x];
    }
    return x;
}

}  // namespace

std::vector<int32_t> reverse_cuthill_mckee(int32_t n, const std::vector<int64_t>& row,
                                           const std::vector<int32_t>& col) {
    std::vector<int32_t> order;
    order.reserve(static_cast<size_t>(n));
    std::vector<char> seen(static_cast<size_t>(n), 0);
    auto degree = [&](int32_t v) { return row[v + 1] - row[v]; };

    // BFS from `start`, returning the vertices of its level structure in order
    // (appending to `out` when given) and the last level's minimum-degree vertex.
    std::vector<int32_t> queue;
    queue.reserve(static_cast<size_t>(n));
    std::vector<int32_t> level(static_cast<size_t>(n), -1);
    std::vector<int32_t> nbrs;

    auto bfs_depth = [&](int32_t start, int32_t& far) {
        // Plain BFS to find eccentricity and a far, low-degree vertex.
        queue.clear();
        queue.push_back(start);
        level[start] = 0;
        int32_t depth = 0;
        far = start;
        for (size_t h = 0; h < queue.size(); ++h) {
            int32_t v = queue[h];
            for (int64_t e = row[v]; e < row[v + 1]; ++e) {
                int32_t u = col[e];
                if (level[u] < 0) {
                    level[u] = level[v] + 1;
                    queue.push_back(u);
                }
            }
        }
        for (int32_t v : queue) {
            if (level[v] > depth || (level[v] == depth && degree(v) < degree(far))) {
                depth = level[v];
                far = v;
            }
        }
        for (int32_t v : queue) level[v] = -1;
        return depth;
    };

    for (int32_t s = 0; s < n; ++s) {
        if (seen[s]) continue;
        // Pseudo-peripheral start: a few rounds of the George-Liu heuristic.
        int32_t start = s, far = s;
        int32_t depth = bfs_depth(start, far);
        for (int round = 0; round < 4; ++round) {
            int32_t far2 = far;
            int32_t d2 = bfs_depth(far, far2);
            if (d2 <= depth) break;
            start = far;
            depth = d2;
            far = far2;
        }
        // Cuthill-McKee BFS, neighbours by increasing degree (ties by index).
        size_t begin = order.size();
        order.push_back(start);
        seen[start] = 1;
        for (size_t h = begin; h < order.size(); ++h) {
            int32_t v = order[h];
            nbrs.clear();
            for (int64_t e = row[v]; e < row[v + 1]; ++e) {
                int32_t u = col[e];
                if (!seen[u]) {
                    seen[u] = 1;
                    nbrs.push_back(u);
                }
            }
            std::sort(nbrs.begin(), nbrs.end(), [&](int32_t a, int32_t b) {
                auto da = degree(a), db = degree(b);
                return da != db ? da < db : a < b;
            });
            order.insert(order.end(), nbrs.begin(), nbrs.end());
        }
    }
    std::reverse(order.begin(), order.end());
    return order;
}

namespace {

// A small fraction of the mean edge length (measured fastest among 0.025,
// 0.05, 0.075 and 0.1 on 5k and 20k meshes: a bucket then holds a handful of
// vertices, which a sorting network orders; as the distances scanned are at
// most the sum of the weights, at most E / kFraction buckets are visited per
// run), widened if needed so that the ring stays small (at most kMaxRing
// buckets) even with a few very long edges.
void set_bucket_width(MeshGraph& g) {
    constexpr double kFraction = 0.05;
    constexpr double kMaxRing = 4096;
    double sum = 0.0, longest = 0.0;
    for (double x : g.w) {
        sum += x;
        longest = std::max(longest, x);
    }
    double width = g.w.empty() ? 0.0 : kFraction * sum / static_cast<double>(g.w.size());
    width = std::max(width, longest / (kMaxRing - 4));
    if (!(width > 0.0) || !std::isfinite(width) || !std::isfinite(longest / width)) return;
    const double need = std::floor(longest / width) + 4;  // buckets spanned by [d, d + longest]
    int32_t ring = 1;
    while (ring < need) ring *= 2;
    g.bucket_width = width;
    g.bucket_ring = ring;
}

// Puts each row of the internal CSR (sorted by index on entry) in the order
// of its vertex's link and sets g.link (graph.hpp). The link of v is the graph
// of the opposite edges (b, c) of its faces (v, b, c); walks follow it from an
// unvisited neighbour, the ends of paths first (so a manifold vertex's row is
// a single walk, closed around an interior vertex), to unvisited link
// neighbours as long as there is one, then start again.
void order_links(MeshGraph& g, const int64_t* faces, int64_t n_faces) {
    const size_t n = static_cast<size_t>(g.n);
    auto for_each_corner = [&](auto&& fn) {  // (v, b, c) for each corner v of a proper face
        for (int64_t f = 0; f < n_faces; ++f) {
            const int32_t a = g.inv[faces[3 * f]], b = g.inv[faces[3 * f + 1]];
            const int32_t c = g.inv[faces[3 * f + 2]];
            if (a == b || b == c || a == c) continue;
            fn(a, b, c);
            fn(b, c, a);
            fn(c, a, b);
        }
    };
    std::vector<int64_t> start(n + 1, 0);
    for_each_corner([&](int32_t v, int32_t, int32_t) { ++start[static_cast<size_t>(v) + 1]; });
    std::partial_sum(start.begin(), start.end(), start.begin());
    std::vector<std::pair<int32_t, int32_t>> opposite(static_cast<size_t>(start[n]));
    {
        std::vector<int64_t> fill(start.begin(), start.end() - 1);
        for_each_corner([&](int32_t v, int32_t b, int32_t c) { opposite[fill[v]++] = {b, c}; });
    }
    g.link.assign(n, 0);
    std::vector<std::pair<int32_t, int32_t>> ledges;  // link edges between row positions
    std::vector<int64_t> lrow;                        // their CSR by first position
    std::vector<int32_t> by_links, walk, new_col;
    std::vector<char> seen;
    std::vector<double> new_w;
    for (size_t v = 0; v < n; ++v) {
        const int64_t b = g.row[v];
        const int32_t deg = static_cast<int32_t>(g.row[v + 1] - b);
        const int32_t* nb = g.col.data() + b;
        auto position = [&](int32_t u) {
            return static_cast<int32_t>(std::lower_bound(nb, nb + deg, u) - nb);
        };
        ledges.clear();
        for (int64_t k = start[v]; k < start[v + 1]; ++k) {
            const int32_t i = position(opposite[k].first), j = position(opposite[k].second);
            ledges.emplace_back(i, j);
            ledges.emplace_back(j, i);
        }
        std::sort(ledges.begin(), ledges.end());
        ledges.erase(std::unique(ledges.begin(), ledges.end()), ledges.end());
        lrow.assign(static_cast<size_t>(deg) + 1, 0);
        for (const auto& e : ledges) ++lrow[static_cast<size_t>(e.first) + 1];
        std::partial_sum(lrow.begin(), lrow.end(), lrow.begin());
        by_links.clear();  // the ends of paths (fewer than two link edges) first
        for (int pass = 0; pass < 2; ++pass)
            for (int32_t x = 0; x < deg; ++x)
                if ((lrow[x + 1] - lrow[x] < 2) == (pass == 0)) by_links.push_back(x);
        seen.assign(static_cast<size_t>(deg), 0);
        walk.clear();
        uint32_t link = 0;
        for (int32_t s : by_links) {
            if (seen[s]) continue;
            for (int32_t x = s; x >= 0;) {
                seen[x] = 1;
                walk.push_back(x);
                const int32_t from = x;
                x = -1;
                for (int64_t k = lrow[from]; k < lrow[from + 1]; ++k) {
                    const int32_t y = ledges[static_cast<size_t>(k)].second;
                    if (!seen[y]) {
                        x = y;
                        if (walk.size() < 16) link |= 1u << walk.size();
                        break;
                    }
                }
            }
        }
        // the link closes: the last neighbour is joined to the first
        if (deg >= 2 && std::binary_search(ledges.begin(), ledges.end(), std::make_pair(walk.back(), walk.front())))
            link |= 1;
        new_col.clear();
        new_w.clear();
        for (int32_t i : walk) {
            new_col.push_back(nb[i]);
            new_w.push_back(g.w[static_cast<size_t>(b + i)]);
        }
        std::copy(new_col.begin(), new_col.end(), g.col.begin() + b);
        std::copy(new_w.begin(), new_w.end(), g.w.begin() + b);
        g.link[v] = deg <= 16 ? static_cast<uint16_t>(link) : 0;  // longer rows: not used
    }
}

}  // namespace

MeshGraph build_mesh_graph(const double* vertices, int64_t n_vertices, const int64_t* faces,
                           int64_t n_faces, bool reorder) {
    if (n_vertices <= 0) throw std::invalid_argument("the mesh has no vertices");
    if (n_vertices > std::numeric_limits<int32_t>::max() - 1)
        throw std::invalid_argument("the mesh has more than 2^31 - 2 vertices");
    if (n_faces < 0) throw std::invalid_argument("negative face count");
    const int32_t n = static_cast<int32_t>(n_vertices);
    // The valid range (graph.hpp): it keeps every edge length and path length finite,
    // which Dijkstra's queue and the H0 sweep rely on (an infinite edge leaves a neighbour
    // of a reached vertex unreached, whose union-find entries the sweep would then read).
    double lo[3] = {0.0, 0.0, 0.0}, hi[3] = {0.0, 0.0, 0.0};
    for (int64_t i = 0; i < 3 * n_vertices; ++i) {
        const double x = vertices[i];
        if (!(std::fabs(x) <= kCoordinateMax))  // NaN too
            throw std::invalid_argument(
                "vertex " + std::to_string(i / 3) +
                (std::isfinite(x) ? " has a coordinate of magnitude above 1e40 (rescale the mesh)"
                                  : " has a non-finite coordinate"));
        const int axis = static_cast<int>(i % 3);
        lo[axis] = i < 3 ? x : std::min(lo[axis], x);
        hi[axis] = i < 3 ? x : std::max(hi[axis], x);
    }
    const double extent = std::max({hi[0] - lo[0], hi[1] - lo[1], hi[2] - lo[2]});
    if (extent > 0.0 && extent < kExtentMin)
        throw std::invalid_argument("the vertices span less than 1e-40 (rescale the mesh)");
    for (int64_t i = 0; i < 3 * n_faces; ++i) {
        if (faces[i] < 0 || faces[i] >= n_vertices)
            throw std::out_of_range("face " + std::to_string(i / 3) + " refers to vertex " +
                                    std::to_string(faces[i]) + " but the mesh has " +
                                    std::to_string(n_vertices) + " vertices");
    }

    // Bucket each edge (i < j) by i, then sort and deduplicate each bucket.
    std::vector<int64_t> count(static_cast<size_t>(n) + 1, 0);
    auto for_each_edge = [&](auto&& fn) {
        for (int64_t f = 0; f < n_faces; ++f) {
            const int64_t* t = faces + 3 * f;
            for (int k = 0; k < 3; ++k) {
                int64_t a = t[k], b = t[(k + 1) % 3];
                if (a == b) continue;
                if (a > b) std::swap(a, b);
                fn(static_cast<int32_t>(a), static_cast<int32_t>(b));
            }
        }
    };
    for_each_edge([&](int32_t a, int32_t) { ++count[a + 1]; });
    std::partial_sum(count.begin(), count.end(), count.begin());
    std::vector<int32_t> upper(static_cast<size_t>(count[n]));
    {
        std::vector<int64_t> fill(count.begin(), count.end() - 1);
        for_each_edge([&](int32_t a, int32_t b) { upper[fill[a]++] = b; });
    }
    std::vector<int64_t> deg(static_cast<size_t>(n) + 1, 0);
    std::vector<int32_t> uniq_j;
    std::vector<int32_t> uniq_i;
    uniq_j.reserve(upper.size());
    uniq_i.reserve(upper.size());
    for (int32_t i = 0; i < n; ++i) {
        auto b = upper.begin() + count[i], e = upper.begin() + count[i + 1];
        std::sort(b, e);
        auto last = std::unique(b, e);
        for (auto it = b; it != last; ++it) {
            uniq_i.push_back(i);
            uniq_j.push_back(*it);
            ++deg[i + 1];
            ++deg[*it + 1];
        }
    }
    MeshGraph g;
    g.n = n;
    g.n_edges = static_cast<int64_t>(uniq_i.size());
    g.edges.resize(2 * static_cast<size_t>(g.n_edges));
    g.edge_length.resize(static_cast<size_t>(g.n_edges));
    for (int64_t e = 0; e < g.n_edges; ++e) {
        int32_t i = uniq_i[e], j = uniq_j[e];
        g.edges[2 * e] = i;
        g.edges[2 * e + 1] = j;
        double dx = vertices[3 * i] - vertices[3 * j];
        double dy = vertices[3 * i + 1] - vertices[3 * j + 1];
        double dz = vertices[3 * i + 2] - vertices[3 * j + 2];
        g.edge_length[e] = std::sqrt(dx * dx + dy * dy + dz * dz);
    }

    // CSR in original order (needed for the ordering and the components).
    std::partial_sum(deg.begin(), deg.end(), deg.begin());
    std::vector<int32_t> col0(static_cast<size_t>(deg[n]));
    std::vector<double> w0(static_cast<size_t>(deg[n]));
    {
        std::vector<int64_t> fill(deg.begin(), deg.end() - 1);
        for (int64_t e = 0; e < g.n_edges; ++e) {
            int32_t i = uniq_i[e], j = uniq_j[e];
            col0[fill[i]] = j;
            w0[fill[i]++] = g.edge_length[e];
            col0[fill[j]] = i;
            w0[fill[j]++] = g.edge_length[e];
        }
    }

    // Components (labelled in order of their smallest vertex).
    {
        std::vector<int32_t> parent(static_cast<size_t>(n));
        std::iota(parent.begin(), parent.end(), 0);
        for (int64_t e = 0; e < g.n_edges; ++e) {
            int32_t a = find_root(parent, uniq_i[e]), b = find_root(parent, uniq_j[e]);
            if (a != b) parent[std::max(a, b)] = std::min(a, b);
        }
        g.component.assign(static_cast<size_t>(n), -1);
        std::vector<int32_t> label_of_root(static_cast<size_t>(n), -1);
        int32_t c = 0;
        for (int32_t v = 0; v < n; ++v) {
            int32_t r = find_root(parent, v);
            if (label_of_root[r] < 0) label_of_root[r] = c++;
            g.component[v] = label_of_root[r];
        }
        g.n_components = c;
    }

    if (reorder) {
        g.perm = reverse_cuthill_mckee(n, deg, col0);
    } else {
        g.perm.resize(static_cast<size_t>(n));
        std::iota(g.perm.begin(), g.perm.end(), 0);
    }
    g.inv.assign(static_cast<size_t>(n), 0);
    for (int32_t k = 0; k < n; ++k) g.inv[g.perm[k]] = k;

    // Internal CSR with neighbours sorted by internal index, then in link order.
    g.row.assign(static_cast<size_t>(n) + 1, 0);
    for (int32_t k = 0; k < n; ++k) {
        int32_t v = g.perm[k];
        g.row[k + 1] = g.row[k] + (deg[v + 1] - deg[v]);
    }
    g.col.resize(col0.size());
    g.w.resize(w0.size());
    std::vector<std::pair<int32_t, double>> tmp;
    for (int32_t k = 0; k < n; ++k) {
        int32_t v = g.perm[k];
        tmp.clear();
        for (int64_t e = deg[v]; e < deg[v + 1]; ++e) tmp.emplace_back(g.inv[col0[e]], w0[e]);
        std::sort(tmp.begin(), tmp.end(),
                  [](const auto& a, const auto& b) { return a.first < b.first; });
        int64_t out = g.row[k];
        for (const auto& p : tmp) {
            g.col[out] = p.first;
            g.w[out++] = p.second;
        }
    }
    order_links(g, faces, n_faces);
    set_bucket_width(g);
    return g;
}

}  // namespace gtda
