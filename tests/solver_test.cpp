// The solver against stock Ceres on the same cost blocks: the same frames,
// the same energies (the man page documents this tolerance), and the
// properties the solver promises.

#include "solver.h"
#include "animation.h"
#include "errors.h"
#include "keyframes.h"
#include "mesh_io.h"
#include "test_meshes.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <utility>

namespace shellmorph {
namespace {

const std::string kSamples = SHELLMORPH_SAMPLES_DIR;

Interpolation run(const MeshFile& a, const MeshFile& b, const std::vector<int>& pins,
                  SolverBackend backend, int frames) {
  InterpolationOptions options;
  options.frames = frames;
  options.solver.backend = backend;
  return interpolate(a.mesh, b.mesh, pins, options);
}

//! The tube sample bending by 90 degrees, with its pins.
struct TubeSample {
  MeshFile straight, bent;
  std::vector<int> pins;
};

TubeSample tube_sample() {
  TubeSample tube;
  tube.straight = load_keyframe(kSamples + "/tube.obj");
  tube.bent = load_keyframe(kSamples + "/tube_bent90.obj", &tube.straight);
  tube.pins = load_pins({kSamples + "/tube_pins.txt"}, tube.straight);
  return tube;
}

//! Per vertex: one of the tube's pins.
std::vector<bool> pinned(const TubeSample& tube) {
  std::vector<bool> fixed(tube.straight.mesh.vertex_count(), false);
  for (int p : tube.pins) fixed[p] = true;
  return fixed;
}

//! The tube sample's targets at half its bend, default stiffnesses, its pins
//! fixed. Built in place (the model refers to the meshes).
struct HalfBentTube {
  HalfBentTube() = default;
  HalfBentTube(const HalfBentTube&) = delete;
  HalfBentTube& operator=(const HalfBentTube&) = delete;

  TubeSample tube = tube_sample();
  ShellModel model{tube.straight.mesh, {&tube.bent.mesh}, InterpolationOptions{}.stiffness};
  std::vector<bool> fixed = pinned(tube);
  ShellQuantities targets = model.targets({0.5});
};

TEST(Solver, MatchesStockCeresFrameByFrame) {
  const TubeSample tube = tube_sample();
  const MeshFile& straight = tube.straight;
  const MeshFile& bent = tube.bent;
  const std::vector<int>& pins = tube.pins;
  const Interpolation ours = run(straight, bent, pins, SolverBackend::shellmorph, 7);
  const Interpolation ceres = run(straight, bent, pins, SolverBackend::ceres_cgnr, 7);
  ASSERT_EQ(ours.reports.size(), ceres.reports.size());
  for (size_t k = 0; k < ours.reports.size(); ++k) {
    const double e = ours.reports[k].solve.final_energy;
    const double reference = ceres.reports[k].solve.final_energy;
    EXPECT_TRUE(ours.reports[k].solve.converged) << k;
    // Its steps are solved by conjugate gradients with the factor's
    // single-precision copy, never by the exact factor.
    EXPECT_GT(ours.reports[k].solve.preconditioned_iterations, 0) << k;
    EXPECT_EQ(ours.reports[k].solve.exact_steps, 0) << k;
    // Documented: within 1 % of the reference energy (plus 1e-9).
    EXPECT_NEAR(e, reference, 0.01 * reference + 1e-9) << "frame " << k + 1;
    double squared = 0;
    for (size_t v = 0; v < straight.mesh.positions.size(); ++v)
      squared += (ours.frames[k + 1][v] - ceres.frames[k + 1][v]).squaredNorm();
    EXPECT_LT(std::sqrt(squared / straight.mesh.positions.size()), 1e-4 * 4.0) << "frame " << k + 1;
  }
}

//! An icosphere of radius 1, subdivided `levels` times (as bench/make_sphere.py).
TriangleMesh icosphere(int levels) {
  const double t = (1 + std::sqrt(5.0)) / 2;
  TriangleMesh m;
  for (const Vec3& p : {Vec3(-1, t, 0), Vec3(1, t, 0), Vec3(-1, -t, 0), Vec3(1, -t, 0),
                        Vec3(0, -1, t), Vec3(0, 1, t), Vec3(0, -1, -t), Vec3(0, 1, -t),
                        Vec3(t, 0, -1), Vec3(t, 0, 1), Vec3(-t, 0, -1), Vec3(-t, 0, 1)})
    m.positions.push_back(p.normalized());
  m.triangles = {{0, 11, 5}, {0, 5, 1},  {0, 1, 7},   {0, 7, 10}, {0, 10, 11},
                 {1, 5, 9},  {5, 11, 4}, {11, 10, 2}, {10, 7, 6}, {7, 1, 8},
                 {3, 9, 4},  {3, 4, 2},  {3, 2, 6},   {3, 6, 8},  {3, 8, 9},
                 {4, 9, 5},  {2, 4, 11}, {6, 2, 10},  {8, 6, 7},  {9, 8, 1}};
  for (int level = 0; level < levels; ++level) {
    std::map<std::pair<int, int>, int> middle;
    auto mid = [&](int a, int b) {
      const auto key = std::minmax(a, b);
      auto [it, added] = middle.emplace(key, m.vertex_count());
      if (added) m.positions.push_back((m.positions[a] + m.positions[b]).normalized());
      return it->second;
    };
    std::vector<Triangle> refined;
    for (const Triangle& f : m.triangles) {
      const int ab = mid(f[0], f[1]), bc = mid(f[1], f[2]), ca = mid(f[2], f[0]);
      refined.insert(refined.end(), {{f[0], ab, ca}, {f[1], bc, ab}, {f[2], ca, bc}, {ab, bc, ca}});
    }
    m.triangles = refined;
  }
  return m;
}

//! Squashed to 60 % of its height at the same volume.
TriangleMesh squashed_to_60_percent(const TriangleMesh& sphere) {
  TriangleMesh squashed = sphere;
  for (Vec3& p : squashed.positions)
    p = Vec3(p.x() / std::sqrt(0.6), p.y() / std::sqrt(0.6), 0.6 * p.z());
  return squashed;
}

//! Each frame of an interpolation of `sphere` to `squashed` is a minimum: a
//! strict solve from it (no remaining-decrease test, many iterations)
//! lowers its energy by less than 1e-6 of it.
void expect_minima(const TriangleMesh& sphere, const TriangleMesh& squashed,
                   const InterpolationOptions& options, const Interpolation& result) {
  const ShellModel model(sphere, {&squashed}, options.stiffness);
  SolverOptions strict;
  strict.remaining_tolerance = 0;
  strict.max_iterations = 500;
  for (const FrameReport& report : result.reports) {
    FrameSolver solver(model, std::vector<bool>(sphere.vertex_count(), false), 2.0, strict);
    std::vector<Vec3> positions = result.frames[report.frame];
    const FrameResult polished = solver.solve(model.targets({report.t}), positions);
    EXPECT_NEAR(polished.final_energy, report.solve.final_energy, 1e-6 * report.solve.final_energy)
        << "frame " << report.frame;
  }
}

TEST(Solver, SquashedSphereConvergesWithoutSubsteps) {
  // Squashed to 60 % of its height at the same volume, without pins: its
  // targets are not reachable, the residuals stay large and Gauss-Newton
  // converges linearly (and creeps past saddles where the shell buckles).
  // Each frame must converge in one solve, at a minimum. (Not compared with
  // a whole strict interpolation: which minimum the sphere buckles into
  // depends on rounding. With OpenBLAS on one thread and the LM damping
  // carried between solves, such a run fell into another in frame 2, 15 %
  // above the one this run finds, from which a strict solve does not move.)
  const TriangleMesh sphere = icosphere(2);
  const TriangleMesh squashed = squashed_to_60_percent(sphere);
  InterpolationOptions options;
  options.frames = 8;
  const Interpolation result = interpolate(sphere, squashed, {}, options);
  ASSERT_EQ(result.reports.size(), 6u);
  for (const FrameReport& report : result.reports) {
    EXPECT_TRUE(report.solve.converged) << "frame " << report.frame;
    EXPECT_EQ(report.solves, 1) << "frame " << report.frame;
  }
  expect_minima(sphere, squashed, options, result);
}

TEST(Solver, SubspaceStepsSpeedUpLargeResidualsAtTheSameEnergies) {
  // The squashed sphere's residuals stay large: J^T J misses curvature and
  // its steps converge linearly. The steps on the plane of the step and the
  // last move, built from the measured curvatures, must get to the same
  // minimum in fewer iterations. One solve each from the rest shape, with
  // and without them, at nine times. The sphere buckles, and which minimum
  // a solve falls into depends on rounding (with the blocks in the mesh's
  // order t = 0.15, 0.25 and 0.5 met the same one, 28 against 44, 33 against
  // 36 and 27 against 30 iterations; in column order 0.25 and 0.4 to 0.7
  // did, 176 against 194 iterations in all), so the iterations are compared
  // where the two meet the same minimum, which must be at three times or
  // more.
  const TriangleMesh sphere = icosphere(3);
  const TriangleMesh squashed = squashed_to_60_percent(sphere);
  const InterpolationOptions defaults;
  const ShellModel model(sphere, {&squashed}, defaults.stiffness);
  const std::vector<bool> free_vertices(sphere.vertex_count(), false);
  int iterations_with = 0, iterations_without = 0, subspace_steps = 0, same_minimum = 0;
  for (const double t : {0.1, 0.15, 0.2, 0.25, 0.3, 0.4, 0.5, 0.6, 0.7}) {
    FrameResult result[2];
    for (const bool subspace : {true, false}) {
      SolverOptions options;
      options.subspace = subspace;
      options.max_iterations = 1000;
      FrameSolver solver(model, free_vertices, 2.0, options);
      std::vector<Vec3> positions = sphere.positions;
      result[subspace] = solver.solve(model.targets({t}), positions);
      EXPECT_TRUE(result[subspace].converged) << "t = " << t << ": " << result[subspace].reason;
    }
    EXPECT_EQ(result[0].subspace_steps, 0);
    const double e = result[0].final_energy;
    if (std::abs(result[1].final_energy - e) > 1e-6 * e) continue;  // another minimum
    ++same_minimum;
    iterations_with += result[1].iterations;
    iterations_without += result[0].iterations;
    subspace_steps += result[1].subspace_steps;
  }
  EXPECT_GE(same_minimum, 3);
  EXPECT_GT(subspace_steps, 0);
  EXPECT_LT(iterations_with, 0.95 * iterations_without);
}

TEST(Solver, InterpolationWithSubspaceStepsReachesMinima) {
  // Across a whole interpolation of the squashed sphere, each frame solved
  // with subspace steps is a minimum: a strict solve from it (no
  // remaining-decrease test, many iterations) lowers its energy by less than
  // 1e-6 of it.
  const TriangleMesh sphere = icosphere(3);
  const TriangleMesh squashed = squashed_to_60_percent(sphere);
  InterpolationOptions options;
  options.frames = 8;
  const Interpolation with = interpolate(sphere, squashed, {}, options);
  int subspace_steps = 0;
  for (const FrameReport& report : with.reports) {
    EXPECT_TRUE(report.solve.converged) << "frame " << report.frame;
    subspace_steps += report.solve.subspace_steps;
  }
  EXPECT_GT(subspace_steps, 0);
  expect_minima(sphere, squashed, options, with);
}

TEST(Solver, SubspaceStepsLeaveSmallResidualsAlone) {
  // The bent tube's targets are nearly reachable: J^T J is right along its
  // steps, no subspace step is tried, and the frames are the same bit for bit.
  const TubeSample tube = tube_sample();
  const MeshFile& straight = tube.straight;
  const MeshFile& bent = tube.bent;
  const std::vector<int>& pins = tube.pins;
  InterpolationOptions options;
  options.frames = 7;
  const Interpolation with = interpolate(straight.mesh, bent.mesh, pins, options);
  options.solver.subspace = false;
  const Interpolation without = interpolate(straight.mesh, bent.mesh, pins, options);
  for (size_t k = 0; k < with.reports.size(); ++k)
    EXPECT_EQ(with.reports[k].solve.subspace_steps, 0) << "frame " << k + 1;
  EXPECT_EQ(with.frames, without.frames);
}

TEST(Solver, VolumeRowIsHandledExactlyOnThePulledBox) {
  // The pulled box changes volume; with the volume term much stiffer than
  // the others the frames' volumes follow the linear targets closely, as
  // with the dense Ceres solve.
  const TriangleMesh box = unit_box();
  TriangleMesh pulled = box;
  for (Vec3& p : pulled.positions)
    if (p.x() == 1.0) p.x() = 1.5;
  const MeshFile a = make_mesh_file("box", box), b = make_mesh_file("pulled", pulled);
  for (SolverBackend backend :
       {SolverBackend::shellmorph, SolverBackend::ceres_sparse_normal_cholesky}) {
    InterpolationOptions options;
    options.frames = 5;
    options.solver.backend = backend;
    const Interpolation result = interpolate(a.mesh, b.mesh, {0, 2, 4, 6}, options);
    const ShellModel model(box, {&pulled}, options.stiffness);
    for (int k = 1; k < 4; ++k) {
      const ShellQuantities q = measure_shell(model.topology(), result.frames[k]);
      EXPECT_NEAR(q.volumes[0], 1.0 + 0.5 * k / 4.0, 1e-4) << k;
    }
  }
}

TEST(Solver, LaterSolvesStartFromTheDampingTheLastEndedWith) {
  // A solve started at its own minimum stops after one step, at the damping
  // it started with: the damping the solver's last solve ended with, kept
  // within 1e-4 to 1 times initial_damping, or with the carry off
  // initial_damping itself.
  const HalfBentTube half;
  int clamped = 0;
  for (const double initial : {1e-8, 1e-3, 1e-1})
    for (const bool carry : {true, false}) {
      SolverOptions options;
      options.initial_damping = initial;
      options.carry_damping = carry;
      FrameSolver solver(half.model, half.fixed, 4.0, options);
      std::vector<Vec3> x = half.tube.straight.mesh.positions;
      const FrameResult first = solver.solve(half.targets, x);
      ASSERT_TRUE(first.converged) << first.reason;
      ASSERT_GT(first.final_damping, 0);
      const FrameResult again = solver.solve(half.targets, x);
      EXPECT_EQ(again.iterations, 1) << again.reason;
      const double expected =
          carry ? std::clamp(first.final_damping, 1e-4 * initial, initial) : initial;
      EXPECT_EQ(again.final_damping, expected)
          << "initial " << initial << ", first solve ended at " << first.final_damping;
      if (carry && expected != first.final_damping) ++clamped;
    }
  EXPECT_GT(clamped, 0);  // the bounds were met
}

TEST(Solver, ARoundedFactorThatFailsIsFactoredAgainForTheExactSolve) {
  // Rounding takes the exact factor's place (SparseCholesky::solve_rounded).
  // With no conjugate gradients allowed, the rounded copy fails on the
  // matrix it was made from at the first step, so that matrix is factored
  // again and the exact factor solves every step from then on: one more
  // factorization than steps, each step exact, and the same minimum as the
  // default solve.
  const HalfBentTube half;
  SolverOptions options;
  options.max_iterations = 60;
  FrameSolver solver(half.model, half.fixed, 4.0, options);
  std::vector<Vec3> x = half.tube.straight.mesh.positions;
  const FrameResult usual = solver.solve(half.targets, x);
  ASSERT_TRUE(usual.converged) << usual.reason;
  EXPECT_EQ(usual.exact_steps, 0);
  options.max_conjugate_gradients = 0;
  FrameSolver plain(half.model, half.fixed, 4.0, options);
  std::vector<Vec3> y = half.tube.straight.mesh.positions;
  const FrameResult exact = plain.solve(half.targets, y);
  ASSERT_TRUE(exact.converged) << exact.reason;
  EXPECT_EQ(exact.exact_steps, exact.iterations);
  EXPECT_EQ(exact.factorizations, exact.iterations + 1) << "the first step's twice";
  EXPECT_NEAR(exact.final_energy, usual.final_energy, 1e-3 * usual.final_energy);
}

TEST(Solver, ResumedSolvesGoOnWithTheirFactor) {
  // The tube bending from straight to half its bend, two iterations a solve:
  // each solve that stops at the limit is gone on with, by resume() (with
  // the factor, damping and decreases it ended with) or by a fresh solve().
  // Both reach the minimum of one solve with the default limit; resuming
  // refactors less, and some of its solves not at all.
  const HalfBentTube half;
  const double scale = length_scale(half.tube.straight.mesh);
  FrameSolver reference(half.model, half.fixed, scale);
  std::vector<Vec3> expected = half.tube.straight.mesh.positions;
  ASSERT_TRUE(reference.solve(half.targets, expected).converged);

  std::map<bool, int> factorizations, solves, unfactored;
  for (const bool resume : {true, false}) {
    SolverOptions options;
    options.max_iterations = 2;
    FrameSolver solver(half.model, half.fixed, scale, options);
    std::vector<Vec3> x = half.tube.straight.mesh.positions;
    FrameResult r = solver.solve(half.targets, x);
    ASSERT_FALSE(r.converged) << "the test needs a solve that stops at the limit";
    for (int k = 0; k < 50 && !r.converged; ++k) {
      r = resume ? solver.resume(half.targets, x) : solver.solve(half.targets, x);
      factorizations[resume] += r.factorizations;
      ++solves[resume];
      if (r.factorizations == 0) ++unfactored[resume];
    }
    ASSERT_TRUE(r.converged) << r.reason;
    EXPECT_LT(largest_distance(x, expected), 1e-5 * scale) << "resume " << resume;
  }
  EXPECT_EQ(unfactored[false], 0);  // a fresh solve factors at its first step
  EXPECT_GT(unfactored[true], 0);
  EXPECT_LT(factorizations[true], factorizations[false]);
  RecordProperty("solves_resumed", solves[true]);
  RecordProperty("solves_fresh", solves[false]);
}

TEST(Solver, RejectsInvalidOptions) {
  const TriangleMesh box = unit_box();
  const ShellModel model(box, {&box}, Stiffness{});
  SolverOptions options;
  options.max_iterations = 0;
  EXPECT_THROW(FrameSolver(model, std::vector<bool>(8, false), 1.0, options), SolverError);
  EXPECT_THROW(FrameSolver(model, std::vector<bool>(8, false), 0.0, SolverOptions{}), SolverError);
  options = SolverOptions{};
  options.remaining_tolerance = -1;
  EXPECT_THROW(FrameSolver(model, std::vector<bool>(8, false), 1.0, options), SolverError);
}

TEST(Solver, StopsAtOnceWhenEveryVertexIsFixed) {
  const TriangleMesh box = unit_box();
  const ShellModel model(box, {&box}, Stiffness{});
  FrameSolver solver(model, std::vector<bool>(8, true), 1.0);
  std::vector<Vec3> x = box.positions;
  const FrameResult r = solver.solve(model.targets({0.0}), x);
  EXPECT_TRUE(r.converged);
  EXPECT_EQ(r.factorizations, 0);
  EXPECT_EQ(x, box.positions);
}

TEST(Solver, EnergyIsTheShellEnergyForEveryBackend) {
  // first_guess picks its start by FrameSolver::energy: it must be the
  // model's energy against the targets given, not the last solve's.
  const TriangleMesh box = grid_box(2);
  TriangleMesh pulled = box;
  for (Vec3& p : pulled.positions) p.x() *= 1.4;
  const ShellModel model(box, {&pulled}, Stiffness{});
  std::vector<Vec3> x = box.positions;
  for (size_t v = 0; v < x.size(); ++v) x[v] += 0.02 * Vec3(std::sin(1.0 + v), 0, std::cos(v));
  for (const SolverBackend backend : {SolverBackend::shellmorph, SolverBackend::ceres_cgnr,
                                      SolverBackend::ceres_sparse_normal_cholesky}) {
    SolverOptions options;
    options.backend = backend;
    FrameSolver solver(model, std::vector<bool>(box.vertex_count(), false), 1.0, options);
    std::vector<Vec3> solved = box.positions;
    solver.solve(model.targets({0.7}), solved);
    for (const double t : {0.3, 0.9}) {
      const double expected = shell_energy(model, model.targets({t}), x).total();
      EXPECT_GT(expected, 0);
      EXPECT_NEAR(solver.energy(model.targets({t}), x), expected, 1e-12 * expected)
          << static_cast<int>(backend) << " t = " << t;
    }
  }
}

TEST(Solver, ExampleWeightsMatchStockCeres) {
  // A partial drag of a 3 x 3 box toward its pulled example, weights free:
  // the same alpha and energy as ceres::Solve on the ExampleWeightsCost blocks.
  const TriangleMesh box = grid_box(3);
  TriangleMesh pulled = box;
  for (Vec3& p : pulled.positions) p.x() *= 1.5;
  const ShellModel model(box, {&pulled}, Stiffness{});
  std::vector<bool> fixed(box.vertex_count(), false);
  std::vector<Vec3> start = box.positions;
  for (int v = 0; v < box.vertex_count(); ++v) {
    const Vec3& p = box.positions[v];
    if (p.x() == 0) fixed[v] = true;
    if (p.x() == 1 && p.y() < 0.5) {
      fixed[v] = true;
      start[v].x() = 1.2;
    }
  }
  std::vector<Vec3> ours = start, reference = start;
  std::vector<double> our_alpha = {0}, reference_alpha = {0};
  SolverOptions options;
  options.max_iterations = 200;
  FrameSolver solver(model, fixed, length_scale(box), options);
  const FrameResult a = solver.solve_weights(our_alpha, ours);
  options.backend = SolverBackend::ceres_cgnr;
  FrameSolver ceres(model, fixed, length_scale(box), options);
  const FrameResult b = ceres.solve_weights(reference_alpha, reference);
  EXPECT_TRUE(a.converged) << a.reason;
  EXPECT_NEAR(a.final_energy, b.final_energy, 0.01 * b.final_energy + 1e-9);
  EXPECT_NEAR(our_alpha[0], reference_alpha[0], 1e-3);
  EXPECT_GT(our_alpha[0], 0.1);
  // With the weights unknown every step is solved by the exact factor.
  EXPECT_GT(a.exact_steps, 0);
  EXPECT_LE(a.exact_steps, a.iterations);
  EXPECT_EQ(a.preconditioned_iterations, 0);
  std::printf("alpha %.6f (Ceres %.6f), E %.6g (Ceres %.6g), %d iterations (Ceres %d)\n",
              our_alpha[0], reference_alpha[0], a.final_energy, b.final_energy, a.iterations,
              b.iterations);
}

TEST(Solver, ConjugateGradientLimitsGrowOnlyForCostlyFactorizations) {
  // Up to 500 flops a factor entry (every mesh of bench/scale.sh up to 26k
  // vertices) the limits stay; beyond, they grow with the flops per entry.
  EXPECT_EQ(conjugate_gradient_scale(1.09e9, 5.3e6), 1.0);           // the camel: 205
  EXPECT_EQ(conjugate_gradient_scale(4.46e9, 9.86e6), 1.0);          // the 10k sphere: 452
  EXPECT_DOUBLE_EQ(conjugate_gradient_scale(1.05e11, 1.2e8), 1.75);  // the 100k tube: 875
  EXPECT_DOUBLE_EQ(conjugate_gradient_scale(2e6, 1e3), 4.0);
  EXPECT_EQ(conjugate_gradient_scale(0, 1e3), 1.0) << "CHOLMOD's own factorization: no estimate";
  EXPECT_EQ(conjugate_gradient_scale(1e6, 0), 1.0);
}

TEST(Solver, QuasiNewtonStepsEndSolvesAtTheSameEnergies) {
  // The squashed sphere's residuals stay large, so its solves end on
  // quasi-Newton steps; with them each frame must end within 1e-6 of the
  // energy that Gauss-Newton steps alone reach (the man page's tolerance,
  // SOLVER AND CONVERGENCE), and without them none is taken.
  const TriangleMesh sphere = icosphere(2);
  const TriangleMesh squashed = squashed_to_60_percent(sphere);
  Interpolation result[2];
  for (const bool quasi_newton : {false, true}) {
    InterpolationOptions options;
    options.frames = 8;
    options.solver.quasi_newton = quasi_newton;
    result[quasi_newton] = interpolate(sphere, squashed, {}, options);
  }
  ASSERT_EQ(result[0].reports.size(), result[1].reports.size());
  int steps = 0;
  for (size_t i = 0; i < result[0].reports.size(); ++i) {
    const FrameResult& without = result[0].reports[i].solve;
    const FrameResult& with = result[1].reports[i].solve;
    EXPECT_TRUE(with.converged) << "frame " << i + 1 << ": " << with.reason;
    EXPECT_EQ(without.quasi_newton_steps, 0);
    EXPECT_NEAR(with.final_energy, without.final_energy, 1e-6 * without.final_energy)
        << "frame " << i + 1;
    steps += with.quasi_newton_steps;
  }
  EXPECT_GT(steps, 0);
}

}  // namespace
}  // namespace shellmorph
