#include "rubble/io/run_dir.h"

#include "rubble/common/build_info.h"

#include "rubble/common/error.h"
#include "rubble/common/format.h"
#include "rubble/io/fs.h"
#include "rubble/io/json.h"

#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <fcntl.h>
#include <fstream>
#include <ostream>
#include <random>
#include <sys/file.h>
#include <unistd.h>

namespace rubble::io {
namespace {

// A name matches an entry's file-name pattern: '*' stands for any run of
// characters (the only wildcard).
bool matches(std::string_view name, std::string_view pattern) {
  const auto star = pattern.find('*');
  if (star == std::string_view::npos) return name == pattern;
  const auto head = pattern.substr(0, star), tail = pattern.substr(star + 1);
  return name.size() >= head.size() + tail.size() && name.substr(0, head.size()) == head &&
         name.substr(name.size() - tail.size()) == tail;
}

// A run's hidden temporaries: ".NAME.N-T.tmp" (io::detail::temp_name).
bool is_stale_temporary(const std::string& name) {
  return name.size() > 5 && name[0] == '.' && name.compare(name.size() - 4, 4, ".tmp") == 0 &&
         name.find('-') != std::string::npos;
}

void remove_stale_temporaries(const std::filesystem::path& dir, std::ostream& log) {
  std::error_code ec;
  for (const auto& sub : {dir, dir / "vtk"}) {
    if (!std::filesystem::is_directory(sub, ec)) continue;
    std::int64_t removed = 0;
    for (const auto& e : std::filesystem::directory_iterator(sub, ec))
      if (e.is_regular_file(ec) && is_stale_temporary(e.path().filename().string()) &&
          std::filesystem::remove(e.path(), ec))
        ++removed;
    if (removed > 0)
      log << "removed " << removed << " temporary file" << (removed > 1 ? "s" : "") << " left in "
          << sub.string() << " by a run that was killed while writing\n";
  }
}

std::string hostname() {
  char buf[256] = {};
  if (::gethostname(buf, sizeof buf - 1) != 0) return "unknown host";
  return buf;
}

std::string read_all(int fd) {
  std::string text;
  char buf[512];
  ::lseek(fd, 0, SEEK_SET);
  for (ssize_t n; (n = ::read(fd, buf, sizeof buf)) > 0;)
    text.append(buf, static_cast<std::size_t>(n));
  while (!text.empty() && (text.back() == '\n' || text.back() == ' ')) text.pop_back();
  return text;
}

// The files that mark a directory as holding a run's outputs.
bool holds_run(const std::filesystem::path& dir) {
  std::error_code ec;
  for (const char* f : {"manifest.json", "summary.json", "scene.toml", "history.csv", "history.h5",
                        "checkpoint.h5", "rubble.pvd"})
    if (std::filesystem::exists(dir / f, ec)) return true;
  return false;
}

} // namespace

std::string new_run_id() {
  std::random_device rd;
  unsigned char b[16];
  for (int i = 0; i < 16; i += 4) {
    const std::uint32_t r = rd();
    for (int k = 0; k < 4; ++k) b[i + k] = static_cast<unsigned char>(r >> (8 * k));
  }
  b[6] = static_cast<unsigned char>((b[6] & 0x0f) | 0x40); // version 4
  b[8] = static_cast<unsigned char>((b[8] & 0x3f) | 0x80); // RFC 4122 variant
  char out[37];
  std::snprintf(out, sizeof out,
                "%02x%02x%02x%02x-%02x%02x-%02x%02x-%02x%02x-%02x%02x%02x%02x%02x%02x", b[0], b[1],
                b[2], b[3], b[4], b[5], b[6], b[7], b[8], b[9], b[10], b[11], b[12], b[13], b[14],
                b[15]);
  return out;
}

const std::vector<std::string>& run_outputs() {
  static const std::vector<std::string> outputs = {
      "scene.toml",       "summary.json",       "history.csv",
      "history.h5",       "checkpoint.h5",      "settled.h5",
      "failed.h5",        "rubble.pvd",         "bonds.pvd",
      "vtk/state_*.vtu",  "vtk/bonds_*.vtu",    "keel.msh",
      "mesh.msh",         "analysis.json",      "force_displacement.png",
      "bonds_failed.png", "displaced_area.png", "planes.pvd",
      "vtk/planes_*.vtu"};
  return outputs;
}

std::vector<std::filesystem::path> matching_outputs(const std::filesystem::path& dir,
                                                    const std::string& entry) {
  std::vector<std::filesystem::path> out;
  const std::filesystem::path rel(entry);
  // Entries are relative and stay inside the directory.
  if (rel.is_absolute() || entry.find("..") != std::string::npos || entry.empty()) return out;
  const auto parent = dir / rel.parent_path();
  const std::string pattern = rel.filename().string();
  std::error_code ec;
  if (pattern.find('*') == std::string::npos) {
    if (std::filesystem::is_regular_file(parent / pattern, ec)) out.push_back(parent / pattern);
    return out;
  }
  if (!std::filesystem::is_directory(parent, ec)) return out;
  for (const auto& e : std::filesystem::directory_iterator(parent, ec))
    if (e.is_regular_file(ec) && matches(e.path().filename().string(), pattern))
      out.push_back(e.path());
  return out;
}

ScratchDirectory::ScratchDirectory() {
  std::string templ = (std::filesystem::temp_directory_path() / "rubble_stage_XXXXXX").string();
  if (::mkdtemp(templ.data()) == nullptr)
    throw file_error("create a scratch directory in", std::filesystem::temp_directory_path(),
                     std::strerror(errno));
  _dir = templ;
}

ScratchDirectory::~ScratchDirectory() {
  std::error_code ec;
  std::filesystem::remove_all(_dir, ec);
}

std::vector<std::string> ScratchDirectory::copy_into(const std::filesystem::path& dir) const {
  std::vector<std::string> names;
  std::error_code ec;
  for (const auto& e : std::filesystem::directory_iterator(_dir)) {
    const auto name = e.path().filename().string();
    std::filesystem::copy_file(e.path(), dir / name,
                               std::filesystem::copy_options::overwrite_existing, ec);
    if (ec) throw file_error("write", dir / name, ec.message());
    names.push_back(name);
  }
  return names;
}

bool run_directory_in_use(const std::filesystem::path& dir) {
  const int fd = ::open((dir / ".lock").c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) return false;
  const bool busy = ::flock(fd, LOCK_SH | LOCK_NB) != 0 && errno == EWOULDBLOCK;
  ::close(fd);
  return busy;
}

RunDirectory::RunDirectory(std::filesystem::path dir, RunDirMode mode, std::ostream& log)
    : _dir(std::move(dir)) {
  ensure_directory(_dir);
  const auto lock = _dir / ".lock";
  _fd = ::open(lock.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
  if (_fd < 0) throw file_error("lock", lock, std::strerror(errno));
  if (::flock(_fd, LOCK_EX | LOCK_NB) != 0) {
    const int err = errno;
    const std::string holder = read_all(_fd);
    ::close(_fd);
    _fd = -1;
    if (err == EWOULDBLOCK)
      throw InputError(cat(_dir.string(), ": the run directory is in use by another run (",
                           holder.empty() ? std::string("its lock holds no pid") : holder,
                           "); wait for it to end, or choose another directory with --out"));
    throw file_error("lock", lock, std::strerror(err));
  }
  // From here on the lock is held: a refusal below must release it.
  try {
    setup(mode, log);
  } catch (...) {
    if (::ftruncate(_fd, 0) != 0) {
    }
    ::close(_fd);
    _fd = -1;
    throw;
  }
}

void RunDirectory::setup(RunDirMode mode, std::ostream& log) {
  const auto lock = _dir / ".lock";
  if (const std::string previous = read_all(_fd); !previous.empty())
    log << "taking over " << lock.string() << " from a run that ended without releasing it ("
        << previous << ")\n";
  {
    const std::time_t now = std::time(nullptr);
    char when[64] = {};
    std::strftime(when, sizeof when, "%Y-%m-%dT%H:%M:%SZ", std::gmtime(&now));
    const std::string me = cat("pid ", ::getpid(), " on host ", hostname(), ", started ", when);
    if (::ftruncate(_fd, 0) != 0 || ::pwrite(_fd, me.data(), me.size(), 0) < 0) {
      // The lock holds without its note; only messages would lack the pid.
    }
  }
  remove_stale_temporaries(_dir, log);

  std::error_code ec;
  std::vector<std::string> listed = run_outputs();
  if (std::filesystem::exists(_dir / "manifest.json", ec)) {
    const Json m = read_json(_dir / "manifest.json");
    if (const auto* id = string_member(m, "run_id")) _run_id = *id;
    if (const auto* o = member(m, "outputs"); o && o->is_array()) {
      listed.clear();
      for (const auto& e : *o)
        if (e.is_string()) listed.push_back(e.get<std::string>());
    }
  }
  const bool has_run = holds_run(_dir);
  switch (mode) {
  case RunDirMode::fresh:
    if (has_run)
      throw InputError(
          cat(_dir.string(),
              ": the directory holds the outputs of an earlier run; choose another directory with "
              "--out, continue that run with --resume ",
              (_dir / "checkpoint.h5").string(), ", or replace its outputs with --overwrite"));
    break;
  case RunDirMode::overwrite: {
    std::int64_t removed = 0;
    for (const auto& entry : listed)
      for (const auto& f : matching_outputs(_dir, entry))
        if (std::filesystem::remove(f, ec)) ++removed;
    std::filesystem::remove(_dir / "manifest.json", ec);
    // The frames' folder only if nothing else is in it.
    if (std::filesystem::is_directory(_dir / "vtk", ec) &&
        std::filesystem::is_empty(_dir / "vtk", ec))
      std::filesystem::remove(_dir / "vtk", ec);
    _run_id.clear();
    if (removed > 0)
      log << "--overwrite: removed " << removed << " output file" << (removed > 1 ? "s" : "")
          << " of the earlier run in " << _dir.string() << "\n";
    break;
  }
  case RunDirMode::resume:
    if (!has_run) throw InputError(cat(_dir.string(), ": the directory holds no run to resume"));
    break;
  }
}

RunDirectory::~RunDirectory() {
  if (_fd < 0) return;
  // An empty lock file: the next run knows this one ended cleanly.
  if (::ftruncate(_fd, 0) != 0) {
  }
  ::close(_fd);
}

void RunDirectory::write_manifest(const std::string& run_id,
                                  const std::vector<std::string>& outputs) {
  Json list = Json::array();
  for (const auto& o : outputs) list.push_back(o);
  write_json(_dir / "manifest.json", Json::object({{"run_id", run_id},
                                                   {"rubble_version", RUBBLE_VERSION},
                                                   {"rubble_commit", build_commit()},
                                                   {"outputs", list}}));
  _run_id = run_id;
}

} // namespace rubble::io
