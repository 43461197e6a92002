#pragma once
// An exact-geometry oracle for the 3D potential-contact tests: CGAL's own
// triangle-tetrahedron intersection in exact rational arithmetic, and the
// volume integrals of the tetrahedral potentials over the intersection of
// two tetrahedra cell by cell. Independent of the kernel under test
// (src/rubble/contact/potential3d.h), which integrates a boundary form in
// floating point. Only this translation unit includes CGAL.

namespace rubble::test_oracle {

/// Integrals over T cap t of the potential phi_t = 4 min lambda_i of the
/// tetrahedron t (12 coordinates, positively oriented) on the triangle T (9
/// coordinates): from CGAL's exact clipping of T by each centroid
/// sub-tetrahedron of t, phi_t linear on each piece.
struct TriTetIntegrals {
  double area = 0;                   ///< |T cap t| [m^2]
  double phi_area = 0;               ///< int phi_t dA [m^2]
  double phi_moment[3] = {0, 0, 0};  ///< int phi_t x dA [m^3]
  double area_moment[3] = {0, 0, 0}; ///< int x dA [m^3]
};
TriTetIntegrals tri_tet_exact(const double* tri, const double* tet);

/// Volume integrals over the intersection of tetrahedra a and b (12
/// coordinates each, positively oriented): the cells S^a_j cap S^b_k of
/// their centroid sub-tetrahedra, each a convex polyhedron on which phi_a
/// and phi_b are linear, bounded by the pieces of the cells' faces (CGAL's
/// exact triangle-tetrahedron intersection), coned from an interior point.
/// Faces of the two tetrahedra that are coplanar and overlap would be
/// counted twice: use poses in general position.
struct TetTetIntegrals {
  double volume = 0; ///< |a cap b| [m^3]
  double phi_a = 0;  ///< int phi_a dV [m^3]
  double phi_b = 0;  ///< int phi_b dV [m^3]
};
TetTetIntegrals tet_tet_exact(const double* a, const double* b);

} // namespace rubble::test_oracle
