#pragma once
// The constant-strain triangle (CST) in plane strain with large rigid motion
// (thesis section 3.4, after Munjiza 2004; MECHANICS-NOTES section 1).
//
// Formulation (co-rotational, hyperelastic, objective):
//   F = Ds Dm^-1,  Ds = [x1-x0, x2-x0],  Dm = [X1-X0, X2-X0]
//   F = R U (closed-form polar decomposition, theta = atan2(F21-F12, F11+F22))
//   E = U - I (Biot strain),  T = lambda tr(E) I + 2 mu E,  P = R T
//   W = A0 (lambda/2 tr(E)^2 + mu E:E)      (strain energy per metre)
//   viscous damping: L = Fdot F^-1, D = sym(L), sigma_v = eta D,
//                    P_v = det(F) sigma_v F^-T
//   nodal internal force f_a = -A0 (P + P_v) g_a, g_a the reference
//   gradients of the shape functions (rows of Dm^-1; g_0 = -g_1 - g_2).
// P = R T is exactly dW/dF (T commutes with U), so the elastic forces are
// minus the gradient of W: energy is conserved by the elastic part, and a
// rigid motion gives U = I, hence no strain, no stress, no force. The
// kernel evaluates an equivalent, cheaper form (see cst_kernel); energy and
// stress output use the form above, so the tests compare the two.
//
// Data are flat: 2 coordinates per node, 3 node ids per cell, 4 doubles of
// Dm^-1 (row-major) and one reference area per cell. The kernel is a pure
// inline function of one cell's data; the passes in cst.cpp gather, call it
// and scatter, without allocating. Units: SI, forces per metre of
// out-of-plane thickness [N/m], energies [J/m], powers [W/m].

#include "rubble/fem/material.h"

#include <cmath>
#include <cstdint>
#include <span>
#include <vector>

namespace rubble::fem {

/// A cell is refused when its reference area is at most this fraction of its
/// squared longest edge. An equilateral triangle has 0.43; 1e-10 only
/// catches cells that are degenerate to round-off (collinear nodes), whose
/// Dm^-1 would be meaningless, and inverted (clockwise) cells.
inline constexpr double cst_degenerate_area_ratio = 1e-10;

/// Per-cell constants of the reference configuration.
struct CstGeometry {
  std::vector<double> dm_inv; ///< Dm^-1 row-major, 4 per cell [1/m]
  std::vector<double> area0;  ///< reference area A0 > 0, 1 per cell [m^2]
  std::int32_t num_cells() const { return static_cast<std::int32_t>(area0.size()); }
};

/// Dm^-1 and A0 of every cell from reference coordinates X (2 per node) and
/// cells (3 node ids per cell, counter-clockwise). Throws rubble::InputError
/// for a node id out of range, or for a cell whose area is <= 1e-10 of its
/// squared longest edge (degenerate or clockwise, i.e. inverted), naming the
/// cell and its node coordinates.
CstGeometry precompute_cst(std::span<const double> X, std::span<const std::int32_t> cells);

namespace detail {

/// A 2x2 matrix [xx xy; yx yy].
struct Mat2 {
  double xx, xy, yx, yy;
};

/// [p1-p0, p2-p0] Dm^-1 for p = 3 points (x: F; v: its rate Fdot).
inline Mat2 edge_gradient(const double* p, const double* dm_inv) {
  const double e1x = p[2] - p[0], e1y = p[3] - p[1];
  const double e2x = p[4] - p[0], e2y = p[5] - p[1];
  return {e1x * dm_inv[0] + e2x * dm_inv[2], e1x * dm_inv[1] + e2x * dm_inv[3],
          e1y * dm_inv[0] + e2y * dm_inv[2], e1y * dm_inv[1] + e2y * dm_inv[3]};
}

/// Symmetric 2x2 tensor [xx xy; xy yy].
struct Sym2 {
  double xx, yy, xy;
};

/// Biot strain E = R^T F - I with R the rotation by (co, si) = (cos, sin)
/// theta. U = R^T F is symmetric analytically for this theta; the average of
/// the off-diagonal terms removes the round-off asymmetry.
inline Sym2 biot_strain(const Mat2& F, double co, double si) {
  return {co * F.xx + si * F.yx - 1.0, co * F.yy - si * F.xy - 1.0,
          0.5 * (co * F.xy + si * F.yy - si * F.xx + co * F.yx)};
}

/// Biot stress T = lambda tr(E) I + 2 mu E.
inline Sym2 biot_stress(const Sym2& e, const ElasticMaterial& m) {
  const double lt = m.lambda * (e.xx + e.yy);
  return {lt + 2.0 * m.mu * e.xx, lt + 2.0 * m.mu * e.yy, 2.0 * m.mu * e.xy};
}

/// P = R T.
inline Mat2 rotate(const Sym2& t, double co, double si) {
  return {co * t.xx - si * t.xy, co * t.xy - si * t.yy, si * t.xx + co * t.xy,
          si * t.xy + co * t.yy};
}

/// -A0 P with P = R T written as 2 mu F + (lambda (r - 2) - 2 mu) R: since
/// tr U = tr(R^T F) = (c^2 + s^2) / r = r, tr E = r - 2 and
/// R T = lambda tr(E) R + 2 mu (R U - R) = 2 mu F + (lambda tr(E) - 2 mu) R.
/// R = [c -s; s c] / r with c = F11 + F22, s = F21 - F12, inv_r = 1 / r.
inline Mat2 minus_a0_piola(const Mat2& F, double c, double s, double r, double inv_r, double area0,
                           const ElasticMaterial& m) {
  const double a = -2.0 * m.mu * area0;
  const double b = -area0 * (m.lambda * (r - 2.0) - 2.0 * m.mu) * inv_r;
  return {a * F.xx + b * c, a * F.xy - b * s, a * F.yx + b * s, a * F.yy + b * c};
}

/// The elastic-only forces of a cell with det F <= 0 (or NaN coordinates):
/// off the hot path. The co-rotational stress is still defined when F is not
/// a scaled reflection (r > 0) and pushes the cell back; the viscous term
/// needs F^-1 and is left out. Forces are zero when r = 0 or NaN.
inline void inverted_cell_forces(const Mat2& F, const double* dm_inv, double area0,
                                 const ElasticMaterial& m, double* f) {
  const double c = F.xx + F.yy, s = F.yx - F.xy;
  const double r = std::sqrt(c * c + s * s);
  if (!(r > 0.0) || !std::isfinite(r)) {
    for (int i = 0; i < 6; ++i) f[i] = 0.0;
    return;
  }
  const Mat2 P = minus_a0_piola(F, c, s, r, 1.0 / r, area0, m);
  f[2] = P.xx * dm_inv[0] + P.xy * dm_inv[1];
  f[3] = P.yx * dm_inv[0] + P.yy * dm_inv[1];
  f[4] = P.xx * dm_inv[2] + P.xy * dm_inv[3];
  f[5] = P.yx * dm_inv[2] + P.yy * dm_inv[3];
  f[0] = -f[2] - f[4];
  f[1] = -f[3] - f[5];
}

} // namespace detail

/// The CST kernel: internal forces f (3 nodes x 2, [N/m]) of one cell from
/// its node positions x and velocities v (3 x 2 each), its Dm^-1 and A0, and
/// its material. Returns false when the cell is inverted (det F <= 0, or
/// NaN coordinates); f then holds only the elastic co-rotational force
/// (finite, restoring) for the caller to report, not to trust.
///
/// Evaluated in the cheapest equivalent form (the passes run it for every
/// cell and step):
/// - elastic: f_a = -A0 P g_a with P = 2 mu F + (lambda (r - 2) - 2 mu) R
///   (detail::minus_a0_piola), no explicit U, E or T;
/// - viscous: A0 P_v g_a = A0 det(F) sigma_v F^-T g_a = (1/2) sigma_v n_a, with
///   n_1 = (d2y, -d2x), n_2 = (-d1y, d1x) from the current edges d1, d2
///   (F^-T g_a = Ds^-T e_a and det Ds = 2 A0 det F); and
///   sigma_v = eta sym(dV Ds^-1), dV = [v1-v0, v2-v0], since
///   L = Fdot F^-1 = dV Dm^-1 Dm Ds^-1.
/// One square root and one division: cos and sin of theta are
/// (F11 + F22, F21 - F12) / r, and 1/r and 1/det Ds share one reciprocal.
/// Forced inline: GCC 12 otherwise keeps it out of line (it is large), and
/// the call per cell costs about a fifth of the pass.
///
/// power != nullptr: also adds the cell's viscous dissipation rate
/// A sigma_v:D [W/m] to *power (the quantity of cst_cell_damping_power, from
/// the kernel's own terms: A = det Ds / 2, D = sym(M) / det Ds, so
/// A sigma_v:D = k |sym M|^2 with k below; nothing for an inverted cell).
[[gnu::always_inline]] inline bool cst_kernel(const double x[6], const double v[6],
                                              const double dm_inv[4], double area0,
                                              const ElasticMaterial& m, double f[6],
                                              double* power = nullptr) {
  using namespace detail;
  const double d1x = x[2] - x[0], d1y = x[3] - x[1];
  const double d2x = x[4] - x[0], d2y = x[5] - x[1];
  const Mat2 F = {d1x * dm_inv[0] + d2x * dm_inv[2], d1x * dm_inv[1] + d2x * dm_inv[3],
                  d1y * dm_inv[0] + d2y * dm_inv[2], d1y * dm_inv[1] + d2y * dm_inv[3]};
  // det Ds = 2 A det F has the sign of det F (A0 > 0).
  const double det_ds = d1x * d2y - d2x * d1y;
  if (!(det_ds > 0.0)) [[unlikely]] {
    inverted_cell_forces(F, dm_inv, area0, m, f);
    return false;
  }
  // det F > 0 implies r > 0: r = 0 needs F22 = -F11 and F12 = F21, so det F <= 0.
  const double c = F.xx + F.yy, s = F.yx - F.xy;
  const double r = std::sqrt(c * c + s * s);
  const double q = 1.0 / (r * det_ds);
  const Mat2 P = minus_a0_piola(F, c, s, r, det_ds * q, area0, m);
  double f1x = P.xx * dm_inv[0] + P.xy * dm_inv[1];
  double f1y = P.yx * dm_inv[0] + P.yy * dm_inv[1];
  double f2x = P.xx * dm_inv[2] + P.xy * dm_inv[3];
  double f2y = P.yx * dm_inv[2] + P.yy * dm_inv[3];
  if (m.eta > 0.0) {
    const double w1x = v[2] - v[0], w1y = v[3] - v[1];
    const double w2x = v[4] - v[0], w2y = v[5] - v[1];
    // M = dV adj(Ds), adj(Ds) = [d2y -d2x; -d1y d1x]; sigma_v / 2 = k sym(M).
    const double mxx = w1x * d2y - w2x * d1y, myy = w2y * d1x - w1y * d2x;
    const double mxy = w2x * d1x - w1x * d2x, myx = w1y * d2y - w2y * d1y;
    const double k = 0.5 * m.eta * r * q;
    const double sxx = k * mxx, syy = k * myy, sxy = 0.5 * k * (mxy + myx);
    f1x -= sxx * d2y - sxy * d2x;
    f1y -= sxy * d2y - syy * d2x;
    f2x -= sxy * d1x - sxx * d1y;
    f2y -= syy * d1x - sxy * d1y;
    if (power) {
      const double hxy = 0.5 * (mxy + myx);
      *power += k * (mxx * mxx + myy * myy + 2.0 * hxy * hxy);
    }
  }
  f[0] = -f1x - f2x;
  f[1] = -f1y - f2y;
  f[2] = f1x;
  f[3] = f1y;
  f[4] = f2x;
  f[5] = f2y;
  return true;
}

/// Strain energy A0 W(U) of one cell [J/m] (any F with r > 0, else 0).
inline double cst_cell_strain_energy(const double x[6], const double dm_inv[4], double area0,
                                     const ElasticMaterial& m) {
  using namespace detail;
  const Mat2 F = edge_gradient(x, dm_inv);
  const double c = F.xx + F.yy, s = F.yx - F.xy;
  const double r = std::sqrt(c * c + s * s);
  if (!(r > 0.0)) return 0.0;
  const Sym2 e = biot_strain(F, c / r, s / r);
  const double tr = e.xx + e.yy;
  return area0 *
         (0.5 * m.lambda * tr * tr + m.mu * (e.xx * e.xx + e.yy * e.yy + 2.0 * e.xy * e.xy));
}

/// Rate of viscous dissipation A sigma_v:D = A eta D:D of one cell [W/m],
/// A = det(F) A0 the current area (0 for an inverted cell).
inline double cst_cell_damping_power(const double x[6], const double v[6], const double dm_inv[4],
                                     double area0, const ElasticMaterial& m) {
  using namespace detail;
  const Mat2 F = edge_gradient(x, dm_inv);
  const double J = F.xx * F.yy - F.xy * F.yx;
  if (!(J > 0.0)) return 0.0;
  const Mat2 Fd = edge_gradient(v, dm_inv);
  const double dxx = (Fd.xx * F.yy - Fd.xy * F.yx) / J;
  const double dyy = (Fd.yy * F.xx - Fd.yx * F.xy) / J;
  const double dxy = 0.5 * ((Fd.xy * F.xx - Fd.xx * F.xy) + (Fd.yx * F.yy - Fd.yy * F.yx)) / J;
  return J * area0 * m.eta * (dxx * dxx + dyy * dyy + 2.0 * dxy * dxy);
}

/// Number of values cst_cauchy_stress writes per cell.
inline constexpr int cst_stress_size = 5;

/// Cauchy stress of one cell, sigma = (P + P_v) F^T / det F, as
/// {sigma_xx, sigma_yy, sigma_xy, sigma_zz, von Mises} [Pa]. In plane strain
/// the out-of-plane Biot stress is lambda tr(E) and the rotation leaves z
/// alone, so sigma_zz = lambda tr(E) / det F (the viscous stress has no zz
/// part: D_zz = 0). v == nullptr leaves out the viscous stress. An inverted
/// cell gets NaN.
inline void cst_cell_cauchy_stress(const double x[6], const double* v, const double dm_inv[4],
                                   const ElasticMaterial& m, double out[5]) {
  using namespace detail;
  const Mat2 F = edge_gradient(x, dm_inv);
  const double J = F.xx * F.yy - F.xy * F.yx;
  if (!(J > 0.0)) {
    for (int i = 0; i < cst_stress_size; ++i) out[i] = std::nan("");
    return;
  }
  const double c = F.xx + F.yy, s = F.yx - F.xy;
  const double r = std::sqrt(c * c + s * s);
  const double co = c / r, si = s / r;
  const Sym2 e = biot_strain(F, co, si);
  const Sym2 t = biot_stress(e, m);
  const Mat2 P = rotate(t, co, si);
  // sigma = P F^T / J, symmetric analytically (R T U R^T with T U = U T).
  double sxx = (P.xx * F.xx + P.xy * F.xy) / J;
  double syy = (P.yx * F.yx + P.yy * F.yy) / J;
  double sxy = 0.5 * ((P.xx * F.yx + P.xy * F.yy) + (P.yx * F.xx + P.yy * F.xy)) / J;
  if (v != nullptr && m.eta > 0.0) {
    const Mat2 Fd = edge_gradient(v, dm_inv);
    sxx += m.eta * (Fd.xx * F.yy - Fd.xy * F.yx) / J;
    syy += m.eta * (Fd.yy * F.xx - Fd.yx * F.xy) / J;
    sxy += m.eta * 0.5 * ((Fd.xy * F.xx - Fd.xx * F.xy) + (Fd.yx * F.yy - Fd.yy * F.yx)) / J;
  }
  const double szz = m.lambda * (e.xx + e.yy) / J;
  out[0] = sxx;
  out[1] = syy;
  out[2] = sxy;
  out[3] = szz;
  out[4] = std::sqrt(
      0.5 * ((sxx - syy) * (sxx - syy) + (syy - szz) * (syy - szz) + (szz - sxx) * (szz - sxx)) +
      3.0 * sxy * sxy);
}

// ---------------------------------------------------------------------------
// Passes over cells. Common arguments: cells (3 node ids per cell),
// cell_material (material index per cell), materials, and node fields with
// 2 values per node (x current positions [m], v velocities [m/s]).

/// Adds the internal forces of every cell into f (2 per node) [N/m].
/// Returns -1, or the id of the first cell found inverted (det F <= 0 or
/// NaN); the loop always completes, so f stays finite for the caller to save.
std::int32_t cst_internal_forces(const CstGeometry& geometry, std::span<const std::int32_t> cells,
                                 std::span<const std::int32_t> cell_material,
                                 std::span<const ElasticMaterial> materials,
                                 std::span<const double> x, std::span<const double> v,
                                 std::span<double> f);

/// The same over a subset of cells (ids into cells: the deformable ones).
std::int32_t cst_internal_forces(const CstGeometry& geometry, std::span<const std::int32_t> cells,
                                 std::span<const std::int32_t> cell_material,
                                 std::span<const ElasticMaterial> materials,
                                 std::span<const std::int32_t> subset, std::span<const double> x,
                                 std::span<const double> v, std::span<double> f);

/// The subset pass that also returns the viscous dissipation rate of the
/// cells [W/m] in *damping_power (the sum over the subset of
/// cst_cell_damping_power, evaluated from the force kernel's terms: equal to
/// round-off, one pass instead of two).
std::int32_t cst_internal_forces(const CstGeometry& geometry, std::span<const std::int32_t> cells,
                                 std::span<const std::int32_t> cell_material,
                                 std::span<const ElasticMaterial> materials,
                                 std::span<const std::int32_t> subset, std::span<const double> x,
                                 std::span<const double> v, std::span<double> f,
                                 double* damping_power);

/// Element forces without the scatter, for threaded passes: cells subset[i]
/// for i in [begin, end); writes the 6 nodal forces of subset[i] to
/// fe[6 i .. 6 i + 5] (fe indexed like subset) and adds the viscous
/// dissipation rate of the range to *damping_power when not null. Returns
/// the first inverted cell of the range (subset order), or -1.
std::int32_t cst_element_forces(const CstGeometry& geometry, std::span<const std::int32_t> cells,
                                std::span<const std::int32_t> cell_material,
                                std::span<const ElasticMaterial> materials,
                                std::span<const std::int32_t> subset, std::size_t begin,
                                std::size_t end, std::span<const double> x,
                                std::span<const double> v, double* fe, double* damping_power);

/// Elastic strain energy, sum of A0 W(U) [J/m].
double cst_strain_energy(const CstGeometry& geometry, std::span<const std::int32_t> cells,
                         std::span<const std::int32_t> cell_material,
                         std::span<const ElasticMaterial> materials, std::span<const double> x);

/// Rate of viscous dissipation, sum of A sigma_v:D [W/m] (>= 0): the power
/// that the viscous forces take out of the kinetic energy.
double cst_damping_power(const CstGeometry& geometry, std::span<const std::int32_t> cells,
                         std::span<const std::int32_t> cell_material,
                         std::span<const ElasticMaterial> materials, std::span<const double> x,
                         std::span<const double> v);

/// Cauchy stress per cell, cst_stress_size (5) values per cell into stress:
/// sigma_xx, sigma_yy, sigma_xy, sigma_zz, von Mises [Pa]. An empty v gives
/// the elastic stress only; an inverted cell gets NaN.
void cst_cauchy_stress(const CstGeometry& geometry, std::span<const std::int32_t> cells,
                       std::span<const std::int32_t> cell_material,
                       std::span<const ElasticMaterial> materials, std::span<const double> x,
                       std::span<const double> v, std::span<double> stress);

/// Lumped (row-sum) mass: rho A0 / 3 to each node of each cell [kg/m],
/// 1 value per node.
std::vector<double> lumped_mass(const CstGeometry& geometry, std::span<const std::int32_t> cells,
                                std::span<const std::int32_t> cell_material,
                                std::span<const ElasticMaterial> materials, std::int32_t num_nodes);

/// The critical time step of the element pass and the cell that sets it.
struct StableStep {
  double dt;         ///< [s]; +inf when there are no cells
  std::int32_t cell; ///< -1 when there are no cells
};

/// dt_crit = min over cells of (h_min / c_p) (sqrt(1 + xi^2) - xi), h_min
/// the smallest altitude of the cell in the configuration x (use the
/// reference X for the initial estimate), c_p the P-wave speed and
/// xi = eta / (rho c_p h_min) the damping ratio of the cell's highest mode.
/// A cell with area <= 0 in x gives dt = 0.
///
/// This is an estimate, not a bound: the exact limit 2 / omega_max of a free
/// cell with lumped mass (which bounds any mesh, and which a one-cell body
/// reaches) is down to (2/3) sqrt((lambda + 2 mu) / (lambda + mu)) of it, the
/// uniform dilatation of an equilateral cell: 0.79 at nu = 0.3, 2/3 as
/// nu -> 0.5, and never below 2/3 (tests/unit/test_cst.cpp). The stepper's
/// safety factor must therefore be at most 2/3.
StableStep cst_stable_step(std::span<const double> x, std::span<const std::int32_t> cells,
                           std::span<const std::int32_t> cell_material,
                           std::span<const ElasticMaterial> materials);

} // namespace rubble::fem
