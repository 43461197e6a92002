// The exact-geometry oracle of the 3D contact tests (cgal_oracle3d.h).

#include "tests/support3d/cgal_oracle3d.h"

#include <CGAL/Exact_rational.h>
#include <CGAL/Simple_cartesian.h>
#include <CGAL/intersections.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <vector>

namespace rubble::test_oracle {

namespace {

using FT = CGAL::Exact_rational;
using K = CGAL::Simple_cartesian<FT>;
using P3 = K::Point_3;
using V3 = K::Vector_3;
using Tri3 = K::Triangle_3;
using Tet3 = K::Tetrahedron_3;
using Polygon = std::vector<P3>;

P3 point(const double* x) {
  return P3(x[0], x[1], x[2]);
}

/// Volume coordinates of a tetrahedron, exactly.
struct Tet {
  std::array<P3, 4> v;
  std::array<V3, 4> n; // inward face normals, |n_i| = 2 |face i|
  FT v6;
  P3 g;

  explicit Tet(const std::array<P3, 4>& x) : v(x) {
    const V3 a1 = v[1] - v[0], a2 = v[2] - v[0], a3 = v[3] - v[0];
    n[0] = CGAL::cross_product(v[3] - v[1], v[2] - v[1]);
    n[1] = CGAL::cross_product(a2, a3);
    n[2] = CGAL::cross_product(a3, a1);
    n[3] = CGAL::cross_product(a1, a2);
    v6 = a1 * n[1];
    g = CGAL::centroid(v[0], v[1], v[2], v[3]);
  }
  FT lambda(int i, const P3& x) const { return ((x - v[i == 0 ? 1 : 0]) * n[i]) / v6; }
  /// Centroid sub-tetrahedron k: g and face k, positively oriented.
  std::array<P3, 4> sub(int k) const {
    std::array<P3, 4> s;
    int m = 0;
    for (int i = 0; i < 4; ++i) s[m++] = i == k ? g : v[i];
    if (CGAL::orientation(s[0], s[1], s[2], s[3]) == CGAL::NEGATIVE) std::swap(s[0], s[1]);
    return s;
  }
};

/// The polygon of T cap S (empty when it has no area).
Polygon clip(const Tri3& tr, const Tet3& s) {
  const auto res = CGAL::intersection(tr, s);
  if (!res) return {};
  if (const Tri3* t = boost::get<Tri3>(&*res)) return {t->vertex(0), t->vertex(1), t->vertex(2)};
  if (const Polygon* p = boost::get<Polygon>(&*res)) return *p;
  return {};
}

/// Whether the bounding boxes of two point sets (doubles, 3 per point) are
/// apart by more than a margin far above round-off: then their convex hulls
/// do not meet, and the exact (slow) intersection is skipped.
bool boxes_apart(const std::array<P3, 4>& a, const std::array<P3, 4>& b) {
  for (int d = 0; d < 3; ++d) {
    double alo = 1e300, ahi = -1e300, blo = 1e300, bhi = -1e300;
    for (const P3& x : a) {
      alo = std::min(alo, CGAL::to_double(x.cartesian(d)));
      ahi = std::max(ahi, CGAL::to_double(x.cartesian(d)));
    }
    for (const P3& x : b) {
      blo = std::min(blo, CGAL::to_double(x.cartesian(d)));
      bhi = std::max(bhi, CGAL::to_double(x.cartesian(d)));
    }
    const double margin =
        1e-9 * (1 + std::abs(alo) + std::abs(ahi) + std::abs(blo) + std::abs(bhi));
    if (ahi + margin < blo || bhi + margin < alo) return true;
  }
  return false;
}

} // namespace

TriTetIntegrals tri_tet_exact(const double* tri, const double* tet) {
  const Tet t({point(tet), point(tet + 3), point(tet + 6), point(tet + 9)});
  const Tri3 tr(point(tri), point(tri + 3), point(tri + 6));
  const V3 nt = CGAL::cross_product(tr.vertex(1) - tr.vertex(0), tr.vertex(2) - tr.vertex(0));
  FT sa = 0, sf = 0, sfx[3] = {0, 0, 0}, sx[3] = {0, 0, 0};
  for (int k = 0; k < 4; ++k) {
    const auto s = t.sub(k);
    const Polygon p = clip(tr, Tet3(s[0], s[1], s[2], s[3]));
    if (p.size() < 3) continue;
    for (std::size_t i = 1; i + 1 < p.size(); ++i) {
      const P3* q[3] = {&p[0], &p[i], &p[i + 1]};
      // 2 |sub-triangle| |N| (the pieces lie in T's plane).
      FT w = CGAL::cross_product(*q[1] - *q[0], *q[2] - *q[0]) * nt;
      if (w < 0) w = -w;
      FT phi[3], sum_phi = 0;
      for (int c = 0; c < 3; ++c) {
        phi[c] = 4 * t.lambda(k, *q[c]);
        sum_phi += phi[c];
      }
      sa += w;
      sf += w * sum_phi / 3;
      for (int d = 0; d < 3; ++d) {
        FT sxd = 0, spx = 0;
        for (int c = 0; c < 3; ++c) {
          sxd += q[c]->cartesian(d);
          spx += phi[c] * q[c]->cartesian(d);
        }
        sx[d] += w * sxd / 3;
        sfx[d] += w * (spx + sum_phi * sxd) / 12;
      }
    }
  }
  const double scale = 1.0 / (2 * std::sqrt(CGAL::to_double(nt * nt)));
  TriTetIntegrals r;
  r.area = CGAL::to_double(sa) * scale;
  r.phi_area = CGAL::to_double(sf) * scale;
  for (int d = 0; d < 3; ++d) {
    r.phi_moment[d] = CGAL::to_double(sfx[d]) * scale;
    r.area_moment[d] = CGAL::to_double(sx[d]) * scale;
  }
  return r;
}

TetTetIntegrals tet_tet_exact(const double* a, const double* b) {
  const Tet ta({point(a), point(a + 3), point(a + 6), point(a + 9)});
  const Tet tb({point(b), point(b + 3), point(b + 6), point(b + 9)});
  static constexpr int faces[4][3] = {{1, 2, 3}, {0, 3, 2}, {0, 1, 3}, {0, 2, 1}};
  FT vol = 0, ia = 0, ib = 0;
  for (int j = 0; j < 4; ++j) {
    const auto sa = ta.sub(j);
    const Tet3 tsa(sa[0], sa[1], sa[2], sa[3]);
    for (int k = 0; k < 4; ++k) {
      const auto sb = tb.sub(k);
      if (boxes_apart(sa, sb)) continue;
      const Tet3 tsb(sb[0], sb[1], sb[2], sb[3]);
      // The cell's boundary: each sub-tetrahedron's faces clipped by the other.
      std::vector<Polygon> bnd;
      for (int f = 0; f < 4; ++f) {
        Polygon p = clip(Tri3(sa[faces[f][0]], sa[faces[f][1]], sa[faces[f][2]]), tsb);
        if (p.size() >= 3) bnd.push_back(std::move(p));
        p = clip(Tri3(sb[faces[f][0]], sb[faces[f][1]], sb[faces[f][2]]), tsa);
        if (p.size() >= 3) bnd.push_back(std::move(p));
      }
      if (bnd.size() < 4) continue; // no volume
      FT rx = 0, ry = 0, rz = 0;
      int nv = 0;
      for (const Polygon& p : bnd)
        for (const P3& x : p) {
          rx += x.x();
          ry += x.y();
          rz += x.z();
          ++nv;
        }
      const P3 r(rx / nv, ry / nv, rz / nv);
      FT v6 = 0, m[3] = {0, 0, 0}; // 6 |cell|, 24 int x dV
      for (const Polygon& p : bnd)
        for (std::size_t i = 1; i + 1 < p.size(); ++i) {
          FT w = CGAL::cross_product(p[i] - p[0], p[i + 1] - p[0]) * (p[0] - r);
          if (w < 0) w = -w;
          v6 += w;
          for (int d = 0; d < 3; ++d)
            m[d] += w * (r.cartesian(d) + p[0].cartesian(d) + p[i].cartesian(d) +
                         p[i + 1].cartesian(d));
        }
      if (v6 == 0) continue;
      // int lambda dV for the affine lambda_j = (x - x_f).n / v6_t (an FT, not
      // a gmpxx expression template that would refer to the dead local s).
      auto integral = [&](const Tet& t, int i) -> FT {
        const P3& xf = t.v[i == 0 ? 1 : 0];
        FT s = 0;
        for (int d = 0; d < 3; ++d)
          s += (m[d] / 24 - v6 / 6 * xf.cartesian(d)) * t.n[i].cartesian(d);
        return s / t.v6;
      };
      vol += v6 / 6;
      ia += 4 * integral(ta, j);
      ib += 4 * integral(tb, k);
    }
  }
  TetTetIntegrals out;
  out.volume = CGAL::to_double(vol);
  out.phi_a = CGAL::to_double(ia);
  out.phi_b = CGAL::to_double(ib);
  return out;
}

} // namespace rubble::test_oracle
