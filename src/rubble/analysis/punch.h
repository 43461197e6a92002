#pragma once
// Analysis of punch-through tests (thesis sections 2.4 and 4.3): the
// indentor force-displacement record F_I(y_I), its peak, drop, residual and
// post-peak trend, the rubble shear strength by Eq. 2.1 with the buoyant
// load estimated three ways, displaced-rubble areas and bond failures.
//
// The input is a run directory's history.csv (columns named with units,
// docs/output.md) and summary.json (the indentor and keel parameters).
// Units: SI, per metre of out-of-plane thickness in 2D.

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

namespace rubble::analysis {

/// A table of named columns (a history.csv or a sweep table).
struct Table {
  std::vector<std::string> columns;
  std::vector<std::vector<double>> rows;
  /// Index of the column named `name`, or -1.
  std::int32_t find(const std::string& name) const;
  /// The column named `name`; rubble::InputError naming `source` if absent.
  std::vector<double> column(const std::string& name) const;
  std::string source;
};

/// Reads a CSV file whose '#' lines are comments and whose first other line
/// names the columns. rubble::InputError for a missing file or a malformed
/// line (naming the file and line).
Table read_csv(const std::filesystem::path& file);

/// What Eq. 2.1 needs besides the record.
struct PunchParameters {
  double rubble_thickness = 0; ///< h [m]
  double indentor_width = 0;   ///< w_I [m]
  /// Width of the indentor section whose own displaced water adds
  /// rho_w g w y_I to the measured force [m]: w_I for the discrete
  /// indentor section, 0 for a continuum run's prescribed boundary.
  double section_width = 0;
  double porosity = -1;      ///< rubble porosity [-]; < 0: unknown
  double rubble_density = 0; ///< rho_i [kg/m^3]
  double water_density = 0;  ///< rho_w [kg/m^3]; 0: dry
  double gravity = 9.81;     ///< [m/s^2]
  double hydrodynamic = 0;   ///< F_H of Eq. 2.1 [N/m] (0: the model has no flow)
};

/// The buoyant load and shear strength of one estimate of Eq. 2.1.
struct ShearEstimate {
  std::string method;
  double buoyant_load = 0; ///< F_b [N/m]
  double tau = 0;          ///< (F_I^m - F_b - F_H) / A [Pa], A = 2 h
};

struct PunchAnalysis {
  /// The run's status when analysed (summary.json): "complete", or
  /// "stopped", "running" (killed), "failed": the record is then partial.
  std::string run_status = "complete";
  // The record.
  std::int32_t records = 0;
  double stroke = 0; ///< largest y_I [m]
  // The peak F_I^m (the failure peak: the largest load before the load first
  // falls below half of the largest so far) and where it is reached.
  double peak_force = 0;        ///< [N/m]
  double peak_y = 0;            ///< [m]
  double peak_t = 0;            ///< [s]
  double initial_stiffness = 0; ///< dF_I/dy_I on the rise, least squares to half the peak [N/m^2]
  double max_force = 0;         ///< the largest load of the record [N/m] (may come later)
  double max_y = 0;             ///< [m]
  // The steep drop after the peak and the post-peak trend: two lines fitted
  // from the peak to a break point and from there to the end (the break
  // minimises the squared error); the drop ends at the break.
  double drop_force = 0; ///< the post-peak line's value there [N/m]
  double drop_y = 0;     ///< [m]
  double drop = 0;       ///< (F_I^m - drop_force) / F_I^m [-]
  // Residual load F_I^r: the mean over the last fifth of the stroke.
  double residual_force = 0; ///< [N/m]
  /// Post-peak trend: the slope of the post-peak line [N/m^2].
  double post_peak_slope = 0;
  // The plug: rubble displaced by more than half the indentor's
  // displacement (column A_plug) at y_plug = max(drop_y, 5% of the stroke).
  double plug_y = 0;    ///< [m]
  double plug_area = 0; ///< [m^2/m]
  // Rubble moving faster than the middle velocity threshold (A_down_V).
  double threshold = 0;               ///< the threshold used [m/s]
  double first_failure_y = -1;        ///< y_I of the first bond failure [m]; -1: none
  double plug_area_first_failure = 0; ///< [m^2/m]
  double plug_load_first_failure = 0; ///< its buoyant load [N/m]
  // The plug by its bonds at the end of the drop (columns A_bonded,
  // F_b_bonded, bonded_attached): the rubble joined to the indentor's
  // section by bond points that have not broken.
  double bonded_plug_y = -1;         ///< [m]; -1: the record has no such columns
  double bonded_plug_area = 0;       ///< [m^2/m]
  double bonded_plug_load = 0;       ///< its buoyant load sum (rho_w A_sub - rho A) g [N/m]
  bool bonded_plug_attached = false; ///< still joined to the fixed structure
  /// At the test's first record: the rubble under the indentor is joined
  /// to the fixed structure by unbroken bonds (false: the punch meets rubble
  /// that hangs from the indentor section alone, or none; see warnings).
  bool bonded_attached_at_start = false;
  /// y_I of the first record at which the bonded plug is no longer joined
  /// to the fixed structure: where it detaches [m]; -1: it never does (or
  /// was never attached, or the record has no bonded_attached column).
  double bonded_plug_detach_y = -1;
  // Spikes after the drop (blocks wedging between the indentor and the
  // rubble, a 2D effect, not in F_I^m): excursions of F_I more than
  // spike_fraction F_I^m above the post-peak line, each counted once at its
  // largest load.
  std::int32_t spikes = 0;
  std::int32_t spikes_above_peak = 0; ///< those whose largest load exceeds F_I^m
  double spike_max_force = 0;         ///< the largest spike's load [N/m]; 0: none
  double spike_max_y = -1;            ///< [m]; -1: none
  // Bonds.
  std::int32_t failed_tensile = 0, failed_shear = 0; ///< at the end of the record
  // Eq. 2.1.
  double shear_area = 0; ///< A = 2 h [m^2/m]
  std::vector<ShearEstimate> estimates;
  /// Largest over smallest tau of the estimates [-].
  double tau_spread = 0;
  /// What makes the record unfit for the thesis's analysis, for people
  /// (e.g. a plug not bonded to the keel when the test starts).
  std::vector<std::string> warnings;
};

/// A spike after the drop rises above the post-peak line by more than this
/// fraction of the peak load F_I^m.
inline constexpr double spike_fraction = 0.2;

/// Analyses a record with columns t [s], phase [-], y_I [m], F_I [N/m] and,
/// when present, E_grav/E_buoy [J/m], A(v>X) [m^2/m], bonds_failed_*.
/// A continuum record (stage [-], u_I [m], no t [s]) is read the same way.
/// Only test-phase rows (phase = 1) are used. rubble::InputError when a
/// needed column is missing or the record is too short (< 5 test rows).
PunchAnalysis analyze_punch(const Table& history, const PunchParameters& p);

/// Reads RUN_DIR/summary.json for the parameters (indentor, keel).
PunchParameters read_punch_parameters(const std::filesystem::path& run_dir);

/// The analysis as JSON text (every number named with its unit).
std::string to_json(const PunchAnalysis& a);
/// The analysis as lines for people.
std::string describe(const PunchAnalysis& a);

/// Analyses RUN_DIR: writes analysis.json and, with `plots`, PNG plots
/// (through python3 with matplotlib, when available); returns the analysis.
/// `log` receives the report and what was written.
PunchAnalysis analyze_run(const std::filesystem::path& run_dir, bool plots, std::ostream& log);

} // namespace rubble::analysis
