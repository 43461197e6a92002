#pragma once
// The ridge generator: keels of ice blocks meshed so that touching blocks
// share conforming faces where freeze bonds sit (thesis sections 3.3 and
// 4.3; the 2D domain is that of Fig. 4.9, the 3D one a laboratory basin).
//
// 2D: rectangular blocks are placed by sequential deposition under a
// consolidated layer (each block rises from below until it touches, then
// pivots until it rests), checked with CGAL against one touching tolerance,
// and meshed with gmsh after OpenCASCADE boolean fragments, so that every
// contact longer than the minimum bond length is a shared curve (bond:freeze).
// 3D: cuboid blocks by random sequential placement in a basin under an ice
// sheet, tet-meshed per block for the rigid-block DEM.
//
// Every key of ridge.toml, its unit, default and range: docs/meshing.md.
// Same parameters and seed, same .msh file, byte for byte.

#include "rubble/common/random.h"
#include "rubble/mesh/Mesh.h"
#include "rubble/mesh/quality.h"
#include "rubble/scene/ridge_spec.h"

#include <cstdint>
#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <vector>

namespace rubble::meshing {

using scene::BlockSpec;
using scene::Placement;
using scene::RidgeSpec;
using scene::SizeLaw;
using scene::SizeSpec;
using scene::validate;

/// One draw of a dimension from rubble's seeded engine (the normal law is
/// truncated at 2 standard deviations by rejection).
double draw(Random& rng, const SizeSpec& z, SizeLaw law);

/// Reads ridge.toml text (`source` names it in messages). Wrong types,
/// unknown keys, out-of-range and impossible values are refused with
/// rubble::InputError "file:line:column: key 'a.b': ...".
RidgeSpec parse_ridge(const std::string& text, const std::string& source);
RidgeSpec load_ridge(const std::filesystem::path& file);

/// The 2D geometry after deposition: rectangles, 4 corners each (8 doubles,
/// counter-clockwise), then the consolidated layer's sections (1 or 3).
struct Keel2D {
  std::vector<double> blocks; ///< 8 per block
  std::vector<double> layer;  ///< 8 per layer section
  double block_area = 0;      ///< [m^2 per m]
  double keel_area = 0;       ///< width x depth [m^2 per m]
  double porosity = 0;        ///< 1 - block_area / keel_area
  std::int64_t attempts = 0;  ///< blocks drawn
  std::int64_t pivots = 0;    ///< turns about a contact point
  std::int64_t snaps = 0;     ///< slides that aligned corners along a contact
  std::int32_t num_blocks() const { return static_cast<std::int32_t>(blocks.size() / 8); }
};

/// A contact between two bodies of the 2D keel: body ids are block ids,
/// then num_blocks + k for layer section k.
struct Contact2D {
  std::int32_t a = -1, b = -1;
  double length = 0; ///< total length of the touching edge segments [m]
};

/// The checks of the final 2D geometry, by CGAL.
struct KeelCheck {
  double max_overlap = 0; ///< largest overlap (smallest width of an intersection) [m]
  std::int32_t overlap_a = -1, overlap_b = -1;
  std::vector<Contact2D> contacts;    ///< pairs touching along a segment (length > 0)
  std::int32_t point_contacts = 0;    ///< pairs touching at points only
  std::vector<std::int32_t> touching; ///< per body: how many bodies it touches
};

/// Sequential deposition (no meshing). Throws rubble::InputError when the
/// porosity target cannot be reached, naming the achieved value.
Keel2D deposit_keel(const RidgeSpec& spec);
/// Length [m] over which edges of the rectangles a and b (4 corners each)
/// lie on each other within tol: their contact length.
double contact_length(const double* a, const double* b, double tol);
/// Overlaps and contacts of the final geometry against spec.tolerance (CGAL).
KeelCheck check_keel(const Keel2D& keel, const RidgeSpec& spec);
/// Of a 2D keel's `sections` layer sections (keel.layer holds 8 numbers
/// each), the one under the indentor: the middle one when the layer is cut
/// into three; -1 without an indentor.
inline std::int32_t indentor_section(std::size_t sections) {
  return sections == 3 ? 1 : -1;
}
/// Per block: 1 when a chain of contacts at least spec.min_bond_length long
/// (freeze bonds) joins it to a section of the consolidated layer.
std::vector<std::uint8_t> attached_blocks(const Keel2D& keel, const KeelCheck& check,
                                          const RidgeSpec& spec);
/// The keel without the blocks whose flag is 0 (areas and porosity updated).
Keel2D keep_blocks(const Keel2D& keel, const std::vector<std::uint8_t>& keep);

/// The 3D basin after random sequential placement.
struct Basin3D {
  /// Per block: centre (3), rotation matrix row-major (9), half sides (3).
  std::vector<double> boxes;
  double block_volume = 0, rubble_volume = 0, porosity = 0;
  std::int64_t attempts = 0;
  std::int32_t num_blocks() const { return static_cast<std::int32_t>(boxes.size() / 15); }
};

Basin3D place_basin(const RidgeSpec& spec);
/// Smallest separation [m] (separating axis test; negative: an overlap of
/// that depth) over every pair of blocks whose bounding boxes come closer
/// than `near`, by brute force; `near` when there is none (every other pair
/// is at least `near` apart).
double basin_min_gap(const Basin3D& basin, double near);

struct RidgeReport {
  int dimension = 2;
  std::int32_t blocks = 0;
  double porosity = 0;
  std::optional<double> target;
  std::int32_t bonds = 0;          ///< pairs with a freeze bond (contact >= min_bond_length)
  double bond_length = 0;          ///< their total length [m] (2D)
  std::int32_t short_contacts = 0; ///< pairs touching along less than min_bond_length
  std::int32_t point_contacts = 0;
  /// 2D: blocks no chain of freeze bonds joins to the layer (removed with
  /// ridge.unattached = "remove"), and the porosity before their removal.
  std::int32_t unattached = 0;
  bool unattached_removed = false;
  double porosity_before_removal = 0;
  /// 2D with an indentor: the blocks bonded to the indentor's section, and
  /// those of them joined to the fixed sections by a chain of bonds that
  /// does not pass through the indentor's (0 of N: the rubble under the
  /// indentor hangs from it alone, and a punch meets no bonded keel); -1:
  /// no indentor.
  std::int32_t section_blocks = -1, section_blocks_attached = -1;
  std::size_t bond_facets = 0; ///< facets of interface "freeze" in the mesh
  double max_overlap = 0;      ///< [m]
  std::int64_t attempts = 0;
  mesh::QualityStats quality;
};

struct RidgeResult {
  mesh::Mesh mesh;
  RidgeReport report;
  /// Body id in `mesh` of every block, then of every layer section (or the sheet).
  std::vector<std::int32_t> body_of;
};

/// Generates, checks and meshes the ridge, writes the mesh to `msh_out`
/// (gmsh 4.1 ASCII) and reads it back. Throws rubble::InputError for bad or
/// unreachable parameters, rubble::RunError when a check of the result fails.
RidgeResult generate_ridge(const RidgeSpec& spec, const std::filesystem::path& msh_out);

/// The report as text lines for people.
std::string describe(const RidgeReport& report);

} // namespace rubble::meshing
