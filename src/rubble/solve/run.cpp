#include "rubble/solve/run.h"

#include "rubble/common/error.h"
#include "rubble/common/format.h"
#include "rubble/scene/build.h"

#include <fstream>
#include <ostream>

namespace rubble::solve {

RunResult run_scene(const scene::Scene& s, const RunOptions& options, std::ostream& log) {
  RunResult result;
  result.dir = s.output.dir;
  std::error_code ec;
  std::filesystem::create_directories(result.dir, ec);
  if (ec) throw InputError(cat(result.dir.string(), ": cannot create the run directory: ", ec.message()));
  std::ofstream(result.dir / "scene.toml") << s.resolved_toml;
  const auto mesh = scene::build_mesh(s, result.dir);
  if (!options.quiet)
    log << "scene " << s.name << ": " << mesh.num_bodies() << " bodies, " << mesh.num_cells()
        << " cells, " << mesh.bonds().size() << " bond facets\n";
  return result;
}

} // namespace rubble::solve
