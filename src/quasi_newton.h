// The inverse Hessian of limited-memory BFGS, built on a preconditioner: the
// quasi-Newton steps that end a frame's solve (solver.cpp) take their
// initial matrix from the frame's factor of J^T J and learn the energy's
// true curvature along the last few moves, which J^T J misses where the
// residuals stay large.
#pragma once

#include <Eigen/Core>

#include <deque>
#include <functional>

namespace shellmorph {

//! Nocedal's two-loop recursion over the last few accepted moves s and the
//! gradient's changes y over them (Nocedal & Wright, Numerical
//! Optimization, algorithm 7.4), with a given initial inverse Hessian.
class QuasiNewtonMemory {
 public:
  //! \param pairs  how many (s, y) are kept, the oldest dropped first
  //! \throw SolverError if `pairs` is below 1
  explicit QuasiNewtonMemory(int pairs);

  void clear();
  bool empty() const { return kept_.empty(); }
  int size() const { return static_cast<int>(kept_.size()); }

  //! Keeps (s, y) when s.y > 0, the energy curving upwards along s, which
  //! keeps the approximation positive definite; returns whether it did.
  bool add(const Eigen::VectorXd& s, const Eigen::VectorXd& y);

  //! H v, H the BFGS updates of `initial` (v -> H0 v, symmetric positive
  //! definite) by the kept pairs: H y = s for the newest pair.
  Eigen::VectorXd apply(
      const Eigen::VectorXd& v,
      const std::function<Eigen::VectorXd(const Eigen::VectorXd&)>& initial) const;

 private:
  struct Pair {
    Eigen::VectorXd s, y;
    double inverse_curvature;  //!< 1 / s.y
  };
  size_t pairs_;
  std::deque<Pair> kept_;  //!< oldest first
};

}  // namespace shellmorph
