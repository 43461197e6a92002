#pragma once
// Potential contact between two triangles: the 2D narrow phase (thesis
// section 3.2: Eq. 3.1-3.2 penalty force from the potential, Eq. 3.3 viscous
// contact damping, the no-tension rule of the lost Eq. 3.4, Eq. 3.5 Coulomb
// friction; derivation in MECHANICS-NOTES section 2).
//
// Target T with area coordinates lambda_i; its potential phi_T = 3 min_i
// lambda_i is 1 at the centroid, 0 on the edges and linear in each of the
// three sub-triangles that the centroid cuts T into. The force on the
// contactor C is Eq. 3.2 as a boundary integral over C's own edges inside T,
//   f_C = -s * int_{edges of C in T} phi_T n_C dl,
// (phi_T vanishes on T's edges, so they add nothing). Each edge of C is
// clipped by T and cut where the minimum of the lambda_i switches; phi_T is
// linear on every piece, so two-point Gauss integrates the nodal loads
// (shape function times phi, quadratic) exactly. At every Gauss point the
// load goes to C's edge nodes through the edge's shape functions and the
// opposite load to T's nodes through lambda_i at that point, so each
// ordering conserves linear and angular momentum on its own. A pair is
// evaluated in both orderings (C = A, T = B and C = B, T = A) and summed.
//
// Penalty energy (per metre of thickness) of one ordering, exact:
//   E = s * int_{C cap T} phi_T dA
//     = s/3 * int_{edges of C in T} phi_T (x - g_T).n_C dl + s/3 * Gamma_o,
// from div((x - g_T) phi_T / 3) = phi_T - 1/3 in each sub-triangle (g_T the
// centroid of T, Gamma_o the overlap area). The contactor's nodal loads are
// exactly -dE/dx_C. The target's are not: moving T's nodes also stretches
// the region on which phi_T is defined, and -dE/dt_i has one more term,
// -E grad(lambda_i), self-equilibrated (no net force, no net moment).
// ContactParams::conservative (default) adds it, which makes the penalty
// force the exact gradient of the energy (energy balance closes, no energy
// pumped into deformable blocks). The target's loads are then
// s int_{C cap T} lambda_i grad(phi_T) dA: Eq. 3.1's force on every area
// element of the overlap with its reaction at that element. With it off, the
// loads are Munjiza's classical ones. Rigid blocks, which reduce nodal loads to a force and a
// torque, see no difference.
//
// Per Gauss point i of an ordering (penalty load magnitude q_i, normal
// n = n_C, relative velocity v_r = v_C - v_T interpolated at the point):
// - Damping (Eq. 3.3): the ordering's damping force c Gamma_o (v_r.n) spread
//   over the points in proportion to q_i, each with its own v_r.n, signed so
//   that it resists approach (v_r.n > 0) and separation.
// - No tension (Eq. 3.4): the normal load f_n,i = -(q_i + damping) along n on
//   C is set to zero where it would pull C towards T. This holds point by
//   point. Where the points of one ordering see the relative motion with
//   opposite signs of v_r.n (a triangle's tilted sides inside a flat face
//   while the pair separates: the sides sweep into the other triangle as its
//   face leaves), damping well above the penalty load clamps the separating
//   points to zero but pushes hard at the approaching ones, and the pair's
//   net force can then pull. Keep c Gamma_o |v_r.n| of the order of the
//   penalty load (about critical damping) or below.
// - Friction (Eq. 3.5), two laws (ContactParams::model):
//   * stick_slip (the model's default): a tangential spring with history per
//     contact key. A key is (ordering, contactor edge): the Gauss points of
//     one edge of C inside T, which share the edge's unit tangent t (the
//     edge direction, n turned anticlockwise). The pair of surface triangles
//     is what persists between steps in potential contact (the Gauss points
//     move with the overlap), so a pair holds 6 keys: A's 3 edges in B, then
//     B's 3 edges in A. The key's history is one number, the tangential
//     force f on C along t [N/m]; being a component along the contactor
//     edge, it turns with the edge (the contact's frame) by itself. At each
//     step, with N = sum_i |f_n,i| over the key's points and
//     du = du_dt * sum_i w_i (v_r,i . t) / sum_i w_i the relative
//     tangential displacement increment of C on T, averaged along the
//     edge's part inside T (w_i the Gauss weights; du_dt = the step that
//     led to the current positions, so du = x(n) - x(n-1) in the leapfrog),
//       f_trial = f_old - k_t du,   f = f_trial clamped to [-mu N, mu N],
//     stick when |f_trial| <= mu N, slip otherwise (Coulomb per key:
//     |f| <= mu N). f is shared among the key's points with the same
//     weights w_i (uniform along the part inside T), each with its reaction
//     on T at the same point (momentum conserved as for the normal load),
//     so the force works on exactly the displacement the spring measures.
//     (Sharing it by |f_n,i| instead moves the force with the load
//     distribution when blocks rock, a follower load that pumps energy:
//     the settled deformable stack of scenes/stack.toml gained kinetic
//     energy from 1e-7 to 1e-4 J/m in 2 s with it, none without.) The
//     spring holds f^2 / (2 k_t) (PairResult::spring_energy) and the slip
//     dissipates
//       D = (f_trial - f) (f_old + f) / (2 k_t)
//     over the increment (PairResult::slip_work): with the force of the
//     leapfrog's work over x(n-1) -> x(n) taken as (f_old + f) / 2, the
//     trapezoid the central difference integrates, the friction's work is
//     exactly -(change of spring energy) - D. D >= 0 whenever
//     |f_old| <= mu N (it can only go negative when the normal load fell
//     below |f_old| / mu and the key reverses past the cap in the same
//     step: it is the discrete work, not a model of it). A key whose edge
//     leaves T, or a pair that stops overlapping, drops its history, and
//     its spring energy counts as dissipated. Below the friction angle a block sticks
//     (it moves only by the spring deflection f / k_t); above it, it slides
//     at mu N exactly.
//   * regularized: a velocity regularisation,
//       f_t,i = -mu |f_n,i| v_t / sqrt(|v_t|^2 + v_reg^2),
//     v_t the tangential part of v_r. Below the friction angle a block does
//     not stick: it creeps at the speed where mu N v / sqrt(v^2 + v_reg^2)
//     balances the driving force T, v = v_reg t / sqrt(mu^2 - t^2) with
//     t = T / N, which vanishes as v_reg -> 0. Choose v_reg well below the
//     speeds of interest.
// Units: positions m, velocities m/s, forces N/m (per metre of thickness),
// penalty s in Pa, damping c in N s/m^4, energy J/m, dissipation W/m.

#include "rubble/contact/geometry2d.h"
#include "rubble/contact/laws.h"

#include <algorithm>
#include <cmath>
#include <span>

namespace rubble::contact {

/// Friction law (see the header comment).
enum class FrictionModel : unsigned char { regularized, stick_slip };

/// Parameters of the contact law. Zero damping or friction disables it.
struct ContactParams {
  double penalty = 0;  ///< s [Pa]
  double damping = 0;  ///< c [N s/m^4] of Eq. 3.3, applied in each ordering
  double friction = 0; ///< mu [-] of Eq. 3.5
  double v_reg = 1e-3; ///< friction regularisation velocity [m/s], > 0
  /// dt / m of the pair (time step over the smallest mass that the contact
  /// moves) [s m/kg]; 0 disables. At speeds below v_reg the regularised
  /// friction is a viscous damper of rate mu |f_n| / v_reg, which an explicit
  /// step integrates stably only while that rate stays below m / dt: the
  /// denominator is kept at least mu |f_n| dt / m, so friction never reverses
  /// the relative sliding velocity within one step (the effective
  /// regularisation velocity then is max(v_reg, mu |f_n| dt / m)).
  double dt_over_mass = 0;
  bool conservative = true; ///< penalty force = -grad(energy) (see above)
  FrictionModel model = FrictionModel::regularized;
  /// stick_slip: tangential spring stiffness k_t of one key [Pa = N/m per
  /// m], > 0 when friction is on.
  double k_t = 0;
  /// stick_slip: the time step [s] that led to the current positions; the
  /// tangential displacement increment of a key is du_dt times its relative
  /// tangential velocity (0: no increment, e.g. the first step).
  double du_dt = 0;
};

/// Tangential spring keys of one pair (stick_slip): A's 3 edges in B, then
/// B's 3 edges in A.
inline constexpr int keys_per_pair = 6;

/// Result of one pair: both orderings summed.
struct PairResult {
  double f[12];       ///< forces [N/m] on A's 3 nodes (x, y each), then B's
  double energy;      ///< penalty energy [J/m] of the pair
  double dissipation; ///< rate [W/m] of work done against damping and (regularized) friction, >= 0
  double spring_energy; ///< stick_slip: energy [J/m] held by the pair's tangential springs
  double slip_work;     ///< stick_slip: energy [J/m] dissipated by slip over the increment
  int npoints;          ///< Gauss points evaluated (both orderings)
};

namespace detail {

/// One ordering: contactor C (positions xc, velocities vc) pushed out of
/// target tg (velocities vt). Adds the loads to fc (C's nodes) and ft (T's
/// nodes), the dissipation rate to diss, the number of points to npoints;
/// returns the ordering's penalty energy. stick_slip: hist holds the
/// ordering's 3 key forces (updated in place; nullptr = no history, each
/// call starts from zero), and the spring energy and slip work are added to
/// spring and slip.
inline double push_out(const double* xc, const double* vc, const AreaCoords& tg, const double* vt,
                       double overlap, const ContactParams& prm, double* fc, double* ft,
                       double& diss, int& npoints, double* hist, double& spring, double& slip) {
  GaussPoint gp[max_points];
  double n[6];
  const int np = gauss_points(xc, tg, gp, n);
  npoints += np;
  const double mu = prm.friction;
  const bool sticky = mu > 0 && prm.model == FrictionModel::stick_slip;
  if (sticky && hist) {
    // Keys without a point this step: the contact of that edge ended.
    bool live[3] = {false, false, false};
    for (int k = 0; k < np; ++k) live[gp[k].edge] = true;
    for (int e = 0; e < 3; ++e)
      if (!live[e] && hist[e] != 0) {
        slip += law::spring_energy(hist[e], prm.k_t);
        hist[e] = 0;
      }
  }
  if (np == 0 && overlap <= 0) return 0.0;
  const double s = prm.penalty;
  const double gx = (tg.t[0] + tg.t[2] + tg.t[4]) / 3, gy = (tg.t[1] + tg.t[3] + tg.t[5]) / 3;
  double sum_q = 0, eb = 0;
  for (int k = 0; k < np; ++k) {
    const GaussPoint& p = gp[k];
    const double wphi = p.w * p.phi;
    sum_q += wphi;
    eb += wphi * ((p.x - gx) * n[2 * p.edge] + (p.y - gy) * n[2 * p.edge + 1]);
  }
  sum_q *= s;
  const double energy = s * (eb + overlap) / 3;
  // Damping per unit penalty load: the ordering's c Gamma_o shared out in
  // proportion to q_i.
  const double cq = law::damping_per_load(prm.damping, overlap, sum_q);
  const double vreg2 = prm.v_reg * prm.v_reg;
  // stick_slip: per point its share weight w_i; per key the normal load,
  // the weight and the weighted tangential velocity.
  double share_w[max_points];
  double key_n[3] = {0, 0, 0}, key_v[3] = {0, 0, 0}, key_w[3] = {0, 0, 0};
  for (int k = 0; k < np; ++k) {
    const GaussPoint& p = gp[k];
    const int a = p.edge, b = (p.edge + 1) % 3;
    const double nx = n[2 * a], ny = n[2 * a + 1];
    const double q = s * p.w * p.phi;
    const double na = 1 - p.nb, nb = p.nb;
    double fx, fy;
    if (cq == 0 && mu == 0) {
      fx = -q * nx;
      fy = -q * ny;
    } else {
      const double vrx =
          na * vc[2 * a] + nb * vc[2 * b] - p.lam[0] * vt[0] - p.lam[1] * vt[2] - p.lam[2] * vt[4];
      const double vry = na * vc[2 * a + 1] + nb * vc[2 * b + 1] - p.lam[0] * vt[1] -
                         p.lam[1] * vt[3] - p.lam[2] * vt[5];
      const double vn = vrx * nx + vry * ny;
      // Normal load on C along n: the penalty pushes (negative), damping
      // opposes the normal relative velocity; never a pull (Eq. 3.4).
      const double fn = law::normal_load(q, cq, vn);
      fx = fn * nx;
      fy = fn * ny;
      double work = (fn + q) * vn; // power of the non-penalty normal part
      if (sticky) {
        // Tangent t = (-ny, nx): the edge direction.
        share_w[k] = p.w;
        key_n[a] -= fn;
        key_w[a] += p.w;
        key_v[a] += p.w * (nx * vry - ny * vrx);
      } else if (mu > 0) {
        const double vtx = vrx - vn * nx, vty = vry - vn * ny;
        const double vt2 = vtx * vtx + vty * vty;
        double c;
        if (law::regularized_friction(mu, -fn, vt2, vreg2, prm.dt_over_mass, c)) {
          fx += c * vtx;
          fy += c * vty;
          work += c * vt2;
        }
      }
      diss -= work;
    }
    fc[2 * a] += na * fx;
    fc[2 * a + 1] += na * fy;
    fc[2 * b] += nb * fx;
    fc[2 * b + 1] += nb * fy;
    for (int i = 0; i < 3; ++i) {
      ft[2 * i] -= p.lam[i] * fx;
      ft[2 * i + 1] -= p.lam[i] * fy;
    }
  }
  if (sticky && np > 0) {
    // Key forces, then each shared among its points by w_i / sum w.
    double share[3] = {0, 0, 0};
    bool live[3] = {false, false, false};
    for (int k = 0; k < np; ++k) live[gp[k].edge] = true;
    for (int e = 0; e < 3; ++e) {
      if (!live[e]) continue;
      const double nl = key_n[e];
      const double du = key_w[e] > 0 ? prm.du_dt * key_v[e] / key_w[e] : 0.0;
      const double f_old = hist ? hist[e] : 0.0;
      const double f = law::stick_slip(f_old, nl, du, mu, prm.k_t, spring, slip);
      if (hist) hist[e] = f;
      share[e] = key_w[e] > 0 ? f / key_w[e] : 0.0;
    }
    for (int k = 0; k < np; ++k) {
      const GaussPoint& p = gp[k];
      const int a = p.edge, b = (p.edge + 1) % 3;
      const double ftk = share[a] * share_w[k];
      if (ftk == 0) continue;
      const double fx = -n[2 * a + 1] * ftk, fy = n[2 * a] * ftk;
      const double na = 1 - p.nb, nb = p.nb;
      fc[2 * a] += na * fx;
      fc[2 * a + 1] += na * fy;
      fc[2 * b] += nb * fx;
      fc[2 * b + 1] += nb * fy;
      for (int i = 0; i < 3; ++i) {
        ft[2 * i] -= p.lam[i] * fx;
        ft[2 * i + 1] -= p.lam[i] * fy;
      }
    }
  }
  if (prm.conservative) {
    // -dE/dt_i beyond the pointwise reaction: the stretch of T's potential.
    for (int i = 0; i < 3; ++i) {
      ft[2 * i] -= energy * tg.grad_x(i);
      ft[2 * i + 1] -= energy * tg.grad_y(i);
    }
  }
  return energy;
}

/// Drops the history of a pair that does not overlap: its spring energy
/// is dissipated.
inline void release_history(double* hist, double k_t, double& slip) {
  if (!hist) return;
  for (int e = 0; e < keys_per_pair; ++e)
    if (hist[e] != 0) {
      slip += law::spring_energy(hist[e], k_t);
      hist[e] = 0;
    }
}

} // namespace detail

/// Area [m^2] of the intersection of two counter-clockwise triangles (0 when
/// either has non-positive area).
inline double overlap_area(std::span<const double, 6> xa, std::span<const double, 6> xb) {
  detail::AreaCoords b;
  if (!b.set(xb.data())) return 0.0;
  return detail::overlap_area(xa.data(), b);
}

/// One ordering alone: contactor C pushed out of target T, given their
/// overlap area (overlap_area(xc, xt)). Adds the loads to fc and ft, the
/// dissipation rate to dissipation and the points to npoints; returns the
/// ordering's penalty energy. For tests and for one-sided contact; a pair
/// of cells takes contact_tri_tri. stick_slip friction starts from a zero
/// history here.
inline double push_out(std::span<const double, 6> xc, std::span<const double, 6> vc,
                       std::span<const double, 6> xt, std::span<const double, 6> vt, double overlap,
                       const ContactParams& prm, std::span<double, 6> fc, std::span<double, 6> ft,
                       double& dissipation, int& npoints) {
  detail::AreaCoords t;
  if (!t.set(xt.data())) return 0.0;
  double spring = 0, slip = 0;
  return detail::push_out(xc.data(), vc.data(), t, vt.data(), overlap, prm, fc.data(), ft.data(),
                          dissipation, npoints, nullptr, spring, slip);
}

/// Contact of triangles A and B (vertices counter-clockwise, x0 y0 x1 y1 x2
/// y2; velocities alike), both orderings. Returns false, with zero forces,
/// energy and dissipation, when their overlap has no area (apart, touching,
/// or a triangle of non-positive area). stick_slip friction: hist holds the
/// pair's keys_per_pair key forces [N/m], updated in place (a pair that
/// does not overlap drops them, out.slip_work taking their energy); nullptr
/// starts from zero and keeps nothing. Allocates nothing.
inline bool contact_tri_tri(std::span<const double, 6> xa, std::span<const double, 6> va,
                            std::span<const double, 6> xb, std::span<const double, 6> vb,
                            const ContactParams& prm, PairResult& out, double* hist = nullptr) {
  std::fill(std::begin(out.f), std::end(out.f), 0.0);
  out.energy = 0;
  out.dissipation = 0;
  out.spring_energy = 0;
  out.slip_work = 0;
  out.npoints = 0;
  const bool sticky = prm.friction > 0 && prm.model == FrictionModel::stick_slip;
  auto apart = [&] {
    if (sticky) detail::release_history(hist, prm.k_t, out.slip_work);
    return false;
  };
  // Fast reject: bounding boxes apart.
  const double amin_x = std::min({xa[0], xa[2], xa[4]}), amax_x = std::max({xa[0], xa[2], xa[4]});
  const double bmin_x = std::min({xb[0], xb[2], xb[4]}), bmax_x = std::max({xb[0], xb[2], xb[4]});
  if (amax_x < bmin_x || bmax_x < amin_x) return apart();
  const double amin_y = std::min({xa[1], xa[3], xa[5]}), amax_y = std::max({xa[1], xa[3], xa[5]});
  const double bmin_y = std::min({xb[1], xb[3], xb[5]}), bmax_y = std::max({xb[1], xb[3], xb[5]});
  if (amax_y < bmin_y || bmax_y < amin_y) return apart();
  // Work relative to a vertex of A: coordinates far from the origin would
  // otherwise lose digits in every cross product.
  const double ox = xa[0], oy = xa[1];
  double a[6], b[6];
  for (int k = 0; k < 6; k += 2) {
    a[k] = xa[k] - ox;
    a[k + 1] = xa[k + 1] - oy;
    b[k] = xb[k] - ox;
    b[k + 1] = xb[k + 1] - oy;
  }
  detail::AreaCoords ta, tb;
  if (!ta.set(a) || !tb.set(b)) return apart();
  const double overlap = detail::overlap_area(a, tb);
  if (!(overlap > 0)) return apart();
  double* ha = sticky && hist ? hist : nullptr;
  out.energy = detail::push_out(a, va.data(), tb, vb.data(), overlap, prm, out.f, out.f + 6,
                                out.dissipation, out.npoints, ha, out.spring_energy, out.slip_work);
  out.energy +=
      detail::push_out(b, vb.data(), ta, va.data(), overlap, prm, out.f + 6, out.f, out.dissipation,
                       out.npoints, ha ? ha + 3 : nullptr, out.spring_energy, out.slip_work);
  return true;
}

} // namespace rubble::contact
