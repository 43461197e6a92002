#pragma once
// What the test files share (library rubble_test_support, linked by both
// test binaries): per-test temporary directories, the `rubble` binary run
// with its output captured, whole files read back, and history tables read
// by column name. The reference problems of apps/reference2d.h are
// tests/support/reference.h.

#include "rubble/io/history.h"

#include <cstddef>
#include <filesystem>
#include <source_location>
#include <string>
#include <utility>
#include <vector>

namespace rubble::test {

/// A fresh, empty directory for one test, removed by the destructor: at the
/// end of the test, also when an assertion failed or the test threw. Its
/// name holds the test's suite and name, the process id and a count, so
/// that tests running at once in separate processes (ctest -j) or several
/// directories of one test never share one: TMPDIR/rubble_SUITE.NAME[_TAG]_PID_N.
/// With RUBBLE_KEEP_TEST_DIRS=1 in the environment the directory is kept
/// (its path printed to stderr), to look at a failed test's files.
class TempDir {
public:
  /// tag: a word added to the name (for a test's second directory, or
  /// outside a test).
  explicit TempDir(const std::string& tag = "");
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  ~TempDir();

  const std::filesystem::path& path() const { return _path; }
  operator const std::filesystem::path&() const { return _path; }
  std::filesystem::path operator/(const std::filesystem::path& p) const { return _path / p; }
  std::string string() const { return _path.string(); }
  /// Names of the directory's entries, sorted (to see that no temporary
  /// file stays).
  std::vector<std::string> entries() const;

private:
  std::filesystem::path _path;
  long _owner; // the process that made it (a forked child leaves it alone)
};

/// What a command printed (stdout and stderr together, in order) and its
/// exit status: the code it exited with, or -1 when it did not exit (a
/// signal). sh reports a command it ran and a signal killed as 128 + signal.
struct CliResult {
  int code = -1;
  std::string out;
};

/// Runs `command` with sh (std::system), its output captured through a log
/// file of its own (removed afterwards).
CliResult run_shell(const std::string& command);

/// Runs the `rubble` binary of this build with `args`; `prefix` comes
/// before the binary on the command line (such as "env -u OMP_PLACES" or
/// "RUBBLE_FAIL_WRITE=history:3").
CliResult run_cli(const std::string& args, const std::string& prefix = "");

/// The whole file (bytes as they are; empty if it cannot be read).
std::string read_text(const std::filesystem::path& file);

/// Writes `text` to `file` as it is (replacing the file) and returns the
/// path; a file that cannot be written fails the test.
std::filesystem::path write_text(const std::filesystem::path& file, const std::string& text);

/// A history table read back: column names and row-major values, from
/// history.h5 (rubble's reader) or history.csv (parsed here: every field a
/// whole number strtod reads, nan and inf included, every row as long as
/// the header; a malformed line fails the test).
struct History : io::HistoryTable {
  History() = default;
  History(io::HistoryTable t) : io::HistoryTable(std::move(t)) {}

  bool has(const std::string& name) const;
  /// The index of the column `name`. A missing column ends the test with
  /// an exception whose message names the caller, the column and the
  /// columns there are.
  std::size_t index(const std::string& name,
                    std::source_location where = std::source_location::current()) const;
  /// The values of the column `name`, one per row (a missing column: as
  /// index()).
  std::vector<double> column(const std::string& name,
                             std::source_location where = std::source_location::current()) const;
  double at(std::size_t row, std::size_t col) const { return values[row * columns.size() + col]; }
  double at(std::size_t row, const std::string& name,
            std::source_location where = std::source_location::current()) const {
    return at(row, index(name, where));
  }
};

/// Reads FILE.h5 or FILE.csv (by its extension) as a History; a file that
/// cannot be read throws, naming it.
History read_history(const std::filesystem::path& file);

} // namespace rubble::test
