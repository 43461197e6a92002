#pragma once
// Pure 2D geometry kernels of the ridge generator's sequential deposition
// (meshing/ridge2d.cpp): convex polygons moving along +y (a buoyant block
// rising) or turning about a point (a block pivoting about its contact until
// it rests), exact first-contact distances and angles, and the overlap
// depth. No thesis equation: this is the geometry that builds the initial
// rubble of thesis section 4.3 (Fig. 4.9) before the mechanics take over.
//
// A polygon is a flat array of n corners (x0, y0, x1, y1, ...),
// counter-clockwise and convex. Every function is a function of one or two
// polygons only, allocates nothing and is inlinable; the loops over
// neighbours live in ridge2d.cpp.

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

namespace rubble::meshing::geo2d {

inline constexpr double inf = std::numeric_limits<double>::infinity();

/// The corners (counter-clockwise) of a rectangle of length `l` along its
/// axis and thickness `t`, centred at (cx, cy), its axis at angle `theta`
/// [rad] from +x.
inline void rectangle(double l, double t, double theta, double cx, double cy, double out[8]) {
  const double c = std::cos(theta), s = std::sin(theta);
  const double u[4][2] = {
      {-0.5 * l, -0.5 * t}, {0.5 * l, -0.5 * t}, {0.5 * l, 0.5 * t}, {-0.5 * l, 0.5 * t}};
  for (int i = 0; i < 4; ++i) {
    out[2 * i] = cx + c * u[i][0] - s * u[i][1];
    out[2 * i + 1] = cy + s * u[i][0] + c * u[i][1];
  }
}

/// Signed area (positive counter-clockwise).
inline double area(const double* p, int n) {
  double a = 0;
  for (int i = 0; i < n; ++i) {
    const int j = (i + 1) % n;
    a += p[2 * i] * p[2 * j + 1] - p[2 * j] * p[2 * i + 1];
  }
  return 0.5 * a;
}

/// Centroid of the corners (the area centroid for a parallelogram).
inline void corner_mean(const double* p, int n, double& gx, double& gy) {
  gx = gy = 0;
  for (int i = 0; i < n; ++i) gx += p[2 * i], gy += p[2 * i + 1];
  gx /= n;
  gy /= n;
}

/// Axis-aligned bounding box: out = {xmin, ymin, xmax, ymax}.
inline void bbox(const double* p, int n, double out[4]) {
  out[0] = out[2] = p[0];
  out[1] = out[3] = p[1];
  for (int i = 1; i < n; ++i) {
    out[0] = std::min(out[0], p[2 * i]);
    out[2] = std::max(out[2], p[2 * i]);
    out[1] = std::min(out[1], p[2 * i + 1]);
    out[3] = std::max(out[3], p[2 * i + 1]);
  }
}

inline void translate(double* p, int n, double dx, double dy) {
  for (int i = 0; i < n; ++i) p[2 * i] += dx, p[2 * i + 1] += dy;
}

/// Rotates p by `phi` [rad, counter-clockwise] about (cx, cy).
inline void rotate(double* p, int n, double cx, double cy, double phi) {
  const double c = std::cos(phi), s = std::sin(phi);
  for (int i = 0; i < n; ++i) {
    const double ux = p[2 * i] - cx, uy = p[2 * i + 1] - cy;
    p[2 * i] = cx + c * ux - s * uy;
    p[2 * i + 1] = cy + s * ux + c * uy;
  }
}

/// Height of the segment (q0, q1) above x, or NaN if x is outside its
/// x-range or the segment is vertical (a vertical edge is met first at one
/// of its end points, which the vertex tests cover).
inline double segment_y_at(const double* q0, const double* q1, double x) {
  const double dx = q1[0] - q0[0];
  if (dx == 0) return std::numeric_limits<double>::quiet_NaN();
  const double t = (x - q0[0]) / dx;
  if (t < 0 || t > 1) return std::numeric_limits<double>::quiet_NaN();
  return q0[1] + t * (q1[1] - q0[1]);
}

/// How far polygon `a` must move along +y to first touch polygon `b`, when
/// `a` starts entirely below `b`: the smallest vertical gap between a vertex
/// of one and an edge of the other (for convex polygons the first contact
/// is always such a pair). inf when their x-ranges do not overlap.
inline double rise_distance(const double* a, int na, const double* b, int nb) {
  double d = inf;
  for (int i = 0; i < na; ++i) {
    const double* p = a + 2 * i;
    for (int j = 0; j < nb; ++j) {
      const double y = segment_y_at(b + 2 * j, b + 2 * ((j + 1) % nb), p[0]);
      if (y == y) d = std::min(d, y - p[1]);
    }
  }
  for (int j = 0; j < nb; ++j) {
    const double* q = b + 2 * j;
    for (int i = 0; i < na; ++i) {
      const double y = segment_y_at(a + 2 * i, a + 2 * ((i + 1) % na), q[0]);
      if (y == y) d = std::min(d, q[1] - y);
    }
  }
  return d;
}

/// Distance from point p to the segment (q0, q1).
inline double point_segment_distance(const double* p, const double* q0, const double* q1) {
  const double tx = q1[0] - q0[0], ty = q1[1] - q0[1];
  const double l2 = tx * tx + ty * ty;
  double t = l2 > 0 ? ((p[0] - q0[0]) * tx + (p[1] - q0[1]) * ty) / l2 : 0.0;
  t = std::clamp(t, 0.0, 1.0);
  return std::hypot(p[0] - q0[0] - t * tx, p[1] - q0[1] - t * ty);
}

/// Distance from p to the boundary of polygon b.
inline double point_boundary_distance(const double* p, const double* b, int nb) {
  double d = inf;
  for (int j = 0; j < nb; ++j)
    d = std::min(d, point_segment_distance(p, b + 2 * j, b + 2 * ((j + 1) % nb)));
  return d;
}

/// Overlap depth of two convex polygons by the separating axis theorem: the
/// smallest overlap of their projections on the edge normals of both. A
/// positive value is the depth of the overlap (the shortest translation that
/// separates them); zero or negative means they touch or are apart.
inline double overlap_depth(const double* a, int na, const double* b, int nb) {
  double depth = inf;
  for (int pass = 0; pass < 2; ++pass) {
    const double* p = pass ? b : a;
    const int np = pass ? nb : na;
    for (int i = 0; i < np; ++i) {
      const int j = (i + 1) % np;
      double nx = p[2 * j + 1] - p[2 * i + 1], ny = p[2 * i] - p[2 * j];
      const double l = std::hypot(nx, ny);
      if (l == 0) continue;
      nx /= l;
      ny /= l;
      double amin = inf, amax = -inf, bmin = inf, bmax = -inf;
      for (int k = 0; k < na; ++k) {
        const double s = a[2 * k] * nx + a[2 * k + 1] * ny;
        amin = std::min(amin, s), amax = std::max(amax, s);
      }
      for (int k = 0; k < nb; ++k) {
        const double s = b[2 * k] * nx + b[2 * k + 1] * ny;
        bmin = std::min(bmin, s), bmax = std::max(bmax, s);
      }
      depth = std::min(depth, std::min(amax, bmax) - std::max(amin, bmin));
    }
  }
  return depth;
}

/// Smallest angle phi in (phi_min, 2 pi) at which point p, turning about c
/// in direction s (+1 counter-clockwise, -1 clockwise), lies on the segment
/// (q0, q1); inf if it never does. The point's circle meets the segment's
/// line n.x = n.q0 where r cos(alpha + psi - beta) = k (alpha the angle of
/// p - c, beta that of the unit normal n, k = n.(q0 - c), psi = s phi).
inline double point_segment_turn(const double* p, const double* c, int s, const double* q0,
                                 const double* q1, double phi_min) {
  const double ux = p[0] - c[0], uy = p[1] - c[1];
  const double r = std::hypot(ux, uy);
  const double tx = q1[0] - q0[0], ty = q1[1] - q0[1];
  const double l = std::hypot(tx, ty);
  if (r == 0 || l == 0) return inf;
  const double nx = ty / l, ny = -tx / l;
  const double k = nx * (q0[0] - c[0]) + ny * (q0[1] - c[1]);
  if (std::abs(k) > r) return inf;
  const double alpha = std::atan2(uy, ux), beta = std::atan2(ny, nx);
  const double g = std::acos(std::clamp(k / r, -1.0, 1.0));
  constexpr double two_pi = 2 * std::numbers::pi;
  double best = inf;
  for (double sign : {-1.0, 1.0}) {
    double phi = std::fmod(s * (beta - alpha + sign * g), two_pi);
    if (phi < 0) phi += two_pi;
    if (phi <= phi_min) continue;
    const double cs = std::cos(s * phi), sn = std::sin(s * phi);
    const double px = c[0] + cs * ux - sn * uy, py = c[1] + sn * ux + cs * uy;
    const double t = ((px - q0[0]) * tx + (py - q0[1]) * ty) / (l * l);
    if (t < -1e-12 || t > 1 + 1e-12) continue;
    best = std::min(best, phi);
  }
  return best;
}

/// Smallest angle phi > phi_min by which polygon a, turning about c in
/// direction s, first touches polygon b (nb = 2: a segment): a vertex of a
/// meeting an edge of b, or a vertex of b meeting an edge of a (seen from a,
/// b turns the other way). Exact, so a turn cannot jump over an obstacle.
inline double turn_angle(const double* a, int na, const double* b, int nb, const double* c, int s,
                         double phi_min) {
  double phi = inf;
  const int eb = nb == 2 ? 1 : nb, ea = na == 2 ? 1 : na;
  for (int i = 0; i < na; ++i)
    for (int j = 0; j < eb; ++j)
      phi = std::min(
          phi, point_segment_turn(a + 2 * i, c, s, b + 2 * j, b + 2 * ((j + 1) % nb), phi_min));
  for (int j = 0; j < nb; ++j)
    for (int i = 0; i < ea; ++i)
      phi = std::min(
          phi, point_segment_turn(b + 2 * j, c, -s, a + 2 * i, a + 2 * ((i + 1) % na), phi_min));
  return phi;
}

} // namespace rubble::meshing::geo2d
