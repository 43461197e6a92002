#include "rubble/solve/run.h"
#include "rubble/solve/run3d.h"
#include "rubble/solve/run_stop.h"

#include "rubble/common/build_info.h"
#include "rubble/common/error.h"
#include "rubble/common/format.h"
#include "rubble/io/checkpoint.h"
#include "rubble/io/columns.h"
#include "rubble/io/fs.h"
#include "rubble/io/history.h"
#include "rubble/io/json.h"
#include "rubble/io/run_dir.h"
#include "rubble/scene/build.h"
#include "rubble/scene/compare.h"
#include "rubble/solve/model2d.h"
#include "rubble/solve/run_checkpoint.h"
#include "rubble/solve/run_checks.h"
#include "rubble/solve/run_columns.h"
#include "rubble/solve/run_frames2d.h"
#include "rubble/solve/run_report2d.h"
#include "rubble/solve/run_resume.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdlib>
#include <ctime>
#include <ostream>

namespace rubble::solve {

using namespace detail;

RunResult run_scene(const scene::Scene& s, const RunOptions& options, std::ostream& log) {
  if (s.dimension == 3) return run_scene3d(s, options, log);
  using clock = std::chrono::steady_clock;
  const auto wall0 = clock::now();
  const std::clock_t cpu0 = std::clock();
  RunResult result;
  result.dir = s.output.dir;
  const bool resume = !options.resume.empty();
  // The checkpoint to resume from, read (and checked against the scene)
  // before anything is built or written.
  io::Checkpoint cp;
  std::string run_id;
  io::Json resume_event;
  if (resume) {
    cp = io::read_checkpoint(options.resume);
    run_id = checkpoint_string(cp, "run_id", options.resume);
    const std::string status = checkpoint_string(cp, "status", options.resume);
    if (status == "failed")
      throw InputError(cat(options.resume.string(),
                           ": this is the state at which the run failed, kept for inspection; it "
                           "cannot be resumed (resume from checkpoint.h5 or settled.h5)"));
    const io::Json changed =
        check_resume_scene(checkpoint_string(cp, "scene", options.resume), options.resume, s);
    resume_event = io::Json::object({{"from", options.resume.string()}, {"changed", changed}});
  }

  // Everything is built and checked before the run directory is touched.
  const io::ScratchDirectory stage;
  scene::GeneratedKeel keel;
  std::string numbering;
  const auto mesh = scene::build_mesh(s, stage.dir(), &keel, &numbering);
  if (s.ridge && !options.quiet)
    log << "keel generated (" << s.ridge->source << "):\n" << keel.report << std::flush;
  Model2D model(mesh, model_setup(s, mesh));
  model.set_threads(options.threads);
  if (!resume) check_initial_overlap(s, mesh, model);
  const IndentorProbe probe = make_probe(s, mesh, model);
  const DomainBox domain = make_domain(s, model);
  if (!resume) check_domain(domain, s, mesh, model, true);

  // Time step: the scene's, or the safety factor times the stable limit.
  const StepLimits lim = model.step_limits();
  const double limit = lim.limit();
  double dt = s.time.dt > 0 ? s.time.dt : s.time.safety * limit;
  if (!std::isfinite(dt) || dt <= 0)
    throw InputError(cat(s.source,
                         ": no stable time step can be computed (no deformable cells and no "
                         "contact): set time.dt"));
  if (s.time.dt > limit && !s.time.allow_unstable)
    throw InputError(
        cat(s.source, ": key 'time.dt' = ", s.time.dt, " s is above the stable limit ", limit,
            " s (element limit ", lim.element, " s",
            lim.element_cell >= 0 ? cat(" set by cell ", lim.element_cell) : std::string(),
            ", contact limit ", lim.contact,
            " s); lower it, or set time.allow_unstable = true "
            "for a stability study"));
  const double settle_time = s.settle.enabled ? s.settle.max_duration : 0.0;
  const double total = s.time.duration;
  // A test shorter than half a step would run no step and say "complete".
  if (total > 0 && total < 0.5 * dt)
    throw InputError(cat(s.source, ": key 'time.duration' = ", total,
                         " s is shorter than half the time step ", dt,
                         " s: the test would run no step; lengthen it or lower time.dt"));
  if (s.settle.enabled && s.settle.max_duration < dt)
    throw InputError(cat(s.source, ": key 'settle.max_duration' = ", s.settle.max_duration,
                         " s is shorter than the time step ", dt, " s"));
  const auto estimate = static_cast<std::int64_t>(std::ceil((total + settle_time) / dt));

  DriverState st;
  st.phase = s.settle.enabled ? 0.0 : 1.0;
  if (resume) {
    // Node and cell ids in the checkpoint follow the numbering it was
    // written with.
    const std::string written = checkpoint_string(cp, "numbering", options.resume);
    if (written != numbering)
      throw InputError(cat(options.resume.string(), ": the checkpoint numbers the mesh as \"",
                           written, "\" but the scene has mesh.numbering = \"", s.mesh.numbering,
                           "\"",
                           s.mesh.numbering == "auto" ? cat(" (here \"", numbering, "\")") : "",
                           "; resume with --set mesh.numbering=\"", written, "\""));
    model.restore(from_checkpoint(cp, options.resume));
    st = get_state(cp, options.resume);
    const bool settling = st.phase == 0;
    const double t_end = st.t_offset + total;
    if (checkpoint_string(cp, "status", options.resume) == "end" && !settling &&
        model.time() >= t_end - 0.5 * dt)
      throw InputError(cat(options.resume.string(),
                           ": the run is complete (it ended at t = ", model.time(),
                           " s); to extend it, resume with a longer test: --set time.duration=",
                           fmt_g(model.time() - st.t_offset + total, 6), " (now ", total, " s)",
                           probe.on ? " or a longer indentor.stroke" : ""));
    // A changed checkpoint interval starts its schedule afresh.
    if (resume_event["changed"].contains("output.checkpoint_interval"))
      st.cp.next =
          s.output.checkpoint_interval > 0 ? model.time() + s.output.checkpoint_interval : INFINITY;
    resume_event["t [s]"] = model.time();
    resume_event["step"] = model.steps();
  } else {
    st.cp.next = s.output.checkpoint_interval > 0 ? s.output.checkpoint_interval : INFINITY;
  }

  // The run directory: locked for the run's life; a new run refuses one
  // holding another run's outputs (unless --overwrite); a resumed run must
  // continue the run the directory holds.
  io::RunDirectory rundir(result.dir,
                          resume              ? io::RunDirMode::resume
                          : options.overwrite ? io::RunDirMode::overwrite
                                              : io::RunDirMode::fresh,
                          log);
  std::vector<std::string> outputs = io::run_outputs();
  io::Json resumes = io::Json::array();
  if (resume) {
    check_resume_directory(run_id, options.resume, rundir.run_id(), result.dir);
    // Earlier resumes of this run, from its last summary.
    resumes = earlier_resumes(result.dir);
    resumes.push_back(resume_event);
    // The effective scene now (only durations and outputs may differ).
    io::write_file_atomic(result.dir / "scene.toml", s.resolved_toml);
  } else {
    run_id = io::new_run_id();
    // What the build wrote (the generated keel, the builtin script, the
    // meshed .msh), and a user's .geo script, so the run directory records
    // the geometry it ran.
    std::error_code ec;
    for (const auto& name : stage.copy_into(result.dir))
      if (std::find(outputs.begin(), outputs.end(), name) == outputs.end()) outputs.push_back(name);
    if (!s.ridge && !s.mesh.builtin && s.mesh.file.extension() == ".geo") {
      const auto name = s.mesh.file.filename().string();
      std::filesystem::copy_file(s.mesh.file, result.dir / name,
                                 std::filesystem::copy_options::overwrite_existing, ec);
      if (ec) throw io::file_error("write", result.dir / name, ec.message());
      if (std::find(outputs.begin(), outputs.end(), name) == outputs.end()) outputs.push_back(name);
    }
    rundir.write_manifest(run_id, outputs);
    io::write_file_atomic(result.dir / "scene.toml", s.resolved_toml);
  }
  const std::string scene_hash = scene::scene_hash(s.resolved_toml, s.source);
  // What analyses read from summary.json (the keel, the indentor), in the
  // summary of a running run too, so a killed run can be analysed.
  auto describe_scene = [&](io::Json& summary) {
    if (s.ridge)
      summary["keel"] =
          io::Json::object({{"seed", s.ridge->seed},
                            {"blocks", keel.blocks},
                            {"porosity [-]", keel.porosity},
                            {"width [m]", s.ridge->width},
                            {"depth [m]", s.ridge->depth},
                            {"consolidated_thickness [m]", s.ridge->consolidated_thickness}});
    if (probe.on)
      summary["indentor"] = io::Json::object({
          {"name", s.indentor.name},
          {"speed [m/s]", probe.speed},
          {"width [m]", s.indentor.width},
          {"rubble_thickness [m]", s.indentor.rubble_thickness},
          {"force_tare [N/m]", st.tare},
          {"rubble_area [m^2/m]", probe.rubble_area},
          {"rubble_density [kg/m^3]", probe.rubble_density},
          {"water_density [kg/m^3]", s.environment.water ? s.environment.water_density : 0.0},
          {"gravity [m/s^2]", s.environment.gravity},
          {"velocity_thresholds [m/s]",
           [&] {
             io::Json a = io::Json::array();
             for (double t : s.indentor.thresholds) a.push_back(t);
             return a;
           }()},
      });
  };
  // Until the run ends, summary.json says it is running (a run killed
  // with kill -9 leaves this).
  {
    io::Json running = io::Json::object({{"status", "running"},
                                         {"run_id", run_id},
                                         {"scene", s.name},
                                         {"scene_hash", scene_hash},
                                         {"seed", s.seed},
                                         {"rubble_version", RUBBLE_VERSION},
                                         {"rubble_commit", build_commit()}});
    describe_scene(running);
    io::write_json(result.dir / "summary.json", running);
  }

  if (!options.quiet) {
    log << "scene " << s.name << ": " << mesh.num_bodies() << " bodies, " << mesh.num_cells()
        << " cells, " << mesh.bonds().size() << " bond facets\n"
        << "passes: " << model.describe_passes() << "\n"
        << "threads: " << model.threads()
        << (options.wait_note.empty() ? std::string()
                                      : " (OpenMP waiting: " + options.wait_note + ")")
        << "\n"
        << "time step " << fmt_g(dt) << " s (limit " << fmt_g(limit) << " s: element "
        << fmt_g(lim.element) << ", contact " << fmt_g(lim.contact) << "), about " << estimate
        << " steps\n";
    if (resume)
      log << "resuming run " << run_id << " at t = " << fmt_g(model.time()) << " s (step "
          << model.steps() << ", " << (st.phase == 0 ? "settling" : "test") << "), " << st.rows
          << " history rows and " << st.frames << " frames kept\n";
    log << std::flush;
  }

  const bool bonds_on = model.has_bonds();
  double& phase = st.phase;
  double& t_offset = st.t_offset;
  double& tare = st.tare;
  bool& tared = st.tared;
  // The indentor's force along its travel, resisting it (positive into the
  // rubble's resistance), and its displacement.
  auto indentor_force = [&]() {
    const auto& f = probe.boundary >= 0 ? model.boundary_force()[probe.boundary]
                                        : model.material_force()[probe.material];
    return -(f[0] * probe.dir[0] + f[1] * probe.dir[1]);
  };
  // The indentor (and every prescribed motion) accelerates linearly over
  // indentor.ramp from rest: a velocity step would send a stress wave of
  // rho c v through the keel (about 100 kPa at 0.05 m/s), as strong as the
  // bonds. The step uses the scale at its midpoint, so the displacement is
  // the exact integral of the ramp.
  const double ramp = probe.on ? s.indentor.ramp : 0.0;
  auto motion_scale = [&](double t) {
    return ramp > 0 ? std::clamp((t - t_offset) / ramp, 0.0, 1.0) : 1.0;
  };
  auto indentor_y = [&](double t) {
    if (phase == 0) return 0.0;
    const double u = std::max(0.0, t - t_offset);
    return probe.speed * (u < ramp ? 0.5 * u * u / ramp : u - 0.5 * ramp);
  };
  double& impulse = st.impulse;
  double& impulse_time = st.impulse_time;
  double& last_raw = st.last_raw;
  auto accumulate = [&](double h) {
    if (!probe.on) return;
    impulse += indentor_force() * h;
    impulse_time += h;
  };
  // The history's columns, each defined once with its value
  // (docs/output.md lists them).
  io::ColumnRegistry columns;
  detail::add_history_columns(columns, {s, mesh, model, probe, st, indentor_force, indentor_y});
  const std::size_t overlap_column = columns.index("overlap_max [-]");

  // Outputs. A resumed run keeps the rows and frames written before its
  // checkpoint and drops the rest (a stopped run's final row and frame
  // among them), so its history is the uninterrupted run's.
  FrameWriter2D frames(result.dir, s.output.vtk, bonds_on, resume, st.frames);
  io::HistoryMetadata meta{s.seed, s.name};
  io::HistoryWriter history =
      resume ? io::HistoryWriter::resume(result.dir / "history", columns.names(), st.rows)
             : io::HistoryWriter(result.dir / "history", columns.names(), meta);

  double& max_overlap = st.max_overlap;
  Energies& first = st.first;
  bool& have_first = st.have_first;
  auto write_frame = [&](double t) { frames.write(t, mesh, model); };
  std::vector<double> row;
  auto record = [&]() {
    const Energies& e = model.energies();
    columns.fill(row);
    history.record(row);
    max_overlap = std::max(max_overlap, row[overlap_column]);
    // Blow-up: an energy error as large as all the energy in play (the
    // potentials count by how much they changed since the test began).
    if (phase > 0 && !have_first) {
      first = e;
      have_first = true;
    }
    const double scale = std::abs(e.kinetic) + std::abs(e.strain) + std::abs(e.contact) +
                         std::abs(e.work_in) + std::abs(e.dissipated) + std::abs(e.bond) +
                         std::abs(e.bond_dissipated) + std::abs(e.gravity - first.gravity) +
                         std::abs(e.buoyancy - first.buoyancy) +
                         // Buoyancy on deformable cells is conservative to the order of the
                         // strain only: a floor of 1e-5 of the potentials.
                         1e-5 * (std::abs(e.gravity) + std::abs(e.buoyancy)) + 1e-30;
    if (phase > 0 && model.steps() > 10 && e.residual > 0.5 * scale + 1e-12)
      throw RunError(cat("energy grows without cause at t = ", model.energy_time(), " s (step ",
                         model.energy_step(), "): residual ", e.residual, " J/m against ", scale,
                         " J/m in play; the time step is probably above the stable limit"));
  };
  auto save_checkpoint = [&](const char* why, const char* status,
                             const std::filesystem::path& file) {
    const auto t0 = clock::now();
    io::Checkpoint c = to_checkpoint(model.snapshot(), phase > 0 ? "test" : "settle");
    st.rows = history.num_rows();
    put_state(c, st);
    c.strings["numbering"] = numbering;
    c.strings["run_id"] = run_id;
    c.strings["scene"] = s.resolved_toml;
    c.strings["scene_hash"] = scene_hash;
    c.strings["status"] = status;
    io::write_checkpoint(file, c);
    if (!options.quiet)
      log << "checkpoint (" << why << ") at t = " << fmt_g(model.time()) << " s, step "
          << model.steps() << " (written in "
          << fmt_g(std::chrono::duration<double>(clock::now() - t0).count(), 3) << " s)"
          << std::endl;
  };

  const double hist_dt = s.output.history_interval > 0 ? s.output.history_interval
                         : total > 0                   ? total / 100
                                                       : dt;
  StopHandler stop_handler;
  st.hist.interval = hist_dt;
  st.frame.interval = s.output.interval;
  st.cp.interval = s.output.checkpoint_interval;
  if (!resume) {
    st.hist.next = st.frame.next = model.time();
  }
  WallInterval wall_cp(s.output.checkpoint_wall_interval);
  // Progress lines: step, simulated time, the step rate since stepping
  // began, and the time left from that rate and the steps still to come
  // (settling: at most until settle.max_duration, then the test).
  const auto step_wall0 = clock::now();
  const std::int64_t start_steps = model.steps();
  Progress progress_clock(s.output.progress_interval, start_steps, options.quiet);
  const std::vector<std::int32_t> node_body = mesh.node_body();
  auto progress = [&](bool settling) {
    if (!progress_clock.due()) return;
    const double rate = progress_clock.rate(model.steps());
    const double t_left = settling ? std::max(s.settle.max_duration - model.time(), 0.0) + total
                                   : std::max(t_offset + total - model.time(), 0.0);
    Progress::head(log, model.steps(), model.time(), settling, s.settle.max_duration, t_offset,
                   total);
    Progress::tail(log, rate * mesh.num_cells() / 1e6, "M element-steps/s", t_left / dt, rate,
                   settling);
    if (model.sleeping_enabled()) log << "  (" << model.sleep_stats().bodies << " blocks asleep)";
    if (settling) {
      // What keeps the keel from rest: E_kin and the fastest node's block.
      const auto v = model.v();
      const auto x = model.x();
      double vmax = -1;
      std::int32_t nmax = -1;
      for (std::int32_t n = 0; n < mesh.num_nodes(); ++n) {
        const double sp = std::hypot(v[2 * n], v[2 * n + 1]);
        if (sp > vmax) {
          vmax = sp;
          nmax = n;
        }
      }
      log << "\n    E_kin " << fmt_g(model.energies().kinetic, 3) << " J/m";
      if (nmax >= 0)
        log << ", fastest: block " << node_body[nmax] << " at " << fmt_g(vmax, 3)
            << " m/s (x = " << fmt_g(x[2 * nmax], 4) << ", y = " << fmt_g(x[2 * nmax + 1], 4)
            << " m)";
    }
    log << std::endl;
  };
  // Settled: the physical kinetic energy (mass scaling multiplies the
  // inertia) below the threshold.
  auto at_rest = [&] {
    const double e = s.settle.rest_bonded && model.has_bonds()
                         ? joined_kinetic_energy(mesh, model, s)
                         : model.energies().kinetic;
    return e / s.time.mass_scale < s.settle.kinetic_threshold;
  };
  // Settling: gravity and buoyancy ramp in with mass-proportional damping;
  // bonds hold, indentors and moving boundaries wait.
  auto enter_settling = [&] {
    model.set_mass_damping(s.settle.damping > 0 ? s.settle.damping : 2.0 / s.settle.ramp);
    model.set_bonds_breakable(false);
    model.set_motion_scale(0);
  };
  auto leave_settling = [&] {
    model.set_mass_damping(0);
    model.set_load_scale(1);
    model.set_bonds_breakable(true);
    model.set_motion_scale(1);
  };
  std::vector<double> snaps = s.indentor.snapshots;
  std::sort(snaps.begin(), snaps.end());
  std::string stop_reason;
  // A stop is taken only at a step boundary where no phase change is
  // pending, so the checkpoint is a state the uninterrupted run also passes.
  auto stop_requested = [&] {
    return detail::stop_due(options, model.steps(), wall0, stop_reason);
  };
  auto failure_summary = [&](const std::string& what) {
    io::Json summary = io::Json::object({{"status", "failed"},
                                         {"error", what},
                                         {"run_id", run_id},
                                         {"rubble_commit", build_commit()},
                                         {"scene_hash", scene_hash},
                                         {"seed", s.seed},
                                         {"scene", s.name},
                                         {"t [s]", model.time()},
                                         {"steps", model.steps()},
                                         {"history_rows", history.num_rows()}});
    if (!resumes.empty()) summary["resumes"] = resumes;
    try {
      io::write_json(result.dir / "summary.json", summary);
    } catch (const std::exception&) {
      // No room for a temporary: over the old summary's blocks.
      try {
        io::write_file_in_place(result.dir / "summary.json", io::dump_json(summary) + "\n");
      } catch (const std::exception& e) {
        log << "rubble: could not write summary.json either: " << e.what() << std::endl;
      }
    }
  };
  bool stopped = false;
  std::int64_t test_steps = 0;
  try {
    if (!resume) write_frame(0.0);
    if (phase == 0) enter_settling();
    if (phase == 0 && st.release_end >= 0) model.set_bonds_breakable(true);
    // The checkpoint schedule in simulated time, past the present (a phase
    // change restarts the record schedule, not this one).
    auto skip_past_checkpoints = [&] { st.cp.skip_past(model.time()); };
    auto maybe_checkpoint = [&] {
      if (st.cp.due(model.time())) {
        skip_past_checkpoints();
        save_checkpoint("interval", "running", result.dir / "checkpoint.h5");
        wall_cp.reset();
      } else if (wall_cp.due(model.steps())) {
        save_checkpoint("wall-clock interval", "running", result.dir / "checkpoint.h5");
        wall_cp.reset();
      }
    };
    // The test begins: the energy balance restarts, the indentor's force is
    // tared with its mean over the last settling record interval (the keel's
    // preload on it), the prescribed motions start.
    auto begin_test = [&](bool keep_settled) {
      leave_settling();
      model.reset_energy_balance();
      tare = last_raw;
      tared = true;
      phase = 1.0;
      t_offset = model.time();
      st.hist.next = st.frame.next = model.time();
      st.release_end = -1;
      skip_past_checkpoints();
      save_checkpoint("settled", "running", result.dir / "checkpoint.h5");
      if (keep_settled)
        std::filesystem::copy_file(result.dir / "checkpoint.h5", result.dir / "settled.h5",
                                   std::filesystem::copy_options::overwrite_existing);
    };
    for (;;) {
      if (phase == 0 && st.release_end < 0 &&
          (st.settle_done || model.time() >= s.settle.max_duration)) {
        if (!options.quiet)
          log << "settled at t = " << fmt_g(model.time())
              << " s, E_kin = " << fmt_g(model.energies().kinetic) << " J/m"
              << (!st.settle_done
                      ? cat(" (settle.max_duration reached before E_kin fell below ",
                            fmt_g(s.settle.kinetic_threshold), " J/m",
                            s.settle.rest_time > 0 ? cat(" for ", fmt_g(s.settle.rest_time), " s")
                                                   : std::string(),
                            ")")
                      : std::string())
              << "\n";
        if (s.settle.freeze_at_rest && model.has_bonds() && st.frozen_over < 0) {
          // The bonds freeze at rest: what they hold now is locked in.
          st.frozen_over = model.lock_bond_forces();
          if (!options.quiet)
            log << "bonds frozen at rest: the holding forces of " << model.bond_counts().intact
                << " intact bond points locked in; " << st.frozen_over
                << " of them hold more than their strength (with settle.freeze = \"start\" "
                   "they would fail at once)\n";
        }
        if (s.settle.release_time > 0 && model.has_bonds()) {
          // The release: the bonds may fail under the keel's own load while
          // the indentor still waits and the damping still acts. settled.h5
          // holds the state before it (a resumed test releases again).
          model.set_load_scale(1);
          model.set_bonds_breakable(true);
          st.release_end = model.time() + s.settle.release_time;
          st.release_intact = model.bond_counts().intact;
          // At rest again before the test: the rest check starts afresh.
          st.settle_done = false;
          st.rest_since = -1;
          skip_past_checkpoints();
          save_checkpoint("settled", "running", result.dir / "checkpoint.h5");
          std::filesystem::copy_file(result.dir / "checkpoint.h5", result.dir / "settled.h5",
                                     std::filesystem::copy_options::overwrite_existing);
          continue;
        }
        begin_test(true);
        continue;
      }
      // The release ends at rest (as settling does) once it has lasted
      // settle.release_time, at the latest settle.max_duration after that.
      if (phase == 0 && st.release_end >= 0 && model.time() >= st.release_end - 0.5 * dt &&
          (st.settle_done || model.time() >= st.release_end + s.settle.max_duration - 0.5 * dt)) {
        const bonds::BondCounts c = model.bond_counts();
        const std::int64_t failed = st.release_intact - c.intact;
        st.release_failed = failed;
        if (!options.quiet)
          log << "bonds released for "
              << fmt_g(model.time() - (st.release_end - s.settle.release_time))
              << " s before the test: " << failed << " of " << st.release_intact
              << " intact bond points failed under the keel's own load (" << c.softening
              << " softening now), E_kin = " << fmt_g(model.energies().kinetic) << " J/m"
              << (st.settle_done ? " (at rest)"
                                 : " (not at rest: settle.max_duration after the release time)")
              << "\n";
        begin_test(false);
        continue;
      }
      if (phase > 0 && model.time() >= t_offset + total - 0.5 * dt) break;
      if (stop_requested()) {
        stopped = true;
        break;
      }
      if (phase == 0) {
        model.set_load_scale(std::min(1.0, model.time() / s.settle.ramp));
        const bool rec = st.hist.due(model.time());
        if (rec) model.request_energy();
        model.step(dt);
        if (rec || model.steps() % domain_check_every == 0) check_domain(domain, s, mesh, model);
        accumulate(dt);
        if (rec) {
          record();
          st.hist.advance();
          // At rest: below the threshold at every record for settle.rest_time
          // (after the ramp; in the release too).
          if (model.time() > s.settle.ramp && at_rest()) {
            if (st.rest_since < 0) st.rest_since = model.time();
            if (model.time() - st.rest_since >= s.settle.rest_time - 0.5 * dt)
              st.settle_done = true;
          } else {
            st.rest_since = -1;
            if (st.release_end >= 0) st.settle_done = false;
          }
        }
        maybe_checkpoint();
        progress(true);
        continue;
      }
      const bool rec = st.hist.due(model.time(), 0.5 * dt);
      const bool frame_due = s.output.interval > 0 && st.frame.due(model.time(), 0.5 * dt);
      if (rec) model.request_energy();
      if (ramp > 0) model.set_motion_scale(motion_scale(model.time() + 0.5 * dt));
      model.step(dt);
      ++test_steps;
      if (rec || model.steps() % domain_check_every == 0) check_domain(domain, s, mesh, model);
      accumulate(dt);
      if (rec) {
        record();
        st.hist.advance();
      }
      bool snap_due = false;
      while (static_cast<std::size_t>(st.next_snap) < snaps.size() &&
             indentor_y(model.time()) >= snaps[st.next_snap] - 0.5 * probe.speed * dt) {
        snap_due = true;
        ++st.next_snap;
      }
      if (frame_due || snap_due) write_frame(model.time());
      if (frame_due) st.frame.advance();
      maybe_checkpoint();
      progress(false);
    }
    if (!stopped && total > 0 && test_steps == 0 && !resume)
      throw RunError(
          cat("the test ran no step (time.duration ", total, " s, time step ", dt, " s)"));
    // The checkpoint is the state after the last step; the final record and
    // frame below are past it (a resumed run drops them).
    if (stopped && phase == 0 && !options.quiet)
      log << "stopped while settling at t = " << fmt_g(model.time())
          << " s, E_kin = " << fmt_g(model.energies().kinetic) << " J/m\n";
    save_checkpoint(stopped ? cat("stopped: ", stop_reason).c_str() : "end",
                    stopped ? "running" : "end", result.dir / "checkpoint.h5");
    // The final state: one more energy record and frame.
    model.request_energy();
    model.step(0.0);
    record();
    write_frame(model.time());
  } catch (const RunError& e) {
    // Keep what was written readable, and a checkpoint of the last state.
    try {
      save_checkpoint("failed", "failed", result.dir / "failed.h5");
    } catch (...) {
    }
    failure_summary(e.what());
    throw;
  } catch (const InputError& e) {
    // A write that failed (a full disk, a removed directory): the outputs
    // written before it stay readable.
    failure_summary(e.what());
    throw;
  }
  const double wall = std::chrono::duration<double>(clock::now() - wall0).count();
  const std::int64_t steps_done = model.steps() - start_steps;
  const Energies& e = model.energies();
  io::Json summary = io::Json::object({
      {"status", stopped ? "stopped" : "complete"},
      {"run_id", run_id},
      {"scene", s.name},
      {"scene_hash", scene_hash},
      {"seed", s.seed},
      {"rubble_version", RUBBLE_VERSION},
      {"rubble_commit", build_commit()},
      {"bodies", mesh.num_bodies()},
      {"cells", mesh.num_cells()},
      {"nodes", mesh.num_nodes()},
      {"bond_facets", static_cast<std::int64_t>(mesh.bonds().size())},
      {"dt [s]", dt},
      {"mass_scale [-]", s.time.mass_scale},
      {"dt_limit [s]", limit},
      {"steps", model.steps()},
      {"t_end [s]", model.time()},
      {"t_test_start [s]", t_offset},
      {"settled_at_rest", st.settle_done},
      {"wall_time [s]", wall},
      // Processor time of all threads: on a shared machine the figure to
      // compare with one thread's wall time.
      {"cpu_time [s]", static_cast<double>(std::clock() - cpu0) / CLOCKS_PER_SEC},
      {"threads", model.threads()},
      {"omp_wait", options.wait_note},
      {"numbering", numbering},
      {"element_steps_per_second",
       wall > 0 ? static_cast<double>(steps_done) * mesh.num_cells() / wall : 0.0},
      {"E_residual [J/m]", e.residual},
      {"overlap_max [-]", max_overlap},
      {"passes", model.describe_passes()},
  });
  // Bond points that failed under the keel's own load before the test
  // (settle.release_time), with the points intact when the release began.
  if (st.frozen_over >= 0)
    summary["freeze"] = io::Json::object(
        {{"at_rest", true}, {"bond_points_over_strength_at_rest", st.frozen_over}});
  if (st.release_failed >= 0)
    summary["release"] = io::Json::object({{"at_rest", st.settle_done},
                                           {"time [s]", s.settle.release_time},
                                           {"bond_points_intact", st.release_intact},
                                           {"bond_points_failed", st.release_failed}});
  report_run_time(summary, model, mesh, s, wall,
                  std::chrono::duration<double>(step_wall0 - wall0).count(), options.quiet, log);
  describe_scene(summary);
  summary["history_rows"] = history.num_rows();
  summary["frames"] = st.frames;
  if (stopped) summary["stop_reason"] = stop_reason;
  if (!resumes.empty()) summary["resumes"] = resumes;
  io::write_json(result.dir / "summary.json", summary);
  result.steps = model.steps();
  result.time = model.time();
  result.stopped = stopped;
  result.stop_reason = stop_reason;
  result.signal = stopped && stop_reason == "SIGINT"    ? SIGINT
                  : stopped && stop_reason == "SIGTERM" ? SIGTERM
                                                        : 0;
  return result;
}

} // namespace rubble::solve
