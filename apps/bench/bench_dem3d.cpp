// Whole steps of the 3D DEM model (dem3d/Model3D), the figures issue 22
// sets targets for: block-steps per second in a packed basin (every block
// in face contact with its neighbours and the floor: the settled case's
// coordination), and the cost per body contact per step.
//
//   ./build/release/apps/rubble_bench --benchmark_filter='Dem3D' --benchmark_min_time=2
//
// Targets (issue 22, one core): at least 3e4 block-steps/s in a settled
// 2,000-block basin, at most 6 us per body contact per step.

#include "rubble/dem3d/model3d.h"
#include "rubble/mesh/blocks3d.h"

#include <benchmark/benchmark.h>

#include <algorithm>
#include <cmath>
#include <vector>

namespace {

using rubble::dem3d::BodySpec;
using rubble::dem3d::Model3D;
using rubble::dem3d::PlaneSpec;
using rubble::dem3d::Setup3D;

// nx x ny x nz cuboids of 0.4 x 0.3 x 0.1 m, spaced by their size less
// `squeeze` (a small overlap: every neighbour pair in face contact; gap
// > 0: apart), on a floor; ice, penalty 1e7 Pa, damping and friction on.
Model3D pile(int nx, int ny, int nz, double squeeze, int split) {
  const double a = 0.4, b = 0.3, c = 0.1;
  std::vector<BodySpec> bodies;
  for (int k = 0; k < nz; ++k)
    for (int j = 0; j < ny; ++j)
      for (int i = 0; i < nx; ++i) {
        BodySpec s;
        s.block = rubble::mesh::cuboid_block(a, b, c, split);
        rubble::mesh::move_block(
            s.block, {1, 0, 0, 0, 1, 0, 0, 0, 1},
            {i * (a - squeeze), j * (b - squeeze), k * (c - squeeze) - squeeze});
        bodies.push_back(std::move(s));
      }
  PlaneSpec floor;
  floor.name = "floor";
  Setup3D setup;
  setup.material_names = {"ice"};
  setup.density = {917};
  setup.contact.penalty = 1e7;
  setup.contact.damping = 1e7;
  setup.contact.friction = 0.3;
  return Model3D(std::move(bodies), {floor}, setup);
}

void run(benchmark::State& state, double squeeze, int split, int threads = 1) {
  const int n = static_cast<int>(state.range(0));
  Model3D m = pile(2 * n, 2 * n, n / 2 > 0 ? n / 2 : 1, squeeze, split);
  m.set_threads(threads);
  const double dt = 0.5 * m.step_bound().dt;
  for (int i = 0; i < 5; ++i) m.step(dt); // warm: lists, frames, histories
  std::int64_t contacts = 0, steps = 0;
  for (auto _ : state) {
    m.step(dt);
    contacts += m.contact_stats().active_pairs + m.contact_stats().plane_contacts;
    ++steps;
  }
  const double blocks = m.num_bodies();
  state.counters["blocks"] = blocks;
  state.counters["contacts_per_step"] = static_cast<double>(contacts) / steps;
  state.counters["block_steps_per_s"] =
      benchmark::Counter(blocks * steps, benchmark::Counter::kIsRate);
  const Model3D::Memory mem = m.memory();
  state.counters["B_per_block"] = static_cast<double>(mem.bodies + mem.meshes) / blocks;
  state.counters["B_per_pair"] = static_cast<double>(mem.contact) /
                                 static_cast<double>(std::max<std::int64_t>(1, mem.num_pairs));
  state.counters["s_per_contact"] = benchmark::Counter(
      static_cast<double>(contacts), benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}

// Packed: neighbours overlap by 0.1 mm (every face in contact); each block
// split into 6 tetrahedra (Kuhn) or 5 (a central one and four corners).
void BM_Dem3DPackedPile(benchmark::State& state) {
  run(state, 1e-4, static_cast<int>(state.range(1)));
}
// The packed 6-tetrahedron pile with the body-pair pass on two threads.
void BM_Dem3DPackedPileTwoThreads(benchmark::State& state) {
  run(state, 1e-4, 6, 2);
}
// Loose: 5 cm gaps (no contacts): the step's cost per block alone.
void BM_Dem3DLoosePile(benchmark::State& state) {
  run(state, -0.05, 5);
}

BENCHMARK(BM_Dem3DPackedPile)
    ->Args({4, 6})
    ->Args({10, 6})
    ->Args({4, 5})
    ->Args({10, 5})
    ->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Dem3DPackedPileTwoThreads)
    ->Arg(4)
    ->Arg(10)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();
BENCHMARK(BM_Dem3DLoosePile)->Arg(4)->Arg(10)->Unit(benchmark::kMillisecond);

} // namespace
