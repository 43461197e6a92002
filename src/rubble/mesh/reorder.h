#pragma once
// Space-filling-curve ordering of a mesh, for cache locality (issue 8).
//
// Cells are sorted by (key of their body's centre, body id, key of the
// cell's centroid, old cell id): every body's cells stay contiguous, bodies
// follow the curve, and the cells of a body follow it too. Nodes are then
// numbered by first appearance in the new cell order (each cell's nodes in
// their local order), so each body's nodes are contiguous as well; nodes in
// no cell (if any) go last, in their old order. Bodies are not renumbered:
// body ids, materials and the bond invariant "side a is the body with the
// smaller id" are untouched. A body's centre is the centre of the box of
// its nodes, a cell's centroid the mean of its corners. The key is a 2D
// Hilbert index (16 bits per axis) for 2D meshes and a 3D Morton (z-order)
// index (21 bits per axis) for 3D ones, over the bounding box of the nodes
// scaled by its largest side, so the grid cells are square.
//
// The ordering depends on the geometry and on the old ids only through the
// tie-breaks, so it is reproducible, and applying it to its own result gives
// the identity: reordering is idempotent.

#include "rubble/mesh/Mesh.h"

#include <array>
#include <cstdint>
#include <vector>

namespace rubble::mesh {

/// Index of the point (x, y) of a 2^order x 2^order grid along the Hilbert
/// curve of that order (0 <= x, y < 2^order, 1 <= order <= 16). The curve
/// starts at (0, 0), ends at (2^order - 1, 0), and its first quarter is the
/// quadrant x, y < 2^(order-1).
std::uint64_t hilbert_index(std::uint32_t x, std::uint32_t y, int order);
/// The inverse: the grid point at index d (0 <= d < 4^order) of the curve.
std::array<std::uint32_t, 2> hilbert_point(std::uint64_t d, int order);
/// Morton (z-order) index of (x, y, z): the bits of the three interleaved,
/// x lowest (0 <= x, y, z < 2^21).
std::uint64_t morton_index(std::uint32_t x, std::uint32_t y, std::uint32_t z);

/// A numbering of entities: new_to_old[i] is the old id of new entity i,
/// old_to_new its inverse.
struct Permutation {
  std::vector<std::int32_t> new_to_old;
  std::vector<std::int32_t> old_to_new;
  /// From new_to_old; throws std::invalid_argument unless it is a bijection
  /// of 0 .. n-1.
  static Permutation from_new_to_old(std::vector<std::int32_t> new_to_old);
  bool is_identity() const;
};

/// Orders of the nodes and of the cells of a mesh.
struct MeshOrder {
  Permutation nodes;
  Permutation cells;
};

/// The space-filling-curve order of the mesh (see the top of this file).
MeshOrder hilbert_order(const Mesh& m);

/// A random order (cells shuffled, nodes shuffled independently; bodies
/// kept), for benchmarks and tests of the worst case. Deterministic in seed.
MeshOrder random_order(const Mesh& m, std::uint64_t seed);

/// The mesh renumbered: node new i is old node order.nodes.new_to_old[i],
/// cell likewise. Coordinates, connectivity (each cell keeps its own local
/// node order, so local facet numbers stay valid), cell bodies, boundary
/// groups and bond facets (cells and node pairs) are renumbered; bodies,
/// materials, interface ids and the order of boundary and bond facets are
/// kept. Throws std::invalid_argument if the order does not fit the mesh.
Mesh permute(const Mesh& m, const MeshOrder& order);

/// m = permute(m, hilbert_order(m)); returns the order applied.
MeshOrder hilbert_reorder(Mesh& m);

/// Fraction of the cells' edges (consecutive corners of each cell) whose two
/// node ids differ by at most `window`: how local the numbering is. Measured
/// on a 128 x 128 structured block: row order 0.33, Hilbert 0.85, shuffled
/// 0.004; the meshes gmsh and the ridge generator write are numbered block
/// by block and score 0.7-0.9.
double near_edge_fraction(const Mesh& m, std::int32_t window = 32);

/// mesh.numbering = "auto" renumbers along the curve only a mesh whose
/// numbering is poor, near_edge_fraction below this: one whose nodes are
/// numbered in no spatial order (3-4 times slower at 10^6 cells,
/// docs/performance.md), and leaves a mesh numbered block by block or row
/// by row as it is (renumbering it gains nothing measurable, and the runs
/// stay bit for bit those of the input numbering).
inline constexpr double poor_numbering_below = 0.2;
bool numbering_is_poor(const Mesh& m);

} // namespace rubble::mesh
