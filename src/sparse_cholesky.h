// A symmetric positive definite matrix with a fixed sparsity pattern,
// factored by CHOLMOD. The ordering and symbolic analysis are done once, in
// the constructor; every factorization after that is numeric only.
#pragma once

#include <Eigen/Core>

#include <memory>
#include <vector>

namespace shellmorph {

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

  //! Factors the current values; false if the matrix is not positive
  //! definite (the previous factor is then unusable).
  bool factorize();
  //! A^-1 rhs with the last factor, column by column.
  Eigen::MatrixXd solve(const Eigen::MatrixXd& rhs);
  //! A p with the current values (both triangles).
  Eigen::VectorXd multiply(const Eigen::VectorXd& p);

 private:
  struct Cholmod;
  int size_;
  std::unique_ptr<Cholmod> cholmod_;
};

}  // namespace shellmorph
