// A supernodal Cholesky factor rounded to single precision, for the
// preconditioner of the conjugate gradients. Their triangular solves are
// bound by reading the factor; in single precision it is half the bytes.
// The vectors stay in double precision, and the sums are taken in a fixed
// order: every call, on every x86-64 processor, gives the same bits.
#pragma once

#include <Eigen/Core>

#include <cstddef>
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
  //! Rounds the factor's `count` values; the layout must outlive the next
  //! solve.
  void round(const SupernodalLayout& layout, const double* values, std::size_t count);
  //! Which kernel solve() runs: automatic is the AVX2 one where the
  //! processor has it; tests pick one (avx2 is portable where the processor
  //! does not have it).
  enum class Kernel { automatic, portable, avx2 };
  //! A^-1 rhs with the rounded factor.
  Eigen::VectorXd solve(const Eigen::VectorXd& rhs, Kernel kernel = Kernel::automatic);
  static bool avx2_supported();

 private:
  SupernodalLayout layout_;
  std::vector<float> values_;
  //! 1 / L_kk of the rounded values, per column k of the permuted factor: a
  //! multiplication in the solves instead of a division.
  std::vector<double> inverse_diagonal_;
  std::vector<double> permuted_, work_;
};

}  // namespace shellmorph
