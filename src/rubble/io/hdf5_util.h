#pragma once
// HDF5 behind RAII, shared by the history writer and the checkpoints
// (internal to rubble::io). HDF5 reports errors by return codes and by
// printing its error stack; the printing is switched off while rubble calls
// HDF5 and the stack becomes the text of the exception instead.

#include "rubble/common/format.h"
#include "rubble/io/fs.h"

#include <hdf5.h>

#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace rubble::io {

/// HDF5 closes every open file at process exit (atexit). A file whose
/// write failed (a full disk) cannot be closed: HDF5 then loops ("infinite
/// loop closing library") or crashes in that handler after rubble has
/// reported the error. rubble closes its files itself (histories are
/// flushed at every record, checkpoints closed before their rename), so the
/// handler is switched off before the library starts.
inline const herr_t hdf5_no_atexit = H5dont_atexit();

/// Switches HDF5's automatic error printing off for its lifetime and then
/// restores whatever handler was installed (PETSc or a user may have one).
class H5Quiet {
public:
  H5Quiet() {
    H5Eget_auto2(H5E_DEFAULT, &_func, &_data);
    H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  }
  H5Quiet(const H5Quiet&) = delete;
  H5Quiet& operator=(const H5Quiet&) = delete;
  ~H5Quiet() { H5Eset_auto2(H5E_DEFAULT, _func, _data); }

private:
  H5E_auto2_t _func = nullptr;
  void* _data = nullptr;
};

inline herr_t collect_error(unsigned, const H5E_error2_t* e, void* client) {
  static_cast<std::vector<std::string>*>(client)->emplace_back(e->desc ? e->desc : "");
  return 0;
}

/// The HDF5 error stack as one line: the API call's complaint and the
/// innermost cause (which names the system error, e.g. errno = 2), then
/// clears the stack.
inline std::string h5_error_text() {
  std::vector<std::string> d;
  H5Ewalk2(H5E_DEFAULT, H5E_WALK_DOWNWARD, collect_error, &d);
  H5Eclear2(H5E_DEFAULT);
  if (d.empty()) return "HDF5 error";
  // A system error (a full disk) by its name rather than HDF5's dump of
  // the failed write call.
  if (const auto at = d.back().find("errno = "); at != std::string::npos) {
    const int err = std::atoi(d.back().c_str() + at + 8);
    if (err > 0) return cat(std::strerror(err), " (", d.front(), ")");
  }
  return d.size() == 1 ? d.front() : cat(d.front(), " (", d.back(), ")");
}

/// A move-only HDF5 identifier, closed with its own close function.
class H5Id {
public:
  H5Id() = default;
  H5Id(hid_t id, herr_t (*close)(hid_t)) : _id(id), _close(close) {}
  H5Id(H5Id&& o) noexcept : _id(std::exchange(o._id, H5I_INVALID_HID)), _close(o._close) {}
  H5Id& operator=(H5Id&& o) noexcept {
    if (this != &o) {
      reset();
      _id = std::exchange(o._id, H5I_INVALID_HID);
      _close = o._close;
    }
    return *this;
  }
  H5Id(const H5Id&) = delete;
  H5Id& operator=(const H5Id&) = delete;
  ~H5Id() { reset(); }

  void reset() {
    if (_id >= 0) _close(_id);
    _id = H5I_INVALID_HID;
  }
  hid_t get() const { return _id; }

private:
  hid_t _id = H5I_INVALID_HID;
  herr_t (*_close)(hid_t) = nullptr;
};

inline H5Id h5_check(hid_t id, herr_t (*close)(hid_t), std::string_view what,
                     const std::filesystem::path& path) {
  if (id < 0) throw file_error(what, path, h5_error_text());
  return H5Id(id, close);
}

inline void h5_check(herr_t status, std::string_view what, const std::filesystem::path& path) {
  if (status < 0) throw file_error(what, path, h5_error_text());
}

/// File access: no HDF5 file locking, so that a monitoring tool can open
/// the history while the run writes it (the data are flushed after every
/// record; each run writes into its own directory, so two writers of one
/// file are not a concern). The default (earliest) file format is kept on
/// purpose: the newer superblock carries a "file open for writing" flag
/// that a killed run would leave set, and readers would then refuse the
/// file until h5clear is run on it.
inline H5Id file_access(const std::filesystem::path& path) {
  auto fapl = h5_check(H5Pcreate(H5P_FILE_ACCESS), H5Pclose, "open", path);
  h5_check(H5Pset_file_locking(fapl.get(), false, true), "open", path);
  return fapl;
}

} // namespace rubble::io
