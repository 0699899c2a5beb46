#include "deformation.h"

#include "animation.h"
#include "errors.h"
#include "rigid.h"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <sstream>

namespace shellmorph {
namespace {

//! A step that does not converge is split in halves, down to this depth.
constexpr int kMaxSubstepDepth = 6;

//! Where the handles are when they have gone the share s of their way: the
//! best-fit rigid motion from their rest positions to their targets (Kabsch,
//! rotation slerped about the blended centroid) plus the share s of what that
//! motion leaves over, so a handle set that turns is not squashed on the way.
//! Fewer than three handles not on one line have no rotation: straight lines.
class HandlePath {
 public:
  HandlePath(const std::vector<Vec3>& rest, const std::vector<Handle>& handles) : rest_(rest) {
    std::vector<Vec3> target = rest;
    std::vector<bool> mask(rest.size(), false);
    for (const Handle& h : handles) {
      rest_center_ += rest[h.vertex] / handles.size();
      target_center_ += h.position / handles.size();
      target[h.vertex] = h.position;
      mask[h.vertex] = true;
    }
    Eigen::Matrix3d spread = Eigen::Matrix3d::Zero();
    for (const Handle& h : handles) {
      const Vec3 d = rest[h.vertex] - rest_center_;
      spread += d * d.transpose();
    }
    const Eigen::Vector3d extent =
        Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(spread).eigenvalues();
    if (handles.size() >= 3 && extent[1] > 1e-12 * extent[2])  // not all on one line
      rotation_ =
          Eigen::Quaterniond(best_fit_rotation(rest, rest_center_, target, target_center_, mask));
  }

  Vec3 at(double s, const Handle& h) const {
    const Vec3 arm = rest_[h.vertex] - rest_center_;
    const Vec3 rigid_end = target_center_ + rotation_ * arm;
    const Vec3 rigid = (1 - s) * rest_center_ + s * target_center_ +
                       Eigen::Quaterniond::Identity().slerp(s, rotation_) * arm;
    return rigid + s * (h.position - rigid_end);
  }

 private:
  const std::vector<Vec3>& rest_;
  Vec3 rest_center_ = Vec3::Zero(), target_center_ = Vec3::Zero();
  Eigen::Quaterniond rotation_ = Eigen::Quaterniond::Identity();
};

//! Carries the deformation along s, the handles' share of their way from
//! rest to target: each advance starts from the last solved state with the
//! handles moved on, and splits into halves when a solve does not converge.
class DeformStepper {
 public:
  DeformStepper(const TriangleMesh& rest, const std::vector<const TriangleMesh*>& examples,
                const std::vector<Handle>& handles, const std::vector<bool>& fixed,
                const DeformOptions& options)
      : rest_(rest),
        examples_(examples),
        fixed_(fixed),
        handles_(handles),
        options_(options),
        model_(rest, examples, options.stiffness),
        solver_(model_, fixed, length_scale(rest), options.solver),
        x_(rest.positions),
        alpha_(options.alpha.empty() ? std::vector<double>(examples.size(), 0.0) : options.alpha) {}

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
    std::vector<double> alpha = alpha_;
    if (s_ == 0) start_from_blend(s, x, alpha);
    for (const Handle& h : handles_) x[h.vertex] = path_.at(s, h);
    const FrameResult r = options_.alpha.empty() ? solver_.solve_weights(alpha, x)
                                                 : solver_.solve(model_.targets(options_.alpha), x);
    add_solve(report.solve, r, report.solves == 0);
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

  //! The first solve from rest starts with alpha fitted to the handles'
  //! displacements by least squares (or the fixed weights), and from the
  //! examples' positions blended, x = rest + sum_i alpha_i (example_i - rest),
  //! when that has the lower energy than the rest shape with only the handles
  //! moved: measured on the sample tube with its free end dragged to the
  //! 90-degree pose, 12278 iterations in 64 substeps from rest, 1 from the
  //! blend.
  void start_from_blend(double s, std::vector<Vec3>& x, std::vector<double>& alpha) const {
    const int k = static_cast<int>(examples_.size());
    const std::vector<Vec3>& rest = rest_.positions;
    if (options_.alpha.empty()) {
      Eigen::MatrixXd normal = Eigen::MatrixXd::Zero(k, k);
      Eigen::VectorXd right = Eigen::VectorXd::Zero(k);
      for (const Handle& h : handles_) {
        const Vec3 moved = path_.at(s, h) - rest[h.vertex];
        for (int i = 0; i < k; ++i) {
          const Vec3 di = examples_[i]->positions[h.vertex] - rest[h.vertex];
          right[i] += di.dot(moved);
          for (int j = 0; j < k; ++j)
            normal(i, j) += di.dot(examples_[j]->positions[h.vertex] - rest[h.vertex]);
        }
      }
      // Examples whose handles do not move get weight 0: a tiny ridge.
      normal.diagonal().array() += 1e-9 * std::max(1e-300, normal.diagonal().maxCoeff());
      const Eigen::VectorXd fit = normal.ldlt().solve(right);
      for (int i = 0; i < k; ++i) alpha[i] = std::isfinite(fit[i]) ? fit[i] : 0.0;
    }
    // Blending positions collapses what turns, so the blend is taken only
    // where it starts lower than the rest shape does (measured: a box pulled
    // and bent at once lands in a worse minimum from the blend).
    std::vector<Vec3> blend = x;
    for (size_t v = 0; v < x.size(); ++v) {
      if (fixed_[v]) continue;
      blend[v] = rest[v];
      for (int i = 0; i < k; ++i) blend[v] += alpha[i] * (examples_[i]->positions[v] - rest[v]);
    }
    for (const Handle& h : handles_) blend[h.vertex] = x[h.vertex] = path_.at(s, h);
    const ShellQuantities targets = model_.targets(alpha);
    const double from_blend = shell_energy(model_, targets, blend).total();
    const double from_rest = shell_energy(model_, targets, x).total();
    if (from_blend < from_rest || !std::isfinite(from_rest)) x.swap(blend);
  }

  const TriangleMesh& rest_;
  const std::vector<const TriangleMesh*>& examples_;
  const std::vector<bool>& fixed_;
  const std::vector<Handle>& handles_;
  const HandlePath path_{rest_.positions, handles_};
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
    throw UsageError(
        "every vertex is a handle or pinned and --alpha fixes the weights: "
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
