#pragma once
// The energy balance of an explicit model, shared by the 2D FEM-DEM and the
// 3D DEM: the reference total E(0), the work done on the model and the
// energy it dissipated since, and the residual E(t) - E(0) - W + D that a
// perfect integration keeps at zero. The models compute the state energies
// (Energies) and the rates; the ledger only accumulates and closes them.

#include "rubble/solve/energies.h"

namespace rubble::solve {

class EnergyLedger {
public:
  /// Whether E(0) is set (the first state energies after a reset set it).
  bool started() const { return _started; }
  double reference() const { return _e0; }
  double work_in() const { return _work; }
  double dissipated() const { return _dissipated; }

  /// E(0) = total; the work and dissipation go on from their values.
  void start(double total) {
    _e0 = total;
    _started = true;
  }
  /// No reference state, no work, no dissipation.
  void clear() { *this = EnergyLedger{}; }
  /// The state a snapshot or checkpoint holds.
  void restore(double reference, bool started, double work_in, double dissipated) {
    _e0 = reference;
    _started = started;
    _work = work_in;
    _dissipated = dissipated;
  }

  void add_work(double w) { _work += w; }
  void add_dissipation(double d) { _dissipated += d; }
  /// A loss counted only once E(0) is set: one before it is already
  /// missing from E(0) (a velocity merge, a body put to sleep).
  void add_loss(double d) {
    if (_started) _dissipated += d;
  }

  /// E(t) - E(0) - W + D + the bonds' dissipation, for the state energies e.
  double residual(const Energies& e) const {
    return e.total() - _e0 - _work + _dissipated + e.bond_dissipated;
  }
  /// e with this ledger's work, dissipation and residual.
  Energies closed(Energies e) const {
    e.work_in = _work;
    e.dissipated = _dissipated;
    e.residual = residual(e);
    return e;
  }

private:
  double _e0 = 0, _work = 0, _dissipated = 0;
  bool _started = false;
};

} // namespace rubble::solve
