// A supernodal Cholesky factor rounded to single precision, for the
// preconditioner of the conjugate gradients. Their triangular solves are
// bound by reading the factor; in single precision it is half the bytes.
// The vectors stay in double precision, and the sums are taken in a fixed
// order: every call, on every x86-64 processor and with any thread count,
// gives the same bits.
#pragma once

#include <Eigen/Core>

#include <cstddef>
#include <utility>
#include <vector>

namespace shellmorph {

//! CHOLMOD's supernodal layout of P A P^T = L L^T: supernode s holds columns
//! super[s] .. super[s+1]-1 of L as one dense column-major block of the rows
//! rows[pi[s] .. pi[s+1]-1] (its own columns first), starting at values
//! px[s]. Row k of P A P^T is row perm[k] of A.
struct SupernodalLayout {
  int size = 0;
  int supernodes = 0;
  const int* perm = nullptr;
  const int* super = nullptr;
  const int* pi = nullptr;
  const int* px = nullptr;
  const int* rows = nullptr;
};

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
  double two_thread_share() const { return total_work_ > 0 ? parallel_work_ / total_work_ : 1; }
  //! solve() uses a second thread when given one: the factor splits, and
  //! the thread saves more than it costs.
  bool uses_two_threads() const {
    return !groups_[1].ranges.empty() && total_work_ - parallel_work_ > kSavedWork;
  }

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
  struct Group {
    std::vector<std::pair<int, int>> ranges;  //!< supernodes [first, last + 1) of its subtrees
  };
  Group groups_[2];
  std::vector<int> top_;  //!< ascending
  //! The larger group's entries plus the top's: a solve's work on two threads.
  double parallel_work_ = 0, total_work_ = 0;
  //! The second thread must save reading this many entries: starting and
  //! joining it takes about 0.05 ms on the project's machine, and a solve
  //! 0.45 to 0.65 ns an entry, both passes (rounded_factor.cpp's figures).
  static constexpr double kSavedWork = 1e5;
  //! The top rows of y as they came, group 1's copy of y, its work space.
  std::vector<double> held_, side_, side_work_;
};

}  // namespace shellmorph
