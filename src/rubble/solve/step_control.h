#pragma once
// The time step of a run whose stable bound changes with its contacts (the
// 3D DEM, docs/theory/boundaries3d.md#the-step-bound): the scene's step is
// the largest, and every check of the live bound may lower or raise the
// step in use (time.adaptive). The leapfrog takes a new step at any step
// boundary (kick-drift-kick: each step is symmetric in its own dt, the
// energy ledger's trapezoids take that dt).
//
// The rule, with b the live bound:
//   - b below the step in use: the step becomes `headroom` b (so that the
//     checks between which the contacts change do not cut it at every one);
//   - the step below the scene's and headroom b at least `regrow` times it
//     (or at the scene's): the step becomes min(scene's, headroom b).
// Between the two the step stays: a pile whose contacts come and go does
// not change its step at every check. A step that would fall below
// `floor_ratio` of the scene's is refused: a bound that small comes from
// overlaps far beyond the scene's penalty, a run about to fail.

#include <algorithm>
#include <cstdint>

namespace rubble::solve {

class StepControl {
public:
  static constexpr double headroom = 0.8;
  static constexpr double regrow = 1.25;
  static constexpr double floor_ratio = 1e-2;

  enum class Change {
    none,      ///< the step stays
    lowered,   ///< the step fell (see dt())
    raised,    ///< the step rose (see dt())
    violated,  ///< the bound fell below the step and the step may not adapt
    too_small, ///< the step would fall below floor_ratio of the scene's
  };

  /// `dt_max`: the scene's step [s] (> 0); `adaptive`: time.adaptive.
  StepControl(double dt_max, bool adaptive)
      : _dt_max(dt_max), _dt(dt_max), _dt_min(dt_max), _adaptive(adaptive) {}

  double dt() const { return _dt; }         ///< the step in use [s]
  double dt_max() const { return _dt_max; } ///< the scene's step [s]
  double dt_min() const { return _dt_min; } ///< the smallest step used so far [s]
  std::int64_t changes() const { return _changes; }

  /// The step against a live bound `bound` [s] (infinity: no contact
  /// limits it). On `violated` and `too_small` the step is unchanged.
  Change update(double bound) {
    const double target = std::min(_dt_max, headroom * bound);
    if (bound < _dt) {
      if (!_adaptive) return Change::violated;
      if (target < floor_ratio * _dt_max) return Change::too_small;
      set(target);
      return Change::lowered;
    }
    if (_dt < _dt_max && target >= std::min(_dt_max, regrow * _dt)) {
      set(target);
      return Change::raised;
    }
    return Change::none;
  }

  /// The state a checkpoint holds: {dt, dt_min, changes}.
  void restore(double dt, double dt_min, std::int64_t changes) {
    _dt = dt;
    _dt_min = dt_min;
    _changes = changes;
  }

private:
  void set(double dt) {
    _dt = dt;
    _dt_min = std::min(_dt_min, dt);
    ++_changes;
  }

  double _dt_max, _dt, _dt_min;
  bool _adaptive;
  std::int64_t _changes = 0;
};

} // namespace rubble::solve
