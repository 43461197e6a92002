#pragma once
// PETSc behind RAII: a process-wide initialisation guard, move-only Vec and
// Mat handles, and span access to a Vec's array for the lifetime of an
// accessor object. PETSc error codes become exceptions naming the call.
//
// PETSc is initialised on first use (about 0.5 s per process), with
// -no_signal_handler so that sanitizers and rubble's own stop handling see
// signals, and finalised at process exit.

#include <petscmat.h>
#include <petscvec.h>

#include <cstdint>
#include <span>
#include <string>
#include <utility>

namespace rubble::la {

/// Throws std::runtime_error naming `call` when PETSc returned an error.
void check(PetscErrorCode ierr, const char* call);

/// Initialise PETSc (and MPI) once per process; later calls do nothing.
void ensure_petsc();
/// True once PETSc has been initialised and not yet finalised.
bool petsc_active();

/// A sequential PETSc vector, move-only.
class Vector {
public:
  Vector() = default;
  explicit Vector(std::int64_t n);
  Vector(const Vector&) = delete;
  Vector& operator=(const Vector&) = delete;
  Vector(Vector&& o) noexcept : _v(std::exchange(o._v, nullptr)) {}
  Vector& operator=(Vector&& o) noexcept {
    std::swap(_v, o._v);
    return *this;
  }
  ~Vector();

  /// A Vec that views caller-owned memory (no copy): the model's flat
  /// state arrays (x, v, f, m) are handed to PETSc this way. The memory must
  /// outlive the Vector.
  static Vector wrap(std::span<double> data);

  std::int64_t size() const;
  Vec raw() const { return _v; }
  void set(double value);
  Vector copy() const;

private:
  Vec _v = nullptr;
};

/// Writable view of a Vector's array; the array is returned to PETSc when
/// the accessor goes out of scope.
class VecSpan {
public:
  explicit VecSpan(Vector& v);
  VecSpan(const VecSpan&) = delete;
  VecSpan& operator=(const VecSpan&) = delete;
  ~VecSpan();
  std::span<double> span() const { return _s; }
  double& operator[](std::size_t i) const { return _s[i]; }

private:
  Vec _v;
  std::span<double> _s;
};

/// Read-only view of a Vector's array.
class ConstVecSpan {
public:
  explicit ConstVecSpan(const Vector& v);
  ConstVecSpan(const ConstVecSpan&) = delete;
  ConstVecSpan& operator=(const ConstVecSpan&) = delete;
  ~ConstVecSpan();
  std::span<const double> span() const { return _s; }
  double operator[](std::size_t i) const { return _s[i]; }

private:
  Vec _v;
  std::span<const double> _s;
};

/// A sequential sparse (AIJ) PETSc matrix, move-only.
class Matrix {
public:
  Matrix() = default;
  /// rows x cols with room for nnz_per_row nonzeros per row.
  Matrix(std::int64_t rows, std::int64_t cols, std::int64_t nnz_per_row);
  Matrix(const Matrix&) = delete;
  Matrix& operator=(const Matrix&) = delete;
  Matrix(Matrix&& o) noexcept : _m(std::exchange(o._m, nullptr)) {}
  Matrix& operator=(Matrix&& o) noexcept {
    std::swap(_m, o._m);
    return *this;
  }
  ~Matrix();

  Mat raw() const { return _m; }
  /// Adds a dense block: values row-major, rows.size() x cols.size().
  void add(std::span<const PetscInt> rows, std::span<const PetscInt> cols,
           std::span<const double> values);
  void assemble();
  /// y = A x.
  void mult(const Vector& x, Vector& y) const;

private:
  Mat _m = nullptr;
};

} // namespace rubble::la
