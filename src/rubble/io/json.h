#pragma once
// JSON for the files a run writes and reads back (summary.json,
// manifest.json, analysis.json; no thesis equation): nlohmann-json's
// ordered_json, so that objects keep their members in insertion order and a
// summary reads in the order the code builds it, plus the few helpers that
// give every file the same rules:
//
// - Numbers: doubles in the shortest form that reads back to the same double
//   (a whole double keeps its ".0"), integers exactly, 64-bit seeds
//   included.
// - Non-finite numbers: JSON has no NaN or infinity. dump_json and
//   write_json write them as null, deliberately: a quantity that is undefined
//   (an analysis of a history with NaN in it, a ratio of nothing) stays
//   visible as null instead of failing the write of a run's summary at its
//   end. Readers take null where a number is expected as NaN
//   (number_member) or refuse it with an error naming the file and the key
//   where the number is required.
// - Strings are UTF-8; bytes that are not valid UTF-8 (a log line, a path)
//   are written as U+FFFD rather than making the write fail.
// - A file that is missing or not valid JSON is a rubble::InputError naming
//   it (and the line and column of a syntax error).

#include "rubble/common/error.h"
#include "rubble/common/format.h"
#include "rubble/io/fs.h"

#include <nlohmann/json.hpp>

#include <filesystem>
#include <fstream>
#include <limits>
#include <optional>
#include <sstream>
#include <string>
#include <string_view>

namespace rubble::io {

using Json = nlohmann::ordered_json;

/// The JSON text of `value`, without a final newline. indent > 0: one member
/// or element per line, nested levels indented by that many spaces;
/// indent <= 0: one line without spaces. Non-finite numbers as null.
inline std::string dump_json(const Json& value, int indent = 2) {
  return value.dump(indent > 0 ? indent : -1, ' ', false, Json::error_handler_t::replace);
}

/// Parses JSON text. rubble::InputError "source: line L, column C: ..." if it
/// is not valid JSON.
inline Json parse_json(std::string_view text, const std::string& source) {
  try {
    return Json::parse(text);
  } catch (const Json::exception& e) {
    // "[json.exception.parse_error.101] parse error at line 3, column 1:
    // syntax error while parsing ..." without the library's prefixes.
    std::string what = e.what();
    if (const auto p = what.find("] "); what.starts_with("[json.exception.") && p != what.npos)
      what.erase(0, p + 2);
    for (const std::string_view prefix : {"parse error at ", "parse error: "})
      if (what.starts_with(prefix)) {
        what.erase(0, prefix.size());
        break;
      }
    throw InputError(cat(source, ": ", what));
  }
}

/// Reads and parses a JSON file; rubble::InputError naming it if it is
/// missing, unreadable or not valid JSON.
inline Json read_json(const std::filesystem::path& path) {
  if (const auto problem = input_file_problem(path, "JSON"); !problem.empty())
    throw InputError(cat(path.string(), ": ", problem));
  std::ifstream in(path, std::ios::binary);
  std::ostringstream text;
  text << in.rdbuf();
  if (!in && !in.eof()) throw file_error("read", path, "read error");
  return parse_json(text.str(), path.string());
}

/// Writes dump_json(value, indent) and a newline to `path` atomically
/// (temporary file + rename, io/fs.h). rubble::InputError naming the path on
/// failure.
inline void write_json(const std::filesystem::path& path, const Json& value, int indent = 2) {
  write_file_atomic(path, dump_json(value, indent) + "\n");
}

/// The member `key` of `object`, or nullptr when it is absent or `object` is
/// not an object.
inline const Json* member(const Json& object, std::string_view key) {
  if (!object.is_object()) return nullptr;
  const auto it = object.find(key);
  return it == object.end() ? nullptr : &*it;
}

/// The string member `key` of `object`, or nullptr (absent, or not a
/// string).
inline const std::string* string_member(const Json& object, std::string_view key) {
  const Json* v = member(object, key);
  return v ? v->get_ptr<const std::string*>() : nullptr;
}

/// The number member `key` of `object`: nothing when it is absent, NaN when
/// it is null (how a non-finite number was written), and rubble::InputError
/// "source: key 'parent.key' is a T, not a number" when it is anything else.
inline std::optional<double> number_member(const Json& object, std::string_view key,
                                           std::string_view source, std::string_view parent = {}) {
  const Json* v = member(object, key);
  if (v == nullptr) return std::nullopt;
  if (v->is_number()) return v->get<double>();
  if (v->is_null()) return std::numeric_limits<double>::quiet_NaN();
  throw InputError(cat(source, ": key '", parent, parent.empty() ? "" : ".", key, "' is ",
                       v->is_array() || v->is_object() ? "an " : "a ", v->type_name(),
                       ", not a number"));
}

} // namespace rubble::io
