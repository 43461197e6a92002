#include "rubble/bonds/bond_points.h"
#include "rubble/common/threads.h"
#include "rubble/graph/union_find.h"
#include "rubble/la/small_spd.h"

#include "rubble/common/error.h"
#include "rubble/common/format.h"
#include "rubble/common/random.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <numeric>
#include <unordered_map>

namespace rubble::bonds {
namespace {

using graph::find_root;
using graph::unite;

} // namespace

// --- bond points -----------------------------------------------------------

BondPoints make_bond_points(int gdim, std::int32_t num_nodes, std::span<const std::int32_t> node_a,
                            std::span<const std::int32_t> node_b, std::vector<double> length,
                            std::vector<double> normal, std::vector<std::int32_t> interface_id) {
  if (gdim != 2 && gdim != 3) throw InputError(cat("bond points: gdim ", gdim, " is not 2 or 3"));
  const std::size_t np = node_a.size();
  if (node_b.size() != np || length.size() != np || interface_id.size() != np ||
      normal.size() != np * static_cast<std::size_t>(gdim))
    throw InputError(cat("bond points: array sizes do not match ", np, " points"));
  if (np > static_cast<std::size_t>(std::numeric_limits<std::int32_t>::max() / 2))
    throw InputError("bond points: too many points");

  std::unordered_map<std::int64_t, std::int32_t> seen;
  std::vector<std::int32_t> parent(static_cast<std::size_t>(std::max(num_nodes, 0)));
  std::iota(parent.begin(), parent.end(), 0);
  for (std::size_t p = 0; p < np; ++p) {
    const std::int32_t a = node_a[p], b = node_b[p];
    if (a < 0 || a >= num_nodes || b < 0 || b >= num_nodes)
      throw InputError(cat("bond point ", p, ": node ", a < 0 || a >= num_nodes ? a : b,
                           " is not in [0, ", num_nodes, ")"));
    if (a == b) throw InputError(cat("bond point ", p, ": pairs node ", a, " with itself"));
    if (!seen.emplace(std::int64_t(a) * num_nodes + b, static_cast<std::int32_t>(p)).second)
      throw InputError(cat("bond point ", p, ": the pair (", a, ", ", b, ") is listed twice"));
    if (!(length[p] > 0.0) || !std::isfinite(length[p]))
      throw InputError(cat("bond point ", p, ": tributary length ", length[p], " is not positive"));
    double n2 = 0;
    for (int i = 0; i < gdim; ++i) n2 += normal[gdim * p + i] * normal[gdim * p + i];
    if (!(std::abs(n2 - 1.0) <= 2e-9))
      throw InputError(
          cat("bond point ", p, ": the normal is not a unit vector (|n|^2 = ", n2, ")"));
    unite(parent, a, b);
  }

  BondPoints out;
  out.gdim = gdim;
  out.node_a.assign(node_a.begin(), node_a.end());
  out.node_b.assign(node_b.begin(), node_b.end());
  out.length = std::move(length);
  out.normal = std::move(normal);
  out.interface_id = std::move(interface_id);

  // Groups numbered in order of their first point; nodes in a group in
  // order of first appearance (a before b); points in point order.
  out.node_group.assign(parent.size(), -1);
  std::vector<std::int32_t> root_group(parent.size(), -1);
  std::int32_t ngroups = 0;
  out.group.resize(np);
  for (std::size_t p = 0; p < np; ++p) {
    const std::int32_t root = find_root(parent, node_a[p]);
    if (root_group[root] < 0) root_group[root] = ngroups++;
    out.group[p] = root_group[root];
  }
  std::vector<std::vector<std::int32_t>> gnodes(ngroups), gpoints(ngroups);
  out.local.resize(2 * np);
  for (std::size_t p = 0; p < np; ++p) {
    const std::int32_t g = out.group[p];
    gpoints[g].push_back(static_cast<std::int32_t>(p));
    for (int s = 0; s < 2; ++s) {
      const std::int32_t node = s == 0 ? node_a[p] : node_b[p];
      auto& list = gnodes[g];
      auto it = std::find(list.begin(), list.end(), node);
      if (it == list.end()) {
        out.node_group[node] = g;
        list.push_back(node);
        it = list.end() - 1;
      }
      out.local[2 * p + s] = static_cast<std::int32_t>(it - list.begin());
    }
  }
  auto to_csr = [](const std::vector<std::vector<std::int32_t>>& lists) {
    std::vector<std::int32_t> data, off{0};
    for (const auto& l : lists) {
      data.insert(data.end(), l.begin(), l.end());
      off.push_back(static_cast<std::int32_t>(data.size()));
    }
    return graph::AdjacencyList<std::int32_t>(std::move(data), std::move(off));
  };
  out.group_nodes = to_csr(gnodes);
  out.group_points = to_csr(gpoints);
  return out;
}

BondPoints bond_points(const mesh::Mesh& mesh) {
  using mesh::CellType;
  const CellType type = mesh.cell_type();
  if (type != CellType::tri3 && type != CellType::tet4)
    throw InputError(cat("bond points: ", mesh::to_string(type),
                         " bond facets are not supported (tri3 and tet4 are)"));
  const int gdim = type == CellType::tri3 ? 2 : 3;
  if (mesh.gdim() != gdim)
    throw InputError(cat("bond points: a ", mesh::to_string(type), " mesh in ", mesh.gdim(), "D"));
  const int nfn = mesh::num_facet_nodes(type);
  const auto& bonds = mesh.bonds();
  const auto x = mesh.x();

  std::unordered_map<std::int64_t, std::int32_t> index;
  std::vector<std::int32_t> na, nb, iface;
  std::vector<double> length, nsum, best_trib, best_normal;
  std::vector<std::int32_t> facet_points(bonds.size() * static_cast<std::size_t>(nfn));
  const std::int64_t nn = mesh.num_nodes();

  for (std::size_t k = 0; k < bonds.size(); ++k) {
    const mesh::CellFacet fa = bonds.side_a[k];
    const auto cell = mesh.cells().links(fa.cell);
    const auto local = mesh::facet_nodes(type, fa.local);
    std::array<double, 3> n{};
    double measure = 0;
    auto p = [&](int i) { return x.data() + 3 * cell[local[i]]; };
    if (type == CellType::tri3) {
      // Counter-clockwise cell: the interior is left of the edge p0 -> p1,
      // the outward normal (from side a into side b) to its right.
      const double ex = p(1)[0] - p(0)[0], ey = p(1)[1] - p(0)[1];
      measure = std::hypot(ex, ey);
      n = {ey, -ex, 0.0};
    } else {
      // tet4 faces are listed outward by the right-hand rule.
      const double* q0 = p(0);
      const double* q1 = p(1);
      const double* q2 = p(2);
      const double u[3] = {q1[0] - q0[0], q1[1] - q0[1], q1[2] - q0[2]};
      const double v[3] = {q2[0] - q0[0], q2[1] - q0[1], q2[2] - q0[2]};
      n = {u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2], u[0] * v[1] - u[1] * v[0]};
      measure = std::sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]); // twice the area
    }
    if (!(measure > 0.0))
      throw InputError(
          cat("bond facet ", k, " (cell ", fa.cell, ", facet ", int(fa.local), ") is degenerate"));
    for (int i = 0; i < gdim; ++i) n[i] /= measure;
    // Tributary share of each node: half an edge, a third of a face.
    const double trib = type == CellType::tri3 ? 0.5 * measure : measure / 6.0;

    for (int i = 0; i < nfn; ++i) {
      const std::int32_t a = bonds.nodes_a[k * nfn + i], b = bonds.nodes_b[k * nfn + i];
      auto [it, fresh] =
          index.emplace(std::int64_t(a) * nn + b, static_cast<std::int32_t>(na.size()));
      const std::int32_t pt = it->second;
      if (fresh) {
        na.push_back(a);
        nb.push_back(b);
        iface.push_back(bonds.interface_id[k]);
        length.push_back(0.0);
        nsum.insert(nsum.end(), gdim, 0.0);
        best_trib.push_back(0.0);
        best_normal.insert(best_normal.end(), gdim, 0.0);
      }
      length[pt] += trib;
      for (int d = 0; d < gdim; ++d) nsum[gdim * pt + d] += trib * n[d];
      if (trib > best_trib[pt]) {
        best_trib[pt] = trib;
        for (int d = 0; d < gdim; ++d) best_normal[gdim * pt + d] = n[d];
      }
      facet_points[k * nfn + i] = pt;
    }
  }

  // Normalised tributary-weighted mean normal. Facets folding back onto
  // each other (a hairpin) could cancel: then the largest facet's normal.
  std::vector<double> normal(nsum.size());
  for (std::size_t pt = 0; pt < na.size(); ++pt) {
    double s2 = 0;
    for (int d = 0; d < gdim; ++d) s2 += nsum[gdim * pt + d] * nsum[gdim * pt + d];
    const double s = std::sqrt(s2);
    const bool ok = s > 1e-6 * length[pt];
    for (int d = 0; d < gdim; ++d)
      normal[gdim * pt + d] = ok ? nsum[gdim * pt + d] / s : best_normal[gdim * pt + d];
  }
  BondPoints out = make_bond_points(gdim, mesh.num_nodes(), na, nb, std::move(length),
                                    std::move(normal), std::move(iface));
  out.facet_points = std::move(facet_points);
  out.nodes_per_facet = nfn;
  return out;
}

// --- properties ------------------------------------------------------------

PointStrengths assign_strengths(const BondPoints& points,
                                std::span<const std::string> interface_names,
                                const std::map<std::string, InterfaceProperties>& properties,
                                std::uint64_t seed) {
  for (const auto& [name, prop] : properties) {
    if (std::find(interface_names.begin(), interface_names.end(), name) == interface_names.end()) {
      std::string known;
      for (const auto& n : interface_names) known += cat(known.empty() ? "" : ", ", "'", n, "'");
      throw InputError(cat("bond properties for interface '", name,
                           "': the mesh has no such interface (it has ", known, ")"));
    }
    auto bad = [&](const char* what, double v) {
      return InputError(
          cat("bond properties for interface '", name, "': ", what, " = ", v, " is out of range"));
    };
    if (prop.bonded) {
      if (!(prop.sigma_cr > 0.0) || !std::isfinite(prop.sigma_cr))
        throw bad("sigma_cr", prop.sigma_cr);
      if (!(prop.tau_cr > 0.0) || !std::isfinite(prop.tau_cr)) throw bad("tau_cr", prop.tau_cr);
      if (!(prop.fracture_energy > 0.0) || !std::isfinite(prop.fracture_energy))
        throw bad("fracture_energy", prop.fracture_energy);
    }
    if (!(prop.spread_width >= 0.0) || !std::isfinite(prop.spread_width) ||
        (prop.spread == Spread::uniform && !(prop.spread_width < 1.0)))
      throw bad("spread_width", prop.spread_width);
  }

  const std::int32_t np = points.size();
  std::vector<const InterfaceProperties*> by_id(interface_names.size(), nullptr);
  for (std::size_t i = 0; i < interface_names.size(); ++i) {
    auto it = properties.find(interface_names[i]);
    if (it != properties.end()) by_id[i] = &it->second;
  }
  PointStrengths s;
  s.sigma_cr.resize(np);
  s.tau_cr.resize(np);
  s.fracture_energy.resize(np);
  s.bonded.resize(np);
  Random rng(seed);
  for (std::int32_t p = 0; p < np; ++p) {
    const std::int32_t id = points.interface_id[p];
    if (id < 0 || static_cast<std::size_t>(id) >= interface_names.size())
      throw InputError(cat("bond point ", p, ": interface id ", id, " has no name"));
    const InterfaceProperties* prop = by_id[id];
    if (!prop)
      throw InputError(
          cat("interface '", interface_names[id], "' has bond points but no bond properties"));
    const double u1 = rng.uniform(), u2 = rng.uniform();
    double factor = 1.0;
    const double w = prop->spread_width;
    if (prop->spread == Spread::lognormal) {
      // Box-Muller; 1 - u1 lies in (0, 1], so the logarithm is finite.
      const double z = std::sqrt(-2.0 * std::log(1.0 - u1)) * std::cos(2.0 * std::numbers::pi * u2);
      factor = std::exp(w * z - 0.5 * w * w);
    } else if (prop->spread == Spread::uniform) {
      factor = 1.0 + w * (2.0 * u1 - 1.0);
    }
    s.bonded[p] = prop->bonded ? 1 : 0;
    s.sigma_cr[p] = prop->bonded ? factor * prop->sigma_cr : 0.0;
    s.tau_cr[p] = prop->bonded ? factor * prop->tau_cr : 0.0;
    s.fracture_energy[p] = prop->bonded ? factor * prop->fracture_energy : 0.0;
  }
  s.quiet_hold2.assign(static_cast<std::size_t>(np), 0.0);
  for (std::int32_t p = 0; p < np; ++p) {
    if (!s.bonded[p]) continue;
    const double g = s.sigma_cr[p] * points.length[p] * std::min(1.0, s[p].beta());
    s.quiet_hold2[p] = (1.0 - 1e-9) * g * g;
  }
  return s;
}

// --- state -----------------------------------------------------------------

BondHistory::BondHistory(const BondPoints& points, const PointStrengths& strengths)
    : gdim(points.gdim) {
  const std::int32_t np = points.size();
  if (strengths.size() != np)
    throw InputError(cat("bond history: ", strengths.size(), " strengths for ", np, " points"));
  state.resize(np);
  for (std::int32_t p = 0; p < np; ++p)
    state[p] = strengths.bonded[p] ? BondState::intact : BondState::broken;
  f0.assign(static_cast<std::size_t>(np) * gdim, 0.0);
  force0.assign(np, 0.0);
  delta_f.assign(np, 0.0);
  delta_0.assign(np, 0.0);
  delta_m.assign(np, 0.0);
  mix.assign(np, 1.0);
  dissipated.assign(np, 0.0);
}

double BondHistory::damage(std::int32_t p) const {
  switch (state[p]) {
  case BondState::intact:
    return 0.0;
  case BondState::softening:
    return std::clamp((delta_m[p] - delta_0[p]) / (delta_f[p] - delta_0[p]), 0.0, 1.0);
  case BondState::broken:
    return 1.0;
  }
  return 1.0;
}

BondCounts count_states(const BondHistory& h) {
  BondCounts c;
  for (const BondState s : h.state) {
    if (s == BondState::intact)
      ++c.intact;
    else if (s == BondState::softening)
      ++c.softening;
    else
      ++c.broken;
  }
  return c;
}

double total_dissipated(const BondHistory& h) {
  return std::accumulate(h.dissipated.begin(), h.dissipated.end(), 0.0);
}

// --- passes ----------------------------------------------------------------

TieWorkspace::TieWorkspace(const BondPoints& points) {
  std::size_t g = 0;
  for (std::int32_t i = 0; i < points.num_groups(); ++i)
    g = std::max(g, static_cast<std::size_t>(points.group_nodes.num_links(i)));
  parent.resize(g);
  slot.resize(g);
  mass.resize(g);
  force.resize(3 * g);
  rhs.resize(3 * g);
  matrix.resize(g * g);
}

void TieWorkspace::reserve_extra(const BondPoints& points, std::size_t n) {
  while (extra.size() < n) {
    extra.emplace_back(points);
    extra.back().maps = maps;
  }
}

std::size_t TieMaps::bytes() const {
  return offset.capacity() * sizeof(std::int64_t) +
         (h.capacity() + mass.capacity()) * sizeof(double);
}

TieMaps tie_maps(const BondPoints& points, std::span<const double> m) {
  if (m.size() != points.node_group.size())
    throw InputError(
        cat("tie_maps: ", m.size(), " masses for ", points.node_group.size(), " nodes"));
  TieMaps t;
  const std::int32_t ng = points.num_groups();
  t.offset.assign(static_cast<std::size_t>(ng), -1);
  t.mass.assign(static_cast<std::size_t>(ng), 0.0);
  std::vector<double> L, X;
  for (std::int32_t g = 0; g < ng; ++g) {
    const auto nodes = points.group_nodes.links(g);
    const auto pts = points.group_points.links(g);
    for (const std::int32_t node : nodes) t.mass[g] += m[node];
    if (pts.size() < 2) continue; // the two-node formula
    const auto G = static_cast<std::int32_t>(nodes.size()), n = G - 1;
    const double M = t.mass[g];
    // The grounded Laplacian of all points (node 0, the union-find root,
    // grounded) and R: the rows m_i / M - delta_ij of nodes 1..G-1.
    L.assign(static_cast<std::size_t>(n) * n, 0.0);
    for (const std::int32_t p : pts) {
      const std::int32_t sa = points.local[2 * p] - 1, sb = points.local[2 * p + 1] - 1;
      if (sa >= 0) L[sa * n + sa] += 1.0;
      if (sb >= 0) L[sb * n + sb] += 1.0;
      if (sa >= 0 && sb >= 0) {
        L[sa * n + sb] -= 1.0;
        L[sb * n + sa] -= 1.0;
      }
    }
    X.assign(static_cast<std::size_t>(n) * G, 0.0);
    for (std::int32_t i = 0; i < n; ++i)
      for (std::int32_t j = 0; j < G; ++j)
        X[i * G + j] = m[nodes[i + 1]] / M - (j == i + 1 ? 1.0 : 0.0);
    // Cholesky L = C C^T, then X = L^-1 R column by column.
    if (!la::cholesky_lower(L.data(), n))
      throw InputError(cat("tie_maps: tie group ", g, " is not connected by its points"));
    for (std::int32_t c = 0; c < G; ++c) la::cholesky_solve(L.data(), n, X.data() + c, G);
    t.offset[g] = static_cast<std::int64_t>(t.h.size());
    for (const std::int32_t p : pts) {
      const std::int32_t sa = points.local[2 * p] - 1, sb = points.local[2 * p + 1] - 1;
      for (std::int32_t j = 0; j < G; ++j)
        t.h.push_back((sb >= 0 ? X[sb * G + j] : 0.0) - (sa >= 0 ? X[sa * G + j] : 0.0));
    }
  }
  return t;
}

CohesiveWorkspace::CohesiveWorkspace(const BondPoints& points) {
  const std::int32_t np = points.size();
  const auto nn = static_cast<std::int32_t>(points.node_group.size());
  std::vector<std::int32_t> count(static_cast<std::size_t>(nn), 0);
  for (std::int32_t p = 0; p < np; ++p) {
    ++count[points.node_a[p]];
    ++count[points.node_b[p]];
  }
  exclusive.resize(static_cast<std::size_t>(np));
  // Compact index of every node of a point that is not exclusive, in node order.
  std::vector<std::int32_t> index(static_cast<std::size_t>(nn), -1);
  for (std::int32_t p = 0; p < np; ++p) {
    exclusive[p] = count[points.node_a[p]] == 1 && count[points.node_b[p]] == 1;
    if (!exclusive[p]) index[points.node_a[p]] = index[points.node_b[p]] = 0;
  }
  for (std::int32_t n = 0; n < nn; ++n)
    if (index[n] == 0) {
      index[n] = static_cast<std::int32_t>(nodes.size());
      nodes.push_back(n);
    }
  // (A node of an exclusive point has no other point, so every point of a
  // listed node is not exclusive.)
  std::vector<std::int32_t> offsets(nodes.size() + 1, 0);
  for (std::int32_t p = 0; p < np; ++p) {
    if (exclusive[p]) continue;
    ++offsets[index[points.node_a[p]] + 1];
    ++offsets[index[points.node_b[p]] + 1];
  }
  for (std::size_t i = 1; i < offsets.size(); ++i) offsets[i] += offsets[i - 1];
  std::vector<std::int32_t> data(static_cast<std::size_t>(offsets.back()));
  std::vector<std::int32_t> pos(offsets.begin(), offsets.end() - 1);
  for (std::int32_t p = 0; p < np; ++p) { // point order within every node's list
    if (exclusive[p]) continue;
    data[pos[index[points.node_a[p]]]++] = 2 * p;
    data[pos[index[points.node_b[p]]]++] = 2 * p + 1;
  }
  node_points = graph::AdjacencyList<std::int32_t>(std::move(data), std::move(offsets));
  g.assign(static_cast<std::size_t>(np) * points.gdim, 0.0);
  push.assign(static_cast<std::size_t>(np), 0);
}

} // namespace rubble::bonds
