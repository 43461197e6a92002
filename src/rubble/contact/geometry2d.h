#pragma once
// The geometry of 2D potential contact (thesis section 3.2, Eq. 3.1-3.2),
// apart from its laws (contact/laws.h): the area coordinates of a target
// triangle, the area of a triangle's overlap with it, and the Gauss points
// of a contactor's edges inside it (clipped, and cut where the potential
// phi_T = 3 min lambda_i has a kink, so that a two-point rule integrates
// the potential's loads exactly). contact/potential2d.h turns the points
// into forces. Units: positions m.

#include <algorithm>
#include <cmath>

namespace rubble::contact::detail {

inline double cross(double ax, double ay, double bx, double by) {
  return ax * by - ay * bx;
}

/// Area coordinates of a counter-clockwise triangle as functions of position.
struct AreaCoords {
  double t[6];  // vertices
  double e[6];  // e_i = t_{i+2} - t_{i+1}: the edge opposite vertex i
  double inv2a; // 1 / (2 area)

  /// Builds from vertices; false for a triangle of non-positive area.
  bool set(const double* x) {
    for (int k = 0; k < 6; ++k) t[k] = x[k];
    for (int i = 0; i < 3; ++i) {
      const int j = (i + 1) % 3, k = (i + 2) % 3;
      e[2 * i] = t[2 * k] - t[2 * j];
      e[2 * i + 1] = t[2 * k + 1] - t[2 * j + 1];
    }
    const double a2 = cross(t[2] - t[0], t[3] - t[1], t[4] - t[0], t[5] - t[1]);
    if (!(a2 > 0)) return false;
    inv2a = 1.0 / a2;
    return true;
  }
  /// lambda_i at (x, y). The cross product first, then the scale: a point
  /// exactly on an edge gives exactly 0, so touching triangles stay at zero.
  double lambda(int i, double x, double y) const {
    const int j = (i + 1) % 3;
    return cross(e[2 * i], e[2 * i + 1], x - t[2 * j], y - t[2 * j + 1]) * inv2a;
  }
  double grad_x(int i) const { return -e[2 * i + 1] * inv2a; }
  double grad_y(int i) const { return e[2 * i] * inv2a; }
};

/// Area of A's intersection with the triangle whose area coordinates are
/// given: Sutherland-Hodgman clipping of A by the half-planes lambda_i >= 0
/// (a triangle cut by three half-planes has at most 6 corners), then the
/// shoelace formula.
inline double overlap_area(const double* xa, const AreaCoords& b) {
  double p[2][14];
  int n = 3;
  for (int k = 0; k < 6; ++k) p[0][k] = xa[k];
  int cur = 0;
  for (int i = 0; i < 3 && n > 0; ++i) {
    const double* in = p[cur];
    double* out = p[1 - cur];
    double d[7];
    for (int k = 0; k < n; ++k) d[k] = b.lambda(i, in[2 * k], in[2 * k + 1]);
    int m = 0;
    for (int k = 0; k < n; ++k) {
      const int l = (k + 1) % n;
      if (d[k] >= 0) {
        out[2 * m] = in[2 * k];
        out[2 * m + 1] = in[2 * k + 1];
        ++m;
      }
      if ((d[k] > 0 && d[l] < 0) || (d[k] < 0 && d[l] > 0)) {
        const double u = d[k] / (d[k] - d[l]);
        out[2 * m] = in[2 * k] + u * (in[2 * l] - in[2 * k]);
        out[2 * m + 1] = in[2 * k + 1] + u * (in[2 * l + 1] - in[2 * k + 1]);
        ++m;
      }
    }
    n = m;
    cur = 1 - cur;
  }
  if (n < 3) return 0.0;
  const double* q = p[cur];
  double a2 = 0;
  for (int k = 1; k + 1 < n; ++k)
    a2 += cross(q[2 * k] - q[0], q[2 * k + 1] - q[1], q[2 * k + 2] - q[0], q[2 * k + 3] - q[1]);
  return std::max(0.0, 0.5 * a2);
}

/// One Gauss point on a contactor edge inside the target.
struct GaussPoint {
  double x, y;   // position
  double w;      // weight: length of the piece / 2
  double phi;    // target potential at the point
  double nb;     // shape function of the edge's end node (start node: 1 - nb)
  double lam[3]; // target area coordinates at the point
  int edge;      // contactor edge (from node edge to node edge + 1)
};

/// Most Gauss points of one ordering: 3 edges, each clipped and cut at up to
/// 3 switch points of the minimum (4 pieces; a segment inside T crosses at
/// most 2 of its centroid-to-vertex lines, but the tolerant test may keep a
/// third near the centroid), 2 points a piece.
inline constexpr int max_points = 24;

/// Gauss points of the contactor's edges inside the target; normals n (2 per
/// edge, outward of C). Returns the number of points.
inline int gauss_points(const double* xc, const AreaCoords& tg, GaussPoint* gp, double* n) {
  constexpr double g = 0.57735026918962576451; // 1/sqrt(3)
  int np = 0;
  for (int ed = 0; ed < 3; ++ed) {
    const int eb = (ed + 1) % 3;
    const double ax = xc[2 * ed], ay = xc[2 * ed + 1];
    const double dx = xc[2 * eb] - ax, dy = xc[2 * eb + 1] - ay;
    const double len = std::sqrt(dx * dx + dy * dy);
    if (!(len > 0)) {
      n[2 * ed] = n[2 * ed + 1] = 0;
      continue;
    }
    // Counter-clockwise C: the outward normal is the edge direction turned
    // clockwise.
    n[2 * ed] = dy / len;
    n[2 * ed + 1] = -dx / len;
    double la[3], lb[3];
    for (int i = 0; i < 3; ++i) {
      la[i] = tg.lambda(i, ax, ay);
      lb[i] = tg.lambda(i, ax + dx, ay + dy);
    }
    // Liang-Barsky clipping of the parameter interval by lambda_i >= 0.
    double u0 = 0, u1 = 1;
    bool outside = false;
    for (int i = 0; i < 3; ++i) {
      if (la[i] < 0 && lb[i] < 0) {
        outside = true;
        break;
      }
      if (la[i] < 0)
        u0 = std::max(u0, la[i] / (la[i] - lb[i]));
      else if (lb[i] < 0)
        u1 = std::min(u1, la[i] / (la[i] - lb[i]));
    }
    if (outside || !(u1 > u0)) continue;
    // Cut where phi = 3 min lambda has a kink: where two area coordinates
    // are equal and not above the third (a centroid-to-vertex line). A cut
    // too many only costs two points, a missing one loses exactness, so the
    // test leans to cutting: lambda values are O(1) here and 1e-12 is far
    // above their round-off.
    double cut[5];
    int nc = 0;
    cut[nc++] = u0;
    for (int i = 0; i < 3; ++i) {
      const int j = (i + 1) % 3, k = (i + 2) % 3;
      const double da = la[i] - la[j], db = lb[i] - lb[j];
      if ((da > 0 && db < 0) || (da < 0 && db > 0)) {
        const double u = da / (da - db);
        const double li = la[i] + u * (lb[i] - la[i]), lk = la[k] + u * (lb[k] - la[k]);
        if (u > u0 && u < u1 && li <= lk + 1e-12) {
          int m = nc++;
          while (m > 1 && cut[m - 1] > u) {
            cut[m] = cut[m - 1];
            --m;
          }
          cut[m] = u;
        }
      }
    }
    cut[nc++] = u1;
    for (int k = 0; k + 1 < nc; ++k) {
      const double mid = 0.5 * (cut[k] + cut[k + 1]), half = 0.5 * (cut[k + 1] - cut[k]);
      if (!(half > 0)) continue;
      for (int s = -1; s <= 1; s += 2) {
        const double u = mid + s * g * half;
        GaussPoint& p = gp[np++];
        p.x = ax + u * dx;
        p.y = ay + u * dy;
        p.w = half * len;
        double mn = 1;
        for (int i = 0; i < 3; ++i) {
          p.lam[i] = la[i] + u * (lb[i] - la[i]);
          mn = std::min(mn, p.lam[i]);
        }
        p.phi = std::max(0.0, 3 * mn); // round-off must not turn a push into a pull
        p.nb = u;
        p.edge = ed;
      }
    }
  }
  return np;
}

} // namespace rubble::contact::detail
