#include "rubble/io/json.h"

#include "rubble/io/fs.h"

#include <array>
#include <charconv>
#include <cmath>
#include <stdexcept>

namespace rubble::io {
namespace {

void newline(std::string& out, int indent, int level) {
  if (indent <= 0) return;
  out += '\n';
  out.append(static_cast<std::size_t>(indent) * static_cast<std::size_t>(level), ' ');
}

template <typename T>
void append_number(std::string& out, T v) {
  std::array<char, 32> buf{};
  // Shortest round-trip form for doubles, exact digits for integers.
  const auto r = std::to_chars(buf.data(), buf.data() + buf.size(), v);
  out.append(buf.data(), r.ptr);
}

} // namespace

Json& Json::operator[](std::string_view key) {
  if (is_null()) _v = Object{};
  auto* object = std::get_if<Object>(&_v);
  if (object == nullptr) throw std::logic_error("Json::operator[]: the value is not an object");
  for (auto& [k, v] : *object)
    if (k == key) return v;
  return object->emplace_back(std::string(key), Json()).second;
}

void Json::push_back(Json value) {
  if (is_null()) _v = Array{};
  auto* array = std::get_if<Array>(&_v);
  if (array == nullptr) throw std::logic_error("Json::push_back: the value is not an array");
  array->push_back(std::move(value));
}

std::string Json::dump(int indent) const {
  std::string out;
  dump(out, indent, 0);
  return out;
}

void Json::dump(std::string& out, int indent, int level) const {
  if (std::holds_alternative<std::nullptr_t>(_v))
    out += "null";
  else if (const auto* b = std::get_if<bool>(&_v))
    out += *b ? "true" : "false";
  else if (const auto* i = std::get_if<std::int64_t>(&_v))
    append_number(out, *i);
  else if (const auto* u = std::get_if<std::uint64_t>(&_v))
    append_number(out, *u);
  else if (const auto* d = std::get_if<double>(&_v)) {
    if (std::isfinite(*d))
      append_number(out, *d);
    else
      out += "null";
  } else if (const auto* s = std::get_if<std::string>(&_v))
    out += json_quote(*s);
  else if (const auto* a = std::get_if<Array>(&_v)) {
    out += '[';
    for (std::size_t k = 0; k < a->size(); ++k) {
      if (k > 0) out += ',';
      newline(out, indent, level + 1);
      (*a)[k].dump(out, indent, level + 1);
    }
    if (!a->empty()) newline(out, indent, level);
    out += ']';
  } else if (const auto* o = std::get_if<Object>(&_v)) {
    out += '{';
    for (std::size_t k = 0; k < o->size(); ++k) {
      if (k > 0) out += ',';
      newline(out, indent, level + 1);
      out += json_quote((*o)[k].first);
      out += indent > 0 ? ": " : ":";
      (*o)[k].second.dump(out, indent, level + 1);
    }
    if (!o->empty()) newline(out, indent, level);
    out += '}';
  }
}

std::string json_quote(std::string_view s) {
  std::string out;
  out.reserve(s.size() + 2);
  out += '"';
  for (const char c : s) {
    switch (c) {
    case '"':
      out += "\\\"";
      break;
    case '\\':
      out += "\\\\";
      break;
    case '\b':
      out += "\\b";
      break;
    case '\f':
      out += "\\f";
      break;
    case '\n':
      out += "\\n";
      break;
    case '\r':
      out += "\\r";
      break;
    case '\t':
      out += "\\t";
      break;
    default:
      if (static_cast<unsigned char>(c) < 0x20) {
        static constexpr char hex[] = "0123456789abcdef";
        out += "\\u00";
        out += hex[(c >> 4) & 0xf];
        out += hex[c & 0xf];
      } else {
        out += c; // UTF-8 passes through: JSON text is UTF-8
      }
    }
  }
  out += '"';
  return out;
}

void write_json(const std::filesystem::path& path, const Json& value, int indent) {
  write_file_atomic(path, value.dump(indent) + "\n");
}

} // namespace rubble::io
