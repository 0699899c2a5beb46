// The numeric supernodal Cholesky factorization, on CHOLMOD's symbolic
// analysis and into CHOLMOD's layout of the factor: right-looking, one
// supernode at a time (its diagonal block by POTRF, the rows below by TRSM),
// its update of the supernodes above it computed by SYRK and GEMM in panels
// of columns and scattered into them. CHOLMOD's own numeric factorization is
// left-looking, with a BLAS call for every pair of a supernode and a
// descendant that updates it; on the meshes of bench/scale.sh this one took
// 0.55 to 0.90 of its time with one BLAS thread, 0.59 to 0.97 with two
// (bench/README.md, session 18).
#pragma once

#include "rounded_factor.h"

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
  SupernodalFactorization(const SupernodalLayout& layout, std::size_t entries,
                          const std::vector<int>& column_start, const std::vector<int>& row_index,
                          int panel = 256);

  //! Writes L of P A P^T = L L^T into `factor` (`entries` doubles, the
  //! layout's), A's upper triangle given by `values` in pattern order.
  //! False if A is not positive definite (`factor` is then unusable).
  bool factorize(const double* values, double* factor);

 private:
  SupernodalLayout layout_;
  std::size_t entries_;
  int panel_;
  std::vector<int> position_;      //!< per matrix entry, its index in the factor
  std::vector<int> supernode_of_;  //!< per column of the permuted factor
  std::vector<int> local_row_;     //!< scratch: a target supernode's rows, by row
  std::vector<double> workspace_;  //!< one panel of a supernode's update
};

}  // namespace shellmorph
