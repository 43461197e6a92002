#pragma once
// What a resumed run checks before it builds anything (internal to
// rubble::solve, shared by the 2D and 3D drivers): that the scene may
// continue the run its checkpoint was written by, and that the run
// directory holds that run. docs/runs.md says what may change on a resume.

#include "rubble/io/json.h"
#include "rubble/scene/Scene.h"

#include <filesystem>
#include <string>

namespace rubble::solve::detail {

/// The keys of scene `s` that differ from the scene text `old_scene` stored
/// in the checkpoint `file`, as {key: [before, now]} (output.dir left out).
/// rubble::InputError naming the first key a resume may not change
/// (scene::may_change_on_resume), with both values and the --set that
/// restores it.
io::Json check_resume_scene(const std::string& old_scene, const std::filesystem::path& file,
                            const scene::Scene& s);

/// rubble::InputError unless the run directory `dir` (holding run
/// `dir_run_id`, empty if none) is the directory of the checkpoint's run
/// `run_id`.
void check_resume_directory(const std::string& run_id, const std::filesystem::path& checkpoint,
                            const std::string& dir_run_id, const std::filesystem::path& dir);

/// The resumes recorded in the run directory's summary.json (an empty array
/// if it has none or cannot be read).
io::Json earlier_resumes(const std::filesystem::path& dir);

} // namespace rubble::solve::detail
