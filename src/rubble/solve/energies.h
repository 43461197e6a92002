#pragma once
// The energy ledger of an explicit model, shared by the 2D FEM-DEM
// (solve/model2d.h: energies per metre of thickness, J/m) and the 3D DEM
// (dem3d/model3d.h: J): the energies held at the current step, the work
// done on the model and what it dissipated since the balance started, and
// their residual.

namespace rubble::solve {

/// Energies and accumulated work at the current step [J/m in 2D, J in 3D].
struct Energies {
  double kinetic = 0;
  double strain = 0;   ///< elastic strain energy of deformable blocks
  double contact = 0;  ///< penalty energy of the contacts and energy of the stick springs
  double gravity = 0;  ///< -m g . x of free bodies (relative to the origin)
  double buoyancy = 0; ///< rho_w g integral of the depth over the submerged part
  double work_in = 0;  ///< work done on the model by prescribed bodies
  double dissipated =
      0;           ///< by material damping, contact damping, friction (slip), mass damping, drag
  double bond = 0; ///< energy held by softening bonds (less their release shift, see bonds/)
  double bond_dissipated = 0; ///< by the cohesive softening of freeze bonds
  /// E(t) - E(0) - work_in + dissipated + bond_dissipated: zero for a
  /// perfect integration.
  double residual = 0;
  double total() const { return kinetic + strain + contact + gravity + buoyancy + bond; }
};

} // namespace rubble::solve
