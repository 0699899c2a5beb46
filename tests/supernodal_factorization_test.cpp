// SupernodalFactorization: the same factor as CHOLMOD's numeric
// factorization, on CHOLMOD's analysis, whatever the panel width.
#include "supernodal_factorization.h"

#include "errors.h"
#include "runtime_setting.h"
#include "sparse_cholesky.h"

#include <gtest/gtest.h>

#include <Eigen/Core>

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

namespace shellmorph {
namespace {

//! The upper triangle, in compressed columns, of the 7-point Laplacian of
//! an n x n x n grid plus 3x3 blocks coupling the coordinates of each grid
//! vertex (as a shell's J^T J couples a vertex's x, y and z), with random
//! off-diagonal weights and a diagonal that keeps it positive definite.
//! METIS orders it into supernodes whose updates reach over several panels.
struct GridMatrix {
  int size;
  std::vector<int> column_start, row_index;
  std::vector<double> values;
  explicit GridMatrix(int n, unsigned seed = 1) : size(3 * n * n * n) {
    std::mt19937 random(seed);
    std::uniform_real_distribution<double> weight(0.1, 1.0);
    std::vector<std::vector<std::pair<int, double>>> upper(size);  // per column
    std::vector<double> diagonal(size, 1e-3);
    auto couple = [&](int a, int b) {  // vertices a < b: all 9 pairs of coordinates
      for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j) {
          const double w = weight(random) / 3;
          upper[3 * b + j].push_back({3 * a + i, -w});
          diagonal[3 * a + i] += w;
          diagonal[3 * b + j] += w;
        }
    };
    for (int z = 0; z < n; ++z)
      for (int y = 0; y < n; ++y)
        for (int x = 0; x < n; ++x) {
          const int v = x + n * (y + n * z);
          if (x > 0) couple(v - 1, v);
          if (y > 0) couple(v - n, v);
          if (z > 0) couple(v - n * n, v);
          for (int i = 0; i < 3; ++i)
            for (int j = 0; j < i; ++j) upper[3 * v + i].push_back({3 * v + j, 0.01 * (i + j)});
        }
    column_start.push_back(0);
    for (int c = 0; c < size; ++c) {
      std::sort(upper[c].begin(), upper[c].end());
      for (const auto& [r, w] : upper[c]) {
        row_index.push_back(r);
        values.push_back(w);
      }
      row_index.push_back(c);
      values.push_back(diagonal[c]);
      column_start.push_back(static_cast<int>(row_index.size()));
    }
  }
};

std::vector<double> factor_entries(const SparseCholesky& cholesky) {
  const double* x = static_cast<const double*>(cholesky.factor_memory());
  return std::vector<double>(x, x + cholesky.factor_entries());
}

double largest_difference(const std::vector<double>& a, const std::vector<double>& b) {
  double d = 0;
  for (size_t k = 0; k < a.size(); ++k) d = std::max(d, std::abs(a[k] - b[k]));
  return d;
}

double largest(const std::vector<double>& a) {
  double m = 0;
  for (double v : a) m = std::max(m, std::abs(v));
  return m;
}

TEST(SupernodalFactorization, IsCholmodsFactorForEveryPanelWidth) {
  const GridMatrix g(9);  // 2,187 unknowns
  SparseCholesky cholesky(g.size, g.column_start, g.row_index);
  ASSERT_GT(cholesky.layout().supernodes, 1);
  EXPECT_TRUE(cholesky.has_own_factorization());
  std::copy(g.values.begin(), g.values.end(), cholesky.values());
  ASSERT_TRUE(cholesky.factorize_by_cholmod());
  const std::vector<double> reference = factor_entries(cholesky);
  // Some supernode's update must span several panels of the widths below.
  const SupernodalLayout f = cholesky.layout();
  int widest = 0;
  for (int s = 0; s < f.supernodes; ++s)
    widest = std::max(widest, (f.pi[s + 1] - f.pi[s]) - (f.super[s + 1] - f.super[s]));
  ASSERT_GT(widest, 3 * 64) << "no update over several panels";

  ASSERT_TRUE(cholesky.factorize());  // the default panel width
  EXPECT_LT(largest_difference(factor_entries(cholesky), reference), 1e-12 * largest(reference));
  for (int panel : {1, 7, 64}) {
    SupernodalFactorization numeric(f, reference.size(), g.column_start, g.row_index, panel);
    std::vector<double> x(reference.size(), -1.0);
    ASSERT_TRUE(numeric.factorize(g.values.data(), x.data())) << panel;
    EXPECT_LT(largest_difference(x, reference), 1e-12 * largest(reference)) << panel;
    // Factoring again overwrites what the last factorization left.
    ASSERT_TRUE(numeric.factorize(g.values.data(), x.data())) << panel;
    EXPECT_LT(largest_difference(x, reference), 1e-12 * largest(reference)) << panel;
  }
}

TEST(SupernodalFactorization, SolvesWithCholmodsSolve) {
  const GridMatrix g(6, 7);
  SparseCholesky cholesky(g.size, g.column_start, g.row_index);
  std::copy(g.values.begin(), g.values.end(), cholesky.values());
  ASSERT_TRUE(cholesky.factorize());
  const Eigen::VectorXd rhs = Eigen::VectorXd::Random(g.size);
  const Eigen::VectorXd x = cholesky.solve(rhs);
  EXPECT_LT((cholesky.multiply(x) - rhs).norm(), 1e-10 * rhs.norm());
  // And the rounded copy made of it.
  EXPECT_LT((cholesky.solve_rounded(rhs) - x).norm(), 1e-4 * x.norm());
}

TEST(SupernodalFactorization, RefusesAMatrixThatIsNotPositiveDefinite) {
  GridMatrix g(6, 3);
  SparseCholesky cholesky(g.size, g.column_start, g.row_index);
  // One diagonal entry negative: no Cholesky factor exists.
  const int c = g.size / 2;
  g.values[g.column_start[c + 1] - 1] = -1;
  std::copy(g.values.begin(), g.values.end(), cholesky.values());
  EXPECT_FALSE(cholesky.factorize());
  EXPECT_FALSE(cholesky.factorize_by_cholmod()) << "CHOLMOD agrees";
  // A valid matrix after it factors again.
  g.values[g.column_start[c + 1] - 1] = 10;
  std::copy(g.values.begin(), g.values.end(), cholesky.values());
  EXPECT_TRUE(cholesky.factorize());
}

TEST(SupernodalFactorization, RejectsAnEntryOutsideTheFactor) {
  const GridMatrix g(4);
  SparseCholesky cholesky(g.size, g.column_start, g.row_index);
  const SupernodalLayout f = cholesky.layout();
  // A column c of the first supernode and a later row r that its rows do
  // not hold: the entry (r, c) of P A P^T is not in the factor.
  const int c = f.super[0];
  const std::vector<int> rows(f.rows + f.pi[0], f.rows + f.pi[1]);
  int r = c + 1;
  while (std::find(rows.begin(), rows.end(), r) != rows.end()) ++r;
  ASSERT_LT(r, g.size);
  // In A's numbering, and in its upper triangle.
  const int i = std::min(f.perm[r], f.perm[c]), j = std::max(f.perm[r], f.perm[c]);
  std::vector<int> column_start = g.column_start, row_index = g.row_index;
  auto at = std::lower_bound(row_index.begin() + column_start[j],
                             row_index.begin() + column_start[j + 1], i);
  row_index.insert(at, i);
  for (int k = j + 1; k <= g.size; ++k) ++column_start[k];
  EXPECT_THROW(SupernodalFactorization(f, cholesky.factor_entries(), column_start, row_index),
               SolverError);
  EXPECT_NO_THROW(
      SupernodalFactorization(f, cholesky.factor_entries(), g.column_start, g.row_index));
}

TEST(SupernodalFactorization, GivesTheSameBitsOnOneThreadOrTwo) {
  // The elimination tree splits into two groups factored side by side; group
  // 1's updates of the supernodes above both are summed apart and added after
  // them, on one thread as on two.
  const GridMatrix g(9, 5);
  SparseCholesky cholesky(g.size, g.column_start, g.row_index);
  std::copy(g.values.begin(), g.values.end(), cholesky.values());
  ASSERT_TRUE(cholesky.factorize_by_cholmod());
  const std::vector<double> reference = factor_entries(cholesky);
  const SupernodalLayout f = cholesky.layout();
  // The root, in the top, is the grid's middle plane: tiles of 16 make
  // several columns of tiles, whose tasks the two threads share.
  const int root = f.supernodes - 1;
  ASSERT_GE(f.super[root + 1] - f.super[root], 4 * 16);
  for (const auto& [panel, tile] : {std::pair{7, 16}, std::pair{256, 100}, std::pair{256, 256}}) {
    SupernodalFactorization numeric(f, reference.size(), g.column_start, g.row_index, panel,
                                    SupernodalFactorization::kSavedFlops, tile);
    ASSERT_TRUE(numeric.splits()) << "2,187 unknowns save more than a thread costs";
    EXPECT_LT(numeric.two_thread_share(), 0.8) << "the groups are balanced";
    EXPECT_GT(numeric.side_entries(), 0u);
    EXPECT_LT(numeric.side_entries(), reference.size() / 2) << "the top's copy only";
    std::vector<double> one(reference.size(), -1.0), two(reference.size(), -2.0);
    ASSERT_TRUE(numeric.factorize(g.values.data(), one.data(), 1)) << panel << " " << tile;
    ASSERT_TRUE(numeric.factorize(g.values.data(), two.data(), 2)) << panel << " " << tile;
    EXPECT_TRUE(one == two) << panel << " " << tile;
    EXPECT_LT(largest_difference(two, reference), 1e-12 * largest(reference))
        << panel << " " << tile;
    // Again, on three threads (two are used): the copy starts from zero.
    ASSERT_TRUE(numeric.factorize(g.values.data(), two.data(), 3)) << panel << " " << tile;
    EXPECT_TRUE(one == two) << panel << " " << tile;
  }
  // As SparseCholesky runs it.
  ASSERT_TRUE(cholesky.factorize(1));
  const std::vector<double> one = factor_entries(cholesky);
  ASSERT_TRUE(cholesky.factorize(2));
  EXPECT_TRUE(factor_entries(cholesky) == one);
}

TEST(SupernodalFactorization, KeepsSmallFactorsOnOneThread) {
  const GridMatrix g(3);  // 81 unknowns: a thread would cost more than it saves
  SparseCholesky cholesky(g.size, g.column_start, g.row_index);
  const SupernodalLayout f = cholesky.layout();
  ASSERT_GT(f.supernodes, 2);
  const SupernodalFactorization numeric(f, cholesky.factor_entries(), g.column_start, g.row_index);
  EXPECT_FALSE(numeric.splits());
  EXPECT_EQ(numeric.two_thread_share(), 1);
  EXPECT_EQ(numeric.side_entries(), 0u);
  // Unless told that any saving pays.
  EXPECT_TRUE(
      SupernodalFactorization(f, cholesky.factor_entries(), g.column_start, g.row_index, 256, 0)
          .splits());
}

TEST(SupernodalFactorization, RefusesANegativePivotInEitherGroupOrTheTop) {
  // A negative diagonal entry in each supernode in turn: in group 0, group 1
  // or the top, on one thread or two, the factorization fails, and the next
  // one, of a valid matrix, is the same as ever.
  GridMatrix g(5, 11);
  SparseCholesky cholesky(g.size, g.column_start, g.row_index);
  const SupernodalLayout f = cholesky.layout();
  SupernodalFactorization numeric(f, cholesky.factor_entries(), g.column_start, g.row_index, 256,
                                  0);
  ASSERT_TRUE(numeric.splits());
  std::vector<double> reference(cholesky.factor_entries()), x(reference.size());
  ASSERT_TRUE(numeric.factorize(g.values.data(), reference.data(), 2));
  for (int s = 0; s < f.supernodes; ++s) {
    const int column = f.perm[f.super[s]];  // in A's numbering
    double& diagonal = g.values[g.column_start[column + 1] - 1];
    const double kept = diagonal;
    diagonal = -1;
    for (int threads : {1, 2})
      EXPECT_FALSE(numeric.factorize(g.values.data(), x.data(), threads)) << s;
    diagonal = kept;
    ASSERT_TRUE(numeric.factorize(g.values.data(), x.data(), 2)) << s;
    EXPECT_TRUE(x == reference) << s;
  }
}

TEST(SupernodalFactorization, IsTheSameForAnyOpenBlasThreadCountAndLeavesIt) {
  // Every BLAS call of the factorizations and of CHOLMOD's solves runs on
  // one thread, whatever OpenBLAS's count; the process has its count back
  // afterwards.
  const RuntimeSetting& threads = openblas_threads();
  ASSERT_TRUE(threads.found())
      << "the BLAS in the process is not OpenBLAS (scripts/install-deps.sh)";
  const int before = threads.get();
  GridMatrix g(9, 2);  // a top big enough for OpenBLAS to thread its calls
  SparseCholesky cholesky(g.size, g.column_start, g.row_index);
  std::copy(g.values.begin(), g.values.end(), cholesky.values());
  const Eigen::VectorXd rhs = Eigen::VectorXd::Random(g.size);
  std::vector<double> factors[2];
  Eigen::VectorXd solved[2];
  for (int count : {1, 2}) {
    threads.set(count);
    ASSERT_TRUE(cholesky.factorize(2));
    EXPECT_EQ(threads.get(), count);
    factors[count - 1] = factor_entries(cholesky);
    solved[count - 1] = cholesky.solve(rhs);
    EXPECT_EQ(threads.get(), count);
  }
  EXPECT_TRUE(factors[0] == factors[1]);
  EXPECT_TRUE(solved[0] == solved[1]);
  g.values.back() = -1;  // and when it fails
  std::copy(g.values.begin(), g.values.end(), cholesky.values());
  EXPECT_FALSE(cholesky.factorize(2));
  EXPECT_EQ(threads.get(), 2);
  threads.set(before);
}

}  // namespace
}  // namespace shellmorph
