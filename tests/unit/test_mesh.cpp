// Mesh core: invariants of Mesh and split_by_body, gmsh import of the shipped
// geometry scripts, quality measures against hand values, and every mesh
// error with its message.
#include "rubble/common/error.h"
#include "rubble/mesh/Mesh.h"
#include "rubble/mesh/gmsh_io.h"
#include "rubble/mesh/quality.h"
#include "rubble/mesh/split.h"
#include "tests/support/support.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <set>

using namespace rubble;
using namespace rubble::mesh;
using ::testing::HasSubstr;

namespace {

const std::filesystem::path source_dir = RUBBLE_SOURCE_DIR;

// Two unit squares side by side, [0,1]x[0,1] (body 0) and [1,2]x[0,1]
// (body 1), two triangles each, sharing the edge x = 1 (nodes 1 and 4).
ConformingMesh two_squares() {
  ConformingMesh m;
  m.gdim = 2;
  m.type = CellType::tri3;
  m.x = {0, 0, 0, 1, 0, 0, 2, 0, 0, 0, 1, 0, 1, 1, 0, 2, 1, 0};
  m.cells = {0, 1, 4, 0, 4, 3, 1, 2, 5, 1, 5, 4};
  m.cell_body = {0, 0, 1, 1};
  m.body_material = {0, 0};
  m.material_names = {"ice"};
  return m;
}

std::string error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  }
  return "(no error)";
}

} // namespace

TEST(MeshSplit, BodiesOwnTheirNodesAndSharedFacetsBecomeBonds) {
  const Mesh m = split_by_body(two_squares());
  // 6 shared-node mesh -> the 2 nodes on x = 1 are duplicated.
  EXPECT_EQ(m.num_nodes(), 8);
  EXPECT_EQ(m.num_cells(), 4);
  EXPECT_EQ(m.num_bodies(), 2);
  const auto nb = m.node_body();
  for (std::int32_t c = 0; c < m.num_cells(); ++c)
    for (auto n : m.cells().links(c)) EXPECT_EQ(nb[n], m.cell_body()[c]);
  ASSERT_EQ(m.bonds().size(), 1u);
  EXPECT_EQ(m.cell_body()[m.bonds().side_a[0].cell], 0);
  EXPECT_EQ(m.cell_body()[m.bonds().side_b[0].cell], 1);
  EXPECT_EQ(m.interface_names()[m.bonds().interface_id[0]], "default");
  // Paired nodes coincide exactly and belong to the two sides.
  for (int i = 0; i < 2; ++i) {
    const auto a = m.bonds().nodes_a[i], b = m.bonds().nodes_b[i];
    EXPECT_NE(a, b);
    EXPECT_EQ(m.point(a), m.point(b));
    EXPECT_EQ(m.point(a)[0], 1.0);
    EXPECT_EQ(nb[a], 0);
    EXPECT_EQ(nb[b], 1);
  }
  EXPECT_NO_THROW(check_bond_facets(m, 0.0, "two squares"));
  // The facet node lists agree with the cells they come from.
  EXPECT_EQ(m.facet_node_ids(m.bonds().side_a[0]).size(), 2u);
}

TEST(MeshSplit, NamedInterfacesAndBoundaries) {
  auto cm = two_squares();
  cm.interfaces.push_back({"freeze", {4, 1}});
  cm.boundaries.push_back({"bottom", {0, 1, 1, 2}});
  const Mesh m = split_by_body(cm);
  ASSERT_EQ(m.bonds().size(), 1u);
  EXPECT_EQ(m.interface_names()[m.bonds().interface_id[0]], "freeze");
  const auto* bottom = m.find_boundary("bottom");
  ASSERT_NE(bottom, nullptr);
  ASSERT_EQ(bottom->facets.size(), 2u);
  for (const auto& f : bottom->facets)
    for (auto n : m.facet_node_ids(f)) EXPECT_EQ(m.point(n)[1], 0.0);
  EXPECT_EQ(m.find_boundary("top"), nullptr);
}

TEST(MeshSplit, InterfaceFacetNotSharedIsRefused) {
  auto cm = two_squares();
  cm.interfaces.push_back({"freeze", {0, 1}}); // the bottom edge of body 0 only
  EXPECT_THAT(
      error_of([&] { split_by_body(cm); }),
      HasSubstr(
          "bond interface 'freeze': the facet at (0, 0), (1, 0) is not shared by two blocks"));
  auto cm2 = two_squares();
  cm2.boundaries.push_back({"diag", {0, 5}});
  EXPECT_THAT(error_of([&] { split_by_body(cm2); }), HasSubstr("is not a facet of any cell"));
}

TEST(MeshInvariants, ConstructorRejectsBrokenMeshes) {
  using graph::AdjacencyList;
  // A node shared by two bodies.
  EXPECT_THROW(Mesh(2, CellType::tri3, {0, 0, 0, 1, 0, 0, 0, 1, 0, 1, 1, 0},
                    AdjacencyList<std::int32_t>::uniform({0, 1, 2, 1, 3, 2}, 3), {0, 1}, {0, 0},
                    {"ice"}),
               std::invalid_argument);
  // Node id out of range, wrong dimension, missing material.
  EXPECT_THROW(Mesh(2, CellType::tri3, {0, 0, 0, 1, 0, 0, 0, 1, 0},
                    AdjacencyList<std::int32_t>::uniform({0, 1, 5}, 3), {0}, {0}, {"ice"}),
               std::invalid_argument);
  EXPECT_THROW(Mesh(3, CellType::tri3, {0, 0, 0, 1, 0, 0, 0, 1, 0},
                    AdjacencyList<std::int32_t>::uniform({0, 1, 2}, 3), {0}, {0}, {"ice"}),
               std::invalid_argument);
  EXPECT_THROW(Mesh(2, CellType::tri3, {0, 0, 0, 1, 0, 0, 0, 1, 0},
                    AdjacencyList<std::int32_t>::uniform({0, 1, 2}, 3), {0}, {1}, {"ice"}),
               std::invalid_argument);
}

TEST(MeshChecks, InvertedAndDegenerateCellsAreNamed) {
  using graph::AdjacencyList;
  Mesh inverted(2, CellType::tri3, {0, 0, 0, 1, 0, 0, 0, 1, 0},
                AdjacencyList<std::int32_t>::uniform({0, 2, 1}, 3), {0}, {0}, {"ice"});
  EXPECT_THAT(error_of([&] { check_cells(inverted, "m.msh"); }),
              HasSubstr("m.msh: 1 inverted or degenerate cell:\n  cell 0 (body 0, inverted, area "
                        "-0.5) at (0, 0) (0, 1) (1, 0)"));
  Mesh flat(2, CellType::tri3, {0, 0, 0, 1, 0, 0, 2, 0, 0},
            AdjacencyList<std::int32_t>::uniform({0, 1, 2}, 3), {0}, {0}, {"ice"});
  EXPECT_THAT(error_of([&] { check_cells(flat, "m.msh"); }), HasSubstr("degenerate"));
}

TEST(MeshChecks, BondFacetNodesThatDoNotCoincideAreRefused) {
  Mesh m = split_by_body(two_squares());
  const auto b = m.bonds().nodes_b[0];
  m.x()[3 * b] += 1e-3;
  EXPECT_NO_THROW(check_bond_facets(m, 2e-3, "x"));
  EXPECT_THAT(error_of([&] { check_bond_facets(m, 1e-6, "x.msh"); }),
              HasSubstr("x.msh: bond facet 0 between bodies 0 and 1"));
}

TEST(MeshQuality, IdealCellsScoreOne) {
  using graph::AdjacencyList;
  const double h = std::sqrt(3.0) / 2;
  Mesh tri(2, CellType::tri3, {0, 0, 0, 1, 0, 0, 0.5, h, 0},
           AdjacencyList<std::int32_t>::uniform({0, 1, 2}, 3), {0}, {0}, {"ice"});
  auto [angle, aspect] = cell_quality(tri, 0);
  // Equilateral: all angles 60 deg, R = 2 r; round-off only.
  EXPECT_NEAR(angle, 60.0, 1e-9);
  EXPECT_NEAR(aspect, 1.0, 1e-12);
  // Right isosceles triangle: min angle 45 deg, R/(2r) = (1+sqrt 2)/2.
  Mesh right(2, CellType::tri3, {0, 0, 0, 1, 0, 0, 0, 1, 0},
             AdjacencyList<std::int32_t>::uniform({0, 1, 2}, 3), {0}, {0}, {"ice"});
  std::tie(angle, aspect) = cell_quality(right, 0);
  EXPECT_NEAR(angle, 45.0, 1e-9);
  EXPECT_NEAR(aspect, (1 + std::sqrt(2.0)) / 2, 1e-12);
  // Regular tetrahedron: dihedral angle acos(1/3) = 70.53 deg, R = 3 r.
  Mesh tet(3, CellType::tet4, {1, 1, 1, 1, -1, -1, -1, 1, -1, -1, -1, 1},
           AdjacencyList<std::int32_t>::uniform({0, 2, 1, 3}, 4), {0}, {0}, {"ice"});
  EXPECT_NEAR(cell_measure(tet, 0), 8.0 / 3.0, 1e-12); // edge 2 sqrt 2: V = a^3 / (6 sqrt 2)
  std::tie(angle, aspect) = cell_quality(tet, 0);
  EXPECT_NEAR(angle, std::acos(1.0 / 3.0) * 180 / M_PI, 1e-9);
  EXPECT_NEAR(aspect, 1.0, 1e-12);
  const auto q = quality(tri);
  EXPECT_NEAR(q.total_measure, h / 2, 1e-15);
  EXPECT_EQ(q.box_max[0], 1.0);
}

TEST(MeshGmsh, BondPairScript) {
  const Mesh m = mesh_geo(source_dir / "meshing/bond_pair.geo", {});
  EXPECT_EQ(m.gdim(), 2);
  EXPECT_EQ(m.cell_type(), CellType::tri3);
  EXPECT_EQ(m.num_bodies(), 2);
  ASSERT_EQ(m.material_names().size(), 1u);
  EXPECT_EQ(m.material_names()[0], "ice");
  // The shared line y = 0.5 of length 1 m at element size 0.1 m: 10 facets.
  EXPECT_EQ(m.bonds().size(), 10u);
  double bond_length = 0;
  for (std::size_t f = 0; f < m.bonds().size(); ++f) {
    const auto a = m.point(m.bonds().nodes_a[2 * f]), b = m.point(m.bonds().nodes_a[2 * f + 1]);
    EXPECT_NEAR(a[1], 0.5, 1e-12);
    EXPECT_NEAR(b[1], 0.5, 1e-12);
    bond_length += std::hypot(a[0] - b[0], a[1] - b[1]);
    EXPECT_EQ(m.interface_names()[m.bonds().interface_id[f]], "freeze");
  }
  EXPECT_NEAR(bond_length, 1.0, 1e-12);
  EXPECT_NO_THROW(check_bond_facets(m, 0.0, "bond_pair"));
  EXPECT_NO_THROW(check_cells(m, "bond_pair"));
  ASSERT_NE(m.find_boundary("bottom"), nullptr);
  ASSERT_NE(m.find_boundary("top"), nullptr);
  const auto q = quality(m);
  EXPECT_NEAR(q.total_measure, 1.0, 1e-12); // two 1 x 0.5 blocks
  EXPECT_GT(q.min_angle_deg, 25.0);         // gmsh's Frontal-Delaunay on a square
}

TEST(MeshGmsh, StackScriptWritesAndReadsBack) {
  const test::TempDir tmp;
  const auto out = tmp / "stack2d.msh";
  const Mesh a = mesh_geo(source_dir / "meshing/stack2d.geo", {0.05, 1}, out);
  const Mesh b = read_gmsh(out);
  EXPECT_EQ(a.num_bodies(), 5); // four ice blocks and the floor slab
  EXPECT_EQ(b.num_bodies(), 5);
  EXPECT_EQ(a.num_nodes(), b.num_nodes());
  EXPECT_EQ(a.num_cells(), b.num_cells());
  EXPECT_EQ(a.bonds().size(), b.bonds().size());
  // Four bond interfaces of lengths 0.4 + 0.4 + 0.25... : every facet pairs coincident nodes.
  EXPECT_GT(a.bonds().size(), 0u);
  EXPECT_NO_THROW(check_bond_facets(b, 0.0, "stack2d"));
  // Total area: four 0.8 x 0.25 blocks and the 2 x 0.1 floor.
  EXPECT_NEAR(quality(b).total_measure, 4 * 0.8 * 0.25 + 0.2, 1e-12);
  // Second order: tri6 cells, same area, facets of 3 nodes.
  const Mesh c = mesh_geo(source_dir / "meshing/stack2d.geo", {0.1, 2});
  EXPECT_EQ(c.cell_type(), CellType::tri6);
  EXPECT_NEAR(quality(c).total_measure, 4 * 0.8 * 0.25 + 0.2, 1e-12);
  EXPECT_NO_THROW(check_bond_facets(c, 0.0, "stack2d tri6"));
}

TEST(MeshGmsh, MissingAndUnreadableFiles) {
  const test::TempDir tmp;
  EXPECT_THAT(error_of([] { read_gmsh("/nonexistent/keel.msh"); }),
              HasSubstr("/nonexistent/keel.msh: no such file"));
  const auto bad = test::write_text(tmp / "garbage.msh", "this is { not a mesh\n");
  EXPECT_THAT(error_of([&] { read_gmsh(bad); }), HasSubstr("garbage.msh: not a gmsh mesh file"));
  const auto empty = test::write_text(tmp / "empty.msh", "$MeshFormat\n4.1 0 8\n$EndMeshFormat\n");
  EXPECT_THAT(error_of([&] { read_gmsh(empty); }), HasSubstr("empty.msh"));
}

TEST(MeshGmsh, UnknownPhysicalGroupIsRefused) {
  const test::TempDir tmp;
  const auto geo = test::write_text(tmp / "unknown_group.geo", R"(
Point(1) = {0, 0, 0, 0.5}; Point(2) = {1, 0, 0, 0.5}; Point(3) = {1, 1, 0, 0.5}; Point(4) = {0, 1, 0, 0.5};
Line(1) = {1, 2}; Line(2) = {2, 3}; Line(3) = {3, 4}; Line(4) = {4, 1};
Curve Loop(1) = {1, 2, 3, 4}; Plane Surface(1) = {1};
Physical Surface("block:ice") = {1};
Physical Curve("floor") = {1};
)");
  EXPECT_THAT(error_of([&] { mesh_geo(geo, {}); }),
              HasSubstr("physical group 'floor' (dimension 1, tag 2) is not a rubble group"));
  const auto nogroup = test::write_text(tmp / "no_group.geo", R"(
Point(1) = {0, 0, 0, 0.5}; Point(2) = {1, 0, 0, 0.5}; Point(3) = {1, 1, 0, 0.5}; Point(4) = {0, 1, 0, 0.5};
Line(1) = {1, 2}; Line(2) = {2, 3}; Line(3) = {3, 4}; Line(4) = {4, 1};
Curve Loop(1) = {1, 2, 3, 4}; Plane Surface(1) = {1};
)");
  EXPECT_THAT(error_of([&] { mesh_geo(nogroup, {}); }),
              HasSubstr("no physical group 'block:<material>'"));
  const auto quads = test::write_text(tmp / "quads.geo", R"(
Point(1) = {0, 0, 0, 0.5}; Point(2) = {1, 0, 0, 0.5}; Point(3) = {1, 1, 0, 0.5}; Point(4) = {0, 1, 0, 0.5};
Line(1) = {1, 2}; Line(2) = {2, 3}; Line(3) = {3, 4}; Line(4) = {4, 1};
Curve Loop(1) = {1, 2, 3, 4}; Plane Surface(1) = {1};
Transfinite Surface{1}; Recombine Surface{1};
Physical Surface("block:ice") = {1};
)");
  EXPECT_THAT(error_of([&] { mesh_geo(quads, {}); }), HasSubstr("is not supported"));
}

TEST(MeshGmsh, InvertedAndDegenerateElementsInAFile) {
  const test::TempDir tmp;
  // Hand-written msh 4.1: two counter-clockwise triangles and one folded over
  // (clockwise) triangle on the same surface.
  const std::string head = R"($MeshFormat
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
1 6 1 6
2 1 0 6
1
2
3
4
5
6
0 0 0
1 0 0
1 1 0
0 1 0
0.5 -0.5 0
2 0 0
$EndNodes
)";
  const auto folded = test::write_text(tmp / "folded.msh", head + R"($Elements
1 3 1 3
2 1 2 3
1 1 2 3
2 1 3 4
3 1 2 5
$EndElements
)");
  EXPECT_THAT(error_of([&] { read_gmsh(folded); }),
              HasSubstr("folded.msh: bad cells:\n  element 3 (inverted, area -0.25) at (0, 0) (1, "
                        "0) (0.5, -0.5)"));
  const auto flat = test::write_text(tmp / "flat.msh", head + R"($Elements
1 3 1 3
2 1 2 3
1 1 2 3
2 1 3 4
3 1 2 6
$EndElements
)");
  EXPECT_THAT(error_of([&] { read_gmsh(flat); }), HasSubstr("element 3 (degenerate, area 0)"));
}
