// Whether a shape's many iterations a frame are the solver's doing or the
// problem's (issue 3: the squashed sphere, which buckles). Each in-between
// frame is solved from the previous frame's solution twice: by shellmorph's
// solver (resumed as the animation resumes it) and by a trust-region Newton
// method on the exact Hessian, which follows negative curvature where
// Levenberg-Marquardt's positive semidefinite model cannot: Steihaug-Toint
// conjugate gradients, the Hessian's products taken by central differences
// of the gradient, preconditioned by the factor of J^T J (with the stretched
// edges' second-order terms) and the volume rows, the trust region in that
// preconditioner's norm, one factorization a step. Each method goes on from
// its own solutions, so where the shell can buckle either way the two may
// follow different branches: compare the energies too.
//
//   bench_trust_region SOURCE TARGET [--pins FILE] [--frames N] [--solve-frames K]
//
// Prints one line per frame and the means. Meant for meshes of up to about
// 10k vertices (a product costs two gradient evaluations).

#include "animation.h"
#include "bench_common.h"
#include "keyframes.h"
#include "linearization.h"
#include "shell.h"
#include "solver.h"
#include "sparse_cholesky.h"

#include <Eigen/Cholesky>

#include <algorithm>
#include <chrono>
#include <climits>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <string>
#include <vector>

using namespace shellmorph;

namespace {

struct Arguments {
  std::string source, target, pins;
  int frames = 24;
  int solve_frames = 0;  //!< 0: every in-between frame
};

const char kUsage[] =
    "usage: bench_trust_region SOURCE TARGET [--pins FILE] [--frames N] [--solve-frames K]\n";

//! A whole decimal integer, or false.
bool parse_int(const char* text, int& out) {
  char* end = nullptr;
  const long value = std::strtol(text, &end, 10);
  if (end == text || *end != '\0' || value < INT_MIN || value > INT_MAX) return false;
  out = static_cast<int>(value);
  return true;
}

bool parse(int argc, char** argv, Arguments& a) {
  std::vector<std::string> positionals;
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    const bool has_value = i + 1 < argc;
    if (arg == "--pins" && has_value)
      a.pins = argv[++i];
    else if (arg == "--frames" && has_value) {
      if (!parse_int(argv[++i], a.frames)) return false;
    } else if (arg == "--solve-frames" && has_value) {
      if (!parse_int(argv[++i], a.solve_frames)) return false;
    } else if (arg.rfind("--", 0) == 0)
      return false;
    else
      positionals.push_back(arg);
  }
  if (positionals.size() != 2 || a.frames < 3 || a.solve_frames < 0) return false;
  a.source = positionals[0];
  a.target = positionals[1];
  return true;
}

struct Outcome {
  int iterations = 0, factorizations = 0, products = 0;
  double energy = 0, seconds = 0;
  bool converged = false;
};

//! The trust-region Newton method. Stops as shellmorph's solver does (step,
//! energy decrease and remaining-decrease tolerances of SolverOptions).
class TrustRegionNewton {
 public:
  TrustRegionNewton(const ShellModel& model, const std::vector<bool>& fixed, double length_scale)
      : scale_(length_scale),
        model_(model, fixed, 2),
        probe_(model, fixed, 2),
        n_(model_.unknowns()),
        cholesky_(n_, model_.column_start(), model_.row_index()),
        values_(model_.row_index().size()) {
    model_.set_second_order(true);
  }

  Outcome solve(const ShellQuantities& targets, std::vector<Vec3>& x) {
    const auto start = std::chrono::steady_clock::now();
    model_.set_targets(targets);
    probe_.set_targets(targets);
    Outcome out;
    double energy = model_.linearize(x, gradient_, volume_rows_);
    double radius = -1;  // set from the first step
    double last_decrease = 0, decrease_before = 0;
    const SolverOptions tolerances;
    while (out.iterations < kMaxIterations && !out.converged) {
      ++out.iterations;
      if (!factor()) break;
      ++out.factorizations;
      double model_decrease = 0, norm = 0;
      const Eigen::VectorXd step = steihaug(x, energy, radius, model_decrease, norm, out.products);
      std::vector<Vec3> trial = moved(x, step, 1);
      const double trial_energy = model_.energy(trial);
      const double gain = (energy - trial_energy) / model_decrease;
      if (std::isfinite(trial_energy) && gain > 1e-4) {
        const double decrease = energy - trial_energy;
        x.swap(trial);
        energy = model_.linearize(x, gradient_, volume_rows_);
        double longest = 0;
        for (int u = 0; u < n_; u += 3) longest = std::max(longest, step.segment<3>(u).norm());
        out.converged = longest <= tolerances.step_tolerance * scale_ ||
                        decrease <= tolerances.cost_tolerance * energy;
        if (last_decrease > 0 && decrease_before > 0) {
          const double rate = std::max(decrease / last_decrease, last_decrease / decrease_before);
          out.converged |=
              rate < 1 && decrease * rate <= tolerances.remaining_tolerance * (1 - rate) * energy;
        }
        decrease_before = last_decrease;
        last_decrease = decrease;
      }
      if (!(gain > 0.25))
        radius = 0.25 * norm;
      else if (gain > 0.75 && norm > 0.99 * radius)
        radius *= 2;
    }
    out.energy = energy;
    out.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    return out;
  }

 private:
  static constexpr int kMaxIterations = 300;

  std::vector<Vec3> moved(const std::vector<Vec3>& x, const Eigen::VectorXd& d, double by) const {
    std::vector<Vec3> y = x;
    for (size_t v = 0; v < x.size(); ++v) {
      const int u = model_.unknown_of(static_cast<int>(v));
      if (u >= 0) y[v] += by * d.segment<3>(u);
    }
    return y;
  }

  //! M = J^T J (second-order terms of the stretched edges included) + a
  //! little damping for the directions it does not see, + U U^T by Woodbury.
  bool factor() {
    model_.assemble(values_.data());
    model_.hessian_diagonal(diagonal_);
    const double largest = *std::max_element(diagonal_.begin(), diagonal_.end());
    std::copy(values_.begin(), values_.end(), cholesky_.values());
    for (int i = 0; i < n_; ++i)
      cholesky_.values()[model_.diagonal()[i]] += 1e-8 * std::max(diagonal_[i], 1e-9 * largest);
    if (!cholesky_.factorize()) return false;
    const Eigen::Index k = volume_rows_.cols();
    solved_rows_ = cholesky_.solve(volume_rows_);
    capacitance_.compute(Eigen::MatrixXd::Identity(k, k) + volume_rows_.transpose() * solved_rows_);
    return true;
  }

  Eigen::VectorXd precondition(const Eigen::VectorXd& r) {
    Eigen::VectorXd z = cholesky_.solve(r).col(0);
    if (volume_rows_.cols() > 0)
      z -= solved_rows_ * capacitance_.solve(volume_rows_.transpose() * z);
    return z;
  }

  //! The exact Hessian times d: central differences of the gradient, the
  //! longest vertex move 1e-7 of the length scale.
  Eigen::VectorXd hessian_times(const std::vector<Vec3>& x, const Eigen::VectorXd& d) {
    double longest = 0;
    for (int u = 0; u < n_; u += 3) longest = std::max(longest, d.segment<3>(u).norm());
    const double h = 1e-7 * scale_ / longest;
    Eigen::VectorXd plus, minus;
    Eigen::MatrixXd rows;
    probe_.linearize(moved(x, d, h), plus, rows);
    probe_.linearize(moved(x, d, -h), minus, rows);
    return (plus - minus) / (2 * h);
  }

  //! Steihaug-Toint: conjugate gradients on H p = -g, preconditioned by M,
  //! stopped at the trust region's boundary (in M's norm) or along a
  //! direction of negative curvature taken to it. `decrease`: the quadratic
  //! model's; `norm`: the step's M-norm.
  Eigen::VectorXd steihaug(const std::vector<Vec3>& x, double energy, double& radius,
                           double& decrease, double& norm, int& products) {
    Eigen::VectorXd p = Eigen::VectorXd::Zero(n_), hp = p, r = gradient_;
    Eigen::VectorXd z = precondition(r), d = -z;
    double rz = r.dot(z), pmp = 0, pmd = 0, dmd = rz;
    if (radius < 0) radius = std::sqrt(dmd);
    // Forcing term: the residual falls with the square root of the
    // gradient's (preconditioned) size against the energy's, for
    // superlinear convergence near a minimum.
    const double first = std::sqrt(rz);
    const double forcing = std::min(0.1, std::sqrt(first / std::sqrt(std::abs(energy))));
    for (int j = 0; j < kMaxConjugateGradients; ++j) {
      const Eigen::VectorXd hd = hessian_times(x, d);
      ++products;
      const double curvature = d.dot(hd);
      const double alpha = rz / curvature;
      const double pmp_next = pmp + 2 * alpha * pmd + alpha * alpha * dmd;
      if (!(curvature > 0) || pmp_next >= radius * radius) {
        const double tau = (-pmd + std::sqrt(pmd * pmd + dmd * (radius * radius - pmp))) / dmd;
        p += tau * d;
        hp += tau * hd;
        norm = radius;
        break;
      }
      p += alpha * d;
      hp += alpha * hd;
      pmp = pmp_next;
      norm = std::sqrt(pmp);
      r += alpha * hd;
      z = precondition(r);
      const double rz_next = r.dot(z);
      if (std::sqrt(rz_next) < forcing * first) break;
      const double beta = rz_next / rz;
      pmd = beta * (pmd + alpha * dmd);
      dmd = rz_next + beta * beta * dmd;
      d = -z + beta * d;
      rz = rz_next;
    }
    decrease = -(gradient_.dot(p) + 0.5 * p.dot(hp));
    return p;
  }

  static constexpr int kMaxConjugateGradients = 50;

  double scale_;
  ShellLinearization model_;  //!< at the iterate: gradient, J^T J, volume rows
  ShellLinearization probe_;  //!< at the difference points
  int n_;
  SparseCholesky cholesky_;
  std::vector<double> values_, diagonal_;
  Eigen::VectorXd gradient_;
  Eigen::MatrixXd volume_rows_, solved_rows_;
  Eigen::LDLT<Eigen::MatrixXd> capacitance_;
};

//! shellmorph's solver as the animation runs it: resumed while it stops
//! at the iteration limit still lowering the energy
//! (stopped_while_progressing, as in animation.cpp).
Outcome solve_levenberg_marquardt(FrameSolver& solver, const ShellQuantities& targets,
                                  std::vector<Vec3>& x) {
  const auto start = std::chrono::steady_clock::now();
  const InterpolationOptions defaults;
  Outcome out;
  FrameResult r = solver.solve(targets, x);
  out.iterations = r.iterations;
  out.factorizations = r.factorizations;
  for (int k = 0; k < defaults.continuations && !r.converged &&
                  stopped_while_progressing(r, defaults.solver.max_iterations);
       ++k) {
    r = solver.resume(targets, x);
    out.iterations += r.iterations;
    out.factorizations += r.factorizations;
  }
  out.energy = r.final_energy;
  out.converged = r.converged;
  out.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return out;
}

void add(Outcome& sum, const Outcome& o) {
  sum.iterations += o.iterations;
  sum.factorizations += o.factorizations;
  sum.products += o.products;
  sum.seconds += o.seconds;
}

int run(const Arguments& a) {
  const BenchPair pair(a.source, a.target, a.pins);
  const MeshFile &source = pair.source, &target = pair.target;
  const std::vector<bool>& fixed = pair.fixed;
  const ShellModel& model = pair.model;
  const InterpolationOptions& options = pair.options;
  const double scale = length_scale(source.mesh);
  FrameSolver solver(model, fixed, scale, options.solver);
  TrustRegionNewton newton(model, fixed, scale);

  std::printf("# each frame from the previous frame's solution of the same method\n");
  std::printf("%5s %7s | %-28s | %-36s | %s\n", "frame", "t", "shellmorph: it  fa  energy",
              "trust region: it=fa  products  energy", "tr/sm energy");
  std::vector<Vec3> lm_x = source.mesh.positions, tr_x = source.mesh.positions;
  const int frames = a.solve_frames > 0 ? std::min(a.solve_frames, a.frames - 2) : a.frames - 2;
  Outcome lm_sum, tr_sum;
  for (int k = 1; k <= frames; ++k) {
    const double t = static_cast<double>(k) / (a.frames - 1);
    const ShellQuantities targets = model.targets({t});
    // Fixed vertices follow the keyframes linearly, as in the animation.
    for (size_t v = 0; v < fixed.size(); ++v)
      if (fixed[v])
        lm_x[v] = tr_x[v] = (1 - t) * source.mesh.positions[v] + t * target.mesh.positions[v];
    const Outcome lm = solve_levenberg_marquardt(solver, targets, lm_x);
    const Outcome tr = newton.solve(targets, tr_x);
    std::printf("%5d %7.4f | %4d %4d %.10f%s | %4d %9d %.10f%s | %.4f\n", k, t, lm.iterations,
                lm.factorizations, lm.energy, lm.converged ? " " : "*", tr.iterations, tr.products,
                tr.energy, tr.converged ? " " : "*", tr.energy / lm.energy);
    add(lm_sum, lm);
    add(tr_sum, tr);
  }
  std::printf(
      "# means over %d frames (* not converged):\n"
      "#   shellmorph:   %.2f iterations, %.2f factorizations, %.3f s a frame\n"
      "#   trust region: %.2f iterations (one factorization each), %.2f Hessian products, "
      "%.3f s a frame\n",
      frames, lm_sum.iterations / double(frames), lm_sum.factorizations / double(frames),
      lm_sum.seconds / frames, tr_sum.iterations / double(frames), tr_sum.products / double(frames),
      tr_sum.seconds / frames);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  return bench_main<Arguments>("bench_trust_region", kUsage, argc, argv, parse, run);
}
