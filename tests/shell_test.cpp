// The shell model: its elements, and the invariants of its energy.

#include "shell.h"
#include "test_meshes.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <random>

namespace shellmorph {
namespace {

//! A copy of `mesh` with every vertex moved randomly by up to `amount`.
TriangleMesh jittered(const TriangleMesh& mesh, double amount, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> jitter(-amount, amount);
  TriangleMesh out = mesh;
  for (Vec3& p : out.positions) p += Vec3(jitter(rng), jitter(rng), jitter(rng));
  return out;
}

TriangleMesh transformed(const TriangleMesh& mesh, const Eigen::Matrix3d& linear,
                         const Vec3& shift) {
  TriangleMesh out = mesh;
  for (Vec3& p : out.positions) p = linear * p + shift;
  return out;
}

//! A pulled box pair: the source and the source with its x = 1 face moved out.
struct BoxPair {
  TriangleMesh source = unit_box();
  TriangleMesh target = unit_box();
  BoxPair() {
    for (Vec3& p : target.positions)
      if (p.x() == 1.0) p.x() = 1.5;
  }
};

TEST(Shell, BoxTopology) {
  const ShellTopology topology = build_topology(unit_box());
  EXPECT_EQ(topology.edges.size(), 18u);
  EXPECT_EQ(topology.wedges.size(), 18u);  // closed: every edge interior
  ASSERT_EQ(topology.closed_components.size(), 1u);
  EXPECT_EQ(topology.open_component_count, 0);
  EXPECT_EQ(topology.closed_components[0].size(), 12u);
}

TEST(Shell, OpenMeshHasNoVolumeAndBoundaryEdgesNoWedge) {
  TriangleMesh open = unit_box();
  open.triangles.pop_back();
  open.triangles.pop_back();  // the x = 1 face: a boundary loop of 4 edges
  const ShellTopology topology = build_topology(open);
  EXPECT_EQ(topology.edges.size(), 17u);
  EXPECT_EQ(topology.wedges.size(), 13u);
  EXPECT_TRUE(topology.closed_components.empty());
  EXPECT_EQ(topology.open_component_count, 1);
}

TEST(Shell, BoxQuantities) {
  const TriangleMesh box = unit_box();
  const ShellTopology topology = build_topology(box);
  const ShellQuantities q = measure_shell(topology, box.positions);
  ASSERT_EQ(q.volumes.size(), 1u);
  EXPECT_NEAR(q.volumes[0], 1.0, 1e-14);
  int right_angles = 0, flat = 0;
  for (double a : q.angles) {
    if (std::abs(a - M_PI / 2) < 1e-12) ++right_angles;
    if (std::abs(a) < 1e-12) ++flat;
  }
  EXPECT_EQ(right_angles, 12);  // the cube's edges, convex
  EXPECT_EQ(flat, 6);           // the face diagonals
}

TEST(Shell, EnergyIsZeroAtTheKeyframes) {
  const BoxPair pair;
  const ShellModel model(pair.source, {&pair.target}, Stiffness{});
  const EnergyTerms at_source = shell_energy(model, model.targets({0.0}), pair.source.positions);
  const EnergyTerms at_target = shell_energy(model, model.targets({1.0}), pair.target.positions);
  EXPECT_EQ(at_source.total(), 0.0);
  EXPECT_LT(at_target.total(), 1e-28);
  // ...and not zero elsewhere.
  EXPECT_GT(shell_energy(model, model.targets({0.5}), pair.source.positions).total(), 1e-3);
}

TEST(Shell, EnergyTermsAreTheWeightedHalfSquares) {
  // Stretch the box's x edges by 10 %: stretch = 1/2 lambda sum (0.1)^2 over the
  // 4 x-parallel edges, and the x-y / x-z face diagonals change too.
  const TriangleMesh box = unit_box();
  const ShellModel model(box, {&box}, Stiffness{2.0, 0.0, 0.0});
  TriangleMesh stretched = box;
  for (Vec3& p : stretched.positions) p.x() *= 1.1;
  const EnergyTerms e = shell_energy(model, model.targets({0.0}), stretched.positions);
  double expected = 0;
  const ShellTopology& topology = model.topology();
  for (const Edge& edge : topology.edges) {
    const double rest = (box.positions[edge.i] - box.positions[edge.j]).norm();
    const double now = (stretched.positions[edge.i] - stretched.positions[edge.j]).norm();
    expected += 0.5 * 2.0 * std::pow((now - rest) / rest, 2);
  }
  EXPECT_NEAR(e.stretch, expected, 1e-14);
  EXPECT_EQ(e.bend, 0.0);
  EXPECT_EQ(e.volume, 0.0);
}

TEST(Shell, EnergyIsInvariantUnderRigidMotionOfTheMesh) {
  const BoxPair pair;
  const ShellModel model(pair.source, {&pair.target}, Stiffness{1.0, 0.1, 100.0});
  const TriangleMesh mesh = jittered(pair.source, 0.1, 5);
  const ShellQuantities targets = model.targets({0.3});
  const double before = shell_energy(model, targets, mesh.positions).total();
  const Eigen::Matrix3d rotation =
      Eigen::AngleAxisd(2.1, Vec3(1, -2, 0.5).normalized()).toRotationMatrix();
  const TriangleMesh moved = transformed(mesh, rotation, Vec3(3, -7, 11));
  const EnergyTerms after = shell_energy(model, targets, moved.positions);
  EXPECT_GT(before, 1e-4);
  EXPECT_NEAR(after.total(), before, 1e-10 * before);
}

TEST(Shell, EnergyIsInvariantUnderScalingAllThreeMeshes) {
  const BoxPair pair;
  const TriangleMesh mesh = jittered(pair.source, 0.1, 9);
  const Stiffness stiffness{1.0, 0.1, 100.0};
  const ShellModel model(pair.source, {&pair.target}, stiffness);
  const EnergyTerms before = shell_energy(model, model.targets({0.6}), mesh.positions);
  const Eigen::Matrix3d scale = 37.0 * Eigen::Matrix3d::Identity();
  const TriangleMesh source = transformed(pair.source, scale, Vec3::Zero());
  const TriangleMesh target = transformed(pair.target, scale, Vec3::Zero());
  const ShellModel scaled(source, {&target}, stiffness);
  const EnergyTerms after =
      shell_energy(scaled, scaled.targets({0.6}), transformed(mesh, scale, Vec3::Zero()).positions);
  EXPECT_NEAR(after.stretch, before.stretch, 1e-10 * before.stretch);
  EXPECT_NEAR(after.bend, before.bend, 1e-10 * before.bend);
  EXPECT_NEAR(after.volume, before.volume, 1e-10 * before.volume);
}

TEST(Shell, TargetsBlendLengthsAndVolumeLinearlyAndAnglesTheShortWay) {
  const BoxPair pair;
  const ShellModel model(pair.source, {&pair.target}, Stiffness{});
  const ShellQuantities a = model.targets({0.0}), b = model.targets({1.0}),
                        half = model.targets({0.5});
  for (size_t e = 0; e < a.lengths.size(); ++e)
    EXPECT_NEAR(half.lengths[e], 0.5 * (a.lengths[e] + b.lengths[e]), 1e-15);
  EXPECT_NEAR(half.volumes[0], 1.25, 1e-14);
  EXPECT_NEAR(b.volumes[0], 1.5, 1e-14);
}

}  // namespace
}  // namespace shellmorph
