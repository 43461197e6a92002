// Build time of the 2D contact broad phase (rubble::contact::BroadPhase2D) on rubble-like
// configurations: blocks of four triangles (a jittered, slightly rotated quadrilateral with a
// centre node) packed on a lattice with gaps of a few centimetres, inside a box of four fixed
// segments (floor, walls, rigid top). The fitted complexity should come out as O(N).
//
//   ./build/rel/apps/rubble_bench --benchmark_filter=BroadPhase --benchmark_min_time=0.2

#include "rubble/common/random.h"
#include "rubble/contact/broad_phase.h"

#include <benchmark/benchmark.h>

#include <cmath>
#include <cstdint>
#include <vector>

namespace {

struct Rubble {
  std::vector<std::int32_t> tri, body;
  std::vector<double> x, walls;
};

// About n triangles: sqrt(n/4)^2 blocks of 4 triangles on a 1 m lattice, each block 0.85-0.97 m
// across, rotated by up to 0.1 rad, its corners jittered by 2 cm.
Rubble packed_blocks(std::int64_t n, std::uint64_t seed) {
  rubble::Random rng(seed);
  const auto side = static_cast<std::int64_t>(std::ceil(std::sqrt(static_cast<double>(n) / 4.0)));
  Rubble r;
  std::int32_t block = 0;
  for (std::int64_t i = 0; i < side && 4 * block < n; ++i)
    for (std::int64_t j = 0; j < side && 4 * block < n; ++j, ++block) {
      const double cx = static_cast<double>(i) + 0.5, cy = static_cast<double>(j) + 0.5;
      const double h = 0.5 * rng.uniform(0.85, 0.97), a = rng.uniform(-0.1, 0.1);
      const double ca = std::cos(a), sa = std::sin(a);
      const auto first = static_cast<std::int32_t>(r.x.size() / 2);
      r.x.insert(r.x.end(), {cx, cy});
      for (const auto& [lx, ly] : {std::pair{-h, -h}, {h, -h}, {h, h}, {-h, h}}) {
        const double px = lx + rng.uniform(-0.02, 0.02), py = ly + rng.uniform(-0.02, 0.02);
        r.x.insert(r.x.end(), {cx + ca * px - sa * py, cy + sa * px + ca * py});
      }
      for (std::int32_t k = 0; k < 4; ++k) {
        r.tri.insert(r.tri.end(), {first, first + 1 + k, first + 1 + (k + 1) % 4});
        r.body.push_back(block);
      }
    }
  const double L = static_cast<double>(side);
  r.walls = {-0.01,    -0.01, L + 0.01, -0.01,    -0.01, -0.01,    -0.01,    L + 0.01,
             L + 0.01, -0.01, L + 0.01, L + 0.01, -0.01, L + 0.01, L + 0.01, L + 0.01};
  return r;
}

void BM_BroadPhaseBuild(benchmark::State& state) {
  const Rubble r = packed_blocks(state.range(0), 1);
  const double margin = 0.05; // [m], 5 % of the block size
  rubble::contact::BroadPhase2D bp;
  bp.set_segments(r.walls);
  bp.build(r.tri, r.x, r.body, margin); // warm: the timed builds reuse every array
  for (auto _ : state) {
    bp.build(r.tri, r.x, r.body, margin);
    benchmark::DoNotOptimize(bp.pairs().data());
    benchmark::ClobberMemory();
  }
  const auto n = static_cast<std::int64_t>(r.body.size());
  state.SetComplexityN(n);
  state.SetItemsProcessed(state.iterations() * n);
  state.counters["pairs_per_tri"] = static_cast<double>(bp.pairs().size()) / static_cast<double>(n);
  state.counters["max_bin"] = bp.stats().max_bin_occupancy;
}
BENCHMARK(BM_BroadPhaseBuild)
    ->RangeMultiplier(10)
    ->Range(1000, 1000000)
    ->Unit(benchmark::kMillisecond)
    ->Complexity(benchmark::oN);

// The check run every step between rebuilds: one pass over the triangles' nodes.
void BM_BroadPhaseNeedsRebuild(benchmark::State& state) {
  const Rubble r = packed_blocks(state.range(0), 2);
  rubble::contact::BroadPhase2D bp;
  bp.build(r.tri, r.x, r.body, 0.05);
  for (auto _ : state) benchmark::DoNotOptimize(bp.needs_rebuild(r.x));
  const auto n = static_cast<std::int64_t>(r.body.size());
  state.SetComplexityN(n);
  state.SetItemsProcessed(state.iterations() * n);
}
BENCHMARK(BM_BroadPhaseNeedsRebuild)
    ->RangeMultiplier(100)
    ->Range(1000, 1000000)
    ->Unit(benchmark::kMicrosecond)
    ->Complexity(benchmark::oN);

} // namespace
