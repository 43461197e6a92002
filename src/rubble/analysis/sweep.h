#pragma once
// Parameter sweeps: one scene run over a grid (or a list) of scene keys and
// repetitions, in parallel processes, resumable, with every run's peak load,
// derived shear strength (Eq. 2.1) and run time gathered into one table.
// The sweep file's keys: docs/sweeps.md.

#include <cstdint>
#include <filesystem>
#include <iosfwd>
#include <string>
#include <vector>

namespace rubble::analysis {

/// One run of a sweep: the scene-key overrides that define it.
struct SweepRun {
  std::string name;                   ///< run directory name, e.g. "r003"
  std::vector<std::string> keys;      ///< the swept keys, in column order
  std::vector<std::string> values;    ///< their values as TOML text
  std::vector<std::string> overrides; ///< every --set of the run ("key=value")
};

struct SweepSpec {
  std::string name;             ///< the sweep's name (its directory under runs/)
  std::filesystem::path scene;  ///< the base scene; empty = the embedded default
  std::filesystem::path dir;    ///< output directory
  std::int32_t jobs = 0;        ///< parallel runs; 0 = the number of cores
  std::int32_t repetitions = 1; ///< runs per grid point (scene.seed = 1..n)
  bool analyze = true;          ///< run `rubble analyze` on each run (punch-through scenes)
  /// Rerun a run whose directory holds a run of another scene (`rubble run
  /// --overwrite`) instead of refusing the sweep.
  bool overwrite = false;
  std::vector<std::string> fixed;   ///< overrides of every run ("key=value")
  std::vector<std::string> columns; ///< the swept keys
  std::vector<SweepRun> runs;       ///< in order
  std::string source;
};

/// Reads a sweep file: [sweep] name, scene, dir, jobs, repetitions, analyze;
/// [sweep.set] fixed keys; [sweep.grid] key = [values] (cartesian product)
/// or [[sweep.runs]] tables of keys (a list). rubble::InputError names the
/// file, line and key for anything wrong (unknown keys, a grid key that is
/// not an array, both a grid and a list, no run at all).
SweepSpec load_sweep(const std::filesystem::path& file, const std::vector<std::string>& sets = {});

/// The effective scene of every run, in run order: Scene::resolved_toml as
/// `rubble run` resolves it from the base scene and the run's overrides.
/// rubble::InputError naming the sweep file, the first run whose scene is not
/// valid (a misspelled key, a value out of range) with its swept values, the
/// scene's message, and how many runs fail.
std::vector<std::string> sweep_scenes(const SweepSpec& spec);

struct SweepResult {
  std::int32_t complete = 0;   ///< runs (or analyses) that ended complete
  std::int32_t skipped = 0;    ///< runs finished before
  std::int32_t stopped = 0;    ///< runs stopped before their end (resumable)
  std::int32_t failed = 0;     ///< runs or analyses that failed
  int signal = 0;              ///< SIGINT or SIGTERM when the sweep was stopped by one
  std::filesystem::path table; ///< sweep.csv
};

/// The exit code of `rubble sweep`: 128 + the signal when stopped by one,
/// exit_runs_failed (3) when a run failed, 4 when runs were stopped (as
/// `rubble run` stopped by its wall-time limit: resumable, not complete), else 0.
int sweep_exit_code(const SweepResult& r);

/// Runs every run of the sweep that has not finished yet, `jobs` at a time,
/// each as `rubble_exe run SCENE --set ... --out DIR -q` with its output in
/// DIR/log.txt. Before launching anything it checks every run's scene
/// (sweep_scenes) and every run directory: a directory holding a run of
/// another scene (its scene.toml differs in a key other than output.dir)
/// refuses the sweep with rubble::InputError, or with spec.overwrite is run
/// again with `--overwrite`. A run is skipped when its directory holds a run
/// of its scene whose summary.json says "complete" (and analysis.json when
/// analysing); a complete run without its analysis is only analysed again;
/// a stopped one resumes from its checkpoint. A failing run is recorded in
/// the table and does not stop the others. SIGINT or SIGTERM stop the sweep:
/// the signal goes on to the running runs, which are waited for. Then writes
/// DIR/sweep.csv (one row per run) and, when python3 with matplotlib is
/// there, DIR/sweep_peak.png.
SweepResult run_sweep(const SweepSpec& spec, const std::filesystem::path& rubble_exe,
                      std::ostream& log);

/// Only the table (and plot) from the run directories as they are; a run
/// directory holding a run of another scene is a row with status
/// "other_scene". rubble::InputError as sweep_scenes.
std::filesystem::path write_sweep_table(const SweepSpec& spec, std::ostream& log);

} // namespace rubble::analysis
