#pragma once
// The parameters of the ridge generator (thesis sections 3.3 and 4.3): a 2D
// keel under a consolidated layer (Fig. 4.9) or a 3D basin under an ice
// sheet. They are read from a ridge file (`rubble mesh ridge.toml`) or from
// the [ridge], [keel], [basin] and [blocks] tables of a scene, which then
// generates its mesh at load. The generator itself (CGAL, gmsh) is in
// meshing/ridge.h. Every key, its unit, default and range: docs/meshing.md.

#include <cstdint>
#include <functional>
#include <optional>
#include <string>

namespace rubble::scene {

class Reader;

enum class Placement {
  deposition, ///< 2D: each block rises until it rests against what is already placed
  random,     ///< 3D: random sequential placement without overlap
  settled,    ///< blocks rise under buoyancy with the DEM (comes with the mechanics)
};

enum class SizeLaw {
  uniform, ///< mean +- spread, uniform
  normal,  ///< mean, standard deviation spread, truncated at 2 standard deviations
};

/// A block dimension: mean [m] and spread [m] (half-width or standard deviation).
struct SizeSpec {
  double mean = 0;
  double spread = 0;
  /// Largest value the law can draw [m].
  double max(SizeLaw law) const { return mean + (law == SizeLaw::normal ? 2 : 1) * spread; }
  double min(SizeLaw law) const { return mean - (law == SizeLaw::normal ? 2 : 1) * spread; }
};

struct BlockSpec {
  SizeSpec length{1.0, 0.0};    ///< along the block's axis [m]
  SizeSpec thickness{0.3, 0.0}; ///< [m]
  SizeSpec width{0.6, 0.0};     ///< 3D only: the third side [m]
  SizeLaw law = SizeLaw::uniform;
  /// 2D: tilt from horizontal uniform in [-spread, spread]; 3D: pitch and
  /// roll uniform in [-spread, spread], yaw uniform in [0, 180) [deg].
  double orientation_spread = 30;
};

struct RidgeSpec {
  int dimension = 2;
  Placement placement = Placement::deposition;
  std::uint64_t seed = 1;
  double tolerance = 1e-4;        ///< touching tolerance, also gmsh's Geometry.ToleranceBoolean [m]
  double min_bond_length = 0.05;  ///< shorter contacts get no freeze bond (bond:short) [m]
  double element_size = 0.25;     ///< largest element edge [m]
  std::optional<double> porosity; ///< target porosity [-]; none: report only
  double porosity_tolerance = 0.02; ///< allowed |achieved - target| [-]
  std::int32_t max_failures = 200;  ///< consecutive failed placements that end the placement
  /// 2D: positions tried per block; the one resting highest wins (more: denser keel).
  std::int32_t candidates = 8;
  std::int32_t max_blocks = 100000;
  /// 2D: remove the blocks that no chain of freeze bonds (contacts of at
  /// least min_bond_length) joins to the consolidated layer: loose blocks
  /// resting on corners, which slide off along the keel's underside when
  /// the keel settles. false: keep them (and report their count).
  bool remove_unattached = false;
  /// 2D: among a block's candidate poses, prefer those bonded (a contact of
  /// at least min_bond_length) to the layer or to a block already joined to
  /// it, the highest of them; none bonded: the highest (as without). false:
  /// the highest always.
  bool prefer_bonded = false;
  /// 2D with an indentor (ridge.anchor = "fixed"): the indentor's section
  /// of the layer is no anchor: a block counts as joined to the layer (for
  /// prefer_bonded, remove_unattached and the report) only through a chain
  /// of bonds to the fixed sections that does not pass through the
  /// indentor's, and a keel in which no block bonded to the indentor's
  /// section is so joined is refused (its punch would meet no bonded keel).
  /// false ("layer"): every section anchors.
  bool anchor_fixed = false;

  // 2D keel (thesis Fig. 4.9): x in [0, width], the consolidated layer in
  // 0 <= y <= consolidated_thickness, the keel in -depth <= y <= 0.
  double width = 10;
  double depth = 3;
  double consolidated_thickness = 0.5;
  double indentor_width = 0; ///< 0: the layer is one body; else cut into three

  // 3D basin: x in [0, basin_length], y in [0, basin_width], the rubble in
  // -basin_depth <= z <= 0, the ice sheet in 0 <= z <= sheet_thickness.
  double basin_length = 4;
  double basin_width = 3;
  double basin_depth = 1;
  double sheet_thickness = 0.1; ///< 0: no sheet
  std::int32_t count = 0;       ///< blocks to place; 0: until the porosity target

  BlockSpec blocks;

  std::string source = "<ridge>"; ///< the file, for messages
};

/// Reads the [ridge], [keel] or [basin], and [blocks] tables of `top`
/// (types, defaults, unknown keys inside them; the caller finishes `top`)
/// and validates the result. Throws rubble::InputError naming
/// "file:line:column: key 'a.b'".
RidgeSpec read_ridge(Reader& top, const std::string& source);

/// Refuses impossible parameters (negative sizes, porosity outside (0, 1),
/// blocks larger than the domain, placement "settled") with rubble::InputError
/// naming the key; `where(key)` gives the key's location prefix.
void validate(const RidgeSpec& spec,
              const std::function<std::string(const std::string&)>& where = {});

} // namespace rubble::scene
