#pragma once
// Rigid blocks in the plane (the 2D DEM's bodies, thesis section 3.1): mass
// properties from the block's triangles, the reduction of nodal forces to a
// force and a torque about the centre of mass, the leapfrog step of the
// centre and the angle, and the expansion of the body's motion back to its
// nodes. The 3D sibling holds a quaternion instead of the angle
// (rigid/rotation3d.h) with the same four steps.
//
// Conventions: positions [m], velocities [m/s], angles [rad] anticlockwise,
// per metre of out-of-plane thickness: masses [kg/m], moments of inertia
// [kg m^2/m], forces [N/m], torques [N m/m].

#include "rubble/graph/AdjacencyList.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <span>
#include <vector>

namespace rubble::rigid {

/// The state of one rigid body in the plane.
struct Body2D {
  std::int32_t body = -1; ///< the mesh body
  double c[2] = {0, 0};   ///< centre of mass [m]
  double theta = 0;       ///< rotation from the reference configuration [rad]
  double vc[2] = {0, 0};  ///< velocity of the centre [m/s]
  double omega = 0;       ///< angular velocity [rad/s]
  double mass = 0;        ///< [kg/m]
  double inertia = 0;     ///< polar moment about the centre [kg m^2/m]
};

/// The net force [N/m] and the torque about the centre [N m/m] on a body.
struct Wrench2D {
  double f[2] = {0, 0};
  double torque = 0;
};

/// For a triangle with corners p_i relative to a point: sum_i p_i.p_i +
/// sum_{i<j} p_i.p_j. The integral of |r|^2 over the triangle (r from that
/// point) is its area / 6 times this (exact for a linear triangle).
inline double triangle_polar_sum(const double p[3][2]) {
  auto dot = [](const double* a, const double* b) { return a[0] * b[0] + a[1] * b[1]; };
  return dot(p[0], p[0]) + dot(p[1], p[1]) + dot(p[2], p[2]) + dot(p[0], p[1]) + dot(p[1], p[2]) +
         dot(p[2], p[0]);
}

/// Force and torque about the body's centre of nodal forces f (2 per node)
/// at positions x (2 per node) on the body's nodes.
inline Wrench2D reduce(const Body2D& b, std::span<const std::int32_t> nodes, const double* x,
                       const double* f) {
  Wrench2D w;
  for (auto n : nodes) {
    w.f[0] += f[2 * n];
    w.f[1] += f[2 * n + 1];
    w.torque += (x[2 * n] - b.c[0]) * f[2 * n + 1] - (x[2 * n + 1] - b.c[1]) * f[2 * n];
  }
  return w;
}

/// Mass-proportional damping at rate alpha [1/s] on the body's motion:
/// -alpha m v_c and -alpha I omega added to w. Returns the dissipation
/// rate [W/m].
inline double damp(const Body2D& b, double alpha, Wrench2D& w) {
  w.f[0] -= alpha * b.mass * b.vc[0];
  w.f[1] -= alpha * b.mass * b.vc[1];
  w.torque -= alpha * b.inertia * b.omega;
  return alpha * (b.mass * (b.vc[0] * b.vc[0] + b.vc[1] * b.vc[1]) + b.inertia * b.omega * b.omega);
}

/// Adds to `kinetic` the body's kinetic energy [J/m] at v(n) = v(n-1/2) +
/// kick a(n) (kick: half the step), translation then rotation.
inline void add_kinetic(const Body2D& b, const Wrench2D& w, double kick, double& kinetic) {
  for (int d = 0; d < 2; ++d) {
    const double vn = b.vc[d] + kick * w.f[d] / b.mass;
    kinetic += 0.5 * b.mass * vn * vn;
  }
  const double wn = b.omega + kick * w.torque / b.inertia;
  kinetic += 0.5 * b.inertia * wn * wn;
}

/// The leapfrog step: v(n+1/2) = v(n-1/2) + dt a(n), x(n+1) = x(n) + dt
/// v(n+1/2), for the centre and the angle alike (in the plane the angular
/// momentum I omega is the angle's conjugate momentum, and the step is
/// symplectic). Returns vc_x + vc_y + omega, for the caller's blow-up check.
inline double advance(Body2D& b, const Wrench2D& w, double dt) {
  b.vc[0] += dt * w.f[0] / b.mass;
  b.vc[1] += dt * w.f[1] / b.mass;
  b.omega += dt * w.torque / b.inertia;
  const double sum = b.vc[0] + b.vc[1] + b.omega;
  b.c[0] += dt * b.vc[0];
  b.c[1] += dt * b.vc[1];
  b.theta += dt * b.omega;
  return sum;
}

/// The body's motion on its nodes: x = c + R(theta) o, v = v_c + omega x
/// (R o), o the nodes' offsets from the centre in the reference
/// configuration (2 per node).
inline void place_nodes(const Body2D& b, std::span<const std::int32_t> nodes, const double* offset,
                        double* x, double* v) {
  const double co = std::cos(b.theta), si = std::sin(b.theta);
  for (std::size_t i = 0; i < nodes.size(); ++i) {
    const double ox = offset[2 * i], oy = offset[2 * i + 1];
    const double rx = co * ox - si * oy, ry = si * ox + co * oy;
    const std::int32_t n = nodes[i];
    x[2 * n] = b.c[0] + rx;
    x[2 * n + 1] = b.c[1] + ry;
    v[2 * n] = b.vc[0] - b.omega * ry;
    v[2 * n + 1] = b.vc[1] + b.omega * rx;
  }
}

/// The rigid bodies of a 2D mesh: each body's state, its nodes and their
/// reference offsets from its centre.
class RigidBodies2D {
public:
  RigidBodies2D() = default;
  /// is_rigid: per mesh body; cells: 3 node ids per cell; cell_body: per
  /// cell; density: per cell, the inertia's density [kg/m^3] (mass scaling
  /// included); area: per cell [m^2]; node_body: per node; X: reference
  /// positions (2 per node). Mass and centre are the sums over the body's
  /// cells, the polar moment exact for its triangles.
  RigidBodies2D(std::span<const std::uint8_t> is_rigid, std::span<const std::int32_t> cells,
                std::span<const std::int32_t> cell_body, std::span<const double> density,
                std::span<const double> area, std::span<const std::int32_t> node_body,
                std::span<const double> X);

  std::size_t size() const { return _bodies.size(); }
  bool empty() const { return _bodies.empty(); }
  Body2D& operator[](std::size_t r) { return _bodies[r]; }
  const Body2D& operator[](std::size_t r) const { return _bodies[r]; }
  std::span<const Body2D> bodies() const { return _bodies; }
  /// The rigid body of mesh body b, or -1.
  std::int32_t index_of(std::int32_t b) const { return _index[static_cast<std::size_t>(b)]; }
  /// Rigid body r's nodes (increasing ids) and their offsets (2 per node).
  std::span<const std::int32_t> nodes(std::size_t r) const {
    return _nodes.links(static_cast<std::int32_t>(r));
  }
  const double* offsets(std::size_t r) const {
    return &_offset[2 * static_cast<std::size_t>(_nodes.offsets()[r])];
  }
  /// The largest squared distance of a node from the centre [m^2].
  double max_radius2(std::size_t r) const;
  /// The smallest mass a point load on the body moves: min(m, I / r_max^2)
  /// [kg/m] (a load at the farthest node turns the body about its centre).
  double effective_mass(std::size_t r) const {
    const double rmax2 = max_radius2(r);
    return std::min(_bodies[r].mass, _bodies[r].inertia / std::max(rmax2, 1e-300));
  }
  /// Bytes held.
  std::size_t memory() const;

private:
  std::vector<Body2D> _bodies;
  std::vector<std::int32_t> _index;          // mesh body -> rigid body or -1
  graph::AdjacencyList<std::int32_t> _nodes; // rigid body -> its nodes
  std::vector<double> _offset;               // 2 per entry of _nodes
};

} // namespace rubble::rigid
