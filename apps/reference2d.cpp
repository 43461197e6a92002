// `rubble_reference2d`: the 2D reference problems of issue 8, timed
// (definitions in apps/reference2d.h, figures in docs/developer/benchmarks.md).
//
//   rubble_reference2d a [--cells N]   one free elastic block, ~N triangles
//                                      (default 20,000), 2,000 steps at the
//                                      stable step, no output
//   rubble_reference2d b [--side N]    400 blocks of 32 triangles above a
//                                      fixed floor, 2,000 steps at 0.2 of the
//                                      element limit, contact dominating
//                                      (--side 25: the 20k pile of bench_step)
//   common options: --steps N (default 2,000), --eta ETA (material damping
//   of the blocks [Pa s], default 0); b also --friction MU (default 0.3)
//   and --friction-model stick_slip|regularized (default stick_slip);
//   --numbering input|hilbert|shuffled: the mesh as built (row by row, block
//   by block; default), along the Hilbert curve (mesh/reorder.h), or
//   randomly shuffled (seed 1), to time the effect of the numbering.
//
// Each prints the problem, the step and its limits, the wall time of the
// stepping loop alone (model construction excluded) and element-steps per
// second (deformable cells x steps / wall time), plus the energy balance as a
// check that the run was physical. (a) also times the CST pass alone on the
// final state, which is what its 50 M/s target is about.
//
// Exit codes: 0 success, 2 bad input, 1 a failed run or internal error.

#include "reference2d.h"
#include "threads_env.h"

#include "rubble/common/error.h"
#include "rubble/common/format.h"
#include "rubble/common/sanitizer_support.h"
#include "rubble/fem/cst.h"
#include "rubble/mesh/reorder.h"

#include <CLI/CLI.hpp>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <ctime>
#include <iostream>
#include <numeric>

using namespace rubble;

namespace {

using Clock = std::chrono::steady_clock;

// The machine is shared: wall time is what the issue asks for, the
// process's CPU time shows how much of it other processes took.
struct Stopwatch {
  Clock::time_point wall0 = Clock::now();
  std::clock_t cpu0 = std::clock();
  double wall() const { return std::chrono::duration<double>(Clock::now() - wall0).count(); }
  double cpu() const { return static_cast<double>(std::clock() - cpu0) / CLOCKS_PER_SEC; }
};

struct Timing {
  double wall = 0, cpu = 0;
  std::int64_t steps = 0;
};

// Steps the model `steps` times; energies are requested only at the first
// and the last step, as a run with output off would (they cost a cell pass).
Timing run_steps(solve::Model2D& model, double dt, std::int64_t steps) {
  model.request_energy();
  const Stopwatch sw;
  for (std::int64_t k = 0; k < steps; ++k) {
    if (k == steps - 1) model.request_energy();
    model.step(dt);
  }
  return {sw.wall(), sw.cpu(), steps};
}

void print_rate(const char* what, std::int64_t cells, const Timing& t) {
  const double work = static_cast<double>(cells) * static_cast<double>(t.steps);
  std::printf("%-22s %.3f s wall for %lld steps (%.3f ms/step), %.2f M element-steps/s; "
              "CPU %.3f s (%.2f M/s)\n",
              what, t.wall, static_cast<long long>(t.steps),
              1e3 * t.wall / static_cast<double>(t.steps), t.wall > 0 ? work / t.wall / 1e6 : 0.0,
              t.cpu, t.cpu > 0 ? work / t.cpu / 1e6 : 0.0);
}

// Where a step's time went (Model2D::PassTimes), per step.
void print_passes(const solve::Model2D& m, std::int64_t steps) {
  const auto& p = m.pass_times();
  const double k = 1e3 / static_cast<double>(std::max<std::int64_t>(steps, 1));
  std::printf("pass times [ms/step]   elements %.4f, broad phase %.4f, contact %.4f, bonds %.4f, "
              "body loads %.4f, update %.4f, energies %.4f, other %.4f\n",
              k * p.elements, k * p.broad_phase, k * p.contact, k * p.bonds, k * p.body_loads,
              k * p.update, k * p.energies, k * p.other);
}

int g_threads = 1;           // --threads
std::string g_wait = "auto"; // --wait
bool g_thread_all = false;   // --thread-all: every pass threaded, whatever its size

std::string g_numbering = "input"; // --numbering

// Renumbers the mesh as --numbering asks (bodies keep their ids).
void renumber(mesh::Mesh& m) {
  if (g_numbering == "hilbert") mesh::hilbert_reorder(m);
  if (g_numbering == "shuffled") m = mesh::permute(m, mesh::random_order(m, 1));
}

// A checksum of the final state, printed in full: runs with different
// thread counts must agree to the last digit.
void print_checksum(const solve::Model2D& m) {
  double sx = 0, sv = 0;
  for (double x : m.x()) sx += std::abs(x);
  for (double v : m.v()) sv += std::abs(v);
  std::printf("state checksum         sum |x| %.17g m, sum |v| %.17g m/s\n", sx, sv);
}

void print_memory(const solve::Model2D& m) {
  const auto u = m.memory();
  std::printf(
      "memory                 %.1f MiB of model arrays: %.0f B per node, %.0f B per cell, "
      "%.0f B per candidate pair (%lld pairs); mesh %.1f MiB\n",
      static_cast<double>(u.total()) / 1048576.0,
      static_cast<double>(u.nodes) / static_cast<double>(std::max<std::int64_t>(1, u.num_nodes)),
      static_cast<double>(u.cells) / static_cast<double>(std::max<std::int64_t>(1, u.num_cells)),
      static_cast<double>(u.pairs) / static_cast<double>(std::max<std::int64_t>(1, u.num_pairs)),
      static_cast<long long>(u.num_pairs), static_cast<double>(u.mesh) / 1048576.0);
}

void print_energy(const solve::Model2D& m) {
  const auto& e = m.energies();
  std::printf("energy at step %lld    kinetic %.6g, strain %.6g, contact %.6g, gravity %.6g J/m; "
              "work in %.6g, dissipated %.6g J/m; residual %.3g J/m\n",
              static_cast<long long>(m.energy_step()), e.kinetic, e.strain, e.contact, e.gravity,
              e.work_in, e.dissipated, e.residual);
}

int problem_a(std::int64_t cells, std::int64_t steps, double eta) {
  const auto grid = reference::block_grid(cells);
  auto mesh = reference::block_mesh(grid);
  renumber(mesh);
  solve::Model2D model(mesh, reference::block_setup(eta));
  if (g_thread_all) model.set_parallel_thresholds(0, 0, 0);
  model.set_threads(g_threads);
  reference::set_block_velocity(model);
  const auto lim = model.step_limits();
  const double dt = lim.limit();
  std::printf("problem (a)            free elastic block 1 m x 0.25 m, %d x %d squares\n", grid.nx,
              grid.ny);
  std::printf("cells                  %d (all deformable), nodes %d, numbering %s\n",
              mesh.num_cells(), model.num_nodes(), g_numbering.c_str());
  std::printf("passes                 %s\n", model.describe_passes().c_str());
  std::printf("threads                %d\n", model.threads());
  std::printf("time step              %.6g s (element limit %.6g s)\n", dt, lim.element);
  const Timing t = run_steps(model, dt, steps);
  print_rate("whole step", mesh.num_cells(), t);
  print_passes(model, t.steps);
  print_energy(model);
  print_checksum(model);
  print_memory(model);
  const auto& e = model.energies();
  std::printf("energy residual        %.3g of the total energy\n",
              e.residual / std::max(e.total(), 1e-300));

  // The element pass alone on the final state, the same number of times:
  // geometry and cell lists rebuilt here from the model's reference state.
  const std::vector<std::int32_t> cell_nodes(mesh.cells().array().begin(),
                                             mesh.cells().array().end());
  const auto geometry = fem::precompute_cst(model.reference(), cell_nodes);
  const std::vector<std::int32_t> cell_material(static_cast<std::size_t>(mesh.num_cells()), 0);
  const auto setup = reference::block_setup(eta);
  std::vector<double> f(model.x().size(), 0.0);
  std::int32_t bad = -1;
  const Stopwatch sw;
  for (std::int64_t k = 0; k < steps; ++k) {
    std::fill(f.begin(), f.end(), 0.0);
    bad = std::max(bad, fem::cst_internal_forces(geometry, cell_nodes, cell_material,
                                                 setup.materials, model.x(), model.v(), f));
  }
  const Timing te{sw.wall(), sw.cpu(), steps};
  if (bad >= 0) throw RunError(cat("cell ", bad, " inverted in the element-pass timing"));
  print_rate("element pass alone", mesh.num_cells(), te);
  std::printf(
      "  (zeroing f included; the checksum %.3g keeps the loop)\n",
      std::accumulate(f.begin(), f.end(), 0.0, [](double a, double b) { return a + std::abs(b); }));
  return 0;
}

int problem_c(std::int64_t cells, std::int64_t steps) {
  const auto grid = reference::block_grid(cells);
  auto mesh = reference::jointed_block_mesh(grid);
  renumber(mesh);
  solve::Model2D model(mesh, reference::jointed_block_setup());
  if (g_thread_all) model.set_parallel_thresholds(0, 0, 0);
  model.set_threads(g_threads);
  reference::set_block_velocity(model);
  const auto lim = model.step_limits();
  const double dt = lim.limit();
  std::printf("problem (c)            jointed block 1 m x 0.25 m, %d x %d squares, one body per "
              "triangle, every shared edge an intact freeze bond\n",
              grid.nx, grid.ny);
  std::printf(
      "cells                  %d (all deformable), nodes %d, bond points %d, numbering %s\n",
      mesh.num_cells(), model.num_nodes(), model.bond_points().size(), g_numbering.c_str());
  std::printf("passes                 %s\n", model.describe_passes().c_str());
  std::printf("threads                %d\n", model.threads());
  std::printf("time step              %.6g s (element limit %.6g s, contact limit %.6g s)\n", dt,
              lim.element, lim.contact);
  const Timing t = run_steps(model, dt, steps);
  print_rate("whole step", mesh.num_cells(), t);
  print_passes(model, t.steps);
  const auto c = model.bond_counts();
  const auto& pt = model.pass_times();
  std::printf("bond pass              %.3g ns per bond point and step (%d points, %lld intact at "
              "the end)\n",
              1e9 * pt.bonds / static_cast<double>(t.steps) /
                  std::max(1, model.bond_points().size()),
              model.bond_points().size(), static_cast<long long>(c.intact));
  std::printf("contacts at the end    %lld active pairs; %zu candidate pairs, %zu of them "
              "skipped: %zu joined by intact bonds, %zu apart at the last build\n",
              static_cast<long long>(model.active_pairs()), model.candidate_pairs(),
              model.skipped_candidates(), model.skipped_candidates() - model.apart_candidates(),
              model.apart_candidates());
  print_energy(model);
  print_checksum(model);
  print_memory(model);
  return 0;
}

int problem_b(int side, std::int64_t steps, double eta, double friction, bool regularized) {
  reference::PileOptions o;
  o.columns = o.rows = side;
  o.friction = friction;
  if (regularized) o.friction_model = contact::FrictionModel::regularized;
  o.eta = eta;
  auto mesh = reference::pile_mesh(o);
  renumber(mesh);
  solve::Model2D model(mesh, reference::pile_setup(o));
  if (g_thread_all) model.set_parallel_thresholds(0, 0, 0);
  model.set_threads(g_threads);
  reference::set_pile_velocities(model, o);
  const auto lim = model.step_limits();
  const double dt = reference::pile_step_fraction * lim.element;
  std::printf(
      "problem (b)            %d x %d blocks of %g m (%d x %d squares), %g m apart, above a "
      "fixed floor\n",
      o.columns, o.rows, o.block, o.cells_per_side, o.cells_per_side, o.gap);
  std::printf("cells                  %lld deformable + %lld floor, nodes %d, numbering %s\n",
              static_cast<long long>(o.num_block_cells()),
              static_cast<long long>(mesh.num_cells() - o.num_block_cells()), model.num_nodes(),
              g_numbering.c_str());
  std::printf("passes                 %s\n", model.describe_passes().c_str());
  std::printf("threads                %d\n", model.threads());
  std::printf("time step              %.6g s = %g x element limit %.6g s (contact limit %.6g s)\n",
              dt, reference::pile_step_fraction, lim.element, lim.contact);
  if (dt > lim.contact) std::printf("warning                the step exceeds the contact limit\n");
  const Timing t = run_steps(model, dt, steps);
  print_rate("whole step", o.num_block_cells(), t);
  print_passes(model, t.steps);
  std::printf("contacts at the end    %lld active pairs, max overlap / element size %.3g\n",
              static_cast<long long>(model.active_pairs()), model.max_overlap_ratio());
  print_energy(model);
  print_checksum(model);
  print_memory(model);
  const auto& e = model.energies();
  std::printf("energy residual        %.3g of the total energy\n",
              e.residual / std::max(std::abs(e.total()), 1e-300));
  return 0;
}

} // namespace

int main(int argc, char** argv) {
  CLI::App app{"rubble_reference2d: time the 2D reference problems (docs/performance.md)"};
  app.require_subcommand(1);
  std::int64_t cells = 20000, steps = 2000;
  int side = 20;
  double friction = reference::PileOptions{}.friction;
  double eta = 0;
  std::string friction_model = "stick_slip";
  auto* a = app.add_subcommand("a", "one free elastic block 1 m x 0.25 m, no contact");
  a->add_option("--cells", cells, "number of triangles, about (8 ny^2 with nx = 4 ny)")
      ->check(CLI::Range(std::int64_t{8}, std::int64_t{20'000'000}));
  auto* b = app.add_subcommand("b", "400 blocks above a fixed floor, contact dominating");
  auto* c = app.add_subcommand(
      "c", "(a)'s block, one body per triangle, every shared edge an intact freeze bond");
  c->add_option("--cells", cells, "number of triangles, about (8 ny^2 with nx = 4 ny)")
      ->check(CLI::Range(std::int64_t{8}, std::int64_t{20'000'000}));
  b->add_option("--side", side, "blocks per side of the pile (20: problem (b); 25: the 20k pile)")
      ->check(CLI::Range(1, 1000));
  b->add_option("--friction", friction, "Coulomb friction coefficient")
      ->check(CLI::NonNegativeNumber);
  b->add_option("--friction-model", friction_model, "friction law")
      ->check(CLI::IsMember({"stick_slip", "regularized"}));
  for (auto* sub : {a, b}) {
    sub->add_option("--eta", eta, "material damping viscosity of the blocks [Pa s]")
        ->check(CLI::NonNegativeNumber);
  }
  for (auto* sub : {a, b, c}) {
    sub->add_option("--steps", steps, "steps to time")->check(CLI::PositiveNumber);
    sub->add_option("--threads", g_threads, "threads of the step (Model2D::set_threads)")
        ->check(CLI::Range(1, 4096));
    sub->add_option("--wait", g_wait,
                    "how threads wait: auto, spin or passive (apps/threads_env.h)")
        ->check(CLI::IsMember({"auto", "spin", "passive"}));
    sub->add_flag(
        "--thread-all", g_thread_all,
        "thread every pass whatever its size (Model2D::set_parallel_thresholds(0, 0, 0))");
    sub->add_option("--numbering", g_numbering, "numbering of nodes and cells")
        ->check(CLI::IsMember({"input", "hilbert", "shuffled"}));
  }
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e); // CLI11 2.1: 100-127 for parse errors
    return code == 0 ? 0 : 2;
  }
  apps::choose_wait_policy(g_threads, g_wait, argv);
  if (g_threads > 1) std::cout << "OpenMP waiting: " << apps::wait_policy_note(g_threads) << "\n";
  if (const std::string a = apps::affinity_note(g_threads); !a.empty())
    std::cerr << "rubble_reference2d: warning: " << a << "\n";
  try {
    if (a->parsed()) return problem_a(cells, steps, eta);
    if (c->parsed()) return problem_c(cells, steps);
    return problem_b(side, steps, eta, friction, friction_model == "regularized");
  } catch (const InputError& e) {
    std::cerr << "rubble_reference2d: " << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "rubble_reference2d: " << e.what() << "\n";
    return 1;
  }
}
