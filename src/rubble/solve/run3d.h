#pragma once
// Running a 3D DEM scene (scene.dimension = 3) end to end: the model from
// the scene's tables, the run directory, the time loop, the history, the
// VTK series, checkpoints and resume (docs/runs.md, docs/output.md).

#include "rubble/dem3d/model3d.h"
#include "rubble/scene/Scene.h"
#include "rubble/solve/run.h"

#include <filesystem>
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

/// What a 3D run will cost, before it runs (`rubble run --estimate` on a 3D
/// scene). The scene's own model is timed over a short sample of steps from
/// its initial state, where the blocks are apart; the cost of a body contact
/// is timed on a packed array of the scene's first free block type (a 5 x 5
/// x 5 grid overlapping on every face by 2e-3 of the block's smallest edge
/// over its divisions, the interior's even cells free and every other block
/// fixed, so that each free block is pressed equally from its six faces and
/// stays put), less the same array spread apart. A settled rubble's body
/// contacts are taken as `coordination` / 2 per free block (6.5: the
/// settled basin's 6.45, docs/developer/benchmarks.md), so the estimate is
/// steps x (sample + (those contacts - the sample's) x contact cost).
struct RunEstimate3D {
  double dt = 0, bound = 0;           ///< the step and its bound [s]
  std::int64_t steps = 0;             ///< settling (at most) and test steps
  std::int64_t blocks = 0;            ///< bodies
  std::int64_t free_blocks = 0;       ///< free bodies
  double initial_step = 0;            ///< measured per step from the initial state [s]
  std::int64_t initial_contacts = 0;  ///< body contacts in that sample
  std::int64_t sample_steps = 0;      ///< its length
  double contact_cost = 0;            ///< per body contact and step [s]; 0: not measured
  std::int64_t calibration_pairs = 0; ///< contacts of the packed array
  bool from_checkpoint = false;       ///< sampled from a checkpoint's state
  double coordination = 6.5;          ///< body contacts per free block when settled
  double settled_step = 0;            ///< the estimated settled step [s]
  double wall = 0;                    ///< steps x settled_step [s]
  dem3d::Model3D::Memory memory;      ///< the scene's model
};

/// With `from` (a run's checkpoint.h5 or settled.h5) the sample starts from
/// that state instead and times its real contacts: the estimate of the rest
/// of the run (its steps from the checkpoint's time at the step in use
/// there), which needs no assumed coordination.
RunEstimate3D estimate_run3d(const scene::Scene& scene, int threads = 1,
                             const std::filesystem::path& from = {});

/// The model state, the run's phase (0 settling, 1 test) and the test's
/// start [s] saved in a 3D checkpoint. rubble::InputError for a file that
/// is not a 3D checkpoint of this build's format.
struct Checkpoint3D {
  dem3d::Model3D::Snapshot state;
  double phase = 0, test_start = 0;
  double step = 0; ///< the step in use [s] (0: a checkpoint from before the step adapted)
};
Checkpoint3D read_checkpoint3d(const std::filesystem::path& file);

/// Runs a 3D scene (run_scene calls it for scene.dimension = 3).
RunResult run_scene3d(const scene::Scene& scene, const RunOptions& options, std::ostream& log);

} // namespace rubble::solve
