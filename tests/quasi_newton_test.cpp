#include "quasi_newton.h"

#include "errors.h"

#include <gtest/gtest.h>

#include <Eigen/Cholesky>
#include <Eigen/QR>

#include <functional>
#include <random>

namespace shellmorph {
namespace {

Eigen::VectorXd random_vector(int n, std::mt19937& random) {
  std::normal_distribution<double> normal;
  Eigen::VectorXd v(n);
  for (int i = 0; i < n; ++i) v[i] = normal(random);
  return v;
}

//! A symmetric positive definite matrix with eigenvalues from 1 to 100.
Eigen::MatrixXd random_spd(int n, std::mt19937& random) {
  Eigen::MatrixXd m(n, n);
  for (int j = 0; j < n; ++j) m.col(j) = random_vector(n, random);
  const Eigen::HouseholderQR<Eigen::MatrixXd> qr(m);
  const Eigen::MatrixXd q = qr.householderQ();
  Eigen::VectorXd eigenvalues = Eigen::VectorXd::LinSpaced(n, 1, 100);
  return q * eigenvalues.asDiagonal() * q.transpose();
}

const auto identity = [](const Eigen::VectorXd& v) { return v; };

TEST(QuasiNewtonMemory, WithoutPairsAppliesTheInitialMatrix) {
  std::mt19937 random(1);
  const QuasiNewtonMemory memory(3);
  const Eigen::VectorXd v = random_vector(5, random);
  const Eigen::VectorXd h = memory.apply(v, [](const Eigen::VectorXd& x) { return 2.0 * x; });
  EXPECT_TRUE(memory.empty());
  EXPECT_LT((h - 2.0 * v).norm(), 1e-15 * v.norm());
}

TEST(QuasiNewtonMemory, MeetsTheSecantEquationOfTheNewestPair) {
  std::mt19937 random(2);
  const int n = 8;
  const Eigen::MatrixXd a = random_spd(n, random);
  const Eigen::MatrixXd preconditioner = random_spd(n, random) / 100;
  const auto initial = [&](const Eigen::VectorXd& v) -> Eigen::VectorXd {
    return preconditioner * v;
  };
  QuasiNewtonMemory memory(4);
  for (int k = 0; k < 6; ++k) {
    const Eigen::VectorXd s = random_vector(n, random);
    const Eigen::VectorXd y = a * s;
    ASSERT_TRUE(memory.add(s, y));
    EXPECT_LT((memory.apply(y, initial) - s).norm(), 1e-10 * s.norm()) << "pair " << k;
  }
  EXPECT_EQ(memory.size(), 4);
  // Positive definite: every direction it gives is a descent direction.
  for (int k = 0; k < 20; ++k) {
    const Eigen::VectorXd v = random_vector(n, random);
    EXPECT_GT(v.dot(memory.apply(v, initial)), 0);
  }
}

TEST(QuasiNewtonMemory, DropsTheOldestPairFirst) {
  std::mt19937 random(3);
  const int n = 6;
  const Eigen::MatrixXd a = random_spd(n, random);
  std::vector<Eigen::VectorXd> s, y;
  for (int k = 0; k < 3; ++k) {
    s.push_back(random_vector(n, random));
    y.push_back(a * s.back());
  }
  QuasiNewtonMemory all(2), newest(2);
  for (int k = 0; k < 3; ++k) all.add(s[k], y[k]);
  for (int k = 1; k < 3; ++k) newest.add(s[k], y[k]);
  const Eigen::VectorXd v = random_vector(n, random);
  EXPECT_EQ(all.size(), 2);
  EXPECT_LT((all.apply(v, identity) - newest.apply(v, identity)).norm(), 1e-14 * v.norm());
}

TEST(QuasiNewtonMemory, RefusesPairsWithoutPositiveCurvature) {
  QuasiNewtonMemory memory(3);
  const Eigen::Vector3d s(1, 0, 0);
  EXPECT_FALSE(memory.add(s, Eigen::Vector3d(-1, 2, 0)));  // s.y < 0
  EXPECT_FALSE(memory.add(s, Eigen::Vector3d(0, 1, 0)));   // s.y = 0
  EXPECT_FALSE(memory.add(s, Eigen::Vector3d(NAN, 1, 0)));
  EXPECT_TRUE(memory.empty());
  EXPECT_TRUE(memory.add(s, Eigen::Vector3d(0.5, 1, 0)));
  EXPECT_EQ(memory.size(), 1);
  memory.clear();
  EXPECT_TRUE(memory.empty());
}

// BFGS with exact line searches minimizes a quadratic in n steps (its
// directions are conjugate), and in one when the initial matrix is the
// inverse Hessian itself.
TEST(QuasiNewtonMemory, MinimizesAQuadraticInAsManyStepsAsUnknowns) {
  std::mt19937 random(4);
  const int n = 7;
  const Eigen::MatrixXd a = random_spd(n, random);
  const Eigen::VectorXd b = random_vector(n, random);
  const Eigen::LDLT<Eigen::MatrixXd> exact(a);
  auto steps_to_minimum = [&](const std::function<Eigen::VectorXd(const Eigen::VectorXd&)>& h0) {
    QuasiNewtonMemory memory(n);
    Eigen::VectorXd x = Eigen::VectorXd::Zero(n);
    Eigen::VectorXd g = a * x - b;
    for (int k = 1; k <= 3 * n; ++k) {
      const Eigen::VectorXd d = -memory.apply(g, h0);
      const double step = -g.dot(d) / d.dot(a * d);  // exact line search
      const Eigen::VectorXd s = step * d;
      x += s;
      const Eigen::VectorXd g_next = a * x - b;
      memory.add(s, g_next - g);
      g = g_next;
      if (g.norm() < 1e-9 * b.norm()) return k;
    }
    return 3 * n + 1;
  };
  EXPECT_EQ(steps_to_minimum(identity), n);
  EXPECT_EQ(
      steps_to_minimum([&](const Eigen::VectorXd& v) -> Eigen::VectorXd { return exact.solve(v); }),
      1);
}

TEST(QuasiNewtonMemory, NeedsAPair) { EXPECT_THROW(QuasiNewtonMemory(0), SolverError); }

}  // namespace
}  // namespace shellmorph
