// CHOLMOD's supernodal layout of a Cholesky factor, as the project's own
// numeric factorization, its rounded solves and its tree split read it.
#pragma once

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

}  // namespace shellmorph
