// Mass scaling (issue 8, ModelSetup::mass_scale): the inertia is f times the
// physical mass while weight and buoyancy keep the physical mass. Checked
// against what that means exactly: step limits grow by sqrt(f), a free body
// accelerates at g / f, statics (a supported block's reaction, a floating
// block's draft) do not change, and the heave period grows by sqrt(f).
#include "rubble/mesh/structured.h"
#include "rubble/solve/model2d.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

using namespace rubble;
using namespace rubble::solve;

namespace {

constexpr double g = 9.81;

ModelSetup setup_for(std::size_t nmat, double scale, BodyKind kind = BodyKind::deformable) {
  ModelSetup s;
  for (std::size_t i = 0; i < nmat; ++i) {
    s.materials.push_back(fem::plane_strain(1e8, 0.3, 0.0, 900));
    s.kind.push_back(kind);
    s.velocity.push_back({0, 0});
  }
  s.penalty = 1e9;
  s.mass_scale = scale;
  return s;
}

} // namespace

TEST(MassScaling, StepLimitsGrowWithTheSquareRootOfTheScale) {
  // Both limits are sqrt(mass / stiffness): scaling every mass by f = 100
  // multiplies them by 10 exactly (to round-off, 1e-12).
  const mesh::RectBlock blocks[] = {{0, 0, 1, 0.5, 8, 4, 0}, {1.01, 0, 1, 0.5, 8, 4, 0}};
  const auto mesh = mesh::rectangles(blocks, {"ice"});
  for (BodyKind kind : {BodyKind::deformable, BodyKind::rigid}) {
    const auto a = Model2D(mesh, setup_for(1, 1, kind)).step_limits();
    const auto b = Model2D(mesh, setup_for(1, 100, kind)).step_limits();
    if (kind == BodyKind::deformable) {
      EXPECT_NEAR(b.element, 10 * a.element, 1e-12 * b.element);
    }
    EXPECT_NEAR(b.contact, 10 * a.contact, 1e-12 * b.contact);
    EXPECT_TRUE(std::isfinite(b.contact));
  }
}

TEST(MassScaling, FreeBodiesFallAtGravityOverTheScale) {
  // Weight m g on inertia f m: leapfrog from rest gives
  // y_n = -(g / f) dt^2 n (n + 1) / 2 exactly (constant acceleration), for a
  // deformable and a rigid block alike; 1e-9 m is round-off on ~1e-3 m.
  const mesh::RectBlock blocks[] = {{0, 0, 1, 0.5, 4, 2, 0}, {3, 0, 1, 0.5, 4, 2, 1}};
  const auto mesh = mesh::rectangles(blocks, {"ice", "rigid"});
  for (double f : {1.0, 4.0, 250.0}) {
    auto s = setup_for(2, f);
    s.kind[1] = BodyKind::rigid;
    s.gravity = g;
    Model2D m(mesh, s);
    const double dt = 1e-4;
    const int n = 1000;
    for (int i = 0; i < n; ++i) m.step(dt);
    const double expected = -g / f * dt * dt * n * (n + 1) / 2;
    for (std::int32_t k = 0; k < m.num_nodes(); ++k)
      ASSERT_NEAR(m.x()[2 * k + 1] - m.reference()[2 * k + 1], expected, 1e-9) << f << " " << k;
  }
}

TEST(MassScaling, SupportedBlockCarriesItsPhysicalWeight) {
  // A 1 m x 1 m elastic block on fixed bottom nodes, settled with
  // near-critical mass damping: the reaction is the physical weight
  // rho A g, not f times it. The slowest mode (omega ~ 165 rad/s unscaled,
  // 23 rad/s at f = 50) decays with alpha = 2 omega well below the 1e-6
  // tolerance within the 1.5 s simulated.
  const mesh::RectBlock blocks[] = {{0, 0, 1, 1, 4, 4, 0}};
  const auto mesh = mesh::rectangles(blocks, {"ice"});
  for (double f : {1.0, 50.0}) {
    auto s = setup_for(1, f);
    s.materials[0] = fem::plane_strain(1e7, 0.3, 0.0, 900);
    s.gravity = g;
    BoundaryMotion bottom{"bottom", {}, {0.0, 0.0}};
    for (std::int32_t n = 0; n < mesh.num_nodes(); ++n)
      if (mesh.x()[3 * n + 1] == 0.0) bottom.nodes.push_back(n);
    s.boundaries.push_back(bottom);
    Model2D m(mesh, s);
    m.set_mass_damping(2 * 165 / std::sqrt(f));
    const double dt = 0.5 * m.step_limits().limit();
    while (m.time() < 1.5) m.step(dt);
    const double weight = 900 * 1.0 * g;
    EXPECT_NEAR(m.boundary_force()[0][1], -weight, 1e-6 * weight) << f;
  }
}

TEST(MassScaling, FloatingBlockKeepsItsDraftAndHeavesSlower) {
  // A rigid 1 m x 0.5 m block (rho 900) in water (1010): the draft at rest is
  // rho / rho_w h whatever f; the small-amplitude heave period is
  // 2 pi sqrt(f m / (rho_w g w)), so f = 4 doubles it. Released 2 cm below
  // its draft without damping, the period is measured from the upward zero
  // crossings of the centre's displacement (0.5% covers the half-step
  // interpolation and the ~1e-3 amplitude nonlinearity of a wall-sided
  // block, which is none: the waterline area is constant).
  const double w = 1.0, h = 0.5, rho = 900, rho_w = 1010;
  const double draft = rho / rho_w * h;
  const mesh::RectBlock blocks[] = {{0, -draft - 0.02, w, h, 4, 2, 0}};
  const auto mesh = mesh::rectangles(blocks, {"ice"});
  double period[2] = {0, 0};
  int i = 0;
  for (double f : {1.0, 4.0}) {
    auto s = setup_for(1, f, BodyKind::rigid);
    s.gravity = g;
    s.water = true;
    s.water_density = rho_w;
    Model2D m(mesh, s);
    const double dt = 1e-4;
    auto bottom = [&] {
      double y = 1e9;
      for (std::int32_t n = 0; n < m.num_nodes(); ++n) y = std::min(y, m.x()[2 * n + 1]);
      return y + draft; // displacement from equilibrium [m]
    };
    double prev = bottom(), t_first = -1, t_last = -1;
    int crossings = 0;
    while (m.time() < 12.0) {
      m.step(dt);
      const double y = bottom();
      if (prev < 0 && y >= 0) {
        const double tc = m.time() - dt * y / (y - prev);
        if (t_first < 0) t_first = tc;
        t_last = tc;
        ++crossings;
      }
      prev = y;
    }
    ASSERT_GE(crossings, 3) << f;
    period[i] = (t_last - t_first) / (crossings - 1);
    const double expected = 2 * std::numbers::pi * std::sqrt(f * rho * h * w / (rho_w * g * w));
    EXPECT_NEAR(period[i], expected, 5e-3 * expected) << f;
    // Settled with damping, it rests at the physical draft (1e-6 m).
    m.set_mass_damping(4 * std::numbers::pi / expected);
    while (m.time() < 40.0) m.step(dt);
    EXPECT_NEAR(bottom(), 0.0, 1e-6) << f;
    ++i;
  }
  EXPECT_NEAR(period[1] / period[0], 2.0, 1e-3);
}
