#pragma once
// Analysis of 3D punch-through tests (thesis section 4.2, Publications I and
// III): the indentor load F_I(y_I) and, with a reference run (open water or
// block, section 2.3), the rubble load F_R = F_I - F_I,ref (Fig. 4.2); the
// instrumented wall's force F_x and its rise (Eq. 4.1's confinement); the
// volumes of rubble moving down (Fig. 4.5); the load level after the rise
// F_I^m with the shear strength taken two ways (Fig. 4.7): over the failure
// surface without removing buoyancy (Publication I) and by Eq. 2.1 with the
// displaced rubble's buoyant load removed; the cone angle alpha_t (Fig.
// 4.8); and mean records with their spread over repetitions.
//
// The input is a run directory's history.csv (docs/output.md, "3D DEM
// runs") and summary.json ("indentor"); the outputs: docs/output.md, "3D
// analysis". Units: SI, forces in N.

#include "rubble/analysis/punch.h"

#include <cmath>
#include <cstdint>
#include <filesystem>
#include <iosfwd>
#include <string>
#include <vector>

namespace rubble::analysis {

/// What the 3D analysis needs besides the record (summary.json's "indentor").
struct Punch3DParameters {
  double velocity = 0;          ///< v_I [m/s]
  double rubble_thickness = 0;  ///< h [m]; 0 = not given (no shear strength)
  double failure_perimeter = 0; ///< the failure surface's length in plan [m]; 0 = not given
  bool round = false;           ///< a round indentor (alpha_t recorded)
  std::string wall;             ///< the instrumented wall; "" = none
  /// The depth of the indentor's lowest point below the water surface at
  /// the start (negative above) [m]: depth_I = initial_depth + y_I.
  double initial_depth = 0;
};

/// A record's stretch after its rise: the rows from the first at which the
/// load, smoothed over 5% of the stroke, reaches 90% of its largest value.
struct LoadLevel {
  double from_y = 0; ///< where the stretch starts [m]
  double mean = 0;   ///< the mean load over it [N]
  double spread = 0; ///< its standard deviation [N]
};

/// The peak of a (smoothed) record.
struct Peak {
  double force = 0; ///< [N]
  double y = 0;     ///< [m]
};

/// One V_down column: the volume moving faster than `threshold`.
struct MovingVolume {
  double threshold = 0; ///< [m/s]
  double peak = 0;      ///< its largest value [m^3]
  double peak_y = 0;    ///< [m]
  double end = 0;       ///< at the end of the record [m^3]
};

/// The least F_x0, as a fraction of the stroke's largest F_x, that counts
/// as the layer pressing the instrumented wall (Punch3DAnalysis::wall_pressed).
inline constexpr double wall_pressed_fraction = 0.01;

struct Punch3DAnalysis {
  std::string run_status = "complete";
  std::int32_t records = 0;
  double stroke = 0; ///< largest y_I [m]
  // F_I: its raw and smoothed peaks and the level after the rise.
  double max_force = 0, max_y = 0; ///< the largest recorded load [N] and where [m]
  Peak peak;                       ///< of F_I smoothed over 5% of the stroke
  LoadLevel level;                 ///< F_I^m
  // With a reference run: F_R = F_I - F_I,ref at the same y_I.
  bool has_reference = false;
  std::string reference;
  Peak rubble_peak; ///< F_R^m, smoothed as F_I [N]
  // The instrumented wall.
  bool has_wall = false;
  double wall_initial = 0; ///< F_x0: at the test's first record [N]
  /// F_x0 at least wall_pressed_fraction of the stroke's largest F_x: a
  /// smaller F_x0 is a block touching the wall, not the layer's
  /// confinement (a covered basin's layer settles clear of the walls, F_x0
  /// 0 to 3 mN against tens of newtons later), and a rise from it would
  /// be thousands of per cent.
  bool wall_pressed = false;
  double wall_at_peak = 0; ///< at the (rubble) load's peak [N]
  double wall_max = 0, wall_max_y = 0;
  double wall_end = 0;
  /// F_x,peak / F_x0 - 1: the rise at the peak, which is also how much
  /// taking the confinement from F_x0 instead of its value at the peak
  /// overstates tan(phi) in Eq. 4.1 with c = 0 [-]. The rises are NaN
  /// (null in analysis.json) when the layer does not press the wall at the
  /// start (wall_pressed false): it has no confinement to rise from.
  double wall_rise_at_peak = 0;
  double wall_rise_max = 0; ///< F_x,max / F_x0 - 1 [-]
  double wall_rise_end = 0; ///< F_x,end / F_x0 - 1 [-]
  std::vector<MovingVolume> moving;
  // The rubble displaced by more than 0.1 y_I and its cone (round indentor).
  double displaced_volume_end = 0; ///< [m^3]
  double cone_angle_end = NAN;     ///< alpha_t at the end [deg]
  double cone_angle_mean = NAN;    ///< its mean over the second half of the stroke [deg]
  double porosity_initial = NAN;   ///< at the test's start (porosity [-] column) [-]
  // Shear strength.
  double shear_area = 0;         ///< A = h x failure perimeter [m^2]; 0: not given
  double tau_surface = NAN;      ///< F_I^m / A, buoyancy not removed (Publication I) [Pa]
  double buoyant_load = NAN;     ///< F_b: the rate of potential energy over the level's stretch [N]
  double tau_eq21 = NAN;         ///< (F_I^m - F_b) / A (Eq. 2.1, F_H = 0) [Pa]
  double buoyant_fraction = NAN; ///< F_b / F_I^m [-]
  // The records, on the test rows: y_I, F_I, F_ref, F_R (reference only).
  std::vector<double> y, f, f_ref, f_rubble;
};

/// Analyses a 3D record with columns phase [-], y_I [m], F_I [N] and, when
/// present, F_x [N], V_down_* [m^3], V_displaced [m^3], alpha_t [deg],
/// porosity [-], E_grav [J], E_buoy [J]. `reference`, when given, is a
/// reference run's record, interpolated in y_I. rubble::InputError when a
/// needed column is missing or the record is too short (< 5 test rows).
Punch3DAnalysis analyze_punch3d(const Table& history, const Punch3DParameters& p,
                                const Table* reference = nullptr);

/// Reads RUN_DIR/summary.json's "indentor"; rubble::InputError when the run
/// is not a 3D run with an indentor.
Punch3DParameters read_punch3d_parameters(const std::filesystem::path& run_dir);

std::string to_json(const Punch3DAnalysis& a);
std::string describe(const Punch3DAnalysis& a);

/// Analyses a 3D RUN_DIR (with REFERENCE_DIR's record when not empty):
/// writes analysis.json and records.csv (y_I, depth_I, F_I, F_ref, F_R and
/// the wall's, volumes' and cone's columns of the test rows), and plots
/// with `plots`.
Punch3DAnalysis analyze_run3d(const std::filesystem::path& run_dir,
                              const std::filesystem::path& reference_dir, bool plots,
                              std::ostream& log);

/// `rubble analyze`: each run directory analysed as its dimension says (a
/// 2D run by analyze_run, a 3D one by analyze_run3d against `reference`);
/// with `mean` not empty, the 3D runs' mean records (their records.csv:
/// F_I, F_R, F_x, the moving volumes, alpha_t) written there. rubble::InputError
/// for a reference or mean with 2D runs.
void analyze_runs(const std::vector<std::string>& dirs, const std::string& reference,
                  const std::string& mean, bool plots, std::ostream& log);

/// The mean of several runs' records on a common y_I grid (the smallest
/// stroke among them, `points` rows): for each column the mean, the
/// standard deviation and the extremes over the runs. rubble::InputError
/// when a run lacks a column or has fewer than 5 test rows.
Table mean_records(const std::vector<Table>& histories, const std::vector<std::string>& columns,
                   std::int32_t points = 200);

} // namespace rubble::analysis
