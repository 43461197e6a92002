#include "rubble/solve/run_stop.h"

#include "rubble/solve/run.h"

#include <atomic>
#include <csignal>

namespace rubble::solve {

namespace {

std::atomic<bool> g_stop{false};
std::atomic<int> g_signal{0}; // the signal that asked for the stop (0: request_stop)
extern "C" void on_signal(int sig) {
  g_signal = sig;
  g_stop = true;
}

} // namespace

void request_stop() {
  g_stop = true;
}

namespace detail {

StopHandler::StopHandler() {
  g_stop = false;
  g_signal = 0;
  _int = std::signal(SIGINT, on_signal);
  _term = std::signal(SIGTERM, on_signal);
}

StopHandler::~StopHandler() {
  std::signal(SIGINT, _int);
  std::signal(SIGTERM, _term);
}

bool stop_asked() {
  return g_stop;
}

const char* stop_cause() {
  return g_signal == SIGTERM ? "SIGTERM" : g_signal == SIGINT ? "SIGINT" : "request";
}

bool stop_due(const RunOptions& options, std::int64_t steps,
              std::chrono::steady_clock::time_point wall0, std::string& reason) {
  if (stop_asked()) {
    reason = stop_cause();
    return true;
  }
  if (options.stop_at_step >= 0 && steps >= options.stop_at_step) {
    reason = "request";
    return true;
  }
  if (options.max_wall_time > 0 &&
      std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count() >=
          options.max_wall_time) {
    reason = "max_wall_time";
    return true;
  }
  return false;
}

} // namespace detail

} // namespace rubble::solve
