#pragma once
// Running a scene end to end: the run directory, the mesh, the time loop and
// the outputs (VTK series, histories, summary).

#include "rubble/scene/Scene.h"
#include "rubble/solve/model2d.h"

#include <filesystem>
#include <iosfwd>
#include <string>

namespace rubble::solve {

struct RunOptions {
  bool quiet = false;
  /// A checkpoint (checkpoint.h5 or settled.h5 of the run in the scene's
  /// output directory) to continue from. The checkpoint must be of that
  /// run (its run id) and scene (only time.duration, indentor.stroke and
  /// output.* may differ); the histories and VTK series are cut to what was
  /// written before it, and continue as if the run had never stopped.
  std::filesystem::path resume;
  /// A new run into a directory holding another run's outputs removes them
  /// (the files its manifest lists) instead of refusing.
  bool overwrite = false;
  /// Stop (with a checkpoint, as SIGINT does) once this many steps are done;
  /// negative: never. For tests of stops at chosen steps.
  std::int64_t stop_at_step = -1;
  /// Stop with a checkpoint once the run has taken this much wall time [s]
  /// (`--max-wall-time`); 0: no limit.
  double max_wall_time = 0;
  /// Threads of the step (Model2D::set_threads); results do not depend on it.
  int threads = 1;
  /// How the threads wait (apps/threads_env.h), for the log and summary.json.
  std::string wait_note;
};

struct RunResult {
  std::filesystem::path dir;
  std::int64_t steps = 0;
  double time = 0;      ///< simulated time reached [s]
  bool stopped = false; ///< ended early, with a checkpoint, and resumable
  /// Why it stopped: "SIGINT", "SIGTERM", "max_wall_time" or "request".
  std::string stop_reason;
  int signal = 0; ///< the signal that stopped it (SIGINT, SIGTERM), else 0
};

/// Asks a running run_scene to stop at the next step, with a checkpoint (as
/// SIGINT does; the result's stop_reason is then "request").
void request_stop();

/// The model's setup from a validated scene (penalty default: 10 x the
/// largest Young's modulus of the free bodies).
ModelSetup model_setup(const scene::Scene& scene, const mesh::Mesh& mesh);

/// What a run will cost, before it runs (`rubble run --estimate`).
struct RunEstimate {
  double dt = 0, limit = 0;      ///< the time step and its stable limit [s]
  std::int64_t steps = 0;        ///< steps of the settling phase (at most) and the test
  std::int64_t cells = 0;        ///< cells of the mesh
  double element_steps = 0;      ///< steps x cells
  double seconds_per_step = 0;   ///< measured on a short sample of steps [s]
  std::int64_t sample_steps = 0; ///< the sample's length
  double wall = 0;               ///< estimated run time [s] (settling may end earlier)
  Model2D::Memory memory;        ///< the model's arrays after the sample
};

/// Builds the scene's model, computes its step, and times a short sample
/// of steps from the initial state (nothing is written). Throws like
/// run_scene for bad input.
RunEstimate estimate_run(const scene::Scene& scene, int threads = 1);

/// Runs the scene and writes its outputs into scene.output.dir. Throws
/// rubble::InputError for bad input, rubble::RunError when the run fails;
/// what was written before a failure stays readable.
RunResult run_scene(const scene::Scene& scene, const RunOptions& options, std::ostream& log);

} // namespace rubble::solve
