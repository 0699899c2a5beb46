// A symmetric positive definite matrix with a fixed sparsity pattern. CHOLMOD
// orders and analyzes it once, in the constructor; every factorization after
// that is numeric only, by SupernodalFactorization into CHOLMOD's factor,
// which CHOLMOD's exact solve and the rounded copy read.
#pragma once

#include "rounded_factor.h"
#include "supernodal_layout.h"

#include <Eigen/Core>

#include <memory>
#include <vector>

namespace shellmorph {

class SupernodalFactorization;

class SparseCholesky {
 public:
  //! The pattern of the upper triangle in compressed columns: rows of column
  //! c are row_index[column_start[c] .. column_start[c+1]), sorted.
  //! \throw SolverError if CHOLMOD cannot allocate or analyze it
  SparseCholesky(int size, const std::vector<int>& column_start, const std::vector<int>& row_index);
  ~SparseCholesky();
  SparseCholesky(const SparseCholesky&) = delete;
  SparseCholesky& operator=(const SparseCholesky&) = delete;

  int size() const { return size_; }
  //! The matrix entries, in pattern order; the caller fills them.
  double* values();

  //! Factors the current values (SupernodalFactorization), on up to two
  //! threads, with the same bits for any count; false if the matrix is not
  //! positive definite (the previous factor is then unusable).
  bool factorize(int threads = 1);
  //! The same by CHOLMOD's own numeric factorization, for tests and
  //! measurements.
  bool factorize_by_cholmod();
  //! factorize() is SupernodalFactorization's (CHOLMOD made the factor
  //! supernodal, as it is asked to), not CHOLMOD's.
  bool has_own_factorization() const { return numeric_ != nullptr; }
  //! The flops of one numeric factorization (SupernodalFactorization's
  //! estimate; 0 where CHOLMOD factors).
  double factorization_flops() const;
  //! A^-1 rhs with the last factor, column by column.
  //! \throw SolverError after solve_rounded(), which rounds the factor in
  //!        its own memory, until the next factorize() (has_exact_factor())
  Eigen::MatrixXd solve(const Eigen::MatrixXd& rhs);
  //! The factor is in double precision: solve() needs no factorization.
  bool has_exact_factor() const { return !rounded_current_; }
  //! A^-1 rhs with the last factor rounded to single precision (a relative
  //! error of about 1e-7 times the condition number): for preconditioning,
  //! where it is as good unless the matrix is nearly singular, and takes
  //! about 0.43 to 0.53 of the time, the triangular solves being bound by
  //! reading the factor. The rounded copy is made on the first call after a
  //! factorization, in the factor's own memory (RoundedFactor::round), so
  //! the double-precision factor is gone until the next factorize(). The
  //! sums are taken in a fixed order, so the result is the same on every
  //! call. With a factor CHOLMOD did not make supernodal (it always is
  //! here), the exact solve. The copy is made and the solve run on up to
  //! `threads` threads (two at most), with the same bits for any count.
  //! `kernel` is for tests (RoundedFactor).
  Eigen::VectorXd solve_rounded(const Eigen::VectorXd& rhs, int threads = 1,
                                RoundedFactor::Kernel kernel = RoundedFactor::Kernel::automatic);
  //! solve_rounded() for each column of `rhs`, with the same bits, two
  //! columns to a reading of the factor (RoundedFactor::solve_columns).
  Eigen::MatrixXd solve_rounded_columns(
      const Eigen::MatrixXd& rhs, int threads = 1,
      RoundedFactor::Kernel kernel = RoundedFactor::Kernel::automatic);
  //! The rounded copy of the last factor (made by solve_rounded), for tests.
  const RoundedFactor& rounded() const { return rounded_; }
  //! Where CHOLMOD keeps the factor's entries, and how many, for tests.
  const void* factor_memory() const;
  std::size_t factor_entries() const;
  //! The factor's supernodes (none if CHOLMOD did not make it supernodal).
  SupernodalLayout layout() const;
  //! A p with the current values (both triangles).
  Eigen::VectorXd multiply(const Eigen::VectorXd& p);

 private:
  struct Cholmod;
  int size_;
  std::unique_ptr<Cholmod> cholmod_;
  //! The numeric factorizations, on CHOLMOD's analysis and into its factor;
  //! none (CHOLMOD factors) if the factor is not supernodal.
  std::unique_ptr<SupernodalFactorization> numeric_;
  RoundedFactor rounded_;
  bool rounded_current_ = false;  //!< rounded_ holds the last factorization
  //! Rounds the last factor unless it is rounded already; false where it
  //! cannot be (not supernodal): the solves are then exact.
  bool round(int threads);
};

}  // namespace shellmorph
