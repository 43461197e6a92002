#pragma once
// History columns defined once: each group names its columns (each name
// with its unit in brackets) beside the code that gives their values, so
// the header and the rows cannot drift apart. A group that computes
// several values in one pass (bond counts, displaced areas) appends them
// together. Filled once per record, not per step.

#include "rubble/common/format.h"
#include "rubble/io/fs.h"

#include <functional>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

namespace rubble::io {

class ColumnRegistry {
public:
  /// Appends the group's values to a row, one per name, in order.
  using Append = std::function<void(std::vector<double>& row)>;

  /// A group of columns whose values `append` gives together.
  void add(std::vector<std::string> names, Append append) {
    for (const auto& n : names) check_quantity_name(n, "history column");
    _groups.push_back({names.size(), std::move(append)});
    _names.insert(_names.end(), names.begin(), names.end());
  }
  /// One column.
  void add(std::string name, std::function<double()> value) {
    add(std::vector<std::string>{std::move(name)},
        [v = std::move(value)](std::vector<double>& row) { row.push_back(v()); });
  }

  const std::vector<std::string>& names() const { return _names; }
  /// The index of a column (std::logic_error if there is none).
  std::size_t index(const std::string& name) const {
    for (std::size_t i = 0; i < _names.size(); ++i)
      if (_names[i] == name) return i;
    throw std::logic_error(cat("ColumnRegistry: no column '", name, "'"));
  }

  /// Replaces `row` by the current values, group by group. Throws
  /// std::logic_error when a group appends another number of values than
  /// it names (a programming error).
  void fill(std::vector<double>& row) const {
    row.clear();
    std::size_t at = 0;
    for (const auto& g : _groups) {
      g.append(row);
      at += g.count;
      if (row.size() != at)
        throw std::logic_error(cat("ColumnRegistry: a group of ", g.count, " columns appended ",
                                   row.size() + g.count - at, " values"));
    }
  }

private:
  struct Group {
    std::size_t count;
    Append append;
  };
  std::vector<Group> _groups;
  std::vector<std::string> _names;
};

} // namespace rubble::io
