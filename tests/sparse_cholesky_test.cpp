// SparseCholesky: CHOLMOD on a fixed pattern, and the OpenMP setting it
// changes only for the duration of its calls.
#include "sparse_cholesky.h"

#include "errors.h"
#include "runtime_setting.h"

#include <gtest/gtest.h>

#include <Eigen/Dense>

#include <vector>

namespace shellmorph {
namespace {

//! The upper triangle of a tridiagonal matrix: d on the diagonal, o off it.
struct Tridiagonal {
  int size;
  std::vector<int> column_start, row_index;
  std::vector<double> values;
  Tridiagonal(int n, double d, double o) : size(n) {
    column_start.push_back(0);
    for (int c = 0; c < n; ++c) {
      if (c > 0) {
        row_index.push_back(c - 1);
        values.push_back(o);
      }
      row_index.push_back(c);
      values.push_back(d);
      column_start.push_back(static_cast<int>(row_index.size()));
    }
  }
  Eigen::MatrixXd dense() const {
    Eigen::MatrixXd a = Eigen::MatrixXd::Zero(size, size);
    for (int c = 0; c < size; ++c)
      for (int k = column_start[c]; k < column_start[c + 1]; ++k)
        a(row_index[k], c) = a(c, row_index[k]) = values[k];
    return a;
  }
};

TEST(SparseCholesky, SolvesAndMultipliesLikeTheDenseMatrix) {
  const Tridiagonal t(50, 4.0, -1.0);
  SparseCholesky cholesky(t.size, t.column_start, t.row_index);
  std::copy(t.values.begin(), t.values.end(), cholesky.values());
  ASSERT_TRUE(cholesky.factorize());
  const Eigen::MatrixXd a = t.dense();
  const Eigen::MatrixXd rhs = Eigen::MatrixXd::Random(t.size, 3);
  EXPECT_LT((a * cholesky.solve(rhs) - rhs).norm(), 1e-12 * rhs.norm());
  const Eigen::VectorXd p = Eigen::VectorXd::Random(t.size);
  EXPECT_LT((cholesky.multiply(p) - a * p).norm(), 1e-12 * (a * p).norm());
}

//! The upper triangle of the 5-point Laplacian of an n x n grid plus
//! `shift` times the identity: METIS orders it into supernodes of many
//! columns. With `free_boundary` the diagonal is the vertex's number of
//! neighbours, so that the constant vector is in the null space of the
//! Laplacian and the matrix has a condition number of about 8 / shift.
struct GridLaplacian {
  int size;
  std::vector<int> column_start, row_index;
  std::vector<double> values;
  GridLaplacian(int n, double shift, bool free_boundary = false) : size(n * n) {
    column_start.push_back(0);
    for (int c = 0; c < size; ++c) {
      const int x = c % n, y = c / n;
      if (y > 0) {  // rows in increasing order
        row_index.push_back(c - n);
        values.push_back(-1);
      }
      if (x > 0) {
        row_index.push_back(c - 1);
        values.push_back(-1);
      }
      row_index.push_back(c);
      const int neighbours = (x > 0) + (x < n - 1) + (y > 0) + (y < n - 1);
      values.push_back((free_boundary ? neighbours : 4) + shift);
      column_start.push_back(static_cast<int>(row_index.size()));
    }
  }
};

//! The matrix of g times x (both triangles).
Eigen::VectorXd product(const GridLaplacian& g, const Eigen::VectorXd& x) {
  Eigen::VectorXd y = Eigen::VectorXd::Zero(g.size);
  for (int c = 0; c < g.size; ++c)
    for (int k = g.column_start[c]; k < g.column_start[c + 1]; ++k) {
      const int r = g.row_index[k];
      y[r] += g.values[k] * x[c];
      if (r != c) y[c] += g.values[k] * x[r];
    }
  return y;
}

void factor(SparseCholesky& cholesky, const GridLaplacian& g) {
  std::copy(g.values.begin(), g.values.end(), cholesky.values());
  ASSERT_TRUE(cholesky.factorize());
}

TEST(SparseCholesky, RoundedSolveIsTheSolveToSinglePrecisionWithTheLatestFactor) {
  GridLaplacian g(40, 0.5);
  SparseCholesky cholesky(g.size, g.column_start, g.row_index);
  factor(cholesky, g);
  const Eigen::VectorXd rhs = Eigen::VectorXd::Random(g.size);
  Eigen::VectorXd exact = cholesky.solve(rhs);
  Eigen::VectorXd rounded = cholesky.solve_rounded(rhs);
  EXPECT_LT((rounded - exact).norm(), 1e-5 * exact.norm());
  EXPECT_GT((rounded - exact).norm(), 0.0) << "not rounded at all?";
  EXPECT_EQ(cholesky.solve_rounded(rhs), rounded) << "the same bits on every call";
  // A new factorization (another shift) makes a new rounded copy.
  factor(cholesky, GridLaplacian(40, 2.0));
  exact = cholesky.solve(rhs);
  rounded = cholesky.solve_rounded(rhs);
  EXPECT_LT((rounded - exact).norm(), 1e-5 * exact.norm());
  EXPECT_GT((rounded - exact).norm(), 0.0);
}

TEST(SparseCholesky, RoundingTakesTheExactFactorsPlace) {
  // The rounded copy lives in the factor's own memory, so it costs none of
  // its own (bench/README, session 17: peak RSS of the 100k tube 2,034 ->
  // 1,578 MiB), and the exact solves wait for the next factorization.
  const GridLaplacian g(40, 0.5);
  SparseCholesky cholesky(g.size, g.column_start, g.row_index);
  factor(cholesky, g);
  const Eigen::VectorXd rhs = Eigen::VectorXd::Random(g.size);
  const Eigen::VectorXd exact = cholesky.solve(rhs);
  EXPECT_TRUE(cholesky.has_exact_factor());
  const Eigen::VectorXd rounded = cholesky.solve_rounded(rhs);
  EXPECT_EQ(static_cast<const void*>(cholesky.rounded().values()), cholesky.factor_memory());
  EXPECT_FALSE(cholesky.has_exact_factor());
  EXPECT_LT((rounded - exact).norm(), 1e-5 * exact.norm());
  EXPECT_THROW(cholesky.solve(rhs), SolverError) << "the doubles are gone";
  factor(cholesky, g);
  EXPECT_TRUE(cholesky.has_exact_factor());
  EXPECT_EQ(cholesky.solve(rhs), exact) << "the same factor again";
  EXPECT_EQ(cholesky.solve_rounded(rhs), rounded) << "and the same rounded copy";
}

TEST(SparseCholesky, RoundedSolveLosesANearlySingularFactor) {
  // Why the solver goes back to exact solves for the rest of a frame when
  // the conjugate gradients fail with the rounded factor: with a condition
  // number of about 1e10 and right-hand sides that leave out the nearly
  // null (constant) direction, the rounded solve leaks into it and is off by
  // percents, the exact one is not.
  const GridLaplacian nearly_singular(40, 1e-9, true);
  SparseCholesky cholesky(nearly_singular.size, nearly_singular.column_start,
                          nearly_singular.row_index);
  factor(cholesky, nearly_singular);
  Eigen::VectorXd rhs = Eigen::VectorXd::Random(nearly_singular.size);
  rhs.array() -= rhs.mean();
  const Eigen::VectorXd exact = cholesky.solve(rhs);
  EXPECT_LT((product(nearly_singular, exact) - rhs).norm(), 1e-4 * rhs.norm());
  EXPECT_GT((cholesky.solve_rounded(rhs) - exact).norm(), 1e-2 * exact.norm());
}

TEST(SparseCholesky, RoundedSolveKernelsGiveTheSameBits) {
  if (!RoundedFactor::avx2_supported()) GTEST_SKIP() << "this processor has no AVX2";
  const GridLaplacian g(40, 0.5);
  SparseCholesky cholesky(g.size, g.column_start, g.row_index);
  factor(cholesky, g);
  for (int k = 0; k < 3; ++k) {
    const Eigen::VectorXd rhs = Eigen::VectorXd::Random(g.size);
    factor(cholesky, g);
    const Eigen::VectorXd exact = cholesky.solve(rhs);
    const Eigen::VectorXd portable =
        cholesky.solve_rounded(rhs, 1, RoundedFactor::Kernel::portable);
    const Eigen::VectorXd avx2 = cholesky.solve_rounded(rhs, 1, RoundedFactor::Kernel::avx2);
    EXPECT_GT((portable - exact).norm(), 0.0) << "rounded";
    EXPECT_EQ(portable, avx2);
  }
}

TEST(SparseCholesky, RoundedSolveOnTwoThreadsGivesTheSameBits) {
  // The elimination tree splits into two groups of subtrees solved side by
  // side; their updates of the rows above them are summed apart and added in
  // a fixed order, so one thread gives the same bits (and --threads cannot
  // change the output).
  const GridLaplacian g(120, 0.5);
  SparseCholesky cholesky(g.size, g.column_start, g.row_index);
  factor(cholesky, g);
  for (int k = 0; k < 3; ++k) {
    const Eigen::VectorXd rhs = Eigen::VectorXd::Random(g.size);
    factor(cholesky, g);
    const Eigen::VectorXd exact = cholesky.solve(rhs);
    const Eigen::VectorXd one = cholesky.solve_rounded(rhs, 1);
    ASSERT_TRUE(cholesky.rounded().uses_two_threads());
    EXPECT_LT(cholesky.rounded().two_thread_share(), 0.7) << "the groups are balanced";
    const Eigen::VectorXd two = cholesky.solve_rounded(rhs, 2);
    EXPECT_EQ(one, two);
    EXPECT_LT((two - exact).norm(), 1e-5 * exact.norm());
    EXPECT_GT((two - exact).norm(), 0.0) << "rounded";
    EXPECT_EQ(cholesky.solve_rounded(rhs, 2, RoundedFactor::Kernel::portable), two);
  }
}

TEST(SparseCholesky, RoundedSolveOfSeveralColumnsGivesEachColumnsBits) {
  // Two columns share each reading of the factor; each column's sums are
  // the one column's, in the same order, on either kernel and thread count.
  const GridLaplacian g(120, 0.5);
  SparseCholesky cholesky(g.size, g.column_start, g.row_index);
  factor(cholesky, g);
  std::vector<RoundedFactor::Kernel> kernels = {RoundedFactor::Kernel::portable};
  if (RoundedFactor::avx2_supported()) kernels.push_back(RoundedFactor::Kernel::avx2);
  for (int columns = 1; columns <= 5; ++columns) {
    const Eigen::MatrixXd rhs = Eigen::MatrixXd::Random(g.size, columns);
    for (RoundedFactor::Kernel kernel : kernels)
      for (int threads : {1, 2}) {
        const Eigen::MatrixXd together = cholesky.solve_rounded_columns(rhs, threads, kernel);
        ASSERT_EQ(together.cols(), columns);
        for (int c = 0; c < columns; ++c)
          EXPECT_EQ(Eigen::VectorXd(together.col(c)),
                    cholesky.solve_rounded(rhs.col(c), threads, kernel))
              << columns << " columns, column " << c << ", " << threads << " threads";
      }
  }
}

TEST(SparseCholesky, RoundsOnTwoThreadsIntoTheSameFloats) {
  // A large factor is rounded in two parts side by side, each into the first
  // half of its own bytes: the second part's floats start elsewhere than on
  // one thread, but they are the same floats and the solves the same bits.
  const GridLaplacian g(120, 0.5);
  SparseCholesky cholesky(g.size, g.column_start, g.row_index);
  ASSERT_GE(cholesky.factor_entries(), RoundedFactor::kSplitRounding);
  const SupernodalLayout layout = cholesky.layout();
  auto rounded_blocks = [&] {
    std::vector<std::vector<float>> blocks(layout.supernodes);
    for (int s = 0; s < layout.supernodes; ++s) {
      const std::size_t size = static_cast<std::size_t>(layout.super[s + 1] - layout.super[s]) *
                               (layout.pi[s + 1] - layout.pi[s]);
      blocks[s].assign(cholesky.rounded().block(s), cholesky.rounded().block(s) + size);
    }
    return blocks;
  };
  const Eigen::VectorXd rhs = Eigen::VectorXd::Random(g.size);
  factor(cholesky, g);
  const Eigen::VectorXd one = cholesky.solve_rounded(rhs, 1);
  const auto one_blocks = rounded_blocks();
  const float* start = cholesky.rounded().values();
  const int last = layout.supernodes - 1;
  EXPECT_EQ(cholesky.rounded().block(last), start + layout.px[last]) << "one part";
  factor(cholesky, g);
  const Eigen::VectorXd two = cholesky.solve_rounded(rhs, 2);
  EXPECT_EQ(cholesky.rounded().block(0), start);
  EXPECT_GT(cholesky.rounded().block(last), start + layout.px[last]) << "two parts";
  EXPECT_EQ(rounded_blocks(), one_blocks);
  EXPECT_EQ(two, one);
  EXPECT_EQ(cholesky.solve_rounded(rhs, 1), one) << "the two parts' copy solved on one thread";
  const Eigen::VectorXd exact = [&] {
    factor(cholesky, g);
    return Eigen::VectorXd(cholesky.solve(rhs));
  }();
  EXPECT_LT((two - exact).norm(), 1e-5 * exact.norm());
}

TEST(SparseCholesky, LeavesTheProcessOpenMpSettingAsItWas) {
  // CHOLMOD's OpenMP regions run with one thread during its calls
  // (sparse_cholesky.cpp); other OpenMP users in the process keep their
  // nesting limit. Debian's CHOLMOD brings libgomp into the process.
  const RuntimeSetting levels =
      RuntimeSetting::find("omp_get_max_active_levels", "omp_set_max_active_levels");
  ASSERT_TRUE(levels.found()) << "no OpenMP runtime in the process (CHOLMOD built without OpenMP?)";
  auto get = levels.get;
  auto set = levels.set;
  const int before = get();
  set(1);
  const Tridiagonal t(200, 4.0, -1.0);
  SparseCholesky cholesky(t.size, t.column_start, t.row_index);
  std::copy(t.values.begin(), t.values.end(), cholesky.values());
  EXPECT_EQ(get(), 1) << "after the analysis";
  ASSERT_TRUE(cholesky.factorize());
  EXPECT_EQ(get(), 1) << "after the factorization";
  cholesky.solve(Eigen::VectorXd::Ones(t.size));
  EXPECT_EQ(get(), 1) << "after the solve";
  set(before);
}

}  // namespace
}  // namespace shellmorph
