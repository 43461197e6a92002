#pragma once
// Freeze-bond kernels: the failure criterion of an intact (tied) bond point,
// its release into a cohesive pair, and the cohesive softening law (thesis
// section 3.3, Eq. 3.6-3.12; MECHANICS-NOTES section 3; docs/theory/bonds.md).
//
// Conventions. A bond point pairs node a (side a, the body with the smaller
// id) with the coincident node b; the unit normal n points from side a to
// side b. The tie (intact bond) and the cohesive pair put a force g on node
// b and -g on node a. Traction t = -g / l (the force of side b on side a
// per tributary length l: sigma n in continuum terms), so a bond pulled
// apart has t_n = t.n > 0. Opening delta = x_b - x_a (the thesis' x+ - x-),
// delta_n = delta.n, delta_t its tangential part (a vector; in 2D the
// component along t = n rotated by +90 degrees).
//
//   Eq. 3.7  t_e = sqrt(|t_t|^2 / beta^2 + t_n^2)       if t_n >= 0
//            t_e = (|t_t| - mu |t_n|) / beta              if t_n <  0
//   Eq. 3.6  failure when t_e >= sigma_cr, beta = tau_cr / sigma_cr
//   Eq. 3.8  release: f_c0 = s g with s = sigma_cr / t_e (the step
//            overshot; t_e is 1-homogeneous in t, so t_e(s t) = sigma_cr);
//            under compression only the tangential part of s g.
//   Eq. 3.9  delta_e = sqrt(beta^2 |delta_t|^2 + <delta_n>^2)
//   Eq. 3.10 F = F0 (1 - delta_e / delta_f)                 loading
//            F = F0 (1 - delta_m / delta_f) delta_e / delta_m un-/reloading
//   Eq. 3.11 as printed:   g = -F (beta delta_t + <delta_n> n) / delta_e,
//                          F0 = |f_c0|
//            work-conjugate (Ortiz and Pandolfi 1999, scene option):
//                          g = -F (beta^2 delta_t + <delta_n> n) / delta_e,
//                          F0 = the effective force of f_c0 (sigma_cr l
//                          when released in tension)
//   Eq. 3.12 delta_f = 2 G l / F0
//
// Regularisation at release (docs/theory/bonds.md has the reasons and the tests).
// The opening is zero at release, so Eq. 3.11 gives no direction, and the
// un-/reloading stiffness F(delta_m) / delta_m is unbounded as delta_m -> 0.
// Both are resolved by one shift: the law acts on the shifted opening
//   delta' = delta + delta_0 d0,
// d0 the opening direction for which the law's force points along f_c0,
// scaled to unit effective opening, and delta_m starts at delta_0. Then
// - at release the force is exactly f_c0 (continuous), and it keeps f_c0's
//   direction until |delta| is no longer small against delta_0, turning
//   continuously into the law's direction (no switch, no blend weight);
// - the un-/reloading stiffness is at most F0 / delta_0 <= k_cap with
//   delta_0 = max(F0 / k_cap, shift_fraction delta_f), k_cap = k_max
//   divided by beta (as printed) or beta^2 (work-conjugate) when beta > 1
//   (the stiffer direction), k_max = m_red / dt^2 (max_stiffness).
// The envelope runs from (delta_0, F0) to (delta_f, 0), delta_f = 2 G l / F0,
//   F = F0 (delta_f - delta_e') / (delta_f - delta_0)          loading
//   F = F_env(delta_m) delta_e' / delta_m                     un-/reloading
// (Eq. 3.10 with delta_e' for delta_e; as delta_0 -> 0 it is the thesis'
// law), so that the dissipation is exactly G l (times the mode factor) and
// the force is exactly f_c0 at release. The price: the shifted spring holds
// psi_0 = c0 F0 delta_0 / 2 at release without work done on it
// (release_energy; c0 the mode mix of d0); the work of the cohesive force
// from release to break is G l - psi_0, and the energy balance reads
//   work on the point = stored + dissipated - psi_0.
// psi_0 can be drawn out only by pushing the nodes past each other by
// delta_0 (which contact resists); it is c0 shift_fraction G l, or
// c0 F0^2 / (2 k_cap) where the stiffness bound sets delta_0.
//
// Dissipated energy in closed form from the change of delta_m: on the
// envelope dD = -(1/2) q dk with k the secant stiffness and q the quadratic
// form of the (conservative) un-/reloading branch,
//   q = beta^2 |delta_t'|^2 + <delta_n'>^2 (work-conjugate: = delta_e'^2),
//   q = beta |delta_t'|^2 + <delta_n'>^2 (as printed),
// so dD = (1/2) c A d(delta_m), A = F0 delta_f / (delta_f - delta_0), with
// the mode mix c = q / delta_e'^2 (1 for the work-conjugate law; as printed,
// 1 in opening and 1 / beta in sliding) taken at the midpoint of the step.
// Exact for the work-conjugate law and for the printed law at a constant
// mode mix, second order in the step otherwise.
//
// Kernels are pure inline functions of one bond point's data, templated on
// the dimension D (2; 3 for the 3D bonds later); the passes in bond_points.h
// gather, call them and scatter. Units: SI; in 2D forces per metre of
// thickness [N/m], energies [J/m], l [m]; in 3D N, J, and l an area [m^2].

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>

namespace rubble::bonds {

template <int D>
using Vec = std::array<double, D>;

/// State of a bond point. Stored as one byte per point.
enum class BondState : std::uint8_t {
  intact = 0,    ///< tied: its nodes move as one
  softening = 1, ///< released: the cohesive force of Eq. 3.10-3.11 acts
  broken = 2     ///< free: only contact acts across it
};

/// Form of the cohesive force components (Eq. 3.11).
enum class CohesiveLaw : std::uint8_t {
  as_printed = 0,    ///< the thesis' Eq. 3.11 (default): G l in opening, G l / beta in sliding
  work_conjugate = 1 ///< Ortiz and Pandolfi (1999): G l in every mode
};

/// Strength of one bond point.
struct Strength {
  double sigma_cr;        ///< tensile strength [Pa]
  double tau_cr;          ///< shear strength [Pa]
  double fracture_energy; ///< G [J/m^2]
  double beta() const { return tau_cr / sigma_cr; }
};

/// Scene-wide parameters of the bond law.
struct LawParameters {
  double friction = 0; ///< mu of Eq. 3.7 (the contact friction coefficient) [-]
  CohesiveLaw law = CohesiveLaw::as_printed;
  /// Smallest release shift delta_0 / delta_f (used where the stiffness
  /// bound asks for less, e.g. without one) [-], in (0, 0.5].
  double shift_fraction = 1e-3;
};

/// History of one released (softening) bond point, gathered from
/// BondHistory for the kernel.
template <int D>
struct CohesiveState {
  Vec<D> f0{};           ///< force on node b at release, f_c0 [N/m]
  double force0 = 0;     ///< F0: |f_c0| (as printed) or the effective force (work-conjugate) [N/m]
  double delta_f = 0;    ///< effective opening at which the force vanishes, Eq. 3.12 [m]
  double delta_0 = 0;    ///< release shift: effective opening at release [m]
  double delta_m = 0;    ///< largest effective opening reached (>= delta_0) [m]
  double mix = 1;        ///< mode mix c at the last evaluation if it was loading, else -1 [-]
  double dissipated = 0; ///< energy dissipated so far [J/m]
};

/// Normal and tangential parts of a vector v against the unit normal n.
template <int D>
struct Resolved {
  double normal;
  Vec<D> tangential;
  double tangential_norm2() const {
    double s = 0;
    for (int i = 0; i < D; ++i) s += tangential[i] * tangential[i];
    return s;
  }
};

template <int D>
inline Resolved<D> resolve(const Vec<D>& v, const Vec<D>& n) {
  double vn = 0;
  for (int i = 0; i < D; ++i) vn += v[i] * n[i];
  Resolved<D> r{vn, {}};
  for (int i = 0; i < D; ++i) r.tangential[i] = v[i] - vn * n[i];
  return r;
}

/// The 2D tangent: n rotated by +90 degrees.
inline Vec<2> tangent(const Vec<2>& n) {
  return {-n[1], n[0]};
}

/// Largest stiffness [N/m per m] of a spring between two nodes of masses
/// m_a, m_b that the explicit step dt integrates stably with a margin:
/// k_max = m_red (2/dt)^2 / 4, m_red = m_a m_b / (m_a + m_b)
/// (MECHANICS-NOTES section 3; the stability limit is four times this).
inline double max_stiffness(double m_a, double m_b, double dt) {
  return m_a * m_b / ((m_a + m_b) * dt * dt);
}

/// Effective traction of Eq. 3.7 from the normal traction t_n (tension
/// positive) and the magnitude of the tangential traction.
inline double effective_traction(double t_n, double t_t_abs, double beta, double mu) {
  if (t_n >= 0.0) return std::sqrt(t_t_abs * t_t_abs / (beta * beta) + t_n * t_n);
  return (t_t_abs - mu * (-t_n)) / beta;
}

/// Effective traction of an intact bond point from its holding force g (on
/// node b), normal n and tributary length l.
template <int D>
inline double hold_effective_traction(const Vec<D>& g, const Vec<D>& n, double l, double beta,
                                      double mu) {
  const Resolved<D> r = resolve<D>(g, n);
  // t = -g / l
  return effective_traction(-r.normal / l, std::sqrt(r.tangential_norm2()) / l, beta, mu);
}

namespace detail {

/// The release shift delta_0 d0: d0 is the opening direction whose law
/// force on node b points along f0, -(bt delta_t + <delta_n> n) ~ f0 with
/// bt = beta (as printed) or beta^2, scaled to unit effective opening. f0
/// never pushes b away from a (f0.n <= 0: tension, or tangential only under
/// compression), so <delta_n> = delta_n. Also returns the mode mix c0.
template <int D>
inline Vec<D> release_shift(const Vec<D>& f0, const Vec<D>& n, double beta, CohesiveLaw law,
                            double delta_0, double& mix) {
  const Resolved<D> r = resolve<D>(f0, n);
  const double bt = law == CohesiveLaw::as_printed ? beta : beta * beta;
  const double dn = std::max(-r.normal, 0.0);
  double dt2 = 0;
  Vec<D> d;
  for (int i = 0; i < D; ++i) {
    const double ti = -r.tangential[i] / bt;
    dt2 += ti * ti;
    d[i] = ti + dn * n[i];
  }
  const double de2 = beta * beta * dt2 + dn * dn;
  mix = law == CohesiveLaw::as_printed ? (beta * dt2 + dn * dn) / de2 : 1.0;
  const double scale = delta_0 / std::sqrt(de2);
  for (int i = 0; i < D; ++i) d[i] *= scale;
  return d;
}

} // namespace detail

/// Starts the cohesive history of a bond point that failed with holding
/// force g (t_e = hold_effective_traction(...) >= sigma_cr > 0): f_c0 is g
/// scaled to t_e = sigma_cr, only its tangential part under compression;
/// F0 = |f_c0| (as printed) or its effective force l t_e(f_c0 / l) in the
/// tension branch of Eq. 3.7 (work-conjugate: sigma_cr l when released in
/// tension, |f_c0| / beta in compression); delta_f = 2 G l / F0 (Eq. 3.12);
/// delta_0 from the stiffness bound k_max (max_stiffness; +inf for none)
/// and p.shift_fraction, at most delta_f / 2.
template <int D>
inline CohesiveState<D> release(const Vec<D>& g, const Vec<D>& n, double l, double t_e,
                                const Strength& s, const LawParameters& p, double k_max) {
  const double beta = s.beta();
  const double scale = s.sigma_cr / t_e;
  const Resolved<D> r = resolve<D>(g, n);
  CohesiveState<D> c;
  const bool compression = r.normal > 0.0; // g.n > 0 <=> t_n < 0
  for (int i = 0; i < D; ++i) c.f0[i] = scale * (compression ? r.tangential[i] : g[i]);
  const double ft2 = scale * scale * r.tangential_norm2();
  const double fn = compression ? 0.0 : -scale * r.normal; // tension part, >= 0
  const bool printed = p.law == CohesiveLaw::as_printed;
  c.force0 = printed ? std::sqrt(ft2 + fn * fn) : std::sqrt(ft2 / (beta * beta) + fn * fn);
  c.delta_f = 2.0 * s.fracture_energy * l / c.force0;
  // The un-/reloading force k (bt delta_t + <delta_n> n) has stiffness
  // k max(1, bt); k <= F0 / delta_0.
  const double b = std::max(1.0, beta);
  const double k_cap = k_max / (printed ? b : b * b);
  c.delta_0 = std::min(std::max(c.force0 / k_cap, p.shift_fraction * c.delta_f), 0.5 * c.delta_f);
  c.delta_m = c.delta_0;
  detail::release_shift<D>(c.f0, n, beta, p.law, c.delta_0, c.mix);
  c.dissipated = 0.0;
  return c;
}

/// The cohesive kernel: force g on node b (-g on node a) of a softening
/// bond point with opening delta = x_b - x_a, unit normal n and shear factor
/// beta; updates delta_m, the mode mix and the dissipated energy in s.
/// Returns false when the point has broken (delta_m reached delta_f; g = 0
/// and s.dissipated holds the total). Pure and allocation-free; forced
/// inline so that the pass keeps everything in registers.
template <int D>
[[gnu::always_inline]] inline bool cohesive_force(const Vec<D>& delta, const Vec<D>& n, double beta,
                                                  const LawParameters& p, CohesiveState<D>& s,
                                                  Vec<D>& g) {
  const bool printed = p.law == CohesiveLaw::as_printed;
  const double bt = printed ? beta : beta * beta;
  double mix0;
  const Vec<D> shift = detail::release_shift<D>(s.f0, n, beta, p.law, s.delta_0, mix0);
  Vec<D> d;
  for (int i = 0; i < D; ++i) d[i] = delta[i] + shift[i];
  const Resolved<D> r = resolve<D>(d, n);
  const double dn = std::max(r.normal, 0.0);
  const double dt2 = r.tangential_norm2();
  const double de = std::sqrt(beta * beta * dt2 + dn * dn);
  const double span = s.delta_f - s.delta_0;

  // Loading (de >= delta_m >= delta_0 > 0). Within round-off of delta_m
  // (the first evaluation after release sits exactly on it) the point
  // counts as loading, so that the mode mix stays defined whatever the
  // rounding; both branches give the same force there.
  if (de >= s.delta_m * (1.0 - 1e-12)) {
    const double dm_new = std::min(std::max(de, s.delta_m), s.delta_f);
    const double c = printed ? (beta * dt2 + dn * dn) / (de * de) : 1.0;
    // Midpoint mix; after un-/reloading the step's start is not on the
    // envelope, so the current mix (a stale one would make the error first
    // order in the step).
    const double c_mid = s.mix < 0.0 ? c : 0.5 * (s.mix + c);
    s.dissipated += 0.5 * c_mid * s.force0 * s.delta_f / span * (dm_new - s.delta_m);
    s.mix = c;
    s.delta_m = dm_new;
    if (de >= s.delta_f) {
      g.fill(0.0);
      return false;
    }
  } else {
    s.mix = -1.0;
  }
  // Secant stiffness F_env(delta_m) / delta_m: on the envelope (delta_m =
  // de) the envelope's force, below it the un-/reloading line's.
  const double ratio = s.force0 * (s.delta_f - s.delta_m) / (span * s.delta_m);
  for (int i = 0; i < D; ++i) g[i] = -ratio * (bt * r.tangential[i] + dn * n[i]);
  return true;
}

/// Energy stored in the un-/reloading branch of a softening point at
/// opening delta (what it would give back on closing): k q / 2 with
/// k = F_env(delta_m) / delta_m and q of the header.
template <int D>
inline double cohesive_stored_energy(const Vec<D>& delta, const Vec<D>& n, double beta,
                                     CohesiveLaw law, const CohesiveState<D>& s) {
  if (!(s.delta_m < s.delta_f)) return 0.0;
  double mix0;
  const Vec<D> shift = detail::release_shift<D>(s.f0, n, beta, law, s.delta_0, mix0);
  Vec<D> d;
  for (int i = 0; i < D; ++i) d[i] = delta[i] + shift[i];
  const Resolved<D> r = resolve<D>(d, n);
  const double dn = std::max(r.normal, 0.0);
  const double bt = law == CohesiveLaw::as_printed ? beta : beta * beta;
  const double q = bt * r.tangential_norm2() + dn * dn;
  const double k = s.force0 * (s.delta_f - s.delta_m) / ((s.delta_f - s.delta_0) * s.delta_m);
  return 0.5 * k * q;
}

/// Energy psi_0 = c0 F0 delta_0 / 2 the shifted law holds at release
/// without work done on it (see the header).
template <int D>
inline double release_energy(const Vec<D>& n, double beta, CohesiveLaw law,
                             const CohesiveState<D>& s) {
  double mix0;
  detail::release_shift<D>(s.f0, n, beta, law, s.delta_0, mix0);
  return 0.5 * mix0 * s.force0 * s.delta_0;
}

} // namespace rubble::bonds
