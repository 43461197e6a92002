// Sleeping blocks of the 2D FEM-DEM (SleepParameters in model2d.h; the
// error it adds: docs/performance.md "Sleeping").
//
// The unit that sleeps is a cluster: the free bodies joined by bond points
// that have not broken (intact points tie nodes, softening ones carry a
// cohesive force: either couples the blocks' motion). A cluster sleeps
// only as a whole, so no tie group and no softening point ever joins a
// sleeping node to an awake one, and no bond can fail while its cluster
// sleeps (its holding forces are not evaluated: the nodes do not move).
//
// While asleep, a body's nodes keep their positions and zero velocity, and
// the step leaves them out of the element, gravity, buoyancy, drag,
// mass-damping and node passes (the awake lists, Sleep2D::awake) and out of every contact
// pair with another still body (sleeping, or prescribed and at rest). A
// pair of an awake and a sleeping body is evaluated: the awake one feels
// the sleeping one as a fixed obstacle, and the force on the sleeping side
// is dropped. What the skipped still pairs contribute to the contact
// energy, the pair count and the force on prescribed bodies (a floor
// holding sleeping blocks) is constant while they stay still: it is
// evaluated once per change (the _frozen_ caches), as is the sleeping
// cells' buoyancy energy (per unit g: gravity ramps while settling). The
// strain and gravitational energies are state functions the record
// evaluates over every cell and node anyway, so the energy balance holds
// across sleeping, with the kinetic energy removed at sleep counted as
// dissipated.

#include "rubble/common/error.h"
#include "rubble/common/format.h"
#include "rubble/graph/union_find.h"
#include "rubble/loads/body_forces.h"
#include "rubble/solve/model2d.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <span>

namespace rubble::solve {

namespace {

constexpr double inf = std::numeric_limits<double>::infinity();

using graph::find_root;

// Per body, the bounding box (lo_x, lo_y, hi_x, hi_y) of its nodes at x.
void body_boxes(std::span<const double> x, std::span<const std::int32_t> node_body,
                std::int32_t num_bodies, std::vector<double>& box) {
  box.resize(4 * static_cast<std::size_t>(num_bodies));
  for (std::int32_t b = 0; b < num_bodies; ++b) {
    double* q = &box[4 * b];
    q[0] = q[1] = inf;
    q[2] = q[3] = -inf;
  }
  for (std::size_t n = 0; n < node_body.size(); ++n) {
    double* q = &box[4 * node_body[n]];
    q[0] = std::min(q[0], x[2 * n]);
    q[1] = std::min(q[1], x[2 * n + 1]);
    q[2] = std::max(q[2], x[2 * n]);
    q[3] = std::max(q[3], x[2 * n + 1]);
  }
}

// True when the gap between boxes a and b (lo_x, lo_y, hi_x, hi_y) is at
// most d along both axes.
bool boxes_near(const double* a, const double* b, double d) {
  return a[0] <= b[2] + d && b[0] <= a[2] + d && a[1] <= b[3] + d && b[1] <= a[3] + d;
}

} // namespace

double Model2D::default_sleep_distance() const {
  // The largest extent of a block that may sleep (free, no prescribed
  // nodes: not a consolidated layer held at its top).
  std::vector<double> box;
  body_boxes(_X, _node_body, _mesh.num_bodies(), box);
  double extent = 0;
  for (std::int32_t b = 0; b < _mesh.num_bodies(); ++b)
    if (_body_kind[b] != BodyKind::prescribed && !_sleep.anchored[b])
      extent = std::max({extent, box[4 * b + 2] - box[4 * b], box[4 * b + 3] - box[4 * b + 1]});
  return extent;
}

void Model2D::compute_clusters() {
  // Bodies joined by bond points that have not broken; each body names the
  // smallest body of its cluster.
  _sleep.cluster.resize(static_cast<std::size_t>(_mesh.num_bodies()));
  std::iota(_sleep.cluster.begin(), _sleep.cluster.end(), 0);
  if (_bond_pass)
    for (std::int32_t p = 0; p < _points.size(); ++p) {
      if (_bond_history.state[p] == bonds::BondState::broken) continue;
      graph::unite(_sleep.cluster, _node_body[_points.node_a[p]], _node_body[_points.node_b[p]]);
    }
  for (std::int32_t b = 0; b < _mesh.num_bodies(); ++b)
    _sleep.cluster[b] = find_root(_sleep.cluster, b);
}

void Model2D::set_load_scale(double s) {
  if (s == _load_scale) return;
  _load_scale = s;
  if (!_sleep.on) return;
  std::fill(_sleep.rest.begin(), _sleep.rest.end(), 0.0);
  if (_sleep.stats.bodies == 0) return;
  for (std::int32_t b = 0; b < _mesh.num_bodies(); ++b)
    if (_sleep.asleep[b] && _sleep.cluster[b] == b) ++_sleep.stats.wakes;
  std::fill(_sleep.asleep.begin(), _sleep.asleep.end(), 0);
  apply_sleep_set();
}

void Model2D::check_sleep() {
  const SleepParameters& sp = _setup.sleep;
  const double elapsed = _time - _sleep.check_time;
  _sleep.check_time = _time;
  const std::int32_t nb = _mesh.num_bodies(), nn = num_nodes();

  // Per body: the bounding box and the largest node speed.
  body_boxes(_nodes.x, _node_body, nb, _sleep.body_box);
  _sleep.body_v2.assign(static_cast<std::size_t>(nb), 0.0);
  for (std::int32_t n = 0; n < nn; ++n)
    _sleep.body_v2[_node_body[n]] =
        std::max(_sleep.body_v2[_node_body[n]],
                 _nodes.v[2 * n] * _nodes.v[2 * n] + _nodes.v[2 * n + 1] * _nodes.v[2 * n + 1]);

  // Rest timers and the moving bodies: awake free bodies faster than the
  // speed, prescribed bodies in motion (a deformable body with a moving
  // boundary moves its nodes: its speed tells).
  const double s2 = sp.speed * sp.speed;
  double vmax2 = 0;
  _sleep.moving.clear();
  for (std::int32_t b = 0; b < nb; ++b) {
    if (_body_kind[b] == BodyKind::prescribed) {
      const auto& vp = _setup.velocity[_body_material[b]];
      const double v2 = _motion_scale * _motion_scale * (vp[0] * vp[0] + vp[1] * vp[1]);
      if (v2 > 0) {
        _sleep.moving.push_back(b);
        vmax2 = std::max(vmax2, v2);
      }
      continue;
    }
    if (_sleep.asleep[b]) continue;
    if (_sleep.body_v2[b] < s2) {
      _sleep.rest[b] += elapsed;
    } else {
      _sleep.rest[b] = 0;
      _sleep.moving.push_back(b);
      vmax2 = std::max(vmax2, _sleep.body_v2[b]);
    }
  }
  // A moving body must not reach a sleeping one before the next check.
  const double reach = _sleep.distance + 2 * std::sqrt(vmax2) * elapsed;

  compute_clusters();

  // Per cluster (at its root): 1 some body awake, 2 some asleep, 4 every
  // awake body long enough at rest and free to sleep, 8 near a moving body.
  _sleep.cluster_flags.assign(static_cast<std::size_t>(nb), 4);
  for (std::int32_t b = 0; b < nb; ++b) {
    std::uint8_t& f = _sleep.cluster_flags[_sleep.cluster[b]];
    if (_body_kind[b] == BodyKind::prescribed) {
      f &= static_cast<std::uint8_t>(~4);
      continue;
    }
    if (_sleep.asleep[b]) {
      f |= 2;
    } else {
      f |= 1;
      if (_sleep.rest[b] < sp.time || _sleep.anchored[b]) f &= static_cast<std::uint8_t>(~4);
    }
  }
  for (std::int32_t b = 0; b < nb; ++b) {
    std::uint8_t& f = _sleep.cluster_flags[_sleep.cluster[b]];
    if (!(f & 6) || (f & 8) || _body_kind[b] == BodyKind::prescribed) continue;
    for (auto m : _sleep.moving)
      if (m != b && boxes_near(&_sleep.body_box[4 * b], &_sleep.body_box[4 * m], reach)) {
        f |= 8;
        break;
      }
  }

  // Decide per cluster: a sleeping cluster wakes when a moving body is near
  // (or part of it is awake); an awake one sleeps when it may.
  bool changed = false;
  double removed = 0;
  for (std::int32_t b = 0; b < nb; ++b) {
    if (_body_kind[b] == BodyKind::prescribed) continue;
    const std::uint8_t f = _sleep.cluster_flags[_sleep.cluster[b]];
    const bool root = _sleep.cluster[b] == b;
    if (f & 2) {
      if (f & 9) {
        _sleep.asleep[b] = 0;
        _sleep.rest[b] = 0;
        changed = true;
        if (root) ++_sleep.stats.wakes;
      }
    } else if ((f & 4) && !(f & 8)) {
      _sleep.asleep[b] = 1;
      changed = true;
      if (root) ++_sleep.stats.sleeps;
    }
  }
  if (!changed) return;
  // Bodies that fell asleep now: velocities (and accelerations) to zero.
  for (std::int32_t n = 0; n < nn; ++n) {
    const std::int32_t b = _node_body[n];
    if (!_sleep.asleep[b] || _body_kind[b] != BodyKind::deformable) continue;
    const double v2 = _nodes.v[2 * n] * _nodes.v[2 * n] + _nodes.v[2 * n + 1] * _nodes.v[2 * n + 1];
    if (v2 == 0) continue;
    removed += 0.5 * _nodes.m[n] * v2;
    _nodes.v[2 * n] = _nodes.v[2 * n + 1] = 0.0;
    _a[2 * n] = _a[2 * n + 1] = 0.0;
  }
  for (std::size_t r = 0; r < _rigid.size(); ++r) {
    rigid::Body2D& rb = _rigid[r];
    if (!_sleep.asleep[rb.body]) continue;
    removed += 0.5 * (rb.mass * (rb.vc[0] * rb.vc[0] + rb.vc[1] * rb.vc[1]) +
                      rb.inertia * rb.omega * rb.omega);
    rb.vc[0] = rb.vc[1] = rb.omega = 0.0;
    for (auto n : _rigid.nodes(r)) _nodes.v[2 * n] = _nodes.v[2 * n + 1] = 0;
  }
  _sleep.stats.kinetic_removed += removed;
  _ledger.add_loss(removed);
  apply_sleep_set();
}

void Model2D::apply_sleep_set() {
  if (_sleep.cluster.size() != _sleep.asleep.size()) compute_clusters();
  auto awake = [&](std::int32_t n) { return !_sleep.asleep[_node_body[n]]; };
  _sleep.awake.cells.clear();
  _sleep.stats.cells = 0;
  for (auto c : _deformable_cells) {
    if (awake(_cells[3 * c]))
      _sleep.awake.cells.push_back(c);
    else
      ++_sleep.stats.cells;
  }
  _sleep.awake.free.clear();
  _sleep.sleeping_free.clear();
  for (auto n : _free_nodes) (awake(n) ? _sleep.awake.free : _sleep.sleeping_free).push_back(n);
  _sleep.awake.loaded_nodes.clear();
  for (auto n : _loaded_nodes)
    if (awake(n)) _sleep.awake.loaded_nodes.push_back(n);
  _sleep.awake.loaded_tri.clear();
  std::vector<std::int32_t> still_tri;
  for (std::size_t i = 0; i < _loaded_cells.size(); i += 3) {
    auto& to = awake(_loaded_cells[i]) ? _sleep.awake.loaded_tri : still_tri;
    to.insert(to.end(), &_loaded_cells[i], &_loaded_cells[i] + 3);
  }
  _sleep.stats.bodies = 0;
  for (auto a : _sleep.asleep) _sleep.stats.bodies += a;
  if (_threads > 1) build_thread_slots();
  list_passes(); // the cells threaded or not

  // Still surfaces: sleeping bodies, and prescribed bodies at rest.
  for (std::size_t t = 0; t < _surface.size(); ++t) {
    const std::int32_t b = _surface_body[t];
    bool still = _sleep.asleep[b] != 0;
    if (_body_kind[b] == BodyKind::prescribed) {
      const auto& vp = _setup.velocity[_body_material[b]];
      still = _motion_scale == 0 || (vp[0] == 0 && vp[1] == 0);
    }
    _sleep.surface_frozen[t] = still;
  }

  // The still pairs' part of the contact, and the sleeping cells' buoyancy.
  _sleep.frozen_contact_energy = 0;
  _sleep.frozen_pairs = 0;
  for (auto& mf : _sleep.frozen_material_force) mf = {0.0, 0.0};
  _sleep.frozen_buoyancy_per_g = 0;
  if (_sleep.stats.bodies == 0) return;
  if (_contact_pass) {
    contact::ContactParams p = contact_params(std::max(_last_dt, 0.0));
    contact::PairResult r;
    double h[contact::keys_per_pair];
    const auto pairs = _broad.pairs();
    for (std::size_t k = 0; k < pairs.size(); ++k) {
      const auto [i, j] = pairs[k];
      if (!_sleep.surface_frozen[i] || !_sleep.surface_frozen[j] || _broad.excluded()[k]) continue;
      if (!eval_pair(k, std::max(_last_dt, 0.0), p, nullptr, h, r, true)) continue;
      ++_sleep.frozen_pairs;
      _sleep.frozen_contact_energy += r.energy + r.spring_energy;
      for (int side = 0; side < 2; ++side) {
        const std::int32_t t = side == 0 ? i : j;
        if (!_surface_kinematic[t]) continue;
        auto& mf = _sleep.frozen_material_force[_body_material[_surface_body[t]]];
        for (int c = 0; c < 3; ++c)
          for (int d = 0; d < 2; ++d) mf[d] += r.f[6 * side + 2 * c + d];
      }
    }
  }
  if (_setup.water && !still_tri.empty()) {
    std::vector<double> scratch(_nodes.x.size(), 0.0);
    _sleep.frozen_buoyancy_per_g = loads::add_buoyancy(still_tri, _nodes.x, _setup.water_density,
                                                       1.0, _setup.water_level, scratch);
  }
}

} // namespace rubble::solve
