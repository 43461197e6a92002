#pragma once
// Small dense symmetric positive definite systems in place (row-major,
// n x n): the tie groups' grounded Laplacians (bonds/), factorised per step
// in the tie pass and once per group for the tie maps. Inline: the tie
// pass calls them per group.
#include <cmath>
#include <cstdint>

namespace rubble::la {

/// Cholesky L = C C^T of the SPD matrix a (n x n, row-major), C written to
/// the lower triangle of a (the upper triangle is left as it was). Returns
/// false, with a partly factorised, when a pivot is not positive (a not
/// positive definite).
inline bool cholesky_lower(double* a, std::int32_t n) {
  for (std::int32_t j = 0; j < n; ++j) {
    double djj = a[j * n + j];
    for (std::int32_t k = 0; k < j; ++k) djj -= a[j * n + k] * a[j * n + k];
    if (!(djj > 0)) return false;
    const double cjj = std::sqrt(djj);
    a[j * n + j] = cjj;
    for (std::int32_t i = j + 1; i < n; ++i) {
      double s = a[i * n + j];
      for (std::int32_t k = 0; k < j; ++k) s -= a[i * n + k] * a[j * n + k];
      a[i * n + j] = s / cjj;
    }
  }
  return true;
}

/// Solves C C^T y = b in place for the factor of cholesky_lower; b and y
/// are the entries x[0], x[stride], ..., x[(n - 1) stride].
inline void cholesky_solve(const double* c, std::int32_t n, double* x, std::int32_t stride) {
  for (std::int32_t i = 0; i < n; ++i) {
    double s = x[stride * i];
    for (std::int32_t k = 0; k < i; ++k) s -= c[i * n + k] * x[stride * k];
    x[stride * i] = s / c[i * n + i];
  }
  for (std::int32_t i = n - 1; i >= 0; --i) {
    double s = x[stride * i];
    for (std::int32_t k = i + 1; k < n; ++k) s -= c[k * n + i] * x[stride * k];
    x[stride * i] = s / c[i * n + i];
  }
}

} // namespace rubble::la
