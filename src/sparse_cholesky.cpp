#include "sparse_cholesky.h"

#include "errors.h"
#include "runtime_setting.h"
#include "supernodal_factorization.h"

#include <cholmod.h>

#include <algorithm>
#include <string>

namespace shellmorph {
namespace {

//! Runs CHOLMOD's OpenMP regions with one thread for its lifetime.
//! Debian's CHOLMOD opens a team of a compiled-in 4 threads
//! (CHOLMOD_OMP_NUM_THREADS, whatever OMP_NUM_THREADS says) for small
//! copying loops in every supernode of a numeric factorization, and on this
//! project's 2-core machine the threads' wake-ups cost more than the loops:
//! one factorization of the twisted camel's normal equations (9,770
//! vertices) took 0.21-0.24 s with them and 0.062 s with the regions made
//! inactive (0.070 s with 2 threads). The numeric factorizations are now
//! SupernodalFactorization's, whose parallelism is its own (OpenBLAS held
//! at one thread); the guard covers CHOLMOD's analysis and solves.
//! The OpenMP runtime is the one CHOLMOD was linked with, found at run time;
//! without one there is nothing to do. The setting is restored afterwards,
//! so other OpenMP users in the process (Ceres's reference solvers) keep
//! theirs. It is process-wide: shellmorph calls CHOLMOD from one thread
//! only; concurrent calls in several threads could restore each other's
//! saved value.
class SerialOpenMpRegions {
 public:
  SerialOpenMpRegions() : held_(runtime(), 0) {}

 private:
  static const RuntimeSetting& runtime() {
    static const RuntimeSetting found =
        RuntimeSetting::find("omp_get_max_active_levels", "omp_set_max_active_levels");
    return found;
  }
  HeldSetting held_;
};

}  // namespace

struct SparseCholesky::Cholmod {
  cholmod_common common;
  cholmod_sparse* matrix = nullptr;
  cholmod_factor* factor = nullptr;

  Cholmod() {
    cholmod_start(&common);
    common.print = 0;
    common.quick_return_if_not_posdef = 1;
    // METIS nested dissection: measured 13 % faster factorizations than
    // CHOLMOD's default (AMD) on a 10k-vertex tube.
    common.nmethods = 1;
    common.method[0].ordering = CHOLMOD_METIS;
    // Supernodal whatever the size (CHOLMOD would pick a simplicial factor
    // for small matrices), so that solve_rounded has one layout to read.
    common.supernodal = CHOLMOD_SUPERNODAL;
  }
  ~Cholmod() {
    if (factor) cholmod_free_factor(&factor, &common);
    if (matrix) cholmod_free_sparse(&matrix, &common);
    cholmod_finish(&common);
  }
};

SparseCholesky::SparseCholesky(int size, const std::vector<int>& column_start,
                               const std::vector<int>& row_index)
    : size_(size), cholmod_(std::make_unique<Cholmod>()) {
  cholmod_common& c = cholmod_->common;
  const size_t entries = row_index.size();
  cholmod_->matrix = cholmod_allocate_sparse(size, size, entries, 1, 1, 1, CHOLMOD_REAL, &c);
  if (cholmod_->matrix == nullptr)
    throw SolverError("cannot allocate the normal equations (" + std::to_string(entries) +
                      " entries)");
  std::copy(column_start.begin(), column_start.end(), static_cast<int*>(cholmod_->matrix->p));
  std::copy(row_index.begin(), row_index.end(), static_cast<int*>(cholmod_->matrix->i));
  std::fill_n(values(), entries, 0.0);
  const SerialOpenMpRegions serial;
  cholmod_->factor = cholmod_analyze(cholmod_->matrix, &c);
  if (cholmod_->factor == nullptr || c.status < CHOLMOD_OK)
    throw SolverError("CHOLMOD could not analyze the normal equations (status " +
                      std::to_string(c.status) + ")");
  // The numeric factor's memory, which SupernodalFactorization fills.
  cholmod_factor& f = *cholmod_->factor;
  if (f.is_super &&
      cholmod_change_factor(CHOLMOD_REAL, true, true, true, true, cholmod_->factor, &c) &&
      f.xtype == CHOLMOD_REAL && f.is_ll && f.x != nullptr) {
    numeric_ =
        std::make_unique<SupernodalFactorization>(layout(), f.xsize, column_start, row_index);
  }
}

SparseCholesky::~SparseCholesky() = default;

double* SparseCholesky::values() { return static_cast<double*>(cholmod_->matrix->x); }

const void* SparseCholesky::factor_memory() const { return cholmod_->factor->x; }

std::size_t SparseCholesky::factor_entries() const { return cholmod_->factor->xsize; }

double SparseCholesky::factorization_flops() const { return numeric_ ? numeric_->flops() : 0.0; }

SupernodalLayout SparseCholesky::layout() const {
  const cholmod_factor& f = *cholmod_->factor;
  SupernodalLayout layout;
  if (!f.is_super) return layout;
  layout.size = size_;
  layout.supernodes = static_cast<int>(f.nsuper);
  layout.perm = static_cast<const int*>(f.Perm);
  layout.super = static_cast<const int*>(f.super);
  layout.pi = static_cast<const int*>(f.pi);
  layout.px = static_cast<const int*>(f.px);
  layout.rows = static_cast<const int*>(f.s);
  return layout;
}

bool SparseCholesky::factorize(int threads) {
  rounded_current_ = false;
  if (numeric_)
    return numeric_->factorize(values(), static_cast<double*>(cholmod_->factor->x), threads);
  return factorize_by_cholmod();
}

bool SparseCholesky::factorize_by_cholmod() {
  rounded_current_ = false;
  const SerialOpenMpRegions serial;
  cholmod_factorize(cholmod_->matrix, cholmod_->factor, &cholmod_->common);
  return cholmod_->common.status == CHOLMOD_OK;
}

// CHOLMOD's own solve. The project's kernels (rounded_factor.cpp) run on
// CHOLMOD's double-precision factor, with two right-hand sides sharing each
// read of a block and on two threads, were measured no faster (session 11,
// one 24-frame run each, mean ms a solve, CHOLMOD against them; the solves in
// the conjugate gradients, one right-hand side, and those after each
// factorization, two on the closed meshes): camel 10.5 and 15.3 against 9.7
// and 14.7, armadillo 28.8 and 40.4 against 25.6 and 39.1, the (open) 10k
// tube 12.9 and 21.8 against 14.8 and 22.8. The factor in double precision
// is read from memory, whose bandwidth bounds both. Since session 12 the
// solver's steps take it only where the rounded copy fails on its own
// matrix, and with the example weights (FrameSolver).
Eigen::MatrixXd SparseCholesky::solve(const Eigen::MatrixXd& rhs) {
  if (rounded_current_)  // rounding took the doubles' place
    throw SolverError("internal: an exact solve after the factor was rounded (factorize first)");
  cholmod_common& c = cholmod_->common;
  cholmod_dense* b = cholmod_allocate_dense(size_, rhs.cols(), size_, CHOLMOD_REAL, &c);
  if (b == nullptr) throw SolverError("cannot allocate a right-hand side");
  Eigen::Map<Eigen::MatrixXd>(static_cast<double*>(b->x), size_, rhs.cols()) = rhs;
  const SerialOpenMpRegions serial;
  const HeldSetting one_blas_thread(openblas_threads(), 1);  // the same bits for any count
  cholmod_dense* x = cholmod_solve(CHOLMOD_A, cholmod_->factor, b, &c);
  cholmod_free_dense(&b, &c);
  if (x == nullptr) throw SolverError("CHOLMOD could not solve the normal equations");
  Eigen::MatrixXd result =
      Eigen::Map<const Eigen::MatrixXd>(static_cast<const double*>(x->x), size_, rhs.cols());
  cholmod_free_dense(&x, &c);
  return result;
}

Eigen::VectorXd SparseCholesky::solve_rounded(const Eigen::VectorXd& rhs, int threads,
                                              RoundedFactor::Kernel kernel) {
  if (!round(threads)) return solve(rhs);
  return rounded_.solve(rhs, threads, kernel);
}

Eigen::MatrixXd SparseCholesky::solve_rounded_columns(const Eigen::MatrixXd& rhs, int threads,
                                                      RoundedFactor::Kernel kernel) {
  if (!round(threads)) return solve(rhs);
  return rounded_.solve_columns(rhs, threads, kernel);
}

bool SparseCholesky::round(int threads) {
  const cholmod_factor& f = *cholmod_->factor;
  if (!f.is_super || !f.is_ll) return false;  // not with common.supernodal set
  if (!rounded_current_) {
    rounded_.round(layout(), static_cast<double*>(f.x), f.xsize, threads);
    rounded_current_ = true;
  }
  return true;
}

Eigen::VectorXd SparseCholesky::multiply(const Eigen::VectorXd& p) {
  Eigen::VectorXd y = Eigen::VectorXd::Zero(size_);
  cholmod_dense in{}, out{};
  for (cholmod_dense* d : {&in, &out}) {
    d->nrow = d->nzmax = d->d = size_;
    d->ncol = 1;
    d->xtype = CHOLMOD_REAL;
    d->dtype = CHOLMOD_DOUBLE;
  }
  in.x = const_cast<double*>(p.data());
  out.x = y.data();
  double alpha[2] = {1, 0}, beta[2] = {0, 0};
  cholmod_sdmult(cholmod_->matrix, 0, alpha, beta, &in, &out, &cholmod_->common);
  return y;
}

}  // namespace shellmorph
