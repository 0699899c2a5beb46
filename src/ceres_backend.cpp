#include "ceres_backend.h"

#include "cost_functions.h"
#include "errors.h"
#include "parallel.h"

#include <ceres/problem.h>
#include <ceres/solver.h>

#include <algorithm>
#include <unordered_set>

namespace shellmorph {

struct CeresFrameSolver::Impl {
  const ShellModel& model;
  std::vector<bool> fixed;
  SolverOptions options;
  ShellQuantities targets;          //!< what the cost blocks read
  std::vector<double> coordinates;  //!< the parameter blocks, 3 per vertex
  ceres::Problem problem;
  std::vector<ceres::ResidualBlockId> local_blocks;

  //! With alpha unknown: the same over the blocks of make_example_weight_blocks.
  std::unique_ptr<ceres::Problem> weight_problem;
  std::vector<ceres::ResidualBlockId> weight_local_blocks;
  std::vector<double> alpha;  //!< the weight problem's alpha block

  Impl(const ShellModel& m, const std::vector<bool>& f, const SolverOptions& o)
      : model(m), fixed(f), options(o), targets(m.rest()) {
    coordinates.assign(3 * model.topology().vertex_count, 0.0);
    add_blocks(problem, local_blocks, nullptr);
  }

  double* vertex(int v) { return &coordinates[3 * v]; }

  //! The vertices' parameter blocks and every residual block into `p`; the
  //! blocks read `targets`, or take alpha as their last parameter block.
  void add_blocks(ceres::Problem& p, std::vector<ceres::ResidualBlockId>& local, double* weights) {
    const int n = model.topology().vertex_count;
    for (int v = 0; v < n; ++v) p.AddParameterBlock(vertex(v), 3);
    auto add = [&](ceres::CostFunction* cost, const std::vector<int>& vertices, BlockKind kind) {
      std::vector<double*> blocks;
      for (int v : vertices) blocks.push_back(vertex(v));
      if (weights) blocks.push_back(weights);
      const ceres::ResidualBlockId id = p.AddResidualBlock(cost, nullptr, blocks);
      if (kind != BlockKind::volume) local.push_back(id);
    };
    if (weights)
      make_example_weight_blocks(model, add);
    else
      make_cost_blocks(model, targets, add);
    for (int v = 0; v < n; ++v)
      if (fixed[v]) p.SetParameterBlockConstant(vertex(v));
  }

  FrameResult run(ceres::Problem& p, const std::vector<ceres::ResidualBlockId>& local,
                  std::vector<Vec3>& positions);

  ceres::Solver::Options solver_options(const std::vector<ceres::ResidualBlockId>& local) const {
    ceres::Solver::Options o;
    o.minimizer_type = ceres::TRUST_REGION;
    o.trust_region_strategy_type = ceres::LEVENBERG_MARQUARDT;
    o.num_threads = threads_for(options.threads);
    if (options.backend == SolverBackend::ceres_cgnr) {
      o.linear_solver_type = ceres::CGNR;
      o.preconditioner_type = ceres::SUBSET;
      o.residual_blocks_for_subset_preconditioner =
          std::unordered_set<ceres::ResidualBlockId>(local.begin(), local.end());
    } else {
      o.linear_solver_type = ceres::SPARSE_NORMAL_CHOLESKY;
    }
    return o;
  }
};

CeresFrameSolver::CeresFrameSolver(const ShellModel& model, const std::vector<bool>& fixed,
                                   const SolverOptions& options)
    : impl_(std::make_unique<Impl>(model, fixed, options)) {}

CeresFrameSolver::~CeresFrameSolver() = default;

FrameResult CeresFrameSolver::solve(const ShellQuantities& targets, std::vector<Vec3>& positions) {
  copy_in_place(targets, impl_->targets);
  return impl_->run(impl_->problem, impl_->local_blocks, positions);
}

FrameResult CeresFrameSolver::solve_weights(std::vector<double>& alpha,
                                            std::vector<Vec3>& positions) {
  Impl& s = *impl_;
  if (alpha.size() != static_cast<size_t>(s.model.example_count()))
    throw SolverError(std::to_string(alpha.size()) + " example weights for " +
                      std::to_string(s.model.example_count()) + " examples");
  if (!s.weight_problem) {
    s.alpha.assign(alpha.size(), 0.0);
    s.weight_problem = std::make_unique<ceres::Problem>();
    s.add_blocks(*s.weight_problem, s.weight_local_blocks, s.alpha.data());
  }
  s.alpha = alpha;
  const FrameResult result = s.run(*s.weight_problem, s.weight_local_blocks, positions);
  if (std::isfinite(result.final_energy)) alpha = s.alpha;
  return result;
}

FrameResult CeresFrameSolver::Impl::run(ceres::Problem& p,
                                        const std::vector<ceres::ResidualBlockId>& local,
                                        std::vector<Vec3>& positions) {
  Impl& s = *this;
  for (size_t v = 0; v < positions.size(); ++v)
    for (int d = 0; d < 3; ++d) s.coordinates[3 * v + d] = positions[v][d];

  const ceres::Solver::Options options = s.solver_options(local);
  std::string why;
  if (!options.IsValid(&why)) throw SolverError("invalid Ceres options: " + why);
  ceres::Solver::Summary summary;
  ceres::Solve(options, &p, &summary);
  FrameResult result;
  result.iterations = static_cast<int>(summary.iterations.size()) - 1;
  result.factorizations = summary.num_linear_solves;
  result.factorization_seconds = summary.linear_solver_time_in_seconds;
  result.evaluation_seconds =
      summary.residual_evaluation_time_in_seconds + summary.jacobian_evaluation_time_in_seconds;
  result.initial_energy = summary.initial_cost;
  result.final_energy =
      summary.IsSolutionUsable() ? summary.final_cost : std::numeric_limits<double>::infinity();
  result.converged = summary.termination_type == ceres::CONVERGENCE;
  result.reason = summary.message;
  if (summary.IsSolutionUsable())
    for (size_t v = 0; v < positions.size(); ++v)
      for (int d = 0; d < 3; ++d) positions[v][d] = s.coordinates[3 * v + d];
  return result;
}

}  // namespace shellmorph
