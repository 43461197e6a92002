#pragma once
// Shared by the 2D FEM-DEM's files (model2d*.cpp): which nodes and list
// entries a thread of a step's parallel regions owns, and the small
// geometric and list helpers of the set-up.

#include "rubble/graph/AdjacencyList.h"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <span>
#include <utility>
#include <vector>

namespace rubble::solve::detail {

inline constexpr double inf = std::numeric_limits<double>::infinity();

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

// Number of blocks of b entries that hold n entries.
inline std::size_t blocks(std::size_t n, std::size_t b) {
  return (n + b - 1) / b;
}

// Smallest altitude of a triangle: twice its area over its longest edge.
inline double min_altitude(const double* a, const double* b, const double* c) {
  const double area2 = std::abs((b[0] - a[0]) * (c[1] - a[1]) - (c[0] - a[0]) * (b[1] - a[1]));
  const double l =
      std::max({std::hypot(b[0] - a[0], b[1] - a[1]), std::hypot(c[0] - b[0], c[1] - b[1]),
                std::hypot(a[0] - c[0], a[1] - c[1])});
  return l > 0 ? area2 / l : 0.0;
}

// Node -> slots 3 i + a of a list of node triples (tri[3 i + a] the a-th node
// of entry i), each node's slots in increasing order.
inline graph::AdjacencyList<std::int32_t> node_slots(std::span<const std::int32_t> tri,
                                                     std::int32_t nn) {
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

} // namespace rubble::solve::detail
