#pragma once
// Structured meshes of rectangular blocks, for tests, benchmarks and the
// reference problems: each block an nx x ny grid of squares split into two
// triangles each, every block its own body (no shared nodes, no bonds
// unless blocks are given as one conforming mesh).

#include "rubble/mesh/Mesh.h"

#include <span>
#include <string>
#include <vector>

namespace rubble::mesh {

struct RectBlock {
  double x0, y0, width, height; ///< lower-left corner and size [m]
  int nx, ny;                   ///< cells along x and y
  std::int32_t material = 0;    ///< index into the material names
};

/// Separate rectangular bodies (body i = blocks[i]); tri3 cells,
/// counter-clockwise, diagonals alternating so the mesh has no preferred
/// direction.
Mesh rectangles(std::span<const RectBlock> blocks, std::vector<std::string> material_names);

} // namespace rubble::mesh
