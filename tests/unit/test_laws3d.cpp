// Tests of the 3D body-pair contact law (rubble/contact/laws3d.h) against
// hand-computed values: the normal from the summed penalty force, Eq. 3.3
// damping and the no-tension clamp, the tangential spring turned with a
// pair that rotates rigidly, stick below mu N and slip at it with the energy
// identity, the dynamic model, the balance of force and moment, and the
// face-contact stiffness that sets k_t at first touch.

#include "rubble/common/random.h"
#include "rubble/contact/laws3d.h"
#include "rubble/rigid/rotation3d.h"
#include "tests/support3d/blocks3d.h"

#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstdio>
#include <string>

namespace {

using rubble::contact::BodyPairResult;
using rubble::contact::RigidMeshView;
using rubble::contact::law3d::body_pair_law;
using rubble::contact::law3d::BodyMotion;
using rubble::contact::law3d::FrictionModel;
using rubble::contact::law3d::history_width;
using rubble::contact::law3d::PairLawParams;
using rubble::contact::law3d::PairLawResult;
using rubble::contact::law3d::Vec3;
using Row = std::array<double, history_width>;

std::string sci(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.3e", v);
  return buf;
}

double norm(const Vec3& v) {
  return std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
}
Vec3 cross(const Vec3& a, const Vec3& b) {
  return {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
}
double dot(const Vec3& a, const Vec3& b) {
  return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}
Vec3 mat_vec(const std::array<double, 9>& r, const Vec3& v) {
  return {r[0] * v[0] + r[1] * v[1] + r[2] * v[2], r[3] * v[0] + r[4] * v[1] + r[5] * v[2],
          r[6] * v[0] + r[7] * v[1] + r[8] * v[2]};
}

/// A pair's penalty result by hand: force on A, point, overlap volume,
/// energy; the penalty's torques as if it acted at the point.
BodyPairResult penalty(const Vec3& force, const Vec3& point, double volume, const Vec3& ca,
                       const Vec3& cb, double energy = 0) {
  BodyPairResult p;
  const Vec3 ra = {point[0] - ca[0], point[1] - ca[1], point[2] - ca[2]};
  const Vec3 rb = {point[0] - cb[0], point[1] - cb[1], point[2] - cb[2]};
  const Vec3 ta = cross(ra, force), tb = cross(rb, force);
  for (int d = 0; d < 3; ++d) {
    p.force[d] = force[d];
    p.point[d] = point[d];
    p.torque_a[d] = ta[d];
    p.torque_b[d] = -tb[d];
  }
  p.volume = volume;
  p.energy = energy;
  p.phi_area = 1;
  p.units = 1;
  return p;
}

// Head-on: A above B along z, the penalty 5 kN on A along +z, overlap
// volume 1e-3 m^3, damping c = 1e6 N s/m^4 (c V = 1e3 N s/m).
struct HeadOn {
  Vec3 ca = {0, 0, 1.5}, cb = {0, 0, 0.5}, x = {0.1, 0, 1};
  PairLawParams p{.damping = 1e6, .friction = 0, .model = FrictionModel::dynamic, .dt = 1e-3};
  PairLawResult at(double vz_a, double vz_b, const Vec3& f = {0, 0, 5000}) const {
    const BodyPairResult pen = penalty(f, x, 1e-3, ca, cb);
    BodyMotion a{ca, {0, 0, vz_a}, {0, 0, 0}}, b{cb, {0, 0, vz_b}, {0, 0, 0}};
    return body_pair_law(pen, a, b, p, {});
  }
};

TEST(ContactLaws3D, HeadOnNormalDampingAndNoTension) {
  const HeadOn h;
  // Approaching at 2 m/s: v_n = -2, F_d = -c V v_n = +2000 N (pushes),
  // N = 7000 N, dissipating c V v_n^2 = 4000 W.
  {
    const PairLawResult r = h.at(-1, 1);
    EXPECT_TRUE(r.active);
    EXPECT_EQ(r.normal[0], 0.0);
    EXPECT_EQ(r.normal[1], 0.0);
    EXPECT_EQ(r.normal[2], 1.0);
    EXPECT_DOUBLE_EQ(r.v_n, -2.0);
    EXPECT_DOUBLE_EQ(r.damping_normal, 2000.0);
    EXPECT_DOUBLE_EQ(r.normal_force, 7000.0);
    EXPECT_FALSE(r.clamped);
    EXPECT_DOUBLE_EQ(r.force_a[2], 7000.0);
    EXPECT_DOUBLE_EQ(r.damping_power, 4000.0);
    // The damping's moment at x_c: (x_c - c_A) x (0, 0, F_d) = (0, -0.1 F_d, 0).
    EXPECT_DOUBLE_EQ(r.torque_a[1], -0.1 * 5000 - 0.1 * 2000);
  }
  // Separating slowly (v_n = +2): F_d = -2000 N, N = 3000 N, no clamp.
  {
    const PairLawResult r = h.at(1, -1);
    EXPECT_DOUBLE_EQ(r.damping_normal, -2000.0);
    EXPECT_DOUBLE_EQ(r.normal_force, 3000.0);
    EXPECT_FALSE(r.clamped);
    EXPECT_DOUBLE_EQ(r.damping_power, 4000.0);
  }
  // Separating fast (v_n = +20): -c V v_n = -20000 N would pull; the
  // damping is clamped to cancel the penalty exactly: N = 0, no force, no
  // moment, the dissipation |F_p| v_n = 1e5 W.
  {
    const PairLawResult r = h.at(10, -10);
    EXPECT_TRUE(r.clamped);
    EXPECT_EQ(r.damping_normal, -5000.0);
    EXPECT_EQ(r.normal_force, 0.0);
    for (int d = 0; d < 3; ++d) {
      EXPECT_EQ(r.force_a[d], 0.0);
      EXPECT_EQ(r.torque_a[d], 0.0);
      EXPECT_EQ(r.torque_b[d], 0.0);
    }
    EXPECT_DOUBLE_EQ(r.damping_power, 1e5);
  }
  // The normal is the unit vector of the penalty force, whatever its
  // direction: (3, 0, 4) kN gives n = (0.6, 0, 0.8); clamped, the total
  // force along n is zero (never a pull).
  {
    const PairLawResult r = h.at(10, -10, {3000, 0, 4000});
    EXPECT_DOUBLE_EQ(r.normal[0], 0.6);
    EXPECT_DOUBLE_EQ(r.normal[2], 0.8);
    EXPECT_DOUBLE_EQ(r.penalty_normal, 5000.0);
    EXPECT_TRUE(r.clamped);
    EXPECT_NEAR(r.force_a[0], 0.0, 1e-12 * 5000);
    EXPECT_NEAR(r.force_a[2], 0.0, 1e-12 * 5000);
  }
  // No penalty force: no contact, nothing.
  {
    const PairLawResult r = h.at(-1, 1, {0, 0, 0});
    EXPECT_FALSE(r.active);
    EXPECT_EQ(r.normal_force, 0.0);
    EXPECT_EQ(r.force_a[2], 0.0);
  }
}

TEST(ContactLaws3D, RealFacePairNormalPointAndBalance) {
  // Cube A on cube B, pressed by 1 cm and offset sideways by 0.3 m: the
  // normal is close to +z (the meshes' splits are not symmetric), the point
  // inside the 0.7 x 1 overlap slab, and with damping and friction the
  // loads balance: F_B = -F_A, tau_A + tau_B + (c_A - c_B) x F_A = 0.
  rubble::test3d::Block b = rubble::test3d::cuboid(1, 1, 1, 6);
  rubble::test3d::Block a = rubble::test3d::cuboid(1, 1, 1, 5);
  const double d = 0.01;
  rubble::test3d::move(a, {1, 0, 0, 0, 1, 0, 0, 0, 1}, {0.3, 0, 1 - d});
  const RigidMeshView va{a.nodes, a.surface, a.tets, {0.8, 0.5, 1.5 - d}};
  const RigidMeshView vb{b.nodes, b.surface, b.tets, {0.5, 0.5, 0.5}};
  const BodyPairResult pen =
      rubble::contact::body_pair_contact(va, vb, std::array<double, 3>{0.65, 0.5, 1}, 1e6);
  const BodyMotion ma{va.centre, {0.02, -0.01, -0.1}, {0.3, -0.2, 0.1}};
  const BodyMotion mb{vb.centre, {0, 0.01, 0.05}, {-0.1, 0.2, 0.4}};
  const PairLawParams p{.damping = 1e7,
                        .friction = 0.5,
                        .model = FrictionModel::stick_slip,
                        .kt_ratio = 1,
                        .face_stiffness = 1e7,
                        .dt = 1e-3};
  Row row{};
  PairLawResult r;
  for (int step = 0; step < 3; ++step) r = body_pair_law(pen, ma, mb, p, row);
  ASSERT_TRUE(r.active);
  EXPECT_GT(r.normal[2], 0.99);
  EXPECT_GT(r.point[0], 0.3);
  EXPECT_LT(r.point[0], 1.0);
  EXPECT_NEAR(r.point[2], 1 - d / 2, d);
  EXPECT_GT(norm(r.friction), 0.0);
  EXPECT_NEAR(dot(r.friction, r.normal), 0.0, 1e-12 * norm(r.friction));
  const Vec3 dc = {va.centre[0] - vb.centre[0], va.centre[1] - vb.centre[1],
                   va.centre[2] - vb.centre[2]};
  const Vec3 m = cross(dc, r.force_a);
  const double scale = norm(r.force_a);
  for (int k = 0; k < 3; ++k) EXPECT_NEAR(r.torque_a[k] + r.torque_b[k] + m[k], 0.0, 1e-13 * scale);
  RecordProperty("normal_z", sci(r.normal[2]));
}

TEST(ContactLaws3D, RotationsOfTheSpring) {
  using rubble::contact::law3d::minimal_rotation;
  using rubble::contact::law3d::twist_angle;
  // The minimal rotation from x to y is the quarter turn about z.
  Vec3 v = {1, 0, 0};
  ASSERT_TRUE(minimal_rotation(v, {1, 0, 0}, {0, 1, 0}));
  EXPECT_NEAR(v[0], 0, 1e-16);
  EXPECT_NEAR(v[1], 1, 1e-16);
  v = {0, 1, 0};
  ASSERT_TRUE(minimal_rotation(v, {1, 0, 0}, {0, 1, 0}));
  EXPECT_NEAR(v[0], -1, 1e-16);
  EXPECT_NEAR(v[1], 0, 1e-16);
  v = {0, 0, 2};
  ASSERT_TRUE(minimal_rotation(v, {1, 0, 0}, {0, 1, 0}));
  EXPECT_EQ(v[2], 2.0);
  // Opposite normals: refused.
  v = {0, 1, 0};
  EXPECT_FALSE(minimal_rotation(v, {1, 0, 0}, {-1, 0, 0}));
  // The twist about n of a spin along n is |omega| dt; across n it is 0;
  // at 60 degrees to n, 2 atan(tan(|w| dt / 2) cos 60).
  EXPECT_NEAR(twist_angle({0, 0, 3}, {0, 0, 1}, 0.1), 0.3, 1e-16);
  EXPECT_EQ(twist_angle({3, 0, 0}, {0, 0, 1}, 0.1), 0.0);
  EXPECT_EQ(twist_angle({0, 0, 0}, {0, 0, 1}, 0.1), 0.0);
  const double s3 = std::sqrt(3.0);
  EXPECT_NEAR(twist_angle({1.5 * s3, 0, 1.5}, {0, 0, 1}, 0.1), 2 * std::atan(std::tan(0.15) * 0.5),
              1e-16);
}

TEST(ContactLaws3D, SpringTurnsWithAPairRotatingRigidly) {
  // Both bodies spin at omega = 2 rad/s about an axis w (not along n, not
  // across it) through a point p, so the pair turns rigidly: v_r = 0 at x_c
  // and the normal turns by exp(omega dt) each step. A spring loaded to
  // half the cap must keep its magnitude and turn with the pair: after 100
  // steps of 0.02 rad (2 rad in all) it equals R(2 rad) f_0. Twist then
  // swing is the exact swing-twist split of exp(omega dt), so the error is
  // round-off, 1e-13 relative allowed (100 steps of a few ulps).
  const Vec3 w = [] {
    const Vec3 u = {1, 2, 3};
    const double l = norm(u);
    return Vec3{u[0] / l, u[1] / l, u[2] / l};
  }();
  const double omega = 2, dt = 0.01;
  const Vec3 p0 = {0.3, -0.2, 0.5};
  const Vec3 ca0 = {0, 0, 1.5}, cb0 = {0.1, 0, 0.4}, x0 = {0.05, 0.02, 1.0};
  const Vec3 n0 = [] {
    const Vec3 u = {0.1, -0.2, 1};
    const double l = norm(u);
    return Vec3{u[0] / l, u[1] / l, u[2] / l};
  }();
  const double fn = 1000, mu = 0.5, kt = 1e5;
  // f_0: tangential, |f_0| = mu N / 2.
  Vec3 f0 = cross(n0, {1, 0, 0});
  const double l0 = norm(f0);
  for (double& c : f0) c *= 0.5 * mu * fn / l0;
  Row row = {f0[0], f0[1], f0[2], kt, n0[0], n0[1], n0[2]};
  const PairLawParams p{.damping = 0,
                        .friction = mu,
                        .model = FrictionModel::stick_slip,
                        .kt_ratio = 1,
                        .face_stiffness = 123, // not used: k_t is the row's
                        .dt = dt};
  auto place = [&](const std::array<double, 9>& r, const Vec3& x) {
    const Vec3 y = mat_vec(r, {x[0] - p0[0], x[1] - p0[1], x[2] - p0[2]});
    return Vec3{y[0] + p0[0], y[1] + p0[1], y[2] + p0[2]};
  };
  const Vec3 spin = {omega * w[0], omega * w[1], omega * w[2]};
  double worst_mag = 0, worst_dir = 0, twist_total = 0;
  PairLawResult r;
  const int steps = 100;
  for (int k = 1; k <= steps; ++k) {
    const auto rk = rubble::rigid::rotation_matrix(
        rubble::rigid::quat_from_axis_angle({w[0], w[1], w[2]}, omega * dt * k));
    const Vec3 ca = place(rk, ca0), cb = place(rk, cb0), x = place(rk, x0), n = mat_vec(rk, n0);
    const Vec3 va = cross(spin, {ca[0] - p0[0], ca[1] - p0[1], ca[2] - p0[2]});
    const Vec3 vb = cross(spin, {cb[0] - p0[0], cb[1] - p0[1], cb[2] - p0[2]});
    const BodyPairResult pen = penalty({fn * n[0], fn * n[1], fn * n[2]}, x, 1e-4, ca, cb);
    r = body_pair_law(pen, {ca, va, spin}, {cb, vb, spin}, p, row);
    const Vec3 expect = mat_vec(rk, f0);
    const Vec3 err = {r.friction[0] - expect[0], r.friction[1] - expect[1],
                      r.friction[2] - expect[2]};
    worst_mag = std::max(worst_mag, std::abs(norm(r.friction) - norm(f0)) / norm(f0));
    worst_dir = std::max(worst_dir, norm(err) / norm(f0));
    EXPECT_FALSE(r.slipping);
    twist_total += omega * dot(w, n) * dt;
  }
  EXPECT_LT(norm(r.v_rel), 1e-14);
  EXPECT_LT(worst_mag, 1e-13);
  EXPECT_LT(worst_dir, 1e-13);
  EXPECT_NEAR(r.slip, 0.0, 1e-20);
  EXPECT_NEAR(r.spring_energy, dot(f0, f0) / (2 * kt), 1e-13 * dot(f0, f0) / (2 * kt));
  RecordProperty("magnitude_error", sci(worst_mag));
  RecordProperty("direction_error", sci(worst_dir));
  // Without the twist (the minimal rotation alone, as a project-and-turn
  // scheme would do) the spring would lag the pair by omega (w . n) t about n.
  RecordProperty("twist_turned_rad", sci(twist_total));
  EXPECT_GT(twist_total, 1.0);
}

TEST(ContactLaws3D, StickBelowTheCapSlipAtItWithTheEnergyIdentity) {
  // A static normal load N = 1000 N along z, A sliding over B at
  // v_t = (0.01, 0, 0) m/s, k_t = 1 x k_face = 1e6 N/m, dt = 1e-3 s: each
  // step adds -k_t v_t dt = -10 N. With mu = 0.505 the cap is 505 N: 50
  // steps stick (f = -10 k N, no slip); step 51 slips to -505 N,
  // dissipating (trial - f) . (f_old + f) / (2 k_t) = (-5)(-1005) / 2e6 =
  // 2.5125e-3 J, every later step (-10)(-1010) / 2e6 = 5.05e-3 J, the work
  // of 505 N over 1e-5 m. Over the run the work done on the spring equals
  // its energy plus the slip (to 1e-12 relative).
  const Vec3 ca = {0, 0, 1}, cb = {0, 0, -1}, x = {0, 0, 0};
  const BodyPairResult pen = penalty({0, 0, 1000}, x, 1e-4, ca, cb, 7.0);
  const PairLawParams p{.damping = 0,
                        .friction = 0.505,
                        .model = FrictionModel::stick_slip,
                        .kt_ratio = 1,
                        .face_stiffness = 1e6,
                        .dt = 1e-3};
  Row row{};
  const BodyMotion a{ca, {0.01, 0, 0}, {0, 0, 0}}, b{cb, {0, 0, 0}, {0, 0, 0}};
  double work = 0, slip = 0;
  Vec3 f_prev{};
  for (int k = 1; k <= 80; ++k) {
    const PairLawResult r = body_pair_law(pen, a, b, p, row);
    EXPECT_EQ(r.k_t, 1e6);
    EXPECT_EQ(r.penalty_energy, 7.0);
    work += -0.5 * (f_prev[0] + r.friction[0]) * 0.01 * 1e-3;
    slip += r.slip;
    f_prev = r.friction;
    if (k <= 50) {
      EXPECT_FALSE(r.slipping) << k;
      EXPECT_NEAR(r.friction[0], -10.0 * k, 1e-9) << k;
      EXPECT_EQ(r.slip, 0.0) << k;
    } else {
      EXPECT_TRUE(r.slipping) << k;
      EXPECT_NEAR(r.friction[0], -505.0, 1e-12) << k;
      EXPECT_NEAR(r.slip, k == 51 ? 2.5125e-3 : 5.05e-3, 1e-14) << k;
      EXPECT_NEAR(r.friction_power, k == 51 ? 2.5125 : 5.05, 1e-11) << k;
    }
    EXPECT_EQ(r.friction[1], 0.0);
    EXPECT_EQ(r.friction[2], 0.0);
    EXPECT_NEAR(r.spring_energy, r.friction[0] * r.friction[0] / 2e6, 1e-15);
    EXPECT_NEAR(work, r.spring_energy + slip, 1e-12 * work) << k;
  }
  EXPECT_EQ(row[3], 1e6);
  // k_t was fixed at first touch: a later k_face does not change it.
  PairLawParams p2 = p;
  p2.face_stiffness = 3e6;
  EXPECT_EQ(body_pair_law(pen, a, b, p2, row).k_t, 1e6);
  // The sliding turns to +y: the spring stays at the cap, radially, and
  // turns towards -y.
  const BodyMotion a2{ca, {0, 0.01, 0}, {0, 0, 0}};
  PairLawResult r;
  for (int k = 0; k < 400; ++k) r = body_pair_law(pen, a2, b, p, row);
  EXPECT_NEAR(norm(r.friction), 505.0, 1e-9);
  EXPECT_NEAR(r.friction[1] / 505.0, -1.0, 1e-6);
  // The contact ends (no penalty force): the row returns to zeros, the
  // spring's energy 505^2 / 2e6 = 0.1275125 J counted as slip; the next
  // touch takes the new k_face.
  const BodyPairResult none = penalty({0, 0, 0}, x, 0, ca, cb);
  const PairLawResult end = body_pair_law(none, a, b, p2, row);
  EXPECT_FALSE(end.active);
  EXPECT_NEAR(end.slip, 0.1275125, 1e-12);
  for (double v : row) EXPECT_EQ(v, 0.0);
  EXPECT_EQ(body_pair_law(pen, a, b, p2, row).k_t, 3e6);
}

TEST(ContactLaws3D, DynamicFrictionIsEq35WithoutHistory) {
  // f_t = -mu N v_t / |v_t| at x_c: with N = 1000 N (no damping), mu = 0.4
  // and v_t = (0.3, -0.4, 0) m/s, f = 400 (-0.6, 0.8, 0) N, dissipating
  // mu N |v_t| = 200 W; the row is neither read nor written. v_t = 0: no
  // friction (the zero guard).
  const Vec3 ca = {0, 0, 1}, cb = {0, 0, -1}, x = {0, 0, 0};
  const BodyPairResult pen = penalty({0, 0, 1000}, x, 1e-4, ca, cb);
  const PairLawParams p{.friction = 0.4, .model = FrictionModel::dynamic, .dt = 1e-3};
  Row row = {1, 2, 3, 4, 5, 6, 7};
  const PairLawResult r =
      body_pair_law(pen, {ca, {0.3, -0.4, -0.1}, {0, 0, 0}}, {cb, {}, {}}, p, row);
  EXPECT_DOUBLE_EQ(r.friction[0], -240.0);
  EXPECT_DOUBLE_EQ(r.friction[1], 320.0);
  EXPECT_EQ(r.friction[2], 0.0);
  EXPECT_DOUBLE_EQ(r.friction_power, 200.0);
  EXPECT_EQ(r.spring_energy, 0.0);
  EXPECT_EQ(row[0], 1.0);
  EXPECT_EQ(row[6], 7.0);
  // Spin of A about z at x_c (1 m below its centre) adds nothing tangential
  // there; a spin about x moves x_c along y: omega x (x_c - c_A) =
  // (1, 0, 0) x (0, 0, -1) = (0, 1, 0).
  const PairLawResult s = body_pair_law(pen, {ca, {0, 0, 0}, {1, 0, 0}}, {cb, {}, {}}, p, {});
  EXPECT_DOUBLE_EQ(s.v_t[1], 1.0);
  EXPECT_DOUBLE_EQ(s.friction[1], -400.0);
  const PairLawResult z = body_pair_law(pen, {ca, {0, 0, -0.2}, {0, 0, 5}}, {cb, {}, {}}, p, {});
  EXPECT_EQ(z.friction[0], 0.0);
  EXPECT_EQ(z.friction[1], 0.0);
  EXPECT_EQ(z.friction_power, 0.0);
}

TEST(ContactLaws3D, ForcesAndMomentsBalanceOnRandomPairs) {
  // Damping and friction act at x_c with the reaction at the same point,
  // the penalty unit by unit: F_B = -F_A (by construction) and tau_A +
  // tau_B + (c_A - c_B) x F_A = 0 to round-off (1e-13 of the forces
  // involved, |F_p| + |F|, times the lever arms' scale, up to 4 m; a
  // clamped pair has F about 0 with penalty moments of |F_p|).
  rubble::Random rng(7);
  for (int n = 0; n < 50; ++n) {
    const Vec3 ca = {rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-1, 1)};
    const Vec3 cb = {rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-1, 1)};
    const Vec3 x = {rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-1, 1)};
    const Vec3 f = {rng.normal(0, 1e3), rng.normal(0, 1e3), rng.normal(0, 1e3)};
    const BodyPairResult pen = penalty(f, x, rng.uniform(0, 1e-3), ca, cb);
    const BodyMotion a{
        ca, {rng.normal(), rng.normal(), rng.normal()}, {rng.normal(), rng.normal(), rng.normal()}};
    const BodyMotion b{
        cb, {rng.normal(), rng.normal(), rng.normal()}, {rng.normal(), rng.normal(), rng.normal()}};
    const PairLawParams p{.damping = 1e6,
                          .friction = 0.6,
                          .model = n % 2 ? FrictionModel::dynamic : FrictionModel::stick_slip,
                          .kt_ratio = 0.8,
                          .face_stiffness = 1e6,
                          .dt = 1e-3};
    Row row{};
    const PairLawResult r = body_pair_law(pen, a, b, p, row);
    EXPECT_GE(r.normal_force, 0.0);
    EXPECT_GE(dot(r.force_a, r.normal), -1e-12 * norm(f));
    EXPECT_LE(norm(r.friction), 0.6 * r.normal_force * (1 + 1e-14));
    EXPECT_GE(r.damping_power, 0.0);
    const Vec3 m = cross({ca[0] - cb[0], ca[1] - cb[1], ca[2] - cb[2]}, r.force_a);
    for (int k = 0; k < 3; ++k)
      EXPECT_NEAR(r.torque_a[k] + r.torque_b[k] + m[k], 0.0,
                  1e-13 * 4 * (norm(f) + norm(r.force_a)));
  }
}

TEST(ContactLaws3D, FaceContactStiffnessSetsTheTangentialStiffness) {
  // A 1 x 0.6 x 0.2 m cuboid split into 6 tetrahedra: each surface
  // triangle's tetrahedron has its fourth vertex at the opposite corner, so
  // its height is the block's extent across that face. Largest face 0.6
  // m^2 (z faces), their height 0.2 m: mean 1/h = 5 /m; the surface mean of
  // h = (0.12 x 1 + 0.2 x 0.6 + 0.6 x 0.2) / 0.92 m. Two such blocks:
  // k_face = 4 s (5 + 5) 0.6 = 24 s.
  const rubble::test3d::Block blk = rubble::test3d::cuboid(1, 0.6, 0.2, 6);
  const RigidMeshView v{blk.nodes, blk.surface, blk.tets, {0.5, 0.3, 0.1}};
  const auto sc = rubble::contact::block_face_scale(v);
  EXPECT_EQ(sc.faces, 6);
  EXPECT_NEAR(sc.largest_face_area, 0.6, 1e-15);
  EXPECT_NEAR(sc.face_inverse_height, 5.0, 1e-13);
  EXPECT_NEAR(sc.mean_height, 0.36 / 0.92, 1e-15);
  const double s = 1e6;
  EXPECT_NEAR(rubble::contact::law3d::face_contact_stiffness(s, sc, sc), 24 * s, 1e-9 * s);
  // Against the kernel: the two blocks pressed face on face by d = 1e-4 m
  // carry |F_p| = k_face d less O(d / h) in strips along the faces' edges
  // (the bound of the potential's face-contact test, 20 d / h).
  rubble::test3d::Block top = rubble::test3d::cuboid(1, 0.6, 0.2, 5);
  const double d = 1e-4;
  rubble::test3d::move(top, {1, 0, 0, 0, 1, 0, 0, 0, 1}, {0, 0, 0.2 - d});
  const RigidMeshView vt{top.nodes, top.surface, top.tets, {0.5, 0.3, 0.3 - d}};
  const auto st = rubble::contact::block_face_scale(vt);
  EXPECT_NEAR(st.face_inverse_height, 5.0, 1e-13);
  const BodyPairResult pen =
      rubble::contact::body_pair_contact(vt, v, std::array<double, 3>{0.5, 0.3, 0.2}, s);
  const double kf = rubble::contact::law3d::face_contact_stiffness(s, st, sc);
  const double ratio = pen.force[2] / (kf * d);
  EXPECT_LE(ratio, 1.0 + 1e-9);
  EXPECT_GT(ratio, 1.0 - 20 * d / 0.2);
  RecordProperty("force_over_kface_d", sci(ratio));
  // A first touch stores k_t = kt_ratio k_face in the row.
  const PairLawParams p{.friction = 0.5,
                        .model = FrictionModel::stick_slip,
                        .kt_ratio = 0.5,
                        .face_stiffness = kf,
                        .dt = 1e-4};
  Row row{};
  const PairLawResult r = body_pair_law(pen, {vt.centre, {}, {}}, {v.centre, {}, {}}, p, row);
  EXPECT_EQ(r.k_t, 0.5 * kf);
  EXPECT_EQ(row[3], 0.5 * kf);
  EXPECT_DOUBLE_EQ(row[6], r.normal[2]);
}

} // namespace
