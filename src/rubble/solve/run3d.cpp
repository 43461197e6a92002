// The run driver of 3D DEM scenes (scene.dimension = 3; run3d.h). It uses
// the drivers' shared parts: the run directory, the history columns and
// writer, the VTK series, the checkpoint file, the stop requests.
#include "rubble/solve/run3d.h"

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
#include "rubble/solve/indentor3d.h"
#include "rubble/solve/run_parts3d.h"
#include "rubble/solve/run_resume.h"
#include "rubble/solve/run_schedule.h"
#include "rubble/solve/run_stop.h"
#include "rubble/solve/step_control.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <ctime>
#include <ostream>
#include <stdexcept>

namespace rubble::solve {

RunResult run_scene3d(const scene::Scene& s, const RunOptions& options, std::ostream& log) {
  using clock = std::chrono::steady_clock;
  const auto wall0 = clock::now();
  const std::clock_t cpu0 = std::clock();
  std::int64_t run_steps0 = 0; // the model's step count when this process's steps start
  RunResult result;
  result.dir = s.output.dir;
  const bool resume = !options.resume.empty();
  io::Checkpoint cp;
  std::string run_id;
  if (resume) {
    const std::string file = options.resume.string();
    cp = io::read_checkpoint(options.resume);
    detail::check_format3d(cp, options.resume);
    const io::CheckpointReader in{cp, options.resume};
    run_id = in.string("run_id");
    if (in.string("status") == "failed")
      throw InputError(cat(file, ": this is the state at which the run failed, kept for "
                                 "inspection; it cannot be resumed"));
    detail::check_resume_scene(in.string("scene"), options.resume, s);
  }

  // Everything is built and checked before the run directory is touched.
  Model3DInput in = model3d_input(s);
  dem3d::Model3D model(std::move(in.bodies), std::move(in.planes), std::move(in.setup));
  model.set_threads(options.threads);
  const dem3d::StepBound3D bound = model.initial_step_bound();
  double dt = s.time.dt > 0 ? s.time.dt : s.time.safety * bound.dt;
  if (!std::isfinite(dt) || !(dt > 0))
    throw InputError(cat(s.source, ": no contact can limit the time step (a single block "
                                   "without planes, or no free block); set time.dt"));
  if (s.time.dt > bound.dt && !s.time.allow_unstable)
    throw InputError(cat(s.source, ": key 'time.dt' = ", s.time.dt, " s is above the stable bound ",
                         bound.dt, " s (set by block ", bound.body,
                         " pressed on its largest face from both sides); lower it "
                         "or set time.allow_unstable = true"));
  const double total = s.time.duration;
  // The step in use: dt, lowered while the live contacts' bound is below it.
  StepControl step(dt, s.time.adaptive);
  double logged_dt = dt; // the smallest step the log has told of [s]
  // The indentor ([indentor]) and what is measured of it.
  const scene::Indentor3DSpec& ind = s.dem3d->indentor;
  IndentorGauge3D gauge(*s.dem3d, model);
  const bool has_indentor = gauge.active();
  const dem3d::Vec3 ind_dir = gauge.direction();

  io::RunDirectory rundir(result.dir,
                          resume              ? io::RunDirMode::resume
                          : options.overwrite ? io::RunDirMode::overwrite
                                              : io::RunDirMode::fresh,
                          log);
  if (resume) {
    detail::check_resume_directory(run_id, options.resume, rundir.run_id(), result.dir);
  } else {
    run_id = io::new_run_id();
    rundir.write_manifest(run_id, io::run_outputs());
  }
  io::write_file_atomic(result.dir / "scene.toml", s.resolved_toml);
  const std::string scene_hash = scene::scene_hash(s.resolved_toml, s.source);

  // The history's columns, each defined once with its value.
  io::ColumnRegistry cols;
  solve::Energies e = model.energies();
  const scene::Dem3DSpec& d3 = *s.dem3d;
  double phase = d3.settle ? 0 : 1; // 0 settling, 1 test
  double t_offset = 0;              // the test's start [s]
  double rest_since = -1;           // settling: since when E_kin is below the threshold [s]
  std::int64_t test_start = 0;      // its first step
  cols.add("t [s]", [&] { return model.time(); });
  cols.add("step [-]", [&] { return static_cast<double>(model.steps()); });
  cols.add("phase [-]", [&] { return phase; });
  cols.add("dt [s]", [&] { return step.dt(); });
  cols.add("E_kin [J]", [&] { return e.kinetic; });
  cols.add("E_contact [J]", [&] { return e.contact; });
  cols.add("E_grav [J]", [&] { return e.gravity; });
  cols.add("E_buoy [J]", [&] { return e.buoyancy; });
  cols.add("W_in [J]", [&] { return e.work_in; });
  cols.add("E_diss [J]", [&] { return e.dissipated; });
  cols.add("E_residual [J]", [&] { return e.residual; });
  cols.add("contacts [-]", [&] { return double(model.contact_stats().active_pairs); });
  cols.add("plane_contacts [-]", [&] { return double(model.contact_stats().plane_contacts); });
  cols.add("phi_max [-]", [&] { return model.contact_stats().phi_max; });
  cols.add("V_submerged [m^3]", [&] { return model.contact_stats().submerged_volume; });
  if (d3.porosity) {
    const dem3d::Vec3 lo = {d3.porosity_min[0], d3.porosity_min[1], d3.porosity_min[2]};
    const dem3d::Vec3 hi = {d3.porosity_max[0], d3.porosity_max[1], d3.porosity_max[2]};
    const double box = (hi[0] - lo[0]) * (hi[1] - lo[1]) * (hi[2] - lo[2]);
    cols.add("porosity [-]",
             [&model, lo, hi, box] { return 1 - model.solid_volume_in_box(lo, hi) / box; });
  }
  // The planes' and the prescribed or fixed materials' loads, as means
  // over the record interval (Loads3D).
  detail::Loads3D loads(model, d3);
  if (!loads.empty())
    cols.add(loads.names(), [&](std::vector<double>& r) {
      const auto& m = loads.means(model);
      r.insert(r.end(), m.begin(), m.end());
    });
  // The indentor's columns: y_I, F_I (the mean over the record interval of
  // the rubble's force on it against its travel, from the same impulses),
  // and the volume of blocks moving along its travel faster than each
  // threshold.
  if (has_indentor) {
    // Where the indentor's load (the rubble's force on it) is among the
    // loads: its plane's columns or its material's.
    std::size_t at = 0;
    if (gauge.plane() >= 0) {
      at = loads.plane_column(gauge.plane());
    } else {
      std::int32_t mi = 0;
      for (const auto& entry : s.dem3d->materials) {
        if (entry.first == ind.name) break;
        ++mi;
      }
      at = loads.material_column(mi);
      if (at >= loads.names().size())
        throw std::logic_error(cat("3D run: the indentor '", ind.name, "' has no load columns"));
    }
    cols.add("y_I [m]", [&] { return phase == 1 ? gauge.travel(model) : 0.0; });
    cols.add("F_I [N]", [&, at] {
      // The loads' columns were filled just before, in the same row; against
      // the travel the indentor's load is positive.
      const double* f = &loads.last_means()[at];
      return -(f[0] * ind_dir[0] + f[1] * ind_dir[1] + f[2] * ind_dir[2]);
    });
    if (gauge.wall() >= 0) // the rubble's push on the wall, along its outward normal
      cols.add("F_x [N]", [&, w = gauge.wall()] {
        const double* f = &loads.last_means()[loads.plane_column(w)];
        const auto n = model.plane_normal(w);
        return -(f[0] * n[0] + f[1] * n[1] + f[2] * n[2]);
      });
    for (const double thr : ind.thresholds)
      cols.add(cat("V_down_", thr, " [m^3]"), [&, thr] { return gauge.volume_faster(model, thr); });
    if (gauge.round())
      cols.add(std::vector<std::string>{"V_displaced [m^3]", "alpha_t [deg]"},
               [&](std::vector<double>& r) {
                 const auto d = gauge.displaced(model);
                 r.push_back(d.volume);
                 r.push_back(d.cone_angle);
               });
    else
      cols.add("V_displaced [m^3]", [&] { return gauge.displaced(model).volume; });
  }
  std::vector<double> row;

  // The state a resumed run continues from.
  std::int64_t rows_written = 0, frames_written = 0;
  detail::Periodic rec_sched, frame_sched, cp_sched; // the record, frame and checkpoint schedules
  if (resume) {
    model.restore(detail::from_checkpoint3d(cp, options.resume));
    const io::CheckpointReader in{cp, options.resume};
    const auto& d = in.integers("driver_counts");
    const auto& r = in.reals("driver_times");
    auto imp = in.reals("driver_impulse");
    if (d.size() != 3 || r.size() != 6 || imp.size() != loads.impulse().size())
      throw InputError(
          cat(options.resume.string(), ": the checkpoint's driver state is malformed"));
    rows_written = d[0];
    frames_written = d[1];
    test_start = d[2];
    rec_sched.next = r[0];
    frame_sched.next = r[1];
    cp_sched.next = r[2];
    t_offset = r[3];
    phase = r[4];
    loads.restore(model, std::move(imp), r[5]); // with the restored state's loads
    auto c0 = in.reals("driver_test_centres");
    if (has_indentor && c0.size() != 3 * static_cast<std::size_t>(model.num_bodies()))
      throw InputError(cat(options.resume.string(),
                           ": the checkpoint's 'reals/driver_test_centres' "
                           "holds ",
                           c0.size(), " values, not ", 3 * model.num_bodies()));
    gauge.restore_test_centres(std::move(c0));
    rest_since = in.real("driver_rest_since");
    // The step in use (a checkpoint written before the step adapted has none:
    // its run stepped at dt throughout).
    if (cp.reals.count("driver_step")) {
      const auto& st = in.reals("driver_step");
      if (st.size() != 3 || !(st[0] > 0) || !(st[0] <= dt) || !(st[1] <= st[0]) || st[2] < 0)
        throw InputError(
            cat(options.resume.string(), ": the checkpoint's 'reals/driver_step' is malformed"));
      step.restore(st[0], st[1], static_cast<std::int64_t>(st[2]));
    }
  }
  // Records and frames: by default 100 records and one frame over the test,
  // or over the longest settling of a scene that only settles.
  const double span = total > 0 ? total : s.dem3d->settle ? s.dem3d->settle_max_duration : dt;
  const double hist_dt = s.output.history_interval > 0 ? s.output.history_interval : span / 100;
  io::HistoryWriter history =
      resume ? io::HistoryWriter::resume(result.dir / "history", cols.names(), rows_written)
             : io::HistoryWriter(result.dir / "history", cols.names(),
                                 io::HistoryMetadata{s.seed, s.name, RUBBLE_VERSION});

  detail::Frames3D frames(model, d3, result.dir, resume, frames_written);
  auto frame = [&] { frames.write(model, has_indentor ? &gauge : nullptr); };
  auto record = [&] {
    e = model.energies();
    cols.fill(row);
    history.record(row);
    ++rows_written;
    loads.clear();
  };
  auto checkpoint = [&](const std::string& file, const std::string& status) {
    io::Checkpoint c = detail::to_checkpoint3d(model.snapshot());
    c.strings["run_id"] = run_id;
    c.strings["scene"] = s.resolved_toml;
    c.strings["status"] = status;
    c.integers["driver_counts"] = {rows_written, frames.written(), test_start};
    c.reals["driver_times"] = {rec_sched.next, frame_sched.next,    cp_sched.next, t_offset,
                               phase,          loads.impulse_time()};
    c.reals["driver_impulse"] = loads.impulse();
    c.reals["driver_test_centres"] = gauge.test_centres();
    c.reals["driver_rest_since"] = {rest_since};
    c.reals["driver_step"] = {step.dt(), step.dt_min(), static_cast<double>(step.changes())};
    io::write_checkpoint(result.dir / file, c);
  };
  auto summary = [&](const std::string& status, const std::string& error) {
    e = model.energies();
    const double wall = std::chrono::duration<double>(clock::now() - wall0).count();
    io::Json j = io::Json::object({
        {"status", status},
        {"run_id", run_id},
        {"scene", s.name},
        {"scene_hash", scene_hash},
        {"seed", s.seed},
        {"rubble_version", RUBBLE_VERSION},
        {"rubble_commit", build_commit()},
        {"dimension", 3},
        {"model", "3D DEM"},
        {"passes", model.describe_passes()},
        {"blocks", model.num_bodies()},
        {"planes", model.num_planes()},
        {"tetrahedra", static_cast<std::int64_t>(model.tets().size() / 4)},
        {"dt [s]", dt},
        {"dt_min [s]", step.dt_min()},
        {"dt_changes", step.changes()},
        {"dt_bound [s]", bound.dt},
        {"steps", model.steps()},
        {"t_end [s]", model.time()},
        {"t_test_start [s]", t_offset},
        {"wall_time [s]", wall},
        {"cpu_time [s]", static_cast<double>(std::clock() - cpu0) / CLOCKS_PER_SEC},
        {"threads", model.threads()},
        {"steps_run", model.steps() - run_steps0},
        {"block_steps_per_second",
         wall > 0 ? static_cast<double>(model.steps() - run_steps0) * model.num_bodies() / wall
                  : 0.0},
        {"model_memory [B]", static_cast<std::int64_t>(model.memory().total())},
        {"E_kinetic [J]", e.kinetic},
        {"E_residual [J]", e.residual},
        {"work_in [J]", e.work_in},
        {"dissipated [J]", e.dissipated},
        {"contacts", model.contact_stats().active_pairs},
        {"plane_contacts", model.contact_stats().plane_contacts},
        {"boundary_length [m]", model.boundary_length()},
        {"margin [m]", model.margin()},
    });
    if (has_indentor) {
      // What the analysis of the test needs (rubble analyze).
      io::Json i = io::Json::object({
          {"name", ind.name},
          {"kind", gauge.plane() >= 0 ? "plane" : "material"},
          {"round", gauge.round()},
          {"velocity [m/s]", ind.speed()},
          {"direction", io::Json::array({ind_dir[0], ind_dir[1], ind_dir[2]})},
          {"stroke [m]", ind.stroke},
          {"ramp [s]", ind.ramp},
          {"wall", ind.wall},
          {"rubble_thickness [m]", ind.rubble_thickness},
          {"failure_perimeter [m]", ind.failure_perimeter},
          {"initial_depth [m]", d3.water_level - gauge.initial_bottom()},
          {"water_density [kg/m^3]", d3.water ? d3.water_density : 0.0},
          {"gravity [m/s^2]", d3.gravity},
      });
      j["indentor"] = i;
    }
    if (!error.empty()) j["error"] = error;
    io::write_json(result.dir / "summary.json", j);
  };

  if (!options.quiet)
    log << "3D DEM: " << model.num_bodies() << " blocks, " << model.tets().size() / 4
        << " tetrahedra, " << model.num_planes() << " planes; dt = " << fmt_g(dt) << " s (bound "
        << fmt_g(bound.dt) << " s), " << fmt_g(total) << " s to run\n"
        << "passes: " << model.describe_passes() << std::endl;
  run_steps0 = model.steps(); // a resumed run's from its checkpoint
  summary("running", "");
  detail::StopHandler stop_handler;
  std::string stop_reason;
  auto stop_requested = [&] {
    return detail::stop_due(options, model.steps(), wall0, stop_reason);
  };
  const double frame_dt = s.output.interval > 0 ? s.output.interval : span;
  const double checkpoint_dt = s.output.checkpoint_interval;
  const std::int64_t start_steps = model.steps();
  detail::Progress progress(s.output.progress_interval, start_steps, options.quiet);
  detail::WallInterval wall_cp(s.output.checkpoint_wall_interval);
  // The test ends at the step nearest its duration (steps of the same size:
  // after llround(total / dt) of them).
  auto test_done = [&] { return phase == 1 && model.time() - t_offset >= total - 0.5 * step.dt(); };
  // Settling: the moving blocks and planes wait, mass damping (if any) on;
  // it ends when the blocks are at rest (E_kin below the threshold after
  // the minimum time) or at its longest, and the test starts from there
  // with its energy balance, saved in settled.h5.
  auto hold = [&](bool settling) {
    model.set_motion_scale(settling ? 0 : 1);
    model.set_mass_damping(settling ? d3.settle_damping : 0);
  };
  hold(phase == 0);
  try {
    if (!resume) {
      record();
      rec_sched.next = hist_dt;
      if (s.output.vtk) frame();
      frame_sched.next = frame_dt;
      cp_sched.next = checkpoint_dt;
    }
    rec_sched.interval = hist_dt;
    frame_sched.interval = frame_dt;
    cp_sched.interval = checkpoint_dt;
    while (true) {
      if (phase == 0 && model.steps() % 16 == 0) {
        // At rest: E_kin below the threshold at every check (every 16
        // steps) for settle.rest_time, so that blocks passing a turning
        // point of a heave or a rocking together do not count as at rest.
        const double t = model.time();
        if (!(model.energies().kinetic < d3.settle_kinetic))
          rest_since = -1;
        else if (rest_since < 0)
          rest_since = t;
        const double tol = 0.5 * step.dt();
        const bool rest = t >= d3.settle_min_duration - tol && rest_since >= 0 &&
                          t - rest_since >= d3.settle_rest_time - tol;
        if (rest || t >= d3.settle_max_duration - tol) {
          phase = 1;
          t_offset = t;
          test_start = model.steps();
          if (has_indentor) gauge.start_test(model);
          hold(false);
          model.reset_energy_balance();
          if (!options.quiet)
            log << "settled at t = " << fmt_g(t) << " s ("
                << (rest ? "at rest" : "at settle.max_duration")
                << ", E_kin = " << fmt_g(model.energies().kinetic, 3) << " J); the test starts"
                << std::endl;
          record();
          checkpoint("settled.h5", "settled");
        }
      }
      if (test_done()) break;
      if (stop_requested()) {
        result.stopped = true;
        break;
      }
      if (has_indentor && phase == 1 && ind.ramp > 0) // the prescribed motions' ramp
        model.set_motion_scale(
            std::min(1.0, (model.time() + 0.5 * step.dt() - t_offset) / ind.ramp));
      const double h = step.dt();
      model.step(h);
      loads.add_step(model, h);
      if (model.steps() % 16 == 0 && !s.time.allow_unstable) {
        const dem3d::StepBound3D live = model.step_bound();
        auto where = [&] { return cat(" (block ", live.body, ", ", live.contacts, " contacts)"); };
        switch (step.update(live.dt)) {
        case StepControl::Change::violated:
          throw RunError(cat("3D DEM: at t = ", model.time(),
                             " s the stable bound of the live contacts fell to ", live.dt,
                             " s, below dt = ", h, " s", where(),
                             "; lower time.dt or time.safety, or set time.adaptive = true"));
        case StepControl::Change::too_small:
          throw RunError(cat("3D DEM: at t = ", model.time(),
                             " s the stable bound of the live contacts fell to ", live.dt, " s",
                             where(), ", below ", StepControl::floor_ratio, " of dt = ", dt,
                             " s: overlaps far beyond the penalty's scale"));
        case StepControl::Change::lowered:
          if (!options.quiet && step.dt() <= 0.9 * logged_dt) {
            log << "t = " << fmt_g(model.time()) << " s: the step falls to " << fmt_g(step.dt())
                << " s (the live bound " << fmt_g(live.dt) << " s" << where() << ")" << std::endl;
            logged_dt = step.dt();
          }
          break;
        case StepControl::Change::raised:
        case StepControl::Change::none:
          break;
        }
      }
      const double t = model.time();
      const bool last = test_done();
      if (rec_sched.due(t, 0.5 * h) || last) {
        record();
        rec_sched.advance();
      }
      if (s.output.vtk && (frame_sched.due(t, 0.5 * h) || last)) {
        frame();
        frame_sched.advance();
      }
      if (checkpoint_dt > 0 && cp_sched.due(t, 0.5 * h)) {
        cp_sched.advance();
        checkpoint("checkpoint.h5", "running");
        wall_cp.reset();
      } else if (wall_cp.due(model.steps())) {
        checkpoint("checkpoint.h5", "running");
        wall_cp.reset();
      }
      if (progress.due()) {
        const double rate = progress.rate(model.steps());
        // At the step in use.
        const double left = phase == 0 ? (d3.settle_max_duration - t + total) / step.dt()
                                       : (total - (t - t_offset)) / step.dt();
        detail::Progress::head(log, model.steps(), t, phase == 0, d3.settle_max_duration, t_offset,
                               total);
        detail::Progress::tail(log, rate * model.num_bodies(), "block-steps/s", left, rate,
                               phase == 0);
        log << std::endl;
      }
    }
  } catch (const RunError& err) {
    try {
      checkpoint("failed.h5", "failed");
    } catch (const InputError&) {
    }
    summary("failed", err.what());
    throw;
  }
  checkpoint("checkpoint.h5", result.stopped ? "stopped" : "complete");
  result.steps = model.steps();
  result.time = model.time();
  if (result.stopped) {
    result.stop_reason = stop_reason;
    if (!options.quiet)
      log << "stopped (" << stop_reason << ") at step " << model.steps()
          << ", t = " << fmt_g(model.time()) << " s; resume with --resume "
          << (result.dir / "checkpoint.h5").string() << std::endl;
  }
  summary(result.stopped ? "stopped" : "complete", "");
  if (!options.quiet && !result.stopped) {
    e = model.energies();
    log << "done: " << model.steps() << " steps, t = " << fmt_g(model.time())
        << " s; energy residual " << fmt_g(e.residual, 3) << " J of " << fmt_g(e.work_in, 3)
        << " J work in and " << fmt_g(e.dissipated, 3) << " J dissipated" << std::endl;
    if (step.changes() > 0)
      log << "the step adapted " << step.changes() << " times to the live contacts, down to "
          << fmt_g(step.dt_min()) << " s (dt = " << fmt_g(dt) << " s)" << std::endl;
  }
  return result;
}

} // namespace rubble::solve
