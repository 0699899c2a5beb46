#include "supernodal_factorization.h"

#include "errors.h"

#include <algorithm>
#include <string>

// The BLAS and LAPACK of the process (OpenBLAS, which CHOLMOD uses too),
// called as CHOLMOD calls them: the Fortran interface, no string lengths.
extern "C" {
void dpotrf_(const char* uplo, const int* n, double* a, const int* lda, int* info);
void dtrsm_(const char* side, const char* uplo, const char* trans, const char* diag, const int* m,
            const int* n, const double* alpha, const double* a, const int* lda, double* b,
            const int* ldb);
void dsyrk_(const char* uplo, const char* trans, const int* n, const int* k, const double* alpha,
            const double* a, const int* lda, const double* beta, double* c, const int* ldc);
void dgemm_(const char* transa, const char* transb, const int* m, const int* n, const int* k,
            const double* alpha, const double* a, const int* lda, const double* b, const int* ldb,
            const double* beta, double* c, const int* ldc);
}

namespace shellmorph {

SupernodalFactorization::SupernodalFactorization(const SupernodalLayout& layout,
                                                 std::size_t entries,
                                                 const std::vector<int>& column_start,
                                                 const std::vector<int>& row_index, int panel)
    : layout_(layout), entries_(entries), panel_(std::max(1, panel)) {
  const SupernodalLayout& f = layout_;
  const int n = f.size;
  std::vector<int> permuted(n);  // row k of A is row permuted[k] of P A P^T
  for (int k = 0; k < n; ++k) permuted[f.perm[k]] = k;
  supernode_of_.resize(n);
  std::size_t workspace = 0;
  for (int s = 0; s < f.supernodes; ++s) {
    for (int k = f.super[s]; k < f.super[s + 1]; ++k) supernode_of_[k] = s;
    const int below = (f.pi[s + 1] - f.pi[s]) - (f.super[s + 1] - f.super[s]);
    workspace = std::max(workspace, static_cast<std::size_t>(below) * std::min(below, panel_));
  }
  workspace_.resize(workspace);
  local_row_.assign(n, -1);

  position_.resize(row_index.size());
  for (int j = 0; j < n; ++j) {
    for (int q = column_start[j]; q < column_start[j + 1]; ++q) {
      int r = permuted[row_index[q]], c = permuted[j];
      if (r < c) std::swap(r, c);
      const int s = supernode_of_[c];
      const int columns = f.super[s + 1] - f.super[s], height = f.pi[s + 1] - f.pi[s];
      const int* first = f.rows + f.pi[s];
      const int* found = r < f.super[s + 1] ? first + (r - f.super[s])
                                            : std::lower_bound(first + columns, first + height, r);
      if (found == first + height || *found != r)
        throw SolverError("internal: entry (" + std::to_string(row_index[q]) + ", " +
                          std::to_string(j) + ") of the normal equations is outside the factor");
      position_[q] = f.px[s] + (c - f.super[s]) * height + static_cast<int>(found - first);
    }
  }
}

bool SupernodalFactorization::factorize(const double* values, double* factor) {
  const SupernodalLayout& f = layout_;
  std::fill(factor, factor + entries_, 0.0);
  for (std::size_t q = 0; q < position_.size(); ++q) factor[position_[q]] += values[q];

  const double one = 1, zero = 0;
  // A supernode's rows below its own columns are later columns, held by
  // later supernodes: when s is factored, every update to it has been
  // subtracted.
  for (int s = 0; s < f.supernodes; ++s) {
    const int columns = f.super[s + 1] - f.super[s], height = f.pi[s + 1] - f.pi[s];
    const int below = height - columns;
    double* block = factor + f.px[s];
    int info = 0;
    dpotrf_("L", &columns, block, &height, &info);
    if (info != 0) return false;
    if (below == 0) continue;
    double* lower = block + columns;  // the rows below the diagonal block
    dtrsm_("R", "L", "T", "N", &below, &columns, &one, block, &height, lower, &height);
    const int* rows = f.rows + f.pi[s] + columns;
    // The update lower * lower^T, a panel of columns at a time: its
    // diagonal block by SYRK, the rows under it by GEMM.
    for (int j0 = 0; j0 < below; j0 += panel_) {
      const int width = std::min(panel_, below - j0), tall = below - j0, under = tall - width;
      double* w = workspace_.data();
      dsyrk_("L", "N", &width, &columns, &one, lower + j0, &height, &zero, w, &tall);
      if (under > 0)
        dgemm_("N", "T", &under, &width, &columns, &one, lower + j0 + width, &height, lower + j0,
               &height, &zero, w + width, &tall);
      int target = -1, target_height = 0;
      double* target_block = nullptr;
      for (int j = j0; j < j0 + width; ++j) {
        const int c = rows[j];
        if (supernode_of_[c] != target) {
          target = supernode_of_[c];
          target_height = f.pi[target + 1] - f.pi[target];
          const int* target_rows = f.rows + f.pi[target];
          for (int i = 0; i < target_height; ++i) local_row_[target_rows[i]] = i;
          target_block = factor + f.px[target];
        }
        double* column =
            target_block + static_cast<std::size_t>(c - f.super[target]) * target_height;
        const double* update = w + static_cast<std::size_t>(j - j0) * tall;
        for (int i = j; i < below; ++i) column[local_row_[rows[i]]] -= update[i - j0];
      }
    }
  }
  return true;
}

}  // namespace shellmorph
