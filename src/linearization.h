// The shell energy's residual blocks and their linearization: the edge and
// wedge residuals evaluated by their Ceres cost functions' own code
// (cost_functions.h) from packed weights and targets, the volume blocks by
// their cost functions, assembled straight into a fixed sparsity pattern: the upper
// triangle of J^T J of the edge and wedge blocks (optionally with the
// stretched edges' second-order terms), the gradient J^T r, and one
// dense column of J^T per closed component's volume block (which touches
// every vertex of it and so stays out of the sparse matrix).
#pragma once

#include "shell.h"

#include <Eigen/Core>

#include <memory>
#include <vector>

namespace shellmorph {

//! The linearization with respect to the model's example weights alpha,
//! for solving them together with the positions (deformation). The targets
//! are linear in alpha, so J_alpha does not depend on x or alpha.
struct WeightLinearization {
  Eigen::MatrixXd cross;     //!< J_x^T J_alpha: unknowns() x examples
  Eigen::VectorXd gradient;  //!< J_alpha^T r
};

class ShellLinearization {
 public:
  //! \param fixed    per vertex: not an unknown
  //! \param threads  evaluation threads; the results do not depend on it
  ShellLinearization(const ShellModel& model, const std::vector<bool>& fixed, int threads);
  ~ShellLinearization();

  //! 3 x the free vertices.
  int unknowns() const;
  //! The first unknown of a vertex's three, or -1 when it is fixed. The free
  //! vertices are numbered breadth first over the mesh's edges, not in the
  //! mesh's order, and the blocks kept in that order (linearization.cpp).
  int unknown_of(int vertex) const;
  int volume_count() const;

  //! The pattern of J^T J's upper triangle in compressed columns.
  const std::vector<int>& column_start() const;
  const std::vector<int>& row_index() const;
  //! Index of each diagonal entry in the pattern's values.
  const std::vector<int>& diagonal() const;

  //! With `on`, linearize() adds to J^T J the positive semidefinite part of
  //! the edge blocks' second-order terms, r d2r/dx2 of the stretched edges;
  //! off (Gauss-Newton) at first.
  void set_second_order(bool on);
  bool second_order() const;

  //! The targets every block compares against from now on.
  void set_targets(const ShellQuantities& targets);

  //! E(x); infinity when a block cannot be evaluated (a collapsed triangle).
  double energy(const std::vector<Vec3>& x);

  //! E(x) and its linearization: J^T r into `gradient`, the volume blocks'
  //! rows of J into the columns of `volume_rows`, and, if `weights` is given,
  //! the parts that involve the example weights. Infinity as for energy().
  //! The blocks' Jacobians are kept for assemble(), multiply() and
  //! hessian_diagonal() until the next linearize().
  double linearize(const std::vector<Vec3>& x, Eigen::VectorXd& gradient,
                   Eigen::MatrixXd& volume_rows, WeightLinearization* weights = nullptr);

  //! The last linearization's J^T J of the local blocks (with the
  //! second-order terms when on) into `hessian`, pattern order. Assembling
  //! costs 1/12 to 1/6 of a numeric factorization on the 9,770-vertex camel
  //! (1/20 on a 10k tube), so a solver that factors only now and then
  //! assembles only then.
  void assemble(double* hessian) const;

  //! That matrix times p, from the blocks' Jacobians, without assembling it;
  //! the sums are taken in a fixed order whatever the thread count.
  void multiply(const Eigen::VectorXd& p, Eigen::VectorXd& out);

  //! That matrix's diagonal, without assembling it (linearize() makes it).
  void hessian_diagonal(std::vector<double>& out) const;

  //! J_alpha^T J_alpha: examples x examples, the same for every x and alpha.
  const Eigen::MatrixXd& weight_gram() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace shellmorph
