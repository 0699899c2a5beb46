#include "deformation.h"

#include "animation.h"
#include "errors.h"

#include <algorithm>
#include <cmath>
#include <sstream>

namespace shellmorph {
namespace {

//! A step that does not converge is split in halves, down to this depth.
constexpr int kMaxSubstepDepth = 6;

//! Carries the deformation along s, the handles' share of their way from
//! rest to target: each advance starts from the last solved state with the
//! handles moved on, and splits into halves when a solve does not converge.
class DeformStepper {
 public:
  DeformStepper(const TriangleMesh& rest, const std::vector<const TriangleMesh*>& examples,
                const std::vector<Handle>& handles, const std::vector<bool>& fixed,
                const DeformOptions& options)
      : rest_(rest),
        handles_(handles),
        options_(options),
        model_(rest, examples, options.stiffness),
        solver_(model_, fixed, length_scale(rest), options.solver),
        x_(rest.positions),
        alpha_(options.alpha.empty() ? std::vector<double>(examples.size(), 0.0)
                                     : options.alpha) {}

  const ShellModel& model() const { return model_; }
  const std::vector<Vec3>& positions() const { return x_; }
  const std::vector<double>& alpha() const { return alpha_; }

  //! Solves with the handles at s, from the current state.
  //! \throw SolverError when no finite solution is found
  void advance_to(double s, DeformStep& report, int depth = 0) {
    if (attempt(s, report, depth == kMaxSubstepDepth)) return;
    const double middle = 0.5 * (s_ + s);
    advance_to(middle, report, depth + 1);
    advance_to(s, report, depth + 1);
  }

 private:
  bool attempt(double s, DeformStep& report, bool last_resort) {
    std::vector<Vec3> x = x_;
    for (const Handle& h : handles_)
      x[h.vertex] = (1 - s) * rest_.positions[h.vertex] + s * h.position;
    std::vector<double> alpha = alpha_;
    const FrameResult r = options_.alpha.empty()
                              ? solver_.solve_weights(alpha, x)
                              : solver_.solve(model_.targets(options_.alpha), x);
    FrameResult& total = report.solve;
    if (report.solves == 0) total.initial_energy = r.initial_energy;
    total.iterations += r.iterations;
    total.factorizations += r.factorizations;
    total.factorization_seconds += r.factorization_seconds;
    total.evaluation_seconds += r.evaluation_seconds;
    total.solve_seconds += r.solve_seconds;
    total.preconditioned_iterations += r.preconditioned_iterations;
    total.final_energy = r.final_energy;
    total.converged = r.converged;
    total.reason = r.reason;
    ++report.solves;
    if (!r.converged && !last_resort) return false;
    if (!std::isfinite(r.final_energy)) {
      std::ostringstream out;
      out << "deformation step " << report.step << ": no finite solution with the handles "
          << s * 100 << " % of the way after " << report.solves << " solves: " << r.reason;
      throw SolverError(out.str());
    }
    x_ = std::move(x);
    alpha_ = std::move(alpha);
    s_ = s;
    return true;
  }

  const TriangleMesh& rest_;
  const std::vector<Handle>& handles_;
  const DeformOptions& options_;
  ShellModel model_;
  FrameSolver solver_;
  std::vector<Vec3> x_;
  std::vector<double> alpha_;
  double s_ = 0;
};

std::vector<bool> fixed_vertices(const TriangleMesh& rest, const std::vector<Handle>& handles,
                                 const std::vector<int>& pins) {
  const int n = rest.vertex_count();
  std::vector<bool> fixed(n, false), referenced(n, false);
  for (const Triangle& t : rest.triangles)
    for (int v : t) referenced[v] = true;
  for (int v = 0; v < n; ++v) fixed[v] = !referenced[v];
  for (int v : pins) fixed.at(v) = true;
  for (const Handle& h : handles) {
    if (std::find(pins.begin(), pins.end(), h.vertex) != pins.end())
      throw UsageError("vertex " + std::to_string(h.vertex) +
                       " is both pinned and a handle (expected one or the other)");
    fixed.at(h.vertex) = true;
  }
  return fixed;
}

}  // namespace

Deformation deform(const TriangleMesh& rest, const std::vector<const TriangleMesh*>& examples,
                   const std::vector<Handle>& handles, const std::vector<int>& pins,
                   const DeformOptions& options, const DeformCallback& on_step) {
  if (examples.empty()) throw UsageError("deform needs at least one example");
  if (!options.alpha.empty() && options.alpha.size() != examples.size())
    throw UsageError("--alpha: " + std::to_string(options.alpha.size()) + " weight" +
                     (options.alpha.size() == 1 ? "" : "s") + " for " +
                     std::to_string(examples.size()) + " example" +
                     (examples.size() == 1 ? "" : "s") + " (expected one per example)");
  if (options.steps < 1)
    throw UsageError("--steps: " + std::to_string(options.steps) + " (expected 1 or more)");
  const std::vector<bool> fixed = fixed_vertices(rest, handles, pins);
  if (!options.alpha.empty() && std::find(fixed.begin(), fixed.end(), false) == fixed.end())
    throw UsageError("every vertex is a handle or pinned and --alpha fixes the weights: "
                     "nothing to solve (expected a free vertex or free weights)");

  DeformStepper stepper(rest, examples, handles, fixed, options);
  Deformation result;
  result.frames.push_back(rest.positions);
  result.converged = true;
  for (int k = 1; k <= options.steps; ++k) {
    DeformStep step;
    step.step = k;
    step.s = static_cast<double>(k) / options.steps;
    stepper.advance_to(step.s, step);
    step.alpha = stepper.alpha();
    result.iterations += step.solve.iterations;
    result.converged = result.converged && step.solve.converged;
    result.frames.push_back(stepper.positions());
    result.steps.push_back(step);
    if (on_step) on_step(step, stepper.positions());
  }
  result.alpha = stepper.alpha();
  result.energy =
      shell_energy(stepper.model(), stepper.model().targets(result.alpha), result.frames.back());
  return result;
}

}  // namespace shellmorph
