// The linearization's parts that involve the example weights against
// central differences: J_alpha^T r is dE/dalpha, J_x^T J_alpha the change of
// J_x^T r with alpha (J_x does not depend on alpha), J_alpha^T J_alpha the
// change of J_alpha^T r.

#include "linearization.h"
#include "test_meshes.h"

#include <gtest/gtest.h>

#include <cmath>

namespace shellmorph {
namespace {

struct Linearized {
  double energy;
  Eigen::VectorXd gradient;
  WeightLinearization weights;
};

Linearized linearize_at(ShellLinearization& linearization, const ShellModel& model,
                        const std::vector<Vec3>& x, const std::vector<double>& alpha,
                        std::vector<double>& hessian) {
  linearization.set_targets(model.targets(alpha));
  Linearized out;
  Eigen::MatrixXd volume_rows;
  out.energy = linearization.linearize(x, hessian.data(), out.gradient, volume_rows, &out.weights);
  return out;
}

TEST(Linearization, ExampleWeightTermsMatchCentralDifferences) {
  const TriangleMesh box = grid_box(2);
  TriangleMesh pulled = box, twisted = box;
  for (Vec3& p : pulled.positions) p.x() *= 1.4;
  for (Vec3& p : twisted.positions) {
    const double angle = 0.5 * p.x();
    const double y = p.y() - 0.5, z = p.z() - 0.5;
    p = Vec3(p.x(), 0.5 + std::cos(angle) * y - std::sin(angle) * z,
             0.5 + std::sin(angle) * y + std::cos(angle) * z);
  }
  const ShellModel model(box, {&pulled, &twisted}, Stiffness{});
  std::vector<bool> fixed(box.vertex_count(), false);
  fixed[0] = fixed[5] = true;
  ShellLinearization linearization(model, fixed, 2);
  std::vector<double> hessian(linearization.row_index().size());

  std::vector<Vec3> x = box.positions;
  for (size_t v = 0; v < x.size(); ++v)
    x[v] += 0.03 * Vec3(std::sin(1.0 + v), std::cos(2.0 * v), std::sin(0.5 * v));
  const std::vector<double> alpha = {0.3, 0.6};
  const Linearized at = linearize_at(linearization, model, x, alpha, hessian);
  ASSERT_TRUE(std::isfinite(at.energy));
  ASSERT_EQ(at.weights.cross.rows(), linearization.unknowns());
  ASSERT_EQ(at.weights.cross.cols(), 2);

  const double h = 1e-6;
  for (int i = 0; i < 2; ++i) {
    std::vector<double> up = alpha, down = alpha;
    up[i] += h;
    down[i] -= h;
    const Linearized plus = linearize_at(linearization, model, x, up, hessian);
    const Linearized minus = linearize_at(linearization, model, x, down, hessian);
    const double de = (plus.energy - minus.energy) / (2 * h);
    EXPECT_NEAR(at.weights.gradient[i], de, 1e-6 * std::max(1.0, std::abs(de))) << i;
    const Eigen::VectorXd dg = (plus.gradient - minus.gradient) / (2 * h);
    EXPECT_LT((at.weights.cross.col(i) - dg).norm(), 1e-6 * std::max(1.0, dg.norm())) << i;
    const Eigen::VectorXd dgram = (plus.weights.gradient - minus.weights.gradient) / (2 * h);
    EXPECT_LT((linearization.weight_gram().col(i) - dgram).norm(),
              1e-6 * std::max(1.0, dgram.norm()))
        << i;
  }
}

}  // namespace
}  // namespace shellmorph
