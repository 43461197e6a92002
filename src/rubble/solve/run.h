#pragma once
// Running a scene end to end: the run directory, the mesh, the time loop and
// the outputs (VTK series, histories, summary).

#include "rubble/scene/Scene.h"

#include <filesystem>
#include <iosfwd>

namespace rubble::solve {

struct RunOptions {
  bool quiet = false;
};

struct RunResult {
  std::filesystem::path dir;
  std::int64_t steps = 0;
  double time = 0; ///< simulated time reached [s]
};

/// Runs the scene and writes its outputs into scene.output.dir. Throws
/// rubble::InputError for bad input, rubble::RunError when the run fails;
/// what was written before a failure stays readable.
RunResult run_scene(const scene::Scene& scene, const RunOptions& options, std::ostream& log);

} // namespace rubble::solve
