#include "rubble/solve/run_resume.h"

#include "rubble/common/error.h"
#include "rubble/common/format.h"
#include "rubble/scene/compare.h"

#include <system_error>
#include <utility>
#include <vector>

namespace rubble::solve::detail {

namespace {

// A value of the flattened scene for a message.
std::string scene_value(const std::vector<std::pair<std::string, std::string>>& flat,
                        const std::string& key) {
  for (const auto& [k, v] : flat)
    if (k == key) return v;
  return "(absent)";
}

} // namespace

io::Json check_resume_scene(const std::string& old_scene, const std::filesystem::path& file,
                            const scene::Scene& s) {
  const auto before = scene::flatten_toml(old_scene, file.string());
  const auto now = scene::flatten_toml(s.resolved_toml, s.source);
  io::Json changed = io::Json::object();
  for (const auto& key :
       scene::differing_keys(old_scene, file.string(), s.resolved_toml, s.source)) {
    if (!scene::may_change_on_resume(key))
      throw InputError(cat(s.source, ": key '", key, "' = ", scene_value(now, key),
                           " differs from the run ", file.string(), " was written by (",
                           scene_value(before, key),
                           "); a resumed run may change only time.duration, indentor.stroke and "
                           "output.*: resume with --set ",
                           key, "=", scene_value(before, key)));
    if (key != "output.dir")
      changed[key] = io::Json::array({scene_value(before, key), scene_value(now, key)});
  }
  return changed;
}

void check_resume_directory(const std::string& run_id, const std::filesystem::path& checkpoint,
                            const std::string& dir_run_id, const std::filesystem::path& dir) {
  if (dir_run_id != run_id)
    throw InputError(cat(checkpoint.string(), ": the checkpoint is of run ", run_id, ", but ",
                         dir.string(), " holds run ",
                         dir_run_id.empty() ? std::string("(none)") : dir_run_id,
                         "; resume into the checkpoint's own run directory (--out)"));
}

io::Json earlier_resumes(const std::filesystem::path& dir) {
  io::Json resumes = io::Json::array();
  std::error_code ec;
  if (std::filesystem::exists(dir / "summary.json", ec)) try {
      const io::Json old = io::read_json(dir / "summary.json");
      if (const auto* r = io::member(old, "resumes"); r && r->is_array())
        for (const auto& e : *r) resumes.push_back(e);
    } catch (const InputError&) {
    }
  return resumes;
}

} // namespace rubble::solve::detail
