// The per-frame solver: Levenberg-Marquardt on the shell energy, with the
// Ceres cost blocks evaluated straight into a fixed sparsity pattern, the
// local blocks' J^T J factored by CHOLMOD (symbolic analysis once per
// solver), and each closed component's dense volume row added by the
// Sherman-Morrison-Woodbury formula, so the normal equations stay sparse
// (DESIGN.md §2, "The dense volume row").
#pragma once

#include "shell.h"

#include <memory>
#include <string>
#include <vector>

namespace shellmorph {

class CeresFrameSolver;

//! Which solver runs each frame.
enum class SolverBackend {
  shellmorph,                   //!< LM, CHOLMOD with reused factors, Woodbury volume rows
  ceres_cgnr,                   //!< ceres::Solve, CGNR with the SUBSET preconditioner
  ceres_sparse_normal_cholesky  //!< ceres::Solve, SPARSE_NORMAL_CHOLESKY (volume makes it dense)
};

struct SolverOptions {
  //! The solver; the Ceres ones are references for benchmarks and tests.
  SolverBackend backend = SolverBackend::shellmorph;
  //! Iterations (accepted or rejected steps) per solve; a frame whose solve
  //! does not converge within them is split into substeps.
  int max_iterations = 30;
  //! Converged when an accepted step moves no vertex farther than this
  //! fraction of the rest shape's bounding-box diagonal...
  double step_tolerance = 1e-6;
  //! ...or lowers the energy by less than this fraction of it...
  double cost_tolerance = 1e-12;
  //! ...or, converging linearly (Gauss-Newton on large residuals, e.g. a
  //! shape whose targets are not reachable), the energy still to gain,
  //! estimated from the ratio of successive decreases, is below this fraction
  //! of it.
  double remaining_tolerance = 1e-7;
  //! After a step whose energy says J^T J's curvature along it is off by more
  //! than 10 %, move to the minimum of the model on the plane of that step
  //! and the last move, built from the measured curvatures (solver.cpp).
  //! Off only to measure what it gains.
  bool subspace = true;
  //! Once a solve has come close (the step its quasi-Newton model predicts
  //! would lower the energy by at most 1e-3 of it; a solve that is not close
  //! after its first accepted step takes Gauss-Newton steps to its end), its
  //! steps are limited-memory BFGS with the factor as the initial matrix:
  //! one solve with it and one linearization a step, where a Gauss-Newton
  //! step takes a linearization and a few conjugate-gradient iterations
  //! (solver.cpp).
  //! Off only to measure what it gains.
  bool quasi_newton = true;
  //! Levenberg-Marquardt damping at the start of a solver's first solve,
  //! relative to the diagonal of J^T J; small, because warm starts begin
  //! close.
  double initial_damping = 1e-8;
  //! Later solves start from the damping the last one ended with, kept
  //! between 1e-4 and 1 times initial_damping (solver.cpp); off, each starts
  //! at initial_damping.
  bool carry_damping = true;
  //! Conjugate-gradient iterations a step may take; beyond them the matrix
  //! is factored again (and where the factor's rounded copy fails on the
  //! matrix it was made from, the exact factor solves the rest). Scaled up
  //! for factors that cost much more to factor than to read
  //! (conjugate_gradient_scale). 0 solves every step by a factorization of
  //! its own: plain Levenberg-Marquardt, for tests and measurements.
  int max_conjugate_gradients = 12;
  //! Threads evaluating residuals and Jacobians; 0 means one per hardware
  //! thread. The result is the same for every count.
  int threads = 0;
};

//! What one frame's solve did.
struct FrameResult {
  int iterations = 0;                 //!< steps tried
  int factorizations = 0;             //!< numeric Cholesky factorizations
  double factorization_seconds = 0;   //!< spent in numeric factorizations
  double evaluation_seconds = 0;      //!< spent evaluating residuals and Jacobians
  double solve_seconds = 0;           //!< spent in triangular solves and products
  int preconditioned_iterations = 0;  //!< conjugate-gradient iterations, one solve each
  //! Steps solved by the exact factor because its single-precision copy
  //! failed (and, with the example weights unknown, every step).
  int exact_steps = 0;
  int subspace_steps = 0;      //!< accepted steps improved on the plane of the last move
  int quasi_newton_steps = 0;  //!< accepted quasi-Newton steps (SolverOptions::quasi_newton)
  double initial_energy = 0;
  double final_energy = 0;
  //! Levenberg-Marquardt damping (relative to J^T J's diagonal) at the end:
  //! where the solver's next solve starts (SolverOptions::carry_damping).
  double final_damping = 0;
  bool converged = false;
  std::string reason;  //!< why the iteration stopped, for reports
};

//! Adds one solve to `total`, the sum over the solves of a frame or step:
//! counts and times add up; the initial energy is the first solve's
//! (`first`), the final energy and outcome the last one's.
void add_solve(FrameResult& total, const FrameResult& r, bool first);

//! How much the conjugate gradients' limits (SolverOptions::
//! max_conjugate_gradients, and the iterations after which the next step
//! refactors) grow for a factor whose factorization takes `flops` and which
//! has `entries`: 1 until the flops per entry pass 500, then in proportion
//! (solver.cpp). An iteration reads the factor; a factorization costs its
//! flops.
double conjugate_gradient_scale(double flops, double entries);

//! Whether a solve is worth going on with by FrameSolver::resume(): it was
//! stopped by the iteration limit (`max_iterations`, its options') with the
//! energy lower than it started.
bool stopped_while_progressing(const FrameResult& r, int max_iterations);

//! One solver per animation: the sparsity pattern and the symbolic
//! factorization are computed once, in the constructor, and reused by every
//! solve.
class FrameSolver {
 public:
  //! \param model  the shell; must outlive the solver
  //! \param fixed  per vertex: held where the caller puts it (pins)
  //! \param length_scale  the rest shape's size, for the step tolerance
  //! \throw SolverError if the options are invalid or CHOLMOD fails
  FrameSolver(const ShellModel& model, const std::vector<bool>& fixed, double length_scale,
              const SolverOptions& options = {});
  ~FrameSolver();
  FrameSolver(const FrameSolver&) = delete;
  FrameSolver& operator=(const FrameSolver&) = delete;

  //! Minimizes E for the given targets starting from `positions`, which
  //! holds the result on return; fixed vertices are not moved. Never leaves
  //! a non-finite position: on failure `positions` keeps its last good value
  //! and the result says why.
  FrameResult solve(const ShellQuantities& targets, std::vector<Vec3>& positions);

  //! Goes on with a solve that stopped at the iteration limit: as solve(),
  //! but with the factor, the damping, the last move and the decreases the
  //! last solve ended with, so the first step need not refactor.
  //! \pre the last call was solve() or resume() with these targets, and
  //! `positions` holds what it returned.
  FrameResult resume(const ShellQuantities& targets, std::vector<Vec3>& positions);

  //! E(positions) against `targets`, evaluated as solve() evaluates it (on
  //! the evaluation threads); infinity (or NaN) for a collapsed triangle.
  //! For choosing among starting shapes.
  double energy(const ShellQuantities& targets, const std::vector<Vec3>& positions);

  //! Minimizes E over the positions and the model's example weights alpha
  //! together (example-driven deformation, DESIGN.md §3), the targets being
  //! model.targets(alpha). Starts from `alpha` (one per example) and
  //! `positions`, which hold the result on return. Each step solves the
  //! bordered normal equations [H B; B^T C] by the Schur complement on alpha,
  //! with the same sparse factor of H (so every step factors). The stop
  //! criterion also asks that no weight moves by more than step_tolerance.
  FrameResult solve_weights(std::vector<double>& alpha, std::vector<Vec3>& positions);

 private:
  struct Impl;
  const ShellModel& model_;
  std::unique_ptr<Impl> impl_;                   //!< the shellmorph backend
  std::unique_ptr<CeresFrameSolver> reference_;  //!< or a Ceres one
};

}  // namespace shellmorph
