#pragma once
// Running a 3D DEM scene (scene.dimension = 3) end to end: the model from
// the scene's tables, the run directory, the time loop, the history, the
// VTK series, checkpoints and resume (docs/runs.md, docs/output.md).

#include "rubble/dem3d/model3d.h"
#include "rubble/scene/Scene.h"
#include "rubble/solve/run.h"

#include <iosfwd>
#include <string>
#include <vector>

namespace rubble::solve {

/// What the 3D model is built from: the blocks (cuboids placed, rotated and
/// jittered as the scene says, seeded by scene.seed), the planes and the
/// setup; block_table names each block's [blocks.NAME] table.
struct Model3DInput {
  std::vector<dem3d::BodySpec> bodies;
  std::vector<dem3d::PlaneSpec> planes;
  dem3d::Setup3D setup;
  std::vector<std::string> block_table;
};

/// The model input of a validated 3D scene. Throws InputError for a scene
/// that is not 3D.
Model3DInput model3d_input(const scene::Scene& scene);

/// Runs a 3D scene (run_scene calls it for scene.dimension = 3).
RunResult run_scene3d(const scene::Scene& scene, const RunOptions& options, std::ostream& log);

} // namespace rubble::solve
