#include "rubble/continuum/run.h"

#include "rubble/common/build_info.h"
#include "rubble/common/error.h"
#include "rubble/common/format.h"
#include "rubble/continuum/model.h"
#include "rubble/io/fs.h"
#include "rubble/io/history.h"
#include "rubble/io/json.h"
#include "rubble/io/run_dir.h"
#include "rubble/io/vtk.h"
#include "rubble/mesh/gmsh_io.h"
#include "rubble/scene/reader.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <map>
#include <numbers>
#include <ostream>
#include <sstream>

namespace rubble::continuum {
namespace {

using scene::Range;
constexpr double deg = std::numbers::pi / 180;

std::filesystem::path resolve_path(const std::string& p, const std::filesystem::path& base) {
  std::filesystem::path path(p);
  return path.is_absolute() ? path : base / path;
}

} // namespace

bool is_continuum_scene(const std::string& text, const std::string& source) {
  const toml::table root = scene::parse_toml(text, source);
  return root.contains("continuum");
}

Scene parse_scene(const std::string& text, const std::string& source,
                  const std::filesystem::path& base_dir,
                  const std::vector<std::string>& overrides) {
  toml::table root = scene::parse_toml(text, source);
  for (const auto& o : overrides) scene::apply_override(root, o);
  Scene s;
  s.source = source;
  toml::table resolved;
  scene::Reader top(root, resolved, "", source);
  {
    auto r = top.table("scene");
    const std::string stem = std::filesystem::path(source).stem().string();
    s.name = r.file_name("name", stem.empty() ? std::string("continuum") : stem);
    s.description = r.string("description", std::string());
    r.finish();
  }
  {
    auto r = top.table("mesh");
    const std::string file = r.string("file", std::nullopt);
    s.mesh_file = resolve_path(file, base_dir);
    if (const auto problem = io::input_file_problem(s.mesh_file, ""); !problem.empty())
      throw InputError(cat(r.where("file"), " = '", s.mesh_file.string(), "': ", problem));
    const auto ext = s.mesh_file.extension();
    if (ext != ".msh" && ext != ".geo")
      throw InputError(cat(r.where("file"), ": expected a .msh mesh or a .geo script, got '",
                           s.mesh_file.filename().string(), "'"));
    s.element_size = r.number("element_size", 0.0, Range::non_negative(), "m");
    s.order = static_cast<int>(r.integer("order", 2, 1, 2));
    r.finish();
  }
  {
    auto r = top.table("materials");
    for (const auto& name : r.keys()) {
      auto m = r.table(name);
      MaterialSpec spec;
      auto& mc = spec.model;
      mc.young = m.number("young", std::nullopt, Range::positive(), "Pa");
      mc.poisson = m.number("poisson", 0.3, {-1, 0.5, true, true}, "-");
      mc.cohesion = m.number("cohesion", std::nullopt, Range::non_negative(), "Pa");
      mc.friction_angle =
          m.number("friction_angle", std::nullopt, {0, 90, false, true}, "deg") * deg;
      mc.dilation_angle = m.number("dilation_angle", 0.0, {0, 90, false, true}, "deg") * deg;
      if (mc.dilation_angle > mc.friction_angle)
        throw InputError(
            cat(m.where("dilation_angle"), ": must not exceed friction_angle (psi <= phi)"));
      if (m.has("tension_cutoff"))
        mc.tension_cutoff = m.number("tension_cutoff", std::nullopt, Range::non_negative(), "Pa");
      if (mc.cohesion == 0 && mc.friction_angle == 0)
        throw InputError(
            cat(m.where("cohesion"), ": cohesion = 0 with friction_angle = 0 leaves no strength"));
      spec.density = m.number("density", 0.0, {0, 1e5, false, false}, "kg/m^3");
      spec.porosity = m.number("porosity", 0.0, {0, 1, false, true}, "-");
      m.finish();
      s.materials.emplace_back(name, spec);
    }
    if (s.materials.empty())
      throw InputError(cat(source, ": no [materials.NAME] table: every block:NAME of the mesh "
                                   "needs one"));
  }
  {
    auto r = top.table("boundaries");
    for (const auto& name : r.keys()) {
      auto b = r.table(name);
      BoundarySpec spec;
      spec.name = name;
      spec.where = b.where("type");
      spec.type = b.string("type", std::nullopt);
      if (spec.type == "displacement") {
        const auto d = b.vector("displacement", 2, "m");
        spec.displacement[0] = d[0], spec.displacement[1] = d[1];
        if (d[0] == 0 && d[1] == 0)
          throw InputError(
              cat(b.where("displacement"), ": is zero; use type = \"fixed\" for a fixed boundary"));
        spec.smooth = b.boolean("smooth", false);
        if (spec.smooth && d[0] != 0 && d[1] != 0)
          throw InputError(cat(b.where("smooth"), ": a smooth boundary prescribes one component: "
                                                  "the displacement must be along x or y"));
        if (b.has("friction")) {
          spec.friction = b.number("friction", std::nullopt, Range::non_negative(), "-");
          if (spec.smooth)
            throw InputError(cat(b.where("friction"), ": a smooth boundary has no friction; "
                                                      "remove one of smooth and friction"));
          if (d[0] != 0 && d[1] != 0)
            throw InputError(cat(b.where("friction"),
                                 ": a frictional boundary prescribes the normal component only: "
                                 "the displacement must be along x or y"));
          spec.friction_stiffness =
              b.number("friction_stiffness", 0.0, Range::non_negative(), "Pa/m");
        } else if (b.has("friction_stiffness")) {
          throw InputError(cat(b.where("friction_stiffness"), ": only with friction"));
        }
      } else if (spec.type == "traction") {
        const auto t = b.vector("traction", 2, "Pa");
        spec.traction[0] = t[0], spec.traction[1] = t[1];
      } else if (spec.type != "fixed" && spec.type != "roller_x" && spec.type != "roller_y") {
        throw InputError(cat(b.where("type"),
                             ": must be \"fixed\", \"roller_x\", \"roller_y\", "
                             "\"displacement\" or \"traction\", not \"",
                             spec.type, "\""));
      }
      b.finish();
      s.boundaries.push_back(spec);
    }
  }
  {
    auto r = top.table("continuum");
    s.body_force = r.string("body_force", std::string("none"));
    if (s.body_force != "none" && s.body_force != "self_weight" && s.body_force != "buoyant_rubble")
      throw InputError(cat(r.where("body_force"),
                           ": must be \"none\", \"self_weight\" or \"buoyant_rubble\", not \"",
                           s.body_force, "\""));
    s.analysis = r.string("analysis", std::string("plane_strain"));
    if (s.analysis != "plane_strain" && s.analysis != "axisymmetric")
      throw InputError(cat(r.where("analysis"),
                           ": must be \"plane_strain\" or \"axisymmetric\", not \"", s.analysis,
                           "\""));
    s.gravity = r.number("gravity", 9.81, Range::non_negative(), "m/s^2");
    s.water_density = r.number("water_density", 1010.0, Range::open_closed(0, 1e5), "kg/m^3");
    s.load_steps = static_cast<int>(r.integer("load_steps", 5, 1, 1000000));
    s.steps = static_cast<int>(r.integer("steps", 20, 1, 1000000));
    s.tolerance = r.number("tolerance", 1e-8, {0, 1e-2, true, false}, "-");
    s.max_iterations = static_cast<int>(r.integer("max_iterations", 25, 1, 1000));
    s.max_cuts = static_cast<int>(r.integer("max_cuts", 12, 0, 50));
    s.extrapolate = r.boolean("extrapolate", true);
    std::vector<std::string> moving;
    for (const auto& b : s.boundaries)
      if (b.type == "displacement") moving.push_back(b.name);
    s.indentor = r.string("indentor", moving.size() == 1 ? moving[0] : std::string());
    if (!s.indentor.empty() && std::find(moving.begin(), moving.end(), s.indentor) == moving.end())
      throw InputError(cat(r.where("indentor"), ": '", s.indentor,
                           "' is not a boundary with type = \"displacement\""));
    if (s.indentor.empty() && moving.size() > 1)
      throw InputError(cat(r.where("indentor"),
                           ": several displacement boundaries: name the one recorded as u_I, F_I"));
    s.rubble_thickness = r.number("rubble_thickness", 0.0, Range::non_negative(), "m");
    s.indentor_width = r.number("indentor_width", 0.0, Range::non_negative(), "m");
    if (s.body_force != "none")
      for (const auto& [name, m] : s.materials)
        if (m.density <= 0)
          throw InputError(cat(source, ": key 'materials.", name, ".density': must be > 0 for ",
                               "continuum.body_force = \"", s.body_force, "\""));
    r.finish();
  }
  {
    auto r = top.table("output");
    s.output_dir =
        resolve_path(r.string("dir", cat("runs/", s.name)), std::filesystem::current_path());
    s.vtk = r.boolean("vtk", true);
    s.vtk_every = static_cast<int>(r.integer("vtk_every", 1, 1, 1000000));
    r.finish();
  }
  top.finish();
  std::ostringstream out;
  out << "# Effective continuum scene (defaults filled in), from " << source << "\n"
      << resolved << "\n";
  s.resolved_toml = out.str();
  return s;
}

Scene load_scene(const std::filesystem::path& file, const std::vector<std::string>& overrides) {
  return parse_scene(scene::read_input_file(file, "scene"), file.string(), file.parent_path(),
                     overrides);
}

RunResult run(const Scene& s, bool quiet, std::ostream& log, bool overwrite) {
  using clock = std::chrono::steady_clock;
  const auto wall0 = clock::now();
  RunResult result;
  result.dir = s.output_dir;

  // The mesh is read (or meshed into a scratch directory) before the run
  // directory is touched; the directory is then locked, and one holding
  // another run's outputs is refused unless `overwrite` (docs/runs.md).
  const io::ScratchDirectory stage;
  mesh::Mesh mesh;
  if (s.mesh_file.extension() == ".geo") {
    mesh::GeoOptions opts;
    opts.element_size = s.element_size;
    opts.order = s.order;
    mesh = mesh::mesh_geo(s.mesh_file, opts, stage.dir() / "mesh.msh");
  } else {
    mesh = mesh::read_gmsh(s.mesh_file);
  }
  io::RunDirectory rundir(result.dir, overwrite ? io::RunDirMode::overwrite : io::RunDirMode::fresh,
                          log);
  std::vector<std::string> outputs = io::run_outputs();
  for (const auto& name : stage.copy_into(result.dir))
    if (std::find(outputs.begin(), outputs.end(), name) == outputs.end()) outputs.push_back(name);
  rundir.write_manifest(io::new_run_id(), outputs);
  io::write_file_atomic(result.dir / "scene.toml", s.resolved_toml);

  // Materials by mesh material id, and their body forces.
  std::vector<MohrCoulomb> mats;
  std::vector<std::array<double, 2>> body;
  for (const auto& name : mesh.material_names()) {
    auto it = std::find_if(s.materials.begin(), s.materials.end(),
                           [&](const auto& m) { return m.first == name; });
    if (it == s.materials.end())
      throw InputError(cat(s.source, ": the mesh ", s.mesh_file.string(), " has block:", name,
                           " but the scene has no [materials.", name, "]"));
    mats.push_back(it->second.model);
    const auto& m = it->second;
    double by = 0;
    if (s.body_force == "self_weight") by = -m.density * s.gravity;
    if (s.body_force == "buoyant_rubble")
      by = (1 - m.porosity) * (s.water_density - m.density) * s.gravity;
    body.push_back({0.0, by});
  }
  for (const auto& [name, m] : s.materials)
    if (std::find(mesh.material_names().begin(), mesh.material_names().end(), name) ==
        mesh.material_names().end())
      throw InputError(cat(s.source, ": key 'materials.", name, "': the mesh ",
                           s.mesh_file.string(), " has no block:", name));
  std::vector<BoundaryCondition> bcs;
  int indentor = -1;
  double push[2] = {0, 0}, push_len = 0;
  for (const auto& b : s.boundaries) {
    if (!mesh.find_boundary(b.name))
      throw InputError(cat(b.where, ": the mesh ", s.mesh_file.string(),
                           " has no boundary group boundary:", b.name));
    BoundaryCondition bc;
    bc.group = b.name;
    if (b.type == "fixed") bc.fix_x = bc.fix_y = true;
    if (b.type == "roller_x") bc.fix_x = true;
    if (b.type == "roller_y") bc.fix_y = true;
    if (b.type == "displacement") {
      bc.ux = b.displacement[0], bc.uy = b.displacement[1];
      const bool one = b.smooth || b.friction >= 0; // only the normal component
      bc.fix_x = !one || bc.ux != 0;
      bc.fix_y = !one || bc.uy != 0;
      bc.friction = b.friction;
      bc.friction_stiffness = b.friction_stiffness;
    }
    if (b.type == "traction") bc.tx = b.traction[0], bc.ty = b.traction[1];
    if (b.name == s.indentor) {
      indentor = static_cast<int>(bcs.size());
      push_len = std::hypot(b.displacement[0], b.displacement[1]);
      push[0] = b.displacement[0] / push_len, push[1] = b.displacement[1] / push_len;
    }
    bcs.push_back(bc);
  }
  const bool axi = s.analysis == "axisymmetric";
  Model model(mesh, mats, body, bcs, axi);
  // Forces: per metre in plane strain; per radian in the model in
  // axisymmetry, reported for the whole ring (x 2 pi) in N.
  const double ring = axi ? 2 * std::numbers::pi : 1.0;
  const std::string force_unit = axi ? "N" : "N/m";
  const bool has_body =
      (s.body_force != "none" && s.gravity > 0) ||
      std::any_of(bcs.begin(), bcs.end(), [](auto& b) { return b.tx != 0 || b.ty != 0; });
  const bool has_disp = std::any_of(bcs.begin(), bcs.end(), [](auto& b) { return b.moving(); });

  if (!quiet)
    log << "continuum scene " << s.name << " (" << s.analysis << "): " << model.num_cells() << " "
        << mesh::to_string(mesh.cell_type()) << " cells (" << model.gauss_points()
        << " Gauss points each), " << model.num_nodes() << " nodes, " << model.num_dofs()
        << " dofs\n";

  std::vector<std::string> columns = {"step [-]",
                                      "stage [-]",
                                      "lambda_load [-]",
                                      "lambda [-]",
                                      "u_I [m]",
                                      cat("F_I [", force_unit, "]"),
                                      "newton_iterations [-]",
                                      "residual [-]",
                                      "plastic_points [-]",
                                      "eqps_max [-]"};
  // For `rubble analyze` (the columns of the discrete punch-through runs):
  // the potential energy of the body force, and A_plug, the ice area
  // ((1 - porosity) x cell area) of the cells whose mean displacement along
  // the push exceeds u_I / 2 (plane strain).
  const bool plug_column = indentor >= 0 && !axi;
  if (has_body && s.body_force != "none")
    columns.push_back(
        cat(s.body_force == "buoyant_rubble" ? "E_buoy [" : "E_grav [", axi ? "J" : "J/m", "]"));
  if (plug_column) columns.push_back("A_plug [m^2/m]");
  std::vector<double> cell_solid; // (1 - porosity) x area, per cell
  if (plug_column) {
    for (std::int32_t c = 0; c < model.num_cells(); ++c) {
      const auto& name = mesh.material_names()[mesh.body_material()[mesh.cell_body()[c]]];
      double n = 0;
      for (const auto& [mname, m] : s.materials)
        if (mname == name) n = m.porosity;
      cell_solid.push_back((1 - n) * model.cell_measure(c));
    }
  }
  for (const auto& b : bcs) {
    columns.push_back(cat("F_", b.group, axi ? "_r [" : "_x [", force_unit, "]"));
    columns.push_back(cat("F_", b.group, axi ? "_z [" : "_y [", force_unit, "]"));
  }
  io::HistoryWriter history(result.dir / "history", columns, {0, s.name});
  std::unique_ptr<io::PvdSeries> pvd;
  if (s.vtk) {
    io::ensure_directory(result.dir / "vtk");
    pvd = std::make_unique<io::PvdSeries>(result.dir / "rubble.pvd");
  }

  const int ngp = model.gauss_points();
  const auto nmesh = mesh.num_nodes();
  int frame = 0;
  auto write_frame = [&](double t) {
    if (!pvd) return;
    std::vector<double> x3(3 * static_cast<std::size_t>(nmesh)), v3(x3.size(), 0.0);
    const auto& u = model.u();
    const auto& map = model.node_map();
    for (std::int32_t i = 0; i < nmesh; ++i) {
      x3[3 * i] = mesh.x()[3 * i] + u[2 * map[i]];
      x3[3 * i + 1] = mesh.x()[3 * i + 1] + u[2 * map[i] + 1];
      x3[3 * i + 2] = mesh.x()[3 * i + 2];
    }
    const auto nc = static_cast<std::size_t>(model.num_cells());
    std::vector<double> comp[7];
    for (auto& c : comp) c.assign(nc, 0.0);
    const auto& st = model.stress();
    const auto& h = model.history();
    const auto& ys = model.yield_state();
    for (std::size_t c = 0; c < nc; ++c) {
      int count[5] = {0, 0, 0, 0, 0};
      for (int g = 0; g < ngp; ++g) {
        const std::size_t gp = c * ngp + g;
        for (int k = 0; k < 4; ++k) comp[k][c] += st[4 * gp + k] / ngp;
        comp[4][c] += h[gp].eqps / ngp;
        ++count[ys[gp]];
      }
      // The cell's yield state: the one most of its points are in (ties:
      // the higher code).
      int best = 0;
      for (int k = 1; k < 5; ++k)
        if (count[k] >= count[best]) best = count[k] > 0 ? k : best;
      comp[5][c] = best;
      const std::array<double, 4> sc = {comp[0][c], comp[1][c], comp[2][c], comp[3][c]};
      const auto p = principal(sc);
      comp[6][c] = std::sqrt(0.5 * ((p[0] - p[1]) * (p[0] - p[1]) + (p[1] - p[2]) * (p[1] - p[2]) +
                                    (p[2] - p[0]) * (p[2] - p[0])));
    }
    const io::Field cell_fields[] = {{"sigma_xx [Pa]", 1, comp[0]}, {"sigma_yy [Pa]", 1, comp[1]},
                                     {"sigma_xy [Pa]", 1, comp[2]}, {"sigma_zz [Pa]", 1, comp[3]},
                                     {"eqps [-]", 1, comp[4]},      {"yield_state [-]", 1, comp[5]},
                                     {"von_mises [Pa]", 1, comp[6]}};
    const std::string digits = std::to_string(frame);
    const std::string name =
        cat("vtk/state_", std::string(6 - std::min<std::size_t>(6, digits.size()), '0'), digits,
            ".vtu");
    io::write_vtu(result.dir / name, mesh, x3, v3, {}, cell_fields);
    pvd->add(t, name);
    ++frame;
  };

  int step = 0;
  double assembly_s = 0, solve_s = 0;
  int max_iter_seen = 0;
  auto record = [&](int stage, const NewtonResult& nr) {
    int plastic = 0;
    double eqps_max = 0;
    for (std::size_t gp = 0; gp < model.yield_state().size(); ++gp) {
      plastic += model.yield_state()[gp] != 0;
      eqps_max = std::max(eqps_max, model.history()[gp].eqps);
    }
    double u_i = 0, f_i = 0;
    if (indentor >= 0) {
      u_i = model.lambda_disp() * push_len;
      const auto r = model.reaction(static_cast<std::size_t>(indentor));
      f_i = ring * (r[0] * push[0] + r[1] * push[1]);
      if (f_i > result.peak_force || step == 0) {
        result.peak_force = f_i;
        result.peak_displacement = u_i;
      }
      result.final_force = f_i;
    }
    std::vector<double> row = {static_cast<double>(step),
                               static_cast<double>(stage),
                               model.lambda_body(),
                               model.lambda_disp(),
                               u_i,
                               f_i,
                               static_cast<double>(nr.iterations),
                               nr.residual,
                               static_cast<double>(plastic),
                               eqps_max};
    if (has_body && s.body_force != "none") row.push_back(ring * model.body_force_potential());
    if (plug_column) {
      double plug = 0;
      const auto& u = model.u();
      const auto& map = model.node_map();
      for (std::int32_t c = 0; c < model.num_cells(); ++c) {
        const auto nodes = mesh.cells().links(c);
        double ud = 0;
        for (const auto node : nodes)
          ud += u[2 * map[node]] * push[0] + u[2 * map[node] + 1] * push[1];
        ud /= static_cast<double>(nodes.size());
        if (u_i > 0 && ud > 0.5 * u_i) plug += cell_solid[c];
      }
      row.push_back(plug);
    }
    for (std::size_t b = 0; b < bcs.size(); ++b) {
      const auto r = model.reaction(b);
      row.push_back(ring * r[0]);
      row.push_back(ring * r[1]);
    }
    history.record(row);
    if (!quiet)
      log << "step " << step << (stage == 0 ? " (loads)" : "") << "  lambda_load "
          << fmt_g(model.lambda_body(), 4) << "  lambda " << fmt_g(model.lambda_disp(), 4)
          << (indentor >= 0
                  ? cat("  u_I ", fmt_g(u_i, 4), " m  F_I ", fmt_g(f_i, 6), " ", force_unit)
                  : std::string())
          << "  Newton " << nr.iterations << " (residual " << fmt_g(nr.residual, 2)
          << (nr.reason.empty() ? std::string() : cat(", ", nr.reason)) << ")  " << plastic
          << " plastic points" << std::endl;
  };

  NewtonOptions nopt{s.tolerance, s.max_iterations};
  nopt.extrapolate = s.extrapolate;
  std::string failure;
  auto write_summary = [&](const std::string& status) {
    const double wall = std::chrono::duration<double>(clock::now() - wall0).count();
    io::Json summary = io::Json::object({
        {"status", status},
        {"scene", s.name},
        {"rubble_version", RUBBLE_VERSION},
        {"rubble_commit", build_commit()},
        {"model", cat("continuum: ", axi ? "axisymmetric" : "plane strain",
                      ", Mohr-Coulomb (perfect plasticity), Newton (PETSc SNES newtonls, halving "
                      "line search)")},
        {"element", std::string(mesh::to_string(mesh.cell_type()))},
        {"gauss_points", ngp},
        {"cells", model.num_cells()},
        {"nodes", model.num_nodes()},
        {"dofs", model.num_dofs()},
        {"steps", result.steps},
        {"step_cuts", result.cuts},
        {"newton_iterations", result.newton_iterations},
        {"newton_iterations_max", max_iter_seen},
        {"lambda_load [-]", model.lambda_body()},
        {"lambda [-]", model.lambda_disp()},
        {"analysis", s.analysis},
        {cat("F_I_max [", force_unit, "]"), result.peak_force},
        {"u_I_at_F_I_max [m]", result.peak_displacement},
        {cat("F_I_end [", force_unit, "]"), result.final_force},
        {"assembly_time [s]", assembly_s},
        {"solve_time [s]", solve_s},
        {"wall_time [s]", wall},
    });
    if (!failure.empty()) summary["error"] = failure;
    if (indentor >= 0) {
      // What `rubble analyze` reads for Eq. 2.1 (docs/output.md): the
      // prescribed boundary displaces no water of its own (section_width 0).
      double rho = 0, porosity = -1;
      if (!s.materials.empty()) {
        rho = s.materials.front().second.density;
        porosity = s.materials.front().second.porosity;
      }
      summary["indentor"] = io::Json::object({
          {"name", s.indentor},
          {"width [m]", s.indentor_width},
          {"section_width [m]", 0.0},
          {"rubble_thickness [m]", s.rubble_thickness},
          {"rubble_density [kg/m^3]", rho},
          {"water_density [kg/m^3]", s.body_force == "buoyant_rubble" ? s.water_density : 0.0},
          {"gravity [m/s^2]", s.gravity},
      });
      summary["keel"] = io::Json::object({{"porosity [-]", porosity}});
    }
    io::write_json(result.dir / "summary.json", summary);
  };

  NewtonResult initial;
  initial.converged = true;
  record(0, initial);
  write_frame(0);
  // Stage 0: the loads (body force, tractions) in load_steps; stage 1: the prescribed
  // displacements in `steps`. A step that does not converge is halved, up to
  // max_cuts times in a row; after a converged step the step grows back
  // (doubling) towards the nominal one.
  for (int stage = 0; stage < 2; ++stage) {
    if (stage == 0 && !has_body) continue;
    if (stage == 1 && !has_disp) continue;
    const double nominal = 1.0 / (stage == 0 ? s.load_steps : s.steps);
    double lam = 0, dlam = nominal;
    int cuts_in_row = 0;
    while (lam < 1 - 1e-12) {
      dlam = std::min(dlam, 1 - lam);
      const double target = lam + dlam;
      const double lb = stage == 0 ? target : (has_body ? 1.0 : 0.0);
      const double ld = stage == 0 ? 0.0 : target;
      const NewtonResult nr = model.solve(lb, ld, nopt);
      assembly_s += nr.assembly_s;
      solve_s += nr.solve_s;
      result.newton_iterations += nr.iterations;
      if (!nr.converged) {
        ++result.cuts;
        if (++cuts_in_row > s.max_cuts) {
          failure =
              cat("step ", step + 1, " (", stage == 0 ? "load" : "displacement", " load factor ",
                  fmt_g(target, 8), "): ", nr.failure, " after ", s.max_cuts, " step cuts");
          write_frame(step);
          write_summary("failed");
          throw RunError(cat(s.source, ": ", failure));
        }
        if (!quiet)
          log << "  step to load factor " << fmt_g(target, 6) << ": " << nr.failure
              << "; cutting the step" << std::endl;
        dlam *= 0.5;
        continue;
      }
      max_iter_seen = std::max(max_iter_seen, nr.iterations);
      lam = target;
      ++step;
      ++result.steps;
      record(stage, nr);
      if (step % s.vtk_every == 0) write_frame(step);
      if (cuts_in_row == 0) dlam = std::min(nominal, 2 * dlam);
      cuts_in_row = 0;
    }
  }
  if (frame == 0 || step % s.vtk_every != 0) write_frame(step);
  write_summary("complete");
  return result;
}

} // namespace rubble::continuum
