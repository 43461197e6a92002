#pragma once
// File helpers shared by rubble's writers (no thesis equation: this is the
// plumbing that makes the outputs of a run survive the run being killed).
//
// write_file_atomic writes a temporary file next to the target and renames it
// over the target, so a reader (or a run killed mid-write) sees either the old
// or the new file, never half of one. rename(2) is atomic within one file
// system, hence the temporary in the same directory. There is no fsync: the
// guarantee is against a killed process, not against a power cut, and an
// fsync per output frame costs milliseconds on network file systems.
//
// Every file-system failure throws rubble::InputError naming the path and the
// reason: the user can fix it (a path, permissions, a full disk).

#include "rubble/common/error.h"
#include "rubble/common/format.h"

#include <atomic>
#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <stdexcept>
#include <string>
#include <string_view>
#include <system_error>
#include <unistd.h>
#include <utility>

namespace rubble::io {

/// "cannot <what> '<path>': <reason>" as an InputError.
inline InputError file_error(std::string_view what, const std::filesystem::path& path,
                             std::string_view reason) {
  return InputError(cat("cannot ", what, " '", path.string(), "': ", reason));
}

namespace detail {

/// A fresh name for a temporary next to `target`: hidden, unique within the
/// process by a counter and across processes by the clock (the exclusive
/// open below retries on the rare collision).
inline std::filesystem::path temp_name(const std::filesystem::path& target) {
  static std::atomic<unsigned long> counter{0};
  const auto ticks = std::chrono::steady_clock::now().time_since_epoch().count();
  return target.parent_path() /
         cat(".", target.filename().string(), ".", counter++, "-", ticks, ".tmp");
}

} // namespace detail

/// A file written under a temporary name next to its target and renamed
/// over the target by commit(); destroyed uncommitted, it removes the
/// temporary. For writers that want a file name (VTK); write_file_atomic
/// below is the simple form for text in memory.
class AtomicFile {
public:
  /// Creates the empty temporary (exclusive create: two writers never share
  /// one). The directory must exist.
  explicit AtomicFile(std::filesystem::path target) : _target(std::move(target)) {
    for (int attempt = 0; attempt < 100; ++attempt) {
      auto tmp = detail::temp_name(_target);
      if (std::FILE* f = std::fopen(tmp.c_str(), "wbx")) {
        std::fclose(f);
        _temp = std::move(tmp);
        return;
      }
      if (errno != EEXIST) throw file_error("write", _target, std::strerror(errno));
    }
    throw file_error("write", _target, "no free temporary file name");
  }
  AtomicFile(const AtomicFile&) = delete;
  AtomicFile& operator=(const AtomicFile&) = delete;
  ~AtomicFile() {
    if (!_temp.empty()) std::remove(_temp.c_str());
  }

  const std::filesystem::path& target() const { return _target; }
  const std::filesystem::path& temp() const { return _temp; }

  /// Renames the temporary over the target.
  void commit() {
    std::error_code ec;
    std::filesystem::rename(_temp, _target, ec);
    if (ec) throw file_error("write", _target, ec.message());
    _temp.clear();
  }

private:
  std::filesystem::path _target, _temp;
};

/// A file removed (errors ignored) when this goes out of scope: a scratch
/// copy such as a builtin script written out for gmsh. Empty: nothing.
class RemoveOnExit {
public:
  explicit RemoveOnExit(std::filesystem::path path = {}) : _path(std::move(path)) {}
  RemoveOnExit(const RemoveOnExit&) = delete;
  RemoveOnExit& operator=(const RemoveOnExit&) = delete;
  ~RemoveOnExit() {
    std::error_code ec;
    if (!_path.empty()) std::filesystem::remove(_path, ec);
  }

private:
  std::filesystem::path _path;
};

/// Writes `content` to `path` through a temporary file and an atomic rename.
/// The directory must exist. On failure the target is left untouched and the
/// temporary is removed.
inline void write_file_atomic(const std::filesystem::path& path, std::string_view content) {
  AtomicFile out(path);
  std::FILE* f = std::fopen(out.temp().c_str(), "wb");
  if (f == nullptr) throw file_error("write", path, std::strerror(errno));
  const bool wrote = std::fwrite(content.data(), 1, content.size(), f) == content.size();
  const int write_errno = errno;
  // fclose is where buffered data reach the kernel: its failure counts too.
  if (std::fclose(f) != 0 || !wrote)
    throw file_error("write", path, std::strerror(wrote ? errno : write_errno));
  out.commit();
}

/// Fault injection for tests of what a run leaves after a failed write:
/// with RUBBLE_FAIL_WRITE="KIND:N" in the environment (KIND history,
/// frame or checkpoint), the Nth write of that kind in the process (from 1)
/// and every later one fails as a full disk makes it fail. Without the
/// variable this is a getenv per write.
inline void injected_write_fault(std::string_view kind, const std::filesystem::path& path) {
  const char* spec = std::getenv("RUBBLE_FAIL_WRITE");
  if (spec == nullptr) return;
  const std::string_view v(spec);
  const auto colon = v.find(':');
  if (colon == std::string_view::npos || v.substr(0, colon) != kind) return;
  static std::atomic<long> history{0}, frame{0}, checkpoint{0};
  std::atomic<long>& count = kind == "history" ? history : kind == "frame" ? frame : checkpoint;
  if (++count >= std::atol(spec + colon + 1))
    throw file_error("write", path, cat(std::strerror(ENOSPC), " (injected: RUBBLE_FAIL_WRITE)"));
}

/// Writes `content` over `path` in place (no temporary): the fallback when
/// write_file_atomic fails for want of space, since a small file's blocks
/// are already allocated. A run killed during it can leave a torn file.
inline void write_file_in_place(const std::filesystem::path& path, std::string_view content) {
  std::FILE* f = std::fopen(path.c_str(), "r+b");
  if (f == nullptr) f = std::fopen(path.c_str(), "wb");
  if (f == nullptr) throw file_error("write", path, std::strerror(errno));
  const bool wrote =
      std::fwrite(content.data(), 1, content.size(), f) == content.size() && std::fflush(f) == 0;
  const int err = errno;
  const bool cut = wrote && ::ftruncate(::fileno(f), static_cast<off_t>(content.size())) == 0;
  if (std::fclose(f) != 0 || !wrote || !cut)
    throw file_error("write", path, std::strerror(wrote ? errno : err));
}

/// Creates `dir` and its parents if needed and checks that files can be
/// created in it (by creating and removing a probe file: permission bits do
/// not tell the whole story on read-only or network mounts, or for root).
inline void ensure_directory(const std::filesystem::path& dir) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) throw file_error("create the directory", dir, ec.message());
  if (!std::filesystem::is_directory(dir, ec))
    throw file_error("use the directory", dir, "it exists and is not a directory");
  const auto probe = detail::temp_name(dir / "write-probe");
  std::FILE* f = std::fopen(probe.c_str(), "wbx");
  if (f == nullptr) throw file_error("write into the directory", dir, std::strerror(errno));
  std::fclose(f);
  std::remove(probe.c_str());
}

/// Why `path` cannot be read as an input file: empty for a regular file
/// (or a link to one), else "no such KIND file", "is a directory, not a
/// KIND file", "is not a regular file" or "cannot be read (REASON)". `kind`
/// is "scene", "sweep", ... or empty.
inline std::string input_file_problem(const std::filesystem::path& path, std::string_view kind) {
  const std::string k = kind.empty() ? std::string() : cat(kind, " ");
  std::error_code ec;
  const auto st = std::filesystem::status(path, ec);
  if (std::filesystem::is_regular_file(st)) return {};
  if (st.type() == std::filesystem::file_type::not_found) return cat("no such ", k, "file");
  if (ec) return cat("cannot be read (", ec.message(), ")");
  if (std::filesystem::is_directory(st)) return cat("is a directory, not a ", k, "file");
  return "is not a regular file";
}

/// Names of output quantities carry their unit in brackets at the end
/// ("F_I [N/m]", "damage [-]"), and avoid the characters that would need
/// quoting in CSV headers or XML attributes. Throws std::invalid_argument:
/// names come from code, so a bad one is a programming error.
inline void check_quantity_name(std::string_view name, std::string_view what) {
  const auto open = name.rfind(" [");
  if (name.size() < 4 || open == std::string_view::npos || open == 0 || name.back() != ']' ||
      open + 3 > name.size() - 1)
    throw std::invalid_argument(
        cat(what, " '", name, "': the name must end with its unit in brackets, e.g. 'F [N]'"));
  for (char c : name)
    if (static_cast<unsigned char>(c) < 0x20 || c == ',' || c == '"' || c == '&' || c == '<' ||
        c == '>')
      throw std::invalid_argument(
          cat(what, " '", name, "': control characters and , \" & < > are not allowed"));
}

} // namespace rubble::io
