#pragma once
// Reproducible random numbers. Every random choice in rubble draws from one
// std::mt19937_64 (whose output sequence the C++ standard fixes) and is
// transformed by the functions below, not by <random>'s distributions, whose
// algorithms differ between standard libraries.

#include <cmath>
#include <cstdint>
#include <numbers>
#include <random>

namespace rubble {

class Random {
public:
  explicit Random(std::uint64_t seed) : _engine(seed) {}

  /// Uniform in [0, 1) with 53 random bits.
  double uniform() { return static_cast<double>(_engine() >> 11) * 0x1.0p-53; }
  /// Uniform in [a, b).
  double uniform(double a, double b) { return a + (b - a) * uniform(); }
  /// Uniform integer in [0, n), n > 0, without modulo bias.
  std::uint64_t index(std::uint64_t n) {
    const std::uint64_t limit = UINT64_MAX - UINT64_MAX % n;
    std::uint64_t r;
    do r = _engine();
    while (r >= limit);
    return r % n;
  }
  /// Standard normal by the Box-Muller transform (one value per call).
  double normal() {
    double u1;
    do u1 = uniform();
    while (u1 <= 0.0);
    const double u2 = uniform();
    return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * std::numbers::pi * u2);
  }
  double normal(double mean, double sd) { return mean + sd * normal(); }

  std::mt19937_64& engine() { return _engine; }

private:
  std::mt19937_64 _engine;
};

} // namespace rubble
