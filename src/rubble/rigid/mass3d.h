#pragma once
// Mass properties of a rigid block meshed into linear tetrahedra (issue 22:
// the 3D DEM's blocks). Exact for the mesh: every integral below is a
// polynomial integrated in closed form over each tetrahedron, so a cuboid
// gives m = rho a b c and I = m (b^2 + c^2) / 12 to round-off whatever its
// split into tetrahedra. Derivation in docs/theory/rigid3d.md.
//
// For a tetrahedron with vertices x_0..x_3 relative to a point o, volume V
// and y = x - o:
//   int y dV     = V (x_0 + x_1 + x_2 + x_3) / 4,
//   int y y^T dV = V / 20 (sum_k x_k x_k^T + (sum_k x_k)(sum_k x_k)^T).
// The body's mass is m = rho sum V, its centre c = rho sum int x dV / m, its
// second moment about c C = rho sum int (x - c)(x - c)^T dV (computed in a
// second pass with o = c, not by the parallel-axis shift, which would cancel
// digits for a block far from the origin), and its inertia tensor about c
// I = tr(C) 1 - C.
//
// Units: positions m, density kg/m^3, volume m^3, mass kg, inertia kg m^2.
// Matrices are 3 x 3, row-major, in the mesh's (world) axes.

#include <array>
#include <span>

namespace rubble::rigid {

/// Mass, centre and inertia of one body.
struct MassProperties {
  double volume = 0;               ///< [m^3]
  double mass = 0;                 ///< [kg]
  std::array<double, 3> centre{};  ///< centre of mass [m]
  std::array<double, 9> inertia{}; ///< inertia tensor about the centre [kg m^2], symmetric
};

/// Principal moments and axes of an inertia tensor.
struct PrincipalAxes {
  std::array<double, 3> moments{}; ///< I_1 <= I_2 <= I_3 [kg m^2]
  /// Rotation matrix R (row-major) whose column j is principal axis j: a
  /// vector with body-frame components b has world components R b. Always
  /// orthonormal with det R = +1, also for repeated moments (a cube, a square
  /// slab, a regular tetrahedron), where the axes within the degenerate
  /// eigenspace are any orthonormal pair.
  std::array<double, 9> axes{};
};

/// Six times the signed volume of the tetrahedron (x0, x1, x2, x3):
/// (x1 - x0) . ((x2 - x0) x (x3 - x0)), positive for a positively oriented one.
inline double tet_volume6(const double* x0, const double* x1, const double* x2, const double* x3) {
  const double a[3] = {x1[0] - x0[0], x1[1] - x0[1], x1[2] - x0[2]};
  const double b[3] = {x2[0] - x0[0], x2[1] - x0[1], x2[2] - x0[2]};
  const double c[3] = {x3[0] - x0[0], x3[1] - x0[1], x3[2] - x0[2]};
  return a[0] * (b[1] * c[2] - b[2] * c[1]) + a[1] * (b[2] * c[0] - b[0] * c[2]) +
         a[2] * (b[0] * c[1] - b[1] * c[0]);
}

/// Mass properties of a body of uniform density [kg/m^3] meshed into linear
/// tetrahedra: nodes holds x y z per node [m], tets 4 node indices per
/// tetrahedron, each positively oriented (tet_volume6 > 0). Throws
/// rubble::InputError naming the tetrahedron when one has non-positive
/// volume or an index is out of range, or when the mesh or density is empty
/// or non-positive.
MassProperties mass_properties(std::span<const double> nodes, std::span<const int> tets,
                               double density);

/// Principal moments (ascending) and axes of a symmetric 3 x 3 inertia
/// tensor (row-major; only its symmetric part is used).
PrincipalAxes principal_axes(const std::array<double, 9>& inertia);

} // namespace rubble::rigid
