#pragma once
// Tetrahedral meshes of single rigid blocks for the 3D DEM: cuboids split
// into 5 or 6 tetrahedra per grid cell (conforming), single tetrahedra, the
// blocks of a tet4 scene mesh, their outward surface triangles, and rigid
// motions of them. A Block's node indices are its own (0 .. nodes / 3).

#include "rubble/mesh/Mesh.h"

#include <array>
#include <cstdint>
#include <vector>

namespace rubble::mesh {

struct Block {
  std::vector<double> nodes; ///< x y z per node [m]
  std::vector<int> tets;     ///< 4 node indices per tetrahedron, positively oriented
  std::vector<int> surface;  ///< 3 node indices per boundary triangle, outward
  std::int32_t num_nodes() const { return static_cast<std::int32_t>(nodes.size() / 3); }
  std::int32_t num_tets() const { return static_cast<std::int32_t>(tets.size() / 4); }
  std::int32_t num_triangles() const { return static_cast<std::int32_t>(surface.size() / 3); }
};

/// Six times the signed volume of tetrahedron t (4 indices) of x.
double block_volume6(const std::vector<double>& x, const int* t);

/// Orients every tetrahedron positively and collects the boundary faces
/// (those of one tetrahedron only), outward (counter-clockwise seen from
/// outside), sorted by their node triple.
void finish_block(Block& b);

/// Cuboid [0, a] x [0, b] x [0, c] [m] on an nx x ny x nz grid of cells,
/// each split into 6 tetrahedra around its main diagonal (split = 6) or
/// into 5 (split = 5: a central tetrahedron and four corners, mirrored in
/// alternate cells so that the faces match).
Block cuboid_block(double a, double b, double c, int split = 6, int nx = 1, int ny = 1, int nz = 1);

/// One tetrahedron (12 coordinates) as a block.
Block tetrahedron_block(const std::array<double, 12>& x);

/// x <- R x + t on every node (R row-major).
void move_block(Block& b, const std::array<double, 9>& r, const std::array<double, 3>& t);

/// Rotates every node by R (row-major) about the point c.
void rotate_block(Block& b, const std::array<double, 9>& r, const std::array<double, 3>& c);

/// The bodies of a tet4 mesh as blocks (node indices renumbered per body,
/// tetrahedra oriented, surfaces collected), in body order. Throws
/// InputError for a mesh that is not tet4 or a body without cells.
std::vector<Block> blocks_of_mesh(const Mesh& mesh);

} // namespace rubble::mesh
