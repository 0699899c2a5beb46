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
  //! the rounded factor costs no memory of its own. The layout and `values`
  //! must outlive the next solve; `values` holds doubles again only when
  //! rewritten (a new factorization).
  void round(const SupernodalLayout& layout, double* values, std::size_t count);
  //! Which kernel solve() runs: automatic is the AVX2 one where the
  //! processor has it; tests pick one (avx2 is portable where the processor
  //! does not have it).
  enum class Kernel { automatic, portable, avx2 };
  //! A^-1 rhs with the rounded factor, on up to two threads (split()); the
  //! bits do not depend on `threads`.
  Eigen::VectorXd solve(const Eigen::VectorXd& rhs, int threads = 1,
                        Kernel kernel = Kernel::automatic);
  static bool avx2_supported();
  //! The rounded entries, in the memory round() was given; for tests.
  const float* values() const { return values_; }
  //! The share of the factor's entries that a solve on two threads reads
  //! one after the other: the larger group's and the top's (split()); 1
  //! when the supernodes cannot be split.
  double two_thread_share() const { return split_.parallel_work / split_.total_work; }
  //! solve() uses a second thread when given one: the factor splits, and
  //! the thread saves more than it costs.
  bool uses_two_threads() const { return split_.splits() && split_.saved_work() > kSavedWork; }

 private:
  SupernodalLayout layout_;
  const float* values_ = nullptr;  //!< in the factor's own memory (round())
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
  //! joining it takes about 0.05 ms on the project's machine, and a solve
  //! 0.45 to 0.65 ns an entry, both passes (rounded_factor.cpp's figures).
  static constexpr double kSavedWork = 1e5;
  //! The top rows of y as they came, group 1's copy of y, its work space.
  std::vector<double> held_, side_, side_work_;
};

}  // namespace shellmorph
