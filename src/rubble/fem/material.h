#pragma once
// Material of the deformable ice blocks (thesis section 3.4): isotropic linear
// elastic in plane strain, with viscous material damping after Munjiza (2004)
// (Cauchy viscous stress eta D). MECHANICS-NOTES section 1 gives the
// plane-strain Lame constants used here.

#include "rubble/common/error.h"
#include "rubble/common/format.h"

#include <cmath>

namespace rubble::fem {

/// Constants an element kernel needs, in the form it needs them (no
/// conversion inside the hot loop). Plain data: kernels take it by reference.
struct ElasticMaterial {
  double lambda; ///< first Lame constant [Pa] (plane strain)
  double mu;     ///< shear modulus [Pa]
  double eta;    ///< viscosity of the material damping [Pa s]
  double rho;    ///< density [kg/m^3]
};

/// Plane-strain material from Young's modulus E [Pa], Poisson's ratio nu,
/// damping viscosity eta [Pa s] and density rho [kg/m^3]. Throws
/// rubble::InputError for E <= 0, nu outside (-1, 0.5), eta < 0 or rho <= 0
/// (written so that NaN is refused as well).
inline ElasticMaterial plane_strain(double E, double nu, double eta, double rho) {
  if (!(E > 0.0) || !std::isfinite(E))
    throw InputError(cat("material: Young's modulus E = ", E, " Pa must be positive and finite"));
  // nu = 0.5 makes lambda infinite (incompressible) and nu <= -1 makes the
  // shear modulus infinite or negative: neither has a finite stable step.
  if (!(nu > -1.0 && nu < 0.5))
    throw InputError(cat("material: Poisson's ratio nu = ", nu, " must lie in (-1, 0.5)"));
  if (!(eta >= 0.0) || !std::isfinite(eta))
    throw InputError(cat("material: damping viscosity eta = ", eta, " Pa s must be >= 0"));
  if (!(rho > 0.0) || !std::isfinite(rho))
    throw InputError(cat("material: density rho = ", rho, " kg/m^3 must be positive"));
  return {E * nu / ((1.0 + nu) * (1.0 - 2.0 * nu)), E / (2.0 * (1.0 + nu)), eta, rho};
}

/// P-wave (dilatational) speed of uniaxial strain, sqrt((lambda + 2 mu) / rho)
/// [m/s]: the fastest wave, hence the one that limits the explicit step.
inline double p_wave_speed(const ElasticMaterial& m) {
  return std::sqrt((m.lambda + 2.0 * m.mu) / m.rho);
}

} // namespace rubble::fem
