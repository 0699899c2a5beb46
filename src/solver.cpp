#include "solver.h"

#include "cost_functions.h"
#include "errors.h"

#include <cholmod.h>
#include <Eigen/Cholesky>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <sstream>

namespace shellmorph {
namespace {

//! One pair of a block's vertices whose 3x3 block of J^T J it touches;
//! `row` is the slot with the lower unknown number.
struct SlotPair {
  int row, col;
  int rank;  //!< position of the row block within the column block
};

//! An edge or wedge block with its place in the sparsity pattern.
struct LocalBlock {
  std::unique_ptr<ceres::CostFunction> cost;
  int size = 0;                   //!< vertices: 2 (edge) or 4 (wedge)
  std::array<int, 4> vertices{};  //!< mesh vertex numbers
  std::array<int, 4> unknown{};   //!< block column of each vertex, -1 when fixed
  std::array<SlotPair, 10> pairs{};
  int pair_count = 0;
};

//! A volume block: touches every vertex of its component.
struct VolumeBlock {
  std::unique_ptr<ceres::CostFunction> cost;
  std::vector<int> vertices;
  std::vector<double> jacobian;  //!< 3 per vertex
};

const double kInfinity = std::numeric_limits<double>::infinity();

//! Conjugate-gradient iterations of a step after which the next step
//! refactors instead of reusing the factor.
constexpr int kRefactorAfter = 6;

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

}  // namespace

struct FrameSolver::Impl {
  Impl(const ShellModel& m, const std::vector<bool>& fixed, double scale, const SolverOptions& o);
  ~Impl();

  double evaluate(const std::vector<Vec3>& x, bool linearize);
  void add_to_hessian(const LocalBlock& block, const double* jacobian);
  void build_pattern();
  bool factorize(double damping);
  Eigen::MatrixXd factor_solve(const Eigen::MatrixXd& rhs);
  void prepare_preconditioner();
  Eigen::VectorXd precondition(const Eigen::VectorXd& r);
  Eigen::VectorXd multiply(const Eigen::VectorXd& p, double damping);
  bool conjugate_gradients(double damping, Eigen::VectorXd& step, int& iterations);
  FrameResult solve(const ShellQuantities& targets, std::vector<Vec3>& positions);

  const ShellModel& model;
  SolverOptions options;
  double length_scale;
  std::vector<int> unknown_of;  //!< vertex -> block column, -1 when fixed
  int unknowns = 0;             //!< 3 x free vertices
  ShellQuantities targets;      //!< what the cost blocks read
  std::vector<LocalBlock> local;
  std::vector<VolumeBlock> volumes;

  cholmod_common common;
  cholmod_sparse* hessian = nullptr;  //!< upper triangle of the local J^T J
  cholmod_factor* factor = nullptr;
  std::vector<int> diagonal;  //!< index of each diagonal entry in hessian->x
  std::vector<double> undamped_diagonal;
  Eigen::VectorXd damping_scale;  //!< D: the floored diagonal of J^T J
  //! The factor holds J^T J + damping D of some earlier linearization: good
  //! enough to precondition the current one.
  bool factor_valid = false;
  int last_cg_iterations = 0;                //!< of the previous step, to decide refactoring
  Eigen::MatrixXd preconditioner_rows;       //!< U when the factor was made
  Eigen::MatrixXd factor_solved_rows;        //!< F^-1 U, for the preconditioner
  Eigen::LDLT<Eigen::MatrixXd> capacitance;  //!< I + U^T F^-1 U
  Eigen::VectorXd gradient;                  //!< J^T r
  Eigen::MatrixXd volume_rows;               //!< one column of J^T per volume block
};

FrameSolver::Impl::Impl(const ShellModel& m, const std::vector<bool>& fixed, double scale,
                        const SolverOptions& o)
    : model(m), options(o), length_scale(scale), targets(m.rest()) {
  if (!(options.max_iterations > 0) || !(options.step_tolerance > 0) ||
      !(options.cost_tolerance >= 0) || !(options.initial_damping > 0) || !(scale > 0))
    throw SolverError(
        "invalid solver options (expected positive iteration limit, tolerances, "
        "damping and length scale)");
  const ShellTopology& topology = model.topology();
  unknown_of.assign(topology.vertex_count, -1);
  int free_vertices = 0;
  for (int v = 0; v < topology.vertex_count; ++v)
    if (!fixed.at(v)) unknown_of[v] = free_vertices++;
  unknowns = 3 * free_vertices;

  const ShellWeights& w = model.weights();
  for (size_t e = 0; e < topology.edges.size(); ++e) {
    LocalBlock block;
    block.cost.reset(EdgeLengthCost::Create(w.stretch[e], &targets.lengths[e]));
    block.size = 2;
    block.vertices = {topology.edges[e].i, topology.edges[e].j, -1, -1};
    local.push_back(std::move(block));
  }
  for (size_t i = 0; i < topology.wedges.size(); ++i) {
    const Wedge& wedge = topology.wedges[i];
    LocalBlock block;
    block.cost.reset(DihedralAngleCost::Create(w.bend[i], &targets.angles[i]));
    block.size = 4;
    block.vertices = {wedge.i, wedge.j, wedge.k, wedge.l};
    local.push_back(std::move(block));
  }
  for (size_t c = 0; c < topology.closed_components.size(); ++c) {
    VolumeBlock block;
    block.vertices = component_vertices(topology.closed_components[c]);
    block.cost.reset(VolumeCost::Create(topology.closed_components[c], block.vertices, w.volume[c],
                                        &targets.volumes[c]));
    block.jacobian.resize(3 * block.vertices.size());
    volumes.push_back(std::move(block));
  }
  for (LocalBlock& block : local)
    for (int s = 0; s < block.size; ++s) block.unknown[s] = unknown_of[block.vertices[s]];

  cholmod_start(&common);
  common.print = 0;
  common.quick_return_if_not_posdef = 1;
  // METIS nested dissection: measured 13 % faster factorizations than
  // CHOLMOD's default (AMD) on a 10k-vertex tube.
  common.nmethods = 1;
  common.method[0].ordering = CHOLMOD_METIS;
  gradient.resize(unknowns);
  volume_rows.resize(unknowns, static_cast<Eigen::Index>(volumes.size()));
  if (unknowns > 0) build_pattern();
}

FrameSolver::Impl::~Impl() {
  if (factor) cholmod_free_factor(&factor, &common);
  if (hessian) cholmod_free_sparse(&hessian, &common);
  cholmod_finish(&common);
}

// The pattern holds, for each block column b, the 3x3 blocks of the rows
// a <= b that share an edge or wedge with b: the upper triangle of J^T J.
void FrameSolver::Impl::build_pattern() {
  const int columns = unknowns / 3;
  std::vector<std::vector<int>> rows_of(columns);
  for (int b = 0; b < columns; ++b) rows_of[b].push_back(b);
  for (const LocalBlock& block : local)
    for (int p = 0; p < block.size; ++p)
      for (int q = 0; q < block.size; ++q)
        if (block.unknown[p] >= 0 && block.unknown[q] > block.unknown[p])
          rows_of[block.unknown[q]].push_back(block.unknown[p]);
  size_t entries = 0;
  for (auto& rows : rows_of) {
    std::sort(rows.begin(), rows.end());
    rows.erase(std::unique(rows.begin(), rows.end()), rows.end());
    entries += 9 * (rows.size() - 1) + 6;
  }
  hessian = cholmod_allocate_sparse(unknowns, unknowns, entries, 1, 1, 1, CHOLMOD_REAL, &common);
  if (hessian == nullptr)
    throw SolverError("cannot allocate the normal equations (" + std::to_string(entries) +
                      " entries)");
  int* column_start = static_cast<int*>(hessian->p);
  int* row_index = static_cast<int*>(hessian->i);
  diagonal.resize(unknowns);
  int next = 0;
  for (int b = 0; b < columns; ++b) {
    for (int c = 0; c < 3; ++c) {
      column_start[3 * b + c] = next;
      for (int a : rows_of[b]) {
        const int last_row = a == b ? c : 2;  // upper triangle of the diagonal block
        for (int r = 0; r <= last_row; ++r) row_index[next++] = 3 * a + r;
      }
      diagonal[3 * b + c] = next - 1;
    }
  }
  column_start[unknowns] = next;
  std::fill_n(static_cast<double*>(hessian->x), next, 0.0);

  for (LocalBlock& block : local) {
    block.pair_count = 0;
    for (int p = 0; p < block.size; ++p) {
      for (int q = 0; q < block.size; ++q) {
        const int a = block.unknown[p], b = block.unknown[q];
        if (a < 0 || b < 0 || a > b || (a == b && p > q)) continue;
        const auto& rows = rows_of[b];
        const int rank =
            static_cast<int>(std::lower_bound(rows.begin(), rows.end(), a) - rows.begin());
        block.pairs[block.pair_count++] = {p, q, rank};
      }
    }
  }
  factor = cholmod_analyze(hessian, &common);
  if (factor == nullptr || common.status < CHOLMOD_OK)
    throw SolverError("CHOLMOD could not analyze the normal equations (status " +
                      std::to_string(common.status) + ")");
}

void FrameSolver::Impl::add_to_hessian(const LocalBlock& block, const double* jacobian) {
  const int* column_start = static_cast<const int*>(hessian->p);
  double* values = static_cast<double*>(hessian->x);
  for (int n = 0; n < block.pair_count; ++n) {
    const SlotPair& pair = block.pairs[n];
    const double* jr = jacobian + 3 * pair.row;
    const double* jc = jacobian + 3 * pair.col;
    const int b = block.unknown[pair.col];
    const bool on_diagonal = block.unknown[pair.row] == b;
    for (int c = 0; c < 3; ++c) {
      double* column = values + column_start[3 * b + c] + 3 * pair.rank;
      const int last_row = on_diagonal ? c : 2;
      for (int r = 0; r <= last_row; ++r) column[r] += jr[r] * jc[c];
    }
  }
}

// Energy at x; with `linearize`, also the gradient, the local J^T J (into
// the pattern) and the volume rows. Infinity when a block cannot be
// evaluated (a collapsed triangle).
double FrameSolver::Impl::evaluate(const std::vector<Vec3>& x, bool linearize) {
  if (linearize) {
    if (hessian)
      std::fill_n(static_cast<double*>(hessian->x), static_cast<int*>(hessian->p)[unknowns], 0.0);
    gradient.setZero();
    volume_rows.setZero();
  }
  double energy = 0;
  double jacobian[12];
  double* jacobians[4];
  const double* parameters[4];
  for (const LocalBlock& block : local) {
    for (int s = 0; s < block.size; ++s) {
      parameters[s] = x[block.vertices[s]].data();
      jacobians[s] = block.unknown[s] >= 0 ? jacobian + 3 * s : nullptr;
    }
    double r = 0;
    if (!block.cost->Evaluate(parameters, &r, linearize ? jacobians : nullptr)) return kInfinity;
    energy += 0.5 * r * r;
    if (!linearize) continue;
    for (int s = 0; s < block.size; ++s)
      if (block.unknown[s] >= 0)
        for (int d = 0; d < 3; ++d) gradient[3 * block.unknown[s] + d] += r * jacobian[3 * s + d];
    add_to_hessian(block, jacobian);
  }
  std::vector<const double*> volume_parameters;
  std::vector<double*> volume_jacobians;
  for (size_t c = 0; c < volumes.size(); ++c) {
    VolumeBlock& block = volumes[c];
    volume_parameters.resize(block.vertices.size());
    volume_jacobians.resize(block.vertices.size());
    for (size_t s = 0; s < block.vertices.size(); ++s) {
      volume_parameters[s] = x[block.vertices[s]].data();
      volume_jacobians[s] = unknown_of[block.vertices[s]] >= 0 ? &block.jacobian[3 * s] : nullptr;
    }
    double r = 0;
    if (!block.cost->Evaluate(volume_parameters.data(), &r,
                              linearize ? volume_jacobians.data() : nullptr))
      return kInfinity;
    energy += 0.5 * r * r;
    if (!linearize) continue;
    for (size_t s = 0; s < block.vertices.size(); ++s) {
      const int u = unknown_of[block.vertices[s]];
      if (u < 0) continue;
      for (int d = 0; d < 3; ++d) {
        volume_rows(3 * u + d, c) = block.jacobian[3 * s + d];
        gradient[3 * u + d] += r * block.jacobian[3 * s + d];
      }
    }
  }
  return std::isfinite(energy) ? energy : kInfinity;
}

// Factors J^T J + damping D, D the diagonal of J^T J floored (Marquardt's
// scaling, floored so that directions J does not see, rigid motions without
// pins, stay well posed). The matrix keeps the undamped values afterwards.
bool FrameSolver::Impl::factorize(double damping) {
  double* values = static_cast<double*>(hessian->x);
  for (int i = 0; i < unknowns; ++i)
    values[diagonal[i]] = undamped_diagonal[i] + damping * damping_scale[i];
  cholmod_factorize(hessian, factor, &common);
  for (int i = 0; i < unknowns; ++i) values[diagonal[i]] = undamped_diagonal[i];
  factor_valid = common.status == CHOLMOD_OK;
  return factor_valid;
}

// F^-1 rhs for the current factor F, column by column.
Eigen::MatrixXd FrameSolver::Impl::factor_solve(const Eigen::MatrixXd& rhs) {
  cholmod_dense* b = cholmod_allocate_dense(unknowns, rhs.cols(), unknowns, CHOLMOD_REAL, &common);
  Eigen::Map<Eigen::MatrixXd>(static_cast<double*>(b->x), unknowns, rhs.cols()) = rhs;
  cholmod_dense* x = cholmod_solve(CHOLMOD_A, factor, b, &common);
  cholmod_free_dense(&b, &common);
  if (x == nullptr) throw SolverError("CHOLMOD could not solve the normal equations");
  Eigen::MatrixXd result =
      Eigen::Map<const Eigen::MatrixXd>(static_cast<const double*>(x->x), unknowns, rhs.cols());
  cholmod_free_dense(&x, &common);
  return result;
}

// The preconditioner is (F + U U^T)^-1 with the volume rows U of the same
// linearization as the factor F, applied by Woodbury:
// F^-1 r - Z (I + U^T Z)^-1 U^T F^-1 r, Z = F^-1 U. Right after a factorization
// it is the exact inverse of the damped normal equations.
void FrameSolver::Impl::prepare_preconditioner() {
  const Eigen::Index k = volume_rows.cols();
  if (k == 0) return;
  preconditioner_rows = volume_rows;
  factor_solved_rows = factor_solve(volume_rows);
  capacitance.compute(Eigen::MatrixXd::Identity(k, k) +
                      volume_rows.transpose() * factor_solved_rows);
}

Eigen::VectorXd FrameSolver::Impl::precondition(const Eigen::VectorXd& r) {
  Eigen::VectorXd y = factor_solve(r);
  if (volume_rows.cols() > 0)
    y -= factor_solved_rows * capacitance.solve(preconditioner_rows.transpose() * y);
  return y;
}

// (J^T J + damping D) p, with J^T J = the local part + U U^T.
Eigen::VectorXd FrameSolver::Impl::multiply(const Eigen::VectorXd& p, double damping) {
  Eigen::VectorXd y = damping * damping_scale.cwiseProduct(p);
  cholmod_dense in{}, out{};
  for (cholmod_dense* d : {&in, &out}) {
    d->nrow = d->nzmax = d->d = unknowns;
    d->ncol = 1;
    d->xtype = CHOLMOD_REAL;
    d->dtype = CHOLMOD_DOUBLE;
  }
  in.x = const_cast<double*>(p.data());
  out.x = y.data();
  double alpha[2] = {1, 0}, beta[2] = {1, 0};
  cholmod_sdmult(hessian, 0, alpha, beta, &in, &out, &common);
  if (volume_rows.cols() > 0) y += volume_rows * (volume_rows.transpose() * p);
  return y;
}

// Solves (J^T J + damping D) step = -gradient by conjugate gradients
// preconditioned with the (possibly stale) factor; false when it needs more
// than kMaxConjugateGradients iterations, a sign that the factor is too old.
bool FrameSolver::Impl::conjugate_gradients(double damping, Eigen::VectorXd& step,
                                            int& iterations) {
  // Inexact Newton: a residual of 1 % of the gradient keeps the outer
  // iteration count while costing a few triangular solves (measured on a
  // 10k-vertex tube: 1e-3 needs twice the factorizations for 0.2 fewer steps).
  constexpr int kMaxConjugateGradients = 12;
  constexpr double kRelativeResidual = 1e-2;
  const Eigen::VectorXd b = -gradient;
  const double limit = kRelativeResidual * b.norm();
  step = Eigen::VectorXd::Zero(unknowns);
  Eigen::VectorXd r = b, z = precondition(r), p = z;
  double rz = r.dot(z);
  for (iterations = 1; iterations <= kMaxConjugateGradients; ++iterations) {
    const Eigen::VectorXd q = multiply(p, damping);
    const double alpha = rz / p.dot(q);
    step += alpha * p;
    r -= alpha * q;
    if (!(r.norm() > limit)) return std::isfinite(alpha);
    z = precondition(r);
    const double rz_next = r.dot(z);
    p = z + (rz_next / rz) * p;
    rz = rz_next;
  }
  return false;
}

FrameResult FrameSolver::Impl::solve(const ShellQuantities& new_targets,
                                     std::vector<Vec3>& positions) {
  // The cost blocks point into `targets`: copy in place, never reallocate.
  std::copy(new_targets.lengths.begin(), new_targets.lengths.end(), targets.lengths.begin());
  std::copy(new_targets.angles.begin(), new_targets.angles.end(), targets.angles.begin());
  std::copy(new_targets.volumes.begin(), new_targets.volumes.end(), targets.volumes.begin());

  FrameResult result;
  auto timed_evaluate = [&](const std::vector<Vec3>& x, bool linearize) {
    ScopedTimer timer(result.evaluation_seconds);
    return evaluate(x, linearize);
  };
  auto timed_factorize = [&](double damping) {
    ScopedTimer timer(result.factorization_seconds);
    return factorize(damping);
  };
  double energy = timed_evaluate(positions, true);
  result.initial_energy = result.final_energy = energy;
  if (!std::isfinite(energy)) {
    result.reason = "the starting shape has a collapsed triangle";
    return result;
  }
  if (unknowns == 0) {
    result.converged = true;
    result.reason = "every vertex is fixed";
    return result;
  }
  undamped_diagonal.resize(unknowns);
  damping_scale.resize(unknowns);
  auto save_diagonal = [&] {
    const double* values = static_cast<const double*>(hessian->x);
    for (int i = 0; i < unknowns; ++i) undamped_diagonal[i] = values[diagonal[i]];
    const double largest = *std::max_element(undamped_diagonal.begin(), undamped_diagonal.end());
    const double floor = 1e-9 * std::max(largest, std::numeric_limits<double>::min());
    for (int i = 0; i < unknowns; ++i) damping_scale[i] = std::max(undamped_diagonal[i], floor);
  };
  save_diagonal();

  std::vector<Vec3> trial = positions;
  double damping = options.initial_damping;
  double damping_growth = 2;
  const double step_limit = options.step_tolerance * length_scale;
  while (result.iterations < options.max_iterations) {
    ++result.iterations;
    // Reuse the last factorization as a preconditioner while it keeps the
    // conjugate gradients short; refactor when it has gone stale.
    Eigen::VectorXd step;
    bool solved = false;
    // The first step of a solve refactors: a new frame's start is a new shape.
    if (factor_valid && result.iterations > 1 && last_cg_iterations <= kRefactorAfter) {
      ScopedTimer timer(result.solve_seconds);
      solved = conjugate_gradients(damping, step, last_cg_iterations);
      result.preconditioned_iterations += last_cg_iterations;
    }
    if (!solved) {
      ++result.factorizations;
      if (!timed_factorize(damping)) {
        damping = std::max(10 * damping, 1e-12);
        continue;
      }
      ScopedTimer timer(result.solve_seconds);
      prepare_preconditioner();
      step = precondition(-gradient);  // exact: the factor is current
      last_cg_iterations = 0;
    }
    double longest_move = 0;
    for (size_t v = 0; v < positions.size(); ++v) {
      const int u = unknown_of[v];
      if (u < 0) continue;
      trial[v] = positions[v] + step.segment<3>(3 * u);
      longest_move = std::max(longest_move, step.segment<3>(3 * u).norm());
    }
    const double trial_energy = timed_evaluate(trial, false);
    // The decrease the linear model predicts (steps may be inexact).
    const double predicted = -step.dot(gradient) - 0.5 * step.dot(multiply(step, 0.0));
    const double actual = energy - trial_energy;
    if (!(longest_move > step_limit) && trial_energy <= energy) {
      positions = trial;
      energy = trial_energy;
      result.converged = true;
      result.reason = "step below tolerance";
      break;
    }
    const double gain = actual / predicted;
    if (std::isfinite(trial_energy) && predicted > 0 && gain > 1e-3) {
      positions.swap(trial);
      energy = trial_energy;
      if (actual <= options.cost_tolerance * energy || energy <= 1e-30) {
        result.converged = true;
        result.reason = "energy decrease below tolerance";
        break;
      }
      damping *= std::max(1.0 / 3.0, 1.0 - std::pow(2.0 * gain - 1.0, 3));
      damping = std::max(damping, 1e-15);
      damping_growth = 2;
      timed_evaluate(positions, true);
      save_diagonal();
      trial = positions;
    } else {
      if (!(longest_move > step_limit)) {
        result.converged = true;  // at a minimum up to rounding
        result.reason = "step below tolerance";
        break;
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
  return result;
}

FrameSolver::FrameSolver(const ShellModel& model, const std::vector<bool>& fixed,
                         double length_scale, const SolverOptions& options)
    : impl_(std::make_unique<Impl>(model, fixed, length_scale, options)) {}

FrameSolver::~FrameSolver() = default;

FrameResult FrameSolver::solve(const ShellQuantities& targets, std::vector<Vec3>& positions) {
  return impl_->solve(targets, positions);
}

}  // namespace shellmorph
