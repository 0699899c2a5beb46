// SparseCholesky: CHOLMOD on a fixed pattern, and the OpenMP setting it
// changes only for the duration of its calls.
#include "sparse_cholesky.h"

#include <dlfcn.h>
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

TEST(SparseCholesky, LeavesTheProcessOpenMpSettingAsItWas) {
  // CHOLMOD's OpenMP regions run with one thread during its calls
  // (sparse_cholesky.cpp); other OpenMP users in the process keep their
  // nesting limit. Debian's CHOLMOD brings libgomp into the process.
  auto get = reinterpret_cast<int (*)()>(dlsym(RTLD_DEFAULT, "omp_get_max_active_levels"));
  auto set = reinterpret_cast<void (*)(int)>(dlsym(RTLD_DEFAULT, "omp_set_max_active_levels"));
  ASSERT_TRUE(get && set) << "no OpenMP runtime in the process (CHOLMOD built without OpenMP?)";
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
