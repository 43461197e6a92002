// Throughput of the CST internal-force pass (rubble/fem/cst.h): element-steps
// per second on structured meshes of about 1e3, 1e4 and 1e5 triangles, with
// small random perturbations of x and v so that every cell is strained,
// rotated and moving. Target: 40 M element-steps per second per core.

#include "rubble/common/random.h"
#include "rubble/fem/cst.h"
#include "rubble/fem/material.h"

#include <benchmark/benchmark.h>

#include <array>
#include <cstdint>
#include <vector>

namespace {

using namespace rubble::fem;

struct Problem {
  std::vector<double> x, v, f;
  std::vector<std::int32_t> cells, cell_material;
  CstGeometry geometry;
  std::int32_t num_cells() const { return geometry.num_cells(); }
};

/// n x n squares of side h, each cut into two triangles; nodes row by
/// row, cells in the same order, so a cell's nodes are close in memory.
Problem make_problem(int n) {
  const double h = 0.1;
  Problem p;
  std::vector<double> X;
  for (int j = 0; j <= n; ++j)
    for (int i = 0; i <= n; ++i) {
      X.push_back(i * h);
      X.push_back(j * h);
    }
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      const std::int32_t n00 = j * (n + 1) + i, n10 = n00 + 1, n01 = n00 + n + 1, n11 = n01 + 1;
      p.cells.insert(p.cells.end(), {n00, n10, n11, n00, n11, n01});
    }
  p.cell_material.assign(p.cells.size() / 3, 0);
  p.geometry = precompute_cst(X, p.cells);
  rubble::Random rng(12345);
  p.x = X;
  for (double& a : p.x) a += rng.uniform(-1e-3, 1e-3) * h;
  p.v.resize(X.size());
  for (double& a : p.v) a = rng.uniform(-0.1, 0.1);
  p.f.assign(X.size(), 0.0);
  return p;
}

void run(benchmark::State& state, double eta) {
  Problem p = make_problem(static_cast<int>(state.range(0)));
  const std::array<ElasticMaterial, 1> materials{plane_strain(5e9, 0.3, eta, 920.0)};
  for (auto _ : state) {
    // The pass adds into f; it is not reset, as a stepper's zeroing is a
    // separate pass (values stay far from overflow over any run length).
    const std::int32_t bad =
        cst_internal_forces(p.geometry, p.cells, p.cell_material, materials, p.x, p.v, p.f);
    benchmark::DoNotOptimize(bad);
    benchmark::ClobberMemory();
  }
  state.SetItemsProcessed(state.iterations() * p.num_cells());
  state.counters["cells"] = p.num_cells();
}

void BM_CstForces(benchmark::State& state) {
  run(state, 1e4);
}
void BM_CstForcesUndamped(benchmark::State& state) {
  run(state, 0.0);
}

} // namespace

// n = 22, 71, 224: 968, 10082 and 100352 cells.
BENCHMARK(BM_CstForces)->Arg(22)->Arg(71)->Arg(224);
BENCHMARK(BM_CstForcesUndamped)->Arg(22)->Arg(71)->Arg(224);
