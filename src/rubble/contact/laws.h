#pragma once
// Contact laws at one contact point, apart from the geometry that finds the
// points (contact/potential2d.h between triangles; tetrahedra next): small
// state-free kernels of the point's penalty load and relative motion. The
// thesis's equations: the penalty load of the potential (Eq. 3.1-3.2) is
// the geometry's; here are the Eq. 3.3 viscous damping, the no-tension rule
// (the lost Eq. 3.4: the total normal force never pulls), and Eq. 3.5
// Coulomb friction as a stick-slip spring with history or velocity
// regularised. Sign convention: a normal load is the force on the
// contactor along the outward normal n of its surface, so a push is
// negative. Units: loads N/m (2D, per metre of thickness) or N (3D),
// velocities m/s, stiffness k_t N/m per m (2D) or N/m (3D).

#include <algorithm>
#include <cmath>

namespace rubble::contact::law {

/// Eq. 3.3: the damping coefficient per unit penalty load [s/m] of a
/// contact whose damping force c Gamma_o (v_r.n) (Gamma_o the overlap, area
/// in 2D, volume in 3D) is shared among its points in proportion to their
/// penalty loads, whose sum is q_sum. Zero without damping or load.
inline double damping_per_load(double c, double overlap, double q_sum) {
  return (c > 0 && q_sum > 0) ? c * overlap / q_sum : 0.0;
}

/// Eq. 3.3-3.4: the normal load on the contactor at a point with penalty
/// load q >= 0, damping per unit load cq (damping_per_load) and normal
/// relative velocity vn = (v_C - v_T).n (> 0: approaching): the penalty
/// pushes, damping resists approach and separation, and the total never
/// pulls: min(0, -q - cq q vn).
inline double normal_load(double q, double cq, double vn) {
  return std::min(0.0, -q - cq * q * vn);
}

/// Eq. 3.5 regularised: the coefficient c <= 0 of the tangential force c v_t
/// on the contactor at a point with normal load magnitude n_load = |f_n|,
/// tangential relative velocity of squared length vt2 and regularisation
/// velocity v_reg (vreg2 = v_reg^2): -mu n_load / max(sqrt(vt2 + vreg2), mu
/// n_load dt_over_mass). The second bound keeps the viscous rate below m /
/// dt, so friction never reverses the sliding within one step (dt_over_mass
/// = 0: no bound). False (c untouched) when the denominator is zero.
inline bool regularized_friction(double mu, double n_load, double vt2, double vreg2,
                                 double dt_over_mass, double& c) {
  const double den = std::max(std::sqrt(vt2 + vreg2), mu * n_load * dt_over_mass);
  if (!(den > 0)) return false;
  c = -mu * n_load / den;
  return true;
}

/// The energy [J/m or J] held by a tangential spring of stiffness k_t
/// carrying force f: f^2 / (2 k_t).
inline double spring_energy(double f, double k_t) {
  return f * f / (2 * k_t);
}

/// Eq. 3.5 as a stick-slip spring: from the old force f_old, the normal load
/// n_load and the tangential displacement increment du of the contactor on
/// the target, the trial force f_old - k_t du capped at mu n_load. Returns
/// the new force; adds its spring energy to `spring` and the slip's
/// dissipation to `slip`: (f_trial - f)(f_old + f) / (2 k_t), the work of the
/// trapezoid force (f_old + f) / 2 over the increment less the change of
/// spring energy (>= 0 while |f_old| <= mu n_load).
inline double stick_slip(double f_old, double n_load, double du, double mu, double k_t,
                         double& spring, double& slip) {
  const double trial = f_old - k_t * du;
  const double cap = mu * n_load;
  const double f = std::clamp(trial, -cap, cap);
  slip += (trial - f) * (f_old + f) / (2 * k_t);
  spring += f * f / (2 * k_t);
  return f;
}

} // namespace rubble::contact::law
