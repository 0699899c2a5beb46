// Recovery from failed solves (issue 4, "Faults in the solve"): a step that
// does not converge is split into substeps; a substep that still fails at
// the deepest split is restarted from the last good state with heavy
// damping; when that fails too, a SolverError names the frame and the reason.

#include "animation.h"
#include "errors.h"
#include "test_meshes.h"

#include <gtest/gtest.h>

#include <cmath>

namespace shellmorph {
namespace {

const std::vector<int> kLeftFace = {0, 2, 4, 6};  // the unit box's x = 0 side

TriangleMesh pulled_box() {
  TriangleMesh box = unit_box();
  for (Vec3& p : box.positions)
    if (p.x() == 1.0) p.x() = 1.5;
  return box;
}

bool all_finite(const std::vector<Vec3>& x) {
  for (const Vec3& p : x)
    if (!p.allFinite()) return false;
  return true;
}

TEST(Recovery, EasyFramesNeedNoRestart) {
  InterpolationOptions options;
  options.frames = 3;
  const Interpolation result = interpolate(unit_box(), pulled_box(), kLeftFace, options);
  ASSERT_EQ(result.reports.size(), 1u);
  EXPECT_EQ(result.reports[0].solves, 1);
  EXPECT_EQ(result.reports[0].damped_restarts, 0);
}

TEST(Recovery, DampedRestartSolvesWhatSubstepsCannot) {
  // Pulling a side out by half the box in one frame, with one or two
  // iterations a solve, no continuations and no extrapolation: even 1/64 of
  // the step does not converge from the last state, so only restarts get
  // the frame through (every one of the 64 deepest substeps). With
  // extrapolation the line through the last state and the end keyframe
  // starts the substeps close enough to need no restart with two iterations
  // a solve, and one with one (tests/cli/check.sh).
  InterpolationOptions reference;
  reference.frames = 3;
  const Interpolation expected = interpolate(unit_box(), pulled_box(), kLeftFace, reference);
  for (const int iterations : {2, 1}) {
    InterpolationOptions options = reference;
    options.solver.max_iterations = iterations;
    options.continuations = 0;
    options.extrapolate = false;
    const Interpolation result = interpolate(unit_box(), pulled_box(), kLeftFace, options);
    ASSERT_EQ(result.reports.size(), 1u);
    const FrameReport& report = result.reports[0];
    RecordProperty("damped_restarts_" + std::to_string(iterations),
                   std::to_string(report.damped_restarts));
    EXPECT_GE(report.damped_restarts, 1) << iterations;
    EXPECT_LE(report.damped_restarts, 64) << iterations;  // one per deepest substep at most
    EXPECT_GT(report.solves, report.damped_restarts);
    EXPECT_TRUE(report.solve.converged) << report.solve.reason;
    EXPECT_TRUE(std::isfinite(report.solve.final_energy));
    ASSERT_TRUE(all_finite(result.frames[1]));
    // The same minimum as with the default iteration limit.
    EXPECT_LT(largest_distance(result.frames[1], expected.frames[1]), 1e-5) << iterations;
  }
}

TEST(Recovery, ContinuationsFinishWhatTheIterationLimitCut) {
  // The same frame with one iteration a solve: each solve lowers the energy,
  // so it goes on instead of splitting, and converges in 3 continuations.
  InterpolationOptions reference;
  reference.frames = 3;
  const Interpolation expected = interpolate(unit_box(), pulled_box(), kLeftFace, reference);
  InterpolationOptions options = reference;
  options.solver.max_iterations = 1;
  const Interpolation result = interpolate(unit_box(), pulled_box(), kLeftFace, options);
  ASSERT_EQ(result.reports.size(), 1u);
  const FrameReport& report = result.reports[0];
  EXPECT_EQ(report.solves, 1);
  EXPECT_GE(report.continuations, 1);
  EXPECT_LE(report.continuations, options.continuations);
  EXPECT_EQ(report.solve.iterations, 1 + report.continuations);
  EXPECT_EQ(report.damped_restarts, 0);
  EXPECT_TRUE(report.solve.converged) << report.solve.reason;
  EXPECT_LT(largest_distance(result.frames[1], expected.frames[1]), 1e-5);

  // With fewer continuations than it needs, the frame is split instead.
  options.continuations = report.continuations - 1;
  const Interpolation split = interpolate(unit_box(), pulled_box(), kLeftFace, options);
  EXPECT_GT(split.reports[0].solves, 1);
  EXPECT_TRUE(split.reports[0].solve.converged) << split.reports[0].solve.reason;
}

TEST(Recovery, FailedRecoveryNamesTheFrameAndTheReason) {
  // The box turned by 180 degrees about its vertical axis with its x = 0 side
  // pinned: the pins squash that side to a line at t = 1/2 (frame 3 of 7),
  // whatever the other vertices do; on the way there its triangles get so
  // thin that no solve converges, substeps and a restart included.
  const TriangleMesh box = unit_box();
  TriangleMesh turned = box;
  for (Vec3& p : turned.positions) p = Vec3(1 - p.x(), 1 - p.y(), p.z());
  InterpolationOptions options;
  options.frames = 7;
  int solved = 0;
  expect_error_containing<SolverError>(
      [&] {
        interpolate(box, turned, kLeftFace, options,
                    [&](const FrameReport&, const std::vector<Vec3>&) { ++solved; });
      },
      {"frame 3 (t = 0.5): no solution at t = ", "substeps down to 1/64 of the step",
       "damped restart from the last good state: "});
  EXPECT_EQ(solved, 2);  // frames 1 and 2; frame 3 never reaches the caller
}

}  // namespace
}  // namespace shellmorph
