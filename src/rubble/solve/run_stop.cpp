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

} // namespace detail

} // namespace rubble::solve
