#include "rubble/scene/reader.h"

#include "rubble/common/format.h"
#include "rubble/io/fs.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <fstream>
#include <optional>
#include <sstream>

namespace rubble::scene {

namespace {

// The shortest text that reads back as v ("1e-320", "0.1", "1e+308").
std::string text_of(double v) {
  char buf[32];
  const auto [end, ec] = std::to_chars(buf, buf + sizeof buf, v);
  return ec == std::errc() ? std::string(buf, end) : cat(v);
}

} // namespace

std::string Range::describe() const {
  const bool has_lo = std::isfinite(lo), has_hi = std::isfinite(hi);
  if (has_lo && has_hi)
    return cat("must be in ", lo_open ? "(" : "[", text_of(lo), ", ", text_of(hi),
               hi_open ? ")" : "]");
  if (has_lo) return cat("must be ", lo_open ? "> " : ">= ", text_of(lo));
  if (has_hi) return cat("must be ", hi_open ? "< " : "<= ", text_of(hi));
  return "any finite value";
}

toml::table parse_toml(const std::string& text, const std::string& source) {
  try {
    return toml::parse(text, source);
  } catch (const toml::parse_error& e) {
    throw InputError(cat(source, ":", e.source().begin.line, ":", e.source().begin.column, ": ",
                         e.description()));
  }
}

std::string read_input_file(const std::filesystem::path& file, const char* kind) {
  if (const std::string problem = io::input_file_problem(file, kind); !problem.empty())
    throw InputError(cat(file.string(), ": ", problem));
  std::ifstream in(file);
  if (!in) throw InputError(cat(file.string(), ": cannot be read"));
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

std::string location(const toml::node& node, const std::string& file) {
  const auto& src = node.source();
  if (src.path && src.path->rfind("--set", 0) == 0) return *src.path;
  if (!src.begin) return file;
  return cat(file, ":", src.begin.line, ":", src.begin.column);
}

Reader::Reader(const toml::table& table, toml::table& resolved, std::string path, std::string file)
    : _table(table), _resolved(resolved), _path(std::move(path)), _file(std::move(file)) {}

std::string Reader::where(const std::string& key) const {
  const toml::node* n = _table.get(key);
  const std::string loc = n ? location(*n, _file) : _file;
  return cat(loc, ": key '", full(key), "'");
}

const toml::node* Reader::get(const std::string& key) {
  _read.insert(key);
  return _table.get(key);
}

namespace {
const char* type_name(const toml::node& n) {
  switch (n.type()) {
  case toml::node_type::string:
    return "a string";
  case toml::node_type::integer:
    return "an integer";
  case toml::node_type::floating_point:
    return "a number";
  case toml::node_type::boolean:
    return "a boolean";
  case toml::node_type::table:
    return "a table";
  case toml::node_type::array:
    return "an array";
  default:
    return "a date or time";
  }
}

// Why v cannot be a physical value, or nothing: NaN and infinities, and
// subnormal numbers (they lose precision, and a step computed from one
// overflows or divides by zero).
std::optional<std::string> not_physical(double v) {
  if (!std::isfinite(v)) return std::string("is not a finite number");
  if (v != 0 && !std::isnormal(v))
    return cat("is not a normal floating-point number (magnitude below ",
               text_of(std::numeric_limits<double>::min()), ")");
  return std::nullopt;
}

// A TOML integer or float as a double; nothing for any other type.
std::optional<double> number_of(const toml::node& e) {
  if (auto f = e.value_exact<double>()) return *f;
  if (auto i = e.value_exact<std::int64_t>()) return static_cast<double>(*i);
  return std::nullopt;
}
} // namespace

double Reader::number(const std::string& key, std::optional<double> fallback, Range range,
                      const char* unit) {
  const toml::node* n = get(key);
  double v = 0;
  if (!n) {
    if (!fallback) throw InputError(cat(where(key), " [", unit, "] is required"));
    v = *fallback;
  } else if (auto f = n->value_exact<double>()) {
    v = *f;
  } else if (auto i = n->value_exact<std::int64_t>()) {
    v = static_cast<double>(*i);
  } else {
    throw InputError(cat(where(key), ": expected a number [", unit, "], got ", type_name(*n)));
  }
  if (n) {
    if (const auto why = not_physical(v))
      throw InputError(cat(where(key), " = ", text_of(v), " ", *why));
    if (!range.contains(v))
      throw InputError(
          cat(where(key), " = ", text_of(v), " [", unit, "] is out of range: ", range.describe()));
  }
  _resolved.insert_or_assign(key, v);
  return v;
}

std::int64_t Reader::integer(const std::string& key, std::optional<std::int64_t> fallback,
                             std::int64_t lo, std::int64_t hi) {
  const toml::node* n = get(key);
  std::int64_t v = 0;
  if (!n) {
    if (!fallback) throw InputError(cat(where(key), " is required"));
    v = *fallback;
  } else if (auto i = n->value_exact<std::int64_t>()) {
    v = *i;
  } else {
    throw InputError(cat(where(key), ": expected an integer, got ", type_name(*n)));
  }
  if (n && (v < lo || v > hi))
    throw InputError(
        cat(where(key), " = ", v, " is out of range: must be in [", lo, ", ", hi, "]"));
  _resolved.insert_or_assign(key, v);
  return v;
}

std::string Reader::string(const std::string& key, std::optional<std::string> fallback) {
  const toml::node* n = get(key);
  std::string v;
  if (!n) {
    if (!fallback) throw InputError(cat(where(key), " is required"));
    v = *fallback;
  } else if (auto s = n->value_exact<std::string>()) {
    v = *s;
  } else {
    throw InputError(cat(where(key), ": expected a string, got ", type_name(*n)));
  }
  _resolved.insert_or_assign(key, v);
  return v;
}

std::string Reader::choice(const std::string& key, const std::string& fallback,
                           std::initializer_list<const char*> options) {
  std::string v = string(key, fallback);
  std::string list;
  std::size_t k = 0;
  for (const char* o : options) {
    if (v == o) return v;
    list += cat(k == 0 ? "" : k + 1 == options.size() ? " or " : ", ", "\"", o, "\"");
    ++k;
  }
  throw InputError(cat(where(key), " = \"", v, "\": expected ", list));
}

std::string Reader::file_name(const std::string& key, std::optional<std::string> fallback) {
  const std::string v = string(key, std::move(fallback));
  const bool control = std::any_of(
      v.begin(), v.end(), [](char c) { return static_cast<unsigned char>(c) < 0x20 || c == 0x7f; });
  if (v.empty() || v == "." || v == ".." || v.find_first_of("/\\") != std::string::npos || control)
    throw InputError(cat(where(key), " = \"", v,
                         "\" is not a plain file name: it must not be empty, \".\" or \"..\", "
                         "nor hold '/', '\\' or control characters (it names a directory or file "
                         "of the outputs)"));
  return v;
}

bool Reader::boolean(const std::string& key, std::optional<bool> fallback) {
  const toml::node* n = get(key);
  bool v = false;
  if (!n) {
    if (!fallback) throw InputError(cat(where(key), " is required"));
    v = *fallback;
  } else if (auto b = n->value_exact<bool>()) {
    v = *b;
  } else {
    throw InputError(cat(where(key), ": expected true or false, got ", type_name(*n)));
  }
  _resolved.insert_or_assign(key, v);
  return v;
}

std::vector<double> Reader::vector(const std::string& key, std::size_t n, const char* unit) {
  const toml::node* node = get(key);
  if (!node)
    throw InputError(cat(where(key), " [", unit, "] is required (an array of ", n, " numbers)"));
  const toml::array* a = node->as_array();
  if (!a || a->size() != n)
    throw InputError(cat(where(key), ": expected an array of ", n, " numbers [", unit, "]"));
  std::vector<double> out;
  toml::array resolved;
  for (const auto& e : *a) {
    const auto num = number_of(e);
    if (!num)
      throw InputError(cat(where(key), ": expected an array of ", n, " numbers [", unit, "], got ",
                           type_name(e)));
    const double v = *num;
    if (const auto why = not_physical(v))
      throw InputError(cat(where(key), ": value ", text_of(v), " ", *why));
    out.push_back(v);
    resolved.push_back(v);
  }
  _resolved.insert_or_assign(key, std::move(resolved));
  return out;
}

std::vector<std::string> Reader::strings(const std::string& key, std::size_t n) {
  const toml::node* node = get(key);
  if (!node) throw InputError(cat(where(key), " is required (an array of ", n, " strings)"));
  const toml::array* a = node->as_array();
  if (!a || a->size() != n)
    throw InputError(cat(where(key), ": expected an array of ", n, " strings"));
  std::vector<std::string> out;
  toml::array resolved;
  for (const auto& e : *a) {
    const auto* str = e.as_string();
    if (!str)
      throw InputError(
          cat(where(key), ": expected an array of ", n, " strings, got ", type_name(e)));
    out.push_back(str->get());
    resolved.push_back(str->get());
  }
  _resolved.insert_or_assign(key, std::move(resolved));
  return out;
}

std::vector<double> Reader::numbers(const std::string& key, const std::vector<double>& fallback,
                                    Range range, const char* unit) {
  const toml::node* node = get(key);
  std::vector<double> out;
  toml::array resolved;
  if (!node) {
    out = fallback;
  } else {
    const toml::array* a = node->as_array();
    if (!a) throw InputError(cat(where(key), ": expected an array of numbers [", unit, "]"));
    for (const auto& e : *a) {
      const auto num = number_of(e);
      if (!num)
        throw InputError(
            cat(where(key), ": expected an array of numbers [", unit, "], got ", type_name(e)));
      const double v = *num;
      if (const auto why = not_physical(v))
        throw InputError(cat(where(key), ": value ", text_of(v), " ", *why));
      if (!range.contains(v))
        throw InputError(cat(where(key), ": value ", text_of(v), " [", unit,
                             "] is out of range: ", range.describe()));
      out.push_back(v);
    }
  }
  for (double v : out) resolved.push_back(v);
  _resolved.insert_or_assign(key, std::move(resolved));
  return out;
}

Reader Reader::table(const std::string& key) {
  static const toml::table empty;
  const toml::node* n = get(key);
  if (n && !n->is_table())
    throw InputError(cat(where(key), ": expected a table, got ", type_name(*n)));
  auto [it, inserted] = _resolved.insert(key, toml::table{});
  (void)inserted;
  return Reader(n ? *n->as_table() : empty, *it->second.as_table(), full(key), _file);
}

std::vector<std::string> Reader::keys() const {
  std::vector<std::string> k;
  for (const auto& [key, node] : _table) k.emplace_back(key.str());
  return k;
}

void Reader::finish() const {
  for (const auto& [key, node] : _table) {
    if (_read.count(std::string(key.str()))) continue;
    std::string known;
    for (const auto& r : _read) known += (known.empty() ? "" : ", ") + r;
    // Point at the key itself, not at its value.
    const auto& ks = key.source();
    const std::string loc = ks.path && ks.path->rfind("--set", 0) == 0 ? *ks.path
                            : ks.begin ? cat(_file, ":", ks.begin.line, ":", ks.begin.column)
                                       : location(node, _file);
    throw InputError(cat(loc, ": unknown key '", full(std::string(key.str())), "'",
                         known.empty() ? "" : cat(" (known keys here: ", known, ")")));
  }
}

} // namespace rubble::scene
