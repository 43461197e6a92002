// The embedded punch-through demo (freeze bonds, buoyancy, viscous blocks,
// stick-slip friction, a prescribed indentor) stepped on 1 and 2 threads
// with every pass threaded: the states, energies and bond histories must be
// equal to the last bit. A fast indentor (2 m/s, ramped in over 0.01 s by scene rules but moved
// at full speed here) makes bonds fail within the
// few thousand steps of the test.
#include "rubble/scene/Scene.h"
#include "rubble/scene/build.h"
#include "rubble/solve/model2d.h"
#include "rubble/solve/run.h"

#include <gtest/gtest.h>

#include <vector>

using namespace rubble;

namespace {

struct Final {
  std::vector<double> x, v, energies;
  std::vector<std::uint8_t> bond_state;
  std::vector<double> force;
  bonds::BondCounts bonds, bonds0;
  std::vector<solve::Model2D::ThreadTimes> thread_times;
  double step_time = 0;
  int steps = 0, energy_steps = 0;
};

Final run_demo(int threads) {
  const auto s =
      scene::default_scene({"boundaries.indentor.velocity=[0.0, -2.0]", "indentor.ramp=0.01"});
  const auto mesh = scene::build_mesh(s);
  solve::Model2D model(mesh, solve::model_setup(s, mesh));
  model.set_parallel_thresholds(0, 0, 0);
  model.set_threads(threads);
  const double dt = s.time.safety * model.step_limits().limit();
  Final out;
  out.bonds0 = model.bond_counts();
  // Settling as run_scene does it (loads ramped in, mass damping, bonds
  // held, the indentor still), shortened; then the test.
  model.set_mass_damping(10.0);
  model.set_bonds_breakable(false);
  model.set_motion_scale(0);
  out.steps = 6000;
  for (int k = 0; k < out.steps; ++k) {
    if (k < 3000) model.set_load_scale(k / 3000.0);
    if (k == 3000) {
      model.set_mass_damping(0);
      model.set_load_scale(1);
      model.set_bonds_breakable(true);
      model.set_motion_scale(1);
    }
    if (k % 500 == 0) {
      model.request_energy();
      ++out.energy_steps;
    }
    model.step(dt);
    if (k % 500 == 0) {
      const auto& e = model.energies();
      out.energies.insert(out.energies.end(),
                          {e.kinetic, e.strain, e.contact, e.gravity, e.buoyancy, e.work_in,
                           e.dissipated, e.bond, e.bond_dissipated, e.residual});
    }
    for (const auto& f : model.boundary_force()) out.force.insert(out.force.end(), {f[0], f[1]});
  }
  out.x.assign(model.x().begin(), model.x().end());
  out.v.assign(model.v().begin(), model.v().end());
  for (auto st : model.bond_history().state)
    out.bond_state.push_back(static_cast<std::uint8_t>(st));
  out.bonds = model.bond_counts();
  out.thread_times = model.thread_times();
  out.step_time = model.pass_times().total();
  return out;
}

// The two runs once for the tests below.
class PunchDemoThreads : public ::testing::Test {
protected:
  static void SetUpTestSuite() {
    a = new Final(run_demo(1));
    b = new Final(run_demo(2));
  }
  static void TearDownTestSuite() {
    delete a;
    delete b;
  }
  static inline const Final* a = nullptr;
  static inline const Final* b = nullptr;
};

} // namespace

TEST_F(PunchDemoThreads, PunchDemoIsBitIdenticalOnOneAndTwoThreads) {
  const Final& a = *PunchDemoThreads::a;
  const Final& b = *PunchDemoThreads::b;
  // Bonds failed during the test (else the bond pass's share is untested;
  // unbonded interfaces count as broken from the start).
  EXPECT_GT(a.bonds.softening + a.bonds.broken, a.bonds0.softening + a.bonds0.broken);
  EXPECT_EQ(a.bond_state, b.bond_state);
  EXPECT_EQ(a.x, b.x);
  EXPECT_EQ(a.v, b.v);
  EXPECT_EQ(a.energies, b.energies);
  EXPECT_EQ(a.force, b.force); // the indentor's force at every step
}

// The per-thread clocks of the threaded steps (what the balance of the
// threads' parts is judged by): every step without an energy record runs
// the one-region step, some with a second region (a broad-phase rebuild);
// every phase of this scene has work on each thread; and each thread's
// work and waits lie within the steps' time as thread 0 measured it (a
// phase counted twice, or a clock not restarted at a region's start,
// would exceed it). That each thread has work shows that more than one
// thread ran.
TEST_F(PunchDemoThreads, ThreadClocksAccountForTheThreadedSteps) {
#ifndef _OPENMP
  GTEST_SKIP() << "built without OpenMP: the model steps on one thread";
#endif
  const Final& a = *PunchDemoThreads::a;
  const Final& b = *PunchDemoThreads::b;
  EXPECT_TRUE(a.thread_times.empty()) << "one thread has no per-thread clocks";
  ASSERT_EQ(b.thread_times.size(), 2u);
  for (std::size_t t = 0; t < 2; ++t) {
    const auto& tt = b.thread_times[t];
    EXPECT_GE(tt.regions, b.steps - b.energy_steps) << "thread " << t;
    EXPECT_LE(tt.regions, 2 * b.steps) << "thread " << t;
    for (const double phase :
         {tt.cells, tt.buoyancy, tt.contact, tt.gather, tt.loads, tt.ties, tt.update})
      EXPECT_GT(phase, 0.0) << "thread " << t;
    EXPECT_GE(tt.wait, 0.0) << "thread " << t;
    EXPECT_LE(tt.busy() + tt.wait, b.step_time) << "thread " << t;
  }
}
