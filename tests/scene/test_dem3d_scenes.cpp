// 3D DEM scenes end to end: the shipped scenes/ files read and built into
// the model (the incline against the Coulomb rate, the floating block's
// load balance), a run through run_scene with its outputs, a stopped and
// resumed run against the uninterrupted one, and bad 3D input refused by
// key.

#include "rubble/analysis/punch3d.h"
#include "rubble/common/error.h"
#include "rubble/io/json.h"
#include "rubble/io/vtk.h"
#include "rubble/scene/Scene.h"
#include "rubble/solve/run.h"
#include "rubble/solve/run3d.h"
#include "tests/support/support.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <sstream>

namespace {

using namespace rubble;

std::filesystem::path scenes_dir() {
  return std::filesystem::path(RUBBLE_SOURCE_DIR) / "scenes";
}

scene::Scene scene_file(const std::string& name, const std::vector<std::string>& sets = {}) {
  return scene::load_scene(scenes_dir() / name, sets);
}

// Runs a scene quietly (options.quiet set), its log discarded.
solve::RunResult run_quiet(const scene::Scene& s, solve::RunOptions o = {}) {
  o.quiet = true;
  std::ostringstream log;
  return solve::run_scene(s, o, log);
}

dem3d::Model3D model_of(const scene::Scene& s) {
  solve::Model3DInput in = solve::model3d_input(s);
  return dem3d::Model3D(std::move(in.bodies), std::move(in.planes), std::move(in.setup));
}

// scenes/incline3d.toml: on the 35 degree plane the mu = 0.5 block slides
// with g (sin 35 - 0.5 cos 35) within 0.5 % (along the slope, from the
// velocity between 0.3 and 0.6 s), the mu = 0.8 block (its pair law) does
// not creep (1e-6 m/s).
TEST(Dem3DScenes, TheInclineSceneSlidesAndSticksByItsPairLaws) {
  const scene::Scene s = scene_file("incline3d.toml");
  dem3d::Model3D m = model_of(s);
  ASSERT_EQ(m.num_bodies(), 2);
  const double dt = s.time.safety * m.initial_step_bound().dt;
  const double th = 35 * M_PI / 180;
  const double down[3] = {std::cos(th), 0, -std::sin(th)}; // down the slope
  auto along = [&](const dem3d::Vec3& v) {
    return v[0] * down[0] + v[1] * down[1] + v[2] * down[2];
  };
  double v1 = 0, t1 = 0, s1 = 0;
  while (m.time() < 0.6) {
    m.step(dt);
    if (t1 == 0 && m.time() >= 0.3) {
      t1 = m.time();
      v1 = along(m.velocity(0));
      s1 = along(m.centre(1));
    }
  }
  const double a = (along(m.velocity(0)) - v1) / (m.time() - t1);
  EXPECT_NEAR(a / (9.81 * (std::sin(th) - 0.5 * std::cos(th))), 1.0, 0.005);
  EXPECT_LT(std::abs(along(m.centre(1)) - s1) / (m.time() - t1), 1e-6);
}

// scenes/float3d.toml run through run_scene (4 s): the outputs a run
// promises (history with every column, a VTK frame per 0.5 s, summary,
// checkpoint), and the block floats: its submerged volume, averaged over
// the last 2 s of heave (the quadratic drag damps small motion slowly),
// times rho_w within 1 % of its mass; the energy residual below 1e-3 of
// what drag dissipated.
TEST(Dem3DScenes, TheFloatingBlockSceneRunsAndFloats) {
  test::TempDir dir("float3d");
  const scene::Scene s =
      scene_file("float3d.toml", {"time.duration=4.0", "output.dir=\"" + dir.string() + "/run\""});
  const solve::RunResult r = run_quiet(s);
  EXPECT_FALSE(r.stopped);
  for (const char* f : {"history.csv", "history.h5", "summary.json", "checkpoint.h5", "rubble.pvd",
                        "scene.toml", "manifest.json", "vtk/state_8.vtu"})
    EXPECT_TRUE(std::filesystem::exists(dir / "run" / f)) << f;
  const test::History h = test::read_history(dir / "run" / "history.h5");
  EXPECT_EQ(h.num_rows(), 101u);
  const double mass = 917.0 * 0.12;
  const auto t = h.column("t [s]"), v = h.column("V_submerged [m^3]");
  double mean = 0;
  int n = 0;
  for (std::size_t i = 0; i < t.size(); ++i)
    if (t[i] >= 2.0) {
      mean += v[i];
      ++n;
    }
  EXPECT_NEAR(mean / n * 1025 / mass, 1.0, 0.01);
  const double dissipated = h.column("E_diss [J]").back();
  EXPECT_GT(dissipated, 1.0);
  EXPECT_LT(std::abs(h.column("E_residual [J]").back()), 1e-3 * dissipated);
  const io::Json sum = io::read_json(dir / "run" / "summary.json");
  EXPECT_EQ(sum["status"], "complete");
  EXPECT_EQ(sum["dimension"], 3);
}

// A run of scenes/settle3d.toml (settling only, cut to 0.25 s) stopped
// between records near t = 0.19 s (the first layer on the floor) and
// resumed writes the history of the run that never stopped, bit for bit.
TEST(Dem3DScenes, AStoppedAndResumedRunIsTheUninterruptedRun) {
  test::TempDir dir("settle3d");
  auto scene_in = [&](const std::string& sub) {
    return scene_file("settle3d.toml",
                      {"settle.max_duration=0.25", "output.history_interval=0.005",
                       "output.vtk=false", "output.dir=\"" + dir.string() + "/" + sub + "\""});
  };
  run_quiet(scene_in("whole"));
  const test::History whole = test::read_history(dir / "whole" / "history.h5");
  const std::vector<double> t = whole.column("t [s]");
  std::size_t row = 0;
  while (row + 1 < t.size() && t[row] < 0.19) ++row;
  ASSERT_LT(row + 1, t.size());
  solve::RunOptions stop;
  stop.stop_at_step = static_cast<std::int64_t>(whole.at(row, "step [-]")) + 7;
  const solve::RunResult r1 = run_quiet(scene_in("split"), stop);
  ASSERT_TRUE(r1.stopped);
  solve::RunOptions again;
  again.resume = dir / "split" / "checkpoint.h5";
  const solve::RunResult r2 = run_quiet(scene_in("split"), again);
  EXPECT_FALSE(r2.stopped);
  const test::History a = test::read_history(dir / "whole" / "history.h5");
  const test::History b = test::read_history(dir / "split" / "history.h5");
  ASSERT_EQ(a.columns, b.columns);
  ASSERT_EQ(a.values.size(), b.values.size());
  EXPECT_EQ(std::memcmp(a.values.data(), b.values.data(), a.values.size() * sizeof(double)), 0);
  EXPECT_GT(a.column("contacts [-]").back() + a.column("plane_contacts [-]").back(), 0);
}

// scenes/punch3d.toml with a short settling (0.3 s, the rubble released 1
// to 2 cm under the covers) and test (0.05 s):
// the platen waits while the rubble settles (no work in), the phase column
// turns from 0 to 1 at the test's start, settled.h5 holds that state, and a
// run resumed from it writes the test's rows of the first run bit for bit.
TEST(Dem3DScenes, SettlingHoldsThePlatenAndItsStateRerunsTheTest) {
  test::TempDir dir("punch3d");
  auto scene_in = [&](const std::string& sub) {
    return scene_file("punch3d.toml",
                      {"settle.max_duration=0.3", "indentor.stroke=0.0", "time.duration=0.05",
                       "output.vtk=false", "blocks.rubble.centre=[-0.44, -0.22, -0.25]",
                       "output.history_interval=0.01",
                       "output.dir=\"" + dir.string() + "/" + sub + "\""});
  };
  run_quiet(scene_in("run"));
  ASSERT_TRUE(std::filesystem::exists(dir / "run" / "settled.h5"));
  const test::History a = test::read_history(dir / "run" / "history.h5");
  const auto phase = a.column("phase [-]"), w = a.column("W_in [J]"), t = a.column("t [s]");
  const auto por = a.column("porosity [-]");
  std::size_t first_test = 0;
  while (first_test < phase.size() && phase[first_test] == 0) ++first_test;
  ASSERT_GT(first_test, 0u);
  ASSERT_LT(first_test, phase.size());
  EXPECT_NEAR(t[first_test], 0.3, 1e-3);
  for (std::size_t i = 0; i < first_test; ++i) EXPECT_EQ(w[i], 0) << i;
  EXPECT_GT(w.back(), 0); // the platen pushes in the test
  // The indentor's columns: y_I = v tau^2 / (2 ramp) while it accelerates
  // over indentor.ramp = 0.2 s (the ramp's scale at each step's midpoint
  // integrates it exactly: 1e-10 m of round-off), 0 while settling; F_I is the rubble's
  // force on the platen against its travel (down), F_platen_z, the same
  // bits; the volumes moving down faster than 0.2, 0.5 and 0.9 of the
  // speed are ordered and within the blocks' volume.
  const auto y = a.column("y_I [m]"), fi = a.column("F_I [N]"), fz = a.column("F_platen_z [N]");
  const auto v1 = a.column("V_down_0.01 [m^3]"), v2 = a.column("V_down_0.025 [m^3]"),
             v3 = a.column("V_down_0.045 [m^3]");
  for (std::size_t i = 0; i < y.size(); ++i) {
    const double tau = phase[i] == 1 ? t[i] - t[first_test] : 0.0;
    EXPECT_NEAR(y[i], 0.05 * tau * tau / (2 * 0.2), 1e-10) << i;
    EXPECT_EQ(fi[i], fz[i]) << i;
    EXPECT_GE(v1[i], v2[i]);
    EXPECT_GE(v2[i], v3[i]);
    EXPECT_GE(v3[i], 0.0);
    EXPECT_LE(v1[i], 30 * 0.2 * 0.2 * 0.1 * (1 + 1e-12));
  }
  for (const double p : por) {
    EXPECT_GT(p, 0);
    EXPECT_LT(p, 1);
  }
  // Rerun the test from the settled state.
  solve::RunOptions again;
  again.resume = dir / "run" / "settled.h5";
  const test::History before = a;
  run_quiet(scene_in("run"), again);
  const test::History b = test::read_history(dir / "run" / "history.h5");
  ASSERT_EQ(before.values.size(), b.values.size());
  EXPECT_EQ(std::memcmp(before.values.data(), b.values.data(), b.values.size() * sizeof(double)),
            0);
}

// A plate as the indentor: scenes/float3d.toml's floe settled at its draft,
// then a 2 x 2 m plate 2 cm above it pushed down at 0.02 m/s over a stroke
// of 4 cm (ramp 0.2 s). F_I is the plate's load against its travel
// (-F_press_z: the same bits), y_I its travel, v (tau - ramp / 2) at the
// end (the ramp's midpoint scale integrates exactly; 1e-10 m is the
// round-off of some 1e4 position increments). Once the
// plate presses the floe, F_I carries the floe's excess buoyancy
// rho_w g V_submerged - m g: their impulses over the last second agree
// within 1 % of the excess plus the floe's change of momentum (F_I is each
// record's mean, the excess is taken at the
// records and integrated by the trapezoid rule; the rest is the heave's
// change of momentum, bounded by the kinetic energy at the window's ends,
// and the drag).
TEST(Dem3DScenes, APlateIndentorPushesAFloeUnder) {
  test::TempDir dir("press3d");
  const scene::Scene s = scene_file("float3d.toml", {"blocks.floe.rotation=[0.0, 0.0, 0.0]",
                                                     "blocks.floe.centre=[0.0, 0.0, -0.075]",
                                                     "time.duration=0.0",
                                                     "time.dt=0.0",
                                                     "contact.penalty=1e6",
                                                     "contact.damping=1e7",
                                                     "materials.steel.motion=\"fixed\"",
                                                     "planes.press.material=\"steel\"",
                                                     "planes.press.point=[0.0, 0.0, 0.04]",
                                                     "planes.press.normal=[0.0, 0.0, -1.0]",
                                                     "planes.press.velocity=[0.0, 0.0, -0.02]",
                                                     "planes.press.shape=\"rectangle\"",
                                                     "planes.press.size=[2.0, 2.0]",
                                                     "indentor.name=\"press\"",
                                                     "indentor.stroke=0.04",
                                                     "indentor.ramp=0.2",
                                                     "settle.enabled=true",
                                                     "settle.damping=2.0",
                                                     "settle.max_duration=12.0",
                                                     "settle.kinetic_threshold=1e-8",
                                                     "output.vtk=false",
                                                     "output.history_interval=0.005",
                                                     "output.dir=\"" + dir.string() + "/run\""});
  run_quiet(s);
  const test::History h = test::read_history(dir / "run" / "history.h5");
  const auto t = h.column("t [s]"), phase = h.column("phase [-]"), y = h.column("y_I [m]"),
             fi = h.column("F_I [N]"), fz = h.column("F_press_z [N]"),
             v = h.column("V_submerged [m^3]");
  for (std::size_t i = 0; i < y.size(); ++i) EXPECT_EQ(fi[i], fz[i]) << i;
  std::size_t first = 0;
  while (phase[first] == 0) ++first;
  EXPECT_NEAR(y.back(), 0.02 * (t.back() - t[first] - 0.1), 1e-10);
  const double mass = 917 * 1.0 * 0.6 * 0.2, weight = mass * 9.81;
  const auto ek = h.column("E_kin [J]");
  double load = 0, excess = 0;
  std::size_t from = 0;
  for (std::size_t i = first + 1; i < t.size(); ++i)
    if (t[i] > t.back() - 1.0) {
      if (from == 0) from = i - 1;
      const double dt = t[i] - t[i - 1];
      load += fi[i] * dt;
      excess += (0.5 * 1025 * 9.81 * (v[i] + v[i - 1]) - weight) * dt;
    }
  EXPECT_GT(excess, 30.0) << "the floe is pushed under";
  // The balance's rest: the floe's change of momentum over the window (the
  // pressed floe chatters against the plate), at most m (|v_0| + |v_1|)
  // with |v| <= sqrt(2 E_kin / m) at the window's ends, and the drag.
  const double momentum = mass * (std::sqrt(2 * ek[from] / mass) + std::sqrt(2 * ek.back() / mass));
  EXPECT_LT(std::abs(load - excess), momentum + 0.01 * excess)
      << "load " << load << " N s, excess " << excess << " N s, momentum bound " << momentum;
}

// Settling's rest test over settle.rest_time: scenes/float3d.toml's floe
// dropped into water heaves (E_kin up to 35 J); without damping its
// kinetic energy passes below 0.5 J at the heave's turning points. With
// rest_time = 0 the first such point ends the settling (at 0.64 s, the
// known flaw of an instantaneous test); with 0.5 s (longer than half the
// heave period, 0.3 s) the floe is never at rest and settling runs to its
// longest, 4 s.
TEST(Dem3DScenes, SettlingEndsAtRestOnlyAfterTheRestTime) {
  test::TempDir dir("rest");
  auto first_test_time = [&](const std::string& rest_time) {
    run_quiet(scene_file("float3d.toml",
                         {"settle.enabled=true", "settle.max_duration=4.0",
                          "settle.min_duration=0.2", "settle.kinetic_threshold=0.5",
                          "settle.rest_time=" + rest_time, "time.duration=0.1", "output.vtk=false",
                          "output.dir=\"" + dir.string() + "/r" + rest_time + "\""}));
    const test::History h = test::read_history(dir / ("r" + rest_time) / "history.h5");
    const auto phase = h.column("phase [-]"), t = h.column("t [s]");
    std::size_t i = 0;
    while (i < phase.size() && phase[i] == 0) ++i;
    return i < t.size() ? t[i] : -1.0;
  };
  const double instant = first_test_time("0.0");
  EXPECT_GT(instant, 0.2);
  EXPECT_LT(instant, 1.0);
  EXPECT_NEAR(first_test_time("0.5"), 4.0, 0.02);
}

// scenes/lab3d_small.toml, the laboratory basin at a third of its size,
// run as shipped (settled, then the platen from 50 mm above the water to 60
// mm below it at 50 mm/s): the load rises with y_I (over the first quarter
// of the stroke, where the platen meets the layer's freeboard, F_I's mean
// is below 0.6 of its mean over the last quarter, and the level after the
// rise is above 3 N: the layer's net buoyancy under the platen is about 10
// N; measured 0.3 and 11 N); the instrumented wall's F_x is recorded and
// positive (the floating layer presses on it from the start); the test's
// energy residual is below 1% of the work done (measured 1e-4). The open-
// water reference (no rubble: blocks.rubble.count = [0, 0, 0]) loads the
// platen with nothing (no flow; a prescribed body carries no buoyancy), so
// F_R = F_I. The last frame's R field is 1 on the platen (it moves y_I
// exactly: 1e-12 is round-off) and its test displacement is -y_I along z.
TEST(Dem3DScenes, ASmallBasinPunchLoadsTheRubbleAndTheWall) {
  test::TempDir dir("lab3d_small");
  solve::RunOptions o;
  o.threads = 2;
  run_quiet(scene_file("lab3d_small.toml", {"output.dir=\"" + dir.string() + "/run\""}), o);
  run_quiet(scene_file("lab3d_small.toml", {"blocks.rubble.count=[0, 0, 0]", "time.dt=4e-5",
                                            "output.dir=\"" + dir.string() + "/open\""}));
  std::ostringstream log;
  const analysis::Punch3DAnalysis a =
      analysis::analyze_run3d(dir / "run", dir / "open", false, log);
  EXPECT_EQ(a.run_status, "complete");
  EXPECT_NEAR(a.stroke, 0.11, 1e-5);
  double first = 0, last = 0;
  int n_first = 0, n_last = 0;
  for (std::size_t i = 0; i < a.y.size(); ++i) {
    if (a.y[i] < 0.25 * a.stroke) {
      first += a.f[i];
      ++n_first;
    } else if (a.y[i] > 0.75 * a.stroke) {
      last += a.f[i];
      ++n_last;
    }
  }
  ASSERT_GT(n_first, 10);
  ASSERT_GT(n_last, 10);
  EXPECT_GT(a.level.mean, 3.0);
  EXPECT_LT(first / n_first, 0.6 * last / n_last) << log.str();
  ASSERT_TRUE(a.has_reference);
  for (std::size_t i = 0; i < a.y.size(); ++i) {
    EXPECT_EQ(a.f_ref[i], 0.0) << i;
    EXPECT_EQ(a.f_rubble[i], a.f[i]) << i;
  }
  ASSERT_TRUE(a.has_wall);
  EXPECT_GT(a.wall_initial, 0.0);
  EXPECT_TRUE(a.wall_pressed); // F_x0 at least 1% of the largest F_x
  const test::History h = test::read_history(dir / "run" / "history.h5");
  const auto phase = h.column("phase [-]"), fx = h.column("F_x [N]"), w = h.column("W_in [J]"),
             res = h.column("E_residual [J]"), fw = h.column("F_west_x [N]");
  int rows = 0, positive = 0;
  for (std::size_t i = 0; i < phase.size(); ++i) {
    EXPECT_EQ(fx[i], -fw[i]) << i; // the west wall's normal is +x
    if (phase[i] != 1) continue;
    ++rows;
    positive += fx[i] > 0;
  }
  EXPECT_GT(positive, 0.95 * rows);
  EXPECT_GT(w.back(), 0.1);
  EXPECT_LT(std::abs(res.back()), 0.01 * w.back());
  // The deformation ratio on the last frame.
  int frame = 0;
  while (std::filesystem::exists(dir / "run" / "vtk" /
                                 ("state_" + std::to_string(frame + 1) + ".vtu")))
    ++frame;
  const io::VtuGrid g =
      io::read_vtu(dir / "run" / "vtk" / ("state_" + std::to_string(frame) + ".vtu"));
  const auto* r = g.cell_array("R [-]");
  const auto* u = g.cell_array("test_displacement [m]");
  const auto* mat = g.cell_array("material_id");
  ASSERT_TRUE(r && u && mat);
  int platen_cells = 0;
  for (std::int64_t c = 0; c < g.num_cells(); ++c) {
    if (mat->values[c] != 2) continue; // acrylic, pe, platen
    ++platen_cells;
    EXPECT_NEAR(r->values[c], 1.0, 1e-12) << c;
    EXPECT_NEAR(u->values[3 * c + 2], -a.y.back(), 1e-12) << c;
  }
  EXPECT_EQ(platen_cells, 2 * 4 * 6);
  // The run's estimate: the steps of settling (at most) and test, and from
  // settled.h5 the test's steps at the step in use there: the run's own
  // count within the one step of rounding while its step stays, more by at
  // most the ratio of the steps where the live bound lowered it (here as
  // the platen presses the layer); the contact cost is measured on the
  // packed array.
  const scene::Scene s = scene_file("lab3d_small.toml");
  const solve::RunEstimate3D e = solve::estimate_run3d(s, 1);
  EXPECT_EQ(e.steps, static_cast<std::int64_t>(std::ceil((4.0 + s.time.duration) / e.dt)));
  EXPECT_GT(e.calibration_pairs, 0);
  EXPECT_GT(e.contact_cost, 0.0);
  EXPECT_GE(e.settled_step, e.initial_step);
  const solve::RunEstimate3D rest = solve::estimate_run3d(s, 1, dir / "run" / "settled.h5");
  EXPECT_TRUE(rest.from_checkpoint);
  const auto steps = h.column("step [-]");
  std::size_t first_test = 0;
  while (phase[first_test] == 0) ++first_test;
  const auto dts = h.column("dt [s]");
  const double dt_low = *std::min_element(dts.begin() + first_test, dts.end());
  const double run_steps = steps.back() - steps[first_test];
  EXPECT_GE(run_steps, static_cast<double>(rest.steps) - 1);
  EXPECT_LE(run_steps, static_cast<double>(rest.steps) * rest.dt / dt_low + 1);
  EXPECT_EQ(rest.dt, dts[first_test]);
}

// Blocks from a gmsh mesh: the builtin basin3d.geo (nine 0.2 x 0.1 x 0.04
// m boxes, rotated, and an ice sheet), meshed by gmsh into tetrahedra; each
// volume of the block:ice group is a free block whose mass is exactly
// 917 x 0.2 x 0.1 x 0.04 kg (1e-12: the tetrahedra fill the box), the sheet
// is a fixed block, and a short run under water keeps its energy balance
// (1e-6 of the kinetic energy the blocks gain rising: round-off of the
// exact buoyancy, no contact yet).
TEST(Dem3DScenes, BlocksFromAGmshMesh) {
  const std::string text = R"(
[scene]
dimension = 3
[mesh]
file = "builtin:basin3d.geo"
[materials.ice]
density = 917.0
[materials.sheet]
motion = "fixed"
[environment]
water = true
[time]
duration = 0.01
)";
  const scene::Scene s = scene::parse_scene(text, "basin.toml", ".");
  dem3d::Model3D m = model_of(s);
  ASSERT_EQ(m.num_bodies(), 10);
  int free_blocks = 0;
  for (std::int32_t b = 0; b < m.num_bodies(); ++b) {
    if (m.kind(b) != dem3d::BodyKind::free) continue;
    ++free_blocks;
    EXPECT_NEAR(m.mass(b) / (917 * 0.2 * 0.1 * 0.04), 1.0, 1e-12) << b;
  }
  EXPECT_EQ(free_blocks, 9);
  const double dt = 0.5 * m.initial_step_bound().dt;
  for (int i = 0; i < 2000; ++i) m.step(dt);
  const auto e = m.energies();
  EXPECT_GT(e.kinetic, 0); // the blocks rise
  EXPECT_LT(std::abs(e.residual), 1e-6 * e.kinetic + 1e-12);
  // A 2D mesh in a 3D scene is refused by its dimension.
  const std::string flat = R"(
[scene]
dimension = 3
[mesh]
file = "builtin:stack2d.geo"
[materials.ice]
density = 917.0
[time]
duration = 0.01
)";
  try {
    (void)solve::model3d_input(scene::parse_scene(flat, "flat.toml", "."));
    FAIL() << "accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("scene.dimension"), std::string::npos) << e.what();
  }
}

// The mean of a column over the rows of the test phase.
double test_mean(const test::History& h, const std::string& column) {
  const auto phase = h.column("phase [-]"), v = h.column(column);
  double sum = 0;
  int n = 0;
  for (std::size_t i = 0; i < v.size(); ++i)
    if (phase[i] == 1) {
      sum += v[i];
      ++n;
    }
  return n > 0 ? sum / n : std::nan("");
}

// blocks.NAME.shift moves each block's centre by a seeded random amount up
// to the shift along each axis: the same scene gives the same centres bit
// for bit, every centre lies within (0.01, 0.01, 0) m of its grid point,
// and they are not all on it.
TEST(Dem3DScenes, BlocksAreShiftedAtRandomBySeed) {
  const scene::Scene s = scene::load_scene(
      std::filesystem::path(RUBBLE_SOURCE_DIR) / "tests" / "data" / "pile200_3d.toml", {});
  const dem3d::Model3D a = model_of(s), b = model_of(s);
  ASSERT_EQ(a.num_bodies(), 200);
  double largest = 0;
  for (std::int32_t i = 0; i < a.num_bodies(); ++i) {
    const int gi = i % 10, gj = (i / 10) % 10, gk = i / 100;
    const double grid[3] = {-1.53 + 0.34 * gi, -1.125 + 0.25 * gj, -0.04 + 0.14 * gk};
    for (int d = 0; d < 3; ++d) {
      EXPECT_EQ(a.centre(i)[d], b.centre(i)[d]);
      const double off = std::abs(a.centre(i)[d] - grid[d]);
      EXPECT_LE(off, d < 2 ? 0.01 + 1e-12 : 1e-12) << "block " << i << " axis " << d;
      largest = std::max(largest, off);
    }
  }
  EXPECT_GT(largest, 0.005);
}

// Load balances of a settled pile of 200 blocks (tests/data/pile200_3d.toml:
// two seeded layers of 0.3 x 0.2 x 0.1 m ice blocks in a 3.5 x 2.6 m basin
// of frictionless walls, settled with mass damping (5 s afloat, 3 s dry or
// under the cover), then 0.2 s without). Each case is run through run_scene with the overrides
// given; the loads are means over the test's records (each record the mean over its 2 ms). In every
// case the energy residual stays below 1 % of the energy dissipated while settling (measured 1e-4
// to 5e-4).
test::History settled_pile(const std::string& name, std::vector<std::string> sets) {
  test::TempDir dir(name);
  sets.push_back("output.dir=\"" + dir.string() + "/run\"");
  run_quiet(scene::load_scene(
      std::filesystem::path(RUBBLE_SOURCE_DIR) / "tests" / "data" / "pile200_3d.toml", sets));
  test::History h = test::read_history(dir / "run" / "history.h5");
  const auto phase = h.column("phase [-]"), res = h.column("E_residual [J]"),
             diss = h.column("E_diss [J]");
  double worst = 0, dissipated = 0;
  for (std::size_t i = 0; i < phase.size(); ++i)
    if (phase[i] == 0) {
      worst = std::max(worst, std::abs(res[i]));
      dissipated = diss[i];
    }
  EXPECT_GT(dissipated, 10.0) << name << ": the settling dissipated the fall";
  EXPECT_LT(worst, 0.01 * dissipated) << name;
  return h;
}

constexpr double pile_weight = 200 * 917 * 0.3 * 0.2 * 0.1 * 9.81; // N
constexpr double pile_volume = 200 * 0.3 * 0.2 * 0.1;              // m^3

// Dry, on a floor at z = 0: the floor carries the weight within 1e-3 (the
// blocks' remaining motion, E_kin about 1e-3 J, changes their momentum by
// far less; measured 2e-6).
TEST(Dem3DScenes, ASettledDryPileRestsOnTheFloor) {
  const test::History h =
      settled_pile("pile_dry", {"environment.water=false", "settle.max_duration=3.0",
                                "planes.floor.point=[0.0, 0.0, 0.0]",
                                "blocks.pile.centre=[-1.53, -1.125, 0.06]"});
  EXPECT_NEAR(-test_mean(h, "F_floor_z [N]") / pile_weight, 1.0, 1e-3);
}

// Free floating: the buoyancy rho_w g V_submerged carries the weight within
// 1e-4 (the walls are frictionless and the floor 2 m down, so nothing
// else can; the mean over 0.2 s of rafted blocks still creeping at E_kin
// about 0.05 J, measured 4e-5).
TEST(Dem3DScenes, ASettledFloatingPileIsCarriedByItsBuoyancy) {
  const test::History h = settled_pile("pile_float", {});
  EXPECT_NEAR(1025 * 9.81 * test_mean(h, "V_submerged [m^3]") / pile_weight, 1.0, 1e-4);
  for (const char* wall : {"F_floor_z [N]", "F_west_z [N]", "F_north_z [N]"})
    EXPECT_EQ(test_mean(h, wall), 0.0) << wall;
}

// Under a cover at the water line (a plane at z = 0 facing down): the
// cover carries the net buoyancy rho_w g V_submerged - W within 1e-3
// (measured 2e-5). The blocks pressed on it reach above z = 0 by the
// plane's overlap d = p L_b / s (a pressure p of 200 Pa: 3.5e-5 m), out of
// the water: V_submerged falls short of the blocks' volume by 1.7e-4
// (within 5e-4 here), which is 1.6e-3 of the net buoyancy.
TEST(Dem3DScenes, SettledRubbleUnderACoverPressesItsNetBuoyancyOnIt) {
  const test::History h = settled_pile(
      "pile_cover", {"settle.max_duration=3.0", "planes.cover.point=[0.0, 0.0, 0.0]",
                     "planes.cover.normal=[0.0, 0.0, -1.0]", "planes.cover.material=\"wall\"",
                     "blocks.pile.centre=[-1.53, -1.125, -0.2]"});
  const double v = test_mean(h, "V_submerged [m^3]");
  EXPECT_NEAR(v / pile_volume, 1.0, 5e-4);
  const double net = 1025 * 9.81 * v - pile_weight;
  EXPECT_NEAR(test_mean(h, "F_cover_z [N]") / net, 1.0, 1e-3);
}

// The planes and plates are drawn: planes.pvd beside rubble.pvd, a frame
// each, with one polygon per plane (the five walls as squares, the two
// covers as their rectangles), cell data plane_id and hole.
TEST(Dem3DScenes, PlanesAndPlatesHaveTheirOwnVtkSeries) {
  test::TempDir dir("planes3d");
  const scene::Scene s = scene_file("punch3d.toml", {"settle.enabled=false", "indentor.stroke=0.0",
                                                     "time.duration=0.002", "output.interval=0.001",
                                                     "output.dir=\"" + dir.string() + "/run\""});
  run_quiet(s);
  ASSERT_TRUE(std::filesystem::exists(dir / "run" / "planes.pvd"));
  const io::VtuGrid g = io::read_vtu(dir / "run" / "vtk" / "planes_0.vtu");
  EXPECT_EQ(g.num_cells(), 7);
  EXPECT_EQ(g.num_points(), 28);
  const io::VtuArray* id = g.cell_array("plane_id");
  const io::VtuArray* hole = g.cell_array("hole");
  ASSERT_TRUE(id && hole);
  for (int c = 0; c < 7; ++c) {
    EXPECT_EQ(id->values[c], c);
    EXPECT_EQ(hole->values[c], 0);
  }
  EXPECT_EQ(test::read_text(dir / "run" / "planes.pvd").find("planes_2.vtu") != std::string::npos,
            test::read_text(dir / "run" / "rubble.pvd").find("state_2.vtu") != std::string::npos);
}

std::string refusal(const std::string& text) {
  try {
    const scene::Scene s = scene::parse_scene(text, "bad3d.toml", ".");
    solve::Model3DInput in = solve::model3d_input(s);
    dem3d::Model3D m(std::move(in.bodies), std::move(in.planes), std::move(in.setup));
    return "accepted";
  } catch (const InputError& e) {
    return e.what();
  }
}

const char* base3d = R"(
[scene]
dimension = 3
[materials.ice]
density = 917.0
[blocks.a]
material = "ice"
size = [0.4, 0.4, 0.1]
centre = [0.0, 0.0, 0.5]
[time]
duration = 0.1
dt = 1e-4
)";

// Bad 3D input ends with a message naming the key.
TEST(Dem3DScenes, BadInputIsRefusedNamingTheKey) {
  EXPECT_EQ(refusal(base3d), "accepted");
  const std::string b = base3d;
  auto has = [](const std::string& msg, const std::string& part) {
    return msg.find(part) != std::string::npos;
  };
  std::string m = refusal(b + "[domain]\ncheck = false\n");
  EXPECT_TRUE(has(m, "[domain] table is for 2D scenes")) << m;
  m = refusal(b +
              "[blocks.b]\nmaterial = \"ice\"\nsize = [0.4, 0.4, 0.1]\ncentre = [0.0, 0.0, 0.0]\n"
              "colour = 3\n");
  EXPECT_TRUE(has(m, "blocks.b.colour")) << m;
  m = refusal(b + "[blocks.b]\nmaterial = \"steel\"\nsize = [0.4, 0.4, 0.1]\ncentre = [0.0, 0.0, "
                  "0.0]\n");
  EXPECT_TRUE(has(m, "no material 'steel'")) << m;
  m = refusal(b + "[blocks.b]\nmaterial = \"ice\"\nsize = [0.4, -0.4, 0.1]\ncentre = [0.0, 0.0, "
                  "0.0]\n");
  EXPECT_TRUE(has(m, "blocks.b.size")) << m;
  m = refusal(b + "[blocks.b]\nmaterial = \"ice\"\nsize = [0.4, 0.4, 0.1]\ncentre = [0.0, 0.0, "
                  "0.0]\ncount = [2, 1, 1]\nspacing = [0.3, 0.4, 0.1]\n");
  EXPECT_TRUE(has(m, "blocks.b.spacing")) << m;
  m = refusal(b + "[blocks.b]\nmaterial = \"ice\"\nsize = [0.4, 0.4, 0.1]\ncentre = [0.0, 0.0, "
                  "0.0]\nshift = [0.01, -0.01, 0.0]\n");
  EXPECT_TRUE(has(m, "blocks.b.shift")) << m;
  m = refusal(b + "[planes.floor]\nmaterial = \"ice\"\npoint = [0.0, 0.0, 0.0]\nnormal = [0.0, "
                  "0.0, 0.0]\n");
  EXPECT_TRUE(has(m, "planes.floor.normal")) << m;
  m = refusal(b + "[contact]\nfriction_model = \"regularized\"\n");
  EXPECT_TRUE(has(m, "contact.friction_model")) << m;
  m = refusal(b + "[environment]\ndrag_quadratic = 1.0\n");
  EXPECT_TRUE(has(m, "environment.drag_quadratic")) << m;
  // The indentor: a plane or material that moves; its keys only with a name.
  m = refusal(b + "[indentor]\nname = \"platen\"\n");
  EXPECT_TRUE(has(m, "indentor.name") && has(m, "no [planes.NAME] or [materials.NAME]")) << m;
  m = refusal(b + "[planes.floor]\nmaterial = \"ice\"\npoint = [0.0, 0.0, 0.0]\nnormal = [0.0, "
                  "0.0, 1.0]\n[indentor]\nname = \"floor\"\n");
  EXPECT_TRUE(has(m, "indentor.name") && has(m, "must move")) << m;
  m = refusal(b + "[indentor]\nstroke = 0.1\n");
  EXPECT_TRUE(has(m, "indentor.stroke") && has(m, "set indentor.name first")) << m;
  m = refusal(b + "[planes.top]\nmaterial = \"ice\"\npoint = [0.0, 0.0, 0.6]\nnormal = [0.0, "
                  "0.0, -1.0]\nvelocity = [0.0, 0.0, -0.1]\n[indentor]\nname = \"top\"\n"
                  "stroke = 0.01\n");
  EXPECT_TRUE(has(m, "indentor.stroke") && has(m, "not both")) << m;
  // Overlapping blocks at the start, named.
  m = refusal(b + "[blocks.b]\nmaterial = \"ice\"\nsize = [0.4, 0.4, 0.1]\ncentre = [0.1, 0.0, "
                  "0.5]\n");
  EXPECT_TRUE(has(m, "blocks 0 and 1 overlap")) << m;
}

// scenes/settle3d.toml at time.safety = 1: dt is the bound of two face
// contacts per block, and as the rain lands blocks gather more contacts
// and the live bound falls below it (at t = 0.34 s, as the first layer
// forms on the floor; at 0.26 s when every live contact counted as a whole
// face). With the step adapting (the default)
// the run goes on at 0.8 of the live bound, and its energy residual is that
// of a constant step of its size: at a constant step the residual over the
// dissipated energy grows in proportion to the step (the impacts' error;
// measured 8.9e-4 at safety 0.4, 1.12e-3 at 0.5, 49 per second of step),
// and the adapted run, mostly at 3.6e-5 s, measures 2.08e-3 (within
// 2.5e-3). Stopped after the step fell and resumed, it is the
// uninterrupted run bit for bit. With time.adaptive = false the run
// stops, naming the block and its contacts.
TEST(Dem3DScenes, TheStepFollowsTheLiveContactsBound) {
  test::TempDir dir("adapt3d");
  auto scene_in = [&](const std::string& sub, const std::vector<std::string>& more = {}) {
    std::vector<std::string> sets = {"settle.max_duration=0.8", "time.safety=1.0",
                                     "output.history_interval=0.005", "output.vtk=false",
                                     "output.dir=\"" + dir.string() + "/" + sub + "\""};
    sets.insert(sets.end(), more.begin(), more.end());
    return scene_file("settle3d.toml", sets);
  };
  const solve::RunResult whole = run_quiet(scene_in("whole"));
  const io::Json sum = io::read_json(dir / "whole" / "summary.json");
  EXPECT_EQ(sum["status"], "complete");
  const double dt = sum["dt [s]"].get<double>();
  const double dt_min = sum["dt_min [s]"].get<double>();
  EXPECT_GT(sum["dt_changes"].get<double>(), 0);
  EXPECT_LT(dt_min, 0.8 * dt);
  const test::History a = test::read_history(dir / "whole" / "history.h5");
  const std::vector<double> steps = a.column("dt [s]");
  EXPECT_EQ(steps.front(), dt);
  EXPECT_GE(*std::min_element(steps.begin(), steps.end()), dt_min);
  EXPECT_LT(*std::min_element(steps.begin(), steps.end()), dt);
  // The settling's last record (the run's last row starts the test, its
  // ledger reset).
  const std::size_t last = a.values.size() / a.columns.size() - 2;
  ASSERT_EQ(a.at(last, "phase [-]"), 0);
  const double dissipated = a.at(last, "E_diss [J]");
  EXPECT_GT(dissipated, 1.0);
  EXPECT_LT(std::abs(a.at(last, "E_residual [J]")), 2.5e-3 * dissipated);
  // The time is the sum of the steps: the settling ends at its longest
  // within the 16 steps between checks.
  EXPECT_NEAR(whole.time, 0.8, 16 * dt);

  // Stopped 100 steps after the record at which the step has fallen.
  std::size_t fall = 0;
  while (fall < steps.size() && steps[fall] == dt) ++fall;
  ASSERT_LT(fall, steps.size());
  solve::RunOptions stop;
  stop.stop_at_step = static_cast<std::int64_t>(a.at(fall, "step [-]")) + 100;
  ASSERT_TRUE(run_quiet(scene_in("split"), stop).stopped);
  solve::RunOptions again;
  again.resume = dir / "split" / "checkpoint.h5";
  run_quiet(scene_in("split"), again);
  const test::History b = test::read_history(dir / "split" / "history.h5");
  ASSERT_EQ(a.columns, b.columns);
  ASSERT_EQ(a.values.size(), b.values.size());
  EXPECT_EQ(std::memcmp(a.values.data(), b.values.data(), a.values.size() * sizeof(double)), 0);

  try {
    run_quiet(scene_in("fixed", {"time.adaptive=false"}));
    FAIL() << "ran on";
  } catch (const RunError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("the stable bound of the live contacts fell to"), std::string::npos) << m;
    EXPECT_NE(m.find("contacts); lower time.dt"), std::string::npos) << m;
  }
  const io::Json failed = io::read_json(dir / "fixed" / "summary.json");
  EXPECT_EQ(failed["status"], "failed");
}

// A 2D scene has a fixed step limit: time.adaptive is not one of its keys.
TEST(Dem3DScenes, TimeAdaptiveIsA3DKey) {
  try {
    scene::load_scene(scenes_dir() / "stack.toml", {"time.adaptive=true"});
    FAIL() << "accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("adaptive"), std::string::npos) << e.what();
  }
}

// A time step above the stable bound is refused by run_scene, naming
// time.dt and the bound.
TEST(Dem3DScenes, AStepAboveTheBoundIsRefused) {
  test::TempDir dir("dt3d");
  const scene::Scene s =
      scene_file("settle3d.toml", {"time.dt=1e-3", "output.dir=\"" + dir.string() + "/run\""});
  try {
    run_quiet(s);
    FAIL() << "accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("'time.dt' = 0.001 s is above the stable bound"),
              std::string::npos)
        << e.what();
  }
  EXPECT_FALSE(std::filesystem::exists(dir / "run" / "history.csv"));
}

} // namespace
