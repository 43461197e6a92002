// Threads (Model2D::set_threads) must not change a result: the threaded
// passes write per-cell and per-pair results and gather them per node, and
// sum energies in fixed blocks, in the serial pass's order. These tests step
// the same model on 1 and 2 threads with every pass threaded (thresholds 0)
// and require the states, energies and friction histories to be equal to
// the last bit (EXPECT_EQ on doubles: no tolerance, none is needed).
#include "../../apps/reference2d.h"

#include <gtest/gtest.h>

#include <stdexcept>
#include <vector>

using namespace rubble;

namespace {

struct Final {
  std::vector<double> x, v, energies;
  std::int64_t pairs = 0, stuck = 0;
  solve::Model2D::Snapshot snap;
};

// A 4 x 4 pile (512 cells, 3 chunks of candidate pairs) with every load the
// punch-through has: gravity, buoyancy (water level through the pile),
// viscous blocks, mass damping for the first 100 steps, stick-slip friction.
Final run_pile(int threads) {
  reference::PileOptions o;
  o.columns = o.rows = 4;
  o.eta = 1e4;
  o.gap = 1e-4; // blocks touch within the first steps
  const auto mesh = reference::pile_mesh(o);
  auto setup = reference::pile_setup(o);
  setup.water = true;
  setup.water_level = 0.1;
  solve::Model2D model(mesh, setup);
  model.set_parallel_thresholds(0, 0, 0);
  model.set_threads(threads);
  reference::set_pile_velocities(model, o);
  const double dt = reference::pile_step_fraction * model.step_limits().element;
  Final out;
  model.set_mass_damping(50.0);
  for (int k = 0; k < 400; ++k) {
    if (k == 100) model.set_mass_damping(0.0);
    if (k % 50 == 0) model.request_energy();
    model.step(dt);
    if (k % 50 == 0) {
      const auto& e = model.energies();
      out.energies.insert(out.energies.end(), {e.kinetic, e.strain, e.contact, e.gravity,
                                               e.buoyancy, e.work_in, e.dissipated, e.residual});
    }
  }
  out.x.assign(model.x().begin(), model.x().end());
  out.v.assign(model.v().begin(), model.v().end());
  out.pairs = model.active_pairs();
  out.stuck = model.stuck_keys();
  out.snap = model.snapshot();
  return out;
}

} // namespace

TEST(Threads, PileIsBitIdenticalOnOneAndTwoThreads) {
  const Final a = run_pile(1), b = run_pile(2);
  // The run exercises contact, friction and buoyancy (else the comparison
  // would say little).
  EXPECT_GT(a.pairs, 0);
  EXPECT_GT(a.stuck, 0);
  ASSERT_FALSE(a.energies.empty());
  EXPECT_NE(a.energies[4], 0.0); // buoyancy
  ASSERT_EQ(a.x.size(), b.x.size());
  for (std::size_t i = 0; i < a.x.size(); ++i) {
    ASSERT_EQ(a.x[i], b.x[i]) << "x[" << i << "]";
    ASSERT_EQ(a.v[i], b.v[i]) << "v[" << i << "]";
  }
  ASSERT_EQ(a.energies.size(), b.energies.size());
  for (std::size_t i = 0; i < a.energies.size(); ++i)
    EXPECT_EQ(a.energies[i], b.energies[i]) << "energy " << i % 8 << " of record " << i / 8;
  EXPECT_EQ(a.pairs, b.pairs);
  EXPECT_EQ(a.snap.friction_pairs, b.snap.friction_pairs);
  EXPECT_EQ(a.snap.friction_force, b.snap.friction_force);
}

TEST(Threads, ThreeThreadsAgreeToo) {
  const Final a = run_pile(1), c = run_pile(3);
  EXPECT_EQ(a.x, c.x);
  EXPECT_EQ(a.v, c.v);
  EXPECT_EQ(a.energies, c.energies);
}

TEST(Threads, ZeroThreadsIsRefused) {
  reference::PileOptions o;
  o.columns = o.rows = 1;
  const auto mesh = reference::pile_mesh(o);
  solve::Model2D model(mesh, reference::pile_setup(o));
  EXPECT_THROW(model.set_threads(0), std::invalid_argument);
  model.set_threads(2);
  EXPECT_EQ(model.threads(), 2);
}

// Model2D::memory() counts the arrays: every node, cell and candidate pair
// holds at least its own state (x, v, f, m: 56 B per node; node ids, Dm^-1
// and area: 52 B per cell; one index pair and 6 friction forces: 56 B per
// pair), and the counts match the model.
TEST(Model2DMemory, CountsAtLeastTheStateOfEveryEntity) {
  reference::PileOptions o;
  o.columns = o.rows = 4;
  o.gap = 1e-4;
  const auto mesh = reference::pile_mesh(o);
  solve::Model2D model(mesh, reference::pile_setup(o));
  const auto m = model.memory();
  EXPECT_EQ(m.num_nodes, model.num_nodes());
  EXPECT_EQ(m.num_cells, mesh.num_cells());
  ASSERT_GT(m.num_pairs, 0);
  EXPECT_GE(m.nodes, 56u * static_cast<std::size_t>(m.num_nodes));
  EXPECT_GE(m.cells, 52u * static_cast<std::size_t>(m.num_cells));
  EXPECT_GE(m.pairs, 56u * static_cast<std::size_t>(m.num_pairs));
  // And not wildly more (a count that double-counts or sums the wrong
  // sizes): the arrays listed in model2d.h are under 1 kB per cell here.
  EXPECT_LT(m.total(), 1024u * static_cast<std::size_t>(m.num_cells));
  EXPECT_EQ(m.total(), m.nodes + m.cells + m.pairs + m.mesh);
}
