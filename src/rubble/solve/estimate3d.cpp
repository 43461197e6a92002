// What a 3D run will cost (run3d.h, estimate_run3d).
#include "rubble/common/error.h"
#include "rubble/common/format.h"
#include "rubble/mesh/blocks3d.h"
#include "rubble/solve/run3d.h"

#include <chrono>
#include <cmath>

namespace rubble::solve {

namespace {

using clock = std::chrono::steady_clock;

// Seconds per step over at least 20 steps and 0.3 s, at most 2000 steps;
// `after` runs after each step (outside the timing is not needed: it is
// cheap next to a step).
template <class After>
double time_steps(dem3d::Model3D& m, double dt, std::int64_t& steps, After after) {
  steps = 0;
  const auto t0 = clock::now();
  double wall = 0;
  while (steps < 2000 && (steps < 20 || wall < 0.3)) {
    m.step(dt);
    after(m);
    ++steps;
    wall = std::chrono::duration<double>(clock::now() - t0).count();
  }
  return wall / static_cast<double>(steps);
}

// The calibration array of block type `b` (5 x 5 x 5 at `spacing`): the
// interior's cells with i + j + k even free, the rest fixed.
dem3d::Model3D array_of(const scene::Block3DSpec& b, const double* spacing,
                        const dem3d::Setup3D& setup, std::int32_t material) {
  std::vector<dem3d::BodySpec> bodies;
  for (int k = 0; k < 5; ++k)
    for (int j = 0; j < 5; ++j)
      for (int i = 0; i < 5; ++i) {
        dem3d::BodySpec body;
        body.material = material;
        const bool interior = i > 0 && i < 4 && j > 0 && j < 4 && k > 0 && k < 4;
        body.kind =
            interior && (i + j + k) % 2 == 0 ? dem3d::BodyKind::free : dem3d::BodyKind::fixed;
        body.block = mesh::cuboid_block(b.size[0], b.size[1], b.size[2], 6, b.divisions[0],
                                        b.divisions[1], b.divisions[2]);
        mesh::move_block(body.block, {1, 0, 0, 0, 1, 0, 0, 0, 1},
                         {i * spacing[0] - b.size[0] / 2, j * spacing[1] - b.size[1] / 2,
                          k * spacing[2] - b.size[2] / 2});
        bodies.push_back(std::move(body));
      }
  dem3d::Setup3D dry = setup;
  dry.water = false;
  dry.gravity = {0, 0, 0};
  return dem3d::Model3D(std::move(bodies), {}, dry);
}

} // namespace

RunEstimate3D estimate_run3d(const scene::Scene& s, int threads,
                             const std::filesystem::path& from) {
  Model3DInput in = model3d_input(s);
  const dem3d::Setup3D setup = in.setup;
  dem3d::Model3D model(std::move(in.bodies), std::move(in.planes), in.setup);
  model.set_threads(threads);
  RunEstimate3D e;
  const dem3d::StepBound3D bound = model.initial_step_bound();
  e.bound = bound.dt;
  e.dt = s.time.dt > 0 ? s.time.dt : s.time.safety * bound.dt;
  if (!std::isfinite(e.dt) || !(e.dt > 0))
    throw InputError(cat(s.source, ": no contact can limit the time step (a single block "
                                   "without planes, or no free block); set time.dt"));
  if (s.time.dt > bound.dt && !s.time.allow_unstable)
    throw InputError(cat(s.source, ": key 'time.dt' = ", s.time.dt, " s is above the stable bound ",
                         bound.dt, " s"));
  const double settle = s.dem3d->settle ? s.dem3d->settle_max_duration : 0.0;
  e.steps = static_cast<std::int64_t>(std::ceil((settle + s.time.duration) / e.dt));
  e.blocks = model.num_bodies();
  for (std::int32_t b = 0; b < model.num_bodies(); ++b)
    e.free_blocks += model.kind(b) == dem3d::BodyKind::free;
  double phase = s.dem3d->settle ? 0 : 1;
  if (!from.empty()) { // the rest of the run from a checkpoint's state
    const Checkpoint3D cp = read_checkpoint3d(from);
    model.restore(cp.state);
    phase = cp.phase;
    const double end = phase == 0 ? settle + s.time.duration : cp.test_start + s.time.duration;
    if (cp.step > 0) e.dt = std::min(e.dt, cp.step); // the step the run goes on with
    e.steps = static_cast<std::int64_t>(std::ceil(std::max(0.0, end - model.time()) / e.dt));
    e.from_checkpoint = true;
  }
  // The state as the run steps it: while settling the moving bodies held,
  // the settling's damping on.
  if (phase == 0) {
    model.set_motion_scale(0);
    model.set_mass_damping(s.dem3d->settle_damping);
  }
  std::int64_t contacts = 0;
  e.initial_step = time_steps(model, e.dt, e.sample_steps, [&](const dem3d::Model3D& m) {
    contacts += m.contact_stats().active_pairs;
  });
  e.initial_contacts = contacts / std::max<std::int64_t>(1, e.sample_steps);
  e.memory = model.memory();
  // The contact cost on the packed array of the first free block type.
  const scene::Block3DSpec* type = nullptr;
  for (const auto& b : s.dem3d->blocks)
    if (!type && s.dem3d->materials.at(b.material).motion == "free" &&
        b.count[0] * b.count[1] * b.count[2] > 0)
      type = &b;
  e.settled_step = e.initial_step;
  if (type && !e.from_checkpoint) {
    std::int32_t material = 0;
    for (const auto& entry : s.dem3d->materials) {
      if (entry.first == type->material) break;
      ++material;
    }
    int div = std::max({type->divisions[0], type->divisions[1], type->divisions[2]});
    const double edge = std::min({type->size[0], type->size[1], type->size[2]});
    const double overlap = 2e-3 * edge / div;
    const double packed[3] = {type->size[0] - overlap, type->size[1] - overlap,
                              type->size[2] - overlap};
    const double apart[3] = {1.5 * type->size[0], 1.5 * type->size[1], 1.5 * type->size[2]};
    dem3d::Model3D a = array_of(*type, packed, setup, material);
    dem3d::Model3D f = array_of(*type, apart, setup, material);
    a.set_threads(threads);
    f.set_threads(threads);
    std::int64_t na = 0, nf = 0, pairs = 0;
    const double ta = time_steps(
        a, e.dt, na, [&](const dem3d::Model3D& m) { pairs += m.contact_stats().active_pairs; });
    const double tf = time_steps(f, e.dt, nf, [](const dem3d::Model3D&) {});
    e.calibration_pairs = pairs / std::max<std::int64_t>(1, na);
    if (e.calibration_pairs > 0)
      e.contact_cost = std::max(0.0, ta - tf) / static_cast<double>(e.calibration_pairs);
    const double settled = 0.5 * e.coordination * static_cast<double>(e.free_blocks);
    e.settled_step =
        e.initial_step +
        e.contact_cost * std::max(0.0, settled - static_cast<double>(e.initial_contacts));
  }
  e.wall = e.settled_step * static_cast<double>(e.steps);
  return e;
}

} // namespace rubble::solve
