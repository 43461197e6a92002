#pragma once
// The friction history of a contact pair list (Eq. 3.5 as stick-slip
// springs): per candidate pair `width` numbers, in the order of the broad
// phase's sorted pair list, carried over to each new list by one merge.
// 2D: the keys_per_pair tangential key forces of a pair of surface
// triangles (contact/potential2d.h); 3D: a tangential force 3-vector per
// pair of bodies, which the contact law turns with the contact normal
// before it updates it. The store knows nothing of what the numbers mean.

#include "rubble/contact/broad_phase.h"

#include <algorithm>
#include <cstdint>
#include <span>
#include <vector>

namespace rubble::contact {

class FrictionHistory {
public:
  FrictionHistory() = default;
  explicit FrictionHistory(int width) : _width(width) {}

  int width() const { return _width; }
  /// The pairs the values belong to (sorted).
  std::span<const IndexPair> pairs() const { return _pairs; }
  /// width values per pair of pairs(), in its order.
  double* values() { return _values.data(); }
  const double* values() const { return _values.data(); }
  std::size_t num_values() const { return _values.size(); }
  /// Whether the store holds one row per pair of `pairs` (the list it was
  /// last carried over to).
  bool matches(std::size_t num_pairs) const {
    return _values.size() == static_cast<std::size_t>(_width) * num_pairs;
  }

  /// Carries the values over to a new sorted pair list: pairs in both keep
  /// theirs, new pairs start at zero, pairs that left drop theirs (the
  /// broad phase drops only pairs beyond its margin, which hold none). The
  /// vectors keep their capacity: no allocation once warm.
  void remap(std::span<const IndexPair> pairs) {
    const auto w = static_cast<std::size_t>(_width);
    _pairs_next.assign(pairs.begin(), pairs.end());
    _values_next.assign(w * pairs.size(), 0.0);
    std::size_t o = 0;
    for (std::size_t k = 0; k < pairs.size() && o < _pairs.size(); ++k) {
      while (o < _pairs.size() && _pairs[o] < pairs[k]) ++o;
      if (o < _pairs.size() && _pairs[o] == pairs[k])
        std::copy_n(&_values[w * o], w, &_values_next[w * k]);
    }
    _pairs.swap(_pairs_next);
    _values.swap(_values_next);
  }

  /// Values that are not zero (diagnostics).
  std::int64_t nonzero() const {
    return std::count_if(_values.begin(), _values.end(), [](double f) { return f != 0; });
  }

  /// The pairs that hold a non-zero value (2 ids each) and their rows
  /// (checkpoint).
  void save(std::vector<std::int32_t>& pairs, std::vector<double>& values) const {
    const auto w = static_cast<std::size_t>(_width);
    for (std::size_t k = 0; k < _pairs.size(); ++k) {
      const double* row = &_values[w * k];
      if (std::any_of(row, row + w, [](double f) { return f != 0; })) {
        pairs.insert(pairs.end(), {_pairs[k].first, _pairs[k].second});
        values.insert(values.end(), row, row + w);
      }
    }
  }
  /// Replaces the store by saved rows (pairs: 2 ids each, increasing; the
  /// caller checks them), to be carried over to the current list by remap().
  void load(std::span<const std::int32_t> pairs, std::span<const double> values) {
    _pairs.clear();
    for (std::size_t k = 0; k + 1 < pairs.size(); k += 2)
      _pairs.emplace_back(pairs[k], pairs[k + 1]);
    _values.assign(values.begin(), values.end());
  }
  void clear() {
    _pairs.clear();
    _values.clear();
  }

  /// Bytes held.
  std::size_t memory() const {
    return (_pairs.capacity() + _pairs_next.capacity()) * sizeof(IndexPair) +
           (_values.capacity() + _values_next.capacity()) * sizeof(double);
  }

private:
  int _width = 0;
  std::vector<IndexPair> _pairs, _pairs_next;
  std::vector<double> _values, _values_next;
};

} // namespace rubble::contact
