#pragma once
// Small formatting helpers (GCC 12 has no <format>).

#include <array>
#include <cstdio>
#include <sstream>
#include <string>

namespace rubble {

/// Concatenate anything streamable into a string.
template <typename... T>
std::string cat(const T&... parts) {
  std::ostringstream s;
  s.precision(10);
  (s << ... << parts);
  return s.str();
}

/// Shortest round-trip representation of a double (for outputs people read).
inline std::string fmt_g(double v, int precision = 6) {
  std::array<char, 64> buf{};
  std::snprintf(buf.data(), buf.size(), "%.*g", precision, v);
  return buf.data();
}

} // namespace rubble
