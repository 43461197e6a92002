// The 3D DEM's step and its load passes other than contact (model3d.h
// lists them; the contact passes are in model3d_contact.cpp).
#include "rubble/dem3d/model3d.h"

#include "rubble/common/error.h"
#include "rubble/common/format.h"
#include "rubble/common/threads.h"
#include "rubble/contact/halfspace3d.h"
#include "rubble/loads/drag3d.h"

#include <algorithm>
#include <cmath>

namespace rubble::dem3d {

namespace {

using contact::detail3d::cross;
using contact::detail3d::dot;

} // namespace

void Model3D::place_nodes() {
  for (std::int32_t b = 0; b < num_bodies(); ++b) {
    const std::array<double, 9> r = rigid::rotation_matrix(orientation(b));
    const double* c = &_bodies.x[3 * b];
    contact::Box3& box = _box[b];
    for (int d = 0; d < 3; ++d) {
      box.lo[d] = c[d];
      box.hi[d] = c[d];
    }
    for (std::int32_t n = _node_begin[b]; n < _node_begin[b + 1]; ++n) {
      const double* y = &_ref[3 * static_cast<std::size_t>(n)];
      double* x = &_nodes[3 * static_cast<std::size_t>(n)];
      for (int d = 0; d < 3; ++d) {
        x[d] = c[d] + r[3 * d] * y[0] + r[3 * d + 1] * y[1] + r[3 * d + 2] * y[2];
        box.lo[d] = std::min(box.lo[d], x[d]);
        box.hi[d] = std::max(box.hi[d], x[d]);
      }
    }
  }
}

void Model3D::update_broad_phase() {
  if (num_bodies() < 2) return;
  if (!_broad.needs_rebuild(_bodies.x, _q)) return;
  _broad.build(_box, _bodies.x, _q, _radius, _margin);
  _history.remap(_broad.pairs());
}

void Model3D::kick(double h) {
  for (std::int32_t b = 0; b < num_bodies(); ++b) {
    if (_kind[b] != BodyKind::free) continue;
    const double s = h / _bodies.m[b];
    solve::points::kick<3>(_bodies.vp(b), _bodies.fp(b), s);
    Quat p = {_p[4 * b], _p[4 * b + 1], _p[4 * b + 2], _p[4 * b + 3]};
    rigid::torque_kick(orientation(b), p, torque(b), h);
    std::copy(p.begin(), p.end(), &_p[4 * b]);
  }
}

void Model3D::step(double dt) {
  if (!(dt > 0) || !std::isfinite(dt))
    throw InputError(cat("3D DEM: the time step must be > 0 and finite (got ", dt, " s)"));
  kick(0.5 * dt);
  for (std::int32_t b = 0; b < num_bodies(); ++b) {
    if (_kind[b] == BodyKind::fixed) continue;
    const double s = _kind[b] == BodyKind::free ? 1.0 : _motion_scale;
    solve::points::drift<3>(_bodies.xp(b), _bodies.vp(b), s * dt);
    Quat q = orientation(b);
    if (_kind[b] == BodyKind::free) {
      Quat p = {_p[4 * b], _p[4 * b + 1], _p[4 * b + 2], _p[4 * b + 3]};
      rigid::free_rotation(q, p, principal_inertia(b), dt);
      std::copy(p.begin(), p.end(), &_p[4 * b]);
    } else {
      const Vec3 w = omega(b);
      const double wn = std::sqrt(w[0] * w[0] + w[1] * w[1] + w[2] * w[2]);
      if (wn > 0)
        q = rigid::quat_normalized(rigid::quat_mul(
            rigid::quat_from_axis_angle({w[0] / wn, w[1] / wn, w[2] / wn}, wn * dt), q));
    }
    std::copy(q.begin(), q.end(), &_q[4 * b]);
  }
  for (std::size_t k = 0; k < _plane_point.size(); ++k)
    _plane_point[k] += _motion_scale * dt * _plane_velocity[k];
  place_nodes();
  update_broad_phase();
  _power_prev = _power;
  _power_in_prev = _power_in;
  compute_loads(dt);
  kick(0.5 * dt);
  _time += dt;
  ++_steps;
  // The work and dissipation of the step: trapezoids of the rates at its ends.
  _ledger.add_work(0.5 * (_power_in_prev + _power_in) * dt);
  _ledger.add_dissipation(0.5 * (_power_prev + _power) * dt + _slip);
  check_state();
}

void Model3D::check_state() const {
  for (std::int32_t b = 0; b < num_bodies(); ++b) {
    if (_kind[b] != BodyKind::free) continue;
    bool ok = true;
    for (int d = 0; d < 3; ++d)
      ok &= std::isfinite(_bodies.x[3 * b + d]) && std::isfinite(_bodies.v[3 * b + d]);
    for (int d = 0; d < 4; ++d) ok &= std::isfinite(_q[4 * b + d]) && std::isfinite(_p[4 * b + d]);
    if (!ok)
      throw RunError(cat("3D DEM: block ", b, " has a non-finite state at t = ", _time, " s (step ",
                         _steps, "): the run blew up; reduce the time step"));
  }
}

void Model3D::compute_loads(double dt_law) {
  std::fill(_bodies.f.begin(), _bodies.f.end(), 0.0);
  std::fill(_tau.begin(), _tau.end(), 0.0);
  std::fill(_plane_force.begin(), _plane_force.end(), 0.0);
  std::fill(_plane_moment.begin(), _plane_moment.end(), 0.0);
  _stats = ContactStats3D{};
  _live.clear();
  _power = 0;
  _slip = 0;
  _contact_energy = 0;
  _buoyancy_energy = 0;
  for (const LoadPass p : _passes) switch (p) {
    case LoadPass::gravity:
      gravity_loads();
      break;
    case LoadPass::mass_damping:
      damping_loads();
      break;
    case LoadPass::water:
      water_loads();
      break;
    case LoadPass::block_pairs:
      body_contacts(dt_law);
      break;
    case LoadPass::planes:
      plane_contacts(dt_law);
      break;
    }
  // Power of the prescribed motion on the blocks: minus the blocks' loads on
  // the moving bodies and planes times their velocities.
  _power_in = 0;
  for (std::int32_t b = 0; b < num_bodies(); ++b)
    if (_kind[b] == BodyKind::prescribed)
      _power_in -= _motion_scale * (dot(&_bodies.f[3 * b], &_bodies.v[3 * b]) +
                                    dot(&_tau[3 * b], &_omega_pres[3 * b]));
  for (std::int32_t p = 0; p < num_planes(); ++p)
    _power_in -= _motion_scale * dot(&_plane_force[3 * p], &_plane_velocity[3 * p]);
}

void Model3D::list_passes() {
  _passes.clear();
  const Vec3& g = _setup.gravity;
  if (g[0] != 0 || g[1] != 0 || g[2] != 0) _passes.push_back(LoadPass::gravity);
  if (_mass_damping > 0) _passes.push_back(LoadPass::mass_damping);
  if (_setup.water) _passes.push_back(LoadPass::water);
  if (num_bodies() > 1) _passes.push_back(LoadPass::block_pairs);
  if (!_plane_name.empty()) _passes.push_back(LoadPass::planes);
}

std::string Model3D::describe_passes() const {
  std::string s;
  for (const LoadPass p : _passes) {
    if (!s.empty()) s += ", ";
    switch (p) {
    case LoadPass::gravity:
      s += "gravity";
      break;
    case LoadPass::mass_damping:
      s += cat("mass damping (", _mass_damping, " 1/s)");
      break;
    case LoadPass::water:
      s += _setup.drag_coefficient > 0 ? "buoyancy and drag" : "buoyancy";
      break;
    case LoadPass::block_pairs:
      s += cat("block pairs (", num_bodies(), " blocks)");
      break;
    case LoadPass::planes:
      s += cat("planes (", num_planes(), ")");
      break;
    }
  }
  return s.empty() ? "none" : s;
}

void Model3D::gravity_loads() {
  const Vec3& g = _setup.gravity;
  for (std::int32_t b = 0; b < num_bodies(); ++b)
    if (_kind[b] == BodyKind::free)
      for (int d = 0; d < 3; ++d) _bodies.f[3 * b + d] += _bodies.m[b] * g[d];
}

void Model3D::damping_loads() { // settling: -rate m v and -rate L
  for (std::int32_t b = 0; b < num_bodies(); ++b) {
    if (_kind[b] != BodyKind::free) continue;
    const Vec3 l = angular_momentum(b), w = omega(b);
    solve::points::damp<3>(_bodies.fp(b), _bodies.vp(b), _mass_damping * _bodies.m[b]);
    for (int d = 0; d < 3; ++d) _tau[3 * b + d] -= _mass_damping * l[d];
    // The translation's and the rotation's dissipation rates together.
    _power += _mass_damping *
              (_bodies.m[b] * dot(_bodies.vp(b), _bodies.vp(b)) + dot(w.data(), l.data()));
  }
}

void Model3D::water_loads() {
  const double gn = std::sqrt(dot(_setup.gravity.data(), _setup.gravity.data()));
  const double n[3] = {gn > 0 ? -_setup.gravity[0] / gn : 0.0,
                       gn > 0 ? -_setup.gravity[1] / gn : 0.0,
                       gn > 0 ? -_setup.gravity[2] / gn : 1.0};
  const double o[3] = {n[0] * _setup.water_level, n[1] * _setup.water_level,
                       n[2] * _setup.water_level};
  const double k = _setup.water_density * gn;
  const double drag = 0.5 * _setup.water_density * _setup.drag_coefficient;
  for (std::int32_t b = 0; b < num_bodies(); ++b) {
    if (_kind[b] != BodyKind::free) continue;
    const double* c = &_bodies.x[3 * b];
    const double depth_c = dot(o, n) - dot(c, n); // depth of the centre
    if (depth_c < -_radius[b]) continue;          // above the water
    double* f = &_bodies.f[3 * b];
    double* tau = &_tau[3 * b];
    const bool whole = depth_c > _radius[b];
    if (whole) { // wholly submerged: rho_w g V at the centroid (= the centre of mass)
      for (int d = 0; d < 3; ++d) f[d] += k * _volume[b] * n[d];
      _buoyancy_energy += k * _volume[b] * depth_c;
      _stats.submerged_volume += _volume[b];
      if (!(drag > 0)) continue;
    }
    const Vec3 w = omega(b);
    const double* v = &_bodies.v[3 * b];
    for (std::int32_t t = _tri_begin[b]; t < _tri_begin[b + 1]; ++t) {
      const auto [x0, x1, x2] = triangle(b, t);
      contact::HalfspaceMoments m;
      const bool in = contact::halfspace_moments(x0, x1, x2, o, n, m);
      if (!in) continue;
      if (!whole) {
        // -k int d n_T dA at the pressure's points: force and moment about c.
        double ft[3], arm[3], tq[3];
        for (int d = 0; d < 3; ++d) {
          ft[d] = -k * m.normal[d];
          arm[d] = m.dy[d] + (o[d] - c[d]) * m.d;
        }
        cross(arm, ft, tq);
        for (int d = 0; d < 3; ++d) {
          f[d] += ft[d] * m.d;
          tau[d] += tq[d];
        }
        const double nn = dot(n, m.normal);
        _buoyancy_energy -= k * nn * m.d2 / 2;
        _stats.submerged_volume -= nn * m.d;
      }
      if (drag > 0) {
        loads::DragMoments dm;
        if (loads::drag_moments(x0, x1, x2, m.normal, c, v, w.data(), o, n, dm)) {
          double tq[3];
          cross(dm.v2r, m.normal, tq);
          for (int d = 0; d < 3; ++d) {
            f[d] -= drag * dm.v2 * m.normal[d];
            tau[d] -= drag * tq[d];
          }
          _power += drag * dm.v3;
        }
      }
    }
  }
}

void Model3D::set_threads(int n) {
  if (n < 1) throw InputError(cat("3D DEM: ", n, " threads"));
  _threads = usable_threads(n);
}

} // namespace rubble::dem3d
