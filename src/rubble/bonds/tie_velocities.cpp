// Velocities consistent with the ties (bond_points.h, merge_tied_velocities).
#include "rubble/bonds/bond_points.h"
#include "rubble/common/error.h"
#include "rubble/common/format.h"
#include "rubble/graph/union_find.h"

namespace rubble::bonds {

namespace {

template <int D>
bool same_velocity(std::span<const double> v, std::int32_t i, std::int32_t j) {
  for (int d = 0; d < D; ++d)
    if (v[D * i + d] != v[D * j + d]) return false;
  return true;
}

template <int D>
TieMerge merge_impl(const BondPoints& points, std::span<const BondState> state,
                    std::span<const double> m, std::span<double> v, TieWorkspace& ws) {
  TieMerge out;
  const auto kinetic = [&](std::int32_t n) {
    double s = 0.0;
    for (int d = 0; d < D; ++d) s += v[D * n + d] * v[D * n + d];
    return 0.5 * m[n] * s;
  };
  for (std::int32_t g = 0; g < points.num_groups(); ++g) {
    const auto nodes = points.group_nodes.links(g);
    const auto pts = points.group_points.links(g);
    const auto G = static_cast<std::int32_t>(nodes.size());
    std::int32_t* parent = ws.parent.data();
    for (std::int32_t i = 0; i < G; ++i) parent[i] = i;
    for (const std::int32_t p : pts)
      if (state[p] == BondState::intact)
        graph::unite(parent, points.local[2 * p], points.local[2 * p + 1]);
    // slot: 1 at a root whose component's nodes move apart.
    std::int32_t* differs = ws.slot.data();
    double* mass = ws.mass.data();
    double* momentum = ws.force.data();
    for (std::int32_t i = 0; i < G; ++i) {
      differs[i] = 0;
      mass[i] = 0.0;
      for (int d = 0; d < D; ++d) momentum[D * i + d] = 0.0;
    }
    bool any = false;
    for (std::int32_t i = 0; i < G; ++i) {
      const std::int32_t r = graph::find_root(parent, i);
      mass[r] += m[nodes[i]];
      for (int d = 0; d < D; ++d) momentum[D * r + d] += m[nodes[i]] * v[D * nodes[i] + d];
      if (!same_velocity<D>(v, nodes[i], nodes[r])) {
        differs[r] = 1;
        any = true;
      }
    }
    if (!any) continue;
    for (std::int32_t i = 0; i < G; ++i)
      if (parent[i] == i && differs[i]) ++out.components;
    for (std::int32_t i = 0; i < G; ++i) {
      const std::int32_t r = graph::find_root(parent, i);
      if (!differs[r]) continue;
      const std::int32_t n = nodes[i];
      out.kinetic_energy -= kinetic(n);
      for (int d = 0; d < D; ++d) v[D * n + d] = momentum[D * r + d] / mass[r];
      out.kinetic_energy += kinetic(n);
    }
  }
  out.kinetic_energy = -out.kinetic_energy; // removed: before - after
  return out;
}

} // namespace

TieMerge merge_tied_velocities(const BondPoints& points, std::span<const BondState> state,
                               std::span<const double> m, std::span<double> v, TieWorkspace& ws) {
  const auto nn = points.node_group.size();
  if (state.size() != static_cast<std::size_t>(points.size()) || m.size() != nn ||
      v.size() != static_cast<std::size_t>(points.gdim) * nn)
    throw InputError(cat("merge_tied_velocities: ", state.size(), " states, ", m.size(),
                         " masses and ", v.size(), " velocity components for ", points.size(),
                         " points and ", nn, " nodes"));
  return points.gdim == 3 ? merge_impl<3>(points, state, m, v, ws)
                          : merge_impl<2>(points, state, m, v, ws);
}

} // namespace rubble::bonds
