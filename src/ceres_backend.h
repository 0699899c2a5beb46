// The straightforward solve, for comparison: each frame handed to
// ceres::Solve with the same cost blocks, so benchmarks and tests can measure
// shellmorph's own solver against stock Ceres on equal terms.
#pragma once

#include "shell.h"
#include "solver.h"

#include <memory>
#include <vector>

namespace shellmorph {

class CeresFrameSolver {
 public:
  //! \param backend  SolverBackend::ceres_cgnr or ceres_sparse_normal_cholesky
  CeresFrameSolver(const ShellModel& model, const std::vector<bool>& fixed,
                   const SolverOptions& options);
  ~CeresFrameSolver();

  FrameResult solve(const ShellQuantities& targets, std::vector<Vec3>& positions);
  //! The positions and the example weights together (FrameSolver::solve_weights),
  //! with the blocks of make_example_weight_blocks.
  FrameResult solve_weights(std::vector<double>& alpha, std::vector<Vec3>& positions);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace shellmorph
