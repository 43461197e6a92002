#pragma once
// Pressure drag on the submerged surface of a rigid block (3D DEM; issue
// 22's form of Publication III's drag, whose formula the thesis text does
// not give; derivation in docs/theory/boundaries3d.md). Still water; each
// surface triangle T moving into the water feels
//   f_T = -1/2 rho_w C_d n_T int_{T cap W} max(v_n, 0)^2 dA,
// v_n(x) = (v + omega x (x - c)) . n_T the normal velocity of the surface
// point x (linear on T), W the water (depth d = (o - x) . n > 0 below the
// plane (o, n)). T is clipped by d >= 0 and by v_n >= 0 (a polygon of at
// most five corners) and the integrals are exact on its fan pieces: for
// linear f, g, h on a triangle of area A with corner values f_i, ...,
//   int f g dA   = A / 12 (sum f_i g_i + (sum f_i)(sum g_i)),
//   int f g h dA = sum_{ijk} f_i g_j h_k M_ijk,
// M_iii = A / 10, M_iij = A / 30 (two equal indices), M_123 = A / 60.
// The moment about c is -1/2 rho_w C_d (int v_n^2 (x - c) dA) x n_T and
// the power f . v = -1/2 rho_w C_d int v_n^3 dA <= 0, which the energy
// ledger books as dissipation. Pure, inline, allocation-free. Units: N,
// N m, W.

#include <algorithm>
#include <cmath>

namespace rubble::loads {

/// Drag integrals of one triangle (relative to the body centre c).
struct DragMoments {
  double v2 = 0;             ///< int v_n^2 dA [m^4/s^2]
  double v2r[3] = {0, 0, 0}; ///< int v_n^2 (x - c) dA [m^5/s^2]
  double v3 = 0;             ///< int v_n^3 dA [m^5/s^3]
};

namespace detail_drag {

struct Corner {
  double r[3]; // x - c
  double d;    // depth below the water plane
  double vn;   // normal velocity
};

inline int clip(const Corner* in, int n, bool by_depth, Corner* out) {
  int m = 0;
  for (int i = 0; i < n; ++i) {
    const Corner &a = in[i], &b = in[(i + 1) % n];
    const double fa = by_depth ? a.d : a.vn, fb = by_depth ? b.d : b.vn;
    if (fa >= 0) out[m++] = a;
    if ((fa > 0 && fb < 0) || (fa < 0 && fb > 0)) {
      const double w = fa / (fa - fb);
      Corner& o = out[m++];
      for (int k = 0; k < 3; ++k) o.r[k] = a.r[k] + w * (b.r[k] - a.r[k]);
      o.d = a.d + w * (b.d - a.d);
      o.vn = a.vn + w * (b.vn - a.vn);
    }
  }
  return m;
}

inline void add_piece(const Corner& a, const Corner& b, const Corner& c, DragMoments& m) {
  const double e1[3] = {b.r[0] - a.r[0], b.r[1] - a.r[1], b.r[2] - a.r[2]};
  const double e2[3] = {c.r[0] - a.r[0], c.r[1] - a.r[1], c.r[2] - a.r[2]};
  const double cr[3] = {e1[1] * e2[2] - e1[2] * e2[1], e1[2] * e2[0] - e1[0] * e2[2],
                        e1[0] * e2[1] - e1[1] * e2[0]};
  const double area = 0.5 * std::sqrt(cr[0] * cr[0] + cr[1] * cr[1] + cr[2] * cr[2]);
  const double f[3] = {a.vn, b.vn, c.vn};
  const double* r[3] = {a.r, b.r, c.r};
  const double s = f[0] + f[1] + f[2];
  m.v2 += area / 12 * (f[0] * f[0] + f[1] * f[1] + f[2] * f[2] + s * s);
  double v3 = 0, v2r[3] = {0, 0, 0};
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j)
      for (int k = 0; k < 3; ++k) {
        const double w = (i == j && j == k) ? 6.0 : (i == j || j == k || i == k) ? 2.0 : 1.0;
        const double fij = w * f[i] * f[j];
        v3 += fij * f[k];
        for (int q = 0; q < 3; ++q) v2r[q] += fij * r[k][q];
      }
  m.v3 += area / 60 * v3;
  for (int q = 0; q < 3; ++q) m.v2r[q] += area / 60 * v2r[q];
}

} // namespace detail_drag

/// The drag integrals of triangle (x0, x1, x2) with unit normal nt of a
/// body with centre c, velocity v and angular velocity w, under the water
/// plane (o, n). Returns false (m zero) when no submerged part moves into
/// the water.
inline bool drag_moments(const double* x0, const double* x1, const double* x2, const double* nt,
                         const double* c, const double* v, const double* w, const double* o,
                         const double* n, DragMoments& m) {
  m = DragMoments{};
  detail_drag::Corner p[3];
  const double* x[3] = {x0, x1, x2};
  bool any_in = false, any_moving = false, all_in = true, all_moving = true;
  for (int i = 0; i < 3; ++i) {
    detail_drag::Corner& q = p[i];
    for (int k = 0; k < 3; ++k) q.r[k] = x[i][k] - c[k];
    q.d = (o[0] - x[i][0]) * n[0] + (o[1] - x[i][1]) * n[1] + (o[2] - x[i][2]) * n[2];
    const double u[3] = {v[0] + w[1] * q.r[2] - w[2] * q.r[1], v[1] + w[2] * q.r[0] - w[0] * q.r[2],
                         v[2] + w[0] * q.r[1] - w[1] * q.r[0]};
    q.vn = u[0] * nt[0] + u[1] * nt[1] + u[2] * nt[2];
    any_in |= q.d > 0;
    all_in &= q.d >= 0;
    any_moving |= q.vn > 0;
    all_moving &= q.vn >= 0;
  }
  if (!any_in || !any_moving) return false;
  if (all_in && all_moving) {
    detail_drag::add_piece(p[0], p[1], p[2], m);
    return true;
  }
  detail_drag::Corner a[6], b[6];
  int na = detail_drag::clip(p, 3, true, a);
  na = detail_drag::clip(a, na, false, b);
  for (int i = 1; i + 1 < na; ++i) detail_drag::add_piece(b[0], b[i], b[i + 1], m);
  return m.v2 > 0;
}

} // namespace rubble::loads
