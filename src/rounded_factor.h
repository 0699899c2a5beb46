// A supernodal Cholesky factor rounded to single precision, for the
// preconditioner of the conjugate gradients. Their triangular solves are
// bound by reading the factor; in single precision it is half the bytes.
// The vectors stay in double precision, and the sums are taken in a fixed
// order: every call, on every x86-64 processor and with any thread count,
// gives the same bits.
#pragma once

#include "elimination_tree.h"
#include "supernodal_layout.h"

#include <Eigen/Core>

#include <cstddef>
#include <vector>

namespace shellmorph {

class RoundedFactor {
 public:
  //! Rounds the factor's `count` values in place: the first half of their
  //! bytes then holds them in single precision, which the solves read, so
  //! the rounded factor costs no memory of its own. With `threads` above 1
  //! and from kSplitRounding entries, in two parts on two threads, each in
  //! the first half of its own bytes (the same floats either way). The
  //! layout and `values` must outlive the next solve; `values` holds doubles
  //! again only when rewritten (a new factorization).
  void round(const SupernodalLayout& layout, double* values, std::size_t count, int threads = 1);
  //! Which kernel solve() runs: automatic is the AVX2 one where the
  //! processor has it; tests pick one (avx2 is portable where the processor
  //! does not have it).
  enum class Kernel { automatic, portable, avx2 };
  //! A^-1 rhs with the rounded factor, on up to two threads (split()); the
  //! bits do not depend on `threads`.
  Eigen::VectorXd solve(const Eigen::VectorXd& rhs, int threads = 1,
                        Kernel kernel = Kernel::automatic);
  //! The same for each column of `rhs` (the same bits as one by one),
  //! reading the factor once for two columns at a time: a solve is bound by
  //! reading it.
  Eigen::MatrixXd solve_columns(const Eigen::MatrixXd& rhs, int threads = 1,
                                Kernel kernel = Kernel::automatic);
  static bool avx2_supported();
  //! The memory round() was given, which holds the rounded entries; for tests.
  const float* values() const { return values_; }
  //! Supernode s's rounded entries, column by column (as its doubles were);
  //! for tests.
  const float* block(int s) const { return blocks_[s]; }
  //! From this many entries round() splits its work over two threads: a
  //! thread cost about 0.05 ms to start and join when this was measured (a
  //! pool's waiting thread takes 0.015 ms to hand work to, WorkerPool), and
  //! saves about 0.55 ns an entry (rounded_factor.cpp).
  static constexpr std::size_t kSplitRounding = std::size_t{1} << 18;
  //! The share of the factor's entries that a solve on two threads reads
  //! one after the other: the larger group's and the top's (split()); 1
  //! when the supernodes cannot be split.
  double two_thread_share() const { return split_.parallel_work / split_.total_work; }
  //! solve() uses a second thread when given one: the factor splits, and
  //! the thread saves more than it costs.
  bool uses_two_threads() const { return split_.splits() && split_.saved_work() > kSavedWork; }

 private:
  SupernodalLayout layout_;
  const float* values_ = nullptr;     //!< in the factor's own memory (round())
  std::vector<const float*> blocks_;  //!< per supernode, where its rounded entries start
  //! 1 / L_kk of the rounded values, per column k of the permuted factor: a
  //! multiplication in the solves instead of a division.
  std::vector<double> inverse_diagonal_;
  std::vector<double> permuted_, work_;

  //! Splits the supernodes into two groups of whole subtrees of the
  //! elimination tree, which the passes solve side by side, and the
  //! supernodes above them, the top, solved after them (forward) or before
  //! them (backward) on one thread. Depends on the layout only.
  void split();
  TreeSplit split_;  //!< weighed by entries
  //! The second thread must save reading this many entries: starting and
  //! joining one took about 0.05 ms on the project's machine when this was
  //! measured (handing work to a pool's waiting thread 0.015 ms, WorkerPool),
  //! and a solve 0.45 to 0.65 ns an entry, both passes (rounded_factor.cpp's
  //! figures).
  static constexpr double kSavedWork = 1e5;
  //! solve() for R = 1 or 2 right-hand sides at once, each of n values.
  template <int R>
  void solve_batch(const double* const* rhs, double* const* x, int threads, Kernel kernel);
  //! The top rows of y as they came, group 1's copy of y, its work space
  //! (per right-hand side).
  std::vector<double> held_, side_, side_work_;
};

}  // namespace shellmorph
