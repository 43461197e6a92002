#pragma once
// Typed, validated reading of a TOML table (internal to rubble::scene).
//
// Every read names its key, unit and range; a wrong type, a value out of
// range, a missing required key and, at finish(), any key nobody read, end
// in rubble::InputError with "file:line:column: key 'a.b.c': ...". Each
// value read (or its default) is also written into a resolved table, so the
// run directory records the full effective scene, defaults included.

#include "rubble/common/error.h"

#include <toml++/toml.h>

#include <cstdint>
#include <filesystem>
#include <initializer_list>
#include <limits>
#include <optional>
#include <set>
#include <string>

namespace rubble::scene {

/// A numeric range; open or closed at each end, an infinite end for none.
/// Every value read must also be finite and, unless zero, a normal double
/// (not subnormal). positive() and non_negative() end at 1e300, so that
/// products of a few values stay finite.
struct Range {
  double lo = -std::numeric_limits<double>::infinity();
  double hi = std::numeric_limits<double>::infinity();
  bool lo_open = false, hi_open = false;
  static Range positive() { return {0, 1e300, true, false}; }
  static Range non_negative() { return {0, 1e300, false, false}; }
  static Range closed(double a, double b) { return {a, b, false, false}; }
  static Range open_closed(double a, double b) { return {a, b, true, false}; }
  bool contains(double v) const {
    return (lo_open ? v > lo : v >= lo) && (hi_open ? v < hi : v <= hi);
  }
  std::string describe() const;
};

class Reader {
public:
  /// `table` is read, `resolved` receives the values; `path` is the dotted
  /// prefix of the table's keys ("" at the top).
  Reader(const toml::table& table, toml::table& resolved, std::string path, std::string file);

  double number(const std::string& key, std::optional<double> fallback, Range range,
                const char* unit);
  std::int64_t integer(const std::string& key, std::optional<std::int64_t> fallback,
                       std::int64_t lo, std::int64_t hi);
  std::string string(const std::string& key, std::optional<std::string> fallback);
  /// A string that must be one of `options`: rubble::InputError
  /// "FILE:L:C: key 'a.b' = "v": expected "x" or "y"" otherwise.
  std::string choice(const std::string& key, const std::string& fallback,
                     std::initializer_list<const char*> options);
  /// A string that names a file or directory (scene.name names the run
  /// directory runs/NAME): refused unless it is one plain path component,
  /// not empty, "." or "..", without '/', '\\' or control characters.
  std::string file_name(const std::string& key, std::optional<std::string> fallback);
  bool boolean(const std::string& key, std::optional<bool> fallback);
  /// A required array of exactly n numbers (e.g. a velocity [vx, vy]).
  std::vector<double> vector(const std::string& key, std::size_t n, const char* unit);
  /// A required array of exactly n strings (e.g. two material names).
  std::vector<std::string> strings(const std::string& key, std::size_t n);
  /// An array of numbers of any length (absent: `fallback`), each in range.
  std::vector<double> numbers(const std::string& key, const std::vector<double>& fallback,
                              Range range, const char* unit);
  /// The node of `key` as it is (marked read), or nullptr: for values of
  /// any type (sweep grids).
  const toml::node* raw(const std::string& key) { return get(key); }
  bool has(const std::string& key) const { return _table.contains(key); }
  /// Replaces the resolved value of a string key already read (e.g. a path
  /// made absolute, so the run directory's scene.toml reruns from there).
  void resolve(const std::string& key, const std::string& value) {
    _resolved.insert_or_assign(key, value);
  }

  /// A sub-table; an absent one reads as empty (all defaults).
  Reader table(const std::string& key);
  /// Keys of a table of tables (e.g. materials.NAME), in file order.
  std::vector<std::string> keys() const;

  /// Refuses the keys that were not read.
  void finish() const;

  /// "file:line:col: key 'path.key'" for messages about a key.
  std::string where(const std::string& key) const;
  const std::string& path() const { return _path; }
  const std::string& file() const { return _file; }

private:
  const toml::node* get(const std::string& key);
  std::string full(const std::string& key) const { return _path.empty() ? key : _path + "." + key; }

  const toml::table& _table;
  toml::table& _resolved;
  std::string _path;
  std::string _file;
  std::set<std::string> _read;
};

/// Parses TOML text; a syntax error is an InputError "source:line:col: ...".
toml::table parse_toml(const std::string& text, const std::string& source);

/// The text of an input file; rubble::InputError "FILE: no such KIND file",
/// "FILE: is a directory, not a KIND file", ... or "FILE: cannot be read".
std::string read_input_file(const std::filesystem::path& file, const char* kind);

/// Applies a command-line override "a.b.c=value" (the value in TOML; a bare
/// word is a string) to a parsed table (used by the discrete and the
/// continuum scenes).
void apply_override(toml::table& root, const std::string& text);

/// Location "file:line:col" of a node, or the command-line override it came from.
std::string location(const toml::node& node, const std::string& file);

} // namespace rubble::scene
