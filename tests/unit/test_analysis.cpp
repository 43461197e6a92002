// Punch-through analysis on synthetic records with known answers (peak,
// drop, residual, post-peak trend, Eq. 2.1 three ways), the CSV and JSON
// readers, and the classification of bond failures.
#include "rubble/analysis/punch.h"
#include "rubble/bonds/failure_mode.h"
#include "rubble/common/error.h"
#include "rubble/io/json.h"
#include "tests/support/support.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>

using namespace rubble;
using ::testing::HasSubstr;

namespace {

// A record of the shape of thesis Fig. 4.10: a linear rise of stiffness k to
// the peak Fm at y_m, a linear drop to Fd over the next 10% of the stroke,
// then a linear post-peak trend of slope s to the end of a stroke L. The
// potential energy rises linearly with y at rate b (a buoyant load b).
analysis::Table synthetic(double Fm, double ym, double Fd, double s, double L, double b,
                          int n = 2001) {
  analysis::Table t;
  t.source = "<synthetic>";
  t.columns = {"t [s]",
               "phase [-]",
               "y_I [m]",
               "F_I [N/m]",
               "E_grav [J/m]",
               "E_buoy [J/m]",
               "A_down_0.02 [m^2/m]",
               "A_down_0.05 [m^2/m]",
               "A_down_0.09 [m^2/m]",
               "bonds_failed_tensile [-]",
               "bonds_failed_shear [-]",
               "A_plug [m^2/m]"};
  // Two settling rows first: they must be ignored.
  t.rows.push_back({0.0, 0, 0, 99e9, 0, 0, 0, 0, 0, 0, 0, 0});
  t.rows.push_back({0.5, 0, 0, 99e9, 0, 0, 0, 0, 0, 0, 0, 0});
  const double yd = ym + 0.1 * L;
  for (int i = 0; i < n; ++i) {
    const double y = L * i / (n - 1);
    double f;
    if (y <= ym)
      f = Fm * y / ym;
    else if (y <= yd)
      f = Fm + (Fd - Fm) * (y - ym) / (yd - ym);
    else
      f = Fd + s * (y - yd);
    const double plug = y > ym ? 3.0 : 0.0; // m^2/m moving faster than 0.05 m/s
    const double failed = y >= ym ? 10.0 : 0.0;
    // The plug grows to 3 m^2/m by the end of the drop, then stays.
    const double grown = y <= ym ? 0.0 : std::min(3.0, 3.0 * (y - ym) / (yd - ym));
    t.rows.push_back({1.0 + y / 0.1, 1, y, f, 0.3 * b * y, 0.7 * b * y, plug + 1, plug, 0.5 * plug,
                      0.4 * failed, 0.6 * failed, grown});
  }
  return t;
}

analysis::PunchParameters params() {
  analysis::PunchParameters p;
  p.rubble_thickness = 4.0;
  p.indentor_width = 2.0;
  p.section_width = 2.0;
  p.porosity = 0.35;
  p.rubble_density = 920;
  p.water_density = 1010;
  p.gravity = 9.81;
  return p;
}

} // namespace

TEST(PunchAnalysis, PeakDropResidualAndTrend) {
  // Peak 30 kN/m at 5 mm, drop to 12 kN/m, then falling at -20 kN/m per m
  // over a 0.2 m stroke.
  const auto t = synthetic(30e3, 0.005, 12e3, -20e3, 0.2, 1500);
  const auto a = analysis::analyze_punch(t, params());
  EXPECT_EQ(a.records, 2001);
  // The peak is a record (the grid has a row at y = 5 mm exactly: 0.2 / 2000 = 1e-4).
  EXPECT_NEAR(a.peak_force, 30e3, 1e-6);
  EXPECT_NEAR(a.peak_y, 0.005, 1e-12);
  EXPECT_NEAR(a.initial_stiffness, 30e3 / 0.005, 1e-3 * 30e3 / 0.005);
  // The drop ends at the kink y_m + 0.1 L = 0.025 m, a record: both lines
  // fit exactly there (round-off only).
  EXPECT_NEAR(a.drop_y, 0.025, 1e-9);
  EXPECT_NEAR(a.drop_force, 12e3, 1e-3);
  EXPECT_NEAR(a.drop, 0.6, 1e-7);
  // Residual: the mean over the last fifth (0.16..0.2 m) of a linear record
  // is its value at 0.18 m: 12e3 - 20e3 (0.18 - 0.025).
  EXPECT_NEAR(a.residual_force, 12e3 - 20e3 * (0.18 - 0.025), 1.0);
  EXPECT_NEAR(a.post_peak_slope, -20e3, 1e-3);
  EXPECT_EQ(a.failed_tensile, 4);
  EXPECT_EQ(a.failed_shear, 6);
  EXPECT_NEAR(a.first_failure_y, 0.005, 1e-12);
  EXPECT_DOUBLE_EQ(a.threshold, 0.05); // the middle one of three thresholds
  // The plug at max(drop end, 5% of the stroke) = 0.025 m: fully grown.
  EXPECT_NEAR(a.plug_y, 0.025, 1e-9);
  EXPECT_NEAR(a.plug_area, 3.0, 1e-9);
}

TEST(PunchAnalysis, ShearStrengthByEquation21ThreeWays) {
  const double b = 1500;
  const auto t = synthetic(30e3, 0.005, 12e3, -20e3, 0.2, b);
  const auto p = params();
  const auto a = analysis::analyze_punch(t, p);
  ASSERT_EQ(a.estimates.size(), 3u);
  EXPECT_DOUBLE_EQ(a.shear_area, 8.0); // 2 h
  const double g = 9.81, drho = 1010 - 920;
  const double own = 1010 * g * 2.0 * 0.005; // the indentor's added buoyancy at the peak
  // (a) plug under the indentor: (1 - n) (rho_w - rho_i) g h w_I.
  const double fa = 0.65 * drho * g * 4.0 * 2.0 + own;
  EXPECT_NEAR(a.estimates[0].buoyant_load, fa, 1e-9 * fa);
  EXPECT_NEAR(a.estimates[0].tau, (30e3 - fa) / 8.0, 1e-6);
  // (b) the displaced plug: 3 m^2/m of solid rubble.
  const double fb = drho * g * 3.0 + own;
  EXPECT_NEAR(a.estimates[1].buoyant_load, fb, 1e-9 * fb);
  // (c) the potential energy rises at b per metre of stroke: F_b = b.
  EXPECT_NEAR(a.estimates[2].buoyant_load, b, 1e-6 * b);
  EXPECT_NEAR(a.estimates[2].tau, (30e3 - b) / 8.0, 1e-3);
  // Eq. 2.1 with a hydrodynamic term.
  auto ph = p;
  ph.hydrodynamic = 800;
  const auto ah = analysis::analyze_punch(t, ph);
  EXPECT_NEAR(ah.estimates[2].tau, (30e3 - b - 800) / 8.0, 1e-3);
  EXPECT_GT(a.tau_spread, 1.0);
}

TEST(PunchAnalysis, FailurePeakIsNotALaterSpike) {
  // A spike of 50 kN/m late in the post-peak part (blocks wedging) is the
  // largest load but not F_I^m, the failure peak of 30 kN/m.
  auto t = synthetic(30e3, 0.005, 12e3, -20e3, 0.2, 0);
  const auto iy = t.find("y_I [m]"), iF = t.find("F_I [N/m]");
  for (auto& row : t.rows)
    if (row[1] > 0 && std::abs(row[iy] - 0.15) < 1e-9) row[iF] = 50e3;
  const auto a = analysis::analyze_punch(t, params());
  EXPECT_NEAR(a.peak_force, 30e3, 1e-6);
  EXPECT_NEAR(a.peak_y, 0.005, 1e-12);
  EXPECT_NEAR(a.max_force, 50e3, 1e-6);
  EXPECT_NEAR(a.max_y, 0.15, 1e-9);
}

TEST(PunchAnalysis, SpikesAfterTheDropAreCountedOnceEach) {
  // On the post-peak line: three excursions above it after the drop's end,
  // by 9 kN/m (0.3 F_I^m, a spike) over five records, by 45 kN/m (above
  // F_I^m) at one record, and by 3 kN/m (0.1 F_I^m: below the threshold of
  // 0.2 F_I^m, no spike). The analysis finds two, the larger at 0.15 m.
  auto t = synthetic(30e3, 0.005, 12e3, -20e3, 0.2, 0);
  const auto iy = t.find("y_I [m]"), iF = t.find("F_I [N/m]");
  for (auto& row : t.rows) {
    if (row[1] < 0.5) continue;
    const double y = row[iy];
    if (y > 0.0795 && y < 0.0805) row[iF] += 9e3; // 0.0796 .. 0.0804: five records
    if (std::abs(y - 0.15) < 1e-9) row[iF] += 45e3;
    if (std::abs(y - 0.12) < 1e-9) row[iF] += 3e3;
  }
  const auto a = analysis::analyze_punch(t, params());
  EXPECT_EQ(a.spikes, 2);
  EXPECT_EQ(a.spikes_above_peak, 1);
  EXPECT_NEAR(a.spike_max_y, 0.15, 1e-9);
  EXPECT_NEAR(a.spike_max_force, 12e3 - 20e3 * (0.15 - 0.025) + 45e3, 1e-6);
  // The record without them has none.
  const auto clean = analysis::analyze_punch(synthetic(30e3, 0.005, 12e3, -20e3, 0.2, 0), params());
  EXPECT_EQ(clean.spikes, 0);
  EXPECT_EQ(clean.spike_max_y, -1);
}

TEST(PunchAnalysis, WhereTheBondedPlugDetachesAndAKeelWithoutOne) {
  // The synthetic record with the bonded-plug columns: the plug (2 m^2/m,
  // buoyant load 1.8 kN/m) is joined to the fixed structure until y_I =
  // 0.05 m and free afterwards. The analysis finds the first free record,
  // and no warning. The same record attached at no record is a keel whose
  // punch meets no bonded rubble: a warning, and no detachment.
  auto t = synthetic(30e3, 0.005, 12e3, -20e3, 0.2, 0);
  t.columns.insert(t.columns.end(),
                   {"A_bonded [m^2/m]", "F_b_bonded [N/m]", "bonded_attached [-]"});
  const auto iy = t.find("y_I [m]");
  for (auto& row : t.rows) {
    const bool on = row[1] > 0.5 && row[iy] < 0.05 - 1e-12;
    row.insert(row.end(), {2.0, 1.8e3, on || row[1] < 0.5 ? 1.0 : 0.0});
  }
  const auto a = analysis::analyze_punch(t, params());
  EXPECT_TRUE(a.bonded_attached_at_start);
  EXPECT_NEAR(a.bonded_plug_detach_y, 0.05, 1e-12); // y = 0.2 i / 2000: 0.05 is a record
  EXPECT_TRUE(a.warnings.empty());
  EXPECT_THAT(analysis::to_json(a), HasSubstr("\"bonded_plug_detach_y [m]\": 0.05"));

  const auto ia = t.find("bonded_attached [-]");
  for (auto& row : t.rows) row[ia] = 0;
  const auto b = analysis::analyze_punch(t, params());
  EXPECT_FALSE(b.bonded_attached_at_start);
  EXPECT_EQ(b.bonded_plug_detach_y, -1);
  ASSERT_EQ(b.warnings.size(), 1u);
  EXPECT_THAT(b.warnings[0], HasSubstr("not joined to the fixed structure"));
  EXPECT_THAT(analysis::describe(b), HasSubstr("warning: the rubble under the indentor"));
  // A record without the columns (no bonds) has neither.
  const auto c = analysis::analyze_punch(synthetic(30e3, 0.005, 12e3, -20e3, 0.2, 0), params());
  EXPECT_TRUE(c.warnings.empty());
  EXPECT_EQ(c.bonded_plug_detach_y, -1);
}

TEST(PunchAnalysis, ReadsAContinuumRecord) {
  // A continuum run's record (docs/continuum.md): "stage [-]" and "u_I [m]"
  // instead of "phase [-]" and "y_I [m]", no time, the body force's
  // potential "E_buoy [J/m]" alone, and a prescribed indentor that
  // displaces no water of its own (section_width 0). The synthetic record's
  // columns renamed and thinned: the same peak and the same Eq. 2.1 values
  // without the indentor's own buoyancy.
  const double b = 1500;
  const auto full = synthetic(30e3, 0.005, 12e3, -20e3, 0.2, b);
  analysis::Table t;
  t.source = "<continuum>";
  t.columns = {"stage [-]", "u_I [m]", "F_I [N/m]", "E_buoy [J/m]", "A_plug [m^2/m]"};
  for (const auto& r : full.rows) t.rows.push_back({r[1], r[2], r[3], r[4] + r[5], r[11]});
  auto p = params();
  p.section_width = 0;
  const auto a = analysis::analyze_punch(t, p);
  EXPECT_NEAR(a.peak_force, 30e3, 1e-6);
  EXPECT_NEAR(a.peak_y, 0.005, 1e-12);
  EXPECT_EQ(a.peak_t, 0.0);
  ASSERT_EQ(a.estimates.size(), 3u);
  const double g = 9.81, drho = 1010 - 920;
  const double fa = 0.65 * drho * g * 4.0 * 2.0; // no own buoyancy
  EXPECT_NEAR(a.estimates[0].buoyant_load, fa, 1e-9 * fa);
  EXPECT_NEAR(a.estimates[1].buoyant_load, drho * g * 3.0, 1e-9 * drho * g * 3.0);
  EXPECT_NEAR(a.estimates[2].buoyant_load, b, 1e-6 * b);
}

TEST(PunchAnalysis, RefusesWhatItCannotAnalyse) {
  auto t = synthetic(30e3, 0.005, 12e3, -20e3, 0.2, 0, 4);
  try {
    analysis::analyze_punch(t, params());
    FAIL();
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("only 4 test-phase records"));
  }
  t.columns[3] = "G_I [N/m]";
  EXPECT_THROW(analysis::analyze_punch(t, params()), InputError);
}

TEST(PunchAnalysis, CsvReader) {
  const test::TempDir dir;
  std::ofstream(dir / "h.csv") << "# comment\nt [s],F_I [N/m]\n0,1.5\n1,nan\n";
  const auto t = analysis::read_csv(dir / "h.csv");
  ASSERT_EQ(t.rows.size(), 2u);
  EXPECT_DOUBLE_EQ(t.rows[0][1], 1.5);
  EXPECT_TRUE(std::isnan(t.rows[1][1]));
  EXPECT_EQ(t.find("F_I [N/m]"), 1);
  std::ofstream(dir / "bad.csv") << "a,b\n1,2\n3\n";
  try {
    analysis::read_csv(dir / "bad.csv");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("bad.csv: line 3: 1 values for 2 columns"));
  }
  std::ofstream(dir / "word.csv") << "a,b\n1,x2\n";
  EXPECT_THROW(analysis::read_csv(dir / "word.csv"), InputError);
  EXPECT_THROW(analysis::read_csv(dir / "missing.csv"), InputError);
}

// The run's parameters from summary.json: absent keys take their defaults;
// a null (a non-finite number when the run wrote it) or a string where a
// number belongs is refused, naming the file and the key.
TEST(PunchAnalysis, ReadsTheRunsParametersFromItsSummary) {
  const test::TempDir dir;
  const auto file = dir / "summary.json";
  io::write_json(file, io::Json::object({{"status", "complete"},
                                         {"indentor", io::Json::object({{"width [m]", 2.0},
                                                                        {"rubble_thickness [m]", 3},
                                                                        {"gravity [m/s^2]", 9.8}})},
                                         {"keel", io::Json::object({{"porosity [-]", 0.35}})}}));
  auto p = analysis::read_punch_parameters(dir);
  EXPECT_EQ(p.indentor_width, 2.0);
  EXPECT_EQ(p.section_width, 2.0); // the indentor's width when not given
  EXPECT_EQ(p.rubble_thickness, 3.0);
  EXPECT_EQ(p.gravity, 9.8);
  EXPECT_EQ(p.water_density, 0.0);
  EXPECT_EQ(p.porosity, 0.35);
  auto refused = [&](const io::Json& summary) {
    io::write_json(file, summary);
    try {
      analysis::read_punch_parameters(dir);
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string("(no error)");
  };
  const double nan = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(refused(io::Json::object({{"indentor", io::Json::object({{"width [m]", nan}})}})),
            file.string() + ": key 'indentor.width [m]' is null (not a finite number): the "
                            "run's parameters are needed to analyse it");
  EXPECT_EQ(refused(io::Json::object({{"indentor", io::Json::object()},
                                      {"keel", io::Json::object({{"porosity [-]", "high"}})}})),
            file.string() + ": key 'keel.porosity [-]' is a string, not a number");
  EXPECT_THAT(refused(io::Json::object({{"status", "complete"}})),
              HasSubstr(file.string() + ": this run has no indentor"));
}

TEST(BondFailureModes, TensileWhenTheNormalTermDominates) {
  // Four bond points with normal +y, beta = 0.5 (tau_cr = 50 kPa, sigma_cr
  // = 100 kPa). f0 is the force on node b at release; traction t = -f0 / l.
  bonds::BondPoints pts;
  pts.gdim = 2;
  pts.normal = {0, 1, 0, 1, 0, 1, 0, 1, 0, 1};
  bonds::PointStrengths st;
  st.sigma_cr.assign(5, 100e3);
  st.tau_cr.assign(5, 50e3);
  st.fracture_energy.assign(5, 1.0);
  st.bonded.assign(5, 1);
  bonds::BondHistory h;
  h.gdim = 2;
  h.state = {bonds::BondState::softening, bonds::BondState::broken, bonds::BondState::softening,
             bonds::BondState::intact, bonds::BondState::broken};
  h.f0 = {
      0.0, -10.0, // pure tension (f0.n < 0): tensile
      4.0, -10.0, // tension 10 vs shear 4 / 0.5 = 8: tensile
      6.0, -10.0, // tension 10 vs shear 12: shear
      0.0, -99.0, // intact: not counted
      0.0, 0.0,   // never bonded: not counted
  };
  const auto m = bonds::failure_modes(pts, st, h);
  EXPECT_EQ(m.tensile, 2);
  EXPECT_EQ(m.shear, 1);
  // Under compression (f0.n > 0) only shear is released.
  h.f0[1] = 10.0;
  EXPECT_EQ(bonds::failure_modes(pts, st, h).tensile, 1);
}
