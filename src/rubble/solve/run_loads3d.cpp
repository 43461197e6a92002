// The loads a 3D run records as means over each record interval
// (run_parts3d.h).
#include "rubble/solve/run_parts3d.h"

#include <algorithm>
#include <limits>
#include <utility>

namespace rubble::solve::detail {

Loads3D::Loads3D(const dem3d::Model3D& model, const scene::Dem3DSpec& spec) {
  for (std::int32_t p = 0; p < model.num_planes(); ++p) {
    const std::string n = model.plane_name(p);
    for (const char* q : {"F_", "M_"})
      for (const char* c : {"_x", "_y", "_z"})
        _names.push_back(q + n + c + (q[0] == 'F' ? " [N]" : " [N m]"));
  }
  std::int32_t mi = 0;
  for (const auto& [name, mat] : spec.materials) {
    const std::int32_t id = mi++;
    if (mat.motion == "free") continue;
    _materials.push_back(id);
    for (const char* c : {"_x", "_y", "_z"}) _names.push_back("F_" + name + c + " [N]");
  }
  _impulse.assign(_names.size(), 0.0);
  now(model, _prev);
}

std::size_t Loads3D::material_column(std::int32_t material) const {
  std::size_t at = _names.size() - 3 * _materials.size(); // after the planes' columns
  for (const std::int32_t id : _materials) {
    if (id == material) return at;
    at += 3;
  }
  return std::numeric_limits<std::size_t>::max();
}

void Loads3D::now(const dem3d::Model3D& model, std::vector<double>& out) const {
  out.clear();
  for (std::int32_t p = 0; p < model.num_planes(); ++p) {
    const auto f = model.plane_force(p), m = model.plane_moment(p);
    out.insert(out.end(), f.begin(), f.end());
    out.insert(out.end(), m.begin(), m.end());
  }
  for (const std::int32_t id : _materials) {
    double f[3] = {0, 0, 0};
    for (std::int32_t b = 0; b < model.num_bodies(); ++b)
      if (model.material(b) == id) {
        const auto fb = model.force(b);
        for (int d = 0; d < 3; ++d) f[d] += fb[d];
      }
    out.insert(out.end(), f, f + 3);
  }
}

void Loads3D::add_step(const dem3d::Model3D& model, double h) {
  if (_impulse.empty()) return;
  now(model, _cur);
  for (std::size_t i = 0; i < _impulse.size(); ++i) _impulse[i] += 0.5 * (_prev[i] + _cur[i]) * h;
  _time += h;
  _prev.swap(_cur);
}

const std::vector<double>& Loads3D::means(const dem3d::Model3D& model) {
  if (_time > 0) {
    _means.resize(_impulse.size());
    for (std::size_t i = 0; i < _impulse.size(); ++i) _means[i] = _impulse[i] / _time;
  } else {
    now(model, _means);
  }
  return _means;
}

void Loads3D::clear() {
  std::fill(_impulse.begin(), _impulse.end(), 0.0);
  _time = 0;
}

void Loads3D::restore(const dem3d::Model3D& model, std::vector<double> impulse, double time) {
  _impulse = std::move(impulse);
  _time = time;
  now(model, _prev);
}

} // namespace rubble::solve::detail
