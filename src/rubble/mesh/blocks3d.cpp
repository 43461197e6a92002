#include "rubble/mesh/blocks3d.h"

#include "rubble/common/error.h"
#include "rubble/common/format.h"

#include <algorithm>
#include <map>

namespace rubble::mesh {

double block_volume6(const std::vector<double>& x, const int* t) {
  const double* p[4] = {&x[3 * t[0]], &x[3 * t[1]], &x[3 * t[2]], &x[3 * t[3]]};
  const double a[3] = {p[1][0] - p[0][0], p[1][1] - p[0][1], p[1][2] - p[0][2]};
  const double b[3] = {p[2][0] - p[0][0], p[2][1] - p[0][1], p[2][2] - p[0][2]};
  const double c[3] = {p[3][0] - p[0][0], p[3][1] - p[0][1], p[3][2] - p[0][2]};
  return a[0] * (b[1] * c[2] - b[2] * c[1]) + a[1] * (b[2] * c[0] - b[0] * c[2]) +
         a[2] * (b[0] * c[1] - b[1] * c[0]);
}

void finish_block(Block& b) {
  for (std::size_t t = 0; t < b.tets.size(); t += 4)
    if (block_volume6(b.nodes, &b.tets[t]) < 0) std::swap(b.tets[t], b.tets[t + 1]);
  static constexpr int faces[4][3] = {{1, 2, 3}, {0, 3, 2}, {0, 1, 3}, {0, 2, 1}};
  std::map<std::array<int, 3>, std::pair<int, std::array<int, 3>>> count;
  for (std::size_t t = 0; t < b.tets.size(); t += 4)
    for (const auto& f : faces) {
      const std::array<int, 3> tri = {b.tets[t + f[0]], b.tets[t + f[1]], b.tets[t + f[2]]};
      std::array<int, 3> key = tri;
      std::sort(key.begin(), key.end());
      auto& e = count[key];
      ++e.first;
      e.second = tri;
    }
  b.surface.clear();
  for (const auto& [key, e] : count)
    if (e.first == 1) b.surface.insert(b.surface.end(), e.second.begin(), e.second.end());
}

Block cuboid_block(double a, double b, double c, int split, int nx, int ny, int nz) {
  Block blk;
  auto id = [&](int i, int j, int k) { return i + (nx + 1) * (j + (ny + 1) * k); };
  for (int k = 0; k <= nz; ++k)
    for (int j = 0; j <= ny; ++j)
      for (int i = 0; i <= nx; ++i) {
        blk.nodes.push_back(a * i / nx);
        blk.nodes.push_back(b * j / ny);
        blk.nodes.push_back(c * k / nz);
      }
  for (int k = 0; k < nz; ++k)
    for (int j = 0; j < ny; ++j)
      for (int i = 0; i < nx; ++i) {
        // Cell corner v = dx + 2 dy + 4 dz.
        int v[8];
        for (int m = 0; m < 8; ++m) v[m] = id(i + (m & 1), j + ((m >> 1) & 1), k + ((m >> 2) & 1));
        auto add = [&](int p, int q, int r, int s) {
          blk.tets.insert(blk.tets.end(), {v[p], v[q], v[r], v[s]});
        };
        if (split == 6) {
          // Kuhn: paths 0 -> 7 along the axes in every order.
          add(0, 1, 3, 7);
          add(0, 1, 5, 7);
          add(0, 2, 3, 7);
          add(0, 2, 6, 7);
          add(0, 4, 5, 7);
          add(0, 4, 6, 7);
        } else if ((i + j + k) % 2 == 0) {
          add(1, 2, 4, 7);
          add(0, 1, 2, 4);
          add(3, 1, 2, 7);
          add(5, 1, 4, 7);
          add(6, 2, 4, 7);
        } else {
          add(0, 3, 5, 6);
          add(1, 0, 3, 5);
          add(2, 0, 3, 6);
          add(4, 0, 5, 6);
          add(7, 3, 5, 6);
        }
      }
  finish_block(blk);
  return blk;
}

Block tetrahedron_block(const std::array<double, 12>& x) {
  Block blk;
  blk.nodes.assign(x.begin(), x.end());
  blk.tets = {0, 1, 2, 3};
  finish_block(blk);
  return blk;
}

void move_block(Block& b, const std::array<double, 9>& r, const std::array<double, 3>& t) {
  for (std::size_t n = 0; n < b.nodes.size(); n += 3) {
    const double x = b.nodes[n], y = b.nodes[n + 1], z = b.nodes[n + 2];
    for (int d = 0; d < 3; ++d)
      b.nodes[n + d] = r[3 * d] * x + r[3 * d + 1] * y + r[3 * d + 2] * z + t[d];
  }
}

void rotate_block(Block& b, const std::array<double, 9>& r, const std::array<double, 3>& c) {
  for (std::size_t n = 0; n < b.nodes.size(); n += 3) {
    const double x = b.nodes[n] - c[0], y = b.nodes[n + 1] - c[1], z = b.nodes[n + 2] - c[2];
    for (int d = 0; d < 3; ++d)
      b.nodes[n + d] = r[3 * d] * x + r[3 * d + 1] * y + r[3 * d + 2] * z + c[d];
  }
}

std::vector<Block> blocks_of_mesh(const Mesh& mesh) {
  if (mesh.cell_type() != CellType::tet4)
    throw InputError("3D DEM: the mesh must hold linear tetrahedra (tet4)");
  const std::int32_t nb = mesh.num_bodies();
  std::vector<Block> blocks(static_cast<std::size_t>(nb));
  std::vector<int> local(static_cast<std::size_t>(mesh.num_nodes()), -1);
  const auto& cells = mesh.cells();
  const auto body = mesh.cell_body();
  const auto x = mesh.x();
  for (std::int32_t c = 0; c < mesh.num_cells(); ++c) {
    Block& b = blocks[static_cast<std::size_t>(body[c])];
    for (const std::int32_t n : cells.links(c)) {
      int& l = local[static_cast<std::size_t>(n)];
      if (l < 0) {
        l = b.num_nodes();
        b.nodes.insert(b.nodes.end(), {x[3 * n], x[3 * n + 1], x[3 * n + 2]});
      }
      b.tets.push_back(l);
    }
  }
  for (std::int32_t i = 0; i < nb; ++i) {
    if (blocks[static_cast<std::size_t>(i)].tets.empty())
      throw InputError(cat("3D DEM: body ", i, " has no tetrahedra"));
    finish_block(blocks[static_cast<std::size_t>(i)]);
  }
  return blocks;
}

} // namespace rubble::mesh
