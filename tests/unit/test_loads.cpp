// Gravity and buoyancy body forces against hand values and their potential.
#include "rubble/loads/body_forces.h"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

using namespace rubble::loads;

namespace {
// A unit square [0,1]^2 as two triangles.
const std::vector<double> square_x = {0, 0, 1, 0, 1, 1, 0, 1};
const std::vector<std::int32_t> square_cells = {0, 1, 2, 0, 2, 3};
} // namespace

// cell_submerged's in-place path for a wholly submerged cell must give the
// general cut's values exactly (bit for bit: it must not change any run):
// against add_sub of the whole triangle, and, for cells cut by the water
// line, against submerged_part.
TEST(LoadsBuoyancy, CellShortcutMatchesTheGeneralCut) {
  std::uint64_t state = 12345;
  auto uniform = [&] { // a fixed LCG: the same cells on every machine
    state = state * 6364136223846793005ULL + 1442695040888963407ULL;
    return static_cast<double>(state >> 11) * 0x1.0p-53;
  };
  const std::vector<std::int32_t> cell = {0, 1, 2};
  int submerged = 0, cut = 0;
  for (int k = 0; k < 2000; ++k) {
    std::vector<double> x(6);
    for (double& v : x) v = 3 * uniform() - 1.5;
    const double yw = uniform() - 0.5 + (k % 2 ? 2.0 : 0.0); // every other one wholly below
    Submerged s;
    const bool wet = cell_submerged(cell, 0, x, yw, s);
    Submerged r = submerged_part(x.data(), yw);
    if (x[1] < yw && x[3] < yw && x[5] < yw) { // the general cut of the whole triangle
      static constexpr double L[3][3] = {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
      r = Submerged{};
      detail::add_sub(r, &x[0], &x[2], &x[4], L[0], L[1], L[2], yw);
    }
    ASSERT_EQ(wet, r.area > 0 || (x[1] < yw || x[3] < yw || x[5] < yw)) << k;
    if (!wet) continue;
    (x[1] < yw && x[3] < yw && x[5] < yw ? submerged : cut)++;
    EXPECT_EQ(s.area, r.area) << k;
    EXPECT_EQ(s.depth_moment, r.depth_moment) << k;
    for (int i = 0; i < 3; ++i) EXPECT_EQ(s.w[i], r.w[i]) << k;
  }
  EXPECT_GT(submerged, 900); // both paths were exercised
  EXPECT_GT(cut, 100);
}

TEST(LoadsBuoyancy, SubmergedPartOfATriangle) {
  const double x[6] = {0, 0, 2, 0, 0, 2}; // right triangle, area 2
  // Fully submerged: area 2, each shape-function integral A/3.
  auto s = submerged_part(x, 5.0);
  EXPECT_NEAR(s.area, 2.0, 1e-15);
  for (double w : s.w) EXPECT_NEAR(w, 2.0 / 3, 1e-15);
  // Centroid depth 5 - 2/3: depth moment = area * depth.
  EXPECT_NEAR(s.depth_moment, 2.0 * (5 - 2.0 / 3), 1e-14);
  // Dry.
  s = submerged_part(x, 0.0);
  EXPECT_EQ(s.area, 0.0);
  // Water at y = 1: the submerged trapezoid has area 2 - 0.5 = 1.5.
  s = submerged_part(x, 1.0);
  EXPECT_NEAR(s.area, 1.5, 1e-15);
  EXPECT_NEAR(s.w[0] + s.w[1] + s.w[2], 1.5, 1e-15);
  // Only the top corner is dry: its shape function N_2 = y/2 integrates to
  // the integral over 0<y<1 of (y/2) * width(y) dy, width = 2 - y:
  // integral of (2y - y^2)/2 over [0, 1] = (1 - 1/3)/2 = 1/3.
  EXPECT_NEAR(s.w[2], 1.0 / 3, 1e-15);
  // Depth moment: integral over 0<y<1 of (1 - y)(2 - y) dy = 2 - 3/2 + 1/3.
  EXPECT_NEAR(s.depth_moment, 2 - 1.5 + 1.0 / 3, 1e-15);
  // One corner below: water at y = 0.5 for the triangle flipped upside down.
  const double y[6] = {0, 2, 2, 2, 0, 0};
  s = submerged_part(y, 0.5); // corner (0,0) is the only one below
  EXPECT_NEAR(s.area, 0.5 * 0.5 * 0.5, 1e-15);
}

TEST(LoadsBuoyancy, ArchimedesOnAFloatingSquare) {
  // Total buoyant force equals rho_w g times the submerged area, at every
  // water level, whatever the triangulation (round-off).
  const double rho_w = 1025, g = 9.81;
  for (double yw : {-0.5, 0.0, 0.25, 0.5, 0.8, 1.0, 2.0}) {
    std::vector<double> f(8, 0.0);
    const double e = add_buoyancy(square_cells, square_x, rho_w, g, yw, f);
    double fy = 0, fx = 0;
    for (int n = 0; n < 4; ++n) fy += f[2 * n + 1], fx += f[2 * n];
    const double depth = std::clamp(yw, 0.0, 1.0);
    EXPECT_NEAR(fy, rho_w * g * depth, 1e-9) << yw;
    EXPECT_EQ(fx, 0.0);
    // Potential: integral of (yw - y) over the submerged part, times rho_w g.
    const double expected_e = yw <= 0   ? 0
                              : yw >= 1 ? rho_w * g * (yw - 0.5)
                                        : rho_w * g * depth * depth / 2;
    EXPECT_NEAR(e, expected_e, 1e-9) << yw;
    // The buoyant moment about the square's centre line x = 0.5 vanishes
    // (the submerged part is symmetric).
    double moment = 0;
    for (int n = 0; n < 4; ++n) moment += (square_x[2 * n] - 0.5) * f[2 * n + 1];
    EXPECT_NEAR(moment, 0.0, 1e-9) << yw;
  }
}

TEST(LoadsBuoyancy, RigidMotionsDeriveFromThePotential) {
  // The body force acts on the current submerged area, so it is the exact
  // gradient of the buoyant potential for rigid motions (the only ones that
  // matter at ice strains): the resultant equals -dE/d(lift) and the moment
  // -dE/d(rotation). Central differences, step 1e-6: truncation ~1e-12,
  // round-off ~ E * 1e-16 / h ~ 1e-7 relative.
  const std::vector<double> x0 = {0.1, -0.3, 1.2, 0.2, 0.4, 0.9};
  const std::vector<std::int32_t> cells = {0, 1, 2};
  const double rho_w = 1000, g = 10, yw = 0.3, h = 1e-6;
  std::vector<double> f(6, 0.0);
  add_buoyancy(cells, x0, rho_w, g, yw, f);
  const double fy = f[1] + f[3] + f[5];
  const double cx = (x0[0] + x0[2] + x0[4]) / 3, cy = (x0[1] + x0[3] + x0[5]) / 3;
  double moment = 0;
  for (int n = 0; n < 3; ++n)
    moment += (x0[2 * n] - cx) * f[2 * n + 1] - (x0[2 * n + 1] - cy) * f[2 * n];
  auto energy_after = [&](double lift, double angle) {
    std::vector<double> x(6), tmp(6, 0.0);
    const double c = std::cos(angle), s = std::sin(angle);
    for (int n = 0; n < 3; ++n) {
      const double dx = x0[2 * n] - cx, dy = x0[2 * n + 1] - cy;
      x[2 * n] = cx + c * dx - s * dy;
      x[2 * n + 1] = cy + s * dx + c * dy + lift;
    }
    return add_buoyancy(cells, x, rho_w, g, yw, tmp);
  };
  EXPECT_NEAR(fy, -(energy_after(h, 0) - energy_after(-h, 0)) / (2 * h), 1e-6 * std::abs(fy));
  EXPECT_NEAR(moment, -(energy_after(0, h) - energy_after(0, -h)) / (2 * h), 1e-6 * std::abs(fy));
  EXPECT_GT(std::abs(moment), 1.0); // the case has a real buoyant moment
}

TEST(LoadsGravity, WeightOfLumpedMasses) {
  std::vector<double> m = {1, 2, 3};
  std::vector<double> f(6, 0.0);
  add_gravity(m, 9.81, f);
  EXPECT_EQ(f[1], -9.81);
  EXPECT_EQ(f[5], -3 * 9.81);
  EXPECT_EQ(f[0], 0.0);
}

TEST(LoadsDrag, LinearAndQuadraticDragOnTheSubmergedPart) {
  // Unit square half submerged (y_w = 0.5), moving at v = (2, -1) m/s: the
  // total drag is -rho_w (c1 + c2 |v|) v times the submerged area 0.5, and
  // its power is that force dotted with -v (round-off).
  std::vector<double> v(8);
  for (int n = 0; n < 4; ++n) v[2 * n] = 2.0, v[2 * n + 1] = -1.0;
  std::vector<double> f(8, 0.0);
  const double rho = 1000, c1 = 0.5, c2 = 0.2, speed = std::sqrt(5.0);
  const double power = add_drag(square_cells, square_x, v, rho, 0.5, c1, c2, f);
  double fx = 0, fy = 0;
  for (int n = 0; n < 4; ++n) fx += f[2 * n], fy += f[2 * n + 1];
  const double k = rho * (c1 + c2 * speed) * 0.5;
  EXPECT_NEAR(fx, -k * 2.0, 1e-9);
  EXPECT_NEAR(fy, k * 1.0, 1e-9);
  EXPECT_NEAR(power, k * 5.0, 1e-9);
  // Dry: nothing.
  std::vector<double> g(8, 0.0);
  EXPECT_EQ(add_drag(square_cells, square_x, v, rho, -1.0, c1, c2, g), 0.0);
  EXPECT_EQ(g[0], 0.0);
}
