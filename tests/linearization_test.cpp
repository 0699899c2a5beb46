// The linearization's parts that involve the example weights against
// central differences: J_alpha^T r is dE/dalpha, J_x^T J_alpha the change of
// J_x^T r with alpha (J_x does not depend on alpha), J_alpha^T J_alpha the
// change of J_alpha^T r. And the matrix with the edges' second-order terms
// against central differences of the gradient, and its products and
// diagonal taken without assembling it against the assembled matrix.

#include "linearization.h"
#include "shell.h"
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
                        const std::vector<Vec3>& x, const std::vector<double>& alpha) {
  linearization.set_targets(model.targets(alpha));
  Linearized out;
  Eigen::MatrixXd volume_rows;
  out.energy = linearization.linearize(x, out.gradient, volume_rows, &out.weights);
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

  std::vector<Vec3> x = box.positions;
  for (size_t v = 0; v < x.size(); ++v)
    x[v] += 0.03 * Vec3(std::sin(1.0 + v), std::cos(2.0 * v), std::sin(0.5 * v));
  const std::vector<double> alpha = {0.3, 0.6};
  const Linearized at = linearize_at(linearization, model, x, alpha);
  ASSERT_TRUE(std::isfinite(at.energy));
  ASSERT_EQ(at.weights.cross.rows(), linearization.unknowns());
  ASSERT_EQ(at.weights.cross.cols(), 2);

  const double h = 1e-6;
  for (int i = 0; i < 2; ++i) {
    std::vector<double> up = alpha, down = alpha;
    up[i] += h;
    down[i] -= h;
    const Linearized plus = linearize_at(linearization, model, x, up);
    const Linearized minus = linearize_at(linearization, model, x, down);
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

// A flat 3 x 3 grid of vertices (open: no volume block), 8 triangles.
TriangleMesh flat_grid() {
  TriangleMesh mesh;
  for (int j = 0; j < 3; ++j)
    for (int i = 0; i < 3; ++i) mesh.positions.emplace_back(i, j, 0.0);
  for (int j = 0; j < 2; ++j)
    for (int i = 0; i < 2; ++i) {
      const int a = 3 * j + i;
      mesh.triangles.push_back({a, a + 1, a + 4});
      mesh.triangles.push_back({a, a + 4, a + 3});
    }
  return mesh;
}

// The assembled matrix (upper triangle, compressed columns) times p.
Eigen::VectorXd multiply_upper(const ShellLinearization& linearization,
                               const std::vector<double>& values, const Eigen::VectorXd& p) {
  Eigen::VectorXd y = Eigen::VectorXd::Zero(p.size());
  const std::vector<int>& start = linearization.column_start();
  const std::vector<int>& rows = linearization.row_index();
  for (int c = 0; c < linearization.unknowns(); ++c)
    for (int e = start[c]; e < start[c + 1]; ++e) {
      const int r = rows[e];
      y[r] += values[e] * p[c];
      if (r != c) y[c] += values[e] * p[r];
    }
  return y;
}

// Stretching only (no bending, no volume), so the energy's Hessian is J^T J
// plus the edges' r d2r: with every edge stretched it is the assembled matrix
// exactly; with every edge compressed the terms are left out, so the matrix
// is J^T J whether they are on or not.
TEST(Linearization, SecondOrderTermsOfStretchedEdgesMatchTheHessian) {
  const TriangleMesh rest = flat_grid();
  Stiffness stiffness;
  stiffness.bend = 0;
  const ShellModel model(rest, {&rest}, stiffness);
  std::vector<bool> fixed(rest.vertex_count(), false);
  fixed[0] = fixed[8] = true;
  ShellLinearization linearization(model, fixed, 2);
  linearization.set_targets(model.targets({0.0}));
  std::vector<double> values(linearization.row_index().size());
  Eigen::VectorXd gradient;
  Eigen::MatrixXd volume_rows;
  Eigen::VectorXd p(linearization.unknowns());
  for (int i = 0; i < p.size(); ++i) p[i] = std::sin(1.0 + 3.0 * i);

  auto moved = [&](const std::vector<Vec3>& x, double h) {
    std::vector<Vec3> y = x;
    for (size_t v = 0; v < y.size(); ++v) {
      const int u = linearization.unknown_of(static_cast<int>(v));
      if (u >= 0) y[v] += h * p.segment<3>(u);
    }
    return y;
  };
  auto gradient_at = [&](const std::vector<Vec3>& x) {
    Eigen::VectorXd g;
    linearization.linearize(x, g, volume_rows);
    return g;
  };
  auto matrix_times_p = [&](const std::vector<Vec3>& x, bool second_order) {
    linearization.set_second_order(second_order);
    linearization.linearize(x, gradient, volume_rows);
    linearization.assemble(values.data());
    linearization.set_second_order(false);
    return multiply_upper(linearization, values, p);
  };

  for (const double scale : {1.3, 0.8}) {
    std::vector<Vec3> x = rest.positions;
    for (size_t v = 0; v < x.size(); ++v)
      x[v] = scale * x[v] + 0.02 * Vec3(std::sin(2.0 * v), std::cos(1.0 + v), std::sin(0.7 * v));
    const double h = 1e-6;
    const Eigen::VectorXd hessian_p =
        (gradient_at(moved(x, h)) - gradient_at(moved(x, -h))) / (2 * h);
    const Eigen::VectorXd gauss_newton = matrix_times_p(x, false);
    const Eigen::VectorXd with_terms = matrix_times_p(x, true);
    const double tolerance = 1e-6 * hessian_p.norm();
    if (scale > 1) {
      EXPECT_LT((with_terms - hessian_p).norm(), tolerance);
      EXPECT_GT((gauss_newton - hessian_p).norm(), 1e3 * tolerance);  // the terms matter here
    } else {
      EXPECT_EQ(with_terms, gauss_newton);
      EXPECT_GT((gauss_newton - hessian_p).norm(), 1e3 * tolerance);
    }
  }
}

// The solver factors only now and then, so it assembles J^T J only then and
// takes its other products from the blocks' Jacobians: they must be the
// assembled matrix's, with and without the second-order terms, with pinned
// vertices, and after energy evaluations elsewhere (which overwrite the
// residuals but not the Jacobians).
TEST(Linearization, ProductsAndDiagonalWithoutAssemblyMatchTheAssembledMatrix) {
  const TriangleMesh box = grid_box(3);
  TriangleMesh pulled = box;
  for (Vec3& p : pulled.positions) p = Vec3(1.3 * p.x(), 0.9 * p.y(), p.z() + 0.2 * p.x() * p.y());
  const ShellModel model(box, {&pulled}, Stiffness{});
  std::vector<bool> fixed(box.vertex_count(), false);
  fixed[0] = fixed[7] = true;
  ShellLinearization linearization(model, fixed, 3);
  linearization.set_targets(model.targets({0.6}));
  std::vector<Vec3> x = box.positions;
  for (size_t v = 0; v < x.size(); ++v)
    x[v] += 0.05 * Vec3(std::sin(1.0 + v), std::cos(2.0 * v), std::sin(0.5 * v));
  Eigen::VectorXd p(linearization.unknowns());
  for (int i = 0; i < p.size(); ++i) p[i] = std::cos(0.3 + 1.7 * i);
  std::vector<double> values(linearization.row_index().size());
  std::vector<double> later(values.size(), -1.0);
  Eigen::VectorXd gradient, product;
  Eigen::MatrixXd volume_rows;
  for (const bool second_order : {false, true}) {
    linearization.set_second_order(second_order);
    linearization.linearize(x, gradient, volume_rows);
    linearization.assemble(values.data());
    const Eigen::VectorXd expected = multiply_upper(linearization, values, p);
    std::vector<double> diagonal;
    std::vector<Vec3> elsewhere = x;
    elsewhere[3] += Vec3(0.1, 0, 0);
    ASSERT_TRUE(std::isfinite(linearization.energy(elsewhere)));
    linearization.multiply(p, product);
    linearization.hessian_diagonal(diagonal);
    linearization.assemble(later.data());
    EXPECT_LT((product - expected).norm(), 1e-13 * expected.norm()) << second_order;
    ASSERT_EQ(diagonal.size(), static_cast<size_t>(linearization.unknowns()));
    for (int i = 0; i < linearization.unknowns(); ++i)
      EXPECT_NEAR(diagonal[i], values[linearization.diagonal()[i]], 1e-13 * std::abs(diagonal[i]));
    EXPECT_EQ(later, values) << second_order;
  }
  // The second-order terms are there to be matched: some edges are stretched.
  std::vector<double> without(values.size());
  linearization.set_second_order(false);
  linearization.linearize(x, gradient, volume_rows);
  linearization.assemble(without.data());
  EXPECT_NE(without, values);
}

// Evaluation and products split the edges and the wedges among the threads
// (each thread a share of both): with one, two or three threads the energy,
// the gradient and a product with J^T J must be the same bits, and the
// energy the model's own sum. The box has enough blocks for three threads
// and for the threaded product (ShellLinearization::multiply).
TEST(Linearization, EvaluationAndProductsOnSeveralThreadsGiveTheSameBitsAsOne) {
  const TriangleMesh box = grid_box(34);
  TriangleMesh pulled = box;
  for (Vec3& p : pulled.positions) p = Vec3(1.2 * p.x(), p.y() + 0.3 * p.x() * p.z(), 0.8 * p.z());
  const ShellModel model(box, {&pulled}, Stiffness{});
  ASSERT_GE(model.topology().edges.size() + model.topology().wedges.size(), 40000u);
  std::vector<bool> fixed(box.vertex_count(), false);
  fixed[0] = true;
  std::vector<Vec3> x = box.positions;
  for (size_t v = 0; v < x.size(); ++v)
    x[v] += 0.002 * Vec3(std::sin(1.0 + v), std::cos(2.0 * v), std::sin(0.5 * v));
  const ShellQuantities targets = model.targets({0.5});
  const double expected = shell_energy(model, targets, x).total();
  double one_energy = 0;
  Eigen::VectorXd one_gradient, one_product;
  for (const int threads : {1, 2, 3}) {
    ShellLinearization linearization(model, fixed, threads);
    linearization.set_targets(targets);
    linearization.set_second_order(true);  // the product's edge terms too
    Eigen::VectorXd gradient, product;
    Eigen::MatrixXd volume_rows;
    const double energy = linearization.linearize(x, gradient, volume_rows);
    EXPECT_NEAR(energy, expected, 1e-12 * expected) << threads;
    EXPECT_EQ(linearization.energy(x), energy) << threads;
    Eigen::VectorXd p(linearization.unknowns());
    for (int i = 0; i < p.size(); ++i) p[i] = std::cos(0.3 + 1.7 * i);
    linearization.multiply(p, product);
    if (threads == 1) {
      one_energy = energy;
      one_gradient = gradient;
      one_product = product;
      continue;
    }
    EXPECT_EQ(energy, one_energy) << threads;
    ASSERT_EQ(gradient.size(), one_gradient.size());
    EXPECT_TRUE(gradient == one_gradient) << threads;
    EXPECT_TRUE(product == one_product) << threads;
  }
}

}  // namespace
}  // namespace shellmorph
