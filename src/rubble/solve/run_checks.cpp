#include "rubble/solve/run_checks.h"

#include "rubble/loads/body_forces.h"

#include "rubble/common/error.h"
#include "rubble/common/format.h"

#include <algorithm>
#include <cmath>
#include <iterator>
#include <span>

namespace rubble::solve::detail {

namespace {

// Bodies holding a boundary's nodes or of a prescribed material: the
// structure (the consolidated layer, indentors, walls).
std::vector<std::uint8_t> structure_bodies(const scene::Scene& s, const mesh::Mesh& mesh,
                                           std::span<const std::int32_t> node_body) {
  std::vector<std::uint8_t> structure(static_cast<std::size_t>(mesh.num_bodies()), 0);
  for (const auto& [name, spec] : s.boundaries)
    if (const auto* g = mesh.find_boundary(name))
      for (const auto& f : g->facets)
        for (auto n : mesh.facet_node_ids(f)) structure[node_body[n]] = 1;
  for (std::int32_t b = 0; b < mesh.num_bodies(); ++b)
    if (s.materials.at(mesh.material_names()[mesh.body_material()[b]]).prescribed())
      structure[b] = 1;
  return structure;
}

// The bodies joined to the `seeds` through bond points (intact ones only,
// or every one not broken), breadth first; chains end at the `stop`
// bodies, which are not entered (reached_stop says whether one was met).
std::vector<std::uint8_t> joined_bodies(const Model2D& model,
                                        std::span<const std::int32_t> node_body,
                                        std::vector<std::uint8_t> seeds,
                                        const std::vector<std::uint8_t>* stop, bool intact_only,
                                        bool* reached_stop) {
  const std::size_t nb = seeds.size();
  const auto& pts = model.bond_points();
  const auto& state = model.bond_history().state;
  std::vector<std::int32_t> head(nb, -1), next, other;
  next.reserve(2 * state.size());
  other.reserve(2 * state.size());
  for (std::int32_t k = 0; k < pts.size(); ++k) {
    if (intact_only ? state[k] != bonds::BondState::intact : state[k] == bonds::BondState::broken)
      continue;
    const std::int32_t a = node_body[pts.node_a[k]], b = node_body[pts.node_b[k]];
    if (a == b) continue;
    for (const auto& [u, w] : {std::pair{a, b}, std::pair{b, a}}) {
      next.push_back(head[u]);
      other.push_back(w);
      head[u] = static_cast<std::int32_t>(other.size() - 1);
    }
  }
  std::vector<std::int32_t> queue;
  for (std::size_t b = 0; b < nb; ++b)
    if (seeds[b]) queue.push_back(static_cast<std::int32_t>(b));
  for (std::size_t q = 0; q < queue.size(); ++q)
    for (std::int32_t e = head[queue[q]]; e >= 0; e = next[e]) {
      const std::int32_t o = other[e];
      if (stop && (*stop)[o]) {
        if (reached_stop) *reached_stop = true;
      } else if (!seeds[o]) {
        seeds[o] = 1;
        queue.push_back(o);
      }
    }
  return seeds;
}

} // namespace

IndentorProbe make_probe(const scene::Scene& s, const mesh::Mesh& mesh, const Model2D& model) {
  IndentorProbe p;
  if (s.indentor.name.empty()) return p;
  p.on = true;
  p.speed = s.indentor.speed();
  p.dir[0] = s.indentor.velocity[0] / p.speed;
  p.dir[1] = s.indentor.velocity[1] / p.speed;
  if (auto it = s.boundaries.find(s.indentor.name); it != s.boundaries.end()) {
    p.boundary = static_cast<std::int32_t>(std::distance(s.boundaries.begin(), it));
  } else {
    const auto& names = mesh.material_names();
    const auto it2 = std::find(names.begin(), names.end(), s.indentor.name);
    if (it2 == names.end())
      throw InputError(cat(s.source, ": key 'indentor.name' = \"", s.indentor.name,
                           "\": the mesh has no blocks of that material"));
    p.material = static_cast<std::int32_t>(it2 - names.begin());
  }
  // Rubble: free bodies none of whose nodes are prescribed (the consolidated
  // layer holds the boundaries, the indentor is prescribed).
  const auto node_body = mesh.node_body();
  const std::vector<std::uint8_t> structure = structure_bodies(s, mesh, node_body);
  const auto X = model.reference();
  double mass = 0;
  for (std::int32_t c = 0; c < mesh.num_cells(); ++c) {
    const std::int32_t b = mesh.cell_body()[c];
    if (structure[b]) continue;
    const auto nodes = mesh.cells().links(c);
    const double ax = X[2 * nodes[1]] - X[2 * nodes[0]],
                 ay = X[2 * nodes[1] + 1] - X[2 * nodes[0] + 1];
    const double bx = X[2 * nodes[2]] - X[2 * nodes[0]],
                 by = X[2 * nodes[2] + 1] - X[2 * nodes[0] + 1];
    const double area = 0.5 * std::abs(ax * by - ay * bx);
    const double rho = s.materials.at(mesh.material_names()[mesh.body_material()[b]]).density;
    p.rubble_cells.push_back(c);
    p.cell_area.push_back(area);
    p.cell_density.push_back(rho);
    p.rubble_area += area;
    mass += area * rho;
  }
  p.rubble_density = p.rubble_area > 0 ? mass / p.rubble_area : 0;
  // The section the indentor pushes, and the fixed structure.
  p.node_body = node_body;
  p.section.assign(structure.size(), 0);
  p.fixed = structure;
  if (p.boundary >= 0) {
    if (const auto* g = mesh.find_boundary(s.indentor.name))
      for (const auto& f : g->facets)
        for (auto n : mesh.facet_node_ids(f)) p.section[node_body[n]] = 1;
  } else {
    for (std::int32_t b = 0; b < mesh.num_bodies(); ++b)
      if (mesh.body_material()[b] == p.material) p.section[b] = 1;
  }
  for (std::size_t b = 0; b < structure.size(); ++b)
    if (p.section[b]) p.fixed[b] = 0;
  return p;
}

double joined_kinetic_energy(const mesh::Mesh& mesh, const Model2D& model, const scene::Scene& s) {
  const auto node_body = mesh.node_body();
  const std::vector<std::uint8_t> structure = structure_bodies(s, mesh, node_body);
  // Bodies joined by intact bond points: a block held by softening points
  // only is failing, not part of the keel at rest (one hinged on a
  // softening corner turns for seconds under buoyancy).
  const std::vector<std::uint8_t> in =
      joined_bodies(model, node_body, structure, nullptr, true, nullptr);
  const auto v = model.v();
  const auto m = model.mass();
  double e = 0;
  for (std::int32_t n = 0; n < mesh.num_nodes(); ++n) {
    const std::int32_t b = node_body[n];
    if (in[b] && !structure[b])
      e += 0.5 * m[n] * (v[2 * n] * v[2 * n] + v[2 * n + 1] * v[2 * n + 1]);
  }
  return e;
}

BondedPlug bonded_plug(const IndentorProbe& p, const mesh::Mesh& mesh, const Model2D& model,
                       const scene::Scene& s) {
  BondedPlug out;
  // Bodies joined to the section by bond points that have not broken; the
  // fixed structure ends a chain.
  const std::vector<std::uint8_t> in =
      joined_bodies(model, p.node_body, p.section, &p.fixed, false, &out.attached);
  const auto x = model.x();
  const double rho_w = s.environment.water ? s.environment.water_density : 0.0;
  for (std::size_t k = 0; k < p.rubble_cells.size(); ++k) {
    const std::int32_t c = p.rubble_cells[k];
    if (!in[mesh.cell_body()[c]]) continue;
    const auto nodes = mesh.cells().links(c);
    double xc[6];
    for (int i = 0; i < 3; ++i) {
      xc[2 * i] = x[2 * nodes[i]];
      xc[2 * i + 1] = x[2 * nodes[i] + 1];
    }
    const double sub = rho_w > 0 ? loads::submerged_part(xc, s.environment.water_level).area : 0.0;
    out.area += p.cell_area[k];
    out.buoyant_load += (rho_w * sub - p.cell_density[k] * p.cell_area[k]) * s.environment.gravity;
  }
  return out;
}

void check_initial_overlap(const scene::Scene& s, const mesh::Mesh& mesh, const Model2D& model) {
  const Model2D::Penetration p = model.deepest_penetration();
  if (p.node < 0 || p.ratio <= max_initial_overlap) return;
  auto body = [&](std::int32_t b) {
    return cat("body ", b, " (material ", mesh.material_names()[mesh.body_material()[b]], ")");
  };
  throw InputError(cat(s.source, ": the initial state overlaps: node ", p.node, " of ",
                       body(p.body), " at (", model.x()[2 * p.node], ", ",
                       model.x()[2 * p.node + 1], ") m lies ", p.depth, " m inside cell ",
                       p.other_cell, " of ", body(p.other_body), ", ", p.ratio,
                       " of that cell's smallest altitude (at most ", max_initial_overlap,
                       " is accepted: the contact cannot push deeper overlaps apart); move the "
                       "blocks apart in the mesh"));
}

DomainBox make_domain(const scene::Scene& s, const Model2D& model) {
  DomainBox d;
  if (!s.domain.check || model.num_nodes() == 0) return d;
  d.on = true;
  if (s.domain.min) {
    for (int k = 0; k < 2; ++k) {
      d.lo[k] = (*s.domain.min)[k];
      d.hi[k] = (*s.domain.max)[k];
    }
  } else {
    const auto X = model.reference();
    d.lo[0] = d.hi[0] = X[0];
    d.lo[1] = d.hi[1] = X[1];
    for (std::int32_t n = 0; n < model.num_nodes(); ++n)
      for (int k = 0; k < 2; ++k) {
        d.lo[k] = std::min(d.lo[k], X[2 * n + k]);
        d.hi[k] = std::max(d.hi[k], X[2 * n + k]);
      }
    const double grow = s.domain.growth * std::max(d.hi[0] - d.lo[0], d.hi[1] - d.lo[1]);
    for (int k = 0; k < 2; ++k) {
      d.lo[k] -= grow;
      d.hi[k] += grow;
    }
  }
  return d;
}

/// Throws a RunError naming the first node outside the domain (an
/// InputError when `initial`: the mesh starts outside it).
void check_domain(const DomainBox& d, const scene::Scene& s, const mesh::Mesh& mesh,
                  const Model2D& model, bool initial) {
  if (!d.on) return;
  const auto x = model.x();
  for (std::int32_t n = 0; n < model.num_nodes(); ++n) {
    const double px = x[2 * n], py = x[2 * n + 1];
    if (px >= d.lo[0] && px <= d.hi[0] && py >= d.lo[1] && py <= d.hi[1]) continue;
    const std::int32_t b = mesh.node_body()[n];
    if (initial)
      throw InputError(cat(s.source, ": [domain]: node ", n, " of body ", b, " (material ",
                           mesh.material_names()[mesh.body_material()[b]], ") at (", px, ", ", py,
                           ") m lies outside the domain [", d.lo[0], ", ", d.hi[0], "] x [",
                           d.lo[1], ", ", d.hi[1],
                           "] m in the initial state (t = 0); enlarge [domain] or move the mesh"));
    throw RunError(cat(
        "node ", n, " of body ", b, " (material ", mesh.material_names()[mesh.body_material()[b]],
        ") left the domain [", d.lo[0], ", ", d.hi[0], "] x [", d.lo[1], ", ", d.hi[1],
        "] m at t = ", model.time(), " s (step ", model.steps(), "): it is at (", px, ", ", py,
        ") m. A blow-up, a body flung out of the scene, or a domain too small (", s.source,
        ", [domain])"));
  }
}

} // namespace rubble::solve::detail
