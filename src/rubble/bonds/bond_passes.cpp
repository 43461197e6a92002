// The freeze bonds' passes (bond_points.h): the tie groups of intact
// points, the release of failed points (Eq. 3.6-3.7), the cohesive
// softening (Eq. 3.8-3.12), their energies and the facets' states. The
// points, strengths, histories and workspaces they act on are built in
// bond_points.cpp.
#include "rubble/bonds/bond_points.h"
#include "rubble/common/parallel.h"
#include "rubble/graph/union_find.h"
#include "rubble/la/small_spd.h"

#include "rubble/common/error.h"
#include "rubble/common/format.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>

namespace rubble::bonds {

using graph::find_root;
using graph::unite;

namespace {

/// A group of more than two nodes or points: components by union-find,
/// then the least-norm pair forces from the grounded Laplacian of the
/// intact points (block diagonal over the components; Cholesky keeps the
/// blocks apart).
template <int D, bool Ranged>
void tie_group_general(const BondPoints& points, std::span<const BondState> state,
                       std::span<const double> m, std::span<const double> f, std::span<double> a,
                       std::span<double> hold, TieWorkspace& ws,
                       std::span<const std::int32_t> nodes, std::span<const std::int32_t> pts,
                       NodeRange own) {
  const std::int32_t G = static_cast<std::int32_t>(nodes.size());
  std::int32_t* parent = ws.parent.data();
  for (std::int32_t i = 0; i < G; ++i) parent[i] = i;
  for (const std::int32_t p : pts)
    if (state[p] == BondState::intact) unite(parent, points.local[2 * p], points.local[2 * p + 1]);

  double* mass = ws.mass.data();
  double* force = ws.force.data();
  for (std::int32_t i = 0; i < G; ++i) {
    mass[i] = 0.0;
    for (int d = 0; d < D; ++d) force[D * i + d] = 0.0;
  }
  for (std::int32_t i = 0; i < G; ++i) {
    const std::int32_t r = find_root(parent, i);
    mass[r] += m[nodes[i]];
    for (int d = 0; d < D; ++d) force[D * r + d] += f[D * nodes[i] + d];
  }
  // Accelerations; unknowns are the non-root nodes of each component.
  std::int32_t* slot = ws.slot.data();
  std::int32_t n = 0;
  double* rhs = ws.rhs.data();
  for (std::int32_t i = 0; i < G; ++i) {
    const std::int32_t r = find_root(parent, i);
    const std::int32_t node = nodes[i];
    slot[i] = r == i ? -1 : n++;
    for (int d = 0; d < D; ++d) {
      const double ac = force[D * r + d] / mass[r];
      if (!Ranged || own.has(node)) a[D * node + d] = ac;
      if (slot[i] >= 0) rhs[D * slot[i] + d] = m[node] * ac - f[D * node + d];
    }
  }
  if (n == 0) {
    for (const std::int32_t p : pts)
      for (int d = 0; d < D; ++d) hold[D * p + d] = 0.0;
    return;
  }
  double* L = ws.matrix.data();
  std::fill(L, L + static_cast<std::size_t>(n) * n, 0.0);
  for (const std::int32_t p : pts) {
    if (state[p] != BondState::intact) continue;
    const std::int32_t sa = slot[points.local[2 * p]], sb = slot[points.local[2 * p + 1]];
    if (sa >= 0) L[sa * n + sa] += 1.0;
    if (sb >= 0) L[sb * n + sb] += 1.0;
    if (sa >= 0 && sb >= 0) {
      L[sa * n + sb] -= 1.0;
      L[sb * n + sa] -= 1.0;
    }
  }
  // Cholesky L = C C^T in the lower triangle (SPD: a connected graph with
  // one node grounded per component), then each dimension's solve. A
  // pivot that is not positive cannot occur; were it to, the holding
  // forces would be NaN, as the square root would make them.
  if (la::cholesky_lower(L, n))
    for (int d = 0; d < D; ++d) la::cholesky_solve(L, n, rhs + d, D);
  else
    std::fill(rhs, rhs + static_cast<std::ptrdiff_t>(D) * n,
              std::numeric_limits<double>::quiet_NaN());
  for (const std::int32_t p : pts) {
    const std::int32_t sa = slot[points.local[2 * p]], sb = slot[points.local[2 * p + 1]];
    const bool intact = state[p] == BondState::intact;
    for (int d = 0; d < D; ++d) {
      const double pa = sa >= 0 ? rhs[D * sa + d] : 0.0;
      const double pb = sb >= 0 ? rhs[D * sb + d] : 0.0;
      hold[D * p + d] = intact ? pb - pa : 0.0;
    }
  }
}

/// Tie group g: writes a of its nodes in own and hold of its points only.
template <int D, bool Ranged = false>
inline void tie_group(const BondPoints& points, std::span<const BondState> state,
                      std::span<const double> m, std::span<const double> f, std::span<double> a,
                      std::span<double> hold, TieWorkspace& ws, std::int32_t g,
                      NodeRange own = {}) {
  const auto pts = points.group_points.links(g);
  if (pts.size() == 1) {
    // The common case: two nodes, one point.
    const std::int32_t p = pts[0];
    const std::int32_t ia = points.node_a[p], ib = points.node_b[p];
    if (state[p] == BondState::intact) {
      const double inv_m = 1.0 / (m[ia] + m[ib]);
      const bool wa = !Ranged || own.has(ia), wb = !Ranged || own.has(ib);
      for (int d = 0; d < D; ++d) {
        const double ac = (f[D * ia + d] + f[D * ib + d]) * inv_m;
        if (wa) a[D * ia + d] = ac;
        if (wb) a[D * ib + d] = ac;
        hold[D * p + d] = m[ib] * ac - f[D * ib + d];
      }
    } else {
      for (int d = 0; d < D; ++d) {
        if (!Ranged || own.has(ia)) a[D * ia + d] = f[D * ia + d] / m[ia];
        if (!Ranged || own.has(ib)) a[D * ib + d] = f[D * ib + d] / m[ib];
        hold[D * p + d] = 0.0;
      }
    }
    return;
  }
  const auto nodes = points.group_nodes.links(g);
  if (ws.maps && ws.maps->offset[g] >= 0 &&
      std::all_of(pts.begin(), pts.end(),
                  [&](std::int32_t p) { return state[p] == BondState::intact; })) {
    // All intact: one component, the precomputed map (TieMaps).
    const double* H = ws.maps->h.data() + ws.maps->offset[g];
    const double M = ws.maps->mass[g];
    const auto G = nodes.size();
    double F[D] = {};
    for (const std::int32_t n : nodes)
      for (int d = 0; d < D; ++d) F[d] += f[D * n + d];
    for (int d = 0; d < D; ++d) {
      const double ac = F[d] / M;
      for (const std::int32_t n : nodes)
        if (!Ranged || own.has(n)) a[D * n + d] = ac;
    }
    for (const std::int32_t p : pts) {
      double g_p[D] = {};
      for (std::size_t i = 0; i < G; ++i)
        for (int d = 0; d < D; ++d) g_p[d] += H[i] * f[D * nodes[i] + d];
      for (int d = 0; d < D; ++d) hold[D * p + d] = g_p[d];
      H += G;
    }
    return;
  }
  tie_group_general<D, Ranged>(points, state, m, f, a, hold, ws, nodes, pts, own);
}

template <int D>
void tie_pass_impl(const BondPoints& points, std::span<const BondState> state,
                   std::span<const double> m, std::span<const double> f, std::span<double> a,
                   std::span<double> hold, TieWorkspace& ws, int threads) {
  const std::int32_t ng = points.num_groups();
  if (threads <= 1) {
    for (std::int32_t g = 0; g < ng; ++g) tie_group<D>(points, state, m, f, a, hold, ws, g);
    return;
  }
  // Groups are independent (disjoint nodes and points); a general group
  // uses its thread's scratch.
  ws.reserve_extra(points, static_cast<std::size_t>(threads - 1));
  par::region(threads, [&](int t, int) {
    TieWorkspace& w = t == 0 ? ws : ws.extra[static_cast<std::size_t>(t - 1)];
    par::for_static(ng, [&](std::int64_t g) {
      tie_group<D>(points, state, m, f, a, hold, w, static_cast<std::int32_t>(g));
    });
  });
}

template <int D>
Vec<D> load(std::span<const double> v, std::int32_t i) {
  Vec<D> r;
  for (int d = 0; d < D; ++d) r[d] = v[D * i + d];
  return r;
}

/// Eq. 3.6-3.7's effective traction t_e of point p under the holding force
/// g (compared with sigma_cr by the failure check).
template <int D>
inline double point_traction(const BondPoints& points, const PointStrengths& strengths,
                             const LawParameters& law, const Vec<D>& g, std::int32_t p) {
  const double mu = strengths.friction.empty() ? law.friction : strengths.friction[p];
  return hold_effective_traction<D>(g, load<D>(points.normal, p), points.length[p],
                                    strengths[p].beta(), mu);
}

/// The failure check of intact point p and its release: reads hold and the
/// history of p only, writes the history of p only. True when released.
template <int D>
inline bool release_point(const BondPoints& points, const PointStrengths& strengths,
                          const LawParameters& law, std::span<const double> hold,
                          std::span<const double> m, double dt, BondHistory& h, std::int32_t p) {
  if (h.state[p] != BondState::intact) return false;
  const Vec<D> g = load<D>(hold, p);
  const bool locked = !h.locked.empty();
  Vec<D> change = g;
  if (locked)
    for (int d = 0; d < D; ++d) change[d] -= h.locked[D * p + d];
  if (!strengths.quiet_hold2.empty()) {
    double c2 = 0.0;
    for (int d = 0; d < D; ++d) c2 += change[d] * change[d];
    if (c2 < strengths.quiet_hold2[p]) return false;
  }
  const Vec<D> n = load<D>(points.normal, p);
  const Strength s = strengths[p];
  const double l = points.length[p];
  const double te = point_traction<D>(points, strengths, law, change, p);
  if (!(te >= s.sigma_cr)) return false;
  const double k_max = dt > 0.0 ? max_stiffness(m[points.node_a[p]], m[points.node_b[p]], dt)
                                : std::numeric_limits<double>::infinity();
  // Frozen at rest: the point softens from the whole force it holds (t_e =
  // sigma_cr: no scaling), the locked-in part with it; under a compression
  // without shear (nothing of it to soften) from the change, as unlocked.
  CohesiveState<D> c = release<D>(g, n, l, locked ? s.sigma_cr : te, s, law, k_max);
  if (locked && !(c.force0 > 0.0)) c = release<D>(change, n, l, te, s, law, k_max);
  h.state[p] = BondState::softening;
  for (int d = 0; d < D; ++d) h.f0[D * p + d] = c.f0[d];
  h.force0[p] = c.force0;
  h.delta_f[p] = c.delta_f;
  h.delta_0[p] = c.delta_0;
  h.delta_m[p] = c.delta_m;
  h.mix[p] = c.mix;
  h.dissipated[p] = c.dissipated;
  return true;
}

template <int D>
std::int32_t release_impl(const BondPoints& points, const PointStrengths& strengths,
                          const LawParameters& law, std::span<const double> hold,
                          std::span<const double> m, double dt, BondHistory& h, int threads) {
  const std::int32_t np = points.size();
  if (threads <= 1) {
    std::int32_t released = 0;
    for (std::int32_t p = 0; p < np; ++p)
      released += release_point<D>(points, strengths, law, hold, m, dt, h, p);
    return released;
  }
  // Points are independent (see bond_points.h): the same releases in any
  // order; an integer count.
  par::Count count;
  par::region(threads, [&](int, int) {
    std::int32_t mine = 0;
    par::for_static(np, [&](std::int64_t p) {
      mine +=
          release_point<D>(points, strengths, law, hold, m, dt, h, static_cast<std::int32_t>(p));
    });
    count.add(mine);
  });
  return static_cast<std::int32_t>(count.value());
}

template <int D>
CohesiveState<D> gather_state(const BondHistory& h, std::int32_t p) {
  CohesiveState<D> c;
  for (int d = 0; d < D; ++d) c.f0[d] = h.f0[D * p + d];
  c.force0 = h.force0[p];
  c.delta_f = h.delta_f[p];
  c.delta_0 = h.delta_0[p];
  c.delta_m = h.delta_m[p];
  c.mix = h.mix[p];
  c.dissipated = h.dissipated[p];
  return c;
}

/// The cohesive force g on node_b of softening point p and the point's
/// next state c (the history not written). False when the point broke.
template <int D>
[[gnu::always_inline]] inline bool
cohesive_eval(const BondPoints& points, const PointStrengths& strengths, const LawParameters& law,
              std::span<const double> x, const BondHistory& h, std::int32_t p, Vec<D>& g,
              CohesiveState<D>& c) {
  const std::int32_t ia = points.node_a[p], ib = points.node_b[p];
  Vec<D> delta;
  for (int d = 0; d < D; ++d) delta[d] = x[D * ib + d] - x[D * ia + d];
  const Vec<D> n = load<D>(points.normal, p);
  c = gather_state<D>(h, p);
  return cohesive_force<D>(delta, n, strengths.tau_cr[p] / strengths.sigma_cr[p], law, c, g);
}

/// The cohesive force g on node_b of softening point p (updates the
/// history of p only). False when the point broke (no force).
template <int D>
[[gnu::always_inline]] inline bool
cohesive_point(const BondPoints& points, const PointStrengths& strengths, const LawParameters& law,
               std::span<const double> x, BondHistory& h, std::int32_t p, Vec<D>& g) {
  CohesiveState<D> c;
  const bool alive = cohesive_eval<D>(points, strengths, law, x, h, p, g, c);
  h.delta_m[p] = c.delta_m;
  h.mix[p] = c.mix;
  h.dissipated[p] = c.dissipated;
  if (!alive) h.state[p] = BondState::broken;
  return alive;
}

template <int D>
std::int32_t cohesive_impl(const BondPoints& points, const PointStrengths& strengths,
                           const LawParameters& law, std::span<const double> x, BondHistory& h,
                           std::span<double> f) {
  std::int32_t broke = 0;
  const std::int32_t np = points.size();
  for (std::int32_t p = 0; p < np; ++p) {
    if (h.state[p] != BondState::softening) continue;
    Vec<D> g;
    if (!cohesive_point<D>(points, strengths, law, x, h, p, g)) {
      ++broke;
      continue;
    }
    const std::int32_t ia = points.node_a[p], ib = points.node_b[p];
    for (int d = 0; d < D; ++d) {
      f[D * ib + d] += g[d];
      f[D * ia + d] -= g[d];
    }
  }
  return broke;
}

// Threaded: exclusive points add their force at once; the others' forces
// go into ws.g and are gathered per node in point order (the serial pass's
// additions to that node, in its order).
template <int D>
std::int32_t cohesive_threaded(const BondPoints& points, const PointStrengths& strengths,
                               const LawParameters& law, std::span<const double> x, BondHistory& h,
                               std::span<double> f, CohesiveWorkspace& ws, int threads) {
  const std::int32_t np = points.size();
  const auto nn = static_cast<std::int32_t>(ws.nodes.size());
  double* gbuf = ws.g.data();
  std::uint8_t* push = ws.push.data();
  const std::uint8_t* exclusive = ws.exclusive.data();
  const std::int32_t* nodes = ws.nodes.data();
  const auto& np_list = ws.node_points;
  par::Count count;
  par::region(threads, [&](int, int) {
    std::int32_t broke = 0;
    par::for_static(np, [&](std::int64_t pp) {
      const auto p = static_cast<std::int32_t>(pp);
      push[p] = 0;
      if (h.state[p] != BondState::softening) return;
      Vec<D> g;
      if (!cohesive_point<D>(points, strengths, law, x, h, p, g)) {
        ++broke;
        return;
      }
      if (exclusive[p]) {
        const std::int32_t ia = points.node_a[p], ib = points.node_b[p];
        for (int d = 0; d < D; ++d) {
          f[D * ib + d] += g[d];
          f[D * ia + d] -= g[d];
        }
        return;
      }
      for (int d = 0; d < D; ++d) gbuf[D * p + d] = g[d];
      push[p] = 1;
    });
    // (the loop's barrier: every point's force is in the buffer)
    par::for_static(nn, [&](std::int64_t ii) {
      const auto i = static_cast<std::int32_t>(ii);
      const std::int32_t node = nodes[i];
      for (const std::int32_t e : np_list.links(i)) {
        const std::int32_t p = e >> 1;
        if (!push[p]) continue;
        if (e & 1)
          for (int d = 0; d < D; ++d) f[D * node + d] += gbuf[D * p + d];
        else
          for (int d = 0; d < D; ++d) f[D * node + d] -= gbuf[D * p + d];
      }
    });
    count.add(broke);
  });
  return static_cast<std::int32_t>(count.value());
}

template <int D>
double stored_impl(const BondPoints& points, const PointStrengths& strengths,
                   const LawParameters& law, std::span<const double> x, const BondHistory& h) {
  double e = 0;
  for (std::int32_t p = 0; p < points.size(); ++p) {
    if (h.state[p] != BondState::softening) continue;
    const std::int32_t ia = points.node_a[p], ib = points.node_b[p];
    Vec<D> delta;
    for (int d = 0; d < D; ++d) delta[d] = x[D * ib + d] - x[D * ia + d];
    e += cohesive_stored_energy<D>(delta, load<D>(points.normal, p),
                                   strengths.tau_cr[p] / strengths.sigma_cr[p], law.law,
                                   gather_state<D>(h, p));
  }
  return e;
}

template <int D>
double release_energy_impl(const BondPoints& points, const PointStrengths& strengths,
                           const LawParameters& law, const BondHistory& h) {
  double e = 0;
  for (std::int32_t p = 0; p < points.size(); ++p) {
    // Broken points of unbonded interfaces were never released (F0 = 0).
    if (h.state[p] == BondState::intact || !(h.force0[p] > 0.0)) continue;
    e += release_energy<D>(load<D>(points.normal, p), strengths.tau_cr[p] / strengths.sigma_cr[p],
                           law.law, gather_state<D>(h, p));
  }
  return e;
}

void check_sizes(const BondPoints& points, std::size_t nodes_values, std::size_t values_per_node,
                 const char* what) {
  if (nodes_values % values_per_node != 0 ||
      points.node_group.size() > nodes_values / values_per_node)
    throw std::invalid_argument(cat(what, ": array of ", nodes_values, " values is too short for ",
                                    points.node_group.size(), " nodes"));
}

} // namespace

void tie_pass(const BondPoints& points, std::span<const BondState> state, std::span<const double> m,
              std::span<const double> f, std::span<double> a, std::span<double> hold,
              TieWorkspace& ws, int threads) {
  const std::size_t D = static_cast<std::size_t>(points.gdim);
  check_sizes(points, m.size(), 1, "tie_pass (m)");
  check_sizes(points, f.size(), D, "tie_pass (f)");
  check_sizes(points, a.size(), D, "tie_pass (a)");
  if (state.size() != static_cast<std::size_t>(points.size()) ||
      hold.size() != D * static_cast<std::size_t>(points.size()))
    throw std::invalid_argument("tie_pass: state or hold does not match the points");
  if (points.gdim == 2)
    tie_pass_impl<2>(points, state, m, f, a, hold, ws, threads);
  else
    tie_pass_impl<3>(points, state, m, f, a, hold, ws, threads);
}

std::int32_t tie_and_release(const BondPoints& points, const PointStrengths& strengths,
                             const LawParameters& law, std::span<const double> m,
                             std::span<const double> f, std::span<double> a, std::span<double> hold,
                             double dt, bool release, BondHistory& h, TieWorkspace& ws,
                             std::span<const std::int32_t> groups) {
  std::int32_t released = 0;
  auto run = [&]<int D>() {
    for (const std::int32_t g : groups) {
      tie_group<D>(points, h.state, m, f, a, hold, ws, g);
      if (release)
        for (const std::int32_t p : points.group_points.links(g))
          released += release_point<D>(points, strengths, law, hold, m, dt, h, p);
    }
  };
  if (points.gdim == 2)
    run.template operator()<2>();
  else
    run.template operator()<3>();
  return released;
}

std::int32_t cohesive_part(const BondPoints& points, const PointStrengths& strengths,
                           const LawParameters& law, std::span<const double> x, BondHistory& h,
                           std::span<double> f, std::span<const std::int32_t> pts,
                           std::span<const std::uint8_t> role, NodeRange own,
                           std::vector<CohesiveDeferred>& deferred) {
  std::int32_t broke = 0;
  auto run = [&]<int D>() {
    for (std::size_t i = 0; i < pts.size(); ++i) {
      const std::int32_t p = pts[i];
      if (h.state[p] != BondState::softening) continue;
      Vec<D> g;
      CohesiveState<D> c;
      const bool alive = cohesive_eval<D>(points, strengths, law, x, h, p, g, c);
      if (role[i] == cohesive_own) {
        h.delta_m[p] = c.delta_m;
        h.mix[p] = c.mix;
        h.dissipated[p] = c.dissipated;
        if (!alive) h.state[p] = BondState::broken;
      } else if (role[i] == cohesive_first) {
        deferred.push_back({p, c.delta_m, c.mix, c.dissipated, alive});
      }
      if (!alive) {
        broke += role[i] != cohesive_other;
        continue;
      }
      // In the serial pass's order: node b, then node a.
      const std::int32_t ia = points.node_a[p], ib = points.node_b[p];
      if (own.has(ib))
        for (int d = 0; d < D; ++d) f[D * ib + d] += g[d];
      if (own.has(ia))
        for (int d = 0; d < D; ++d) f[D * ia + d] -= g[d];
    }
  };
  if (points.gdim == 2)
    run.template operator()<2>();
  else
    run.template operator()<3>();
  return broke;
}

void apply_deferred(BondHistory& h, std::span<const CohesiveDeferred> deferred) {
  for (const auto& d : deferred) {
    h.delta_m[d.p] = d.delta_m;
    h.mix[d.p] = d.mix;
    h.dissipated[d.p] = d.dissipated;
    if (!d.alive) h.state[d.p] = BondState::broken;
  }
}

void tie_owned(const BondPoints& points, std::span<const BondState> state,
               std::span<const double> m, std::span<const double> f, std::span<double> a,
               std::span<double> hold, TieWorkspace& ws, std::span<const std::int32_t> groups,
               NodeRange own) {
  if (points.gdim == 2)
    for (const std::int32_t g : groups)
      tie_group<2, true>(points, state, m, f, a, hold, ws, g, own);
  else
    for (const std::int32_t g : groups)
      tie_group<3, true>(points, state, m, f, a, hold, ws, g, own);
}

std::int32_t release_groups(const BondPoints& points, const PointStrengths& strengths,
                            const LawParameters& law, std::span<const double> hold,
                            std::span<const double> m, double dt, BondHistory& h,
                            std::span<const std::int32_t> groups) {
  std::int32_t released = 0;
  for (const std::int32_t g : groups)
    for (const std::int32_t p : points.group_points.links(g))
      released += points.gdim == 2 ? release_point<2>(points, strengths, law, hold, m, dt, h, p)
                                   : release_point<3>(points, strengths, law, hold, m, dt, h, p);
  return released;
}

void validate(const LawParameters& law) {
  if (!(law.friction >= 0.0) || !std::isfinite(law.friction))
    throw InputError(cat("bond law: friction ", law.friction, " must be >= 0"));
  if (!(law.shift_fraction > 0.0 && law.shift_fraction <= 0.5))
    throw InputError(cat("bond law: shift_fraction ", law.shift_fraction, " must be in (0, 0.5]"));
}

std::int32_t overstressed_points(const BondPoints& points, const PointStrengths& strengths,
                                 const LawParameters& law, std::span<const double> hold,
                                 const BondHistory& h) {
  if (hold.size() != static_cast<std::size_t>(points.gdim) * points.size() ||
      h.size() != points.size())
    throw std::invalid_argument("overstressed_points: hold or history does not match the points");
  std::int32_t over = 0;
  for (std::int32_t p = 0; p < points.size(); ++p) {
    if (h.state[p] != BondState::intact) continue;
    const double te = points.gdim == 2
                          ? point_traction<2>(points, strengths, law, load<2>(hold, p), p)
                          : point_traction<3>(points, strengths, law, load<3>(hold, p), p);
    over += te >= strengths[p].sigma_cr;
  }
  return over;
}

std::int32_t release_failed(const BondPoints& points, const PointStrengths& strengths,
                            const LawParameters& law, std::span<const double> hold,
                            std::span<const double> m, double dt, BondHistory& h, int threads) {
  validate(law);
  check_sizes(points, m.size(), 1, "release_failed (m)");
  if (hold.size() != static_cast<std::size_t>(points.gdim) * points.size() ||
      h.size() != points.size())
    throw std::invalid_argument("release_failed: hold or history does not match the points");
  if (points.gdim == 2) return release_impl<2>(points, strengths, law, hold, m, dt, h, threads);
  return release_impl<3>(points, strengths, law, hold, m, dt, h, threads);
}

std::int32_t cohesive_pass(const BondPoints& points, const PointStrengths& strengths,
                           const LawParameters& law, std::span<const double> x, BondHistory& h,
                           std::span<double> f) {
  const std::size_t D = static_cast<std::size_t>(points.gdim);
  check_sizes(points, x.size(), D, "cohesive_pass (x)");
  check_sizes(points, f.size(), D, "cohesive_pass (f)");
  if (points.gdim == 2) return cohesive_impl<2>(points, strengths, law, x, h, f);
  return cohesive_impl<3>(points, strengths, law, x, h, f);
}

std::int32_t cohesive_pass(const BondPoints& points, const PointStrengths& strengths,
                           const LawParameters& law, std::span<const double> x, BondHistory& h,
                           std::span<double> f, CohesiveWorkspace& ws, int threads) {
  if (threads <= 1) return cohesive_pass(points, strengths, law, x, h, f);
  const std::size_t D = static_cast<std::size_t>(points.gdim);
  check_sizes(points, x.size(), D, "cohesive_pass (x)");
  check_sizes(points, f.size(), D, "cohesive_pass (f)");
  if (ws.push.size() != static_cast<std::size_t>(points.size()) ||
      ws.exclusive.size() != static_cast<std::size_t>(points.size()) ||
      ws.g.size() != D * static_cast<std::size_t>(points.size()))
    throw std::invalid_argument("cohesive_pass: the workspace does not match the points");
  if (points.gdim == 2) return cohesive_threaded<2>(points, strengths, law, x, h, f, ws, threads);
  return cohesive_threaded<3>(points, strengths, law, x, h, f, ws, threads);
}

double stored_energy(const BondPoints& points, const PointStrengths& strengths,
                     const LawParameters& law, std::span<const double> x, const BondHistory& h) {
  check_sizes(points, x.size(), static_cast<std::size_t>(points.gdim), "stored_energy (x)");
  if (points.gdim == 2) return stored_impl<2>(points, strengths, law, x, h);
  return stored_impl<3>(points, strengths, law, x, h);
}

double total_release_energy(const BondPoints& points, const PointStrengths& strengths,
                            const LawParameters& law, const BondHistory& h) {
  if (points.gdim == 2) return release_energy_impl<2>(points, strengths, law, h);
  return release_energy_impl<3>(points, strengths, law, h);
}

void facet_states(const BondPoints& points, const BondHistory& h, std::span<std::int32_t> state,
                  std::span<double> damage) {
  const int n = points.nodes_per_facet;
  if (n == 0) throw std::invalid_argument("facet_states: points without facets");
  const std::size_t nf = points.facet_points.size() / static_cast<std::size_t>(n);
  if (state.size() != nf || damage.size() != nf)
    throw std::invalid_argument("facet_states: output size does not match the bond facets");
  for (std::size_t k = 0; k < nf; ++k) {
    int intact = 0, broken = 0;
    double sum = 0;
    for (int i = 0; i < n; ++i) {
      const std::int32_t p = points.facet_points[k * n + i];
      intact += h.state[p] == BondState::intact;
      broken += h.state[p] == BondState::broken;
      sum += h.damage(p);
    }
    state[k] = intact == n ? 0 : (broken == n ? 2 : 1);
    damage[k] = sum / n;
  }
}

} // namespace rubble::bonds
