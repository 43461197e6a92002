#pragma once
// Gravity and buoyancy as body forces on linear triangles (thesis 3.5: in 2D
// FEM-DEM both act as body forces).
//
// Buoyancy uses the exact submerged part of each triangle, cut by the still
// water line y = y_w: the hydrostatic body force rho_w g on the submerged
// region is distributed to the nodes by the exact integral of the linear
// shape functions over it. The water is hydrostatic only: no added mass, no
// waves. Forces per metre of thickness [N/m], energies [J/m].

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <span>

namespace rubble::loads {

/// Submerged part of the triangle (x, 2 per corner) below y = y_w.
/// area: submerged area [m^2/m]; w[a] = integral of N_a over it (sums to
/// area); depth_moment = integral of (y_w - y) over it [m^3/m].
struct Submerged {
  double area = 0;
  double w[3] = {0, 0, 0};
  double depth_moment = 0;
};

namespace detail {
// Adds the sub-triangle (p, q, r) (given with the area coordinates of its
// corners in the parent, l*) to s. Shape functions are linear, so the
// integral of N_a over a sub-triangle is its area times the mean of N_a at
// its corners.
// Forced inline (GCC 12 keeps it out of line otherwise: a call per cell).
[[gnu::always_inline]] inline void add_sub(Submerged& s, const double p[2], const double q[2],
                                           const double r[2], const double lp[3],
                                           const double lq[3], const double lr[3], double yw) {
  const double a = 0.5 * std::abs((q[0] - p[0]) * (r[1] - p[1]) - (r[0] - p[0]) * (q[1] - p[1]));
  s.area += a;
  for (int k = 0; k < 3; ++k) s.w[k] += a * (lp[k] + lq[k] + lr[k]) / 3.0;
  s.depth_moment += a * (yw - (p[1] + q[1] + r[1]) / 3.0);
}
// A wholly submerged triangle (x_i, y_i): add_sub of the whole triangle
// without the area-coordinate bookkeeping, the same values bit for bit
// (w = a (1 + 0 + 0) / 3 = a / 3), written in place.
[[gnu::always_inline]] inline void whole(Submerged& s, double x0, double y0, double x1, double y1,
                                         double x2, double y2, double yw) {
  const double a = 0.5 * std::abs((x1 - x0) * (y2 - y0) - (x2 - x0) * (y1 - y0));
  s.area = a;
  s.w[0] = s.w[1] = s.w[2] = a / 3.0;
  s.depth_moment = a * (yw - (y0 + y1 + y2) / 3.0);
}
} // namespace detail

// Forced inline as add_sub: the per-cell call of the buoyancy pass.
[[gnu::always_inline]] inline Submerged submerged_part(const double x[6], double yw) {
  Submerged s;
  const double* p[3] = {x, x + 2, x + 4};
  int below = 0;
  for (int i = 0; i < 3; ++i) below += p[i][1] < yw;
  static constexpr double L[3][3] = {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
  if (below == 0) return s;
  if (below == 3) {
    detail::whole(s, x[0], x[1], x[2], x[3], x[4], x[5], yw);
    return s;
  }
  // Rotate so that corner i0 is the odd one out (alone on its side).
  int i0 = 0;
  for (int i = 0; i < 3; ++i) {
    const bool bi = p[i][1] < yw;
    if ((below == 1 && bi) || (below == 2 && !bi)) i0 = i;
  }
  const int i1 = (i0 + 1) % 3, i2 = (i0 + 2) % 3;
  // Crossing points on edges i0-i1 and i0-i2.
  auto cross = [&](int a, int b, double out[2], double l[3]) {
    const double t = (yw - p[a][1]) / (p[b][1] - p[a][1]);
    out[0] = p[a][0] + t * (p[b][0] - p[a][0]);
    out[1] = yw;
    for (int k = 0; k < 3; ++k) l[k] = (1 - t) * L[a][k] + t * L[b][k];
  };
  double c1[2], c2[2], l1[3], l2[3];
  cross(i0, i1, c1, l1);
  cross(i0, i2, c2, l2);
  if (below == 1) {
    detail::add_sub(s, p[i0], c1, c2, L[i0], l1, l2, yw);
  } else {
    // The submerged quadrilateral c1, p1, p2, c2 as two triangles.
    detail::add_sub(s, c1, p[i1], p[i2], l1, L[i1], L[i2], yw);
    detail::add_sub(s, c1, p[i2], c2, l1, L[i2], l2, yw);
  }
  return s;
}

/// The submerged part of cell c (3 node ids at cells[3c]) at positions x
/// (2 per node); false, cheaply, when the cell is wholly above y_w.
[[gnu::always_inline]] inline bool cell_submerged(std::span<const std::int32_t> cells,
                                                  std::size_t c, std::span<const double> x,
                                                  double yw, Submerged& s) {
  const std::int32_t* cn = &cells[3 * c];
  const double y0 = x[2 * cn[0] + 1], y1 = x[2 * cn[1] + 1], y2 = x[2 * cn[2] + 1];
  // std::min, not std::fmin (a library call per cell): they differ only for
  // NaN, which the step's blow-up check stops anyway.
  const double ymin = std::min(y0, std::min(y1, y2));
  if (ymin >= yw) return false;
  if (y0 < yw && y1 < yw && y2 < yw) {
    // Wholly submerged (most cells of a keel): written in place, as
    // submerged_part's result built and copied out cost a stalled
    // store-to-load forward per cell.
    detail::whole(s, x[2 * cn[0]], y0, x[2 * cn[1]], y1, x[2 * cn[2]], y2, yw);
    return true;
  }
  double xe[6];
  for (int i = 0; i < 3; ++i) {
    xe[2 * i] = x[2 * cn[i]];
    xe[2 * i + 1] = x[2 * cn[i] + 1];
  }
  s = submerged_part(xe, yw);
  return true;
}

/// Adds gravity, rho g A / 3 downward (-y) at each node, for the listed
/// cells (3 node ids each) of densities rho [kg/m^3]; returns nothing.
/// With lumped masses m this equals -m g per node.
inline void add_gravity(std::span<const double> mass, double g, std::span<double> f) {
  for (std::size_t n = 0; n < mass.size(); ++n) f[2 * n + 1] -= mass[n] * g;
}

/// Adds buoyancy rho_w g integral(N_a) over the submerged part, upward, for
/// every cell in `cells` (3 node ids each). Returns the buoyant potential
/// energy rho_w g integral(y_w - y) over the submerged region [J/m] (whose
/// derivative with respect to a rigid lift is minus the buoyant force).
inline double add_buoyancy(std::span<const std::int32_t> cells, std::span<const double> x,
                           double rho_w, double g, double yw, std::span<double> f) {
  double energy = 0;
  const std::size_t nc = cells.size() / 3;
  Submerged s;
  for (std::size_t c = 0; c < nc; ++c) {
    if (!cell_submerged(cells, c, x, yw, s)) continue;
    const std::int32_t* cn = &cells[3 * c];
    for (int i = 0; i < 3; ++i) f[2 * cn[i] + 1] += rho_w * g * s.w[i];
    energy += rho_w * g * s.depth_moment;
  }
  return energy;
}

/// Water drag on the submerged part of every cell, a simple surrogate for
/// pressure drag (thesis 3.5; off unless asked for): on node a,
///   f_a = -rho_w (c_lin + c_quad |v_a|) v_a integral(N_a) over the submerged part,
/// with c_lin [1/s] and c_quad [1/m]. Adds to f; returns the dissipation
/// rate [W/m] (>= 0).
inline double add_drag(std::span<const std::int32_t> cells, std::span<const double> x,
                       std::span<const double> v, double rho_w, double yw, double c_lin,
                       double c_quad, std::span<double> f) {
  double power = 0;
  const std::size_t nc = cells.size() / 3;
  Submerged s;
  for (std::size_t c = 0; c < nc; ++c) {
    if (!cell_submerged(cells, c, x, yw, s)) continue;
    const std::int32_t* cn = &cells[3 * c];
    for (int i = 0; i < 3; ++i) {
      const double vx = v[2 * cn[i]], vy = v[2 * cn[i] + 1];
      const double k = rho_w * (c_lin + c_quad * std::sqrt(vx * vx + vy * vy)) * s.w[i];
      f[2 * cn[i]] -= k * vx;
      f[2 * cn[i] + 1] -= k * vy;
      power += k * (vx * vx + vy * vy);
    }
  }
  return power;
}

} // namespace rubble::loads
