// Sleeping blocks (issue 8, SleepParameters in solve/model2d.h): clusters of
// free bodies at rest, far from every moving body, skip their work and wake
// when a moving body comes near. What must hold: nothing changes while
// nothing sleeps (bit for bit), a sleeping block does not move and still
// carries its weight onto the floor, a moving body wakes it before it
// arrives, the result then matches a run without sleeping within a bound
// that follows from the sleep speed, bonded clusters sleep only as a whole,
// and a checkpoint resumes a sleeping run bit for bit on any thread count.
#include "rubble/mesh/gmsh_io.h"
#include "rubble/mesh/structured.h"
#include "rubble/solve/model2d.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>

using namespace rubble;
using namespace rubble::solve;

namespace {

constexpr double g = 9.81, rho = 900;

// Material 0 ice (deformable), 1 a fixed floor (prescribed, at rest).
ModelSetup setup_for(bool sleep) {
  ModelSetup s;
  s.materials = {fem::plane_strain(1e9, 0.3, 1e4, rho), fem::plane_strain(1e9, 0.3, 0, rho)};
  s.kind = {BodyKind::deformable, BodyKind::prescribed};
  s.velocity = {{0, 0}, {0, 0}};
  s.penalty = 1e9;
  s.friction = 0.3;
  s.gravity = g;
  s.sleep.enabled = sleep;
  s.sleep.speed = 1e-3;
  s.sleep.time = 0.05;
  return s;
}

// Blocks A (0..1 m) and B (3..4 m), 1 m x 0.5 m, on a floor; C (1 m x
// 0.25 m) 0.3 m above A when `drop`.
mesh::Mesh scene_mesh(bool drop) {
  std::vector<mesh::RectBlock> b = {
      {-1, -0.2, 6, 0.2, 12, 2, 1}, {0, 0, 1, 0.5, 4, 2, 0}, {3, 0, 1, 0.5, 4, 2, 0}};
  if (drop) b.push_back({0, 0.8, 1, 0.25, 4, 1, 0});
  return mesh::rectangles(b, {"ice", "floor"});
}

double step_of(const Model2D& m) {
  return 0.5 * m.step_limits().limit();
}

// Settle under mass damping (the blocks sink onto the floor's penalty and
// stop), then run free.
void settle(Model2D& m, double dt, int steps) {
  m.set_mass_damping(100.0);
  for (int k = 0; k < steps; ++k) m.step(dt);
  m.set_mass_damping(0.0);
}

} // namespace

TEST(Sleep, OffByDefaultAndNothingChangesWhileNothingSleeps) {
  EXPECT_FALSE(SleepParameters{}.enabled);
  // Sleeping on, but a speed no node stays below: the step must be the
  // same as without sleeping to the last bit (the _act_ lists are the full
  // lists, no pair is skipped).
  const auto mesh = scene_mesh(true);
  auto on = setup_for(true);
  on.sleep.speed = 1e-30;
  Model2D a(mesh, setup_for(false)), b(mesh, on);
  const double dt = step_of(a);
  for (int k = 0; k < 3000; ++k) {
    if (k % 500 == 0) a.request_energy(), b.request_energy();
    a.step(dt);
    b.step(dt);
  }
  EXPECT_EQ(b.sleep_stats().sleeps, 0);
  for (std::size_t i = 0; i < a.x().size(); ++i) {
    ASSERT_EQ(a.x()[i], b.x()[i]) << i;
    ASSERT_EQ(a.v()[i], b.v()[i]) << i;
  }
  EXPECT_EQ(a.energies().residual, b.energies().residual);
}

TEST(Sleep, RestingBlocksSleepStayPutAndStillLoadTheFloor) {
  const auto mesh = scene_mesh(false);
  Model2D m(mesh, setup_for(true));
  // Default distance: the largest extent of a block that may sleep (the
  // 1 m blocks; the 6 m floor is prescribed and does not count).
  EXPECT_DOUBLE_EQ(m.sleep_distance(), 1.0);
  const double dt = step_of(m);
  settle(m, dt, 6000);
  for (int k = 0; k < 4000; ++k) m.step(dt);
  ASSERT_TRUE(m.body_asleep(1));
  ASSERT_TRUE(m.body_asleep(2));
  EXPECT_FALSE(m.body_asleep(0)); // the floor is prescribed: it never sleeps
  EXPECT_EQ(m.sleep_stats().bodies, 2);
  EXPECT_EQ(m.sleep_stats().cells, 32);
  EXPECT_GT(m.sleep_stats().cell_steps_skipped, 0);
  // Asleep: no node moves at all.
  const std::vector<double> x0(m.x().begin(), m.x().end());
  m.request_energy();
  m.step(dt);
  const double r0 = m.energies().residual;
  for (int k = 0; k < 1000; ++k) m.step(dt);
  for (std::size_t i = 0; i < x0.size(); ++i) ASSERT_EQ(m.x()[i], x0[i]) << i;
  // The floor still carries both blocks' weight (2 x 0.5 m^2 x rho g): the
  // skipped floor-block pairs' force is held in the frozen cache. The
  // blocks settled to rest (speed < 1 mm/s, mass damping gone), so their
  // contact force is their weight to well within 1%.
  const double weight = 2 * 0.5 * rho * g;
  EXPECT_NEAR(m.material_force()[1][1], -weight, 0.01 * weight);
  EXPECT_NEAR(m.material_force()[1][0], 0.0, 0.01 * weight);
  // The energy balance does not move while everything sleeps (the
  // potentials are constant, no work is done): the residual stays the same
  // to round-off on the contact energy (~1e-1 J/m).
  m.request_energy();
  m.step(dt);
  EXPECT_NEAR(m.energies().residual, r0, 1e-9);
  EXPECT_GT(m.energies().contact, 0.0);
  // A change of the loads wakes everything (at rest under one load is not
  // at rest under another).
  m.set_load_scale(0.5);
  EXPECT_EQ(m.sleep_stats().bodies, 0);
  EXPECT_FALSE(m.body_asleep(1));
}

TEST(Sleep, AFallingBlockWakesTheBlockItLandsOnAndTheResultMatches) {
  // C falls onto A. A and B settle (mass damping) and fall asleep while C
  // is still high; C is moving, so A must wake when C comes within the
  // sleep distance (0.2 m), before they touch; B, 2 m away, sleeps on. The
  // run then matches one without sleeping: what sleeping changed is A's
  // residual motion, below the sleep speed (1 mm/s) for the time it slept
  // (< 0.5 s): < 0.5 mm, so 1 mm bounds every node after the impact.
  const auto mesh = scene_mesh(true);
  auto with = setup_for(true);
  with.sleep.distance = 0.2;
  Model2D a(mesh, setup_for(false)), b(mesh, with);
  const double dt = step_of(a);
  settle(a, dt, 3000);
  settle(b, dt, 3000);
  auto lowest_of_c = [&](const Model2D& m) {
    double y = 1e9;
    for (std::int32_t n = 0; n < m.num_nodes(); ++n)
      if (mesh.node_body()[n] == 3) y = std::min(y, m.x()[2 * n + 1]);
    return y;
  };
  bool woke_before_contact = true, slept = false;
  double c_lowest = 1e9;
  // C lands about 0.25 s (10,400 steps) after the settling.
  for (int k = 0; k < 12000; ++k) {
    a.step(dt);
    b.step(dt);
    slept |= b.body_asleep(1);
    c_lowest = std::min(c_lowest, lowest_of_c(b));
    // A still asleep when C reaches its top (0.5 m): contact against a
    // frozen A.
    if (b.body_asleep(1) && lowest_of_c(b) < 0.5 + 1e-3) woke_before_contact = false;
  }
  EXPECT_TRUE(slept);
  EXPECT_TRUE(woke_before_contact);
  EXPECT_GT(b.sleep_stats().wakes, 0);
  EXPECT_TRUE(b.body_asleep(2));
  EXPECT_LT(c_lowest, 0.5 + 1e-3); // C landed on A
  double worst = 0;
  for (std::size_t i = 0; i < a.x().size(); ++i)
    worst = std::max(worst, std::abs(a.x()[i] - b.x()[i]));
  EXPECT_LT(worst, 1e-3);
  std::printf("largest position difference with sleeping: %.3g m\n", worst);
}

TEST(Sleep, BondedBlocksSleepOnlyAsACluster) {
  // Two blocks bonded along a face (meshing/bond_pair.geo); the lower one
  // rests on a fixed floor boundary ("bottom", prescribed nodes: that body
  // never sleeps, its boundary force would be lost). While the bond holds,
  // the upper block must stay awake with it; with every bond point broken
  // the upper block rests on the lower by contact and sleeps alone.
  const auto mesh =
      mesh::mesh_geo(std::filesystem::path(RUBBLE_SOURCE_DIR) / "meshing/bond_pair.geo", {0.1, 1});
  ModelSetup s;
  s.materials = {fem::plane_strain(1e9, 0.3, 1e4, rho)};
  s.kind = {BodyKind::deformable};
  s.velocity = {{0, 0}};
  s.penalty = 1e9;
  s.gravity = g;
  s.sleep.enabled = true;
  s.sleep.time = 0.05;
  BoundaryMotion bottom{"bottom", {}, {0, 0}};
  for (const auto& f : mesh.find_boundary("bottom")->facets)
    for (auto n : mesh.facet_node_ids(f)) bottom.nodes.push_back(n);
  std::sort(bottom.nodes.begin(), bottom.nodes.end());
  bottom.nodes.erase(std::unique(bottom.nodes.begin(), bottom.nodes.end()), bottom.nodes.end());
  s.boundaries = {bottom};
  bonds::InterfaceProperties strong;
  strong.sigma_cr = strong.tau_cr = 1e9;
  strong.fracture_energy = 1.0;
  for (const auto& name : mesh.interface_names()) s.interfaces[name] = strong;
  for (bool broken : {false, true}) {
    Model2D m(mesh, s);
    if (broken) {
      auto snap = m.snapshot();
      for (auto& st : snap.bonds.state) st = bonds::BondState::broken;
      m.restore(snap);
    }
    const double dt = step_of(m);
    settle(m, dt, 4000);
    for (int k = 0; k < 4000; ++k) m.step(dt);
    double ymean[2] = {0, 0}, count[2] = {0, 0};
    for (std::int32_t n = 0; n < mesh.num_nodes(); ++n) {
      ymean[mesh.node_body()[n]] += mesh.x()[3 * n + 1];
      ++count[mesh.node_body()[n]];
    }
    const std::int32_t upper = ymean[0] / count[0] > ymean[1] / count[1] ? 0 : 1;
    const std::int32_t lower = 1 - upper;
    EXPECT_FALSE(m.body_asleep(lower)) << broken;
    EXPECT_EQ(m.body_asleep(upper), broken) << broken;
  }
}

TEST(Sleep, CheckpointResumesBitForBitOnAnyThreadCount) {
  // Snapshot a run (one thread) while A and B sleep and C falls; continue
  // it, and a restored copy on 2 threads (every pass threaded): the same
  // states and sleep counters to the last bit.
  const auto mesh = scene_mesh(true);
  auto s = setup_for(true);
  s.sleep.distance = 0.2;
  Model2D m(mesh, s);
  m.set_parallel_thresholds(0, 0, 0);
  const double dt = step_of(m);
  settle(m, dt, 4000);
  for (int k = 0; k < 4000; ++k) m.step(dt);
  const auto snap = m.snapshot();
  ASSERT_GT(m.sleep_stats().bodies, 0);
  const auto wakes = m.sleep_stats().wakes;
  for (int k = 0; k < 3000; ++k) m.step(dt);
  ASSERT_GT(m.sleep_stats().wakes, wakes); // C woke A after the snapshot
  for (int threads : {2}) {
    Model2D r(mesh, s);
    r.set_parallel_thresholds(0, 0, 0);
    r.set_threads(threads);
    r.restore(snap);
    for (int k = 0; k < 3000; ++k) r.step(dt);
    for (std::size_t i = 0; i < m.x().size(); ++i) {
      ASSERT_EQ(m.x()[i], r.x()[i]) << threads << " " << i;
      ASSERT_EQ(m.v()[i], r.v()[i]) << threads << " " << i;
    }
    EXPECT_EQ(m.sleep_stats().cell_steps_skipped, r.sleep_stats().cell_steps_skipped);
    EXPECT_EQ(m.sleep_stats().wakes, r.sleep_stats().wakes);
  }
}

TEST(Sleep, BadParametersAreRefused) {
  const auto mesh = scene_mesh(false);
  auto s = setup_for(true);
  s.sleep.speed = 0;
  EXPECT_THROW(Model2D(mesh, s), InputError);
  s = setup_for(true);
  s.sleep.interval = 0;
  EXPECT_THROW(Model2D(mesh, s), InputError);
}
