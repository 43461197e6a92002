// Space-filling-curve ordering of meshes (mesh/reorder.h): the Hilbert and
// Morton indices against hand values, the reordered mesh against the
// original (same cells, facets, bonds and bodies, compared by coordinates),
// idempotence, locality on a shuffled mesh, the scene key, and a contact run
// that must not depend on the numbering beyond round-off.
#include "rubble/common/error.h"
#include "rubble/fem/material.h"
#include "rubble/io/checkpoint.h"
#include "rubble/mesh/Mesh.h"
#include "rubble/mesh/reorder.h"
#include "rubble/mesh/split.h"
#include "rubble/mesh/structured.h"
#include "rubble/scene/Scene.h"
#include "rubble/scene/build.h"
#include "rubble/solve/model2d.h"
#include "rubble/solve/run.h"
#include "tests/support/support.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>
#include <numeric>
#include <set>
#include <sstream>

using namespace rubble;
using namespace rubble::mesh;
using ::testing::HasSubstr;

namespace {

const std::filesystem::path source_dir = RUBBLE_SOURCE_DIR;

// A conforming grid of nx x ny unit squares (two triangles each, tri3 or
// tri6) split into bodies of bx x by squares, with the boundary group
// "bottom" (the edges on y = 0) and the bond interface "glued" (the shared
// edges on the line x = bx); all other shared edges are "default" bonds.
Mesh grid2d(int nx, int ny, int bx, int by, CellType type) {
  ConformingMesh c;
  c.type = type;
  const bool quad = type == CellType::tri6;
  const int r = quad ? 2 : 1; // node grid points per square side
  const int gx = r * nx + 1;
  for (int j = 0; j <= r * ny; ++j)
    for (int i = 0; i < gx; ++i)
      c.x.insert(c.x.end(), {static_cast<double>(i) / r, static_cast<double>(j) / r, 0.0});
  auto id = [&](int i, int j) { return j * gx + i; }; // in node-grid units
  const int bodies_x = (nx + bx - 1) / bx;
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i < nx; ++i) {
      const std::array<int, 2> p00{r * i, r * j}, p10{r * (i + 1), r * j},
          p11{r * (i + 1), r * (j + 1)}, p01{r * i, r * (j + 1)};
      const std::array<std::array<std::array<int, 2>, 3>, 2> tris =
          (i + j) % 2 == 0
              ? std::array<std::array<std::array<int, 2>, 3>, 2>{{{p00, p10, p11}, {p00, p11, p01}}}
              : std::array<std::array<std::array<int, 2>, 3>, 2>{
                    {{p00, p10, p01}, {p10, p11, p01}}};
      for (const auto& t : tris) {
        for (const auto& p : t) c.cells.push_back(id(p[0], p[1]));
        if (quad)
          for (int e = 0; e < 3; ++e) {
            const auto& a = t[e];
            const auto& b = t[(e + 1) % 3];
            c.cells.push_back(id((a[0] + b[0]) / 2, (a[1] + b[1]) / 2));
          }
        c.cell_body.push_back((j / by) * bodies_x + i / bx);
      }
    }
  const int nbodies = bodies_x * ((ny + by - 1) / by);
  c.body_material.assign(static_cast<std::size_t>(nbodies), 0);
  for (int b = 0; b < nbodies; b += 2) c.body_material[b] = 1;
  c.material_names = {"ice", "floe"};
  std::vector<std::int32_t> bottom, glued;
  for (int i = 0; i < nx; ++i) bottom.insert(bottom.end(), {id(r * i, 0), id(r * (i + 1), 0)});
  if (bx < nx)
    for (int j = 0; j < ny; ++j)
      glued.insert(glued.end(), {id(r * bx, r * j), id(r * bx, r * (j + 1))});
  c.boundaries = {{"bottom", bottom}};
  c.interfaces = {{"glued", glued}};
  return split_by_body(c);
}

// A conforming grid of n^3 unit cubes, each cut into the 6 tets of its Kuhn
// triangulation (conforming across cubes), in bodies of b^3 cubes, with the
// boundary group "floor" (faces on z = 0).
Mesh grid3d(int n, int b) {
  ConformingMesh c;
  c.gdim = 3;
  c.type = CellType::tet4;
  for (int k = 0; k <= n; ++k)
    for (int j = 0; j <= n; ++j)
      for (int i = 0; i <= n; ++i) c.x.insert(c.x.end(), {double(i), double(j), double(k)});
  auto id = [&](std::array<int, 3> p) { return (p[2] * (n + 1) + p[1]) * (n + 1) + p[0]; };
  const int nb = (n + b - 1) / b;
  std::vector<std::int32_t> floor;
  for (int k = 0; k < n; ++k)
    for (int j = 0; j < n; ++j)
      for (int i = 0; i < n; ++i) {
        std::array<int, 3> perm{0, 1, 2};
        do {
          std::array<std::array<int, 3>, 4> v;
          v[0] = {i, j, k};
          for (int s = 0; s < 3; ++s) {
            v[s + 1] = v[s];
            ++v[s + 1][perm[s]];
          }
          // det(e_p0, e_p1, e_p2) is the sign of the permutation: swap two
          // corners of the odd ones so that every tet is positive.
          const bool odd = (perm[0] > perm[1]) + (perm[0] > perm[2]) + (perm[1] > perm[2]) == 1 ||
                           (perm[0] > perm[1]) + (perm[0] > perm[2]) + (perm[1] > perm[2]) == 3;
          if (odd) std::swap(v[1], v[2]);
          for (const auto& p : v) c.cells.push_back(id(p));
          c.cell_body.push_back(((k / b) * nb + j / b) * nb + i / b);
        } while (std::next_permutation(perm.begin(), perm.end()));
      }
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      // The two Kuhn faces of the cube's bottom square (both diagonals from
      // (i, j) to (i+1, j+1)).
      floor.insert(floor.end(), {id({i, j, 0}), id({i + 1, j, 0}), id({i + 1, j + 1, 0})});
      floor.insert(floor.end(), {id({i, j, 0}), id({i, j + 1, 0}), id({i + 1, j + 1, 0})});
    }
  c.body_material.assign(static_cast<std::size_t>(nb * nb * nb), 0);
  c.material_names = {"ice"};
  c.boundaries = {{"floor", floor}};
  return split_by_body(c);
}

std::array<double, 3> pt(const Mesh& m, std::int32_t n) {
  return m.point(n);
}

double signed_measure(const Mesh& m, std::int32_t c) {
  const auto cn = m.cells().links(c);
  const auto a = pt(m, cn[0]), b = pt(m, cn[1]), d = pt(m, cn[2]);
  if (m.gdim() == 2) return 0.5 * ((b[0] - a[0]) * (d[1] - a[1]) - (b[1] - a[1]) * (d[0] - a[0]));
  const auto e = pt(m, cn[3]);
  const double u[3] = {b[0] - a[0], b[1] - a[1], b[2] - a[2]};
  const double v[3] = {d[0] - a[0], d[1] - a[1], d[2] - a[2]};
  const double w[3] = {e[0] - a[0], e[1] - a[1], e[2] - a[2]};
  return (u[0] * (v[1] * w[2] - v[2] * w[1]) - u[1] * (v[0] * w[2] - v[2] * w[0]) +
          u[2] * (v[0] * w[1] - v[1] * w[0])) /
         6.0;
}

void expect_bijection(const Permutation& p, std::size_t n) {
  ASSERT_EQ(p.new_to_old.size(), n);
  ASSERT_EQ(p.old_to_new.size(), n);
  std::vector<std::int32_t> sorted = p.new_to_old;
  std::sort(sorted.begin(), sorted.end());
  for (std::size_t i = 0; i < n; ++i) {
    ASSERT_EQ(sorted[i], static_cast<std::int32_t>(i));
    ASSERT_EQ(p.old_to_new[p.new_to_old[i]], static_cast<std::int32_t>(i));
  }
}

std::vector<std::array<double, 3>> facet_points(const Mesh& m, CellFacet f) {
  std::vector<std::array<double, 3>> p;
  for (auto n : m.facet_node_ids(f)) p.push_back(pt(m, n));
  return p;
}

// b = permute(a, o): everything compared by coordinates, which the
// renumbering copies exactly (so == on doubles is the right test).
void expect_same_mesh(const Mesh& a, const Mesh& b, const MeshOrder& o) {
  ASSERT_EQ(a.gdim(), b.gdim());
  ASSERT_EQ(a.cell_type(), b.cell_type());
  ASSERT_EQ(a.num_nodes(), b.num_nodes());
  ASSERT_EQ(a.num_cells(), b.num_cells());
  ASSERT_EQ(a.num_bodies(), b.num_bodies());
  expect_bijection(o.nodes, static_cast<std::size_t>(a.num_nodes()));
  expect_bijection(o.cells, static_cast<std::size_t>(a.num_cells()));
  EXPECT_TRUE(
      std::equal(a.body_material().begin(), a.body_material().end(), b.body_material().begin()));
  EXPECT_EQ(a.material_names(), b.material_names());
  EXPECT_EQ(a.interface_names(), b.interface_names());
  for (std::int32_t i = 0; i < b.num_cells(); ++i) {
    const std::int32_t c = o.cells.new_to_old[i];
    ASSERT_EQ(b.cell_body()[i], a.cell_body()[c]) << i;
    const auto na = a.cells().links(c), nb = b.cells().links(i);
    ASSERT_EQ(na.size(), nb.size());
    for (std::size_t k = 0; k < na.size(); ++k) ASSERT_EQ(pt(b, nb[k]), pt(a, na[k])) << i;
    // Same coordinates in the same order: the same signed area (volume).
    ASSERT_EQ(signed_measure(b, i), signed_measure(a, c));
    ASSERT_GT(signed_measure(b, i), 0.0);
  }
  ASSERT_EQ(a.boundaries().size(), b.boundaries().size());
  for (std::size_t g = 0; g < a.boundaries().size(); ++g) {
    const auto& ga = a.boundaries()[g];
    const auto& gb = b.boundaries()[g];
    EXPECT_EQ(ga.name, gb.name);
    ASSERT_EQ(ga.facets.size(), gb.facets.size());
    for (std::size_t k = 0; k < ga.facets.size(); ++k)
      EXPECT_EQ(facet_points(a, ga.facets[k]), facet_points(b, gb.facets[k])) << ga.name << k;
  }
  const auto& ba = a.bonds();
  const auto& bb = b.bonds();
  ASSERT_EQ(ba.size(), bb.size());
  EXPECT_EQ(ba.interface_id, bb.interface_id);
  ASSERT_EQ(ba.nodes_a.size(), bb.nodes_a.size());
  for (std::size_t k = 0; k < ba.size(); ++k) {
    EXPECT_EQ(facet_points(a, ba.side_a[k]), facet_points(b, bb.side_a[k])) << k;
    EXPECT_EQ(facet_points(a, ba.side_b[k]), facet_points(b, bb.side_b[k])) << k;
    EXPECT_EQ(a.cell_body()[ba.side_a[k].cell], b.cell_body()[bb.side_a[k].cell]);
    EXPECT_EQ(a.cell_body()[ba.side_b[k].cell], b.cell_body()[bb.side_b[k].cell]);
  }
  for (std::size_t k = 0; k < ba.nodes_a.size(); ++k) {
    EXPECT_EQ(pt(a, ba.nodes_a[k]), pt(b, bb.nodes_a[k]));
    EXPECT_EQ(pt(a, ba.nodes_b[k]), pt(b, bb.nodes_b[k]));
  }
  // Every body owns the same set of points.
  const auto nba = a.node_body(), nbb = b.node_body();
  std::vector<std::multiset<std::array<double, 3>>> sa(a.num_bodies()), sb(b.num_bodies());
  for (std::int32_t n = 0; n < a.num_nodes(); ++n) {
    sa[nba[n]].insert(pt(a, n));
    sb[nbb[n]].insert(pt(b, n));
  }
  EXPECT_EQ(sa, sb);
}

// Each body's cells and nodes are one contiguous range of ids.
void expect_bodies_contiguous(const Mesh& m) {
  auto contiguous = [](std::span<const std::int32_t> owner) {
    std::set<std::int32_t> done;
    for (std::size_t i = 0; i < owner.size(); ++i)
      if (i == 0 || owner[i] != owner[i - 1]) {
        if (!done.insert(owner[i]).second) return false;
      }
    return true;
  };
  EXPECT_TRUE(contiguous(m.cell_body()));
  const auto nb = m.node_body();
  EXPECT_TRUE(contiguous(nb));
}

// Mean |i - j| over the edges (i, j) of every cell: the spread of the node
// ids a cell's element pass touches.
double mean_edge_id_gap(const Mesh& m) {
  double sum = 0;
  std::int64_t count = 0;
  for (std::int32_t c = 0; c < m.num_cells(); ++c) {
    const auto cn = m.cells().links(c);
    for (std::size_t k = 0; k < cn.size(); ++k) {
      sum += std::abs(cn[k] - cn[(k + 1) % cn.size()]);
      ++count;
    }
  }
  return sum / static_cast<double>(count);
}

} // namespace

TEST(Reorder, HilbertOrderOneAndTwoByHand) {
  // Order 1: the U (0,0) -> (0,1) -> (1,1) -> (1,0).
  const std::array<std::array<std::uint32_t, 2>, 4> one{{{0, 0}, {0, 1}, {1, 1}, {1, 0}}};
  for (std::uint64_t d = 0; d < 4; ++d) {
    EXPECT_EQ(hilbert_index(one[d][0], one[d][1], 1), d);
    EXPECT_EQ(hilbert_point(d, 1), one[d]);
  }
  // Order 2 (drawn by hand: four U's, the first and last turned so the curve
  // enters at (0,0) and leaves at (3,0)).
  const std::array<std::array<std::uint32_t, 2>, 16> two{{{0, 0},
                                                          {1, 0},
                                                          {1, 1},
                                                          {0, 1},
                                                          {0, 2},
                                                          {0, 3},
                                                          {1, 3},
                                                          {1, 2},
                                                          {2, 2},
                                                          {2, 3},
                                                          {3, 3},
                                                          {3, 2},
                                                          {3, 1},
                                                          {2, 1},
                                                          {2, 0},
                                                          {3, 0}}};
  for (std::uint64_t d = 0; d < 16; ++d) {
    EXPECT_EQ(hilbert_index(two[d][0], two[d][1], 2), d) << d;
    EXPECT_EQ(hilbert_point(d, 2), two[d]) << d;
  }
}

TEST(Reorder, HilbertCurveVisitsEveryCellOnceThroughNeighbours) {
  for (int order : {3, 6}) {
    const std::uint32_t n = 1u << order;
    std::vector<char> seen(static_cast<std::size_t>(n) * n, 0);
    std::array<std::uint32_t, 2> prev{};
    for (std::uint64_t d = 0; d < static_cast<std::uint64_t>(n) * n; ++d) {
      const auto p = hilbert_point(d, order);
      ASSERT_LT(p[0], n);
      ASSERT_LT(p[1], n);
      ASSERT_EQ(hilbert_index(p[0], p[1], order), d);
      ASSERT_FALSE(seen[p[1] * n + p[0]]) << d;
      seen[p[1] * n + p[0]] = 1;
      if (d > 0) {
        const auto dist = std::abs(int(p[0]) - int(prev[0])) + std::abs(int(p[1]) - int(prev[1]));
        ASSERT_EQ(dist, 1) << "order " << order << " step " << d;
      }
      prev = p;
    }
  }
  // Order 16 (the one the mesh uses), sampled: neighbours, and the corners.
  for (std::uint64_t d : {0ull, 1ull, 12345ull, 1ull << 31, (1ull << 32) - 2}) {
    const auto p = hilbert_point(d, 16), q = hilbert_point(d + 1, 16);
    EXPECT_EQ(std::abs(std::int64_t(p[0]) - q[0]) + std::abs(std::int64_t(p[1]) - q[1]), 1) << d;
    EXPECT_EQ(hilbert_index(p[0], p[1], 16), d);
  }
  EXPECT_EQ(hilbert_index(65535, 0, 16), (1ull << 32) - 1);
  EXPECT_THROW(hilbert_index(4, 0, 2), std::invalid_argument);
  EXPECT_THROW(hilbert_index(0, 0, 17), std::invalid_argument);
  EXPECT_THROW(hilbert_point(16, 2), std::invalid_argument);
}

TEST(Reorder, MortonIndexInterleavesBits) {
  EXPECT_EQ(morton_index(1, 0, 0), 1u);
  EXPECT_EQ(morton_index(0, 1, 0), 2u);
  EXPECT_EQ(morton_index(0, 0, 1), 4u);
  EXPECT_EQ(morton_index(3, 0, 0), 9u);    // bits 0 and 3
  EXPECT_EQ(morton_index(2, 3, 1), 0x1eu); // x1 -> 3, y0 -> 1, y1 -> 4, z0 -> 2
  EXPECT_EQ(morton_index((1u << 21) - 1, (1u << 21) - 1, (1u << 21) - 1), (1ull << 63) - 1);
  EXPECT_THROW(morton_index(1u << 21, 0, 0), std::invalid_argument);
}

TEST(Reorder, PermutationMustBeABijection) {
  EXPECT_NO_THROW(Permutation::from_new_to_old({2, 0, 1}));
  EXPECT_THROW(Permutation::from_new_to_old({0, 0, 1}), std::invalid_argument);
  EXPECT_THROW(Permutation::from_new_to_old({0, 3, 1}), std::invalid_argument);
  EXPECT_TRUE(Permutation::from_new_to_old({0, 1, 2}).is_identity());
  EXPECT_FALSE(Permutation::from_new_to_old({1, 0, 2}).is_identity());
  const auto m = grid2d(4, 4, 2, 2, CellType::tri3);
  MeshOrder wrong = hilbert_order(m);
  wrong.nodes.new_to_old.pop_back();
  EXPECT_THROW(permute(m, wrong), std::invalid_argument);
}

TEST(Reorder, KeepsCellsFacetsBondsAndBodiesTri3AndTri6) {
  for (CellType type : {CellType::tri3, CellType::tri6}) {
    SCOPED_TRACE(std::string(to_string(type)));
    const auto input = grid2d(12, 8, 3, 4, type);
    ASSERT_GT(input.bonds().size(), 0u);
    // From a shuffled numbering, so that nothing is in order to begin with.
    const auto shuffle = random_order(input, 7);
    const auto a = permute(input, shuffle);
    expect_same_mesh(input, a, shuffle);
    const auto order = hilbert_order(a);
    EXPECT_FALSE(order.cells.is_identity());
    const auto b = permute(a, order);
    expect_same_mesh(a, b, order);
    expect_bodies_contiguous(b);
    // Bonds still join the smaller body id (side a) to the larger.
    for (std::size_t k = 0; k < b.bonds().size(); ++k)
      EXPECT_LT(b.cell_body()[b.bonds().side_a[k].cell], b.cell_body()[b.bonds().side_b[k].cell]);
    // Idempotent: the order depends on the geometry, and on the old ids only
    // through ties, which the first pass already sorted.
    const auto again = hilbert_order(b);
    EXPECT_TRUE(again.cells.is_identity());
    EXPECT_TRUE(again.nodes.is_identity());
    // In place, the same result.
    Mesh c = a;
    const auto applied = hilbert_reorder(c);
    EXPECT_EQ(applied.cells.new_to_old, order.cells.new_to_old);
    EXPECT_EQ(c.x().size(), b.x().size());
    EXPECT_TRUE(std::equal(c.x().begin(), c.x().end(), b.x().begin()));
    EXPECT_EQ(c.cells(), b.cells());
  }
}

TEST(Reorder, BodiesFollowTheCurve) {
  // A 4 x 4 grid of equal square bodies: the body centroids are the cells
  // of an order-2 grid, so consecutive bodies in the new cell order must be
  // side neighbours (distance one body pitch, 2 m), starting at the corner
  // body (0, 0).
  const auto m = permute(grid2d(8, 8, 2, 2, CellType::tri3),
                         random_order(grid2d(8, 8, 2, 2, CellType::tri3), 3));
  const auto b = permute(m, hilbert_order(m));
  std::vector<std::int32_t> seq;
  for (std::int32_t c = 0; c < b.num_cells(); ++c)
    if (seq.empty() || seq.back() != b.cell_body()[c]) seq.push_back(b.cell_body()[c]);
  ASSERT_EQ(seq.size(), 16u);
  auto centre = [&](std::int32_t body) { return std::array<int, 2>{body % 4, body / 4}; };
  EXPECT_EQ(centre(seq[0]), (std::array<int, 2>{0, 0}));
  for (std::size_t k = 1; k < seq.size(); ++k) {
    const auto p = centre(seq[k - 1]), q = centre(seq[k]);
    EXPECT_EQ(std::abs(p[0] - q[0]) + std::abs(p[1] - q[1]), 1) << k;
  }
}

TEST(Reorder, TetrahedraByMortonKeepGeometry) {
  const auto input = grid3d(4, 2);
  ASSERT_EQ(input.num_cells(), 6 * 64);
  ASSERT_EQ(input.num_bodies(), 8);
  ASSERT_GT(input.bonds().size(), 0u);
  const auto shuffle = random_order(input, 11);
  const auto a = permute(input, shuffle);
  const auto order = hilbert_order(a);
  const auto b = permute(a, order);
  expect_same_mesh(a, b, order);
  expect_bodies_contiguous(b);
  EXPECT_TRUE(hilbert_order(b).cells.is_identity());
  EXPECT_TRUE(hilbert_order(b).nodes.is_identity());
  // Locality in 3D too: the shuffle spreads edge ids over the mesh (216
  // nodes). Measured mean edge gap: input 22.5, shuffled 69.1, ordered 8.2
  // (each body's 27 nodes contiguous). Asserted: a factor 4 below shuffled.
  std::printf("3D mean edge gap: input %.1f, shuffled %.1f, ordered %.1f\n",
              mean_edge_id_gap(input), mean_edge_id_gap(a), mean_edge_id_gap(b));
  EXPECT_LT(mean_edge_id_gap(b) * 4, mean_edge_id_gap(a));
}

TEST(Reorder, LocalityOfAShuffledStructuredMesh) {
  // One 128 x 128 block (32,768 triangles, 16,641 nodes). Shuffled, an edge
  // joins two random nodes: mean id gap about nodes / 3 = 5,500. Along the
  // Hilbert curve most edges join nodes a few ids apart; the mean is still
  // O(n) (edges across the boundaries of the curve's big quadrants jump far,
  // as row order's vertical edges do), so the fraction of edges within 32
  // ids (a few cache lines of coordinates) shows the difference from row
  // order. Measured (this grid): mean gap input 86.3, shuffled 5,557,
  // Hilbert 103.8, a factor 54 below shuffled; edges within 32 ids: input
  // 33 % (the horizontal ones), shuffled 0.4 %, Hilbert 85 %. Asserted: a
  // factor 30 on the mean, and more than 75 % near edges against less than
  // 40 % for the other two: margins of about a factor 2 and 10 points from
  // the measured values, and an order local along one axis only (row
  // order) fails the second.
  const std::array<RectBlock, 1> blocks{RectBlock{0, 0, 1, 1, 128, 128, 0}};
  const auto input = rectangles(blocks, {"ice"});
  const auto shuffled = permute(input, random_order(input, 5));
  const auto ordered = permute(shuffled, hilbert_order(shuffled));
  const double g_in = mean_edge_id_gap(input), g_sh = mean_edge_id_gap(shuffled),
               g_h = mean_edge_id_gap(ordered);
  const double n_in = near_edge_fraction(input, 32), n_sh = near_edge_fraction(shuffled, 32),
               n_h = near_edge_fraction(ordered, 32);
  std::printf("mean |node id gap| along cell edges: input %.1f, shuffled %.1f, hilbert %.1f\n"
              "edges within 32 ids: input %.3f, shuffled %.3f, hilbert %.3f\n",
              g_in, g_sh, g_h, n_in, n_sh, n_h);
  EXPECT_LT(g_h * 30, g_sh);
  EXPECT_GT(n_h, 0.75);
  EXPECT_LT(n_in, 0.40);
  EXPECT_LT(n_sh, 0.40);
}

namespace {

// Two ice blocks 0.05 m square (4 x 4 squares) 10 mm apart, 10 um above a
// fixed floor, squeezed onto it by a lid coming down at 0.05 m/s from 20
// um above them, under gravity, friction 0.3 (steps of about 0.5 us). The
// lid strikes the blocks after about 800 steps and knocks them onto the
// floor; from then on it presses them into it. Returns the model after `steps` steps of 0.2 of the
// element limit (the contact limit of s = 10 E is about a quarter of it).
struct Squeeze {
  Mesh mesh;
  std::unique_ptr<solve::Model2D> model;
};

std::unique_ptr<Squeeze> squeeze(const MeshOrder* order, int steps) {
  const double gap = 1e-5;
  const RectBlock blocks[] = {{0.0, gap, 0.05, 0.05, 4, 4, 0},
                              {0.06, gap, 0.05, 0.05, 4, 4, 0},
                              {-0.05, -0.05, 0.21, 0.05, 17, 4, 1},
                              {-0.05, 0.05 + 3 * gap, 0.21, 0.05, 17, 4, 2}};
  auto p = std::make_unique<Squeeze>();
  p->mesh = rectangles(blocks, {"ice", "floor", "lid"});
  if (order) p->mesh = permute(p->mesh, *order);
  solve::ModelSetup s;
  const auto ice = fem::plane_strain(5e9, 0.3, 0.0, 900);
  s.materials = {ice, ice, ice};
  s.kind = {solve::BodyKind::deformable, solve::BodyKind::prescribed, solve::BodyKind::prescribed};
  s.velocity = {{0.0, 0.0}, {0.0, 0.0}, {0.0, -0.05}};
  s.penalty = 10 * 5e9;
  s.friction = 0.3;
  s.gravity = 9.81;
  p->model = std::make_unique<solve::Model2D>(p->mesh, s);
  const double dt = 0.2 * p->model->step_limits().element;
  for (int k = 0; k < steps; ++k) {
    if (k == steps - 1) p->model->request_energy();
    p->model->step(dt);
  }
  return p;
}

struct Difference {
  double displacement = 0; // largest |x - X| of the reference run [m]
  double position = 0;     // largest |x_ref - x_other| of a node [m]
  double energy = 0;       // largest energy difference / sum of |energies|
  double lid = 0;          // |lid force difference| / |lid force|
};

// The reference run (input numbering) against one renumbered by `order`,
// node by node through the permutation.
Difference compare(const Squeeze& ref, const Squeeze& other, const MeshOrder& order) {
  const auto& m0 = *ref.model;
  const auto& m1 = *other.model;
  Difference d;
  for (std::int32_t n = 0; n < m0.num_nodes(); ++n) {
    const std::int32_t k = order.nodes.old_to_new[n];
    for (int c = 0; c < 2; ++c) {
      EXPECT_EQ(m0.reference()[2 * n + c], m1.reference()[2 * k + c]);
      d.displacement =
          std::max(d.displacement, std::abs(m0.x()[2 * n + c] - m0.reference()[2 * n + c]));
      d.position = std::max(d.position, std::abs(m0.x()[2 * n + c] - m1.x()[2 * k + c]));
    }
  }
  const auto &e0 = m0.energies(), &e1 = m1.energies();
  const double scale =
      std::abs(e0.kinetic) + std::abs(e0.strain) + std::abs(e0.contact) + std::abs(e0.gravity);
  for (auto [a, b] : {std::pair{e0.kinetic, e1.kinetic}, std::pair{e0.strain, e1.strain},
                      std::pair{e0.contact, e1.contact}, std::pair{e0.gravity, e1.gravity}})
    d.energy = std::max(d.energy, std::abs(a - b) / scale);
  const auto f0 = m0.material_force()[2], f1 = m1.material_force()[2];
  d.lid = std::hypot(f0[0] - f1[0], f0[1] - f1[1]) / std::max(std::hypot(f0[0], f0[1]), 1e-300);
  return d;
}

} // namespace

TEST(Reorder, ContactRunDoesNotDependOnTheNumbering) {
  // The numbering changes only the order of sums (a node's forces from its
  // cells and contacts, the broad phase's pair order), so runs differ by
  // round-off. Contact amplifies it: in these runs (and others tried: a
  // block stack, a packed box) a difference of 1e-16 grows by about a
  // factor 10 every 40-80 steps once blocks are pressed together, to 1e-3
  // of the displacement after 2,000 steps of contact, shuffled or
  // Hilbert-ordered alike. So two checks:
  //  - 1,100 steps (the lid struck the blocks some 300 steps before, and
  //    they are in contact with the floor, contact energy 6e-4 J/m):
  //    round-off. Measured: positions to
  //    0.8-1.2e-10 of the largest displacement (2.8e-5 m), energies to
  //    5-8e-11 of their sum. Asserted: 1e-8 for both, a factor 100 of
  //    margin for the growth above (a wrong node or facet map shows at
  //    order 1).
  //  - 3,000 steps (2,000 of squeezing, the blocks compressed by ~5e-5 m,
  //    40 contact pairs): the same physics. Measured: positions to
  //    4.5-5.2e-3 of the displacement, the lid force to 3-4e-3, energies to
  //    4-5e-4. Asserted: 2e-2 for all three (a physical difference, e.g. a
  //    lost contact or a wrong node map, is of order 1: one block's force
  //    missing halves the lid force).
  const auto ref1 = squeeze(nullptr, 1100);
  const auto ref3 = squeeze(nullptr, 3000);
  ASSERT_GT(ref1->model->active_pairs(), 4);
  ASSERT_GT(ref3->model->active_pairs(), 20);
  for (int variant = 0; variant < 2; ++variant) {
    const char* name = variant == 0 ? "hilbert" : "shuffled";
    SCOPED_TRACE(name);
    const MeshOrder order = variant == 0 ? hilbert_order(ref1->mesh) : random_order(ref1->mesh, 13);
    ASSERT_FALSE(order.nodes.is_identity());
    const auto d1 = compare(*ref1, *squeeze(&order, 1100), order);
    const auto d3 = compare(*ref3, *squeeze(&order, 3000), order);
    std::printf("%s, 1100 steps: displacement %.3g m, positions %.3g of it, energies %.3g, lid "
                "%.3g\n",
                name, d1.displacement, d1.position / d1.displacement, d1.energy, d1.lid);
    std::printf("%s, 3000 steps: displacement %.3g m, positions %.3g of it, energies %.3g, lid "
                "%.3g\n",
                name, d3.displacement, d3.position / d3.displacement, d3.energy, d3.lid);
    EXPECT_GT(d1.displacement, 1e-5); // the lid did move the blocks
    EXPECT_LT(d1.position, 1e-8 * d1.displacement);
    EXPECT_LT(d1.energy, 1e-8);
    EXPECT_LT(d3.position, 2e-2 * d3.displacement);
    EXPECT_LT(d3.energy, 2e-2);
    EXPECT_LT(d3.lid, 2e-2);
  }
}

TEST(Reorder, SceneKeyNumbering) {
  const std::string base = R"([scene]
name = "t"
[mesh]
file = "builtin:bond_pair.geo"
)";
  const std::string materials = R"(
[materials.ice]
density = 920.0
young = 5000000000
poisson = 0.3
[time]
duration = 0.5
)";
  try {
    scene::parse_scene(base + "numbering = \"zorder\"\n" + materials, "s.toml", source_dir);
    ADD_FAILURE() << "no error";
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("s.toml"));
    EXPECT_THAT(e.what(), HasSubstr("mesh.numbering"));
    EXPECT_THAT(e.what(), HasSubstr("expected \"auto\", \"hilbert\" or \"input\", got \"zorder\""));
  }
  const auto def = scene::parse_scene(base + materials, "s.toml", source_dir);
  EXPECT_EQ(def.mesh.numbering, "auto");
  const auto in =
      scene::parse_scene(base + "numbering = \"input\"\n" + materials, "s.toml", source_dir);
  EXPECT_EQ(in.mesh.numbering, "input");
  const auto hi =
      scene::parse_scene(base + "numbering = \"hilbert\"\n" + materials, "s.toml", source_dir);
  // build_mesh applies it: "hilbert" is the Hilbert order of the input...
  std::string applied;
  const auto mi = scene::build_mesh(in, {}, nullptr, &applied);
  EXPECT_EQ(applied, "input");
  const auto mh = scene::build_mesh(hi, {}, nullptr, &applied);
  EXPECT_EQ(applied, "hilbert");
  Mesh expect = mi;
  hilbert_reorder(expect);
  EXPECT_EQ(mh.cells(), expect.cells());
  EXPECT_TRUE(std::equal(mh.x().begin(), mh.x().end(), expect.x().begin()));
  EXPECT_EQ(mh.bonds().nodes_a, expect.bonds().nodes_a);
  // ... and "auto" keeps gmsh's numbering, which is local (block by block).
  ASSERT_FALSE(numbering_is_poor(mi));
  const auto ma = scene::build_mesh(def, {}, nullptr, &applied);
  EXPECT_EQ(applied, "input");
  EXPECT_EQ(ma.cells(), mi.cells());
}

// "auto" renumbers only a mesh numbered in no spatial order: a shuffled
// block is poor, the same block in row order or along the curve is not.
// (The threshold 0.2 sits between row order's 0.33 and the 0.004 of a
// shuffled numbering on this block; see the locality test above.)
TEST(Reorder, AutoRenumbersOnlyAPoorNumbering) {
  const std::array<RectBlock, 1> blocks{RectBlock{0, 0, 1, 1, 128, 128, 0}};
  const Mesh rows = rectangles(blocks, {"ice"});
  const Mesh shuffled = permute(rows, random_order(rows, 3));
  Mesh ordered = shuffled;
  hilbert_reorder(ordered);
  EXPECT_FALSE(numbering_is_poor(rows));
  EXPECT_TRUE(numbering_is_poor(shuffled));
  EXPECT_FALSE(numbering_is_poor(ordered));
  EXPECT_GT(near_edge_fraction(ordered), near_edge_fraction(rows));
}

TEST(Reorder, ResumeRefusesACheckpointOfAnotherNumbering) {
  // A checkpoint holds node values in the numbering it was written with.
  // Resuming under another numbering would scramble the state, so it is
  // refused with the fix in the message; a checkpoint that does not say its
  // numbering (written by an older rubble) is refused too.
  namespace fs = std::filesystem;
  const test::TempDir tmp;
  const fs::path dir = tmp / "run";
  const fs::path scene_file = source_dir / "tests/data/stack_demo.toml";
  auto load = [&](const std::string& numbering, const std::string& duration = "0.001") {
    return scene::load_scene(scene_file,
                             {"output.dir=\"" + dir.string() + "\"", "time.duration=" + duration,
                              "output.interval=0.001", "mesh.numbering=\"" + numbering + "\""});
  };
  solve::RunOptions quiet;
  quiet.quiet = true;
  std::ostringstream log;
  solve::run_scene(load("input"), quiet, log);
  const fs::path cp = dir / "checkpoint.h5";
  ASSERT_TRUE(fs::exists(cp));
  auto c = io::read_checkpoint(cp);
  EXPECT_EQ(c.strings.at("numbering"), "input");
  c.strings.erase("numbering"); // as written before mesh.numbering
  io::write_checkpoint(dir / "old.h5", c);
  solve::RunOptions resume = quiet;
  resume.resume = cp;
  try {
    solve::run_scene(load("hilbert", "0.002"), resume, log);
    ADD_FAILURE() << "no error for another numbering";
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr(cp.string()));
    EXPECT_THAT(e.what(), HasSubstr("key 'mesh.numbering' = \"hilbert\""));
    EXPECT_THAT(e.what(), HasSubstr("--set mesh.numbering=\"input\""));
  }
  resume.resume = dir / "old.h5";
  try {
    solve::run_scene(load("input", "0.002"), resume, log);
    ADD_FAILURE() << "no error for a checkpoint without its numbering";
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("old.h5: the checkpoint has no 'numbering'"));
  }
  // The matching numbering resumes (a longer test: the run is complete).
  resume.resume = cp;
  EXPECT_NO_THROW(solve::run_scene(load("input", "0.002"), resume, log));
}
