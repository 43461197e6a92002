#pragma once
// A surface triangle against a half-space: the kernel of the 3D DEM's
// analytic plane boundaries and of its buoyancy (derivation in
// docs/theory/boundaries3d.md).
//
// The half-space H = {x : d(x) > 0}, d(x) = (o - x) . n, is bounded by the
// plane through o with unit normal n pointing out of H (for a wall: into
// the domain; for the water: up). A pressure p = k d on the part of a
// closed body's surface inside H, with k constant, gives by the divergence
// theorem (grad d = -n; the cap of the body in the plane has d = 0)
//   F = -int_{dV cap H} k d n_T dA = k |V cap H| n,
//   int_{V cap H} d dV = -(n . n_T) / 2 int_{dV cap H} d^2 dA,
//   |V cap H| = -(n . n_T) int_{dV cap H} d dA,
// so that the force, its moment and the energy k int d dV of the part of
// the body inside H come from its surface triangles alone: with
// k = rho_w g it is the buoyancy of the exact submerged part (the force at
// its centre of buoyancy), with k = s / L_b the thesis's potential
// phi = d / L_b of a boundary (Eq. 3.1-3.2: the force -s grad phi on each
// volume element of the body inside the wall).
//
// halfspace_moments clips a triangle by H (a polygon of at most four
// corners, fanned from its first) and integrates exactly on each piece,
// d being linear: with corner depths d_i and positions y_i (relative to o),
//   int d dA     = A (d_1 + d_2 + d_3) / 3,
//   int d y dA   = A / 12 (sum d_i y_i + (sum d_i)(sum y_i)),
//   int d^2 dA   = A / 6 (sum d_i^2 + d_1 d_2 + d_2 d_3 + d_3 d_1).
// Pure, inline, allocation-free. Units: m, m^2, m^3, m^4.

#include <algorithm>
#include <cmath>

namespace rubble::contact {

/// Integrals over T cap H of one triangle T (relative to the plane's point o).
struct HalfspaceMoments {
  double area = 0;              ///< |T cap H| [m^2]
  double d = 0;                 ///< int d dA [m^3]
  double dy[3] = {0, 0, 0};     ///< int d (x - o) dA [m^4]
  double d2 = 0;                ///< int d^2 dA [m^4]
  double d_max = 0;             ///< largest depth on T [m]
  double normal[3] = {0, 0, 0}; ///< n_T, T's unit normal (right-hand rule) [-]
};

namespace detail_hs {

inline void add_piece(const double* a, const double* b, const double* c, double da, double db,
                      double dc, HalfspaceMoments& m) {
  const double e1[3] = {b[0] - a[0], b[1] - a[1], b[2] - a[2]};
  const double e2[3] = {c[0] - a[0], c[1] - a[1], c[2] - a[2]};
  const double cr[3] = {e1[1] * e2[2] - e1[2] * e2[1], e1[2] * e2[0] - e1[0] * e2[2],
                        e1[0] * e2[1] - e1[1] * e2[0]};
  const double area = 0.5 * std::sqrt(cr[0] * cr[0] + cr[1] * cr[1] + cr[2] * cr[2]);
  const double sd = da + db + dc;
  m.area += area;
  m.d += area * sd / 3;
  for (int k = 0; k < 3; ++k)
    m.dy[k] += area / 12 * (da * a[k] + db * b[k] + dc * c[k] + sd * (a[k] + b[k] + c[k]));
  m.d2 += area / 6 * (da * da + db * db + dc * dc + da * db + db * dc + dc * da);
}

} // namespace detail_hs

/// The moments of the triangle (x0, x1, x2) (3 coordinates each) inside
/// the half-space of the plane (o, n) (n unit, pointing out of H). Returns
/// false, with m all zero but for the normal, when no part has positive
/// depth.
inline bool halfspace_moments(const double* x0, const double* x1, const double* x2, const double* o,
                              const double* n, HalfspaceMoments& m) {
  m = HalfspaceMoments{};
  const double* x[3] = {x0, x1, x2};
  double y[3][3], d[3];
  for (int i = 0; i < 3; ++i) {
    for (int k = 0; k < 3; ++k) y[i][k] = x[i][k] - o[k];
    d[i] = -(y[i][0] * n[0] + y[i][1] * n[1] + y[i][2] * n[2]);
  }
  {
    const double e1[3] = {y[1][0] - y[0][0], y[1][1] - y[0][1], y[1][2] - y[0][2]};
    const double e2[3] = {y[2][0] - y[0][0], y[2][1] - y[0][1], y[2][2] - y[0][2]};
    const double cr[3] = {e1[1] * e2[2] - e1[2] * e2[1], e1[2] * e2[0] - e1[0] * e2[2],
                          e1[0] * e2[1] - e1[1] * e2[0]};
    const double len = std::sqrt(cr[0] * cr[0] + cr[1] * cr[1] + cr[2] * cr[2]);
    if (len > 0)
      for (int k = 0; k < 3; ++k) m.normal[k] = cr[k] / len;
  }
  const double dmax = std::max({d[0], d[1], d[2]});
  if (!(dmax > 0)) return false;
  m.d_max = dmax;
  if (d[0] >= 0 && d[1] >= 0 && d[2] >= 0) {
    detail_hs::add_piece(y[0], y[1], y[2], d[0], d[1], d[2], m);
    return m.area > 0;
  }
  // Clip: the corners inside (d >= 0) and the crossings of the edges.
  double p[4][3], pd[4];
  int np = 0;
  for (int i = 0; i < 3; ++i) {
    const int j = (i + 1) % 3;
    if (d[i] >= 0) {
      std::copy_n(y[i], 3, p[np]);
      pd[np++] = d[i];
    }
    if ((d[i] > 0 && d[j] < 0) || (d[i] < 0 && d[j] > 0)) {
      const double w = d[i] / (d[i] - d[j]);
      for (int k = 0; k < 3; ++k) p[np][k] = y[i][k] + w * (y[j][k] - y[i][k]);
      pd[np++] = 0;
    }
  }
  for (int i = 1; i + 1 < np; ++i)
    detail_hs::add_piece(p[0], p[i], p[i + 1], pd[0], pd[i], pd[i + 1], m);
  return m.area > 0;
}

/// A lateral cut of a plate: the half-space (x - q) . w >= 0, w a unit
/// vector in the plate's plane (perpendicular to its normal).
struct LateralCut {
  double q[3] = {0, 0, 0};
  double w[3] = {1, 0, 0};
};

/// Corners a triangle clipped by H and by lateral cuts may have: 3 + one per
/// cut that crosses it, of at most max_lateral_cuts cuts.
inline constexpr int max_lateral_cuts = 64;

/// The moments of the triangle (x0, x1, x2) inside the plate region R = H
/// cap {every cut}: the half-space of the plane (o, n) bounded laterally by
/// the cuts (a convex prism along n: a rectangle's four sides, a disc's
/// polygon). The cuts' planes contain n, so the fluxes of the fields
/// -d n and -(d^2 / 2) n through them vanish and the volume, the depth
/// integral and the first moment of a closed body inside R still follow
/// from its surface triangles (docs/theory/boundaries3d.md, "Plates").
/// At most max_lateral_cuts cuts. Returns false (m zero but for the
/// normal) when no part of T lies in R with positive depth.
inline bool region_moments(const double* x0, const double* x1, const double* x2, const double* o,
                           const double* n, const LateralCut* cuts, int ncuts,
                           HalfspaceMoments& m) {
  if (ncuts == 0) return halfspace_moments(x0, x1, x2, o, n, m);
  if (!halfspace_moments(x0, x1, x2, o, n, m)) return false;
  // The triangle wholly inside every cut: its half-space moments stand.
  const double* x[3] = {x0, x1, x2};
  bool inside = true;
  for (int c = 0; c < ncuts && inside; ++c)
    for (int i = 0; i < 3; ++i) {
      const double f = (x[i][0] - cuts[c].q[0]) * cuts[c].w[0] +
                       (x[i][1] - cuts[c].q[1]) * cuts[c].w[1] +
                       (x[i][2] - cuts[c].q[2]) * cuts[c].w[2];
      if (f < 0) {
        inside = false;
        break;
      }
    }
  if (inside) return true;
  const double normal[3] = {m.normal[0], m.normal[1], m.normal[2]};
  m = HalfspaceMoments{};
  std::copy_n(normal, 3, m.normal);
  // Polygon corners relative to o with their depths; clipped by d >= 0,
  // then by each cut.
  constexpr int cap = 3 + max_lateral_cuts + 4;
  double p[2][cap][4];
  int np = 0, cur = 0;
  for (int i = 0; i < 3; ++i) {
    for (int k = 0; k < 3; ++k) p[0][np][k] = x[i][k] - o[k];
    p[0][np][3] = -(p[0][np][0] * n[0] + p[0][np][1] * n[1] + p[0][np][2] * n[2]);
    ++np;
  }
  auto clip = [&](auto value) {
    double f[cap];
    for (int i = 0; i < np; ++i) f[i] = value(p[cur][i]);
    int out = 0;
    const int nx = 1 - cur;
    for (int i = 0; i < np && out < cap - 1; ++i) {
      const int j = i + 1 == np ? 0 : i + 1;
      if (f[i] >= 0) std::copy_n(p[cur][i], 4, p[nx][out++]);
      if ((f[i] > 0 && f[j] < 0) || (f[i] < 0 && f[j] > 0)) {
        const double w = f[i] / (f[i] - f[j]);
        for (int k = 0; k < 4; ++k)
          p[nx][out][k] = p[cur][i][k] + w * (p[cur][j][k] - p[cur][i][k]);
        ++out;
      }
    }
    np = out;
    cur = nx;
  };
  clip([](const double* v) { return v[3]; });
  for (int c = 0; c < ncuts && np >= 3; ++c) {
    const LateralCut& lc = cuts[c];
    const double off[3] = {o[0] - lc.q[0], o[1] - lc.q[1], o[2] - lc.q[2]};
    clip([&](const double* v) {
      return (v[0] + off[0]) * lc.w[0] + (v[1] + off[1]) * lc.w[1] + (v[2] + off[2]) * lc.w[2];
    });
  }
  if (np < 3) return false;
  for (int i = 0; i < np; ++i) m.d_max = std::max(m.d_max, p[cur][i][3]);
  for (int i = 1; i + 1 < np; ++i)
    detail_hs::add_piece(p[cur][0], p[cur][i], p[cur][i + 1], std::max(0.0, p[cur][0][3]),
                         std::max(0.0, p[cur][i][3]), std::max(0.0, p[cur][i + 1][3]), m);
  return m.area > 0;
}

} // namespace rubble::contact
