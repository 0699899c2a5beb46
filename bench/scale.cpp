// One row of the speed-and-scale table (issue 3): per-frame iterations,
// factorizations and seconds, seconds per numeric factorization and the
// ratio of the two, peak RSS, and the worst in-between frame's relative edge
// length and volume errors next to linear blending's. bench/scale.sh runs it
// on each mesh and solver.
//
//   bench_scale --header
//   bench_scale NAME SOURCE TARGET [--pins FILE] [--frames N]
//               [--solver shellmorph|ceres-cgnr|ceres-cholesky] [--threads N]
//               [--solve-frames K] [--no-subspace] [--no-quasi-newton] [--stretch L]
//               [--bend M] [--volume N] [--remaining-tolerance R] [--energies]
//
// --solve-frames K solves only the first K in-between frames of the N-frame
// animation (same spacing in t, so each solve is as hard as in the full run)
// and averages over those; for slow baselines on large meshes.
// --no-subspace and --no-quasi-newton turn the solver's subspace and
// quasi-Newton steps off (SolverOptions::subspace, ::quasi_newton), to
// measure what they gain. --stretch, --bend and --volume are the
// stiffnesses, as in shellmorph interpolate (defaults the same).
// --remaining-tolerance is SolverOptions::remaining_tolerance (the
// convergence test's estimate of the energy still to gain), to measure what
// it trades; --energies prints each frame's energy, iterations and
// factorizations on standard error.
//
// For the Ceres solvers "factorizations" are Ceres's linear solves and their
// seconds its linear solver time (for CGNR: conjugate gradients, no
// factorization).

#include "animation.h"
#include "folds.h"
#include "keyframes.h"
#include "quality.h"

#include <sys/resource.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <exception>
#include <string>
#include <vector>

using namespace shellmorph;

namespace {

struct Arguments {
  std::string name, source, target, pins, solver = "shellmorph";
  int frames = 24;
  int threads = 0;
  int solve_frames = 0;  //!< 0: all in-between frames
  bool subspace = true;
  bool quasi_newton = true;
  bool energies = false;  //!< one line a frame on standard error
  double remaining_tolerance = SolverOptions().remaining_tolerance;
  Stiffness stiffness;
};

//! Thrown from the frame callback to stop after --solve-frames frames.
struct StopEarly {};

const char kUsage[] =
    "usage: bench_scale --header\n"
    "       bench_scale NAME SOURCE TARGET [--pins FILE] [--frames N]\n"
    "                   [--solver shellmorph|ceres-cgnr|ceres-cholesky] [--threads N]\n"
    "                   [--solve-frames K] [--no-subspace] [--no-quasi-newton] [--stretch L]\n"
    "                   [--bend M] [--volume N] [--remaining-tolerance R] [--energies]\n";

bool parse(int argc, char** argv, Arguments& a) {
  std::vector<std::string> positionals;
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    const bool has_value = i + 1 < argc;
    if (arg == "--pins" && has_value)
      a.pins = argv[++i];
    else if (arg == "--frames" && has_value)
      a.frames = std::stoi(argv[++i]);
    else if (arg == "--solver" && has_value)
      a.solver = argv[++i];
    else if (arg == "--threads" && has_value)
      a.threads = std::stoi(argv[++i]);
    else if (arg == "--solve-frames" && has_value)
      a.solve_frames = std::stoi(argv[++i]);
    else if (arg == "--no-subspace")
      a.subspace = false;
    else if (arg == "--no-quasi-newton")
      a.quasi_newton = false;
    else if (arg == "--energies")
      a.energies = true;
    else if (arg == "--remaining-tolerance" && has_value)
      a.remaining_tolerance = std::stod(argv[++i]);
    else if (arg == "--stretch" && has_value)
      a.stiffness.stretch = std::stod(argv[++i]);
    else if (arg == "--bend" && has_value)
      a.stiffness.bend = std::stod(argv[++i]);
    else if (arg == "--volume" && has_value)
      a.stiffness.volume = std::stod(argv[++i]);
    else if (arg.rfind("--", 0) == 0)
      return false;
    else
      positionals.push_back(arg);
  }
  if (positionals.size() != 3) return false;
  a.name = positionals[0];
  a.source = positionals[1];
  a.target = positionals[2];
  if (a.solve_frames < 0 || !(a.stiffness.stretch > 0) || !(a.stiffness.bend >= 0) ||
      !(a.stiffness.volume >= 0))
    return false;
  return a.solver == "shellmorph" || a.solver == "ceres-cgnr" || a.solver == "ceres-cholesky";
}

SolverBackend backend(const std::string& solver) {
  if (solver == "ceres-cgnr") return SolverBackend::ceres_cgnr;
  if (solver == "ceres-cholesky") return SolverBackend::ceres_sparse_normal_cholesky;
  return SolverBackend::shellmorph;
}

void print_header() {
  std::printf(
      "# it/fr, fa/fr: iterations and factorizations per frame; s/frame: mean solve time; "
      "s/fact: factorization seconds / factorizations;\n"
      "# ratio = s/frame / s/fact; fact_s, cg_s, eval_s: seconds per frame in factorizations, "
      "solves + CG, evaluation; setup: outside the frames;\n"
      "# frm: frames, K/N when only the first K in-between frames of N were solved;\n"
      "# edge_%%, vol_%%: worst frame's relative RMS edge-length and volume error; lin_*: linear "
      "blend's; nc: frames not converged; sub/fr, qn/fr: subspace and quasi-Newton steps per "
      "frame;\n"
      "# cg/fr: conjugate-gradient iterations per frame, one solve with the factor each (its "
      "single-precision copy until that fails in a solve); ex/fr: steps per frame solved "
      "directly by the exact factor, once the copy has failed;\n"
      "# dents: frames that dent (0.1 %% of the interior edges, at least 4, bend the other way "
      "than in both keyframes: the warning of interpolate); fold_%%: the worst frame's such "
      "edges, %% of all\n");
  std::printf(
      "%-14s %7s %5s %-14s %5s %5s %8s %8s %6s %7s %7s %7s %6s %7s %8s %8s %8s %8s %3s %6s %5s "
      "%7s %6s %5s %6s\n",
      "mesh", "verts", "frm", "solver", "it/fr", "fa/fr", "s/frame", "s/fact", "ratio", "fact_s",
      "cg_s", "eval_s", "setup", "RSS_MiB", "edge_%", "vol_%", "lin_edge", "lin_vol", "nc",
      "sub/fr", "qn/fr", "cg/fr", "ex/fr", "dents", "fold_%");
}

//! The linear blend of the keyframes at t.
std::vector<Vec3> blend(const TriangleMesh& a, const TriangleMesh& b, double t) {
  std::vector<Vec3> x(a.positions.size());
  for (size_t v = 0; v < x.size(); ++v) x[v] = (1 - t) * a.positions[v] + t * b.positions[v];
  return x;
}

//! Worst in-between frame of edge-length and volume error, solved and
//! blended, and the frames that dent (FoldCounter).
struct Errors {
  double edge = 0, volume = 0, blend_edge = 0, blend_volume = 0;
  int dented_frames = 0;
  double folded = 0;  //!< the worst frame's folded interior edges, a fraction of all
};

Errors worst_errors(const ShellModel& model, const TriangleMesh& a, const TriangleMesh& b,
                    const Interpolation& result) {
  Errors e;
  const ShellTopology& topology = model.topology();
  const FoldCounter folds(topology, {&a.positions, &b.positions});
  for (size_t i = 0; i < result.reports.size(); ++i) {
    const double t = result.reports[i].t;
    const ShellQuantities targets = model.targets({t});
    const FrameQuality q = measure_quality(model, targets, result.frames[i + 1]);
    const FrameQuality l = measure_quality(model, targets, blend(a, b, t));
    e.edge = std::max(e.edge, q.edge_length_error);
    e.volume = std::max(e.volume, q.volume_error);
    e.blend_edge = std::max(e.blend_edge, l.edge_length_error);
    e.blend_volume = std::max(e.blend_volume, l.volume_error);
    const int folded = folds.count(result.frames[i + 1]);
    if (folded >= folds.dent_threshold()) ++e.dented_frames;
    if (!topology.wedges.empty())
      e.folded = std::max(e.folded, folded / static_cast<double>(topology.wedges.size()));
  }
  return e;
}

double peak_rss_mib() {
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  return usage.ru_maxrss / 1024.0;  // KiB on Linux
}

int run(const Arguments& a) {
  const MeshFile source = load_keyframe(a.source);
  const MeshFile target = load_keyframe(a.target, &source);
  const std::vector<int> pins = a.pins.empty() ? std::vector<int>{} : load_pins({a.pins}, source);
  for (const std::string& note : keyframe_notes(source, target, false))
    std::fprintf(stderr, "%s: %s\n", a.name.c_str(), note.c_str());

  InterpolationOptions options;
  options.frames = a.frames;
  options.solver.backend = backend(a.solver);
  options.solver.threads = a.threads;
  options.solver.subspace = a.subspace;
  options.solver.quasi_newton = a.quasi_newton;
  options.solver.remaining_tolerance = a.remaining_tolerance;
  options.stiffness = a.stiffness;
  int not_converged = 0;
  // Collected here rather than taken from interpolate()'s result, so that
  // --solve-frames can stop the animation early by throwing from the callback.
  Interpolation result;
  result.frames.push_back(source.mesh.positions);
  const auto start = std::chrono::steady_clock::now();
  try {
    interpolate(
        source.mesh, target.mesh, pins, options,
        [&](const FrameReport& r, const std::vector<Vec3>& x) {
          result.reports.push_back(r);
          result.frames.push_back(x);
          if (a.energies)
            std::fprintf(stderr,
                         "%s: frame %d t %.6f energy %.9g iterations %d factorizations %d\n",
                         a.name.c_str(), r.frame, r.t, r.solve.final_energy, r.solve.iterations,
                         r.solve.factorizations);
          if (!r.solve.converged) {
            ++not_converged;
            std::fprintf(stderr, "%s: frame %d (t = %.4g) did not converge: %s\n", a.name.c_str(),
                         r.frame, r.t, r.solve.reason.c_str());
          }
          if (a.solve_frames > 0 && static_cast<int>(result.reports.size()) >= a.solve_frames)
            throw StopEarly{};
        });
  } catch (const StopEarly&) {
  }
  const double total =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  const double rss = peak_rss_mib();

  double iterations = 0, factorizations = 0, seconds = 0, fact_s = 0, cg_s = 0, eval_s = 0,
         subspace = 0, quasi_newton = 0, cg = 0, exact = 0;
  for (const FrameReport& r : result.reports) {
    iterations += r.solve.iterations;
    factorizations += r.solve.factorizations;
    seconds += r.seconds;
    fact_s += r.solve.factorization_seconds;
    cg_s += r.solve.solve_seconds;
    eval_s += r.solve.evaluation_seconds;
    subspace += r.solve.subspace_steps;
    quasi_newton += r.solve.quasi_newton_steps;
    cg += r.solve.preconditioned_iterations;
    exact += r.solve.exact_steps;
  }
  const double n = result.reports.size();
  const double per_factorization = factorizations > 0 ? fact_s / factorizations : 0;
  const double per_frame = seconds / n;
  const ShellModel model(source.mesh, {&target.mesh}, options.stiffness);
  const Errors e = worst_errors(model, source.mesh, target.mesh, result);
  // "K/N": K in-between frames of an N-frame animation solved (--solve-frames).
  const std::string frames = a.solve_frames > 0 && a.solve_frames < a.frames - 2
                                 ? std::to_string(a.solve_frames) + "/" + std::to_string(a.frames)
                                 : std::to_string(a.frames);
  std::printf(
      "%-14s %7d %5s %-14s %5.2f %5.2f %8.4f %8.4f %6.2f %7.4f %7.4f %7.4f %6.2f %7.0f %8.4f "
      "%8.4f %8.3f %8.3f %3d %6.2f %5.2f %7.1f %6.2f %5d %6.2f\n",
      a.name.c_str(), source.mesh.vertex_count(), frames.c_str(), a.solver.c_str(), iterations / n,
      factorizations / n, per_frame, per_factorization,
      per_factorization > 0 ? per_frame / per_factorization : 0.0, fact_s / n, cg_s / n, eval_s / n,
      total - seconds, rss, 100 * e.edge, 100 * e.volume, 100 * e.blend_edge, 100 * e.blend_volume,
      not_converged, subspace / n, quasi_newton / n, cg / n, exact / n, e.dented_frames,
      100 * e.folded);
  std::fflush(stdout);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc == 2 && std::strcmp(argv[1], "--header") == 0) {
    print_header();
    return 0;
  }
  Arguments a;
  try {
    if (!parse(argc, argv, a)) {
      std::fprintf(stderr, "%s", kUsage);
      return 2;
    }
    return run(a);
  } catch (const std::exception& error) {
    std::fprintf(stderr, "bench_scale %s: %s\n", a.name.c_str(), error.what());
    return 1;
  }
}
