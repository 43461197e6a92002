#pragma once
// A run directory held by one run at a time (no thesis equation: the
// plumbing that keeps results from being mixed up).
//
// - Lock: RUN/.lock, an advisory flock(2) lock held for the run's life. The
//   kernel releases it when the process ends in any way (kill -9 included),
//   so a lock left by a killed run is taken over by the next run; the pid,
//   host and start time written into the file serve the messages only. The
//   file itself is never removed (removing it would let two runs lock two
//   different files of one name).
// - Manifest: RUN/manifest.json names the run (a random UUID, `run_id`) and
//   the outputs it writes (file names and `vtk/state_*.vtu` patterns).
//   `--overwrite` removes exactly those files, never the directory or
//   anything else in it (think of `--out .`); a resume checks that the
//   checkpoint's run id is the directory's.
// - Hidden temporary files (".NAME.N-T.tmp", written by io::AtomicFile) of a
//   run killed while writing are removed when the next run takes the lock.

#include <filesystem>
#include <iosfwd>
#include <string>
#include <vector>

namespace rubble::io {

/// How a run may treat a directory that already holds a run's outputs.
enum class RunDirMode {
  fresh,     ///< refuse (rubble::InputError) a directory holding a run
  overwrite, ///< remove that run's outputs first (its manifest's files)
  resume,    ///< continue the run the directory holds (it must hold one)
};

/// A new run id: a random (version 4) UUID.
std::string new_run_id();

/// The outputs every run (2D or 3D) may write, as manifest entries (relative
/// paths; '*' matches within a file name).
const std::vector<std::string>& run_outputs();

class RunDirectory {
public:
  /// Creates `dir` if needed, takes its lock (a directory another live run
  /// holds is refused with rubble::InputError naming it and that run's pid
  /// and host), removes stale temporaries, and applies `mode` to any
  /// earlier run's outputs. Writes into `log` what it takes over or
  /// removes. Call it only after the scene has been validated: it is the
  /// first thing that writes into the directory.
  RunDirectory(std::filesystem::path dir, RunDirMode mode, std::ostream& log);
  RunDirectory(const RunDirectory&) = delete;
  RunDirectory& operator=(const RunDirectory&) = delete;
  /// Releases the lock (the kernel does so too, whatever ends the process).
  ~RunDirectory();

  const std::filesystem::path& dir() const { return _dir; }
  /// The run id in the directory's manifest ("" when it holds none).
  const std::string& run_id() const { return _run_id; }

  /// Writes the manifest of a new run (atomically): its id and outputs.
  void write_manifest(const std::string& run_id, const std::vector<std::string>& outputs);

private:
  void setup(RunDirMode mode, std::ostream& log);

  std::filesystem::path _dir;
  std::string _run_id;
  int _fd = -1;
};

/// A private scratch directory (under the system's temporary directory)
/// for what a run builds before it may write into its run directory (a
/// generated keel, a meshed .geo); removed with this object.
class ScratchDirectory {
public:
  ScratchDirectory();
  ScratchDirectory(const ScratchDirectory&) = delete;
  ScratchDirectory& operator=(const ScratchDirectory&) = delete;
  ~ScratchDirectory();
  const std::filesystem::path& dir() const { return _dir; }
  /// Copies every file into `dir` and returns their names.
  std::vector<std::string> copy_into(const std::filesystem::path& dir) const;

private:
  std::filesystem::path _dir;
};

/// Whether a live run holds `dir`'s lock now.
bool run_directory_in_use(const std::filesystem::path& dir);

/// The files of `dir` that an entry of run_outputs() or a manifest names.
std::vector<std::filesystem::path> matching_outputs(const std::filesystem::path& dir,
                                                    const std::string& entry);

} // namespace rubble::io
