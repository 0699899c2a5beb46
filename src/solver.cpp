#include "solver.h"

#include "ceres_backend.h"
#include "errors.h"
#include "linearization.h"
#include "parallel.h"
#include "quasi_newton.h"
#include "sparse_cholesky.h"

#include <Eigen/Cholesky>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>

namespace shellmorph {
namespace {

//! Adds the wall time of its scope to a counter.
class ScopedTimer {
 public:
  explicit ScopedTimer(double& total) : total_(total), start_(std::chrono::steady_clock::now()) {}
  ~ScopedTimer() {
    total_ += std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  }

 private:
  double& total_;
  std::chrono::steady_clock::time_point start_;
};

//! Conjugate-gradient iterations of a step after which the next step
//! refactors instead of reusing the factor, and the most a step may take
//! before it gives up and refactors. One iteration (a multiplication and two
//! triangular solves) costs about 1/7 of a numeric factorization at 10k
//! vertices and 1/20 at 100k (bench/scale.sh, since CHOLMOD's OpenMP
//! regions run serially: sparse_cholesky.cpp). Measured, 24 frames, with
//! these against the former 20 and 30 (tuned when an iteration cost 1/24
//! to 1/31): conjugate-gradient iterations 107 -> 77 on the 10k-vertex
//! tube bent by 180 degrees (23 factorizations both), 366 -> 310 on the
//! twisted camel (24 -> 25 factorizations), 83 -> 55 on the finger pair
//! (22 -> 23); the 100k-vertex tube 259 -> 200 (24 -> 26), 128 s against
//! 130 s in all. With the factor rounded to single precision for the
//! conjugate gradients (SparseCholesky::solve_rounded) an iteration costs
//! 1/9.5 of a factorization on the camel instead of 1/7.4 (session 8, same
//! limits), and 1/17 once that solve prefetches the factor (session 10).
//! Even so, 12 and 16 or 16 and 24 instead of 8 and 12 gained nothing
//! there: the camel 4.45 and 5.18 iterations a frame against 4.55 (1.14,
//! 1.14 and 1.09 factorizations), the 10k tube and the finger pair 1.05 or
//! 1.00 factorizations a frame at all three.
constexpr int kRefactorAfter = 8;  // and give up after SolverOptions::max_conjugate_gradients

//! Both limits grow for factors whose factorization costs much more than a
//! conjugate-gradient iteration, which reads each factor entry twice: by the
//! factorization's flops per factor entry over this many, where that is
//! above 1 (conjugate_gradient_scale). The rows of bench/scale.sh up to 26k
//! vertices, where 8 and 12 were measured best, have 136 (finger) to 452
//! (the 10k squashed sphere); the 100k-vertex tube 875, the 200k one 1,002.
//! On the 100k tube, 24 frames, one BLAS thread, alternating runs: 8 and 12
//! 1.18 factorizations a frame (ratio 1.59, 1.60); 14 and 21 1.09 (1.50,
//! 1.58); 16 and 24 1.00 (1.48, 1.50); 24 and 36 1.00 (1.56). The 200k
//! tube, one run each: 8 and 12 1.14 (ratio 1.45), 16 and 24 1.00 (1.29).
constexpr double kFlopsPerEntry = 500;

//! An accepted step whose actual decrease exceeds the predicted one by this
//! factor is tried at twice, four times... its length, up to
//! 2^kMaxStepDoublings.
constexpr double kDoubleStepGain = 1.5;
constexpr int kMaxStepDoublings = 6;

//! A step whose gain (actual over predicted decrease) is off 1 by more than
//! this tries the subspace step: its curvature along the step is that far
//! from J^T J's. Below it, the extra energy evaluation rarely pays.
constexpr double kSubspaceGain = 0.1;

//! The least a later solve starts with, relative to initial_damping
//! (SolverOptions::carry_damping). Damping of 1e-8 of J^T J's diagonal is as
//! large as the curvature of a shell's softest modes, bending with little
//! stretch, so it held back the steps that converge them; it falls only by a
//! third each accepted step. Measured with bench_scale, 24 frames: the
//! twisted camel takes 3.86 iterations a frame instead of 5.00 and 1.91
//! factorizations' time instead of 2.47 (20 to 28 frames: 1.86 to 2.11
//! against 2.22 to 2.47), the armadillo 2.36 instead of 2.45; the other rows
//! the same. Each solve starting at 1e-12 instead did as well on the camel
//! but took 152 instead of 47 iterations a frame on the squashed 2.5k sphere,
//! whose buckling steps need the damping its rejected steps have built up:
//! carried, 41.
constexpr double kLowestCarriedDamping = 1e-4;

//! Quasi-Newton steps (SolverOptions::quasi_newton). After a solve's first
//! step the energy still to gain lies mostly along the shell's soft modes,
//! where J^T J's curvature is off (the camel's Gauss-Newton steps lower the
//! energy 1.2 to 1.7 times as much as their model says) and each
//! Gauss-Newton step gains a fixed fraction of what is left. A quasi-Newton
//! step costs one solve with the factor and one linearization; a
//! Gauss-Newton step a linearization, an energy and two to three
//! conjugate-gradient iterations (a solve and a product each). They keep
//! this many pairs of moves and gradient changes,...
constexpr int kQuasiNewtonPairs = 5;
//! ...take over only where the decrease their step predicts, -g.d, is at
//! most this fraction of the energy: further away the factor, made before
//! the first step moved the shape, is too far from the Hessian. Measured
//! with bench_scale, 24 frames, without this test: the 100k-vertex tube's
//! first six frames took 9.7 iterations a frame instead of 3.0 (its first
//! steps remove 98 % of the energy), the squashed 10k sphere 129 instead of
//! 56. With it the 100k tube takes the factorizations it takes without
//! quasi-Newton steps (1.33 a frame; the sphere's path moves with any change
//! of rounding, see quasi_newton_step); of the camel's 22 solves, 20 offer
//! them at 4e-7 to 1.1e-5 of the energy, one at 2.3e-4 and one (declined) at
//! 2e3.
constexpr double kQuasiNewtonReach = 1e-3;
//! ...and give way to Gauss-Newton after this many steps in a solve, or at
//! a step that does not lower the energy by 1e-4 of -g.d within
//! kQuasiNewtonTrials lengths (1, then the minimum of the parabola through
//! the energies, a tenth to a half of the last length).
constexpr int kQuasiNewtonSteps = 8;
constexpr int kQuasiNewtonTrials = 4;

}  // namespace

struct FrameSolver::Impl {
  Impl(const ShellModel& m, const std::vector<bool>& fixed, double scale, const SolverOptions& o);

  bool factorize(double damping);
  //! The last linearization's diagonal of J^T J into undamped_diagonal, and
  //! the damping's scale D from it.
  void save_diagonal();
  //! Makes the preconditioner for the new factor, and returns it applied to
  //! `rhs`: the exact solution of the damped normal equations (one solve
  //! with the factor for both: its triangular solves are bound by reading
  //! it), or with `rounded`, precondition(rhs, true), the factor rounded
  //! first (the step is then solved by conjugate gradients, starting with
  //! that).
  Eigen::VectorXd prepare_preconditioner(const Eigen::VectorXd& rhs, bool rounded = false);
  //! Woodbury's terms for the volume rows U, given Z = F^-1 U.
  void set_volume_rows(const Eigen::MatrixXd& solved_rows);
  //! y := y - Z (I + U^T Z)^-1 U^T y, Woodbury's correction for the volume
  //! rows, y being F^-1 of some right-hand side.
  void add_volume_rows(Eigen::VectorXd& y) const;
  //! rounded: with the factor rounded to single precision (faster; for the
  //! conjugate gradients, which do not need it exact).
  Eigen::VectorXd precondition(const Eigen::VectorXd& r, bool rounded = false);
  Eigen::VectorXd multiply(const Eigen::VectorXd& p, double damping);
  //! `residual`: -gradient - (J^T J + damping D) step, for the predicted
  //! decrease. `preconditioned`: the preconditioner applied to -gradient
  //! already, or null.
  bool conjugate_gradients(double damping, Eigen::VectorXd& step, Eigen::VectorXd& residual,
                           int& iterations, const Eigen::VectorXd* preconditioned = nullptr);
  //! `solved_gradient`: (J^T J + damping D)^-1 gradient.
  bool weight_step(double damping, const Eigen::VectorXd& solved_gradient, Eigen::VectorXd& step,
                   Eigen::VectorXd& alpha_step);
  //! Minimizes over the positions, and over alpha too when it is given (the
  //! targets are then model.targets(*alpha) and `targets` is ignored).
  //! `resume`: FrameSolver::resume().
  FrameResult solve(const ShellQuantities& targets, std::vector<Vec3>& positions,
                    std::vector<double>* alpha, bool resume = false);

  const ShellModel& model;
  SolverOptions options;
  double length_scale;
  int threads;  //!< for evaluation and the rounded triangular solves
  ShellLinearization linearization;
  int unknowns = 0;
  std::unique_ptr<SparseCholesky> cholesky;  //!< J^T J of the local blocks; none if no unknowns
  //! cholesky's values hold the current linearization's J^T J: it is
  //! assembled only when a factorization needs it (multiply() works from the
  //! Jacobians).
  bool assembled = false;
  std::vector<double> undamped_diagonal;
  Eigen::VectorXd damping_scale;  //!< D: the floored diagonal of J^T J
  //! The factor holds J^T J + damping D of some earlier linearization: good
  //! enough to precondition the current one.
  bool factor_valid = false;
  //! The conjugate gradients precondition with the factor rounded to single
  //! precision (SparseCholesky::solve_rounded), and solve the first step
  //! after a factorization too, until the rounded factor fails on the
  //! matrix it was made from; the exact factor then solves that step and
  //! serves for the rest of the solve. Rounding loses nearly singular normal
  //! equations: on the squashed 2.5k-vertex sphere, where it buckles, a
  //! factor's rounded solve was off the exact one by a median 2.2 % (up to
  //! 2.6e4 times), against at most 1.1e-5 on the twisted camel and 1e-6 on
  //! the 10k bent tube. A failure with an older factor means a stale factor
  //! (the step refactors) more often than rounding: when it was taken for
  //! rounding, the camel's first frame, whose first step lowers its energy
  //! from 0.88 to 0.014, did the rest of its solve (33 solves) with exact
  //! solves of 10.4 ms instead of rounded ones of 3.0. Retrying a failure
  //! with the exact factor instead of refactoring succeeded in 43 of the
  //! test suite's 226 failures, mostly after 8 to 12 iterations: not worth
  //! it. With the fresh factor, the first step took one iteration, and two
  //! in 2 of the camel's 25 factorizations, in bench_scale's 24-frame runs
  //! (the sphere's 148 included), where the exact solve for the step and
  //! the volume rows took 15.3 ms on the camel.
  bool rounded_preconditioner = true;
  int last_cg_iterations = 0;  //!< of the previous step, to decide refactoring
  //! kRefactorAfter and SolverOptions::max_conjugate_gradients, scaled for
  //! this factor (conjugate_gradient_scale).
  int refactor_after = kRefactorAfter, max_conjugate_gradients = 0;
  Eigen::MatrixXd preconditioner_rows;       //!< U when the factor was made
  Eigen::MatrixXd factor_solved_rows;        //!< F^-1 U, for the preconditioner
  Eigen::LDLT<Eigen::MatrixXd> capacitance;  //!< I + U^T F^-1 U
  Eigen::VectorXd gradient;                  //!< J^T r
  Eigen::MatrixXd volume_rows;               //!< one column of J^T per volume block
  WeightLinearization weights;               //!< with alpha unknown: J_x^T J_alpha, J_alpha^T r
  Eigen::VectorXd weight_damping_scale;  //!< D for alpha: the floored diagonal of J_alpha^T J_alpha
  //! The last accepted move s and the change of the gradient y along it:
  //! H s = y for the true Hessian H, second-order terms included.
  Eigen::VectorXd last_move, gradient_change;
  bool secant_valid = false;
  //! The last accepted step's gain was off 1 by more than kSubspaceGain.
  bool model_was_off = false;
  //! The damping the last solve ended with (0 before the first).
  double carried_damping = 0;
  //! A solve's last two accepted decreases of the energy, for the rate of
  //! linear convergence (0: none yet).
  struct Decreases {
    double last = 0, before = 0;
  };
  //! The last solve's, for a resumed solve's rate test.
  Decreases kept_decreases;
  //! positions + a step + b last_move, for the unknowns (last_move unused
  //! when b is 0).
  void combine(const std::vector<Vec3>& positions, const Eigen::VectorXd& step, double a, double b,
               std::vector<Vec3>& out) const;
  bool subspace_step(const std::vector<Vec3>& positions, double energy, const Eigen::VectorXd& step,
                     double step_energy, std::vector<Vec3>& out, double& out_energy);

  //! After an accepted step that lowered the energy by `decrease` to
  //! `energy`: whether the energy tests of SolverOptions say the solve has
  //! converged (with the reason in `result`); otherwise the decrease is kept.
  bool energy_converged(double decrease, double energy, Decreases& decreases,
                        FrameResult& result) const;

  //! Whether the next step may be a quasi-Newton one (kQuasiNewtonSteps).
  bool quasi_newton_ready() const;
  enum class QuasiNewtonOutcome {
    declined,   //!< Gauss-Newton takes the step; the solve stays linearized at `positions`
    accepted,   //!< a step taken, linearized there
    converged,  //!< the solve is done (result.reason says why)
  };
  //! One quasi-Newton step from `positions` (at `energy`, linearized there).
  //! `trial`: scratch, equal to `positions` on entry and on return.
  QuasiNewtonOutcome quasi_newton_step(std::vector<Vec3>& positions, double& energy,
                                       std::vector<Vec3>& trial, double step_limit, double& damping,
                                       Decreases& decreases, FrameResult& result);
  QuasiNewtonMemory quasi_newton{kQuasiNewtonPairs};
  int quasi_newton_steps = 0;      //!< in this solve
  bool quasi_newton_over = false;  //!< declined once: Gauss-Newton for the rest of the solve
};

FrameSolver::Impl::Impl(const ShellModel& m, const std::vector<bool>& fixed, double scale,
                        const SolverOptions& o)
    : model(m),
      options(o),
      length_scale(scale),
      threads(threads_for(o.threads)),
      linearization(m, fixed, threads) {
  if (!(options.max_iterations > 0) || !(options.step_tolerance > 0) ||
      !(options.cost_tolerance >= 0) || !(options.remaining_tolerance >= 0) ||
      !(options.initial_damping > 0) || !(scale > 0) || options.threads < 0 ||
      options.max_conjugate_gradients < 0)
    throw SolverError(
        "invalid solver options (expected positive iteration limit, tolerances, "
        "damping and length scale, and a thread count and conjugate-gradient limit of 0 or "
        "more)");
  unknowns = linearization.unknowns();
  if (unknowns > 0) {
    cholesky = std::make_unique<SparseCholesky>(unknowns, linearization.column_start(),
                                                linearization.row_index());
    const double scale = conjugate_gradient_scale(cholesky->factorization_flops(),
                                                  static_cast<double>(cholesky->factor_entries()));
    refactor_after = static_cast<int>(std::lround(kRefactorAfter * scale));
    max_conjugate_gradients =
        static_cast<int>(std::lround(options.max_conjugate_gradients * scale));
  }
}

void FrameSolver::Impl::save_diagonal() {
  if (unknowns == 0) return;  // only alpha is unknown
  undamped_diagonal.resize(unknowns);
  damping_scale.resize(unknowns);
  linearization.hessian_diagonal(undamped_diagonal);
  const double largest = *std::max_element(undamped_diagonal.begin(), undamped_diagonal.end());
  const double floor = 1e-9 * std::max(largest, std::numeric_limits<double>::min());
  for (int i = 0; i < unknowns; ++i) damping_scale[i] = std::max(undamped_diagonal[i], floor);
}

// Factors J^T J + damping D, D the diagonal of J^T J floored (Marquardt's
// scaling, floored so that directions J does not see, rigid motions without
// pins, stay well posed). The matrix keeps the undamped values afterwards.
bool FrameSolver::Impl::factorize(double damping) {
  double* values = cholesky->values();
  const std::vector<int>& diagonal = linearization.diagonal();
  for (int i = 0; i < unknowns; ++i)
    values[diagonal[i]] = undamped_diagonal[i] + damping * damping_scale[i];
  factor_valid = cholesky->factorize(threads);
  for (int i = 0; i < unknowns; ++i) values[diagonal[i]] = undamped_diagonal[i];
  return factor_valid;
}

// The preconditioner is (F + U U^T)^-1 with the volume rows U of the same
// linearization as the factor F, applied by Woodbury:
// F^-1 r - Z (I + U^T Z)^-1 U^T F^-1 r, Z = F^-1 U. Right after a factorization
// it is the exact inverse of the damped normal equations. Z and F^-1 rhs
// come from one solve with k + 1 columns; the rounded one reads the factor
// once for two (on the twisted camel 4.9 ms for both against 3.8 for each
// alone, 24 frames, one run).
Eigen::VectorXd FrameSolver::Impl::prepare_preconditioner(const Eigen::VectorXd& rhs,
                                                          bool rounded) {
  auto solve = [&](const Eigen::MatrixXd& columns) {
    return rounded ? cholesky->solve_rounded_columns(columns, threads) : cholesky->solve(columns);
  };
  const Eigen::Index k = volume_rows.cols();
  if (k == 0) return solve(rhs).col(0);
  Eigen::MatrixXd columns(unknowns, k + 1);
  columns << volume_rows, rhs;
  const Eigen::MatrixXd solved = solve(columns);
  set_volume_rows(solved.leftCols(k));
  Eigen::VectorXd y = solved.col(k);
  add_volume_rows(y);
  return y;
}

void FrameSolver::Impl::set_volume_rows(const Eigen::MatrixXd& solved_rows) {
  const Eigen::Index k = volume_rows.cols();
  preconditioner_rows = volume_rows;
  factor_solved_rows = solved_rows;
  capacitance.compute(Eigen::MatrixXd::Identity(k, k) +
                      volume_rows.transpose() * factor_solved_rows);
}

void FrameSolver::Impl::add_volume_rows(Eigen::VectorXd& y) const {
  y -= factor_solved_rows * capacitance.solve(preconditioner_rows.transpose() * y);
}

Eigen::VectorXd FrameSolver::Impl::precondition(const Eigen::VectorXd& r, bool rounded) {
  if (unknowns == 0) return r;  // only alpha is unknown: nothing to precondition
  Eigen::VectorXd y = rounded ? cholesky->solve_rounded(r, threads) : cholesky->solve(r).col(0);
  if (volume_rows.cols() > 0) add_volume_rows(y);
  return y;
}

// (J^T J + damping D) p, with J^T J = the local part + U U^T. The local
// part is assembled only for a factorization; the other products are taken
// from the blocks' Jacobians (ShellLinearization::multiply). Measured on the
// twisted camel, in two runs: assembling costs 5.7 to 11.7 ms, a product from
// the assembled matrix 0.58 ms, one from the Jacobians 0.9 ms; its 108
// linearizations in 24 frames need 25 factorizations and 417 products. On
// the 2.5k-vertex sphere: 1.9, 0.16 and 0.16 ms. On the 100k-vertex tube
// 50.7, 7.2 and 17.9 ms, with 4 to 5 products a linearization: about even.
Eigen::VectorXd FrameSolver::Impl::multiply(const Eigen::VectorXd& p, double damping) {
  if (unknowns == 0) return p;
  Eigen::VectorXd y;
  if (assembled)
    y = cholesky->multiply(p);  // the same matrix; its sparse product is cheaper
  else
    linearization.multiply(p, y);
  y += damping * damping_scale.cwiseProduct(p);
  if (volume_rows.cols() > 0) y += volume_rows * (volume_rows.transpose() * p);
  return y;
}

// Solves (J^T J + damping D) step = -gradient by conjugate gradients
// preconditioned with the (possibly stale) factor; false when it needs more
// than max_conjugate_gradients iterations, a sign that the
// factor is too old.
bool FrameSolver::Impl::conjugate_gradients(double damping, Eigen::VectorXd& step,
                                            Eigen::VectorXd& r, int& iterations,
                                            const Eigen::VectorXd* preconditioned) {
  // Inexact Newton: a residual of 1 % of the gradient keeps the outer
  // iteration count while costing a few triangular solves (measured on a
  // 10k-vertex tube: 1e-3 needs twice the factorizations for 0.2 fewer steps).
  // Where the residuals are large (a step has been rejected, so the
  // second-order terms are on) and the last step showed the model off by
  // more than 10 %, solving it that precisely is wasted: 10 % does. Measured
  // with bench_scale, 24 frames: the squashed 2.5k sphere takes 31.8
  // iterations and 4.05 factorizations a frame instead of 52.5 and 6.59; the
  // twisted camel's CG time falls from 1.38 to 0.99 factorizations' worth a
  // frame. Without the second-order condition the 100k-vertex bent tube took
  // 4.27 iterations and 1.27 factorizations a frame instead of 3.09 and 1.09.
  const double relative_residual = model_was_off && linearization.second_order() ? 1e-1 : 1e-2;
  const Eigen::VectorXd b = -gradient;
  const double limit = relative_residual * b.norm();
  step = Eigen::VectorXd::Zero(unknowns);
  r = b;
  iterations = 0;
  if (!(r.norm() > limit)) return true;  // a zero gradient: the zero step is exact
  Eigen::VectorXd z = preconditioned ? *preconditioned : precondition(r, rounded_preconditioner);
  Eigen::VectorXd p = z;
  double rz = r.dot(z);
  for (iterations = 1; iterations <= max_conjugate_gradients; ++iterations) {
    const Eigen::VectorXd q = multiply(p, damping);
    const double alpha = rz / p.dot(q);
    step += alpha * p;
    r -= alpha * q;
    if (!(r.norm() > limit)) return std::isfinite(alpha);
    z = precondition(r, rounded_preconditioner);
    const double rz_next = r.dot(z);
    p = z + (rz_next / rz) * p;
    rz = rz_next;
  }
  return false;
}

void FrameSolver::Impl::combine(const std::vector<Vec3>& positions, const Eigen::VectorXd& step,
                                double a, double b, std::vector<Vec3>& out) const {
  for (size_t v = 0; v < positions.size(); ++v) {
    const int u = linearization.unknown_of(v);
    if (u < 0) continue;
    out[v] = positions[v] + a * step.segment<3>(u);
    if (b != 0) out[v] += b * last_move.segment<3>(u);
  }
}

// Where the residuals stay large, J^T J (even with the stretched edges'
// second-order terms) misses curvature, and its steps converge only
// linearly, each taking the same fraction of what is left. Two numbers the
// solve already has measure the true curvature: along the step p, from the
// energy at x + p and the gradient, and along the last move s, from the
// change of the gradient over it (the secant). The model on the plane of p
// and s built from them, E(x + a p + b s) ~ E + a g.p + b g.s +
// (a^2 p.Hp + 2ab p.y + b^2 s.y) / 2, is minimized when it is convex, and
// its minimum is taken when the energy there is lower than at x + p. This is
// conjugate gradients on the true Hessian, preconditioned by the solver's
// own step.
bool FrameSolver::Impl::subspace_step(const std::vector<Vec3>& positions, double energy,
                                      const Eigen::VectorXd& step, double step_energy,
                                      std::vector<Vec3>& out, double& out_energy) {
  if (!secant_valid) return false;
  const double gp = gradient.dot(step), gs = gradient.dot(last_move);
  const double cpp = 2 * (step_energy - energy - gp);
  const double cps = step.dot(gradient_change), css = last_move.dot(gradient_change);
  const double det = cpp * css - cps * cps;
  if (!(cpp > 0 && css > 0 && det > 1e-12 * cpp * css)) return false;
  const double a = (-gp * css + gs * cps) / det;
  const double b = (-gs * cpp + gp * cps) / det;
  // The model's energy there, against x + p's (which it matches exactly).
  const double predicted = energy + 0.5 * (a * gp + b * gs);
  if (!(predicted < step_energy - 1e-3 * (energy - step_energy)) || !std::isfinite(a + b))
    return false;
  combine(positions, step, a, b, out);
  out_energy = linearization.energy(out);
  return out_energy < step_energy;
}

// The bordered normal equations of (x, alpha), damped,
//   [H + damping D   B              ] [step      ]     [J_x^T r    ]
//   [B^T             C + damping D_a] [alpha_step] = - [J_alpha^T r],
// H = J_x^T J_x, B = J_x^T J_alpha, C = J_alpha^T J_alpha, solved by the
// Schur complement S = C + damping D_a - B^T (H + damping D)^-1 B on alpha
// (as small as the number of examples) with the current factor.
bool FrameSolver::Impl::weight_step(double damping, const Eigen::VectorXd& solved_gradient,
                                    Eigen::VectorXd& step, Eigen::VectorXd& alpha_step) {
  const Eigen::MatrixXd& gram = linearization.weight_gram();
  const Eigen::Index k = gram.rows();
  Eigen::MatrixXd solved(unknowns, k);  // (H + damping D)^-1 B
  for (Eigen::Index i = 0; i < k; ++i) solved.col(i) = precondition(weights.cross.col(i));
  Eigen::MatrixXd schur = gram - weights.cross.transpose() * solved;
  schur.diagonal() += damping * weight_damping_scale;
  const Eigen::LDLT<Eigen::MatrixXd> factor(schur);
  if (factor.info() != Eigen::Success) return false;
  alpha_step = factor.solve(solved.transpose() * gradient - weights.gradient);
  step = -solved_gradient - solved * alpha_step;
  return step.allFinite() && alpha_step.allFinite();
}

FrameResult FrameSolver::Impl::solve(const ShellQuantities& new_targets,
                                     std::vector<Vec3>& positions, std::vector<double>* alpha,
                                     bool resume) {
  if (alpha && alpha->size() != static_cast<size_t>(model.example_count()))
    throw SolverError(std::to_string(alpha->size()) + " example weights for " +
                      std::to_string(model.example_count()) + " examples");
  linearization.set_targets(alpha ? model.targets(*alpha) : new_targets);
  WeightLinearization* weight_terms = alpha ? &weights : nullptr;
  if (alpha) {
    const Eigen::MatrixXd& gram = linearization.weight_gram();
    const double largest = gram.rows() > 0 ? gram.diagonal().maxCoeff() : 0.0;
    const double floor = 1e-9 * std::max(largest, std::numeric_limits<double>::min());
    weight_damping_scale = gram.diagonal().cwiseMax(floor);
  }

  FrameResult result;
  auto timed_evaluate = [&](const std::vector<Vec3>& x, bool with_linearization) {
    ScopedTimer timer(result.evaluation_seconds);
    if (!with_linearization) return linearization.energy(x);
    assembled = false;
    return linearization.linearize(x, gradient, volume_rows, weight_terms);
  };
  // The matrix is assembled (evaluation time) and then factored.
  auto timed_factorize = [&](double damping) {
    if (!assembled) {
      ScopedTimer timer(result.evaluation_seconds);
      linearization.assemble(cholesky->values());
      assembled = true;
    }
    ScopedTimer timer(result.factorization_seconds);
    return factorize(damping);
  };
  if (unknowns == 0 && alpha == nullptr) {
    result.initial_energy = result.final_energy = linearization.energy(positions);
    result.converged = std::isfinite(result.final_energy);
    result.reason = "every vertex is fixed";
    return result;
  }
  double energy = timed_evaluate(positions, true);
  result.initial_energy = result.final_energy = energy;
  if (!resume) rounded_preconditioner = true;
  if (!std::isfinite(energy)) {
    result.reason = "the starting shape has a collapsed triangle";
    return result;
  }
  save_diagonal();

  std::vector<Vec3> trial = positions, subspace = positions;
  if (!resume) {
    secant_valid = model_was_off = false;
    quasi_newton.clear();
    quasi_newton_steps = 0;
    quasi_newton_over = false;
  }
  double damping = options.initial_damping;
  if (resume && carried_damping > 0)
    damping = carried_damping;
  else if (options.carry_damping && carried_damping > 0)
    damping = std::clamp(carried_damping, kLowestCarriedDamping * options.initial_damping,
                         options.initial_damping);
  double damping_growth = 2;
  const double step_limit = options.step_tolerance * length_scale;
  std::vector<double> trial_alpha = alpha ? *alpha : std::vector<double>();
  Decreases decreases = resume ? kept_decreases : Decreases();
  while (result.iterations < options.max_iterations) {
    ++result.iterations;
    if (alpha == nullptr && quasi_newton_ready()) {
      const QuasiNewtonOutcome outcome =
          quasi_newton_step(positions, energy, trial, step_limit, damping, decreases, result);
      if (outcome == QuasiNewtonOutcome::converged) break;
      if (outcome == QuasiNewtonOutcome::accepted) continue;
    }
    // Reuse the last factorization as a preconditioner while it keeps the
    // conjugate gradients short; refactor when it has gone stale.
    Eigen::VectorXd step, alpha_step;
    // -gradient - (J^T J + damping D) step; unused (zero up to rounding) for
    // a step solved exactly by a fresh factor.
    Eigen::VectorXd residual;
    bool solved = false, exact = false;
    // The first step of a solve refactors: a new frame's start is a new
    // shape (a resumed solve goes on with the factor it had). With alpha
    // unknown every step does (weight_step).
    if (factor_valid && (result.iterations > 1 || resume) && last_cg_iterations <= refactor_after &&
        alpha == nullptr) {
      ScopedTimer timer(result.solve_seconds);
      solved = conjugate_gradients(damping, step, residual, last_cg_iterations);
      result.preconditioned_iterations += last_cg_iterations;
    }
    if (!solved) {
      if (unknowns > 0) ++result.factorizations;
      if (unknowns > 0 && !timed_factorize(damping)) {
        damping = std::max(10 * damping, 1e-12);
        continue;
      }
      ScopedTimer timer(result.solve_seconds);
      last_cg_iterations = 0;
      if (rounded_preconditioner && alpha == nullptr && unknowns > 0) {
        const Eigen::VectorXd first = prepare_preconditioner(-gradient, true);
        solved = conjugate_gradients(damping, step, residual, last_cg_iterations, &first);
        result.preconditioned_iterations += last_cg_iterations;
        // Failing on the matrix it was made from, the rounded factor is
        // what failed: the exact one takes over for the rest of this solve.
        if (!solved) rounded_preconditioner = false;
      }
      // Rounding took the exact factor's place: the same matrix is factored
      // again (in bench_scale's 24-frame runs the rounded factor never
      // failed on its own matrix: 0 exact steps in every row).
      if (!solved && unknowns > 0 && !cholesky->has_exact_factor()) {
        ++result.factorizations;
        if (!timed_factorize(damping)) {
          damping = std::max(10 * damping, 1e-12);
          continue;
        }
      }
      if (!solved) {
        last_cg_iterations = 0;
        exact = true;
        ++result.exact_steps;
        // Exact: the factor is current.
        const Eigen::VectorXd solved_gradient =
            unknowns > 0 ? prepare_preconditioner(-gradient) : Eigen::VectorXd();
        if (alpha == nullptr) {
          step = solved_gradient;
        } else if (!weight_step(damping, -solved_gradient, step, alpha_step)) {
          damping = std::max(10 * damping, 1e-12);
          continue;
        }
      }
    }
    double longest_move = 0;
    for (size_t v = 0; v < positions.size(); ++v) {
      const int u = linearization.unknown_of(v);
      if (u < 0) continue;
      trial[v] = positions[v] + step.segment<3>(u);
      longest_move = std::max(longest_move, step.segment<3>(u).norm());
    }
    // The decrease the Gauss-Newton model predicts, -g.s - s.(J^T J)s / 2.
    // With (J^T J + damping D) s = -g - r that is (-g.s + r.s + damping s.Ds)
    // / 2, which saves a product with J^T J (0.019 s a frame on the
    // armadillo, 2 % of its time). With alpha unknown the step also answers
    // to the weights' coupling, so the product stays.
    double predicted = alpha ? -step.dot(gradient) - 0.5 * step.dot(multiply(step, 0.0))
                             : 0.5 * (-step.dot(gradient) + (exact ? 0.0 : residual.dot(step)) +
                                      damping * step.dot(damping_scale.cwiseProduct(step)));
    if (alpha) {
      double longest_weight_move = 0;
      for (size_t i = 0; i < alpha->size(); ++i) {
        trial_alpha[i] = (*alpha)[i] + alpha_step[i];
        longest_weight_move = std::max(longest_weight_move, std::abs(alpha_step[i]));
      }
      // Moving alpha as far as the step tolerance counts like moving a vertex.
      longest_move =
          std::max(longest_move, longest_weight_move / options.step_tolerance * step_limit);
      linearization.set_targets(model.targets(trial_alpha));
      predicted += -alpha_step.dot(weights.gradient) - step.dot(weights.cross * alpha_step) -
                   0.5 * alpha_step.dot(linearization.weight_gram() * alpha_step);
    }
    double trial_energy = timed_evaluate(trial, false);
    // The decrease the linear model predicts (steps may be inexact).
    const double actual = energy - trial_energy;
    if (!(longest_move > step_limit) && trial_energy <= energy) {
      if (alpha) *alpha = trial_alpha;
      positions = trial;
      energy = trial_energy;
      result.converged = true;
      result.reason = "step below tolerance";
      break;
    }
    double gain = actual / predicted;
    // A rejected step, once the second-order terms are on, is shortened to
    // the minimum of the parabola through the energy at both ends and its
    // slope at the start (a tenth to a half of the step) and taken if that
    // lowers the energy. LM's damping, relative to J^T J's diagonal, starts
    // at 1e-8: it shortens a step only once grown a millionfold, and it
    // stays high for several steps after. Measured on the twisted camel's
    // first frame from the as-rigid-as-possible start (animation.cpp): its
    // fourth step rose and the damping took 7 rejected steps to reach 1e-3
    // (26 iterations, 8 factorizations); shortened, 10 and 2.
    if (!(std::isfinite(trial_energy) && predicted > 0 && gain > 1e-3) && alpha == nullptr &&
        linearization.second_order()) {
      const double gs = -step.dot(gradient);  // the energy's slope along the step, negated
      double a = 0.25;
      if (std::isfinite(trial_energy)) {
        const double c = 2 * (trial_energy - energy + gs);
        if (c > 0) a = std::clamp(gs / c, 0.1, 0.5);
      }
      if (gs > 0) {
        combine(positions, step, a, 0, subspace);
        const double shorter_energy = timed_evaluate(subspace, false);
        if (shorter_energy < energy) {
          const double curvature = 2 * (gs - predicted);  // s.(J^T J)s, from the predicted decrease
          predicted = a * gs - 0.5 * a * a * curvature;
          step *= a;
          trial.swap(subspace);
          trial_energy = shorter_energy;
          gain = (energy - trial_energy) / predicted;
        }
      }
    }
    if (std::isfinite(trial_energy) && predicted > 0 && gain > 1e-3) {
      // A gain far from 1 means the energy curves otherwise along the step
      // than J^T J says: large residuals whose second derivatives
      // Gauss-Newton leaves out, e.g. a compressed shell about to buckle,
      // where the steps creep away from a saddle at a near-constant, tiny
      // decrease. Then move to the minimum of the measured curvatures on the
      // plane of the step and the last move (subspace_step). Failing that,
      // with a gain well above 1, try the step doubled, and again, while that
      // keeps lowering the energy (the weights' step too, when they are
      // unknowns).
      double subspace_energy = 0;
      model_was_off = std::abs(gain - 1) > kSubspaceGain;
      if (alpha == nullptr && options.subspace && model_was_off && [&] {
            ScopedTimer timer(result.evaluation_seconds);
            return subspace_step(positions, energy, step, trial_energy, subspace, subspace_energy);
          }()) {
        trial.swap(subspace);
        trial_energy = subspace_energy;
        ++result.subspace_steps;
      } else if (gain > kDoubleStepGain) {
        std::vector<Vec3> further = trial;
        std::vector<double> further_alpha = trial_alpha;
        double factor = 1;
        for (int k = 0; k < kMaxStepDoublings; ++k) {
          factor *= 2;
          combine(positions, step, factor, 0, further);
          if (alpha) {
            for (size_t i = 0; i < alpha->size(); ++i)
              further_alpha[i] = (*alpha)[i] + factor * alpha_step[i];
            linearization.set_targets(model.targets(further_alpha));
          }
          const double further_energy = timed_evaluate(further, false);
          if (!(further_energy < trial_energy)) break;
          trial.swap(further);
          trial_alpha.swap(further_alpha);
          trial_energy = further_energy;
        }
        // The next linearization is at the accepted weights.
        if (alpha) linearization.set_targets(model.targets(trial_alpha));
      }
      if (alpha) *alpha = trial_alpha;
      const double decrease = energy - trial_energy;
      positions.swap(trial);
      energy = trial_energy;
      if (energy_converged(decrease, energy, decreases, result)) break;
      damping *= std::max(1.0 / 3.0, 1.0 - std::pow(2.0 * gain - 1.0, 3));
      damping = std::max(damping, 1e-15);
      damping_growth = 2;
      if (alpha == nullptr) {
        last_move.resize(unknowns);
        for (size_t v = 0; v < positions.size(); ++v) {
          const int u = linearization.unknown_of(v);
          if (u >= 0) last_move.segment<3>(u) = positions[v] - trial[v];
        }
        gradient_change = -gradient;
      }
      timed_evaluate(positions, true);
      if (alpha == nullptr) {
        gradient_change += gradient;
        secant_valid = true;
        if (options.quasi_newton) quasi_newton.add(last_move, gradient_change);
      }
      save_diagonal();
      trial = positions;
    } else {
      if (!(longest_move > step_limit)) {
        result.converged = true;  // at a minimum up to rounding
        result.reason = "step below tolerance";
        break;
      }
      // Gauss-Newton's model was wrong here: the residuals are large
      // enough that their second derivatives matter. From now on, in every
      // solve of this solver (it serves one pair of keyframes), the
      // stretched edges' are in the matrix; the step is tried again with the
      // new one. Measured on the camel twisted by 90 degrees (9,770
      // vertices, 24 frames): 22.2 iterations and 2.73 factorizations a
      // frame with Gauss-Newton, 6.5 and 1.09 this way, the same errors.
      // With the terms on from the start, the small-residual rows of
      // bench/scale.sh take 0.2 to 0.3 more iterations a frame (tube 10k
      // 2.68 instead of 2.32; elephant 1.64 instead of 1.36).
      if (!linearization.second_order()) {
        linearization.set_second_order(true);
        if (alpha) linearization.set_targets(model.targets(*alpha));
        timed_evaluate(positions, true);
        save_diagonal();
        continue;
      }
      damping *= damping_growth;
      damping_growth *= 2;
      if (damping > 1e20) {
        result.reason = "no step lowers the energy";
        break;
      }
    }
  }
  if (!result.converged && result.reason.empty())
    result.reason = "iteration limit (" + std::to_string(options.max_iterations) + ") reached";
  result.final_energy = energy;
  result.final_damping = carried_damping = damping;
  kept_decreases = decreases;
  return result;
}

bool FrameSolver::Impl::energy_converged(double decrease, double energy, Decreases& decreases,
                                         FrameResult& result) const {
  if (decrease <= options.cost_tolerance * energy || energy <= 1e-30) {
    result.converged = true;
    result.reason = "energy decrease below tolerance";
    return true;
  }
  // Gauss-Newton converges only linearly when the residuals stay large:
  // successive decreases shrink by a rate q < 1, and the energy still to
  // gain is about decrease * q / (1 - q). Taking q as the larger of the
  // last two ratios keeps one lucky step from stopping the solve.
  if (decreases.last > 0 && decreases.before > 0) {
    const double rate = std::max(decrease / decreases.last, decreases.last / decreases.before);
    if (rate < 1 && decrease * rate <= options.remaining_tolerance * (1 - rate) * energy) {
      result.converged = true;
      result.reason = "remaining energy decrease below tolerance";
      return true;
    }
  }
  decreases.before = decreases.last;
  decreases.last = decrease;
  return false;
}

bool FrameSolver::Impl::quasi_newton_ready() const {
  return options.quasi_newton && factor_valid && !quasi_newton_over && !quasi_newton.empty() &&
         quasi_newton_steps < kQuasiNewtonSteps;
}

// Limited-memory BFGS with (J^T J + damping D + U U^T)^-1 of the last
// factorization as its initial matrix, from the pairs of this solve's
// accepted moves (its first, Gauss-Newton, step's included). Measured with
// bench_scale, 24 frames, against Gauss-Newton steps throughout (iterations
// a frame; the fastest ratio of three alternating runs): the twisted camel
// 5.18 instead of 3.86, 2.40 instead of 2.54; the armadillo 2.45, 1.61
// instead of 2.36, 1.77; the finger pair 2.32, 2.20 instead of 2.23, 2.33;
// the 1k tube 2.09, 1.89 instead of 2.09, 2.05; the 10k tube 2.27, 1.42
// instead of 2.23, 1.43; the cactus 1.18, 1.53 instead of 1.18, 1.59; the
// elephant 1.50, 1.99 instead of 1.27, 1.93. The factorizations a frame
// are the same in each, and in the 100k tube's first six frames (3.17
// instead of 3.00 iterations). The squashed spheres, whose paths any change
// of rounding moves: 2.5k the same counts, 10k 73.3 iterations and 10.3
// factorizations a frame instead of 66.6 and 9.4 (ratio 30.1 against 27.0).
FrameSolver::Impl::QuasiNewtonOutcome FrameSolver::Impl::quasi_newton_step(
    std::vector<Vec3>& positions, double& energy, std::vector<Vec3>& trial, double step_limit,
    double& damping, Decreases& decreases, FrameResult& result) {
  Eigen::VectorXd step;
  {
    ScopedTimer timer(result.solve_seconds);
    step = -quasi_newton.apply(gradient, [&](const Eigen::VectorXd& v) {
      return precondition(v, rounded_preconditioner);
    });
  }
  const double slope = gradient.dot(step);  // the energy's along the step
  if (!(slope < 0 && -slope <= kQuasiNewtonReach * energy)) {
    quasi_newton_over = true;
    return QuasiNewtonOutcome::declined;
  }
  // The energy still to gain by the model whose minimum the step is.
  if (-0.5 * slope <= options.remaining_tolerance * energy) {
    result.converged = true;
    result.reason = "energy the quasi-Newton step predicts below tolerance";
    return QuasiNewtonOutcome::converged;
  }
  double longest = 0;
  for (int u = 0; u < unknowns; u += 3) longest = std::max(longest, step.segment<3>(u).norm());
  const Eigen::VectorXd start_gradient = gradient;
  double length = 1;
  for (int k = 0; k < kQuasiNewtonTrials; ++k) {
    combine(positions, step, length, 0, trial);
    double trial_energy;
    {
      ScopedTimer timer(result.evaluation_seconds);
      assembled = false;
      trial_energy = linearization.linearize(trial, gradient, volume_rows);
    }
    const bool short_step = !(length * longest > step_limit);
    if (!(trial_energy <= energy + 1e-4 * length * slope) &&
        !(short_step && trial_energy <= energy)) {
      const double curvature = trial_energy - energy - length * slope;
      const double minimum = std::isfinite(trial_energy) && curvature > 0
                                 ? -0.5 * slope * length * length / curvature
                                 : 0.25 * length;
      length = std::clamp(minimum, 0.1 * length, 0.5 * length);
      continue;
    }
    const double decrease = energy - trial_energy;
    positions.swap(trial);
    trial = positions;
    energy = trial_energy;
    save_diagonal();
    last_move = length * step;
    gradient_change = gradient - start_gradient;
    secant_valid = true;
    quasi_newton.add(last_move, gradient_change);
    ++quasi_newton_steps;
    ++result.quasi_newton_steps;
    // As a Gauss-Newton step whose model was right would, so that the next
    // solve starts from the damping such steps leave.
    damping = std::max(damping / 3, 1e-15);
    if (short_step) {
      result.converged = true;
      result.reason = "step below tolerance";
      return QuasiNewtonOutcome::converged;
    }
    return energy_converged(decrease, energy, decreases, result) ? QuasiNewtonOutcome::converged
                                                                 : QuasiNewtonOutcome::accepted;
  }
  trial = positions;
  {
    ScopedTimer timer(result.evaluation_seconds);
    linearization.linearize(positions, gradient, volume_rows);
  }
  quasi_newton_over = true;
  return QuasiNewtonOutcome::declined;
}

double conjugate_gradient_scale(double flops, double entries) {
  if (!(flops > 0 && entries > 0)) return 1;
  return std::max(1.0, flops / entries / kFlopsPerEntry);
}

bool stopped_while_progressing(const FrameResult& r, int max_iterations) {
  return r.iterations >= max_iterations && r.final_energy < r.initial_energy;
}

void add_solve(FrameResult& total, const FrameResult& r, bool first) {
  if (first) total.initial_energy = r.initial_energy;
  total.iterations += r.iterations;
  total.factorizations += r.factorizations;
  total.factorization_seconds += r.factorization_seconds;
  total.evaluation_seconds += r.evaluation_seconds;
  total.solve_seconds += r.solve_seconds;
  total.preconditioned_iterations += r.preconditioned_iterations;
  total.exact_steps += r.exact_steps;
  total.subspace_steps += r.subspace_steps;
  total.quasi_newton_steps += r.quasi_newton_steps;
  total.final_energy = r.final_energy;
  total.final_damping = r.final_damping;
  total.converged = r.converged;
  total.reason = r.reason;
}

FrameSolver::FrameSolver(const ShellModel& model, const std::vector<bool>& fixed,
                         double length_scale, const SolverOptions& options)
    : model_(model) {
  if (options.backend == SolverBackend::shellmorph)
    impl_ = std::make_unique<Impl>(model, fixed, length_scale, options);
  else
    reference_ = std::make_unique<CeresFrameSolver>(model, fixed, options);
}

FrameSolver::~FrameSolver() = default;

FrameResult FrameSolver::solve(const ShellQuantities& targets, std::vector<Vec3>& positions) {
  return impl_ ? impl_->solve(targets, positions, nullptr) : reference_->solve(targets, positions);
}

FrameResult FrameSolver::resume(const ShellQuantities& targets, std::vector<Vec3>& positions) {
  return impl_ ? impl_->solve(targets, positions, nullptr, true)
               : reference_->solve(targets, positions);
}

double FrameSolver::energy(const ShellQuantities& targets, const std::vector<Vec3>& positions) {
  if (!impl_) return shell_energy(model_, targets, positions).total();
  impl_->linearization.set_targets(targets);
  return impl_->linearization.energy(positions);
}

FrameResult FrameSolver::solve_weights(std::vector<double>& alpha, std::vector<Vec3>& positions) {
  return impl_ ? impl_->solve({}, positions, &alpha) : reference_->solve_weights(alpha, positions);
}

}  // namespace shellmorph
