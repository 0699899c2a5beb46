// The numeric supernodal Cholesky factorization, on CHOLMOD's symbolic
// analysis and into CHOLMOD's layout of the factor: right-looking, one
// supernode at a time (its diagonal block by POTRF, the rows below by TRSM),
// its update of the supernodes above it computed by SYRK and GEMM in panels
// of columns and scattered into them. CHOLMOD's own numeric factorization is
// left-looking, with a BLAS call for every pair of a supernode and a
// descendant that updates it; on the meshes of bench/scale.sh this one took
// 0.55 to 0.90 of its time with one BLAS thread, 0.59 to 0.97 with two
// (bench/README.md, session 18).
//
// Where the elimination tree splits (TreeSplit, weighed by flops), two
// groups of whole subtrees are factored side by side, and the supernodes
// above them (the top) after them, each in tiles whose BLAS calls the two
// threads share; every BLAS call runs on one thread (OpenBLAS is held at
// one), so OPENBLAS_NUM_THREADS does not change the factor. Where both
// groups update a column of the top, group 1 subtracts its updates from a
// copy of that column that starts at zero, added to it after both groups:
// every entry is the same sum in the same order on one thread or two, so the
// factor's bits do not depend on the thread count.
#pragma once

#include "elimination_tree.h"
#include "supernodal_layout.h"

#include <atomic>
#include <cstddef>
#include <vector>

namespace shellmorph {

class SupernodalFactorization {
 public:
  //! `layout`: the factor's supernodes (SupernodalLayout), `entries` its
  //! size. The matrix: its upper triangle in compressed columns (rows of
  //! column c are row_index[column_start[c] .. column_start[c+1]), in the
  //! unpermuted numbering). Every entry must lie in the factor's pattern,
  //! as it does in the pattern CHOLMOD analyzed. The layout must outlive
  //! this object.
  //! `panel`: columns of an update computed at a time (tests make it small).
  //! `saved_flops`: the least work a second thread must save for the tree
  //! to be split, and for a top supernode's tiles to be shared (tests make
  //! it 0). `tile`: rows and columns of a tile of a
  //! top supernode (tests make it small).
  SupernodalFactorization(const SupernodalLayout& layout, std::size_t entries,
                          const std::vector<int>& column_start, const std::vector<int>& row_index,
                          int panel = 256, double saved_flops = kSavedFlops, int tile = 256);

  //! Writes L of P A P^T = L L^T into `factor` (`entries` doubles, the
  //! layout's), A's upper triangle given by `values` in pattern order, on up
  //! to two threads (`threads`; the bits do not depend on it; a thread that
  //! cannot be started leaves its work to this one).
  //! False if A is not positive definite (`factor` is then unusable).
  bool factorize(const double* values, double* factor, int threads = 1);

  //! The tree splits into two groups: factorize() uses a second thread.
  bool splits() const { return split_.splits(); }
  //! The estimated share of the serial time on two threads (1 unsplit).
  double two_thread_share() const { return split_.parallel_work / split_.total_work; }
  //! Doubles of the copy of the top's columns that both groups update.
  std::size_t side_entries() const { return side_.size(); }
  //! The flops of a factorization (POTRF, TRSM, SYRK and GEMM, and the
  //! scatter of the updates), estimated from the layout.
  double flops() const { return flops_; }

  //! A second thread must save this many flops: starting and joining one
  //! took about 0.05 ms on the project's machine when this was measured (a
  //! pool's waiting thread 0.015 ms, WorkerPool), the time of some 2e5 flops
  //! of these BLAS calls on one core.
  static constexpr double kSavedFlops = 1e6;

 private:
  //! A thread's scratch: a target supernode's rows by row, one panel of an
  //! update.
  struct Scratch {
    std::vector<int> local_row;
    std::vector<double> workspace;
  };
  //! Factors supernode s and subtracts its update from the supernodes
  //! above it: from `side` (the copy) in the columns that have one there
  //! when `side` is given, else from `factor`. False if s's
  //! diagonal block is not positive definite.
  bool factor_supernode(int s, double* factor, double* side, Scratch& scratch) const;
  //! Subtracts panel j0's part of supernode s's update (factor_supernode).
  void update_panel(int s, int j0, double* factor, double* side, Scratch& scratch) const;
  //! Factors top supernode s in tiles, on up to two threads; false as
  //! factor_supernode.
  bool factor_top_supernode(int s, double* factor, int threads);
  //! Runs task(t, scratch) for t in [0, count) on up to `workers` threads,
  //! each with its own scratch; the tasks must write disjoint memory.
  template <typename Task>
  void run_tasks(int count, int workers, const Task& task);
  //! Writes the matrix entries of supernodes [begin, end) into their
  //! blocks of `factor`, zero where the matrix has none.
  void fill(int begin, int end, const double* values, double* factor) const;
  //! Fills and factors group g's subtrees; stops early once `failed` is
  //! set, and sets it on failure.
  void factor_group(int g, const double* values, double* factor, std::atomic<bool>& failed);

  SupernodalLayout layout_;
  std::size_t entries_;
  double flops_ = 0;
  int panel_;
  int tile_;  //!< rows and columns of a tile of a top supernode
  struct Entry {
    int position;  //!< in the factor
    int index;     //!< in the matrix's values
  };
  std::vector<Entry> by_position_;      //!< the matrix's entries, by position
  std::vector<int> supernode_of_;       //!< per column of the permuted factor
  TreeSplit split_;                     //!< all in the top where it does not pay
  std::vector<bool> shares_tiles_;      //!< per top supernode: its tiles on two threads
  std::vector<long long> side_column_;  //!< per column, its copy in side_; else -1
  std::vector<double> side_;            //!< group 1's updates of the copied columns
  //! Per group, and per thread in the top's tiles (group 1's unsplit: none).
  Scratch scratch_[2];
};

}  // namespace shellmorph
