// The indentor's measurements in a 3D punch-through (indentor3d.h).
#include "rubble/solve/indentor3d.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace rubble::solve {

double cone_angle(std::span<const double> centres, std::span<const double> volumes,
                  const dem3d::Vec3& centre, const dem3d::Vec3& axis, double radius,
                  double fraction) {
  const std::size_t n = volumes.size();
  if (n == 0) return std::numeric_limits<double>::quiet_NaN();
  std::vector<std::pair<double, double>> need(n); // (angle [deg], volume)
  double total = 0;
  for (std::size_t b = 0; b < n; ++b) {
    const double r[3] = {centres[3 * b] - centre[0], centres[3 * b + 1] - centre[1],
                         centres[3 * b + 2] - centre[2]};
    const double s = r[0] * axis[0] + r[1] * axis[1] + r[2] * axis[2];
    const double d = std::hypot(r[0] - s * axis[0], r[1] - s * axis[1], r[2] - s * axis[2]);
    double angle = 0;
    if (d > radius) angle = s > 0 ? std::atan((d - radius) / s) * 180 / M_PI : 90.0;
    need[b] = {angle, volumes[b]};
    total += volumes[b];
  }
  std::sort(need.begin(), need.end());
  double held = 0;
  for (const auto& [angle, v] : need) {
    held += v;
    if (held >= fraction * total * (1 - 1e-12)) return angle;
  }
  return need.back().first;
}

IndentorGauge3D::IndentorGauge3D(const scene::Dem3DSpec& spec, const dem3d::Model3D& model) {
  const scene::Indentor3DSpec& ind = spec.indentor;
  if (ind.name.empty()) return;
  for (int d = 0; d < 3; ++d) _dir[d] = ind.velocity[d] / ind.speed();
  if (ind.is_plane) {
    for (std::int32_t p = 0; p < model.num_planes(); ++p)
      if (model.plane_name(p) == ind.name) _plane = p;
    for (const scene::Plane3DSpec& p : spec.planes)
      if (p.name == ind.name && p.shape == "disc") _radius = 0.5 * p.diameter;
  } else {
    std::int32_t material = 0;
    for (const auto& entry : spec.materials) {
      if (entry.first == ind.name) break;
      ++material;
    }
    _bottom0 = std::numeric_limits<double>::infinity();
    for (std::int32_t b = 0; b < model.num_bodies(); ++b) {
      if (model.material(b) != material) continue;
      if (_body < 0) _body = b;
      for (std::int32_t n = model.node_begin(b); n < model.node_end(b); ++n)
        _bottom0 = std::min(_bottom0, model.nodes()[3 * static_cast<std::size_t>(n) + 2]);
    }
  }
  if (_plane >= 0) _bottom0 = model.plane_point(_plane)[2];
  if (!ind.wall.empty())
    for (std::int32_t p = 0; p < model.num_planes(); ++p)
      if (model.plane_name(p) == ind.wall) _wall = p;
  _origin = point(model);
  start_test(model);
}

dem3d::Vec3 IndentorGauge3D::point(const dem3d::Model3D& model) const {
  return _plane >= 0 ? model.plane_point(_plane) : model.centre(_body);
}

double IndentorGauge3D::travel(const dem3d::Model3D& model) const {
  const dem3d::Vec3 x = point(model);
  return (x[0] - _origin[0]) * _dir[0] + (x[1] - _origin[1]) * _dir[1] +
         (x[2] - _origin[2]) * _dir[2];
}

void IndentorGauge3D::start_test(const dem3d::Model3D& model) {
  _c0.resize(3 * static_cast<std::size_t>(model.num_bodies()));
  for (std::int32_t b = 0; b < model.num_bodies(); ++b) {
    const auto c = model.centre(b);
    std::copy(c.begin(), c.end(), _c0.begin() + 3 * b);
  }
}

double IndentorGauge3D::volume_faster(const dem3d::Model3D& model, double speed) const {
  double v = 0;
  for (std::int32_t b = 0; b < model.num_bodies(); ++b) {
    if (model.kind(b) != dem3d::BodyKind::free) continue;
    const auto u = model.velocity(b);
    if (u[0] * _dir[0] + u[1] * _dir[1] + u[2] * _dir[2] > speed) v += model.volume(b);
  }
  return v;
}

void IndentorGauge3D::displacement_ratio(const dem3d::Model3D& model,
                                         std::vector<double>& out) const {
  const double y = travel(model);
  out.assign(static_cast<std::size_t>(model.num_bodies()), 0.0);
  if (!(y > 0)) return;
  for (std::int32_t b = 0; b < model.num_bodies(); ++b) {
    const auto c = model.centre(b);
    const double* c0 = &_c0[3 * static_cast<std::size_t>(b)];
    out[b] = ((c[0] - c0[0]) * _dir[0] + (c[1] - c0[1]) * _dir[1] + (c[2] - c0[2]) * _dir[2]) / y;
  }
}

IndentorGauge3D::Displaced IndentorGauge3D::displaced(const dem3d::Model3D& model) {
  Displaced out;
  const double y = travel(model);
  _centres.clear();
  _volumes.clear();
  if (y > 0)
    for (std::int32_t b = 0; b < model.num_bodies(); ++b) {
      if (model.kind(b) != dem3d::BodyKind::free) continue;
      const auto c = model.centre(b);
      const double* c0 = &_c0[3 * static_cast<std::size_t>(b)];
      const double u =
          (c[0] - c0[0]) * _dir[0] + (c[1] - c0[1]) * _dir[1] + (c[2] - c0[2]) * _dir[2];
      if (u <= 0.1 * y) continue;
      _centres.insert(_centres.end(), c.begin(), c.end());
      _volumes.push_back(model.volume(b));
      out.volume += model.volume(b);
    }
  out.cone_angle = std::numeric_limits<double>::quiet_NaN();
  if (round() && !_volumes.empty())
    out.cone_angle = cone_angle(_centres, _volumes, point(model), _dir, _radius, 0.9);
  return out;
}

} // namespace rubble::solve
