#include "supernodal_factorization.h"

#include "errors.h"
#include "parallel.h"
#include "runtime_setting.h"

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
                                                 const std::vector<int>& row_index, int panel,
                                                 double saved_flops, int tile)
    : layout_(layout), entries_(entries), panel_(std::max(1, panel)), tile_(std::max(1, tile)) {
  const SupernodalLayout& f = layout_;
  const int n = f.size;
  std::vector<int> permuted(n);  // row k of A is row permuted[k] of P A P^T
  for (int k = 0; k < n; ++k) permuted[f.perm[k]] = k;
  supernode_of_.resize(n);
  std::size_t workspace = 0;
  std::vector<double> flops(f.supernodes);
  for (int s = 0; s < f.supernodes; ++s) {
    for (int k = f.super[s]; k < f.super[s + 1]; ++k) supernode_of_[k] = s;
    const double columns = f.super[s + 1] - f.super[s];
    const int below = (f.pi[s + 1] - f.pi[s]) - (f.super[s + 1] - f.super[s]);
    workspace = std::max(workspace, static_cast<std::size_t>(below) * std::min(below, panel_));
    // POTRF, TRSM, SYRK and GEMM, and the scatter of the update.
    flops[s] =
        columns * columns * columns / 3 + below * columns * (columns + below) + 2.0 * below * below;
  }
  for (double x : flops) flops_ += x;
  split_ = split_elimination_tree(f, flops);
  if (split_.splits() && !(split_.saved_work() > saved_flops)) split_ = unsplit_tree(f.supernodes);
  // A top supernode's tiles are shared only where a thread saves more than
  // it costs to start (the bits are the same either way).
  shares_tiles_.assign(f.supernodes, false);
  if (splits())
    for (int s : split_.top) shares_tiles_[s] = flops[s] > saved_flops;
  for (int g = 0; g < (splits() ? 2 : 1); ++g) {
    scratch_[g].workspace.resize(workspace);
    scratch_[g].local_row.assign(n, -1);
  }
  // The copy: the top's columns that both groups update. A column only one
  // group updates is subtracted from in place, in the same order on one
  // thread or two.
  side_column_.assign(n, -1);
  std::vector<unsigned char> updated_by(n, 0);  // per column: bit g for group g
  for (int g = 0; g < 2; ++g)
    for (const auto& [begin, end] : split_.groups[g])
      for (int s = begin; s < end; ++s)
        for (int i = f.pi[s] + (f.super[s + 1] - f.super[s]); i < f.pi[s + 1]; ++i)
          updated_by[f.rows[i]] |= 1 << g;
  std::size_t side = 0;
  for (int s : split_.top)
    for (int k = f.super[s]; k < f.super[s + 1]; ++k)
      if (updated_by[k] == 3) {
        side_column_[k] = static_cast<long long>(side);
        side += f.pi[s + 1] - f.pi[s];
      }
  side_.resize(side);

  by_position_.resize(row_index.size());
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
      by_position_[q] = {f.px[s] + (c - f.super[s]) * height + static_cast<int>(found - first), q};
    }
  }
  std::sort(by_position_.begin(), by_position_.end(),
            [](const Entry& a, const Entry& b) { return a.position < b.position; });
}

bool SupernodalFactorization::factor_supernode(int s, double* factor, double* side,
                                               Scratch& scratch) const {
  const SupernodalLayout& f = layout_;
  const double one = 1;
  const int columns = f.super[s + 1] - f.super[s], height = f.pi[s + 1] - f.pi[s];
  const int below = height - columns;
  double* block = factor + f.px[s];
  int info = 0;
  dpotrf_("L", &columns, block, &height, &info);
  if (info != 0) return false;
  if (below == 0) return true;
  dtrsm_("R", "L", "T", "N", &below, &columns, &one, block, &height, block + columns, &height);
  for (int j0 = 0; j0 < below; j0 += panel_) update_panel(s, j0, factor, side, scratch);
  return true;
}

// The update lower * lower^T of the rows below s's own columns, in columns
// j0 .. j0 + panel of it: its diagonal block by SYRK, the rows under it by
// GEMM, scattered into the supernodes that hold those columns. Panels write
// disjoint columns.
void SupernodalFactorization::update_panel(int s, int j0, double* factor, double* side,
                                           Scratch& scratch) const {
  const SupernodalLayout& f = layout_;
  const double one = 1, zero = 0;
  const int columns = f.super[s + 1] - f.super[s], height = f.pi[s + 1] - f.pi[s];
  const int below = height - columns;
  const double* lower = factor + f.px[s] + columns;  // the rows below the diagonal block
  const int* rows = f.rows + f.pi[s] + columns;
  int* local_row = scratch.local_row.data();
  const int width = std::min(panel_, below - j0), tall = below - j0, under = tall - width;
  double* w = scratch.workspace.data();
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
      for (int i = 0; i < target_height; ++i) local_row[target_rows[i]] = i;
      target_block = factor + f.px[target];
    }
    double* column =
        side && side_column_[c] >= 0
            ? side + side_column_[c]
            : target_block + static_cast<std::size_t>(c - f.super[target]) * target_height;
    const double* update = w + static_cast<std::size_t>(j - j0) * tall;
    for (int i = j; i < below; ++i) column[local_row[rows[i]]] -= update[i - j0];
  }
}

template <typename Task>
void SupernodalFactorization::run_tasks(int count, int workers, const Task& task) {
  if (workers < 2 || count < 2) {
    for (int t = 0; t < count; ++t) task(t, scratch_[0]);
    return;
  }
  std::atomic<int> next{0};
  auto work = [&](Scratch& scratch) {
    for (int t; (t = next.fetch_add(1, std::memory_order_relaxed)) < count;) task(t, scratch);
  };
  // Without a helper this thread takes every task, and the helper's turn
  // after it finds none left.
  run_side_by_side(
      true, [&] { work(scratch_[0]); }, [&] { work(scratch_[1]); });
}

// A top supernode as a tall dense block of `height` rows and `columns`
// columns, in tiles of tile_ rows and columns: per column of tiles, the
// diagonal tile by POTRF, the rows under it by TRSM a tile of rows at a
// time, and the columns of tiles to its right by SYRK and GEMM, a column of
// tiles at a time; then the supernodes above by update_panel. Every call is
// the same whatever the thread count, each task writes its own rows or
// columns, and the tasks of a step run side by side, so the bits do not
// depend on the thread count.
bool SupernodalFactorization::factor_top_supernode(int s, double* factor, int threads) {
  const SupernodalLayout& f = layout_;
  const double one = 1, minus_one = -1;
  const int columns = f.super[s + 1] - f.super[s], height = f.pi[s + 1] - f.pi[s];
  const int below = height - columns;
  double* block = factor + f.px[s];
  auto at = [&](int row, int column) {
    return block + static_cast<std::size_t>(column) * height + row;
  };
  const int workers = shares_tiles_[s] ? std::min(threads, 2) : 1;
  for (int k0 = 0; k0 < columns; k0 += tile_) {
    const int w = std::min(tile_, columns - k0), first = k0 + w;
    int info = 0;
    dpotrf_("L", &w, at(k0, k0), &height, &info);
    if (info != 0) return false;
    const int rest = height - first;
    if (rest == 0) break;
    run_tasks((rest + tile_ - 1) / tile_, workers, [&](int t, Scratch&) {
      const int r0 = first + t * tile_, m = std::min(tile_, height - r0);
      dtrsm_("R", "L", "T", "N", &m, &w, &one, at(k0, k0), &height, at(r0, k0), &height);
    });
    const int right = columns - first;  // this supernode's columns still to update
    run_tasks((right + tile_ - 1) / tile_, workers, [&](int t, Scratch&) {
      const int j0 = first + t * tile_, n = std::min(tile_, columns - j0), m = height - j0 - n;
      dsyrk_("L", "N", &n, &w, &minus_one, at(j0, k0), &height, &one, at(j0, j0), &height);
      if (m > 0)
        dgemm_("N", "T", &m, &n, &w, &minus_one, at(j0 + n, k0), &height, at(j0, k0), &height, &one,
               at(j0 + n, j0), &height);
    });
  }
  if (below > 0)
    run_tasks((below + panel_ - 1) / panel_, workers, [&](int t, Scratch& scratch) {
      update_panel(s, t * panel_, factor, nullptr, scratch);
    });
  return true;
}

void SupernodalFactorization::fill(int begin, int end, const double* values, double* factor) const {
  const int first = layout_.px[begin], last = layout_.px[end];
  std::fill(factor + first, factor + last, 0.0);
  auto e = std::lower_bound(by_position_.begin(), by_position_.end(), first,
                            [](const Entry& a, int position) { return a.position < position; });
  for (; e != by_position_.end() && e->position < last; ++e) factor[e->position] = values[e->index];
}

void SupernodalFactorization::factor_group(int g, const double* values, double* factor,
                                           std::atomic<bool>& failed) {
  double* side = g == 1 ? side_.data() : nullptr;
  if (side) std::fill(side_.begin(), side_.end(), 0.0);
  // A group's subtrees update only themselves and the top.
  for (const auto& [begin, end] : split_.groups[g]) {
    fill(begin, end, values, factor);
    for (int s = begin; s < end; ++s) {
      if (failed.load(std::memory_order_relaxed)) return;
      if (!factor_supernode(s, factor, side, scratch_[g])) {
        failed.store(true, std::memory_order_relaxed);
        return;
      }
    }
  }
}

bool SupernodalFactorization::factorize(const double* values, double* factor, int threads) {
  const SupernodalLayout& f = layout_;
  // The matrix into the factor's pattern, zero elsewhere: the top's
  // supernodes (runs of consecutive ones at a time) here, each group's by
  // the thread that factors it, before its first update.
  std::fill(factor + f.px[f.supernodes], factor + entries_, 0.0);  // beyond the blocks, if any
  const std::vector<int>& top = split_.top;
  for (std::size_t i = 0, j = 0; i < top.size(); i = j) {
    for (j = i + 1; j < top.size() && top[j] == top[j - 1] + 1;) ++j;
    fill(top[i], top[j - 1] + 1, values, factor);
  }

  // A supernode's rows below its own columns are later columns, held by its
  // ancestors: when s is factored, every update to it has been subtracted.
  // OpenBLAS on one thread throughout: the threads are shellmorph's. Its
  // own, shared by both groups, made the camel's factorization 2.4 times
  // slower (bench/README.md, session 19), and their count would change the
  // rounding.
  const HeldSetting one_blas_thread(openblas_threads(), 1);
  if (splits()) {
    std::atomic<bool> failed{false};
    run_side_by_side(
        threads > 1, [&] { factor_group(0, values, factor, failed); },
        [&] { factor_group(1, values, factor, failed); });
    if (failed.load()) return false;
    for (int s : split_.top) {
      const int height = f.pi[s + 1] - f.pi[s];
      for (int k = f.super[s]; k < f.super[s + 1]; ++k) {
        if (side_column_[k] < 0) continue;
        double* column = factor + f.px[s] + static_cast<std::size_t>(k - f.super[s]) * height;
        const double* update = side_.data() + side_column_[k];
        for (int i = 0; i < height; ++i) column[i] += update[i];
      }
    }
  }
  for (int s : top)
    if (!factor_top_supernode(s, factor, threads)) return false;
  return true;
}

}  // namespace shellmorph
