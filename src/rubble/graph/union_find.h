#pragma once
// Union-find on a parent array (parent[i] == i at a root), with path
// halving. unite keeps the smaller index as the root, so that a component's
// root is its first entry: the tie groups' components (bonds/) and the
// sleeping clusters (solve/) rely on that.
#include <cstdint>
#include <vector>

namespace rubble::graph {

inline std::int32_t find_root(std::int32_t* parent, std::int32_t i) {
  while (parent[i] != i) {
    parent[i] = parent[parent[i]];
    i = parent[i];
  }
  return i;
}

inline void unite(std::int32_t* parent, std::int32_t i, std::int32_t j) {
  i = find_root(parent, i);
  j = find_root(parent, j);
  if (i < j)
    parent[j] = i;
  else if (j < i)
    parent[i] = j;
}

inline std::int32_t find_root(std::vector<std::int32_t>& parent, std::int32_t i) {
  return find_root(parent.data(), i);
}

inline void unite(std::vector<std::int32_t>& parent, std::int32_t i, std::int32_t j) {
  unite(parent.data(), i, j);
}

} // namespace rubble::graph
