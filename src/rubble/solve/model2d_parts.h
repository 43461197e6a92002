#pragma once
// Thread parts of the 2D FEM-DEM's passes (model2d.cpp, model2d_contact.cpp):
// which nodes and list entries a thread of a step's parallel regions owns.

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <span>
#include <utility>

namespace rubble::solve::detail {

// The part of a node list sorted by node id (a list of the node loops)
// whose nodes have ids in [first, last): a thread's own nodes (owned_nodes),
// so that every node loop gives a node to the same thread and the node
// arrays' cache lines stay with one processor from pass to pass.
inline std::pair<std::int64_t, std::int64_t> entries_in(const std::int32_t* list, std::int64_t n,
                                                        std::int64_t first, std::int64_t last) {
  const std::int32_t* lo = std::lower_bound(list, list + n, first);
  const std::int32_t* hi = std::lower_bound(lo, list + n, last);
  return {lo - list, hi - list};
}

// The node ids [first, last) thread t of a team of `team` owns: the model's
// split when the team has the threads asked for, else equal ranges of nn.
inline std::pair<std::int64_t, std::int64_t>
owned_nodes(std::span<const std::int32_t> split, int threads, int t, int team, std::int64_t nn) {
  if (team == threads) return {split[t], split[t + 1]};
  return {nn * t / team, nn * (t + 1) / team};
}

// The thread of a team of `team` that owns node `node` (owned_nodes).
inline int owner_of(std::span<const std::int32_t> split, int threads, int team, std::int64_t nn,
                    std::int64_t node) {
  for (int u = 0; u + 1 < team; ++u)
    if (node < owned_nodes(split, threads, u, team, nn).second) return u;
  return team - 1;
}

// The shares of a work of `total` cost units that end every thread's part
// at once, when thread t starts it `start[t]` seconds after the others'
// clock zero and does speed[t] units per second (each > 0): share_t =
// speed_t (T - start_t) / total, T such that the shares sum to 1. A
// thread that starts at or after T gets none, and T is drawn again for
// the others. share: one entry per thread (written).
inline void barrier_shares(std::span<const double> speed, std::span<const double> start,
                           double total, std::span<double> share) {
  std::fill(share.begin(), share.end(), 1.0); // (> 0: still in)
  for (bool again = true; again;) {
    double s = 0, sa = 0;
    for (std::size_t u = 0; u < share.size(); ++u)
      if (share[u] > 0) s += speed[u], sa += speed[u] * start[u];
    const double end = (total + sa) / s;
    again = false;
    for (std::size_t u = 0; u < share.size(); ++u) {
      if (share[u] <= 0) continue;
      share[u] = speed[u] * (end - start[u]) / total;
      if (share[u] <= 0) share[u] = 0, again = true;
    }
  }
}

// Number of blocks of b entries that hold n entries.
inline std::size_t blocks(std::size_t n, std::size_t b) {
  return (n + b - 1) / b;
}

} // namespace rubble::solve::detail
