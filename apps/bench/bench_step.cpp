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
//   BM_StepNoContact  the same spread blocks with penalty 0: no contact pass;
//   BM_StepPacked     the blocks at rest in a box (floor, side walls, lid),
//                     overlapping their neighbours and the box by 1 um (a
//                     penalty pressure of a few MPa): every block side in
//                     contact throughout, as in a settled, confined pile,
//                     where the loose pile has only some colliding corners.
//
//   ./build/rel/apps/rubble_bench --benchmark_filter=BM_Step
//
// Each benchmark first runs warm_steps untimed steps from the initial state
// (broad phase built, collisions under way), then timed_steps timed steps,
// so every run and every size times the same stretch of the motion.
// Counters: active_pairs (overlapping pairs per step, mean over the timed
// steps), candidates (broad-phase pairs at the end, i.e. narrow-phase calls
// per step).

#include "../reference2d.h"

#include "rubble/contact/broad_phase.h"

#include <benchmark/benchmark.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <vector>

namespace {

using namespace rubble;

// Steps 200-400 of the motion (0.10-0.20 ms): the blocks, 1 mm apart and
// approaching at up to 10 m/s, are then colliding in every size of pile.
constexpr int warm_steps = 200;
constexpr int timed_steps = 200;

// Candidate pairs the narrow phase is handed at the state x: Model2D keeps
// its broad phase private, so this redoes it the way Model2D does (surface
// triangles = cells with an edge no other cell of their body shares, as
// every body owns its nodes; margin a quarter of the mean surface edge).
// The count includes the few pairs of two prescribed bodies (floor and
// walls), which Model2D's loop skips before the kernel.
std::size_t candidate_pairs(const mesh::Mesh& mesh, std::span<const double> x) {
  const auto& cells = mesh.cells().array();
  std::vector<std::array<std::int32_t, 2>> edges;
  for (std::size_t k = 0; k < cells.size(); k += 3)
    for (int e = 0; e < 3; ++e) {
      const std::int32_t a = cells[k + e], b = cells[k + (e + 1) % 3];
      edges.push_back({std::min(a, b), std::max(a, b)});
    }
  std::sort(edges.begin(), edges.end());
  std::vector<std::int32_t> tri, body;
  double edge_sum = 0;
  std::int64_t edge_n = 0;
  for (std::size_t k = 0; k < cells.size(); k += 3) {
    bool surface = false;
    for (int e = 0; e < 3; ++e) {
      const std::int32_t a = cells[k + e], b = cells[k + (e + 1) % 3];
      const std::array<std::int32_t, 2> key{std::min(a, b), std::max(a, b)};
      const auto r = std::equal_range(edges.begin(), edges.end(), key);
      if (r.second - r.first == 1) {
        surface = true;
        const auto X = mesh.x(); // margin from the reference state, as in Model2D
        edge_sum += std::hypot(X[3 * a] - X[3 * b], X[3 * a + 1] - X[3 * b + 1]);
        ++edge_n;
      }
    }
    if (!surface) continue;
    tri.insert(tri.end(), &cells[k], &cells[k] + 3);
    body.push_back(mesh.cell_body()[k / 3]);
  }
  contact::BroadPhase2D bp;
  bp.build(tri, x, body, 0.25 * edge_sum / static_cast<double>(edge_n));
  return bp.pairs().size();
}

void run(benchmark::State& state, double gap, bool contact, double speed = 5.0,
         bool walls = false) {
  reference::PileOptions o;
  o.columns = o.rows = static_cast<int>(state.range(0));
  o.gap = gap;
  o.contact = contact;
  o.speed = speed;
  o.walls = walls;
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
  if (contact) state.counters["candidates"] = static_cast<double>(candidate_pairs(mesh, model.x()));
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
void BM_StepPacked(benchmark::State& state) {
  run(state, -1e-6, true, 0.0, true);
}

} // namespace

BENCHMARK(BM_StepPile)
    ->Arg(8)
    ->Arg(25)
    ->Arg(50)
    ->Iterations(timed_steps)
    ->Unit(benchmark::kMillisecond);
BENCHMARK(BM_StepSpread)
    ->Arg(8)
    ->Arg(25)
    ->Arg(50)
    ->Iterations(timed_steps)
    ->Unit(benchmark::kMillisecond);
BENCHMARK(BM_StepNoContact)
    ->Arg(8)
    ->Arg(25)
    ->Arg(50)
    ->Iterations(timed_steps)
    ->Unit(benchmark::kMillisecond);
BENCHMARK(BM_StepPacked)
    ->Arg(8)
    ->Arg(25)
    ->Arg(50)
    ->Iterations(timed_steps)
    ->Unit(benchmark::kMillisecond);
