#include "rubble/io/checkpoint.h"

#include "rubble/io/hdf5_util.h"

namespace rubble::io {
namespace {

constexpr const char* format_attribute = "rubble_checkpoint_format";

template <typename T>
void write_array(hid_t group, const std::string& name, const std::vector<T>& v, hid_t type,
                 const std::filesystem::path& path) {
  const hsize_t n = v.size();
  auto space = h5_check(H5Screate_simple(1, &n, nullptr), H5Sclose, "write", path);
  auto set = h5_check(
      H5Dcreate2(group, name.c_str(), type, space.get(), H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT),
      H5Dclose, "write", path);
  if (n > 0)
    h5_check(H5Dwrite(set.get(), type, H5S_ALL, H5S_ALL, H5P_DEFAULT, v.data()), "write", path);
}

template <typename T>
std::vector<T> read_array(hid_t group, const char* name, hid_t type,
                          const std::filesystem::path& path) {
  auto set = h5_check(H5Dopen2(group, name, H5P_DEFAULT), H5Dclose, "read", path);
  auto space = h5_check(H5Dget_space(set.get()), H5Sclose, "read", path);
  hsize_t n = 0;
  if (H5Sget_simple_extent_ndims(space.get()) != 1)
    throw file_error("read", path, cat("dataset '", name, "' is not one-dimensional"));
  H5Sget_simple_extent_dims(space.get(), &n, nullptr);
  std::vector<T> v(n);
  if (n > 0)
    h5_check(H5Dread(set.get(), type, H5S_ALL, H5S_ALL, H5P_DEFAULT, v.data()), "read", path);
  return v;
}

struct Names {
  std::vector<std::string> names;
};
herr_t collect_name(hid_t, const char* name, const H5L_info_t*, void* data) {
  static_cast<Names*>(data)->names.emplace_back(name);
  return 0;
}

} // namespace

void write_checkpoint(const std::filesystem::path& file, const Checkpoint& c) {
  injected_write_fault("checkpoint", file);
  H5Quiet quiet;
  AtomicFile out(file);
  {
    auto fapl = file_access(out.temp());
    auto f = h5_check(H5Fcreate(out.temp().c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, fapl.get()),
                      H5Fclose, "create", file);
    auto reals = h5_check(H5Gcreate2(f.get(), "reals", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT),
                          H5Gclose, "write", file);
    for (const auto& [name, v] : c.reals)
      write_array(reals.get(), name, v, H5T_NATIVE_DOUBLE, file);
    auto ints = h5_check(H5Gcreate2(f.get(), "integers", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT),
                         H5Gclose, "write", file);
    for (const auto& [name, v] : c.integers)
      write_array(ints.get(), name, v, H5T_NATIVE_INT64, file);
    auto strs = h5_check(H5Gcreate2(f.get(), "strings", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT),
                         H5Gclose, "write", file);
    for (const auto& [name, text] : c.strings) {
      std::vector<std::int64_t> chars(text.begin(), text.end());
      write_array(strs.get(), name, chars, H5T_NATIVE_INT64, file);
    }
    if (c.format > 0) {
      auto space = h5_check(H5Screate(H5S_SCALAR), H5Sclose, "write", file);
      auto attr = h5_check(H5Acreate2(f.get(), format_attribute, H5T_NATIVE_INT64, space.get(),
                                      H5P_DEFAULT, H5P_DEFAULT),
                           H5Aclose, "write", file);
      h5_check(H5Awrite(attr.get(), H5T_NATIVE_INT64, &c.format), "write", file);
    }
    h5_check(H5Fflush(f.get(), H5F_SCOPE_GLOBAL), "write", file);
  }
  out.commit();
}

Checkpoint read_checkpoint(const std::filesystem::path& file) {
  if (const auto problem = input_file_problem(file, "checkpoint"); !problem.empty())
    throw file_error("read", file, problem);
  H5Quiet quiet;
  auto fapl = file_access(file);
  auto f = h5_check(H5Fopen(file.c_str(), H5F_ACC_RDONLY, fapl.get()), H5Fclose, "read", file);
  Checkpoint c;
  if (H5Aexists(f.get(), format_attribute) > 0) {
    auto attr = h5_check(H5Aopen(f.get(), format_attribute, H5P_DEFAULT), H5Aclose, "read", file);
    h5_check(H5Aread(attr.get(), H5T_NATIVE_INT64, &c.format), "read", file);
  }
  auto group_names = [&](const char* g) {
    if (H5Lexists(f.get(), g, H5P_DEFAULT) <= 0)
      throw file_error("read", file, cat("not a rubble checkpoint (no group '", g, "')"));
    Names n;
    auto grp = h5_check(H5Gopen2(f.get(), g, H5P_DEFAULT), H5Gclose, "read", file);
    H5Literate(grp.get(), H5_INDEX_NAME, H5_ITER_INC, nullptr, collect_name, &n);
    return std::pair{std::move(grp), std::move(n.names)};
  };
  {
    auto [g, names] = group_names("reals");
    for (const auto& n : names)
      c.reals[n] = read_array<double>(g.get(), n.c_str(), H5T_NATIVE_DOUBLE, file);
  }
  {
    auto [g, names] = group_names("integers");
    for (const auto& n : names)
      c.integers[n] = read_array<std::int64_t>(g.get(), n.c_str(), H5T_NATIVE_INT64, file);
  }
  {
    auto [g, names] = group_names("strings");
    for (const auto& n : names) {
      const auto chars = read_array<std::int64_t>(g.get(), n.c_str(), H5T_NATIVE_INT64, file);
      c.strings[n] = std::string(chars.begin(), chars.end());
    }
  }
  return c;
}

const std::vector<double>& CheckpointReader::reals(const std::string& name) const {
  auto it = c.reals.find(name);
  if (it == c.reals.end())
    throw InputError(cat(file.string(), ": the checkpoint has no dataset 'reals/", name, "'"));
  return it->second;
}

const std::vector<std::int64_t>& CheckpointReader::integers(const std::string& name) const {
  auto it = c.integers.find(name);
  if (it == c.integers.end())
    throw InputError(cat(file.string(), ": the checkpoint has no dataset 'integers/", name, "'"));
  return it->second;
}

double CheckpointReader::real(const std::string& name) const {
  const auto& v = reals(name);
  if (v.size() != 1)
    throw InputError(cat(file.string(), ": the checkpoint's 'reals/", name, "' holds ", v.size(),
                         " values, not one"));
  return v[0];
}

std::int64_t CheckpointReader::integer(const std::string& name) const {
  const auto& v = integers(name);
  if (v.size() != 1)
    throw InputError(cat(file.string(), ": the checkpoint's 'integers/", name, "' holds ", v.size(),
                         " values, not one"));
  return v[0];
}

const std::string& CheckpointReader::string(const std::string& name) const {
  auto it = c.strings.find(name);
  if (it == c.strings.end())
    throw InputError(cat(file.string(), ": the checkpoint has no '", name, "'"));
  return it->second;
}

} // namespace rubble::io
