#pragma once
// The 2D reference problems of docs/developer/benchmarks.md (issue 8), shared by the
// `rubble_reference2d` command (apps/reference2d.cpp), the whole-step
// benchmarks (apps/bench/bench_step.cpp) and their tests
// (tests/unit/test_reference2d.cpp), so that all three time the same scene.
//
//  (a) one free elastic block 1 m x 0.25 m of structured CST triangles (thesis
//      Sec. 3.4), no gravity, no contact, deformed by a small initial velocity
//      field: the element pass and the leapfrog update alone;
//  (c) (a)'s block with every triangle its own body and every shared edge
//      an intact freeze bond: contact across intact bonds, the tie pass;
//  (b) a pile of separate 0.05 m square blocks (4 x 4 squares, 32 triangles
//      each) 1 mm apart just above a fixed floor slab, random initial
//      velocities, gravity, potential contact with friction (Eq. 3.1-3.2,
//      3.5): the whole FEM-DEM step with contact dominating.
// Material: ice, E = 5 GPa, nu = 0.3, rho = 900 kg/m^3, plane strain; SI units.

#include "rubble/common/random.h"
#include "rubble/fem/material.h"
#include "rubble/mesh/Mesh.h"
#include "rubble/mesh/gmsh_io.h"
#include "rubble/mesh/split.h"
#include "rubble/mesh/structured.h"
#include "rubble/solve/model2d.h"

#include <array>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <string>
#include <vector>

#include <unistd.h>

namespace rubble::reference {

inline constexpr double ice_youngs = 5e9;  // [Pa]
inline constexpr double ice_poisson = 0.3; // [-]
inline constexpr double ice_density = 900; // [kg/m^3]

// --- (a) free elastic block -------------------------------------------------

/// Grid of problem (a): nx x ny squares of two triangles, nx = 4 ny so the
/// squares of the 1 m x 0.25 m block are square.
struct BlockGrid {
  int nx, ny;
  std::int64_t num_cells() const { return 2 * static_cast<std::int64_t>(nx) * ny; }
};

/// The grid with about `cells` triangles (8 ny^2, ny rounded): 2,000 ->
/// 16 x 64 (2,048 cells), 20,000 -> 50 x 200, 80,000 -> 100 x 400.
inline BlockGrid block_grid(std::int64_t cells) {
  const int ny =
      std::max(1, static_cast<int>(std::lround(std::sqrt(static_cast<double>(cells) / 8.0))));
  return {4 * ny, ny};
}

inline mesh::Mesh block_mesh(const BlockGrid& g) {
  const std::array<mesh::RectBlock, 1> blocks{mesh::RectBlock{0.0, 0.0, 1.0, 0.25, g.nx, g.ny, 0}};
  return mesh::rectangles(blocks, {"ice"});
}

/// One deformable ice body, no contact, no gravity. eta: material damping
/// viscosity [Pa s] (0: undamped, the energy is then conserved).
inline solve::ModelSetup block_setup(double eta = 0.0) {
  solve::ModelSetup s;
  s.materials = {fem::plane_strain(ice_youngs, ice_poisson, eta, ice_density)};
  s.kind = {solve::BodyKind::deformable};
  s.velocity = {{0.0, 0.0}};
  return s;
}

/// Initial velocity of problem (a) at reference point (x, y) [m/s]: a uniform
/// stretching v_x = v0 (2x - 1) and a flexural field v_y = v0 cos(2 pi x),
/// both with zero net momentum over the block, so that the block deforms
/// (every cell strains from the first step) instead of drifting.
inline std::array<double, 2> block_velocity(double x, double /*y*/, double v0) {
  return {v0 * (2.0 * x - 1.0), v0 * std::cos(2.0 * std::numbers::pi * x)};
}

/// Sets problem (a)'s velocity field on a model of block_mesh(): Model2D sets
/// velocities only per body, so the field goes in through a snapshot.
inline void set_block_velocity(solve::Model2D& model, double v0 = 0.1) {
  auto s = model.snapshot();
  const auto X = model.reference();
  for (std::size_t n = 0; 2 * n < X.size(); ++n) {
    const auto v = block_velocity(X[2 * n], X[2 * n + 1], v0);
    s.v[2 * n] = v[0];
    s.v[2 * n + 1] = v[1];
  }
  model.restore(s);
}

// --- (c) jointed block -------------------------------------------------------
// Problem (a)'s block with every triangle its own body and every shared edge
// a freeze bond (sigma_cr = tau_cr = 1 MPa, G = 10 J/m^2: none fails under
// (a)'s velocity field), contact on (s = 10 E): the cost of contact across
// intact bonds, against which a jointed block of Y2D is measured. Same
// velocity field and step as (a).

/// One body per triangle of block_mesh(g)'s triangulation, every edge two
/// triangles share a bond facet of the interface "default".
inline mesh::Mesh jointed_block_mesh(const BlockGrid& g) {
  const mesh::Mesh one = block_mesh(g);
  mesh::ConformingMesh c;
  c.gdim = 2;
  c.type = mesh::CellType::tri3;
  c.x.assign(one.x().begin(), one.x().end());
  c.cells.assign(one.cells().array().begin(), one.cells().array().end());
  const std::int32_t nc = one.num_cells();
  for (std::int32_t k = 0; k < nc; ++k) c.cell_body.push_back(k);
  c.body_material.assign(static_cast<std::size_t>(nc), 0);
  c.material_names = {"ice"};
  return mesh::split_by_body(c);
}

inline solve::ModelSetup jointed_block_setup() {
  solve::ModelSetup s = block_setup();
  s.penalty = 10 * ice_youngs;
  s.friction = 0.3;
  bonds::InterfaceProperties props;
  props.sigma_cr = 1e6;
  props.tau_cr = 1e6;
  props.fracture_energy = 10.0;
  s.interfaces["default"] = props;
  return s;
}

// --- (b) rubble pile ----------------------------------------------------------

struct PileOptions {
  int columns = 20, rows = 20; ///< blocks across and up
  double block = 0.05;         ///< block side [m]
  int cells_per_side = 4;      ///< squares per block side (2 triangles each)
  double gap = 1e-3;           ///< between blocks, and between the floor and the first row [m]
  double floor_height = 0.05;  ///< thickness of the floor slab [m]
  double speed = 5.0;          ///< radius of the disc of initial velocities [m/s]
  std::uint64_t seed = 1;      ///< of the initial velocities (rubble::Random)
  double gravity = 9.81;       ///< [m/s^2]
  double friction = 0.3;       ///< Coulomb mu [-]
  /// Friction law (the model's default: stick-slip).
  contact::FrictionModel friction_model = contact::FrictionModel::stick_slip;
  double penalty_factor = 10.0; ///< s = penalty_factor E [Pa]
  double eta = 0.0;             ///< material damping viscosity of the blocks [Pa s]
  bool contact = true;          ///< false: penalty 0, no contact pass at all
  /// Also side walls and a lid (prescribed, as thick as the floor) at `gap`
  /// from the pile, so that a negative gap keeps every block pressed.
  bool walls = false;

  std::int32_t num_blocks() const { return columns * rows; }
  std::int64_t num_block_cells() const {
    return 2 * static_cast<std::int64_t>(num_blocks()) * cells_per_side * cells_per_side;
  }
};

/// Bodies 0 .. num_blocks()-1 are the blocks (row by row from the floor up,
/// material 0 "ice"), body num_blocks() the floor slab (material 1 "floor"),
/// whose top is y = 0, then with o.walls the left wall, the right wall and
/// the lid (material 1 too). The slab reaches one block width beyond the
/// pile on each side; every slab is meshed with squares of the blocks' cell
/// size, so its triangles do not enlarge the broad-phase bins.
inline mesh::Mesh pile_mesh(const PileOptions& o) {
  std::vector<mesh::RectBlock> blocks;
  blocks.reserve(static_cast<std::size_t>(o.num_blocks()) + 4);
  const double pitch = o.block + o.gap;
  for (int j = 0; j < o.rows; ++j)
    for (int i = 0; i < o.columns; ++i)
      blocks.push_back({o.gap + i * pitch, o.gap + j * pitch, o.block, o.block, o.cells_per_side,
                        o.cells_per_side, 0});
  const double h = o.block / o.cells_per_side;
  const double x0 = -o.block, width = o.columns * pitch + o.gap + 2 * o.block;
  auto slab = [&](double x, double y, double w, double t) {
    blocks.push_back({x, y, w, t, std::max(1, static_cast<int>(std::lround(w / h))),
                      std::max(1, static_cast<int>(std::lround(t / h))), 1});
  };
  slab(x0, -o.floor_height, width, o.floor_height);
  if (o.walls) {
    // The pile spans [gap, columns pitch] x [gap, rows pitch].
    const double t = o.floor_height, right = o.columns * pitch + o.gap,
                 top = o.rows * pitch + o.gap;
    slab(-t, 0.0, t, top);
    slab(right, 0.0, t, top);
    slab(-t, top, right + 2 * t, t);
  }
  return mesh::rectangles(blocks, {"ice", "floor"});
}

inline solve::ModelSetup pile_setup(const PileOptions& o) {
  solve::ModelSetup s;
  s.materials = {fem::plane_strain(ice_youngs, ice_poisson, o.eta, ice_density),
                 fem::plane_strain(ice_youngs, ice_poisson, 0.0, ice_density)};
  s.kind = {solve::BodyKind::deformable, solve::BodyKind::prescribed};
  s.velocity = {{0.0, 0.0}, {0.0, 0.0}};
  s.penalty = o.contact ? o.penalty_factor * ice_youngs : 0.0;
  s.friction = o.friction;
  s.friction_model = o.friction_model;
  s.gravity = o.gravity;
  return s;
}

/// n velocities uniform in the disc of radius `radius` [m/s]: r = R sqrt(u1),
/// angle 2 pi u2 (the square root makes the density uniform in area), u1
/// and u2 drawn in turn from rubble::Random(seed).
inline std::vector<std::array<double, 2>> disc_velocities(std::int32_t n, double radius,
                                                          std::uint64_t seed) {
  Random rng(seed);
  std::vector<std::array<double, 2>> v(static_cast<std::size_t>(n));
  for (auto& vi : v) {
    const double r = radius * std::sqrt(rng.uniform());
    const double a = 2.0 * std::numbers::pi * rng.uniform();
    vi = {r * std::cos(a), r * std::sin(a)};
  }
  return v;
}

/// Gives every block of a model of pile_mesh(o) its random initial velocity.
inline void set_pile_velocities(solve::Model2D& model, const PileOptions& o) {
  const auto v = disc_velocities(o.num_blocks(), o.speed, o.seed);
  for (std::int32_t b = 0; b < o.num_blocks(); ++b) model.set_body_velocity(b, v[b][0], v[b][1]);
}

/// Problem (b)'s time step: 0.2 of the element limit. With s = 10 E the
/// contact limit (penalty against the smallest nodal mass) is about a
/// quarter of the element limit, so the element limit alone would be unstable.
inline constexpr double pile_step_fraction = 0.2;

// --- bonded pile -------------------------------------------------------------

// A bonded pile: an n x n grid of 0.1 m square blocks sharing their faces,
// every shared face a freeze bond (meshed by gmsh at 0.025 m: 32-40
// triangles per block, 5 bond points per face), on a prescribed floor slab,
// falling under gravity with random block velocities of up to 0.5 m/s. With
// weak = 0 the bonds are strong enough that none fails (tie pass and
// failure check every step); with weak = 1 they are weak (sigma_cr 20 kPa,
// G 1 J/m^2, lognormal spread 0.5) and the timed steps start after 200
// steps, with points softening in the timed steps (cohesive pass). The
// block velocities are merged at the tied nodes before the first step
// (Model2D::set_body_velocity), which strains the blocks and releases most
// points within 400 steps.
inline mesh::Mesh bonded_pile_mesh(int n) {
  const auto file =
      std::filesystem::temp_directory_path() /
      ("rubble_bonded_pile_" + std::to_string(n) + "_" + std::to_string(::getpid()) + ".geo");
  {
    std::ofstream out(file);
    out << "n = " << n << "; a = 0.1;\n";
    const auto pt = [n](int i, int j) { return 1 + j * (n + 1) + i; };
    const auto hl = [n](int i, int j) { return 1 + j * n + i; };
    const auto vl = [n](int i, int j) { return 1 + (n + 1) * n + j * (n + 1) + i; };
    for (int j = 0; j <= n; ++j)
      for (int i = 0; i <= n; ++i)
        out << "Point(" << pt(i, j) << ") = {" << i * 0.1 << ", " << 0.01 + j * 0.1 << ", 0};\n";
    for (int j = 0; j <= n; ++j)
      for (int i = 0; i < n; ++i)
        out << "Line(" << hl(i, j) << ") = {" << pt(i, j) << ", " << pt(i + 1, j) << "};\n";
    for (int j = 0; j < n; ++j)
      for (int i = 0; i <= n; ++i)
        out << "Line(" << vl(i, j) << ") = {" << pt(i, j) << ", " << pt(i, j + 1) << "};\n";
    std::string surfaces, inner;
    for (int j = 0; j < n; ++j)
      for (int i = 0; i < n; ++i) {
        const int k = 1 + j * n + i;
        out << "Curve Loop(" << k << ") = {" << hl(i, j) << ", " << vl(i + 1, j) << ", "
            << -hl(i, j + 1) << ", " << -vl(i, j) << "};\nPlane Surface(" << k << ") = {" << k
            << "};\n";
        surfaces += (surfaces.empty() ? "" : ", ") + std::to_string(k);
      }
    for (int j = 1; j < n; ++j)
      for (int i = 0; i < n; ++i) inner += (inner.empty() ? "" : ", ") + std::to_string(hl(i, j));
    for (int j = 0; j < n; ++j)
      for (int i = 1; i < n; ++i) inner += ", " + std::to_string(vl(i, j));
    // The floor slab, 1 cm below the pile.
    const int f = 1 + (n + 1) * (n + 1);
    out << "Point(" << f << ") = {-0.1, -0.05, 0};\nPoint(" << f + 1 << ") = {" << n * 0.1 + 0.1
        << ", -0.05, 0};\nPoint(" << f + 2 << ") = {" << n * 0.1 + 0.1 << ", 0, 0};\nPoint("
        << f + 3 << ") = {-0.1, 0, 0};\n";
    const int l = 1 + (n + 1) * n + n * (n + 1);
    for (int k = 0; k < 4; ++k)
      out << "Line(" << l + k << ") = {" << f + k << ", " << f + (k + 1) % 4 << "};\n";
    out << "Curve Loop(" << n * n + 1 << ") = {" << l << ", " << l + 1 << ", " << l + 2 << ", "
        << l + 3 << "};\nPlane Surface(" << n * n + 1 << ") = {" << n * n + 1 << "};\n";
    out << "Physical Surface(\"block:ice\") = {" << surfaces << "};\n";
    out << "Physical Surface(\"block:floor\") = {" << n * n + 1 << "};\n";
    out << "Physical Curve(\"bond:freeze\") = {" << inner << "};\n";
  }
  mesh::GeoOptions opts;
  opts.element_size = 0.025;
  auto m = mesh::mesh_geo(file, opts);
  std::filesystem::remove(file);
  return m;
}

/// The bonded pile's model: ice (E = 1 GPa, nu = 0.3, rho = 900 kg/m^3,
/// deformable), the floor prescribed and still, s = 10 GPa, mu = 0.3,
/// gravity; bonds strong (none fails) or weak (sigma_cr 20 kPa, tau_cr
/// 10 kPa, G 1 J/m^2, lognormal spread 0.5).
inline solve::ModelSetup bonded_pile_setup(const mesh::Mesh& mesh, bool weak) {
  solve::ModelSetup setup;
  for (const auto& name : mesh.material_names()) {
    setup.materials.push_back(fem::plane_strain(1e9, 0.3, 0.0, 900));
    setup.kind.push_back(name == "floor" ? solve::BodyKind::prescribed
                                         : solve::BodyKind::deformable);
    setup.velocity.push_back({0.0, 0.0});
  }
  setup.penalty = 1e10;
  setup.friction = 0.3;
  setup.gravity = 9.81;
  bonds::InterfaceProperties props;
  props.sigma_cr = weak ? 2e4 : 1e12;
  props.tau_cr = weak ? 1e4 : 1e12;
  props.fracture_energy = 1.0;
  if (weak) {
    props.spread = bonds::Spread::lognormal;
    props.spread_width = 0.5;
  }
  setup.interfaces["freeze"] = props;
  return setup;
}

/// Random block velocities of up to 0.5 m/s per component (Random(3)).
inline void set_bonded_pile_velocities(solve::Model2D& model, const mesh::Mesh& mesh) {
  Random rng(3);
  for (std::int32_t b = 0; b < mesh.num_bodies(); ++b)
    if (mesh.material_names()[mesh.body_material()[b]] != "floor")
      model.set_body_velocity(b, rng.uniform(-0.5, 0.5), rng.uniform(-0.5, 0.5));
}

} // namespace rubble::reference
