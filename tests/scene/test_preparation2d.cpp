// The preparation of a 2D punch-through test: settling that ends only after
// the kinetic energy has stayed below its threshold for settle.rest_time,
// the bonds' release before the indentor moves (settle.release_time), the
// checkpoint schedule through settling, and the plug joined to the indentor
// by unbroken bonds (history columns A_bonded, F_b_bonded,
// bonded_attached). Small scenes (a bonded pair of blocks, the floating
// block), a few seconds each.
#include "rubble/common/error.h"
#include "rubble/io/checkpoint.h"
#include "rubble/io/json.h"
#include "rubble/scene/Scene.h"
#include "rubble/solve/run.h"
#include "tests/support/support.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <sstream>

using namespace rubble;
namespace fs = std::filesystem;

namespace {

const fs::path source(RUBBLE_SOURCE_DIR);

std::string run(const scene::Scene& s, const fs::path& resume = {}, bool quiet = false) {
  solve::RunOptions o;
  o.quiet = quiet;
  o.resume = resume;
  std::ostringstream log;
  solve::run_scene(s, o, log);
  return log.str();
}

// tests/data/bonds_render.toml: a 1 x 0.5 m block hanging from a bond too
// weak for its weight (the bond's strength is half of rho g h over its
// length), under a fixed block.
std::vector<std::string> hanging(const fs::path& dir, std::vector<std::string> more = {}) {
  std::vector<std::string> keys = {"output.dir=\"" + dir.string() + "\""};
  keys.insert(keys.end(), more.begin(), more.end());
  return keys;
}

scene::Scene hanging_scene(const fs::path& dir, std::vector<std::string> more = {}) {
  return scene::load_scene(source / "tests/data/bonds_render.toml", hanging(dir, std::move(more)));
}

// The first row of the test phase.
std::size_t first_test_row(const test::History& h) {
  const auto phase = h.column("phase [-]");
  for (std::size_t i = 0; i < phase.size(); ++i)
    if (phase[i] == 1) return i;
  return phase.size();
}

} // namespace

// Without a release the bonds hold through settling and the overloaded
// bond fails in the test; with one it fails in the release, so that the
// test starts with the bond already broken and the keel's load carried
// (the count of failed points is in the log and summary.json).
TEST(Preparation2D, ReleasedBondsFailBeforeTheTest) {
  test::TempDir a("held"), b("released");
  run(hanging_scene(a));
  const auto ha = test::read_history(a / "history.h5");
  const std::size_t ta = first_test_row(ha);
  ASSERT_LT(ta, ha.num_rows());
  ASSERT_GT(ta, 0u);
  const double intact0 = ha.at(ta - 1, "bonds_intact [-]"); // the last settling record
  EXPECT_GT(intact0, 0) << "the bond holds until the test starts";
  EXPECT_EQ(ha.column("bonds_intact [-]").back(), 0) << "and fails in the test";

  const std::string log = run(hanging_scene(b, {"settle.release_time=0.05"}));
  EXPECT_NE(log.find("11 of 11 intact bond points failed"), std::string::npos) << log;
  const auto hb = test::read_history(b / "history.h5");
  const std::size_t tb = first_test_row(hb);
  ASSERT_LT(tb, hb.num_rows());
  EXPECT_EQ(hb.at(tb, "bonds_intact [-]"), 0) << "every point failed in the release";
  const io::Json summary = io::read_json(b / "summary.json");
  const auto* release = io::member(summary, "release");
  ASSERT_NE(release, nullptr);
  EXPECT_EQ((*release)["bond_points_intact"].get<double>(), intact0);
  EXPECT_EQ((*release)["bond_points_failed"].get<double>(), intact0);
  // The block falls away and never comes to rest: the release ends
  // settle.max_duration (0.1 s) after its release time, not at rest.
  EXPECT_FALSE((*release)["at_rest"].get<bool>());
  EXPECT_NE(log.find("(not at rest"), std::string::npos) << log;
  EXPECT_NEAR(summary["t_test_start [s]"].get<double>() -
                  io::read_json(a / "summary.json")["t_test_start [s]"].get<double>(),
              0.05 + 0.1, summary["dt [s]"].get<double>());
  // settled.h5 holds the state before the release: a test resumed from it
  // releases again and records the same rows, bit for bit.
  const auto first = test::read_text(b / "history.csv");
  run(hanging_scene(b, {"settle.release_time=0.05"}), b / "settled.h5", true);
  EXPECT_TRUE(first == test::read_text(b / "history.csv")) << "resumed from settled.h5";
}

// settle.rest_over = "bonded": a block the release frees and that falls
// away no longer keeps the keel from rest; the release ends at rest at its
// release time (the first record after it), where with every body counted
// it runs to its cap (ReleasedBondsFailBeforeTheTest).
TEST(Preparation2D, RestOverTheBondedBodiesIgnoresFreedBlocks) {
  test::TempDir a("held"), b("released");
  run(hanging_scene(a, {"settle.kinetic_threshold=1e-4"}), {}, true);
  run(hanging_scene(b, {"settle.kinetic_threshold=1e-4", "settle.release_time=0.05",
                        "settle.rest_over=\"bonded\""}),
      {}, true);
  const io::Json summary = io::read_json(b / "summary.json");
  EXPECT_EQ(summary["release"]["bond_points_failed"].get<double>(),
            summary["release"]["bond_points_intact"].get<double>());
  EXPECT_TRUE(summary["release"]["at_rest"].get<bool>());
  const double extra = summary["t_test_start [s]"].get<double>() -
                       io::read_json(a / "summary.json")["t_test_start [s]"].get<double>();
  const double dt = summary["dt [s]"].get<double>();
  EXPECT_GE(extra, 0.05 - dt);
  EXPECT_LE(extra, 0.05 + 0.005 + dt) << "one record interval (0.005 s) at most";
  // The falling block itself is not at rest: the history's E_kin is not small.
  const auto h = test::read_history(b / "history.h5");
  const std::size_t t0 = first_test_row(h);
  ASSERT_GT(t0, 0u);
  EXPECT_GT(h.at(t0 - 1, "E_kin [J/m]"), 1e-4);
}

// Strong bonds: the release fails none, the hanging block stays at rest
// and the release ends at its release time (rest_time 0: the first record
// at rest after it).
TEST(Preparation2D, ReleaseOfStrongBondsFailsNone) {
  test::TempDir d, held("held");
  const std::vector<std::string> strong = {"interfaces.freeze.sigma_cr=1e6",
                                           "interfaces.freeze.tau_cr=1e6",
                                           "settle.kinetic_threshold=1e-4"};
  run(hanging_scene(held, strong), {}, true);
  auto keys = strong;
  keys.push_back("settle.release_time=0.02");
  run(hanging_scene(d, keys), {}, true);
  const io::Json summary = io::read_json(d / "summary.json");
  EXPECT_EQ(summary["release"]["bond_points_failed"].get<double>(), 0);
  EXPECT_TRUE(summary["release"]["at_rest"].get<bool>());
  // Ends at the first record at rest from its release time on: within one
  // record interval (0.005 s) of it.
  const double extra = summary["t_test_start [s]"].get<double>() -
                       io::read_json(held / "summary.json")["t_test_start [s]"].get<double>();
  EXPECT_GE(extra, 0.02 - summary["dt [s]"].get<double>());
  EXPECT_LE(extra, 0.02 + 0.005 + summary["dt [s]"].get<double>());
  const auto h = test::read_history(d / "history.h5");
  EXPECT_EQ(h.column("bonds_intact [-]").back(),
            summary["release"]["bond_points_intact"].get<double>());
}

// The floating block (scenes/floating.toml) heaves through the threshold:
// with settle.rest_time the settling ends only when E_kin has stayed below
// it at every record for that long, and later than at the first record
// below it.
TEST(Preparation2D, SettlingEndsOnlyAfterTheRestTime) {
  test::TempDir a("first"), b("rest");
  const std::vector<std::string> keys = {"settle.enabled=true",          "settle.ramp=0.2",
                                         "settle.max_duration=3.0",      "settle.damping=2.0",
                                         "settle.kinetic_threshold=1.0", "time.duration=0.01",
                                         "output.history_interval=0.01"};
  auto scene_at = [&](const fs::path& dir, double rest) {
    auto k = keys;
    k.push_back("output.dir=\"" + dir.string() + "\"");
    k.push_back("settle.rest_time=" + std::to_string(rest));
    return scene::load_scene(source / "scenes/floating.toml", k);
  };
  run(scene_at(a, 0.0), {}, true);
  run(scene_at(b, 0.5), {}, true);
  const double t0 = io::read_json(a / "summary.json")["t_test_start [s]"].get<double>();
  const double t1 = io::read_json(b / "summary.json")["t_test_start [s]"].get<double>();
  EXPECT_TRUE(io::read_json(b / "summary.json")["settled_at_rest"].get<bool>());
  EXPECT_GE(t1, t0 + 0.5 - 0.011) << "at least the rest time after the first record below";
  // Every settling record of the last rest_time is below the threshold.
  const auto h = test::read_history(b / "history.h5");
  const auto t = h.column("t [s]"), e = h.column("E_kin [J/m]"), ph = h.column("phase [-]");
  std::size_t checked = 0;
  for (std::size_t i = 0; i < t.size(); ++i)
    if (ph[i] == 0 && t[i] >= t1 - 0.5 + 0.011) {
      EXPECT_LT(e[i], 1.0) << "t = " << t[i];
      ++checked;
    }
  EXPECT_GE(checked, 40u);
}

// Interval checkpoints follow output.checkpoint_interval through settling,
// and the test's start writes no burst of the checkpoints settling passed.
TEST(Preparation2D, CheckpointsFollowTheirIntervalThroughSettling) {
  test::TempDir d;
  const std::string log =
      run(hanging_scene(d, {"settle.max_duration=0.1", "settle.kinetic_threshold=1e-30",
                            "output.checkpoint_interval=0.02", "time.duration=0.05"}));
  std::size_t during = 0, total = 0;
  std::istringstream in(log);
  std::string line, last;
  bool settled = false;
  for (std::getline(in, line); in; std::getline(in, line)) {
    if (line.rfind("settled at", 0) == 0) settled = true;
    if (line.rfind("checkpoint (interval)", 0) != 0) continue;
    ++total;
    if (!settled) ++during;
    EXPECT_NE(line.substr(0, line.find(", step")), last) << "two checkpoints at one time:\n" << log;
    last = line.substr(0, line.find(", step"));
  }
  // 0.15 s of run at 0.02 s: 7 interval checkpoints (settling's at 0.02 to
  // 0.08; the test's at 0.12 and 0.14, the one at 0.1 being the settled one).
  EXPECT_GE(during, 4u) << log;
  EXPECT_LE(total, 8u) << log;
}

// The bonded plug of a bonded pair whose upper block is the indentor's
// section, all under water: the lower block is the plug, its buoyant load
// (rho_w - rho) g A; once the bond has failed nothing is joined.
TEST(Preparation2D, TheBondedPlugIsTheRubbleJoinedToTheIndentor) {
  for (const bool weak : {false, true}) {
    test::TempDir d(weak ? "weak" : "strong");
    std::vector<std::string> keys = {"boundaries.top.motion=\"velocity\"",
                                     "boundaries.top.velocity=[0.0, -0.01]",
                                     "indentor.name=\"top\"",
                                     "indentor.ramp=0.0",
                                     "environment.water=true",
                                     "environment.water_density=1000.0",
                                     "environment.water_level=5.0",
                                     "environment.gravity=9.81"};
    // Under water the lower block is buoyant (100 kg/m^3 net): the bond
    // is pressed, so the weak case pulls the block down from above instead.
    if (weak)
      keys.insert(keys.end(), {"environment.water=false"});
    else
      keys.insert(keys.end(), {"interfaces.freeze.sigma_cr=1e6", "interfaces.freeze.tau_cr=1e6"});
    run(hanging_scene(d, keys), {}, true);
    const auto h = test::read_history(d / "history.h5");
    const std::size_t last = h.num_rows() - 1;
    EXPECT_EQ(h.at(last, "bonded_attached [-]"), 0);
    if (weak) {
      EXPECT_EQ(h.at(last, "A_bonded [m^2/m]"), 0) << "the bond failed: no plug";
      EXPECT_EQ(h.at(last, "F_b_bonded [N/m]"), 0);
    } else {
      // The block's reference area is 0.5 m^2 to round-off; its submerged
      // area is the deformed one, within the elastic strain (about 1e-5).
      EXPECT_NEAR(h.at(last, "A_bonded [m^2/m]"), 0.5, 1e-12);
      EXPECT_NEAR(h.at(last, "F_b_bonded [N/m]"), (1000.0 - 900.0) * 9.81 * 0.5, 5e-4 * 9.81 * 500);
    }
  }
}

// settle.freeze = "rest": the bonds freeze when settling ends, carrying
// what they hold then (the hanging block's weight, twice their strength)
// as locked in. The release fails none, the block hangs through the test,
// and the summary counts the points that held more than their strength at
// rest; a test resumed from settled.h5 (which holds the locked forces)
// records the same rows, bit for bit.
TEST(Preparation2D, BondsFrozenAtRestCarryTheLoadTheyHoldThen) {
  test::TempDir a("frozen");
  const std::vector<std::string> keys = {"settle.freeze=\"rest\"", "settle.release_time=0.05"};
  const std::string log = run(hanging_scene(a, keys));
  EXPECT_NE(log.find("0 of 11 intact bond points failed"), std::string::npos) << log;
  const io::Json summary = io::read_json(a / "summary.json");
  EXPECT_EQ(summary["release"]["bond_points_failed"].get<double>(), 0);
  EXPECT_TRUE(summary["release"]["at_rest"].get<bool>());
  const double over = summary["freeze"]["bond_points_over_strength_at_rest"].get<double>();
  EXPECT_GT(over, 0) << "the weight overloads the bond";
  EXPECT_LE(over, 11);
  const auto h = test::read_history(a / "history.h5");
  EXPECT_EQ(h.column("bonds_intact [-]").back(), 11) << "the block still hangs at the end";
  EXPECT_EQ(io::read_checkpoint(a / "settled.h5").reals.count("bond_locked"), 1u);
  const auto first = test::read_text(a / "history.csv");
  run(hanging_scene(a, keys), a / "settled.h5", true);
  EXPECT_TRUE(first == test::read_text(a / "history.csv")) << "resumed from settled.h5";
}

// A scene cannot freeze its bonds at the end of a settling it does not run.
TEST(Preparation2D, FreezingAtRestNeedsSettling) {
  test::TempDir a("no_settle");
  try {
    hanging_scene(a, {"settle.freeze=\"rest\"", "settle.enabled=false"});
    FAIL() << "accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("settle.freeze"), std::string::npos) << e.what();
  }
  try {
    hanging_scene(a, {"settle.freeze=\"later\""});
    FAIL() << "accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("expected \"start\" or \"rest\""), std::string::npos)
        << e.what();
  }
}
