#pragma once
// The translational state of point masses with the dimension D as a
// compile-time parameter, in flat arrays of stride D, and the kernels that
// step it. The 2D model's nodes are a PointState<2> (per metre of
// out-of-plane thickness: kg/m, N/m), the 3D DEM's block centres a
// PointState<3> (kg, N); what rotates (a rigid block's angle, a
// quaternion and its momentum) is held beside it by the rigid module.
//
// The kernels act on one point's D components: the passes loop over the
// points they own and call them, so both models take the same arithmetic
// (and the same rounding) from one place.

#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

namespace rubble::solve {

template <int D>
struct PointState {
  static_assert(D == 2 || D == 3, "points move in the plane or in space");
  static constexpr int dim = D;

  std::vector<double> x;     ///< positions [m], D per point
  std::vector<double> v;     ///< velocities [m/s], D per point
  std::vector<double> f;     ///< forces [N or N/m], D per point
  std::vector<double> m;     ///< masses [kg or kg/m] (the inertia), one per point
  std::vector<double> inv_m; ///< 1 / m, 0 where m is 0 (points without inertia)

  std::int32_t size() const { return static_cast<std::int32_t>(m.size()); }
  /// n points at rest at the origin, without mass.
  void resize(std::int32_t n) {
    const auto k = static_cast<std::size_t>(n);
    x.assign(D * k, 0.0);
    v.assign(D * k, 0.0);
    f.assign(D * k, 0.0);
    m.assign(k, 0.0);
    inv_m.assign(k, 0.0);
  }
  /// Sets the masses (n of them) and their inverses.
  void set_masses(std::vector<double> masses) {
    m = std::move(masses);
    inv_m.resize(m.size());
    for (std::size_t i = 0; i < m.size(); ++i) inv_m[i] = m[i] > 0 ? 1.0 / m[i] : 0.0;
  }
  double* xp(std::int32_t i) { return &x[D * static_cast<std::size_t>(i)]; }
  double* vp(std::int32_t i) { return &v[D * static_cast<std::size_t>(i)]; }
  double* fp(std::int32_t i) { return &f[D * static_cast<std::size_t>(i)]; }
  const double* xp(std::int32_t i) const { return &x[D * static_cast<std::size_t>(i)]; }
  const double* vp(std::int32_t i) const { return &v[D * static_cast<std::size_t>(i)]; }
  const double* fp(std::int32_t i) const { return &f[D * static_cast<std::size_t>(i)]; }
  std::size_t bytes() const {
    return (x.capacity() + v.capacity() + f.capacity() + m.capacity() + inv_m.capacity()) *
           sizeof(double);
  }
};

namespace points {

/// a . b over D components, in component order.
template <int D>
inline double dot(const double* a, const double* b) {
  double s = a[0] * b[0];
  for (int d = 1; d < D; ++d) s += a[d] * b[d];
  return s;
}

/// The kick v += s a (s: a step, or a step over a mass when a is a force).
template <int D>
inline void kick(double* v, const double* a, double s) {
  for (int d = 0; d < D; ++d) v[d] += s * a[d];
}

/// The drift x += s v.
template <int D>
inline void drift(double* x, const double* v, double s) {
  for (int d = 0; d < D; ++d) x[d] += s * v[d];
}

/// The accelerations a = f / m from the inverse mass.
template <int D>
inline void accelerate(double* a, const double* f, double inv_m) {
  for (int d = 0; d < D; ++d) a[d] = f[d] * inv_m;
}

/// One leapfrog step of a point from v(n-1/2) and its acceleration a(n):
/// v(n+1/2) = v(n-1/2) + dt a(n), x(n+1) = x(n) + dt v(n+1/2). Returns the
/// sum of the new velocity's components (finite exactly when each is: the
/// blow-up check's input).
template <int D>
inline double leapfrog(double* x, double* v, const double* a, double dt) {
  kick<D>(v, a, dt);
  drift<D>(x, v, dt);
  double s = v[0];
  for (int d = 1; d < D; ++d) s += v[d];
  return s;
}

/// Mass-proportional damping: f -= c v with c = alpha m [kg/s or kg/(m s)].
/// Returns the dissipation rate c |v|^2 [W or W/m].
template <int D>
inline double damp(double* f, const double* v, double c) {
  for (int d = 0; d < D; ++d) f[d] -= c * v[d];
  return c * dot<D>(v, v);
}

} // namespace points
} // namespace rubble::solve
