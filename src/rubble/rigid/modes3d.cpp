#include "rubble/rigid/modes3d.h"

#include "rubble/rigid/rotation3d.h"

#include <Eigen/Eigenvalues>

#include <algorithm>
#include <cmath>

namespace rubble::rigid {

namespace {

using V3 = std::array<double, 3>;

V3 cross(const V3& a, const V3& b) {
  return {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
}

// s += w J J^T, J = (v, r x v).
void add_direction(BlockStiffness& s, const V3& r, const V3& v, double w) {
  const V3 m = cross(r, v);
  const double j[6] = {v[0], v[1], v[2], m[0], m[1], m[2]};
  for (int a = 0; a < 6; ++a)
    for (int b = 0; b < 6; ++b) s.k[6 * a + b] += w * j[a] * j[b];
}

// M^-1/2 K M^-1/2: translation rows scaled by 1/sqrt(m), rotation rows by
// the world inverse square root of the inertia, R diag(I^-1/2) R^T.
Eigen::Matrix<double, 6, 6> normalised(const BlockStiffness& s, double mass, const V3& inertia,
                                       const std::array<double, 4>& q) {
  const std::array<double, 9> rm = rotation_matrix(q);
  Eigen::Matrix3d r;
  for (int a = 0; a < 3; ++a)
    for (int b = 0; b < 3; ++b) r(a, b) = rm[3 * a + b];
  const Eigen::Vector3d d(1 / std::sqrt(inertia[0]), 1 / std::sqrt(inertia[1]),
                          1 / std::sqrt(inertia[2]));
  Eigen::Matrix<double, 6, 6> t = Eigen::Matrix<double, 6, 6>::Zero();
  t.topLeftCorner<3, 3>() = Eigen::Matrix3d::Identity() / std::sqrt(mass);
  t.bottomRightCorner<3, 3>() = r * d.asDiagonal() * r.transpose();
  Eigen::Matrix<double, 6, 6> k;
  for (int a = 0; a < 6; ++a)
    for (int b = 0; b < 6; ++b) k(a, b) = s.k[6 * a + b];
  return t * k * t;
}

} // namespace

void add_contact_stiffness(BlockStiffness& s, const V3& r, const V3& n, double k_n, double k_t,
                           double spread2, double weight) {
  if (!(n[0] * n[0] + n[1] * n[1] + n[2] * n[2] > 0)) return;
  add_direction(s, r, n, weight * k_n);
  // The patch: k_n spread2 (I - n n^T) on the rotations.
  const double w = weight * k_n * spread2;
  for (int a = 0; a < 3; ++a)
    for (int b = 0; b < 3; ++b)
      s.k[6 * (3 + a) + 3 + b] += w * ((a == b ? 1.0 : 0.0) - n[a] * n[b]);
  if (k_t > 0) {
    // Tangents: n x e for the axis e least aligned with n, then n x t1.
    int e = 0;
    for (int d = 1; d < 3; ++d)
      if (std::abs(n[d]) < std::abs(n[e])) e = d;
    V3 axis{0, 0, 0};
    axis[e] = 1;
    V3 t1 = cross(n, axis);
    const double l = std::sqrt(t1[0] * t1[0] + t1[1] * t1[1] + t1[2] * t1[2]);
    for (double& c : t1) c /= l;
    const V3 t2 = cross(n, t1);
    add_direction(s, r, t1, weight * k_t);
    add_direction(s, r, t2, weight * k_t);
  }
}

double largest_frequency2(const BlockStiffness& s, double mass, const V3& inertia,
                          const std::array<double, 4>& q) {
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix<double, 6, 6>> es(
      normalised(s, mass, inertia, q), Eigen::EigenvaluesOnly);
  return std::max(0.0, es.eigenvalues()(5));
}

double frequency2_bound(const BlockStiffness& s, double mass, const V3& inertia,
                        const std::array<double, 4>& q) {
  const Eigen::Matrix<double, 6, 6> a = normalised(s, mass, inertia, q);
  return a.cwiseAbs().rowwise().sum().maxCoeff();
}

} // namespace rubble::rigid
