#include "rubble/solve/run_report2d.h"

#include "rubble/common/format.h"

#include <algorithm>
#include <utility>

namespace rubble::solve::detail {

void report_run_time(io::Json& summary, const Model2D& model, const mesh::Mesh& mesh,
                     const scene::Scene& s, double wall, double setup, bool quiet,
                     std::ostream& log) {
  // Where the wall time went: setup (mesh, model, initial checks), the
  // steps' passes (Model2D::PassTimes), and the rest of the run loop
  // (records, frames, checkpoints, domain checks, progress).
  const Model2D::PassTimes& pt = model.pass_times();
  const std::pair<const char*, double> passes[] = {
      {"elements", pt.elements},
      {"broad_phase", pt.broad_phase},
      {"contact", pt.contact},
      {"bonds", pt.bonds},
      {"body_loads", pt.body_loads},
      {"update", pt.update},
      {"energies", pt.energies},
      {"other", pt.other},
      {"setup", setup},
      {"output", std::max(0.0, wall - setup - pt.total())}};
  io::Json pass_time = io::Json::object();
  for (const auto& [name, t] : passes) pass_time[name] = t;
  summary["pass_time [s]"] = pass_time;
  // The steps alone (the threaded part of a run): the figure to compare
  // thread counts on.
  summary["step_time [s]"] = pt.total();
  if (model.threads() > 1) {
    // Per thread: its work by phase and its waits in the threaded steps'
    // regions (how well the parts are balanced).
    io::Json threads = io::Json::array();
    for (const auto& tt : model.thread_times()) {
      io::Json o = io::Json::object();
      o["cells [s]"] = tt.cells;
      o["buoyancy [s]"] = tt.buoyancy;
      o["contact [s]"] = tt.contact;
      o["gather [s]"] = tt.gather;
      o["loads [s]"] = tt.loads;
      o["ties [s]"] = tt.ties;
      o["update [s]"] = tt.update;
      o["wait [s]"] = tt.wait;
      o["regions"] = tt.regions;
      threads.push_back(o);
    }
    summary["thread_time"] = threads;
  }
  if (!quiet) {
    log << "wall time " << fmt_g(wall, 3) << " s:";
    for (const auto& [name, t] : passes)
      if (t >= 0.0005 * wall)
        log << "  " << name << " " << fmt_g(100 * t / std::max(wall, 1e-300), 2) << "%";
    log << "\n";
    const auto tts = model.thread_times();
    if (!tts.empty() && tts[0].regions > 0) {
      log << "threads' waits in the threaded steps:";
      for (std::size_t t = 0; t < tts.size(); ++t)
        log << "  " << t << ": "
            << fmt_g(100 * tts[t].wait / std::max(tts[t].wait + tts[t].busy(), 1e-300), 2) << "%";
      log << "\n";
    }
  }
  if (model.sleeping_enabled()) {
    const auto& sl = model.sleep_stats();
    const double all = static_cast<double>(model.steps()) * mesh.num_cells();
    summary["sleep"] = io::Json::object({
        {"speed [m/s]", s.sleep.speed},
        {"time [s]", s.sleep.time},
        {"distance [m]", model.sleep_distance()},
        {"interval [steps]", s.sleep.interval},
        {"cell_steps_skipped", sl.cell_steps_skipped},
        {"cell_steps_skipped_fraction [-]",
         all > 0 ? static_cast<double>(sl.cell_steps_skipped) / all : 0.0},
        {"sleeps", sl.sleeps},
        {"wakes", sl.wakes},
        {"bodies_asleep_at_end", sl.bodies},
        {"kinetic_energy_removed [J/m]", sl.kinetic_removed},
    });
  }
}

} // namespace rubble::solve::detail
