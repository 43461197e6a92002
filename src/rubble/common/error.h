#pragma once
// Errors with context. rubble distinguishes bad input (the user can fix it:
// exit code 2) from internal failures (exit code 1). Every message names what
// is wrong and where: the file, the key, the element or the time.

#include <stdexcept>
#include <string>

namespace rubble {

/// Bad input: a scene key, a mesh, a file. The message names the place.
class InputError : public std::runtime_error {
public:
  using std::runtime_error::runtime_error;
};

/// The simulation itself failed: a blow-up, an inverted element mid-run.
/// Still the user's business (a bad time step, too soft a penalty), so it is
/// reported like bad input but kept apart so that callers can save state.
class RunError : public std::runtime_error {
public:
  using std::runtime_error::runtime_error;
};

/// Process exit codes of the `rubble` command.
/// exit_runs_failed: a sweep finished, but some of its runs failed (see its table).
/// exit_resumable: a run stopped by --max-wall-time with a checkpoint: it
/// is not complete and resumes with --resume. (A run stopped by SIGINT or
/// SIGTERM ends by that signal, after its checkpoint: 130 or 143 to a shell.)
enum ExitCode : int {
  exit_success = 0,
  exit_internal = 1,
  exit_bad_input = 2,
  exit_runs_failed = 3,
  exit_resumable = 4
};

} // namespace rubble
