#pragma once
// Stop requests of a running run (a part of the run drivers, 2D and 3D):
// SIGINT and SIGTERM, or request_stop() (run.h), end the run at the next
// step boundary with a checkpoint.

#include <chrono>
#include <cstdint>
#include <string>

namespace rubble::solve {
struct RunOptions;
}

namespace rubble::solve::detail {

/// Installs the SIGINT/SIGTERM handlers for its lifetime and clears any
/// earlier request.
class StopHandler {
public:
  StopHandler();
  StopHandler(const StopHandler&) = delete;
  StopHandler& operator=(const StopHandler&) = delete;
  ~StopHandler();

private:
  void (*_int)(int);
  void (*_term)(int);
};

/// Whether a stop was asked for, and by what: "SIGINT", "SIGTERM" or
/// "request" (request_stop()).
bool stop_asked();
const char* stop_cause();

/// Whether a run should stop at this step boundary: a signal or
/// request_stop(), options.stop_at_step reached by `steps`, or
/// options.max_wall_time passed since `wall0`. Sets `reason` ("SIGINT",
/// "SIGTERM", "request" or "max_wall_time") when it should.
bool stop_due(const RunOptions& options, std::int64_t steps,
              std::chrono::steady_clock::time_point wall0, std::string& reason);

} // namespace rubble::solve::detail
