#include "rubble/common/threads.h"
#include "rubble/solve/model2d.h"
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
    // The stiffest pair law holds for all.
    double penalty = 0;
    for (const auto& law : _laws) penalty = std::max(penalty, law.penalty);
    const double k = 16 * penalty;
    for (auto n : _free_nodes) lim.contact = std::min(lim.contact, 2 * std::sqrt(_nodes.m[n] / k));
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
    const double* q = &_nodes.x[2 * edges[id][0]];
    const double* r = &_nodes.x[2 * edges[id][1]];
    const double ex = r[0] - q[0], ey = r[1] - q[1];
    const double t =
        std::clamp((ex * (p[0] - q[0]) + ey * (p[1] - q[1])) / (ex * ex + ey * ey), 0.0, 1.0);
    return std::hypot(p[0] - q[0] - t * ex, p[1] - q[1] - t * ey);
  };
  std::vector<std::int32_t> cell_body(static_cast<std::size_t>(nc));
  for (std::int32_t c = 0; c < nc; ++c) cell_body[c] = _node_body[_cells[3 * c]];
  contact::BroadPhase2D broad;
  broad.build(_cells, _nodes.x, cell_body, 0.0);
  int deep_searches = 0; // whole-boundary searches, for nodes in cells off the boundary
  // The nodes of cell `from` inside cell `into` (of another body, edges
  // included): their distance to the boundary of into's body, from the
  // boundary edges at into's corners (all of the body's edges when none).
  auto look = [&](std::int32_t from, std::int32_t into) {
    const std::int32_t* tn = &_cells[3 * into];
    const double* v[3] = {&_nodes.x[2 * tn[0]], &_nodes.x[2 * tn[1]], &_nodes.x[2 * tn[2]]};
    const double area2 =
        (v[1][0] - v[0][0]) * (v[2][1] - v[0][1]) - (v[1][1] - v[0][1]) * (v[2][0] - v[0][0]);
    if (area2 == 0) return;
    const double tol = -1e-12 * _cell_h[into];
    for (int k = 0; k < 3; ++k) {
      const std::int32_t n = _cells[3 * from + k];
      const double* p = &_nodes.x[2 * n];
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
        xa[2 * k + d] = _nodes.x[2 * na[k] + d];
        xb[2 * k + d] = _nodes.x[2 * nb[k] + d];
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
  fem::cst_cauchy_stress(_geometry, _cells, _cell_material, _setup.materials, _nodes.x, _nodes.v,
                         stress);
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
  m.nodes = bytes(_X) + _nodes.bytes() + bytes(_a) + bytes(_node_body) + bytes(_free_nodes) +
            bytes(_kinematic_nodes) + bytes(_loaded_nodes) + _rigid.memory() + bytes(_bc_nodes) +
            bytes(_bc_index) + bytes(_node_surface) + bytes(_ex_intact) + bytes(_ex_drop) +
            bytes(_sleep.awake.free) + bytes(_sleep.awake.loaded_nodes) +
            bytes(_sleep.sleeping_free);
  const auto bp = _broad.memory();
  m.cells = bytes(_cells) + bytes(_cell_material) + bytes(_geometry.dm_inv) +
            bytes(_geometry.area0) + bytes(_deformable_cells) + bytes(_loaded_cells) +
            bytes(_cell_h) + bytes(_surface) + bytes(_surface_nodes) + bytes(_surface_body) +
            bytes(_surface_kinematic) + bytes(_surface_rigid) + bytes(_surface_mass) +
            bytes(_par.elem_slots) + bytes(_par.buoy_slots) + bytes(_par.fe) + bytes(_par.wb) +
            bytes(_block_sum) + bytes(_damp_sum) + bytes(_block_bad) + bp.triangles +
            bytes(_sleep.awake.cells) + bytes(_sleep.awake.loaded_tri) +
            bytes(_sleep.surface_frozen);
  // Bonds: per bond point (counted with the cells they sit on).
  m.cells +=
      bytes(_points.node_a) + bytes(_points.node_b) + bytes(_points.length) +
      bytes(_points.normal) + bytes(_points.interface_id) + bytes(_points.group) +
      bytes(_points.local) + bytes(_points.group_nodes) + bytes(_points.group_points) +
      bytes(_points.node_group) + bytes(_points.facet_points) + bytes(_hold) +
      bytes(_bond_history.state) + bytes(_bond_history.f0) + bytes(_bond_history.force0) +
      bytes(_bond_history.delta_f) + bytes(_bond_history.delta_0) + bytes(_bond_history.delta_m) +
      bytes(_bond_history.mix) + bytes(_bond_history.dissipated) + bytes(_bond_history.locked) +
      bytes(_par.coh_ws.nodes) + bytes(_par.coh_ws.node_points) + bytes(_par.coh_ws.g) +
      bytes(_par.coh_ws.push) + bytes(_par.coh_ws.exclusive) + bytes(_par.thread_groups) +
      bytes(_par.tie_part) + bytes(_par.tie_cross) + bytes(_par.coh_pts) + bytes(_par.coh_role);
  for (const auto& d : _par.coh_deferred) m.cells += bytes(d);
  if (_tie_ws.maps) m.cells += _tie_ws.maps->bytes();
  m.cells += bytes(_strengths.quiet_hold2) + bytes(_ex_group) + bytes(_ex_corner);
  m.pairs = bp.pairs + _friction.memory() + bytes(_par.chunk_cost) + bytes(_par.chunk_split);
  for (const auto& o : _par.pair_out) m.pairs += bytes(o.v);
  for (const auto& o : _par.pair_export) m.pairs += bytes(o.v);
  for (const auto& h : _par.part_hold) m.cells += bytes(h);
  m.pairs += bytes(_par.pair_block_sums);
  for (const auto& c : _par.thread_points)
    m.nodes += bytes(c.v); // per body, with the rigid blocks' node lists
  m.mesh = _mesh.x().size() * sizeof(double) + bytes(_mesh.cells()) +
           _mesh.cell_body().size() * sizeof(std::int32_t);
  return m;
}

std::string Model2D::describe_passes() const {
  // The step's passes in their order (step_plan2d.h), each with what it
  // acts on; the threaded schedule's regions where there are threads.
  std::string s;
  auto add = [&](const std::string& p) { s += (s.empty() ? "" : ", ") + p; };
  const StepSchedule& sched = _plan.step;
  auto where = [&](Pass2D p) -> std::string {
    switch (sched.where(p)) {
    case Region::cells:
      return " [cells region]";
    case Region::nodes:
      return " [node region]";
    case Region::own:
      break;
    }
    return "";
  };
  for (const Pass2D p : _plan.passes) {
    std::string d;
    switch (p) {
    case Pass2D::elements:
      d = cat("elements (", _deformable_cells.size(), " CST", _has_viscosity ? ", viscous" : "",
              ")");
      break;
    case Pass2D::cohesive: {
      const auto c = bonds::count_states(_bond_history);
      d = cat("freeze bonds (", _points.size(), " bond points, ", c.intact, " intact)");
      break;
    }
    case Pass2D::broad_phase:
      d = "broad phase";
      break;
    case Pass2D::contact:
      d = cat("contact (", _surface.size(), " surface triangles, margin ", _margin, " m",
              std::any_of(_laws.begin(), _laws.end(), [](const Law& l) { return l.friction > 0; })
                  ? (_sticky ? ", stick-slip friction" : ", regularised friction")
                  : "",
              _pair_laws ? cat(", ", _laws.size() - 1, " material-pair laws") : std::string(), ")");
      break;
    case Pass2D::prescribed_loads:
      d = cat("prescribed loads (", _kinematic_nodes.size(), " body nodes, ", _bc_nodes.size(),
              " boundary nodes)");
      break;
    case Pass2D::sleeping:
      d = cat("sleeping (below ", _setup.sleep.speed, " m/s for ", _setup.sleep.time, " s, ",
              _sleep.distance, " m from moving bodies)");
      break;
    case Pass2D::rigid_blocks:
      d = cat("rigid blocks (", _rigid.size(), ")");
      break;
    default:
      d = std::string(pass_name(p));
      break;
    }
    add(d + where(p));
  }
  if (_setup.mass_scale != 1) add(cat("mass scaling x", _setup.mass_scale, " (inertia only)"));
  return s.empty() ? "none" : s;
}

} // namespace rubble::solve
