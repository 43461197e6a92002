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
#include "rubble/io/vtk.h"
#include "rubble/scene/build.h"
#include "rubble/scene/compare.h"
#include "rubble/solve/indentor3d.h"
#include "rubble/solve/run_resume.h"
#include "rubble/solve/run_schedule.h"
#include "rubble/solve/run_stop.h"
#include "rubble/solve/step_control.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <ctime>
#include <optional>
#include <ostream>

namespace rubble::solve {

namespace {

// The checkpoint layout of a 3D run (its own datasets beside the 2D ones'
// names; docs/output.md).
constexpr std::int64_t checkpoint_format3d = 4;

io::Checkpoint to_checkpoint(const dem3d::Model3D::Snapshot& s) {
  io::Checkpoint c;
  c.format = checkpoint_format3d;
  c.strings["model"] = "dem3d";
  c.reals["time"] = {s.time};
  c.integers["steps"] = {s.steps};
  c.reals["body_centre"] = s.x;
  c.reals["body_velocity"] = s.v;
  c.reals["body_quaternion"] = s.q;
  c.reals["body_momentum"] = s.p;
  c.reals["body_force"] = s.f;
  c.reals["body_torque"] = s.tau;
  c.reals["plane_point"] = s.plane_point;
  c.reals["plane_force"] = s.plane_force;
  c.reals["plane_moment"] = s.plane_moment;
  c.reals["plane_history"] = s.plane_rows;
  c.integers["friction_pairs"] =
      std::vector<std::int64_t>(s.history_pairs.begin(), s.history_pairs.end());
  c.reals["friction_history"] = s.history_values;
  c.reals["ledger"] = {s.work_in,  s.dissipated,     s.energy0,        s.power,
                       s.power_in, s.contact_energy, s.buoyancy_energy};
  c.integers["energy0_set"] = {s.energy0_set ? 1 : 0};
  return c;
}

dem3d::Model3D::Snapshot from_checkpoint(const io::Checkpoint& c,
                                         const std::filesystem::path& file) {
  const io::CheckpointReader in{c, file};
  dem3d::Model3D::Snapshot s;
  const auto& ledger = in.reals("ledger");
  if (ledger.size() != 7)
    throw InputError(cat(file.string(), ": the checkpoint's 'reals/ledger' holds ", ledger.size(),
                         " values, not 7"));
  s.time = in.real("time");
  s.steps = in.integer("steps");
  s.x = in.reals("body_centre");
  s.v = in.reals("body_velocity");
  s.q = in.reals("body_quaternion");
  s.p = in.reals("body_momentum");
  s.f = in.reals("body_force");
  s.tau = in.reals("body_torque");
  s.plane_point = in.reals("plane_point");
  s.plane_force = in.reals("plane_force");
  s.plane_moment = in.reals("plane_moment");
  s.plane_rows = in.reals("plane_history");
  for (const std::int64_t v : in.integers("friction_pairs"))
    s.history_pairs.push_back(static_cast<std::int32_t>(v));
  s.history_values = in.reals("friction_history");
  s.work_in = ledger[0];
  s.dissipated = ledger[1];
  s.energy0 = ledger[2];
  s.power = ledger[3];
  s.power_in = ledger[4];
  s.contact_energy = ledger[5];
  s.buoyancy_energy = ledger[6];
  s.energy0_set = in.integer("energy0_set") != 0;
  return s;
}

} // namespace

Checkpoint3D read_checkpoint3d(const std::filesystem::path& file) {
  const io::Checkpoint cp = io::read_checkpoint(file);
  const io::CheckpointReader in{cp, file};
  if (cp.format != checkpoint_format3d || in.string("model") != "dem3d")
    throw InputError(cat(file.string(), ": not a checkpoint of a 3D run of this format (format ",
                         cp.format, ", this build reads ", checkpoint_format3d, ")"));
  Checkpoint3D c;
  c.state = from_checkpoint(cp, file);
  const auto& r = in.reals("driver_times");
  if (r.size() != 6)
    throw InputError(cat(file.string(), ": the checkpoint's driver state is malformed"));
  c.test_start = r[3];
  c.phase = r[4];
  if (cp.reals.count("driver_step")) {
    const auto& st = in.reals("driver_step");
    if (st.empty() || !(st[0] > 0))
      throw InputError(cat(file.string(), ": the checkpoint's 'reals/driver_step' is malformed"));
    c.step = st[0];
  }
  return c;
}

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
    const io::CheckpointReader in{cp, options.resume};
    if (cp.format != checkpoint_format3d || in.string("model") != "dem3d")
      throw InputError(cat(file, ": not a checkpoint of a 3D run of this format (format ",
                           cp.format, ", this build reads ", checkpoint_format3d, ")"));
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
  // Each plane's force and moment (about its point), then each prescribed
  // or fixed material's force on its blocks (the blocks' loads on them):
  // the means over the record interval (the steps' trapezoid impulses over
  // the interval's time, so that the momentum balance of a record holds
  // exactly), the current values at the first record.
  std::vector<std::int32_t> load_materials;
  std::vector<std::string> load_names;
  for (std::int32_t p = 0; p < model.num_planes(); ++p) {
    const std::string n = model.plane_name(p);
    for (const char* q : {"F_", "M_"})
      for (const char* c : {"_x", "_y", "_z"})
        load_names.push_back(q + n + c + (q[0] == 'F' ? " [N]" : " [N m]"));
  }
  {
    std::int32_t mi = 0;
    for (const auto& [name, mat] : s.dem3d->materials) {
      const std::int32_t id = mi++;
      if (mat.motion == "free") continue;
      load_materials.push_back(id);
      for (const char* c : {"_x", "_y", "_z"}) load_names.push_back("F_" + name + c + " [N]");
    }
  }
  auto loads_now = [&model, &load_materials](std::vector<double>& out) {
    out.clear();
    for (std::int32_t p = 0; p < model.num_planes(); ++p) {
      const auto f = model.plane_force(p), m = model.plane_moment(p);
      out.insert(out.end(), f.begin(), f.end());
      out.insert(out.end(), m.begin(), m.end());
    }
    for (const std::int32_t id : load_materials) {
      double f[3] = {0, 0, 0};
      for (std::int32_t b = 0; b < model.num_bodies(); ++b)
        if (model.material(b) == id) {
          const auto fb = model.force(b);
          for (int d = 0; d < 3; ++d) f[d] += fb[d];
        }
      out.insert(out.end(), f, f + 3);
    }
  };
  std::vector<double> impulse(load_names.size(), 0.0), load_prev, load_cur, means;
  double impulse_time = 0;
  // The loads' means over the record interval into `means` (the current
  // values at a record without steps since the last).
  auto load_means = [&] {
    if (impulse_time > 0) {
      means.resize(impulse.size());
      for (std::size_t i = 0; i < impulse.size(); ++i) means[i] = impulse[i] / impulse_time;
    } else {
      loads_now(means);
    }
  };
  loads_now(load_prev);
  if (!load_names.empty())
    cols.add(load_names, [&](std::vector<double>& r) {
      load_means();
      r.insert(r.end(), means.begin(), means.end());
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
      at = 6 * static_cast<std::size_t>(gauge.plane());
    } else {
      at = 6 * static_cast<std::size_t>(model.num_planes());
      std::int32_t mi = 0;
      for (const auto& entry : s.dem3d->materials) {
        if (entry.first == ind.name) break;
        ++mi;
      }
      for (const std::int32_t id : load_materials) {
        if (id == mi) break;
        at += 3;
      }
    }
    cols.add("y_I [m]", [&] { return phase == 1 ? gauge.travel(model) : 0.0; });
    cols.add("F_I [N]", [&, at] {
      // The loads' columns were filled just before, in the same row; against
      // the travel the indentor's load is positive.
      const double* f = &means[at];
      return -(f[0] * ind_dir[0] + f[1] * ind_dir[1] + f[2] * ind_dir[2]);
    });
    if (gauge.wall() >= 0) // the rubble's push on the wall, along its outward normal
      cols.add("F_x [N]", [&, w = gauge.wall()] {
        const double* f = &means[6 * static_cast<std::size_t>(w)];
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
    model.restore(from_checkpoint(cp, options.resume));
    const io::CheckpointReader in{cp, options.resume};
    const auto& d = in.integers("driver_counts");
    const auto& r = in.reals("driver_times");
    const auto& imp = in.reals("driver_impulse");
    if (d.size() != 3 || r.size() != 6 || imp.size() != impulse.size())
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
    impulse_time = r[5];
    impulse = imp;
    loads_now(load_prev); // the restored state's loads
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

  // VTK: the tetrahedra at their current positions, with body and material
  // ids, displacement and velocity (mesh::Mesh of the initial positions).
  std::vector<std::int32_t> offsets = {0}, cells,
                            cell_body(model.tet_body().begin(), model.tet_body().end());
  for (std::size_t t = 0; t < model.tets().size() / 4; ++t) {
    for (int k = 0; k < 4; ++k) cells.push_back(model.tets()[4 * t + k]);
    offsets.push_back(static_cast<std::int32_t>(cells.size()));
  }
  std::vector<std::int32_t> body_material;
  for (std::int32_t b = 0; b < model.num_bodies(); ++b) body_material.push_back(model.material(b));
  std::vector<std::string> names;
  for (const auto& [n, m] : s.dem3d->materials) names.push_back(n);
  const mesh::Mesh vtk_mesh(
      3, mesh::CellType::tet4, std::vector<double>(model.nodes().begin(), model.nodes().end()),
      graph::AdjacencyList<std::int32_t>(cells, offsets), cell_body, body_material, names);
  std::filesystem::create_directories(result.dir / "vtk");
  io::PvdSeries series = resume ? io::PvdSeries::resume(result.dir / "rubble.pvd", frames_written)
                                : io::PvdSeries(result.dir / "rubble.pvd");
  // The planes and plates as polygons of their own series (planes.pvd):
  // plates by their outline and hole, infinite planes as squares reaching
  // past the blocks' initial box by half its largest extent.
  std::optional<io::PvdSeries> plane_series;
  dem3d::Vec3 box_centre{};
  double box_half = 1;
  if (model.num_planes() > 0) {
    plane_series = resume ? io::PvdSeries::resume(result.dir / "planes.pvd", frames_written)
                          : io::PvdSeries(result.dir / "planes.pvd");
    double lo[3] = {1e300, 1e300, 1e300}, hi[3] = {-1e300, -1e300, -1e300};
    for (std::size_t i = 0; i < model.nodes().size(); ++i) {
      lo[i % 3] = std::min(lo[i % 3], model.nodes()[i]);
      hi[i % 3] = std::max(hi[i % 3], model.nodes()[i]);
    }
    double ext = 0;
    for (int d = 0; d < 3; ++d) {
      box_centre[d] = 0.5 * (lo[d] + hi[d]);
      ext = std::max(ext, hi[d] - lo[d]);
    }
    box_half = ext > 0 ? ext : 1.0;
  }
  std::vector<double> outline, hole, plane_points;
  std::vector<std::int64_t> plane_offsets;
  std::vector<std::pair<std::string, std::vector<std::int32_t>>> plane_ints = {{"plane_id", {}},
                                                                               {"hole", {}}};
  auto plane_frame = [&] {
    plane_points.clear();
    plane_offsets.assign(1, 0);
    plane_ints[0].second.clear();
    plane_ints[1].second.clear();
    for (std::int32_t p = 0; p < model.num_planes(); ++p) {
      model.plane_outline(p, box_centre, box_half, outline, hole);
      for (const auto* poly : {&outline, &hole}) {
        if (poly->empty()) continue;
        plane_points.insert(plane_points.end(), poly->begin(), poly->end());
        plane_offsets.push_back(static_cast<std::int64_t>(plane_points.size() / 3));
        plane_ints[0].second.push_back(p);
        plane_ints[1].second.push_back(poly == &hole ? 1 : 0);
      }
    }
    const std::string name = cat("vtk/planes_", frames_written, ".vtu");
    io::write_polygons_vtu(result.dir / name, plane_points, plane_offsets, plane_ints);
    plane_series->add(model.time(), name);
  };
  std::vector<double> node_velocity(model.nodes().size());
  std::vector<double> body_ratio, cell_ratio(model.tet_body().size()),
      cell_displacement(3 * model.tet_body().size());
  auto frame = [&] {
    if (plane_series) plane_frame();
    for (std::int32_t b = 0; b < model.num_bodies(); ++b) {
      const auto c = model.centre(b), v = model.velocity(b), w = model.omega(b);
      for (std::int32_t n = model.node_begin(b); n < model.node_end(b); ++n) {
        const double* x = &model.nodes()[3 * static_cast<std::size_t>(n)];
        const double r[3] = {x[0] - c[0], x[1] - c[1], x[2] - c[2]};
        double* u = &node_velocity[3 * static_cast<std::size_t>(n)];
        u[0] = v[0] + w[1] * r[2] - w[2] * r[1];
        u[1] = v[1] + w[2] * r[0] - w[0] * r[2];
        u[2] = v[2] + w[0] * r[1] - w[1] * r[0];
      }
    }
    const std::string name = cat("vtk/state_", frames_written, ".vtu");
    if (has_indentor) {
      // Each block's displacement since the test started and its ratio R
      // to the indentor's (Fig. 4.4), on the block's tetrahedra.
      gauge.displacement_ratio(model, body_ratio);
      const auto& c0 = gauge.test_centres();
      const auto tb = model.tet_body();
      for (std::size_t t = 0; t < tb.size(); ++t) {
        const std::int32_t b = tb[t];
        const auto c = model.centre(b);
        cell_ratio[t] = body_ratio[b];
        for (int d = 0; d < 3; ++d)
          cell_displacement[3 * t + d] = c[d] - c0[3 * static_cast<std::size_t>(b) + d];
      }
      const io::Field fields[] = {{"R [-]", 1, cell_ratio},
                                  {"test_displacement [m]", 3, cell_displacement}};
      io::write_vtu(result.dir / name, vtk_mesh, model.nodes(), node_velocity, {}, fields);
    } else {
      io::write_vtu(result.dir / name, vtk_mesh, model.nodes(), node_velocity);
    }
    series.add(model.time(), name);
    ++frames_written;
  };
  auto record = [&] {
    e = model.energies();
    cols.fill(row);
    history.record(row);
    ++rows_written;
    std::fill(impulse.begin(), impulse.end(), 0.0);
    impulse_time = 0;
  };
  auto checkpoint = [&](const std::string& file, const std::string& status) {
    io::Checkpoint c = to_checkpoint(model.snapshot());
    c.strings["run_id"] = run_id;
    c.strings["scene"] = s.resolved_toml;
    c.strings["status"] = status;
    c.integers["driver_counts"] = {rows_written, frames_written, test_start};
    c.reals["driver_times"] = {rec_sched.next, frame_sched.next, cp_sched.next, t_offset,
                               phase,          impulse_time};
    c.reals["driver_impulse"] = impulse;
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
      if (!impulse.empty()) {
        loads_now(load_cur);
        for (std::size_t i = 0; i < impulse.size(); ++i)
          impulse[i] += 0.5 * (load_prev[i] + load_cur[i]) * h;
        impulse_time += h;
        load_prev.swap(load_cur);
      }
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
