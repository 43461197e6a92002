#pragma once
// A plate's potential near its outline: phi = f / L_b with
//   f = min(d, e_1, ..., e_M, h),
// d the depth past the plate's plane, e_i the in-plane distance inside the
// outline across its side i, and h the distance outside the hole
// (max over the hole's sides k of the distance h_k across side k), so that
// phi vanishes on the plane, on the outline and on the hole's rim and is
// continuous everywhere (docs/theory/boundaries3d.md, "Plates"). Where f
// = d on a block's part inside the plate (the block farther from the
// outline than its depth), the surface integrals of halfspace3d.h give
// the loads; where the block reaches the band along the outline or the
// rim, f is piecewise linear on convex pieces, and the block's tetrahedra
// clipped by each piece give its exact integrals here.
//
// For a rigid block V, E = k int_V f dV (k = s / L_b), and a rigid motion's
// derivative of E (f continuous, zero on the region's boundary) gives
//   F = -k int_V grad f dV,   M_c = -k int_V (x - c) x grad f dV,
// the sum over pieces j of -k V_j g_j and -k (x_j - c) x g_j V_j, with g_j
// the gradient, V_j the volume and x_j the centroid of block cap piece j.
//
// Pieces of min over a set S of linear functions: piece j = {f_j >= 0,
// f_l - f_j >= 0 for every other l in S}. The hole's term is a max: the
// plane is split into the hole's wedges W_k = {h_k >= h_l for all l}, in
// which h = h_k. The outline's part (S0 = d and the outline's sides near
// the block) is integrated whole; each wedge k near the block then adds
// its pieces of S0 + {h_k} and takes away its pieces of S0.
//
// Tetrahedra are clipped plane by plane (a cut tetrahedron's part is a
// tetrahedron or a prism of three): exact, allocation-free once the
// scratch lists are warm. Positions relative to the plate's point [m].

#include <algorithm>
#include <array>
#include <cmath>
#include <span>
#include <vector>

namespace rubble::contact {

/// A linear function f(x) = g . x + c of positions relative to the plate's
/// point: a depth, a distance across a side, or a difference of two.
struct LinearField {
  double g[3] = {0, 0, 0};
  double c = 0;
  double at(const double* x) const { return g[0] * x[0] + g[1] * x[1] + g[2] * x[2] + c; }
};

inline LinearField difference(const LinearField& a, const LinearField& b) {
  return {{a.g[0] - b.g[0], a.g[1] - b.g[1], a.g[2] - b.g[2]}, a.c - b.c};
}

/// A tetrahedron by its corners [m].
struct ClipTet {
  double x[4][3];
};

/// What one piece (or a sum of pieces) contributes.
struct BandMoments {
  double volume = 0;                 ///< [m^3]
  double moment[3] = {0, 0, 0};      ///< int x dV [m^4]
  double f = 0;                      ///< int f dV [m^4]
  double grad[3] = {0, 0, 0};        ///< int grad f dV [m^3]
  double moment_grad[3] = {0, 0, 0}; ///< int x x grad f dV [m^4]
  double f_max = 0;                  ///< largest f on the pieces [m]
  double d_max = 0;                  ///< largest depth on the pieces [m]
  int pieces = 0;
};

namespace detail_band {

inline double volume6(const ClipTet& t) {
  const double a[3] = {t.x[1][0] - t.x[0][0], t.x[1][1] - t.x[0][1], t.x[1][2] - t.x[0][2]};
  const double b[3] = {t.x[2][0] - t.x[0][0], t.x[2][1] - t.x[0][1], t.x[2][2] - t.x[0][2]};
  const double c[3] = {t.x[3][0] - t.x[0][0], t.x[3][1] - t.x[0][1], t.x[3][2] - t.x[0][2]};
  return a[0] * (b[1] * c[2] - b[2] * c[1]) + a[1] * (b[2] * c[0] - b[0] * c[2]) +
         a[2] * (b[0] * c[1] - b[1] * c[0]);
}

inline void cut_point(const double* a, const double* b, double fa, double fb, double* out) {
  const double w = fa / (fa - fb);
  for (int k = 0; k < 3; ++k) out[k] = a[k] + w * (b[k] - a[k]);
}

inline void push(std::vector<ClipTet>& out, const double* a, const double* b, const double* c,
                 const double* d) {
  ClipTet t;
  std::copy_n(a, 3, t.x[0]);
  std::copy_n(b, 3, t.x[1]);
  std::copy_n(c, 3, t.x[2]);
  std::copy_n(d, 3, t.x[3]);
  out.push_back(t);
}

/// The prism with triangles (a0, a1, a2) and (b0, b1, b2), a_i joined to
/// b_i, as three tetrahedra.
inline void push_prism(std::vector<ClipTet>& out, const double* a0, const double* a1,
                       const double* a2, const double* b0, const double* b1, const double* b2) {
  push(out, a0, a1, a2, b0);
  push(out, a1, a2, b0, b1);
  push(out, a2, b0, b1, b2);
}

/// The part of t where f >= 0, appended to out.
inline void clip_tet(const ClipTet& t, const LinearField& f, std::vector<ClipTet>& out) {
  double v[4];
  int in[4], ou[4], ni = 0, no = 0;
  for (int i = 0; i < 4; ++i) {
    v[i] = f.at(t.x[i]);
    if (v[i] >= 0)
      in[ni++] = i;
    else
      ou[no++] = i;
  }
  if (no == 0) {
    out.push_back(t);
    return;
  }
  if (ni == 0) return;
  const auto& x = t.x;
  if (ni == 1) {
    const int a = in[0];
    double p[3][3];
    for (int j = 0; j < 3; ++j) cut_point(x[a], x[ou[j]], v[a], v[ou[j]], p[j]);
    push(out, x[a], p[0], p[1], p[2]);
  } else if (ni == 3) {
    const int d = ou[0];
    double p[3][3];
    for (int j = 0; j < 3; ++j) cut_point(x[in[j]], x[d], v[in[j]], v[d], p[j]);
    push_prism(out, x[in[0]], x[in[1]], x[in[2]], p[0], p[1], p[2]);
  } else { // two in (a, b), two out (c, d)
    const int a = in[0], b = in[1], c = ou[0], d = ou[1];
    double ac[3], ad[3], bc[3], bd[3];
    cut_point(x[a], x[c], v[a], v[c], ac);
    cut_point(x[a], x[d], v[a], v[d], ad);
    cut_point(x[b], x[c], v[b], v[c], bc);
    cut_point(x[b], x[d], v[b], v[d], bd);
    push_prism(out, x[a], ac, ad, x[b], bc, bd);
  }
}

} // namespace detail_band

/// Scratch lists for band_piece (kept to avoid allocations once warm).
struct BandScratch {
  std::vector<ClipTet> a, b;
};

/// Adds sign times the integrals of f_piece over the part of the tetrahedra
/// where every constraint is >= 0 (f_piece linear there, depth the plate's
/// depth field) to m; for sign > 0 the corners p with counts(p) raise
/// f_max and d_max.
template <class Counts>
void band_piece(std::span<const ClipTet> tets, std::span<const LinearField> constraints,
                const LinearField& f_piece, const LinearField& depth, double sign, BandScratch& s,
                BandMoments& m, const Counts& counts) {
  s.a.assign(tets.begin(), tets.end());
  for (const LinearField& c : constraints) {
    if (s.a.empty()) return;
    s.b.clear();
    for (const ClipTet& t : s.a) detail_band::clip_tet(t, c, s.b);
    std::swap(s.a, s.b);
  }
  bool any = false;
  for (const ClipTet& t : s.a) {
    const double v = std::abs(detail_band::volume6(t)) / 6;
    if (!(v > 0)) continue;
    any = true;
    double xc[3];
    for (int k = 0; k < 3; ++k) xc[k] = 0.25 * (t.x[0][k] + t.x[1][k] + t.x[2][k] + t.x[3][k]);
    m.volume += sign * v;
    for (int k = 0; k < 3; ++k) {
      m.moment[k] += sign * v * xc[k];
      m.grad[k] += sign * v * f_piece.g[k];
    }
    m.f += sign * v * f_piece.at(xc);
    const double* g = f_piece.g;
    m.moment_grad[0] += sign * v * (xc[1] * g[2] - xc[2] * g[1]);
    m.moment_grad[1] += sign * v * (xc[2] * g[0] - xc[0] * g[2]);
    m.moment_grad[2] += sign * v * (xc[0] * g[1] - xc[1] * g[0]);
    if (sign > 0)
      for (const auto& p : t.x) {
        if (!counts(p)) continue;
        m.f_max = std::max(m.f_max, f_piece.at(p));
        m.d_max = std::max(m.d_max, depth.at(p));
      }
  }
  if (any) ++m.pieces;
}

/// Adds sign times the integrals of min over fields (f = that min, on
/// where it is >= 0) over the part of the tetrahedra within the extra
/// constraints: one piece per field (band_piece).
template <class Counts>
void band_min(std::span<const ClipTet> tets, std::span<const LinearField> fields,
              std::span<const LinearField> extra, const LinearField& depth, double sign,
              std::vector<LinearField>& cons, BandScratch& s, BandMoments& m,
              const Counts& counts) {
  for (std::size_t j = 0; j < fields.size(); ++j) {
    cons.assign(extra.begin(), extra.end());
    cons.push_back(fields[j]);
    for (std::size_t l = 0; l < fields.size(); ++l)
      if (l != j) cons.push_back(difference(fields[l], fields[j]));
    band_piece(tets, std::span<const LinearField>(cons), fields[j], depth, sign, s, m, counts);
  }
}

} // namespace rubble::contact
