#include "animation.h"

#include "arap_interpolation.h"
#include "errors.h"
#include "rigid.h"

#include <Eigen/Geometry>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <memory>
#include <sstream>
#include <utility>

namespace shellmorph {

SegmentModel::SegmentModel(const TriangleMesh& from, const TriangleMesh& to,
                           const InterpolationOptions& options)
    : rest_given_(options.rest != nullptr),
      model_(options.rest ? *options.rest : from,
             options.rest ? std::vector<const TriangleMesh*>{&from, &to}
                          : std::vector<const TriangleMesh*>{&to},
             options.stiffness, /*chain_examples=*/true) {}

ShellQuantities SegmentModel::targets(double t) const {
  return rest_given_ ? model_.targets({1 - t, t}) : model_.targets({t});
}

double length_scale(const TriangleMesh& mesh) {
  Eigen::AlignedBox3d box;
  for (const Vec3& p : mesh.positions) box.extend(p);
  return box.isEmpty() ? 0.0 : box.diagonal().norm();
}

namespace {

//! LM damping, relative to the diagonal of J^T J, at the start of a damped
//! restart (the normal start is SolverOptions::initial_damping, 1e-8): it
//! spares the ~5 rejected, ever more damped steps an overshooting start costs.
//! Measured where restarts were needed (iteration-limited substeps): the same
//! iterations as undamped on the pulled box, 1.9x on the bent tube (2.2x with
//! 1e-2).
constexpr double kRestartDamping = 1e-3;
//! Iterations a damped restart may take: at least this, and
//! kRestartIterationFactor times --max-iterations. At the deepest split a
//! small limit can no longer be answered by splitting further, and a shape
//! that buckles (a sphere squashed at constant volume) needs more than 30
//! iterations in one solve however short the step.
constexpr int kRestartIterations = 30;
constexpr int kRestartIterationFactor = 10;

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
//! converge, splits it in halves, down to kMaxSubstepDepth levels, where a
//! substep that still fails is restarted once with heavy damping.
class Stepper {
 public:
  //! \param before the state one step before the source, in this segment's t
  //!              (negative), for the first extrapolation; may be null
  Stepper(const TriangleMesh& source, const TriangleMesh& target, const std::vector<int>& pins,
          const InterpolationOptions& options,
          const std::pair<double, std::vector<Vec3>>* before = nullptr)
      : source_(source),
        target_(target),
        options_(options),
        segment_(source, target, options),
        fixed_(fixed_vertices(segment_.model().topology(), all_pins(pins, options))),
        placement_(source.positions, target.positions, segment_.model().topology().referenced,
                   all_pins(pins, options)),
        pin_paths_(source.positions, target.positions, options.rigid_pin_groups,
                   options.rigid_pin_group_names),
        length_scale_(length_scale(options.rest ? *options.rest : source)),
        solver_(segment_.model(), fixed_, length_scale_, options.solver) {
    if (before) history_.push_back({before->first, before->second});
    history_.push_back({0.0, source.positions});
  }

  //! The state before the last one, for the next segment's extrapolation.
  const std::vector<Vec3>* previous_positions(double& t) const {
    if (history_.size() < 2) return nullptr;
    const State& previous = history_[history_.size() - 2];
    t = previous.t;
    return &previous.x;
  }

  const ShellModel& model() const { return segment_.model(); }
  const std::vector<Vec3>& positions() const { return history_.back().x; }

  //! Solves at t, from the current state, substepping if needed; a substep
  //! of the deepest level that still fails gets one damped restart.
  //! \throw SolverError when that fails too
  void advance_to(double t, FrameReport& report, int depth = 0) {
    if (attempt(t, report)) return;
    if (depth == kMaxSubstepDepth) {
      restart(t, report);
      return;
    }
    const double middle = 0.5 * (history_.back().t + t);
    advance_to(middle, report, depth + 1);
    advance_to(t, report, depth + 1);
  }

 private:
  static constexpr int kMaxSubstepDepth = 6;
  static constexpr size_t kHistory = 4;  //!< solved states kept for extrapolation

  struct State {
    double t;
    std::vector<Vec3> x;
  };

  //! One solve at t from the current state, extrapolated; keeps the result
  //! if it converged. A solve that reaches the iteration limit while still
  //! lowering the energy goes on from where it stopped (FrameSolver::resume,
  //! with its factor), up to options_.continuations times, before the step
  //! is split: halving the step does not make a slowly converging solve
  //! (large residuals, a shell buckling) any faster. Measured on the squashed
  //! sphere of bench/scale.sh at 2,562 vertices, 24 frames: 72 s in all with
  //! 3 continuations, and not done after 300 s with none (substeps down to
  //! 1/64 in most frames). At 10,242 vertices a frame went on up to 7 times
  //! with no limit: over 22, 24 and 26 frames 10 continuations instead of 3
  //! took 1,449, 1,348 and 1,726 iterations instead of 7,262, 4,286 and
  //! 3,816 (212, 215 and 280 factorizations instead of 909, 793 and 732) and
  //! split no frame; at 2,562 vertices over 20 to 28 frames, 4,593 instead
  //! of 6,954 (660 instead of 1,034). The frames end in other buckled
  //! minima: on average 3 to 16 % higher in energy at 10k, 1 % lower at
  //! 2.5k. Resuming instead of solving afresh then saved 13 % of the 2.5k
  //! sphere's factorizations (573 instead of 660).
  bool attempt(double t, FrameReport& report) {
    const ShellQuantities targets = segment_.targets(t);
    std::vector<Vec3> x = first_guess(t, targets, options_.extrapolate);
    FrameResult r = solve(solver_, t, targets, x, report);
    for (int k = 0; k < options_.continuations && !r.converged &&
                    stopped_while_progressing(r, options_.solver.max_iterations);
         ++k) {
      r = solver_.resume(targets, x);
      add_solve(report.solve, r, false);
      ++report.continuations;
    }
    if (!r.converged) return false;
    keep(t, std::move(x));
    return true;
  }

  //! The damped restart: the same substep again from the last good state as
  //! it is (an extrapolated start may be what went wrong), with heavier LM
  //! damping and more iterations. Its result is kept if it is finite, even
  //! if not converged (the frame's report says so and the CLI warns); a
  //! frame with no finite solution is an error.
  void restart(double t, FrameReport& report) {
    if (!damped_solver_) {
      SolverOptions damped = options_.solver;
      damped.initial_damping = std::max(damped.initial_damping, kRestartDamping);
      damped.carry_damping = false;  // every restart starts that heavily damped
      damped.max_iterations =
          std::max(kRestartIterationFactor * damped.max_iterations, kRestartIterations);
      damped_solver_ =
          std::make_unique<FrameSolver>(segment_.model(), fixed_, length_scale_, damped);
    }
    const std::string first_reason = report.solve.reason;
    const ShellQuantities targets = segment_.targets(t);
    std::vector<Vec3> x = first_guess(t, targets, false);
    ++report.damped_restarts;
    if (!std::isfinite(solve(*damped_solver_, t, targets, x, report).final_energy))
      throw SolverError(describe_failure(report, t, first_reason));
    keep(t, std::move(x));
  }

  //! Solves at t (its targets given) from x, which holds the result on
  //! return (never a non-finite position), and adds the solve to the
  //! frame's report.
  FrameResult solve(FrameSolver& solver, double t, const ShellQuantities& targets,
                    std::vector<Vec3>& x, FrameReport& report) {
    placement_.place(t, x);
    const FrameResult r = solver.solve(targets, x);
    add_solve(report.solve, r, report.solves == 0);
    ++report.solves;
    return r;
  }

  void keep(double t, std::vector<Vec3> x) {
    placement_.place(t, x);
    history_.push_back({t, std::move(x)});
    if (history_.size() > kHistory) history_.erase(history_.begin());
  }

  //! The first guess at t: the last state with the fixed vertices where
  //! they belong at t, moved on along the motion of the states before it
  //! if `extrapolate`: by the polynomial through the last two, three or
  //! four states, or not at all, whichever starts lowest in energy. A
  //! turning part moves on a circle, which the line through two states
  //! leaves by O(step^2) and the cubic through four by O(step^4); the energy
  //! picks the line, or the last state as it is, where the motion is not
  //! smooth (after a substep, across a keyframe boundary, after a shell
  //! buckled). Measured on the 100k-vertex tube bent by 180 degrees, 24
  //! frames: the first guesses' energies are about 0.002 instead of 6.3 with
  //! the line alone (converged: 5e-4 to 8e-4). The squashed sphere of
  //! bench/scale.sh buckles between frames 1 and 2 (its energy drops), and
  //! at 10,242 vertices the best polynomial then started frames 3 to 5 at
  //! energies of 57, 9 and 6 (converged: 0.03). Taking the last state where
  //! it starts lower saves 9 % of the iterations at 2,562 vertices (121 to
  //! 110 a frame); the finger, elephant, camel and 10k tube rows take as
  //! many iterations as before.
  //! The same polynomials through the end keyframe as well (interpolating
  //! towards t = 1, where the keyframe meets its targets exactly) are
  //! candidates too. Measured with bench_scale, 24 frames, iterations a
  //! frame: cactus 2.09 to 1.27, finger 2.50 to 2.27, elephant 1.36 to 1.27,
  //! camel 5.23 to 4.91, 10k tube unchanged (2.32); the 2.5k squashed sphere
  //! starts every frame lower (its frame 21 at 0.036 instead of 0.11) but
  //! takes 39.0 instead of 31.8 iterations (3.64 instead of 4.05
  //! factorizations), as a lower start can lie nearer a saddle.
  //! Once the history is full, only the last choice and its neighbours (one
  //! more or one fewer state, with or without the end keyframe) are tried:
  //! the choice moves by at most one of those a frame. Measured with
  //! bench_scale, 24 frames, all eight evaluated: from frame 4 on, the
  //! armadillo, cactus, elephant and 10k tube chose the cubic through the
  //! end keyframe in every frame, the camel and the finger moved between it
  //! and its neighbours, and the 2.5k squashed sphere between the last state
  //! and the line, with or without the end keyframe. An energy evaluation
  //! costs 0.01 s on the 26k-vertex armadillo, where the eight took 0.078 s
  //! a frame (9 % of its time).
  std::vector<Vec3> first_guess(double t, const ShellQuantities& targets, bool extrapolate) {
    if (!extrapolate) return extrapolated(t, 1, false);
    const bool all = chosen_.points == 0 || chosen_history_ != history_.size();
    std::vector<Vec3> best;
    Choice chosen;
    double lowest = std::numeric_limits<double>::quiet_NaN();
    for (bool through_end : {false, true})
      for (size_t points = 1; points <= history_.size(); ++points) {  // at most kHistory
        const size_t distance =
            (points > chosen_.points ? points - chosen_.points : chosen_.points - points) +
            (through_end != chosen_.through_end ? 1 : 0);
        if (!all && distance > 1) continue;
        std::vector<Vec3> x = extrapolated(t, points, through_end);
        const double energy = solver_.energy(targets, x);
        // A finite energy beats a collapsed (non-finite) start.
        if (best.empty() || energy < lowest || (std::isfinite(energy) && !std::isfinite(lowest))) {
          lowest = energy;
          best = std::move(x);
          chosen = {points, through_end};
        }
      }
    // The first frame has no motion to extrapolate: the as-rigid-as-possible
    // blend of the keyframes is a candidate too. Measured with bench_scale,
    // 24 frames: the twisted camel's first frame starts at an energy of
    // 0.088 instead of 0.877 (the better of the source and the linear
    // blend), and the first frames of the tubes, the finger, the elephant
    // and the armadillo take one factorization instead of two, so every
    // frame of theirs takes one.
    if (history_.size() == 1) {
      if (!arap_) arap_ = std::make_unique<ArapInterpolation>(source_, target_, fixed_);
      std::vector<Vec3> x = extrapolated(t, 1, true);
      if (arap_->interpolate(t, x)) {
        const double energy = solver_.energy(targets, x);
        if (energy < lowest || (std::isfinite(energy) && !std::isfinite(lowest))) {
          lowest = energy;
          best = std::move(x);
          chosen = {1, true};
        }
      }
    } else {
      arap_.reset();  // its factor is not needed after the first frame
    }
    chosen_ = chosen;
    chosen_history_ = history_.size();
    return best;
  }

  //! The polynomial through the last `points` states (1: constant, 2: a
  //! line, 3: a parabola, 4: a cubic), and through the end keyframe at t = 1
  //! too if `through_end`, evaluated at t for the free vertices; fixed ones
  //! are where the keyframes put them at t.
  std::vector<Vec3> extrapolated(double t, size_t points, bool through_end) const {
    const size_t first = history_.size() - points;
    std::vector<double> node(points);
    std::vector<const std::vector<Vec3>*> value(points);
    for (size_t i = 0; i < points; ++i) {
      node[i] = history_[first + i].t;
      value[i] = &history_[first + i].x;
    }
    if (through_end) {
      node.push_back(1.0);
      value.push_back(&target_.positions);
    }
    std::vector<double> weight(node.size(), 1.0);  // Lagrange basis at t
    for (size_t i = 0; i < node.size(); ++i)
      for (size_t j = 0; j < node.size(); ++j)
        if (j != i) weight[i] *= (t - node[j]) / (node[i] - node[j]);
    std::vector<Vec3> x(history_.back().x.size());
    for (size_t v = 0; v < x.size(); ++v) {
      if (fixed_[v]) {
        x[v] = (1 - t) * source_.positions[v] + t * target_.positions[v];
        continue;
      }
      x[v] = Vec3::Zero();
      for (size_t i = 0; i < node.size(); ++i) x[v] += weight[i] * (*value[i])[v];
    }
    pin_paths_.place(t, x);
    return x;
  }

  static std::string describe_failure(const FrameReport& report, double t,
                                      const std::string& first_reason) {
    std::ostringstream out;
    out << "frame " << report.frame << " (t = " << report.t << "): no solution at t = " << t
        << " after " << report.solves << " solves (substeps down to 1/" << (1 << kMaxSubstepDepth)
        << " of the step: " << first_reason
        << "; damped restart from the last good state: " << report.solve.reason << ")";
    return out.str();
  }

  const TriangleMesh& source_;
  const TriangleMesh& target_;
  const InterpolationOptions& options_;
  SegmentModel segment_;
  std::vector<bool> fixed_;
  RigidPlacement placement_;
  PinPaths pin_paths_;
  double length_scale_;
  FrameSolver solver_;
  std::unique_ptr<FrameSolver> damped_solver_;  //!< for restarts, made on first use
  std::unique_ptr<ArapInterpolation> arap_;     //!< for the first frame's guess, made then
  std::vector<State> history_;                  //!< the last kHistory solved states, oldest first
  //! A first guess: the polynomial through `points` states, and through the
  //! end keyframe too if `through_end` (extrapolated()).
  struct Choice {
    size_t points = 0;
    bool through_end = false;
  };
  Choice chosen_;              //!< first_guess's last choice (points 0: none yet)
  size_t chosen_history_ = 0;  //!< the history's size then
};

}  // namespace

namespace {

//! One output frame after the first: its segment, its place u in it, and
//! whether it is the segment's end keyframe.
struct ScheduledFrame {
  int segment;
  double u;
  bool keyframe;
};

//! Frames per segment (both ends included), or frames at k/fps between
//! keyframe times.
std::vector<ScheduledFrame> schedule(int segments, const InterpolationOptions& options) {
  std::vector<ScheduledFrame> frames;
  if (options.keyframe_times.empty()) {
    if (options.frames < 2) throw UsageError("--frames must be at least 2");
    for (int i = 0; i < segments; ++i)
      for (int k = 1; k < options.frames; ++k)
        frames.push_back(
            {i, static_cast<double>(k) / (options.frames - 1), k == options.frames - 1});
    return frames;
  }
  const std::vector<double>& times = options.keyframe_times;
  if (static_cast<int>(times.size()) != segments + 1)
    throw UsageError("--times: " + std::to_string(times.size()) + " times for " +
                     std::to_string(segments + 1) + " keyframes (expected one per keyframe)");
  std::vector<long long> frame_of(times.size());
  for (size_t i = 0; i < times.size(); ++i) {
    const double f = (times[i] - times[0]) * options.fps;
    frame_of[i] = std::llround(f);
    if (std::abs(f - frame_of[i]) > 1e-6)
      throw UsageError("--times: keyframe " + std::to_string(i) + " at " +
                       std::to_string(times[i]) + " s is not on a frame (expected a multiple of " +
                       "1/fps after the first time)");
    if (i > 0 && frame_of[i] <= frame_of[i - 1])
      throw UsageError("--times: keyframe times must increase by at least one frame");
  }
  for (int i = 0; i < segments; ++i) {
    const long long length = frame_of[i + 1] - frame_of[i];
    for (long long k = 1; k <= length; ++k)
      frames.push_back({i, static_cast<double>(k) / length, k == length});
  }
  return frames;
}

}  // namespace

int scheduled_frame_count(int keyframes, const InterpolationOptions& options) {
  return 1 + static_cast<int>(schedule(keyframes - 1, options).size());
}

Interpolation interpolate_sequence(const std::vector<const TriangleMesh*>& keyframes,
                                   const std::vector<int>& pins,
                                   const InterpolationOptions& options,
                                   const FrameCallback& on_frame) {
  if (keyframes.size() < 2) throw UsageError("interpolation needs at least two keyframes");
  const int segments = static_cast<int>(keyframes.size()) - 1;
  const std::vector<ScheduledFrame> plan = schedule(segments, options);
  Interpolation result;
  result.frames.push_back(keyframes[0]->positions);
  std::unique_ptr<Stepper> stepper;
  int segment = -1;
  double segment_length = 1;  // frames in the current segment
  for (size_t j = 0; j < plan.size(); ++j) {
    const ScheduledFrame& f = plan[j];
    if (f.segment != segment) {
      // A new segment starts at its keyframe, warm-started across the
      // boundary by the last frame before it (its t rescaled).
      double length = 0;
      for (const ScheduledFrame& g : plan) length += g.segment == f.segment;
      double before_t = 0;
      const std::vector<Vec3>* before = stepper ? stepper->previous_positions(before_t) : nullptr;
      std::pair<double, std::vector<Vec3>> seed;
      if (before) seed = {(before_t - 1) * segment_length / length, *before};
      stepper = std::make_unique<Stepper>(*keyframes[f.segment], *keyframes[f.segment + 1], pins,
                                          options, before ? &seed : nullptr);
      segment = f.segment;
      segment_length = length;
      result.open_components = stepper->model().topology().open_component_count;
    }
    if (f.keyframe) {
      result.frames.push_back(keyframes[f.segment + 1]->positions);
      continue;
    }
    FrameReport report;
    report.frame = static_cast<int>(j) + 1;
    report.segment = f.segment;
    report.t = options.timing(f.u);
    const auto start = std::chrono::steady_clock::now();
    stepper->advance_to(report.t, report);
    report.seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    result.frames.push_back(stepper->positions());
    result.reports.push_back(report);
    if (on_frame) on_frame(report, result.frames.back());
  }
  return result;
}

Interpolation interpolate(const TriangleMesh& source, const TriangleMesh& target,
                          const std::vector<int>& pins, const InterpolationOptions& options,
                          const FrameCallback& on_frame) {
  return interpolate_sequence({&source, &target}, pins, options, on_frame);
}

}  // namespace shellmorph
