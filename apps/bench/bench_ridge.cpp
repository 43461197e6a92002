// Time to generate and mesh ridges (meshing/ridge.h): a 2D keel of about 500
// blocks (sequential deposition, CGAL checks, gmsh OpenCASCADE fragments and
// meshing, read back and checked) and a 3D basin of 2,000 blocks (random
// sequential placement, one tet mesh per block). Targets of the issue: the 2D
// keel under 10 s, the 3D basin under 60 s, on one core. The placement alone
// is timed separately to show where the time goes. Results:
// docs/developer/benchmarks.md, "Ridge generation".

#include "meshing/ridge.h"

#include <benchmark/benchmark.h>

#include <filesystem>
#include <unistd.h>

namespace {

using namespace rubble::meshing;

// 1.2 m x 0.4 m blocks, 8 candidates, stopped at porosity 0.38: about 500
// blocks fill a 64 m x 6 m keel (0.48 m^2 each, 0.62 x 384 m^2).
RidgeSpec keel_500() {
  RidgeSpec s;
  s.seed = 1;
  s.width = 64;
  s.depth = 6;
  s.consolidated_thickness = 0.8;
  s.indentor_width = 4;
  s.blocks.length = {1.2, 0.3};
  s.blocks.thickness = {0.4, 0.05};
  s.blocks.orientation_spread = 30;
  s.element_size = 0.25;
  s.porosity = 0.38;
  return s;
}

// 2,000 slabs of 0.5 m x 0.3 m x 0.1 m (+- 20 %) in a 20 m x 15 m x 1 m
// basin under a 0.2 m sheet: a packing fraction of 0.1, where random
// sequential placement is still fast.
RidgeSpec basin_2000() {
  RidgeSpec s;
  s.dimension = 3;
  s.placement = Placement::random;
  s.seed = 1;
  s.basin_length = 20;
  s.basin_width = 15;
  s.basin_depth = 1;
  s.sheet_thickness = 0.2;
  s.blocks.length = {0.5, 0.1};
  s.blocks.width = {0.3, 0.06};
  s.blocks.thickness = {0.1, 0.02};
  s.blocks.orientation_spread = 20;
  s.element_size = 0.5;
  s.count = 2000;
  return s;
}

std::filesystem::path out_file(const char* name) {
  return std::filesystem::temp_directory_path() /
         (std::string("rubble_bench_") + std::to_string(::getpid()) + "_" + name);
}

void BM_Keel2D_Deposit(benchmark::State& state) {
  const auto s = keel_500();
  std::int32_t blocks = 0;
  for (auto _ : state) {
    const auto keel = deposit_keel(s);
    benchmark::DoNotOptimize(keel.blocks.data());
    blocks = keel.num_blocks();
  }
  state.counters["blocks"] = blocks;
}

void BM_Keel2D_GenerateAndMesh(benchmark::State& state) {
  const auto s = keel_500();
  const auto file = out_file("keel.msh");
  RidgeReport report;
  std::int32_t cells = 0;
  for (auto _ : state) {
    const auto r = generate_ridge(s, file);
    report = r.report;
    cells = r.mesh.num_cells();
  }
  std::filesystem::remove(file);
  state.counters["blocks"] = report.blocks;
  state.counters["cells"] = cells;
  state.counters["bonds"] = report.bonds;
  state.counters["porosity"] = report.porosity;
}

void BM_Basin3D_Place(benchmark::State& state) {
  const auto s = basin_2000();
  std::int32_t blocks = 0;
  for (auto _ : state) {
    const auto basin = place_basin(s);
    benchmark::DoNotOptimize(basin.boxes.data());
    blocks = basin.num_blocks();
  }
  state.counters["blocks"] = blocks;
}

void BM_Basin3D_GenerateAndMesh(benchmark::State& state) {
  const auto s = basin_2000();
  const auto file = out_file("basin.msh");
  RidgeReport report;
  std::int32_t cells = 0;
  for (auto _ : state) {
    const auto r = generate_ridge(s, file);
    report = r.report;
    cells = r.mesh.num_cells();
  }
  std::filesystem::remove(file);
  state.counters["blocks"] = report.blocks;
  state.counters["cells"] = cells;
  state.counters["porosity"] = report.porosity;
}

} // namespace

// One iteration each: a run takes seconds, and the machine is shared.
BENCHMARK(BM_Keel2D_Deposit)->Unit(benchmark::kSecond)->Iterations(1);
BENCHMARK(BM_Keel2D_GenerateAndMesh)->Unit(benchmark::kSecond)->Iterations(1);
BENCHMARK(BM_Basin3D_Place)->Unit(benchmark::kSecond)->Iterations(1);
BENCHMARK(BM_Basin3D_GenerateAndMesh)->Unit(benchmark::kSecond)->Iterations(1);
