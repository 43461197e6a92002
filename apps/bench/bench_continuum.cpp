// The continuum Mohr-Coulomb solve (rubble/continuum/model.h): one
// displacement step of a strip footing on a Tresca layer in the plastic
// range (the plastic zone spreading under the footing), on uniform tri6
// meshes of about 1e3, 1e4 and 1e5 cells. Reported per step: Newton
// iterations, and per Newton iteration the time in the element loop and
// matrix assembly and in the direct (MUMPS LU) solve.
// docs/developer/benchmarks.md has the figures.

#include "rubble/continuum/model.h"
#include "rubble/mesh/gmsh_io.h"

#include <benchmark/benchmark.h>

#include <cmath>

#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <unistd.h>

namespace {

using namespace rubble;
using namespace rubble::continuum;

// An 8 m x 4 m half-space under a half footing of 0.5 m, uniform element
// size lc.
mesh::Mesh footing_mesh(double lc) {
  const auto p = std::filesystem::temp_directory_path() /
                 ("rubble_bench_continuum_" + std::to_string(::getpid()) + ".geo");
  std::ofstream(p) << "lc = " << lc << ";\n"
                   << R"(Point(1) = {0, 0, 0, lc};
Point(2) = {0.5, 0, 0, lc};
Point(3) = {8, 0, 0, lc};
Point(4) = {8, -4, 0, lc};
Point(5) = {0, -4, 0, lc};
Line(1) = {1, 2};
Line(2) = {2, 3};
Line(3) = {3, 4};
Line(4) = {4, 5};
Line(5) = {5, 1};
Curve Loop(1) = {1, 2, 3, 4, 5};
Plane Surface(1) = {1};
Physical Surface("block:soil") = {1};
Physical Curve("boundary:footing") = {1};
Physical Curve("boundary:far") = {3};
Physical Curve("boundary:base") = {4};
Physical Curve("boundary:axis") = {5};
)";
  mesh::GeoOptions o;
  o.order = 2;
  auto m = mesh::mesh_geo(p, o);
  std::filesystem::remove(p);
  return m;
}

void BM_ContinuumStep(benchmark::State& state) {
  // Target cell counts: 2 x area / lc^2 x about 1.15 (gmsh's triangles).
  const double cells = static_cast<double>(state.range(0));
  const double lc = std::sqrt(2 * 32 * 1.15 / cells);
  const auto mesh = footing_mesh(lc);
  MohrCoulomb m;
  m.young = 1e7;
  m.poisson = 0.3;
  m.cohesion = 1e4;
  BoundaryCondition foot{"footing", false, true, 0, -0.02};
  BoundaryCondition axis{"axis", true, false};
  BoundaryCondition far{"far", true, false};
  BoundaryCondition base{"base", true, true};
  Model model(mesh, {m}, {{0, 0}}, {foot, axis, far, base});
  const NewtonOptions opt{1e-8, 25};
  // Into the plastic range first (untimed): yield starts at the footing
  // edge at once; by lambda = 0.2 (settlement 4 mm, q about 4.5 c) the
  // plastic zone is well developed.
  double lambda = 0;
  for (int k = 0; k < 2; ++k) model.solve(0, lambda += 0.1, opt);
  int iterations = 0, steps = 0;
  double assembly = 0, solve = 0;
  for (auto _ : state) {
    const auto r = model.solve(0, lambda += 0.05, opt);
    if (!r.converged) state.SkipWithError(r.failure.c_str());
    iterations += r.iterations;
    assembly += r.assembly_s;
    solve += r.solve_s;
    ++steps;
  }
  state.counters["cells"] = model.num_cells();
  state.counters["dofs"] = static_cast<double>(model.num_dofs());
  state.counters["newton_per_step"] = static_cast<double>(iterations) / steps;
  // Per Newton iteration (one assembly and one factorisation + solve each;
  // a step also makes one extra assembly for its final residual check).
  state.counters["assembly_ms_per_it"] = 1e3 * assembly / (iterations + steps);
  state.counters["solve_ms_per_it"] = 1e3 * solve / iterations;
}

} // namespace

BENCHMARK(BM_ContinuumStep)
    ->Arg(1000)
    ->Arg(10000)
    ->Arg(100000)
    ->Iterations(2)
    ->Unit(benchmark::kMillisecond);
