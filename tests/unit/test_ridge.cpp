// The ridge generator (meshing/ridge.h) and the shipped geometry scripts:
// the deposition kernels against hand-computed gaps and angles, ridge.toml
// reading and every kind of bad input, generated 2D keels and 3D basins
// against the checks of the issue (no overlap, conforming bonds, porosity,
// reproducible files), and the CLI.
#include "meshing/geometry2d.h"
#include "meshing/ridge.h"

#include "rubble/common/error.h"
#include "rubble/common/format.h"
#include "rubble/contact/potential2d.h"
#include "rubble/mesh/gmsh_io.h"
#include "rubble/mesh/quality.h"
#include "rubble/scene/Scene.h"
#include "rubble/scene/build.h"
#include "rubble/solve/run.h"
#include "tests/support/support.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <numbers>
#include <sstream>

using namespace rubble;
using namespace rubble::meshing;
using ::testing::HasSubstr;
using ::testing::Not;

namespace {

const std::filesystem::path source_dir = RUBBLE_SOURCE_DIR;

// A small keel that generates in well under a second (Release): about 40
// blocks of 1.2 m x 0.4 m under a 12 m wide layer.
RidgeSpec small_keel(std::uint64_t seed) {
  RidgeSpec s;
  s.seed = seed;
  s.width = 12;
  s.depth = 2.5;
  s.consolidated_thickness = 0.5;
  s.blocks.length = {1.2, 0.3};
  s.blocks.thickness = {0.4, 0.05};
  s.blocks.orientation_spread = 30;
  s.element_size = 0.3;
  s.porosity = 0.40;
  return s;
}

RidgeSpec small_basin(std::uint64_t seed) {
  RidgeSpec s;
  s.dimension = 3;
  s.placement = Placement::random;
  s.seed = seed;
  s.basin_length = 3;
  s.basin_width = 2;
  s.basin_depth = 0.8;
  s.sheet_thickness = 0.1;
  s.blocks.length = {0.5, 0.1};
  s.blocks.width = {0.3, 0.05};
  s.blocks.thickness = {0.1, 0.02};
  s.blocks.orientation_spread = 20;
  s.element_size = 0.3;
  s.count = 40;
  return s;
}

std::string input_error(const std::function<void()>& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  }
  return "(no error)";
}

const std::string ridge_toml = R"([ridge]
dimension = 2
seed = 3
tolerance = 1.0e-4
min_bond_length = 0.05
element_size = 0.3
porosity = 0.40
candidates = 8

[keel]
width = 12.0
depth = 2.5
consolidated_thickness = 0.5
indentor_width = 2.0

[blocks]
length = 1.2
length_spread = 0.3
thickness = 0.4
thickness_spread = 0.05
orientation_spread = 30.0
)";

std::string replace(std::string s, const std::string& from, const std::string& to) {
  const auto at = s.find(from);
  if (at == std::string::npos)
    ADD_FAILURE() << "no '" << from << "' in the text";
  else
    s.replace(at, from.size(), to);
  return s;
}

} // namespace

// ---------------------------------------------------------------- kernels

TEST(RidgeGeometry, RiseDistanceIsTheExactVerticalGap) {
  // A unit square under a diamond (a unit square turned 45 degrees, centre
  // (0.5, 1)): the diamond's lowest vertex (0.5, 1 - sqrt(2)/2) meets the
  // square's top edge y = -1. Round-off only: tolerance 1e-12.
  double a[8], b[8];
  geo2d::rectangle(1, 1, 0, 0.5, -1.5, a);
  geo2d::rectangle(1, 1, std::numbers::pi / 4, 0.5, 1, b);
  EXPECT_NEAR(geo2d::rise_distance(a, 4, b, 4), 2 - std::sqrt(0.5), 1e-12);
  // The other way round: a diamond rising under a flat square meets it with
  // its top vertex (0.5, sqrt(2)/2 - 3).
  geo2d::rectangle(1, 1, std::numbers::pi / 4, 0.5, -3, a);
  geo2d::rectangle(1, 1, 0, 0.5, 1.5, b);
  EXPECT_NEAR(geo2d::rise_distance(a, 4, b, 4), 1 - (std::sqrt(0.5) - 3), 1e-12);
  // Off to the side: never touches.
  geo2d::rectangle(1, 1, 0, 5, -3, a);
  EXPECT_EQ(geo2d::rise_distance(a, 4, b, 4), geo2d::inf);
}

TEST(RidgeGeometry, TurnAboutAContactEndsFlushOnTheFace) {
  // A unit square tilted by 30 degrees hangs from its top corner at the
  // origin, under the face y = 0 (a segment). Its edges from that corner
  // point 30 and 60 degrees below the horizontal, the centroid lies to the
  // right, so it turns counter-clockwise and the 30-degree edge lands flush
  // after exactly pi/6. Round-off only: 1e-12.
  double a[8];
  geo2d::rectangle(1, 1, -std::numbers::pi / 6, 0, 0, a);
  int top = 0;
  for (int i = 1; i < 4; ++i)
    if (a[2 * i + 1] > a[2 * top + 1]) top = i;
  geo2d::translate(a, 4, -a[2 * top], -a[2 * top + 1]);
  const double face[4] = {-5, 0, 5, 0};
  const double c[2] = {0, 0};
  double gx, gy;
  geo2d::corner_mean(a, 4, gx, gy);
  ASSERT_GT(gx, 0);
  const double phi = geo2d::turn_angle(a, 4, face, 2, c, +1, 1e-9);
  EXPECT_NEAR(phi, std::numbers::pi / 6, 1e-12);
  geo2d::rotate(a, 4, 0, 0, phi);
  int on_face = 0;
  for (int i = 0; i < 4; ++i) on_face += std::abs(a[2 * i + 1]) < 1e-12;
  EXPECT_EQ(on_face, 2); // an edge lies on the face
  // Turning the other way, the 60-degree edge lands after pi/3.
  geo2d::rotate(a, 4, 0, 0, -phi);
  EXPECT_NEAR(geo2d::turn_angle(a, 4, face, 2, c, -1, 1e-9), std::numbers::pi / 3, 1e-12);
}

TEST(RidgeGeometry, OverlapDepthIsTheSeparatingAxisOverlap) {
  // Unit squares 0.9 apart overlap by 0.1, 1.2 apart are 0.2 apart. 1e-12: round-off.
  double a[8], b[8];
  geo2d::rectangle(1, 1, 0, 0, 0, a);
  geo2d::rectangle(1, 1, 0, 0.9, 0.3, b);
  EXPECT_NEAR(geo2d::overlap_depth(a, 4, b, 4), 0.1, 1e-12);
  geo2d::rectangle(1, 1, 0, 1.2, 0, b);
  EXPECT_NEAR(geo2d::overlap_depth(a, 4, b, 4), -0.2, 1e-12);
}

// ------------------------------------------------------------- ridge.toml

TEST(RidgeSpec, ReadsTheKeysAndTheDefaults) {
  const auto s = parse_ridge(ridge_toml, "ridge.toml");
  EXPECT_EQ(s.dimension, 2);
  EXPECT_EQ(s.placement, Placement::deposition);
  EXPECT_EQ(s.seed, 3u);
  EXPECT_EQ(s.width, 12.0);
  EXPECT_EQ(s.indentor_width, 2.0);
  EXPECT_EQ(s.blocks.length.spread, 0.3);
  ASSERT_TRUE(s.porosity);
  EXPECT_EQ(*s.porosity, 0.40);
  const auto d = parse_ridge("[ridge]\n", "min.toml");
  const RidgeSpec defaults;
  EXPECT_FALSE(d.porosity);
  EXPECT_EQ(d.tolerance, defaults.tolerance);
  EXPECT_EQ(d.candidates, defaults.candidates);
  EXPECT_EQ(d.blocks.orientation_spread, defaults.blocks.orientation_spread);
  const auto b = parse_ridge("[ridge]\ndimension = 3\n[basin]\ncount = 5\n", "b.toml");
  EXPECT_EQ(b.placement, Placement::random);
  EXPECT_EQ(b.count, 5);
}

TEST(RidgeSpec, ImpossibleParametersAreRefusedWithTheKey) {
  auto err = [](const std::string& text) {
    return input_error([&] { parse_ridge(text, "ridge.toml"); });
  };
  EXPECT_THAT(
      err(replace(ridge_toml, "length = 1.2", "length = -1.2")),
      HasSubstr("ridge.toml:17:10: key 'blocks.length' = -1.2 [m] is out of range: must be > 0"));
  EXPECT_THAT(
      err(replace(ridge_toml, "porosity = 0.40", "porosity = 1.5")),
      HasSubstr(
          "ridge.toml:7:12: key 'ridge.porosity' = 1.5 [-] is out of range: must be in (0, 1)"));
  EXPECT_THAT(err(replace(ridge_toml, "length = 1.2", "length = 30.0")),
              HasSubstr("key 'blocks.length': blocks up to 30.3 m long are larger than the domain "
                        "(keel.width = 12 m)"));
  EXPECT_THAT(
      err(replace(ridge_toml, "thickness = 0.4", "thickness = 3.0")),
      HasSubstr("key 'blocks.thickness': blocks up to 3.05 m thick are larger than the domain"));
  EXPECT_THAT(err(replace(ridge_toml, "length_spread = 0.3", "length_spread = 1.3")),
              HasSubstr("key 'blocks.length_spread' = 1.3 [m] is too large"));
  EXPECT_THAT(err(replace(ridge_toml, "width = 12.0", "widht = 12.0")),
              HasSubstr("unknown key 'keel.widht'"));
  EXPECT_THAT(err(replace(ridge_toml, "seed = 3", "seed = \"three\"")),
              HasSubstr("key 'ridge.seed': expected an integer, got a string"));
  EXPECT_THAT(err(replace(ridge_toml, "indentor_width = 2.0", "indentor_width = 12.0")),
              HasSubstr("key 'keel.indentor_width' = 12 [m] is out of range"));
  EXPECT_THAT(err(replace(ridge_toml, "dimension = 2", "dimension = 2\nplacement = \"settled\"")),
              HasSubstr("\"settled\": settled placement (blocks rising under buoyancy with the 2D "
                        "FEM-DEM and coming to rest before bonding) comes with the mechanics"));
  EXPECT_THAT(err(replace(ridge_toml, "dimension = 2", "dimension = 2\nplacement = \"random\"")),
              HasSubstr("cannot make a bonded keel"));
  EXPECT_THAT(err(ridge_toml + "[basin]\ncount = 3\n"),
              HasSubstr("the [basin] table is for ridge.dimension = 3"));
  EXPECT_THAT(err("[ridge]\ndimension = 3\nplacement = \"settled\"\n[basin]\ncount = 3\n"),
              HasSubstr("comes with the mechanics"));
  EXPECT_THAT(err("[ridge]\ndimension = 3\n"),
              HasSubstr("set basin.count (> 0) or ridge.porosity"));
  EXPECT_THAT(err(replace(ridge_toml, "tolerance = 1.0e-4", "tolerance = -1.0")),
              HasSubstr("key 'ridge.tolerance' = -1 [m] is out of range: must be > 0"));
  EXPECT_THAT(err(replace(ridge_toml, "dimension = 2", "dimension = 2\nanchor = \"indentor\"")),
              HasSubstr("key 'ridge.anchor' = \"indentor\": expected \"layer\" or \"fixed\""));
  // Specs built in code are checked the same way, naming the key.
  RidgeSpec s = small_keel(1);
  s.blocks.thickness.mean = -0.4;
  EXPECT_THAT(input_error([&] { validate(s); }), HasSubstr("key 'blocks.thickness' = -0.4"));
}

TEST(RidgeSpec, EveryKeyIsDocumented) {
  // Every key parse_ridge reads (a file that sets them all parses) must be
  // in the key table of docs/meshing.md as `table.key`.
  const std::string all2 =
      replace(ridge_toml, "candidates = 8",
              "candidates = 8\nplacement = \"deposition\"\nporosity_tolerance = "
              "0.02\nmax_failures = 50\nmax_blocks = 1000\nprefer = \"bonded\"\nunattached = "
              "\"remove\"\nanchor = \"fixed\"") +
      "distribution = \"uniform\"\n";
  EXPECT_NO_THROW(parse_ridge(all2, "all2.toml"));
  const std::string all3 =
      "[ridge]\ndimension = 3\n[basin]\nlength = 4.0\nwidth = 3.0\ndepth = 1.0\n"
      "sheet_thickness = 0.1\ncount = 3\n[blocks]\nwidth = 0.6\nwidth_spread = 0.1\n";
  EXPECT_NO_THROW(parse_ridge(all3, "all3.toml"));
  const std::string doc = test::read_text(source_dir / "docs/meshing.md");
  for (const std::string* text : {&all2, &all3}) {
    std::istringstream in(*text);
    std::string line, table;
    while (std::getline(in, line)) {
      if (line.empty()) continue;
      if (line[0] == '[') {
        table = line.substr(1, line.find(']') - 1);
        continue;
      }
      const std::string key = cat("`", table, ".", line.substr(0, line.find(' ')), "`");
      EXPECT_THAT(doc, HasSubstr(key)) << key << " is not in docs/meshing.md";
    }
  }
}

// -------------------------------------------------------------- 2D keels

TEST(RidgeDeposition, KeelsForSeveralSeedsPassTheChecks) {
  const test::TempDir dir;
  for (std::uint64_t seed : {1, 2, 3}) {
    SCOPED_TRACE(cat("seed ", seed));
    const RidgeSpec s = small_keel(seed);
    const Keel2D keel = deposit_keel(s);
    const KeelCheck check = check_keel(keel, s);
    const auto file = dir / cat("keel_", seed, ".msh");
    const RidgeResult r = generate_ridge(s, file);
    const auto& m = r.mesh;
    const double tol = s.tolerance;

    // Blocks do not overlap by more than the tolerance (CGAL over the final
    // geometry). Every move of the deposition is exact and a pose that
    // overlaps beyond round-off is refused, so the overlap is round-off:
    // 1e-8 m, far below the 1e-4 m the issue allows.
    EXPECT_LE(check.max_overlap, 1e-8);
    EXPECT_LE(r.report.max_overlap, 1e-8);
    // Every block rests against something (deposition makes contacts) and
    // lies in the keel, x in [0, w], y in [-h, 0], within the tolerance.
    for (std::int32_t i = 0; i < keel.num_blocks(); ++i) {
      EXPECT_GE(check.touching[i], 1) << "block " << i;
      for (int k = 0; k < 4; ++k) {
        const double x = keel.blocks[8 * i + 2 * k], y = keel.blocks[8 * i + 2 * k + 1];
        EXPECT_TRUE(x >= -tol && x <= s.width + tol && y >= -s.depth - tol && y <= tol)
            << "block " << i << " corner (" << x << ", " << y << ")";
      }
    }
    // Porosity within 2 percentage points of the target (the check), and the
    // reported value is that of the mesh: 1 - ice area / (w h), up to the
    // vertices the fuzzy fragments may move by the tolerance (tol x the
    // perimeter of all blocks, < 1e-4 of the keel area here).
    EXPECT_NEAR(r.report.porosity, *s.porosity, s.porosity_tolerance);
    double ice = 0;
    for (std::int32_t c = 0; c < m.num_cells(); ++c)
      if (m.material_names()[m.body_material()[m.cell_body()[c]]] == "ice")
        ice += mesh::cell_measure(m, c);
    EXPECT_NEAR(1 - ice / (s.width * s.depth), r.report.porosity, 1e-4);
    // Bodies: the blocks and the one layer section.
    EXPECT_EQ(m.num_bodies(), keel.num_blocks() + 1);
    // Every bond facet is conforming: paired nodes coincide exactly (the
    // mesh was conforming, so the split copies the same coordinates).
    EXPECT_NO_THROW(mesh::check_bond_facets(m, 0.0, "keel"));
    // Every contact longer than the minimum bond length is a freeze bond:
    // the bond facets' total length equals the CGAL contact lengths, within
    // the tolerance per contact (vertices may move by it).
    double contact_length = 0;
    std::int32_t long_contacts = 0;
    for (const auto& c : check.contacts)
      if (c.b < keel.num_blocks() + 1 && c.length >= s.min_bond_length)
        contact_length += c.length, ++long_contacts;
    EXPECT_GT(long_contacts, keel.num_blocks() / 4); // a bonded keel, not a loose pile
    EXPECT_EQ(r.report.bonds, long_contacts);
    EXPECT_NEAR(r.report.bond_length, contact_length, 4 * tol * long_contacts);
    std::int32_t unnamed = 0;
    for (auto id : m.bonds().interface_id) unnamed += m.interface_names()[id] == "default";
    EXPECT_EQ(unnamed, 0);
    // No feature shorter than the minimum bond length (the deposition
    // refuses them): no edge shorter, so no sliver elements. 13 degrees is
    // below the worst seen over many seeds (about 12.5 at 0.05 m features
    // next to 0.3 m elements).
    EXPECT_GE(r.report.quality.min_edge, s.min_bond_length * (1 - 1e-6));
    EXPECT_GE(r.report.quality.min_angle_deg, 10.0);
  }
}

// The blocks a chain of freeze bonds joins to the layer, against a
// breadth-first search of our own over the CGAL contacts; with
// ridge.unattached = "remove" the mesh holds exactly those, and every one
// of them is then attached.
TEST(RidgeDeposition, UnattachedBlocksAreFoundAndRemoved) {
  const test::TempDir dir;
  RidgeSpec s = small_keel(2);
  const Keel2D keel = deposit_keel(s);
  const KeelCheck check = check_keel(keel, s);
  const auto attached = attached_blocks(keel, check, s);
  const std::int32_t nb = keel.num_blocks();
  ASSERT_EQ(static_cast<std::int32_t>(attached.size()), nb);
  // Our own: repeat "a block with a bond to the layer or an attached block
  // is attached" until nothing changes.
  std::vector<std::uint8_t> mine(static_cast<std::size_t>(nb), 0);
  for (bool changed = true; changed;) {
    changed = false;
    for (const auto& c : check.contacts) {
      if (c.length < s.min_bond_length) continue;
      const bool a_in = c.a >= nb || mine[c.a], b_in = c.b >= nb || mine[c.b];
      if (a_in && c.b < nb && !mine[c.b]) mine[c.b] = 1, changed = true;
      if (b_in && c.a < nb && !mine[c.a]) mine[c.a] = 1, changed = true;
    }
  }
  EXPECT_EQ(attached, mine);
  const auto loose = std::count(attached.begin(), attached.end(), 0);
  ASSERT_GT(loose, 0) << "the test needs a keel with loose blocks";
  ASSERT_LT(loose, nb);

  const RidgeResult kept = generate_ridge(s, dir / "kept.msh");
  EXPECT_EQ(kept.report.unattached, loose);
  EXPECT_FALSE(kept.report.unattached_removed);
  s.remove_unattached = true;
  const RidgeResult r = generate_ridge(s, dir / "removed.msh");
  EXPECT_TRUE(r.report.unattached_removed);
  EXPECT_EQ(r.report.blocks, nb - loose);
  EXPECT_EQ(r.mesh.num_bodies(), nb - loose + 1);
  EXPECT_GT(r.report.porosity, kept.report.porosity);
  // The kept blocks' area: the keel's less the removed blocks' (l t each).
  const Keel2D left = keep_blocks(keel, attached);
  EXPECT_NEAR(left.porosity, r.report.porosity, 1e-4);
  const KeelCheck again = check_keel(left, s);
  const auto all = attached_blocks(left, again, s);
  EXPECT_EQ(std::count(all.begin(), all.end(), 0), 0);
  EXPECT_NE(describe(r.report).find("removed, porosity"), std::string::npos);
}

// ridge.prefer = "bonded": the deposition keeps the highest pose bonded to
// the keel, so (nearly) every block is joined to the layer by freeze bonds,
// where the highest-resting pose leaves many on corners; the porosity
// target is still met and the mesh passes every check of generate_ridge.
TEST(RidgeDeposition, PreferringBondedPosesJoinsTheBlocksToTheLayer) {
  const test::TempDir dir;
  for (std::uint64_t seed : {1, 2, 3}) {
    SCOPED_TRACE(cat("seed ", seed));
    RidgeSpec s = small_keel(seed);
    s.candidates = 32;
    const Keel2D highest = deposit_keel(s);
    const auto a0 = attached_blocks(highest, check_keel(highest, s), s);
    s.prefer_bonded = true;
    const Keel2D bonded = deposit_keel(s);
    const auto a1 = attached_blocks(bonded, check_keel(bonded, s), s);
    const auto loose0 = std::count(a0.begin(), a0.end(), 0);
    const auto loose1 = std::count(a1.begin(), a1.end(), 0);
    EXPECT_LE(loose1, loose0);
    // At most one block in twenty left loose (none in these keels).
    EXPECT_LE(20 * loose1, bonded.num_blocks());
    EXPECT_NEAR(bonded.porosity, *s.porosity, s.porosity_tolerance);
    const RidgeResult r = generate_ridge(s, dir / cat("bonded_", seed, ".msh"));
    EXPECT_EQ(r.report.unattached, loose1);
  }
  // At least one of the keels has loose blocks without the preference, so
  // that the comparison above means something.
  RidgeSpec s = small_keel(1);
  s.candidates = 8;
  const Keel2D k = deposit_keel(s);
  const auto a = attached_blocks(k, check_keel(k, s), s);
  EXPECT_GT(std::count(a.begin(), a.end(), 0), 0);
}

// ridge.anchor: the keel of scenes/punch2d.toml (20 m x 4 m, 2 m indentor)
// for seeds 2 and 5, whose rubble under the indentor hangs from the
// indentor's section alone (seed 2: one block bonded to it, joined to
// nothing else) or is not bonded to it at all (seed 5). With every section
// an anchor ("layer") the report counts them and warns; with "fixed" the
// deposition prefers poses joined to the fixed sections, so seed 2's keel
// holds a block bonded to the indentor's section and, by a chain that
// avoids it, to the fixed layer (checked by a search of our own over the
// CGAL contacts), and seed 5's keel, which still has none, is refused.
TEST(RidgeDeposition, FixedAnchorsJoinThePlugToTheFixedLayer) {
  const test::TempDir dir;
  RidgeSpec s = small_keel(2); // its blocks, in the scene's keel
  s.width = 20;
  s.depth = 4;
  s.consolidated_thickness = 0.6;
  s.indentor_width = 2;
  s.element_size = 0.25;
  s.porosity = 0.35;
  s.candidates = 32;
  s.prefer_bonded = true;
  s.remove_unattached = true;
  s.min_bond_length = 0.15;
  // Our own: the blocks joined to sections 0 and 2 (not 1, the indentor's)
  // by bonds between blocks; and those bonded to section 1.
  auto joined_and_on_section = [&](const Keel2D& k) {
    const KeelCheck c = check_keel(k, s);
    const std::int32_t nb = k.num_blocks();
    std::vector<std::uint8_t> in(static_cast<std::size_t>(nb), 0), on(in);
    for (bool changed = true; changed;) {
      changed = false;
      for (const auto& e : c.contacts) {
        if (e.length < s.min_bond_length) continue;
        auto anchored = [&](std::int32_t x) { return x == nb || x == nb + 2 || (x < nb && in[x]); };
        for (auto [x, y] : {std::pair{e.a, e.b}, std::pair{e.b, e.a}})
          if (y < nb && !in[y] && anchored(x)) in[y] = 1, changed = true;
        if (e.a == nb + 1 && e.b < nb) on[e.b] = 1;
        if (e.b == nb + 1 && e.a < nb) on[e.a] = 1;
      }
    }
    std::int32_t n_on = 0, n_joined = 0;
    for (std::int32_t i = 0; i < nb; ++i) n_on += on[i], n_joined += on[i] && in[i];
    return std::pair{n_on, n_joined};
  };
  const RidgeResult layer = generate_ridge(s, dir / "layer.msh");
  EXPECT_EQ(layer.report.section_blocks, 1);
  EXPECT_EQ(layer.report.section_blocks_attached, 0);
  EXPECT_THAT(describe(layer.report), HasSubstr("warning: the rubble under the indentor hangs"));
  s.anchor_fixed = true;
  const Keel2D fixed_keel = deposit_keel(s);
  const auto [on, joined] = joined_and_on_section(fixed_keel);
  EXPECT_GT(joined, 0);
  const RidgeResult fixed = generate_ridge(s, dir / "fixed.msh");
  EXPECT_EQ(fixed.report.section_blocks, on);
  EXPECT_EQ(fixed.report.section_blocks_attached, joined);
  EXPECT_THAT(describe(fixed.report), Not(HasSubstr("warning")));
  // The "layer" keel checked the same way: its one block on the section
  // is joined to nothing else.
  s.anchor_fixed = false;
  const auto [on0, joined0] = joined_and_on_section(deposit_keel(s));
  EXPECT_EQ(on0, 1);
  EXPECT_EQ(joined0, 0);
  s.anchor_fixed = true;
  s.seed = 5;
  EXPECT_THAT(input_error([&] { generate_ridge(s, dir / "five.msh"); }),
              HasSubstr("none of the 0 blocks bonded to the indentor's section is joined to the "
                        "fixed layer by freeze bonds (ridge.anchor = \"fixed\", seed 5)"));
}

TEST(RidgeDeposition, SameSeedSameFileByteForByte) {
  const test::TempDir dir;
  const RidgeSpec s = small_keel(7);
  generate_ridge(s, dir / "a.msh");
  generate_ridge(s, dir / "b.msh");
  const auto a = test::read_text(dir / "a.msh"), b = test::read_text(dir / "b.msh");
  ASSERT_GT(a.size(), 1000u);
  EXPECT_TRUE(a == b) << "the same seed gave different files";
  generate_ridge(small_keel(8), dir / "c.msh");
  EXPECT_FALSE(a == test::read_text(dir / "c.msh")) << "another seed gave the same file";
}

TEST(RidgeDeposition, UnreachablePorosityIsAClearError) {
  RidgeSpec s = small_keel(1);
  s.porosity = 0.15; // far below what deposition packs with these blocks
  const auto e = input_error([&] { deposit_keel(s); });
  EXPECT_THAT(
      e, HasSubstr("key 'ridge.porosity' = 0.15: sequential deposition cannot reach this target"));
  EXPECT_THAT(e, HasSubstr("was full with"));
  EXPECT_THAT(e, HasSubstr("raise ridge.candidates"));
  // Without a target the keel is filled and its porosity reported: the
  // same value the error named.
  s.porosity.reset();
  const auto keel = deposit_keel(s);
  EXPECT_THAT(e, HasSubstr(cat("at porosity ", fmt_g(keel.porosity, 4))));
  // More candidates per block pack denser (the documented control).
  s.candidates = 1;
  EXPECT_GT(deposit_keel(s).porosity, keel.porosity);
}

TEST(RidgeDeposition, TheIndentorSectionIsCutFromTheLayer) {
  // Thesis Fig. 4.9: the layer in three sections, the cuts are shared faces
  // of interface 'cut' (2 x the layer thickness of facets), the top of the
  // middle section is 'indentor', the rest 'top'.
  RidgeSpec s = small_keel(2);
  s.indentor_width = 2;
  const test::TempDir dir;
  const auto r = generate_ridge(s, dir / "indentor.msh");
  const auto& m = r.mesh;
  std::map<std::string, double> length;
  const auto& b = m.bonds();
  for (std::size_t f = 0; f < b.size(); ++f) {
    const auto p = m.point(b.nodes_a[2 * f]), q = m.point(b.nodes_a[2 * f + 1]);
    length[m.interface_names()[b.interface_id[f]]] += std::hypot(p[0] - q[0], p[1] - q[1]);
  }
  // Straight cuts of exact length: round-off only.
  EXPECT_NEAR(length["cut"], 2 * s.consolidated_thickness, 1e-9);
  const auto* ind = m.find_boundary("indentor");
  const auto* top = m.find_boundary("top");
  ASSERT_TRUE(ind && top);
  auto facets_length = [&](const mesh::BoundaryGroup& g) {
    double l = 0;
    for (auto f : g.facets) {
      const auto n = m.facet_node_ids(f);
      const auto p = m.point(n[0]), q = m.point(n[1]);
      l += std::hypot(p[0] - q[0], p[1] - q[1]);
    }
    return l;
  };
  EXPECT_NEAR(facets_length(*ind), s.indentor_width, 1e-9);
  EXPECT_NEAR(facets_length(*top), s.width - s.indentor_width, 1e-9);
  EXPECT_EQ(r.body_of.size(), static_cast<std::size_t>(r.report.blocks + 3));
}

TEST(RidgeDeposition, TheKeelImportsIntoTheMechanics) {
  // The generated mesh goes through the scene's mesh import (cell, bond and
  // material checks), and no two triangles of different bodies overlap, so
  // the first contact evaluation sees no spurious penetration. The
  // tolerance: an overlap of ridge.tolerance along a whole element edge.
  const test::TempDir dir;
  const RidgeSpec spec = small_keel(3);
  generate_ridge(spec, dir / "keel.msh");
  const std::string scene =
      cat("[scene]\nname = \"keel\"\n[mesh]\nfile = \"", (dir / "keel.msh").string(),
          "\"\n[materials.ice]\ndensity = 920.0\nyoung = 5.0e9\n"
          "[materials.consolidated]\ndensity = 920.0\nyoung = 5.0e9\n");
  const auto s = scene::parse_scene(scene, "keel.toml", dir);
  const auto m = scene::build_mesh(s);
  const auto& cells = m.cells();
  std::vector<std::array<double, 6>> tri(m.num_cells());
  std::vector<std::array<double, 4>> box(m.num_cells());
  for (std::int32_t c = 0; c < m.num_cells(); ++c) {
    const auto n = cells.links(c);
    for (int i = 0; i < 3; ++i)
      tri[c][2 * i] = m.point(n[i])[0], tri[c][2 * i + 1] = m.point(n[i])[1];
    box[c] = {
        std::min({tri[c][0], tri[c][2], tri[c][4]}), std::min({tri[c][1], tri[c][3], tri[c][5]}),
        std::max({tri[c][0], tri[c][2], tri[c][4]}), std::max({tri[c][1], tri[c][3], tri[c][5]})};
  }
  double worst = 0;
  for (std::int32_t c = 0; c < m.num_cells(); ++c)
    for (std::int32_t d = c + 1; d < m.num_cells(); ++d) {
      if (m.cell_body()[c] == m.cell_body()[d]) continue;
      if (box[d][0] > box[c][2] || box[c][0] > box[d][2] || box[d][1] > box[c][3] ||
          box[c][1] > box[d][3])
        continue;
      worst = std::max(worst, contact::overlap_area(tri[c], tri[d]));
    }
  EXPECT_LE(worst, spec.tolerance * spec.element_size);

  // ... and runs a few hundred steps stably in the 2D FEM-DEM with freeze
  // bonds, gravity and water: the state stays finite, overlaps stay small,
  // and the energy residual stays within 1e-6 of the potential energies.
  // (Buoyancy is a body force on the current submerged area: exactly
  // conservative for rigid motions, off by the order of the strain, ~1e-6
  // here, for deformation; the energy set in motion in 300 steps is far
  // smaller than the potentials, so it is not the scale.)
  const auto sb = scene::parse_scene(
      scene + "[interfaces.freeze]\nsigma_cr = 1.0e5\ntau_cr = 1.0e5\nfracture_energy = 10.0\n"
              "[environment]\nwater = true\nwater_level = 0.0\n",
      "keel.toml", dir);
  const auto mb = scene::build_mesh(sb);
  solve::Model2D model(mb, solve::model_setup(sb, mb));
  ASSERT_TRUE(model.has_bonds());
  const double dt = 0.5 * model.step_limits().limit();
  for (int i = 0; i <= 300; ++i) {
    if (i == 300) model.request_energy();
    model.step(dt);
  }
  const auto& e = model.energies();
  EXPECT_LT(std::abs(e.residual), 1e-6 * (std::abs(e.gravity) + std::abs(e.buoyancy)));
  EXPECT_GT(e.kinetic, 0.0); // it does move (gravity and buoyancy are not in balance)
  for (double v : model.x()) ASSERT_TRUE(std::isfinite(v));
  EXPECT_LT(model.max_overlap_ratio(), 0.1);
}

// ------------------------------------------------------------- 3D basins

TEST(RidgeBasin, RandomPlacementKeepsBlocksApartInTheBasin) {
  const RidgeSpec s = small_basin(4);
  const Basin3D basin = place_basin(s);
  ASSERT_EQ(basin.num_blocks(), s.count);
  // Every pair at least the tolerance apart (brute force over all pairs).
  EXPECT_GE(basin_min_gap(basin, 1.0), s.tolerance);
  // Every corner inside the basin, below the sheet (tolerance: round-off).
  double volume = 0;
  for (std::int32_t i = 0; i < basin.num_blocks(); ++i) {
    const double* b = basin.boxes.data() + 15 * i;
    volume += 8 * b[12] * b[13] * b[14];
    for (int k = 0; k < 8; ++k) {
      const double l[3] = {(k & 1 ? 1 : -1) * b[12], (k & 2 ? 1 : -1) * b[13],
                           (k & 4 ? 1 : -1) * b[14]};
      double x[3];
      for (int m = 0; m < 3; ++m)
        x[m] = b[m] + b[3 + 3 * m] * l[0] + b[4 + 3 * m] * l[1] + b[5 + 3 * m] * l[2];
      EXPECT_TRUE(x[0] >= -1e-12 && x[0] <= s.basin_length + 1e-12 && x[1] >= -1e-12 &&
                  x[1] <= s.basin_width + 1e-12 && x[2] >= -s.basin_depth - 1e-12 && x[2] <= 1e-12);
    }
  }
  EXPECT_NEAR(basin.porosity, 1 - volume / (s.basin_length * s.basin_width * s.basin_depth), 1e-12);
  // Meshed: one tet-meshed body per block and the sheet, no bonds, the
  // volumes placed (round-off: 1e-9 relative).
  const test::TempDir dir;
  const auto r = generate_ridge(s, dir / "basin.msh");
  EXPECT_EQ(r.mesh.gdim(), 3);
  EXPECT_EQ(r.mesh.cell_type(), mesh::CellType::tet4);
  EXPECT_EQ(r.mesh.num_bodies(), s.count + 1);
  EXPECT_EQ(r.mesh.bonds().size(), 0u);
  const double sheet = s.basin_length * s.basin_width * s.sheet_thickness;
  EXPECT_NEAR(r.report.quality.total_measure, volume + sheet, 1e-9 * (volume + sheet));
  ASSERT_TRUE(r.mesh.find_boundary("top"));
}

TEST(RidgeBasin, PorosityTargetAndReproducibility) {
  RidgeSpec s = small_basin(5);
  s.count = 0;
  // Random sequential placement of randomly turned slabs jams early (their
  // excluded volume is many times their own): 0.9 is reachable here.
  s.porosity = 0.9;
  const test::TempDir dir;
  const auto a = generate_ridge(s, dir / "a.msh");
  // Placement stops at the target, within one block's share of the volume.
  EXPECT_NEAR(a.report.porosity, 0.9, s.porosity_tolerance);
  EXPECT_LE(a.report.porosity, 0.9);
  generate_ridge(s, dir / "b.msh");
  EXPECT_TRUE(test::read_text(dir / "a.msh") == test::read_text(dir / "b.msh"));
  // Random placement jams far above real rubble porosities: a clear error.
  s.porosity = 0.3;
  s.max_failures = 100;
  EXPECT_THAT(input_error([&] { place_basin(s); }),
              HasSubstr("random sequential placement cannot reach this target"));
}

// -------------------------------------------------------- geometry scripts

TEST(RidgeScripts, Punch2dIsTheFig49Domain) {
  // w = 10, h = 3, layer 0.6, indentor 2, blocks 1 x 0.5 in running bond.
  const auto m = mesh::mesh_geo(source_dir / "meshing/punch2d.geo", {});
  EXPECT_EQ(m.num_bodies(), 3 + 3 * 10 + 3 * 11);
  std::map<std::string, double> length;
  const auto& b = m.bonds();
  for (std::size_t f = 0; f < b.size(); ++f) {
    const auto p = m.point(b.nodes_a[2 * f]), q = m.point(b.nodes_a[2 * f + 1]);
    length[m.interface_names()[b.interface_id[f]]] += std::hypot(p[0] - q[0], p[1] - q[1]);
  }
  // Freeze: 3 rows of 9 and 3 rows of 10 vertical joints of 0.5 m, 5 row
  // interfaces of 10 m and the 10 m under the layer; cut: 2 x 0.6 m; no
  // unnamed shared facet. Exact lengths: round-off.
  EXPECT_NEAR(length["freeze"], (27 + 30) * 0.5 + 5 * 10 + 10, 1e-9);
  EXPECT_NEAR(length["cut"], 1.2, 1e-9);
  EXPECT_EQ(length.count("default"), 0u);
  for (const char* g : {"top", "indentor", "left", "right", "bottom"})
    EXPECT_TRUE(m.find_boundary(g)) << g;
  EXPECT_NEAR(mesh::quality(m).total_measure, 10 * 3.6, 1e-9);
}

TEST(RidgeScripts, Basin3dHasBlocksUnderTheSheet) {
  const auto m = mesh::mesh_geo(source_dir / "meshing/basin3d.geo", {});
  EXPECT_EQ(m.gdim(), 3);
  EXPECT_EQ(m.num_bodies(), 10);
  EXPECT_EQ(m.bonds().size(), 0u); // no block touches another or the sheet
  // Sheet 1.2 x 0.6 x 0.04 and nine 0.2 x 0.1 x 0.04 blocks; round-off.
  EXPECT_NEAR(mesh::quality(m).total_measure, 1.2 * 0.6 * 0.04 + 9 * 0.2 * 0.1 * 0.04, 1e-9);
  EXPECT_TRUE(m.find_boundary("top"));
}

// ------------------------------------------------------------------- CLI

TEST(RidgeCli, MeshesARidgeFileAndStillMeshesGeoScripts) {
  const test::TempDir dir;
  std::ofstream(dir / "ridge.toml") << ridge_toml;
  auto r = test::run_cli(
      cat("mesh ", (dir / "ridge.toml").string(), " -o ", (dir / "keel.msh").string()));
  EXPECT_EQ(r.code, 0) << r.out;
  EXPECT_THAT(r.out, HasSubstr("2D ridge"));
  EXPECT_THAT(r.out, HasSubstr("porosity"));
  EXPECT_THAT(r.out, HasSubstr("freeze bonds"));
  EXPECT_TRUE(std::filesystem::exists(dir / "keel.msh"));
  // Bad input: exit code 2, the key named.
  std::ofstream(dir / "settled.toml")
      << replace(ridge_toml, "dimension = 2", "dimension = 2\nplacement = \"settled\"");
  r = test::run_cli(
      cat("mesh ", (dir / "settled.toml").string(), " -o ", (dir / "x.msh").string()));
  EXPECT_EQ(r.code, 2);
  EXPECT_THAT(r.out, HasSubstr("key 'ridge.placement'"));
  // The .geo path still works.
  r = test::run_cli(cat("mesh builtin:punch2d.geo -o ", (dir / "punch.msh").string()));
  EXPECT_EQ(r.code, 0) << r.out;
  EXPECT_THAT(r.out, HasSubstr("66 bodies"));
}
