#pragma once
// Tetrahedral meshes of small rigid blocks for the 3D kernel tests: cuboids
// split into 5 or 6 tetrahedra per cell (conforming grids), single
// tetrahedra, their surface triangles, and rigid motions of them.

#include <algorithm>
#include <array>
#include <map>
#include <vector>

namespace rubble::test3d {

struct Block {
  std::vector<double> nodes; // x y z per node
  std::vector<int> tets;     // 4 per tetrahedron, positively oriented
  std::vector<int> surface;  // 3 per boundary triangle, outward
};

inline double volume6(const std::vector<double>& x, const int* t) {
  const double* p[4] = {&x[3 * t[0]], &x[3 * t[1]], &x[3 * t[2]], &x[3 * t[3]]};
  const double a[3] = {p[1][0] - p[0][0], p[1][1] - p[0][1], p[1][2] - p[0][2]};
  const double b[3] = {p[2][0] - p[0][0], p[2][1] - p[0][1], p[2][2] - p[0][2]};
  const double c[3] = {p[3][0] - p[0][0], p[3][1] - p[0][1], p[3][2] - p[0][2]};
  return a[0] * (b[1] * c[2] - b[2] * c[1]) + a[1] * (b[2] * c[0] - b[0] * c[2]) +
         a[2] * (b[0] * c[1] - b[1] * c[0]);
}

/// Orients every tetrahedron positively and collects the boundary faces
/// (those of one tetrahedron only), outward.
inline void finish(Block& b) {
  for (std::size_t t = 0; t < b.tets.size(); t += 4)
    if (volume6(b.nodes, &b.tets[t]) < 0) std::swap(b.tets[t], b.tets[t + 1]);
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

/// Cuboid [0, a] x [0, b] x [0, c] on an nx x ny x nz grid of cells, each
/// split into 6 tetrahedra around its main diagonal (split = 6) or into 5
/// (split = 5: a central tetrahedron and four corners, mirrored in
/// alternate cells so that the faces match).
inline Block cuboid(double a, double b, double c, int split = 6, int nx = 1, int ny = 1,
                    int nz = 1) {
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
  finish(blk);
  return blk;
}

/// One tetrahedron as a block.
inline Block tetrahedron(const std::array<double, 12>& x) {
  Block blk;
  blk.nodes.assign(x.begin(), x.end());
  blk.tets = {0, 1, 2, 3};
  finish(blk);
  return blk;
}

/// x <- R x + t on every node (R row-major).
inline void move(Block& b, const std::array<double, 9>& r, const std::array<double, 3>& t) {
  for (std::size_t n = 0; n < b.nodes.size(); n += 3) {
    const double x = b.nodes[n], y = b.nodes[n + 1], z = b.nodes[n + 2];
    for (int d = 0; d < 3; ++d)
      b.nodes[n + d] = r[3 * d] * x + r[3 * d + 1] * y + r[3 * d + 2] * z + t[d];
  }
}

/// Rotates every node by R about the point c.
inline void rotate_about(Block& b, const std::array<double, 9>& r, const std::array<double, 3>& c) {
  for (std::size_t n = 0; n < b.nodes.size(); n += 3) {
    const double x = b.nodes[n] - c[0], y = b.nodes[n + 1] - c[1], z = b.nodes[n + 2] - c[2];
    for (int d = 0; d < 3; ++d)
      b.nodes[n + d] = r[3 * d] * x + r[3 * d + 1] * y + r[3 * d + 2] * z + c[d];
  }
}

} // namespace rubble::test3d
