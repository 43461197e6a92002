// Threads (OpenMP) in the 2D step: wall time per step on 1 and 2 threads
// (Model2D::set_threads), and the machine's own ceiling, an embarrassingly
// parallel loop, so that a speed-up can be read against what the machine
// gives at that moment (a shared virtual machine:
// docs/developer/benchmarks.md, "Two threads").
//
//   OMP_WAIT_POLICY=passive ./build/release/apps/rubble_bench --benchmark_filter=Threads
//
// or, for docs/developer/benchmarks.md, apps/bench/threads_figures.sh (repetitions
// interleaved, fastest and median of each).
//
// (passive: see apps/threads_env.h; the programs set it themselves, a
// benchmark run must be given it.) Times are wall times (UseRealTime): CPU
// time sums the threads.
#include "../reference2d.h"
#include "rubble/common/threads.h"
#include "rubble/contact/broad_phase.h"
#include "rubble/mesh/gmsh_io.h"

#include <benchmark/benchmark.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <string>
#include <vector>

#ifdef _OPENMP
#include <omp.h>
#endif

using namespace rubble;

namespace {

// On this shared machine a figure moves with what else runs; with
// --benchmark_repetitions=N --benchmark_enable_random_interleaving=true the
// 1- and 2-thread repetitions are spread over the same stretch of time, and
// the fastest repetition ("_min") is the one least disturbed.
double minimum(const std::vector<double>& v) {
  return v.empty() ? 0.0 : *std::min_element(v.begin(), v.end());
}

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
BENCHMARK(BM_ThreadsCeiling)
    ->Arg(1)
    ->Arg(2)
    ->UseRealTime()
    ->Unit(benchmark::kMillisecond)
    ->ComputeStatistics("min", minimum);

// The memory ceiling: what two threads can gain on a pass that streams
// memory rather than computes. A leapfrog-like update v += dt a, x += dt v
// over n nodes (2 doubles each of a, v, x: 48 B per node), one parallel
// region per sweep, as the step's node loops; n = 10^4 is problem (b)'s
// node count (480 kB, beyond a core's L2 with the rest of a step's data),
// 10^6 goes to main memory.
void BM_ThreadsStreamCeiling(benchmark::State& state) {
  const auto n = static_cast<std::int64_t>(state.range(0));
  const int threads = static_cast<int>(state.range(1));
  // Larger than the last-level cache's share, so that each sweep reads from
  // where a step's node arrays sit: three arrays per sweep, the sweep over
  // a window that moves through 8 such sets (4 MB at n = 10^4).
  constexpr int sets = 8;
  std::vector<double> a(2 * n * sets, 1.0), v(2 * n * sets, 0.0), x(2 * n * sets, 0.0);
  const double dt = 1e-6;
  int k = 0;
  for (auto _ : state) {
    double* pa = a.data() + 2 * n * k;
    double* pv = v.data() + 2 * n * k;
    double* px = x.data() + 2 * n * k;
#pragma omp parallel for num_threads(threads) schedule(static)
    for (std::int64_t i = 0; i < 2 * n; ++i) {
      pv[i] += dt * pa[i];
      px[i] += dt * pv[i];
    }
    benchmark::ClobberMemory();
    k = (k + 1) % sets;
  }
  state.SetBytesProcessed(state.iterations() * n * 2 * 8 * 5); // 3 reads, 2 writes
}
BENCHMARK(BM_ThreadsStreamCeiling)
    ->ArgsProduct({{10000, 1000000}, {1, 2}})
    ->UseRealTime()
    ->Unit(benchmark::kMicrosecond)
    ->ComputeStatistics("min", minimum);

// What synchronising two threads costs on this machine: an empty parallel
// region (the fork and join of every threaded pass), a barrier inside one
// region (the cost of a phase boundary when passes share a region), and
// one cache line handed to the other core and back (the unit of every
// value one thread writes and the other reads). Run with the policy in the
// environment (OMP_WAIT_POLICY=active GOMP_SPINCOUNT=10000: spinning, as
// `--wait spin`): passive waiting adds a futex wake-up to each region.
void BM_ThreadsRegionCost(benchmark::State& state) {
  for (auto _ : state) {
#pragma omp parallel num_threads(2)
    { benchmark::ClobberMemory(); }
  }
}
BENCHMARK(BM_ThreadsRegionCost)->UseRealTime()->Unit(benchmark::kMicrosecond);

// Per iteration: one region holding 16 barriers (subtract one region).
void BM_ThreadsBarrierCost(benchmark::State& state) {
  for (auto _ : state) {
#pragma omp parallel num_threads(2)
    {
      for (int k = 0; k < 16; ++k) {
#pragma omp barrier
      }
    }
  }
  // Seconds per barrier (with the region's share: read it against
  // BM_ThreadsRegionCost).
  state.counters["s_per_barrier"] = benchmark::Counter(
      16, benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
}
BENCHMARK(BM_ThreadsBarrierCost)->UseRealTime()->Unit(benchmark::kMicrosecond);

// A cache line's round trip: thread 1 waits for a flag, then answers on a
// second line; per iteration 1,000 round trips (two line transfers each).
void BM_ThreadsLineRoundTrip(benchmark::State& state) {
  struct alignas(64) Line {
    std::atomic<std::int64_t> v{0};
  };
  Line go, done;
  std::int64_t k = 0;
#ifndef _OPENMP
  state.SkipWithError("needs two OpenMP threads");
  return;
#endif
  for (auto _ : state) {
#pragma omp parallel num_threads(2)
    {
      const bool answer = rubble::thread_id() == 1;
      for (int i = 1; i <= 1000; ++i) {
        const std::int64_t want = k + i;
        if (answer) {
          while (go.v.load(std::memory_order_acquire) != want) {
          }
          done.v.store(want, std::memory_order_release);
        } else {
          go.v.store(want, std::memory_order_release);
          while (done.v.load(std::memory_order_acquire) != want) {
          }
        }
      }
    }
    k += 1000;
  }
  state.SetItemsProcessed(state.iterations() * 1000);
}
BENCHMARK(BM_ThreadsLineRoundTrip)->UseRealTime()->Unit(benchmark::kMicrosecond);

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
    ->Unit(benchmark::kMillisecond)
    ->ComputeStatistics("min", minimum);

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
    ->Unit(benchmark::kMillisecond)
    ->ComputeStatistics("min", minimum);

void BM_ThreadsBondedPile(benchmark::State& state) {
  const auto n = static_cast<int>(state.range(0));
  const bool weak = state.range(1) != 0;
  const auto mesh = reference::bonded_pile_mesh(n);
  solve::Model2D model(mesh, reference::bonded_pile_setup(mesh, weak));
  model.set_threads(static_cast<int>(state.range(2)));
  reference::set_bonded_pile_velocities(model, mesh);
  const double dt = 0.2 * model.step_limits().limit();
  for (int k = 0; k < (weak ? 200 : 20); ++k) model.step(dt);
  const auto c0 = model.bond_counts();
  const solve::Model2D::PassTimes p0 = model.pass_times();
  for (auto _ : state) model.step(dt);
  const auto c1 = model.bond_counts();
  // Where a step's time went [us per step] (Model2D::PassTimes).
  const solve::Model2D::PassTimes& p1 = model.pass_times();
  const double us = 1e6 / static_cast<double>(state.iterations());
  state.counters["elem_us"] = us * (p1.elements - p0.elements);
  state.counters["contact_us"] = us * (p1.contact + p1.broad_phase - p0.contact - p0.broad_phase);
  state.counters["bonds_us"] = us * (p1.bonds - p0.bonds);
  state.counters["loads_us"] = us * (p1.body_loads - p0.body_loads);
  state.counters["update_us"] = us * (p1.update - p0.update);
  std::int64_t cells = 0;
  for (std::int32_t c = 0; c < mesh.num_cells(); ++c)
    cells += mesh.material_names()[mesh.body_material()[mesh.cell_body()[c]]] != "floor";
  state.SetItemsProcessed(state.iterations() * cells);
  state.counters["cells"] = static_cast<double>(cells);
  state.counters["pairs"] = static_cast<double>(model.memory().num_pairs);
  state.counters["excluded"] = static_cast<double>(model.contact_exclusions().size());
  state.counters["bond_points"] = model.bond_points().size();
  state.counters["softening"] = c1.softening;
  state.counters["intact_lost"] = c0.intact - c1.intact; // released during the timed steps
  state.counters["broke"] = c1.broken - c0.broken;
}
// A fixed number of timed steps: the weak pile's state (points softening and
// breaking) then is the same for 1 and 2 threads.
BENCHMARK(BM_ThreadsBondedPile)
    ->ArgsProduct({{25, 50}, {0, 1}, {1, 2}})
    ->Iterations(300)
    ->UseRealTime()
    ->Unit(benchmark::kMillisecond)
    ->ComputeStatistics("min", minimum);

// The broad phase alone on a large pile (problem (b)'s blocks, side s: 32 s^2
// triangles, all of them entered, 1 mm apart): a build, and the rebuild
// check, on 1 and 2 threads (thresholds 0).
void BM_ThreadsBroadPhase(benchmark::State& state) {
  reference::PileOptions o;
  o.columns = o.rows = static_cast<int>(state.range(0));
  const auto mesh = reference::pile_mesh(o);
  std::vector<std::int32_t> tri, body;
  for (std::int32_t c = 0; c < mesh.num_cells(); ++c) {
    const auto nodes = mesh.cells().links(c);
    tri.insert(tri.end(), nodes.begin(), nodes.end());
    body.push_back(mesh.cell_body()[c]);
  }
  std::vector<double> x;
  for (std::int32_t v = 0; v < mesh.num_nodes(); ++v)
    x.insert(x.end(), {mesh.x()[3 * v], mesh.x()[3 * v + 1]});
  contact::BroadPhase2D bp;
  bp.set_threads(static_cast<int>(state.range(2)), 0, 0);
  const double margin = 0.25 * o.block / o.cells_per_side;
  bp.build(tri, x, body, margin);
  const bool check = state.range(1) != 0;
  for (auto _ : state) {
    if (check) {
      benchmark::DoNotOptimize(bp.needs_rebuild(x));
    } else {
      bp.build(tri, x, body, margin);
      benchmark::DoNotOptimize(bp.pairs().data());
    }
    benchmark::ClobberMemory();
  }
  state.SetItemsProcessed(state.iterations() * static_cast<std::int64_t>(body.size()));
  state.counters["triangles"] = static_cast<double>(body.size());
  state.counters["pairs"] = static_cast<double>(bp.pairs().size());
}
BENCHMARK(BM_ThreadsBroadPhase)
    ->ArgsProduct({{60, 177}, {0, 1}, {1, 2}})
    ->UseRealTime()
    ->Unit(benchmark::kMillisecond)
    ->ComputeStatistics("min", minimum);

// The bond passes alone on n two-node points (node a of point i is node i,
// node b node n + i; random normals, lengths, masses and forces, as
// bench_bonds.cpp): pass 0 the tie pass and failure check of intact points
// (strong bonds), pass 1 the cohesive pass with every point softening.
// Threads 1 and 2, to place the bond-point threshold of Model2D.
void BM_ThreadsBondPasses(benchmark::State& state) {
  const auto n = static_cast<std::int32_t>(state.range(0));
  const bool softening = state.range(1) != 0;
  const int threads = static_cast<int>(state.range(2));
  Random rng(99);
  std::vector<std::int32_t> na(n), nb(n);
  std::vector<double> len(n), nrm(2 * static_cast<std::size_t>(n));
  for (std::int32_t i = 0; i < n; ++i) {
    na[i] = i;
    nb[i] = n + i;
    len[i] = rng.uniform(0.05, 0.2);
    const double th = rng.uniform(0.0, 2.0 * std::numbers::pi);
    nrm[2 * i] = std::cos(th);
    nrm[2 * i + 1] = std::sin(th);
  }
  const auto points = bonds::make_bond_points(2, 2 * n, na, nb, std::move(len), std::move(nrm),
                                              std::vector<std::int32_t>(n, 0));
  bonds::InterfaceProperties props;
  props.sigma_cr = softening ? 1.0 : 1e12;
  props.tau_cr = 0.5 * props.sigma_cr;
  props.fracture_energy = 1.0;
  const std::vector<std::string> names = {"default"};
  const auto strengths = bonds::assign_strengths(points, names, {{"default", props}}, 1);
  bonds::BondHistory h(points, strengths);
  bonds::TieWorkspace tws(points);
  bonds::CohesiveWorkspace cws(points);
  const bonds::LawParameters law;
  std::vector<double> m(2 * static_cast<std::size_t>(n)), f(4 * static_cast<std::size_t>(n)),
      x(f.size(), 0.0), a(f.size(), 0.0), hold(2 * static_cast<std::size_t>(n), 0.0);
  for (double& v : m) v = rng.uniform(1.0, 10.0);
  for (double& v : f) v = rng.uniform(-1e3, 1e3);
  constexpr double dt = 1e-5;
  if (softening) {
    // Release every point (weak bonds, pulled apart), then small openings.
    for (std::int32_t i = 0; i < n; ++i)
      for (int d = 0; d < 2; ++d) {
        f[2 * nb[i] + d] += 3e3 * points.normal[2 * i + d];
        f[2 * na[i] + d] -= 3e3 * points.normal[2 * i + d];
      }
    bonds::tie_pass(points, h.state, m, f, a, hold, tws);
    if (bonds::release_failed(points, strengths, law, hold, m, dt, h) != n) {
      state.SkipWithError("not every point released");
      return;
    }
    for (std::int32_t i = 0; i < n; ++i)
      for (int d = 0; d < 2; ++d) x[2 * nb[i] + d] = rng.uniform(-0.1, 0.1) * h.delta_f[i];
  }
  for (auto _ : state) {
    if (softening) {
      benchmark::DoNotOptimize(bonds::cohesive_pass(points, strengths, law, x, h, f, cws, threads));
    } else {
      bonds::tie_pass(points, h.state, m, f, a, hold, tws, threads);
      benchmark::DoNotOptimize(
          bonds::release_failed(points, strengths, law, hold, m, dt, h, threads));
    }
    benchmark::ClobberMemory();
  }
  state.SetItemsProcessed(state.iterations() * n);
}
BENCHMARK(BM_ThreadsBondPasses)
    ->ArgsProduct({{1000, 4000, 16000, 100000}, {0, 1}, {1, 2}})
    ->UseRealTime()
    ->Unit(benchmark::kMicrosecond)
    ->ComputeStatistics("min", minimum);

} // namespace
