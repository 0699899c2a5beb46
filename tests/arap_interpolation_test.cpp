// The as-rigid-as-possible blend of two keyframes: the keyframes themselves
// at t = 0 and 1, and a rotation where the keyframes differ by one, which
// the linear blend of the positions shrinks.

#include "arap_interpolation.h"
#include "test_meshes.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include <cmath>

namespace shellmorph {
namespace {

std::vector<Vec3> turned(const std::vector<Vec3>& positions, double degrees) {
  const Eigen::Matrix3d r =
      Eigen::AngleAxisd(degrees * M_PI / 180, Vec3(0.3, 0.2, 1).normalized()).toRotationMatrix();
  std::vector<Vec3> out;
  for (const Vec3& p : positions) out.push_back(r * p);
  return out;
}

TEST(ArapInterpolation, GivesTheKeyframesAtTheEnds) {
  const TriangleMesh box = grid_box(4);
  TriangleMesh pulled = box;
  for (Vec3& p : pulled.positions) p = Vec3(1.3 * p.x(), 0.9 * p.y(), p.z() + 0.2 * p.x() * p.y());
  std::vector<bool> fixed(box.vertex_count(), false);
  fixed[0] = fixed[5] = true;
  const ArapInterpolation arap(box, pulled, fixed);
  for (const double t : {0.0, 1.0}) {
    std::vector<Vec3> x(box.positions.size(), Vec3(7, 7, 7));  // free ones: anywhere
    const std::vector<Vec3>& expected = t == 0 ? box.positions : pulled.positions;
    x[0] = expected[0];
    x[5] = expected[5];
    ASSERT_TRUE(arap.interpolate(t, x)) << t;
    EXPECT_LT(largest_distance(x, expected), 1e-6) << t;
  }
}

TEST(ArapInterpolation, TurnsWhereTheKeyframesDifferByARotation) {
  // Keyframes 100 degrees apart: halfway is the source turned by 50 degrees,
  // pinned or not (without fixed vertices only the translation is free: it
  // is held where x has it, here at the turned shape's own place).
  const TriangleMesh box = grid_box(4);
  TriangleMesh target = box;
  target.positions = turned(box.positions, 100);
  const std::vector<Vec3> halfway = turned(box.positions, 50);
  std::vector<Vec3> blend;
  for (size_t v = 0; v < box.positions.size(); ++v)
    blend.push_back(0.5 * (box.positions[v] + target.positions[v]));
  ASSERT_GT(largest_distance(blend, halfway), 0.1) << "the linear blend shrinks";
  for (const bool pinned : {true, false}) {
    std::vector<bool> fixed(box.vertex_count(), false);
    if (pinned) fixed[0] = fixed[9] = fixed[20] = true;
    const ArapInterpolation arap(box, target, fixed);
    std::vector<Vec3> x = pinned ? blend : halfway;
    for (size_t v = 0; v < x.size(); ++v)
      if (fixed[v]) x[v] = halfway[v];
    ASSERT_TRUE(arap.interpolate(0.5, x)) << pinned;
    EXPECT_LT(largest_distance(x, halfway), 1e-6) << pinned;
  }
}

}  // namespace
}  // namespace shellmorph
