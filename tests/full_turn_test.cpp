// Full turns (issue 7): tubes bent by 270 and 300 degrees, a square bar
// twisted by 180 and 360 degrees, and dihedral angles that pass through
// +-pi along a keyframe sequence. Each case checks the interpolation against
// what the shape should do (the exact in-between where it is known; kept
// cross-sections, a growing twist otherwise), checks that no frame flips a
// triangle or passes through itself, and prints the linear blend's figures
// next to ours (also as test properties in the XML report).

#include "animation.h"
#include "full_turn_meshes.h"
#include "geometry.h"
#include "keyframes.h"
#include "mesh_check.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <utility>

namespace shellmorph {
namespace {

using Frames = std::vector<std::vector<Vec3>>;

constexpr double kDegree = M_PI / 180;

double rms_distance(const std::vector<Vec3>& a, const std::vector<Vec3>& b) {
  double sum = 0;
  for (size_t v = 0; v < a.size(); ++v) sum += (a[v] - b[v]).squaredNorm();
  return std::sqrt(sum / a.size());
}

//! The linear blend of two keyframes in `count` frames, t = k / (count - 1).
Frames linear_frames(const TriangleMesh& a, const TriangleMesh& b, int count) {
  Frames frames;
  for (int k = 0; k < count; ++k) {
    const double t = static_cast<double>(k) / (count - 1);
    std::vector<Vec3> x(a.positions.size());
    for (size_t v = 0; v < x.size(); ++v) x[v] = (1 - t) * a.positions[v] + t * b.positions[v];
    frames.push_back(std::move(x));
  }
  return frames;
}

std::string percent(double fraction) {
  char text[32];
  std::snprintf(text, sizeof text, "%.3f%%", 100 * fraction);
  return text;
}

void record(const std::string& key, double value) {
  ::testing::Test::RecordProperty(key, std::to_string(value));
}

Vec3 triangle_normal(const std::vector<Vec3>& x, const Triangle& t) {
  return (x[t[1]] - x[t[0]]).cross(x[t[2]] - x[t[0]]);
}

struct Flips {
  int count = 0;
  int first_frame = -1;
};

//! Triangles whose orientation reverses between consecutive frames (their
//! normals more than 90 degrees apart) or that shrink below a tenth of their
//! rest area, counted over all frames, with the frame of the first.
Flips triangle_flips(const TriangleMesh& mesh, const Frames& frames) {
  Flips flips;
  for (size_t k = 1; k < frames.size(); ++k) {
    for (const Triangle& t : mesh.triangles) {
      const Vec3 before = triangle_normal(frames[k - 1], t), now = triangle_normal(frames[k], t);
      const double rest_area = triangle_normal(frames.front(), t).norm();
      if (before.dot(now) <= 0 || now.norm() < 0.1 * rest_area) {
        if (flips.count++ == 0) flips.first_frame = static_cast<int>(k);
      }
    }
  }
  return flips;
}

//! Largest relative deviation of any ring vertex's distance to its ring's
//! centroid from `radius`, over all rings of one frame.
double worst_ring_radius_deviation(const std::vector<Vec3>& x, const TubeShape& shape) {
  double worst = 0;
  for (int r = 0; r < shape.rings; ++r) {
    const std::vector<int> ring = ring_vertices(r, shape.segments);
    Vec3 centroid = Vec3::Zero();
    for (int v : ring) centroid += x[v];
    centroid /= ring.size();
    for (int v : ring)
      worst = std::max(worst, std::abs((x[v] - centroid).norm() / shape.radius - 1));
  }
  return worst;
}

// ---------------------------------------------------------------------------
// Bent tubes

TEST(FullTurnMeshes, TubeMatchesTheSamples) {
  // The generator is the samples' (make_samples.py), so the tests here and
  // the 90/180-degree samples are one family.
  const MeshFile sample = load_keyframe(SHELLMORPH_SAMPLES_DIR "/tube_bent180.obj");
  const TriangleMesh tube = bent_tube(M_PI);
  ASSERT_EQ(tube.triangles, sample.mesh.triangles);
  ASSERT_EQ(tube.positions.size(), sample.mesh.positions.size());
  for (size_t v = 0; v < tube.positions.size(); ++v)  // OBJ read in single precision
    EXPECT_LT((tube.positions[v] - sample.mesh.positions[v]).norm(), 1e-6) << v;
  const MeshFile pins_mesh = load_keyframe(SHELLMORPH_SAMPLES_DIR "/tube.obj");
  EXPECT_EQ(tube_end_pins(), load_pins({SHELLMORPH_SAMPLES_DIR "/tube_pins.txt"}, pins_mesh));
}

struct BentTubeCase {
  const char* name;
  int degrees;
  Stiffness stiffness;
  double bound;  // on the mid-time RMS distance to the exact in-between, / length
};

class FullTurnTube : public ::testing::TestWithParam<BentTubeCase> {};

TEST_P(FullTurnTube, FramesFollowTheTubeBentByTPhi) {
  const BentTubeCase& c = GetParam();
  const TubeShape shape;
  const double phi = c.degrees * kDegree;
  const TriangleMesh straight = bent_tube(0, shape), bent = bent_tube(phi, shape);
  InterpolationOptions options;
  options.frames = 9;
  options.stiffness = c.stiffness;
  const Interpolation result = interpolate(straight, bent, tube_end_pins(shape), options);
  ASSERT_EQ(result.frames.size(), 9u);
  const Frames linear = linear_frames(straight, bent, 9);

  int solves = 0, iterations = 0;
  for (const FrameReport& r : result.reports) {
    EXPECT_TRUE(r.solve.converged) << "frame " << r.frame << ": " << r.solve.reason;
    solves += r.solves;
    iterations += r.solve.iterations;
  }
  double worst_error = 0, worst_radius = 0, worst_linear_radius = 0;
  std::printf("%s: frame  t      error    linear  radius_dev  linear_radius_dev\n", c.name);
  for (int k = 0; k < 9; ++k) {
    const double t = k / 8.0;
    const std::vector<Vec3> exact = bent_tube(t * phi, shape).positions;
    const double error = rms_distance(result.frames[k], exact) / shape.length;
    const double radius = worst_ring_radius_deviation(result.frames[k], shape);
    const double linear_radius = worst_ring_radius_deviation(linear[k], shape);
    worst_error = std::max(worst_error, error);
    worst_radius = std::max(worst_radius, radius);
    worst_linear_radius = std::max(worst_linear_radius, linear_radius);
    std::printf("%s: %5d  %.3f  %7s  %8s  %9s  %9s\n", c.name, k, t, percent(error).c_str(),
                percent(rms_distance(linear[k], exact) / shape.length).c_str(),
                percent(radius).c_str(), percent(linear_radius).c_str());
  }
  const std::vector<Vec3> half = bent_tube(phi / 2, shape).positions;
  const double error = rms_distance(result.frames[4], half) / shape.length;
  const double linear_error = rms_distance(linear[4], half) / shape.length;
  const Flips flips = triangle_flips(straight, result.frames);
  const Flips linear_flips = triangle_flips(straight, linear);
  const std::vector<int> crossing = self_intersecting_frames(straight, result.frames);
  const std::vector<int> linear_crossing = self_intersecting_frames(straight, linear);
  std::printf(
      "%s: mid-time error %s of the length (linear blend %s), worst frame %s; ring radius "
      "within %s (linear %s); %d flips (linear %d); self-intersecting frames: '%s' (linear "
      "'%s'); %d solves, %d iterations\n",
      c.name, percent(error).c_str(), percent(linear_error).c_str(), percent(worst_error).c_str(),
      percent(worst_radius).c_str(), percent(worst_linear_radius).c_str(), flips.count,
      linear_flips.count, format_frame_list(crossing).c_str(),
      format_frame_list(linear_crossing).c_str(), solves, iterations);
  record("mid_time_error", error);
  record("linear_mid_time_error", linear_error);
  record("worst_frame_error", worst_error);
  record("worst_ring_radius_deviation", worst_radius);
  record("linear_worst_ring_radius_deviation", worst_linear_radius);

  EXPECT_LT(error, c.bound);
  EXPECT_GT(linear_error, 10 * error);
  EXPECT_LT(worst_radius, 0.05);  // cross-sections stay circles of the tube's radius
  EXPECT_EQ(flips.count, 0) << "first in frame " << flips.first_frame;
  EXPECT_TRUE(crossing.empty()) << "frames " << format_frame_list(crossing);
}

// The figures (0.8 % at 270 degrees, 1.0 % at 300) hold for bend 0.1
// and stiffer (measured at mid-time, 270 / 300 degrees: bend 1e-4 0.79 / 1.06 %,
// 1e-3 0.85 / 1.12 %, 0.01 0.90 / 1.17 %, 0.1 0.63 / 0.81 %, 1 0.15 / 0.18 %).
// With the default bend 0.001 the energy's own minimum is at 0.849 % and
// 1.120 %, whatever the frame count, tolerances or start: solved from the
// exact in-between it ends at the same minimum, and the Ceres backend
// agrees. The exact in-between is not the minimum because the face
// diagonals' lengths are not linear in the bend (97 % of the exact
// in-between's energy is theirs); stiffer bending follows the dihedral
// angles, which are. So the default cases are held to their own measured
// minimum (plus a margin), the bend-0.1 cases to the figures.
constexpr Stiffness kDefault{};
constexpr Stiffness kStiffBending{1.0, 0.1, 1000.0};

INSTANTIATE_TEST_SUITE_P(
    FullTurn, FullTurnTube,
    ::testing::Values(BentTubeCase{"bent270_default", 270, kDefault, 0.009},
                      BentTubeCase{"bent300_default", 300, kDefault, 0.012},
                      BentTubeCase{"bent270_bend0.1", 270, kStiffBending, 0.008},
                      BentTubeCase{"bent300_bend0.1", 300, kStiffBending, 0.010}),
    [](const ::testing::TestParamInfo<BentTubeCase>& info) {
      std::string name = info.param.name;
      std::replace(name.begin(), name.end(), '.', '_');
      return name;
    });

// ---------------------------------------------------------------------------
// Twisted bars

//! Area of section r: the norm of its ring's vector area, which for a ring
//! that is not quite planar is the area of its projection on the best plane.
double section_area(const std::vector<Vec3>& x, int r, const SquareBarShape& shape) {
  const std::vector<int> ring = ring_vertices(r, shape.ring_size());
  Vec3 sum = Vec3::Zero();
  for (size_t j = 0; j < ring.size(); ++j) sum += x[ring[j]].cross(x[ring[(j + 1) % ring.size()]]);
  return 0.5 * sum.norm();
}

//! Smallest and largest section area of one frame, relative to the rest's.
std::pair<double, double> section_area_range(const std::vector<Vec3>& x,
                                             const SquareBarShape& shape) {
  const double rest = shape.width * shape.width;
  double low = 1e300, high = 0;
  for (int r = 0; r < shape.sections; ++r) {
    const double a = section_area(x, r, shape) / rest;
    low = std::min(low, a);
    high = std::max(high, a);
  }
  return {low, high};
}

//! The free end's turn about its own axis, in (-pi, pi]: the angle of its
//! first corner about the end section's centroid, measured in the section's
//! plane after turning its normal back onto +z.
double end_turn(const std::vector<Vec3>& x, const SquareBarShape& shape) {
  const std::vector<int> ring = ring_vertices(shape.sections - 1, shape.ring_size());
  Vec3 centroid = Vec3::Zero(), area = Vec3::Zero();
  for (size_t j = 0; j < ring.size(); ++j) {
    centroid += x[ring[j]];
    area += x[ring[j]].cross(x[ring[(j + 1) % ring.size()]]);
  }
  centroid /= ring.size();
  const Vec3 corner =
      Eigen::Quaterniond::FromTwoVectors(area, Vec3::UnitZ()) * (x[ring[0]] - centroid);
  return std::atan2(corner.y(), corner.x()) - std::atan2(-1.0, 1.0);  // corner 0 at (w, -w)
}

//! The free end's twist in every frame, unwrapped from frame to frame (each
//! step taken the short way, so steps must stay below half a turn).
std::vector<double> end_twists(const Frames& frames, const SquareBarShape& shape) {
  std::vector<double> twist = {0.0};
  for (size_t k = 1; k < frames.size(); ++k)
    twist.push_back(twist.back() +
                    wrap_angle(end_turn(frames[k], shape) - end_turn(frames[k - 1], shape)));
  return twist;
}

std::string degrees_list(const std::vector<double>& angles) {
  std::string text;
  for (double a : angles) {
    char number[32];
    std::snprintf(number, sizeof number, "%s%.1f", text.empty() ? "" : " ", a / kDegree);
    text += number;
  }
  return text;
}

//! The linear blend through a keyframe sequence, `per_segment` frames per
//! segment (both ends included), as interpolate_sequence schedules them.
Frames linear_sequence(const std::vector<const TriangleMesh*>& keys, int per_segment) {
  Frames frames = {keys.front()->positions};
  for (size_t i = 0; i + 1 < keys.size(); ++i) {
    const Frames segment = linear_frames(*keys[i], *keys[i + 1], per_segment);
    frames.insert(frames.end(), segment.begin() + 1, segment.end());
  }
  return frames;
}

struct TwistedBarCase {
  const char* name;
  int degrees;
  bool through_half;  // a sequence 0, degrees / 2, degrees instead of two keyframes
};

class FullTurnBar : public ::testing::TestWithParam<TwistedBarCase> {};

// Every section should stay the square it is (twisting does not change a
// section), the free end should turn on in every frame, and nothing should
// pass through itself. With two keyframes a 360-degree twist returns the
// free end to where it started: only the twisted lengths and angles in
// between say which way, and how far, it turned (the end is free, not a
// rigid pin group, whose best-fit rotation would be the identity).
TEST_P(FullTurnBar, SectionsKeepTheirAreaAndTheTwistGrows) {
  const TwistedBarCase& c = GetParam();
  const SquareBarShape shape;
  const double twist = c.degrees * kDegree;
  const TriangleMesh straight = twisted_bar(0, shape), twisted = twisted_bar(twist, shape);
  const TriangleMesh half = twisted_bar(twist / 2, shape);
  const std::vector<const TriangleMesh*> keys =
      c.through_half ? std::vector<const TriangleMesh*>{&straight, &half, &twisted}
                     : std::vector<const TriangleMesh*>{&straight, &twisted};
  InterpolationOptions options;
  options.frames = c.through_half ? 5 : 9;  // 9 frames in all
  const Interpolation result = interpolate_sequence(keys, bar_end_pins(shape), options);
  ASSERT_EQ(result.frames.size(), 9u);
  const Frames linear = linear_sequence(keys, options.frames);
  int solves = 0, iterations = 0;
  for (const FrameReport& r : result.reports) {
    EXPECT_TRUE(r.solve.converged) << "frame " << r.frame << ": " << r.solve.reason;
    solves += r.solves;
    iterations += r.solve.iterations;
  }

  double worst_area = 0;
  std::printf("%s: frame  area_min  area_max  linear_area_min\n", c.name);
  for (size_t k = 0; k < result.frames.size(); ++k) {
    const auto [low, high] = section_area_range(result.frames[k], shape);
    worst_area = std::max({worst_area, 1 - low, high - 1});
    std::printf("%s: %5zu  %8.4f  %8.4f  %8.4f\n", c.name, k, low, high,
                section_area_range(linear[k], shape).first);
  }
  const std::vector<double> twists = end_twists(result.frames, shape);
  const std::vector<double> linear_twists = end_twists(linear, shape);
  double linear_area = 1;  // the linear blend's smallest section, over all frames
  int linear_area_frame = 0;
  for (size_t k = 0; k < linear.size(); ++k) {
    const double low = section_area_range(linear[k], shape).first;
    if (low < linear_area) {
      linear_area = low;
      linear_area_frame = static_cast<int>(k);
    }
  }
  int linear_halved = 0;  // sections of the linear blend's middle frame below half their area
  for (int r = 0; r < shape.sections; ++r)
    linear_halved += section_area(linear[4], r, shape) < 0.5 * shape.width * shape.width;
  const Flips flips = triangle_flips(straight, result.frames);
  const Flips linear_flips = triangle_flips(straight, linear);
  const std::vector<int> crossing = self_intersecting_frames(straight, result.frames);
  const std::vector<int> linear_crossing = self_intersecting_frames(straight, linear);
  std::printf(
      "%s: sections' area within %s; free end's twist per frame: %s (linear blend: %s); "
      "linear blend's smallest section %s of the area (frame %d), %d of %d sections below half "
      "in frame 4; %d flips (linear %d); "
      "self-intersecting frames: '%s' (linear '%s'); %d solves, %d iterations\n",
      c.name, percent(worst_area).c_str(), degrees_list(twists).c_str(),
      degrees_list(linear_twists).c_str(), percent(linear_area).c_str(), linear_area_frame,
      linear_halved, shape.sections, flips.count, linear_flips.count,
      format_frame_list(crossing).c_str(), format_frame_list(linear_crossing).c_str(), solves,
      iterations);
  record("worst_section_area_deviation", worst_area);
  record("mid_time_twist_degrees", twists[4] / kDegree);
  record("linear_smallest_section_area", linear_area);
  RecordProperty("twist_per_frame_degrees", degrees_list(twists));

  EXPECT_LT(worst_area, 0.04);
  for (size_t k = 1; k < twists.size(); ++k) {
    EXPECT_GT(twists[k] - twists[k - 1], 0.0) << "frame " << k;
    EXPECT_LT(twists[k] - twists[k - 1], M_PI / 2) << "frame " << k;  // no jumps
  }
  EXPECT_NEAR(twists.back(), twist, 1e-9);
  EXPECT_EQ(flips.count, 0) << "first in frame " << flips.first_frame;
  EXPECT_TRUE(crossing.empty()) << "frames " << format_frame_list(crossing);
}

INSTANTIATE_TEST_SUITE_P(FullTurn, FullTurnBar,
                         ::testing::Values(TwistedBarCase{"twist180", 180, false},
                                           TwistedBarCase{"twist360", 360, false},
                                           TwistedBarCase{"twist360_through180", 360, true}),
                         [](const ::testing::TestParamInfo<TwistedBarCase>& info) {
                           return std::string(info.param.name);
                         });

// ---------------------------------------------------------------------------
// Dihedral angles through +-pi along a sequence

// The hinge's flap folds by 100 degrees per keyframe, 0 -> 100 -> 200 -> 300:
// through the flat-folded position (dihedral +-pi) in the second segment
// and on. Measured angles wrap (-100, 160, 60 degrees after the first);
// the targets must keep turning the way the sequence goes.
const double kFoldStep = 100 * kDegree;

TEST(FullTurnDihedral, ChainedExamplesUnwrapEachFromTheOneBefore) {
  const TriangleMesh rest = hinge(0), k1 = hinge(kFoldStep), k2 = hinge(2 * kFoldStep),
                     k3 = hinge(3 * kFoldStep);
  const ShellModel chained(rest, {&k1, &k2, &k3}, Stiffness{}, /*chain_examples=*/true);
  const ShellModel from_rest(rest, {&k1, &k2, &k3}, Stiffness{}, /*chain_examples=*/false);
  ASSERT_EQ(chained.topology().wedges.size(), 1u);
  EXPECT_EQ(chained.rest().angles[0], 0.0);
  for (int i = 0; i < 3; ++i) {
    std::vector<double> alpha(3, 0.0);
    alpha[i] = 1;
    // Folding up makes a valley: the dihedral angle goes negative.
    EXPECT_NEAR(chained.targets(alpha).angles[0], -(i + 1) * kFoldStep, 1e-12) << i;
    EXPECT_NEAR(from_rest.targets(alpha).angles[0], wrap_angle(-(i + 1) * kFoldStep), 1e-12) << i;
  }
  // Halfway from k1 to k2 (weights as a segment with a rest mesh blends
  // them) the chained targets have passed -pi: -150 degrees, the flap
  // beyond flat-folded...
  EXPECT_NEAR(chained.targets({0.5, 0.5, 0.0}).angles[0], -1.5 * kFoldStep, 1e-12);
  // ...where targets taken from the rest would have turned back through
  // zero (+30 degrees: -100 and +160 averaged).
  EXPECT_NEAR(from_rest.targets({0.5, 0.5, 0.0}).angles[0], 30 * kDegree, 1e-12);
}

TEST(FullTurnDihedral, SequenceFoldsThroughFlatTheLongWay) {
  const TriangleMesh k0 = hinge(0), k1 = hinge(kFoldStep), k2 = hinge(2 * kFoldStep),
                     k3 = hinge(3 * kFoldStep);
  for (const TriangleMesh* rest : {static_cast<const TriangleMesh*>(nullptr), &k0}) {
    SCOPED_TRACE(rest ? "weights from a rest mesh" : "weights from each segment's first");
    InterpolationOptions options;
    options.frames = 5;  // per segment: 25 degrees a frame
    options.rest = rest;
    const Interpolation result = interpolate_sequence({&k0, &k1, &k2, &k3}, {0, 1, 2}, options);
    ASSERT_EQ(result.frames.size(), 13u);
    double fold = 0;  // -(dihedral angle), unwrapped from frame to frame
    for (size_t k = 1; k < result.frames.size(); ++k) {
      const std::vector<Vec3>& x = result.frames[k];
      const std::vector<Vec3>& before = result.frames[k - 1];
      const double step = wrap_angle(dihedral_angle(before[0], before[1], before[2], before[3]) -
                                     dihedral_angle(x[0], x[1], x[2], x[3]));
      fold += step;
      EXPECT_GT(step, 0.0) << "frame " << k;
      EXPECT_NEAR(fold, k * kFoldStep / 4, 1e-4) << "frame " << k;
      // The flap keeps its shape: it only turns about the hinge.
      EXPECT_LT((x[3] - hinge(k * kFoldStep / 4).positions[3]).norm(), 1e-4) << "frame " << k;
    }
  }
}

}  // namespace
}  // namespace shellmorph
