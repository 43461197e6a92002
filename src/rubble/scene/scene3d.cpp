#include "rubble/scene/scene3d_read.h"

#include "rubble/common/format.h"

#include <algorithm>
#include <cmath>

namespace rubble::scene {

namespace {

void copy3(const std::vector<double>& v, double* out) {
  for (int d = 0; d < 3; ++d) out[d] = v[d];
}

std::vector<double> vector_or(Reader& r, const std::string& key, const double* fallback,
                              const char* unit) {
  if (!r.has(key)) // the default, recorded in the effective scene
    return r.numbers(key, {fallback[0], fallback[1], fallback[2]}, Range{}, unit);
  return r.vector(key, 3, unit);
}

// Three whole numbers in [1, hi] (default 1 each).
void whole_numbers(Reader& r, const std::string& key, int lo, int hi, int* out) {
  const double ones[3] = {1, 1, 1};
  const auto v = vector_or(r, key, ones, "-");
  for (int d = 0; d < 3; ++d) {
    if (!(v[d] >= lo && v[d] <= hi && v[d] == std::floor(v[d])))
      throw InputError(cat(r.where(key), ": each must be a whole number in [", lo, ", ", hi,
                           "] (got ", v[d], ")"));
    out[d] = static_cast<int>(v[d]);
  }
}

} // namespace

void read_dem3d(Reader& top, Dem3DSpec& s, bool has_mesh) {
  for (const char* t : {"ridge", "domain", "sleep", "boundaries", "interfaces", "bonds"})
    if (top.has(t))
      throw InputError(cat(top.where(t), ": the [", t,
                           "] table is for 2D scenes; a 3D DEM scene (scene.dimension = 3) has "
                           "[materials], [blocks] or [mesh], [planes], [contact], [environment], "
                           "[settle], [porosity], [indentor], [time] and [output] "
                           "(docs/scenes.md)"));
  {
    Reader r = top.table("materials");
    for (const auto& name : r.keys()) {
      Reader m = r.table(name);
      Material3DSpec spec;
      spec.motion = m.string("motion", std::string("free"));
      if (spec.motion != "free" && spec.motion != "fixed" && spec.motion != "velocity")
        throw InputError(cat(m.where("motion"),
                             ": must be \"free\", \"fixed\" or \"velocity\", not \"", spec.motion,
                             "\""));
      const bool p = spec.motion != "free";
      spec.density = m.number("density", p ? std::optional<double>(1000.0) : std::nullopt,
                              Range::open_closed(0, 1e5), "kg/m^3");
      if (spec.motion == "velocity") {
        copy3(m.vector("velocity", 3, "m/s"), spec.velocity);
        const double zero[3] = {0, 0, 0};
        copy3(vector_or(m, "omega", zero, "rad/s"), spec.omega);
      } else {
        for (const char* k : {"velocity", "omega"})
          if (m.has(k)) throw InputError(cat(m.where(k), ": only for motion = \"velocity\""));
      }
      m.finish();
      s.materials[name] = spec;
    }
    if (s.materials.empty())
      throw InputError(cat(top.file(), ": the scene defines no [materials.NAME] table"));
    r.finish();
  }
  auto material = [&](Reader& r) {
    const std::string m = r.string("material", std::nullopt);
    if (!s.materials.count(m))
      throw InputError(
          cat(r.where("material"), ": the scene has no material '", m, "' ([materials.", m, "])"));
    return m;
  };
  {
    Reader r = top.table("blocks");
    for (const auto& name : r.keys()) {
      Reader b = r.table(name);
      Block3DSpec spec;
      spec.name = name;
      spec.material = material(b);
      const auto size = b.vector("size", 3, "m");
      for (int d = 0; d < 3; ++d) {
        if (!(size[d] > 0))
          throw InputError(cat(b.where("size"), ": every edge must be > 0 m (got ", size[d], ")"));
        spec.size[d] = size[d];
      }
      copy3(b.vector("centre", 3, "m"), spec.centre);
      whole_numbers(b, "count", 0, 1000, spec.count); // 0: none (a reference run)
      const auto spacing = vector_or(b, "spacing", spec.size, "m");
      for (int d = 0; d < 3; ++d) {
        if (spec.count[d] > 1 && !(spacing[d] >= spec.size[d]))
          throw InputError(cat(b.where("spacing"), ": the spacing along axis ", d, " (", spacing[d],
                               " m) must be at least the block's size ", spec.size[d],
                               " m, or the blocks overlap"));
        spec.spacing[d] = spacing[d];
      }
      const double zero[3] = {0, 0, 0};
      copy3(vector_or(b, "rotation", zero, "degrees"), spec.rotation);
      spec.jitter = b.number("jitter", 0.0, Range::closed(0, 180), "degrees");
      copy3(vector_or(b, "shift", zero, "m"), spec.shift);
      for (int d = 0; d < 3; ++d)
        if (!(spec.shift[d] >= 0))
          throw InputError(
              cat(b.where("shift"), ": every component must be >= 0 m (got ", spec.shift[d], ")"));
      whole_numbers(b, "divisions", 1, 20, spec.divisions);
      copy3(vector_or(b, "velocity", zero, "m/s"), spec.velocity);
      copy3(vector_or(b, "omega", zero, "rad/s"), spec.omega);
      b.finish();
      s.blocks.push_back(spec);
    }
    if (s.blocks.empty() && !has_mesh)
      throw InputError(cat(top.file(), ": a 3D scene needs [blocks.NAME] tables or a [mesh]"));
    r.finish();
  }
  {
    Reader r = top.table("planes");
    for (const auto& name : r.keys()) {
      Reader p = r.table(name);
      Plane3DSpec spec;
      spec.name = name;
      spec.material = material(p);
      copy3(p.vector("point", 3, "m"), spec.point);
      copy3(p.vector("normal", 3, "-"), spec.normal);
      if (std::hypot(spec.normal[0], spec.normal[1], spec.normal[2]) == 0)
        throw InputError(cat(p.where("normal"), ": must not be zero"));
      const double zero[3] = {0, 0, 0};
      copy3(vector_or(p, "velocity", zero, "m/s"), spec.velocity);
      // Plates: an outline and a hole (docs/theory/boundaries3d.md, "Plates").
      spec.shape = p.string("shape", std::string("infinite"));
      if (spec.shape != "infinite" && spec.shape != "rectangle" && spec.shape != "disc")
        throw InputError(cat(p.where("shape"),
                             ": must be \"infinite\", \"rectangle\" or "
                             "\"disc\", not \"",
                             spec.shape, "\""));
      const bool plate = spec.shape != "infinite";
      auto only_plate = [&](const char* key) {
        if (!plate && p.has(key))
          throw InputError(cat(p.where(key), ": only for a plate (shape = \"rectangle\" or "
                                             "\"disc\")"));
      };
      for (const char* k :
           {"axis", "size", "diameter", "hole", "hole_size", "hole_diameter", "hole_centre"})
        only_plate(k);
      if (plate) {
        const double x_axis[3] = {1, 0, 0};
        copy3(vector_or(p, "axis", x_axis, "-"), spec.axis);
        auto positive = [&](const char* key, double v) {
          if (!(v > 0)) throw InputError(cat(p.where(key), ": must be > 0 m (got ", v, ")"));
          return v;
        };
        if (spec.shape == "rectangle") {
          const auto sz = p.vector("size", 2, "m");
          spec.size[0] = positive("size", sz[0]);
          spec.size[1] = positive("size", sz[1]);
          if (p.has("diameter")) throw InputError(cat(p.where("diameter"), ": only for a disc"));
        } else {
          spec.diameter = p.number("diameter", std::nullopt, Range::positive(), "m");
          if (p.has("size")) throw InputError(cat(p.where("size"), ": only for a rectangle"));
        }
        spec.hole = p.string("hole", std::string("none"));
        if (spec.hole != "none" && spec.hole != "rectangle" && spec.hole != "disc")
          throw InputError(cat(p.where("hole"), ": must be \"none\", \"rectangle\" or \"disc\""));
        if (spec.hole == "rectangle") {
          const auto hs = p.vector("hole_size", 2, "m");
          spec.hole_size[0] = positive("hole_size", hs[0]);
          spec.hole_size[1] = positive("hole_size", hs[1]);
        } else if (spec.hole == "disc") {
          spec.hole_diameter = p.number("hole_diameter", std::nullopt, Range::positive(), "m");
        }
        if (spec.hole != "none") {
          const auto hc = p.numbers("hole_centre", {0.0, 0.0}, Range{}, "m");
          if (hc.size() != 2)
            throw InputError(cat(p.where("hole_centre"), ": expected 2 numbers, got ", hc.size()));
          spec.hole_centre[0] = hc[0];
          spec.hole_centre[1] = hc[1];
        } else {
          for (const char* k : {"hole_size", "hole_diameter", "hole_centre"})
            if (p.has(k)) throw InputError(cat(p.where(k), ": set hole first"));
        }
      }
      p.finish();
      if (auto it = s.materials.find(name); it != s.materials.end() && it->second.motion != "free")
        throw InputError(cat(top.where("planes"), ": plane '", name,
                             "' has the name of a fixed or moving material; their force columns "
                             "(F_",
                             name, "_x [N], ...) would clash"));
      s.planes.push_back(spec);
    }
    r.finish();
  }
  {
    Reader r = top.table("contact");
    s.penalty = r.number("penalty", 1e8, Range::positive(), "Pa");
    s.damping = r.number("damping", 0.0, Range::non_negative(), "N s/m^4");
    s.friction = r.number("friction", 0.3, Range::non_negative(), "-");
    s.friction_model = r.string("friction_model", std::string("stick_slip"));
    if (s.friction_model != "stick_slip" && s.friction_model != "dynamic")
      throw InputError(cat(r.where("friction_model"),
                           ": must be \"stick_slip\" or \"dynamic\" in 3D, not \"",
                           s.friction_model, "\""));
    s.kt_ratio = r.number("kt_ratio", 1.0, Range::non_negative(), "-");
    s.margin = r.number("margin", 0.0, Range::non_negative(), "m");
    s.boundary_length = r.number("boundary_length", 0.0, Range::non_negative(), "m");
    Reader pairs = r.table("pairs");
    for (const auto& name : pairs.keys()) {
      Reader p = pairs.table(name);
      ContactPair3DSpec pair;
      pair.name = name;
      const auto mats = read_pair_materials(
          p, [&](const std::string& m) { return s.materials.count(m) > 0; }, s.pairs);
      pair.materials[0] = mats[0];
      pair.materials[1] = mats[1];
      pair.penalty = p.number("penalty", s.penalty, Range::positive(), "Pa");
      pair.friction = p.number("friction", s.friction, Range::non_negative(), "-");
      pair.damping = p.number("damping", s.damping, Range::non_negative(), "N s/m^4");
      p.finish();
      s.pairs.push_back(pair);
    }
    pairs.finish();
    r.finish();
  }
  {
    Reader r = top.table("settle");
    s.settle = r.boolean("enabled", false);
    s.settle_max_duration = r.number("max_duration", 10.0, Range::positive(), "s");
    s.settle_min_duration = r.number("min_duration", 0.1, Range::non_negative(), "s");
    s.settle_kinetic = r.number("kinetic_threshold", 1e-3, Range::positive(), "J");
    s.settle_rest_time = r.number("rest_time", 0.5, Range::non_negative(), "s");
    s.settle_damping = r.number("damping", 0.0, Range::non_negative(), "1/s");
    if (s.settle_min_duration > s.settle_max_duration)
      throw InputError(cat(r.where("min_duration"), " = ", s.settle_min_duration,
                           " s is longer than settle.max_duration = ", s.settle_max_duration,
                           " s"));
    r.finish();
  }
  {
    Reader r = top.table("porosity");
    s.porosity = r.has("min") || r.has("max");
    if (s.porosity) {
      copy3(r.vector("min", 3, "m"), s.porosity_min);
      copy3(r.vector("max", 3, "m"), s.porosity_max);
      for (int d = 0; d < 3; ++d)
        if (!(s.porosity_max[d] > s.porosity_min[d]))
          throw InputError(cat(r.where("max"), ": must exceed porosity.min along every axis"));
    }
    r.finish();
  }
  {
    Reader r = top.table("environment");
    s.gravity = r.number("gravity", 9.81, Range::non_negative(), "m/s^2");
    s.water = r.boolean("water", false);
    s.water_density = r.number("water_density", 1025.0, Range::open_closed(0, 1e5), "kg/m^3");
    s.water_level = r.number("water_level", 0.0, {}, "m");
    s.drag_coefficient = r.number("drag_coefficient", 0.0, Range::closed(0, 100), "-");
    for (const char* k : {"drag_linear", "drag_quadratic"})
      if (r.has(k))
        throw InputError(cat(r.where(k), ": the 3D DEM's water drag is the pressure drag "
                                         "environment.drag_coefficient"));
    r.finish();
  }
}

double Indentor3DSpec::speed() const {
  return std::hypot(velocity[0], velocity[1], velocity[2]);
}

void read_stroke(Reader& r, double speed, double& ramp, double& stroke, double& duration,
                 std::string& too_short) {
  ramp = r.number("ramp", 0.3, Range::non_negative(), "s");
  stroke = r.number("stroke", 0.0, Range::non_negative(), "m");
  if (!(stroke > 0)) return;
  if (duration > 0)
    throw InputError(cat(r.where("stroke"),
                         ": give the test's length as indentor.stroke or time.duration, "
                         "not both"));
  if (stroke < 0.5 * speed * ramp)
    throw InputError(cat(r.where("stroke"), " = ", stroke,
                         " m is shorter than the acceleration ramp's travel (", 0.5 * speed * ramp,
                         " m); lower indentor.ramp"));
  duration = stroke / speed + 0.5 * ramp;
  too_short = cat(r.where("stroke"), " = ", stroke, " m gives a test of ", duration, " s, shorter");
}

void read_indentor3d(Reader& top, Dem3DSpec& s, double& duration, std::string& too_short) {
  Reader r = top.table("indentor");
  Indentor3DSpec& ind = s.indentor;
  ind.name = r.string("name", std::string());
  const bool has = !ind.name.empty();
  for (const char* key :
       {"stroke", "ramp", "velocity_thresholds", "wall", "rubble_thickness", "failure_perimeter"})
    if (!has && r.has(key))
      throw InputError(cat(r.where(key), ": set indentor.name first (the indentor it is about)"));
  if (has) {
    const double* v = nullptr;
    bool found = false;
    for (const Plane3DSpec& p : s.planes)
      if (p.name == ind.name) {
        v = p.velocity;
        found = ind.is_plane = true;
      }
    if (auto m = s.materials.find(ind.name); !found && m != s.materials.end()) {
      found = true;
      if (m->second.motion == "velocity") v = m->second.velocity;
      bool used = false;
      for (const Block3DSpec& b : s.blocks)
        used = used || (b.material == ind.name && b.count[0] * b.count[1] * b.count[2] > 0);
      if (!used)
        throw InputError(
            cat(r.where("name"), " = \"", ind.name, "\": no [blocks.NAME] is of this material"));
    }
    if (!found)
      throw InputError(cat(r.where("name"), " = \"", ind.name,
                           "\": no [planes.NAME] or [materials.NAME] of that name"));
    if (!v || std::hypot(v[0], v[1], v[2]) == 0)
      throw InputError(cat(r.where("name"), " = \"", ind.name,
                           "\": the indentor must move: give the plane a velocity, or the "
                           "material motion = \"velocity\" and a non-zero velocity"));
    std::copy_n(v, 3, ind.velocity);
    const double speed = ind.speed();
    read_stroke(r, speed, ind.ramp, ind.stroke, duration, too_short);
    ind.thresholds = r.numbers("velocity_thresholds", {0.2 * speed, 0.5 * speed, 0.9 * speed},
                               Range::positive(), "m/s");
    ind.wall = r.string("wall", std::string());
    if (!ind.wall.empty()) {
      bool found = false;
      for (const Plane3DSpec& p : s.planes) found = found || p.name == ind.wall;
      if (!found)
        throw InputError(
            cat(r.where("wall"), " = \"", ind.wall, "\": no [planes.NAME] of that name"));
      if (ind.wall == ind.name)
        throw InputError(cat(r.where("wall"), " = \"", ind.wall,
                             "\": the instrumented wall cannot be the indentor"));
    }
    ind.rubble_thickness = r.number("rubble_thickness", 0.0, Range::non_negative(), "m");
    ind.failure_perimeter = r.number("failure_perimeter", 0.0, Range::non_negative(), "m");
  }
  r.finish();
}

} // namespace rubble::scene
