// The `rubble` command: mesh, inspect and run scenes.
//
// Exit codes: 0 success, 2 bad input (the message says what and where),
// 1 internal failure.

#include "cli_checks.h"
#include "meshing/ridge.h"
#include "rubble/analysis/punch.h"
#include "rubble/analysis/punch3d.h"
#include "rubble/analysis/sweep.h"
#include "rubble/common/build_info.h"
#include "rubble/common/error.h"
#include "rubble/common/format.h"
#include "rubble/common/sanitizer_support.h"
#include "rubble/continuum/run.h"
#include "rubble/io/fs.h"
#include "rubble/mesh/builtin.h"
#include "rubble/mesh/gmsh_io.h"
#include "rubble/mesh/quality.h"
#include "rubble/mesh/reorder.h"
#include "rubble/scene/Scene.h"
#include "rubble/scene/reader.h"
#include "rubble/solve/run.h"
#include "rubble/solve/run3d.h"
#include "threads_env.h"

#include <CLI/CLI.hpp>

#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>

using namespace rubble;

namespace {

// A .geo path may be "builtin:NAME.geo": the embedded script is written to a
// temporary file so that gmsh reads a real file.
std::filesystem::path resolve_geo(const std::string& arg) {
  if (arg.rfind("builtin:", 0) != 0) return arg;
  const std::string name = arg.substr(8);
  const std::string* text = mesh::builtin_geo(name);
  if (!text)
    throw InputError(
        cat(arg, ": no such builtin geometry (builtin: ", mesh::builtin_geo_names(), ")"));
  const auto p =
      std::filesystem::temp_directory_path() / cat("rubble_builtin_", ::getpid(), "_", name);
  std::ofstream(p) << *text;
  return p;
}

// A geometry argument's file; a builtin script's copy in /tmp is removed
// when it is no longer needed.
struct GeoFile {
  std::filesystem::path path;
  io::RemoveOnExit copy;
  explicit GeoFile(const std::string& arg)
      : path(resolve_geo(arg)),
        copy(arg.rfind("builtin:", 0) == 0 ? path : std::filesystem::path()) {}
};

mesh::Mesh load_any(const std::string& arg, const mesh::GeoOptions& opts) {
  const GeoFile g(arg);
  return g.path.extension() == ".geo" ? mesh::mesh_geo(g.path, opts) : mesh::read_gmsh(g.path);
}

void print_info(const std::string& name, const mesh::Mesh& m) {
  const auto q = mesh::quality(m);
  double bond_len = 0;
  const auto& b = m.bonds();
  const int nf = mesh::num_facet_nodes(m.cell_type());
  if (m.gdim() == 2)
    for (std::size_t f = 0; f < b.size(); ++f) {
      const auto p = m.point(b.nodes_a[f * nf]), r = m.point(b.nodes_a[f * nf + 1]);
      bond_len += std::hypot(p[0] - r[0], p[1] - r[1]);
    }
  std::cout << name << "\n"
            << "  dimension        " << m.gdim() << "D, " << mesh::to_string(m.cell_type())
            << " cells\n"
            << "  nodes            " << m.num_nodes() << " (every body owns its nodes)\n"
            << "  cells            " << m.num_cells() << "\n"
            << "  bodies           " << m.num_bodies() << "\n"
            << "  numbering        " << fmt_g(100 * mesh::near_edge_fraction(m), 3)
            << " % of cell edges join nodes at most 32 ids apart"
            << (mesh::numbering_is_poor(m) ? " (poor: mesh.numbering = \"auto\" renumbers it)" : "")
            << "\n"
            << "  materials        ";
  for (std::size_t i = 0; i < m.material_names().size(); ++i)
    std::cout << (i ? ", " : "") << m.material_names()[i];
  std::cout << "\n  bond facets      " << b.size();
  if (m.gdim() == 2) std::cout << " (total length " << fmt_g(bond_len) << " m)";
  std::cout << "\n  interfaces       ";
  for (std::size_t i = 0; i < m.interface_names().size(); ++i)
    std::cout << (i ? ", " : "") << m.interface_names()[i];
  std::cout << "\n  boundary groups  ";
  for (std::size_t i = 0; i < m.boundaries().size(); ++i)
    std::cout << (i ? ", " : "") << m.boundaries()[i].name << " ("
              << m.boundaries()[i].facets.size() << " facets)";
  std::cout << "\n  " << (m.gdim() == 2 ? "area             " : "volume           ")
            << fmt_g(q.total_measure) << (m.gdim() == 2 ? " m^2" : " m^3") << "\n"
            << "  edge length      " << fmt_g(q.min_edge) << " .. " << fmt_g(q.max_edge) << " m\n"
            << "  min angle        " << fmt_g(q.min_angle_deg, 4) << " deg (cell "
            << q.min_angle_cell << (m.gdim() == 3 ? ", dihedral" : "") << ")\n"
            << "  aspect ratio     mean " << fmt_g(q.mean_aspect, 4) << ", max "
            << fmt_g(q.max_aspect, 4) << " (cell " << q.max_aspect_cell << "; 1 is ideal)\n"
            << "  bounding box     [" << fmt_g(q.box_min[0]) << ", " << fmt_g(q.box_max[0])
            << "] x [" << fmt_g(q.box_min[1]) << ", " << fmt_g(q.box_max[1]) << "]";
  if (m.gdim() == 3)
    std::cout << " x [" << fmt_g(q.box_min[2]) << ", " << fmt_g(q.box_max[2]) << "]";
  std::cout << " m\n";
}

} // namespace

int main(int argc, char** argv) {
  CLI::App app{
      "rubble: sea-ice rubble with the discrete and combined finite-discrete element method"};
  app.set_version_flag("--version",
                       std::string(RUBBLE_VERSION) + " (commit " + rubble::build_commit() + ")");
  app.require_subcommand(1);

  auto* info =
      app.add_subcommand("info", "Print counts and quality statistics of a mesh (.msh or .geo)");
  std::string info_mesh;
  info->add_option("MESH", info_mesh, "a .msh file, a .geo script, or builtin:NAME.geo")
      ->required();

  auto* meshcmd = app.add_subcommand(
      "mesh", "Mesh a gmsh geometry script (.geo), or generate a ridge (.toml), into a .msh file");
  std::string geo, out_msh;
  mesh::GeoOptions geo_opts;
  meshcmd->add_option("GEO", geo, "a .geo script, builtin:NAME.geo, or a ridge file (.toml)")
      ->required();
  meshcmd->add_option("-o,--output", out_msh, "the .msh file to write")->required();
  meshcmd
      ->add_option("--size", geo_opts.element_size,
                   "cap on the element size [m] (default: the script's)")
      ->check(apps::non_negative_number("0 keeps the script's sizes"));
  meshcmd->add_option("--order", geo_opts.order, "element order: 1 (tri3/tet4) or 2 (tri6)")
      ->check(CLI::Range(1, 2));

  auto* run = app.add_subcommand("run", "Run a scene (with no scene: the embedded default scene)");
  std::string scene_file, out_dir;
  std::vector<std::string> sets;
  bool quiet = false;
  run->add_option("SCENE", scene_file, "the scene file (.toml); omit for the embedded default");
  run->add_option("--out", out_dir, "the run directory (default: output.dir of the scene)");
  run->add_option("--set", sets, "override a scene key: --set time.dt=1e-5 (repeatable)");
  run->add_flag("-q,--quiet", quiet, "print only errors and where the outputs are");
  bool estimate = false;
  run->add_flag("--estimate", estimate,
                "print the time step, steps, element-steps and an estimated run time; run nothing");
  std::string resume;
  run->add_option("--resume", resume,
                  "continue the run in a run directory from its checkpoint (RUN_DIR/checkpoint.h5 "
                  "or settled.h5); the run directory is the checkpoint's unless --out is given");
  bool overwrite = false;
  run->add_flag("--overwrite", overwrite,
                "run into a directory that holds another run's outputs, removing them (only the "
                "files its manifest lists)");
  double max_wall_hours = 0;
  run->add_option("--max-wall-time", max_wall_hours,
                  "stop with a checkpoint after this many hours of wall time, exit code 4 "
                  "(resumable, not complete)")
      ->check(CLI::Range(0.0, 1e6));
  // Threads: --threads, else OMP_NUM_THREADS, else 1 (results do not
  // depend on the number).
  int threads = 0;
  run->add_option("--threads", threads,
                  "threads of the step (default: OMP_NUM_THREADS if set, else 1); the results "
                  "do not depend on it")
      ->check(apps::integer_from(1, 4096));
  std::string wait = "auto";
  run->add_option("--wait", wait,
                  "how threads wait at a barrier: spin (fast when every thread has a free "
                  "core), passive (sleep at once: safe on a busy machine) or auto (spin when "
                  "the cores were idle at start); OMP_WAIT_POLICY or GOMP_SPINCOUNT, if set, "
                  "take precedence")
      ->check(CLI::IsMember({"auto", "spin", "passive"}));

  auto* analyze = app.add_subcommand(
      "analyze",
      "Analyse a punch-through run: peak, drop, residual, Eq. 2.1 shear strength, plots");
  std::vector<std::string> analyze_dirs;
  std::string analyze_reference, analyze_mean;
  bool no_plots = false;
  analyze->add_option("RUN_DIR", analyze_dirs, "the run directories (one or more)")->required();
  analyze->add_option("--reference", analyze_reference,
                      "a 3D reference run (open water or block): F_R = F_I - its F_I");
  analyze->add_option("--mean", analyze_mean,
                      "write the 3D runs' mean records with their spread to this CSV file");
  analyze->add_flag("--no-plots", no_plots, "write analysis.json only (no PNG plots)");

  auto* sweep = app.add_subcommand(
      "sweep", "Run a scene over a grid of keys in parallel processes (resumable), gather a table");
  std::string sweep_file;
  std::vector<std::string> sweep_sets;
  int sweep_jobs = -1;
  bool table_only = false;
  sweep->add_option("SWEEP", sweep_file, "the sweep file (.toml; docs/sweeps.md)")->required();
  sweep->add_option("-j,--jobs", sweep_jobs, "parallel runs (default: sweep.jobs, else the cores)")
      ->check(apps::integer_from(1, 1024));
  sweep->add_option("--set", sweep_sets, "override a scene key in every run (repeatable)");
  sweep->add_flag("--table-only", table_only, "only gather the table from the runs done so far");
  bool sweep_overwrite = false;
  sweep->add_flag("--overwrite", sweep_overwrite,
                  "rerun runs whose directory holds a run of another scene, replacing it "
                  "(instead of refusing the sweep)");

  auto* list = app.add_subcommand("builtins", "List the embedded geometry scripts");

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    // CLI11 2.1 returns 100-127 for parse errors: those are bad input (2).
    const int code = app.exit(e);
    return code == 0 ? exit_success : exit_bad_input;
  }

  try {
    if (*info) {
      print_info(info_mesh, load_any(info_mesh, {}));
    } else if (*meshcmd && std::filesystem::path(geo).extension() == ".toml") {
      // The ridge generator (docs/meshing.md); --size overrides ridge.element_size.
      auto spec = meshing::load_ridge(geo);
      if (meshcmd->count("--order") && geo_opts.order != 1)
        throw InputError(cat(geo, ": the ridge generator writes linear elements (--order 1)"));
      if (geo_opts.element_size > 0) spec.element_size = geo_opts.element_size;
      const auto r = meshing::generate_ridge(spec, out_msh);
      std::cout << "wrote " << out_msh << ": " << r.report.dimension << "D ridge, "
                << r.mesh.num_bodies() << " bodies, " << r.mesh.num_cells() << " cells, "
                << r.mesh.bonds().size() << " bond facets\n"
                << meshing::describe(r.report);
    } else if (*meshcmd) {
      const auto m = mesh::mesh_geo(GeoFile(geo).path, geo_opts, out_msh);
      std::cout << "wrote " << out_msh << ": " << m.num_bodies() << " bodies, " << m.num_cells()
                << " cells, " << m.bonds().size() << " bond facets\n";
    } else if (*analyze) {
      analysis::analyze_runs(analyze_dirs, analyze_reference, analyze_mean, !no_plots, std::cout);
    } else if (*sweep) {
      auto spec = analysis::load_sweep(sweep_file, sweep_sets);
      if (sweep_jobs > 0) spec.jobs = sweep_jobs;
      spec.overwrite = sweep_overwrite;
      if (table_only) {
        analysis::write_sweep_table(spec, std::cout);
      } else {
        const auto r =
            analysis::run_sweep(spec, std::filesystem::read_symlink("/proc/self/exe"), std::cout);
        std::cout << r.complete << " complete, " << r.skipped << " skipped (finished before), "
                  << r.stopped << " stopped, " << r.failed << " failed\n";
        return analysis::sweep_exit_code(r);
      }
    } else if (*list) {
      std::cout << mesh::builtin_geo_names() << "\n";
    } else if (*run) {
      // The scene file is read once; a [continuum] table sends it to the
      // Mohr-Coulomb continuum model (docs/continuum.md).
      const std::filesystem::path file(scene_file);
      const std::string text =
          scene_file.empty() ? std::string() : scene::read_input_file(file, "scene");
      if (!scene_file.empty() && continuum::is_continuum_scene(text, scene_file)) {
        if (!resume.empty())
          throw InputError(cat(scene_file, ": --resume is not available for continuum scenes"));
        auto cs = continuum::parse_scene(text, scene_file, file.parent_path(), sets);
        if (!out_dir.empty()) cs.output_dir = out_dir;
        const auto result = continuum::run(cs, quiet, std::cout, overwrite);
        std::cout << "outputs in " << result.dir.string() << " (open rubble.pvd in ParaView)\n";
        return exit_success;
      }
      scene::Scene s = scene_file.empty()
                           ? scene::default_scene(sets)
                           : scene::parse_scene(text, scene_file, file.parent_path(), sets);
      if (!out_dir.empty())
        s.output.dir = out_dir;
      else if (!resume.empty())
        s.output.dir = std::filesystem::absolute(resume).parent_path();
      if (!resume.empty() && overwrite)
        throw InputError("--resume continues a run and --overwrite replaces one: give one of them");
      if (threads == 0) {
        threads = 1;
        if (const char* env = std::getenv("OMP_NUM_THREADS"); env && *env) {
          char* end = nullptr;
          const long n = std::strtol(env, &end, 10);
          if (*end != '\0' || n < 1 || n > 4096)
            throw InputError(cat("OMP_NUM_THREADS = \"", env,
                                 "\" is not a number of threads; set it to a positive integer "
                                 "or give --threads"));
          threads = static_cast<int>(n);
        }
      }
      apps::choose_wait_policy(threads, wait, argv);
      if (estimate && s.dimension == 3) {
        const auto e = solve::estimate_run3d(s, threads, resume);
        std::cout << "scene " << s.name << ": " << e.blocks << " blocks (" << e.free_blocks
                  << " free)\n"
                  << "time step        " << fmt_g(e.dt) << " s (stable bound " << fmt_g(e.bound)
                  << " s)\n"
                  << "steps            " << e.steps << " (settling at most "
                  << fmt_g(s.dem3d->settle ? s.dem3d->settle_max_duration : 0.0) << " s, test "
                  << fmt_g(s.time.duration) << " s)\n"
                  << "block-steps      " << fmt_g(static_cast<double>(e.steps * e.blocks), 4)
                  << "\n"
                  << "measured         " << fmt_g(1e6 * e.initial_step, 4) << " us per step from "
                  << (e.from_checkpoint ? "the checkpoint's" : "the initial") << " state ("
                  << e.initial_contacts << " body contacts, " << e.sample_steps << " steps)"
                  << (e.from_checkpoint ? std::string()
                                        : cat("; ", fmt_g(1e6 * e.contact_cost, 3),
                                              " us per body contact (a packed array of ",
                                              e.calibration_pairs, " contacts)"))
                  << "\n"
                  << (e.from_checkpoint
                          ? std::string("from the checkpoint: its contacts, as they are\n")
                          : cat("settled          ", fmt_g(1e6 * e.settled_step, 4),
                                " us per step with ",
                                fmt_g(0.5 * e.coordination * static_cast<double>(e.free_blocks), 4),
                                " body contacts (coordination ", fmt_g(e.coordination, 3),
                                "; after settling, --estimate --resume RUN/settled.h5 times the "
                                "real ones)\n"))
                  << "memory           " << fmt_g(e.memory.total() / 1048576.0, 3) << " MiB\n"
                  << "estimated time   " << fmt_g(e.wall / 3600, 3) << " h on " << threads
                  << (threads == 1 ? " thread" : " threads")
                  << (e.from_checkpoint ? " for the rest of the run\n"
                                        : " (settled throughout; less if settling ends early)\n");
        return exit_success;
      }
      if (estimate) {
        const auto e = solve::estimate_run(s, threads);
        std::cout << "scene " << s.name << ": " << e.cells << " cells\n"
                  << "time step        " << fmt_g(e.dt) << " s (stable limit " << fmt_g(e.limit)
                  << " s)\n"
                  << "steps            " << e.steps << " (settling at most "
                  << fmt_g(s.settle.enabled ? s.settle.max_duration : 0.0) << " s, test "
                  << fmt_g(s.time.duration) << " s)\n"
                  << "element-steps    " << fmt_g(e.element_steps, 4) << "\n"
                  << "measured         " << fmt_g(1e6 * e.seconds_per_step, 4)
                  << " us per step over " << e.sample_steps << " steps ("
                  << fmt_g(static_cast<double>(e.cells) / e.seconds_per_step / 1e6, 3)
                  << " M element-steps/s)\n"
                  << "memory           " << fmt_g(e.memory.total() / 1048576.0, 3) << " MiB: "
                  << fmt_g(static_cast<double>(e.memory.cells + e.memory.nodes) /
                               std::max<double>(1, e.memory.num_cells),
                           3)
                  << " B per cell (nodes included), "
                  << fmt_g(static_cast<double>(e.memory.pairs) /
                               std::max<double>(1, e.memory.num_pairs),
                           3)
                  << " B per candidate contact pair (" << e.memory.num_pairs << " pairs), mesh "
                  << fmt_g(e.memory.mesh / 1048576.0, 3) << " MiB\n"
                  << "estimated time   " << fmt_g(e.wall / 60, 3) << " min on " << threads
                  << (threads == 1 ? " thread" : " threads") << " (less if settling ends early)\n";
        return exit_success;
      }
      solve::RunOptions opts;
      opts.quiet = quiet;
      opts.resume = resume;
      opts.overwrite = overwrite;
      opts.max_wall_time = 3600 * max_wall_hours;
      opts.threads = threads;
      opts.wait_note = apps::wait_policy_note(threads);
      if (const std::string a = apps::affinity_note(threads); !a.empty()) {
        std::cerr << "rubble: warning: " << a << "\n";
        opts.wait_note += "; " + a;
      }
      const auto result = solve::run_scene(s, opts, std::cout);
      if (result.stopped)
        std::cout << "stopped (" << result.stop_reason << "), not complete; resume with "
                  << (scene_file.empty() ? std::string("rubble run") : "rubble run " + scene_file)
                  << " --resume " << (result.dir / "checkpoint.h5").string() << "\n";
      std::cout << "outputs in " << result.dir.string() << " (open rubble.pvd in ParaView)"
                << std::endl;
      if (result.signal != 0) {
        // End by the signal itself, so that shells and batch systems see a
        // run stopped by SIGINT or SIGTERM (130, 143), not a complete one.
        std::fflush(nullptr);
        std::signal(result.signal, SIG_DFL);
        std::raise(result.signal);
      }
      if (result.stopped) return exit_resumable;
    }
  } catch (const InputError& e) {
    std::cerr << "rubble: error: " << e.what() << "\n";
    return exit_bad_input;
  } catch (const RunError& e) {
    std::cerr << "rubble: run failed: " << e.what() << "\n";
    return exit_bad_input;
  } catch (const std::exception& e) {
    std::cerr << "rubble: internal error: " << e.what() << "\n";
    return exit_internal;
  }
  return exit_success;
}
