// Counting the wedges of a frame that fold against both keyframes (dents).

#include "folds.h"
#include "geometry.h"
#include "shell.h"
#include "test_meshes.h"

#include <gtest/gtest.h>

#include <cmath>

namespace shellmorph {
namespace {

//! grid_box(n) blown up onto the sphere of radius 1 about its centre: a
//! closed, curved mesh whose wedges all bend outward.
TriangleMesh ball(int n) {
  TriangleMesh mesh = grid_box(n);
  for (Vec3& p : mesh.positions) p = (p - Vec3(0.5, 0.5, 0.5)).normalized();
  return mesh;
}

//! The ball with its cap above z = 0.6 mirrored in that plane, its depth
//! scaled by `depth`: a dent (1 for the cap's mirror image).
std::vector<Vec3> dented(const TriangleMesh& ball, double depth = 1) {
  std::vector<Vec3> x = ball.positions;
  for (Vec3& p : x)
    if (p.z() > 0.6) p.z() = 0.6 - depth * (p.z() - 0.6);
  return x;
}

//! Wedges of `x` by how many of their four vertices lie above the plane of
//! dented()'s mirror: `inside` those with all four there that bend by more
//! than `threshold` (the mirror bends them the other way by as much),
//! `touched` those with any.
struct Cap {
  int inside = 0, touched = 0;
  Cap(const ShellTopology& topology, const std::vector<Vec3>& x, double threshold) {
    for (const Wedge& w : topology.wedges) {
      const int above =
          (x[w.i].z() > 0.6) + (x[w.j].z() > 0.6) + (x[w.k].z() > 0.6) + (x[w.l].z() > 0.6);
      if (above == 4 && std::abs(dihedral_angle(x[w.i], x[w.j], x[w.k], x[w.l])) > threshold)
        ++inside;
      if (above > 0) ++touched;
    }
  }
};

TEST(Folds, KeyframesAndTheirBlendsHaveNone) {
  const TriangleMesh mesh = ball(6);
  const ShellTopology topology = build_topology(mesh);
  std::vector<Vec3> squashed = mesh.positions;
  for (Vec3& p : squashed) p = Vec3(1.3 * p.x(), 1.3 * p.y(), 0.6 * p.z());
  const FoldCounter folds(topology, {&mesh.positions, &squashed});
  EXPECT_GT(folds.angle_threshold(), 0);
  EXPECT_EQ(folds.count(mesh.positions), 0);
  EXPECT_EQ(folds.count(squashed), 0);
  std::vector<Vec3> between = mesh.positions;
  for (size_t v = 0; v < between.size(); ++v) between[v] = 0.5 * (mesh.positions[v] + squashed[v]);
  EXPECT_EQ(folds.count(between), 0);
}

TEST(Folds, ADentFoldsTheCapsWedges) {
  const TriangleMesh mesh = ball(6);
  const ShellTopology topology = build_topology(mesh);
  const FoldCounter folds(topology, {&mesh.positions, &mesh.positions});
  const std::vector<Vec3> dent = dented(mesh);
  const Cap cap(topology, mesh.positions, folds.angle_threshold());
  ASSERT_GT(cap.inside, 40);  // 56 of the cap's 88 (the grid's diagonals bend less)
  // Those fold, and some across the rim; none away from the cap.
  const int folded = folds.count(dent);
  EXPECT_GE(folded, cap.inside);
  EXPECT_LE(folded, cap.touched);
  EXPECT_GE(folded, folds.dent_threshold());
}

//! Two triangles hinged on the edge (0,0,0)-(1,0,0), the second turned
//! about it by `fold` radians out of the plane.
std::vector<Vec3> hinge(double fold) {
  return {Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(0.5, 1, 0),
          Vec3(0.5, -std::cos(fold), std::sin(fold))};
}

TEST(Folds, OnlyABendTheOtherWayBeyondTheThresholdCounts) {
  TriangleMesh mesh;
  mesh.positions = hinge(0.4);
  mesh.triangles = {{0, 1, 2}, {1, 0, 3}};
  const ShellTopology topology = build_topology(mesh);
  ASSERT_EQ(topology.wedges.size(), 1u);
  const std::vector<Vec3> a = hinge(0.4), b = hinge(0.6);
  const FoldCounter folds(topology, {&a, &b});
  EXPECT_NEAR(folds.angle_threshold(), 0.3, 1e-12);  // half the median of the larger, 0.6
  EXPECT_EQ(folds.count(hinge(0.5)), 0);
  EXPECT_EQ(folds.count(hinge(1.2)), 0);   // further the same way
  EXPECT_EQ(folds.count(hinge(-0.2)), 0);  // the other way, by less than the threshold
  EXPECT_EQ(folds.count(hinge(-0.4)), 1);  // the other way, by more
  // Past a right angle it does not count: near 180 degrees an angle may
  // have passed through it rather than through flat.
  EXPECT_EQ(folds.count(hinge(-1.6)), 0);
}

TEST(Folds, EveryReferenceShapeMustBendTheWedgeTheSameWay) {
  // A deformation's rest shape and examples: one bending the other way
  // leaves the wedge out.
  TriangleMesh mesh;
  mesh.positions = hinge(0.4);
  mesh.triangles = {{0, 1, 2}, {1, 0, 3}};
  const ShellTopology topology = build_topology(mesh);
  const std::vector<Vec3> a = hinge(0.4), b = hinge(0.6), c = hinge(0.5), other = hinge(-0.5);
  EXPECT_EQ(FoldCounter(topology, {&a, &b, &c}).count(hinge(-0.4)), 1);
  EXPECT_EQ(FoldCounter(topology, {&a, &b, &other}).count(hinge(-0.4)), 0);
  EXPECT_EQ(FoldCounter(topology, {&a}).count(hinge(-0.4)), 1);
}

TEST(Folds, DoNotDependOnSizeOrPlacement) {
  const TriangleMesh mesh = ball(6);
  const ShellTopology topology = build_topology(mesh);
  const std::vector<Vec3> dent = dented(mesh);
  std::vector<Vec3> big = mesh.positions, big_dent = dent;
  for (Vec3& p : big) p = 40.0 * p + Vec3(3, -2, 7);
  for (Vec3& p : big_dent) p = 40.0 * p + Vec3(3, -2, 7);
  const FoldCounter small(topology, {&mesh.positions, &mesh.positions});
  const FoldCounter large(topology, {&big, &big});
  EXPECT_NEAR(small.angle_threshold(), large.angle_threshold(), 1e-12);
  EXPECT_EQ(large.count(big_dent), small.count(dent));
}

TEST(Folds, AWedgeTheKeyframesDisagreeOnIsNotCounted) {
  // Dented in the target keyframe: the dent is the animation's, not a fold.
  const TriangleMesh mesh = ball(6);
  const ShellTopology topology = build_topology(mesh);
  const std::vector<Vec3> dent = dented(mesh);
  const FoldCounter folds(topology, {&mesh.positions, &dent});
  EXPECT_EQ(folds.count(dent), 0);
  EXPECT_EQ(folds.count(mesh.positions), 0);
}

TEST(Folds, FlatFacesAndRightAnglesNeverFold) {
  // The box's wedges are flat (inside a face) or right angles (its edges):
  // neither counts, whatever the frame does.
  const TriangleMesh box = grid_box(3);
  const ShellTopology topology = build_topology(box);
  const FoldCounter folds(topology, {&box.positions, &box.positions});
  std::vector<Vec3> pushed = box.positions;
  for (Vec3& p : pushed)
    if (p.z() == 1.0 && p.x() > 0 && p.x() < 1 && p.y() > 0 && p.y() < 1) p.z() = 0.8;
  EXPECT_EQ(folds.count(pushed), 0);
}

TEST(Folds, DentThresholdIsATenthOfAPercentAndAtLeastFour) {
  const TriangleMesh small = ball(2), large = ball(40);
  const ShellTopology small_topology = build_topology(small);
  const ShellTopology large_topology = build_topology(large);
  EXPECT_EQ(FoldCounter(small_topology, {&small.positions}).dent_threshold(), 4);
  ASSERT_EQ(large_topology.wedges.size(), 28800u);  // 0.1 %: 28.8, rounded up
  EXPECT_EQ(FoldCounter(large_topology, {&large.positions}).dent_threshold(), 29);
}

}  // namespace
}  // namespace shellmorph
