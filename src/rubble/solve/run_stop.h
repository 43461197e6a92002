#pragma once
// Stop requests of a running run (a part of the run drivers, 2D and 3D):
// SIGINT and SIGTERM, or request_stop() (run.h), end the run at the next
// step boundary with a checkpoint.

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

} // namespace rubble::solve::detail
