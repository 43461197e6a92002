// Threads (Model2D::set_threads) must not change a result: the threaded
// passes write per-cell and per-pair results and gather them per node, and
// sum energies in fixed blocks, in the serial pass's order. These tests step
// the same model on 1 and 2 threads with every pass threaded (thresholds 0)
// and require the states, energies and friction histories to be equal to
// the last bit (EXPECT_EQ on doubles: no tolerance, none is needed).
#include "rubble/bonds/bond_points.h"
#include "rubble/common/parallel.h"
#include "rubble/common/random.h"
#include "rubble/mesh/gmsh_io.h"
#include "rubble/solve/model2d_parts.h"
#include "tests/support/reference.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

using namespace rubble;

namespace {

struct Final {
  std::vector<double> x, v, energies;
  std::int64_t pairs = 0, stuck = 0;
  solve::Model2D::Snapshot snap;
  std::vector<solve::Model2D::ThreadTimes> thread_times;
};

// A 4 x 4 pile (512 cells, 3 chunks of candidate pairs) with every load the
// punch-through has: gravity, buoyancy (water level through the pile),
// viscous blocks, mass damping for the first 100 steps, stick-slip friction.
// Dry (wet = false), the weight and the damping share one parallel region.
// rigid: the blocks rigid (no cells to compute; the contact pass threaded
// on its own, its friction bound from the contact points per block).
// steps: 400 (fewer: the damping's end and some records are not reached).
Final run_pile(int threads, bool wet = true, std::vector<double> shares = {}, bool rigid = false,
               int steps = 400) {
  reference::PileOptions o;
  o.columns = o.rows = 4;
  o.eta = 1e4;
  o.gap = 1e-4; // blocks touch within the first steps
  const auto mesh = reference::pile_mesh(o);
  auto setup = reference::pile_setup(o);
  setup.water = wet;
  setup.water_level = 0.1;
  if (rigid) setup.kind[0] = solve::BodyKind::rigid;
  solve::Model2D model(mesh, setup);
  model.set_parallel_thresholds(0, 0, 0);
  model.set_threads(threads);
  if (!shares.empty()) model.set_thread_shares(shares);
  reference::set_pile_velocities(model, o);
  // (Rigid blocks have no element limit: their contact limit instead.)
  const auto lim = model.step_limits();
  const double dt = reference::pile_step_fraction * (rigid ? lim.contact : lim.element);
  Final out;
  model.set_mass_damping(50.0);
  for (int k = 0; k < steps; ++k) {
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
  out.thread_times = model.thread_times();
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

// The comparisons here are of runs on more than one thread only if the
// threads did run: a model asking for 2 threads that OpenMP gave one
// (OMP_THREAD_LIMIT=1, a nested region) takes the serial path and would
// compare a serial run with itself. Each thread's own clocks, read inside
// the model's parallel regions, must show work of its own.
TEST(Threads, TwoThreadsBothWorkInTheThreadedPasses) {
#ifndef _OPENMP
  GTEST_SKIP() << "built without OpenMP: the model steps on one thread";
#else
  const Final two = run_pile(2, true, {}, false, 40);
  ASSERT_EQ(two.thread_times.size(), 2u);
  for (std::size_t t = 0; t < two.thread_times.size(); ++t) {
    const auto& tt = two.thread_times[t];
    EXPECT_GT(tt.regions, 0) << "thread " << t;
    EXPECT_GT(tt.cells, 0.0) << "thread " << t << ": no cell forces of its own";
    EXPECT_GT(tt.contact, 0.0) << "thread " << t << ": no contact pairs of its own";
    EXPECT_GT(tt.update, 0.0) << "thread " << t << ": no nodes of its own";
  }
#endif
}

TEST(Threads, DryPileWithMassDampingIsBitIdenticalOnOneAndTwoThreads) {
  const Final a = run_pile(1, false), b = run_pile(2, false);
  EXPECT_GT(a.pairs, 0);
  ASSERT_FALSE(a.energies.empty());
  EXPECT_EQ(a.energies[4], 0.0); // no buoyancy: the dry path
  EXPECT_GT(a.energies[6], 0.0); // dissipated: the mass damping acted
  EXPECT_EQ(a.x, b.x);
  EXPECT_EQ(a.v, b.v);
  EXPECT_EQ(a.energies, b.energies);
  EXPECT_EQ(a.snap.friction_force, b.snap.friction_force);
}

TEST(Threads, RigidPileIsBitIdenticalOnOneTwoAndThreeThreads) {
  const Final a = run_pile(1, true, {}, true);
  EXPECT_GT(a.pairs, 0);
  // The points per block (the friction bound's share of a block's mass)
  // differ from block to block (else a lost count would not show).
  ASSERT_FALSE(a.snap.body_points.empty());
  EXPECT_NE(*std::min_element(a.snap.body_points.begin(), a.snap.body_points.end() - 1),
            *std::max_element(a.snap.body_points.begin(), a.snap.body_points.end() - 1));
  for (int n : {2, 3}) {
    const Final b = run_pile(n, true, {}, true);
    EXPECT_EQ(a.x, b.x) << n << " threads";
    EXPECT_EQ(a.v, b.v) << n << " threads";
    EXPECT_EQ(a.energies, b.energies) << n << " threads";
    EXPECT_EQ(a.snap.body_points, b.snap.body_points) << n << " threads";
    EXPECT_EQ(a.snap.friction_force, b.snap.friction_force) << n << " threads";
  }
}

// The threads' parts (node ranges, cell blocks, tie groups, contact
// ranges) follow their shares: lopsided parts, either way, give the same
// results too.
TEST(Threads, LopsidedPartsAgreeToo) {
  const Final a = run_pile(1);
  for (const auto& shares : {std::vector<double>{0.8, 0.2}, std::vector<double>{0.2, 0.8},
                             std::vector<double>{1, 3, 1}}) {
    const Final b = run_pile(static_cast<int>(shares.size()), true, shares);
    EXPECT_EQ(a.x, b.x);
    EXPECT_EQ(a.v, b.v);
    EXPECT_EQ(a.energies, b.energies);
    EXPECT_EQ(a.snap.friction_force, b.snap.friction_force);
  }
}

TEST(Threads, SharesAreCheckedAndNormalised) {
  reference::PileOptions o;
  o.columns = o.rows = 2;
  const auto mesh = reference::pile_mesh(o);
  solve::Model2D model(mesh, reference::pile_setup(o));
  model.set_threads(2);
  EXPECT_EQ(model.thread_shares()[0], 0.5); // equal unless set
  model.set_thread_shares(std::vector<double>{3, 1});
  EXPECT_DOUBLE_EQ(model.thread_shares()[0], 0.75);
  EXPECT_THROW(model.set_thread_shares(std::vector<double>{1}), std::invalid_argument);
  EXPECT_THROW(model.set_thread_shares(std::vector<double>{1, 0}), std::invalid_argument);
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

// --- freeze bonds ------------------------------------------------------------

namespace {

// Bond points on a chain of node pairs plus clusters where three and four
// nodes meet (tie groups of 3 and 4 nodes, some with a closed loop), with
// random normals, lengths, masses, forces and positions.
struct BondProblem {
  bonds::BondPoints points;
  bonds::PointStrengths strengths;
  bonds::BondHistory h;
  bonds::LawParameters law;
  std::vector<double> m, f, x;
};

BondProblem bond_problem(std::int32_t pairs, std::int32_t clusters) {
  Random rng(7);
  std::vector<std::int32_t> na, nb;
  std::int32_t node = 0;
  for (std::int32_t i = 0; i < pairs; ++i, node += 2) {
    na.push_back(node);
    nb.push_back(node + 1);
  }
  for (std::int32_t c = 0; c < clusters; ++c, node += 4) {
    // 4 nodes: a triangle 0-1-2 (a loop) and 3 hung on 2.
    for (auto [a, b] : {std::pair{0, 1}, {1, 2}, {0, 2}, {2, 3}}) {
      na.push_back(node + a);
      nb.push_back(node + b);
    }
  }
  const auto np = static_cast<std::int32_t>(na.size());
  std::vector<double> len(np), nrm(2 * static_cast<std::size_t>(np));
  for (std::int32_t p = 0; p < np; ++p) {
    len[p] = rng.uniform(0.05, 0.2);
    const double th = rng.uniform(0.0, 6.283185307179586);
    nrm[2 * p] = std::cos(th);
    nrm[2 * p + 1] = std::sin(th);
  }
  BondProblem b;
  b.points = bonds::make_bond_points(2, node, na, nb, std::move(len), std::move(nrm),
                                     std::vector<std::int32_t>(np, 0));
  bonds::InterfaceProperties props;
  props.sigma_cr = 2e4;
  props.tau_cr = 1e4;
  props.fracture_energy = 1.0;
  props.spread = bonds::Spread::lognormal;
  props.spread_width = 0.5;
  const std::vector<std::string> names = {"default"};
  b.strengths = bonds::assign_strengths(b.points, names, {{"default", props}}, 3);
  b.h = bonds::BondHistory(b.points, b.strengths);
  b.m.resize(static_cast<std::size_t>(node));
  for (double& v : b.m) v = rng.uniform(1.0, 10.0);
  b.f.resize(2 * static_cast<std::size_t>(node));
  for (double& v : b.f) v = rng.uniform(-4e3, 4e3);
  b.x.assign(2 * static_cast<std::size_t>(node), 0.0);
  return b;
}

// Steps the bond passes alone (tie pass, failure check, then openings that
// grow step by step and the cohesive pass) on `threads` threads; returns
// every output of every step.
struct BondRun {
  std::vector<double> a, hold, fc;
  std::vector<std::int32_t> counts;
  bonds::BondHistory h;
};

BondRun run_bond_passes(int threads) {
  BondProblem b = bond_problem(3000, 300);
  bonds::TieWorkspace tws(b.points);
  bonds::CohesiveWorkspace cws(b.points);
  const std::size_t nv = b.f.size();
  std::vector<double> a(nv), hold(2 * static_cast<std::size_t>(b.points.size())), fc(nv);
  Random rng(11);
  BondRun out;
  for (int step = 0; step < 12; ++step) {
    std::fill(fc.begin(), fc.end(), 1.0); // the pass adds into f
    const std::int32_t broke =
        bonds::cohesive_pass(b.points, b.strengths, b.law, b.x, b.h, fc, cws, threads);
    for (std::size_t i = 0; i < nv; ++i) a[i] = b.f[i] / b.m[i / 2];
    bonds::tie_pass(b.points, b.h.state, b.m, b.f, a, hold, tws, threads);
    const std::int32_t released =
        bonds::release_failed(b.points, b.strengths, b.law, hold, b.m, 1e-4, b.h, threads);
    out.counts.insert(out.counts.end(), {broke, released});
    out.a.insert(out.a.end(), a.begin(), a.end());
    out.hold.insert(out.hold.end(), hold.begin(), hold.end());
    out.fc.insert(out.fc.end(), fc.begin(), fc.end());
    // Open the bonds: random increments of up to 4e-5 m per step (delta_f
    // here is 2 G / sigma_cr ~ 1e-4 m: points soften over a few steps and
    // break).
    for (double& v : b.x) v += rng.uniform(-4e-5, 4e-5);
  }
  out.h = b.h;
  return out;
}

void expect_same_history(const bonds::BondHistory& a, const bonds::BondHistory& b) {
  EXPECT_EQ(a.state, b.state);
  EXPECT_EQ(a.f0, b.f0);
  EXPECT_EQ(a.force0, b.force0);
  EXPECT_EQ(a.delta_f, b.delta_f);
  EXPECT_EQ(a.delta_0, b.delta_0);
  EXPECT_EQ(a.delta_m, b.delta_m);
  EXPECT_EQ(a.mix, b.mix);
  EXPECT_EQ(a.dissipated, b.dissipated);
}

} // namespace

// The three bond passes alone, with groups of 2, 3 and 4 nodes: every
// output (accelerations, holding forces, cohesive nodal forces, counts and
// the whole history) equal to the last bit on 1, 2 and 3 threads.
TEST(Threads, BondPassesAreBitIdenticalOnOneTwoAndThreeThreads) {
  const BondRun r1 = run_bond_passes(1);
  // The run exercises release, softening and breaking.
  std::int32_t broke = 0, released = 0;
  for (std::size_t i = 0; i < r1.counts.size(); i += 2) {
    broke += r1.counts[i];
    released += r1.counts[i + 1];
  }
  EXPECT_GT(released, 1000);
  EXPECT_GT(broke, 100);
  const auto c = bonds::count_states(r1.h);
  EXPECT_GT(c.softening, 100); // some still softening at the end
  for (int threads : {2, 3}) {
    SCOPED_TRACE(threads);
    const BondRun r = run_bond_passes(threads);
    EXPECT_EQ(r.counts, r1.counts);
    EXPECT_EQ(r.a, r1.a);
    EXPECT_EQ(r.hold, r1.hold);
    EXPECT_EQ(r.fc, r1.fc);
    expect_same_history(r.h, r1.h);
  }
}

namespace {

// The stack of meshing/stack2d.geo (four ice blocks in running bond on a
// floor; where three blocks meet a tie group has three nodes), weak bonds
// with a random spread, the blocks thrown apart and together: bonds
// release, soften and break, contact starts across the broken ones.
struct BondedFinal {
  std::vector<double> x, v, energies, force;
  solve::Model2D::Snapshot snap;
  bonds::BondCounts counts;
  std::int32_t max_softening = 0, largest_group = 0, points = 0;
  // Contact exclusions at the start, at the end (kept up step by step as
  // points fail), and rebuilt from the end state's bond states.
  std::vector<contact::IndexPair> ex_start, ex_end, ex_rebuilt;
};

// serial_bonds: the bond passes of the steps outside the one-region path
// (energy records, broad-phase rebuilds) on one thread (fewer points than
// the threshold) while the cells are threaded; in the one-region steps each
// thread adds its own nodes' cohesive forces either way.
BondedFinal run_bonded_stack(int threads, bool serial_bonds = false) {
  const auto mesh =
      mesh::mesh_geo(std::filesystem::path(RUBBLE_SOURCE_DIR) / "meshing/stack2d.geo", {0.04, 1});
  solve::ModelSetup setup;
  for (const auto& name : mesh.material_names()) {
    setup.materials.push_back(fem::plane_strain(1e8, 0.3, 1e3, 900));
    setup.kind.push_back(name == "floor" ? solve::BodyKind::prescribed
                                         : solve::BodyKind::deformable);
    setup.velocity.push_back({0, 0});
  }
  setup.penalty = 1e9;
  setup.friction = 0.3;
  setup.gravity = 9.81;
  bonds::InterfaceProperties weak;
  weak.sigma_cr = 2e4;
  weak.tau_cr = 1e4;
  weak.fracture_energy = 1.0;
  weak.spread = bonds::Spread::lognormal;
  weak.spread_width = 0.5;
  setup.interfaces["freeze"] = weak; // not "default", the faces on the floor
  solve::Model2D model(mesh, setup);
  const std::int32_t np = model.bond_points().size();
  if (serial_bonds) {
    EXPECT_GT(mesh.num_cells(), 2 * np); // the cells stay threaded
  }
  model.set_parallel_thresholds(serial_bonds ? static_cast<std::size_t>(np) + 1 : 0, 0, 0);
  model.set_threads(threads);
  Random rng(5);
  for (std::int32_t b = 0; b < mesh.num_bodies(); ++b)
    if (mesh.material_names()[mesh.body_material()[b]] != "floor")
      model.set_body_velocity(b, rng.uniform(-0.1, 0.1), rng.uniform(-0.1, 0.1));
  const double dt = 0.3 * model.step_limits().limit();
  BondedFinal out;
  out.ex_start = model.contact_exclusions();
  out.points = model.bond_points().size();
  for (std::int32_t g = 0; g < model.bond_points().num_groups(); ++g)
    out.largest_group = std::max(out.largest_group, model.bond_points().group_nodes.num_links(g));
  for (int k = 0; k < 600; ++k) {
    if (k % 50 == 0) model.request_energy();
    model.step(dt);
    if (k % 50 == 0) {
      const auto& e = model.energies();
      out.energies.insert(out.energies.end(), {e.kinetic, e.strain, e.contact, e.gravity, e.bond,
                                               e.bond_dissipated, e.residual});
    }
    for (const auto& f : model.material_force()) out.force.insert(out.force.end(), {f[0], f[1]});
    out.max_softening = std::max(out.max_softening, model.bond_counts().softening);
  }
  out.x.assign(model.x().begin(), model.x().end());
  out.v.assign(model.v().begin(), model.v().end());
  out.snap = model.snapshot();
  out.counts = model.bond_counts();
  out.ex_end = model.contact_exclusions();
  solve::Model2D fresh(mesh, setup);
  fresh.restore(out.snap);
  out.ex_rebuilt = fresh.contact_exclusions();
  return out;
}

} // namespace

// The whole step with bonds threaded (thresholds 0): states, energies, the
// floor's force at every step, the bond history and the friction history
// equal to the last bit on 1, 2 and 3 threads.
TEST(Threads, BondedStackIsBitIdenticalOnOneTwoAndThreeThreads) {
  const BondedFinal a = run_bonded_stack(1);
  EXPECT_GE(a.largest_group, 3); // a general tie group (three blocks meet)
  EXPECT_GT(a.max_softening, 0); // cohesive pass at work
  EXPECT_GT(a.counts.broken, 0); // and points broke
  EXPECT_GT(a.counts.intact, 0); // not all at once
  ASSERT_FALSE(a.energies.empty());
  // The exclusions dropped step by step as points failed are those the
  // bond states give when rebuilt from scratch, and some were dropped.
  EXPECT_LT(a.ex_end.size(), a.ex_start.size());
  EXPECT_FALSE(a.ex_end.empty());
  EXPECT_EQ(a.ex_end, a.ex_rebuilt);
  for (int threads : {2, 3})
    for (bool serial_bonds : {false, true}) {
      SCOPED_TRACE(testing::Message() << threads << " threads, serial bonds " << serial_bonds);
      const BondedFinal b = run_bonded_stack(threads, serial_bonds);
      EXPECT_EQ(a.x, b.x);
      EXPECT_EQ(a.v, b.v);
      EXPECT_EQ(a.energies, b.energies);
      EXPECT_EQ(a.force, b.force);
      expect_same_history(a.snap.bonds, b.snap.bonds);
      EXPECT_EQ(a.snap.friction_pairs, b.snap.friction_pairs);
      EXPECT_EQ(a.snap.friction_force, b.snap.friction_force);
    }
}

// --- broad phase -------------------------------------------------------------

namespace {

// A random pile of n small triangles (one body each, a few sharing a body)
// in a square of side L: overlapping and near boxes everywhere.
struct Tris {
  std::vector<std::int32_t> tri, body;
  std::vector<double> x;
};

Tris random_tris(std::int32_t n, double side, std::uint64_t seed) {
  Random rng(seed);
  Tris t;
  for (std::int32_t i = 0; i < n; ++i) {
    const double cx = rng.uniform(0.0, side), cy = rng.uniform(0.0, side);
    const auto first = static_cast<std::int32_t>(t.x.size() / 2);
    for (int k = 0; k < 3; ++k)
      t.x.insert(t.x.end(), {cx + rng.uniform(-0.02, 0.02), cy + rng.uniform(-0.02, 0.02)});
    t.tri.insert(t.tri.end(), {first, first + 1, first + 2});
    t.body.push_back(i / 3);
  }
  return t;
}

struct BroadOut {
  std::vector<contact::IndexPair> pairs, seg_pairs;
  std::vector<int> rebuild;
  bool hashed = false;
};

BroadOut broad(const Tris& t, int threads) {
  contact::BroadPhase2D bp;
  bp.set_threads(threads, 0, 0);
  const double side = t.x.empty() ? 1.0 : *std::max_element(t.x.begin(), t.x.end());
  bp.set_segments(std::vector<double>{0.0, 0.0, side, 0.0, 0.0, 0.0, 0.0, side});
  bp.build(t.tri, t.x, t.body, 0.005);
  // Exclude every 7th candidate (as intact bonds would).
  std::vector<contact::IndexPair> ex;
  for (std::size_t k = 0; k < bp.pairs().size(); k += 7) ex.push_back(bp.pairs()[k]);
  bp.set_excluded_pairs(ex);
  bp.build(t.tri, t.x, t.body, 0.005);
  BroadOut out;
  out.pairs.assign(bp.pairs().begin(), bp.pairs().end());
  out.seg_pairs.assign(bp.segment_pairs().begin(), bp.segment_pairs().end());
  out.hashed = bp.stats().hashed;
  // The rebuild check: unmoved, one node moved by 0.4 margin, by 0.6 margin, a NaN.
  std::vector<double> x = t.x;
  out.rebuild.push_back(bp.needs_rebuild(x));
  x[x.size() / 2] += 0.4 * 0.005;
  out.rebuild.push_back(bp.needs_rebuild(x));
  x[x.size() / 2 + 1] += 0.6 * 0.005 * 1.7;
  out.rebuild.push_back(bp.needs_rebuild(x));
  x = t.x;
  x.back() = std::nan("");
  out.rebuild.push_back(bp.needs_rebuild(x));
  return out;
}

} // namespace

// The candidate pairs (sorted, exclusions applied), the segment pairs and
// the rebuild check are the same for 1, 2 and 3 threads, on a packed
// random pile (dense bins) and a sparse one (hashed bins).
TEST(Threads, BroadPhasePairsAreTheSameOnOneTwoAndThreeThreads) {
  for (const double side : {3.0, 300.0}) {
    SCOPED_TRACE(side);
    const Tris t = random_tris(20000, side, 17);
    const BroadOut a = broad(t, 1);
    EXPECT_EQ(a.hashed, side > 100.0);
    if (side < 100.0) {
      EXPECT_GT(a.pairs.size(), 20000u); // a dense pile
    }
    EXPECT_GT(a.seg_pairs.size(), 0u);
    EXPECT_TRUE(std::is_sorted(a.pairs.begin(), a.pairs.end()));
    EXPECT_EQ(a.rebuild, (std::vector<int>{0, 0, 1, 1}));
    for (int threads : {2, 3}) {
      SCOPED_TRACE(threads);
      const BroadOut b = broad(t, threads);
      EXPECT_EQ(a.pairs, b.pairs);
      EXPECT_EQ(a.seg_pairs, b.seg_pairs);
      EXPECT_EQ(a.rebuild, b.rebuild);
    }
  }
}

// The thresholds follow the waiting policy libgomp reads: cheap regions
// (spinning) let the node loops of problem (b)'s 10^4 nodes and the element
// pass of a 3,856-cell punch-through run threaded; sleeping threads (a
// wake-up per region) keep them on one.
TEST(Threads, ThresholdsFollowTheWaitPolicy) {
  const char* p0 = std::getenv("OMP_WAIT_POLICY");
  const char* s0 = std::getenv("GOMP_SPINCOUNT");
  const std::string p = p0 ? p0 : "", sc = s0 ? s0 : "";
  auto nodes = [] { return solve::Model2D::default_thresholds().nodes; };
  unsetenv("OMP_WAIT_POLICY");
  unsetenv("GOMP_SPINCOUNT");
  EXPECT_EQ(nodes(), 2048u);
  EXPECT_EQ(solve::Model2D::default_thresholds().cells, 1024u);
  setenv("OMP_WAIT_POLICY", "PASSIVE", 1);
  EXPECT_EQ(nodes(), 16384u);
  EXPECT_EQ(solve::Model2D::default_thresholds().cells, 4096u);
  setenv("OMP_WAIT_POLICY", "active", 1);
  EXPECT_EQ(nodes(), 2048u);
  setenv("GOMP_SPINCOUNT", "0", 1);
  EXPECT_EQ(nodes(), 16384u);
  if (p0)
    setenv("OMP_WAIT_POLICY", p.c_str(), 1);
  else
    unsetenv("OMP_WAIT_POLICY");
  if (s0)
    setenv("GOMP_SPINCOUNT", sc.c_str(), 1);
  else
    unsetenv("GOMP_SPINCOUNT");
}

// The threads layer (common/parallel.h): a region runs its body once per
// thread with distinct ids below the team size; for_static gives every
// index to exactly one thread, in contiguous ranges in thread order (the
// broad phase joins its threads' lists in that order); for_dynamic gives
// every index once; Count adds the threads' parts; the barrier orders a
// write before every thread's read. One thread: the calling thread, team 1.
TEST(ThreadsLayer, RegionsLoopsAndCountsCoverEveryIndexOnce) {
  for (const int threads : {1, 2, 3}) {
    constexpr std::int64_t n = 1000;
    std::vector<int> owner(n, -1), seen(n, 0);
    std::vector<int> ids(static_cast<std::size_t>(threads), 0);
    std::vector<int> after(static_cast<std::size_t>(threads), -1);
    int team_seen = 0;
    std::int64_t flag = 0;
    par::Count count;
    par::region(threads, [&](int t, int team) {
      EXPECT_TRUE(t >= 0 && t < team && team <= threads) << t << " of " << team;
      ++ids[static_cast<std::size_t>(t)];
      if (t == 0) team_seen = team;
      std::int64_t mine = 0;
      par::for_static(n, [&](std::int64_t i) {
        owner[static_cast<std::size_t>(i)] = t;
        ++mine;
      });
      par::for_dynamic(n, 16, [&](std::int64_t i) { ++seen[static_cast<std::size_t>(i)]; });
      count.add(mine);
      if (t == 0) flag = 42;
      par::barrier();
      after[static_cast<std::size_t>(t)] = static_cast<int>(flag);
    });
    ASSERT_GE(team_seen, 1);
#ifdef _OPENMP
    EXPECT_EQ(team_seen, threads) << "OpenMP gave fewer threads than asked";
#else
    EXPECT_EQ(team_seen, 1);
#endif
    for (int t = 0; t < team_seen; ++t) {
      EXPECT_EQ(ids[static_cast<std::size_t>(t)], 1) << "thread " << t;
      EXPECT_EQ(after[static_cast<std::size_t>(t)], 42) << "thread " << t;
    }
    EXPECT_EQ(count.value(), n);
    for (std::int64_t i = 0; i < n; ++i) {
      EXPECT_EQ(seen[static_cast<std::size_t>(i)], 1) << i;
      ASSERT_GE(owner[static_cast<std::size_t>(i)], 0) << i;
      if (i > 0) { // contiguous ranges in thread order
        EXPECT_GE(owner[static_cast<std::size_t>(i)], owner[static_cast<std::size_t>(i - 1)]) << i;
      }
    }
    EXPECT_EQ(owner.back(), team_seen - 1);
  }
}
