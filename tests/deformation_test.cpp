// Example-driven deformation: handles that place a shape exactly on an
// example recover it; partial drags, blends of two examples, fixed weights.

#include "deformation.h"
#include "errors.h"
#include "test_meshes.h"

#include <gtest/gtest.h>

#include <cmath>

namespace shellmorph {
namespace {

//! `mesh` with every x scaled by `factor`: the box with its x = 1 face pulled.
TriangleMesh stretched(TriangleMesh mesh, double factor) {
  for (Vec3& p : mesh.positions) p.x() *= factor;
  return mesh;
}

//! `mesh` bent about the y axis: the x axis wound onto a circle of radius R
//! through the origin, so the x = 1 face turns by 1/R radians.
TriangleMesh bent(TriangleMesh mesh, double radius) {
  for (Vec3& p : mesh.positions) {
    const double angle = p.x() / radius, r = radius - p.z();
    p = Vec3(r * std::sin(angle), p.y(), radius - r * std::cos(angle));
  }
  return mesh;
}

//! The vertices with x at `x`, held at their positions in `shape`.
std::vector<Handle> face_handles(const TriangleMesh& rest, const TriangleMesh& shape, double x) {
  std::vector<Handle> handles;
  for (int v = 0; v < rest.vertex_count(); ++v)
    if (std::abs(rest.positions[v].x() - x) < 1e-12) handles.push_back({v, shape.positions[v]});
  return handles;
}

std::vector<Handle> operator+(std::vector<Handle> a, const std::vector<Handle>& b) {
  a.insert(a.end(), b.begin(), b.end());
  return a;
}

TEST(Deformation, HandlesOnTheExampleReproduceIt) {
  // The sample box: every vertex is a handle, only alpha is free.
  const TriangleMesh box = unit_box(), pulled = stretched(box, 1.5);
  const Deformation d =
      deform(box, {&pulled}, face_handles(box, pulled, 0) + face_handles(box, pulled, 1), {}, {});
  ASSERT_EQ(d.alpha.size(), 1u);
  EXPECT_NEAR(d.alpha[0], 1.0, 1e-6);
  EXPECT_LT(d.energy.total(), 1e-12);
  EXPECT_TRUE(d.converged);

  // A finer box: the side faces' inner vertices are free and must land on
  // the example too.
  const TriangleMesh fine = grid_box(4), fine_pulled = stretched(fine, 1.5);
  const Deformation f =
      deform(fine, {&fine_pulled},
             face_handles(fine, fine_pulled, 0) + face_handles(fine, fine_pulled, 1), {}, {});
  EXPECT_NEAR(f.alpha[0], 1.0, 1e-6);
  EXPECT_LT(largest_distance(f.frames.back(), fine_pulled.positions), 1e-6);
  EXPECT_LT(f.energy.total(), 1e-12);
  EXPECT_TRUE(f.converged);
  std::printf("box: alpha %.9f, E %.3g; 4x4 box: alpha %.9f, E %.3g, %d iterations\n", d.alpha[0],
              d.energy.total(), f.alpha[0], f.energy.total(), f.iterations);
}

TEST(Deformation, PartialDragFindsAnInBetweenWeight) {
  const TriangleMesh box = grid_box(4), pulled = stretched(box, 1.5);
  // The x = 0 face stays; only the half y <= 0.5 of the x = 1 face is
  // dragged, and half as far as the example goes.
  std::vector<Handle> handles = face_handles(box, box, 0);
  for (const Handle& h : face_handles(box, box, 1))
    if (h.position.y() <= 0.5) handles.push_back({h.vertex, h.position + Vec3(0.25, 0, 0)});
  const Deformation free = deform(box, {&pulled}, handles, {}, {});
  DeformOptions held;
  held.alpha = {0.0};
  const Deformation fixed = deform(box, {&pulled}, handles, {}, held);
  EXPECT_GT(free.alpha[0], 0.05);
  EXPECT_LT(free.alpha[0], 0.95);
  EXPECT_LT(free.energy.total(), fixed.energy.total());
  EXPECT_TRUE(free.converged);
  EXPECT_EQ(fixed.alpha, held.alpha);
  std::printf("partial drag: alpha %.6f, E %.6g (alpha held at 0: E %.6g)\n", free.alpha[0],
              free.energy.total(), fixed.energy.total());
}

TEST(Deformation, TwoExamplesBlendRecoversBothWeights) {
  const TriangleMesh box = grid_box(4), pulled = stretched(box, 1.5), curved = bent(box, 1.2);
  // The blend alpha = (0.3, 0.6) with the x = 0 face held, the rest free...
  DeformOptions blend;
  blend.alpha = {0.3, 0.6};
  const Deformation shape = deform(box, {&pulled, &curved}, face_handles(box, box, 0), {}, blend);
  ASSERT_TRUE(shape.converged);
  TriangleMesh target = box;
  target.positions = shape.frames.back();
  // ...and its x = 1 face as handles: the weights come back.
  const Deformation d = deform(box, {&pulled, &curved},
                               face_handles(box, box, 0) + face_handles(box, target, 1), {}, {});
  EXPECT_TRUE(d.converged);
  // Blended targets are not exactly realizable (E > 0 at the blend), so the
  // joint minimum sits a little off (0.3, 0.6). The energy is not convex:
  // started from the examples' blended positions (deform's first guess
  // here), the solve settles within 1 % of the blend's energy, not below it.
  EXPECT_NEAR(d.alpha[0], 0.3, 5e-3);
  EXPECT_NEAR(d.alpha[1], 0.6, 5e-3);
  EXPECT_LE(d.energy.total(), shape.energy.total() * 1.01);
  std::printf("two examples: alpha (%.6f, %.6f), E %.6g (blend E %.6g), distance %.3g\n",
              d.alpha[0], d.alpha[1], d.energy.total(), shape.energy.total(),
              largest_distance(d.frames.back(), target.positions));
}

TEST(Deformation, StepsMoveTheHandlesGradually) {
  const TriangleMesh box = grid_box(3), pulled = stretched(box, 1.5);
  DeformOptions options;
  options.steps = 4;
  const Deformation d =
      deform(box, {&pulled}, face_handles(box, box, 0) + face_handles(box, pulled, 1), {}, options);
  ASSERT_EQ(d.frames.size(), 5u);
  ASSERT_EQ(d.steps.size(), 4u);
  for (int k = 1; k <= 4; ++k) {
    // The x = 1 face is k/4 of the way; the weight follows it (not exactly
    // linearly: diagonal edges do not grow linearly with the stretch).
    for (const Handle& h : face_handles(box, pulled, 1))
      EXPECT_NEAR(d.frames[k][h.vertex].x(), 1 + 0.5 * k / 4.0, 1e-12);
    EXPECT_NEAR(d.steps[k - 1].alpha[0], k / 4.0, 1e-2) << "step " << k;
    if (k > 1) EXPECT_GT(d.steps[k - 1].alpha[0], d.steps[k - 2].alpha[0]) << "step " << k;
  }
  EXPECT_NEAR(d.alpha[0], 1.0, 1e-6);
}

TEST(Deformation, RefusesContradictions) {
  const TriangleMesh box = unit_box(), pulled = stretched(box, 1.5);
  const std::vector<Handle> handles = face_handles(box, pulled, 1);
  expect_error_containing<UsageError>([&] { deform(box, {&pulled}, handles, {1}, {}); },
                                      {"vertex 1", "both pinned and a handle"});
  DeformOptions two;
  two.alpha = {0.5, 0.5};
  expect_error_containing<UsageError>([&] { deform(box, {&pulled}, handles, {}, two); },
                                      {"--alpha", "2 weights for 1 example"});
  DeformOptions none;
  none.steps = 0;
  expect_error_containing<UsageError>([&] { deform(box, {&pulled}, handles, {}, none); },
                                      {"--steps"});
  DeformOptions fixed;
  fixed.alpha = {1};
  expect_error_containing<UsageError>(
      [&] { deform(box, {&pulled}, face_handles(box, box, 0) + handles, {}, fixed); },
      {"nothing to solve"});
}

}  // namespace
}  // namespace shellmorph
