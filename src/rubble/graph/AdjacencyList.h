#pragma once
// Compressed sparse row adjacency: links(i) is the list of entities that
// entity i connects to (the nodes of a cell, the cells of a node).

#include <cassert>
#include <cstdint>
#include <numeric>
#include <span>
#include <stdexcept>
#include <vector>

namespace rubble::graph {

template <typename T = std::int32_t>
class AdjacencyList {
public:
  AdjacencyList() : _offsets{0} {}

  /// From flat data and offsets (offsets.size() = number of nodes + 1).
  AdjacencyList(std::vector<T> data, std::vector<std::int32_t> offsets)
      : _data(std::move(data)), _offsets(std::move(offsets)) {
    if (_offsets.empty() || _offsets.front() != 0 ||
        static_cast<std::size_t>(_offsets.back()) != _data.size())
      throw std::invalid_argument("AdjacencyList: offsets do not match data");
    for (std::size_t i = 1; i < _offsets.size(); ++i)
      if (_offsets[i] < _offsets[i - 1])
        throw std::invalid_argument("AdjacencyList: offsets decrease");
  }

  /// Every node with the same number of links (e.g. cells of one type).
  static AdjacencyList uniform(std::vector<T> data, int degree) {
    if (degree <= 0 || data.size() % static_cast<std::size_t>(degree) != 0)
      throw std::invalid_argument("AdjacencyList::uniform: size is not a multiple of degree");
    std::vector<std::int32_t> off(data.size() / static_cast<std::size_t>(degree) + 1);
    for (std::size_t i = 0; i < off.size(); ++i) off[i] = static_cast<std::int32_t>(i) * degree;
    return AdjacencyList(std::move(data), std::move(off));
  }

  std::int32_t num_nodes() const { return static_cast<std::int32_t>(_offsets.size()) - 1; }
  std::int32_t num_links(std::int32_t i) const { return _offsets[i + 1] - _offsets[i]; }

  std::span<T> links(std::int32_t i) {
    assert(i >= 0 && i < num_nodes());
    return {_data.data() + _offsets[i], static_cast<std::size_t>(_offsets[i + 1] - _offsets[i])};
  }
  std::span<const T> links(std::int32_t i) const {
    assert(i >= 0 && i < num_nodes());
    return {_data.data() + _offsets[i], static_cast<std::size_t>(_offsets[i + 1] - _offsets[i])};
  }

  const std::vector<T>& array() const { return _data; }
  std::vector<T>& array() { return _data; }
  const std::vector<std::int32_t>& offsets() const { return _offsets; }

  bool operator==(const AdjacencyList&) const = default;

private:
  std::vector<T> _data;
  std::vector<std::int32_t> _offsets;
};

/// The transpose: for links i -> j, the list j -> i (e.g. node -> cells),
/// with each list in increasing order of i.
template <typename T>
AdjacencyList<std::int32_t> transpose(const AdjacencyList<T>& a, std::int32_t num_targets) {
  std::vector<std::int32_t> count(static_cast<std::size_t>(num_targets) + 1, 0);
  for (const T j : a.array()) {
    if (j < 0 || j >= num_targets) throw std::out_of_range("transpose: link out of range");
    ++count[static_cast<std::size_t>(j) + 1];
  }
  std::partial_sum(count.begin(), count.end(), count.begin());
  std::vector<std::int32_t> data(a.array().size());
  std::vector<std::int32_t> pos(count.begin(), count.end() - 1);
  for (std::int32_t i = 0; i < a.num_nodes(); ++i)
    for (const T j : a.links(i)) data[static_cast<std::size_t>(pos[j]++)] = i;
  return AdjacencyList<std::int32_t>(std::move(data), std::move(count));
}

} // namespace rubble::graph
