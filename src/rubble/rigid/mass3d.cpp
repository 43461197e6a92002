// Mass properties of a tetrahedral rigid block (mass3d.h).

#include "rubble/rigid/mass3d.h"

#include "rubble/common/error.h"
#include "rubble/common/format.h"

#include <Eigen/Eigenvalues>

#include <cmath>
#include <cstddef>

namespace rubble::rigid {

MassProperties mass_properties(std::span<const double> nodes, std::span<const int> tets,
                               double density) {
  if (!(density > 0) || !std::isfinite(density))
    throw InputError(cat("rigid body: density ", density, " kg/m^3 is not positive"));
  if (nodes.size() % 3 != 0 || nodes.empty())
    throw InputError(cat("rigid body: ", nodes.size(), " node coordinates is not 3 per node"));
  if (tets.size() % 4 != 0 || tets.empty())
    throw InputError(cat("rigid body: ", tets.size(), " tetrahedron indices is not 4 per cell"));
  const std::size_t nn = nodes.size() / 3, nt = tets.size() / 4;
  for (std::size_t t = 0; t < nt; ++t)
    for (int k = 0; k < 4; ++k) {
      const int i = tets[4 * t + k];
      if (i < 0 || static_cast<std::size_t>(i) >= nn)
        throw InputError(cat("rigid body: tetrahedron ", t, " names node ", i, " of ", nn));
    }

  // Vertex k of tetrahedron t relative to o.
  auto vertex = [&](std::size_t t, int k, const double* o, double* y) {
    const double* x = &nodes[3 * static_cast<std::size_t>(tets[4 * t + k])];
    for (int d = 0; d < 3; ++d) y[d] = x[d] - o[d];
  };

  // Pass 1: volume and first moment relative to the first node.
  const double o[3] = {nodes[0], nodes[1], nodes[2]};
  double vol6 = 0, s1[3] = {0, 0, 0};
  for (std::size_t t = 0; t < nt; ++t) {
    double y[4][3];
    for (int k = 0; k < 4; ++k) vertex(t, k, o, y[k]);
    const double v6 = tet_volume6(y[0], y[1], y[2], y[3]);
    if (!(v6 > 0))
      throw InputError(cat("rigid body: tetrahedron ", t, " has non-positive volume ", v6 / 6,
                           " m^3 (inverted or flat)"));
    vol6 += v6;
    for (int d = 0; d < 3; ++d) s1[d] += v6 * (y[0][d] + y[1][d] + y[2][d] + y[3][d]);
  }
  MassProperties mp;
  mp.volume = vol6 / 6;
  mp.mass = density * mp.volume;
  for (int d = 0; d < 3; ++d) mp.centre[d] = o[d] + s1[d] / (4 * vol6);

  // Pass 2: second moment about the centre.
  double c2[3][3] = {{0, 0, 0}, {0, 0, 0}, {0, 0, 0}};
  for (std::size_t t = 0; t < nt; ++t) {
    double y[4][3];
    for (int k = 0; k < 4; ++k) vertex(t, k, mp.centre.data(), y[k]);
    const double v6 = tet_volume6(y[0], y[1], y[2], y[3]);
    double sum[3];
    for (int d = 0; d < 3; ++d) sum[d] = y[0][d] + y[1][d] + y[2][d] + y[3][d];
    for (int i = 0; i < 3; ++i)
      for (int j = i; j < 3; ++j) {
        double q = sum[i] * sum[j];
        for (int k = 0; k < 4; ++k) q += y[k][i] * y[k][j];
        c2[i][j] += v6 * q; // V / 20 (...) with V = v6 / 6: scaled below
      }
  }
  const double scale = density / 120.0;
  double c[3][3];
  for (int i = 0; i < 3; ++i)
    for (int j = i; j < 3; ++j) c[i][j] = c[j][i] = scale * c2[i][j];
  const double tr = c[0][0] + c[1][1] + c[2][2];
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) mp.inertia[3 * i + j] = (i == j ? tr : 0.0) - c[i][j];
  return mp;
}

PrincipalAxes principal_axes(const std::array<double, 9>& inertia) {
  Eigen::Matrix3d m;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) m(i, j) = 0.5 * (inertia[3 * i + j] + inertia[3 * j + i]);
  // The iterative (QL) solver: its eigenvectors are an accumulated orthogonal
  // transform, orthonormal also within a repeated eigenvalue's eigenspace
  // (the closed-form computeDirect is not, there).
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(m);
  const Eigen::Vector3d ev = es.eigenvalues(); // ascending
  const Eigen::Matrix3d v = es.eigenvectors();
  // Re-orthonormalise to round-off and make the frame right-handed: the
  // third axis is the cross product of the first two (for an eigenvector
  // basis it is the third eigenvector up to sign).
  const Eigen::Vector3d a1 = v.col(0).normalized();
  const Eigen::Vector3d a2 = (v.col(1) - a1.dot(v.col(1)) * a1).normalized();
  const Eigen::Vector3d a3 = a1.cross(a2);
  PrincipalAxes pa;
  for (int i = 0; i < 3; ++i) {
    pa.moments[i] = ev[i];
    pa.axes[3 * i + 0] = a1[i];
    pa.axes[3 * i + 1] = a2[i];
    pa.axes[3 * i + 2] = a3[i];
  }
  return pa;
}

} // namespace rubble::rigid
