#pragma once
// The run loops' schedule (internal to rubble::solve), shared by the 2D and
// 3D drivers: events at fixed intervals of simulated time (history records,
// VTK frames, checkpoints), checkpoints at intervals of wall-clock time
// (output.checkpoint_wall_interval), and the progress lines (step,
// simulated time, the step rate since stepping began, the time left).
// Each loop decides with these when to act; what it does then (a record, a
// frame, a checkpoint) is its own.

#include "rubble/common/format.h"

#include <algorithm>
#include <chrono>
#include <cstdint>
#include <limits>
#include <ostream>

namespace rubble::solve::detail {

/// An event every `interval` of simulated time [s]: due once the time has
/// reached `next`, less a tolerance the caller states (half a step, where
/// the instant falls between steps). A checkpoint holds `next`.
struct Periodic {
  double next = 0;
  double interval = 0; ///< [s]; 0 or infinity: `next` only
  bool due(double t, double tol = 0) const { return t >= next - tol; }
  /// The next instant on the schedule.
  void advance() { next += interval; }
  /// The first instant on the schedule after t (no change without an
  /// interval).
  void skip_past(double t) {
    if (interval > 0)
      while (next <= t) next += interval;
  }
};

/// Checkpoints every `seconds` of wall-clock time (0: never), checked at
/// every 64th step so that the clock is read rarely.
class WallInterval {
public:
  using clock = std::chrono::steady_clock;
  explicit WallInterval(double seconds) : _seconds(seconds) {}
  bool due(std::int64_t step) const {
    return _seconds > 0 && step % 64 == 0 &&
           std::chrono::duration<double>(clock::now() - _last).count() >= _seconds;
  }
  /// A checkpoint was written now (by either schedule).
  void reset() { _last = clock::now(); }

private:
  double _seconds;
  clock::time_point _last = clock::now();
};

/// Progress lines at most every `interval` seconds of wall-clock time, with
/// the step rate since stepping began (at `start_steps`).
class Progress {
public:
  using clock = std::chrono::steady_clock;
  Progress(double interval, std::int64_t start_steps, bool quiet)
      : _interval(interval), _start_steps(start_steps), _quiet(quiet) {}
  /// True when a line is due (more than the interval since the last one);
  /// the next interval starts then.
  bool due() {
    if (_quiet) return false;
    const auto now = clock::now();
    if (std::chrono::duration<double>(now - _last).count() <= _interval) return false;
    _last = now;
    return true;
  }
  /// Steps per second of wall-clock time since stepping began.
  double rate(std::int64_t steps) const {
    const double elapsed = std::chrono::duration<double>(_last - _wall0).count();
    return static_cast<double>(steps - _start_steps) / std::max(elapsed, 1e-9);
  }
  /// "step N  t = T s  (settling, at most M s)  " while settling, else
  /// "step N  t = T s  (P% of the test)  " for a test of `total` seconds
  /// that began at t_test.
  static void head(std::ostream& o, std::int64_t step, double t, bool settling, double settle_max,
                   double t_test, double total) {
    o << "step " << step << "  t = " << fmt_g(t) << " s  ";
    if (settling)
      o << "(settling, at most " << fmt_g(settle_max) << " s)  ";
    else
      o << "(" << fmt_g(100 * (t - t_test) / std::max(total, 1e-300), 3) << "% of the test)  ";
  }
  /// "X UNIT  left ~1h5m" (rubble::hms) for a throughput of X units per second and
  /// `steps_left` steps at `rate` steps per second ("at most ~" while
  /// settling, whose end is not known).
  static void tail(std::ostream& o, double throughput, const char* unit, double steps_left,
                   double rate, bool at_most) {
    o << fmt_g(throughput, 3) << " " << unit << "  left " << (at_most ? "at most ~" : "~")
      << hms(steps_left / std::max(rate, 1e-300));
  }

private:
  double _interval;
  std::int64_t _start_steps;
  bool _quiet;
  clock::time_point _wall0 = clock::now(), _last = _wall0;
};

} // namespace rubble::solve::detail
