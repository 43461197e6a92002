// The 2D model's setup from the scene, and the run estimate (run.h).

#include "rubble/solve/run.h"

#include "rubble/common/error.h"
#include "rubble/common/format.h"
#include "rubble/scene/build.h"
#include "rubble/solve/model2d.h"
#include "rubble/solve/run_checks.h"

#include <chrono>
#include <cmath>

namespace rubble::solve {

using namespace detail;

ModelSetup model_setup(const scene::Scene& s, const mesh::Mesh& mesh) {
  ModelSetup m;
  double max_young = 0;
  for (const auto& name : mesh.material_names()) {
    const auto& spec = s.materials.at(name);
    m.materials.push_back(
        fem::plane_strain(spec.young, spec.poisson, spec.viscosity, spec.density));
    m.kind.push_back(spec.prescribed() ? BodyKind::prescribed
                     : spec.rigid      ? BodyKind::rigid
                                       : BodyKind::deformable);
    m.velocity.push_back({spec.motion == "velocity" ? spec.velocity[0] : 0.0,
                          spec.motion == "velocity" ? spec.velocity[1] : 0.0});
    if (!spec.prescribed()) max_young = std::max(max_young, spec.young);
  }
  m.penalty = s.contact.penalty > 0 ? s.contact.penalty : 10 * max_young;
  m.friction = s.contact.friction;
  m.v_reg = s.contact.v_reg;
  m.friction_model = s.contact.friction_model == "regularized" ? contact::FrictionModel::regularized
                                                               : contact::FrictionModel::stick_slip;
  m.contact_damping = s.contact.damping;
  m.margin = s.contact.margin;
  // Pair laws of materials the mesh has (a scene may name a material its
  // mesh does not use).
  for (const auto& pair : s.contact.pairs) {
    const auto& names = mesh.material_names();
    const auto a = std::find(names.begin(), names.end(), pair.materials[0]);
    const auto b = std::find(names.begin(), names.end(), pair.materials[1]);
    if (a == names.end() || b == names.end()) continue;
    m.pair_laws.push_back({{static_cast<std::int32_t>(a - names.begin()),
                            static_cast<std::int32_t>(b - names.begin())},
                           pair.penalty > 0 ? pair.penalty : m.penalty,
                           pair.friction,
                           pair.damping});
  }
  for (const auto& [name, spec] : s.boundaries) {
    const mesh::BoundaryGroup* g = mesh.find_boundary(name);
    if (!g) {
      std::string known;
      for (const auto& b : mesh.boundaries()) known += (known.empty() ? "" : ", ") + b.name;
      throw InputError(cat(s.source, ": [boundaries.", name, "]: the mesh has no group 'boundary:",
                           name, "' (it has: ", known.empty() ? "none" : known, ")"));
    }
    BoundaryMotion bm{name, {}, {spec.velocity[0], spec.velocity[1]}};
    for (const auto& f : g->facets)
      for (auto n : mesh.facet_node_ids(f)) bm.nodes.push_back(n);
    std::sort(bm.nodes.begin(), bm.nodes.end());
    bm.nodes.erase(std::unique(bm.nodes.begin(), bm.nodes.end()), bm.nodes.end());
    m.boundaries.push_back(std::move(bm));
  }
  for (const auto& [name, spec] : s.interfaces) {
    bonds::InterfaceProperties p;
    p.bonded = spec.bonded;
    p.sigma_cr = spec.sigma_cr;
    p.tau_cr = spec.tau_cr;
    p.fracture_energy = spec.fracture_energy;
    p.spread = spec.spread == "lognormal" ? bonds::Spread::lognormal
               : spec.spread == "uniform" ? bonds::Spread::uniform
                                          : bonds::Spread::none;
    p.spread_width = spec.spread_width;
    m.interfaces[name] = p;
  }
  m.bond_law.law = s.bonds.law == "work_conjugate" ? bonds::CohesiveLaw::work_conjugate
                                                   : bonds::CohesiveLaw::as_printed;
  m.bond_law.shift_fraction = s.bonds.shift_fraction;
  m.seed = s.seed;
  m.gravity = s.environment.gravity;
  m.water = s.environment.water;
  m.water_density = s.environment.water_density;
  m.water_level = s.environment.water_level;
  m.drag_linear = s.environment.drag_linear;
  m.drag_quadratic = s.environment.drag_quadratic;
  m.mass_scale = s.time.mass_scale;
  m.sleep.enabled = s.sleep.enabled;
  m.sleep.speed = s.sleep.speed;
  m.sleep.time = s.sleep.time;
  m.sleep.distance = s.sleep.distance;
  m.sleep.interval = static_cast<std::int32_t>(s.sleep.interval);
  return m;
}

RunEstimate estimate_run(const scene::Scene& s, int threads) {
  if (s.dimension == 3)
    throw InputError(cat(s.source, ": --estimate is for 2D scenes; a 3D run prints its step and "
                                   "rate as it starts"));
  using clock = std::chrono::steady_clock;
  const auto mesh = scene::build_mesh(s);
  Model2D model(mesh, model_setup(s, mesh));
  model.set_threads(threads);
  check_initial_overlap(s, mesh, model);
  RunEstimate e;
  const StepLimits lim = model.step_limits();
  e.limit = lim.limit();
  e.dt = s.time.dt > 0 ? s.time.dt : s.time.safety * e.limit;
  if (!std::isfinite(e.dt) || e.dt <= 0)
    throw InputError(cat(s.source, ": no stable time step can be computed: set time.dt"));
  if (s.time.dt > e.limit && !s.time.allow_unstable)
    throw InputError(cat(s.source, ": key 'time.dt' = ", s.time.dt, " s is above the stable limit ",
                         e.limit, " s"));
  const double settle = s.settle.enabled ? s.settle.max_duration : 0.0;
  e.steps = static_cast<std::int64_t>(std::ceil((settle + s.time.duration) / e.dt));
  e.cells = mesh.num_cells();
  e.element_steps = static_cast<double>(e.steps) * static_cast<double>(e.cells);
  // A sample under the run's loads (gravity and buoyancy on, bonds held):
  // at least 20 steps and 0.3 s of wall time, at most 2000 steps.
  model.set_bonds_breakable(false);
  if (s.settle.enabled)
    model.set_mass_damping(s.settle.damping > 0 ? s.settle.damping : 2.0 / s.settle.ramp);
  const auto t0 = clock::now();
  double wall = 0;
  while (e.sample_steps < 2000 && (e.sample_steps < 20 || wall < 0.3)) {
    model.step(e.dt);
    ++e.sample_steps;
    wall = std::chrono::duration<double>(clock::now() - t0).count();
  }
  e.seconds_per_step = wall / static_cast<double>(e.sample_steps);
  e.memory = model.memory();
  e.wall = e.seconds_per_step * static_cast<double>(e.steps);
  return e;
}

} // namespace rubble::solve
