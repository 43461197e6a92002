#pragma once
// The 3D kernel tests' blocks: mesh/blocks3d.h under the tests' names.

#include "rubble/mesh/blocks3d.h"

#include <array>
#include <vector>

namespace rubble::test3d {

using Block = mesh::Block;

inline double volume6(const std::vector<double>& x, const int* t) {
  return mesh::block_volume6(x, t);
}
inline void finish(Block& b) {
  mesh::finish_block(b);
}
inline Block cuboid(double a, double b, double c, int split = 6, int nx = 1, int ny = 1,
                    int nz = 1) {
  return mesh::cuboid_block(a, b, c, split, nx, ny, nz);
}
inline Block tetrahedron(const std::array<double, 12>& x) {
  return mesh::tetrahedron_block(x);
}
inline void move(Block& b, const std::array<double, 9>& r, const std::array<double, 3>& t) {
  mesh::move_block(b, r, t);
}
inline void rotate_about(Block& b, const std::array<double, 9>& r, const std::array<double, 3>& c) {
  mesh::rotate_block(b, r, c);
}

} // namespace rubble::test3d
