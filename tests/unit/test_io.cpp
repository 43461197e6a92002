// Tests of rubble::io. Files are read back with independent readers (VTK's
// own XML reader, the raw HDF5 C API, strtod on the CSV text) and compared
// exactly: the formats are binary or print 17 significant digits, so every
// double must come back bit for bit, and any tolerance would hide a lost
// digit.

#include "rubble/common/error.h"
#include "rubble/common/random.h"
#include "rubble/io/fs.h"
#include "rubble/io/history.h"
#include "rubble/io/json.h"
#include "rubble/io/vtk.h"
#include "rubble/mesh/split.h"
#include "tests/support/support.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <hdf5.h>
#include <unistd.h>

#include <bit>
#include <cmath>
#include <csignal>
#include <cstdlib>
#include <fstream>
#include <limits>
#include <optional>
#include <sstream>

namespace {

namespace fs = std::filesystem;
using namespace rubble;
using test::read_text;
using test::TempDir;
using ::testing::HasSubstr;

// VTK cell type codes (vtkCellType.h; fixed by the VTK file format). The
// tests do not include VTK headers: rubble links VTK privately.
constexpr int VTK_LINE = 3;
constexpr int VTK_TRIANGLE = 5;
constexpr int VTK_TETRA = 10;
constexpr int VTK_QUADRATIC_EDGE = 21;
constexpr int VTK_QUADRATIC_TRIANGLE = 22;

/// Exact equality, NaN equal to NaN, -0 unequal to +0.
bool same(double a, double b) {
  return (std::isnan(a) && std::isnan(b)) ||
         std::bit_cast<std::uint64_t>(a) == std::bit_cast<std::uint64_t>(b);
}

::testing::AssertionResult same_values(std::span<const double> got, std::span<const double> want) {
  if (got.size() != want.size())
    return ::testing::AssertionFailure() << got.size() << " values, " << want.size() << " expected";
  for (std::size_t i = 0; i < got.size(); ++i)
    if (!same(got[i], want[i]))
      return ::testing::AssertionFailure()
             << "value " << i << ": " << fmt_g(got[i], 17) << ", expected " << fmt_g(want[i], 17);
  return ::testing::AssertionSuccess();
}

/// Runs f, expects an InputError whose message names `path`.
template <typename F>
void expect_error_naming(F&& f, const fs::path& path) {
  try {
    f();
    ADD_FAILURE() << "no InputError for " << path;
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr(path.string()));
  }
}

// ---------------------------------------------------------------------------
// Small meshes: two bodies each, split from a conforming mesh so that they
// have one bond facet between them.

/// Two unit squares side by side, two triangles each.
mesh::Mesh two_squares_tri3() {
  mesh::ConformingMesh in;
  in.gdim = 2;
  in.type = mesh::CellType::tri3;
  in.x = {0, 0, 0, 1, 0, 0, 2, 0, 0, 0, 1, 0, 1, 1, 0, 2, 1, 0};
  in.cells = {0, 1, 4, 0, 4, 3, 1, 2, 5, 1, 5, 4};
  in.cell_body = {0, 0, 1, 1};
  in.body_material = {1, 0}; // material ids differ from body ids on purpose
  in.material_names = {"ice", "rock"};
  return mesh::split_by_body(in);
}

/// A unit square cut along its diagonal into two tri6 bodies, with the mid
/// nodes exactly at the mid-edges.
mesh::Mesh two_triangles_tri6() {
  mesh::ConformingMesh in;
  in.gdim = 2;
  in.type = mesh::CellType::tri6;
  in.x = {0,   0,   0, 1,   0,   0, 0, 1,   0, 1, 1, 0, // corners 0-3
          0.5, 0,   0, 0.5, 0.5, 0, 0, 0.5, 0,          // mid 0-1, 1-2, 2-0
          1,   0.5, 0, 0.5, 1,   0};                    // mid 1-3, 3-2
  in.cells = {0, 1, 2, 4, 5, 6, 1, 3, 2, 7, 8, 5};
  in.cell_body = {0, 1};
  in.body_material = {0, 0};
  in.material_names = {"ice"};
  return mesh::split_by_body(in);
}

/// Two tetrahedra sharing the face (1, 2, 3).
mesh::Mesh two_tets() {
  mesh::ConformingMesh in;
  in.gdim = 3;
  in.type = mesh::CellType::tet4;
  in.x = {0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1, 1, 1, 1};
  in.cells = {0, 1, 2, 3, 1, 2, 3, 4};
  in.cell_body = {0, 1};
  in.body_material = {0, 0};
  in.material_names = {"ice"};
  return mesh::split_by_body(in);
}

/// Random values in [-1, 1), z components zero in 2D.
std::vector<double> random_vectors(Random& rng, std::size_t n, int gdim, double scale) {
  std::vector<double> v(3 * n, 0.0);
  for (std::size_t i = 0; i < n; ++i)
    for (int d = 0; d < gdim; ++d) v[3 * i + d] = scale * rng.uniform(-1.0, 1.0);
  return v;
}

std::vector<double> random_values(Random& rng, std::size_t n) {
  std::vector<double> v(n);
  for (auto& x : v) x = rng.uniform(-1e6, 1e6);
  return v;
}

std::vector<double> as_doubles(std::span<const std::int32_t> v) {
  return {v.begin(), v.end()};
}

// ---------------------------------------------------------------------------
// VTU

/// Writes a mesh with random current positions, velocities and extra fields
/// and checks everything VTK's reader sees.
void check_vtu_round_trip(const mesh::Mesh& m, int vtk_type, const fs::path& file) {
  Random rng(2024);
  const auto nn = static_cast<std::size_t>(m.num_nodes());
  const auto nc = static_cast<std::size_t>(m.num_cells());
  auto x = random_vectors(rng, nn, m.gdim(), 0.1);
  for (std::size_t i = 0; i < 3 * nn; ++i) x[i] += m.x()[i];
  const auto v = random_vectors(rng, nn, m.gdim(), 3.0);
  const auto temperature = random_values(rng, nn);
  const auto stress = random_values(rng, 6 * nc);
  const std::vector<io::Field> point_fields{{"temperature [K]", 1, temperature}};
  const std::vector<io::Field> cell_fields{{"stress [Pa]", 6, stress}};
  io::write_vtu(file, m, x, v, point_fields, cell_fields);

  const auto g = io::read_vtu(file);
  ASSERT_EQ(g.num_points(), m.num_nodes());
  ASSERT_EQ(g.num_cells(), m.num_cells());
  EXPECT_TRUE(same_values(g.x, x));
  for (auto t : g.cell_types) EXPECT_EQ(t, vtk_type);
  const auto& off = m.cells().offsets();
  const auto& conn = m.cells().array();
  EXPECT_EQ(g.offsets, std::vector<std::int64_t>(off.begin(), off.end()));
  EXPECT_EQ(g.connectivity, std::vector<std::int64_t>(conn.begin(), conn.end()));

  std::vector<double> u(3 * nn), material;
  for (std::size_t i = 0; i < 3 * nn; ++i) u[i] = x[i] - m.x()[i];
  for (auto b : m.cell_body()) material.push_back(m.body_material()[b]);
  struct Expected {
    const char* name;
    int components;
    const char* type;
    std::vector<double> values;
  };
  const std::vector<Expected> point{{"displacement [m]", 3, "double", u},
                                    {"velocity [m/s]", 3, "double", v},
                                    {"temperature [K]", 1, "double", temperature}};
  const std::vector<Expected> cell{{"body_id", 1, "int", as_doubles(m.cell_body())},
                                   {"material_id", 1, "int", material},
                                   {"stress [Pa]", 6, "double", stress}};
  auto check = [](const std::vector<io::VtuArray>& got, const std::vector<Expected>& want) {
    ASSERT_EQ(got.size(), want.size());
    for (std::size_t k = 0; k < want.size(); ++k) {
      SCOPED_TRACE(want[k].name);
      EXPECT_EQ(got[k].name, want[k].name);
      EXPECT_EQ(got[k].components, want[k].components);
      EXPECT_EQ(got[k].type, want[k].type);
      EXPECT_TRUE(same_values(got[k].values, want[k].values));
    }
  };
  check(g.point_arrays, point);
  check(g.cell_arrays, cell);
}

TEST(IoVtu, Tri3RoundTrip) {
  TempDir dir;
  const auto m = two_squares_tri3();
  ASSERT_EQ(m.num_bodies(), 2);
  ASSERT_EQ(m.num_cells(), 4);
  check_vtu_round_trip(m, VTK_TRIANGLE, dir / "tri3.vtu");
}

TEST(IoVtu, Tri6RoundTrip) {
  TempDir dir;
  check_vtu_round_trip(two_triangles_tri6(), VTK_QUADRATIC_TRIANGLE, dir / "tri6.vtu");
}

TEST(IoVtu, Tet4RoundTrip) {
  TempDir dir;
  check_vtu_round_trip(two_tets(), VTK_TETRA, dir / "tet4.vtu");
}

TEST(IoVtu, BinaryAppendedCompressed) {
  TempDir dir;
  const auto m = two_squares_tri3();
  const std::vector<double> zero(m.x().size(), 0.0);
  io::write_vtu(dir / "a.vtu", m, m.x(), zero);
  const auto text = read_text(dir / "a.vtu");
  EXPECT_THAT(text, HasSubstr("compressor=\"vtkZLibDataCompressor\""));
  EXPECT_THAT(text, HasSubstr("header_type=\"UInt64\""));
  EXPECT_THAT(text, HasSubstr("format=\"appended\""));
  EXPECT_THAT(text, HasSubstr("<AppendedData encoding=\"raw\">"));
  EXPECT_EQ(dir.entries(), std::vector<std::string>{"a.vtu"}) << "a temporary file remains";
}

// VTK's node-order conventions, checked on the geometry VTK is given rather
// than against rubble's own connectivity: for VTK_QUADRATIC_TRIANGLE points
// 3, 4, 5 are the mid-edges of 0-1, 1-2, 2-0 and the corners run
// counter-clockwise; for VTK_TETRA point 3 lies on the side the right-hand
// normal of 0, 1, 2 points to. Coordinates are dyadic, so midpoints are
// exact.
TEST(IoVtu, Tri6NodeOrderIsVtks) {
  TempDir dir;
  const auto m = two_triangles_tri6();
  const std::vector<double> zero(m.x().size(), 0.0);
  io::write_vtu(dir / "tri6.vtu", m, m.x(), zero);
  const auto g = io::read_vtu(dir / "tri6.vtu");
  ASSERT_EQ(g.num_cells(), 2);
  for (std::int64_t c = 0; c < g.num_cells(); ++c) {
    ASSERT_EQ(g.offsets[c + 1] - g.offsets[c], 6);
    auto p = [&](int i) { return &g.x[3 * g.connectivity[g.offsets[c] + i]]; };
    const int edges[3][3] = {{0, 1, 3}, {1, 2, 4}, {2, 0, 5}};
    for (const auto& e : edges)
      for (int d = 0; d < 3; ++d) EXPECT_EQ(p(e[2])[d], 0.5 * (p(e[0])[d] + p(e[1])[d]));
    const double area2 =
        (p(1)[0] - p(0)[0]) * (p(2)[1] - p(0)[1]) - (p(1)[1] - p(0)[1]) * (p(2)[0] - p(0)[0]);
    EXPECT_GT(area2, 0.0);
  }
}

TEST(IoVtu, Tet4OrientationIsVtks) {
  TempDir dir;
  const auto m = two_tets();
  const std::vector<double> zero(m.x().size(), 0.0);
  io::write_vtu(dir / "tet.vtu", m, m.x(), zero);
  const auto g = io::read_vtu(dir / "tet.vtu");
  ASSERT_EQ(g.num_cells(), 2);
  for (std::int64_t c = 0; c < g.num_cells(); ++c) {
    auto p = [&](int i) { return &g.x[3 * g.connectivity[g.offsets[c] + i]]; };
    double e[3][3];
    for (int k = 0; k < 3; ++k)
      for (int d = 0; d < 3; ++d) e[k][d] = p(k + 1)[d] - p(0)[d];
    const double det = e[0][0] * (e[1][1] * e[2][2] - e[1][2] * e[2][1]) -
                       e[0][1] * (e[1][0] * e[2][2] - e[1][2] * e[2][0]) +
                       e[0][2] * (e[1][0] * e[2][1] - e[1][1] * e[2][0]);
    EXPECT_GT(det, 0.0);
  }
}

/// Bond facets: one cell per facet at the midpoints of the two sides, with
/// the opening and the caller's state.
void check_bond_facets(const mesh::Mesh& m, int vtk_type, int points_per_facet,
                       const fs::path& file) {
  Random rng(7);
  const auto& bonds = m.bonds();
  const std::size_t nf = bonds.size();
  ASSERT_GT(nf, 0U);
  auto x = random_vectors(rng, static_cast<std::size_t>(m.num_nodes()), m.gdim(), 0.01);
  for (std::size_t i = 0; i < x.size(); ++i) x[i] += m.x()[i];
  std::vector<std::int32_t> state(nf);
  for (std::size_t k = 0; k < nf; ++k) state[k] = static_cast<std::int32_t>(k % 3);
  const auto damage = random_values(rng, nf);
  const auto traction = random_values(rng, 2 * nf);
  const std::vector<io::Field> extra{{"traction [Pa]", 2, traction}};
  io::write_bond_facets_vtu(file, m, x, state, damage, extra);

  const auto g = io::read_vtu(file);
  ASSERT_EQ(g.num_cells(), static_cast<std::int64_t>(nf));
  ASSERT_EQ(g.num_points(), static_cast<std::int64_t>(nf) * points_per_facet);
  std::vector<double> mid(3 * nf * points_per_facet), opening(mid.size());
  for (std::size_t p = 0; p < nf * points_per_facet; ++p)
    for (int d = 0; d < 3; ++d) {
      const double xa = x[3 * bonds.nodes_a[p] + d], xb = x[3 * bonds.nodes_b[p] + d];
      mid[3 * p + d] = 0.5 * (xa + xb);
      opening[3 * p + d] = xb - xa;
    }
  for (std::size_t k = 0; k < nf; ++k) {
    EXPECT_EQ(g.cell_types[k], vtk_type);
    EXPECT_EQ(g.offsets[k + 1] - g.offsets[k], points_per_facet);
  }
  EXPECT_TRUE(same_values(g.x, mid));
  ASSERT_NE(g.point_array("opening [m]"), nullptr);
  EXPECT_EQ(g.point_array("opening [m]")->components, 3);
  EXPECT_TRUE(same_values(g.point_array("opening [m]")->values, opening));
  ASSERT_NE(g.cell_array("bond_state"), nullptr);
  EXPECT_EQ(g.cell_array("bond_state")->type, "int");
  EXPECT_TRUE(same_values(g.cell_array("bond_state")->values, as_doubles(state)));
  ASSERT_NE(g.cell_array("interface_id"), nullptr);
  EXPECT_TRUE(same_values(g.cell_array("interface_id")->values, as_doubles(bonds.interface_id)));
  ASSERT_NE(g.cell_array("damage [-]"), nullptr);
  EXPECT_TRUE(same_values(g.cell_array("damage [-]")->values, damage));
  ASSERT_NE(g.cell_array("traction [Pa]"), nullptr);
  EXPECT_EQ(g.cell_array("traction [Pa]")->components, 2);
  EXPECT_TRUE(same_values(g.cell_array("traction [Pa]")->values, traction));
}

TEST(IoBondFacets, LinesIn2D) {
  TempDir dir;
  check_bond_facets(two_squares_tri3(), VTK_LINE, 2, dir / "bonds.vtu");
}

TEST(IoBondFacets, QuadraticEdgesForTri6) {
  TempDir dir;
  check_bond_facets(two_triangles_tri6(), VTK_QUADRATIC_EDGE, 3, dir / "bonds.vtu");
}

TEST(IoBondFacets, TrianglesIn3D) {
  TempDir dir;
  check_bond_facets(two_tets(), VTK_TRIANGLE, 3, dir / "bonds.vtu");
}

TEST(IoVtu, RejectsBadFields) {
  TempDir dir;
  const auto m = two_squares_tri3();
  const std::vector<double> v(m.x().size(), 0.0);
  const std::vector<double> short_values(static_cast<std::size_t>(m.num_nodes()) - 1, 0.0);
  const std::vector<double> per_node(static_cast<std::size_t>(m.num_nodes()), 0.0);
  const auto file = dir / "bad.vtu";
  EXPECT_THROW(io::write_vtu(file, m, m.x(), short_values), std::invalid_argument);
  const std::vector<io::Field> short_field{{"p [Pa]", 1, short_values}};
  EXPECT_THROW(io::write_vtu(file, m, m.x(), v, short_field), std::invalid_argument);
  const std::vector<io::Field> no_unit{{"p", 1, per_node}};
  EXPECT_THROW(io::write_vtu(file, m, m.x(), v, no_unit), std::invalid_argument);
  const std::vector<io::Field> taken{{"velocity [m/s]", 1, per_node}};
  EXPECT_THROW(io::write_vtu(file, m, m.x(), v, taken), std::invalid_argument);
  const std::vector<io::Field> twice{{"p [Pa]", 1, per_node}, {"p [Pa]", 1, per_node}};
  EXPECT_THROW(io::write_vtu(file, m, m.x(), v, twice), std::invalid_argument);
  const std::vector<io::Field> quote{{"p \"x\" [Pa]", 1, per_node}};
  EXPECT_THROW(io::write_vtu(file, m, m.x(), v, quote), std::invalid_argument);
  EXPECT_FALSE(fs::exists(file));
}

TEST(IoVtu, ErrorsNameThePath) {
  TempDir dir;
  const auto m = two_squares_tri3();
  const std::vector<double> v(m.x().size(), 0.0);
  const auto missing = dir / "no-such-dir" / "a.vtu";
  expect_error_naming([&] { io::write_vtu(missing, m, m.x(), v); }, missing);
  expect_error_naming([&] { io::read_vtu(missing); }, missing);
  // A file that is not a VTU: VTK's complaint becomes the message, and
  // nothing is printed (VTK would print it to stderr by default).
  const auto garbage = dir / "garbage.vtu";
  io::write_file_atomic(garbage, "this is not XML");
  // A VTU cut short (a copy interrupted): it passes VTK's header check and
  // fails while reading.
  const std::vector<double> zero(m.x().size(), 0.0);
  io::write_vtu(dir / "whole.vtu", m, m.x(), zero);
  const auto text = read_text(dir / "whole.vtu");
  const auto truncated = dir / "truncated.vtu";
  io::write_file_atomic(truncated, std::string_view(text).substr(0, text.size() / 2));
  ::testing::internal::CaptureStderr();
  expect_error_naming([&] { io::read_vtu(garbage); }, garbage);
  expect_error_naming([&] { io::read_vtu(truncated); }, truncated);
  EXPECT_EQ(::testing::internal::GetCapturedStderr(), "");
}

// ---------------------------------------------------------------------------
// PVD

std::vector<std::string> dataset_lines(const std::string& text) {
  std::vector<std::string> lines;
  std::istringstream s(text);
  for (std::string l; std::getline(s, l);)
    if (l.find("<DataSet ") != std::string::npos) lines.push_back(l);
  return lines;
}

TEST(IoPvd, IndexAfterEveryEntry) {
  TempDir dir;
  const auto pvd = dir / "series.pvd";
  io::PvdSeries series(pvd);
  // Readable (and empty) before the first frame.
  EXPECT_THAT(read_text(pvd), HasSubstr("<Collection>\n  </Collection>"));
  EXPECT_TRUE(dataset_lines(read_text(pvd)).empty());

  const auto m = two_squares_tri3();
  const std::vector<double> v(m.x().size(), 0.0);
  fs::create_directories(dir / "frames");
  const double times[] = {0.0, 0.1, 0.25};
  for (int k = 0; k < 3; ++k) {
    const auto name = fs::path("frames") / cat("f", k, ".vtu");
    io::write_vtu(dir / name, m, m.x(), v);
    // The last entry given as an absolute path: it is written relative.
    series.add(times[k], k == 2 ? fs::absolute(dir / name) : name);
    EXPECT_EQ(dataset_lines(read_text(pvd)).size(), static_cast<std::size_t>(k + 1));
  }
  const auto text = read_text(pvd);
  EXPECT_THAT(text, HasSubstr("<VTKFile type=\"Collection\""));
  EXPECT_THAT(text, HasSubstr("</VTKFile>"));
  const auto lines = dataset_lines(text);
  ASSERT_EQ(lines.size(), 3U);
  EXPECT_EQ(lines[0], "    <DataSet timestep=\"0\" group=\"\" part=\"0\" file=\"frames/f0.vtu\"/>");
  EXPECT_EQ(lines[1], "    <DataSet timestep=\"0.10000000000000001\" group=\"\" part=\"0\" "
                      "file=\"frames/f1.vtu\"/>");
  EXPECT_EQ(lines[2],
            "    <DataSet timestep=\"0.25\" group=\"\" part=\"0\" file=\"frames/f2.vtu\"/>");
  // Every file of the index is there and readable.
  for (const auto& e : series.entries()) EXPECT_EQ(io::read_vtu(dir / e.file).num_cells(), 4);
  EXPECT_EQ(dir.entries(), (std::vector<std::string>{"frames", "series.pvd"}))
      << "a temporary file remains";
}

TEST(IoPvd, ResumeKeepsEarlierEntriesAndEscapes) {
  TempDir dir;
  const auto pvd = dir / "series.pvd";
  {
    io::PvdSeries series(pvd);
    series.add(0.0, "a&b.vtu");
    series.add(1.0, "c.vtu");
    series.add(2.0, "d.vtu");
  }
  EXPECT_THAT(read_text(pvd), HasSubstr("file=\"a&amp;b.vtu\""));
  auto series = io::PvdSeries::resume(pvd, 2);
  ASSERT_EQ(series.entries().size(), 2U);
  EXPECT_EQ(dataset_lines(read_text(pvd)).size(), 2U) << "the index is rewritten at once";
  EXPECT_EQ(series.entries()[0].file, "a&b.vtu");
  EXPECT_EQ(series.entries()[1].time, 1.0);
  series.add(1.5, "e.vtu");
  const auto lines = dataset_lines(read_text(pvd));
  ASSERT_EQ(lines.size(), 3U);
  EXPECT_THAT(lines[2], HasSubstr("file=\"e.vtu\""));

  io::write_file_atomic(dir / "bad.pvd", "<VTKFile type=\"Collection\"><Collection>");
  expect_error_naming([&] { io::PvdSeries::resume(dir / "bad.pvd", 1); }, dir / "bad.pvd");
  // A checkpoint written after more frames than the series lists: not its series.
  expect_error_naming([&] { io::PvdSeries::resume(pvd, 4); }, pvd);
}

TEST(IoPvd, ErrorsNameThePath) {
  TempDir dir;
  const auto missing = dir / "no-such-dir" / "series.pvd";
  expect_error_naming([&] { io::PvdSeries s(missing); }, missing);
  expect_error_naming([&] { io::PvdSeries::resume(missing, 0); }, missing);
}

// ---------------------------------------------------------------------------
// History

/// An HDF5 handle for the test's own reads, closed on every path.
struct H5Handle {
  hid_t id;
  herr_t (*close)(hid_t);
  ~H5Handle() {
    if (id >= 0) close(id);
  }
};

struct H5Contents {
  std::vector<std::string> columns;
  std::vector<double> values;
  std::uint64_t seed = 0;
  std::string scene, version;
  hsize_t rows = 0, cols = 0;
};

std::vector<std::string> read_vlen_strings(hid_t attr) {
  H5Handle space{H5Aget_space(attr), H5Sclose};
  H5Handle type{H5Tcopy(H5T_C_S1), H5Tclose};
  H5Tset_size(type.id, H5T_VARIABLE);
  H5Tset_cset(type.id, H5T_CSET_UTF8);
  std::vector<char*> buf(static_cast<std::size_t>(H5Sget_simple_extent_npoints(space.id)));
  EXPECT_GE(H5Aread(attr, type.id, buf.data()), 0);
  std::vector<std::string> out(buf.begin(), buf.end());
  H5Dvlen_reclaim(type.id, space.id, H5P_DEFAULT, buf.data());
  return out;
}

/// Reads a history file with the plain HDF5 C API (not rubble's reader).
H5Contents read_h5(const fs::path& path) {
  H5Contents c;
  H5Handle file{H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT), H5Fclose};
  if (file.id < 0) {
    ADD_FAILURE() << "cannot open " << path;
    return c;
  }
  H5Handle dset{H5Dopen2(file.id, "/history", H5P_DEFAULT), H5Dclose};
  H5Handle space{H5Dget_space(dset.id), H5Sclose};
  EXPECT_EQ(H5Sget_simple_extent_ndims(space.id), 2);
  hsize_t dims[2] = {0, 0};
  H5Sget_simple_extent_dims(space.id, dims, nullptr);
  c.rows = dims[0];
  c.cols = dims[1];
  c.values.resize(dims[0] * dims[1]);
  if (!c.values.empty()) {
    EXPECT_GE(H5Dread(dset.id, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, c.values.data()),
              0);
  }
  {
    H5Handle a{H5Aopen(dset.id, "columns", H5P_DEFAULT), H5Aclose};
    c.columns = read_vlen_strings(a.id);
  }
  {
    H5Handle a{H5Aopen(file.id, "seed", H5P_DEFAULT), H5Aclose};
    EXPECT_GE(H5Aread(a.id, H5T_NATIVE_UINT64, &c.seed), 0);
  }
  {
    H5Handle a{H5Aopen(file.id, "scene", H5P_DEFAULT), H5Aclose};
    c.scene = read_vlen_strings(a.id).at(0);
  }
  {
    H5Handle a{H5Aopen(file.id, "rubble_version", H5P_DEFAULT), H5Aclose};
    c.version = read_vlen_strings(a.id).at(0);
  }
  return c;
}

const std::vector<std::string> columns{"t [s]", "F_I [N/m]", "E_kin [J/m]"};

/// Rows that need all 17 digits or are special: thirds, the smallest
/// subnormal, the largest double, -0, infinities, NaN, and random values.
std::vector<double> awkward_rows() {
  const double inf = std::numeric_limits<double>::infinity();
  std::vector<double> v{0.0,
                        1.0 / 3.0,
                        -2.5e-300, //
                        0.1,
                        std::numeric_limits<double>::denorm_min(),
                        1.7976931348623157e308, //
                        0.2,
                        -0.0,
                        -inf, //
                        0.3,
                        inf,
                        std::numeric_limits<double>::quiet_NaN()};
  Random rng(11);
  for (int r = 4; r < 20; ++r) {
    v.push_back(0.1 * r);
    v.push_back(rng.normal(0.0, 1e5));
    v.push_back(rng.uniform() * 1e-9);
  }
  return v;
}

TEST(IoHistory, CsvAndHdf5RoundTrip) {
  TempDir dir;
  const auto rows = awkward_rows();
  io::HistoryMetadata meta;
  meta.seed = 0xfedcba9876543210ULL; // needs all 64 bits
  meta.scene = "punch-through \"lab\" ü";
  {
    io::HistoryWriter h(dir / "history", columns, meta);
    for (std::size_t r = 0; r < rows.size() / 3; ++r) h.record(std::span(rows).subspan(3 * r, 3));
    EXPECT_EQ(h.num_rows(), static_cast<std::int64_t>(rows.size() / 3));
  }
  const auto csv = test::read_history(dir / "history.csv");
  EXPECT_EQ(csv.columns, columns); // the header line, split at its commas
  EXPECT_EQ(csv.num_rows(), rows.size() / 3);
  EXPECT_TRUE(same_values(csv.values, rows));

  const auto h5 = read_h5(dir / "history.h5");
  EXPECT_EQ(h5.rows, rows.size() / 3);
  EXPECT_EQ(h5.cols, 3U);
  EXPECT_EQ(h5.columns, columns);
  EXPECT_TRUE(same_values(h5.values, rows));
  EXPECT_EQ(h5.seed, meta.seed);
  EXPECT_EQ(h5.scene, meta.scene);
  EXPECT_EQ(h5.version, RUBBLE_VERSION);

  // rubble's own reader agrees with the C API.
  const auto t = io::read_history_h5(dir / "history.h5");
  EXPECT_EQ(t.columns, columns);
  EXPECT_TRUE(same_values(t.values, rows));
  EXPECT_EQ(t.metadata.seed, meta.seed);
  EXPECT_EQ(t.metadata.scene, meta.scene);
  EXPECT_EQ(dir.entries(), (std::vector<std::string>{"history.csv", "history.h5"}));
}

TEST(IoHistory, WrongLengthThrowsAndWritesNothing) {
  TempDir dir;
  {
    io::HistoryWriter h(dir / "history", columns);
    const double row[3] = {0.0, 1.0, 2.0};
    h.record(row);
    EXPECT_THROW(h.record(std::span(row, 2)), std::invalid_argument);
    const double long_row[4] = {1.0, 2.0, 3.0, 4.0};
    EXPECT_THROW(h.record(long_row), std::invalid_argument);
    EXPECT_EQ(h.num_rows(), 1);
    // rubble's reader opens the file while the writer has it open (the
    // plain C API below would not: HDF5 1.10 refuses to open one file twice
    // in a process with different file-locking settings).
    EXPECT_EQ(io::read_history_h5(dir / "history.h5").num_rows(), 1U);
  }
  EXPECT_EQ(test::read_history(dir / "history.csv").num_rows(), 1U);
  EXPECT_EQ(read_h5(dir / "history.h5").rows, 1U);
}

TEST(IoHistory, RejectsBadColumns) {
  TempDir dir;
  const auto base = dir / "history";
  const std::vector<std::vector<std::string>> bad{
      {}, {"t [s]", "F"}, {"t [s]", "t [s]"}, {"t [s]", "a,b [m]"}};
  for (const auto& c : bad) EXPECT_THROW(io::HistoryWriter h(base, c), std::invalid_argument);
  EXPECT_FALSE(fs::exists(base.string() + ".csv")) << "names are checked before any file is made";
}

// A run killed with SIGKILL (no destructors, no atexit) keeps every row it
// recorded in both files.
TEST(IoHistoryDeathTest, KilledRunKeepsRows) {
  TempDir dir;
  const auto rows = awkward_rows();
  EXPECT_EXIT(
      {
        io::HistoryWriter h(dir / "history", columns);
        for (std::size_t r = 0; r < 3; ++r) h.record(std::span(rows).subspan(3 * r, 3));
        std::raise(SIGKILL);
      },
      ::testing::KilledBySignal(SIGKILL), "");
  const std::vector<double> want(rows.begin(), rows.begin() + 9);
  const auto csv = test::read_history(dir / "history.csv");
  EXPECT_EQ(csv.num_rows(), 3U);
  EXPECT_TRUE(same_values(csv.values, want));
  const auto h5 = read_h5(dir / "history.h5");
  EXPECT_EQ(h5.rows, 3U);
  EXPECT_TRUE(same_values(h5.values, want));
}

TEST(IoHistory, ResumeKeepsTheCheckpointsRows) {
  TempDir dir;
  const auto base = dir / "history";
  io::HistoryMetadata meta;
  meta.seed = 5;
  {
    io::HistoryWriter h(base, columns, meta);
    for (int k = 0; k < 5; ++k) {
      const double row[3] = {double(k), 10.0 * k, 100.0 * k};
      h.record(row);
    }
  }
  {
    auto h = io::HistoryWriter::resume(base, columns, 3);
    EXPECT_EQ(h.num_rows(), 3);
    const double a[3] = {2.5, -1.0, -2.0}, b[3] = {3.5, -3.0, -4.0};
    h.record(a);
    h.record(b);
  }
  const std::vector<double> want{0, 0, 0, 1, 10, 100, 2, 20, 200, 2.5, -1, -2, 3.5, -3, -4};
  const auto csv = test::read_history(base.string() + ".csv");
  EXPECT_EQ(csv.columns, columns);
  EXPECT_TRUE(same_values(csv.values, want));
  const auto h5 = read_h5(base.string() + ".h5");
  EXPECT_TRUE(same_values(h5.values, want));
  EXPECT_EQ(h5.seed, 5U) << "the original metadata are kept";

  // A partial last CSV line (killed mid-write) is dropped.
  {
    std::ofstream(base.string() + ".csv", std::ios::app) << "9,1.2";
    auto h = io::HistoryWriter::resume(base, columns, 5);
    EXPECT_EQ(h.num_rows(), 5);
  }
  EXPECT_TRUE(same_values(test::read_history(base.string() + ".csv").values, want));
  // More rows than the files hold: the checkpoint is not of this history.
  expect_error_naming([&] { io::HistoryWriter::resume(base, columns, 6); }, base.string() + ".h5");
}

TEST(IoHistory, ResumeRefusesOtherColumnsOrMissingFiles) {
  TempDir dir;
  const auto base = dir / "history";
  { io::HistoryWriter h(base, columns); }
  const std::vector<std::string> other{"t [s]", "F_I [N/m]"};
  expect_error_naming([&] { io::HistoryWriter::resume(base, other, 0); }, base.string() + ".h5");
  const auto missing = dir / "nothing";
  expect_error_naming([&] { io::HistoryWriter::resume(missing, columns, 0); },
                      missing.string() + ".h5");
}

TEST(IoHistory, ErrorsNameThePathAndHdf5PrintsNothing) {
  TempDir dir;
  const auto missing = dir / "no-such-dir" / "history";
  expect_error_naming([&] { io::HistoryWriter h(missing, columns); }, missing.string() + ".csv");
  // The CSV can be created but the .h5 cannot (a directory is in the way):
  // HDF5's error stack becomes the message instead of being printed.
  const auto base = dir / "history";
  fs::create_directories(base.string() + ".h5");
  ::testing::internal::CaptureStderr();
  expect_error_naming([&] { io::HistoryWriter h(base, columns); }, base.string() + ".h5");
  expect_error_naming([&] { io::read_history_h5(base.string() + ".csv"); }, base.string() + ".csv");
  EXPECT_EQ(::testing::internal::GetCapturedStderr(), "");
}

// ---------------------------------------------------------------------------
// JSON

// The text of a document: members in insertion order, two spaces of indent,
// the escapes JSON requires, doubles in their shortest round-trip form (a
// whole double with ".0"), integers exact to 64 bits, non-finite numbers as
// null.
TEST(IoJson, ExactText) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  using io::Json;
  const Json j = Json::object({
      {"name", "ridge \"A\"\\1\n\t\x01/\u00fc"},
      {"n", 42},
      {"dt", 0.1},
      {"whole", 1.0},
      {"big", -1e300},
      {"nan", nan},
      {"inf", inf},
      {"-inf", -inf},
      {"ok", true},
      {"none", nullptr},
      {"list", Json::array({1, -2.5, Json::array(), Json::object()})},
      {"nested", Json::object({{"seed", std::numeric_limits<std::uint64_t>::max()},
                               {"min", std::numeric_limits<std::int64_t>::min()}})},
      {"after", "last"},
  });
  EXPECT_EQ(io::dump_json(j), R"({
  "name": "ridge \"A\"\\1\n\t\u0001/ü",
  "n": 42,
  "dt": 0.1,
  "whole": 1.0,
  "big": -1e+300,
  "nan": null,
  "inf": null,
  "-inf": null,
  "ok": true,
  "none": null,
  "list": [
    1,
    -2.5,
    [],
    {}
  ],
  "nested": {
    "seed": 18446744073709551615,
    "min": -9223372036854775808
  },
  "after": "last"
})");
  EXPECT_EQ(io::dump_json(Json::object({{"a", Json::array({1, false})}, {"b", "x"}}), 0),
            R"({"a":[1,false],"b":"x"})");
  // Bytes that are not UTF-8 (a log line quoted in an error) do not make the
  // write fail: they become U+FFFD.
  EXPECT_EQ(io::dump_json(Json("a\xff"
                               "b")),
            "\"a\xef\xbf\xbd"
            "b\"");
}

TEST(IoJson, BuildByKey) {
  io::Json j;
  j["b"]["x"] = 1;
  j["a"] = 2;
  j["b"]["c"].push_back(2);
  j["b"]["x"] = "replaced"; // the same member, not a second one
  EXPECT_EQ(io::dump_json(j, 0), R"({"b":{"x":"replaced","c":[2]},"a":2})");
  EXPECT_THROW(j["b"]["c"]["x"], io::Json::type_error);
  EXPECT_THROW(j["b"]["x"].push_back(1), io::Json::type_error);
}

// Numbers read back from their text bit for bit: random bit patterns (every
// exponent range), the awkward cases by name, 64-bit integers at their ends.
TEST(IoJson, NumbersRoundTrip) {
  auto reread = [](const io::Json& v) { return io::parse_json(io::dump_json(v), "<test>"); };
  Random rng(3);
  for (int k = 0; k < 2000; ++k) {
    const double d = std::bit_cast<double>(rng.engine()());
    const auto text = io::dump_json(io::Json(d));
    if (!std::isfinite(d)) {
      EXPECT_EQ(text, "null");
      continue;
    }
    EXPECT_TRUE(same(std::strtod(text.c_str(), nullptr), d)) << text;
    EXPECT_TRUE(same(reread(io::Json(d)).get<double>(), d)) << text;
  }
  for (const double d : {0.1, 1.0 / 3, 1e-320 /* subnormal */, 5e-324, -0.0, 1e23,
                         std::numeric_limits<double>::max(), -std::numeric_limits<double>::min(),
                         9007199254740993.0, 1e-5, 123456789.0}) {
    const io::Json r = reread(io::Json(d));
    ASSERT_TRUE(r.is_number_float()) << io::dump_json(io::Json(d));
    EXPECT_TRUE(same(r.get<double>(), d)) << io::dump_json(io::Json(d));
  }
  EXPECT_EQ(io::dump_json(io::Json(0.1)), "0.1");
  EXPECT_EQ(io::dump_json(io::Json(1e-320)), "1e-320");
  const auto u = std::numeric_limits<std::uint64_t>::max();
  EXPECT_EQ(reread(io::Json(u)).get<std::uint64_t>(), u);
  EXPECT_EQ(reread(io::Json(u - 1)).get<std::uint64_t>(), u - 1);
  const auto i = std::numeric_limits<std::int64_t>::min();
  EXPECT_EQ(reread(io::Json(i)).get<std::int64_t>(), i);
}

// Non-finite numbers: written as null, read back as NaN where a number is
// expected; an absent key is nothing, a key of another type an error naming
// the file and the key.
TEST(IoJson, NonFiniteNumbersAndNumberMembers) {
  TempDir dir;
  const auto file = dir / "analysis.json";
  const double inf = std::numeric_limits<double>::infinity();
  io::write_json(file, io::Json::object({{"nan", std::numeric_limits<double>::quiet_NaN()},
                                         {"inf", inf},
                                         {"-inf", -inf},
                                         {"x", 2.5},
                                         {"n", 3},
                                         {"s", "text"},
                                         {"o", io::Json::object({{"t", true}})}}));
  EXPECT_EQ(read_text(file), R"({
  "nan": null,
  "inf": null,
  "-inf": null,
  "x": 2.5,
  "n": 3,
  "s": "text",
  "o": {
    "t": true
  }
}
)");
  const io::Json j = io::read_json(file);
  const auto source = file.string();
  for (const char* k : {"nan", "inf", "-inf"}) {
    const auto v = io::number_member(j, k, source);
    ASSERT_TRUE(v.has_value()) << k;
    EXPECT_TRUE(std::isnan(*v)) << k;
  }
  EXPECT_EQ(io::number_member(j, "x", source), 2.5);
  EXPECT_EQ(io::number_member(j, "n", source), 3.0);
  EXPECT_EQ(io::number_member(j, "absent", source), std::nullopt);
  EXPECT_EQ(io::number_member(io::Json::array({1}), "x", source), std::nullopt);
  auto error = [&](const io::Json& o, const char* key, std::string_view parent = {}) {
    try {
      io::number_member(o, key, source, parent);
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string("(no error)");
  };
  EXPECT_EQ(error(j, "s"), source + ": key 's' is a string, not a number");
  EXPECT_EQ(error(j, "o"), source + ": key 'o' is an object, not a number");
  EXPECT_EQ(error(j.at("o"), "t", "o"), source + ": key 'o.t' is a boolean, not a number");
  // Strings and members.
  ASSERT_NE(io::string_member(j, "s"), nullptr);
  EXPECT_EQ(*io::string_member(j, "s"), "text");
  EXPECT_EQ(io::string_member(j, "x"), nullptr);
  EXPECT_EQ(io::string_member(j, "absent"), nullptr);
  EXPECT_NE(io::member(j, "o"), nullptr);
  EXPECT_EQ(io::member(j, "absent"), nullptr);
  EXPECT_EQ(io::member(io::Json(1), "o"), nullptr);
}

// A file that is missing, a directory or not JSON: an InputError naming it
// (and the line of a syntax error).
TEST(IoJson, ReadErrorsNameTheFile) {
  TempDir dir;
  auto message = [](const fs::path& p) {
    try {
      io::read_json(p);
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string("(no error)");
  };
  const auto bad = dir / "summary.json";
  std::ofstream(bad) << "{\n  \"a\": [1, 2,\n}\n";
  EXPECT_THAT(message(bad), HasSubstr(bad.string() + ": line 3, column 1: syntax error"));
  for (const char* text : {"", "{} x", "\"open", "{\"a\" 1}", "[1,]", "nan", "{'a': 1}"}) {
    std::ofstream(bad, std::ios::trunc) << text;
    EXPECT_THAT(message(bad), HasSubstr(bad.string() + ": line ")) << text;
  }
  EXPECT_EQ(message(dir / "missing.json"), (dir / "missing.json").string() + ": no such JSON file");
  fs::create_directories(dir / "sub.json");
  EXPECT_THAT(message(dir / "sub.json"),
              HasSubstr((dir / "sub.json").string() + ": is a directory"));
  EXPECT_THROW(io::parse_json("{\"a\": tru}", "f"), InputError);
  EXPECT_EQ(io::parse_json(" {\"a\": [1, {\"b\": null}]} \n", "f").at("a").at(1).at("b"), nullptr);
}

TEST(IoJson, WriteAtomically) {
  TempDir dir;
  const auto file = dir / "summary.json";
  io::write_json(file, io::Json::object({{"old", 1}}));
  const auto j = io::Json::object({{"peak [N/m]", 1234.5}, {"steps", 100}});
  io::write_json(file, j);
  EXPECT_EQ(read_text(file), "{\n  \"peak [N/m]\": 1234.5,\n  \"steps\": 100\n}\n");
  EXPECT_EQ(io::read_json(file), j);
  EXPECT_EQ(dir.entries(), std::vector<std::string>{"summary.json"});
  const auto missing = dir / "no-such-dir" / "summary.json";
  expect_error_naming([&] { io::write_json(missing, j); }, missing);
}

// ---------------------------------------------------------------------------
// File helpers

TEST(IoFs, WriteFileAtomicReplaces) {
  TempDir dir;
  const auto file = dir / "a.txt";
  io::write_file_atomic(file, "first, longer content");
  io::write_file_atomic(file, "second");
  EXPECT_EQ(read_text(file), "second");
  io::write_file_atomic(file, "");
  EXPECT_EQ(read_text(file), "");
  EXPECT_EQ(dir.entries(), std::vector<std::string>{"a.txt"});
}

TEST(IoFs, AtomicFileRemovesUncommittedTemporary) {
  TempDir dir;
  const auto file = dir / "a.txt";
  {
    io::AtomicFile out(file);
    EXPECT_TRUE(fs::exists(out.temp()));
    EXPECT_EQ(out.temp().parent_path(), dir.path()) << "rename is atomic within a directory";
  } // e.g. the writer threw
  EXPECT_TRUE(dir.entries().empty());
  {
    io::AtomicFile out(file);
    std::ofstream(out.temp()) << "done";
    EXPECT_FALSE(fs::exists(file)) << "visible before commit";
    out.commit();
  }
  EXPECT_EQ(read_text(file), "done");
  EXPECT_EQ(dir.entries(), std::vector<std::string>{"a.txt"});
}

TEST(IoFs, EnsureDirectory) {
  TempDir dir;
  const auto nested = dir / "a" / "b" / "c";
  io::ensure_directory(nested);
  EXPECT_TRUE(fs::is_directory(nested));
  io::ensure_directory(nested); // existing is fine
  EXPECT_TRUE(fs::is_empty(nested)) << "the write probe remains";
  // A regular file where a directory is asked for, or in its path.
  io::write_file_atomic(dir / "file", "x");
  expect_error_naming([&] { io::ensure_directory(dir / "file"); }, dir / "file");
  expect_error_naming([&] { io::ensure_directory(dir / "file" / "sub"); }, dir / "file" / "sub");
}

TEST(IoFs, UnwritableDirectory) {
  if (geteuid() == 0) GTEST_SKIP() << "root writes into read-only directories";
  TempDir dir;
  const auto ro = dir / "ro";
  fs::create_directories(ro);
  fs::permissions(ro, fs::perms::owner_read | fs::perms::owner_exec);
  expect_error_naming([&] { io::ensure_directory(ro); }, ro);
  expect_error_naming([&] { io::write_file_atomic(ro / "x", "x"); }, ro / "x");
  fs::permissions(ro, fs::perms::owner_all);
}

TEST(IoFs, QuantityNames) {
  EXPECT_NO_THROW(io::check_quantity_name("F_I [N/m]", "column"));
  EXPECT_NO_THROW(io::check_quantity_name("damage [-]", "column"));
  for (const char* bad : {"F", "F []", "[N]", " [N]", "F [N", "F[N]", "a,b [m]", "x\n [m]"})
    EXPECT_THROW(io::check_quantity_name(bad, "column"), std::invalid_argument) << bad;
}

} // namespace
