#include "rubble/la/petsc.h"

#include "rubble/common/format.h"

#include <cstdlib>
#include <mutex>
#include <stdexcept>

namespace rubble::la {
namespace {
bool g_active = false;

void finalize_at_exit() {
  if (!g_active) return;
  g_active = false;
  PetscFinalize();
}
} // namespace

void check(PetscErrorCode ierr, const char* call) {
  if (ierr == 0) return;
  const char* text = nullptr;
  PetscErrorMessage(ierr, &text, nullptr);
  throw std::runtime_error(cat("PETSc error ", ierr, " in ", call, ": ", text ? text : "?"));
}

void ensure_petsc() {
  static std::once_flag once;
  std::call_once(once, [] {
    PetscBool already = PETSC_FALSE;
    PetscInitialized(&already);
    if (!already) {
      static char name[] = "rubble";
      static char opt[] = "-no_signal_handler";
      static char* args[] = {name, opt, nullptr};
      int argc = 2;
      char** argv = args;
      check(PetscInitialize(&argc, &argv, nullptr, nullptr), "PetscInitialize");
      g_active = true;
      std::atexit(finalize_at_exit);
    } else {
      g_active = true;
    }
  });
}

bool petsc_active() {
  return g_active;
}

Vector::Vector(std::int64_t n) {
  ensure_petsc();
  check(VecCreateSeq(PETSC_COMM_SELF, static_cast<PetscInt>(n), &_v), "VecCreateSeq");
}

Vector Vector::wrap(std::span<double> data) {
  ensure_petsc();
  Vector out;
  check(VecCreateSeqWithArray(PETSC_COMM_SELF, 1, static_cast<PetscInt>(data.size()), data.data(),
                              &out._v),
        "VecCreateSeqWithArray");
  return out;
}

Vector::~Vector() {
  // A Vector that outlives PETSc (destroyed after finalisation) has nothing
  // left to free.
  if (_v && g_active) VecDestroy(&_v);
}

std::int64_t Vector::size() const {
  PetscInt n = 0;
  check(VecGetSize(_v, &n), "VecGetSize");
  return n;
}

void Vector::set(double value) {
  check(VecSet(_v, value), "VecSet");
}

Vector Vector::copy() const {
  Vector out;
  check(VecDuplicate(_v, &out._v), "VecDuplicate");
  check(VecCopy(_v, out._v), "VecCopy");
  return out;
}

VecSpan::VecSpan(Vector& v) : _v(v.raw()) {
  PetscScalar* a = nullptr;
  PetscInt n = 0;
  check(VecGetLocalSize(_v, &n), "VecGetLocalSize");
  check(VecGetArray(_v, &a), "VecGetArray");
  _s = {a, static_cast<std::size_t>(n)};
}
VecSpan::~VecSpan() {
  PetscScalar* a = _s.data();
  VecRestoreArray(_v, &a);
}

ConstVecSpan::ConstVecSpan(const Vector& v) : _v(v.raw()) {
  const PetscScalar* a = nullptr;
  PetscInt n = 0;
  check(VecGetLocalSize(_v, &n), "VecGetLocalSize");
  check(VecGetArrayRead(_v, &a), "VecGetArrayRead");
  _s = {a, static_cast<std::size_t>(n)};
}
ConstVecSpan::~ConstVecSpan() {
  const PetscScalar* a = _s.data();
  VecRestoreArrayRead(_v, &a);
}

Matrix::Matrix(std::int64_t rows, std::int64_t cols, std::int64_t nnz_per_row) {
  ensure_petsc();
  check(MatCreateSeqAIJ(PETSC_COMM_SELF, static_cast<PetscInt>(rows), static_cast<PetscInt>(cols),
                        static_cast<PetscInt>(nnz_per_row), nullptr, &_m),
        "MatCreateSeqAIJ");
}

Matrix::~Matrix() {
  if (_m && g_active) MatDestroy(&_m);
}

void Matrix::add(std::span<const PetscInt> rows, std::span<const PetscInt> cols,
                 std::span<const double> values) {
  if (values.size() != rows.size() * cols.size())
    throw std::invalid_argument("Matrix::add: block size does not match its rows and columns");
  check(MatSetValues(_m, static_cast<PetscInt>(rows.size()), rows.data(),
                     static_cast<PetscInt>(cols.size()), cols.data(), values.data(), ADD_VALUES),
        "MatSetValues");
}

void Matrix::assemble() {
  check(MatAssemblyBegin(_m, MAT_FINAL_ASSEMBLY), "MatAssemblyBegin");
  check(MatAssemblyEnd(_m, MAT_FINAL_ASSEMBLY), "MatAssemblyEnd");
}

void Matrix::mult(const Vector& x, Vector& y) const {
  check(MatMult(_m, x.raw(), y.raw()), "MatMult");
}

} // namespace rubble::la
