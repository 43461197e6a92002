#include "rubble/io/vtk.h"

#include "rubble/common/error.h"
#include "rubble/common/format.h"
#include "rubble/io/fs.h"

#include <vtkCallbackCommand.h>
#include <vtkCellArray.h>
#include <vtkCellData.h>
#include <vtkCellType.h>
#include <vtkDoubleArray.h>
#include <vtkExecutive.h>
#include <vtkIdTypeArray.h>
#include <vtkNew.h>
#include <vtkPointData.h>
#include <vtkPoints.h>
#include <vtkSmartPointer.h>
#include <vtkTypeInt32Array.h>
#include <vtkUnsignedCharArray.h>
#include <vtkUnstructuredGrid.h>
#include <vtkXMLUnstructuredGridReader.h>
#include <vtkXMLUnstructuredGridWriter.h>

#include <algorithm>
#include <bit>
#include <cctype>
#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <optional>
#include <set>
#include <sstream>
#include <stdexcept>

namespace rubble::io {
namespace {

int vtk_cell_type(mesh::CellType t) {
  switch (t) {
  case mesh::CellType::tri3:
    return VTK_TRIANGLE;
  case mesh::CellType::tri6:
    return VTK_QUADRATIC_TRIANGLE;
  case mesh::CellType::tet4:
    return VTK_TETRA;
  }
  throw std::logic_error("vtk_cell_type: unknown cell type");
}

/// The VTK type of a facet of a cell of type t, nodes in facet_nodes() order
/// (tri6 edges: two ends then the mid node, which is VTK's order too).
int vtk_facet_type(mesh::CellType t) {
  switch (t) {
  case mesh::CellType::tri3:
    return VTK_LINE;
  case mesh::CellType::tri6:
    return VTK_QUADRATIC_EDGE;
  case mesh::CellType::tet4:
    return VTK_TRIANGLE;
  }
  throw std::logic_error("vtk_facet_type: unknown cell type");
}

/// Collects what VTK reports through an object's error and warning events.
/// An object with an observer for these events does not print them, so
/// VTK's complaints become the text of rubble's exceptions instead of noise
/// on stderr.
class VtkMessages {
public:
  VtkMessages() {
    _command->SetClientData(this);
    _command->SetCallback(&VtkMessages::on_event);
  }
  VtkMessages(const VtkMessages&) = delete;
  VtkMessages& operator=(const VtkMessages&) = delete;
  // The command outlives this object inside VTK's observer lists: detach it.
  ~VtkMessages() { _command->SetClientData(nullptr); }

  vtkCommand* command() { return _command; }
  void observe(vtkObject* o) {
    o->AddObserver(vtkCommand::ErrorEvent, _command);
    o->AddObserver(vtkCommand::WarningEvent, _command);
  }
  bool empty() const { return _text.empty(); }
  const std::string& text() const { return _text; }

private:
  static void on_event(vtkObject*, unsigned long, void* client, void* call) {
    auto* self = static_cast<VtkMessages*>(client);
    if (self == nullptr || call == nullptr) return;
    // VTK's messages read "ERROR: In file.cxx, line N\nClass (0x...): text":
    // keep the text.
    std::string m = static_cast<const char*>(call);
    if (const auto p = m.find("): "); p != std::string::npos) m.erase(0, p + 3);
    while (!m.empty() && std::isspace(static_cast<unsigned char>(m.back()))) m.pop_back();
    if (!self->_text.empty()) self->_text += "; ";
    self->_text += m;
  }

  vtkNew<vtkCallbackCommand> _command;
  std::string _text;
};

void check_size(std::size_t size, std::size_t expected, std::string_view what) {
  if (size != expected)
    throw std::invalid_argument(cat(what, " has ", size, " values, ", expected, " expected"));
}

vtkSmartPointer<vtkDoubleArray> double_array(const std::string& name, int components,
                                             std::span<const double> values) {
  auto a = vtkSmartPointer<vtkDoubleArray>::New();
  a->SetName(name.c_str());
  a->SetNumberOfComponents(components);
  a->SetNumberOfTuples(static_cast<vtkIdType>(values.size() / components));
  std::copy(values.begin(), values.end(), a->GetPointer(0));
  return a;
}

vtkSmartPointer<vtkTypeInt32Array> int_array(const std::string& name,
                                             std::span<const std::int32_t> values) {
  auto a = vtkSmartPointer<vtkTypeInt32Array>::New();
  a->SetName(name.c_str());
  a->SetNumberOfTuples(static_cast<vtkIdType>(values.size()));
  std::copy(values.begin(), values.end(), a->GetPointer(0));
  return a;
}

/// Adds the caller's fields to point or cell data after checking them
/// against the `count` points or cells and the names already in use.
void add_fields(vtkDataSetAttributes* data, std::span<const Field> fields, std::size_t count,
                std::string_view kind, std::set<std::string>& names) {
  for (const auto& f : fields) {
    check_quantity_name(f.name, cat(kind, " field"));
    if (!names.insert(f.name).second)
      throw std::invalid_argument(cat(kind, " field '", f.name, "': the name is already used"));
    if (f.components < 1)
      throw std::invalid_argument(
          cat(kind, " field '", f.name, "': ", f.components, " components"));
    check_size(f.values.size(), count * static_cast<std::size_t>(f.components),
               cat(kind, " field '", f.name, "'"));
    data->AddArray(double_array(f.name, f.components, f.values));
  }
}

vtkSmartPointer<vtkCellArray> cell_array(std::vector<vtkIdType> offsets,
                                         std::vector<vtkIdType> connectivity) {
  vtkNew<vtkIdTypeArray> off, conn;
  off->SetNumberOfTuples(static_cast<vtkIdType>(offsets.size()));
  std::copy(offsets.begin(), offsets.end(), off->GetPointer(0));
  conn->SetNumberOfTuples(static_cast<vtkIdType>(connectivity.size()));
  std::copy(connectivity.begin(), connectivity.end(), conn->GetPointer(0));
  auto cells = vtkSmartPointer<vtkCellArray>::New();
  cells->SetData(off, conn);
  return cells;
}

/// Writes the grid under a temporary name, then renames it over `path`.
/// (Not through an in-memory string: VTK grows and copies that string,
/// which cost half the time of a frame.)
void write_grid(const std::filesystem::path& path, vtkUnstructuredGrid* grid) {
  injected_write_fault("frame", path);
  AtomicFile out(path);
  vtkNew<vtkXMLUnstructuredGridWriter> writer;
  VtkMessages messages;
  messages.observe(writer);
  // The pipeline's own report of a failed write (a full disk) too: it is
  // the exception's text, not a line on the terminal.
  messages.observe(writer->GetExecutive());
  writer->SetInputData(grid);
  writer->SetDataModeToAppended();
  writer->EncodeAppendedDataOff(); // raw binary, not base64
  writer->SetCompressorTypeToZLib();
  // Level 1, not VTK's default 5: on a 20k-cell frame (BM_WriteVtu/100)
  // it writes 0.99 MiB in 39 ms against 0.97 MiB in 52 ms (2% larger, 25%
  // faster; uncompressed: 1.94 MiB in 15 ms). Float data compress little
  // more at higher levels, and frames are written often.
  writer->SetCompressionLevel(1);
  writer->SetHeaderTypeToUInt64(); // arrays over 4 GiB
  writer->SetFileName(out.temp().c_str());
  errno = 0;
  if (writer->Write() == 0 || !messages.empty()) {
    // VTK's first line, and the system's reason (a full disk) when it left one.
    const int err = errno;
    std::string why = messages.empty() ? std::string("VTK could not write the grid")
                                       : messages.text().substr(0, messages.text().find('\n'));
    if (err != 0) why = cat(std::strerror(err), " (", why, ")");
    throw file_error("write", path, why);
  }
  out.commit();
}

std::string xml_escape(std::string_view s) {
  std::string out;
  for (char c : s) switch (c) {
    case '&':
      out += "&amp;";
      break;
    case '<':
      out += "&lt;";
      break;
    case '>':
      out += "&gt;";
      break;
    case '"':
      out += "&quot;";
      break;
    default:
      out += c;
    }
  return out;
}

std::string xml_unescape(std::string_view s) {
  static constexpr std::pair<std::string_view, char> entities[] = {
      {"&amp;", '&'}, {"&lt;", '<'}, {"&gt;", '>'}, {"&quot;", '"'}, {"&apos;", '\''}};
  std::string out;
  for (std::size_t i = 0; i < s.size();) {
    bool replaced = false;
    for (const auto& [entity, c] : entities)
      if (s.substr(i, entity.size()) == entity) {
        out += c;
        i += entity.size();
        replaced = true;
        break;
      }
    if (!replaced) out += s[i++];
  }
  return out;
}

/// The value of attribute `name` in one XML element's text, if present.
std::optional<std::string_view> attribute(std::string_view element, std::string_view name) {
  const std::string key = cat(" ", name, "=\"");
  const auto p = element.find(key);
  if (p == std::string_view::npos) return std::nullopt;
  const auto begin = p + key.size();
  const auto end = element.find('"', begin);
  if (end == std::string_view::npos) return std::nullopt;
  return element.substr(begin, end - begin);
}

VtuArray read_array(vtkDataArray* a) {
  VtuArray out;
  out.name = a->GetName() ? a->GetName() : "";
  out.components = a->GetNumberOfComponents();
  out.type = a->GetDataTypeAsString();
  const vtkIdType n = a->GetNumberOfTuples();
  out.values.resize(static_cast<std::size_t>(n) * out.components);
  for (vtkIdType t = 0; t < n; ++t)
    for (int c = 0; c < out.components; ++c)
      out.values[static_cast<std::size_t>(t) * out.components + c] = a->GetComponent(t, c);
  return out;
}

std::vector<VtuArray> read_arrays(vtkDataSetAttributes* data) {
  std::vector<VtuArray> out;
  for (int i = 0; i < data->GetNumberOfArrays(); ++i)
    if (auto* a = data->GetArray(i)) out.push_back(read_array(a)); // skips string arrays
  return out;
}

const VtuArray* find_array(const std::vector<VtuArray>& arrays, std::string_view name) {
  for (const auto& a : arrays)
    if (a.name == name) return &a;
  return nullptr;
}

} // namespace

void write_vtu(const std::filesystem::path& path, const mesh::Mesh& mesh,
               std::span<const double> x_current, std::span<const double> velocity,
               std::span<const Field> point_fields, std::span<const Field> cell_fields) {
  const auto nn = static_cast<std::size_t>(mesh.num_nodes());
  const auto nc = static_cast<std::size_t>(mesh.num_cells());
  check_size(x_current.size(), 3 * nn, "write_vtu: x_current");
  check_size(velocity.size(), 3 * nn, "write_vtu: velocity");

  vtkNew<vtkUnstructuredGrid> grid;
  vtkNew<vtkPoints> points;
  points->SetData(double_array("Points", 3, x_current));
  grid->SetPoints(points);

  const auto& cells = mesh.cells();
  std::vector<vtkIdType> offsets(cells.offsets().begin(), cells.offsets().end());
  std::vector<vtkIdType> connectivity(cells.array().begin(), cells.array().end());
  vtkNew<vtkUnsignedCharArray> types;
  types->SetNumberOfTuples(static_cast<vtkIdType>(nc));
  std::fill_n(types->GetPointer(0), nc,
              static_cast<unsigned char>(vtk_cell_type(mesh.cell_type())));
  grid->SetCells(types, cell_array(std::move(offsets), std::move(connectivity)));

  std::vector<std::int32_t> material(nc);
  const auto body = mesh.cell_body();
  const auto body_material = mesh.body_material();
  for (std::size_t c = 0; c < nc; ++c) material[c] = body_material[body[c]];
  grid->GetCellData()->AddArray(int_array("body_id", body));
  grid->GetCellData()->AddArray(int_array("material_id", material));

  std::vector<double> u(3 * nn);
  const auto x_ref = mesh.x();
  for (std::size_t i = 0; i < 3 * nn; ++i) u[i] = x_current[i] - x_ref[i];
  grid->GetPointData()->AddArray(double_array("displacement [m]", 3, u));
  grid->GetPointData()->AddArray(double_array("velocity [m/s]", 3, velocity));

  std::set<std::string> point_names{"displacement [m]", "velocity [m/s]"};
  std::set<std::string> cell_names{"body_id", "material_id"};
  add_fields(grid->GetPointData(), point_fields, nn, "point", point_names);
  add_fields(grid->GetCellData(), cell_fields, nc, "cell", cell_names);
  write_grid(path, grid);
}

void write_polygons_vtu(const std::filesystem::path& path, std::span<const double> points,
                        std::span<const std::int64_t> offsets,
                        std::span<const std::pair<std::string, std::vector<std::int32_t>>> ints) {
  if (offsets.empty() || offsets.front() != 0 ||
      3 * static_cast<std::size_t>(offsets.back()) != points.size())
    throw std::invalid_argument("write_polygons_vtu: offsets do not match the points");
  const std::size_t nc = offsets.size() - 1;
  vtkNew<vtkUnstructuredGrid> grid;
  vtkNew<vtkPoints> pts;
  pts->SetData(double_array("Points", 3, points));
  grid->SetPoints(pts);
  std::vector<vtkIdType> off(offsets.begin(), offsets.end()), conn(offsets.back());
  for (std::size_t i = 0; i < conn.size(); ++i) conn[i] = static_cast<vtkIdType>(i);
  vtkNew<vtkUnsignedCharArray> types;
  types->SetNumberOfTuples(static_cast<vtkIdType>(nc));
  std::fill_n(types->GetPointer(0), nc, static_cast<unsigned char>(VTK_POLYGON));
  grid->SetCells(types, cell_array(std::move(off), std::move(conn)));
  for (const auto& [name, values] : ints) {
    check_size(values.size(), nc, cat("write_polygons_vtu: '", name, "'"));
    grid->GetCellData()->AddArray(int_array(name, values));
  }
  write_grid(path, grid);
}

void write_bond_facets_vtu(const std::filesystem::path& path, const mesh::Mesh& mesh,
                           std::span<const double> x_current,
                           std::span<const std::int32_t> bond_state, std::span<const double> damage,
                           std::span<const Field> cell_fields) {
  const auto& bonds = mesh.bonds();
  const std::size_t nf = bonds.size();
  const auto npf = static_cast<std::size_t>(mesh::num_facet_nodes(mesh.cell_type()));
  check_size(x_current.size(), 3 * static_cast<std::size_t>(mesh.num_nodes()),
             "write_bond_facets_vtu: x_current");
  check_size(bond_state.size(), nf, "write_bond_facets_vtu: bond_state");
  check_size(damage.size(), nf, "write_bond_facets_vtu: damage");

  // Points of their own per facet: the two sides separate once a bond
  // breaks, and the facet is drawn midway with the gap as a vector.
  const std::size_t np = nf * npf;
  std::vector<double> x(3 * np), opening(3 * np);
  for (std::size_t p = 0; p < np; ++p) {
    const auto a = static_cast<std::size_t>(bonds.nodes_a[p]);
    const auto b = static_cast<std::size_t>(bonds.nodes_b[p]);
    for (std::size_t d = 0; d < 3; ++d) {
      x[3 * p + d] = 0.5 * (x_current[3 * a + d] + x_current[3 * b + d]);
      opening[3 * p + d] = x_current[3 * b + d] - x_current[3 * a + d];
    }
  }

  vtkNew<vtkUnstructuredGrid> grid;
  vtkNew<vtkPoints> points;
  points->SetData(double_array("Points", 3, x));
  grid->SetPoints(points);
  std::vector<vtkIdType> offsets(nf + 1), connectivity(np);
  for (std::size_t k = 0; k <= nf; ++k) offsets[k] = static_cast<vtkIdType>(k * npf);
  for (std::size_t p = 0; p < np; ++p) connectivity[p] = static_cast<vtkIdType>(p);
  vtkNew<vtkUnsignedCharArray> types;
  types->SetNumberOfTuples(static_cast<vtkIdType>(nf));
  std::fill_n(types->GetPointer(0), nf,
              static_cast<unsigned char>(vtk_facet_type(mesh.cell_type())));
  grid->SetCells(types, cell_array(std::move(offsets), std::move(connectivity)));

  grid->GetPointData()->AddArray(double_array("opening [m]", 3, opening));
  grid->GetCellData()->AddArray(int_array("bond_state", bond_state));
  grid->GetCellData()->AddArray(int_array("interface_id", bonds.interface_id));
  grid->GetCellData()->AddArray(double_array("damage [-]", 1, damage));
  std::set<std::string> cell_names{"bond_state", "interface_id", "damage [-]"};
  add_fields(grid->GetCellData(), cell_fields, nf, "bond cell", cell_names);
  write_grid(path, grid);
}

const VtuArray* VtuGrid::point_array(std::string_view name) const {
  return find_array(point_arrays, name);
}
const VtuArray* VtuGrid::cell_array(std::string_view name) const {
  return find_array(cell_arrays, name);
}

VtuGrid read_vtu(const std::filesystem::path& path) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) throw file_error("read", path, "no such file");
  vtkNew<vtkXMLUnstructuredGridReader> reader;
  if (reader->CanReadFile(path.c_str()) == 0)
    throw file_error("read", path, "it is not a VTK XML unstructured grid (.vtu) file");
  VtkMessages messages, pipeline;
  messages.observe(reader);
  reader->SetReaderErrorObserver(messages.command());
  reader->SetParserErrorObserver(messages.command());
  // The pipeline adds "algorithm returned failure" to the reader's own
  // message: silence it, and use it only if the reader said nothing.
  pipeline.observe(reader->GetExecutive());
  reader->SetFileName(path.c_str());
  reader->Update();
  if (!messages.empty() || !pipeline.empty())
    throw file_error("read", path, messages.empty() ? pipeline.text() : messages.text());
  vtkUnstructuredGrid* grid = reader->GetOutput();

  VtuGrid out;
  if (vtkPoints* p = grid->GetPoints()) {
    out.x.resize(static_cast<std::size_t>(p->GetNumberOfPoints()) * 3);
    for (vtkIdType i = 0; i < p->GetNumberOfPoints(); ++i) p->GetPoint(i, out.x.data() + 3 * i);
  }
  if (vtkCellArray* cells = grid->GetCells()) {
    vtkDataArray* off = cells->GetOffsetsArray();
    vtkDataArray* conn = cells->GetConnectivityArray();
    for (vtkIdType i = 0; i < off->GetNumberOfTuples(); ++i)
      out.offsets.push_back(static_cast<std::int64_t>(off->GetComponent(i, 0)));
    for (vtkIdType i = 0; i < conn->GetNumberOfTuples(); ++i)
      out.connectivity.push_back(static_cast<std::int64_t>(conn->GetComponent(i, 0)));
  }
  for (vtkIdType c = 0; c < grid->GetNumberOfCells(); ++c)
    out.cell_types.push_back(static_cast<std::uint8_t>(grid->GetCellType(c)));
  out.point_arrays = read_arrays(grid->GetPointData());
  out.cell_arrays = read_arrays(grid->GetCellData());
  return out;
}

// ---------------------------------------------------------------------------
// PvdSeries

PvdSeries::PvdSeries(std::filesystem::path path) : PvdSeries(std::move(path), {}) {}

PvdSeries::PvdSeries(std::filesystem::path path, std::vector<Entry> entries)
    : _path(std::move(path)), _entries(std::move(entries)) {
  write();
}

PvdSeries PvdSeries::resume(std::filesystem::path path, std::size_t keep) {
  std::ifstream in(path);
  if (!in) throw file_error("read", path, std::strerror(errno));
  std::stringstream buffer;
  buffer << in.rdbuf();
  const std::string text = buffer.str();
  if (text.find("<VTKFile type=\"Collection\"") == std::string::npos ||
      text.find("</Collection>") == std::string::npos)
    throw file_error("resume", path, "it is not a complete .pvd index");
  std::vector<Entry> entries;
  std::istringstream lines(text);
  for (std::string line; std::getline(lines, line);) {
    if (line.find("<DataSet ") == std::string::npos) continue;
    const auto t = attribute(line, "timestep");
    const auto file = attribute(line, "file");
    if (!t || !file) throw file_error("resume", path, cat("cannot parse the line '", line, "'"));
    const std::string ts(*t);
    char* end = nullptr;
    const double time = std::strtod(ts.c_str(), &end);
    if (end == ts.c_str() || *end != '\0')
      throw file_error("resume", path, cat("bad timestep '", ts, "'"));
    if (entries.size() < keep) entries.push_back({time, xml_unescape(*file)});
  }
  if (entries.size() < keep)
    throw file_error("resume", path,
                     cat("it lists ", entries.size(), " frames, the checkpoint was written after ",
                         keep, ": it is not the series of this checkpoint's run"));
  return PvdSeries(std::move(path), std::move(entries));
}

void PvdSeries::add(double time, const std::filesystem::path& file) {
  std::filesystem::path rel = file;
  if (file.is_absolute()) {
    const auto dir = std::filesystem::absolute(_path).parent_path();
    if (auto r = file.lexically_normal().lexically_relative(dir.lexically_normal()); !r.empty())
      rel = r;
  }
  _entries.push_back({time, rel});
  write();
}

void PvdSeries::write() const {
  std::string text = cat("<?xml version=\"1.0\"?>\n<VTKFile type=\"Collection\" version=\"0.1\" "
                         "byte_order=\"",
                         std::endian::native == std::endian::little ? "LittleEndian" : "BigEndian",
                         "\">\n  <Collection>\n");
  for (const auto& e : _entries)
    text += cat("    <DataSet timestep=\"", fmt_g(e.time, 17), "\" group=\"\" part=\"0\" file=\"",
                xml_escape(e.file.generic_string()), "\"/>\n");
  text += "  </Collection>\n</VTKFile>\n";
  write_file_atomic(_path, text);
}

} // namespace rubble::io
