// Rigid placement: Kabsch, and frames placed by the motions pins leave free.

#include "rigid.h"
#include "test_meshes.h"

#include <gtest/gtest.h>

namespace shellmorph {
namespace {

const Eigen::Matrix3d kTurn =
    Eigen::AngleAxisd(2.0, Vec3(0.3, 1, -0.2).normalized()).toRotationMatrix();

std::vector<Vec3> moved(const std::vector<Vec3>& x, const Eigen::Matrix3d& r, const Vec3& shift) {
  std::vector<Vec3> y;
  for (const Vec3& p : x) y.push_back(r * p + shift);
  return y;
}

TEST(Rigid, BestFitRotationRecoversARotation) {
  const TriangleMesh box = unit_box();
  const std::vector<bool> all(box.positions.size(), true);
  const std::vector<Vec3> turned = moved(box.positions, kTurn, Vec3(1, 2, 3));
  const Vec3 c(0.5, 0.5, 0.5);
  const Eigen::Matrix3d r =
      best_fit_rotation(box.positions, c, turned, kTurn * c + Vec3(1, 2, 3), all);
  EXPECT_LT((r - kTurn).norm(), 1e-12);
}

TEST(Rigid, ClassifiesPins) {
  const TriangleMesh box = unit_box();
  const std::vector<bool> all(8, true);
  EXPECT_EQ(RigidPlacement(box.positions, box.positions, all, {}).free_motion(), FreeMotion::rigid);
  EXPECT_EQ(RigidPlacement(box.positions, box.positions, all, {3}).free_motion(),
            FreeMotion::point_rotation);
  EXPECT_EQ(RigidPlacement(box.positions, box.positions, all, {0, 1}).free_motion(),
            FreeMotion::axis_rotation);
  EXPECT_EQ(RigidPlacement(box.positions, box.positions, all, {0, 1, 2}).free_motion(),
            FreeMotion::none);
}

TEST(Rigid, UnpinnedFrameLandsOnTheRigidInterpolation) {
  // A rigidly moved box: the rigid interpolation at t is the box turned by
  // t of the rotation; any rigid copy of the box is placed exactly there.
  const TriangleMesh box = unit_box();
  const std::vector<bool> all(8, true);
  const std::vector<Vec3> target = moved(box.positions, kTurn, Vec3(5, 0, 0));
  const RigidPlacement placement(box.positions, target, all, {});
  std::vector<Vec3> frame = moved(box.positions, Eigen::Matrix3d::Identity(), Vec3(-9, 4, 1));
  placement.place(0.5, frame);
  const std::vector<Vec3> expected = placement.rigid_interpolation(0.5);
  for (size_t v = 0; v < frame.size(); ++v) EXPECT_LT((frame[v] - expected[v]).norm(), 1e-12);
  // The rigid interpolation ends on the target.
  const std::vector<Vec3> end = placement.rigid_interpolation(1.0);
  for (size_t v = 0; v < end.size(); ++v) EXPECT_LT((end[v] - target[v]).norm(), 1e-12);
}

TEST(Rigid, PlacementAboutAnAxisKeepsThePinsInPlace) {
  const TriangleMesh box = unit_box();
  const std::vector<bool> all(8, true);
  const std::vector<int> pins = {0, 1};  // the edge along x at y = z = 0
  const Eigen::Matrix3d about_x = Eigen::AngleAxisd(1.0, Vec3::UnitX()).toRotationMatrix();
  const std::vector<Vec3> target = moved(box.positions, about_x, Vec3::Zero());
  const RigidPlacement placement(box.positions, target, all, pins);
  std::vector<Vec3> frame = box.positions;  // not yet turned
  placement.place(0.5, frame);
  EXPECT_LT((frame[0] - box.positions[0]).norm(), 1e-12);
  EXPECT_LT((frame[1] - box.positions[1]).norm(), 1e-12);
  const Eigen::Matrix3d half = Eigen::AngleAxisd(0.5, Vec3::UnitX()).toRotationMatrix();
  for (size_t v = 0; v < frame.size(); ++v)
    EXPECT_LT((frame[v] - half * box.positions[v]).norm(), 1e-9);
}

}  // namespace
}  // namespace shellmorph
