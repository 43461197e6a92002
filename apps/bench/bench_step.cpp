// Whole explicit steps of the 2D FEM-DEM model (rubble::solve::Model2D: CST
// element pass, contact broad and narrow phase with friction, gravity,
// leapfrog update; thesis chapter 3) on rubble piles of about 2e3, 2e4 and
// 8e4 triangles: n x n blocks of 4 x 4 squares (32 triangles, 0.05 m side)
// 1 mm apart above a fixed floor slab, with random initial velocities of up
// to 5 m/s, so that the blocks collide (apps/reference2d.h, problem (b) with
// n = 8, 25, 50). One benchmark iteration is one step at 0.2 of the element
// limit; items/s is element-steps per second over the deformable cells.
// Target: 20k pile under 4 ms per step on one core (5 M element-steps/s).
//
// Variants, so that the cost of contact can be read off:
//   BM_StepPile       the pile (contact from the first steps);
//   BM_StepSpread     the same blocks 0.05 m apart: the contact pass runs
//                     (rebuild checks, binning) but finds no pairs;
//   BM_StepNoContact  the same spread blocks with penalty 0: no contact pass.
//
//   ./build/rel/apps/rubble_bench --benchmark_filter=BM_Step
//
// Each benchmark first runs warm_steps untimed steps from the initial state
// (broad phase built, first collisions under way), then a fixed number of
// timed steps, so a run always times the same stretch of the motion.

#include "../reference2d.h"

#include <benchmark/benchmark.h>

#include <cstdint>

namespace {

using namespace rubble;

constexpr int warm_steps = 100;

// Timed steps per size: a few seconds per benchmark on this machine at most.
std::int64_t timed_steps(int side) {
  return side <= 8 ? 1000 : side <= 25 ? 200 : 50;
}

void run(benchmark::State& state, double gap, bool contact) {
  reference::PileOptions o;
  o.columns = o.rows = static_cast<int>(state.range(0));
  o.gap = gap;
  o.contact = contact;
  const auto mesh = reference::pile_mesh(o);
  solve::Model2D model(mesh, reference::pile_setup(o));
  reference::set_pile_velocities(model, o);
  const double dt = reference::pile_step_fraction * model.step_limits().element;
  for (int k = 0; k < warm_steps; ++k) model.step(dt);
  std::int64_t pairs = 0;
  for (auto _ : state) {
    model.step(dt);
    pairs += model.active_pairs();
  }
  const auto cells = o.num_block_cells();
  state.SetItemsProcessed(state.iterations() * cells);
  state.counters["cells"] = static_cast<double>(cells);
  state.counters["active_pairs"] =
      static_cast<double>(pairs) /
      static_cast<double>(std::max<std::int64_t>(1, state.iterations()));
}

void BM_StepPile(benchmark::State& state) {
  run(state, 1e-3, true);
}
void BM_StepSpread(benchmark::State& state) {
  run(state, 0.05, true);
}
void BM_StepNoContact(benchmark::State& state) {
  run(state, 0.05, false);
}

} // namespace

// Google Benchmark fixes iterations per registration, not per argument.
#define RUBBLE_STEP_SIZES(fn)                                                                      \
  BENCHMARK(fn)->Arg(8)->Iterations(timed_steps(8))->Unit(benchmark::kMillisecond);                \
  BENCHMARK(fn)->Arg(25)->Iterations(timed_steps(25))->Unit(benchmark::kMillisecond);              \
  BENCHMARK(fn)->Arg(50)->Iterations(timed_steps(50))->Unit(benchmark::kMillisecond)

RUBBLE_STEP_SIZES(BM_StepPile);
RUBBLE_STEP_SIZES(BM_StepSpread);
RUBBLE_STEP_SIZES(BM_StepNoContact);
