// Interpolation end to end in the library: keyframes reproduced exactly,
// the bent-tube samples against their exact in-betweens, pins, rigid
// placement when pins leave motions free.

#include "animation.h"
#include "errors.h"
#include "keyframes.h"
#include "quality.h"
#include "test_meshes.h"

#include <gtest/gtest.h>

#include <cmath>

namespace shellmorph {
namespace {

const std::string kSamples = SHELLMORPH_SAMPLES_DIR;
constexpr double kTubeLength = 4.0;

double rms_distance(const std::vector<Vec3>& a, const std::vector<Vec3>& b) {
  double sum = 0;
  for (size_t v = 0; v < a.size(); ++v) sum += (a[v] - b[v]).squaredNorm();
  return std::sqrt(sum / a.size());
}

std::vector<Vec3> linear_blend(const TriangleMesh& a, const TriangleMesh& b, double t) {
  std::vector<Vec3> x(a.positions.size());
  for (size_t v = 0; v < x.size(); ++v) x[v] = (1 - t) * a.positions[v] + t * b.positions[v];
  return x;
}

struct TubeCase {
  const char* bent;   // keyframe: the tube bent by phi
  const char* exact;  // the exact in-between at t = 1/2: bent by phi / 2
};

class BentTube : public ::testing::TestWithParam<TubeCase> {};

TEST_P(BentTube, MiddleFrameIsTheHalfBentTube) {
  const MeshFile straight = load_keyframe(kSamples + "/tube.obj");
  const MeshFile bent = load_keyframe(kSamples + "/" + GetParam().bent, &straight);
  const MeshFile exact = load_keyframe(kSamples + "/" + GetParam().exact, &straight);
  const std::vector<int> pins = load_pins({kSamples + "/tube_pins.txt"}, straight);
  InterpolationOptions options;
  options.frames = 9;
  const Interpolation result = interpolate(straight.mesh, bent.mesh, pins, options);
  ASSERT_EQ(result.frames.size(), 9u);
  for (const FrameReport& r : result.reports) EXPECT_TRUE(r.solve.converged) << r.frame;

  const double error = rms_distance(result.frames[4], exact.mesh.positions) / kTubeLength;
  const double linear =
      rms_distance(linear_blend(straight.mesh, bent.mesh, 0.5), exact.mesh.positions) / kTubeLength;
  RecordProperty("relative_error", std::to_string(error));
  RecordProperty("linear_relative_error", std::to_string(linear));
  EXPECT_LT(error, 0.01);
  EXPECT_GT(linear, 10 * error);
}

INSTANTIATE_TEST_SUITE_P(Samples, BentTube,
                         ::testing::Values(TubeCase{"tube_bent180.obj", "tube_bent90.obj"},
                                           TubeCase{"tube_bent90.obj", "tube_bent45.obj"}),
                         [](const ::testing::TestParamInfo<TubeCase>& info) {
                           std::string name = info.param.bent;      // "tube_bent180.obj"
                           return name.substr(5, name.size() - 9);  // "bent180"
                         });

TEST(Animation, KeyframesAreReproducedBitForBit) {
  const MeshFile straight = load_keyframe(kSamples + "/tube.obj");
  const MeshFile bent = load_keyframe(kSamples + "/tube_bent90.obj", &straight);
  const std::vector<int> pins = load_pins({kSamples + "/tube_pins.txt"}, straight);
  InterpolationOptions options;
  options.frames = 4;
  const Interpolation result = interpolate(straight.mesh, bent.mesh, pins, options);
  ASSERT_EQ(result.frames.size(), 4u);
  EXPECT_EQ(result.reports.size(), 2u);
  for (size_t v = 0; v < straight.mesh.positions.size(); ++v) {
    EXPECT_EQ(result.frames.front()[v], straight.mesh.positions[v]);
    EXPECT_EQ(result.frames.back()[v], bent.mesh.positions[v]);
  }
  // Pins sit on the straight line between their keyframe positions.
  for (int k = 1; k < 3; ++k) {
    const double t = k / 3.0;
    for (int v : pins)
      EXPECT_LT((result.frames[k][v] -
                 ((1 - t) * straight.mesh.positions[v] + t * bent.mesh.positions[v]))
                    .norm(),
                1e-15);
  }
}

TEST(Animation, TwoFramesAreJustTheKeyframes) {
  const TriangleMesh box = unit_box();
  InterpolationOptions options;
  options.frames = 2;
  const Interpolation result = interpolate(box, box, {}, options);
  ASSERT_EQ(result.frames.size(), 2u);
  EXPECT_TRUE(result.reports.empty());
}

TEST(Animation, FramesMatchTheirTargetsCloselyOnThePulledBox) {
  TriangleMesh pulled = unit_box();
  for (Vec3& p : pulled.positions)
    if (p.x() == 1.0) p.x() = 1.5;
  const TriangleMesh box = unit_box();
  InterpolationOptions options;
  options.frames = 5;
  const Interpolation result = interpolate(box, pulled, {0, 2, 4, 6}, options);
  const ShellModel model(box, {&pulled}, options.stiffness);
  for (int k = 1; k < 4; ++k) {
    const FrameQuality q = measure_quality(model, model.targets({k / 4.0}), result.frames[k]);
    // Pulling a face is consistent with linear targets: all but exact.
    EXPECT_LT(q.edge_length_error, 1e-3) << k;
    EXPECT_LT(q.volume_error, 1e-3) << k;
    // The pulled face's vertices move along x only.
    for (int v : {1, 3, 5, 7}) EXPECT_NEAR(result.frames[k][v].x(), 1.0 + 0.5 * k / 4.0, 1e-3);
  }
}

TEST(Animation, WithoutPinsFramesFollowTheRigidInterpolation) {
  // Target = source turned by 120 degrees about z and moved: every frame is
  // the box itself, turned by t * 120 degrees about the blended centroid.
  const TriangleMesh box = unit_box();
  TriangleMesh turned = box;
  const Eigen::Matrix3d r = Eigen::AngleAxisd(2 * M_PI / 3, Vec3::UnitZ()).toRotationMatrix();
  for (Vec3& p : turned.positions) p = r * p + Vec3(2, 1, 0);
  for (const std::vector<int>& pins : {std::vector<int>{}, std::vector<int>{0}}) {
    InterpolationOptions options;
    options.frames = 7;
    const Interpolation result = interpolate(box, turned, pins, options);
    for (const FrameReport& report : result.reports) {
      EXPECT_TRUE(report.solve.converged) << report.frame;
      EXPECT_TRUE(std::isfinite(report.solve.final_energy));
    }
    const std::vector<Vec3>& middle = result.frames[3];
    for (size_t i = 0; i < 8; ++i)
      for (size_t j = i + 1; j < 8; ++j)  // still the unit box: rigid
        EXPECT_NEAR((middle[i] - middle[j]).norm(), (box.positions[i] - box.positions[j]).norm(),
                    1e-6);
    if (pins.empty()) {
      const Eigen::Matrix3d half = Eigen::AngleAxisd(M_PI / 3, Vec3::UnitZ()).toRotationMatrix();
      const Vec3 center = Vec3(0.5, 0.5, 0.5) +
                          0.5 * (r * Vec3(0.5, 0.5, 0.5) + Vec3(2, 1, 0) - Vec3(0.5, 0.5, 0.5));
      for (size_t v = 0; v < 8; ++v)
        EXPECT_LT((middle[v] - (half * (box.positions[v] - Vec3(0.5, 0.5, 0.5)) + center)).norm(),
                  1e-6);
    }
  }
}

}  // namespace
}  // namespace shellmorph

namespace shellmorph {
namespace {

//! Straight to 90 degrees of the tube sample's 180-degree bend in one frame,
//! with at most 15 iterations a solve and no continuations: expects the
//! frame converged, near the sample bent by 90 degrees, and returns its
//! solves (more than one: it was solved in substeps).
int bend_90_degrees_in_one_frame(bool extrapolate) {
  const MeshFile straight = load_keyframe(kSamples + "/tube.obj");
  const MeshFile bent = load_keyframe(kSamples + "/tube_bent180.obj", &straight);
  const MeshFile exact = load_keyframe(kSamples + "/tube_bent90.obj", &straight);
  const std::vector<int> pins = load_pins({kSamples + "/tube_pins.txt"}, straight);
  InterpolationOptions options;
  options.frames = 3;
  options.solver.max_iterations = 15;
  options.continuations = 0;
  options.extrapolate = extrapolate;
  const Interpolation result = interpolate(straight.mesh, bent.mesh, pins, options);
  if (result.reports.size() != 1u) {
    ADD_FAILURE() << result.reports.size() << " frames solved instead of 1";
    return 0;
  }
  EXPECT_TRUE(result.reports[0].solve.converged);
  EXPECT_LT(rms_distance(result.frames[1], exact.mesh.positions) / kTubeLength, 0.01);
  return result.reports[0].solves;
}

TEST(Animation, LargeStepsAreSolvedInSubsteps) {
  // Too far for one solve from the straight tube (it takes about 24
  // iterations), fine in halves. Without extrapolation, so that the first
  // frame starts from the straight tube, not from the keyframes'
  // as-rigid-as-possible blend (next test).
  EXPECT_GT(bend_90_degrees_in_one_frame(false), 1);
}

TEST(Animation, FirstFrameStartsFromTheAsRigidAsPossibleBlend) {
  // With extrapolation the first frame may start from the keyframes'
  // as-rigid-as-possible blend, which bends the tube (its other candidates,
  // the straight tube and the linear blend of the keyframes, need
  // substeps), and one solve of 15 iterations does.
  EXPECT_EQ(bend_90_degrees_in_one_frame(true), 1);
}

}  // namespace
}  // namespace shellmorph

namespace shellmorph {
namespace {

TEST(Animation, TimingCurveMovesFramesAlongT) {
  TriangleMesh pulled = unit_box();
  for (Vec3& p : pulled.positions)
    if (p.x() == 1.0) p.x() = 1.5;
  InterpolationOptions options;
  options.frames = 5;
  options.timing = Easing::parse("in");
  const Interpolation result = interpolate(unit_box(), pulled, {0, 2, 4, 6}, options);
  ASSERT_EQ(result.reports.size(), 3u);
  for (const FrameReport& r : result.reports) {
    EXPECT_DOUBLE_EQ(r.t, options.timing(r.frame / 4.0));
    // The pulled face sits where t says, not where k/(N-1) would put it.
    EXPECT_NEAR(result.frames[r.frame][1].x(), 1.0 + 0.5 * r.t, 1e-3);
  }
  EXPECT_LT(result.reports[0].t, 0.25);
  EXPECT_EQ(result.frames.back(), pulled.positions);
}

}  // namespace
}  // namespace shellmorph

namespace shellmorph {
namespace {

//! Largest change of any vertex-to-vertex distance from the unit box's.
double distortion(const std::vector<Vec3>& x) {
  const TriangleMesh box = unit_box();
  double worst = 0;
  for (size_t i = 0; i < x.size(); ++i)
    for (size_t j = i + 1; j < x.size(); ++j)
      worst = std::max(
          worst, std::abs((x[i] - x[j]).norm() - (box.positions[i] - box.positions[j]).norm()));
  return worst;
}

TEST(Animation, RigidPinGroupsTurnInsteadOfCollapsing) {
  // The box turned by 180 degrees about its vertical axis, held by its x = 0
  // face: plain pins squash that face to a line at mid-time (its triangles
  // collapse, so no frame can be solved there), a rigid group turns it, and
  // the whole box stays a box.
  const TriangleMesh box = unit_box();
  TriangleMesh turned = box;
  for (Vec3& p : turned.positions) p = Vec3(1 - p.x(), 1 - p.y(), p.z());
  const std::vector<int> face = {0, 2, 4, 6};

  InterpolationOptions plain;
  plain.frames = 7;
  EXPECT_THROW(interpolate(box, turned, face, plain), SolverError);

  InterpolationOptions rigid = plain;
  rigid.rigid_pin_groups = {face};
  const Interpolation result = interpolate(box, turned, {}, rigid);
  for (int k = 1; k < 6; ++k) EXPECT_LT(distortion(result.frames[k]), 1e-3) << "frame " << k;
  // At mid-time the face has turned by 90 degrees about the vertical axis.
  const Vec3 normal = (result.frames[3][2] - result.frames[3][0])
                          .cross(result.frames[3][4] - result.frames[3][0])
                          .normalized();
  EXPECT_NEAR(std::abs(normal.y()), 1.0, 1e-9);
}

TEST(Animation, RigidPinGroupNeedsThreeVerticesOffALine) {
  const TriangleMesh box = unit_box();
  InterpolationOptions options;
  options.rigid_pin_groups = {{0, 1}};
  options.rigid_pin_group_names = {"handle.txt"};
  expect_error_containing<InputError>([&] { interpolate(box, box, {}, options); },
                                      {"handle.txt", "three vertices"});
}

}  // namespace
}  // namespace shellmorph

namespace shellmorph {
namespace {

TriangleMesh box_pulled_by(double amount) {
  TriangleMesh box = unit_box();
  for (Vec3& p : box.positions)
    if (p.x() == 1.0) p.x() = 1.0 + amount;
  return box;
}

TEST(Animation, SequencesPassThroughEveryKeyframe) {
  const TriangleMesh k0 = unit_box(), k1 = box_pulled_by(0.5), k2 = box_pulled_by(0.2);
  InterpolationOptions options;
  options.frames = 4;  // per segment
  const Interpolation result = interpolate_sequence({&k0, &k1, &k2}, {0, 2, 4, 6}, options);
  ASSERT_EQ(result.frames.size(), 7u);
  ASSERT_EQ(scheduled_frame_count(3, options), 7);
  EXPECT_EQ(result.frames[0], k0.positions);
  EXPECT_EQ(result.frames[3], k1.positions);
  EXPECT_EQ(result.frames[6], k2.positions);
  ASSERT_EQ(result.reports.size(), 4u);  // frames 1, 2 and 4, 5
  const double expected_x[7] = {1.0, 1.0 + 0.5 / 3, 1.0 + 1.0 / 3, 1.5, 1.4, 1.3, 1.2};
  for (const FrameReport& r : result.reports) {
    EXPECT_EQ(r.segment, r.frame < 3 ? 0 : 1);
    EXPECT_TRUE(r.solve.converged);
    EXPECT_NEAR(result.frames[r.frame][1].x(), expected_x[r.frame], 1e-3) << r.frame;
  }
}

TEST(Animation, KeyframeTimesPlaceFramesAtTheFrameRate) {
  const TriangleMesh k0 = unit_box(), k1 = box_pulled_by(0.5), k2 = box_pulled_by(0.2);
  InterpolationOptions options;
  options.keyframe_times = {0.0, 0.5, 1.5};
  options.fps = 4;  // frames every 0.25 s: keyframes at frames 0, 2 and 6
  const Interpolation result = interpolate_sequence({&k0, &k1, &k2}, {0, 2, 4, 6}, options);
  ASSERT_EQ(result.frames.size(), 7u);
  EXPECT_EQ(result.frames[2], k1.positions);
  EXPECT_EQ(result.frames[6], k2.positions);
  EXPECT_NEAR(result.frames[1][1].x(), 1.25, 1e-3);
  EXPECT_NEAR(result.frames[4][1].x(), 1.35, 1e-3);
  options.keyframe_times = {0.0, 0.3, 1.5};  // 0.3 s is not on the 0.25 s grid
  EXPECT_THROW(interpolate_sequence({&k0, &k1, &k2}, {}, options), UsageError);
  options.keyframe_times = {0.0, 1.0};  // two times, three keyframes
  EXPECT_THROW(interpolate_sequence({&k0, &k1, &k2}, {}, options), UsageError);
}

TEST(Animation, RestMeshWeightsEverySegment) {
  const TriangleMesh k0 = unit_box(), k1 = box_pulled_by(0.5);
  InterpolationOptions options;
  options.frames = 5;
  const TriangleMesh rest = unit_box();
  options.rest = &rest;
  const Interpolation result = interpolate_sequence({&k0, &k1}, {0, 2, 4, 6}, options);
  for (const FrameReport& r : result.reports)
    EXPECT_NEAR(result.frames[r.frame][1].x(), 1.0 + 0.5 * r.t, 1e-3) << r.frame;
}

}  // namespace
}  // namespace shellmorph
