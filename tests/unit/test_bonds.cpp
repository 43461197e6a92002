// Tests of the freeze bonds (rubble/bonds): bond points from the mesh, tie
// groups and their least-norm holding forces, the failure criterion
// (Eq. 3.6-3.7), the release (Eq. 3.8) and the cohesive softening law
// (Eq. 3.9-3.12) in both force forms, the stiffness bound, and the bond
// properties. References are analytical (strengths, G l, the two-node tie
// formula of MECHANICS-NOTES) or conservation laws (momentum, work = stored
// + dissipated energy). The mechanics tests run the passes in small explicit
// (leapfrog) integrations of two or three point masses held by springs.

#include "rubble/bonds/bond_points.h"
#include "rubble/bonds/cohesive.h"
#include "rubble/common/error.h"
#include "rubble/common/random.h"
#include "rubble/mesh/split.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <functional>
#include <limits>
#include <map>
#include <numbers>
#include <string>
#include <vector>

namespace {

using namespace rubble::bonds;
using V2 = Vec<2>;

constexpr double pi = std::numbers::pi;

double dot(const V2& a, const V2& b) {
  return a[0] * b[0] + a[1] * b[1];
}
double norm(const V2& a) {
  return std::sqrt(dot(a, a));
}

// ---------------------------------------------------------------------------
// Meshes

/// A conforming tri3 mesh on the grid xs x ys (each rectangle cut into two
/// counter-clockwise triangles), body of rectangle (i, j) = body(i, j),
/// split into bodies that own their nodes.
rubble::mesh::Mesh grid_mesh(const std::vector<double>& xs, const std::vector<double>& ys,
                             const std::function<int(int, int)>& body) {
  rubble::mesh::ConformingMesh c;
  c.gdim = 2;
  c.type = rubble::mesh::CellType::tri3;
  const int nx = static_cast<int>(xs.size()) - 1, ny = static_cast<int>(ys.size()) - 1;
  for (int j = 0; j <= ny; ++j)
    for (int i = 0; i <= nx; ++i) c.x.insert(c.x.end(), {xs[i], ys[j], 0.0});
  int nbodies = 0;
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i < nx; ++i) {
      const std::int32_t n00 = j * (nx + 1) + i, n10 = n00 + 1, n01 = n00 + nx + 1, n11 = n01 + 1;
      c.cells.insert(c.cells.end(), {n00, n10, n11, n00, n11, n01});
      c.cell_body.insert(c.cell_body.end(), 2, body(i, j));
      nbodies = std::max(nbodies, body(i, j) + 1);
    }
  c.body_material.assign(nbodies, 0);
  c.material_names = {"ice"};
  return rubble::mesh::split_by_body(c);
}

/// Coordinates of node i of a 2D mesh.
V2 at(const rubble::mesh::Mesh& m, std::int32_t i) {
  return {m.x()[3 * i], m.x()[3 * i + 1]};
}

V2 point_normal(const BondPoints& p, std::int32_t i) {
  return {p.normal[2 * i], p.normal[2 * i + 1]};
}

/// The point whose node a sits at (x, y), or -1.
std::int32_t point_at(const rubble::mesh::Mesh& m, const BondPoints& p, double x, double y,
                      std::int32_t skip = -1) {
  for (std::int32_t i = 0; i < p.size(); ++i) {
    const V2 q = at(m, p.node_a[i]);
    if (i != skip && std::abs(q[0] - x) < 1e-12 && std::abs(q[1] - y) < 1e-12) return i;
  }
  return -1;
}

TEST(BondPoints, TwoBlockInterface) {
  // [0, 2] x [0, 1] in 4 x 2 squares; body 0 left of x = 1, body 1 right:
  // the interface x = 1 has nodes at y = 0, 0.5, 1 with tributary lengths
  // 0.25, 0.5, 0.25 (half of each adjacent facet), normal +x (a to b).
  const auto mesh =
      grid_mesh({0, 0.5, 1, 1.5, 2}, {0, 0.5, 1}, [](int i, int) { return i < 2 ? 0 : 1; });
  ASSERT_EQ(mesh.bonds().size(), 2u);
  const BondPoints p = bond_points(mesh);
  ASSERT_EQ(p.size(), 3);
  EXPECT_EQ(p.num_groups(), 3);
  double total = 0;
  for (std::int32_t i = 0; i < p.size(); ++i) {
    const V2 xa = at(mesh, p.node_a[i]), xb = at(mesh, p.node_b[i]);
    EXPECT_EQ(xa, xb) << "paired nodes coincide (split copies coordinates)";
    EXPECT_DOUBLE_EQ(xa[0], 1.0);
    const double expected = std::abs(xa[1] - 0.5) < 1e-12 ? 0.5 : 0.25;
    // Exact: sums of halves of edges of length 0.5.
    EXPECT_DOUBLE_EQ(p.length[i], expected);
    EXPECT_DOUBLE_EQ(p.normal[2 * i], 1.0);
    EXPECT_DOUBLE_EQ(p.normal[2 * i + 1], 0.0);
    const V2 t = tangent(point_normal(p, i));
    EXPECT_DOUBLE_EQ(t[0], 0.0);
    EXPECT_DOUBLE_EQ(t[1], 1.0);
    // Side a is body 0 (the smaller id).
    EXPECT_EQ(mesh.node_body()[p.node_a[i]], 0);
    EXPECT_EQ(mesh.node_body()[p.node_b[i]], 1);
    EXPECT_EQ(p.group_nodes.num_links(p.group[i]), 2);
    EXPECT_EQ(p.node_group[p.node_a[i]], p.group[i]);
    EXPECT_EQ(p.node_group[p.node_b[i]], p.group[i]);
    total += p.length[i];
  }
  // The tributary lengths add up to the interface length (round-off only).
  EXPECT_NEAR(total, 1.0, 1e-15);
  // Each facet lists its two points; the middle point is shared.
  ASSERT_EQ(p.facet_points.size(), 4u);
  EXPECT_EQ(p.nodes_per_facet, 2);
  const std::int32_t mid = point_at(mesh, p, 1.0, 0.5);
  int shared = 0;
  for (auto q : p.facet_points) shared += q == mid;
  EXPECT_EQ(shared, 2);
  // Nodes off the interface belong to no group.
  int ungrouped = 0;
  for (auto g : p.node_group) ungrouped += g < 0;
  EXPECT_EQ(ungrouped, mesh.num_nodes() - 6);
}

TEST(BondPoints, BentInterfaceNormalIsTributaryWeightedMean) {
  // Columns x = 0, 1, 3 and rows y = 0, 1, 2; body 1 = the upper-right
  // rectangle [1, 3] x [1, 2], body 0 the L around it. The interface bends
  // at (1, 1): a vertical facet of length 1 (normal +x from body 0 into 1)
  // and a horizontal one of length 2 (normal +y). The corner point takes
  // half of each, l = 0.5 + 1, and n = normalise(0.5 (1, 0) + 1 (0, 1)).
  const auto mesh =
      grid_mesh({0, 1, 3}, {0, 1, 2}, [](int i, int j) { return i == 1 && j == 1 ? 1 : 0; });
  const BondPoints p = bond_points(mesh);
  ASSERT_EQ(p.size(), 3);
  const std::int32_t corner = point_at(mesh, p, 1, 1);
  ASSERT_GE(corner, 0);
  EXPECT_DOUBLE_EQ(p.length[corner], 1.5);
  const V2 n = point_normal(p, corner);
  const double s = std::hypot(0.5, 1.0);
  // Round-off of one normalisation.
  EXPECT_NEAR(n[0], 0.5 / s, 1e-15);
  EXPECT_NEAR(n[1], 1.0 / s, 1e-15);
  const std::int32_t top = point_at(mesh, p, 1, 2), right = point_at(mesh, p, 3, 1);
  ASSERT_GE(top, 0);
  ASSERT_GE(right, 0);
  EXPECT_DOUBLE_EQ(p.length[top], 0.5);
  EXPECT_DOUBLE_EQ(p.length[right], 1.0);
  EXPECT_EQ(point_normal(p, top), (V2{1, 0}));
  EXPECT_EQ(point_normal(p, right), (V2{0, 1}));
}

TEST(BondPoints, ThreeBlockJunctionIsOneGroupOfThreePairs) {
  // 2 x 2 unit squares: body 0 = lower left, 1 = lower right, 2 = the top
  // row. At (1, 1) three blocks meet: pairs 0-1, 0-2 and 1-2 (a cycle), one
  // tie group of three nodes.
  const auto mesh = grid_mesh({0, 1, 2}, {0, 1, 2}, [](int i, int j) { return j == 1 ? 2 : i; });
  const BondPoints p = bond_points(mesh);
  ASSERT_EQ(p.size(), 6);
  ASSERT_EQ(p.num_groups(), 4);
  const auto body = mesh.node_body();
  std::int32_t junction = -1;
  for (std::int32_t g = 0; g < p.num_groups(); ++g)
    if (p.group_nodes.num_links(g) == 3) junction = g;
  ASSERT_GE(junction, 0);
  EXPECT_EQ(p.group_points.num_links(junction), 3);
  std::vector<std::pair<int, int>> pairs;
  for (auto q : p.group_points.links(junction)) {
    pairs.emplace_back(body[p.node_a[q]], body[p.node_b[q]]);
    EXPECT_EQ(at(mesh, p.node_a[q]), (V2{1, 1}));
    // Each pair has half of its one facet at the junction.
    EXPECT_DOUBLE_EQ(p.length[q], 0.5);
    // local[] indexes the group's node list.
    EXPECT_EQ(p.group_nodes.links(junction)[p.local[2 * q]], p.node_a[q]);
    EXPECT_EQ(p.group_nodes.links(junction)[p.local[2 * q + 1]], p.node_b[q]);
  }
  std::sort(pairs.begin(), pairs.end());
  EXPECT_EQ(pairs, (std::vector<std::pair<int, int>>{{0, 1}, {0, 2}, {1, 2}}));
}

TEST(BondPoints, FourBlockCrossIsAFourCycle) {
  // Four unit squares, each its own body: at the centre four nodes, tied by
  // the four edge-sharing pairs 0-1, 0-2, 1-3, 2-3 (diagonal blocks share
  // no facet, hence no bond point).
  const auto mesh = grid_mesh({0, 1, 2}, {0, 1, 2}, [](int i, int j) { return 2 * j + i; });
  const BondPoints p = bond_points(mesh);
  std::int32_t centre = -1;
  for (std::int32_t g = 0; g < p.num_groups(); ++g)
    if (p.group_nodes.num_links(g) == 4) centre = g;
  ASSERT_GE(centre, 0);
  EXPECT_EQ(p.group_points.num_links(centre), 4);
}

TEST(BondPoints, Tet4Face) {
  // Two positive tetrahedra sharing the face (1, 2, 3) of the unit corner
  // tetrahedron; its area is sqrt(3)/2, a third to each corner, and its
  // normal from body 0 into body 1 is (1, 1, 1)/sqrt(3).
  rubble::mesh::ConformingMesh c;
  c.gdim = 3;
  c.type = rubble::mesh::CellType::tet4;
  c.x = {0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1, 1, 1, 1};
  c.cells = {0, 1, 2, 3, 1, 2, 3, 4};
  c.cell_body = {0, 1};
  c.body_material = {0, 0};
  c.material_names = {"ice"};
  const auto mesh = rubble::mesh::split_by_body(c);
  const BondPoints p = bond_points(mesh);
  ASSERT_EQ(p.size(), 3);
  EXPECT_EQ(p.gdim, 3);
  for (std::int32_t i = 0; i < 3; ++i) {
    // Round-off of a cross product and a square root.
    EXPECT_NEAR(p.length[i], std::sqrt(3.0) / 6.0, 1e-15);
    for (int d = 0; d < 3; ++d) EXPECT_NEAR(p.normal[3 * i + d], 1.0 / std::sqrt(3.0), 1e-15);
  }
}

TEST(BondPoints, RejectsBadPairs) {
  const std::vector<double> n = {1, 0};
  auto make = [&](std::int32_t a, std::int32_t b, double l, std::vector<double> nn) {
    const std::int32_t na[] = {a}, nb[] = {b};
    return make_bond_points(2, 4, na, nb, {l}, std::move(nn), {0});
  };
  EXPECT_NO_THROW(make(0, 1, 0.5, n));
  EXPECT_THROW(make(0, 4, 0.5, n), rubble::InputError);
  EXPECT_THROW(make(2, 2, 0.5, n), rubble::InputError);
  EXPECT_THROW(make(0, 1, 0.0, n), rubble::InputError);
  EXPECT_THROW(make(0, 1, 0.5, {1, 1}), rubble::InputError);
  const std::int32_t na[] = {0, 0}, nb[] = {1, 1};
  EXPECT_THROW(make_bond_points(2, 4, na, nb, {1, 1}, {1, 0, 1, 0}, {0, 0}), rubble::InputError);
}

// ---------------------------------------------------------------------------
// Failure criterion

TEST(BondTraction, EffectiveTractionEq37) {
  const double beta = 0.5, mu = 0.3;
  // Tension branch: an ellipse with semi-axes 1 (normal) and beta
  // (tangential); exact arithmetic on these values up to one sqrt.
  EXPECT_DOUBLE_EQ(effective_traction(1.0, 0.0, beta, mu), 1.0);
  EXPECT_DOUBLE_EQ(effective_traction(0.0, 0.5, beta, mu), 1.0);
  EXPECT_DOUBLE_EQ(effective_traction(0.6, 0.4, beta, mu), 1.0); // 0.36 + 0.64
  EXPECT_DOUBLE_EQ(effective_traction(0.0, -0.0, beta, mu), 0.0);
  // Compression branch: (|t_t| - mu |t_n|) / beta.
  EXPECT_DOUBLE_EQ(effective_traction(-1.0, 0.8, beta, mu), (0.8 - 0.3) / 0.5);
  EXPECT_LT(effective_traction(-1.0, 0.2, beta, mu), 0.0);
  // Continuous at t_n = 0 (both branches give |t_t| / beta).
  EXPECT_NEAR(effective_traction(-1e-300, 0.3, beta, mu), effective_traction(0.0, 0.3, beta, mu),
              1e-15);
  // From a holding force: t = -g / l; g along -n (pulling b back) is tension.
  const V2 n = {std::cos(0.3), std::sin(0.3)};
  const V2 t = tangent(n);
  const double l = 0.25;
  const V2 g = {-l * (0.6 * n[0] + 0.4 * t[0]), -l * (0.6 * n[1] + 0.4 * t[1])};
  // Round-off of resolving a rotated vector.
  EXPECT_NEAR(hold_effective_traction<2>(g, n, l, beta, mu), 1.0, 1e-14);
  // The same force reversed is compression: (0.4 - 0.3 * 0.6) / 0.5.
  EXPECT_NEAR(hold_effective_traction<2>({-g[0], -g[1]}, n, l, beta, mu), 0.44, 1e-14);
}

// ---------------------------------------------------------------------------
// Tie groups

TEST(BondTies, TwoNodesReduceToMechanicsNotesFormula) {
  // g = (m_b f_a - m_a f_b) / (m_a + m_b) on node b (MECHANICS-NOTES
  // section 3, with + = b); both nodes accelerate with (f_a + f_b) / m.
  rubble::Random rng(7);
  const std::int32_t na[] = {0}, nb[] = {1};
  const BondPoints p = make_bond_points(2, 2, na, nb, {0.3}, {1, 0}, {0});
  TieWorkspace ws(p);
  const std::vector<BondState> state = {BondState::intact};
  for (int trial = 0; trial < 20; ++trial) {
    const std::vector<double> m = {rng.uniform(0.1, 10), rng.uniform(0.1, 10)};
    std::vector<double> f(4);
    for (double& v : f) v = rng.uniform(-1e4, 1e4);
    std::vector<double> a(4), hold(2);
    tie_pass(p, state, m, f, a, hold, ws);
    for (int d = 0; d < 2; ++d) {
      const double expected = (m[1] * f[d] - m[0] * f[2 + d]) / (m[0] + m[1]);
      // A few roundings of numbers of size 1e4.
      EXPECT_NEAR(hold[d], expected, 1e-11);
      EXPECT_EQ(a[d], a[2 + d]) << "tied nodes get the same acceleration, bit for bit";
      EXPECT_NEAR(a[d], (f[d] + f[2 + d]) / (m[0] + m[1]), 1e-11);
    }
  }
}

/// Node equilibrium of a group: sum over the intact points at node i of
/// +g (i = b) or -g (i = a), minus (m_i a_i - f_i), largest over nodes.
double equilibrium_error(const BondPoints& p, const std::vector<BondState>& state,
                         const std::vector<double>& m, const std::vector<double>& f,
                         const std::vector<double>& a, const std::vector<double>& hold) {
  std::vector<double> tie(f.size(), 0.0);
  for (std::int32_t q = 0; q < p.size(); ++q) {
    if (state[q] != BondState::intact) continue;
    for (int d = 0; d < 2; ++d) {
      tie[2 * p.node_b[q] + d] += hold[2 * q + d];
      tie[2 * p.node_a[q] + d] -= hold[2 * q + d];
    }
  }
  double err = 0;
  for (std::size_t i = 0; i < m.size(); ++i)
    for (int d = 0; d < 2; ++d)
      err = std::max(err, std::abs(tie[2 * i + d] - (m[i] * a[2 * i + d] - f[2 * i + d])));
  return err;
}

TEST(BondTies, JunctionLeastNormSplit) {
  // Three blocks at one point: nodes 0, 1, 2 tied by points (0,1), (1,2),
  // (0,2), a cycle. Node equilibrium leaves one free circulation
  // (g01 + g12 - g02 can be anything); the least-norm rule makes it zero.
  rubble::Random rng(11);
  const std::int32_t na[] = {0, 1, 0}, nb[] = {1, 2, 2};
  const BondPoints p =
      make_bond_points(2, 3, na, nb, {0.5, 0.5, 0.5}, {1, 0, 0, 1, 0, 1}, {0, 0, 0});
  ASSERT_EQ(p.num_groups(), 1);
  TieWorkspace ws(p);
  for (int trial = 0; trial < 20; ++trial) {
    std::vector<double> m(3), f(6), a(6), hold(6);
    for (double& v : m) v = rng.uniform(0.1, 10);
    for (double& v : f) v = rng.uniform(-1e4, 1e4);
    const std::vector<BondState> all(3, BondState::intact);
    tie_pass(p, all, m, f, a, hold, ws);
    const double scale = 1e4;
    // Equilibrium and the circulation to round-off of the 2x2 solve on
    // forces of size 1e4.
    EXPECT_LT(equilibrium_error(p, all, m, f, a, hold), 1e-11 * scale);
    for (int d = 0; d < 2; ++d) {
      EXPECT_NEAR(hold[d] + hold[2 + d] - hold[4 + d], 0.0, 1e-11 * scale);
      EXPECT_EQ(a[d], a[2 + d]);
      EXPECT_EQ(a[d], a[4 + d]);
    }
    // Point (0,2) broken: a chain 0-1-2; the tree fixes the forces:
    // g12 = r2, g01 = r1 + r2 with r_i = m_i a - f_i.
    std::vector<BondState> chain = all;
    chain[2] = BondState::broken;
    tie_pass(p, chain, m, f, a, hold, ws);
    for (int d = 0; d < 2; ++d) {
      const double ac = (f[d] + f[2 + d] + f[4 + d]) / (m[0] + m[1] + m[2]);
      const double r1 = m[1] * ac - f[2 + d], r2 = m[2] * ac - f[4 + d];
      EXPECT_NEAR(hold[2 + d], r2, 1e-11 * scale);
      EXPECT_NEAR(hold[d], r1 + r2, 1e-11 * scale);
      EXPECT_EQ(hold[4 + d], 0.0);
    }
    // Points (1,2) and (0,2) broken: node 2 is free, nodes 0-1 a pair with
    // the two-node formula.
    std::vector<BondState> pair = chain;
    pair[1] = BondState::softening;
    tie_pass(p, pair, m, f, a, hold, ws);
    for (int d = 0; d < 2; ++d) {
      EXPECT_NEAR(hold[d], (m[1] * f[d] - m[0] * f[2 + d]) / (m[0] + m[1]), 1e-11 * scale);
      EXPECT_EQ(a[d], a[2 + d]);
      EXPECT_EQ(a[4 + d], f[4 + d] / m[2]);
      EXPECT_EQ(hold[2 + d], 0.0);
    }
  }
}

TEST(BondTies, FourCycleLeastNorm) {
  // The cross junction: points (0,1), (0,2), (1,3), (2,3). The loop
  // 0 -> 1 -> 3 -> 2 -> 0 has circulation g01 + g13 - g23 - g02 = 0.
  rubble::Random rng(13);
  const std::int32_t na[] = {0, 0, 1, 2}, nb[] = {1, 2, 3, 3};
  const BondPoints p =
      make_bond_points(2, 4, na, nb, {1, 1, 1, 1}, {1, 0, 0, 1, 0, 1, 1, 0}, {0, 0, 0, 0});
  TieWorkspace ws(p);
  const std::vector<BondState> all(4, BondState::intact);
  for (int trial = 0; trial < 20; ++trial) {
    std::vector<double> m(4), f(8), a(8), hold(8);
    for (double& v : m) v = rng.uniform(0.1, 10);
    for (double& v : f) v = rng.uniform(-1e4, 1e4);
    tie_pass(p, all, m, f, a, hold, ws);
    // Round-off of a 3x3 Cholesky solve on forces of size 1e4.
    EXPECT_LT(equilibrium_error(p, all, m, f, a, hold), 1e-7);
    for (int d = 0; d < 2; ++d)
      EXPECT_NEAR(hold[d] + hold[4 + d] - hold[6 + d] - hold[2 + d], 0.0, 1e-7);
    // Least norm among all solutions g + s z (z the loop vector): the norm
    // grows for any s != 0 (a direct check of the minimum).
    const double z[4] = {1, -1, 1, -1};
    auto norm2 = [&](double s) {
      double n2 = 0;
      for (int q = 0; q < 4; ++q)
        for (int d = 0; d < 2; ++d) n2 += std::pow(hold[2 * q + d] + s * z[q] * (d == 0), 2);
      return n2;
    };
    EXPECT_LT(norm2(0.0), norm2(1e-3));
    EXPECT_LT(norm2(0.0), norm2(-1e-3));
  }
}

// ---------------------------------------------------------------------------
// A rig of point masses for explicit integrations.

struct Rig {
  Rig(BondPoints p, const std::map<std::string, InterfaceProperties>& props, LawParameters l,
      std::vector<double> mass, double step, const std::vector<std::string>& names = {"default"})
      : points(std::move(p)), law(l), ws(points), m(std::move(mass)), dt(step) {
    strengths = assign_strengths(points, names, props, 1);
    h = BondHistory(points, strengths);
    const std::size_t n = m.size();
    x.assign(2 * n, 0.0);
    v.assign(2 * n, 0.0);
    fext.assign(2 * n, 0.0);
    fc.assign(2 * n, 0.0);
    f.assign(2 * n, 0.0);
    a.assign(2 * n, 0.0);
    hold.assign(2 * static_cast<std::size_t>(points.size()), 0.0);
  }

  /// One leapfrog step with the external forces in fext (set by the
  /// caller from x(n), v(n-1/2)): cohesive forces, tie pass, failure check
  /// and release, update.
  void step() {
    x_eval = x;
    std::fill(fc.begin(), fc.end(), 0.0);
    broke += cohesive_pass(points, strengths, law, x, h, fc);
    for (std::size_t i = 0; i < m.size(); ++i)
      for (int d = 0; d < 2; ++d) {
        f[2 * i + d] = fext[2 * i + d] + fc[2 * i + d];
        a[2 * i + d] = f[2 * i + d] / m[i];
      }
    tie_pass(points, h.state, m, f, a, hold, ws);
    released += release_failed(points, strengths, law, hold, m, bound_dt < 0 ? dt : bound_dt, h);
    for (std::size_t i = 0; i < 2 * m.size(); ++i) {
      v[i] += dt * a[i];
      x[i] += dt * v[i];
    }
    time += dt;
  }

  V2 node(const std::vector<double>& s, std::int32_t i) const { return {s[2 * i], s[2 * i + 1]}; }
  /// Opening of point p at which the last step evaluated the forces.
  V2 opening(std::int32_t p) const {
    return {x_eval[2 * points.node_b[p]] - x_eval[2 * points.node_a[p]],
            x_eval[2 * points.node_b[p] + 1] - x_eval[2 * points.node_a[p] + 1]};
  }
  /// Cohesive force on node b of point p at the last step (a single point
  /// per node pair in these rigs).
  V2 cohesive(std::int32_t p) const { return node(fc, points.node_b[p]); }
  /// Stored energy at the positions and history of the last evaluation,
  /// less the energy the releases put in: work done on the bonds =
  /// stored() + dissipated.
  double stored() const {
    return stored_energy(points, strengths, law, x_eval, h) -
           total_release_energy(points, strengths, law, h);
  }

  BondPoints points;
  LawParameters law;
  PointStrengths strengths;
  BondHistory h;
  TieWorkspace ws;
  std::vector<double> m, x, v, fext, fc, f, a, hold, x_eval;
  double dt, time = 0;
  double bound_dt = -1; ///< step for the stiffness bound at release (< 0: dt; 0: none)
  int released = 0, broke = 0;
};

/// One bond point (nodes 0 = a, 1 = b) with normal n and length l.
BondPoints single_point(const V2& n, double l) {
  const std::int32_t na[] = {0}, nb[] = {1};
  return make_bond_points(2, 2, na, nb, {l}, {n[0], n[1]}, {0});
}

// Freeze-bond values of Publication IV's order: sigma_cr 20 kPa, tau_cr
// 10 kPa (beta = 0.5), G 1 J/m^2, on a point of l = 0.25 m: F0 = 5 kN/m in
// tension and delta_f = 2 G l / F0 = 0.1 mm. Node masses of small ice
// elements [kg/m].
constexpr double sigma_cr = 20e3, tau_cr = 10e3, G = 1.0, l_point = 0.25;
constexpr double mass_a = 3.0, mass_b = 5.0;

std::map<std::string, InterfaceProperties> properties(double s = sigma_cr, double t = tau_cr) {
  InterfaceProperties p;
  p.sigma_cr = s;
  p.tau_cr = t;
  p.fracture_energy = G;
  return {{"default", p}};
}

/// Work done on the bond by its nodes, -int g . d(delta), by the
/// trapezoidal rule over the steps (independent of the kernel's closed-form
/// dissipation).
struct WorkMeter {
  V2 g_prev{0, 0}, d_prev{0, 0};
  double work = 0;
  void add(const V2& g, const V2& d) {
    work -=
        0.5 * ((g[0] + g_prev[0]) * (d[0] - d_prev[0]) + (g[1] + g_prev[1]) * (d[1] - d_prev[1]));
    g_prev = g;
    d_prev = d;
  }
};

struct PullResult {
  double t_n = 0, t_t = 0;         // traction from the loads at release [Pa]
  double dissipated = 0, work = 0; // at break [J/m]
  double max_balance_error = 0;    // max |work - stored - dissipated| [J/m]
  double f0_normal = 0, f0_norm = 0;
  bool broke = false;
};

/// Two nodes on one bond point (normal n), each held by an isotropic spring
/// ks to a grip: grip a fixed, grip b moving along dir at speed V, with a
/// light mass-proportional damping against the oscillations of release.
/// Runs until the point has broken.
PullResult pull(CohesiveLaw form, const V2& n, const V2& dir, double V) {
  LawParameters law;
  law.law = form;
  const double dt = 5e-6;
  Rig rig(single_point(n, l_point), properties(), law, {mass_a, mass_b}, dt);
  const double ks = 1e9, alpha = 200;
  PullResult r;
  WorkMeter meter;
  const double tau = 1e-3; // the grip's speed rises smoothly to V (no shock)
  for (int it = 0; it < 2000000 && !r.broke; ++it) {
    const double U = V * (rig.time - tau * (1.0 - std::exp(-rig.time / tau)));
    const V2 grip_b = {U * dir[0], U * dir[1]};
    for (int d = 0; d < 2; ++d) {
      rig.fext[d] = -ks * rig.x[d] - alpha * rig.m[0] * rig.v[d];
      rig.fext[2 + d] = ks * (grip_b[d] - rig.x[2 + d]) - alpha * rig.m[1] * rig.v[2 + d];
    }
    const bool was_intact = rig.h.state[0] == BondState::intact;
    rig.step();
    if (was_intact && rig.h.state[0] == BondState::softening) {
      // The load carried across the bond: the mean of the two nodes' loads
      // (inertia is negligible in this slow pull), over l.
      const V2 tr = {0.5 * (rig.fext[2] - rig.fext[0]) / l_point,
                     0.5 * (rig.fext[3] - rig.fext[1]) / l_point};
      r.t_n = dot(tr, n);
      r.t_t = dot(tr, tangent(n));
      const V2 f0 = {rig.h.f0[0], rig.h.f0[1]};
      r.f0_normal = dot(f0, n);
      r.f0_norm = norm(f0);
    }
    if (rig.h.state[0] != BondState::intact) {
      meter.add(rig.cohesive(0), rig.opening(0));
      const double stored = rig.stored();
      r.max_balance_error =
          std::max(r.max_balance_error, std::abs(meter.work - stored - rig.h.dissipated[0]));
    }
    r.broke = rig.h.state[0] == BondState::broken;
  }
  r.dissipated = rig.h.dissipated[0];
  r.work = meter.work;
  return r;
}

const V2 n30 = {std::cos(pi / 6), std::sin(pi / 6)};

TEST(BondPull, FailsAtSigmaCrAndDissipatesGl) {
  // Pure opening along a normal at 30 degrees: failure when the load
  // reaches sigma_cr l, and the work of the cohesive force at full opening
  // equals G l, in both force forms (in pure opening they coincide).
  for (const CohesiveLaw form : {CohesiveLaw::as_printed, CohesiveLaw::work_conjugate}) {
    const PullResult r = pull(form, n30, n30, 2e-3);
    ASSERT_TRUE(r.broke);
    // 2% (the tolerance). The load grows 5 N/m per step (1e-3 of
    // sigma_cr l), damping forces are alpha m V / 2 ~ 1e-4 of it.
    EXPECT_NEAR(r.t_n, sigma_cr, 0.02 * sigma_cr);
    EXPECT_NEAR(r.t_t, 0.0, 0.02 * sigma_cr);
    // Released at t_e = sigma_cr exactly (Eq. 3.8 at the failure state).
    EXPECT_NEAR(r.f0_norm, sigma_cr * l_point, 1e-9 * sigma_cr * l_point);
    // 2% (the tolerance); the trapezoidal work has errors of the
    // order of (opening per step / delta_f)^2 = 1e-8 plus the last step
    // across delta_f.
    EXPECT_NEAR(r.work, G * l_point, 0.02 * G * l_point);
    EXPECT_NEAR(r.dissipated, G * l_point, 0.02 * G * l_point);
    // Work on the bond = stored + dissipated at every step, to 0.1% of G l
    // (trapezoidal error; the closed form is exact in pure opening).
    EXPECT_LT(r.max_balance_error, 1e-3 * G * l_point);
  }
}

TEST(BondShear, SlidingDissipationAsPrintedAndWorkConjugate) {
  // Pure sliding (no normal load): failure at |t_t| = tau_cr; the printed
  // Eq. 3.11 dissipates G l / beta, the work-conjugate form G l.
  const double beta = tau_cr / sigma_cr;
  const V2 t30 = tangent(n30);
  for (const CohesiveLaw form : {CohesiveLaw::as_printed, CohesiveLaw::work_conjugate}) {
    const PullResult r = pull(form, n30, t30, 2e-3);
    ASSERT_TRUE(r.broke);
    // 2%: as in BondPull.
    EXPECT_NEAR(std::abs(r.t_t), tau_cr, 0.02 * tau_cr);
    EXPECT_NEAR(r.t_n, 0.0, 0.02 * tau_cr);
    const double expected = form == CohesiveLaw::as_printed ? G * l_point / beta : G * l_point;
    // 2%: as in BondPull.
    EXPECT_NEAR(r.work, expected, 0.02 * expected) << "form " << int(form);
    EXPECT_NEAR(r.dissipated, expected, 0.02 * expected) << "form " << int(form);
    EXPECT_LT(r.max_balance_error, 1e-3 * expected);
  }
}

TEST(BondShear, FailureUnderCompression) {
  // A constant normal compression N and a slowly ramped shear T on the two
  // nodes: t_n = -N / l, t_t = T / l; failure where
  // (|t_t| - mu |t_n|) / beta = sigma_cr, i.e. T = tau_cr l + mu N, for
  // three compressive loads. After release only the tangential part of the
  // holding force is cohesive.
  const double mu = 0.3;
  LawParameters law;
  law.friction = mu;
  const V2 n = n30, t = tangent(n30);
  for (const double compression : {0.5 * sigma_cr, 1.0 * sigma_cr, 3.0 * sigma_cr}) {
    const double N = compression * l_point;
    Rig rig(single_point(n, l_point), properties(), law, {mass_a, mass_b}, 1e-5);
    const double rate = 1.0; // N/m per step
    double T_release = -1;
    for (int it = 0; it < 1000000 && T_release < 0; ++it) {
      const double T = rate * it;
      for (int d = 0; d < 2; ++d) {
        rig.fext[2 + d] = -N * n[d] + T * t[d];
        rig.fext[d] = N * n[d] - T * t[d];
      }
      rig.step();
      if (rig.h.state[0] == BondState::softening) T_release = T;
    }
    const double expected = tau_cr * l_point + mu * N;
    // 2% (the tolerance); the ramp step is 1e3 N/m, below 0.04 of
    // the failure load, and the test releases on the first step at or above
    // it, so the error is below one ramp step.
    EXPECT_NEAR(T_release, expected, 0.02 * expected) << "N/l = " << compression;
    EXPECT_LE(T_release - expected, rate);
    EXPECT_GE(T_release - expected, 0.0);
    // f_c0: tangential only (to round-off), scaled to t_e = sigma_cr. The
    // whole traction vector is scaled (compression too), so |f_c0| is off
    // the failure load by up to T / (beta sigma_cr l) < 3 ramp steps.
    const V2 f0 = {rig.h.f0[0], rig.h.f0[1]};
    EXPECT_NEAR(dot(f0, n), 0.0, 1e-12 * expected);
    EXPECT_NEAR(norm(f0), expected, 3 * rate);
    // It resists the sliding: on node b it points along -t.
    EXPECT_LT(dot(f0, t), 0.0);
  }
}

// Bonds frozen at rest (BondHistory::locked): the failure check acts on the
// change of the holding force since the lock; the released point softens
// from its whole holding force.
TEST(BondFrozen, TheCheckActsOnTheChangeOfTheHoldingForce) {
  Rig rig(single_point(n30, l_point), properties(), LawParameters{}, {mass_a, mass_b}, 1e-5);
  const double s_l = sigma_cr * l_point;
  // Tension T: the tie pulls node b back towards a, g = -T n.
  auto tension = [&](double T) { return std::vector<double>{-T * n30[0], -T * n30[1]}; };
  const std::vector<double> m = {mass_a, mass_b};
  {
    // Unlocked, 1.5 sigma_cr l fails at once.
    BondHistory h(rig.points, rig.strengths);
    EXPECT_EQ(release_failed(rig.points, rig.strengths, rig.law, tension(1.5 * s_l), m, 1e-5, h),
              1);
  }
  {
    // Locked at 1.5 sigma_cr l: holds, also 0.99 sigma_cr l more; fails at
    // 1.01 sigma_cr l more and softens from the whole force, 2.51 sigma_cr l.
    BondHistory h(rig.points, rig.strengths);
    h.locked = tension(1.5 * s_l);
    EXPECT_EQ(overstressed_points(rig.points, rig.strengths, rig.law, h.locked, h), 1);
    EXPECT_EQ(release_failed(rig.points, rig.strengths, rig.law, tension(1.5 * s_l), m, 1e-5, h),
              0);
    EXPECT_EQ(release_failed(rig.points, rig.strengths, rig.law, tension(2.49 * s_l), m, 1e-5, h),
              0);
    EXPECT_EQ(release_failed(rig.points, rig.strengths, rig.law, tension(2.51 * s_l), m, 1e-5, h),
              1);
    ASSERT_EQ(h.state[0], BondState::softening);
    const V2 f0 = {h.f0[0], h.f0[1]};
    // Not scaled (to round-off): the tension it holds, F0 = |f_c0|, delta_f
    // = 2 G l / F0 (Eq. 3.12).
    EXPECT_NEAR(dot(f0, n30), -2.51 * s_l, 1e-12 * s_l);
    EXPECT_NEAR(dot(f0, tangent(n30)), 0.0, 1e-12 * s_l);
    EXPECT_NEAR(h.force0[0], 2.51 * s_l, 1e-12 * s_l);
    EXPECT_NEAR(h.delta_f[0], 2 * G * l_point / (2.51 * s_l), 1e-12 * h.delta_f[0]);
  }
  {
    // Locked under a compression of 5 sigma_cr l: a tension change of
    // 1.01 sigma_cr l fails it while the whole force still compresses
    // without shear; it softens from the change, scaled to sigma_cr l.
    BondHistory h(rig.points, rig.strengths);
    h.locked = tension(-5 * s_l);
    EXPECT_EQ(overstressed_points(rig.points, rig.strengths, rig.law, h.locked, h), 0);
    EXPECT_EQ(release_failed(rig.points, rig.strengths, rig.law, tension(-3.99 * s_l), m, 1e-5, h),
              1);
    const V2 f0 = {h.f0[0], h.f0[1]};
    EXPECT_NEAR(dot(f0, n30), -s_l, 1e-12 * s_l);
    EXPECT_GT(h.force0[0], 0.0);
  }
}

TEST(BondFrozen, APreloadedBondFailsOnTheAddedLoadAndDissipatesGl) {
  // Two nodes pulled apart by a preload of 1.5 sigma_cr l (above strength),
  // locked in, then by an added load ramped slowly: the point releases when
  // the added load reaches sigma_cr l, and from there until it breaks the
  // work on it is its stored energy plus its dissipation, G l at break.
  for (const CohesiveLaw form : {CohesiveLaw::as_printed, CohesiveLaw::work_conjugate}) {
    LawParameters law;
    law.law = form;
    Rig rig(single_point(n30, l_point), properties(), law, {mass_a, mass_b}, 2e-6);
    const double s_l = sigma_cr * l_point, P0 = 1.5 * s_l;
    auto load = [&](double P) {
      for (int d = 0; d < 2; ++d) {
        rig.fext[2 + d] = P * n30[d] - 2000 * rig.m[1] * rig.v[2 + d];
        rig.fext[d] = -P * n30[d] - 2000 * rig.m[0] * rig.v[d];
      }
    };
    load(P0);
    // The lock: the tie's holding force under the preload.
    std::vector<double> f = rig.fext, a(4), hold(2);
    tie_pass(rig.points, rig.h.state, rig.m, f, a, hold, rig.ws);
    rig.h.locked = hold;
    const double rate = 5.0; // N/m per step: 1e-3 of sigma_cr l
    double added = -1;
    WorkMeter meter;
    double max_error = 0;
    for (int it = 0; it < 400000 && rig.h.state[0] != BondState::broken; ++it) {
      const double P = P0 + rate * it; // on past the release, so that it opens
      load(P);
      rig.step();
      if (added < 0 && rig.h.state[0] != BondState::intact) added = P - P0;
      if (rig.h.state[0] != BondState::intact) {
        meter.add(rig.cohesive(0), rig.opening(0));
        max_error = std::max(max_error, std::abs(meter.work - rig.stored() - rig.h.dissipated[0]));
      }
    }
    ASSERT_EQ(rig.h.state[0], BondState::broken) << "form " << int(form);
    // Within one ramp step of sigma_cr l (the first step at or above it).
    EXPECT_GE(added, s_l - 1e-9 * s_l);
    EXPECT_LE(added, s_l + rate);
    // G l to 2% (as BondPull: trapezoidal work, the last step across
    // delta_f), and the balance at every step to 0.1% of G l (trapezoidal
    // work of a fast opening: 0.008% at this step, 0.1% at 5e-6 s).
    EXPECT_NEAR(rig.h.dissipated[0], G * l_point, 0.02 * G * l_point) << "form " << int(form);
    EXPECT_NEAR(meter.work, G * l_point, 0.02 * G * l_point) << "form " << int(form);
    EXPECT_LT(max_error, 1e-3 * G * l_point) << "form " << int(form);
  }
}

TEST(BondShear, APointsOwnFrictionOverridesTheLaws) {
  // PointStrengths::friction (a contact law of the point's two materials)
  // replaces LawParameters::friction in Eq. 3.7: the point releases at
  // T = tau_cr l + mu_point N with mu_point = 0.1, not the law's 0.3.
  LawParameters law;
  law.friction = 0.3;
  const double mu_point = 0.1;
  const V2 n = n30, t = tangent(n30);
  const double N = sigma_cr * l_point;
  Rig rig(single_point(n, l_point), properties(), law, {mass_a, mass_b}, 1e-5);
  rig.strengths.friction = {mu_point};
  double T_release = -1;
  for (int it = 0; it < 1000000 && T_release < 0; ++it) {
    const double T = 1.0 * it;
    for (int d = 0; d < 2; ++d) {
      rig.fext[2 + d] = -N * n[d] + T * t[d];
      rig.fext[d] = N * n[d] - T * t[d];
    }
    rig.step();
    if (rig.h.state[0] == BondState::softening) T_release = T;
  }
  const double expected = tau_cr * l_point + mu_point * N;
  // Within one ramp step (1 N/m) above the failure load, as above.
  EXPECT_GE(T_release - expected, 0.0);
  EXPECT_LE(T_release - expected, 1.0);
}

TEST(BondUnloadReload, FollowsEq310AndCreatesNoEnergy) {
  // Pure opening to 0.4 delta_f, closing to 0.02 delta_f, reopening until
  // broken, through stiff springs to a grip moved at +-V. At every step the
  // cohesive force equals Eq. 3.10 evaluated by the test from the opening
  // history (with the documented release shift: opening delta + delta_0 n
  // in pure opening, envelope from (delta_0, F0) to (delta_f, 0)), the
  // dissipated energy does not change below delta_m, the bond gives back no
  // more than it stored, and work = stored + dissipated.
  const V2 n = n30;
  const double beta = tau_cr / sigma_cr;
  const double dt = 5e-6, ks = 1e9, alpha = 200, V = 2e-3;
  Rig rig(single_point(n, l_point), properties(), LawParameters{}, {mass_a, mass_b}, dt);
  WorkMeter meter;
  double U = 0, dm_ref = 0, max_eq_error = 0, max_balance = 0, min_held = 0;
  double work_at_turn = 0, stored_at_turn = 0, work_closed = 0, stored_closed = 0, d_closed = 0;
  double d_at_turn = 0;
  int phase = 0; // 0 opening, 1 closing, 2 reopening
  int unloading_steps = 0, reloading_steps = 0;
  for (int it = 0; it < 2000000 && rig.h.state[0] != BondState::broken; ++it) {
    for (int d = 0; d < 2; ++d) {
      rig.fext[d] = -ks * rig.x[d] - alpha * rig.m[0] * rig.v[d];
      rig.fext[2 + d] = ks * (U * n[d] - rig.x[2 + d]) - alpha * rig.m[1] * rig.v[2 + d];
    }
    const bool softening = rig.h.state[0] == BondState::softening;
    const double d_before = rig.h.dissipated[0];
    rig.step();
    U += (phase == 1 ? -V : V) * dt;
    if (!softening) continue; // the cohesive pass did not run on the point
    const V2 delta = rig.opening(0);
    const V2 g = rig.cohesive(0);
    meter.add(g, delta);
    const double held = rig.stored(); // stored - release energy
    max_balance = std::max(max_balance, std::abs(meter.work - held - rig.h.dissipated[0]));
    // Work done on the bond minus dissipation = what it holds (less the
    // release energy): never below -psi_0.
    min_held = std::min(min_held, meter.work - rig.h.dissipated[0]);

    // Eq. 3.10 from the test's own opening history.
    const double F0 = rig.h.force0[0], df = rig.h.delta_f[0], d0 = rig.h.delta_0[0];
    if (dm_ref == 0) dm_ref = d0;
    const double dn = dot(delta, n) + d0, dt_ = dot(delta, tangent(n));
    const double de = std::sqrt(beta * beta * dt_ * dt_ + std::max(dn, 0.0) * std::max(dn, 0.0));
    auto envelope = [&](double e) { return std::max(0.0, F0 * (df - e) / (df - d0)); };
    double F_ref;
    if (de >= dm_ref) {
      F_ref = envelope(de);
      dm_ref = de;
    } else {
      F_ref = envelope(dm_ref) * de / dm_ref;
      EXPECT_EQ(rig.h.dissipated[0], d_before) << "no dissipation below delta_m";
      (phase == 1 ? unloading_steps : reloading_steps) += 1;
    }
    max_eq_error = std::max(max_eq_error, std::abs(norm(g) - F_ref) / F0);

    if (phase == 0 && dm_ref >= 0.4 * df) {
      phase = 1;
      work_at_turn = meter.work;
      stored_at_turn = held;
      d_at_turn = rig.h.dissipated[0];
    } else if (phase == 1 && de <= 0.02 * df) {
      phase = 2;
      work_closed = meter.work;
      stored_closed = held;
      d_closed = rig.h.dissipated[0];
    }
  }
  ASSERT_EQ(rig.h.state[0], BondState::broken);
  ASSERT_EQ(phase, 2);
  EXPECT_GT(unloading_steps, 1000);
  EXPECT_GT(reloading_steps, 1000);
  // Eq. 3.10 to round-off: the same formula evaluated twice.
  EXPECT_LT(max_eq_error, 1e-9);
  const double Gl = G * l_point;
  // Closing gives back at most what the bond stored at the turn (the part
  // dissipated after the turn, while the pair still opened by inertia, is
  // lost), and the trapezoidal work closes the balance: 0.1% of G l covers
  // its error (the force is linear along each step but for the steps where
  // loading turns into unloading).
  EXPECT_LE(work_at_turn - work_closed, stored_at_turn - stored_closed + 1e-3 * Gl);
  EXPECT_NEAR(work_at_turn - work_closed, stored_at_turn - stored_closed - (d_closed - d_at_turn),
              1e-3 * Gl);
  const double psi0 = 0.5 * rig.h.force0[0] * rig.h.delta_0[0];
  EXPECT_GT(min_held, -psi0 - 1e-3 * Gl);
  EXPECT_LT(max_balance, 1e-3 * Gl);
  // Total at break: G l (2%, the tolerance; exact in closed form).
  EXPECT_NEAR(rig.h.dissipated[0], Gl, 0.02 * Gl);
  EXPECT_NEAR(meter.work, Gl, 0.02 * Gl);
}

TEST(BondSplit, ConservesMassAndMomentum) {
  // A three-block junction and five pairs with random masses, normals and
  // strengths, loaded by random forces that pull them apart and shake them.
  // Ties and cohesive forces are internal: at every step the momentum
  // changes by exactly dt times the external forces (to round-off); tied
  // pairs stay at the same position bit for bit, and each node keeps its
  // own mass (the arrays are never resized or rewritten).
  rubble::Random rng(2024);
  std::vector<std::int32_t> na = {0, 1, 0}, nb = {1, 2, 2};
  std::vector<double> len = {0.3, 0.2, 0.25}, nrm = {1, 0, 0, 1, 0, 1};
  for (int k = 0; k < 5; ++k) {
    na.push_back(3 + 2 * k);
    nb.push_back(4 + 2 * k);
    len.push_back(rng.uniform(0.1, 0.5));
    const double th = rng.uniform(0, 2 * pi);
    nrm.insert(nrm.end(), {std::cos(th), std::sin(th)});
  }
  const std::int32_t nn = 13;
  BondPoints p = make_bond_points(2, nn, na, nb, len, nrm, std::vector<std::int32_t>(8, 0));
  std::vector<double> m(nn);
  for (double& v : m) v = rng.uniform(1, 10);
  const std::vector<double> m0 = m;
  auto props = properties(2e3, 1e3); // weak: most bonds fail within the run
  props["default"].spread = Spread::uniform;
  props["default"].spread_width = 0.5;
  Rig rig(std::move(p), props, LawParameters{0.3, CohesiveLaw::as_printed, 1e-3}, m, 1e-5);
  std::vector<double> amp(2 * nn), freq(2 * nn), bias(2 * nn);
  for (int i = 0; i < 2 * nn; ++i) {
    amp[i] = rng.uniform(0, 500);
    freq[i] = rng.uniform(10, 300);
    bias[i] = rng.uniform(-300, 300);
  }
  auto momentum = [&](int d) {
    double s = 0;
    for (int i = 0; i < nn; ++i) s += rig.m[i] * rig.v[2 * i + d];
    return s;
  };
  double max_err = 0, scale = 0;
  for (int it = 0; it < 20000; ++it) {
    double fsum[2] = {0, 0};
    for (int i = 0; i < 2 * nn; ++i) {
      rig.fext[i] =
          bias[i] * std::min(1.0, rig.time / 0.05) + amp[i] * std::sin(freq[i] * rig.time);
      fsum[i % 2] += rig.fext[i];
    }
    const double p0[2] = {momentum(0), momentum(1)};
    rig.step();
    for (int d = 0; d < 2; ++d) {
      max_err = std::max(max_err, std::abs(momentum(d) - p0[d] - rig.dt * fsum[d]));
      scale = std::max(scale, std::abs(momentum(d)) + rig.dt * 1e3 * nn);
    }
    for (std::int32_t q = 3; q < rig.points.size(); ++q)
      if (rig.h.state[q] == BondState::intact) {
        ASSERT_EQ(rig.x[2 * na[q]], rig.x[2 * nb[q]]);
        ASSERT_EQ(rig.x[2 * na[q] + 1], rig.x[2 * nb[q] + 1]);
      }
  }
  // Round-off: 13 nodes' momenta summed, each rounded at 1e-16 relative.
  EXPECT_LT(max_err, 1e-13 * scale);
  EXPECT_EQ(rig.m, m0);
  // The run did split bonds (else it tests nothing).
  const BondCounts c = count_states(rig.h);
  EXPECT_GE(rig.released, 4);
  EXPECT_GE(c.softening + c.broken, 4);
}

TEST(BondTies, JunctionBreaksIntoBondedSubgroups) {
  // Three blocks at one point: a (0) and b (1) side by side (normal +x),
  // c (2) on top of both (normal +y). a-b is strong, a-c and b-c weak; c is
  // pulled up and a, b down. a-c and b-c release and break; a and b stay
  // tied (same position bit for bit), c leaves.
  const std::int32_t na[] = {0, 0, 1}, nb[] = {1, 2, 2};
  BondPoints p = make_bond_points(2, 3, na, nb, {0.25, 0.25, 0.25}, {1, 0, 0, 1, 0, 1}, {0, 1, 1});
  std::map<std::string, InterfaceProperties> props = properties();
  props["weak"] = props["default"];
  props["weak"].sigma_cr = 2e3;
  props["weak"].tau_cr = 1e3;
  const std::vector<std::string> names = {"default", "weak"};
  LawParameters law;
  std::vector<double> m = {2, 3, 4};
  Rig rig(std::move(p), props, law, m, 1e-5, names);
  for (int it = 0; it < 200000 && rig.h.state[1] != BondState::broken; ++it) {
    const double P = 1e5 * rig.time; // N/m
    rig.fext = {0, -0.5 * P, 0, -0.5 * P, 0, P};
    rig.step();
    ASSERT_EQ(rig.h.state[0], BondState::intact);
    ASSERT_EQ(rig.x[0], rig.x[2]);
    ASSERT_EQ(rig.x[1], rig.x[3]);
  }
  for (int it = 0; it < 20000; ++it) rig.step();
  EXPECT_EQ(rig.h.state[0], BondState::intact);
  EXPECT_EQ(rig.h.state[1], BondState::broken);
  EXPECT_EQ(rig.h.state[2], BondState::broken);
  EXPECT_EQ(rig.x[1], rig.x[3]);
  EXPECT_GT(rig.x[5] - rig.x[1], 10 * std::max(rig.h.delta_f[1], rig.h.delta_f[2]));
  // Now a-b is a lone pair: its holding force is the two-node formula,
  // (m_b f_a - m_a f_b) / m = (0, -P / 10) with f_a = f_b = (0, -P / 2)
  // (round-off of forces of size P).
  const double P = rig.fext[5];
  EXPECT_NEAR(rig.hold[0], 0.0, 1e-12 * P);
  EXPECT_NEAR(rig.hold[1], -0.1 * P, 1e-12 * P);
}

} // namespace

namespace {

struct OpenCloseResult {
  double dm_drop = 0, dm_end = 0, delta_0 = 0, amp_first = 0, amp_last = 0;
};

/// Two free masses on a sliding bond point, no damping: the shear load P
/// (on b along t, -P on a) is ramped to failure, kept rising for `open`
/// more steps (the pair opens a little), then dropped to half: the pair
/// closes partly and oscillates on the un-/reloading line. bound: the
/// release gets the stiffness bound (dt) or none (0, with a negligible
/// shift_fraction).
OpenCloseResult open_close(bool bound, int open, int steps) {
  const V2 n = n30, t = tangent(n30);
  const double dt = 5e-6;
  LawParameters law;
  law.shift_fraction = 1e-9;
  Rig rig(single_point(n, l_point), properties(), law, {mass_a, mass_b}, dt);
  rig.bound_dt = bound ? dt : 0.0;
  const double rate = 0.5; // N/m per step
  double P = 0.999 * tau_cr * l_point;
  int after = -1;
  OpenCloseResult r;
  std::vector<double> s_hist;
  for (int it = 0; it < steps; ++it) {
    for (int d = 0; d < 2; ++d) {
      rig.fext[2 + d] = P * t[d];
      rig.fext[d] = -P * t[d];
    }
    rig.step();
    if (after < 0) {
      P += rate;
      if (rig.h.state[0] == BondState::softening) after = 0;
      continue;
    }
    if (after < open) P += rate;
    if (++after == open) {
      P *= 0.5;
      r.dm_drop = rig.h.delta_m[0];
    }
    if (after > open) s_hist.push_back(dot(rig.opening(0), t));
  }
  r.dm_end = rig.h.delta_m[0];
  r.delta_0 = rig.h.delta_0[0];
  // Oscillation amplitude (half the range of the sliding) in the first and
  // the last 2000 steps after the drop.
  auto amp = [&](std::size_t b, std::size_t e) {
    const auto [lo, hi] = std::minmax_element(s_hist.begin() + b, s_hist.begin() + e);
    return 0.5 * (*hi - *lo);
  };
  r.amp_first = amp(0, 2000);
  r.amp_last = amp(s_hist.size() - 2000, s_hist.size());
  return r;
}

TEST(BondStability, StiffnessBoundKeepsOpenCloseStable) {
  // The un-/reloading stiffness F(delta_m) / delta_m of a point that has
  // opened only a little exceeds the stable limit 4 m_red / dt^2 of the
  // explicit step. With the bound (delta_0 = F0 / k_max) the pair that
  // opened a little and closed partly oscillates on the un-/reloading line
  // with a constant amplitude and delta_m barely moves (an overshoot of the
  // still-opening pair above delta_m at the drop, below 10%). Without it
  // the same run is unstable and erodes the bond: delta_m grows by orders
  // of magnitude (which shows that the first part of the test can fail).
  for (const int open : {3, 10}) {
    const OpenCloseResult b = open_close(true, open, 20000);
    const double m_red = mass_a * mass_b / (mass_a + mass_b);
    // delta_0 = F0 / k_max with F0 = tau_cr l (pure shear) and
    // k_max = m_red / dt^2 (beta < 1); round-off only.
    EXPECT_NEAR(b.delta_0, tau_cr * l_point * 25e-12 / m_red, 1e-12 * b.delta_0);
    EXPECT_LT(b.dm_end, 1.1 * b.dm_drop) << "open " << open;
    // A stable leapfrog oscillator keeps its amplitude (to the 1% that the
    // sampling of 2000 steps and the few loading steps change it).
    EXPECT_LT(b.amp_last, 1.01 * b.amp_first) << "open " << open;
    const OpenCloseResult u = open_close(false, open, 20000);
    EXPECT_GT(u.dm_end, 30 * u.dm_drop) << "open " << open;
  }
}

// ---------------------------------------------------------------------------
// Kernel-level checks

/// A released point of the kernel: pure tension (g along -n) or pure shear
/// (g along -t) at failure, l = l_point, no stiffness bound.
CohesiveState<2> released(const V2& n, bool shear, const LawParameters& p) {
  const Strength s{sigma_cr, tau_cr, G};
  const V2 t = tangent(n);
  const double F = shear ? tau_cr * l_point : sigma_cr * l_point;
  const V2 g = shear ? V2{-F * t[0], -F * t[1]} : V2{-F * n[0], -F * n[1]};
  const double te = hold_effective_traction<2>(g, n, l_point, s.beta(), p.friction);
  return release<2>(g, n, l_point, te, s, p, std::numeric_limits<double>::infinity());
}

TEST(BondRelease, ForceStartsAtF0AndTurnsContinuously) {
  // At release the force is f_c0 exactly; along an opening at 60 degrees
  // to the direction f_c0 resists, it turns continuously into the law's
  // direction (no jump), and once |delta| >> delta_0 it is the thesis' law
  // of the unshifted opening.
  const double beta = tau_cr / sigma_cr;
  const V2 n = n30, t = tangent(n30);
  for (const CohesiveLaw form : {CohesiveLaw::as_printed, CohesiveLaw::work_conjugate})
    for (const bool shear : {false, true}) {
      LawParameters p;
      p.law = form;
      CohesiveState<2> s = released(n, shear, p);
      V2 g;
      ASSERT_TRUE(cohesive_force<2>({0, 0}, n, beta, p, s, g));
      // Round-off of the shift's normalisation.
      EXPECT_NEAR(g[0], s.f0[0], 1e-12 * s.force0);
      EXPECT_NEAR(g[1], s.f0[1], 1e-12 * s.force0);
      EXPECT_EQ(s.dissipated, 0.0);
      // Open along e, 60 degrees from the direction f_c0 resists.
      const V2 base = shear ? t : n;
      const V2 other = shear ? V2{-n[0], -n[1]} : t;
      const V2 e = {0.5 * base[0] + std::sqrt(0.75) * other[0],
                    0.5 * base[1] + std::sqrt(0.75) * other[1]};
      const double h = s.delta_0 / 100;
      V2 prev = g;
      double max_jump = 0;
      for (int k = 1; k <= 20000; ++k) { // to 200 delta_0
        ASSERT_TRUE(cohesive_force<2>({k * h * e[0], k * h * e[1]}, n, beta, p, s, g));
        max_jump = std::max(max_jump, norm({g[0] - prev[0], g[1] - prev[1]}));
        prev = g;
      }
      // Lipschitz: the secant stiffness is at most F0 / delta_0 and the
      // direction turns at most at that rate; 4 F0 / delta_0 per unit
      // opening bounds both with a margin (a switch would jump by ~F0).
      EXPECT_LT(max_jump, 4.0 * s.force0 / s.delta_0 * h);
      // Far out, the direction of the unshifted law: the shift is 1/200 of
      // the opening, so the angle is below ~1/200 rad.
      const V2 d = {20000 * h * e[0], 20000 * h * e[1]};
      const double bt = form == CohesiveLaw::as_printed ? beta : beta * beta;
      const double dn = std::max(dot(d, n), 0.0), dt_ = dot(d, t);
      const V2 law_dir = {-(bt * dt_ * t[0] + dn * n[0]), -(bt * dt_ * t[1] + dn * n[1])};
      const double cosang = dot(g, law_dir) / (norm(g) * norm(law_dir));
      EXPECT_GT(cosang, std::cos(0.02)) << "form " << int(form) << " shear " << shear;
    }
}

/// A smooth path of the opening that loads, unloads and reloads while the
/// mode mix turns from opening towards sliding: delta(tau), tau in [0, 1].
V2 smooth_path(double tau, double df, const V2& n) {
  const V2 t = tangent(n);
  const double r = 1.5 * df * tau * (1.0 - 0.7 * std::pow(std::sin(2 * pi * tau), 2));
  const double phi = 0.1 + 1.3 * tau;
  return {r * (std::cos(phi) * n[0] + std::sin(phi) * t[0]),
          r * (std::cos(phi) * n[1] + std::sin(phi) * t[1])};
}

/// |work - (stored + dissipated - psi_0)| along smooth_path in N steps, the
/// work by the trapezoidal rule; also the number of un-/reloading steps.
std::pair<double, int> path_energy_error(CohesiveLaw form, int N) {
  const double beta = tau_cr / sigma_cr;
  const V2 n = n30;
  LawParameters p;
  p.law = form;
  p.shift_fraction = 1e-3;
  CohesiveState<2> s = released(n, false, p);
  const double psi0 = release_energy<2>(n, beta, form, s);
  double work = 0, err = 0;
  int unloading = 0;
  V2 g, d_prev = {0, 0};
  cohesive_force<2>(d_prev, n, beta, p, s, g);
  V2 g_prev = g;
  for (int k = 1; k <= N; ++k) {
    const V2 d = smooth_path(double(k) / N, s.delta_f, n);
    const double dm = s.delta_m;
    if (!cohesive_force<2>(d, n, beta, p, s, g)) break;
    unloading += s.delta_m == dm;
    work -= 0.5 * dot({g[0] + g_prev[0], g[1] + g_prev[1]}, {d[0] - d_prev[0], d[1] - d_prev[1]});
    const double held = cohesive_stored_energy<2>(d, n, beta, form, s) + s.dissipated - psi0;
    err = std::max(err, std::abs(work - held));
    g_prev = g;
    d_prev = d;
  }
  return {err, unloading};
}

TEST(BondCohesive, WorkEqualsStoredPlusDissipatedOnAMixedPath) {
  // Along a smooth mixed-mode path with unloading and reloading, the work
  // done on the point equals stored + dissipated - psi_0 (the closed-form
  // dissipation is exact for the work-conjugate law; for the printed law
  // the mode mix changes along the path and is taken at each step's
  // midpoint). The remaining error is the trapezoidal rule's: second order,
  // so doubling the steps divides it by about 4.
  for (const CohesiveLaw form : {CohesiveLaw::as_printed, CohesiveLaw::work_conjugate}) {
    const auto [e1, unloading] = path_energy_error(form, 4000);
    const double e2 = path_energy_error(form, 8000).first;
    EXPECT_GT(unloading, 400) << "the path unloads";
    const double Gl = G * l_point;
    EXPECT_LT(e1, 1e-4 * Gl) << "form " << int(form);
    // Order 2 gives a ratio of 4; 3 leaves room for the kinks where
    // loading turns into unloading.
    EXPECT_GT(e1 / e2, 3.0) << "form " << int(form) << ": " << e1 << " " << e2;
  }
}

TEST(BondCohesive, ThreeDimensionalKernelMatchesTwoDimensional) {
  // The same release and path in 3D (the 2D plane z = 0 embedded, and the
  // plane rotated out of z = 0) gives the same forces and energies: the
  // kernels are written for a tangential vector, as 3D faces need.
  const double beta = tau_cr / sigma_cr;
  LawParameters p;
  p.law = CohesiveLaw::as_printed;
  const V2 n2 = n30, t2 = tangent(n30);
  const Strength st{sigma_cr, tau_cr, G};
  // An orthonormal frame (a, b) of a tilted plane in 3D for (x, y).
  const Vec<3> ax = {std::cos(0.4), 0, std::sin(0.4)}, ay = {0, 1, 0};
  auto lift = [&](const V2& v) {
    return Vec<3>{v[0] * ax[0] + v[1] * ay[0], v[0] * ax[1] + v[1] * ay[1],
                  v[0] * ax[2] + v[1] * ay[2]};
  };
  const double F = 0.8 * sigma_cr * l_point;
  const V2 g2 = {-F * n2[0] - 0.3 * F * t2[0], -F * n2[1] - 0.3 * F * t2[1]};
  const double te2 = hold_effective_traction<2>(g2, n2, l_point, beta, 0.0);
  const double te3 = hold_effective_traction<3>(lift(g2), lift(n2), l_point, beta, 0.0);
  EXPECT_NEAR(te3, te2, 1e-12 * te2);
  CohesiveState<2> s2 = release<2>(g2, n2, l_point, te2, st, p, 1e12);
  CohesiveState<3> s3 = release<3>(lift(g2), lift(n2), l_point, te3, st, p, 1e12);
  EXPECT_NEAR(s3.force0, s2.force0, 1e-12 * s2.force0);
  EXPECT_NEAR(s3.delta_0, s2.delta_0, 1e-12 * s2.delta_0);
  for (int k = 0; k <= 2000; ++k) {
    const V2 d = smooth_path(k / 2000.0, s2.delta_f, n2);
    V2 f2;
    Vec<3> f3;
    const bool a2 = cohesive_force<2>(d, n2, beta, p, s2, f2);
    const bool a3 = cohesive_force<3>(lift(d), lift(n2), beta, p, s3, f3);
    ASSERT_EQ(a2, a3);
    const Vec<3> f2l = lift(f2);
    // Round-off of the rotation (forces of size 1e3).
    for (int i = 0; i < 3; ++i) EXPECT_NEAR(f3[i], f2l[i], 1e-9 * s2.force0);
  }
  EXPECT_NEAR(s3.dissipated, s2.dissipated, 1e-10 * G * l_point);
  EXPECT_GT(s2.dissipated, 0.0);
}

// ---------------------------------------------------------------------------
// Properties and output

BondPoints many_points(std::int32_t n) {
  std::vector<std::int32_t> na(n), nb(n);
  std::vector<double> len(n, 0.5), nrm(2 * n, 0.0);
  for (std::int32_t i = 0; i < n; ++i) {
    na[i] = 2 * i;
    nb[i] = 2 * i + 1;
    nrm[2 * i] = 1.0;
  }
  return make_bond_points(2, 2 * n, na, nb, len, nrm, std::vector<std::int32_t>(n, 0));
}

TEST(BondProperties, SpreadIsSeededAndHasTheStatedDistribution) {
  const std::int32_t N = 20000;
  const BondPoints p = many_points(N);
  const std::vector<std::string> names = {"default"};
  auto props = properties();
  props["default"].spread = Spread::lognormal;
  props["default"].spread_width = 0.3;
  const PointStrengths a = assign_strengths(p, names, props, 42);
  const PointStrengths b = assign_strengths(p, names, props, 42);
  const PointStrengths c = assign_strengths(p, names, props, 43);
  EXPECT_EQ(a.sigma_cr, b.sigma_cr) << "same seed, same draws";
  EXPECT_NE(a.sigma_cr, c.sigma_cr);
  double mean = 0, mlog = 0, vlog = 0;
  for (std::int32_t i = 0; i < N; ++i) {
    const double f = a.sigma_cr[i] / sigma_cr;
    // One factor for all three properties (beta kept).
    EXPECT_NEAR(a.tau_cr[i] / tau_cr, f, 1e-15 * f);
    EXPECT_NEAR(a.fracture_energy[i] / G, f, 1e-15 * f);
    mean += f / N;
    mlog += std::log(f) / N;
  }
  for (std::int32_t i = 0; i < N; ++i)
    vlog += std::pow(std::log(a.sigma_cr[i] / sigma_cr) - mlog, 2) / N;
  // Lognormal with mean 1 and sd of ln 0.3: the factor's sd is
  // sqrt(exp(0.09) - 1) = 0.307, so the mean of 20000 has a standard error
  // of 0.0022; 5 standard errors. ln f has mean -0.045 (se 0.0021) and sd
  // 0.3 (se 0.0015).
  EXPECT_NEAR(mean, 1.0, 0.011);
  EXPECT_NEAR(mlog, -0.045, 0.011);
  EXPECT_NEAR(std::sqrt(vlog), 0.3, 0.0075);

  props["default"].spread = Spread::uniform;
  props["default"].spread_width = 0.4;
  const PointStrengths u = assign_strengths(p, names, props, 42);
  double umean = 0, lo = 2, hi = 0;
  for (std::int32_t i = 0; i < N; ++i) {
    const double f = u.sigma_cr[i] / sigma_cr;
    umean += f / N;
    lo = std::min(lo, f);
    hi = std::max(hi, f);
  }
  // Uniform in [0.6, 1.4]: sd 0.4 / sqrt(3), standard error 0.0016; 5 se.
  EXPECT_NEAR(umean, 1.0, 0.008);
  EXPECT_GE(lo, 0.6);
  EXPECT_LT(hi, 1.4);
  EXPECT_LT(lo, 0.61);
  EXPECT_GT(hi, 1.39);
}

TEST(BondProperties, PerInterfaceAndErrors) {
  // Two interfaces: "default" bonded, "loose" not bonded (starts broken).
  const std::int32_t na[] = {0, 2}, nb[] = {1, 3};
  const BondPoints p = make_bond_points(2, 4, na, nb, {1, 1}, {1, 0, 1, 0}, {0, 1});
  const std::vector<std::string> names = {"default", "loose"};
  auto props = properties();
  props["loose"].bonded = false;
  const PointStrengths s = assign_strengths(p, names, props, 1);
  EXPECT_EQ(s.sigma_cr[0], sigma_cr);
  EXPECT_EQ(s.bonded[1], 0);
  const BondHistory h(p, s);
  EXPECT_EQ(h.state[0], BondState::intact);
  EXPECT_EQ(h.state[1], BondState::broken);
  const BondCounts c = count_states(h);
  EXPECT_EQ(c.intact, 1);
  EXPECT_EQ(c.broken, 1);
  // A property for an interface the mesh lacks, a used interface without
  // properties, and out-of-range values are refused.
  auto typo = props;
  typo["lose"] = props["loose"];
  EXPECT_THROW(assign_strengths(p, names, typo, 1), rubble::InputError);
  auto missing = props;
  missing.erase("loose");
  EXPECT_THROW(assign_strengths(p, names, missing, 1), rubble::InputError);
  auto bad = props;
  bad["default"].sigma_cr = -1;
  EXPECT_THROW(assign_strengths(p, names, bad, 1), rubble::InputError);
  bad = props;
  bad["default"].spread = Spread::uniform;
  bad["default"].spread_width = 1.0;
  EXPECT_THROW(assign_strengths(p, names, bad, 1), rubble::InputError);
  // Law parameters.
  EXPECT_NO_THROW(validate(LawParameters{}));
  EXPECT_THROW(validate(LawParameters{-0.1, CohesiveLaw::as_printed, 1e-3}), rubble::InputError);
  EXPECT_THROW(validate(LawParameters{0.3, CohesiveLaw::as_printed, 0.0}), rubble::InputError);
}

TEST(BondOutput, FacetStates) {
  // The two-block interface: facets (y in [0, 0.5]) and ([0.5, 1]).
  const auto mesh =
      grid_mesh({0, 0.5, 1, 1.5, 2}, {0, 0.5, 1}, [](int i, int) { return i < 2 ? 0 : 1; });
  const BondPoints p = bond_points(mesh);
  const std::vector<std::string> names = {"default"};
  BondHistory h(p, assign_strengths(p, names, properties(), 1));
  const std::int32_t bottom = point_at(mesh, p, 1, 0), mid = point_at(mesh, p, 1, 0.5),
                     top = point_at(mesh, p, 1, 1);
  h.state[bottom] = BondState::broken;
  h.state[mid] = BondState::softening;
  h.force0[mid] = 1;
  h.delta_0[mid] = 0.1;
  h.delta_f[mid] = 1.1;
  h.delta_m[mid] = 0.6; // damage (0.6 - 0.1) / (1.1 - 0.1) = 0.5
  std::vector<std::int32_t> state(2);
  std::vector<double> damage(2);
  facet_states(p, h, state, damage);
  for (int k = 0; k < 2; ++k) {
    const bool lower = p.facet_points[2 * k] == bottom || p.facet_points[2 * k + 1] == bottom;
    EXPECT_EQ(state[k], 1);
    // Means of {1, 0.5} and {0.5, 0}.
    EXPECT_DOUBLE_EQ(damage[k], lower ? 0.75 : 0.25);
  }
  h.state[mid] = BondState::broken;
  h.state[top] = BondState::broken;
  facet_states(p, h, state, damage);
  EXPECT_EQ(state[0], 2);
  EXPECT_EQ(state[1], 2);
}

} // namespace

TEST(BondTies, MergedVelocitiesKeepMomentumAndLeaveEqualOnesAlone) {
  // A three-node junction (points 0-1, 1-2, 0-2) and a separate pair 3-4.
  // The tie pass gives a component one acceleration, so its nodes must
  // start with one velocity: the merge gives unequal ones the
  // mass-weighted mean (momentum kept, kinetic energy lost as in a
  // perfectly inelastic collision) and leaves equal ones bit for bit.
  const std::int32_t na[] = {0, 1, 0, 3}, nb[] = {1, 2, 2, 4};
  const BondPoints p =
      make_bond_points(2, 5, na, nb, {0.5, 0.5, 0.5, 0.5}, {1, 0, 0, 1, 0, 1, 1, 0}, {0, 0, 0, 0});
  ASSERT_EQ(p.num_groups(), 2);
  TieWorkspace ws(p);
  const std::vector<double> m = {1.0, 2.0, 3.0, 0.7, 0.7};
  const double third = 1.0 / 3.0;
  const std::vector<double> v0 = {1.0, -2.0, 0.5, 0.25, third, 4.0, 0.1, third, 0.1, third};
  const auto ke = [&](const std::vector<double>& v) {
    double e = 0;
    for (std::size_t n = 0; n < m.size(); ++n)
      e += 0.5 * m[n] * (v[2 * n] * v[2 * n] + v[2 * n + 1] * v[2 * n + 1]);
    return e;
  };
  // All intact: the junction merges, the pair (equal velocities) does not.
  std::vector<BondState> state(4, BondState::intact);
  std::vector<double> v = v0;
  const TieMerge all = merge_tied_velocities(p, state, m, v, ws);
  EXPECT_EQ(all.components, 1);
  for (int d = 0; d < 2; ++d) {
    const double mean = (m[0] * v0[d] + m[1] * v0[2 + d] + m[2] * v0[4 + d]) / 6.0;
    for (int n = 0; n < 3; ++n) EXPECT_NEAR(v[2 * n + d], mean, 1e-15) << n;
    EXPECT_EQ(v[d], v[2 + d]); // one division: the same bits
    EXPECT_EQ(v[d], v[4 + d]);
    EXPECT_EQ(v[6 + d], v0[6 + d]);
    EXPECT_EQ(v[8 + d], v0[8 + d]);
  }
  // The energy lost is the relative motion's: sum m |v - mean|^2 / 2.
  EXPECT_NEAR(all.kinetic_energy, ke(v0) - ke(v), 1e-14);
  EXPECT_GT(all.kinetic_energy, 0.1);
  // Points 1-2 and 0-2 released: node 2 is free and keeps its velocity,
  // nodes 0-1 merge.
  state[1] = BondState::softening;
  state[2] = BondState::broken;
  v = v0;
  const TieMerge part = merge_tied_velocities(p, state, m, v, ws);
  EXPECT_EQ(part.components, 1);
  for (int d = 0; d < 2; ++d) {
    EXPECT_NEAR(v[d], (m[0] * v0[d] + m[1] * v0[2 + d]) / 3.0, 1e-15);
    EXPECT_EQ(v[d], v[2 + d]);
    EXPECT_EQ(v[4 + d], v0[4 + d]);
  }
  // A second merge finds nothing to do.
  const auto once = v;
  EXPECT_EQ(merge_tied_velocities(p, state, m, v, ws).components, 0);
  EXPECT_EQ(v, once);
  // Sizes that do not match the points are refused.
  std::vector<double> short_v(6);
  EXPECT_THROW(merge_tied_velocities(p, state, m, short_v, ws), rubble::InputError);
}

TEST(BondTies, PrecomputedMapsMatchTheGeneralPath) {
  // Groups of more than one point take a precomputed map while all their
  // points are intact (TieMaps): the accelerations must be the general
  // path's bit for bit, the holding forces equal to round-off; a group
  // with a released point falls back to the general path (bit for bit).
  // Groups: a three-node junction, a four-cycle, a six-node ring with one
  // chord (the ring around a vertex of a fully jointed mesh, plus a cycle
  // of its own), a three-node chain, and a plain pair.
  const std::vector<std::int32_t> na = {0, 1, 0, 3, 4, 5, 3, 7, 8, 9, 10, 11, 12, 7, 13, 14, 16},
                                  nb = {1, 2, 2, 4, 5, 6, 6, 8, 9, 10, 11, 12, 7, 10, 14, 15, 17};
  const auto np = na.size();
  std::vector<double> nrm;
  for (std::size_t i = 0; i < np; ++i) nrm.insert(nrm.end(), {1.0, 0.0});
  const BondPoints p = make_bond_points(2, 18, na, nb, std::vector<double>(np, 0.5), nrm,
                                        std::vector<std::int32_t>(np, 0));
  ASSERT_EQ(p.num_groups(), 5);
  rubble::Random rng(5);
  std::vector<double> m(18), f(36);
  for (double& v : m) v = rng.uniform(0.1, 10);
  TieWorkspace plain(p), mapped(p);
  mapped.maps = std::make_shared<const TieMaps>(tie_maps(p, m));
  for (int trial = 0; trial < 20; ++trial) {
    for (double& v : f) v = rng.uniform(-1e4, 1e4);
    std::vector<BondState> state(np, BondState::intact);
    if (trial % 2) state[static_cast<std::size_t>(rng.uniform() * np)] = BondState::softening;
    std::vector<double> a0(36), h0(2 * np), a1(36), h1(2 * np);
    tie_pass(p, state, m, f, a0, h0, plain);
    tie_pass(p, state, m, f, a1, h1, mapped);
    EXPECT_EQ(a0, a1) << trial;
    // Pair forces of size |f| = 1e4 through a few divisions: 1e-11 of it.
    for (std::size_t k = 0; k < h0.size(); ++k) EXPECT_NEAR(h0[k], h1[k], 1e-11 * 1e4) << k;
    EXPECT_LT(equilibrium_error(p, state, m, f, a1, h1), 1e-11 * 1e4);
    // A group with a released point: the general path's bits.
    for (std::int32_t g = 0; g < p.num_groups(); ++g) {
      bool whole = true;
      for (const std::int32_t q : p.group_points.links(g)) whole &= state[q] == BondState::intact;
      if (whole) continue;
      for (const std::int32_t q : p.group_points.links(g))
        for (int d = 0; d < 2; ++d) EXPECT_EQ(h0[2 * q + d], h1[2 * q + d]) << g;
    }
  }
  // The threads' copies share the maps: the same bits on 2 threads.
  std::vector<BondState> all(np, BondState::intact);
  std::vector<double> a1(36), h1(2 * np), a2(36), h2(2 * np);
  tie_pass(p, all, m, f, a1, h1, mapped, 1);
  tie_pass(p, all, m, f, a2, h2, mapped, 2);
  EXPECT_EQ(a1, a2);
  EXPECT_EQ(h1, h2);
  ASSERT_GE(mapped.extra.size(), 1u);
  EXPECT_EQ(mapped.extra[0].maps, mapped.maps);
}

TEST(BondFailure, TheQuietBoundNeverSkipsAFailure) {
  // The failure check is skipped below quiet_hold2 (t_e <= |t| / min(1,
  // beta)); the bound must hold in both branches of Eq. 3.7 and at every
  // beta, and be tight: a pure tension (beta >= 1) or a pure shear
  // (beta < 1) holding force just above it fails.
  rubble::Random rng(17);
  const std::int32_t na[] = {0}, nb[] = {1};
  for (const double beta : {0.25, 0.5, 1.0, 2.0}) {
    const BondPoints p = make_bond_points(2, 2, na, nb, {0.3}, {1, 0}, {0});
    auto props = properties();
    props["default"].tau_cr = beta * props["default"].sigma_cr;
    const std::vector<std::string> names = {"default"};
    const PointStrengths s = assign_strengths(p, names, props, 1);
    ASSERT_EQ(s.quiet_hold2.size(), 1u);
    const double g_quiet = std::sqrt(s.quiet_hold2[0]);
    for (const double mu : {0.0, 0.3, 1.0})
      for (int k = 0; k < 2000; ++k) {
        const double angle = rng.uniform(0, 2 * pi), r = rng.uniform(0, 1) * g_quiet;
        const V2 g = {r * std::cos(angle), r * std::sin(angle)};
        EXPECT_LT(hold_effective_traction<2>(g, {1, 0}, 0.3, beta, mu), s.sigma_cr[0])
            << "beta " << beta << " mu " << mu;
      }
    // Tight: the worst direction at 1 + 1e-6 of the bound fails. Tension
    // pulls node b away (g along -n); shear is tangential.
    const double over = (1 + 1e-6) * g_quiet;
    const V2 worst = beta >= 1 ? V2{-over, 0} : V2{0, over};
    EXPECT_GE(hold_effective_traction<2>(worst, {1, 0}, 0.3, beta, 0.3), s.sigma_cr[0]);
  }
}
