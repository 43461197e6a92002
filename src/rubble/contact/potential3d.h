#pragma once
// Potential contact between rigid tetrahedral blocks: the 3D DEM's narrow
// phase (issue 22; thesis section 3.2, Eq. 3.1-3.2; MECHANICS-NOTES section
// 4; derivation in docs/theory/contact3d.md).
//
// Every tetrahedron t carries the potential phi_t = 4 min_i lambda_i
// (lambda_i its volume coordinates): 1 at its centroid g_t, 0 on its faces,
// linear in each of the four centroid sub-tetrahedra S_k (the cone from g_t
// over face k, where lambda_k is the smallest and phi_t = 4 lambda_k).
// Eq. 3.1 puts the force -s grad(phi_t) on each volume element of the other
// block inside t (s the penalty [Pa]); by Eq. 3.2 (divergence theorem,
// phi_t = 0 on t's faces) the force on block C from t is the integral over
// C's own boundary inside t,
//   f_C = -s int_{dC cap t} phi_t n_C dA,                               (1)
// n_C the outward unit normal of C. The pair's penalty energy is
//   E_AB = s sum_{a in A, b in B} int_{a cap b} (phi_a + phi_b) dV,     (2)
// and for rigid blocks (1) summed over both orderings (A's surface in B's
// tetrahedra, B's surface in A's) is exactly minus the gradient of (2) under
// rigid motions of A, with the reaction on the target at the same points:
// linear and angular momentum balance, and the energy residual of a leapfrog
// run stays bounded. Faces shared by two tetrahedra of one block cancel, so
// only surface triangles enter; every tetrahedron of the target block enters
// (interior ones too).
//
// The unit of work is one surface triangle T of the contactor against one
// tetrahedron t of the target (tri_tet): T is clipped by t and cut by the
// three planes lambda_j = lambda_k of each sub-tetrahedron into at most four
// convex pieces, on each of which phi_t is linear; a fan triangulation of
// each piece and the closed forms on a triangle with linear phi
//   int phi dA = A (phi_a + phi_b + phi_c) / 3,
//   int phi x dA = A / 12 (sum_i phi_i x_i + (sum_i phi_i)(sum_i x_i))
// give, exactly (to round-off),
//   Phi = int_{T cap t} phi_t dA       ("phi area", [m^2]),
//   x_phi = int phi_t x dA / Phi       (the point where the unit's force and its reaction act),
//   force on the contactor  -s Phi n_T (its reaction +s Phi n_T on the target at x_phi),
//   area |T cap t| and area-weighted centroid.
// Energy from the same pieces (no second clipping): in S_k,
// div(phi (x - g)) = 4 phi - 1 and phi (x - g) is continuous, so
//   int_{C cap t} phi_t dV = 1/4 int_{dC cap t} phi_t (x - g_t).n_C dA + 1/4 |C cap t|,
// and the overlap volume is a surface integral over both orderings,
//   |A cap B| = 1/3 sum_{units} int_{T cap t} (x - o).n_T dA,
// for any point o common to all units of the pair. On a flat triangle
// (x - g).n and (x - o).n are constants, so each unit's shares are
//   volume = (x_T - o).n_T |T cap t| / 3,
//   energy = s [ (x_T - g_t).n_T Phi / 4 + (x_T - o).n_T |T cap t| / 6 ],
// (x_T any vertex of T) and the pair's energy (2) is the sum of the energy
// shares over all units of both orderings, its overlap volume the sum of
// the volume shares. A share alone depends on o; the pair's sums do not.
// Coplanar faces: a triangle in the plane of a face of t (flush side faces
// of two blocks, a face on another block's face, a face along an interior
// face of the other block) lies on the boundary of t, where phi_t = 0, and
// its part in that face counts half in the volume share: the two
// orderings (or the two tetrahedra sharing an interior face) then count the
// patch once with equal normals and cancel with opposite ones, as the
// boundary of A cap B does. "In the plane" is to coplanar_tolerance of the
// height; below it, which slivers fall inside is round-off, and their
// (x - o).n times their area enters the volume: choose o near the overlap
// (the contact point of the previous step, say).
//
// Stiffness and depth. Within sub-tetrahedron k, phi_t = 4 d / h_k with d
// the depth past face k and h_k the height of t over face k: a flat face
// pressed into a face of t feels the pressure s phi = (4 s / h_k) d, a
// stiffness per area 4 s / h_k [Pa/m], and phi peaks (1, pressure s) at
// depth h_k / 4, the centroid, beyond which the force falls: a run must stay
// well short of it. tri_tet reports phi_max (the largest phi_t on T cap t)
// and depth (the largest d = lambda_k h_k there, the distance past the face
// whose potential acts): a penetration past h_k / 8 in sub-tetrahedron k is
// phi_max > 1/2. (Where two sub-tetrahedra meet their lambda agree but their
// heights do not: depth is a diagnostic, phi_max the criterion.)
//
// Units: positions m, penalty s Pa (= N/m^2), forces N, torques N m, energy
// J, areas m^2, volumes m^3; phi is dimensionless. Triangles are given by
// their three vertices (x y z each) counter-clockwise seen from outside the
// contactor (right-hand normal outward); tetrahedra by their four vertices,
// positively oriented ((x1 - x0).((x2 - x0) x (x3 - x0)) > 0). The kernel
// works relative to t's centroid (no digits lost far from the origin), is
// pure, inline and allocation-free.
//
// A pass evaluates each tetrahedron against several triangles: tet_frame
// computes what the kernel needs of t alone (TetFrame: centroid, vertices
// relative to it, face normals, heights) once per tetrahedron and step, and
// tri_tet on a frame gives the same bits as on the coordinates. The
// rejection by T's plane is inlined into the caller; the clipping and
// integration (detail3d::tri_tet_clipped) run only past it. The pair
// reduction takes the units a broad phase listed (broad_phase3d.h) and the
// frames; block_face_scale gives the face scales of the contact stiffness
// (laws3d.h).

#include "rubble/contact/broad_phase.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <span>
#include <vector>

namespace rubble::contact {

/// One surface triangle T of a contactor against one tetrahedron t of a
/// target (tri_tet). All zero when T cap t has no area.
struct TriTetResult {
  double phi_area = 0; ///< Phi = int_{T cap t} phi_t dA [m^2]
  /// x_phi = int phi_t x dA / Phi [m], where the force and its reaction act
  /// (the area centroid when Phi = 0).
  double point[3] = {0, 0, 0};
  /// On the contactor: -s Phi n_T [N]; the target takes -force at point.
  double force[3] = {0, 0, 0};
  double area = 0;       ///< |T cap t| [m^2]
  double volume = 0;     ///< share of the pair's overlap volume, (x_T - o).n_T area / 3 [m^3]
  double energy = 0;     ///< share of the pair's penalty energy (see the header comment) [J]
  double phi_max = 0;    ///< largest phi_t on T cap t [-]
  double depth = 0;      ///< largest depth past the face of the acting sub-tetrahedron [m]
  int pieces = 0;        ///< convex pieces integrated (0 to 4)
  bool coplanar = false; ///< T lies in the plane of a face of t (its area counts half in volume)
};

/// |lambda_i| below which a triangle's vertex counts as in the plane of
/// face i (a distance of 1e-12 of the height): far above the round-off of
/// lambda, far below any overlap that matters (a slab that thin holds 1e-12
/// of the face's volume scale).
inline constexpr double coplanar_tolerance = 1e-12;

/// Heights h_i [m] of a tetrahedron (12 coordinates) over its faces (face i
/// opposite vertex i); zeros for a non-positive volume.
std::array<double, 4> tet_heights(std::span<const double, 12> tet);

/// Normal contact stiffness per area [Pa/m] of a face pressed into a face of
/// height h [m] under penalty s [Pa]: 4 s / h.
inline double face_stiffness(double penalty, double h) {
  return 4 * penalty / h;
}

namespace detail3d {

inline void cross(const double* a, const double* b, double* c) {
  c[0] = a[1] * b[2] - a[2] * b[1];
  c[1] = a[2] * b[0] - a[0] * b[2];
  c[2] = a[0] * b[1] - a[1] * b[0];
}
inline double dot(const double* a, const double* b) {
  return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}

/// A polygon vertex: parameters (u, v) in T (x = x_0 + u e_1 + v e_2) and
/// the four volume coordinates of t there (all linear on T, so a cut
/// interpolates them all with the same weight).
struct Vertex {
  double u, v, l[4];
};

/// Capacity of a polygon: T (3) clipped by 4 face planes has at most 7
/// corners, each piece at most 10; the margin absorbs round-off.
inline constexpr int max_vertices = 16;

/// Sutherland-Hodgman clip of the convex polygon in[0..n) by the half-plane
/// d >= 0, d the linear function with values d[k] at the corners. The cut
/// parameter d_k / (d_k - d_l) comes from the values alone and is the same
/// for -d, so the two sides of a cut get the same point from the same edge.
/// Returns the new count.
inline int clip(const Vertex* in, int n, const double* d, Vertex* out) {
  int m = 0;
  for (int k = 0; k < n; ++k) {
    const int l = k + 1 == n ? 0 : k + 1;
    if (d[k] >= 0 && m < max_vertices) out[m++] = in[k];
    if ((d[k] > 0 && d[l] < 0) || (d[k] < 0 && d[l] > 0)) {
      if (m == max_vertices) continue;
      const double w = d[k] / (d[k] - d[l]);
      Vertex& o = out[m++];
      o.u = in[k].u + w * (in[l].u - in[k].u);
      o.v = in[k].v + w * (in[l].v - in[k].v);
      for (int i = 0; i < 4; ++i) o.l[i] = in[k].l[i] + w * (in[l].l[i] - in[k].l[i]);
    }
  }
  return m;
}

/// Running integrals over T's parameter plane (multiply by 2 |T| for dA).
struct Moments {
  double a = 0, au = 0, av = 0; // int 1, u, v
  double f = 0, fu = 0, fv = 0; // int phi, phi u, phi v
  double phi_max = 0, depth = 0;
  int pieces = 0;
};

/// Adds the convex piece p[0..n) of sub-tetrahedron k (phi = 4 lambda_k,
/// height h over face k): fan triangulation, exact rules for linear phi.
inline void integrate_piece(const Vertex* p, int n, int k, double h, Moments& m) {
  if (n < 3) return;
  double phi[max_vertices];
  for (int i = 0; i < n; ++i) {
    const double lk = std::max(0.0, p[i].l[k]); // round-off must not turn a push into a pull
    phi[i] = 4 * lk;
    m.phi_max = std::max(m.phi_max, phi[i]);
    m.depth = std::max(m.depth, lk * h);
  }
  double sa = 0;
  for (int i = 1; i + 1 < n; ++i) {
    const Vertex &a = p[0], &b = p[i], &c = p[i + 1];
    const double area = 0.5 * ((b.u - a.u) * (c.v - a.v) - (c.u - a.u) * (b.v - a.v));
    const double fa = phi[0], fb = phi[i], fc = phi[i + 1];
    const double sf = fa + fb + fc, su = a.u + b.u + c.u, sv = a.v + b.v + c.v;
    sa += area;
    m.au += area * su / 3;
    m.av += area * sv / 3;
    m.f += area * sf / 3;
    m.fu += area * (fa * a.u + fb * b.u + fc * c.u + sf * su) / 12;
    m.fv += area * (fa * a.v + fb * b.v + fc * c.v + sf * sv) / 12;
  }
  m.a += sa;
  if (sa > 0) ++m.pieces;
}

} // namespace detail3d

/// What tri_tet needs of a tetrahedron t, independent of the triangle: its
/// centroid, vertices relative to it, inward face normals and heights.
/// Computed once per tetrahedron and step (tet_frame) and shared by all the
/// triangles that meet t, it saves their repeating it; tri_tet on a frame
/// gives the same bits as tri_tet on the coordinates.
struct TetFrame {
  double g[3];     ///< centroid [m]
  double t[4][3];  ///< vertices relative to g [m]
  double nf[4][3]; ///< inward normal of face i (opposite vertex i), |nf_i| = 2 |face i| [m^2]
  double v6;       ///< 6 V [m^3] (> 0 for a usable frame)
  double inv6v;    ///< 1 / (6 V)
  double h[4];     ///< heights over the faces [m]
};

namespace detail3d {

/// The centroid and the vertices relative to it (the part of a frame the
/// rejection by T's plane needs).
inline void tet_frame_vertices(std::span<const double, 12> tet, TetFrame& f) {
  for (int d = 0; d < 3; ++d) f.g[d] = 0.25 * (tet[d] + tet[3 + d] + tet[6 + d] + tet[9 + d]);
  for (int i = 0; i < 4; ++i)
    for (int d = 0; d < 3; ++d) f.t[i][d] = tet[3 * i + d] - f.g[d];
}

/// The rest of the frame from its vertices; false for a non-positive volume.
inline bool tet_frame_faces(TetFrame& f) {
  // Volume coordinates: lambda_i(x) = (x - x_f(i)) . N_i / (6 V), N_i the
  // inward normal of face i scaled by twice its area, x_f(i) a vertex of that
  // face (a point on the face gives 0 up to its own round-off).
  double a1[3], a2[3], a3[3];
  for (int d = 0; d < 3; ++d) {
    a1[d] = f.t[1][d] - f.t[0][d];
    a2[d] = f.t[2][d] - f.t[0][d];
    a3[d] = f.t[3][d] - f.t[0][d];
  }
  cross(a2, a3, f.nf[1]);
  cross(a3, a1, f.nf[2]);
  cross(a1, a2, f.nf[3]);
  f.v6 = dot(a1, f.nf[1]);
  {
    double b1[3], b2[3];
    for (int d = 0; d < 3; ++d) {
      b1[d] = f.t[3][d] - f.t[1][d];
      b2[d] = f.t[2][d] - f.t[1][d];
    }
    cross(b1, b2, f.nf[0]);
  }
  if (!(f.v6 > 0)) {
    f.inv6v = 0;
    for (double& h : f.h) h = 0;
    return false;
  }
  f.inv6v = 1.0 / f.v6;
  for (int i = 0; i < 4; ++i) f.h[i] = f.v6 / std::sqrt(dot(f.nf[i], f.nf[i]));
  return true;
}

/// T relative to t's centroid g, its edges and its (unnormalised) normal.
struct TriPlane {
  double p[3][3], e1[3], e2[3], nv[3];
};

/// Fills tp from T and the frame's g and vertices; false when T is
/// degenerate or t lies on one side of T's plane (beyond round-off: a face
/// of t in T's plane is the coplanar case of the kernel).
inline bool triangle_plane_meets(std::span<const double, 9> tri, const TetFrame& tf, TriPlane& tp) {
  for (int i = 0; i < 3; ++i)
    for (int d = 0; d < 3; ++d) tp.p[i][d] = tri[3 * i + d] - tf.g[d];
  for (int d = 0; d < 3; ++d) {
    tp.e1[d] = tp.p[1][d] - tp.p[0][d];
    tp.e2[d] = tp.p[2][d] - tp.p[0][d];
  }
  cross(tp.e1, tp.e2, tp.nv);
  if (!(dot(tp.nv, tp.nv) > 0)) return false; // 2 |T| = 0
  double lo = 0, hi = 0;
  for (int i = 0; i < 4; ++i) {
    const double r[3] = {tf.t[i][0] - tp.p[0][0], tf.t[i][1] - tp.p[0][1], tf.t[i][2] - tp.p[0][2]};
    const double s = dot(r, tp.nv);
    lo = i == 0 ? s : std::min(lo, s);
    hi = i == 0 ? s : std::max(hi, s);
  }
  const double tol = coplanar_tolerance * (hi - lo);
  return !(lo > tol || hi < -tol);
}

} // namespace detail3d

/// The frame of a tetrahedron (12 coordinates). False (frame not usable,
/// tri_tet on it returns false) for a non-positive volume.
inline bool tet_frame(std::span<const double, 12> tet, TetFrame& f) {
  detail3d::tet_frame_vertices(tet, f);
  return detail3d::tet_frame_faces(f);
}

namespace detail3d {

/// The kernel past the rejection by T's plane (tri_tet's body): T clipped
/// by t and cut among the sub-tetrahedra, integrated into out.
inline bool tri_tet_clipped(const TriPlane& tp, const TetFrame& tf,
                            std::span<const double, 3> origin, double penalty, TriTetResult& out) {
  const double* g = tf.g;
  const double(*t)[3] = tf.t;
  const double(*p)[3] = tp.p;
  const double *e1 = tp.e1, *e2 = tp.e2, *nv = tp.nv;
  const double jac = std::sqrt(dot(nv, nv)); // 2 |T|
  const double(*nf)[3] = tf.nf;
  const double inv6v = tf.inv6v;
  const double* h = tf.h;

  detail3d::Vertex poly[2][detail3d::max_vertices];
  static constexpr double uv[3][2] = {{0, 0}, {1, 0}, {0, 1}};
  for (int k = 0; k < 3; ++k) {
    detail3d::Vertex& w = poly[0][k];
    w.u = uv[k][0];
    w.v = uv[k][1];
    for (int i = 0; i < 4; ++i) {
      const double* xf = t[i == 0 ? 1 : 0];
      const double r[3] = {p[k][0] - xf[0], p[k][1] - xf[1], p[k][2] - xf[2]};
      w.l[i] = dot(r, nf[i]) * inv6v;
    }
  }
  // T in the plane of face i (to coplanar_tolerance of the height): lambda_i
  // = 0 on T, phi = 0 on T cap t, and T cap t counts half in the volume.
  bool coplanar = false;
  for (int i = 0; i < 4 && !coplanar; ++i)
    if (std::abs(poly[0][0].l[i]) <= coplanar_tolerance &&
        std::abs(poly[0][1].l[i]) <= coplanar_tolerance &&
        std::abs(poly[0][2].l[i]) <= coplanar_tolerance) {
      coplanar = true;
      for (int k = 0; k < 3; ++k) poly[0][k].l[i] = 0;
    }
  bool inside[4]; // all of T on the inner side of face i
  for (int i = 0; i < 4; ++i) {
    const double l0 = poly[0][0].l[i], l1 = poly[0][1].l[i], l2 = poly[0][2].l[i];
    inside[i] = l0 >= 0 && l1 >= 0 && l2 >= 0;
    if (!inside[i] && !(l0 > 0 || l1 > 0 || l2 > 0)) return false; // T outside face i's plane
  }

  // Clip T by t.
  int n = 3, cur = 0;
  for (int i = 0; i < 4 && n >= 3; ++i) {
    if (inside[i]) continue;
    double d[detail3d::max_vertices];
    for (int k = 0; k < n; ++k) d[k] = poly[cur][k].l[i];
    n = detail3d::clip(poly[cur], n, d, poly[1 - cur]);
    cur = 1 - cur;
  }
  if (n < 3) return false;
  const detail3d::Vertex* q = poly[cur];

  // Split among the sub-tetrahedra and integrate.
  detail3d::Moments m;
  for (int k = 0; k < 4; ++k) {
    // Piece k: lambda_j - lambda_k >= 0 for j != k.
    bool all_in = true, empty = false;
    for (int j = 0; j < 4 && !empty; ++j) {
      if (j == k) continue;
      bool any_pos = false;
      for (int c = 0; c < n; ++c) {
        const double d = q[c].l[j] - q[c].l[k];
        if (d < 0) all_in = false;
        if (d > 0) any_pos = true;
      }
      if (!any_pos) empty = true;
    }
    if (empty) continue;
    if (all_in) {
      // lambda_k is the least at every vertex: each later piece k' would
      // need lambda_k >= lambda_k' somewhere, so it is empty.
      detail3d::integrate_piece(q, n, k, h[k], m);
      break;
    }
    detail3d::Vertex piece[2][detail3d::max_vertices];
    int np = n, pc = 0;
    std::copy(q, q + n, piece[0]);
    for (int j = 0; j < 4 && np >= 3; ++j) {
      if (j == k) continue;
      double d[detail3d::max_vertices];
      bool clip_needed = false;
      for (int c = 0; c < np; ++c) {
        d[c] = piece[pc][c].l[j] - piece[pc][c].l[k];
        if (d[c] < 0) clip_needed = true;
      }
      if (!clip_needed) continue;
      np = detail3d::clip(piece[pc], np, d, piece[1 - pc]);
      pc = 1 - pc;
    }
    detail3d::integrate_piece(piece[pc], np, k, h[k], m);
  }
  if (!(m.a > 0)) return false;

  double nu[3];
  for (int d = 0; d < 3; ++d) nu[d] = nv[d] / jac;
  out.area = jac * m.a;
  out.phi_area = jac * m.f;
  const bool loaded = m.f > 0;
  for (int d = 0; d < 3; ++d) {
    const double cu = loaded ? m.fu / m.f : m.au / m.a, cv = loaded ? m.fv / m.f : m.av / m.a;
    out.point[d] = g[d] + p[0][d] + cu * e1[d] + cv * e2[d];
    out.force[d] = -penalty * out.phi_area * nu[d];
  }
  const double dg = dot(p[0], nu); // (x_T - g).n
  double ro[3];
  for (int d = 0; d < 3; ++d) ro[d] = p[0][d] + (g[d] - origin[d]);
  const double d_o = dot(ro, nu); // (x_T - o).n
  const double weight = coplanar ? 0.5 : 1.0;
  out.volume = weight * d_o * out.area / 3;
  out.energy = penalty * (dg * out.phi_area / 4 + weight * d_o * out.area / 6);
  out.coplanar = coplanar;
  out.phi_max = m.phi_max;
  out.depth = m.depth;
  out.pieces = m.pieces;
  return true;
}

} // namespace detail3d

/// Contact of the contactor's surface triangle tri (9 coordinates,
/// counter-clockwise seen from outside) with the target's tetrahedron of
/// frame tf (tet_frame) under penalty s [Pa], with the pair's volume
/// reference point origin (see the header comment). Fills out and returns
/// true when T cap t has positive area; otherwise out is all zero and the
/// result false (apart, touching, or a degenerate triangle or tetrahedron).
inline bool tri_tet(std::span<const double, 9> tri, const TetFrame& tf,
                    std::span<const double, 3> origin, double penalty, TriTetResult& out) {
  out = TriTetResult{};
  detail3d::TriPlane tp;
  if (!detail3d::triangle_plane_meets(tri, tf, tp)) return false;
  if (!(tf.v6 > 0)) return false;
  return detail3d::tri_tet_clipped(tp, tf, origin, penalty, out);
}

/// Contact of the contactor's surface triangle tri (9 coordinates,
/// counter-clockwise seen from outside) with the target's tetrahedron tet
/// (12 coordinates, positively oriented) under penalty s [Pa], with the
/// pair's volume reference point origin (see the header comment). Fills out
/// and returns true when T cap t has positive area; otherwise out is all
/// zero and the result false (apart, touching, or a degenerate triangle or
/// tetrahedron). The same bits as tri_tet on tet_frame(tet); the face
/// normals are computed only past the rejection by T's plane.
inline bool tri_tet(std::span<const double, 9> tri, std::span<const double, 12> tet,
                    std::span<const double, 3> origin, double penalty, TriTetResult& out) {
  out = TriTetResult{};
  TetFrame f;
  detail3d::tet_frame_vertices(tet, f);
  detail3d::TriPlane tp;
  if (!detail3d::triangle_plane_meets(tri, f, tp)) return false;
  if (!detail3d::tet_frame_faces(f)) return false;
  return detail3d::tri_tet_clipped(tp, f, origin, penalty, out);
}

/// One rigid block's mesh in world coordinates, for the pair reduction.
struct RigidMeshView {
  std::span<const double> nodes; ///< x y z per node [m]
  std::span<const int> surface; ///< 3 node indices per surface triangle, outward (counter-clockwise
                                ///< seen from outside)
  std::span<const int> tets;    ///< 4 node indices per tetrahedron, positively oriented
  std::array<double, 3> centre{}; ///< point about which its torque is taken (centre of mass) [m]
};

/// The potential contact of a pair of rigid blocks A and B, both orderings
/// reduced to forces and torques about each block's centre.
struct BodyPairResult {
  double force[3] = {0, 0, 0};      ///< penalty force on A [N]; B takes -force
  double torque_a[3] = {0, 0, 0};   ///< on A about A's centre [N m]
  double torque_b[3] = {0, 0, 0};   ///< on B about B's centre [N m]
  double point[3] = {0, 0, 0};      ///< phi-weighted centroid of all clipped pieces (x_c) [m]
  double phi_area = 0;              ///< sum of Phi over both orderings [m^2]
  double volume = 0;                ///< overlap volume |A cap B| [m^3]
  double energy = 0;                ///< penalty energy E_AB, Eq. (2) [J]
  double phi_max = 0;               ///< largest phi over all units [-]
  double depth = 0;                 ///< largest depth over all units [m]
  int units = 0;                    ///< (triangle, tetrahedron) units with overlap
  double phi_moment[3] = {0, 0, 0}; ///< sum of Phi x_phi (point = phi_moment / phi_area) [m^3]
};

/// Adds one unit to a pair: a_is_contactor says whether the unit's triangle
/// is A's (then A takes the unit's force) or B's (then A takes the
/// reaction). Torques about ca and cb (3 coordinates each).
inline void add_unit(BodyPairResult& r, const TriTetResult& u, bool a_is_contactor,
                     const double* ca, const double* cb) {
  if (u.area <= 0 && u.phi_area <= 0) return;
  const double sg = a_is_contactor ? 1.0 : -1.0;
  double fa[3], ra[3], rb[3], ta[3], tb[3];
  for (int d = 0; d < 3; ++d) {
    fa[d] = sg * u.force[d];
    ra[d] = u.point[d] - ca[d];
    rb[d] = u.point[d] - cb[d];
  }
  detail3d::cross(ra, fa, ta);
  detail3d::cross(rb, fa, tb);
  for (int d = 0; d < 3; ++d) {
    r.force[d] += fa[d];
    r.torque_a[d] += ta[d];
    r.torque_b[d] -= tb[d];
    r.phi_moment[d] += u.phi_area * u.point[d];
  }
  r.phi_area += u.phi_area;
  r.volume += u.volume;
  r.energy += u.energy;
  r.phi_max = std::max(r.phi_max, u.phi_max);
  r.depth = std::max(r.depth, u.depth);
  ++r.units;
}

/// Sets r.point from the accumulated moments (the mean of the centres when
/// nothing is loaded).
inline void finish(BodyPairResult& r, const double* ca, const double* cb) {
  for (int d = 0; d < 3; ++d)
    r.point[d] = r.phi_area > 0 ? r.phi_moment[d] / r.phi_area : 0.5 * (ca[d] + cb[d]);
}

/// A plane n . x = offset of a block's face: n the outward unit normal [-],
/// offset [m].
struct FacePlane {
  double n[3];
  double offset;
};

/// Exact culls of the units before their kernels (convex blocks only: a
/// face plane bounds a block only where the block is convex). Points more
/// than cull_tolerance outside a plane count as outside it: far above the
/// round-off of coordinates of O(100 m) (1e-14 m), far below any overlap
/// the kernel resolves, so that every unit culled is one the kernel finds
/// empty.
inline constexpr double cull_tolerance = 1e-9; // m

/// One surface triangle per distinct plane of a convex block's surface, or
/// nothing when the block is not convex (a node more than cull_tolerance
/// outside one of its triangles' planes).
std::vector<int> convex_face_triangles(const RigidMeshView& v);

/// The planes of those triangles at the view's node positions.
void face_planes(const RigidMeshView& v, std::span<const int> triangles,
                 std::vector<FacePlane>& planes);

/// True when all the points (x y z each) lie more than cull_tolerance
/// outside one of the planes: they, and their convex hull, miss the convex
/// block the planes bound. False for no planes.
bool outside_a_face(std::span<const FacePlane> planes, std::span<const double> points);

/// Every (surface triangle, tetrahedron) unit of both orderings, summed
/// (the reference reduction, quadratic in the mesh sizes: a model narrows
/// the units by a broad phase first, the sums being unchanged since units
/// apart add nothing). origin: the pair's volume reference point. Node
/// indices are trusted (checked when the meshes were read).
BodyPairResult body_pair_contact(const RigidMeshView& a, const RigidMeshView& b,
                                 std::span<const double, 3> origin, double penalty);

/// The same sums over the given units only: a_in_b holds (surface
/// triangle of A, tetrahedron of B) and b_in_a (surface triangle of B,
/// tetrahedron of A), each sorted (broad_phase3d's candidate_units). Every
/// unit that overlaps must be listed; units listed that do not overlap add
/// nothing. In the order of body_pair_contact's loops the sums are the same
/// bits. frames_a and frames_b: the tetrahedra's frames (tet_frame) in
/// A's and B's tetrahedron order, or empty to compute each unit's.
/// planes_a and planes_b: the blocks' face planes (face_planes) where they
/// are convex, or empty. A contactor triangle whose vertices lie outside one
/// of the target's planes, or whose plane has all the target's nodes (of at
/// most small_target_nodes) more than cull_tolerance on one side, meets none
/// of the target's tetrahedra: its units are skipped, the sums unchanged.
inline constexpr std::size_t small_target_nodes = 32;
BodyPairResult
body_pair_contact(const RigidMeshView& a, const RigidMeshView& b, std::span<const IndexPair> a_in_b,
                  std::span<const IndexPair> b_in_a, std::span<const double, 3> origin,
                  double penalty, std::span<const TetFrame> frames_a = {},
                  std::span<const TetFrame> frames_b = {}, std::span<const FacePlane> planes_a = {},
                  std::span<const FacePlane> planes_b = {});

/// The frames of all tetrahedra of a block (tet_frame), in its order: once
/// per block and step, for body_pair_contact's units.
void tet_frames(const RigidMeshView& v, std::vector<TetFrame>& frames);

/// Scales of a block's surface for its contact stiffness (laws3d.h's
/// face_contact_stiffness) and for the boundaries' potential length.
struct BlockFaceScale {
  int faces = 0;                ///< planar faces (surface triangles grouped by their normal)
  double largest_face_area = 0; ///< area of the largest planar face [m^2]
  /// Area-weighted mean of 1/h over the largest face, h the height of each
  /// of its triangles' tetrahedron over it [1/m]: a face pressed by d into
  /// a rigid flat feels 4 s d times it per area (potential3d's face_stiffness).
  double face_inverse_height = 0;
  double largest_face_normal[3] = {0, 0, 0};   ///< its outward unit normal [-]
  double largest_face_centroid[3] = {0, 0, 0}; ///< its centroid [m] (the view's coordinates)
  double mean_height = 0; ///< area-weighted mean of h over the whole surface [m]
};

/// The block's face scales. Its surface triangles are grouped into planar
/// faces by their unit normals (equal to 1e-9: a convex block has one face
/// per normal). Each surface triangle must be a face of one of its
/// tetrahedra (checked: InputError otherwise).
BlockFaceScale block_face_scale(const RigidMeshView& v);

} // namespace rubble::contact
