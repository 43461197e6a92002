// The 3D punch-through analysis on synthetic records with known answers
// (the load level after the rise, the rubble load against a reference,
// the wall force's rise, the buoyant load and both shear strengths, mean
// records), and the cone angle alpha_t of hand-placed blocks.
#include "rubble/analysis/punch3d.h"
#include "rubble/common/error.h"
#include "rubble/io/json.h"
#include "rubble/solve/indentor3d.h"
#include "tests/support/support.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

using namespace rubble;

namespace {

// A record: F_I rising linearly to F over the first 20% of the stroke L,
// then constant; F_x rising linearly from fx0 to fx1 over the stroke;
// E_grav + E_buoy rising at the rate b (a buoyant load b); one V_down
// column peaking at mid-stroke. Two settling rows come first (phase 0).
analysis::Table record(double F, double L, double fx0, double fx1, double b, int n = 1001) {
  analysis::Table t;
  t.source = "<synthetic>";
  t.columns = {"t [s]",       "phase [-]",  "y_I [m]",    "F_I [N]",
               "F_x [N]",     "E_grav [J]", "E_buoy [J]", "V_down_0.002 [m^3]",
               "porosity [-]"};
  t.rows.push_back({0, 0, 0, 5 * F, fx0, 0, 0, 0, 0.4});
  t.rows.push_back({0.1, 0, 0, 5 * F, fx0, 0, 0, 0, 0.4});
  for (int i = 0; i < n; ++i) {
    const double y = L * i / (n - 1);
    const double f = y < 0.2 * L ? F * y / (0.2 * L) : F;
    t.rows.push_back({0.2 + y, 1, y, f, fx0 + (fx1 - fx0) * y / L, 0.25 * b * y, 0.75 * b * y,
                      0.01 * (1 - std::abs(y / L - 0.5)), 0.4 - 0.01 * y});
  }
  return t;
}

} // namespace

// Hand-placed blocks under a platen of radius 1 at the origin, the axis
// down (-z): a block at radial distance 2 and depth 1 needs 45 degrees, one
// within the radius 0, one beside the platen at its level 90; the
// smallest cone holding 90% of the volume takes the largest angle needed
// within that fraction.
TEST(ConeAngle, HandPlacedBlocks) {
  const dem3d::Vec3 c{0, 0, 0}, down{0, 0, -1};
  {
    const double x[] = {2, 0, -1};
    const double v[] = {1};
    EXPECT_NEAR(solve::cone_angle(x, v, c, down, 1.0, 0.9), 45.0, 1e-12);
  }
  {
    // atan(1 / sqrt(3)) = 30 degrees at radial distance 1 + 1 along a
    // diagonal, depth sqrt(3).
    const double x[] = {std::sqrt(2.0), std::sqrt(2.0), -std::sqrt(3.0)};
    const double v[] = {1};
    EXPECT_NEAR(solve::cone_angle(x, v, c, down, 1.0, 0.9), 30.0, 1e-12);
  }
  {
    // 0 (inside), 45 and 90 degrees with volumes 8, 1 and 1: 90% of 10 is
    // held at 45 degrees; 95% needs the block beside the platen: 90.
    const double x[] = {0.5, 0, -3, 2, 0, -1, 3, 0, 0.5};
    const double v[] = {8, 1, 1};
    EXPECT_NEAR(solve::cone_angle(x, v, c, down, 1.0, 0.9), 45.0, 1e-12);
    EXPECT_NEAR(solve::cone_angle(x, v, c, down, 1.0, 0.95), 90.0, 1e-12);
    EXPECT_NEAR(solve::cone_angle(x, v, c, down, 1.0, 0.8), 0.0, 1e-12);
  }
  EXPECT_TRUE(std::isnan(solve::cone_angle({}, {}, c, down, 1.0, 0.9)));
}

// The synthetic record: the level after the rise is F (the smoothed load
// reaches 90% of F at 18% of the stroke: 0.9 x 0.2, within the smoothing
// window's half-width of 2.5%), the peak F; against a reference of
// constant load 10 N the rubble peak is F - 10; F_x rises from fx0 to its
// value at the peak (Eq. 4.1's overstatement is that rise); the buoyant load
// is b (the rate of E_grav + E_buoy over the level's stretch, exact for a
// linear record); tau over A = h x perimeter with and without it.
TEST(Punch3DAnalysis, SyntheticRecordWithKnownAnswers) {
  const double F = 100, L = 0.3, fx0 = 20, fx1 = 32, b = 60;
  const analysis::Table h = record(F, L, fx0, fx1, b);
  analysis::Table ref = record(10, L, 0, 0, 0);
  for (auto& r : ref.rows) r[3] = 10;
  analysis::Punch3DParameters p;
  p.rubble_thickness = 0.5;
  p.failure_perimeter = 2.0;
  const auto a = analysis::analyze_punch3d(h, p, &ref);
  EXPECT_EQ(a.records, 1001);
  EXPECT_NEAR(a.stroke, L, 1e-15);
  EXPECT_NEAR(a.max_force, F, 1e-12);
  EXPECT_NEAR(a.peak.force, F, 1e-9);
  EXPECT_NEAR(a.level.from_y, 0.18 * L, 0.025 * L + 1e-12);
  // The level's mean: F but for the rows from from_y to 0.2 L, below F by
  // at most 10%: the mean is within 0.5% of F.
  EXPECT_NEAR(a.level.mean, F, 0.005 * F);
  ASSERT_TRUE(a.has_reference);
  EXPECT_NEAR(a.rubble_peak.force, F - 10, 1e-9);
  ASSERT_TRUE(a.has_wall);
  EXPECT_EQ(a.wall_initial, fx0);
  // F_x smoothed at the peak: the linear record's value there, within the
  // change over one row (the window's discrete ends).
  const double at_peak = fx0 + (fx1 - fx0) * a.rubble_peak.y / L, row = (fx1 - fx0) / 1000;
  EXPECT_NEAR(a.wall_at_peak, at_peak, row);
  EXPECT_NEAR(a.wall_rise_at_peak, a.wall_at_peak / fx0 - 1, 1e-12);
  EXPECT_NEAR(a.wall_rise_at_peak, at_peak / fx0 - 1, row / fx0);
  // Smoothed over 5% of the stroke, the record's last value is the mean
  // over its last 2.5%.
  EXPECT_NEAR(a.wall_max, fx1 - 0.0125 * (fx1 - fx0), 0.01);
  ASSERT_EQ(a.moving.size(), 1u);
  EXPECT_EQ(a.moving[0].threshold, 0.002);
  EXPECT_NEAR(a.moving[0].peak, 0.01, 1e-15);
  EXPECT_NEAR(a.moving[0].peak_y, L / 2, 1e-12);
  EXPECT_NEAR(a.porosity_initial, 0.4, 1e-15);
  EXPECT_NEAR(a.shear_area, 1.0, 1e-15);
  EXPECT_NEAR(a.tau_surface, a.level.mean / 1.0, 1e-9);
  EXPECT_NEAR(a.buoyant_load, b, 1e-9);
  EXPECT_NEAR(a.tau_eq21, (a.level.mean - b) / 1.0, 1e-9);
  EXPECT_NEAR(a.buoyant_fraction, b / a.level.mean, 1e-12);
  // Without the failure surface, no shear strength.
  const auto none = analysis::analyze_punch3d(h, analysis::Punch3DParameters{});
  EXPECT_EQ(none.shear_area, 0.0);
  EXPECT_TRUE(std::isnan(none.tau_surface));
  EXPECT_FALSE(none.has_reference);
}

// A layer that does not press the instrumented wall at the start (F_x0 =
// 0, as a covered basin's can settle): the rises and Eq. 4.1's
// overstatement are undefined (NaN, null in the JSON), and the report says
// why instead of printing a percentage.
TEST(Punch3DAnalysis, AWallNotPressedAtTheStartHasNoRise) {
  const auto a = analysis::analyze_punch3d(record(100, 0.3, 0, 12, 0), {});
  ASSERT_TRUE(a.has_wall);
  EXPECT_EQ(a.wall_initial, 0.0);
  EXPECT_GT(a.wall_at_peak, 0.0);
  EXPECT_TRUE(std::isnan(a.wall_rise_at_peak));
  EXPECT_TRUE(std::isnan(a.wall_rise_max));
  EXPECT_FALSE(a.wall_pressed);
  const std::string text = analysis::describe(a);
  EXPECT_NE(text.find("does not press the wall"), std::string::npos) << text;
  EXPECT_EQ(text.find("nan"), std::string::npos) << text;
  const io::Json j = io::parse_json(analysis::to_json(a), "<analysis>");
  EXPECT_TRUE(j["wall_rise_at_peak [-]"].is_null());
}

// F_x0 of a block touching the wall, not the layer pressing it: 2.7 mN
// against a largest F_x of 12 N (a covered basin's layer, settled clear of
// the walls, measured 0 to 3 mN) gives no rise, where 1% of the largest
// (0.12 N) is the least F_x0 that counts; at 0.2 N the rise is defined.
TEST(Punch3DAnalysis, AWallBarelyTouchedAtTheStartHasNoRise) {
  const auto touched = analysis::analyze_punch3d(record(100, 0.3, 2.7e-3, 12, 0), {});
  EXPECT_EQ(touched.wall_initial, 2.7e-3);
  EXPECT_FALSE(touched.wall_pressed);
  EXPECT_TRUE(std::isnan(touched.wall_rise_at_peak));
  EXPECT_TRUE(std::isnan(touched.wall_rise_end));
  EXPECT_NE(analysis::describe(touched).find("does not press the wall"), std::string::npos);
  const auto pressed = analysis::analyze_punch3d(record(100, 0.3, 0.2, 12, 0), {});
  EXPECT_TRUE(pressed.wall_pressed);
  EXPECT_NEAR(pressed.wall_rise_max, pressed.wall_max / 0.2 - 1, 1e-12);
  const io::Json j = io::parse_json(analysis::to_json(touched), "<analysis>");
  EXPECT_FALSE(j["wall_pressed"].get<bool>());
  EXPECT_TRUE(j["wall_rise_at_peak [-]"].is_null());
}

TEST(Punch3DAnalysis, ShortOrIncompleteRecordsAreRefused) {
  analysis::Table h = record(100, 0.3, 1, 2, 0, 4);
  EXPECT_THROW(analysis::analyze_punch3d(h, {}), InputError);
  h.columns[3] = "F_I [N/m]"; // a 2D record
  EXPECT_THROW(analysis::analyze_punch3d(record(1, 1, 1, 1, 0), {}, &h), InputError);
}

// Mean records of F = y and F = 3 y (strokes 1 and 2, both sampled
// differently): on the shorter stroke's grid the mean is 2 y, the standard
// deviation y, the extremes y and 3 y (exact for linear records).
TEST(Punch3DAnalysis, MeanRecordsWithTheirSpread) {
  auto linear = [](double k, double L, int n) {
    analysis::Table t;
    t.source = "<linear>";
    t.columns = {"phase [-]", "y_I [m]", "F_R [N]"};
    for (int i = 0; i < n; ++i) {
      const double y = L * i / (n - 1);
      t.rows.push_back({1, y, k * y});
    }
    return t;
  };
  const auto m = analysis::mean_records({linear(1, 1, 11), linear(3, 2, 37)}, {"F_R [N]"}, 21);
  ASSERT_EQ(m.columns.size(), 5u);
  EXPECT_EQ(m.columns[1], "F_R_mean [N]");
  EXPECT_EQ(m.columns[2], "F_R_std [N]");
  ASSERT_EQ(m.rows.size(), 21u);
  EXPECT_NEAR(m.rows.back()[0], 1.0, 1e-15);
  for (const auto& r : m.rows) {
    EXPECT_NEAR(r[1], 2 * r[0], 1e-12);
    EXPECT_NEAR(r[2], r[0], 1e-7);
    EXPECT_NEAR(r[3], r[0], 1e-12);
    EXPECT_NEAR(r[4], 3 * r[0], 1e-12);
  }
  EXPECT_THROW(analysis::mean_records({linear(1, 1, 11)}, {"F_x [N]"}), InputError);
}

// `rubble analyze` on run directories: a 3D run (summary.json dimension 3
// with an indentor) is analysed as 3D, writing analysis.json (kind
// punch3d) and records.csv; two of them give mean records; --mean with a
// 2D run is refused; a 3D summary without an indentor is refused by name.
TEST(Punch3DAnalysis, RunDirectoriesAreAnalysedAsTheirDimensionSays) {
  const test::TempDir tmp;
  auto write_run = [&](const std::string& name, double F, const std::string& indentor) {
    const auto dir = tmp / name;
    std::filesystem::create_directories(dir);
    const analysis::Table t = record(F, 0.3, 20, 30, 40);
    std::ofstream h(dir / "history.csv");
    for (std::size_t c = 0; c < t.columns.size(); ++c) h << (c ? "," : "") << t.columns[c];
    h << "\n";
    for (const auto& r : t.rows) {
      for (std::size_t c = 0; c < r.size(); ++c) h << (c ? "," : "") << r[c];
      h << "\n";
    }
    std::ofstream(dir / "summary.json")
        << "{\"status\": \"complete\", \"dimension\": 3" << indentor << "}\n";
    return dir.string();
  };
  const std::string ind = ", \"indentor\": {\"velocity [m/s]\": 0.01, \"rubble_thickness [m]\": "
                          "0.5, \"failure_perimeter [m]\": 2.0, \"initial_depth [m]\": -0.05}";
  const auto a = write_run("a", 100, ind), b = write_run("b", 300, ind);
  std::ostringstream log;
  analysis::analyze_runs({a, b}, "", (tmp / "mean.csv").string(), false, log);
  const io::Json j = io::read_json(std::filesystem::path(a) / "analysis.json");
  EXPECT_EQ(j.value("kind", ""), "punch3d");
  EXPECT_NEAR(j.value("level_force [N]", 0.0), 100, 0.5);
  const analysis::Table rec = analysis::read_csv(std::filesystem::path(a) / "records.csv");
  ASSERT_GE(rec.find("depth_I [m]"), 0);
  EXPECT_NEAR(rec.rows.back()[rec.find("depth_I [m]")], 0.25, 1e-12);
  const analysis::Table m = analysis::read_csv(tmp / "mean.csv");
  ASSERT_GE(m.find("F_I_mean [N]"), 0);
  EXPECT_NEAR(m.rows.back()[m.find("F_I_mean [N]")], 200, 1e-9);
  EXPECT_NEAR(m.rows.back()[m.find("F_I_std [N]")], 100, 1e-6);
  const auto none = write_run("none", 100, "");
  EXPECT_THROW(analysis::analyze_runs({none}, "", "", false, log), InputError);
}
