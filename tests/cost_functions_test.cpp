// Every analytic Jacobian against Ceres's numeric one, at fixed seeds, on
// random elements including nearly flat and nearly folded wedges.

#include "cost_functions.h"
#include "errors.h"
#include "geometry.h"
#include "test_meshes.h"

#include <ceres/gradient_checker.h>
#include <ceres/manifold.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <memory>
#include <random>

namespace shellmorph {
namespace {

//! Checks Jacobians at parameter blocks of any sizes.
::testing::AssertionResult jacobians_match(const ceres::CostFunction& cost,
                                           const std::vector<std::vector<double>>& blocks,
                                           double tolerance) {
  std::vector<const double*> parameters;
  for (const auto& block : blocks) parameters.push_back(block.data());
  ceres::NumericDiffOptions numeric;
  numeric.relative_step_size = 1e-7;
  numeric.ridders_relative_initial_step_size = 1e-3;
  ceres::GradientChecker checker(&cost, static_cast<std::vector<const ceres::Manifold*>*>(nullptr),
                                 numeric);
  ceres::GradientChecker::ProbeResults results;
  if (checker.Probe(parameters.data(), tolerance, &results)) return ::testing::AssertionSuccess();
  return ::testing::AssertionFailure() << results.error_log;
}

//! Checks the cost function's Jacobians at the given points (3 each).
::testing::AssertionResult jacobians_match(const ceres::CostFunction& cost,
                                           const std::vector<Vec3>& points, double tolerance) {
  std::vector<std::vector<double>> blocks;
  for (const Vec3& p : points) blocks.push_back({p.x(), p.y(), p.z()});
  return jacobians_match(cost, blocks, tolerance);
}

//! A wedge with edge (i, j) on the x axis and its two wings at the given
//! angles about it, perturbed randomly; `fold` is the dihedral angle.
std::vector<Vec3> random_wedge(std::mt19937& rng, double fold) {
  std::uniform_real_distribution<double> jitter(-0.05, 0.05);
  std::uniform_real_distribution<double> along(0.2, 0.8);
  const Vec3 xi(0, 0, 0), xj(1, 0, 0);
  // Wing k lies in the plane y > 0 (z = 0); wing l is wing k's mirror image
  // rotated by the fold about the edge.
  const Vec3 xk(along(rng), 1.0, 0.0);
  const double a = M_PI - fold;  // angle between the wings
  const Vec3 xl(along(rng), std::cos(a), -std::sin(a));
  std::vector<Vec3> points = {xi, xj, xk, xl};
  for (Vec3& p : points) p += Vec3(jitter(rng), jitter(rng), jitter(rng));
  return points;
}

TEST(CostFunctions, EdgeLengthJacobianMatchesNumeric) {
  std::mt19937 rng(1);
  std::uniform_real_distribution<double> coordinate(-2, 2);
  double target = 0.7;
  const EdgeLengthCost cost(1.3, &target);
  for (int trial = 0; trial < 50; ++trial) {
    const Vec3 a(coordinate(rng), coordinate(rng), coordinate(rng));
    const Vec3 b(coordinate(rng), coordinate(rng), coordinate(rng));
    EXPECT_TRUE(jacobians_match(cost, {a, b}, 1e-6)) << "trial " << trial;
  }
}

TEST(CostFunctions, DihedralJacobianMatchesNumericAtEveryFold) {
  std::mt19937 rng(7);
  double target = 0.3;
  const DihedralAngleCost cost(0.8, &target);
  // Flat, gentle, sharp, and within a hair of folding onto itself (+-pi).
  for (double fold : {0.0, 1e-6, 0.5, -0.5, 2.0, -2.5, M_PI - 1e-3, -(M_PI - 1e-3), M_PI - 1e-5}) {
    for (int trial = 0; trial < 20; ++trial) {
      const std::vector<Vec3> wedge = random_wedge(rng, fold);
      EXPECT_TRUE(jacobians_match(cost, wedge, 1e-5)) << "fold " << fold << " trial " << trial;
    }
  }
}

TEST(CostFunctions, DihedralResidualIsWrappedNearPi) {
  // theta = pi - 0.01 against a target of -(pi - 0.01): 0.02 apart, not 2pi - 0.02.
  std::mt19937 rng(3);
  std::vector<Vec3> wedge = random_wedge(rng, M_PI - 0.01);
  const double angle = dihedral_angle(wedge[0], wedge[1], wedge[2], wedge[3]);
  double target = -angle;
  const DihedralAngleCost cost(1.0, &target);
  std::vector<const double*> parameters;
  for (const Vec3& p : wedge) parameters.push_back(p.data());
  double residual = 0;
  ASSERT_TRUE(cost.Evaluate(parameters.data(), &residual, nullptr));
  EXPECT_NEAR(std::abs(residual), 2 * (M_PI - std::abs(angle)), 1e-12);
}

TEST(CostFunctions, DihedralAngleSignAndRange) {
  // The box's edges are convex: positive, pi/2 each; a flat pair is 0.
  const TriangleMesh box = unit_box();
  const Vec3 i(0, 0, 0), j(1, 0, 0), flat_k(0.5, 1, 0), flat_l(0.5, -1, 0);
  EXPECT_NEAR(dihedral_angle(i, j, flat_k, flat_l), 0.0, 1e-15);
  // A ridge along x: wings going down on both sides (normals pointing up/out).
  const Vec3 ridge_k(0.5, 1, -1), ridge_l(0.5, -1, -1);
  EXPECT_GT(dihedral_angle(i, j, ridge_k, ridge_l), 0.0);
  EXPECT_NEAR(dihedral_angle(i, j, ridge_k, ridge_l), M_PI / 2, 1e-12);
  EXPECT_LT(dihedral_angle(i, j, Vec3(0.5, 1, 1), Vec3(0.5, -1, 1)), 0.0);
  EXPECT_NEAR(wrap_angle(3 * M_PI), M_PI, 1e-12);
  EXPECT_NEAR(wrap_angle(-M_PI), M_PI, 1e-12);
  EXPECT_NEAR(wrap_angle(-3.5), 2 * M_PI - 3.5, 1e-12);
  // Inside (-pi, pi] an angle comes back unchanged, as std::remainder leaves it.
  for (const double a : {0.0, 0.3, -3.1, M_PI, std::nextafter(-M_PI, 0.0)}) {
    EXPECT_EQ(wrap_angle(a), a);
    EXPECT_EQ(wrap_angle(a), std::remainder(a, 2 * M_PI));
  }
  EXPECT_TRUE(std::isnan(wrap_angle(std::nan(""))));
}

TEST(CostFunctions, AngleFromIsTheWrappedDifference) {
  // angle_from(s, c, cos t, sin t) = wrap(atan2(s, c) - t), also across +-pi.
  std::mt19937 rng(12);
  std::uniform_real_distribution<double> angle(-M_PI, M_PI), near(-0.2, 0.2), radius(1e-3, 1e3);
  for (int n = 0; n < 100000; ++n) {
    const double target = angle(rng);
    const double theta = n % 2 == 0 ? angle(rng) : target + near(rng);
    const double r = radius(rng), s = r * std::sin(theta), c = r * std::cos(theta);
    const double expected = wrap_angle(std::atan2(s, c) - target);
    const double got = angle_from(s, c, std::cos(target), std::sin(target));
    // Both are off the exact difference by a few ulps of pi; near +-pi either
    // may come out on the other side.
    const double apart = std::abs(got - expected);
    EXPECT_TRUE(apart <= 4e-15 || std::abs(apart - 2 * M_PI) <= 4e-15)
        << theta << " " << target << " " << got << " " << expected;
  }
}

TEST(CostFunctions, VolumeJacobianMatchesNumeric) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> jitter(-0.1, 0.1);
  const TriangleMesh box = unit_box();
  const std::vector<int> vertices = component_vertices(box.triangles);
  double target = 0.9;
  const VolumeCost cost(box.triangles, vertices, 2.0, &target);
  for (int trial = 0; trial < 10; ++trial) {
    std::vector<Vec3> points = box.positions;
    for (Vec3& p : points) p += Vec3(jitter(rng), jitter(rng), jitter(rng));
    EXPECT_TRUE(jacobians_match(cost, points, 1e-6)) << "trial " << trial;
  }
}

TEST(CostFunctions, VolumeOfTheUnitBoxIsOne) {
  const TriangleMesh box = unit_box();
  const std::vector<int> vertices = component_vertices(box.triangles);
  double target = 0.0;
  const VolumeCost cost(box.triangles, vertices, 1.0, &target);
  std::vector<const double*> parameters;
  for (const Vec3& p : box.positions) parameters.push_back(p.data());
  double residual = 0;
  ASSERT_TRUE(cost.Evaluate(parameters.data(), &residual, nullptr));
  EXPECT_NEAR(residual, 1.0, 1e-14);
}

std::vector<std::vector<double>> blocks_of(const std::vector<Vec3>& points,
                                           const std::vector<double>& alpha) {
  std::vector<std::vector<double>> blocks;
  for (const Vec3& p : points) blocks.push_back({p.x(), p.y(), p.z()});
  blocks.push_back(alpha);
  return blocks;
}

TEST(CostFunctions, ExampleWeightJacobiansMatchNumeric) {
  // Each kind of block with its target blended from two examples, at random
  // positions and weights: the Jacobians with respect to alpha as well.
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> weight(-0.5, 1.5), coordinate(-1, 1);
  const ExampleWeightsCost edge([](const double* t) { return EdgeLengthCost::Create(1.7, t); }, 1.7,
                                0.8, {0.3, -0.2});
  const ExampleWeightsCost wedge([](const double* t) { return DihedralAngleCost::Create(0.4, t); },
                                 0.4, 0.5, {0.9, -1.1});
  const TriangleMesh box = unit_box();
  const std::vector<int> vertices = component_vertices(box.triangles);
  const ExampleWeightsCost volume(
      [&](const double* t) { return VolumeCost::Create(box.triangles, vertices, 2.0, t); }, 2.0,
      1.0, {0.4, 0.1});
  for (int trial = 0; trial < 20; ++trial) {
    const std::vector<double> alpha = {weight(rng), weight(rng)};
    const Vec3 a(coordinate(rng), coordinate(rng), coordinate(rng));
    const Vec3 b(coordinate(rng), coordinate(rng), coordinate(rng));
    EXPECT_TRUE(jacobians_match(edge, blocks_of({a, b}, alpha), 1e-6)) << "edge " << trial;
    EXPECT_TRUE(jacobians_match(wedge, blocks_of(random_wedge(rng, weight(rng)), alpha), 1e-6))
        << "wedge " << trial;
    std::vector<Vec3> points = box.positions;
    for (Vec3& p : points) p += 0.1 * Vec3(coordinate(rng), coordinate(rng), coordinate(rng));
    EXPECT_TRUE(jacobians_match(volume, blocks_of(points, alpha), 1e-6)) << "volume " << trial;
  }
}

TEST(CostFunctions, ExampleWeightBlocksAreTheEnergyAtTheBlendedTargets) {
  TriangleMesh box = unit_box(), pulled = unit_box(), sheared = unit_box();
  for (Vec3& p : pulled.positions) p.x() *= 1.5;
  for (Vec3& p : sheared.positions) p.x() += 0.3 * p.z();
  const ShellModel model(box, {&pulled, &sheared}, Stiffness{});
  std::vector<Vec3> x = box.positions;
  for (size_t v = 0; v < x.size(); ++v) x[v] += 0.05 * Vec3(std::sin(v), std::cos(3.0 * v), 0.2);
  const std::vector<double> alpha = {0.4, 0.7};
  double energy = 0;
  make_example_weight_blocks(
      model, [&](ceres::CostFunction* cost, const std::vector<int>& vertices, BlockKind) {
        std::unique_ptr<ceres::CostFunction> owned(cost);
        std::vector<const double*> parameters;
        for (int v : vertices) parameters.push_back(x[v].data());
        parameters.push_back(alpha.data());
        double r = 0;
        ASSERT_TRUE(cost->Evaluate(parameters.data(), &r, nullptr));
        energy += 0.5 * r * r;
      });
  const double expected = shell_energy(model, model.targets(alpha), x).total();
  EXPECT_NEAR(energy, expected, 1e-12 * expected);
  EXPECT_GT(expected, 0);
}

TEST(CostFunctions, BlocksComeInTheOrderAsked) {
  // Edges and wedges each in the given order (here reversed), each block
  // reading its own element's target, then the volume; a wrong-sized order
  // is refused.
  TriangleMesh box = unit_box();
  for (size_t v = 0; v < box.positions.size(); ++v)  // every length and angle its own
    box.positions[v] += 0.05 * Vec3(std::sin(1.0 + v), std::cos(2.0 * v), std::sin(0.7 * v));
  const ShellModel model(box, {&box}, Stiffness{});
  const ShellTopology& topology = model.topology();
  const ShellQuantities targets = measure_shell(topology, box.positions);
  BlockOrder order;
  for (int k = static_cast<int>(topology.edges.size()) - 1; k >= 0; --k) order.edges.push_back(k);
  for (int k = static_cast<int>(topology.wedges.size()) - 1; k >= 0; --k) order.wedges.push_back(k);
  std::vector<std::vector<int>> seen;
  std::vector<BlockKind> kinds;
  make_cost_blocks(
      model, targets,
      [&](ceres::CostFunction* cost, const std::vector<int>& vertices, BlockKind kind) {
        std::unique_ptr<ceres::CostFunction> owned(cost);
        std::vector<const double*> parameters;
        for (int v : vertices) parameters.push_back(box.positions[v].data());
        double r = 1;
        ASSERT_TRUE(cost->Evaluate(parameters.data(), &r, nullptr));
        EXPECT_NEAR(r, 0.0, 1e-12) << "a block reads another element's target";
        seen.push_back(vertices);
        kinds.push_back(kind);
      },
      order);
  const size_t edges = topology.edges.size(), wedges = topology.wedges.size();
  ASSERT_EQ(seen.size(), edges + wedges + 1);
  for (size_t k = 0; k < edges; ++k) {
    const Edge& e = topology.edges[order.edges[k]];
    EXPECT_EQ(kinds[k], BlockKind::edge);
    EXPECT_EQ(seen[k], (std::vector<int>{e.i, e.j})) << k;
  }
  for (size_t k = 0; k < wedges; ++k) {
    const Wedge& w = topology.wedges[order.wedges[k]];
    EXPECT_EQ(kinds[edges + k], BlockKind::wedge);
    EXPECT_EQ(seen[edges + k], (std::vector<int>{w.i, w.j, w.k, w.l})) << k;
  }
  EXPECT_EQ(kinds.back(), BlockKind::volume);
  order.wedges.pop_back();
  EXPECT_THROW(
      make_cost_blocks(
          model, targets,
          [](ceres::CostFunction* cost, const std::vector<int>&, BlockKind) { delete cost; },
          order),
      SolverError);
}

}  // namespace
}  // namespace shellmorph
