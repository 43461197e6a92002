#include "rubble/scene/Scene.h"

#include "rubble/common/format.h"
#include "rubble/io/fs.h"
#include "rubble/mesh/builtin.h"
#include "rubble/scene/reader.h"
#include "rubble/scene/scene3d_read.h"

#include <cmath>
#include <fstream>
#include <sstream>

namespace rubble::scene {

// Applies "a.b.c=value" to the table, creating sub-tables as needed. The
// value is TOML; a bare word that is not TOML is taken as a string. The
// parsed node keeps "--set a.b.c" as its source, so messages name it.
void apply_override(toml::table& root, const std::string& text) {
  const auto eq = text.find('=');
  if (eq == std::string::npos || eq == 0)
    throw InputError(cat("--set ", text, ": expected key=value"));
  const std::string key = text.substr(0, eq), value = text.substr(eq + 1);
  const std::string origin = cat("--set ", key);
  toml::table parsed;
  try {
    parsed = toml::parse("v = " + value, origin);
  } catch (const toml::parse_error&) {
    std::string quoted = "\"";
    for (char c : value) {
      if (c == '"' || c == '\\') quoted += '\\';
      quoted += c;
    }
    quoted += '"';
    try {
      parsed = toml::parse("v = " + quoted, origin);
    } catch (const toml::parse_error& e) {
      throw InputError(cat(origin, ": cannot read the value '", value, "': ", e.description()));
    }
  }
  toml::table* t = &root;
  std::size_t start = 0;
  while (true) {
    const auto dot = key.find('.', start);
    const std::string part =
        key.substr(start, dot == std::string::npos ? std::string::npos : dot - start);
    if (part.empty()) throw InputError(cat("--set ", text, ": empty key component"));
    if (dot == std::string::npos) {
      parsed["v"].visit([&](auto&& node) { t->insert_or_assign(part, std::move(node)); });
      return;
    }
    auto [it, inserted] = t->insert(part, toml::table{});
    (void)inserted;
    if (!it->second.is_table())
      throw InputError(cat("--set ", text, ": '", key.substr(0, dot), "' is not a table"));
    t = it->second.as_table();
    start = dot + 1;
  }
}

namespace {

// mesh.numbering: how nodes and cells are numbered (scene::build_mesh).
std::string read_numbering(Reader& r) {
  std::string v = r.string("numbering", std::string("auto"));
  if (v != "auto" && v != "hilbert" && v != "input")
    throw InputError(cat(r.where("numbering"),
                         ": expected \"auto\", \"hilbert\" or \"input\", got \"", v, "\""));
  return v;
}

std::filesystem::path resolve_path(const std::string& p, const std::filesystem::path& base) {
  std::filesystem::path path(p);
  return path.is_absolute() ? path : base / path;
}

// mesh.file and its meshing keys (a .msh mesh or a .geo script, builtin or
// a file), shared by 2D and 3D scenes.
void read_mesh_file(Reader& r, MeshSpec& m, const std::filesystem::path& base_dir) {
  const std::string file = r.string("file", std::nullopt);
  if (file.rfind("builtin:", 0) == 0) {
    m.builtin = true;
    m.file = file.substr(8);
    if (!mesh::builtin_geo(m.file.string()))
      throw InputError(cat(r.where("file"), ": no builtin geometry '", m.file.string(),
                           "' (builtin: ", mesh::builtin_geo_names(), ")"));
  } else {
    m.file = resolve_path(file, base_dir);
    if (const auto problem = io::input_file_problem(m.file, ""); !problem.empty())
      throw InputError(cat(r.where("file"), " = '", m.file.string(), "': ", problem));
    // The effective scene names the file absolutely: the run directory's
    // scene.toml reruns from anywhere.
    r.resolve("file", std::filesystem::absolute(m.file).lexically_normal().string());
  }
  const auto ext = m.file.extension();
  if (ext != ".msh" && ext != ".geo")
    throw InputError(cat(r.where("file"), ": expected a .msh mesh or a .geo script, got '",
                         m.file.filename().string(), "'"));
  m.element_size = r.number("element_size", 0.0, Range::non_negative(), "m");
  m.order = static_cast<int>(r.integer("order", 1, 1, 2));
  m.bond_tolerance = r.number("bond_tolerance", 1e-6, Range::non_negative(), "m");
  m.numbering = read_numbering(r);
}

} // namespace

double IndentorSpec::speed() const {
  return std::hypot(velocity[0], velocity[1]);
}

namespace {

// Merges `over` into `into`: tables key by key, other values replaced.
void merge_tables(toml::table& into, const toml::table& over) {
  for (const auto& [key, node] : over) {
    if (const toml::table* t = node.as_table()) {
      if (toml::node* old = into.get(key); old && old->is_table()) {
        merge_tables(*old->as_table(), *t);
        continue;
      }
    }
    into.insert_or_assign(key, node);
  }
}

// scene.base: the scene is its base file's tables with this file's keys
// over them (bases may have bases, up to 8 deep). The base's scene.name is
// not inherited.
toml::table with_base(toml::table root, const std::string& source,
                      const std::filesystem::path& base_dir, int depth) {
  toml::table* sc = root["scene"].as_table();
  const toml::node* b = sc ? sc->get("base") : nullptr;
  if (!b) return root;
  const auto* name = b->as_string();
  if (!name) throw InputError(cat(source, ": key 'scene.base' must be a string (a scene file)"));
  if (depth >= 8)
    throw InputError(cat(source, ": key 'scene.base': more than 8 bases in a chain (a cycle?)"));
  std::filesystem::path file = name->get();
  if (file.is_relative()) file = base_dir / file;
  toml::table base = with_base(parse_toml(read_input_file(file, "scene.base"), file.string()),
                               file.string(), file.parent_path(), depth + 1);
  if (toml::table* bs = base["scene"].as_table()) bs->erase("name");
  sc->erase("base");
  merge_tables(base, root);
  return base;
}

} // namespace

Scene parse_scene(const std::string& text, const std::string& source,
                  const std::filesystem::path& base_dir,
                  const std::vector<std::string>& overrides) {
  // The overrides apply to this file's keys (scene.base among them), which
  // apply over its base's.
  toml::table root = parse_toml(text, source);
  for (const auto& o : overrides) apply_override(root, o);
  root = with_base(std::move(root), source, base_dir, 0);

  Scene s;
  s.source = source;
  toml::table resolved;
  Reader top(root, resolved, "", source);

  {
    Reader r = top.table("scene");
    const std::string stem = std::filesystem::path(source).stem().string();
    s.name = r.file_name("name", stem.empty() || stem[0] == '<' ? std::string("default") : stem);
    s.description = r.string("description", std::string());
    s.seed = static_cast<std::uint64_t>(r.integer("seed", 1, 0, INT64_MAX));
    s.dimension = static_cast<int>(r.integer("dimension", 2, 2, 3));
    r.finish();
  }
  if (s.dimension == 3) {
    // Blocks from a tet4 mesh (one body per volume of a block:NAME group)
    // and/or [blocks.NAME] cuboids.
    if (top.has("mesh")) {
      Reader r = top.table("mesh");
      read_mesh_file(r, s.mesh, base_dir);
      if (s.mesh.order != 1)
        throw InputError(cat(r.where("order"), ": the 3D DEM takes linear tetrahedra (order 1)"));
      r.finish();
    }
    s.dem3d.emplace();
    read_dem3d(top, *s.dem3d, !s.mesh.file.empty());
  }
  if (s.dimension == 2) {
    {
      if (top.has("ridge")) s.ridge = read_ridge(top, source);
      Reader r = top.table("mesh");
      if (s.ridge) {
        // The keel is generated from the scene's [ridge] tables at load.
        for (const char* key : {"file", "element_size", "order"})
          if (r.has(key))
            throw InputError(cat(r.where(key),
                                 ": this scene generates its mesh from its [ridge] tables; remove "
                                 "mesh.",
                                 key, " (the element size is ridge.element_size)"));
        if (s.ridge->dimension != 2)
          throw InputError(cat(top.where("ridge"),
                               ": scenes generate 2D keels only (ridge.dimension = 2); mesh a 3D "
                               "basin with `rubble mesh`"));
        s.mesh.bond_tolerance = r.number("bond_tolerance", 1e-6, Range::non_negative(), "m");
        s.mesh.numbering = read_numbering(r);
        r.finish();
      } else {
        read_mesh_file(r, s.mesh, base_dir);
        r.finish();
      }
    }
    {
      Reader r = top.table("materials");
      for (const auto& name : r.keys()) {
        Reader m = r.table(name);
        MaterialSpec spec;
        spec.motion = m.string("motion", std::string("free"));
        if (spec.motion != "free" && spec.motion != "fixed" && spec.motion != "velocity")
          throw InputError(cat(m.where("motion"),
                               ": must be \"free\", \"fixed\" or \"velocity\", not \"", spec.motion,
                               "\""));
        // Prescribed bodies need no material data: their motion is given.
        const bool p = spec.prescribed();
        spec.density = m.number("density", p ? std::optional<double>(1000.0) : std::nullopt,
                                Range::open_closed(0, 1e5), "kg/m^3");
        spec.young = m.number("young", p ? std::optional<double>(1e9) : std::nullopt,
                              Range::positive(), "Pa");
        spec.poisson = m.number("poisson", 0.3, {-1, 0.5, true, true}, "-");
        spec.viscosity = m.number("viscosity", 0.0, Range::non_negative(), "Pa s");
        spec.rigid = m.boolean("rigid", false);
        if (spec.motion == "velocity") {
          const auto v = m.vector("velocity", 2, "m/s");
          spec.velocity[0] = v[0];
          spec.velocity[1] = v[1];
        } else if (m.has("velocity")) {
          throw InputError(cat(m.where("velocity"), ": only for motion = \"velocity\""));
        }
        m.finish();
        s.materials[name] = spec;
      }
      if (s.materials.empty())
        throw InputError(cat(source, ": the scene defines no [materials.NAME] table"));
    }
  }
  std::string too_short; // "KEY = VALUE ... shorter": the key that sets the test's length
  {
    Reader r = top.table("time");
    s.time.duration = r.number("duration", 0.0, Range::non_negative(), "s");
    too_short = cat(r.where("duration"), " = ", s.time.duration, " s is shorter");
    s.time.dt = r.number("dt", 0.0, Range::non_negative(), "s");
    s.time.safety = r.number("safety", 0.5, Range::open_closed(0, 1), "-");
    s.time.allow_unstable = r.boolean("allow_unstable", false);
    // The 3D DEM's bound changes with its contacts (solve/step_control.h);
    // the 2D step limit is that of the elements and fixed.
    if (s.dimension == 3) s.time.adaptive = r.boolean("adaptive", true);
    s.time.mass_scale = r.number("mass_scale", 1.0, {1.0, 1e8, false, false}, "-");
    r.finish();
  }
  if (s.dimension == 3) read_indentor3d(top, *s.dem3d, s.time.duration, too_short);
  if (s.dimension == 2) {
    {
      Reader r = top.table("domain");
      s.domain.check = r.boolean("check", true);
      s.domain.growth = r.number("growth", 1.0, Range::non_negative(), "-");
      if (r.has("min") != r.has("max"))
        throw InputError(cat(r.where(r.has("min") ? "min" : "max"),
                             ": give both domain.min and domain.max, or neither"));
      if (r.has("min")) {
        if (r.has("growth"))
          throw InputError(cat(r.where("growth"), ": only for a domain without min and max"));
        const auto lo = r.vector("min", 2, "m"), hi = r.vector("max", 2, "m");
        if (!(lo[0] < hi[0] && lo[1] < hi[1]))
          throw InputError(cat(r.where("max"), ": must exceed domain.min in x and y (min = [",
                               lo[0], ", ", lo[1], "], max = [", hi[0], ", ", hi[1], "])"));
        s.domain.min = std::array<double, 2>{lo[0], lo[1]};
        s.domain.max = std::array<double, 2>{hi[0], hi[1]};
      }
      r.finish();
    }
    {
      Reader r = top.table("sleep");
      s.sleep.enabled = r.boolean("enabled", false);
      s.sleep.speed = r.number("speed", 1e-3, Range::positive(), "m/s");
      s.sleep.time = r.number("time", 0.5, Range::non_negative(), "s");
      s.sleep.distance = r.number("distance", 0.0, Range::non_negative(), "m");
      s.sleep.interval = r.integer("interval", 16, 1, 1000000);
      r.finish();
    }
    {
      Reader r = top.table("boundaries");
      for (const auto& name : r.keys()) {
        Reader b = r.table(name);
        BoundarySpec spec;
        spec.motion = b.string("motion", std::string("fixed"));
        if (spec.motion != "fixed" && spec.motion != "velocity")
          throw InputError(cat(b.where("motion"), ": must be \"fixed\" or \"velocity\", not \"",
                               spec.motion, "\""));
        if (spec.motion == "velocity") {
          const auto v = b.vector("velocity", 2, "m/s");
          spec.velocity[0] = v[0];
          spec.velocity[1] = v[1];
        }
        b.finish();
        if (s.materials.count(name))
          throw InputError(cat(b.where("motion"), ": boundary '", name,
                               "' has the name of a material; "
                               "their force columns would clash"));
        s.boundaries[name] = spec;
      }
    }
    {
      Reader r = top.table("interfaces");
      for (const auto& name : r.keys()) {
        Reader b = r.table(name);
        InterfaceSpec spec;
        spec.bonded = b.boolean("bonded", true);
        spec.sigma_cr =
            b.number("sigma_cr", spec.bonded ? std::nullopt : std::optional<double>(1.0),
                     Range::positive(), "Pa");
        spec.tau_cr = b.number("tau_cr", spec.bonded ? std::nullopt : std::optional<double>(1.0),
                               Range::positive(), "Pa");
        spec.fracture_energy =
            b.number("fracture_energy", spec.bonded ? std::nullopt : std::optional<double>(1.0),
                     Range::positive(), "J/m^2");
        spec.spread = b.string("spread", std::string("none"));
        if (spec.spread != "none" && spec.spread != "lognormal" && spec.spread != "uniform")
          throw InputError(
              cat(b.where("spread"), ": must be \"none\", \"lognormal\" or \"uniform\""));
        spec.spread_width = b.number(
            "spread_width", 0.0,
            spec.spread == "uniform" ? Range{0, 1, false, true} : Range::non_negative(), "-");
        b.finish();
        s.interfaces[name] = spec;
      }
    }
    {
      Reader r = top.table("bonds");
      s.bonds.law = r.string("law", std::string("as_printed"));
      if (s.bonds.law != "as_printed" && s.bonds.law != "work_conjugate")
        throw InputError(cat(r.where("law"), ": must be \"as_printed\" or \"work_conjugate\""));
      s.bonds.shift_fraction = r.number("shift_fraction", 1e-3, Range::open_closed(0, 0.5), "-");
      r.finish();
    }
    {
      Reader r = top.table("contact");
      s.contact.penalty = r.number("penalty", 0.0, Range::non_negative(), "Pa");
      s.contact.friction = r.number("friction", 0.3, Range::non_negative(), "-");
      s.contact.friction_model = r.string("friction_model", std::string("stick_slip"));
      if (s.contact.friction_model != "stick_slip" && s.contact.friction_model != "regularized")
        throw InputError(
            cat(r.where("friction_model"), ": must be \"stick_slip\" or \"regularized\""));
      s.contact.v_reg = r.number("v_reg", 1e-4, Range::positive(), "m/s");
      s.contact.damping = r.number("damping", 0.0, Range::non_negative(), "N s/m^4");
      s.contact.margin = r.number("margin", 0.0, Range::non_negative(), "m");
      // contact.pairs.NAME: the law of one pair of materials; the [contact]
      // values are its defaults, and the effective scene records all three.
      Reader pairs = r.table("pairs");
      for (const auto& name : pairs.keys()) {
        Reader p = pairs.table(name);
        ContactPairSpec pair;
        pair.name = name;
        const auto mats = read_pair_materials(
            p, [&](const std::string& m) { return s.materials.count(m) > 0; }, s.contact.pairs);
        pair.materials[0] = mats[0];
        pair.materials[1] = mats[1];
        pair.penalty = p.number("penalty", s.contact.penalty, Range::non_negative(), "Pa");
        pair.friction = p.number("friction", s.contact.friction, Range::non_negative(), "-");
        pair.damping = p.number("damping", s.contact.damping, Range::non_negative(), "N s/m^4");
        p.finish();
        s.contact.pairs.push_back(pair);
      }
      pairs.finish();
      r.finish();
    }
    {
      Reader r = top.table("settle");
      s.settle.enabled = r.boolean("enabled", false);
      s.settle.ramp = r.number("ramp", 1.0, Range::positive(), "s");
      s.settle.max_duration = r.number("max_duration", 10.0, Range::positive(), "s");
      s.settle.damping = r.number("damping", 0.0, Range::non_negative(), "1/s");
      s.settle.kinetic_threshold = r.number("kinetic_threshold", 1e-3, Range::positive(), "J/m");
      s.settle.rest_time = r.number("rest_time", 0.0, Range::non_negative(), "s");
      s.settle.release_time = r.number("release_time", 0.0, Range::non_negative(), "s");
      s.settle.rest_bonded = r.choice("rest_over", "all", {"all", "bonded"}) == "bonded";
      s.settle.freeze_at_rest = r.choice("freeze", "start", {"start", "rest"}) == "rest";
      if (s.settle.freeze_at_rest && !s.settle.enabled)
        throw InputError(cat(r.where("freeze"),
                             " = \"rest\": the bonds freeze when settling ends, but "
                             "settle.enabled is false"));
      if (s.settle.max_duration < s.settle.ramp)
        throw InputError(cat(r.where("max_duration"), " = ", s.settle.max_duration,
                             " s is shorter than settle.ramp = ", s.settle.ramp, " s"));
      r.finish();
    }
    {
      Reader r = top.table("environment");
      s.environment.gravity = r.number("gravity", 9.81, Range::non_negative(), "m/s^2");
      s.environment.water = r.boolean("water", false);
      s.environment.water_density =
          r.number("water_density", 1010.0, Range::open_closed(0, 1e5), "kg/m^3");
      s.environment.water_level = r.number("water_level", 0.0, {}, "m");
      s.environment.drag_linear = r.number("drag_linear", 0.0, Range::non_negative(), "1/s");
      s.environment.drag_quadratic = r.number("drag_quadratic", 0.0, Range::non_negative(), "1/m");
      r.finish();
    }
    {
      Reader r = top.table("indentor");
      IndentorSpec& ind = s.indentor;
      ind.name = r.string("name", std::string());
      if (!ind.name.empty()) {
        const double* v = nullptr;
        if (auto b = s.boundaries.find(ind.name); b != s.boundaries.end()) {
          if (b->second.motion == "velocity") v = b->second.velocity;
        } else if (auto m = s.materials.find(ind.name); m != s.materials.end()) {
          if (m->second.motion == "velocity") v = m->second.velocity;
        } else {
          throw InputError(cat(r.where("name"), " = \"", ind.name,
                               "\": no [boundaries.NAME] or [materials.NAME] of that name"));
        }
        if (!v || std::hypot(v[0], v[1]) == 0)
          throw InputError(cat(r.where("name"), " = \"", ind.name,
                               "\": the indentor must move: give it motion = \"velocity\" and a "
                               "non-zero velocity"));
        ind.velocity[0] = v[0];
        ind.velocity[1] = v[1];
      }
      const bool has = !ind.name.empty();
      auto need_name = [&](const char* key) {
        if (!has && r.has(key))
          throw InputError(
              cat(r.where(key), ": set indentor.name first (the indentor it is about)"));
      };
      for (const char* key :
           {"stroke", "ramp", "snapshots", "velocity_thresholds", "rubble_thickness", "width"})
        need_name(key);
      if (has) {
        const double speed = ind.speed();
        read_stroke(r, speed, ind.ramp, ind.stroke, s.time.duration, too_short);
        ind.snapshots = r.numbers("snapshots", {}, Range::non_negative(), "m");
        ind.thresholds = r.numbers("velocity_thresholds", {0.2 * speed, 0.5 * speed, 0.9 * speed},
                                   Range::positive(), "m/s");
        const double h0 = s.ridge ? s.ridge->depth : 0.0,
                     w0 = s.ridge ? s.ridge->indentor_width : 0.0;
        ind.rubble_thickness = r.number("rubble_thickness", h0, Range::non_negative(), "m");
        ind.width = r.number("width", w0, Range::non_negative(), "m");
      }
      r.finish();
    }
  }
  // A test shorter than one step would take no step. A duration of 0 is a
  // scene that only settles (or only writes its initial state).
  if (s.time.dt > 0 && s.time.duration > 0 && s.time.duration < s.time.dt)
    throw InputError(cat(too_short, " than one step (time.dt = ", s.time.dt,
                         " s): lengthen the test or shorten time.dt"));
  {
    Reader r = top.table("output");
    s.output.dir =
        resolve_path(r.string("dir", cat("runs/", s.name)), std::filesystem::current_path());
    s.output.interval = r.number("interval", 0.0, Range::non_negative(), "s");
    s.output.history_interval = r.number("history_interval", 0.0, Range::non_negative(), "s");
    s.output.checkpoint_interval = r.number("checkpoint_interval", 0.0, Range::non_negative(), "s");
    s.output.checkpoint_wall_interval =
        r.number("checkpoint_wall_interval", 600.0, Range::non_negative(), "s");
    s.output.displacement_interval =
        r.number("displacement_interval", 0.0, Range::non_negative(), "m");
    s.output.displacement_of = r.string("displacement_of", std::string());
    if (s.output.displacement_interval > 0 && s.dimension == 3)
      throw InputError(cat(r.where("displacement_interval"),
                           ": not available in 3D scenes yet; use output.interval"));
    if (s.output.displacement_interval > 0) {
      if (s.output.interval > 0)
        throw InputError(cat(r.where("displacement_interval"),
                             ": set output.interval or "
                             "output.displacement_interval, not both"));
      auto it = s.materials.find(s.output.displacement_of);
      if (it == s.materials.end() || it->second.motion != "velocity")
        throw InputError(cat(r.where("displacement_of"),
                             ": must name a material with motion = "
                             "\"velocity\" (the body whose travel sets the cadence)"));
      const double speed = std::hypot(it->second.velocity[0], it->second.velocity[1]);
      if (speed <= 0)
        throw InputError(cat(r.where("displacement_of"), ": material '", s.output.displacement_of,
                             "' does not move"));
      // A constant prescribed velocity makes travel and time proportional.
      s.output.interval = s.output.displacement_interval / speed;
    }
    s.output.vtk = r.boolean("vtk", true);
    s.output.progress_interval = r.number("progress_interval", 2.0, Range::positive(), "s");
    r.finish();
  }
  top.finish();

  std::ostringstream out;
  out << "# Effective scene (defaults filled in), from " << source << "\n" << resolved << "\n";
  s.resolved_toml = out.str();
  return s;
}

Scene load_scene(const std::filesystem::path& file, const std::vector<std::string>& overrides) {
  return parse_scene(read_input_file(file, "scene"), file.string(), file.parent_path(), overrides);
}

const std::string& default_scene_text() {
  static const std::string text =
      R"toml(# rubble's embedded default scene: a DEMO-SIZED 2D punch-through test of a
# partly consolidated ridge keel (thesis section 4.3, Fig. 4.9). It is made
# small and fast to show the method, not to be quoted: a 10 m x 2.5 m keel
# of about 35 freeze-bonded deformable blocks (about 1,000 triangles), a
# coarse mesh and an indentor twice as fast (0.1 m/s) as in the
# full-scale scene scenes/punch2d.toml, whose keys it shares. It settles
# for 1.5 s, then pushes the indentor section 0.1 m into the keel: the
# load rises steeply to a peak at the onset of bond failure, drops, and the
# post-peak load falls as the detached plug moves down. Afterwards:
# `rubble analyze runs/default` (peak, residual, Eq. 2.1, plots).
[scene]
name = "default"
description = "DEMO-SIZED 2D punch-through of a partly consolidated keel (fast indentor, coarse mesh)"
seed = 1
dimension = 2

[ridge]                    # the keel, generated at load (docs/meshing.md)
seed = 1
element_size = 0.3         # m
porosity = 0.38
candidates = 16
min_bond_length = 0.1      # m

[keel]
width = 10.0               # m
depth = 2.5                # m
consolidated_thickness = 0.5   # m
indentor_width = 2.0       # m

[blocks]
length = 1.2               # m
length_spread = 0.3
thickness = 0.4            # m
thickness_spread = 0.05
orientation_spread = 30.0  # deg

[materials.ice]
density = 920.0            # kg/m^3
young = 5.0e9              # Pa
poisson = 0.3
viscosity = 5.0e4          # Pa s

[materials.consolidated]
density = 920.0
young = 5.0e9
poisson = 0.3
viscosity = 5.0e4

[boundaries.top]
motion = "fixed"

[boundaries.indentor]
motion = "velocity"
velocity = [0.0, -0.1]     # m/s (demo: 2 x the full-scale scene)

[interfaces.freeze]
sigma_cr = 100.0e3         # Pa
tau_cr = 50.0e3            # Pa
fracture_energy = 1.5      # J/m^2

[contact]
friction = 0.3
penalty = 5.0e9            # Pa

[environment]
gravity = 9.81
water = true
water_density = 1010.0
water_level = 0.45         # m

[settle]
enabled = true
ramp = 0.2                 # s
max_duration = 1.5         # s
kinetic_threshold = 1.0e-2 # J/m

[indentor]
name = "indentor"
stroke = 0.1               # m
ramp = 0.3                 # s
snapshots = [0.005, 0.02, 0.05, 0.1]

[output]
history_interval = 0.001   # s (0.1 mm of stroke)
interval = 0.25            # s
)toml";
  return text;
}

Scene default_scene(const std::vector<std::string>& overrides) {
  return parse_scene(default_scene_text(), "<default scene>", std::filesystem::current_path(),
                     overrides);
}

} // namespace rubble::scene
