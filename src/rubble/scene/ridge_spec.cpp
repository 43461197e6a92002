// Ridge parameters: reading (types, defaults, unknown keys, through the scene
// reader) and validation (ranges and impossible combinations, one place for
// both files and specs built in code).
#include "rubble/scene/ridge_spec.h"

#include "rubble/common/error.h"
#include "rubble/common/format.h"
#include "rubble/scene/reader.h"

#include <cmath>
#include <map>

namespace rubble::scene {
namespace {

const char* placement_name(Placement p) {
  switch (p) {
  case Placement::deposition:
    return "deposition";
  case Placement::random:
    return "random";
  case Placement::settled:
    return "settled";
  }
  return "?";
}

} // namespace

void validate(const RidgeSpec& s, const std::function<std::string(const std::string&)>& where_in) {
  const auto where = [&](const std::string& key) {
    return where_in ? where_in(key) : cat(s.source, ": key '", key, "'");
  };
  auto need = [&](bool ok, const std::string& key, double v, const char* unit, const char* rule) {
    if (!ok || !std::isfinite(v))
      throw InputError(cat(where(key), " = ", v, " [", unit, "] is out of range: must be ", rule));
  };
  if (s.dimension != 2 && s.dimension != 3)
    throw InputError(cat(where("ridge.dimension"), " = ", s.dimension, ": must be 2 or 3"));
  if (s.placement == Placement::settled)
    throw InputError(
        cat(where("ridge.placement"),
            " = \"settled\": settled placement (blocks rising under buoyancy with the ",
            s.dimension == 2 ? "2D FEM-DEM" : "3D DEM",
            " and coming to rest before bonding) comes with the mechanics, which do "
            "not exist yet; use \"",
            s.dimension == 2 ? "deposition" : "random", "\" until then"));
  if (s.dimension == 2 && s.placement != Placement::deposition)
    throw InputError(cat(where("ridge.placement"), " = \"", placement_name(s.placement),
                         "\": in 2D use \"deposition\" (random placement almost never makes "
                         "blocks touch, so it cannot make a bonded keel)"));
  if (s.dimension == 3 && s.placement != Placement::random)
    throw InputError(cat(where("ridge.placement"), " = \"", placement_name(s.placement),
                         "\": in 3D use \"random\" (random sequential placement)"));
  need(s.tolerance > 0, "ridge.tolerance", s.tolerance, "m", "> 0");
  need(s.min_bond_length >= 0, "ridge.min_bond_length", s.min_bond_length, "m", ">= 0");
  need(s.element_size > 0, "ridge.element_size", s.element_size, "m", "> 0");
  if (s.porosity)
    need(*s.porosity > 0 && *s.porosity < 1, "ridge.porosity", *s.porosity, "-", "in (0, 1)");
  need(s.porosity_tolerance > 0 && s.porosity_tolerance < 1, "ridge.porosity_tolerance",
       s.porosity_tolerance, "-", "in (0, 1)");
  need(s.max_failures >= 1, "ridge.max_failures", s.max_failures, "-", ">= 1");
  need(s.max_blocks >= 1, "ridge.max_blocks", s.max_blocks, "-", ">= 1");
  need(s.candidates >= 1 && s.candidates <= 1000, "ridge.candidates", s.candidates, "-",
       "in [1, 1000]");

  const auto& b = s.blocks;
  auto size = [&](const SizeSpec& z, const std::string& name) {
    need(z.mean > 0, "blocks." + name, z.mean, "m", "> 0");
    need(z.spread >= 0, "blocks." + name + "_spread", z.spread, "m", ">= 0");
    if (z.min(b.law) <= 0)
      throw InputError(cat(where("blocks." + name + "_spread"), " = ", z.spread,
                           " [m] is too large: ", "blocks.", name, " - ",
                           b.law == SizeLaw::normal ? "2 x " : "", "spread = ", z.min(b.law),
                           " m, sizes must stay > 0"));
  };
  size(b.length, "length");
  size(b.thickness, "thickness");
  if (s.dimension == 3) size(b.width, "width");
  need(b.orientation_spread >= 0 && b.orientation_spread <= 90, "blocks.orientation_spread",
       b.orientation_spread, "deg", "in [0, 90]");
  const double tmin = b.thickness.min(b.law);
  if (s.tolerance >= 0.1 * tmin)
    throw InputError(cat(where("ridge.tolerance"), " = ", s.tolerance,
                         " [m] is too large: it must be below a tenth of the thinnest block (",
                         tmin, " m)"));

  if (s.dimension == 2) {
    need(s.width > 0, "keel.width", s.width, "m", "> 0");
    need(s.depth > 0, "keel.depth", s.depth, "m", "> 0");
    need(s.consolidated_thickness > 0, "keel.consolidated_thickness", s.consolidated_thickness, "m",
         "> 0");
    need(s.indentor_width >= 0 && s.indentor_width < s.width, "keel.indentor_width",
         s.indentor_width, "m", cat("in [0, keel.width = ", s.width, ")").c_str());
    if (b.length.max(b.law) > s.width)
      throw InputError(cat(where("blocks.length"), ": blocks up to ", b.length.max(b.law),
                           " m long are larger than the domain (keel.width = ", s.width, " m)"));
    if (b.thickness.max(b.law) > s.depth)
      throw InputError(cat(where("blocks.thickness"), ": blocks up to ", b.thickness.max(b.law),
                           " m thick are larger than the domain (keel.depth = ", s.depth, " m)"));
    if (s.min_bond_length >= std::min(b.length.min(b.law), tmin))
      throw InputError(cat(where("ridge.min_bond_length"), " = ", s.min_bond_length,
                           " [m] must be shorter than the smallest block side (",
                           std::min(b.length.min(b.law), tmin), " m)"));
  } else {
    need(s.basin_length > 0, "basin.length", s.basin_length, "m", "> 0");
    need(s.basin_width > 0, "basin.width", s.basin_width, "m", "> 0");
    need(s.basin_depth > 0, "basin.depth", s.basin_depth, "m", "> 0");
    need(s.sheet_thickness >= 0, "basin.sheet_thickness", s.sheet_thickness, "m", ">= 0");
    need(s.count >= 0, "basin.count", s.count, "-", ">= 0");
    if (s.count == 0 && !s.porosity)
      throw InputError(cat(where("basin.count"),
                           ": set basin.count (> 0) or ridge.porosity, or placement never stops"));
    const double horizontal = std::max(s.basin_length, s.basin_width);
    if (b.length.max(b.law) > horizontal || b.width.max(b.law) > horizontal)
      throw InputError(cat(where("blocks.length"), ": blocks up to ",
                           std::max(b.length.max(b.law), b.width.max(b.law)),
                           " m long are larger than the domain (basin ", s.basin_length, " m x ",
                           s.basin_width, " m)"));
    if (b.thickness.max(b.law) > s.basin_depth)
      throw InputError(cat(where("blocks.thickness"), ": blocks up to ", b.thickness.max(b.law),
                           " m thick are larger than the domain (basin.depth = ", s.basin_depth,
                           " m)"));
  }
}

RidgeSpec read_ridge(Reader& top, const std::string& source) {
  RidgeSpec s;
  s.source = source;
  std::map<std::string, std::string> loc; // dotted key -> "file:line:col: key 'k'"
  const Range any{};

  {
    Reader r = top.table("ridge");
    auto num = [&](const char* key, double fallback, const char* unit) {
      loc[cat("ridge.", key)] = r.where(key);
      return r.number(key, fallback, any, unit);
    };
    loc["ridge.dimension"] = r.where("dimension");
    s.dimension = static_cast<int>(r.integer("dimension", 2, INT32_MIN, INT32_MAX));
    loc["ridge.placement"] = r.where("placement");
    const std::string p = r.string("placement", s.dimension == 3 ? "random" : "deposition");
    if (p == "deposition")
      s.placement = Placement::deposition;
    else if (p == "random")
      s.placement = Placement::random;
    else if (p == "settled")
      s.placement = Placement::settled;
    else
      throw InputError(cat(r.where("placement"), " = \"", p,
                           "\": expected \"deposition\" (2D), \"random\" (3D) or \"settled\""));
    s.seed = static_cast<std::uint64_t>(r.integer("seed", 1, 0, INT64_MAX));
    s.tolerance = num("tolerance", s.tolerance, "m");
    s.min_bond_length = num("min_bond_length", s.min_bond_length, "m");
    s.element_size = num("element_size", s.element_size, "m");
    if (r.has("porosity")) s.porosity = num("porosity", 0, "-");
    s.porosity_tolerance = num("porosity_tolerance", s.porosity_tolerance, "-");
    s.max_failures =
        static_cast<std::int32_t>(r.integer("max_failures", s.max_failures, 1, INT32_MAX));
    s.max_blocks = static_cast<std::int32_t>(r.integer("max_blocks", s.max_blocks, 1, INT32_MAX));
    loc["ridge.unattached"] = r.where("unattached");
    s.remove_unattached = r.choice("unattached", "keep", {"keep", "remove"}) == "remove";
    loc["ridge.prefer"] = r.where("prefer");
    s.prefer_bonded = r.choice("prefer", "highest", {"highest", "bonded"}) == "bonded";
    loc["ridge.anchor"] = r.where("anchor");
    s.anchor_fixed = r.choice("anchor", "layer", {"layer", "fixed"}) == "fixed";
    loc["ridge.candidates"] = r.where("candidates");
    s.candidates =
        static_cast<std::int32_t>(r.integer("candidates", s.candidates, INT32_MIN, INT32_MAX));
    r.finish();
  }
  const bool d2 = s.dimension == 2;
  const char* other = d2 ? "basin" : "keel";
  if (top.has(other))
    throw InputError(cat(top.where(other), ": the [", other, "] table is for ridge.dimension = ",
                         d2 ? 3 : 2, " (this file has ", s.dimension, ")"));
  if (d2) {
    Reader r = top.table("keel");
    auto num = [&](const char* key, double fallback) {
      loc[cat("keel.", key)] = r.where(key);
      return r.number(key, fallback, any, "m");
    };
    s.width = num("width", s.width);
    s.depth = num("depth", s.depth);
    s.consolidated_thickness = num("consolidated_thickness", s.consolidated_thickness);
    s.indentor_width = num("indentor_width", s.indentor_width);
    r.finish();
  } else {
    Reader r = top.table("basin");
    auto num = [&](const char* key, double fallback) {
      loc[cat("basin.", key)] = r.where(key);
      return r.number(key, fallback, any, "m");
    };
    s.basin_length = num("length", s.basin_length);
    s.basin_width = num("width", s.basin_width);
    s.basin_depth = num("depth", s.basin_depth);
    s.sheet_thickness = num("sheet_thickness", s.sheet_thickness);
    loc["basin.count"] = r.where("count");
    s.count = static_cast<std::int32_t>(r.integer("count", 0, 0, INT32_MAX));
    r.finish();
  }
  {
    Reader r = top.table("blocks");
    auto num = [&](const std::string& key, double fallback, const char* unit) {
      loc["blocks." + key] = r.where(key);
      return r.number(key, fallback, any, unit);
    };
    s.blocks.law = r.choice("distribution", "uniform", {"uniform", "normal"}) == "normal"
                       ? SizeLaw::normal
                       : SizeLaw::uniform;
    auto size = [&](SizeSpec& z, const std::string& name) {
      z.mean = num(name, z.mean, "m");
      z.spread = num(name + "_spread", z.spread, "m");
    };
    size(s.blocks.length, "length");
    size(s.blocks.thickness, "thickness");
    if (!d2)
      size(s.blocks.width, "width");
    else if (r.has("width") || r.has("width_spread"))
      throw InputError(cat(r.where(r.has("width") ? "width" : "width_spread"),
                           ": blocks have a width in 3D only (2D blocks are length x thickness)"));
    s.blocks.orientation_spread = num("orientation_spread", s.blocks.orientation_spread, "deg");
    r.finish();
  }
  validate(s, [&](const std::string& key) {
    auto it = loc.find(key);
    return it != loc.end() ? it->second : cat(source, ": key '", key, "'");
  });
  return s;
}

} // namespace rubble::scene
