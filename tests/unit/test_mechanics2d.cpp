// Analytical validation of the 2D FEM-DEM mechanics (issue 3), the fast
// cases: a block sliding, sticking (stick-slip friction, the default) and
// creeping (the velocity-regularised law) on an incline (Eq. 3.5,
// contact/potential2d.h), friction dissipation, a floating block
// (hydrostatic buoyancy, thesis 3.5), penetration against the penalty
// (Eq. 3.1-3.2), a stack settling on a floor, the time-step limit and the
// detection of an unstable run, restart bit for bit, and the energy balance.
// The slower cases (finer, deformable versions) are in
// tests/scene/test_mechanics2d_scenes.cpp; validation/mechanics2d/run.sh
// reruns the scenes/ files behind them.
#include "rubble/common/error.h"
#include "rubble/common/format.h"
#include "rubble/io/checkpoint.h"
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
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <numbers>
#include <regex>
#include <sstream>

using namespace rubble;
using namespace rubble::solve;
using ::testing::HasSubstr;

namespace {

constexpr double g = 9.81;
constexpr double pi = std::numbers::pi;
const std::filesystem::path source_dir = RUBBLE_SOURCE_DIR;

/// Rotates the nodes of the given bodies (all when empty) by theta [rad]
/// about (cx, cy).
void rotate(mesh::Mesh& m, double theta, double cx = 0, double cy = 0,
            std::vector<std::int32_t> bodies = {}) {
  const double c = std::cos(theta), s = std::sin(theta);
  const auto nb = m.node_body();
  auto x = m.x();
  for (std::int32_t n = 0; n < m.num_nodes(); ++n) {
    if (!bodies.empty() && std::find(bodies.begin(), bodies.end(), nb[n]) == bodies.end()) continue;
    const double px = x[3 * n] - cx, py = x[3 * n + 1] - cy;
    x[3 * n] = cx + c * px - s * py;
    x[3 * n + 1] = cy + s * px + c * py;
  }
}

/// Mass of a body and its centre of mass (the lumped masses put a third of
/// each triangle's mass on each corner, so this is the exact centre).
struct BodyCentre {
  double mass = 0, x = 0, y = 0;
};
BodyCentre centre(const Model2D& m, std::int32_t body) {
  const auto nb = m.mesh().node_body();
  BodyCentre c;
  for (std::int32_t n = 0; n < m.num_nodes(); ++n)
    if (nb[n] == body) {
      c.mass += m.mass()[n];
      c.x += m.mass()[n] * m.x()[2 * n];
      c.y += m.mass()[n] * m.x()[2 * n + 1];
    }
  c.x /= c.mass;
  c.y /= c.mass;
  return c;
}

/// Least-squares fit u ~ c0 + c1 t + c2 t^2; returns {c0, c1, c2}.
std::array<double, 3> fit_quadratic(const std::vector<double>& t, const std::vector<double>& u) {
  // Centred time keeps the normal equations well conditioned.
  double tm = 0;
  for (double ti : t) tm += ti;
  tm /= static_cast<double>(t.size());
  double s[5] = {0, 0, 0, 0, 0}, r[3] = {0, 0, 0};
  for (std::size_t i = 0; i < t.size(); ++i) {
    const double tau = t[i] - tm;
    double p = 1;
    for (int k = 0; k < 5; ++k, p *= tau) s[k] += p;
    r[0] += u[i];
    r[1] += u[i] * tau;
    r[2] += u[i] * tau * tau;
  }
  const double A[3][3] = {{s[0], s[1], s[2]}, {s[1], s[2], s[3]}, {s[2], s[3], s[4]}};
  auto det3 = [](const double M[3][3]) {
    return M[0][0] * (M[1][1] * M[2][2] - M[1][2] * M[2][1]) -
           M[0][1] * (M[1][0] * M[2][2] - M[1][2] * M[2][0]) +
           M[0][2] * (M[1][0] * M[2][1] - M[1][1] * M[2][0]);
  };
  const double d = det3(A);
  std::array<double, 3> c{};
  for (int k = 0; k < 3; ++k) {
    double B[3][3];
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) B[i][j] = j == k ? r[i] : A[i][j];
    c[k] = det3(B) / d;
  }
  // Back from centred time: c2 is unchanged, c1 and c0 shift.
  return {c[0] - c[1] * tm + c[2] * tm * tm, c[1] - 2 * c[2] * tm, c[2]};
}

/// Least-squares slope of u against t.
double fit_slope(const std::vector<double>& t, const std::vector<double>& u) {
  double tm = 0, um = 0;
  for (std::size_t i = 0; i < t.size(); ++i) {
    tm += t[i];
    um += u[i];
  }
  tm /= static_cast<double>(t.size());
  um /= static_cast<double>(t.size());
  double stu = 0, stt = 0;
  for (std::size_t i = 0; i < t.size(); ++i) {
    stu += (t[i] - tm) * (u[i] - um);
    stt += (t[i] - tm) * (t[i] - tm);
  }
  return stu / stt;
}

/// One material per entry of `kinds`; the prescribed ones are fixed.
ModelSetup make_setup(std::vector<BodyKind> kinds, double young = 1e9, double eta = 0,
                      double rho = 900) {
  ModelSetup s;
  for (auto k : kinds) {
    s.materials.push_back(fem::plane_strain(young, 0.3, eta, rho));
    s.kind.push_back(k);
    s.velocity.push_back({0, 0});
  }
  s.penalty = 1e8;
  s.gravity = g;
  return s;
}

// --- incline ----------------------------------------------------------------

// A fixed slab (4 m x 0.25 m, body 0) and a 1 m x 0.5 m ice block (body 1)
// resting on it near its upper end, both rotated by theta about the origin:
// the slope rises along +x', the block slides towards the origin. Gravity
// stays along -y.
mesh::Mesh incline_mesh(double theta) {
  const mesh::RectBlock blocks[] = {{0, -0.25, 4, 0.25, 16, 1, 0}, {2.5, 0, 1, 0.5, 4, 2, 1}};
  auto m = mesh::rectangles(blocks, {"slab", "ice"});
  rotate(m, theta);
  return m;
}

/// Settles the block on the slope under heavy mass damping (the contact
/// finds its equilibrium depth without bouncing), then releases it and
/// samples its down-slope displacement u(t) from the release.
struct Trace {
  std::vector<double> t, u, w; // time from release, down-slope and normal displacement
};
Trace slide(Model2D& m, double theta, double dt, double t_run, double sample) {
  m.set_mass_damping(2000); // about half the critical rate of the contact's normal mode
  while (m.time() < 0.05) m.step(dt);
  m.set_mass_damping(0);
  const BodyCentre c0 = centre(m, 1);
  const double t0 = m.time();
  Trace tr;
  double next = 0;
  while (m.time() - t0 < t_run) {
    m.step(dt);
    if (m.time() - t0 >= next) {
      const BodyCentre c = centre(m, 1);
      tr.t.push_back(m.time() - t0);
      tr.u.push_back(-((c.x - c0.x) * std::cos(theta) + (c.y - c0.y) * std::sin(theta)));
      tr.w.push_back(-(c.x - c0.x) * std::sin(theta) + (c.y - c0.y) * std::cos(theta));
      next += sample;
    }
  }
  return tr;
}

/// The regularised friction (contact/potential2d.h) at creep is a viscous
/// damper mu N g'(v) with g(v) = v / sqrt(v^2 + v_reg^2); explicit
/// integration of it on a body of mass m is stable for dt below
/// 2 m / (mu N g'(v)) = 2 (v^2 + v_reg^2)^(3/2) / (v_reg^2 mu g cos theta)
/// (N = m g cos theta). Above it the velocity overshoots the creep speed
/// every step and the block chatters down the slope much faster (measured:
/// 8.7 times the creep speed at dt = 2 x this bound for a rigid block).
double friction_step_bound(double v_creep, double v_reg, double mu, double theta) {
  return 2 * std::pow(v_creep * v_creep + v_reg * v_reg, 1.5) /
         (v_reg * v_reg * mu * g * std::cos(theta));
}

double creep_speed(double v_reg, double mu, double theta) {
  const double t = std::tan(theta);
  return v_reg * t / std::sqrt(mu * mu - t * t);
}

} // namespace

TEST(Mechanics2DIncline, BlockAboveFrictionAngleSlidesWithCoulombAcceleration) {
  const double theta = 30 * pi / 180, mu = 0.3;
  const double a_expected = g * (std::sin(theta) - mu * std::cos(theta)); // 2.356 m/s^2
  const auto mesh = incline_mesh(theta);
  using FM = contact::FrictionModel;
  for (FM model : {FM::stick_slip, FM::regularized})
    for (BodyKind kind : {BodyKind::rigid, BodyKind::deformable}) {
      const std::string what = cat(model == FM::stick_slip ? "stick_slip " : "regularized ",
                                   kind == BodyKind::rigid ? "rigid" : "deformable");
      auto s = make_setup({BodyKind::prescribed, kind});
      s.friction = mu;
      s.friction_model = model;
      s.v_reg = 1e-4;
      Model2D m(mesh, s);
      const auto tr = slide(m, theta, 0.5 * m.step_limits().limit(), 0.3, 1e-3);
      const auto c = fit_quadratic(tr.t, tr.u);
      // 2% is the issue's target. Stick-slip: the block slides from the
      // first step at exactly mu N per key once each spring has loaded (a
      // deflection mu N / k_t ~ 1e-6 m). Regularised: while sliding at
      // 0.003-0.7 m/s the regularisation lowers the friction by
      // (v_reg/v)^2/2 < 1e-3 after the first few ms. Both: the edges and
      // corners dipping into the slab's triangles change the forces by the
      // depth over the element size, about 1e-5: well inside.
      EXPECT_NEAR(2 * c[2], a_expected, 0.02 * a_expected) << what;
      // It stays on the slope: no lift-off, the normal displacement stays at
      // the scale of the contact depth (~1e-6 m).
      for (double w : tr.w) ASSERT_LT(std::abs(w), 1e-4) << what;
      RecordProperty(cat("a_", what), cat(2 * c[2]));
    }
}

namespace {

/// Mean over the samples of tr.u with t in [t0, t1].
double mean_u(const Trace& tr, double t0, double t1) {
  double sum = 0;
  int n = 0;
  for (std::size_t i = 0; i < tr.t.size(); ++i)
    if (tr.t[i] >= t0 && tr.t[i] <= t1) {
      sum += tr.u[i];
      ++n;
    }
  return n ? sum / n : NAN;
}

} // namespace

TEST(Mechanics2DIncline, BlockBelowFrictionAngleSticks) {
  // tan(15 deg) = 0.268 < mu = 0.3: stick-slip friction holds the block.
  // Released after settling (the springs loaded under heavy mass damping),
  // it moves only by the deflection of its springs and, when deformable,
  // the shear of the block, and that does not grow with time.
  const double theta = 15 * pi / 180, mu = 0.3, weight = 900 * 0.5 * g;
  const auto mesh = incline_mesh(theta);
  for (BodyKind kind : {BodyKind::rigid, BodyKind::deformable}) {
    const char* what = kind == BodyKind::rigid ? "rigid" : "deformable";
    auto s = make_setup({BodyKind::prescribed, kind});
    s.friction = mu;
    Model2D m(mesh, s);
    ASSERT_EQ(s.friction_model, contact::FrictionModel::stick_slip); // the default
    const double kt = m.friction_stiffness();
    const auto tr = slide(m, theta, 0.5 * m.step_limits().limit(), 1.0, 2e-3);
    // Bound: the whole down-slope load W sin(theta) on a single key, whose
    // spring deflects W sin / k_t (1.1e-5 m here; the ~10 keys of the
    // contact share it, so the real deflection is smaller), from zero load
    // to full load (the release from settling changes the load by less),
    // plus, for the deformable block, its base shear: the friction W sin
    // over the 1 m base, tau = 1.1 kPa, moves the centre by at most
    // tau / G times the height 0.5 m (1.5e-6 m, G = E / 2.6).
    const double shear =
        kind == BodyKind::deformable ? weight * std::sin(theta) / 1.0 / (1e9 / 2.6) * 0.5 : 0.0;
    const double bound = weight * std::sin(theta) / kt + shear;
    double worst = 0;
    for (double u : tr.u) worst = std::max(worst, std::abs(u));
    EXPECT_LT(worst, bound) << what;
    // No creep: the mean position over the last 0.2 s is within 1e-3 of the
    // bound of that over 0.1-0.3 s (the springs oscillate about a fixed
    // deflection; a creep of the regularised kind at v_reg = 1e-4 would
    // move it by 2e-4 m in that time).
    const double drift = mean_u(tr, 0.8, 1.0) - mean_u(tr, 0.1, 0.3);
    EXPECT_LT(std::abs(drift), 1e-3 * bound) << what;
    EXPECT_GT(m.stuck_keys(), 0) << what;
    RecordProperty(cat("max_u_over_bound_", what), cat(worst / bound));
    RecordProperty(cat("drift_", what), cat(drift));
  }
  // The bound can fail: the regularised law (v_reg = 1e-4 m/s) creeps past
  // it within the second (at 2e-4 m/s or more).
  auto s = make_setup({BodyKind::prescribed, BodyKind::rigid});
  s.friction = mu;
  s.friction_model = contact::FrictionModel::regularized;
  s.v_reg = 1e-4;
  Model2D m(mesh, s);
  const auto tr = slide(m, theta, 0.5 * m.step_limits().limit(), 1.0, 2e-3);
  EXPECT_GT(std::abs(tr.u.back()), 10 * weight * std::sin(theta) / m.friction_stiffness());
}

TEST(Mechanics2DEnergy, EndOfRunRecordTakesTheFullStepVelocity) {
  // run_scene records the final state with step(0.0). Its kinetic energy
  // must be the one a normal step at that state records, with v(n) =
  // v(n-1/2) + dt/2 a(n) (dt the last step), not the half-step velocity:
  // the same arithmetic, so equal to the bit.
  const mesh::RectBlock blocks[] = {{-1, -0.25, 4, 0.25, 16, 1, 0}, {0, 0.001, 1, 0.5, 4, 2, 1}};
  const auto mesh = mesh::rectangles(blocks, {"floor", "ice"});
  auto s = make_setup({BodyKind::prescribed, BodyKind::deformable}, 1e8);
  s.friction = 0.3;
  auto start = [&] {
    Model2D m(mesh, s);
    m.set_body_velocity(1, 0.5, -0.5);
    return m;
  };
  Model2D a = start(), b = start();
  const double dt = 0.5 * a.step_limits().limit();
  // Until 50 steps after the landing: contact and friction forces in a(n).
  int after = 0;
  while (after < 50) {
    a.step(dt);
    b.step(dt);
    after += a.active_pairs() > 0;
    ASSERT_LT(a.time(), 0.1) << "the block did not land";
  }
  a.request_energy();
  a.step(dt);
  b.request_energy();
  b.step(0.0);
  EXPECT_EQ(b.energies().kinetic, a.energies().kinetic);
  EXPECT_EQ(b.energy_time(), a.energy_time());
  // ... and it is not the half-step kinetic energy (the test can fail).
  double half = 0;
  for (std::int32_t n = 0; n < b.num_nodes(); ++n)
    if (b.mesh().node_body()[n] == 1)
      for (int d = 0; d < 2; ++d) half += 0.5 * b.mass()[n] * b.v()[2 * n + d] * b.v()[2 * n + d];
  ASSERT_GT(half, 0.0);
  EXPECT_GT(std::abs(b.energies().kinetic - half), 1e-9 * half);
  RecordProperty("relative_difference_from_half_step", cat((b.energies().kinetic - half) / half));
}

TEST(Mechanics2DIncline, DrivingForceJustBelowOrAboveMuNSticksOrSlides) {
  // The down-slope load T = W sin(theta) against N = W cos(theta): a block
  // on a slope is a block pushed sideways by T/N = tan(theta). At 0.98 mu it
  // sticks (displacement below the spring bound of BlockBelowFriction-
  // AngleSticks); at 1.02 mu it slides with a = g (sin - mu cos), 0.058
  // m/s^2, 7 mm in 0.5 s.
  const double mu = 0.3, weight = 900 * 0.5 * g;
  for (double ratio : {0.98, 1.02}) {
    const double theta = std::atan(ratio * mu);
    const auto mesh = incline_mesh(theta);
    auto s = make_setup({BodyKind::prescribed, BodyKind::rigid});
    s.friction = mu;
    Model2D m(mesh, s);
    const auto tr = slide(m, theta, 0.5 * m.step_limits().limit(), 0.5, 2e-3);
    if (ratio < 1) {
      double worst = 0;
      for (double u : tr.u) worst = std::max(worst, std::abs(u));
      EXPECT_LT(worst, weight * std::sin(theta) / m.friction_stiffness());
    } else {
      const double a_expected = g * (std::sin(theta) - mu * std::cos(theta));
      const auto c = fit_quadratic(tr.t, tr.u);
      // 3%: a friction error of 1e-4 of mu N (the edge effects of relative
      // size depth / element, 1e-5) is 0.5% of this small net force, and
      // the springs' loading at the release takes a few us.
      EXPECT_NEAR(2 * c[2], a_expected, 0.03 * a_expected);
      RecordProperty("a_ratio_1.02", cat(2 * c[2] / a_expected));
    }
  }
}

TEST(Mechanics2DEnergy, SlidingBlockDissipatesMuNTimesTheSlipDistance) {
  // A rigid 1 m x 0.5 m block on a fixed horizontal floor thrown along +x at
  // 1 m/s: friction mu N (N = W) stops it after v^2 / (2 mu g) = 0.17 m,
  // and what it dissipated is mu W times the distance slid. Measured: the
  // model's dissipation (friction slip alone: no damping anywhere) against
  // mu W times the block's displacement. 1% is the task's target; the
  // remaining differences are the springs' deflection (~1e-6 m of 0.17 m)
  // and the O(depth / element) edge effects.
  const mesh::RectBlock blocks[] = {{-1, -0.25, 4, 0.25, 16, 1, 0}, {0, 0, 1, 0.5, 4, 2, 1}};
  const auto mesh = mesh::rectangles(blocks, {"floor", "ice"});
  const double mu = 0.3, weight = 900 * 0.5 * g, v0 = 1.0;
  auto s = make_setup({BodyKind::prescribed, BodyKind::rigid});
  s.friction = mu;
  Model2D m(mesh, s);
  const double dt = 0.5 * m.step_limits().limit();
  m.set_mass_damping(2000); // settle onto the floor first
  while (m.time() < 0.05) m.step(dt);
  m.set_mass_damping(0);
  m.set_body_velocity(1, v0, 0.0);
  m.reset_energy_balance();
  const BodyCentre c0 = centre(m, 1);
  double worst_residual = 0;
  while (m.time() < 0.05 + 1.2 * v0 / (mu * g)) {
    m.request_energy();
    m.step(dt);
    worst_residual = std::max(worst_residual, std::abs(m.energies().residual));
  }
  const BodyCentre c1 = centre(m, 1);
  const double slid = c1.x - c0.x;
  EXPECT_NEAR(slid, v0 * v0 / (2 * mu * g), 0.01 * slid);
  const Energies& e = m.energies();
  EXPECT_NEAR(e.dissipated, mu * weight * slid, 0.01 * mu * weight * slid);
  // It has stopped (stuck), and the balance closes: residual below 1e-3 of
  // the initial kinetic energy (the trapezoid friction work is exact; what
  // is left is the leapfrog's O(dt^2) on the contact's normal oscillation).
  const double ek0 = 0.5 * 900 * 0.5 * v0 * v0;
  EXPECT_LT(e.kinetic, 1e-6 * ek0);
  EXPECT_LT(worst_residual, 1e-3 * ek0);
  RecordProperty("dissipated_over_muNs", cat(e.dissipated / (mu * weight * slid)));
  RecordProperty("residual_over_ek0", cat(worst_residual / ek0));
}

TEST(Mechanics2DIncline, BlockBelowFrictionAngleCreepsAtRegularisedSpeed) {
  // tan(15 deg) = 0.268 < mu = 0.5: Coulomb friction would hold the block;
  // the regularised law (contact.friction_model = "regularized", not the
  // default) lets it creep at v = v_reg t / sqrt(mu^2 - t^2).
  const double theta = 15 * pi / 180, mu = 0.5;
  const auto mesh = incline_mesh(theta);
  double previous = INFINITY;
  for (double v_reg : {1e-3, 1e-4}) {
    auto s = make_setup({BodyKind::prescribed, BodyKind::rigid});
    s.friction = mu;
    s.friction_model = contact::FrictionModel::regularized;
    s.v_reg = v_reg;
    Model2D m(mesh, s);
    const double v_expected = creep_speed(v_reg, mu, theta);
    // The model keeps the regularisation at least mu N_i dt n / m_eff per
    // point (n points sharing the block's effective mass m_eff = min(M,
    // I / r_max^2) = M / 3 here: ContactParams::dt_over_mass), so that the
    // explicit step stays stable. At 0.01 of the one-point bound that floor
    // is below v_reg: the scene's v_reg sets the creep.
    const double dt = std::min(0.5 * m.step_limits().limit(),
                               0.01 * friction_step_bound(v_expected, v_reg, mu, theta));
    const auto tr = slide(m, theta, dt, 0.15, 1e-3);
    // The speed after the transient: the block reaches its creep speed in a
    // time of the order of v_reg / (mu g) < 1 ms; fit from 50 ms on.
    std::vector<double> t, u;
    for (std::size_t i = 0; i < tr.t.size(); ++i)
      if (tr.t[i] >= 0.05) {
        t.push_back(tr.t[i]);
        u.push_back(tr.u[i]);
      }
    const double v = fit_slope(t, u);
    // 5% is the issue's target; the prediction is exact for a rigid block
    // translating on a flat slab, up to the edge and corner effects of
    // relative size depth / element size (~1e-5).
    EXPECT_NEAR(v, v_expected, 0.05 * v_expected) << "v_reg = " << v_reg;
    // The creep falls with v_reg (in proportion, by the line above): it
    // vanishes in the limit v_reg -> 0.
    EXPECT_LT(v, previous);
    previous = v;
    RecordProperty(cat("creep_ratio_", v_reg), cat(v / v_expected));
  }
}

// --- floating block ---------------------------------------------------------

TEST(Mechanics2DFloating, RigidBlockHeavesAboutItsDraftWithTheHydrostaticPeriod) {
  // A 2 m x 1 m rigid block (wide enough to float upright) released at rest
  // 5 cm below its equilibrium. The water is hydrostatic only (no added
  // mass), so the heave is the linear oscillator rho_i H y'' = -rho_w g y.
  const double W = 2, H = 1, rho_i = 900, rho_w = 1010;
  const double draft = rho_i / rho_w * H;
  const double period = 2 * pi * std::sqrt(rho_i * H / (rho_w * g));
  const mesh::RectBlock blocks[] = {{0, -draft - 0.05, W, H, 4, 2, 0}};
  const auto mesh = mesh::rectangles(blocks, {"ice"});
  auto s = make_setup({BodyKind::rigid}, 1e9, 0, rho_i);
  s.water = true;
  s.water_density = rho_w;
  s.water_level = 0;
  Model2D m(mesh, s);
  // No contact and no deformable cells: no limit from the model; the
  // leapfrog period error is (omega dt)^2 / 24 = 4e-7 at 2000 steps a period.
  const double dt = period / 2000;
  std::vector<double> t, y; // time, bottom depth below the water line
  while (m.time() < 4.6 * period) {
    m.step(dt);
    t.push_back(m.time());
    y.push_back(H / 2 - centre(m, 0).y);
  }
  const double mid =
      0.5 * (*std::max_element(y.begin(), y.end()) + *std::min_element(y.begin(), y.end()));
  // Upward crossings of the mid level (linear interpolation): the period,
  // and whole periods to average the draft over.
  std::vector<double> cross;
  std::vector<std::size_t> at;
  for (std::size_t i = 1; i < y.size(); ++i)
    if (y[i - 1] < mid && y[i] >= mid) {
      cross.push_back(t[i - 1] + (mid - y[i - 1]) / (y[i] - y[i - 1]) * (t[i] - t[i - 1]));
      at.push_back(i);
    }
  ASSERT_GE(cross.size(), 4u);
  const double measured_period =
      (cross.back() - cross.front()) / static_cast<double>(cross.size() - 1);
  double mean = 0;
  for (std::size_t i = at.front(); i < at.back(); ++i) mean += y[i];
  mean /= static_cast<double>(at.back() - at.front());
  // 1% is the issue's target. The buoyancy of the exact submerged part is
  // linear in the draft while the block's sides cut the water line, so the
  // heave is harmonic: the time mean over whole periods is the draft up to
  // the sampling (one step in 2000), and the period is exact up to 4e-7.
  EXPECT_NEAR(mean, draft, 0.01 * draft);
  EXPECT_NEAR(measured_period, period, 0.01 * period);
  RecordProperty("draft_ratio", cat(mean / draft));
  RecordProperty("period_ratio", cat(measured_period / period));
}

// --- penetration against the penalty ----------------------------------------

TEST(Mechanics2DPenetration, DepthIsInverselyProportionalToThePenalty) {
  // A 1 m x 0.5 m rigid block on a fixed floor, settled under gravity with
  // mass damping. Along a flat contact of a target triangle whose altitude
  // to the contact edge is h, phi_T = 3 d / h at depth d (the sub-triangle
  // next to that edge) over all of the edge but two end pieces of length
  // (d/h) l, so the load per unit length is 3 s d / h (1 - O(d/h)). Both
  // orderings count: the block's bottom edge in the floor's triangles and
  // the floor's top edge in the block's, so
  //   m g = 3 s d L (1/h_floor + 1/h_block),  d = m g / (3 s L (1/h_f + 1/h_b)).
  const double L = 1, H = 0.5, rho = 900, h = 0.25; // both meshes: squares of 0.25 m
  const mesh::RectBlock blocks[] = {{-0.5, -0.25, 2, 0.25, 8, 1, 0}, {0, 0, L, H, 4, 2, 1}};
  const auto mesh = mesh::rectangles(blocks, {"floor", "ice"});
  const double weight = rho * L * H * g;
  std::vector<double> sd;
  for (double penalty : {1e7, 1e8, 1e9}) {
    auto s = make_setup({BodyKind::prescribed, BodyKind::rigid});
    s.penalty = penalty;
    s.friction = 0.3;
    Model2D m(mesh, s);
    // Mass damping at the rate of the normal contact mode, sqrt(k/m).
    const double k = 3 * penalty * L * 2 / h;
    const double omega = std::sqrt(k / (rho * L * H));
    m.set_mass_damping(omega);
    const double dt = 0.5 * m.step_limits().limit();
    while (m.time() < 60 / omega) m.step(dt);
    m.request_energy();
    m.step(dt);
    // At rest: the kinetic energy is a round-off fraction of the contact's.
    EXPECT_LT(m.energies().kinetic, 1e-9 * m.energies().contact) << penalty;
    // Penetration: the block's bottom nodes against the floor's top (y = 0).
    double depth = 0;
    int count = 0;
    const auto nb = mesh.node_body();
    for (std::int32_t n = 0; n < m.num_nodes(); ++n)
      if (nb[n] == 1 && m.reference()[2 * n + 1] == 0.0) {
        depth -= m.x()[2 * n + 1];
        ++count;
      }
    depth /= count;
    const double expected = weight / (3 * penalty * L * (1 / h + 1 / h));
    // The relation above holds to O(d/h) (d/h < 1e-4 here) plus the
    // missing wedges of triangles that touch the contact with a corner
    // only, also O(d/h): 1% leaves room for neither being wrong by much.
    EXPECT_NEAR(depth, expected, 0.01 * expected) << penalty;
    sd.push_back(penalty * depth);
    RecordProperty(cat("depth_ratio_", penalty), cat(depth / expected));
  }
  // s d is constant: the corrections are O(d/h) < 1e-4, and the settled
  // state is at rest to the kinetic-energy bound above; 1e-3 bounds both.
  for (double v : sd) EXPECT_NEAR(v, sd[0], 1e-3 * sd[0]);
}

// --- stack settling ---------------------------------------------------------

namespace {

struct StackRest {
  double weight, kinetic, v_max, fx, fy;
};

/// Three 1 m x 0.5 m rigid blocks stacked in running bond on a fixed floor,
/// touching, settled with mass-proportional damping (friction 0.3).
StackRest settle_stack(double v_reg,
                       contact::FrictionModel model = contact::FrictionModel::regularized,
                       double safety = 0.5) {
  const mesh::RectBlock blocks[] = {{-1, -0.25, 3.5, 0.25, 14, 1, 0},
                                    {0, 0, 1, 0.5, 4, 2, 1},
                                    {0.3, 0.5, 1, 0.5, 4, 2, 1},
                                    {0.1, 1.0, 1, 0.5, 4, 2, 1}};
  const auto mesh = mesh::rectangles(blocks, {"floor", "ice"});
  auto s = make_setup({BodyKind::prescribed, BodyKind::rigid});
  s.friction = 0.3;
  s.friction_model = model;
  s.v_reg = v_reg;
  Model2D m(mesh, s);
  m.set_mass_damping(1000); // about half the normal mode's sqrt(k/m) = 2300 1/s
  const double dt = safety * m.step_limits().limit();
  while (m.time() < 0.1) m.step(dt);
  m.request_energy();
  m.step(dt);
  StackRest r{3 * 900 * 0.5 * g, m.energies().kinetic, 0, m.material_force()[0][0],
              m.material_force()[0][1]};
  // The half-step velocities themselves: the kinetic energy uses v(n) =
  // v(n-1/2) + dt/2 a(n), which is zero for a motion that flips sign every
  // step, so it cannot see a chatter.
  for (double v : m.v()) r.v_max = std::max(r.v_max, std::abs(v));
  return r;
}

} // namespace

TEST(Mechanics2DStack, SettlesToRestWithFloorReactionEqualToWeight) {
  // v_reg = 1e-2 m/s keeps the friction regularisation stable at this step:
  // it acts as a damper mu N / v_reg on the relative sliding of two blocks,
  // whose effective mass (translation and rotation about the contact)
  // m_eff is about 140 kg/m for the two upper blocks on the lowest, so the
  // leapfrog needs dt < 2 m_eff v_reg / (mu N) = 0.1 s/m x v_reg; here dt is
  // 7e-5 s against that bound's 1e-3 s. See DISABLED_ below for v_reg = 1e-4.
  const StackRest r = settle_stack(1e-2);
  // Rest: below 1e-12 of the stack's potential energy M g H (a speed below
  // 1e-5 m/s, against 3e-3 m/s after a free fall of one contact depth), and
  // no node moving faster than 1e-5 m/s at the half step either.
  EXPECT_LT(r.kinetic, 1e-12 * r.weight * 1.5);
  EXPECT_LT(r.v_max, 1e-5);
  // The floor's reaction carries the whole weight, and no horizontal force
  // (the loads are vertical). 0.5% is the issue's target; at rest the
  // remaining inertial and damping forces (M alpha v < 1e-2 N/m) are far
  // below it.
  EXPECT_NEAR(-r.fy, r.weight, 0.005 * r.weight);
  EXPECT_NEAR(r.fx, 0.0, 0.005 * r.weight);
  RecordProperty("reaction_over_weight", cat(-r.fy / r.weight));
}

// At the scene default v_reg = 1e-4 m/s the regularised friction alone would
// be above its explicit stability bound (dt = 7e-5 s against 0.1 s/m x v_reg
// = 1e-5 s, see above) and the settled stack chattered (tangential
// velocities flipping sign every step at 1.2e-3 m/s, the floor's horizontal
// force at 30% of the weight). The model now keeps the regularisation at
// least mu N dt / m_eff per point (ContactParams::dt_over_mass, with the
// block's mass shared among its contact points), which removes the chatter.
TEST(Mechanics2DStack, SettlesToRestAtTheDefaultFrictionRegularisation) {
  const StackRest r = settle_stack(1e-4);
  EXPECT_LT(r.v_max, 1e-5);
  EXPECT_NEAR(r.fx, 0.0, 0.005 * r.weight);
  EXPECT_NEAR(-r.fy, r.weight, 0.005 * r.weight);
}

// Stick-slip friction (the default) has no regularisation velocity and no
// rate bound: the same rest, the same reaction.
// The springs (k_t = s per key) stay inside the contact step limit: at the
// full limit (safety 1) the stack still comes to the same rest.
TEST(Mechanics2DStack, SettlesToRestWithStickSlipFriction) {
  for (double safety : {0.5, 1.0}) {
    const StackRest r = settle_stack(1e-4, contact::FrictionModel::stick_slip, safety);
    EXPECT_LT(r.kinetic, 1e-12 * r.weight * 1.5) << "safety " << safety;
    EXPECT_LT(r.v_max, 1e-5) << "safety " << safety;
    EXPECT_NEAR(r.fx, 0.0, 0.005 * r.weight) << "safety " << safety;
    EXPECT_NEAR(-r.fy, r.weight, 0.005 * r.weight) << "safety " << safety;
  }
}

// --- time-step limit, unstable runs, restart through run_scene --------------

namespace {

/// Two ice blocks falling onto a fixed floor (scenes/drop.geo).
std::string drop_scene(const std::filesystem::path& dir, const std::string& extra = "") {
  return R"([scene]
name = "drop"

[mesh]
file = "drop.geo"

[materials.floor]
motion = "fixed"

[materials.ice]
density = 900.0
young = 1.0e8
poisson = 0.3

[contact]
friction = 0.3

[output]
dir = ")" +
         dir.string() + R"("
vtk = false
)" + extra;
}

RunOptions quiet() {
  RunOptions o;
  o.quiet = true;
  return o;
}
RunOptions resume_from(const std::filesystem::path& checkpoint) {
  RunOptions o = quiet();
  o.resume = checkpoint;
  return o;
}

scene::Scene parse_drop(const std::filesystem::path& dir, const std::vector<std::string>& sets) {
  return scene::parse_scene(drop_scene(dir), "drop.toml", source_dir / "scenes", sets);
}

} // namespace

TEST(Mechanics2DStepLimit, StepAboveTheLimitIsRefusedNamingIt) {
  const test::TempDir tmp;
  const auto probe = parse_drop(tmp / "probe", {});
  const auto mesh = scene::build_mesh(probe);
  const double limit = Model2D(mesh, model_setup(probe, mesh)).step_limits().limit();
  ASSERT_GT(limit, 0);
  const auto s = parse_drop(tmp / "run", {"time.duration=0.01", cat("time.dt=", 1.5 * limit)});
  std::ostringstream log;
  try {
    run_scene(s, quiet(), log);
    FAIL() << "a step of 1.5 x the limit was accepted";
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr(cat("is above the stable limit ", limit, " s")));
    EXPECT_THAT(e.what(), HasSubstr("time.allow_unstable"));
  }
  // Just below the limit is accepted (and stable over a short run).
  const auto ok = parse_drop(tmp / "ok", {"time.duration=0.002", cat("time.dt=", 0.99 * limit)});
  EXPECT_NO_THROW(run_scene(ok, quiet(), log));
}

TEST(Mechanics2DStepLimit, ForcedUnstableRunIsDetectedAndKeepsItsHistory) {
  const test::TempDir tmp;
  const auto probe = parse_drop(tmp / "probe", {});
  const auto mesh = scene::build_mesh(probe);
  const double limit = Model2D(mesh, model_setup(probe, mesh)).step_limits().limit();
  const auto dir = tmp / "run";
  // 3 x the limit. The free fall is uniform (no strain to amplify); at the
  // landing (about 0.1 s) the modes of the contact and of the cells near it
  // grow by a factor of order (3 * 2)^2 = 36 a step, and the run must stop
  // within a few dozen steps. The history records every step until then.
  const double duration = 0.5;
  const auto s =
      parse_drop(dir, {cat("time.duration=", duration), cat("time.dt=", 3 * limit),
                       "time.allow_unstable=true", cat("output.history_interval=", limit)});
  std::ostringstream log;
  std::string message;
  try {
    run_scene(s, quiet(), log);
  } catch (const RunError& e) {
    message = e.what();
  }
  ASSERT_FALSE(message.empty()) << "the unstable run was not detected";
  // The message says what went wrong and points at the time step.
  EXPECT_THAT(message, HasSubstr("time step"));
  EXPECT_THAT(message, ::testing::ContainsRegex("blew up|energy grows|inverted"));
  // What was written before the failure is readable.
  const auto h = test::read_history(dir / "history.csv");
  ASSERT_FALSE(h.columns.empty());
  EXPECT_EQ(h.columns[0], "t [s]");
  ASSERT_GE(h.num_rows(), 2u);
  for (std::size_t i = 1; i < h.num_rows(); ++i)
    EXPECT_GT(h.at(i, 1), h.at(i - 1, 1)) << "step column";
  // It stopped well before the end, within 100 steps of the landing.
  EXPECT_LT(h.at(h.num_rows() - 1, 0), 0.1 + 100 * 3 * limit);
  EXPECT_LT(h.at(h.num_rows() - 1, 0), duration);
  const std::string summary = test::read_text(dir / "summary.json");
  EXPECT_TRUE(std::regex_search(summary, std::regex(R"("status"\s*:\s*"failed")"))) << summary;
  EXPECT_TRUE(std::filesystem::exists(dir / "failed.h5"));
}

namespace {

/// x and v equal bit for bit (memcmp: -0.0 and +0.0 differ, NaN equals itself).
::testing::AssertionResult same_bits(const std::vector<double>& a, const std::vector<double>& b,
                                     const char* what) {
  if (a.size() != b.size()) return ::testing::AssertionFailure() << what << ": sizes differ";
  if (std::memcmp(a.data(), b.data(), a.size() * sizeof(double)) != 0) {
    std::size_t i = 0;
    while (a[i] == b[i]) ++i;
    return ::testing::AssertionFailure()
           << what << " differs first at " << i << ": " << a[i] << " vs " << b[i];
  }
  return ::testing::AssertionSuccess();
}

} // namespace

TEST(Mechanics2DRestart, SnapshotRestoreContinuesBitForBit) {
  // A deformable and a rigid block thrown onto a fixed floor and onto each
  // other: contact with friction and contact damping, material damping.
  const mesh::RectBlock blocks[] = {
      {-1, -0.25, 4, 0.25, 16, 1, 0}, {0, 0, 1, 0.5, 4, 2, 1}, {0.6, 0.55, 0.8, 0.4, 4, 2, 2}};
  const auto mesh = mesh::rectangles(blocks, {"floor", "ice", "rigid"});
  auto s = make_setup({BodyKind::prescribed, BodyKind::deformable, BodyKind::rigid}, 1e8, 100);
  s.friction = 0.3;
  s.contact_damping = 1e8;
  auto start = [&] {
    Model2D m(mesh, s);
    m.set_body_velocity(1, 0.5, 0.0);
    m.set_body_velocity(2, -0.5, -2.0);
    return m;
  };
  // Stop at the first step after 1000 with active contacts (the blocks hop
  // and rock: contacts come and go).
  Model2D a = start();
  const double dt = 0.5 * a.step_limits().limit();
  int n = 0;
  while (n < 1000 || a.active_pairs() == 0) {
    a.step(dt);
    ++n;
  }
  const auto snap = a.snapshot();
  const int more = 1500;
  Model2D ref = start();
  for (int i = 0; i < n + more; ++i) ref.step(dt);
  Model2D b(mesh, s); // a fresh model: only the snapshot carries the state
  b.restore(snap);
  for (int i = 0; i < more; ++i) b.step(dt);
  const auto end_ref = ref.snapshot(), end_b = b.snapshot();
  EXPECT_TRUE(same_bits(end_b.x, end_ref.x, "x"));
  EXPECT_TRUE(same_bits(end_b.v, end_ref.v, "v"));
  EXPECT_TRUE(same_bits(end_b.rigid, end_ref.rigid, "rigid state"));
  EXPECT_EQ(b.steps(), ref.steps());
  EXPECT_EQ(b.time(), ref.time());
}

TEST(Mechanics2DRestart, RestingBlockWithStickSlipFrictionContinuesBitForBit) {
  // A deformable and a rigid block at rest on a 15 degree slope below the
  // friction angle (mu 0.3): the stick-slip springs hold them, so the
  // state that continues the run is mostly friction history. A fresh model
  // restored from the snapshot must reproduce the uninterrupted run bit for
  // bit; without the history it would not (checked: it slips at once).
  const double theta = 15 * pi / 180;
  const mesh::RectBlock blocks[] = {
      {0, -0.25, 4, 0.25, 16, 1, 0}, {0.5, 0, 1, 0.5, 4, 2, 1}, {2.5, 0, 1, 0.5, 4, 2, 2}};
  auto mesh = mesh::rectangles(blocks, {"slab", "ice", "rigid"});
  rotate(mesh, theta);
  auto s = make_setup({BodyKind::prescribed, BodyKind::deformable, BodyKind::rigid}, 1e9, 0);
  s.friction = 0.3;
  Model2D a(mesh, s);
  const double dt = 0.5 * a.step_limits().limit();
  a.set_mass_damping(2000);
  while (a.time() < 0.03) a.step(dt);
  a.set_mass_damping(0);
  for (int i = 0; i < 200; ++i) a.step(dt);
  const auto snap = a.snapshot();
  ASSERT_GT(snap.friction_pairs.size(), 10u) << "the blocks must rest on loaded springs";
  const std::int64_t n = a.steps();
  const int more = 1500;
  Model2D ref(mesh, s);
  ref.set_mass_damping(2000);
  while (ref.time() < 0.03) ref.step(dt);
  ref.set_mass_damping(0);
  while (ref.steps() < n + more) ref.step(dt);
  Model2D b(mesh, s);
  b.restore(snap);
  for (int i = 0; i < more; ++i) b.step(dt);
  const auto end_ref = ref.snapshot(), end_b = b.snapshot();
  EXPECT_TRUE(same_bits(end_b.x, end_ref.x, "x"));
  EXPECT_TRUE(same_bits(end_b.v, end_ref.v, "v"));
  EXPECT_TRUE(same_bits(end_b.rigid, end_ref.rigid, "rigid state"));
  EXPECT_TRUE(same_bits(end_b.friction_force, end_ref.friction_force, "friction history"));
  EXPECT_EQ(end_b.friction_pairs, end_ref.friction_pairs);
  // Without the history the restored blocks start unloaded and the run
  // departs from the reference: the test can fail.
  auto bare = snap;
  bare.friction_pairs.clear();
  bare.friction_force.clear();
  Model2D c(mesh, s);
  c.restore(bare);
  for (int i = 0; i < more; ++i) c.step(dt);
  EXPECT_FALSE(same_bits(c.snapshot().x, end_ref.x, "x"));
}

TEST(Mechanics2DRestart, ResumedSceneEndsBitForBitWithTheUninterruptedRun) {
  const test::TempDir tmp;
  std::ostringstream log;
  // Block A lands at about 0.1 s: stop at 0.12 s, in contact, and continue
  // to 0.16 s.
  const std::vector<std::string> common = {"output.history_interval=0.002"};
  auto with = [&](std::vector<std::string> v) {
    v.insert(v.end(), common.begin(), common.end());
    return v;
  };
  const auto whole = parse_drop(tmp / "whole", with({"time.duration=0.16"}));
  run_scene(whole, quiet(), log);
  const auto first = parse_drop(tmp / "parts", with({"time.duration=0.12"}));
  run_scene(first, quiet(), log);
  const auto cp1 = io::read_checkpoint(tmp / "parts" / "checkpoint.h5");
  const auto second = parse_drop(tmp / "parts", with({"time.duration=0.16"}));
  run_scene(second, resume_from(tmp / "parts" / "checkpoint.h5"), log);

  const auto a = io::read_checkpoint(tmp / "whole" / "checkpoint.h5");
  const auto b = io::read_checkpoint(tmp / "parts" / "checkpoint.h5");
  EXPECT_TRUE(same_bits(b.reals.at("x"), a.reals.at("x"), "x"));
  EXPECT_TRUE(same_bits(b.reals.at("v"), a.reals.at("v"), "v"));
  EXPECT_EQ(b.integers.at("steps"), a.integers.at("steps"));
  // The stop really was mid-run: the state moved on after it.
  EXPECT_NE(std::memcmp(cp1.reals.at("x").data(), a.reals.at("x").data(),
                        a.reals.at("x").size() * sizeof(double)),
            0);
  // The resumed part ran through contacts (block A hops on the floor after
  // landing at 0.1 s: contacts come and go; measured at 0.158 s).
  const auto h = test::read_history(tmp / "parts" / "history.csv");
  ASSERT_GT(h.num_rows(), 0u);
  const std::size_t contacts = h.index("contacts [-]");
  double most = 0;
  for (std::size_t i = 0; i < h.num_rows(); ++i)
    if (h.at(i, 0) > 0.12) most = std::max(most, h.at(i, contacts));
  EXPECT_GT(most, 0);
  // The resumed history continues the first part's: times increase.
  for (std::size_t i = 1; i < h.num_rows(); ++i) EXPECT_GT(h.at(i, 0), h.at(i - 1, 0));
}

TEST(Mechanics2DRestart, ResumedRestingSceneWithFrictionEndsBitForBit) {
  // scenes/incline_creep.toml under stick-slip friction (the default; the
  // scene itself picks the regularised law, for its creep): the
  // block settles and then rests on the 15 degree slope held by its
  // springs (mu 0.5). Stopped mid-rest and resumed from checkpoint.h5, it
  // must end bit for bit with the uninterrupted run: the friction history
  // goes through the checkpoint file.
  const test::TempDir tmp;
  std::ostringstream log;
  auto parse = [&](const std::string& dir, const std::string& duration) {
    return scene::load_scene(source_dir / "scenes" / "incline_creep.toml",
                             {cat("output.dir=\"", (tmp / dir).string(), "\""), "output.vtk=false",
                              "contact.friction_model=\"stick_slip\"", "time.dt=0",
                              "settle.max_duration=0.03", "output.history_interval=0.005",
                              "time.duration=" + duration});
  };
  run_scene(parse("whole", "0.04"), quiet(), log);
  run_scene(parse("parts", "0.02"), quiet(), log);
  const auto cp1 = io::read_checkpoint(tmp / "parts" / "checkpoint.h5");
  ASSERT_TRUE(cp1.integers.count("friction_pairs"));
  EXPECT_GT(cp1.integers.at("friction_pairs").size(), 10u) << "resting on loaded springs";
  run_scene(parse("parts", "0.04"), resume_from(tmp / "parts" / "checkpoint.h5"), log);
  const auto a = io::read_checkpoint(tmp / "whole" / "checkpoint.h5");
  const auto b = io::read_checkpoint(tmp / "parts" / "checkpoint.h5");
  EXPECT_TRUE(same_bits(b.reals.at("x"), a.reals.at("x"), "x"));
  EXPECT_TRUE(same_bits(b.reals.at("v"), a.reals.at("v"), "v"));
  EXPECT_TRUE(
      same_bits(b.reals.at("friction_force"), a.reals.at("friction_force"), "friction history"));
  EXPECT_EQ(b.integers.at("steps"), a.integers.at("steps"));
}

// --- energy balance -----------------------------------------------------------

TEST(Mechanics2DEnergy, DeformableBlockDroppedWithFrictionAndViscosityBalances) {
  // A 1 m x 0.5 m deformable block tilted by 20 degrees, its low corner 2 cm
  // above a fixed floor, thrown at (1, -1) m/s: it lands on the corner,
  // rotates onto its face and slides, so friction, material damping and
  // penalty energy all take part.
  const mesh::RectBlock blocks[] = {{-1, -0.25, 4, 0.25, 16, 1, 0}, {0, 0, 1, 0.5, 8, 4, 1}};
  auto mesh = mesh::rectangles(blocks, {"floor", "ice"});
  const double tilt = 20 * pi / 180;
  rotate(mesh, tilt, 0, 0, {1});
  // Lift it so that its lowest corner (the origin, rotated onto itself) is
  // 2 cm above the floor.
  {
    const auto nb = mesh.node_body();
    auto x = mesh.x();
    for (std::int32_t n = 0; n < mesh.num_nodes(); ++n)
      if (nb[n] == 1) x[3 * n + 1] += 0.02;
  }
  // eta: a damping ratio of about 0.1 in the smallest cell's highest mode.
  auto s = make_setup({BodyKind::prescribed, BodyKind::deformable}, 1e8, 3e3);
  s.friction = 0.3;
  // Stick-slip friction (the default): its slip dissipation is the
  // trapezoid work the leapfrog does, with no rate bound on the step. (The
  // regularised law needed v_reg = 0.1 m/s here to stay within its bound
  // dt < 2 m v_reg / (mu f_n) through the impact; at 1e-2 its residual at
  // safety 0.5 was 1.6%.)
  std::vector<double> worst;
  for (double safety : {0.5, 0.25, 0.125}) {
    Model2D m(mesh, s);
    m.set_body_velocity(1, 1.0, -1.0);
    const double dt = safety * m.step_limits().limit();
    double max_residual = 0, e_start = 0, y_max = -INFINITY, y_min = INFINITY, dissipated = 0;
    while (m.time() < 0.25) {
      m.request_energy();
      m.step(dt);
      const Energies& e = m.energies();
      if (m.steps() == 1) e_start = e.kinetic;
      max_residual = std::max(max_residual, std::abs(e.residual));
      dissipated = e.dissipated;
      const double y = centre(m, 1).y;
      y_max = std::max(y_max, y);
      y_min = std::min(y_min, y);
    }
    // Energy in play: the initial kinetic energy and the potential energy
    // released by the drop.
    const double in_play = e_start + 900 * 0.5 * g * (y_max - y_min);
    EXPECT_GT(dissipated, 0.2 * in_play) << "friction and damping must take a real part";
    worst.push_back(max_residual / in_play);
  }
  // The material damping power is taken at v(n-1/2), half a step off the
  // forces' work, so the balance is first order in dt (the penalty, elastic
  // and friction parts alone are second order or exact): halving dt at
  // least halves the residual, with a margin (0.6) for the contact onsets
  // (measured 0.052%, 0.025%, 0.012% at safety 0.5, 0.25, 0.125). Under the
  // regularised law the trend held only from 0.25 down, where its
  // step-dependent floor (ContactParams::dt_over_mass) is inactive.
  EXPECT_LT(worst[1], 0.6 * worst[0]);
  EXPECT_LT(worst[2], 0.6 * worst[1]);
  // 1% of the energy in play at the default safety (0.5) and below: what a
  // validation run must reach.
  EXPECT_LT(worst[0], 0.01);
  EXPECT_LT(worst[1], 0.01);
  RecordProperty("residual_fraction_0.5", cat(worst[0]));
  RecordProperty("residual_fraction_0.25", cat(worst[1]));
  RecordProperty("residual_fraction_0.125", cat(worst[2]));
}
