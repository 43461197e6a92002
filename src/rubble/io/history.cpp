#include "rubble/io/history.h"
#include "rubble/io/hdf5_util.h"

#include "rubble/common/error.h"
#include "rubble/common/format.h"
#include "rubble/io/fs.h"

#include <hdf5.h>

#include <algorithm>
#include <array>
#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <set>
#include <sstream>
#include <stdexcept>
#include <utility>

namespace rubble::io {
namespace {

/// UTF-8 variable-length string type (h5py reads it as str).
H5Id string_type(const std::filesystem::path& path) {
  auto t = h5_check(H5Tcopy(H5T_C_S1), H5Tclose, "write", path);
  h5_check(H5Tset_size(t.get(), H5T_VARIABLE), "write", path);
  h5_check(H5Tset_cset(t.get(), H5T_CSET_UTF8), "write", path);
  return t;
}

void write_strings_attribute(hid_t object, const char* name, std::span<const std::string> values,
                             bool scalar, const std::filesystem::path& path) {
  const auto type = string_type(path);
  const hsize_t n = values.size();
  auto space = scalar ? h5_check(H5Screate(H5S_SCALAR), H5Sclose, "write", path)
                      : h5_check(H5Screate_simple(1, &n, nullptr), H5Sclose, "write", path);
  auto attr = h5_check(H5Acreate2(object, name, type.get(), space.get(), H5P_DEFAULT, H5P_DEFAULT),
                       H5Aclose, "write", path);
  std::vector<const char*> ptrs;
  for (const auto& v : values) ptrs.push_back(v.c_str());
  h5_check(H5Awrite(attr.get(), type.get(), ptrs.data()), "write", path);
}

std::vector<std::string> read_strings_attribute(hid_t object, const char* name,
                                                const std::filesystem::path& path) {
  const std::string what = cat("read the attribute '", name, "' of");
  auto attr = h5_check(H5Aopen(object, name, H5P_DEFAULT), H5Aclose, what, path);
  auto space = h5_check(H5Aget_space(attr.get()), H5Sclose, what, path);
  const auto n = H5Sget_simple_extent_npoints(space.get());
  if (n < 0) throw file_error(what, path, h5_error_text());
  const auto type = string_type(path);
  std::vector<char*> buf(static_cast<std::size_t>(n), nullptr);
  h5_check(H5Aread(attr.get(), type.get(), buf.data()), what, path);
  std::vector<std::string> out;
  for (char* s : buf) out.emplace_back(s ? s : "");
  // HDF5 allocated the strings (H5Dvlen_reclaim is the HDF5 1.10 name of
  // H5Treclaim).
  H5Dvlen_reclaim(type.get(), space.get(), H5P_DEFAULT, buf.data());
  return out;
}

struct FileCloser {
  void operator()(std::FILE* f) const { std::fclose(f); }
};
using FilePtr = std::unique_ptr<std::FILE, FileCloser>;

FilePtr open_csv(const std::filesystem::path& path, const char* mode) {
  FilePtr f(std::fopen(path.c_str(), mode));
  if (!f) throw file_error(mode[0] == 'a' ? "append to" : "create", path, std::strerror(errno));
  return f;
}

std::string csv_header(std::span<const std::string> columns) {
  std::string h;
  for (const auto& c : columns) h += (h.empty() ? "" : ",") + c;
  return h + "\n";
}

void check_columns(std::span<const std::string> columns) {
  if (columns.empty()) throw std::invalid_argument("HistoryWriter: no columns");
  std::set<std::string> seen;
  for (const auto& c : columns) {
    check_quantity_name(c, "history column");
    if (!seen.insert(c).second)
      throw std::invalid_argument(cat("history column '", c, "' appears twice"));
  }
}

std::filesystem::path with_suffix(const std::filesystem::path& base, const char* suffix) {
  auto p = base;
  p += suffix;
  return p;
}

/// The table of an open history file.
HistoryTable read_table(hid_t file, const std::filesystem::path& path) {
  HistoryTable t;
  auto dset = h5_check(H5Dopen2(file, "history", H5P_DEFAULT), H5Dclose,
                       "read the dataset /history of", path);
  t.columns = read_strings_attribute(dset.get(), "columns", path);
  auto space = h5_check(H5Dget_space(dset.get()), H5Sclose, "read", path);
  std::array<hsize_t, 2> dims{};
  if (H5Sget_simple_extent_ndims(space.get()) != 2 ||
      H5Sget_simple_extent_dims(space.get(), dims.data(), nullptr) < 0 ||
      dims[1] != t.columns.size())
    throw file_error("read", path, "/history is not a rows x columns table");
  t.values.resize(dims[0] * dims[1]);
  if (!t.values.empty())
    h5_check(H5Dread(dset.get(), H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, t.values.data()),
             "read", path);
  const hid_t root = file;
  auto seed =
      h5_check(H5Aopen(root, "seed", H5P_DEFAULT), H5Aclose, "read the attribute 'seed' of", path);
  h5_check(H5Aread(seed.get(), H5T_NATIVE_UINT64, &t.metadata.seed), "read", path);
  t.metadata.scene = read_strings_attribute(root, "scene", path).at(0);
  t.metadata.version = read_strings_attribute(root, "rubble_version", path).at(0);
  return t;
}

std::string join(std::span<const std::string> v) {
  std::string s;
  for (const auto& x : v) s += (s.empty() ? "'" : ", '") + x + "'";
  return s;
}

} // namespace

struct HistoryWriter::Impl {
  std::filesystem::path csv_path, h5_path;
  std::vector<std::string> columns;
  FilePtr csv;
  H5Id file, dataset, memspace;
  hsize_t rows = 0;
  std::string line; ///< reused by record(): no allocation per record

  ~Impl() {
    H5Quiet quiet; // closing must not print either
    memspace.reset();
    dataset.reset();
    file.reset();
  }

  /// The memory space of one row, made once.
  void make_memspace() {
    const std::array<hsize_t, 2> one_row{1, columns.size()};
    memspace = h5_check(H5Screate_simple(2, one_row.data(), nullptr), H5Sclose, "write", h5_path);
  }
};

HistoryWriter::HistoryWriter(std::unique_ptr<Impl> impl) : _impl(std::move(impl)) {}

HistoryWriter::HistoryWriter(const std::filesystem::path& base, std::vector<std::string> columns,
                             const HistoryMetadata& metadata)
    : _impl(std::make_unique<Impl>()) {
  check_columns(columns);
  H5Quiet quiet;
  auto& m = *_impl;
  m.csv_path = with_suffix(base, ".csv");
  m.h5_path = with_suffix(base, ".h5");
  m.columns = std::move(columns);

  m.csv = open_csv(m.csv_path, "wb");
  const auto header = csv_header(m.columns);
  if (std::fputs(header.c_str(), m.csv.get()) < 0 || std::fflush(m.csv.get()) != 0)
    throw file_error("write", m.csv_path, std::strerror(errno));

  const auto& path = m.h5_path;
  const auto fapl = file_access(path);
  m.file = h5_check(H5Fcreate(path.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, fapl.get()), H5Fclose,
                    "create", path);
  const hsize_t ncols = m.columns.size();
  const std::array<hsize_t, 2> dims{0, ncols}, maxdims{H5S_UNLIMITED, ncols};
  // Chunks of about 8 KiB: the flush after every record rewrites the last
  // chunk, so chunks stay small; at least 16 rows so the chunk index stays
  // short for long runs.
  const std::array<hsize_t, 2> chunk{std::max<hsize_t>(16, 1024 / ncols), ncols};
  auto space = h5_check(H5Screate_simple(2, dims.data(), maxdims.data()), H5Sclose, "write", path);
  auto dcpl = h5_check(H5Pcreate(H5P_DATASET_CREATE), H5Pclose, "write", path);
  h5_check(H5Pset_chunk(dcpl.get(), 2, chunk.data()), "write", path);
  m.dataset = h5_check(H5Dcreate2(m.file.get(), "history", H5T_IEEE_F64LE, space.get(), H5P_DEFAULT,
                                  dcpl.get(), H5P_DEFAULT),
                       H5Dclose, "write", path);
  write_strings_attribute(m.dataset.get(), "columns", m.columns, false, path);

  auto seed_space = h5_check(H5Screate(H5S_SCALAR), H5Sclose, "write", path);
  auto seed = h5_check(
      H5Acreate2(m.file.get(), "seed", H5T_STD_U64LE, seed_space.get(), H5P_DEFAULT, H5P_DEFAULT),
      H5Aclose, "write", path);
  h5_check(H5Awrite(seed.get(), H5T_NATIVE_UINT64, &metadata.seed), "write", path);
  write_strings_attribute(m.file.get(), "scene", std::span(&metadata.scene, 1), true, path);
  write_strings_attribute(m.file.get(), "rubble_version", std::span(&metadata.version, 1), true,
                          path);
  h5_check(H5Fflush(m.file.get(), H5F_SCOPE_LOCAL), "write", path);
  m.make_memspace();
}

HistoryWriter HistoryWriter::resume(const std::filesystem::path& base,
                                    std::vector<std::string> columns, std::int64_t keep_rows) {
  check_columns(columns);
  H5Quiet quiet;
  auto impl = std::make_unique<Impl>();
  auto& m = *impl;
  m.csv_path = with_suffix(base, ".csv");
  m.h5_path = with_suffix(base, ".h5");
  m.columns = std::move(columns);

  // HDF5: keep the leading keep_rows rows.
  const auto& path = m.h5_path;
  if (!std::filesystem::exists(path)) throw file_error("resume from", path, "no such file");
  const auto fapl = file_access(path);
  m.file = h5_check(H5Fopen(path.c_str(), H5F_ACC_RDWR, fapl.get()), H5Fclose, "resume from", path);
  const auto table = read_table(m.file.get(), path);
  if (table.columns != m.columns)
    throw file_error(
        "resume from", path,
        cat("it has the columns ", join(table.columns), ", this run writes ", join(m.columns)));
  const std::size_t ncols = m.columns.size();
  const auto keep = static_cast<std::size_t>(std::max<std::int64_t>(keep_rows, 0));
  if (table.num_rows() < keep)
    throw file_error("resume from", path,
                     cat("it holds ", table.num_rows(), " rows, the checkpoint was written after ",
                         keep, ": it is not the history of this checkpoint's run"));
  m.rows = keep;
  m.dataset =
      h5_check(H5Dopen2(m.file.get(), "history", H5P_DEFAULT), H5Dclose, "resume from", path);
  const std::array<hsize_t, 2> dims{m.rows, ncols};
  h5_check(H5Dset_extent(m.dataset.get(), dims.data()), "truncate", path);
  h5_check(H5Fflush(m.file.get(), H5F_SCOPE_LOCAL), "truncate", path);
  m.make_memspace();

  // CSV: the same number of complete lines (a partial last line, from a run
  // killed while writing it, is never among them).
  std::ifstream in(m.csv_path, std::ios::binary);
  if (!in) throw file_error("resume from", m.csv_path, std::strerror(errno));
  std::stringstream buffer;
  buffer << in.rdbuf();
  in.close();
  const std::string text = buffer.str();
  const std::string header = csv_header(m.columns);
  if (text.compare(0, header.size(), header) != 0)
    throw file_error("resume from", m.csv_path,
                     cat("its header is not the columns ", join(m.columns)));
  std::size_t end = header.size();
  hsize_t kept = 0;
  for (std::size_t eol; kept < m.rows && (eol = text.find('\n', end)) != std::string::npos;
       end = eol + 1)
    ++kept;
  if (kept != m.rows)
    throw file_error("resume from", m.csv_path,
                     cat("it holds ", kept, " complete rows, the checkpoint was written after ",
                         m.rows, ": it is not the history of this checkpoint's run"));
  write_file_atomic(m.csv_path, std::string_view(text).substr(0, end));
  m.csv = open_csv(m.csv_path, "ab");
  return HistoryWriter(std::move(impl));
}

HistoryWriter::HistoryWriter(HistoryWriter&&) noexcept = default;
HistoryWriter& HistoryWriter::operator=(HistoryWriter&&) noexcept = default;
HistoryWriter::~HistoryWriter() = default;

void HistoryWriter::record(std::span<const double> row) {
  auto& m = *_impl;
  injected_write_fault("history", m.h5_path);
  const std::size_t ncols = m.columns.size();
  if (row.size() != ncols)
    throw std::invalid_argument(
        cat("HistoryWriter::record: ", row.size(), " values for ", ncols, " columns"));

  m.line.clear();
  std::array<char, 32> buf{};
  for (std::size_t i = 0; i < ncols; ++i) {
    if (i > 0) m.line += ',';
    const int n = std::snprintf(buf.data(), buf.size(), "%.17g", row[i]);
    m.line.append(buf.data(), static_cast<std::size_t>(n));
  }
  m.line += '\n';
  if (std::fwrite(m.line.data(), 1, m.line.size(), m.csv.get()) != m.line.size() ||
      std::fflush(m.csv.get()) != 0)
    throw file_error("write", m.csv_path, std::strerror(errno));

  H5Quiet quiet;
  const auto& path = m.h5_path;
  const std::array<hsize_t, 2> dims{m.rows + 1, ncols}, start{m.rows, 0}, count{1, ncols};
  h5_check(H5Dset_extent(m.dataset.get(), dims.data()), "write", path);
  auto fspace = h5_check(H5Dget_space(m.dataset.get()), H5Sclose, "write", path);
  h5_check(H5Sselect_hyperslab(fspace.get(), H5S_SELECT_SET, start.data(), nullptr, count.data(),
                               nullptr),
           "write", path);
  h5_check(H5Dwrite(m.dataset.get(), H5T_NATIVE_DOUBLE, m.memspace.get(), fspace.get(), H5P_DEFAULT,
                    row.data()),
           "write", path);
  h5_check(H5Fflush(m.file.get(), H5F_SCOPE_LOCAL), "write", path);
  ++m.rows;
}

const std::vector<std::string>& HistoryWriter::columns() const {
  return _impl->columns;
}
std::int64_t HistoryWriter::num_rows() const {
  return static_cast<std::int64_t>(_impl->rows);
}
const std::filesystem::path& HistoryWriter::csv_path() const {
  return _impl->csv_path;
}
const std::filesystem::path& HistoryWriter::h5_path() const {
  return _impl->h5_path;
}

HistoryTable read_history_h5(const std::filesystem::path& path) {
  H5Quiet quiet;
  if (!std::filesystem::exists(path)) throw file_error("read", path, "no such file");
  const auto fapl = file_access(path);
  auto file = h5_check(H5Fopen(path.c_str(), H5F_ACC_RDONLY, fapl.get()), H5Fclose, "read", path);
  return read_table(file.get(), path);
}

} // namespace rubble::io
