// Edge graph of a triangle mesh in compressed sparse row form.
//
// One undirected edge per distinct vertex pair of the faces (a face with a
// repeated vertex contributes its distinct pairs only), weighted by the
// Euclidean length of the edge. The graph is stored internally in a
// locality-friendly vertex order (reverse Cuthill-McKee); `perm` maps internal
// index -> original index and `inv` original -> internal.
#pragma once

#include <cstdint>
#include <memory>
#include <vector>

namespace gtda {

// How the distance d_x from a basepoint is measured (fmm.hpp).
enum class Metric : uint8_t {
    Graph,  // shortest paths along the edges (Dijkstra)
    Fmm,    // first-order fast marching on the triangles (Kimmel-Sethian)
};

struct FmmStencils;  // fmm.hpp

struct MeshGraph {
    int32_t n = 0;                 // vertices
    int64_t n_edges = 0;           // undirected edges
    int32_t n_components = 0;      // connected components (isolated vertices count)

    // CSR adjacency in internal order: neighbours of internal vertex v are
    // col[row[v] .. row[v+1]) with weights w[...] (finite, >= 0, and so are their
    // sums: every neighbour of a reached vertex is reached), in the order of v's link
    // (the opposite edges of the faces around v: a cycle around an interior
    // vertex of a manifold, a path on its boundary), walked from one end.
    // Bit i of link[v] (rows of up to 16) is set when neighbours i - 1 and i
    // (for bit 0: the last and the first) are corners of a common face with
    // v, hence joined by an edge; the H0 recording (dijkstra.hpp) relies on
    // that, and on nothing else.
    std::vector<int64_t> row;
    std::vector<int32_t> col;
    std::vector<double> w;
    std::vector<uint16_t> link;

    // Dijkstra's two-level queue (dijkstra.hpp): distances are bucketed by
    // floor(d / bucket_width) in a ring of bucket_ring (a power of two)
    // buckets, enough for any edge. bucket_width 0 means one bucket (a plain
    // heap), the fallback for degenerate weights.
    double bucket_width = 0.0;
    int32_t bucket_ring = 1;

    std::vector<int32_t> perm;     // internal -> original
    std::vector<int32_t> inv;      // original -> internal
    std::vector<int32_t> component;  // original vertex -> component id (0-based, by smallest vertex)

    // Undirected edges in original indices, i < j, sorted lexicographically,
    // with their lengths.
    std::vector<int64_t> edges;    // 2 * n_edges, row-major (i, j)
    std::vector<double> edge_length;

    // The metric every query uses; with Metric::Fmm, the triangle updates
    // (set by enable_fmm, fmm.hpp).
    Metric metric = Metric::Graph;
    std::shared_ptr<const FmmStencils> fmm;
};

// The valid range of coordinates: |x| <= kCoordinateMax, and vertices that do not all
// coincide span at least kExtentMin (the largest side of their bounding box). Within it
// every edge length, and every sum of up to 2^31 of them, is finite, and squared lengths
// neither overflow nor underflow (geodesic_tda._validation checks the same bounds).
constexpr double kCoordinateMax = 1e40;
constexpr double kExtentMin = 1e-40;

// Build the graph. `vertices` is n x 3 row-major, `faces` m x 3 row-major.
// Throws std::invalid_argument on vertices outside the valid range (non-finite
// ones included) and std::out_of_range on face indices outside [0, n).
// `reorder`: apply reverse Cuthill-McKee (true) or keep the input order.
MeshGraph build_mesh_graph(const double* vertices, int64_t n_vertices, const int64_t* faces,
                           int64_t n_faces, bool reorder = true);

// Reverse Cuthill-McKee order of a CSR graph (given in original indices).
// Returns perm: new index -> old index.
std::vector<int32_t> reverse_cuthill_mckee(int32_t n, const std::vector<int64_t>& row,
                                           const std::vector<int32_t>& col);

}  // namespace gtda
