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

#ifdef _OPENMP
#include <omp.h>
#endif

namespace rubble::solve {
namespace {

using detail::blocks;
using detail::entries_in;
using detail::owned_nodes;

constexpr double inf = std::numeric_limits<double>::infinity();

// Smallest altitude of a triangle: twice its area over its longest edge.
double min_altitude(const double* a, const double* b, const double* c) {
  const double area2 = std::abs((b[0] - a[0]) * (c[1] - a[1]) - (c[0] - a[0]) * (b[1] - a[1]));
  const double l =
      std::max({std::hypot(b[0] - a[0], b[1] - a[1]), std::hypot(c[0] - b[0], c[1] - b[1]),
                std::hypot(a[0] - c[0], a[1] - c[1])});
  return l > 0 ? area2 / l : 0.0;
}

// Node -> slots 3 i + a of a list of node triples (tri[3 i + a] the a-th node
// of entry i), each node's slots in increasing order.
graph::AdjacencyList<std::int32_t> node_slots(std::span<const std::int32_t> tri, std::int32_t nn) {
  std::vector<std::int32_t> count(static_cast<std::size_t>(nn) + 1, 0);
  for (auto n : tri) ++count[n + 1];
  for (std::size_t i = 1; i < count.size(); ++i) count[i] += count[i - 1];
  std::vector<std::int32_t> data(count.back()), pos(count.begin(), count.end() - 1);
  for (std::size_t k = 0; k < tri.size(); ++k) data[pos[tri[k]]++] = static_cast<std::int32_t>(k);
  return graph::AdjacencyList<std::int32_t>(std::move(data), std::move(count));
}

// Splits the blocks of bsize entries of a list of n cells into one
// contiguous range per thread whose first nodes (first_node(i): the first
// node of entry i) fall in the thread's node-id range (split), so that a
// thread's cells read and write mostly the nodes its node loops own;
// out[t] = its first block. Where the list's order does not follow the
// node order (a range off its share by more than a quarter of it and a
// block), ranges in proportion to the shares.
template <typename FirstNode>
void align_blocks(std::size_t n, std::size_t bsize, FirstNode first_node,
                  std::span<const std::int32_t> split, std::span<const double> share,
                  std::vector<std::size_t>& out) {
  const std::size_t nb = (n + bsize - 1) / bsize, nt = split.size() - 1;
  out.assign(nt + 1, nb);
  out[0] = 0;
  std::size_t b = 0;
  for (std::size_t t = 1; t < nt; ++t) {
    while (b < nb && first_node(b * bsize) < split[t]) ++b;
    out[t] = b;
  }
  for (std::size_t t = 0; t < nt; ++t) {
    const double want = static_cast<double>(nb) * share[t];
    if (std::abs(static_cast<double>(out[t + 1] - out[t]) - want) > 0.25 * want + 1.0) {
      double cum = 0;
      for (std::size_t u = 1; u < nt; ++u) {
        cum += share[u - 1];
        out[u] = std::min(nb, static_cast<std::size_t>(cum * static_cast<double>(nb) + 0.5));
      }
      return;
    }
  }
}

} // namespace

Model2D::Model2D(const mesh::Mesh& mesh, ModelSetup setup) : _mesh(mesh), _setup(std::move(setup)) {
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
  _x = _X;
  _v.assign(_X.size(), 0.0);
  _f.assign(_X.size(), 0.0);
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
  _m = fem::lumped_mass(_geometry, _cells, _cell_material, _setup.materials, nn);
  if (!(_setup.mass_scale >= 1))
    throw InputError(cat("mass scale ", _setup.mass_scale, " must be at least 1"));
  for (double& m : _m) m *= _setup.mass_scale;
  _inv_m.resize(_m.size());
  for (std::size_t i = 0; i < _m.size(); ++i) _inv_m[i] = _m[i] > 0 ? 1.0 / _m[i] : 0.0;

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
      _v[2 * _bc_nodes[i] + d] = _setup.boundaries[_bc_index[i]].velocity[d];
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
      for (int i = 0; i < 3; ++i) m = std::min(m, _m[_surface_nodes[3 * t + i]]);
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
  _sticky = _setup.friction > 0 && _setup.friction_model == contact::FrictionModel::stick_slip;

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
  _a.assign(_x.size(), 0.0);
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
    _bond_history = bonds::BondHistory(_points, _strengths);
    _softening = std::count(_bond_history.state.begin(), _bond_history.state.end(),
                            bonds::BondState::softening);
    _tie_ws = bonds::TieWorkspace(_points);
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
  _act_cells = _deformable_cells;
  _act_free = _free_nodes;
  _act_loaded_nodes = _loaded_nodes;
  _act_loaded_tri = _loaded_cells;
  _frozen_material_force.assign(nmat, {0.0, 0.0});
  const auto& sp = _setup.sleep;
  if (sp.enabled) {
    if (!(sp.speed > 0) || !(sp.time >= 0) || !(sp.distance >= 0) || sp.interval < 1)
      throw InputError(cat("sleep: speed ", sp.speed, " m/s must be positive, time ", sp.time,
                           " s and distance ", sp.distance, " m non-negative, interval ",
                           sp.interval, " steps at least 1"));
    _sleep_on = true;
    const std::int32_t nb = mesh.num_bodies();
    _asleep.assign(nb, 0);
    _rest.assign(nb, 0.0);
    _body_anchored.assign(nb, 0);
    for (auto n : _bc_nodes) _body_anchored[_node_body[n]] = 1;
    _sleep_distance = sp.distance > 0 ? sp.distance : default_sleep_distance();
    _surface_frozen.assign(_surface.size(), 0);
    apply_sleep_set();
  }
}

void Model2D::set_motion_scale(double s) {
  // Prescribed bodies are still at a zero scale (while settling).
  const bool changed = (s == 0) != (_motion_scale == 0);
  _motion_scale = s;
  if (_sleep_on && changed) apply_sleep_set();
  for (std::size_t i = 0; i < _bc_nodes.size(); ++i)
    for (int d = 0; d < 2; ++d)
      _v[2 * _bc_nodes[i] + d] = s * _setup.boundaries[_bc_index[i]].velocity[d];
  for (auto n : _kinematic_nodes)
    for (int d = 0; d < 2; ++d)
      _v[2 * n + d] = s * _setup.velocity[_body_material[_node_body[n]]][d];
}

void Model2D::set_threads(int n) {
  if (n < 1) throw std::invalid_argument(cat("Model2D::set_threads: ", n, " threads"));
  _threads = n;
  if (!_thresholds_set) {
    const ParallelThresholds d = default_thresholds();
    _min_par_cells = d.cells;
    _min_par_nodes = d.nodes;
    _min_par_pairs = d.pairs;
  }
  _parallel_nodes = n > 1 && _free_nodes.size() >= _min_par_nodes;
  _bond_threads = _bond_pass && static_cast<std::size_t>(_points.size()) >= _min_par_cells ? n : 1;
  if (_bond_threads > 1 && _coh_ws.push.empty()) _coh_ws = bonds::CohesiveWorkspace(_points);
  _pair_out.resize(static_cast<std::size_t>(n));
  _pair_export.resize(static_cast<std::size_t>(n) * static_cast<std::size_t>(n));
  _thread_points.resize(static_cast<std::size_t>(n));
  for (auto& c : _thread_points) c.v.assign(static_cast<std::size_t>(_mesh.num_bodies()), 0.0);
  _thread_sum.assign(static_cast<std::size_t>(n), 0.0);
  _thread_released.assign(static_cast<std::size_t>(n), 0);
  _far_flag = std::make_unique<FarFlag[]>(static_cast<std::size_t>(n));
  _thread_bad.assign(static_cast<std::size_t>(n), 0);
  _thread_broke.assign(static_cast<std::size_t>(n), 0);
  _thread_lo.assign(static_cast<std::size_t>(n), 0);
  _share.assign(static_cast<std::size_t>(n), 1.0 / n);
  _contact_share.assign(static_cast<std::size_t>(n), 1.0 / n);
  _contact_cut = _contact_share;
  _contact_speed.assign(static_cast<std::size_t>(n), 0.0);
  _pre_time.assign(static_cast<std::size_t>(n), 0.0);
  _node_busy_mark.assign(static_cast<std::size_t>(n), 0.0);
  _share_scratch.assign(static_cast<std::size_t>(n), 0.0);
  _share_next.assign(static_cast<std::size_t>(n), 0.0);
  _part_stats.assign(static_cast<std::size_t>(n), PartStats{});
  _thread_clock.assign(static_cast<std::size_t>(n), ThreadClock{});
  if (_tie_ws.extra.size() < static_cast<std::size_t>(n - 1) && _bond_pass)
    _tie_ws.extra.resize(static_cast<std::size_t>(n - 1), bonds::TieWorkspace(_points));
  if (_part_hold.size() < static_cast<std::size_t>(n - 1) && _bond_pass)
    _part_hold.resize(static_cast<std::size_t>(n - 1), std::vector<double>(_hold.size(), 0.0));
  _broad.set_threads(n, _min_par_cells, _min_par_nodes);
  if (n > 1)
    build_thread_slots(); // and partition()
  else
    partition();
}

void Model2D::partition() {
  const int n = _threads;
  // Node ownership for the node loops: ranges of node ids holding shares
  // of the free nodes (the prescribed ones cost nothing in them) in
  // proportion to the threads' measured speeds (rebalance(); equal at
  // first).
  _node_split.assign(static_cast<std::size_t>(n) + 1, num_nodes());
  _node_split[0] = 0;
  double cum = 0;
  for (int t = 1; t < n; ++t) {
    cum += _share[static_cast<std::size_t>(t - 1)];
    _node_split[t] =
        _free_nodes.empty()
            ? static_cast<std::int32_t>(static_cast<double>(num_nodes()) * cum)
            : _free_nodes[std::min(
                  _free_nodes.size() - 1,
                  static_cast<std::size_t>(cum * static_cast<double>(_free_nodes.size())))];
  }
  for (int t = 1; t <= n; ++t) _node_split[t] = std::max(_node_split[t], _node_split[t - 1]);
  // The tie groups in parts (the threaded step's ties), part q for the
  // owner of nodes [split[q], split[q + 1]), in the order of their first
  // nodes: its own groups (every node in its range), then the groups that
  // join its nodes to another part's. Those each part that owns one of
  // their nodes computes whole and writes its own nodes' accelerations of
  // (tie_owned): no thread then waits for another's accelerations, and no
  // processor writes the other's lines; their failure checks follow the
  // region, from the hold of the first such part (_tie_cross_off).
  _tie_part_off.assign(2 * static_cast<std::size_t>(n) + 1, 0);
  _tie_part.clear();
  _tie_cross.clear();
  _tie_cross_off.assign(static_cast<std::size_t>(n) + 1, 0);
  if (_bond_pass) {
    const std::int32_t ng = _points.num_groups();
    const auto& gn = _points.group_nodes;
    if (_thread_groups.size() != static_cast<std::size_t>(ng)) {
      _thread_groups.resize(static_cast<std::size_t>(ng));
      std::iota(_thread_groups.begin(), _thread_groups.end(), 0);
      std::stable_sort(
          _thread_groups.begin(), _thread_groups.end(),
          [&](std::int32_t a, std::int32_t b) { return gn.links(a)[0] < gn.links(b)[0]; });
    }
    auto part_of = [&](std::int32_t node) {
      return static_cast<int>(
          std::upper_bound(_node_split.begin() + 1, _node_split.end() - 1, node) -
          (_node_split.begin() + 1));
    };
    auto parts = [&](std::int32_t g) { // [lowest, highest] part of the group's nodes
      int lo = n, hi = -1;
      for (const std::int32_t v : gn.links(g)) {
        lo = std::min(lo, part_of(v));
        hi = std::max(hi, part_of(v));
      }
      return std::pair<int, int>{lo, hi};
    };
    auto has_part = [&](std::int32_t g, int q) {
      for (const std::int32_t v : gn.links(g))
        if (part_of(v) == q) return true;
      return false;
    };
    for (int q = 0; q < n; ++q) {
      _tie_part_off[2 * q] = static_cast<std::int32_t>(_tie_part.size());
      for (const std::int32_t g : _thread_groups) {
        const auto [lo, hi] = parts(g);
        if (lo == q && hi == q) _tie_part.push_back(g);
      }
      _tie_part_off[2 * q + 1] = static_cast<std::int32_t>(_tie_part.size());
      for (const std::int32_t g : _thread_groups) {
        const auto [lo, hi] = parts(g);
        if (lo != hi && lo <= q && q <= hi && has_part(g, q)) _tie_part.push_back(g);
        if (lo != hi && lo == q) _tie_cross.push_back(g);
      }
      _tie_cross_off[q + 1] = static_cast<std::int32_t>(_tie_cross.size());
    }
    _tie_part_off[2 * static_cast<std::size_t>(n)] = static_cast<std::int32_t>(_tie_part.size());
    // The bond points by part for the cohesive pass in the step's region
    // (bonds::cohesive_part): part q's points with a node in its range, in
    // point order, whether it owns both nodes or shares the point (then the
    // lower part writes the history).
    _coh_pts.clear();
    _coh_role.clear();
    _coh_off.assign(static_cast<std::size_t>(n) + 1, 0);
    _coh_deferred.resize(static_cast<std::size_t>(n));
    for (int q = 0; q < n; ++q) {
      for (std::int32_t p = 0; p < _points.size(); ++p) {
        const int pa = part_of(_points.node_a[p]), pb = part_of(_points.node_b[p]);
        if (pa != q && pb != q) continue;
        _coh_pts.push_back(p);
        _coh_role.push_back(pa == pb                ? bonds::cohesive_own
                            : std::min(pa, pb) == q ? bonds::cohesive_first
                                                    : bonds::cohesive_other);
      }
      _coh_off[static_cast<std::size_t>(q) + 1] = static_cast<std::int32_t>(_coh_pts.size());
    }
  }
  _broad.set_node_split(_node_split);
  if (n > 1) {
    align_blocks(
        _act_cells.size(), sum_block, [&](std::size_t i) { return _cells[3 * _act_cells[i]]; },
        _node_split, _share, _elem_split);
    align_blocks(
        _act_loaded_tri.size() / 3, sum_block,
        [&](std::size_t i) { return _act_loaded_tri[3 * i]; }, _node_split, _share, _buoy_split);
  }
}

void Model2D::set_thread_shares(std::span<const double> shares, bool fixed) {
  if (shares.size() != static_cast<std::size_t>(_threads))
    throw std::invalid_argument(
        cat("Model2D::set_thread_shares: ", shares.size(), " shares for ", _threads, " threads"));
  double sum = 0;
  for (double w : shares) {
    if (!(w > 0) || !std::isfinite(w))
      throw std::invalid_argument(cat("Model2D::set_thread_shares: share ", w, " is not > 0"));
    sum += w;
  }
  for (std::size_t t = 0; t < shares.size(); ++t)
    _contact_cut[t] = _contact_share[t] = _share[t] = shares[t] / sum;
  std::fill(_contact_speed.begin(), _contact_speed.end(), 0.0);
  std::fill(_pre_time.begin(), _pre_time.end(), 0.0);
  _shares_fixed = fixed;
  std::fill(_part_stats.begin(), _part_stats.end(), PartStats{});
  partition();
}

namespace {

// Each share moved halfway towards its thread's part of the total speed
// (at least half an equal share); false when no share moved by more than
// min_move (or a speed is unknown), and then the shares stay.
bool move_shares(std::span<double> share, std::span<const double> speed, std::span<double> next,
                 double min_move) {
  const std::size_t n = share.size();
  double total = 0;
  for (std::size_t t = 0; t < n; ++t) {
    if (!(speed[t] > 0) || !std::isfinite(speed[t])) return false;
    total += speed[t];
  }
  double sum = 0;
  for (std::size_t t = 0; t < n; ++t) {
    next[t] = std::max(0.5 / static_cast<double>(n), 0.5 * (share[t] + speed[t] / total));
    sum += next[t];
  }
  bool moved = false;
  for (std::size_t t = 0; t < n; ++t) {
    next[t] /= sum;
    moved = moved || std::abs(next[t] - share[t]) > min_move;
  }
  if (moved) std::copy(next.begin(), next.end(), share.begin());
  return moved;
}

} // namespace

void Model2D::rebalance() {
  if (_shares_fixed) return;
  // Each thread's speed in the element pass (cells per second over the
  // steps since the last look) and in the contact pass (modelled pair cost
  // per second); the parts are redrawn when a share moved by 3 % (only
  // who computes what changes: the results stay the same). The contact
  // ranges are drawn at every step from their shares, which move always.
  const auto n = static_cast<std::size_t>(_threads);
  std::vector<double>& speed = _share_scratch; // (sized by set_threads: no allocation here)
  for (std::size_t t = 0; t < n; ++t) {
    const PartStats& ps = _part_stats[t];
    speed[t] = ps.contact_time > 0 ? ps.contact_cost / ps.contact_time : 0.0;
  }
  move_shares(_contact_share, speed, _share_next, 0.0); // (nothing to redraw)
  // The same speeds and the times before the pairs, for the fused ranges
  // (each halfway towards its new measurement; all or none measured).
  bool pre = true;
  for (std::size_t t = 0; t < n; ++t) pre = pre && speed[t] > 0 && _part_stats[t].pre_steps > 0;
  for (std::size_t t = 0; t < n && pre; ++t) {
    const PartStats& ps = _part_stats[t];
    const double a = ps.pre_time / static_cast<double>(ps.pre_steps);
    _contact_speed[t] = _contact_speed[t] > 0 ? 0.5 * (_contact_speed[t] + speed[t]) : speed[t];
    _pre_time[t] = _pre_time[t] > 0 ? 0.5 * (_pre_time[t] + a) : a;
  }
  // The parts: by the threads' cell speeds, or, when the pairs followed
  // the cells (whose ranges then take up the threads' different times
  // before the barrier after them), by their speeds in the node loops
  // after it (free nodes per second): those loops are memory-bound, where
  // two processors of a virtual machine differ most (docs/performance.md,
  // "Per-thread clocks; contact ranges drawn to the barrier").
  for (std::size_t t = 0; t < n; ++t) {
    const PartStats& ps = _part_stats[t];
    speed[t] = ps.time > 0 ? static_cast<double>(ps.cells) / ps.time : 0.0;
  }
  {
    const std::int32_t* fn = _act_free.data();
    const auto nf = static_cast<std::int64_t>(_act_free.size());
    std::vector<double>& node_speed = _share_next; // (scratch until move_shares)
    bool known = pre;
    for (std::size_t t = 0; t < n; ++t) {
      const ThreadTimes& tt = _thread_clock[t].times;
      const double busy = tt.gather + tt.loads + tt.ties + tt.update;
      const double dt_busy = busy - _node_busy_mark[t];
      _node_busy_mark[t] = busy;
      const auto [lo, hi] = entries_in(fn, nf, _node_split[t], _node_split[t + 1]);
      node_speed[t] = dt_busy > 0 ? static_cast<double>(hi - lo) / dt_busy : 0.0;
      known = known && node_speed[t] > 0;
    }
    if (known) std::copy_n(node_speed.begin(), n, speed.begin());
  }
  std::fill(_part_stats.begin(), _part_stats.end(), PartStats{});
  if (!move_shares(_share, speed, _share_next, 0.03)) return;
  ++_repartitions;
  partition();
}

Model2D::ParallelThresholds Model2D::default_thresholds() {
  // libgomp reads the same variables: unset means spin for a while.
  auto lower = [](const char* v) {
    std::string s(v ? v : "");
    for (auto& ch : s) ch = static_cast<char>(std::tolower(static_cast<unsigned char>(ch)));
    return s;
  };
  const std::string policy = lower(std::getenv("OMP_WAIT_POLICY"));
  const std::string spins = lower(std::getenv("GOMP_SPINCOUNT"));
  const bool sleeps = policy == "passive" || spins == "0";
  return sleeps ? ParallelThresholds{4096, 16384, 1024} : ParallelThresholds{1024, 2048, 128};
}

void Model2D::build_thread_slots() {
  std::vector<std::int32_t> tri;
  tri.reserve(3 * _act_cells.size());
  for (auto c : _act_cells) tri.insert(tri.end(), &_cells[3 * c], &_cells[3 * c] + 3);
  _elem_slots = node_slots(tri, num_nodes());
  _fe.assign(2 * tri.size(), 0.0);
  _buoy_slots = node_slots(_act_loaded_tri, num_nodes());
  _wb.assign(_act_loaded_tri.size(), 0.0);
  partition(); // the parts, the blocks' ranges over the (new) cell lists
}

void Model2D::set_body_velocity(std::int32_t body, double vx, double vy) {
  if (body < 0 || body >= _mesh.num_bodies() || _body_kind[body] == BodyKind::prescribed)
    throw std::invalid_argument(cat("set_body_velocity: body ", body, " is not a free body"));
  if (body_asleep(body)) {
    // Its cluster wakes with it.
    for (std::int32_t b = 0; b < _mesh.num_bodies(); ++b)
      if (_cluster[b] == _cluster[body]) _asleep[b] = 0;
    _rest[body] = 0;
    ++_sleep_stats.wakes;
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
    _v[2 * n] = vx;
    _v[2 * n + 1] = vy;
  }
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

void Model2D::release_contact_exclusions() {
  // Points only fail (intact -> softening -> broken), so the excluded pairs
  // only leave: those of the points that failed since the last call, their
  // marks cleared in the broad phase's list (no pair moves, nothing is
  // remapped; nothing is allocated once the vectors are warm). A point
  // found intact again (not a path the bond law has) would need the full
  // rebuild, which it then gets.
  _ex_drop.clear();
  for (std::int32_t p = 0; p < _points.size(); ++p) {
    const bool intact = _bond_history.state[p] == bonds::BondState::intact;
    if (intact == static_cast<bool>(_ex_intact[p])) continue;
    if (intact) return update_contact_exclusions();
    _ex_intact[p] = 0;
    add_point_pairs(p, _ex_drop);
  }
  if (_ex_drop.empty()) return;
  std::sort(_ex_drop.begin(), _ex_drop.end());
  _broad.release_excluded_pairs(_ex_drop);
}

bonds::BondCounts Model2D::bond_counts() const {
  return _bond_pass ? bonds::count_states(_bond_history) : bonds::BondCounts{};
}

void Model2D::rebuild_contacts() {
  _broad.build(_surface_nodes, _x, _surface_body, _margin);
  remap_friction_history();
}

void Model2D::remap_friction_history() {
  if (!_sticky) return;
  // Both lists are sorted: one merge carries the forces of the pairs that
  // stay. A pair that leaves the list is beyond the margin and has not
  // overlapped since its history was dropped, so nothing is lost. The
  // vectors keep their capacity: no allocation once warm.
  constexpr int nk = contact::keys_per_pair;
  const auto pairs = _broad.pairs();
  _fric_pairs_next.assign(pairs.begin(), pairs.end());
  _fric_ft_next.assign(nk * pairs.size(), 0.0);
  std::size_t o = 0;
  for (std::size_t k = 0; k < pairs.size() && o < _fric_pairs.size(); ++k) {
    while (o < _fric_pairs.size() && _fric_pairs[o] < pairs[k]) ++o;
    if (o < _fric_pairs.size() && _fric_pairs[o] == pairs[k])
      std::copy_n(&_fric_ft[nk * o], nk, &_fric_ft_next[nk * k]);
  }
  _fric_pairs.swap(_fric_pairs_next);
  _fric_ft.swap(_fric_ft_next);
}

std::int64_t Model2D::stuck_keys() const {
  std::int64_t n = 0;
  for (double f : _fric_ft) n += f != 0;
  return n;
}

StepLimits Model2D::step_limits() const {
  StepLimits lim;
  lim.element = inf;
  if (!_deformable_cells.empty()) {
    std::vector<std::int32_t> cells, mats;
    cells.reserve(3 * _deformable_cells.size());
    for (auto c : _deformable_cells) {
      cells.insert(cells.end(), &_cells[3 * c], &_cells[3 * c] + 3);
      mats.push_back(_cell_material[c]);
    }
    const auto s = fem::cst_stable_step(_X, cells, mats, _setup.materials);
    // cst_stable_step is h / c_p; a free cell with lumped mass is stable up
    // to (2/3) sqrt((lambda + 2 mu)/(lambda + mu)) of it (fem/cst.h), so the
    // limit carries that factor and a safety factor of 1 is stable.
    double factor = 1;
    for (auto c : _deformable_cells) {
      const auto& m = _setup.materials[_cell_material[c]];
      factor = std::min(factor, 2.0 / 3.0 * std::sqrt((m.lambda + 2 * m.mu) / (m.lambda + m.mu)));
    }
    // Mass scaling multiplies every nodal mass (the wave speed's density)
    // by mass_scale.
    lim.element = s.dt * factor * std::sqrt(_setup.mass_scale);
    lim.element_cell = s.cell >= 0 ? _deformable_cells[s.cell] : -1;
  }
  lim.contact = inf;
  if (_contact_pass) {
    // A node pressed into a triangle feels a stiffness of several s: both
    // orderings, the edges of every surface triangle at the node, and the
    // stretch term of the conservative target loads. 16 s against the
    // smallest free nodal mass is what keeps a resting stack's energy from
    // drifting at the default safety factor 0.5 (at 4 s it drifted by 1e-3
    // of the energy in play per 0.04 s; at 16 s, 1e-5). For a rigid block:
    // 16 s per unit of perimeter over its smallest altitude, against its
    // mass and its inertia over the largest radius.
    // The stick-slip springs (k_t = friction_stiffness() = s per key) load
    // a node along the surface, across the normal loads: a key acts on the
    // mean tangential displacement of its edge, so a node moved alone feels
    // about k_t / 4 of each key, and the ~8 keys at a node (two edges, two
    // targets each, both orderings) add about 2 s, inside the 16 s budget.
    const double k = 16 * _setup.penalty;
    for (auto n : _free_nodes) lim.contact = std::min(lim.contact, 2 * std::sqrt(_m[n] / k));
    for (std::size_t r = 0; r < _rigid.size(); ++r) {
      double hmin = inf, perimeter = 0;
      for (std::size_t s = 0; s < _surface.size(); ++s)
        if (_surface_body[s] == _rigid[r].body) {
          hmin = std::min(hmin, _cell_h[_surface[s]]);
          const std::int32_t* cn = &_surface_nodes[3 * s];
          for (int e = 0; e < 3; ++e)
            perimeter += std::hypot(_X[2 * cn[e]] - _X[2 * cn[(e + 1) % 3]],
                                    _X[2 * cn[e] + 1] - _X[2 * cn[(e + 1) % 3] + 1]) /
                         3;
        }
      const double kb = k * perimeter / hmin;
      const double meff = _rigid.effective_mass(r);
      lim.contact = std::min(lim.contact, 2 * std::sqrt(meff / kb));
    }
  }
  return lim;
}

void Model2D::element_pass(double* power, Lap* lap, bool check_broad, double buoy_g,
                           const ContactArgs* contact, NodeStep* ns) {
  const std::span<const std::int32_t> cells(_act_cells);
  const std::size_t nb = blocks(cells.size(), sum_block);
  _block_sum.assign(nb, 0.0);
  _block_bad.assign(nb, -1);
  std::fill(_thread_bad.begin(), _thread_bad.end(), 0);
  std::fill(_thread_broke.begin(), _thread_broke.end(), 0);
  const bool soften = _bond_pass && _softening > 0;
  if (buoy_g != 0) _buoy_sum.assign(blocks(_act_loaded_tri.size() / 3, sum_block), 0.0);
  if (!elements_threaded()) {
    std::fill(_f.begin(), _f.end(), 0.0);
    for (std::size_t b = 0; b < nb; ++b) {
      const std::size_t begin = b * sum_block, n = std::min(sum_block, cells.size() - begin);
      _block_bad[b] = fem::cst_internal_forces(_geometry, _cells, _cell_material, _setup.materials,
                                               cells.subspan(begin, n), _x, _v, _f,
                                               power ? &_block_sum[b] : nullptr);
    }
  } else {
    const auto nn = static_cast<std::int64_t>(num_nodes());
    const std::int32_t* off = _elem_slots.offsets().data();
    const std::int32_t* slot = _elem_slots.array().data();
    int region_team = 1;
    const std::int64_t region = ++_far_region;
    const auto fork = std::chrono::steady_clock::now();
#pragma omp parallel num_threads(_threads)
    {
      // Each thread a contiguous range of the blocks, aligned with the nodes
      // it owns (build_thread_slots); a smaller team shares them out.
      const int t = thread_id(), team = team_size();
      clock_start(t);
      if (t == 0) region_team = team;
      auto block = [&](std::size_t b) {
        _block_bad[b] =
            fem::cst_element_forces(_geometry, _cells, _cell_material, _setup.materials, cells,
                                    b * sum_block, std::min(cells.size(), (b + 1) * sum_block), _x,
                                    _v, _fe.data(), power ? &_block_sum[b] : nullptr);
        if (_block_bad[b] >= 0) _thread_bad[static_cast<std::size_t>(t)] = 1;
      };
      // The broad phase's check reads the positions only: its part here
      // saves the check its own region, and its flag, published at once,
      // lets the contact pairs follow the cells without a barrier.
      if (check_broad) {
        FarFlag& flag = _far_flag[static_cast<std::size_t>(t)];
        flag.far = _broad.needs_rebuild_part(_x, t, team);
        flag.region.store(region, std::memory_order_release);
        if (t == 0 && lap) lap->to(_pass_times.broad_phase);
      }
      const auto c0 = std::chrono::steady_clock::now();
      for (int q = t; q < _threads; q += team)
        for (std::size_t b = _elem_split[q]; b < _elem_split[q + 1]; ++b) block(b);
      if (team == _threads) { // the thread's speed, for rebalance()
        PartStats& ps = _part_stats[static_cast<std::size_t>(t)];
        ps.time += std::chrono::duration<double>(std::chrono::steady_clock::now() - c0).count();
        ps.cells +=
            static_cast<std::int64_t>(std::min(cells.size(), _elem_split[t + 1] * sum_block) -
                                      std::min(cells.size(), _elem_split[t] * sum_block));
      }
      tick(t, &ThreadTimes::cells);
      if (buoy_g != 0) {
        if (t == 0 && lap) lap->to(_pass_times.elements);
        buoyancy_cells(t, team, buoy_g);
        if (t == 0 && lap) lap->to(_pass_times.body_loads);
      }
      tick(t, &ThreadTimes::buoyancy);
      // The contact pass too, unless the broad phase must be rebuilt first
      // (every thread reads the same flags). The pairs read positions and
      // velocities only: the barrier after them serves the cells' loads
      // (the gather and the buoyancy scatter read other threads' cells) and
      // the join (other threads' exports) alike.
      bool eval = contact != nullptr;
      for (int u = 0; eval && u < team; ++u) {
        FarFlag& flag = _far_flag[static_cast<std::size_t>(u)];
        for (int spin = 0; flag.region.load(std::memory_order_acquire) != region; ++spin)
          if (spin > 1000) std::this_thread::yield(); // (its processor taken from it)
        eval = !flag.far;
      }
      if (eval) {
        if (team == _threads) { // its time to the pairs, for contact_prepare_parts
          PartStats& ps = _part_stats[static_cast<std::size_t>(t)];
          ps.pre_time +=
              std::chrono::duration<double>(std::chrono::steady_clock::now() - fork).count();
          ++ps.pre_steps;
        }
        if (t == 0 && lap) lap->to(_pass_times.elements);
        contact_eval_part(t, team, contact->dt, contact->params, contact->hist);
        if (t == 0 && lap) lap->to(_pass_times.contact);
        tick(t, &ThreadTimes::contact);
      }
#pragma omp barrier
      tick(t, &ThreadTimes::wait);
      // Each node sums its cells' loads in cell order, as the serial scatter;
      // each thread its own nodes (the same ones in every node loop).
      const auto [n0, n1] = owned_nodes(_node_split, _threads, t, team, nn);
      for (std::int64_t n = n0; n < n1; ++n) {
        double fx = 0, fy = 0;
        for (std::int32_t q = off[n]; q < off[n + 1]; ++q) {
          fx += _fe[2 * static_cast<std::size_t>(slot[q])];
          fy += _fe[2 * static_cast<std::size_t>(slot[q]) + 1];
        }
        _f[2 * n] = fx;
        _f[2 * n + 1] = fy;
      }
      if (eval && t == 0) _contact_done = true; // joined in the node region
      // The node work in the same region, unless the cells or the broad
      // phase stop the step first (the rebuild, the inverted cell's error).
      bool go = ns != nullptr && eval;
      for (int u = 0; go && u < team; ++u) go = _thread_bad[static_cast<std::size_t>(u)] == 0;
      if (go) {
        // The cohesive forces on the thread's own nodes, after their cells'
        // (a smaller team's own nodes are not the parts': a barrier first).
        if (soften) {
          if (team != _threads) {
#pragma omp barrier
          }
          for (int q = t; q < _threads; q += team) {
            const auto uq = static_cast<std::size_t>(q);
            const auto c0 = static_cast<std::size_t>(_coh_off[uq]),
                       c1 = static_cast<std::size_t>(_coh_off[uq + 1]);
            _coh_deferred[uq].clear();
            _thread_broke[static_cast<std::size_t>(t)] +=
                bonds::cohesive_part(_points, _strengths, _setup.bond_law, _x, _bond_history, _f,
                                     std::span<const std::int32_t>(_coh_pts).subspan(c0, c1 - c0),
                                     std::span<const std::uint8_t>(_coh_role).subspan(c0, c1 - c0),
                                     {_node_split[uq], _node_split[uq + 1]}, _coh_deferred[uq]);
          }
          // (And after them: a smaller team joins the contact forces on
          // other nodes than the parts'.)
          if (team != _threads) {
#pragma omp barrier
          }
          if (t == 0 && lap) lap->to(_pass_times.bonds);
        }
        tick(t, &ThreadTimes::gather);
        if (t == 0) ns->done = true;
        node_part(*ns, t, team, true);
      } else {
        tick(t, &ThreadTimes::gather);
      }
    }
    clock_close(region_team);
    if (check_broad) {
      _broad_far = false;
      for (int u = 0; u < region_team; ++u) _broad_far = _broad_far || _far_flag[u].far;
    }
  }
  if (soften && ns && ns->done) {
    // The shared points' history, written after the region (every thread
    // read the same state meanwhile).
    for (const auto& d : _coh_deferred) bonds::apply_deferred(_bond_history, d);
    for (const auto b : _thread_broke) _softening -= b;
  }
  if (power) {
    double sum = 0;
    for (double p : _block_sum) sum += p;
    *power = sum;
  }
  if (buoy_g != 0) _buoyancy_energy = buoyancy_energy_sum();
  std::int32_t bad = -1;
  for (std::size_t b = 0; b < nb && bad < 0; ++b) bad = _block_bad[b];
  if (bad >= 0) {
    const std::int32_t* cn = &_cells[3 * bad];
    throw RunError(cat("cell ", bad, " (body ", _mesh.cell_body()[bad], ") inverted at t = ", _time,
                       " s (step ", _steps, "), corners (", _x[2 * cn[0]], ", ", _x[2 * cn[0] + 1],
                       ") (", _x[2 * cn[1]], ", ", _x[2 * cn[1] + 1], ") (", _x[2 * cn[2]], ", ",
                       _x[2 * cn[2] + 1],
                       "): the time step or the penalty may be too large for "
                       "this deformation, or the material too soft"));
  }
}

double Model2D::buoyancy_pass(double g) {
  const double rho_w = _setup.water_density, yw = _setup.water_level;
  const std::span<const std::int32_t> tri(_act_loaded_tri);
  const std::size_t nc = tri.size() / 3, nb = blocks(nc, sum_block);
  _buoy_sum.assign(nb, 0.0);
  if (_threads <= 1 || nc < _min_par_cells) {
    for (std::size_t b = 0; b < nb; ++b) {
      const std::size_t begin = b * sum_block, n = std::min(sum_block, nc - begin);
      _buoy_sum[b] = loads::add_buoyancy(tri.subspan(3 * begin, 3 * n), _x, rho_w, g, yw, _f);
    }
  } else {
    const auto nn = static_cast<std::int64_t>(num_nodes());
#pragma omp parallel num_threads(_threads)
    {
      const int t = thread_id(), team = team_size();
      buoyancy_cells(t, team, g);
#pragma omp barrier
      const auto [n0, n1] = owned_nodes(_node_split, _threads, t, team, nn);
      buoyancy_scatter(n0, n1);
    }
  }
  return buoyancy_energy_sum();
}

void Model2D::buoyancy_cells(int t, int team, double g) {
  const double rho_w = _setup.water_density, yw = _setup.water_level;
  const std::span<const std::int32_t> tri(_act_loaded_tri);
  const std::size_t nc = tri.size() / 3;
  for (int q = t; q < _threads; q += team)
    for (std::size_t b = _buoy_split[q]; b < _buoy_split[q + 1]; ++b) {
      double energy = 0;
      loads::Submerged s;
      for (std::size_t c = b * sum_block; c < std::min(nc, (b + 1) * sum_block); ++c) {
        if (!loads::cell_submerged(tri, c, _x, yw, s)) {
          _wb[3 * c] = _wb[3 * c + 1] = _wb[3 * c + 2] = 0.0;
          continue;
        }
        for (int i = 0; i < 3; ++i) _wb[3 * c + i] = rho_w * g * s.w[i];
        energy += rho_w * g * s.depth_moment;
      }
      _buoy_sum[b] = energy;
    }
}

void Model2D::buoyancy_scatter(std::int64_t n0, std::int64_t n1) {
  // As loads::add_buoyancy: each node adds its cells' loads in cell order.
  const std::int32_t* off = _buoy_slots.offsets().data();
  const std::int32_t* slot = _buoy_slots.array().data();
  for (std::int64_t n = n0; n < n1; ++n)
    for (std::int32_t q = off[n]; q < off[n + 1]; ++q) _f[2 * n + 1] += _wb[slot[q]];
}

double Model2D::buoyancy_energy_sum() const {
  double energy = 0;
  for (double e : _buoy_sum) energy += e;
  return energy;
}

bool Model2D::fused_step(bool want_energy) const {
  return _parallel_nodes && !want_energy && !_sleep_on && elements_threaded() &&
         !(_setup.water && (_setup.drag_linear > 0 || _setup.drag_quadratic > 0));
}

void Model2D::compute_forces(double dt, Lap& lap, bool fused, NodeStep* ns) {
  PassTimes& pt = _pass_times;
  const double g = _setup.gravity * _load_scale;
  const bool buoyant = _setup.water && g != 0;
  // Viscous dissipation rate of the cells, from the force pass itself.
  // Threaded, the element region also takes the broad phase's check and,
  // in a fused step, the cells' buoyancy loads (a region less each).
  double element_power = 0;
  const bool check_broad = _contact_pass && elements_threaded();
  // And, in a fused step, the contact pass's pairs (threaded: its parts
  // drawn first) when the check asks for no rebuild; their forces join the
  // nodes in the node region (contact_join_part), after the cohesive ones.
  const bool with_contact = fused && check_broad && contact_threaded(false);
  ContactArgs args{dt, contact_params(dt), _sticky ? _fric_ft.data() : nullptr};
  if (with_contact) {
    if (_sticky && _fric_ft.size() != contact::keys_per_pair * _broad.pairs().size())
      throw std::logic_error("Model2D: the friction history does not follow the pair list");
    contact_prepare_parts(true);
    std::fill(_points_next.begin(), _points_next.end(), 0.0);
    _contact_sums = ContactSums{};
  }
  _buoyancy_energy = 0;
  _contact_done = false;
  if (_deformable_cells.empty())
    std::fill(_f.begin(), _f.end(), 0.0);
  else
    // The element region also runs the node work (the step in one parallel
    // region), the cohesive forces by each thread on its own nodes.
    element_pass(_has_viscosity ? &element_power : nullptr, &lap, check_broad,
                 fused && buoyant ? g : 0.0, with_contact ? &args : nullptr,
                 with_contact ? ns : nullptr);
  lap.to(pt.elements);
  double dissipation = 0;

  // The forces: the cells', the cohesive ones, then the contact forces
  // (the same order on any number of threads).
  if (_bond_pass && !(ns && ns->done)) {
    _softening -= bonds::cohesive_pass(_points, _strengths, _setup.bond_law, _x, _bond_history, _f,
                                       _coh_ws, _bond_threads);
    lap.to(pt.bonds);
  }
  _contact_energy = 0;
  _slip_work = 0;
  _active_pairs = 0;
  if (_contact_pass) {
    if (check_broad ? _broad_far : _broad.needs_rebuild(_x)) rebuild_contacts();
    lap.to(pt.broad_phase);
    if (!_contact_done) {
      std::fill(_points_next.begin(), _points_next.end(), 0.0);
      take_contact_sums(contact_pass(dt, _f, _sticky ? _fric_ft.data() : nullptr), dissipation);
    }
    lap.to(pt.contact);
  }
  if (fused) { // the body loads (and the contact forces) in step()'s node region
    _pending_dissipation = dissipation;
    _pending_element_power = element_power;
    return;
  }
  const double power_in = kinematic_loads();
  // Weight from the physical mass: _m is the (scaled) inertia.
  const double gm = g / _setup.mass_scale;
  const std::int32_t* ln = _act_loaded_nodes.data();
  const auto nl = static_cast<std::int64_t>(_act_loaded_nodes.size());
  auto weigh = [&](std::int64_t i) { weigh_node(ln[i], gm); };
  // Mass-proportional damping, its dissipation summed in blocks, then over
  // the blocks in order.
  const std::size_t nf = _act_free.size(), nbf = _alpha > 0 ? blocks(nf, sum_block) : 0;
  _damp_sum.assign(nbf, 0.0);
  auto damp = [&](std::int64_t b) {
    double d = 0;
    const auto ub = static_cast<std::size_t>(b);
    for (std::size_t i = ub * sum_block; i < std::min(nf, (ub + 1) * sum_block); ++i)
      d += damp_node(_act_free[i]);
    _damp_sum[ub] = d;
  };
  const auto nbd = static_cast<std::int64_t>(nbf);
  // Weight, then (in water) buoyancy and drag, then damping, in this order.
  auto node_loads = [&](bool weight, bool damping) {
    const std::int64_t nw = weight && g != 0 ? nl : 0, nd = damping ? nbd : 0;
    if (_parallel_nodes && nw + nd > 0) {
      // One team for both loops (a parallel region costs a wake-up of the
      // other threads); the barrier between them keeps a node's weight
      // before its damping, as in the serial order.
#pragma omp parallel num_threads(_threads)
      {
        if (team_size() == _threads) {
          const int t = thread_id();
          const auto [lo, hi] = entries_in(ln, nw, _node_split[t], _node_split[t + 1]);
          for (std::int64_t i = lo; i < hi; ++i) weigh(i);
#pragma omp barrier
        } else {
#pragma omp for schedule(static)
          for (std::int64_t i = 0; i < nw; ++i) weigh(i);
        }
#pragma omp for schedule(static)
        for (std::int64_t b = 0; b < nd; ++b) damp(b);
      }
    } else {
      for (std::int64_t i = 0; i < nw; ++i) weigh(i);
      for (std::int64_t b = 0; b < nd; ++b) damp(b);
    }
  };
  const bool wet = _setup.water && (g != 0 || _setup.drag_linear > 0 || _setup.drag_quadratic > 0);
  node_loads(true, !wet);
  if (buoyant) _buoyancy_energy = buoyancy_pass(g);
  if (_setup.water && (_setup.drag_linear > 0 || _setup.drag_quadratic > 0))
    dissipation +=
        loads::add_drag(_act_loaded_tri, _x, _v, _setup.water_density, _setup.water_level,
                        _setup.drag_linear, _setup.drag_quadratic, _f);
  if (wet) node_loads(false, true);
  close_loads(dissipation, power_in, element_power);
  lap.to(pt.body_loads);
}

void Model2D::take_contact_sums(const ContactSums& c, double& dissipation) {
  // Rigid blocks: the points on the block share its mass; a deformable
  // node takes the loads of at most about 8 points (two edges, two Gauss
  // points, both orderings).
  for (std::size_t b = 0; b < _body_points.size(); ++b)
    _body_points[b] = _body_kind[b] == BodyKind::rigid ? std::max(1.0, _points_next[b]) : 8.0;
  _contact_energy = c.energy + c.spring;
  _slip_work = c.slip;
  dissipation += c.dissipation;
  _active_pairs = c.pairs;
}

double Model2D::kinematic_loads() {
  // Forces on prescribed bodies: what the others do to them.
  for (auto& mf : _material_force) mf = {0.0, 0.0};
  double power_in = 0;
  for (auto n : _kinematic_nodes) {
    const std::int32_t mat = _body_material[_node_body[n]];
    _material_force[mat][0] += _f[2 * n];
    _material_force[mat][1] += _f[2 * n + 1];
    power_in -= _f[2 * n] * _v[2 * n] + _f[2 * n + 1] * _v[2 * n + 1];
  }
  return power_in;
}

void Model2D::close_loads(double dissipation, double power_in, double element_power) {
  for (double d : _damp_sum) dissipation += d;
  for (auto& bf : _boundary_force) bf = {0.0, 0.0};
  for (std::size_t i = 0; i < _bc_nodes.size(); ++i) {
    const std::int32_t n = _bc_nodes[i];
    const auto& vp = _setup.boundaries[_bc_index[i]].velocity;
    _boundary_force[_bc_index[i]][0] += _f[2 * n];
    _boundary_force[_bc_index[i]][1] += _f[2 * n + 1];
    power_in -= _motion_scale * (_f[2 * n] * vp[0] + _f[2 * n + 1] * vp[1]);
  }
  if (_has_viscosity) dissipation += element_power;
  _dissipation_rate = dissipation;
  _power_in = power_in;
  if (_sleep_on) {
    // Still pairs (constant), and no force moves a sleeping node.
    _contact_energy += _frozen_contact_energy;
    _active_pairs += _frozen_pairs;
    _buoyancy_energy += _frozen_buoyancy_per_g * (_setup.gravity * _load_scale);
    for (std::size_t m = 0; m < _material_force.size(); ++m)
      for (int d = 0; d < 2; ++d) _material_force[m][d] += _frozen_material_force[m][d];
    for (auto n : _sleep_nodes) _f[2 * n] = _f[2 * n + 1] = 0.0;
  }
}

void Model2D::damp_block(std::size_t b) {
  // The damping dissipation of block b of the free nodes (the block's
  // entries summed in order, whoever computed them).
  const std::size_t nf = _act_free.size();
  double d = 0;
  for (std::size_t i = b * sum_block; i < std::min(nf, (b + 1) * sum_block); ++i) d += _dnode[i];
  _damp_sum[b] = d;
}

void Model2D::node_part(NodeStep& ns, int t, int team, bool joined) {
  // Each thread its own nodes: in a fused step first their contact forces
  // (the element region's pairs, when it evaluated them) and body loads
  // (weight, buoyancy, damping, in the serial order; each node's loads by
  // its owner); with ties, a barrier (a tie group reads the forces of nodes
  // that other threads own), the accelerations of the nodes in no group
  // and the thread's part of the tie groups and failure checks (a group's
  // nodes take their accelerations from the tie pass only); then the update.
  PassTimes& pt = _pass_times;
  if (t == 0) ns.team = team;
  const std::int32_t* fn = _act_free.data();
  const auto nf = static_cast<std::int64_t>(_act_free.size());
  const auto [n0, n1] = owned_nodes(_node_split, _threads, t, team, num_nodes());
  const auto [lo, hi] = entries_in(fn, nf, n0, n1);
  if (joined) { // the element region's contact pairs, on the thread's own nodes
    contact_join_part(t, team, _f, _contact_sums);
    if (t == 0) ns.lap->to(pt.contact);
  }
  if (ns.loads) {
    if (ns.weight) {
      const std::int32_t* ln = _act_loaded_nodes.data();
      const auto [l0, l1] =
          entries_in(ln, static_cast<std::int64_t>(_act_loaded_nodes.size()), n0, n1);
      for (std::int64_t i = l0; i < l1; ++i) weigh_node(ln[i], ns.gm);
    }
    if (ns.buoyant) buoyancy_scatter(n0, n1);
    if (ns.damped) {
      for (std::int64_t i = lo; i < hi; ++i) _dnode[static_cast<std::size_t>(i)] = damp_node(fn[i]);
      // The blocks wholly in the thread's entries (the others after the region).
      const auto ulo = static_cast<std::size_t>(lo), uhi = static_cast<std::size_t>(hi);
      const auto unf = static_cast<std::size_t>(nf);
      _thread_lo[static_cast<std::size_t>(t)] = lo;
      for (std::size_t b = (ulo + sum_block - 1) / sum_block;
           b * sum_block < uhi && std::min(unf, (b + 1) * sum_block) <= uhi; ++b)
        damp_block(b);
    }
    if (t == 0) ns.lap->to(pt.body_loads);
  }
  tick(t, &ThreadTimes::loads);
  if (_bond_pass) {
    if (ns.loads) {
#pragma omp barrier
      tick(t, &ThreadTimes::wait);
    }
    const std::int32_t* group = _points.node_group.data();
    for (std::int64_t i = lo; i < hi; ++i)
      if (group[fn[i]] < 0) accelerate_node(fn[i]);
    // The tie groups in parts, part q for thread q of a full team: its own
    // groups with their failure checks, then the groups it shares with
    // other parts (their checks after the region).
    std::int32_t released = 0;
    for (int q = t; q < _threads; q += team) {
      const auto uq = static_cast<std::size_t>(q);
      std::span<double> hold = q == 0 ? std::span<double>(_hold) : _part_hold[uq - 1];
      bonds::TieWorkspace& ws = q == 0 ? _tie_ws : _tie_ws.extra[uq - 1];
      const std::span<const std::int32_t> part(_tie_part);
      const auto o0 = static_cast<std::size_t>(_tie_part_off[2 * uq]),
                 o1 = static_cast<std::size_t>(_tie_part_off[2 * uq + 1]),
                 o2 = static_cast<std::size_t>(_tie_part_off[2 * uq + 2]);
      released +=
          bonds::tie_and_release(_points, _strengths, _setup.bond_law, _m, _f, _a, hold, ns.dt,
                                 ns.release, _bond_history, ws, part.subspan(o0, o1 - o0));
      bonds::tie_owned(_points, _bond_history.state, _m, _f, _a, hold, ws,
                       part.subspan(o1, o2 - o1), {_node_split[uq], _node_split[uq + 1]});
    }
    _thread_released[static_cast<std::size_t>(t)] = released;
    if (t == 0) ns.lap->to(pt.bonds);
    tick(t, &ThreadTimes::ties);
    // A smaller team's own nodes are not the parts' nodes.
    if (team != _threads) {
#pragma omp barrier
      tick(t, &ThreadTimes::wait);
    }
  }
  // vsum: a NaN anywhere in the velocities reaches it (the blow-up check).
  double sum = 0;
  for (std::int64_t i = lo; i < hi; ++i) sum += update_node(fn[i], ns.dt, ns.accelerate);
  _thread_sum[static_cast<std::size_t>(t)] = sum;
  if (t == 0) ns.lap->to(pt.update);
  tick(t, &ThreadTimes::update);
}

void Model2D::step(double dt) {
  Lap lap;
  PassTimes& pt = _pass_times;
  const bool want_energy = _want_energy || !_energy0_set;
  _want_energy = false;
  const bool fused_loads = fused_step(want_energy);
  // Threaded node loops without energies: one parallel region for the
  // node work of the step (node_part()), or none of its own when the
  // element region runs it. Without ties nothing stands between a node's
  // acceleration and its update: one loop does both.
  const bool region = _parallel_nodes && !want_energy;
  const bool fused = !_bond_pass && !want_energy;
  const bool release_now = _bonds_breakable && dt > 0;
  NodeStep ns;
  if (region) {
    const double g = _setup.gravity * _load_scale;
    ns.dt = dt;
    ns.gm = g / _setup.mass_scale;
    ns.loads = fused_loads;
    ns.weight = fused_loads && g != 0;
    ns.buoyant = fused_loads && _setup.water && g != 0;
    ns.damped = fused_loads && _alpha > 0;
    ns.accelerate = fused;
    ns.release = release_now;
    ns.lap = &lap;
    std::fill(_thread_sum.begin(), _thread_sum.end(), 0.0);
    std::fill(_thread_released.begin(), _thread_released.end(), 0);
    if (fused_loads) // (else summed in compute_forces)
      _damp_sum.assign(ns.damped ? blocks(_act_free.size(), sum_block) : 0, 0.0);
    if (ns.damped) _dnode.resize(_act_free.size());
  }
  compute_forces(dt, lap, fused_loads, region && fused_loads ? &ns : nullptr);
  if (want_energy) {
    // Strain and gravitational energy at x(n), before the update.
    _energy.strain =
        _deformable_cells.empty()
            ? 0.0
            : fem::cst_strain_energy(_geometry, _cells, _cell_material, _setup.materials, _x);
    if (_bond_pass) {
      _energy.bond =
          bonds::stored_energy(_points, _strengths, _setup.bond_law, _x, _bond_history) -
          bonds::total_release_energy(_points, _strengths, _setup.bond_law, _bond_history);
      _energy.bond_dissipated = bonds::total_dissipated(_bond_history);
    }
    double gravity = 0;
    const double gm = _setup.gravity * _load_scale / _setup.mass_scale;
    for (auto n : _loaded_nodes) gravity += _m[n] * gm * _x[2 * n + 1];
    _energy.gravity = gravity;
    lap.to(pt.energies);
  }

  // Accelerations of the deformable nodes; tied nodes (intact freeze
  // bonds) move as one, and the force that holds them decides failure.
  const std::int32_t* fn = _act_free.data();
  const auto nf = static_cast<std::int64_t>(_act_free.size());
  auto accelerate = [&](std::int64_t i) { accelerate_node(fn[i]); };
  const auto nn = static_cast<std::int64_t>(num_nodes());
  // Each thread its own nodes, as in the other node loops.
  auto owned_loop = [&](const auto& f) {
#pragma omp parallel num_threads(_threads)
    {
      const int t = thread_id(), team = team_size();
      const auto [n0, n1] = owned_nodes(_node_split, _threads, t, team, nn);
      const auto [lo, hi] = entries_in(fn, nf, n0, n1);
      f(t, lo, hi);
    }
  };
  if (!fused && !region) {
    if (_parallel_nodes)
      owned_loop([&](int, std::int64_t lo, std::int64_t hi) {
        for (std::int64_t i = lo; i < hi; ++i) accelerate(i);
      });
    else
      for (std::int64_t i = 0; i < nf; ++i) accelerate(i);
  }
  lap.to(pt.update);
  if (_bond_pass && !region) {
    bonds::tie_pass(_points, _bond_history.state, _m, _f, _a, _hold, _tie_ws, _bond_threads);
    const std::int32_t released =
        release_now ? bonds::release_failed(_points, _strengths, _setup.bond_law, _hold, _m, dt,
                                            _bond_history, _bond_threads)
                    : 0;
    _softening += released;
    if (released > 0 && _contact_pass) release_contact_exclusions();
    lap.to(pt.bonds);
  }

  // Energies at x(n) with v(n) = v(n-1/2) + dt/2 a(n) (state functions).
  // Only when a record asks: a pass over the nodes is a few percent of a step.
  // A zero step (the end-of-run record) moves nothing, but v(n) still is
  // half a step of the last dt on from v(n-1/2).
  const double kick = 0.5 * (dt > 0 ? dt : std::max(_last_dt, 0.0));
  double kinetic = 0;
  if (want_energy)
    for (auto n : _act_free)
      for (int d = 0; d < 2; ++d) {
        const double vn = _v[2 * n + d] + kick * _a[2 * n + d];
        kinetic += 0.5 * _m[n] * vn * vn;
      }
  lap.to(pt.energies);

  // Deformable nodes.
  // vsum: a NaN anywhere in the velocities reaches it (blow-up check below).
  // (Its order across threads does not matter: only whether it is finite
  // is used.)
  double vsum = 0;
  auto update = [&](std::int64_t i) { return update_node(fn[i], dt, fused); };
  if (region) {
    if (!ns.done) {
#pragma omp parallel num_threads(_threads)
      {
        clock_start(thread_id());
        node_part(ns, thread_id(), team_size(), _contact_done);
      }
      clock_close(ns.team);
    }
    const auto unf = static_cast<std::size_t>(nf);
    if (fused_loads) {
      // The damping blocks that straddle two threads' entries.
      for (int t = 1; ns.damped && t < ns.team; ++t) {
        const auto lo = static_cast<std::size_t>(_thread_lo[static_cast<std::size_t>(t)]);
        if (lo % sum_block != 0 && lo < unf) damp_block(lo / sum_block);
      }
      if (_contact_done) take_contact_sums(_contact_sums, _pending_dissipation);
      close_loads(_pending_dissipation, kinematic_loads(), _pending_element_power);
    }
    for (double v : _thread_sum) vsum += v;
    std::int32_t released = 0;
    for (auto r : _thread_released) released += r;
    // The shared groups' failure checks, from the hold of their first part.
    for (int q = 0; _bond_pass && release_now && q < _threads; ++q) {
      const auto uq = static_cast<std::size_t>(q);
      released += bonds::release_groups(
          _points, _strengths, _setup.bond_law,
          q == 0 ? std::span<const double>(_hold) : std::span<const double>(_part_hold[uq - 1]), _m,
          dt, _bond_history,
          std::span<const std::int32_t>(_tie_cross)
              .subspan(static_cast<std::size_t>(_tie_cross_off[uq]),
                       static_cast<std::size_t>(_tie_cross_off[uq + 1] - _tie_cross_off[uq])));
    }
    _softening += released;
    if (released > 0 && _contact_pass) release_contact_exclusions();
  } else if (_parallel_nodes) {
    std::fill(_thread_sum.begin(), _thread_sum.end(), 0.0);
    owned_loop([&](int t, std::int64_t lo, std::int64_t hi) {
      double sum = 0;
      for (std::int64_t i = lo; i < hi; ++i) sum += update(i);
      _thread_sum[static_cast<std::size_t>(t)] = sum;
    });
    for (double v : _thread_sum) vsum += v;
  } else {
    for (std::int64_t i = 0; i < nf; ++i) vsum += update(i);
  }
  // Rigid blocks: force and torque about the centre.
  for (std::size_t r = 0; r < _rigid.size(); ++r) {
    rigid::Body2D& rb = _rigid[r];
    if (_sleep_on && _asleep[rb.body]) continue;
    const auto nodes = _rigid.nodes(r);
    rigid::Wrench2D w = rigid::reduce(rb, nodes, _x.data(), _f.data());
    if (_alpha > 0) _dissipation_rate += rigid::damp(rb, _alpha, w);
    if (want_energy) rigid::add_kinetic(rb, w, kick, kinetic);
    vsum += rigid::advance(rb, w, dt);
    rigid::place_nodes(rb, nodes, _rigid.offsets(r), _x.data(), _v.data());
  }
  // Prescribed boundary nodes and bodies.
  const double ms = _motion_scale;
  for (std::size_t i = 0; i < _bc_nodes.size(); ++i) {
    const std::int32_t n = _bc_nodes[i];
    const auto& vp = _setup.boundaries[_bc_index[i]].velocity;
    _v[2 * n] = ms * vp[0];
    _v[2 * n + 1] = ms * vp[1];
    _x[2 * n] += dt * ms * vp[0];
    _x[2 * n + 1] += dt * ms * vp[1];
  }
  for (auto n : _kinematic_nodes) {
    const auto& vp = _setup.velocity[_body_material[_node_body[n]]];
    _v[2 * n] = ms * vp[0];
    _v[2 * n + 1] = ms * vp[1];
    _x[2 * n] += dt * ms * vp[0];
    _x[2 * n + 1] += dt * ms * vp[1];
  }
  lap.to(pt.update);

  // Energy balance at time n: the potentials were taken at x(n) in
  // evaluate_potentials(), before the update.
  Energies& e = _energy;
  // Slip over x(n-1) -> x(n), the increment the record at n closes; an
  // increment before the balance's reference state is not counted.
  if (_energy0_set) e.dissipated += _slip_work;
  if (want_energy) {
    e.kinetic = kinetic;
    e.contact = _contact_energy;
    e.buoyancy = _buoyancy_energy;
    if (!_energy0_set) {
      _energy0 = e.total();
      _energy0_set = true;
    }
    e.residual = e.total() - _energy0 - e.work_in + e.dissipated + e.bond_dissipated;
    _energy_time = _time;
    _energy_step = _steps;
  }
  // Work and dissipation over [t(n), t(n+1)].
  e.dissipated += _dissipation_rate * dt;
  e.work_in += _power_in * dt;
  _time += dt;
  _last_dt = dt;
  if (dt > 0) ++_steps; // a zero step only evaluates forces and energies

  if (!std::isfinite(vsum) || !std::isfinite(kinetic) || !std::isfinite(_contact_energy)) {
    std::int32_t bad = -1;
    for (std::int32_t n = 0; n < num_nodes() && bad < 0; ++n)
      if (!std::isfinite(_x[2 * n]) || !std::isfinite(_x[2 * n + 1]) || !std::isfinite(_v[2 * n]) ||
          !std::isfinite(_v[2 * n + 1]))
        bad = n;
    throw RunError(cat("the solution blew up at t = ", _time, " s (step ", _steps, "): ",
                       bad >= 0 ? cat("node ", bad, " (body ", _node_body[bad], ") is not finite")
                                : std::string("the energy is not finite"),
                       "; is the time step above the stable limit?"));
  }
  if (_sleep_on && dt > 0) {
    _sleep_stats.cell_steps_skipped += _sleep_stats.cells;
    if (_steps % _setup.sleep.interval == 0) check_sleep();
  }
  if (_threads > 1 && _steps % rebalance_interval == 0 && dt > 0) rebalance();
  lap.to(pt.other);
}

Model2D::Penetration Model2D::deepest_penetration() const {
  Penetration worst;
  if (!_contact_pass) return worst;
  // Run once before a run (setup cost, allocates): every cell, so that a
  // node past the surface triangles is seen too.
  const std::int32_t nc = static_cast<std::int32_t>(_cell_material.size());
  const std::int32_t nn = num_nodes();
  std::map<std::pair<std::int32_t, std::int32_t>, int> edge_count;
  for (std::int32_t c = 0; c < nc; ++c)
    for (int e = 0; e < 3; ++e) {
      const std::int32_t a = _cells[3 * c + e], b = _cells[3 * c + (e + 1) % 3];
      ++edge_count[{std::min(a, b), std::max(a, b)}];
    }
  // Boundary edges, by node and by body.
  std::vector<std::array<std::int32_t, 2>> edges;
  std::vector<std::vector<std::int32_t>> node_edges(static_cast<std::size_t>(nn));
  std::vector<std::vector<std::int32_t>> body_edges(static_cast<std::size_t>(_mesh.num_bodies()));
  for (const auto& [e, n] : edge_count) {
    if (n != 1) continue;
    const auto id = static_cast<std::int32_t>(edges.size());
    edges.push_back({e.first, e.second});
    node_edges[e.first].push_back(id);
    node_edges[e.second].push_back(id);
    body_edges[_node_body[e.first]].push_back(id);
  }
  auto edge_distance = [&](const double* p, std::int32_t id) {
    const double* q = &_x[2 * edges[id][0]];
    const double* r = &_x[2 * edges[id][1]];
    const double ex = r[0] - q[0], ey = r[1] - q[1];
    const double t =
        std::clamp((ex * (p[0] - q[0]) + ey * (p[1] - q[1])) / (ex * ex + ey * ey), 0.0, 1.0);
    return std::hypot(p[0] - q[0] - t * ex, p[1] - q[1] - t * ey);
  };
  std::vector<std::int32_t> cell_body(static_cast<std::size_t>(nc));
  for (std::int32_t c = 0; c < nc; ++c) cell_body[c] = _node_body[_cells[3 * c]];
  contact::BroadPhase2D broad;
  broad.build(_cells, _x, cell_body, 0.0);
  int deep_searches = 0; // whole-boundary searches, for nodes in cells off the boundary
  // The nodes of cell `from` inside cell `into` (of another body, edges
  // included): their distance to the boundary of into's body, from the
  // boundary edges at into's corners (all of the body's edges when none).
  auto look = [&](std::int32_t from, std::int32_t into) {
    const std::int32_t* tn = &_cells[3 * into];
    const double* v[3] = {&_x[2 * tn[0]], &_x[2 * tn[1]], &_x[2 * tn[2]]};
    const double area2 =
        (v[1][0] - v[0][0]) * (v[2][1] - v[0][1]) - (v[1][1] - v[0][1]) * (v[2][0] - v[0][0]);
    if (area2 == 0) return;
    const double tol = -1e-12 * _cell_h[into];
    for (int k = 0; k < 3; ++k) {
      const std::int32_t n = _cells[3 * from + k];
      const double* p = &_x[2 * n];
      bool inside = true;
      for (int e = 0; e < 3 && inside; ++e) {
        const double* q = v[e];
        const double* r = v[(e + 1) % 3];
        const double ex = r[0] - q[0], ey = r[1] - q[1];
        inside =
            (area2 > 0 ? 1 : -1) * (ex * (p[1] - q[1]) - ey * (p[0] - q[0])) / std::hypot(ex, ey) >=
            tol;
      }
      if (!inside) continue;
      double depth = INFINITY;
      bool near = false;
      for (int c = 0; c < 3; ++c)
        for (std::int32_t id : node_edges[tn[c]]) {
          near = true;
          depth = std::min(depth, edge_distance(p, id));
        }
      if (!near) {
        if (deep_searches++ > 256) continue; // refused already; spare the search
        for (std::int32_t id : body_edges[cell_body[into]])
          depth = std::min(depth, edge_distance(p, id));
      }
      if (!(depth > worst.depth)) continue;
      worst.depth = depth;
      worst.ratio = depth / _cell_h[into];
      worst.node = n;
      worst.body = cell_body[from];
      worst.other_body = cell_body[into];
      worst.other_cell = into;
    }
  };
  const auto pairs = broad.pairs();
  for (std::size_t k = 0; k < pairs.size(); ++k) {
    const auto [i, j] = pairs[k];
    if (broad.excluded()[k]) continue; // joined by an intact bond
    if (_body_kind[cell_body[i]] == BodyKind::prescribed &&
        _body_kind[cell_body[j]] == BodyKind::prescribed)
      continue;
    look(i, j);
    look(j, i);
  }
  return worst;
}

double Model2D::max_overlap_ratio() const {
  if (!_contact_pass) return 0;
  double worst = 0;
  double xa[6], xb[6];
  const auto pairs = _broad.pairs();
  for (std::size_t p = 0; p < pairs.size(); ++p) {
    if (_broad.excluded()[p]) continue; // joined by an intact bond
    const auto [i, j] = pairs[p];
    const std::int32_t* na = &_surface_nodes[3 * i];
    const std::int32_t* nb = &_surface_nodes[3 * j];
    for (int k = 0; k < 3; ++k)
      for (int d = 0; d < 2; ++d) {
        xa[2 * k + d] = _x[2 * na[k] + d];
        xb[2 * k + d] = _x[2 * nb[k] + d];
      }
    const double a = contact::overlap_area(xa, xb);
    if (a <= 0) continue;
    const double h = std::min(_cell_h[_surface[i]], _cell_h[_surface[j]]);
    worst = std::max(worst, std::sqrt(a) / h);
  }
  return worst;
}

std::vector<double> Model2D::cell_stress() const {
  std::vector<double> stress(static_cast<std::size_t>(fem::cst_stress_size) * _mesh.num_cells(),
                             0.0);
  if (_deformable_cells.empty()) return stress;
  fem::cst_cauchy_stress(_geometry, _cells, _cell_material, _setup.materials, _x, _v, stress);
  for (std::int32_t c = 0; c < _mesh.num_cells(); ++c)
    if (_body_kind[_mesh.cell_body()[c]] != BodyKind::deformable)
      for (int k = 0; k < fem::cst_stress_size; ++k) stress[fem::cst_stress_size * c + k] = 0.0;
  return stress;
}

namespace {
template <typename T>
std::size_t bytes(const std::vector<T>& v) {
  return v.capacity() * sizeof(T);
}
template <typename T>
std::size_t bytes(const graph::AdjacencyList<T>& a) {
  return a.array().size() * sizeof(T) + a.offsets().size() * sizeof(std::int32_t);
}
} // namespace

Model2D::Memory Model2D::memory() const {
  Memory m;
  m.num_nodes = num_nodes();
  m.num_cells = _mesh.num_cells();
  m.num_pairs = static_cast<std::int64_t>(_broad.pairs().size());
  m.nodes = bytes(_X) + bytes(_x) + bytes(_v) + bytes(_f) + bytes(_m) + bytes(_inv_m) + bytes(_a) +
            bytes(_node_body) + bytes(_free_nodes) + bytes(_kinematic_nodes) +
            bytes(_loaded_nodes) + _rigid.memory() + bytes(_bc_nodes) + bytes(_bc_index) +
            bytes(_node_surface) + bytes(_ex_intact) + bytes(_ex_drop) + bytes(_act_free) +
            bytes(_act_loaded_nodes) + bytes(_sleep_nodes);
  const auto bp = _broad.memory();
  m.cells = bytes(_cells) + bytes(_cell_material) + bytes(_geometry.dm_inv) +
            bytes(_geometry.area0) + bytes(_deformable_cells) + bytes(_loaded_cells) +
            bytes(_cell_h) + bytes(_surface) + bytes(_surface_nodes) + bytes(_surface_body) +
            bytes(_surface_kinematic) + bytes(_surface_rigid) + bytes(_surface_mass) +
            bytes(_elem_slots) + bytes(_buoy_slots) + bytes(_fe) + bytes(_wb) + bytes(_block_sum) +
            bytes(_damp_sum) + bytes(_block_bad) + bp.triangles + bytes(_act_cells) +
            bytes(_act_loaded_tri) + bytes(_surface_frozen);
  // Bonds: per bond point (counted with the cells they sit on).
  m.cells += bytes(_points.node_a) + bytes(_points.node_b) + bytes(_points.length) +
             bytes(_points.normal) + bytes(_points.interface_id) + bytes(_points.group) +
             bytes(_points.local) + bytes(_points.group_nodes) + bytes(_points.group_points) +
             bytes(_points.node_group) + bytes(_points.facet_points) + bytes(_hold) +
             bytes(_bond_history.state) + bytes(_bond_history.f0) + bytes(_bond_history.force0) +
             bytes(_bond_history.delta_f) + bytes(_bond_history.delta_0) +
             bytes(_bond_history.delta_m) + bytes(_bond_history.mix) +
             bytes(_bond_history.dissipated) + bytes(_coh_ws.nodes) + bytes(_coh_ws.node_points) +
             bytes(_coh_ws.g) + bytes(_coh_ws.push) + bytes(_coh_ws.exclusive) +
             bytes(_thread_groups) + bytes(_tie_part) + bytes(_tie_cross) + bytes(_coh_pts) +
             bytes(_coh_role);
  for (const auto& d : _coh_deferred) m.cells += bytes(d);
  m.pairs = bp.pairs + bytes(_fric_pairs) + bytes(_fric_pairs_next) + bytes(_fric_ft) +
            bytes(_fric_ft_next) + bytes(_chunk_cost) + bytes(_chunk_split);
  for (const auto& o : _pair_out) m.pairs += bytes(o.v);
  for (const auto& o : _pair_export) m.pairs += bytes(o.v);
  for (const auto& h : _part_hold) m.cells += bytes(h);
  m.pairs += bytes(_pair_block_sums);
  for (const auto& c : _thread_points)
    m.nodes += bytes(c.v); // per body, with the rigid blocks' node lists
  m.mesh = _mesh.x().size() * sizeof(double) + bytes(_mesh.cells()) +
           _mesh.cell_body().size() * sizeof(std::int32_t);
  return m;
}

std::vector<Model2D::ThreadTimes> Model2D::thread_times() const {
  std::vector<ThreadTimes> out;
  if (_threads > 1)
    for (const auto& c : _thread_clock) out.push_back(c.times);
  return out;
}

std::string Model2D::describe_passes() const {
  std::string s;
  auto add = [&](const std::string& p) { s += (s.empty() ? "" : ", ") + p; };
  if (!_deformable_cells.empty())
    add(cat("elements (", _deformable_cells.size(), " CST", _has_viscosity ? ", viscous" : "",
            ")"));
  if (!_rigid.empty()) add(cat("rigid blocks (", _rigid.size(), ")"));
  if (!_kinematic_nodes.empty()) add("prescribed bodies");
  if (!_bc_nodes.empty()) add(cat("prescribed boundaries (", _bc_nodes.size(), " nodes)"));
  if (_contact_pass)
    add(cat("contact (", _surface.size(), " surface triangles, margin ", _margin, " m",
            _setup.friction > 0 ? (_sticky ? ", stick-slip friction" : ", regularised friction")
                                : "",
            ")"));
  if (_bond_pass) {
    const auto c = bonds::count_states(_bond_history);
    add(cat("freeze bonds (", _points.size(), " bond points, ", c.intact, " intact)"));
  }
  if (_setup.gravity > 0) add("gravity");
  if (_setup.water && _setup.gravity > 0) add("buoyancy");
  if (_setup.water && (_setup.drag_linear > 0 || _setup.drag_quadratic > 0)) add("drag");
  if (_setup.mass_scale != 1) add(cat("mass scaling x", _setup.mass_scale, " (inertia only)"));
  if (_sleep_on)
    add(cat("sleeping (below ", _setup.sleep.speed, " m/s for ", _setup.sleep.time, " s, ",
            _sleep_distance, " m from moving bodies)"));
  return s.empty() ? "none" : s;
}

Model2D::Snapshot Model2D::snapshot() const {
  Snapshot s{_time, _steps, _x, _v, {}, _bond_history, _energy, _energy0, _energy0_set, {},
             {},    0.0,    {}, {}, {}, 0.0,           {}};
  for (const auto& r : _rigid.bodies())
    s.rigid.insert(s.rigid.end(), {r.c[0], r.c[1], r.theta, r.vc[0], r.vc[1], r.omega});
  constexpr int nk = contact::keys_per_pair;
  for (std::size_t k = 0; k < _fric_pairs.size(); ++k)
    if (std::any_of(&_fric_ft[nk * k], &_fric_ft[nk * k] + nk, [](double f) { return f != 0; })) {
      s.friction_pairs.insert(s.friction_pairs.end(),
                              {_fric_pairs[k].first, _fric_pairs[k].second});
      s.friction_force.insert(s.friction_force.end(), &_fric_ft[nk * k], &_fric_ft[nk * k] + nk);
    }
  s.last_dt = _last_dt;
  s.body_points = _body_points;
  if (_sleep_on) {
    s.asleep = _asleep;
    s.rest = _rest;
    s.sleep_check_time = _sleep_check_time;
    s.sleep = _sleep_stats;
  }
  return s;
}

void Model2D::restore(const Snapshot& s) {
  if (s.x.size() != _x.size() || s.v.size() != _v.size() || s.rigid.size() != 6 * _rigid.size())
    throw InputError("checkpoint does not match the model (different mesh or scene)");
  _time = s.time;
  _steps = s.steps;
  _x = s.x;
  _v = s.v;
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
    if (s.bonds.size() != _bond_history.size())
      throw InputError("checkpoint does not match the model (different bonds)");
    _bond_history = s.bonds;
    _softening = std::count(_bond_history.state.begin(), _bond_history.state.end(),
                            bonds::BondState::softening);
    if (_contact_pass) update_contact_exclusions();
  }
  _energy = s.energy;
  _energy0 = s.energy0;
  _energy0_set = s.energy0_set;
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
  _fric_pairs.clear();
  _fric_ft.clear();
  if (_sticky) {
    for (std::size_t k = 0; k < npairs; ++k)
      _fric_pairs.emplace_back(s.friction_pairs[2 * k], s.friction_pairs[2 * k + 1]);
    _fric_ft = s.friction_force;
  }
  if (_contact_pass) rebuild_contacts();
  if (_sleep_on) {
    // A checkpoint written without sleeping starts with every body awake.
    const std::size_t nb = _asleep.size();
    if (!s.asleep.empty() && (s.asleep.size() != nb || s.rest.size() != nb))
      throw InputError("checkpoint does not match the model (different number of bodies)");
    if (!s.asleep.empty()) {
      _asleep = s.asleep;
      _rest = s.rest;
      _sleep_check_time = s.sleep_check_time;
      _sleep_stats = s.sleep;
    } else {
      std::fill(_asleep.begin(), _asleep.end(), 0);
      std::fill(_rest.begin(), _rest.end(), 0.0);
      _sleep_check_time = _time;
    }
    compute_clusters();
    apply_sleep_set();
  }
}

} // namespace rubble::solve
