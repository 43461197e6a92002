#include "rubble/solve/model2d.h"
#include "rubble/common/threads.h"
#include "rubble/solve/model2d_parts.h"

#include "rubble/common/error.h"
#include "rubble/common/format.h"
#include "rubble/loads/body_forces.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdlib>
#include <iterator>
#include <limits>
#include <map>
#include <numeric>
#include <stdexcept>
#include <thread>

namespace rubble::solve {
// The parts shared by the model's files (model2d_parts.h).
using namespace detail;

Model2D::Model2D(const mesh::Mesh& mesh, ModelSetup setup)
    : detail::Model2DData(mesh, std::move(setup)) {
  if (mesh.gdim() != 2 || mesh.cell_type() != mesh::CellType::tri3)
    throw InputError(cat("the 2D FEM-DEM needs a 2D mesh of 3-node triangles, not ",
                         mesh::to_string(mesh.cell_type()), " (use mesh.order = 1)"));
  const std::size_t nmat = mesh.material_names().size();
  if (_setup.materials.size() != nmat || _setup.kind.size() != nmat ||
      _setup.velocity.size() != nmat)
    throw std::invalid_argument("Model2D: one material, kind and velocity per mesh material");

  const std::int32_t nn = mesh.num_nodes(), nc = mesh.num_cells();
  _X.resize(2 * static_cast<std::size_t>(nn));
  for (std::int32_t n = 0; n < nn; ++n) {
    _X[2 * n] = mesh.x()[3 * n];
    _X[2 * n + 1] = mesh.x()[3 * n + 1];
  }
  _nodes.resize(nn);
  _nodes.x = _X;
  _cells = mesh.cells().array();
  _cell_material.resize(nc);
  for (std::int32_t c = 0; c < nc; ++c)
    _cell_material[c] = mesh.body_material()[mesh.cell_body()[c]];
  _node_body = mesh.node_body();
  _body_material.assign(mesh.body_material().begin(), mesh.body_material().end());
  _body_kind.resize(mesh.num_bodies());
  for (std::int32_t b = 0; b < mesh.num_bodies(); ++b)
    _body_kind[b] = _setup.kind[_body_material[b]];

  _geometry = fem::precompute_cst(_X, _cells);
  if (!(_setup.mass_scale >= 1))
    throw InputError(cat("mass scale ", _setup.mass_scale, " must be at least 1"));
  auto masses = fem::lumped_mass(_geometry, _cells, _cell_material, _setup.materials, nn);
  for (double& m : masses) m *= _setup.mass_scale;
  _nodes.set_masses(std::move(masses));

  for (std::int32_t c = 0; c < nc; ++c) {
    const BodyKind k = _body_kind[mesh.cell_body()[c]];
    if (k == BodyKind::deformable) _deformable_cells.push_back(c);
    if (k != BodyKind::prescribed)
      _loaded_cells.insert(_loaded_cells.end(), &_cells[3 * c], &_cells[3 * c] + 3);
    _has_viscosity |= k == BodyKind::deformable && _setup.materials[_cell_material[c]].eta > 0;
  }
  // Prescribed boundary nodes (deformable bodies only): they leave the free
  // nodes and follow their velocity.
  std::vector<std::int32_t> bc_of(static_cast<std::size_t>(nn), -1);
  for (std::size_t b = 0; b < _setup.boundaries.size(); ++b)
    for (auto n : _setup.boundaries[b].nodes) {
      if (n < 0 || n >= nn) throw std::invalid_argument("Model2D: boundary node out of range");
      if (_body_kind[_node_body[n]] != BodyKind::deformable)
        throw InputError(cat("boundary '", _setup.boundaries[b].name, "': node ", n,
                             " belongs to body ", _node_body[n],
                             ", which is not deformable; prescribe the motion of rigid "
                             "blocks through their material (materials.NAME.motion)"));
      if (bc_of[n] >= 0 && bc_of[n] != static_cast<std::int32_t>(b))
        throw InputError(cat("boundaries '", _setup.boundaries[bc_of[n]].name, "' and '",
                             _setup.boundaries[b].name, "' both prescribe node ", n));
      bc_of[n] = static_cast<std::int32_t>(b);
    }
  for (std::int32_t n = 0; n < nn; ++n)
    if (bc_of[n] >= 0) {
      _bc_nodes.push_back(n);
      _bc_index.push_back(bc_of[n]);
    }
  _boundary_force.assign(_setup.boundaries.size(), {0.0, 0.0});
  for (std::size_t i = 0; i < _bc_nodes.size(); ++i)
    for (int d = 0; d < 2; ++d)
      _nodes.v[2 * _bc_nodes[i] + d] = _setup.boundaries[_bc_index[i]].velocity[d];
  for (std::int32_t n = 0; n < nn; ++n) {
    const BodyKind k = _body_kind[_node_body[n]];
    if (k == BodyKind::deformable && bc_of[n] < 0) _free_nodes.push_back(n);
    if (k == BodyKind::prescribed) _kinematic_nodes.push_back(n);
    if (k != BodyKind::prescribed) _loaded_nodes.push_back(n);
  }

  // Rigid blocks: mass, centre and exact polar moment of their triangles.
  {
    std::vector<std::uint8_t> is_rigid(static_cast<std::size_t>(mesh.num_bodies()));
    for (std::int32_t b = 0; b < mesh.num_bodies(); ++b)
      is_rigid[b] = _body_kind[b] == BodyKind::rigid;
    std::vector<double> density(static_cast<std::size_t>(nc));
    for (std::int32_t c = 0; c < nc; ++c)
      density[c] = _setup.mass_scale * _setup.materials[_cell_material[c]].rho;
    _rigid = rigid::RigidBodies2D(is_rigid, _cells, mesh.cell_body(), density, _geometry.area0,
                                  _node_body, _X);
  }

  // Surface triangles: cells with an edge that no other cell of their body shares.
  std::map<std::pair<std::int32_t, std::int32_t>, int> edge_count;
  for (std::int32_t c = 0; c < nc; ++c)
    for (int e = 0; e < 3; ++e) {
      std::int32_t a = _cells[3 * c + e], b = _cells[3 * c + (e + 1) % 3];
      ++edge_count[{std::min(a, b), std::max(a, b)}];
    }
  _cell_h.resize(nc);
  double edge_sum = 0;
  std::int64_t edge_n = 0;
  for (std::int32_t c = 0; c < nc; ++c) {
    const std::int32_t* cn = &_cells[3 * c];
    _cell_h[c] = min_altitude(&_X[2 * cn[0]], &_X[2 * cn[1]], &_X[2 * cn[2]]);
    bool surface = false;
    for (int e = 0; e < 3; ++e) {
      std::int32_t a = cn[e], b = cn[(e + 1) % 3];
      if (edge_count[{std::min(a, b), std::max(a, b)}] == 1) {
        surface = true;
        edge_sum += std::hypot(_X[2 * a] - _X[2 * b], _X[2 * a + 1] - _X[2 * b + 1]);
        ++edge_n;
      }
    }
    if (!surface) continue;
    _surface.push_back(c);
    _surface_nodes.insert(_surface_nodes.end(), cn, cn + 3);
    const std::int32_t body = mesh.cell_body()[c];
    _surface_body.push_back(body);
    _surface_kinematic.push_back(_body_kind[body] == BodyKind::prescribed);
    _surface_rigid.push_back(_body_kind[body] != BodyKind::deformable);
  }
  // The mass a contact of each surface triangle moves, for the friction
  // bound (ContactParams::dt_over_mass): its smallest nodal mass, the
  // block's effective mass for rigid blocks, infinite for prescribed ones.
  for (std::size_t t = 0; t < _surface.size(); ++t) {
    const std::int32_t body = _surface_body[t];
    double m = inf;
    if (_body_kind[body] == BodyKind::deformable)
      for (int i = 0; i < 3; ++i) m = std::min(m, _nodes.m[_surface_nodes[3 * t + i]]);
    _surface_mass.push_back(m);
  }
  for (std::size_t r = 0; r < _rigid.size(); ++r) {
    const double meff = _rigid.effective_mass(r);
    for (std::size_t t = 0; t < _surface.size(); ++t)
      if (_surface_body[t] == _rigid[r].body) _surface_mass[t] = meff;
  }
  _margin = _setup.margin > 0 ? _setup.margin : (edge_n ? 0.25 * edge_sum / edge_n : 0.0);
  _contact_pass = mesh.num_bodies() > 1 && _setup.penalty > 0 && !_surface.empty();
  _body_points.assign(mesh.num_bodies(), 8.0);
  // Contact laws: law 0 for every pair of materials, then one per pair law.
  _laws.push_back({_setup.penalty, _setup.friction, _setup.contact_damping,
                   friction_stiffness_factor * _setup.penalty});
  _law_of.assign(nmat * nmat, 0);
  for (const auto& pl : _setup.pair_laws) {
    const auto a = pl.materials[0], b = pl.materials[1];
    if (a < 0 || b < 0 || static_cast<std::size_t>(a) >= nmat ||
        static_cast<std::size_t>(b) >= nmat)
      throw std::invalid_argument("Model2D: a pair law names a material out of range");
    if (!(pl.penalty > 0) || !std::isfinite(pl.penalty) || !(pl.friction >= 0) ||
        !std::isfinite(pl.friction) || !(pl.damping >= 0) || !std::isfinite(pl.damping))
      throw InputError(cat("contact law of materials '", mesh.material_names()[a], "' and '",
                           mesh.material_names()[b], "': penalty ", pl.penalty,
                           " Pa must be positive, friction ", pl.friction, " and damping ",
                           pl.damping, " N s/m^4 non-negative"));
    _law_of[a * nmat + b] = _law_of[b * nmat + a] = static_cast<std::uint8_t>(_laws.size());
    _laws.push_back({pl.penalty, pl.friction, pl.damping, friction_stiffness_factor * pl.penalty});
    if (_laws.size() > 255) throw InputError("more than 254 contact laws of material pairs");
  }
  _pair_laws = _laws.size() > 1;
  for (std::size_t t = 0; t < _surface.size(); ++t)
    _surface_material.push_back(_body_material[_surface_body[t]]);
  _sticky = _setup.friction_model == contact::FrictionModel::stick_slip &&
            std::any_of(_laws.begin(), _laws.end(), [](const Law& l) { return l.friction > 0; });

  // Freeze bonds: only when an interface with bond facets is bonded.
  bool any_bonded = false;
  for (std::size_t f = 0; f < mesh.bonds().size(); ++f) {
    auto it = _setup.interfaces.find(mesh.interface_names()[mesh.bonds().interface_id[f]]);
    any_bonded |= it != _setup.interfaces.end() && it->second.bonded;
  }
  for (const auto& [name, props] : _setup.interfaces)
    if (std::find(mesh.interface_names().begin(), mesh.interface_names().end(), name) ==
        mesh.interface_names().end())
      throw InputError(cat("[interfaces.", name, "]: the mesh has no bond interface '", name,
                           "' (physical group 'bond:", name, "')"));
  _a.assign(_nodes.x.size(), 0.0);
  if (any_bonded) {
    _points = bonds::bond_points(mesh);
    auto props = _setup.interfaces;
    for (const auto& name : mesh.interface_names())
      if (!props.count(name)) props[name].bonded = false; // contact only
    _strengths = bonds::assign_strengths(_points, mesh.interface_names(), props, _setup.seed);
    for (std::int32_t p = 0; p < _points.size(); ++p) {
      if (!_strengths.bonded[p]) continue;
      for (std::int32_t n : {_points.node_a[p], _points.node_b[p]})
        if (_body_kind[_node_body[n]] != BodyKind::deformable || bc_of[n] >= 0)
          throw InputError(cat("bond interface '", mesh.interface_names()[_points.interface_id[p]],
                               "': node ", n, " at (", _X[2 * n], ", ", _X[2 * n + 1], ") is on a ",
                               bc_of[n] >= 0 ? "prescribed boundary" : "rigid or prescribed block",
                               "; freeze bonds join deformable blocks"));
    }
    _setup.bond_law.friction = _setup.friction;
    bonds::validate(_setup.bond_law);
    // Eq. 3.7 takes the friction of the pair of the point's two materials.
    if (_pair_laws) {
      _strengths.friction.resize(static_cast<std::size_t>(_points.size()));
      for (std::int32_t p = 0; p < _points.size(); ++p)
        _strengths.friction[p] =
            _laws[_law_of[_body_material[_node_body[_points.node_a[p]]] * nmat +
                          _body_material[_node_body[_points.node_b[p]]]]]
                .friction;
    }
    _bond_history = bonds::BondHistory(_points, _strengths);
    _softening = std::count(_bond_history.state.begin(), _bond_history.state.end(),
                            bonds::BondState::softening);
    _tie_ws = bonds::TieWorkspace(_points);
    _tie_ws.maps = std::make_shared<const bonds::TieMaps>(bonds::tie_maps(_points, _nodes.m));
    _hold.assign(2 * static_cast<std::size_t>(_points.size()), 0.0);
    _bond_pass = true;
    // Node -> surface triangles, for the contact exclusions across intact bonds.
    std::vector<std::int32_t> count(static_cast<std::size_t>(nn) + 1, 0);
    for (auto n : _surface_nodes) ++count[n + 1];
    for (std::size_t i = 1; i < count.size(); ++i) count[i] += count[i - 1];
    std::vector<std::int32_t> data(count.back()), pos(count.begin(), count.end() - 1);
    for (std::size_t t = 0; t < _surface.size(); ++t)
      for (int i = 0; i < 3; ++i)
        data[pos[_surface_nodes[3 * t + i]]++] = static_cast<std::int32_t>(t);
    _node_surface = graph::AdjacencyList<std::int32_t>(std::move(data), std::move(count));
    if (_contact_pass) update_contact_exclusions();
  }
  _points_next.assign(mesh.num_bodies(), 0.0);
  if (_contact_pass) rebuild_contacts();
  _material_force.assign(nmat, {0.0, 0.0});

  // Sleeping: the hot loops run over the awake part of these lists.
  _sleep.awake.cells = _deformable_cells;
  _sleep.awake.free = _free_nodes;
  _sleep.awake.loaded_nodes = _loaded_nodes;
  _sleep.awake.loaded_tri = _loaded_cells;
  _sleep.frozen_material_force.assign(nmat, {0.0, 0.0});
  const auto& sp = _setup.sleep;
  if (sp.enabled) {
    if (!(sp.speed > 0) || !(sp.time >= 0) || !(sp.distance >= 0) || sp.interval < 1)
      throw InputError(cat("sleep: speed ", sp.speed, " m/s must be positive, time ", sp.time,
                           " s and distance ", sp.distance, " m non-negative, interval ",
                           sp.interval, " steps at least 1"));
    _sleep.on = true;
    const std::int32_t nb = mesh.num_bodies();
    _sleep.asleep.assign(nb, 0);
    _sleep.rest.assign(nb, 0.0);
    _sleep.anchored.assign(nb, 0);
    for (auto n : _bc_nodes) _sleep.anchored[_node_body[n]] = 1;
    _sleep.distance = sp.distance > 0 ? sp.distance : default_sleep_distance();
    _sleep.surface_frozen.assign(_surface.size(), 0);
    apply_sleep_set();
  }
  list_passes();
}

void Model2D::set_motion_scale(double s) {
  // Prescribed bodies are still at a zero scale (while settling).
  const bool changed = (s == 0) != (_motion_scale == 0);
  _motion_scale = s;
  if (_sleep.on && changed) apply_sleep_set();
  for (std::size_t i = 0; i < _bc_nodes.size(); ++i)
    for (int d = 0; d < 2; ++d)
      _nodes.v[2 * _bc_nodes[i] + d] = s * _setup.boundaries[_bc_index[i]].velocity[d];
  for (auto n : _kinematic_nodes)
    for (int d = 0; d < 2; ++d)
      _nodes.v[2 * n + d] = s * _setup.velocity[_body_material[_node_body[n]]][d];
}

void Model2D::set_body_velocity(std::int32_t body, double vx, double vy) {
  if (body < 0 || body >= _mesh.num_bodies() || _body_kind[body] == BodyKind::prescribed)
    throw std::invalid_argument(cat("set_body_velocity: body ", body, " is not a free body"));
  if (body_asleep(body)) {
    // Its cluster wakes with it.
    for (std::int32_t b = 0; b < _mesh.num_bodies(); ++b)
      if (_sleep.cluster[b] == _sleep.cluster[body]) _sleep.asleep[b] = 0;
    _sleep.rest[body] = 0;
    ++_sleep.stats.wakes;
    apply_sleep_set();
  }
  // Body -> nodes and body -> rigid block, built at the first call: a scan
  // of every node per call made giving each block of a large pile its
  // velocity quadratic in the number of blocks.
  if (_body_nodes.num_nodes() != _mesh.num_bodies()) {
    std::vector<std::int32_t> ids(static_cast<std::size_t>(num_nodes()));
    for (std::int32_t n = 0; n < num_nodes(); ++n) ids[n] = n;
    std::vector<std::int32_t> count(static_cast<std::size_t>(_mesh.num_bodies()) + 1, 0);
    for (std::int32_t n = 0; n < num_nodes(); ++n) ++count[_node_body[n] + 1];
    for (std::size_t b = 1; b < count.size(); ++b) count[b] += count[b - 1];
    std::vector<std::int32_t> pos(count.begin(), count.end() - 1);
    for (std::int32_t n = 0; n < num_nodes(); ++n) ids[pos[_node_body[n]]++] = n;
    _body_nodes = graph::AdjacencyList<std::int32_t>(std::move(ids), std::move(count));
  }
  for (const std::int32_t n : _body_nodes.links(body)) {
    _nodes.v[2 * n] = vx;
    _nodes.v[2 * n + 1] = vy;
  }
  _merge_ties = _bond_pass;
  if (const std::int32_t r = _rigid.index_of(body); r >= 0) {
    _rigid[r].vc[0] = vx;
    _rigid[r].vc[1] = vy;
    _rigid[r].omega = 0;
  }
}

void Model2D::update_contact_exclusions() {
  // Triangles joined across an intact bond do not contact each other, but
  // only while every bond point that joins them is intact: once one of them
  // has failed, contact acts between the pair (their shared, still tied edge
  // has no overlap, so it costs no force). Otherwise a point released under
  // compression, whose normal force contact must carry (Eq. 3.8), could
  // sink into the other block unresisted while a neighbouring point still
  // holds the pair excluded, and the contact would then appear at once with
  // all that overlap when the last point failed.
  // Triangles of two bodies that meet only at a tie group, which no point
  // joins directly (a corner where several blocks meet), are excluded while
  // every point of the group is intact: the group's nodes then move as one
  // (one acceleration, and one velocity: merge_tie_velocities), so the pair
  // cannot overlap at that corner; at the group's first failure they are
  // released.
  // The broad phase keeps the excluded pairs in its list, marked: setting
  // or releasing them moves no pair, so the stick-slip history stays
  // aligned with it.
  std::vector<contact::IndexPair> ex, released, keep;
  _ex_intact.resize(static_cast<std::size_t>(_points.size()));
  for (std::int32_t p = 0; p < _points.size(); ++p) {
    const bool intact = _bond_history.state[p] == bonds::BondState::intact;
    _ex_intact[p] = intact;
    add_point_pairs(p, intact ? ex : released);
  }
  _ex_group.assign(static_cast<std::size_t>(_points.num_groups()), 1);
  for (std::int32_t p = 0; p < _points.size(); ++p)
    if (!_ex_intact[p]) _ex_group[_points.group[p]] = 0;
  for (std::int32_t g = 0; g < _points.num_groups(); ++g)
    add_corner_pairs(g, _ex_group[g] ? ex : released);
  for (auto* v : {&ex, &released}) {
    std::sort(v->begin(), v->end());
    v->erase(std::unique(v->begin(), v->end()), v->end());
  }
  std::set_difference(ex.begin(), ex.end(), released.begin(), released.end(),
                      std::back_inserter(keep));
  _broad.set_excluded_pairs(keep);
}

void Model2D::add_point_pairs(std::int32_t p, std::vector<contact::IndexPair>& out) const {
  for (auto i : _node_surface.links(_points.node_a[p]))
    for (auto j : _node_surface.links(_points.node_b[p]))
      out.emplace_back(std::min(i, j), std::max(i, j));
}

void Model2D::add_corner_pairs(std::int32_t g, std::vector<contact::IndexPair>& out) const {
  // The pairs of the group's triangles on two bodies, less those its points
  // join directly (both lists sorted).
  auto& all = _ex_corner;
  all.clear();
  const auto nodes = _points.group_nodes.links(g);
  for (std::size_t u = 0; u < nodes.size(); ++u)
    for (std::size_t w = u + 1; w < nodes.size(); ++w)
      for (auto i : _node_surface.links(nodes[u]))
        for (auto j : _node_surface.links(nodes[w]))
          if (_surface_body[i] != _surface_body[j])
            all.emplace_back(std::min(i, j), std::max(i, j));
  if (all.empty()) return;
  const std::size_t n_all = all.size();
  for (const std::int32_t p : _points.group_points.links(g)) add_point_pairs(p, all);
  const auto mid = all.begin() + static_cast<std::ptrdiff_t>(n_all);
  std::sort(all.begin(), mid);
  std::sort(mid, all.end());
  std::set_difference(all.begin(), mid, mid, all.end(), std::back_inserter(out));
}

void Model2D::release_contact_exclusions() {
  // Points only fail (intact -> softening -> broken), so the excluded pairs
  // only leave: those of the points that failed since the last call and the
  // corner pairs of their groups, their marks cleared in the broad phase's
  // list (no pair moves, nothing is remapped; nothing is allocated once the
  // vectors are warm). A point found intact again (not a path the bond law
  // has) would need the full rebuild, which it then gets.
  _ex_drop.clear();
  for (std::int32_t p = 0; p < _points.size(); ++p) {
    const bool intact = _bond_history.state[p] == bonds::BondState::intact;
    if (intact == static_cast<bool>(_ex_intact[p])) continue;
    if (intact) return update_contact_exclusions();
    _ex_intact[p] = 0;
    add_point_pairs(p, _ex_drop);
    if (std::uint8_t& whole = _ex_group[_points.group[p]]; whole) {
      whole = 0;
      add_corner_pairs(_points.group[p], _ex_drop);
    }
  }
  if (_ex_drop.empty()) return;
  std::sort(_ex_drop.begin(), _ex_drop.end());
  _broad.release_excluded_pairs(_ex_drop);
}

void Model2D::merge_tie_velocities() {
  _merge_ties = false;
  const auto merged =
      bonds::merge_tied_velocities(_points, _bond_history.state, _nodes.m, _nodes.v, _tie_ws);
  _tie_merge.components += merged.components;
  _tie_merge.kinetic_energy += merged.kinetic_energy;
  // After the balance's reference state the loss is dissipation.
  _ledger.add_loss(merged.kinetic_energy);
}

bonds::BondCounts Model2D::bond_counts() const {
  return _bond_pass ? bonds::count_states(_bond_history) : bonds::BondCounts{};
}

std::int32_t Model2D::lock_bond_forces() {
  if (!_bond_pass) return 0;
  // The holding forces of the last step's forces, recomputed serially (the
  // threaded step keeps them in per-part arrays); the model's accelerations
  // are left as they are.
  std::vector<double> a(_a.size()), hold(_hold.size());
  bonds::tie_pass(_points, _bond_history.state, _nodes.m, _nodes.f, a, hold, _tie_ws, 1);
  const std::int32_t over =
      bonds::overstressed_points(_points, _strengths, _setup.bond_law, hold, _bond_history);
  _bond_history.locked = std::move(hold);
  return over;
}

void Model2D::rebuild_contacts() {
  _broad.build(_surface_nodes, _nodes.x, _surface_body, _margin);
  remap_friction_history();
}

void Model2D::remap_friction_history() {
  if (_sticky) _friction.remap(_broad.pairs());
}

std::int64_t Model2D::stuck_keys() const {
  return _friction.nonzero();
}

Model2D::Snapshot Model2D::snapshot() const {
  Snapshot s{_time,
             _steps,
             _nodes.x,
             _nodes.v,
             {},
             _bond_history,
             energies(),
             _ledger.reference(),
             _ledger.started(),
             {},
             {},
             0.0,
             {},
             {},
             {},
             0.0,
             {}};
  for (const auto& r : _rigid.bodies())
    s.rigid.insert(s.rigid.end(), {r.c[0], r.c[1], r.theta, r.vc[0], r.vc[1], r.omega});
  _friction.save(s.friction_pairs, s.friction_force);
  s.last_dt = _last_dt;
  s.body_points = _body_points;
  if (_sleep.on) {
    s.asleep = _sleep.asleep;
    s.rest = _sleep.rest;
    s.sleep_check_time = _sleep.check_time;
    s.sleep = _sleep.stats;
  }
  return s;
}

void Model2D::restore(const Snapshot& s) {
  if (s.x.size() != _nodes.x.size() || s.v.size() != _nodes.v.size() ||
      s.rigid.size() != 6 * _rigid.size())
    throw InputError("checkpoint does not match the model (different mesh or scene)");
  _time = s.time;
  _steps = s.steps;
  _nodes.x = s.x;
  _nodes.v = s.v;
  for (std::size_t r = 0; r < _rigid.size(); ++r) {
    const double* q = &s.rigid[6 * r];
    _rigid[r].c[0] = q[0];
    _rigid[r].c[1] = q[1];
    _rigid[r].theta = q[2];
    _rigid[r].vc[0] = q[3];
    _rigid[r].vc[1] = q[4];
    _rigid[r].omega = q[5];
  }
  if (_bond_pass) {
    if (s.bonds.size() != _bond_history.size() ||
        (!s.bonds.locked.empty() && s.bonds.locked.size() != _hold.size()))
      throw InputError("checkpoint does not match the model (different bonds)");
    _bond_history = s.bonds;
    _softening = std::count(_bond_history.state.begin(), _bond_history.state.end(),
                            bonds::BondState::softening);
    if (_contact_pass) update_contact_exclusions();
    _merge_ties = true;
  }
  _energy = s.energy;
  _ledger.restore(s.energy0, s.energy0_set, s.energy.work_in, s.energy.dissipated);
  _last_dt = s.last_dt;
  if (!s.body_points.empty()) {
    if (s.body_points.size() != _body_points.size())
      throw InputError("checkpoint does not match the model (different number of bodies)");
    _body_points = s.body_points;
  }
  constexpr int nk = contact::keys_per_pair;
  const std::size_t npairs = s.friction_pairs.size() / 2;
  if (s.friction_pairs.size() % 2 != 0 || s.friction_force.size() != nk * npairs)
    throw InputError("checkpoint has a malformed friction history");
  const auto nsurf = static_cast<std::int32_t>(_surface.size());
  for (std::size_t k = 0; k < npairs; ++k) {
    const std::int32_t i = s.friction_pairs[2 * k], j = s.friction_pairs[2 * k + 1];
    if (i < 0 || j <= i || j >= nsurf ||
        (k > 0 && contact::IndexPair{i, j} <=
                      contact::IndexPair{s.friction_pairs[2 * k - 2], s.friction_pairs[2 * k - 1]}))
      throw InputError(cat("checkpoint friction history: pair ", k, " (", i, ", ", j,
                           ") is not an increasing pair of the model's ", nsurf,
                           " surface triangles"));
  }
  // Pairs that overlap are found whatever the positions of the last build,
  // and non-overlapping candidates add exact zeros, so a rebuild here keeps
  // the run bit for bit. The friction history goes in as the list it was
  // saved from (only pairs with a force, which all overlap), then merges
  // onto the rebuilt list.
  _friction.clear();
  if (_sticky) _friction.load(s.friction_pairs, s.friction_force);
  if (_contact_pass) rebuild_contacts();
  if (_sleep.on) {
    // A checkpoint written without sleeping starts with every body awake.
    const std::size_t nb = _sleep.asleep.size();
    if (!s.asleep.empty() && (s.asleep.size() != nb || s.rest.size() != nb))
      throw InputError("checkpoint does not match the model (different number of bodies)");
    if (!s.asleep.empty()) {
      _sleep.asleep = s.asleep;
      _sleep.rest = s.rest;
      _sleep.check_time = s.sleep_check_time;
      _sleep.stats = s.sleep;
    } else {
      std::fill(_sleep.asleep.begin(), _sleep.asleep.end(), 0);
      std::fill(_sleep.rest.begin(), _sleep.rest.end(), 0.0);
      _sleep.check_time = _time;
    }
    compute_clusters();
    apply_sleep_set();
  }
}

} // namespace rubble::solve