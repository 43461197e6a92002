// Gather-kernel-scatter passes of the constant-strain triangle (cst.h).

#include "rubble/fem/cst.h"

#include <algorithm>
#include <cassert>
#include <limits>

namespace rubble::fem {

namespace {

/// Copies the 6 values (3 nodes x 2) of node field u for cell nodes n.
inline void gather(std::span<const double> u, const std::int32_t* n, double* out) {
  for (int a = 0; a < 3; ++a) {
    out[2 * a] = u[2 * n[a]];
    out[2 * a + 1] = u[2 * n[a] + 1];
  }
}

void check_sizes([[maybe_unused]] const CstGeometry& g,
                 [[maybe_unused]] std::span<const std::int32_t> cells,
                 [[maybe_unused]] std::span<const std::int32_t> cell_material) {
  assert(cells.size() % 3 == 0);
  assert(g.area0.size() == cells.size() / 3);
  assert(g.dm_inv.size() == 4 * g.area0.size());
  assert(cell_material.size() == cells.size() / 3);
}

/// The force pass over the cells that cell_id(i), i < count, names. A
/// template so that the whole-mesh pass (identity) and the subset pass
/// (an indirection) share one loop with the kernel inlined.
template <typename CellId>
std::int32_t internal_forces(const CstGeometry& g, std::span<const std::int32_t> cells,
                             std::span<const std::int32_t> cell_material,
                             std::span<const ElasticMaterial> materials, std::size_t count,
                             CellId cell_id, std::span<const double> x, std::span<const double> v,
                             std::span<double> f, double* power) {
  check_sizes(g, cells, cell_material);
  assert(x.size() == v.size() && x.size() == f.size());
  const double* dm_inv = g.dm_inv.data();
  const double* area0 = g.area0.data();
  const std::int32_t* cn = cells.data();
  double* fp = f.data();
  std::int32_t inverted = -1;
  for (std::size_t i = 0; i < count; ++i) {
    const std::int32_t c = cell_id(i);
    const std::int32_t* n = cn + 3 * c;
    double xe[6], ve[6], fe[6];
    gather(x, n, xe);
    gather(v, n, ve);
    const bool ok =
        cst_kernel(xe, ve, dm_inv + 4 * c, area0[c], materials[cell_material[c]], fe, power);
    if (!ok && inverted < 0) [[unlikely]]
      inverted = c;
    for (int a = 0; a < 3; ++a) {
      fp[2 * n[a]] += fe[2 * a];
      fp[2 * n[a] + 1] += fe[2 * a + 1];
    }
  }
  return inverted;
}

} // namespace

CstGeometry precompute_cst(std::span<const double> X, std::span<const std::int32_t> cells) {
  if (X.size() % 2 != 0)
    throw InputError(cat("precompute_cst: ", X.size(), " coordinates is not 2 per node"));
  if (cells.size() % 3 != 0)
    throw InputError(cat("precompute_cst: ", cells.size(), " cell node ids is not 3 per cell"));
  const auto num_nodes = static_cast<std::int64_t>(X.size() / 2);
  const std::size_t num_cells = cells.size() / 3;
  CstGeometry g;
  g.dm_inv.resize(4 * num_cells);
  g.area0.resize(num_cells);
  for (std::size_t c = 0; c < num_cells; ++c) {
    const std::int32_t* n = cells.data() + 3 * c;
    for (int a = 0; a < 3; ++a)
      if (n[a] < 0 || n[a] >= num_nodes)
        throw InputError(cat("precompute_cst: cell ", c, " has node id ", n[a], " outside [0, ",
                             num_nodes, ")"));
    const double x0 = X[2 * n[0]], y0 = X[2 * n[0] + 1];
    const double x1 = X[2 * n[1]], y1 = X[2 * n[1] + 1];
    const double x2 = X[2 * n[2]], y2 = X[2 * n[2] + 1];
    // Dm = [X1-X0, X2-X0] = [a b; c d]
    const double a = x1 - x0, b = x2 - x0, cc = y1 - y0, d = y2 - y0;
    const double det = a * d - b * cc;
    const double l01 = a * a + cc * cc, l02 = b * b + d * d;
    const double l12 = (x2 - x1) * (x2 - x1) + (y2 - y1) * (y2 - y1);
    const double lmax2 = std::max({l01, l02, l12});
    const double area = 0.5 * det;
    // The negated test also refuses NaN coordinates.
    if (!(area > cst_degenerate_area_ratio * lmax2)) {
      throw InputError(cat("precompute_cst: cell ", c, " (nodes ", n[0], ", ", n[1], ", ", n[2],
                           " at (", x0, ", ", y0, "), (", x1, ", ", y1, "), (", x2, ", ", y2,
                           ")) has area ", area,
                           " m^2: ", area < 0.0 ? "inverted (nodes clockwise)" : "degenerate"));
    }
    const double inv = 1.0 / det;
    g.dm_inv[4 * c] = d * inv;
    g.dm_inv[4 * c + 1] = -b * inv;
    g.dm_inv[4 * c + 2] = -cc * inv;
    g.dm_inv[4 * c + 3] = a * inv;
    g.area0[c] = area;
  }
  return g;
}

std::int32_t cst_internal_forces(const CstGeometry& geometry, std::span<const std::int32_t> cells,
                                 std::span<const std::int32_t> cell_material,
                                 std::span<const ElasticMaterial> materials,
                                 std::span<const double> x, std::span<const double> v,
                                 std::span<double> f) {
  return internal_forces(
      geometry, cells, cell_material, materials, cells.size() / 3,
      [](std::size_t i) { return static_cast<std::int32_t>(i); }, x, v, f, nullptr);
}

std::int32_t cst_internal_forces(const CstGeometry& geometry, std::span<const std::int32_t> cells,
                                 std::span<const std::int32_t> cell_material,
                                 std::span<const ElasticMaterial> materials,
                                 std::span<const std::int32_t> subset, std::span<const double> x,
                                 std::span<const double> v, std::span<double> f) {
  return internal_forces(
      geometry, cells, cell_material, materials, subset.size(),
      [subset](std::size_t i) { return subset[i]; }, x, v, f, nullptr);
}

std::int32_t cst_internal_forces(const CstGeometry& geometry, std::span<const std::int32_t> cells,
                                 std::span<const std::int32_t> cell_material,
                                 std::span<const ElasticMaterial> materials,
                                 std::span<const std::int32_t> subset, std::span<const double> x,
                                 std::span<const double> v, std::span<double> f,
                                 double* damping_power) {
  double p = 0;
  const std::int32_t bad = internal_forces(
      geometry, cells, cell_material, materials, subset.size(),
      [subset](std::size_t i) { return subset[i]; }, x, v, f, damping_power ? &p : nullptr);
  if (damping_power) *damping_power = p;
  return bad;
}

std::int32_t cst_element_forces(const CstGeometry& g, std::span<const std::int32_t> cells,
                                std::span<const std::int32_t> cell_material,
                                std::span<const ElasticMaterial> materials,
                                std::span<const std::int32_t> subset, std::size_t begin,
                                std::size_t end, std::span<const double> x,
                                std::span<const double> v, double* fe, double* damping_power) {
  check_sizes(g, cells, cell_material);
  const double* dm_inv = g.dm_inv.data();
  const double* area0 = g.area0.data();
  const std::int32_t* cn = cells.data();
  std::int32_t inverted = -1;
  double p = 0;
  double* pp = damping_power ? &p : nullptr;
  for (std::size_t i = begin; i < end; ++i) {
    const std::int32_t c = subset[i];
    double xe[6], ve[6];
    gather(x, cn + 3 * c, xe);
    gather(v, cn + 3 * c, ve);
    const bool ok =
        cst_kernel(xe, ve, dm_inv + 4 * c, area0[c], materials[cell_material[c]], fe + 6 * i, pp);
    if (!ok && inverted < 0) [[unlikely]]
      inverted = c;
  }
  if (damping_power) *damping_power += p;
  return inverted;
}

double cst_strain_energy(const CstGeometry& geometry, std::span<const std::int32_t> cells,
                         std::span<const std::int32_t> cell_material,
                         std::span<const ElasticMaterial> materials, std::span<const double> x) {
  check_sizes(geometry, cells, cell_material);
  double w = 0.0;
  for (std::int32_t c = 0; c < geometry.num_cells(); ++c) {
    double xe[6];
    gather(x, cells.data() + 3 * c, xe);
    w += cst_cell_strain_energy(xe, geometry.dm_inv.data() + 4 * c, geometry.area0[c],
                                materials[cell_material[c]]);
  }
  return w;
}

double cst_damping_power(const CstGeometry& geometry, std::span<const std::int32_t> cells,
                         std::span<const std::int32_t> cell_material,
                         std::span<const ElasticMaterial> materials, std::span<const double> x,
                         std::span<const double> v) {
  check_sizes(geometry, cells, cell_material);
  double p = 0.0;
  for (std::int32_t c = 0; c < geometry.num_cells(); ++c) {
    double xe[6], ve[6];
    gather(x, cells.data() + 3 * c, xe);
    gather(v, cells.data() + 3 * c, ve);
    p += cst_cell_damping_power(xe, ve, geometry.dm_inv.data() + 4 * c, geometry.area0[c],
                                materials[cell_material[c]]);
  }
  return p;
}

void cst_cauchy_stress(const CstGeometry& geometry, std::span<const std::int32_t> cells,
                       std::span<const std::int32_t> cell_material,
                       std::span<const ElasticMaterial> materials, std::span<const double> x,
                       std::span<const double> v, std::span<double> stress) {
  check_sizes(geometry, cells, cell_material);
  assert(stress.size() == cst_stress_size * cells.size() / 3);
  for (std::int32_t c = 0; c < geometry.num_cells(); ++c) {
    double xe[6], ve[6];
    gather(x, cells.data() + 3 * c, xe);
    if (!v.empty()) gather(v, cells.data() + 3 * c, ve);
    cst_cell_cauchy_stress(xe, v.empty() ? nullptr : ve, geometry.dm_inv.data() + 4 * c,
                           materials[cell_material[c]], stress.data() + cst_stress_size * c);
  }
}

std::vector<double> lumped_mass(const CstGeometry& geometry, std::span<const std::int32_t> cells,
                                std::span<const std::int32_t> cell_material,
                                std::span<const ElasticMaterial> materials,
                                std::int32_t num_nodes) {
  check_sizes(geometry, cells, cell_material);
  std::vector<double> m(num_nodes, 0.0);
  for (std::int32_t c = 0; c < geometry.num_cells(); ++c) {
    const double mc = materials[cell_material[c]].rho * geometry.area0[c] / 3.0;
    for (int a = 0; a < 3; ++a) m[cells[3 * c + a]] += mc;
  }
  return m;
}

StableStep cst_stable_step(std::span<const double> x, std::span<const std::int32_t> cells,
                           std::span<const std::int32_t> cell_material,
                           std::span<const ElasticMaterial> materials) {
  assert(cell_material.size() == cells.size() / 3);
  StableStep best{std::numeric_limits<double>::infinity(), -1};
  const auto num_cells = static_cast<std::int32_t>(cells.size() / 3);
  for (std::int32_t c = 0; c < num_cells; ++c) {
    double xe[6];
    gather(x, cells.data() + 3 * c, xe);
    const double ax = xe[2] - xe[0], ay = xe[3] - xe[1];
    const double bx = xe[4] - xe[0], by = xe[5] - xe[1];
    const double cx = xe[4] - xe[2], cy = xe[5] - xe[3];
    const double twice_area = ax * by - ay * bx;
    if (!(twice_area > 0.0)) return {0.0, c};
    // The smallest altitude stands on the longest edge: h = 2 A / l_max.
    const double lmax2 = std::max({ax * ax + ay * ay, bx * bx + by * by, cx * cx + cy * cy});
    const double h = twice_area / std::sqrt(lmax2);
    const ElasticMaterial& m = materials[cell_material[c]];
    const double cp = p_wave_speed(m);
    const double xi = m.eta / (m.rho * cp * h);
    const double dt = (h / cp) * (std::sqrt(1.0 + xi * xi) - xi);
    if (dt < best.dt) best = {dt, c};
  }
  return best;
}

} // namespace rubble::fem
