// The CST internal-force pass (rubble/fem/cst.h) on one structured block of
// n x n squares (2 n^2 triangles) under three numberings of its nodes and
// cells (mesh/reorder.h): as built (row by row), randomly shuffled, and
// along the Hilbert curve. The pass gathers each cell's three nodes and
// scatters three forces, so the numbering decides how far apart in memory
// they are. Same small random strain and velocity field as bench_cst.
//
// Arguments: n, numbering (0 input, 1 shuffled, 2 hilbert). BM_HilbertReorder
// times the ordering itself.

#include "rubble/common/random.h"
#include "rubble/fem/cst.h"
#include "rubble/fem/material.h"
#include "rubble/mesh/reorder.h"
#include "rubble/mesh/structured.h"

#include <benchmark/benchmark.h>

#include <array>
#include <cstdint>
#include <vector>

namespace {

using namespace rubble;

void BM_CstNumbering(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  const double h = 0.1;
  const std::array<mesh::RectBlock, 1> blocks{mesh::RectBlock{0, 0, n * h, n * h, n, n, 0}};
  auto m = mesh::rectangles(blocks, {"ice"});
  switch (state.range(1)) {
  case 1:
    m = mesh::permute(m, mesh::random_order(m, 1));
    break;
  case 2:
    mesh::hilbert_reorder(m);
    break;
  default:
    break;
  }
  std::vector<double> X(2 * static_cast<std::size_t>(m.num_nodes()));
  for (std::int32_t k = 0; k < m.num_nodes(); ++k) {
    X[2 * k] = m.x()[3 * k];
    X[2 * k + 1] = m.x()[3 * k + 1];
  }
  const std::vector<std::int32_t> cells(m.cells().array().begin(), m.cells().array().end());
  const std::vector<std::int32_t> cell_material(cells.size() / 3, 0);
  const auto geometry = fem::precompute_cst(X, cells);
  // The perturbation is drawn per node in the input numbering's order of
  // coordinates, so it differs between numberings; its size (1e-3 h, 0.1
  // m/s) is what matters for the pass's work, not its pattern.
  Random rng(12345);
  std::vector<double> x = X, v(X.size()), f(X.size(), 0.0);
  for (double& a : x) a += rng.uniform(-1e-3, 1e-3) * h;
  for (double& a : v) a = rng.uniform(-0.1, 0.1);
  const std::array<fem::ElasticMaterial, 1> materials{fem::plane_strain(5e9, 0.3, 1e4, 920.0)};
  for (auto _ : state) {
    const std::int32_t bad =
        fem::cst_internal_forces(geometry, cells, cell_material, materials, x, v, f);
    benchmark::DoNotOptimize(bad);
    benchmark::ClobberMemory();
  }
  state.SetItemsProcessed(state.iterations() * m.num_cells());
  state.counters["cells"] = m.num_cells();
}

// The cost of ordering: hilbert_order and permute of an n x n block whose
// numbering was shuffled (what a scene pays once, at load).
void BM_HilbertReorder(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  const std::array<mesh::RectBlock, 1> blocks{mesh::RectBlock{0, 0, 1, 1, n, n, 0}};
  auto m = mesh::rectangles(blocks, {"ice"});
  m = mesh::permute(m, mesh::random_order(m, 1));
  for (auto _ : state) {
    const auto order = mesh::hilbert_order(m);
    auto out = mesh::permute(m, order);
    benchmark::DoNotOptimize(out.x().data());
  }
  state.SetItemsProcessed(state.iterations() * m.num_cells());
  state.counters["cells"] = m.num_cells();
}

} // namespace

BENCHMARK(BM_HilbertReorder)->Arg(707)->Unit(benchmark::kMillisecond);
// n = 100, 316, 707: 20,000, 199,712 and 999,698 cells; each numbering.
BENCHMARK(BM_CstNumbering)->ArgsProduct({{100, 316, 707}, {0, 1, 2}});
