#pragma once
// Checks of numeric command-line options whose messages say the accepted
// values (CLI11's PositiveNumber and NonNegativeNumber print the bounds of
// a double: a 309-digit number). CLI11 prefixes the option's name:
// "--threads: must be an integer from 1 to 4096, not '0'".

#include <CLI/CLI.hpp>

#include <charconv>
#include <cmath>
#include <cstdint>
#include <string>

namespace rubble::apps {

/// An integer from lo to hi.
inline CLI::Validator integer_from(std::int64_t lo, std::int64_t hi) {
  const std::string range = "an integer from " + std::to_string(lo) + " to " + std::to_string(hi);
  return CLI::Validator(
      [lo, hi, range](std::string& s) -> std::string {
        std::int64_t v = 0;
        const auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
        if (ec == std::errc() && end == s.data() + s.size() && v >= lo && v <= hi) return {};
        return "must be " + range + ", not '" + s + "'";
      },
      "INT in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
}

/// A number >= 0, finite and, unless zero, a normal double (`zero` says
/// what 0 means).
inline CLI::Validator non_negative_number(const std::string& zero) {
  return CLI::Validator(
      [zero](std::string& s) -> std::string {
        double v = 0;
        const auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
        const bool parsed = end == s.data() + s.size() && end != s.data();
        const bool number = parsed && ec == std::errc();
        if (number && v >= 0 && (v == 0 || std::isnormal(v))) return {};
        const std::string why = parsed && ec == std::errc::result_out_of_range
                                    ? " (beyond the range of a double)"
                                : number && !std::isfinite(v) ? " (not a finite number)"
                                : number && v > 0 ? " (not a normal floating-point number)"
                                                  : "";
        return "must be a number >= 0 (" + zero + "), not '" + s + "'" + why;
      },
      "NUMBER >= 0");
}

} // namespace rubble::apps
