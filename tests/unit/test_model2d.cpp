// The 2D model on small scenes with analytical answers: conservation in a
// collision, free fall, rigid blocks, prescribed bodies.
#include "rubble/mesh/gmsh_io.h"
#include "rubble/mesh/split.h"
#include "rubble/mesh/structured.h"
#include "rubble/solve/model2d.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>

using namespace rubble;
using namespace rubble::solve;

namespace {

ModelSetup setup_for(std::size_t nmat, double E = 1e8, double rho = 900,
                     BodyKind kind = BodyKind::deformable) {
  ModelSetup s;
  for (std::size_t i = 0; i < nmat; ++i) {
    s.materials.push_back(fem::plane_strain(E, 0.3, 0.0, rho));
    s.kind.push_back(kind);
    s.velocity.push_back({0, 0});
  }
  s.penalty = 10 * E;
  return s;
}

struct Momentum {
  double px = 0, py = 0, l = 0;
};
Momentum momentum(const Model2D& m) {
  Momentum p;
  for (std::int32_t n = 0; n < m.num_nodes(); ++n) {
    p.px += m.mass()[n] * m.v()[2 * n];
    p.py += m.mass()[n] * m.v()[2 * n + 1];
    p.l += m.mass()[n] * (m.x()[2 * n] * m.v()[2 * n + 1] - m.x()[2 * n + 1] * m.v()[2 * n]);
  }
  return p;
}

/// The two blocks of meshing/bond_pair.geo, bonded along their face with
/// strength `strength` [Pa] (sigma_cr = tau_cr, G = 1 J/m^2).
struct BondPair {
  mesh::Mesh mesh;
  ModelSetup setup;
};
BondPair bond_pair(double strength) {
  BondPair b{
      mesh::mesh_geo(std::filesystem::path(RUBBLE_SOURCE_DIR) / "meshing/bond_pair.geo", {0.1, 1}),
      {}};
  b.setup = setup_for(b.mesh.material_names().size(), 1e8, 900);
  bonds::InterfaceProperties strong;
  strong.sigma_cr = strong.tau_cr = strength;
  strong.fracture_energy = 1.0;
  for (const auto& name : b.mesh.interface_names()) b.setup.interfaces[name] = strong;
  return b;
}

} // namespace

TEST(Model2D, CollisionConservesMomentumAndEnergyConverges) {
  // Two 1 m x 0.5 m deformable blocks 1 cm apart, approaching at 1 m/s each,
  // offset vertically so that they also spin: no friction, no damping.
  const mesh::RectBlock blocks[] = {{0, 0, 1, 0.5, 8, 4, 0}, {1.01, 0.2, 1, 0.5, 8, 4, 0}};
  const auto mesh = mesh::rectangles(blocks, {"ice"});
  std::vector<double> errors, dts;
  for (double factor : {0.4, 0.2, 0.1}) {
    Model2D m(mesh, setup_for(1));
    m.set_body_velocity(0, 1.0, 0.0);
    m.set_body_velocity(1, -1.0, 0.0);
    const double dt = factor * m.step_limits().limit();
    const Momentum p0 = momentum(m);
    double max_err = 0, e0 = -1, max_contact = 0;
    const int steps = static_cast<int>(0.03 / dt);
    for (int i = 0; i < steps; ++i) {
      m.request_energy();
      m.step(dt);
      const auto& e = m.energies();
      if (e0 < 0) e0 = e.total();
      max_err = std::max(max_err, std::abs(e.residual));
      max_contact = std::max(max_contact, e.contact);
    }
    const Momentum p1 = momentum(m);
    // Momentum: every force comes in action-reaction pairs, so it is
    // conserved to round-off (relative to the initial |p| = 450 kg m/s / m).
    EXPECT_NEAR(p1.px, p0.px, 1e-9 * 450) << factor;
    EXPECT_NEAR(p1.py, p0.py, 1e-9 * 450) << factor;
    EXPECT_NEAR(p1.l, p0.l, 1e-9 * 450) << factor;
    EXPECT_GT(max_contact, 1e-3 * e0) << "the blocks must actually collide";
    errors.push_back(max_err / e0);
    dts.push_back(dt);
  }
  // The energy error falls at least linearly with the time step (leapfrog is
  // second order for smooth forces; contact onset makes it first order).
  for (std::size_t i = 1; i < errors.size(); ++i) EXPECT_LT(errors[i], 0.6 * errors[i - 1]) << i;
  EXPECT_LT(errors.back(), 1e-2);
}

TEST(Model2D, FreeFallOfDeformableAndRigidBlocks) {
  // No contact: x(t) = x0 - g t^2 / 2 exactly for leapfrog with constant
  // acceleration (up to the half-step start, v(-dt/2) = 0: x_n = -g dt^2 n^2/2 + O(dt)).
  const mesh::RectBlock blocks[] = {{0, 0, 1, 0.5, 4, 2, 0}, {3, 0, 1, 0.5, 4, 2, 1}};
  const auto mesh = mesh::rectangles(blocks, {"ice", "rigid"});
  auto s = setup_for(2);
  s.kind[1] = BodyKind::rigid;
  s.gravity = 9.81;
  Model2D m(mesh, s);
  const double dt = 1e-4;
  const int n = 1000;
  for (int i = 0; i < n; ++i) m.step(dt);
  // Leapfrog from v(-1/2) = 0: y_n = -g dt^2 n (n + 1) / 2 exactly.
  const double expected = -9.81 * dt * dt * n * (n + 1) / 2;
  for (std::int32_t k = 0; k < m.num_nodes(); ++k)
    EXPECT_NEAR(m.x()[2 * k + 1] - m.reference()[2 * k + 1], expected, 1e-9) << k;
}

// set_body_velocity gives exactly the named body's nodes (deformable) or
// block (rigid: its centre moves, no spin) the velocity, and no other body
// any; a prescribed body is refused.
TEST(Model2D, BodyVelocityReachesThatBodyOnly) {
  const mesh::RectBlock blocks[] = {
      {0, 0, 1, 0.5, 4, 2, 0}, {3, 0, 1, 0.5, 4, 2, 1}, {6, 0, 1, 0.5, 4, 2, 0}};
  const auto mesh = mesh::rectangles(blocks, {"ice", "rigid"});
  auto s = setup_for(2);
  s.kind[1] = BodyKind::rigid;
  Model2D m(mesh, s);
  m.set_body_velocity(2, 0.5, -0.25);
  m.set_body_velocity(1, -1.0, 2.0);
  const auto body = mesh.node_body();
  auto expected = [&](std::int32_t n, int d) {
    const double v[3][2] = {{0, 0}, {-1.0, 2.0}, {0.5, -0.25}};
    return v[body[n]][d];
  };
  for (std::int32_t n = 0; n < m.num_nodes(); ++n) {
    if (body[n] == 1) continue; // deformable nodes at once, exactly
    for (int d = 0; d < 2; ++d) {
      EXPECT_EQ(m.v()[2 * n + d], expected(n, d)) << n;
    }
  }
  // A rigid block's nodes take its velocity at the step; no forces act (no
  // gravity, the blocks apart), so every velocity stays: to round-off in
  // the internal forces of a translated cell (~1e-12 m/s here).
  m.step(1e-5);
  for (std::int32_t n = 0; n < m.num_nodes(); ++n) {
    for (int d = 0; d < 2; ++d) {
      EXPECT_NEAR(m.v()[2 * n + d], expected(n, d), 1e-9) << n;
    }
  }
  EXPECT_THROW(m.set_body_velocity(3, 1, 0), std::invalid_argument);
}

TEST(Model2D, TimeStepLimits) {
  const mesh::RectBlock blocks[] = {{0, 0, 1, 0.5, 8, 4, 0}, {1.01, 0, 1, 0.5, 8, 4, 0}};
  const auto mesh = mesh::rectangles(blocks, {"ice"});
  Model2D m(mesh, setup_for(1));
  const auto lim = m.step_limits();
  // Element limit: (h_min / c_p)(2/3) sqrt((lambda+2mu)/(lambda+mu)); h_min of
  // a right triangle with legs 0.125 is 0.125/sqrt(2).
  const auto mat = fem::plane_strain(1e8, 0.3, 0, 900);
  const double cp = std::sqrt((mat.lambda + 2 * mat.mu) / 900);
  const double expected = 0.125 / std::sqrt(2.0) / cp * 2.0 / 3.0 *
                          std::sqrt((mat.lambda + 2 * mat.mu) / (mat.lambda + mat.mu));
  EXPECT_NEAR(lim.element, expected, 1e-12 * expected);
  EXPECT_GT(lim.contact, 0);
  EXPECT_LE(lim.limit(), lim.element);
}

TEST(Model2D, FixedBoundaryCarriesTheWeight) {
  // A 1 m x 1 m elastic block whose bottom nodes are held fixed settles under
  // gravity with mass damping; the force on the boundary then equals the
  // weight (static equilibrium; the residual dynamic part decays as
  // exp(-alpha t / 2), far below the 1e-6 tolerance after 0.5 s).
  const mesh::RectBlock blocks[] = {{0, 0, 1, 1, 4, 4, 0}};
  const auto mesh = mesh::rectangles(blocks, {"ice"});
  auto s = setup_for(1, 1e7, 900);
  s.gravity = 9.81;
  BoundaryMotion bottom{"bottom", {}, {0.0, 0.0}};
  for (std::int32_t n = 0; n < mesh.num_nodes(); ++n)
    if (mesh.x()[3 * n + 1] == 0.0) bottom.nodes.push_back(n);
  s.boundaries.push_back(bottom);
  Model2D m(mesh, s);
  m.set_mass_damping(200.0);
  const double dt = 0.5 * m.step_limits().limit();
  while (m.time() < 0.5) m.step(dt);
  ASSERT_EQ(m.boundary_force().size(), 1u);
  const double weight = 900 * 1.0 * 9.81;
  EXPECT_NEAR(m.boundary_force()[0][1], -weight, 1e-6 * weight);
  EXPECT_NEAR(m.boundary_force()[0][0], 0.0, 1e-6 * weight);
  // The fixed nodes did not move.
  for (auto n : bottom.nodes) EXPECT_EQ(m.x()[2 * n + 1], 0.0);
}

TEST(Model2D, ContactActsAcrossAPartlyFailedBond) {
  // Two blocks bonded along a face (builtin bond_pair.geo). One bond point
  // in the middle of the face fails and its node b is pushed 2 mm into the
  // other block, as a point released under compression would be: contact
  // must resist it at once, although the neighbouring points still hold
  // (regression: the pair stayed excluded from contact while any point
  // joining it was intact, the node sank unresisted, and the whole overlap's
  // contact force appeared at once when the last point failed).
  const auto pair = bond_pair(1e9);
  Model2D model(pair.mesh, pair.setup);
  ASSERT_TRUE(model.has_bonds());
  const auto& pts = model.bond_points();
  // The point nearest the middle of the face.
  std::int32_t k = 0;
  double best = 1e9;
  for (std::int32_t p = 0; p < pts.size(); ++p) {
    const double xm = std::abs(model.x()[2 * pts.node_a[p]] - 0.5);
    if (xm < best) {
      best = xm;
      k = p;
    }
  }
  auto snap = model.snapshot();
  snap.bonds.state[k] = bonds::BondState::broken;
  const std::int32_t nb = pts.node_b[k];
  for (int d = 0; d < 2; ++d) snap.x[2 * nb + d] -= 0.002 * pts.normal[2 * k + d];
  model.restore(snap);
  model.step(1e-7);
  const auto fc = model.contact_force_field();
  const double push = fc[2 * nb] * pts.normal[2 * k] + fc[2 * nb + 1] * pts.normal[2 * k + 1];
  // Penalty 1e9 Pa against a 2 mm overlap: of the order of s x overlap x
  // element size = 1e9 x 2e-3 x 0.1 = 2e5 N/m; anything clearly above zero
  // shows the contact acts (the neighbours' ties would give exactly 0).
  EXPECT_GT(push, 1e3) << "no contact force pushes the released node out";
}

namespace {

/// 2 x 2 unit squares, each its own body (two triangles), every shared edge
/// a bond facet of the interface "default": at the centre one tie group of
/// four nodes whose diagonal blocks no point joins.
mesh::Mesh cross_mesh() {
  mesh::ConformingMesh c;
  c.gdim = 2;
  c.type = mesh::CellType::tri3;
  for (int j = 0; j <= 2; ++j)
    for (int i = 0; i <= 2; ++i) c.x.insert(c.x.end(), {1.0 * i, 1.0 * j, 0.0});
  for (int j = 0; j < 2; ++j)
    for (int i = 0; i < 2; ++i) {
      const std::int32_t n00 = 3 * j + i, n10 = n00 + 1, n01 = n00 + 3, n11 = n01 + 1;
      c.cells.insert(c.cells.end(), {n00, n10, n11, n00, n11, n01});
      c.cell_body.insert(c.cell_body.end(), 2, 2 * j + i);
    }
  c.body_material.assign(4, 0);
  c.material_names = {"ice"};
  return mesh::split_by_body(c);
}

ModelSetup cross_setup(double strength) {
  auto s = setup_for(1);
  bonds::InterfaceProperties props;
  props.sigma_cr = props.tau_cr = strength;
  props.fracture_energy = 1.0;
  props.spread = bonds::Spread::lognormal; // unequal points fail one by one
  props.spread_width = 0.5;
  s.interfaces["default"] = props;
  return s;
}

bool has_pair_of_bodies(const Model2D& m, const std::vector<contact::IndexPair>& pairs,
                        std::int32_t a, std::int32_t b) {
  const auto body = m.surface_body();
  for (const auto& [i, j] : pairs)
    if ((body[i] == a && body[j] == b) || (body[i] == b && body[j] == a)) return true;
  return false;
}

} // namespace

TEST(Model2D, BondedBlocksGivenUnequalVelocitiesMoveAsOne) {
  // The tie pass gives tied nodes one acceleration; given unequal
  // velocities they would drift apart with their bonds holding nothing.
  // Before the first step the model merges them (momentum kept, the
  // inelastic loss reported), and from then on every tied pair stays
  // together to the last bit.
  const auto pair = bond_pair(1e12);
  Model2D model(pair.mesh, pair.setup);
  ASSERT_TRUE(model.has_bonds());
  model.set_body_velocity(0, 0.5, 0.0);
  model.set_body_velocity(1, -0.5, 0.2);
  const Momentum p0 = momentum(model);
  const double dt = 0.5 * model.step_limits().limit();
  model.step(dt);
  const auto& pts = model.bond_points();
  EXPECT_EQ(model.tie_merge().components, pts.num_groups());
  EXPECT_GT(model.tie_merge().kinetic_energy, 0.0);
  for (int k = 1; k < 400; ++k) {
    if (k == 399) model.request_energy();
    model.step(dt);
  }
  for (std::int32_t p = 0; p < pts.size(); ++p)
    for (int d = 0; d < 2; ++d) {
      ASSERT_EQ(model.x()[2 * pts.node_a[p] + d], model.x()[2 * pts.node_b[p] + d]) << p;
      ASSERT_EQ(model.v()[2 * pts.node_a[p] + d], model.v()[2 * pts.node_b[p] + d]) << p;
    }
  // No external force: the merge and the steps keep the momentum (to the
  // round-off of sums of about 1e3 nodal terms of size 1e1 kg m/s).
  const Momentum p1 = momentum(model);
  EXPECT_NEAR(p1.px, p0.px, 1e-10);
  EXPECT_NEAR(p1.py, p0.py, 1e-10);
  // The balance starts after the merge: the residual is the leapfrog's,
  // small against the kinetic energy left (undamped elastic blocks, 400
  // steps at half the element limit: below 1e-3 of it).
  const auto& e = model.energies();
  EXPECT_LT(std::abs(e.residual), 1e-3 * e.kinetic);
}

TEST(Model2D, CornerPairsOfAnIntactTieGroupDoNotContact) {
  // The diagonal blocks of a 2 x 2 cross meet only at the centre's tie
  // group: excluded from contact while the group is intact, released at
  // its first failure; the exclusions the steps release are those a model
  // rebuilt from the same bond states excludes.
  const auto mesh = cross_mesh();
  Model2D model(mesh, cross_setup(1e12));
  ASSERT_TRUE(model.has_bonds());
  const auto ex = model.contact_exclusions();
  EXPECT_TRUE(has_pair_of_bodies(model, ex, 0, 3));
  EXPECT_TRUE(has_pair_of_bodies(model, ex, 1, 2));
  EXPECT_TRUE(has_pair_of_bodies(model, ex, 0, 1));
  // One centre point broken: the group's corner pairs are released, the
  // pairs its other points join directly stay excluded.
  const auto& pts = model.bond_points();
  std::int32_t centre = -1;
  for (std::int32_t g = 0; g < pts.num_groups(); ++g)
    if (pts.group_nodes.num_links(g) == 4) centre = g;
  ASSERT_GE(centre, 0);
  auto snap = model.snapshot();
  const std::int32_t first = pts.group_points.links(centre)[0];
  snap.bonds.state[first] = bonds::BondState::broken;
  model.restore(snap);
  const auto after = model.contact_exclusions();
  EXPECT_FALSE(has_pair_of_bodies(model, after, 0, 3));
  EXPECT_FALSE(has_pair_of_bodies(model, after, 1, 2));
  const auto node_body = mesh.node_body();
  const std::int32_t ba = node_body[pts.node_a[first]], bb = node_body[pts.node_b[first]];
  for (const std::int32_t q : pts.group_points.links(centre)) {
    if (q == first) continue;
    const std::int32_t qa = node_body[pts.node_a[q]], qb = node_body[pts.node_b[q]];
    // A pair joined by an intact point at the centre and at the other end
    // of their shared edge stays excluded.
    if ((qa == ba && qb == bb) || (qa == bb && qb == ba)) continue;
    EXPECT_TRUE(has_pair_of_bodies(model, after, qa, qb)) << qa << "-" << qb;
  }

  // Weak bonds, one block pulled away: points fail in the steps, and the exclusions
  // released step by step equal the rebuild's.
  Model2D weak(mesh, cross_setup(1e4));
  weak.set_body_velocity(3, 0.5, 0.5);
  const double dt = 0.5 * weak.step_limits().limit();
  for (int k = 0; k < 2000 && weak.bond_counts().intact == 8; ++k) weak.step(dt);
  for (int k = 0; k < 5; ++k) weak.step(dt);
  ASSERT_GT(weak.bond_counts().softening + weak.bond_counts().broken, 0);
  ASSERT_GT(weak.bond_counts().intact, 0);
  Model2D rebuilt(mesh, cross_setup(1e4));
  rebuilt.restore(weak.snapshot());
  EXPECT_EQ(weak.contact_exclusions(), rebuilt.contact_exclusions());
}
