#pragma once
// Orientation of a rigid body as a unit quaternion, integrated by the
// NO_SQUISH splitting (T. F. Miller III, M. Eleftheriou, P. Pattnaik,
// A. Ndirango, D. Newns and G. J. Martyna, "Symplectic quaternion scheme for
// biophysical molecular dynamics", J. Chem. Phys. 116, 8649 (2002); the
// scheme of LAMMPS's rigid-body fixes). Written from the paper's equations;
// derivation in docs/theory/rigid3d.md.
//
// Conventions. q = (q0, q1, q2, q3) = (w, x, y, z) maps body to world:
// a vector with body components b has world components R(q) b = q b q*
// (quaternion products, b as the pure quaternion (0, b)). The body axes are
// the principal axes, with moments I = (I1, I2, I3), all > 0.
// The momentum conjugate to q is the 4-vector
//   p = 2 S(q) (0, L_b) = 2 q (0, L_b),
// L_b the angular momentum in body components (S(q) the matrix of left
// multiplication by q). With P_k q = q (0, e_k), i.e.
//   P_1 q = (-q1,  q0,  q3, -q2),
//   P_2 q = (-q2, -q3,  q0,  q1),
//   P_3 q = (-q3,  q2, -q1,  q0),
// the body angular momentum is L_k = (p . P_k q) / 2, and the free rotor's
// Hamiltonian splits as H = sum_k H_k, H_k = (p . P_k q)^2 / (8 I_k).
//
// Each H_k generates an exact rotation about body axis k: with
//   zeta = dt (p . P_k q) / (4 I_k),
//   q <- cos(zeta) q + sin(zeta) P_k q,   p <- cos(zeta) p + sin(zeta) P_k p,
// which keeps p . P_k q (so L_k), |q|, p . q and the world angular momentum
// exactly (in exact arithmetic). The free step is the symmetric product
//   R_3(dt/2) R_2(dt/2) R_1(dt) R_2(dt/2) R_3(dt/2):
// symplectic, time-reversible (the step with -p undoes the step), second
// order; the kinetic energy is not exactly conserved but oscillates within
// O(dt^2) without drift.
//
// A torque tau (world components) over time h changes p by the flow of the
// potential, p <- p + 2 h (0, tau) q (= 2 h S(q) (0, R^T tau): the paper's
// body-torque form for |q| = 1), which changes the world angular momentum by
// exactly tau h and keeps p . q = 0. A leapfrog (velocity Verlet) step is
//   torque_kick(q, p, tau(q), dt/2); free_rotation(q, p, I, dt);
//   torque_kick(q, p, tau(q), dt/2);
// with the two half kicks of consecutive steps merging into one kick of dt
// (p then lives at the half steps, like the translational velocity).
//
// Units: time s, inertia kg m^2, angular momentum kg m^2/s (p too, up to
// the factor 2 and the unit quaternion), torque N m, energy J, angular
// velocity rad/s. All functions are pure, inline and allocation-free.

#include <array>
#include <cmath>

namespace rubble::rigid {

using Vec3 = std::array<double, 3>;
using Quat = std::array<double, 4>; ///< (w, x, y, z)

/// Quaternion product a b.
inline Quat quat_mul(const Quat& a, const Quat& b) {
  return {a[0] * b[0] - a[1] * b[1] - a[2] * b[2] - a[3] * b[3],
          a[0] * b[1] + a[1] * b[0] + a[2] * b[3] - a[3] * b[2],
          a[0] * b[2] - a[1] * b[3] + a[2] * b[0] + a[3] * b[1],
          a[0] * b[3] + a[1] * b[2] - a[2] * b[1] + a[3] * b[0]};
}

inline Quat quat_conj(const Quat& q) {
  return {q[0], -q[1], -q[2], -q[3]};
}

inline double quat_dot(const Quat& a, const Quat& b) {
  return a[0] * b[0] + a[1] * b[1] + a[2] * b[2] + a[3] * b[3];
}

inline double quat_norm(const Quat& q) {
  return std::sqrt(quat_dot(q, q));
}

/// q / |q|.
inline Quat quat_normalized(const Quat& q) {
  const double r = 1.0 / quat_norm(q);
  return {q[0] * r, q[1] * r, q[2] * r, q[3] * r};
}

/// Unit quaternion of a rotation by angle [rad] about a unit axis.
inline Quat quat_from_axis_angle(const Vec3& axis, double angle) {
  const double s = std::sin(0.5 * angle);
  return {std::cos(0.5 * angle), s * axis[0], s * axis[1], s * axis[2]};
}

/// Rotation matrix R(q) (row-major) of a unit quaternion: world = R body.
inline std::array<double, 9> rotation_matrix(const Quat& q) {
  const double w = q[0], x = q[1], y = q[2], z = q[3];
  return {1 - 2 * (y * y + z * z), 2 * (x * y - w * z),     2 * (x * z + w * y),
          2 * (x * y + w * z),     1 - 2 * (x * x + z * z), 2 * (y * z - w * x),
          2 * (x * z - w * y),     2 * (y * z + w * x),     1 - 2 * (x * x + y * y)};
}

/// Unit quaternion of a rotation matrix (row-major, orthonormal, det +1),
/// with w >= 0 (Shepperd's method: the largest of the four candidates is
/// taken from the diagonal, the others from off-diagonal sums).
inline Quat quat_from_matrix(const std::array<double, 9>& r) {
  const double tr = r[0] + r[4] + r[8];
  Quat q;
  if (tr >= r[0] && tr >= r[4] && tr >= r[8]) {
    const double s = 2 * std::sqrt(1 + tr); // 4 w
    q = {0.25 * s, (r[7] - r[5]) / s, (r[2] - r[6]) / s, (r[3] - r[1]) / s};
  } else if (r[0] >= r[4] && r[0] >= r[8]) {
    const double s = 2 * std::sqrt(1 + r[0] - r[4] - r[8]); // 4 x
    q = {(r[7] - r[5]) / s, 0.25 * s, (r[1] + r[3]) / s, (r[2] + r[6]) / s};
  } else if (r[4] >= r[8]) {
    const double s = 2 * std::sqrt(1 - r[0] + r[4] - r[8]); // 4 y
    q = {(r[2] - r[6]) / s, (r[1] + r[3]) / s, 0.25 * s, (r[5] + r[7]) / s};
  } else {
    const double s = 2 * std::sqrt(1 - r[0] - r[4] + r[8]); // 4 z
    q = {(r[3] - r[1]) / s, (r[2] + r[6]) / s, (r[5] + r[7]) / s, 0.25 * s};
  }
  if (q[0] < 0) q = {-q[0], -q[1], -q[2], -q[3]};
  return quat_normalized(q);
}

/// R(q) v: body components to world (q of unit length).
inline Vec3 rotate(const Quat& q, const Vec3& v) {
  const Quat r = quat_mul(quat_mul(q, {0, v[0], v[1], v[2]}), quat_conj(q));
  return {r[1], r[2], r[3]};
}

/// R(q)^T v: world components to body (q of unit length).
inline Vec3 rotate_back(const Quat& q, const Vec3& v) {
  const Quat r = quat_mul(quat_mul(quat_conj(q), {0, v[0], v[1], v[2]}), q);
  return {r[1], r[2], r[3]};
}

/// P_k q = q (0, e_k) for body axis k = 0, 1, 2 (the paper's k = 1, 2, 3).
inline Quat quat_permute(int k, const Quat& q) {
  switch (k) {
  case 0:
    return {-q[1], q[0], q[3], -q[2]};
  case 1:
    return {-q[2], -q[3], q[0], q[1]};
  default:
    return {-q[3], q[2], -q[1], q[0]};
  }
}

/// Conjugate momentum p = 2 q (0, L_b) of body angular momentum L_b.
inline Quat conjugate_momentum(const Quat& q, const Vec3& l_body) {
  const Quat r = quat_mul(q, {0, l_body[0], l_body[1], l_body[2]});
  return {2 * r[0], 2 * r[1], 2 * r[2], 2 * r[3]};
}

/// Conjugate momentum of a body spinning at world angular velocity omega.
inline Quat conjugate_momentum_from_velocity(const Quat& q, const Vec3& inertia,
                                             const Vec3& omega) {
  const Vec3 wb = rotate_back(q, omega);
  return conjugate_momentum(q, {inertia[0] * wb[0], inertia[1] * wb[1], inertia[2] * wb[2]});
}

/// Body angular momentum L_k = (p . P_k q) / 2.
inline Vec3 body_angular_momentum(const Quat& q, const Quat& p) {
  return {0.5 * quat_dot(p, quat_permute(0, q)), 0.5 * quat_dot(p, quat_permute(1, q)),
          0.5 * quat_dot(p, quat_permute(2, q))};
}

/// World angular momentum R(q) L_b = vec(p q*) / 2.
inline Vec3 angular_momentum(const Quat& q, const Quat& p) {
  const Quat r = quat_mul(p, quat_conj(q));
  return {0.5 * r[1], 0.5 * r[2], 0.5 * r[3]};
}

/// World angular velocity R(q) (L_b / I).
inline Vec3 angular_velocity(const Quat& q, const Quat& p, const Vec3& inertia) {
  const Vec3 l = body_angular_momentum(q, p);
  return rotate(q, {l[0] / inertia[0], l[1] / inertia[1], l[2] / inertia[2]});
}

/// Rotational kinetic energy sum_k L_k^2 / (2 I_k) [J].
inline double rotational_energy(const Quat& q, const Quat& p, const Vec3& inertia) {
  const Vec3 l = body_angular_momentum(q, p);
  return 0.5 * (l[0] * l[0] / inertia[0] + l[1] * l[1] / inertia[1] + l[2] * l[2] / inertia[2]);
}

/// The exact flow of H_k over time dt: rotation about body axis k.
inline void rotate_about_axis(int k, Quat& q, Quat& p, double inertia_k, double dt) {
  const Quat pq = quat_permute(k, q), pp = quat_permute(k, p);
  const double zeta = dt * quat_dot(p, pq) / (4 * inertia_k);
  const double c = std::cos(zeta), s = std::sin(zeta);
  for (int i = 0; i < 4; ++i) {
    q[i] = c * q[i] + s * pq[i];
    p[i] = c * p[i] + s * pp[i];
  }
}

/// Free rotation (zero torque) over dt by the NO_SQUISH sequence
/// R_3(dt/2) R_2(dt/2) R_1(dt) R_2(dt/2) R_3(dt/2), body axes 3, 2, 1, 2, 3.
inline void free_rotation(Quat& q, Quat& p, const Vec3& inertia, double dt) {
  const double h = 0.5 * dt;
  rotate_about_axis(2, q, p, inertia[2], h);
  rotate_about_axis(1, q, p, inertia[1], h);
  rotate_about_axis(0, q, p, inertia[0], dt);
  rotate_about_axis(1, q, p, inertia[1], h);
  rotate_about_axis(2, q, p, inertia[2], h);
}

/// Kick by a torque tau [N m, world components] over time h:
/// p <- p + 2 h (0, tau) q (world angular momentum += tau h).
inline void torque_kick(const Quat& q, Quat& p, const Vec3& tau, double h) {
  const Quat r = quat_mul({0, tau[0], tau[1], tau[2]}, q);
  for (int i = 0; i < 4; ++i) p[i] += 2 * h * r[i];
}

} // namespace rubble::rigid
