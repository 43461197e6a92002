#pragma once
// The contact laws of the 3D DEM at the level of a body pair (issue 22;
// thesis section 3.2, Eq. 3.3-3.5; formulas and choices in
// docs/theory/contact3d.md, "The contact law of a body pair"). For convex
// blocks a contact is a pair of bodies A and B; potential3d.h sums its
// penalty over both orderings into a BodyPairResult, from which:
//
//   normal   n = F_p / |F_p|, F_p the summed penalty force on A (n points
//            from B into A: the penalty pushes A along +n);
//   point    x_c = the phi-weighted centroid of all clipped pieces
//            (BodyPairResult::point), where damping and friction act;
//   velocity v_r = (v_A + w_A x (x_c - c_A)) - (v_B + w_B x (x_c - c_B)),
//            v_n = v_r . n (< 0: approaching), v_t = v_r - v_n n;
//   damping  (Eq. 3.3) F_d = -c V v_n along n on A, V the pair's overlap
//            volume: it resists approach and separation;
//   no tension (the lost Eq. 3.4) the normal force on A, |F_p| + F_d, never
//            pulls: the damping part alone is clamped, F_d >= -|F_p|, so
//            N = |F_p| + F_d >= 0;
//   friction one tangential spring f (a 3-vector, the force on A) per body
//            pair, in three moves per step:
//            1. twist: f turned about the old normal n_0 by the twist of the
//               mean spin w = (w_A + w_B) / 2 over the step,
//                 psi = 2 atan2(sin(|w| dt / 2) (w / |w|) . n_0, cos(|w| dt / 2)),
//               the twist part of the rotation exp(w dt) about n_0 (its
//               swing-twist decomposition);
//            2. swing: the minimal rotation taking n_0 to n (Rodrigues, axis
//               n_0 x n), R v = (n_0 . n) v + (n_0 x n) x v + ((n_0 x n) . v)
//               (n_0 x n) / (1 + n_0 . n); a pair turning rigidly by exp(w dt)
//               turns f by exactly that rotation (twist then swing is it),
//               so its magnitude and its direction in the pair are kept;
//            3. increment and cap: trial = f - k_t v_t dt, f = trial capped
//               at mu N (radially), the slip dissipating
//                 (trial - f) . (f_turned + f) / (2 k_t) >= 0
//               (the 2D law's identity: the trapezoid force's work on the
//               increment less the change of the spring's energy), and the
//               spring holding |f|^2 / (2 k_t), a state function because
//               k_t is fixed at first touch;
//            or, friction_model "dynamic", the thesis's Eq. 3.5 without
//            history: f = -mu N v_t / |v_t| (zero when v_t = 0), dissipating
//            mu N |v_t| per second;
//   loads    on A the force F = F_p + F_d n + f, on B -F; the torques are the
//            penalty's own (each unit at its point) plus (x_c - c) x
//            (F_d n + f) on A and its reaction at the same point on B.
//
// k_t: the tangential stiffness is kt_ratio (a key, default 1) times the
// pair's face-contact normal stiffness k_face [N/m], the normal stiffness of
// the two blocks pressed on their largest faces (face_contact_stiffness,
// from block_face_scale in potential3d.h): 4 s (1/h_A + 1/h_B) min(A_A,
// A_B). It is fixed when the contact starts and kept in the pair's history
// row for the contact's life. (The live contact area is no choice: at first
// touch the overlap grows from zero, so a k_t from it would be about zero
// for ever after.)
//
// History: the stick-slip model keeps history_width = 7 numbers per body
// pair (a FrictionHistory row, in the broad phase's pair order):
//   f_x f_y f_z  the spring force on A [N] (tangential to the stored normal),
//   k_t          its stiffness [N/m], 0 while the pair has not touched,
//   n_x n_y n_z  the normal of the step that wrote the row,
// the old normal being needed to turn f (it is not recoverable from f). A
// pair whose penalty force vanishes has ended its contact: its row returns
// to zeros, the spring's energy counted as slip, and its next touch is a
// first touch. The dynamic model neither reads nor writes a row.
//
// Units: forces N, torques N m, velocities m/s, angular velocities rad/s,
// damping c N s/m^4 (Eq. 3.3: c V v is a force, V in m^3), stiffness N/m,
// energies J, powers W. Pure, inline, allocation-free.

#include "rubble/contact/potential3d.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <span>

namespace rubble::contact::law3d {

using Vec3 = std::array<double, 3>;

/// Numbers per body pair in the stick-slip history (see the header comment).
inline constexpr int history_width = 7;

enum class FrictionModel {
  stick_slip, ///< the tangential spring with history (default)
  dynamic,    ///< Eq. 3.5: -mu N v_t / |v_t|, no history
};

/// Rigid motion of one body at the time of the law.
struct BodyMotion {
  Vec3 centre{};   ///< centre of mass (torques are taken about it) [m]
  Vec3 velocity{}; ///< of the centre [m/s]
  Vec3 omega{};    ///< angular velocity, world components [rad/s]
};

struct PairLawParams {
  double damping = 0;  ///< c of Eq. 3.3 [N s/m^4]
  double friction = 0; ///< mu [-]
  FrictionModel model = FrictionModel::stick_slip;
  double kt_ratio = 1;       ///< k_t / k_face at first touch [-]
  double face_stiffness = 0; ///< k_face of the pair [N/m] (face_contact_stiffness)
  double dt = 0;             ///< time step [s]
};

/// The pair's loads and energies.
struct PairLawResult {
  bool active = false;       ///< penalty force non-zero (the pair is in contact)
  Vec3 normal{};             ///< n [-]
  Vec3 point{};              ///< x_c [m]
  Vec3 v_rel{};              ///< v_r at x_c [m/s]
  double v_n = 0;            ///< v_r . n [m/s]
  Vec3 v_t{};                ///< v_r - v_n n [m/s]
  double penalty_normal = 0; ///< |F_p| [N]
  double damping_normal = 0; ///< F_d after the clamp [N] (>= -|F_p|)
  bool clamped = false;      ///< the no-tension rule limited F_d
  double normal_force = 0;   ///< N = |F_p| + F_d >= 0 [N]
  Vec3 friction{};           ///< tangential force on A [N]
  bool slipping = false;     ///< the spring reached mu N (stick-slip) or v_t != 0 (dynamic)
  double k_t = 0;            ///< tangential stiffness in use [N/m]
  Vec3 force_a{};            ///< total force on A [N]; B takes -force_a
  Vec3 torque_a{};           ///< on A about c_A [N m]
  Vec3 torque_b{};           ///< on B about c_B [N m]
  double penalty_energy = 0; ///< E_AB of potential3d [J]
  double spring_energy = 0;  ///< |f|^2 / (2 k_t) [J]
  double damping_power = 0;  ///< -F_d v_n >= 0 [W]
  double slip = 0;           ///< friction dissipation over the step [J]
  double friction_power = 0; ///< slip / dt (stick-slip), mu N |v_t| (dynamic) [W]
};

namespace detail {

inline Vec3 cross(const Vec3& a, const Vec3& b) {
  return {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
}
inline double dot(const Vec3& a, const Vec3& b) {
  return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}

} // namespace detail

/// Face-contact normal stiffness [N/m] of a pair of blocks pressed on their
/// largest faces under penalty s [Pa]: 4 s (1/h_A + 1/h_B) min(A_A, A_B),
/// 1/h the area-weighted mean inverse height of each largest face's
/// surface tetrahedra (the two potentials act in parallel), A the face areas.
inline double face_contact_stiffness(double penalty, const BlockFaceScale& a,
                                     const BlockFaceScale& b) {
  return 4 * penalty * (a.face_inverse_height + b.face_inverse_height) *
         std::min(a.largest_face_area, b.largest_face_area);
}

/// The normal stiffness [N/m] a live contact brings to the step bound:
/// min(k_face, F^2 / E), F = |F_p| [N] its penalty force and E [J] its
/// penalty energy. Under the potential's pressure, proportional to the
/// depth, a contact whose force grows as F = c d^p from its first touch (a
/// face p = 1, an edge p = 2, a corner p = 3) has E = F d / (p + 1), so
/// F^2 / E = (1 + 1/p) dF/dd: above the contact's tangent stiffness by 4/3
/// to 2, where k_face (the face contact's) counts a corner or a sliver of a
/// face as a whole face (docs/theory/boundaries3d.md#the-step-bound).
/// k_face without a positive energy.
inline double live_normal_stiffness(double k_face, double force, double energy) {
  if (!(energy > 0)) return k_face;
  return std::min(k_face, force * force / energy);
}

/// v turned by the minimal rotation taking the unit vector n0 to the unit
/// vector n1 (Rodrigues about n0 x n1). False (v untouched) when n1 is
/// within 1e-8 of -n0 in 1 + n0 . n1, where the rotation is undefined.
inline bool minimal_rotation(Vec3& v, const Vec3& n0, const Vec3& n1) {
  const double c = detail::dot(n0, n1);
  if (!(1 + c > 1e-8)) return false;
  const Vec3 a = detail::cross(n0, n1);
  const Vec3 axv = detail::cross(a, v);
  const double s = detail::dot(a, v) / (1 + c);
  for (int d = 0; d < 3; ++d) v[d] = c * v[d] + axv[d] + s * a[d];
  return true;
}

/// The twist about the unit vector n of the rotation exp(omega dt) [rad]:
/// 2 atan2(sin(|omega| dt / 2) (omega / |omega|) . n, cos(|omega| dt / 2)),
/// omega . n dt to first order.
inline double twist_angle(const Vec3& omega, const Vec3& n, double dt) {
  const double w = std::sqrt(detail::dot(omega, omega));
  const double half = 0.5 * w * dt;
  const double s = w > 0 ? std::sin(half) / w : 0.5 * dt; // sin(half) / |omega|
  return 2 * std::atan2(s * detail::dot(omega, n), std::cos(half));
}

/// v turned by angle psi [rad] about the unit vector n (Rodrigues).
inline void rotate_about(Vec3& v, const Vec3& n, double psi) {
  const double c = std::cos(psi), s = std::sin(psi);
  const Vec3 nxv = detail::cross(n, v);
  const double nv = detail::dot(n, v) * (1 - c);
  for (int d = 0; d < 3; ++d) v[d] = c * v[d] + s * nxv[d] + nv * n[d];
}

/// Turns the spring f from the old normal n0 to the new normal n1 over a
/// step dt with the pair's mean spin omega: the twist about n0, then the
/// minimal rotation n0 -> n1, then the round-off component along n1
/// removed (no rescaling). False when n1 is opposite n0 (f untouched).
inline bool turn_spring(Vec3& f, const Vec3& n0, const Vec3& n1, const Vec3& omega, double dt) {
  Vec3 g = f;
  rotate_about(g, n0, twist_angle(omega, n0, dt));
  if (!minimal_rotation(g, n0, n1)) return false;
  const double gn = detail::dot(g, n1);
  for (int d = 0; d < 3; ++d) f[d] = g[d] - gn * n1[d];
  return true;
}

/// The stick-slip spring's increment and cap (3D form of law::stick_slip):
/// trial = f_old - k_t du, capped radially at cap = mu N. Returns the new
/// force; sets slip to (trial - f) . (f_old + f) / (2 k_t) and slipping.
inline Vec3 stick_slip(const Vec3& f_old, const Vec3& du, double cap, double k_t, double& slip,
                       bool& slipping) {
  Vec3 trial, f;
  for (int d = 0; d < 3; ++d) trial[d] = f_old[d] - k_t * du[d];
  const double t2 = detail::dot(trial, trial);
  slipping = t2 > cap * cap;
  const double scale = slipping ? (cap > 0 ? cap / std::sqrt(t2) : 0.0) : 1.0;
  for (int d = 0; d < 3; ++d) f[d] = scale * trial[d];
  slip = 0;
  for (int d = 0; d < 3; ++d) slip += (trial[d] - f[d]) * (f_old[d] + f[d]);
  slip /= 2 * k_t;
  return f;
}

/// The contact law of the body pair (A, B) with summed penalty result pen
/// (potential3d's body_pair_contact, both orderings), the bodies' motions
/// and the pair's parameters. row: the pair's history_width history numbers
/// (stick-slip; read and written), may be empty for the dynamic model.
inline PairLawResult body_pair_law(const BodyPairResult& pen, const BodyMotion& a,
                                   const BodyMotion& b, const PairLawParams& p,
                                   std::span<double> row) {
  using detail::cross;
  using detail::dot;
  PairLawResult r;
  r.penalty_energy = pen.energy;
  const Vec3 fp = {pen.force[0], pen.force[1], pen.force[2]};
  const double fpn = std::sqrt(dot(fp, fp));
  const bool history = p.model == FrictionModel::stick_slip && row.size() >= history_width;
  if (!(fpn > 0)) {
    // No contact: the spring (if any) is released, its energy dissipated.
    if (history && row[3] > 0) {
      r.slip = (row[0] * row[0] + row[1] * row[1] + row[2] * row[2]) / (2 * row[3]);
      r.friction_power = p.dt > 0 ? r.slip / p.dt : 0.0;
    }
    if (history) std::fill_n(row.begin(), history_width, 0.0);
    for (int d = 0; d < 3; ++d) {
      r.point[d] = pen.point[d];
      r.force_a[d] = fp[d];
      r.torque_a[d] = pen.torque_a[d];
      r.torque_b[d] = pen.torque_b[d];
    }
    return r;
  }
  r.active = true;
  r.penalty_normal = fpn;
  for (int d = 0; d < 3; ++d) {
    r.normal[d] = fp[d] / fpn;
    r.point[d] = pen.point[d];
  }
  const Vec3& n = r.normal;
  const Vec3 ra = {r.point[0] - a.centre[0], r.point[1] - a.centre[1], r.point[2] - a.centre[2]};
  const Vec3 rb = {r.point[0] - b.centre[0], r.point[1] - b.centre[1], r.point[2] - b.centre[2]};
  const Vec3 wa = cross(a.omega, ra), wb = cross(b.omega, rb);
  for (int d = 0; d < 3; ++d) r.v_rel[d] = (a.velocity[d] + wa[d]) - (b.velocity[d] + wb[d]);
  r.v_n = dot(r.v_rel, n);
  for (int d = 0; d < 3; ++d) r.v_t[d] = r.v_rel[d] - r.v_n * n[d];

  // Eq. 3.3 and the no-tension rule.
  double fd = -p.damping * std::max(0.0, pen.volume) * r.v_n;
  if (fd < -fpn) {
    fd = -fpn;
    r.clamped = true;
  }
  r.damping_normal = fd;
  r.normal_force = fpn + fd;
  r.damping_power = -fd * r.v_n;

  // Friction.
  Vec3 f{};
  if (p.model == FrictionModel::dynamic) {
    const double vt = std::sqrt(dot(r.v_t, r.v_t));
    if (vt > 0 && p.friction > 0) {
      const double k = -p.friction * r.normal_force / vt;
      for (int d = 0; d < 3; ++d) f[d] = k * r.v_t[d];
      r.friction_power = p.friction * r.normal_force * vt;
      r.slipping = true;
    }
  } else if (history) {
    double kt = row[3];
    Vec3 f_old = {row[0], row[1], row[2]};
    Vec3 n_old = {row[4], row[5], row[6]};
    if (!(kt > 0)) { // first touch
      kt = p.kt_ratio * p.face_stiffness;
      f_old = {0, 0, 0};
      n_old = n;
    }
    double released = 0;
    if (kt > 0) {
      const Vec3 spin = {0.5 * (a.omega[0] + b.omega[0]), 0.5 * (a.omega[1] + b.omega[1]),
                         0.5 * (a.omega[2] + b.omega[2])};
      if (!turn_spring(f_old, n_old, n, spin, p.dt)) { // normal reversed: release the spring
        released = dot(f_old, f_old) / (2 * kt);
        f_old = {0, 0, 0};
      }
      const Vec3 du = {r.v_t[0] * p.dt, r.v_t[1] * p.dt, r.v_t[2] * p.dt};
      double slip = 0;
      f = stick_slip(f_old, du, p.friction * r.normal_force, kt, slip, r.slipping);
      r.slip = slip + released;
      r.spring_energy = dot(f, f) / (2 * kt);
      r.friction_power = p.dt > 0 ? r.slip / p.dt : 0.0;
      r.k_t = kt;
    }
    if (kt > 0) {
      row[0] = f[0];
      row[1] = f[1];
      row[2] = f[2];
      row[3] = kt;
      row[4] = n[0];
      row[5] = n[1];
      row[6] = n[2];
    } else { // no spring (k_face or kt_ratio zero)
      std::fill_n(row.begin(), history_width, 0.0);
    }
  }
  r.friction = f;

  // Loads: the penalty as reduced by units, damping and friction at x_c.
  Vec3 extra;
  for (int d = 0; d < 3; ++d) extra[d] = fd * n[d] + f[d];
  const Vec3 ta = cross(ra, extra), tb = cross(rb, extra);
  for (int d = 0; d < 3; ++d) {
    r.force_a[d] = fp[d] + extra[d];
    r.torque_a[d] = pen.torque_a[d] + ta[d];
    r.torque_b[d] = pen.torque_b[d] - tb[d];
  }
  return r;
}

} // namespace rubble::contact::law3d
