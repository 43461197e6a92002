// Threads (OpenMP) in the 2D step: wall time per step on 1 and 2 threads
// (Model2D::set_threads), and the machine's own ceiling, an embarrassingly
// parallel loop, so that a speed-up can be read against what the machine
// gives at that moment (a shared virtual machine: docs/performance.md,
// "Threads").
//
//   OMP_WAIT_POLICY=passive ./build/release/apps/rubble_bench --benchmark_filter=Threads
//
// (passive: see apps/threads_env.h; the programs set it themselves, a
// benchmark run must be given it.) Times are wall times (UseRealTime): CPU
// time sums the threads.
#include "../reference2d.h"

#include <benchmark/benchmark.h>

#include <cmath>

using namespace rubble;

namespace {

// The ceiling: 2e7 square roots split among the threads, nothing shared.
void BM_ThreadsCeiling(benchmark::State& state) {
  const int threads = static_cast<int>(state.range(0));
  for (auto _ : state) {
    double s = 0;
#pragma omp parallel for num_threads(threads) reduction(+ : s) schedule(static)
    for (long i = 0; i < 20'000'000L; ++i) s += std::sqrt(static_cast<double>(i));
    benchmark::DoNotOptimize(s);
  }
}
BENCHMARK(BM_ThreadsCeiling)->Arg(1)->Arg(2)->UseRealTime()->Unit(benchmark::kMillisecond);

// Problem (a): the free block of ~N cells, threaded element pass and update.
void BM_ThreadsBlock(benchmark::State& state) {
  const auto grid = reference::block_grid(state.range(0));
  const auto mesh = reference::block_mesh(grid);
  solve::Model2D model(mesh, reference::block_setup());
  model.set_threads(static_cast<int>(state.range(1)));
  reference::set_block_velocity(model);
  const double dt = model.step_limits().limit();
  for (int k = 0; k < 20; ++k) model.step(dt);
  for (auto _ : state) model.step(dt);
  state.SetItemsProcessed(state.iterations() * mesh.num_cells());
}
BENCHMARK(BM_ThreadsBlock)
    ->ArgsProduct({{20000, 80000}, {1, 2}})
    ->UseRealTime()
    ->Unit(benchmark::kMillisecond);

// Problem (b) (side 20) and the 20k pile (side 25): contact-dominated.
void BM_ThreadsPile(benchmark::State& state) {
  reference::PileOptions o;
  o.columns = o.rows = static_cast<int>(state.range(0));
  const auto mesh = reference::pile_mesh(o);
  solve::Model2D model(mesh, reference::pile_setup(o));
  model.set_threads(static_cast<int>(state.range(1)));
  reference::set_pile_velocities(model, o);
  const double dt = reference::pile_step_fraction * model.step_limits().element;
  for (int k = 0; k < 200; ++k) model.step(dt);
  for (auto _ : state) model.step(dt);
  state.SetItemsProcessed(state.iterations() * o.num_block_cells());
}
BENCHMARK(BM_ThreadsPile)
    ->ArgsProduct({{20, 25}, {1, 2}})
    ->UseRealTime()
    ->Unit(benchmark::kMillisecond);

} // namespace
