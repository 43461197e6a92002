// Bad input ends in rubble::InputError with a message that names the file
// and the place, never in a crash or a silently wrong model: .msh files
// that gmsh's reader would trust (negative, zero, too large or garbage
// tags, truncated sections, counts that do not match), second-order bond
// interfaces whose mid-side nodes are not shared, and scene values that the
// reader refused with a wrong reason or accepted.
#include "rubble/analysis/sweep.h"
#include "rubble/common/error.h"
#include "rubble/common/format.h"
#include "rubble/io/checkpoint.h"
#include "rubble/mesh/Mesh.h"
#include "rubble/mesh/gmsh_io.h"
#include "rubble/mesh/msh_check.h"
#include "rubble/mesh/quality.h"
#include "rubble/mesh/split.h"
#include "rubble/scene/Scene.h"
#include "tests/support/support.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <functional>
#include <sstream>
#include <string>
#include <vector>

using namespace rubble;
using ::testing::HasSubstr;
using ::testing::Not;

namespace {

std::string error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  }
  return "(no error)";
}

} // namespace

// The tests' input files, in a directory of each test's own.
class InputFiles : public ::testing::Test {
protected:
  std::filesystem::path temp_file(const std::string& name, const std::string& text) const {
    return test::write_text(tmp / name, text);
  }
  // The message of reading `text` as the file `name` (a .msh file).
  std::string msh_error(const std::string& name, const std::string& text) const {
    const auto file = temp_file(name, text);
    return error_of([&] { mesh::read_gmsh(file); });
  }

  const test::TempDir tmp;
};
using MshCheck = InputFiles;
using BondTri6 = InputFiles;
using SceneValues = InputFiles;

namespace {

// MSH 4.1: two triangles on one surface (block:ice), nodes 1-4 on lines
// 15-22; the $Elements section is appended.
const std::string head41 = R"($MeshFormat
4.1 0 8
$EndMeshFormat
$PhysicalNames
1
2 1 "block:ice"
$EndPhysicalNames
$Entities
0 0 1 0
1 -1 -1 0 2 2 0 1 1 0
$EndEntities
$Nodes
1 4 1 4
2 1 0 4
1
2
3
4
0 0 0
1 0 0
1 1 0
0 1 0
$EndNodes
)";

// The $Elements section of head41 with the second triangle's line (line 28).
std::string elements41(const std::string& second, const std::string& header = "1 2 1 2") {
  return "$Elements\n" + header + "\n2 1 2 2\n1 1 2 3\n" + second + "\n$EndElements\n";
}

// MSH 2.2: the same two triangles; the second one's line (line 18) is given.
std::string msh22(const std::string& second, const std::string& count = "2") {
  return "$MeshFormat\n2.2 0 8\n$EndMeshFormat\n$PhysicalNames\n1\n2 1 \"block:ice\"\n"
         "$EndPhysicalNames\n$Nodes\n4\n1 0 0 0\n2 1 0 0\n3 1 1 0\n4 0 1 0\n$EndNodes\n"
         "$Elements\n" +
         count + "\n1 2 2 1 1 1 2 3\n" + second + "\n$EndElements\n";
}

} // namespace

TEST_F(MshCheck, WellFormedFilesPass) {
  const auto a = temp_file("ok41.msh", head41 + elements41("2 1 3 4"));
  EXPECT_EQ(mesh::read_gmsh(a).num_cells(), 2);
  const auto b = temp_file("ok22.msh", msh22("2 2 2 1 1 1 3 4"));
  EXPECT_EQ(mesh::read_gmsh(b).num_cells(), 2);
  // Blank lines, CRLF line ends and sparse tags are fine.
  std::string crlf;
  for (char c : head41 + "\n" + elements41("7 1 3 4", "1 2 1 7")) {
    if (c == '\n') crlf += '\r';
    crlf += c;
  }
  EXPECT_EQ(mesh::read_gmsh(temp_file("crlf.msh", crlf)).num_cells(), 2);
}

TEST_F(MshCheck, BadNodeTagsInAnElementAreNamed) {
  // A negative node tag crashed gmsh's reader (tags -1, -4) or was read as
  // another node (-3, -5); 2^32 + 1 was read as node 1.
  for (const char* t : {"-1", "-3", "-4", "-5", "0", "2147483648", "4294967297"}) {
    SCOPED_TRACE(t);
    const std::string msg = msh_error("node_tag.msh", head41 + elements41(cat("2 1 ", t, " 4")));
    EXPECT_THAT(msg, HasSubstr(cat("node_tag.msh:28: element 2: node tag ", t,
                                   " is out of range (must be an integer from 1 to 2147483647)")));
  }
  EXPECT_THAT(msh_error("beyond.msh", head41 + elements41("2 1 9 4")),
              HasSubstr("beyond.msh:28: element 2 names node tag 9, which $Nodes does not define"));
  EXPECT_THAT(msh_error("garbage.msh", head41 + elements41("2 1 x 4")),
              HasSubstr("garbage.msh:28: element 2: node tag 'x' is not an integer"));
  EXPECT_THAT(msh_error("fraction.msh", head41 + elements41("2 1 3.5 4")),
              HasSubstr("fraction.msh:28: element 2: node tag '3.5' is not an integer"));
  EXPECT_THAT(msh_error("huge.msh", head41 + elements41("2 1 99999999999999999999 4")),
              HasSubstr("huge.msh:28: element 2: node tag '99999999999999999999' is not an "
                        "integer from 1 to 2147483647"));
  EXPECT_THAT(msh_error("short.msh", head41 + elements41("2 1 3")),
              HasSubstr("short.msh:28: element 2 (3-node triangle) lists 2 node tags, expected 3"));
  // The same in MSH 2.2.
  EXPECT_THAT(msh_error("neg22.msh", msh22("2 2 2 1 1 1 -3 4")),
              HasSubstr("neg22.msh:18: element 2: node tag -3 is out of range"));
  EXPECT_THAT(msh_error("beyond22.msh", msh22("2 2 2 1 1 1 3 9")),
              HasSubstr("beyond22.msh:18: element 2 names node tag 9, which $Nodes does not "
                        "define"));
  EXPECT_THAT(msh_error("tags22.msh", msh22("2 2 2 1 -1 1 3 4")),
              HasSubstr("tags22.msh:18: element 2: elementary tag -1 is out of range"));
}

TEST_F(MshCheck, TruncatedSectionsAndWrongCounts) {
  EXPECT_THAT(msh_error("truncated.msh", head41 + "$Elements\n1 2 1 2\n2 1 2 2\n1 1 2 3\n"),
              HasSubstr("truncated.msh: the file ends inside $Elements after 1 of its 2 elements "
                        "(truncated?)"));
  EXPECT_THAT(msh_error("no_end.msh", head41 + "$Elements\n1 2 1 2\n2 1 2 2\n1 1 2 3\n2 1 3 4\n"),
              HasSubstr("no_end.msh: the file ends inside $Elements (no $EndElements)"));
  EXPECT_THAT(msh_error("too_few.msh", head41 + elements41("2 1 3 4", "1 3 1 3")),
              HasSubstr("too_few.msh:25: the header gives 3 elements, the blocks hold 2"));
  EXPECT_THAT(msh_error("blocks.msh", head41 + elements41("2 1 3 4", "1 1 1 1")),
              HasSubstr("blocks.msh:26: the element blocks hold more than the 1 elements the "
                        "header gives"));
  const std::string three = "$Elements\n1 3 1 3\n2 1 2 3\n1 1 2 3\n2 1 3 4\n$EndElements\n";
  EXPECT_THAT(msh_error("count.msh", head41 + three),
              HasSubstr("count.msh:29: $Elements ends after 2 of its 3 elements (truncated, or "
                        "its counts are wrong)"));
  const std::string one = "$Elements\n1 1 1 1\n2 1 2 1\n1 1 2 3\n2 1 3 4\n$EndElements\n";
  EXPECT_THAT(msh_error("too_many.msh", head41 + one),
              HasSubstr("too_many.msh:28: expected $EndElements, got '2 1 3 4'"));
  EXPECT_THAT(msh_error("range.msh", head41 + elements41("2 1 3 4", "1 2 1 5")),
              HasSubstr("range.msh:25: the header gives the element tags as 1 to 5, but they run "
                        "from 1 to 2"));
  // The header's node count was read as the size of gmsh's tables (a heap
  // overflow for 0).
  std::string nodes = head41;
  nodes.replace(nodes.find("1 4 1 4"), 7, "1 0 1 4");
  EXPECT_THAT(msh_error("node_count.msh", nodes + elements41("2 1 3 4")),
              HasSubstr("node_count.msh:14: the node blocks hold more than the 0 nodes"));
  std::string dup = head41;
  dup.replace(dup.find("\n3\n4\n"), 5, "\n3\n3\n");
  EXPECT_THAT(msh_error("dup.msh", dup + elements41("2 1 3 4")),
              HasSubstr("dup.msh:18: node tag 3 is defined twice (also on line 17)"));
  std::string nan = head41;
  nan.replace(nan.find("\n1 1 0\n"), 7, "\n1 nan 0\n");
  EXPECT_THAT(msh_error("nan.msh", nan + elements41("2 1 3 4")),
              HasSubstr("nan.msh:21: node 3: coordinate 'nan' is not a finite number"));
  EXPECT_THAT(msh_error("count22.msh", msh22("2 2 2 1 1 1 3 4", "3")),
              HasSubstr("count22.msh:19: $Elements ends after 2 of its 3 elements"));
  EXPECT_THAT(msh_error("no_elements.msh", head41), HasSubstr("no_elements.msh: no $Elements"));
}

TEST_F(MshCheck, BlocksTypesAndSections) {
  EXPECT_THAT(msh_error("entity.msh", head41 + "$Elements\n1 2 1 2\n2 7 2 2\n1 1 2 3\n2 1 3 "
                                               "4\n$EndElements\n"),
              HasSubstr("entity.msh:26: element block on entity (dimension 2, tag 7), which "
                        "$Entities does not declare"));
  EXPECT_THAT(msh_error("type.msh", head41 + "$Elements\n1 2 1 2\n2 1 999 2\n1 1 2 3\n2 1 3 "
                                             "4\n$EndElements\n"),
              HasSubstr("type.msh:26: element type 999 is not a gmsh element type rubble knows"));
  EXPECT_THAT(msh_error("dim.msh", head41 + "$Elements\n1 2 1 2\n1 1 2 2\n1 1 2 3\n2 1 3 "
                                            "4\n$EndElements\n"),
              HasSubstr("dim.msh:26: a block on an entity of dimension 1 holds elements of type 2 "
                        "(3-node triangle, dimension 2)"));
  EXPECT_THAT(
      msh_error("data.msh", head41 + elements41("2 1 3 4") + "$NodeData\n0\n0\n0\n$EndNodeData\n"),
      HasSubstr("data.msh:30: section '$NodeData' is not read by rubble"));
  std::string binary = head41;
  binary.replace(binary.find("4.1 0 8"), 7, "4.1 1 8");
  EXPECT_THAT(msh_error("binary.msh", binary), HasSubstr("binary.msh:2: binary .msh files are not "
                                                         "read"));
  std::string v40 = head41;
  v40.replace(v40.find("4.1 0 8"), 7, "4 0 8");
  EXPECT_THAT(msh_error("v40.msh", v40), HasSubstr("v40.msh:2: MSH version '4' is not read"));
  EXPECT_THAT(msh_error("names.msh", "$MeshFormat\n4.1 0 8\n$EndMeshFormat\n$PhysicalNames\n1\n2 "
                                     "1 block:ice\n$EndPhysicalNames\n"),
              HasSubstr("names.msh:6: the name of physical group (dimension 2, tag 1) must be in "
                        "double quotes"));
}

TEST_F(MshCheck, MutatedFilesNeverReachGmsh) {
  // Every number of the small file replaced by each of a few bad values:
  // either the checker refuses the file or the file is still well formed
  // (gmsh then reads it without an error of its own).
  const std::string good = head41 + elements41("2 1 3 4");
  std::vector<std::string> lines;
  for (std::size_t p = 0, q; p < good.size(); p = q + 1) {
    q = good.find('\n', p);
    lines.push_back(good.substr(p, q - p));
  }
  int refused = 0;
  for (std::size_t l = 0; l < lines.size(); ++l) {
    if (lines[l][0] == '$' || lines[l].find('"') != std::string::npos) continue;
    std::vector<std::string> tokens;
    std::istringstream in(lines[l]);
    for (std::string t; in >> t;) tokens.push_back(t);
    for (std::size_t t = 0; t < tokens.size(); ++t)
      for (const char* v : {"-1", "0", "2147483648", "x", "nan"}) {
        std::string text;
        for (std::size_t k = 0; k < lines.size(); ++k) {
          if (k != l) {
            text += lines[k];
            text += '\n';
            continue;
          }
          for (std::size_t j = 0; j < tokens.size(); ++j) {
            if (j) text += ' ';
            text += j == t ? std::string_view(v) : std::string_view(tokens[j]);
          }
          text += '\n';
        }
        SCOPED_TRACE(text);
        const std::string msg = msh_error("mutated.msh", text);
        EXPECT_THAT(msg, Not(HasSubstr("gmsh could not")));
        refused += msg != "(no error)";
      }
  }
  EXPECT_GT(refused, 100);
}

// ---------------------------------------------------------------------------
// Second-order bond interfaces

namespace {

// Two tri6 triangles, (0,0) (1,0) (0,1) on surface 1 and (1,0) (1,1) (0,1)
// on surface 2, each a block of ice, their shared edge a bond:freeze line3.
// `mid` is the line of the second triangle, whose third mid-side node is on
// the shared edge: node 6 shares it, node 10 is a copy of it at `copy`.
std::string tri6_pair(const std::string& mid, const std::string& copy) {
  return R"($MeshFormat
4.1 0 8
$EndMeshFormat
$PhysicalNames
2
1 3 "bond:freeze"
2 1 "block:ice"
$EndPhysicalNames
$Entities
0 1 2 0
1 0 0 0 1 1 0 1 3 0
1 0 0 0 1 1 0 1 1 0
2 0 0 0 1 1 0 1 1 0
$EndEntities
$Nodes
1 10 1 10
2 1 0 10
1
2
3
4
5
6
7
8
9
10
0 0 0
1 0 0
0 1 0
1 1 0
0.5 0 0
0.5 0.5 0
0 0.5 0
1 0.5 0
0.5 1 0
)" + copy +
         R"(
$EndNodes
$Elements
3 3 1 3
1 1 8 1
1 2 3 6
2 1 9 1
2 1 2 3 5 6 7
2 2 9 1
)" + mid +
         R"(
$EndElements
)";
}

} // namespace

TEST_F(BondTri6, SharedMidSideNodesMakeThreeNodePairs) {
  const auto file = temp_file("tri6_ok.msh", tri6_pair("3 2 4 3 8 9 6", "0.5 0.5 0"));
  const mesh::Mesh m = mesh::read_gmsh(file);
  ASSERT_EQ(m.bonds().size(), 1u);
  ASSERT_EQ(m.bonds().nodes_b.size(), 3u);
  for (auto n : m.bonds().nodes_b) EXPECT_GE(n, 0);
  EXPECT_NO_THROW(mesh::check_bond_facets(m, 0.0, "tri6_ok.msh"));
}

TEST_F(BondTri6, MidSideNodesNotSharedAreRefusedWithTheirPlace) {
  // A copy of the mid-side node at the same place, and one off the edge:
  // the facet matched by its corners left the mid-side node without a
  // partner (node -1, read out of bounds by check_bond_facets).
  for (const char* copy : {"0.5 0.5 0", "0.55 0.5 0"}) {
    SCOPED_TRACE(copy);
    const auto file = temp_file("tri6_copy.msh", tri6_pair("3 2 4 3 8 9 10", copy));
    const std::string msg = error_of([&] { mesh::read_gmsh(file); });
    EXPECT_THAT(msg, HasSubstr("tri6_copy.msh: bond facet 0 (interface 'freeze', corners (1, 0), "
                               "(0, 1)) between bodies 0 and 1: the mid-side node at (0.5, 0.5) "
                               "of body 0 is not a node of body 1's cell (its mid-side node there "
                               "is at ("));
    EXPECT_THAT(msg, HasSubstr(copy[3] == '5' ? "at (0.55, 0.5))" : "at (0.5, 0.5))"));
  }
}

TEST_F(BondTri6, SplitRefusesUnsharedMidSideNodesInsideABodyToo) {
  // The same two cells in one body: not joined along the edge.
  mesh::ConformingMesh c;
  c.gdim = 2;
  c.type = mesh::CellType::tri6;
  c.x = {0,   0,   0, 1, 0,   0, 0, 1,   0, 1,   1, 0, 0.5, 0,   0,
         0.5, 0.5, 0, 0, 0.5, 0, 1, 0.5, 0, 0.5, 1, 0, 0.5, 0.5, 0};
  c.cells = {0, 1, 2, 4, 5, 6, 1, 3, 2, 7, 8, 9};
  c.cell_body = {0, 0};
  c.body_material = {0};
  c.material_names = {"ice"};
  EXPECT_THAT(error_of([&] { mesh::split_by_body(c); }),
              HasSubstr("body 0: cells 0 and 1 share the corners (1, 0), (0, 1) but not the "
                        "mid-side node at (0.5, 0.5)"));
  c.cell_body = {0, 1};
  c.body_material = {0, 0};
  EXPECT_THAT(error_of([&] { mesh::split_by_body(c); }),
              HasSubstr("bond facet 0 (interface 'default', corners (1, 0), (0, 1)) between "
                        "bodies 0 and 1: the mid-side node at (0.5, 0.5) of body 0"));
  c.cells[11] = 5; // shared: a bond facet of three pairs
  const mesh::Mesh m = mesh::split_by_body(c);
  ASSERT_EQ(m.bonds().size(), 1u);
  EXPECT_NO_THROW(mesh::check_bond_facets(m, 0.0, "split"));
}

TEST_F(BondTri6, CheckBondFacetsRefusesNodesOutsideTheMesh) {
  mesh::ConformingMesh c;
  c.gdim = 2;
  c.type = mesh::CellType::tri3;
  c.x = {0, 0, 0, 1, 0, 0, 0, 1, 0, 1, 1, 0};
  c.cells = {0, 1, 2, 1, 3, 2};
  c.cell_body = {0, 1};
  c.body_material = {0, 0};
  c.material_names = {"ice"};
  mesh::Mesh m = mesh::split_by_body(c);
  ASSERT_EQ(m.bonds().size(), 1u);
  m.bonds().nodes_b[1] = -1;
  EXPECT_THAT(error_of([&] { mesh::check_bond_facets(m, 1e-6, "m.msh"); }),
              HasSubstr("m.msh: bond facet 0 between bodies 0 and 1: its node pair 1 is"));
}

// ---------------------------------------------------------------------------
// Scene values

namespace {

const std::string scene_text = R"([scene]
name = "t"

[mesh]
file = "builtin:bond_pair.geo"

[materials.ice]
density = 920.0
young = 5e9
poisson = 0.3

[materials.wall]
motion = "velocity"
velocity = [0.0, -0.1]

[time]
duration = 0.5
)";

std::string scene_error(const std::vector<std::string>& sets, const std::string& extra = "") {
  return error_of(
      [&] { scene::parse_scene(scene_text + extra, "s.toml", RUBBLE_SOURCE_DIR, sets); });
}

} // namespace

TEST_F(SceneValues, RangeMessagesNameTheUpperBound) {
  // 1e308 was refused as "must be > 0".
  EXPECT_THAT(scene_error({"materials.ice.young=1e308"}),
              HasSubstr("--set materials.ice.young: key 'materials.ice.young' = 1e+308 [Pa] is out "
                        "of range: must be in (0, 1e+300]"));
  EXPECT_THAT(scene_error({"materials.ice.viscosity=-1"}),
              HasSubstr("key 'materials.ice.viscosity' = -1 [Pa s] is out of range: must be in "
                        "[0, 1e+300]"));
  EXPECT_THAT(scene_error({"materials.ice.poisson=0.5"}),
              HasSubstr("= 0.5 [-] is out of range: must be in (-1, 0.5)"));
  // An unbounded key takes any finite value.
  EXPECT_EQ(scene_error({"environment.water_level=-1e305"}), "(no error)");
}

TEST_F(SceneValues, NonFiniteAndSubnormalNumbersAreRefusedByKey) {
  EXPECT_THAT(scene_error({"materials.ice.young=1e-320"}),
              HasSubstr("key 'materials.ice.young' = 1e-320 is not a normal floating-point "
                        "number"));
  // Below the lower end of a range, or inside it: a subnormal is refused
  // for what it is.
  EXPECT_THAT(scene_error({"materials.ice.poisson=-1e-320"}),
              HasSubstr("key 'materials.ice.poisson' = -1e-320 is not a normal floating-point "
                        "number"));
  EXPECT_THAT(scene_error({"time.duration=inf"}),
              HasSubstr("key 'time.duration' = inf is not a finite number"));
  EXPECT_THAT(scene_error({"environment.water_level=nan"}),
              HasSubstr("key 'environment.water_level' = nan is not a finite number"));
  EXPECT_THAT(scene_error({"materials.wall.velocity=[1e-320, 0.0]"}),
              HasSubstr("key 'materials.wall.velocity': value 1e-320 is not a normal "
                        "floating-point number"));
  EXPECT_THAT(scene_error({"materials.wall.velocity=[0.0, -inf]"}),
              HasSubstr("key 'materials.wall.velocity': value -inf is not a finite number"));
  const std::string indentor = "\n[indentor]\nname = \"wall\"\n";
  EXPECT_THAT(scene_error({"indentor.snapshots=[0.01, 1e-310]"}, indentor),
              HasSubstr("key 'indentor.snapshots': value 1e-310 is not a normal floating-point "
                        "number"));
  // In the file: the place of the value.
  EXPECT_THAT(error_of([] {
                scene::parse_scene(scene_text + "\n[contact]\nmargin = 4e-315\n", "s.toml",
                                   RUBBLE_SOURCE_DIR);
              }),
              HasSubstr("s.toml:20:10: key 'contact.margin' = 4e-315 is not a normal"));
  // Zero stays allowed where the range allows it.
  EXPECT_EQ(scene_error({"materials.ice.viscosity=0", "contact.margin=0.0",
                         "materials.wall.velocity=[0.0, -0.0]"}),
            "(no error)");
}

TEST_F(SceneValues, DurationShorterThanTheStepIsRefused) {
  EXPECT_THAT(scene_error({"time.dt=1.0"}),
              HasSubstr("s.toml:17:12: key 'time.duration' = 0.5 s is shorter than one step "
                        "(time.dt = 1 s)"));
  EXPECT_EQ(scene_error({"time.dt=0.5"}), "(no error)");
  EXPECT_EQ(scene_error({"time.dt=1.0", "time.duration=0"}), "(no error)"); // settling only
  EXPECT_EQ(scene_error({"time.duration=1e-9"}), "(no error)"); // dt from the stable limit
  // A test whose length the indentor's stroke sets.
  const std::string indentor = "\n[indentor]\nname = \"wall\"\nramp = 0\n";
  EXPECT_THAT(scene_error({"time.duration=0", "time.dt=1.0", "indentor.stroke=0.01"}, indentor),
              HasSubstr("key 'indentor.stroke' = 0.01 m gives a test of 0.1 s, shorter than one "
                        "step (time.dt = 1 s)"));
}

TEST_F(SceneValues, DirectoriesAreNotInputFiles) {
  const auto dir = tmp / "a_dir";
  std::filesystem::create_directories(dir);
  EXPECT_THAT(error_of([&] { scene::load_scene(dir); }),
              HasSubstr(dir.string() + ": is a directory, not a scene file"));
  EXPECT_THAT(error_of([&] { analysis::load_sweep(dir); }),
              HasSubstr(dir.string() + ": is a directory, not a sweep file"));
  EXPECT_THAT(
      error_of([&] { io::read_checkpoint(dir); }),
      HasSubstr("cannot read '" + dir.string() + "': is a directory, not a checkpoint file"));
  EXPECT_THAT(scene_error({"mesh.file=\"" + dir.string() + "\""}),
              HasSubstr("--set mesh.file: key 'mesh.file' = '" + dir.string() +
                        "': is a directory, not a file"));
  EXPECT_THAT(error_of([] { scene::load_scene("/nonexistent/scene.toml"); }),
              HasSubstr("/nonexistent/scene.toml: no such scene file"));
}

TEST_F(SceneValues, NamesMustBePlainFileNames) {
  // ".." wrote the run into the working directory (runs/..).
  for (const char* name : {"..", ".", "", "a/b", "../x", "a\\\\b", "a\\nb"}) {
    SCOPED_TRACE(name);
    EXPECT_THAT(scene_error({cat("scene.name=\"", name, "\"")}),
                HasSubstr("--set scene.name: key 'scene.name' = \""));
    EXPECT_THAT(scene_error({cat("scene.name=\"", name, "\"")}),
                HasSubstr("is not a plain file name"));
  }
  EXPECT_EQ(scene_error({"scene.name=\"run 1.b\""}), "(no error)");
  const auto sweep =
      temp_file("sweep_dots.toml", "[sweep]\nname = \"..\"\n[sweep.grid]\n\"a\" = [1]\n");
  EXPECT_THAT(error_of([&] { analysis::load_sweep(sweep); }),
              HasSubstr("sweep_dots.toml:2:8: key 'sweep.name' = \"..\" is not a plain file name"));
}
