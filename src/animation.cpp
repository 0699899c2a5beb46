#include "animation.h"

#include "errors.h"
#include "rigid.h"

#include <Eigen/Geometry>

#include <algorithm>
#include <chrono>
#include <sstream>

namespace shellmorph {

double length_scale(const TriangleMesh& mesh) {
  Eigen::AlignedBox3d box;
  for (const Vec3& p : mesh.positions) box.extend(p);
  return box.isEmpty() ? 0.0 : box.diagonal().norm();
}

namespace {

std::vector<Vec3> blend(const std::vector<Vec3>& a, const std::vector<Vec3>& b, double t) {
  std::vector<Vec3> x(a.size());
  for (size_t v = 0; v < x.size(); ++v) x[v] = (1 - t) * a[v] + t * b[v];
  return x;
}

//! Vertices the solver does not move: pins, and vertices on no triangle
//! (they carry no energy); both follow the keyframes linearly.
//! Plain pins and the vertices of every rigid group, sorted and unique.
std::vector<int> all_pins(const std::vector<int>& pins, const InterpolationOptions& options) {
  std::vector<int> all = pins;
  for (const auto& group : options.rigid_pin_groups)
    all.insert(all.end(), group.begin(), group.end());
  std::sort(all.begin(), all.end());
  all.erase(std::unique(all.begin(), all.end()), all.end());
  return all;
}

std::vector<bool> fixed_vertices(const ShellTopology& topology, const std::vector<int>& pins) {
  std::vector<bool> fixed(topology.vertex_count, false);
  for (int v : pins) fixed.at(v) = true;
  for (int v = 0; v < topology.vertex_count; ++v)
    if (!topology.referenced[v]) fixed[v] = true;
  return fixed;
}

//! Carries the solution along t: each advance starts from the last solved
//! states (extrapolated along their motion) and, when a step does not
//! converge, splits it in halves, down to kMaxSubstepDepth levels.
class Stepper {
 public:
  Stepper(const TriangleMesh& source, const TriangleMesh& target, const std::vector<int>& pins,
          const InterpolationOptions& options)
      : source_(source),
        target_(target),
        options_(options),
        model_(source, {&target}, options.stiffness),
        fixed_(fixed_vertices(model_.topology(), all_pins(pins, options))),
        placement_(source.positions, target.positions, model_.topology().referenced,
                   all_pins(pins, options)),
        pin_paths_(source.positions, target.positions, options.rigid_pin_groups,
                   options.rigid_pin_group_names),
        solver_(model_, fixed_, length_scale(source), options.solver) {
    history_.push_back({0.0, source.positions});
  }

  const ShellModel& model() const { return model_; }
  const std::vector<Vec3>& positions() const { return history_.back().x; }

  //! Solves at t, from the current state, substepping if needed.
  //! \throw SolverError when no finite solution is found
  void advance_to(double t, FrameReport& report, int depth = 0) {
    const bool last_resort = depth == kMaxSubstepDepth;
    if (attempt(t, report, last_resort)) return;
    const double middle = 0.5 * (history_.back().t + t);
    advance_to(middle, report, depth + 1);
    advance_to(t, report, depth + 1);
  }

 private:
  static constexpr int kMaxSubstepDepth = 6;

  struct State {
    double t;
    std::vector<Vec3> x;
  };

  //! One solve at t from the current state; keeps the result if it
  //! converged, or, as the last resort, if it is at least finite.
  bool attempt(double t, FrameReport& report, bool last_resort) {
    std::vector<Vec3> x = first_guess(t);
    placement_.place(t, x);
    const FrameResult r = solver_.solve(model_.targets({t}), x);
    accumulate(r, report);
    ++report.solves;
    if (!r.converged && !last_resort) return false;
    if (!std::isfinite(r.final_energy)) throw SolverError(describe_failure(report, t));
    placement_.place(t, x);
    history_.push_back({t, std::move(x)});
    if (history_.size() > 2) history_.erase(history_.begin());
    return true;
  }

  //! The last state, moved on along the motion of the last two, with the
  //! fixed vertices where they belong at t.
  std::vector<Vec3> first_guess(double t) const {
    const State& now = history_.back();
    std::vector<Vec3> x = now.x;
    const bool extrapolate = options_.extrapolate && history_.size() == 2;
    const double ratio = extrapolate ? (t - now.t) / (now.t - history_.front().t) : 0.0;
    for (size_t v = 0; v < x.size(); ++v) {
      if (fixed_[v])
        x[v] = (1 - t) * source_.positions[v] + t * target_.positions[v];
      else if (extrapolate)
        x[v] += ratio * (now.x[v] - history_.front().x[v]);
    }
    pin_paths_.place(t, x);
    return x;
  }

  static void accumulate(const FrameResult& r, FrameReport& report) {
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
  }

  static std::string describe_failure(const FrameReport& report, double t) {
    std::ostringstream out;
    out << "frame " << report.frame << " (t = " << report.t << "): no finite solution at t = " << t
        << " after " << report.solves << " solves: " << report.solve.reason;
    return out.str();
  }

  const TriangleMesh& source_;
  const TriangleMesh& target_;
  const InterpolationOptions& options_;
  ShellModel model_;
  std::vector<bool> fixed_;
  RigidPlacement placement_;
  PinPaths pin_paths_;
  FrameSolver solver_;
  std::vector<State> history_;  //!< the last one or two solved states
};

}  // namespace

Interpolation interpolate(const TriangleMesh& source, const TriangleMesh& target,
                          const std::vector<int>& pins, const InterpolationOptions& options,
                          const FrameCallback& on_frame) {
  if (options.frames < 2) throw UsageError("--frames must be at least 2");
  Stepper stepper(source, target, pins, options);
  Interpolation result;
  result.open_components = stepper.model().topology().open_component_count;
  result.frames.push_back(source.positions);
  const int last = options.frames - 1;
  for (int k = 1; k < last; ++k) {
    FrameReport report;
    report.frame = k;
    report.t = options.timing(static_cast<double>(k) / last);
    const auto start = std::chrono::steady_clock::now();
    stepper.advance_to(report.t, report);
    report.seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    result.frames.push_back(stepper.positions());
    result.reports.push_back(report);
    if (on_frame) on_frame(report);
  }
  result.frames.push_back(target.positions);
  return result;
}

}  // namespace shellmorph
