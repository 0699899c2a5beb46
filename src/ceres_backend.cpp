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

  Impl(const ShellModel& m, const std::vector<bool>& f, const SolverOptions& o)
      : model(m), fixed(f), options(o), targets(m.rest()) {
    const ShellTopology& topology = model.topology();
    coordinates.assign(3 * topology.vertex_count, 0.0);
    auto vertex = [&](int v) { return &coordinates[3 * v]; };
    for (int v = 0; v < topology.vertex_count; ++v) problem.AddParameterBlock(vertex(v), 3);
    make_cost_blocks(
        model, targets,
        [&](ceres::CostFunction* cost, const std::vector<int>& vertices, BlockKind kind) {
          std::vector<double*> blocks;
          for (int v : vertices) blocks.push_back(vertex(v));
          const ceres::ResidualBlockId id = problem.AddResidualBlock(cost, nullptr, blocks);
          if (kind != BlockKind::volume) local_blocks.push_back(id);
        });
    for (int v = 0; v < topology.vertex_count; ++v)
      if (fixed[v]) problem.SetParameterBlockConstant(vertex(v));
  }

  ceres::Solver::Options solver_options() const {
    ceres::Solver::Options o;
    o.minimizer_type = ceres::TRUST_REGION;
    o.trust_region_strategy_type = ceres::LEVENBERG_MARQUARDT;
    o.num_threads = options.threads > 0 ? options.threads : hardware_threads();
    if (options.backend == SolverBackend::ceres_cgnr) {
      o.linear_solver_type = ceres::CGNR;
      o.preconditioner_type = ceres::SUBSET;
      o.residual_blocks_for_subset_preconditioner =
          std::unordered_set<ceres::ResidualBlockId>(local_blocks.begin(), local_blocks.end());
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
  Impl& s = *impl_;
  copy_in_place(targets, s.targets);
  for (size_t v = 0; v < positions.size(); ++v)
    for (int d = 0; d < 3; ++d) s.coordinates[3 * v + d] = positions[v][d];

  const ceres::Solver::Options options = s.solver_options();
  std::string why;
  if (!options.IsValid(&why)) throw SolverError("invalid Ceres options: " + why);
  ceres::Solver::Summary summary;
  ceres::Solve(options, &s.problem, &summary);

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
