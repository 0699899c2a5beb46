#include "quasi_newton.h"

#include "errors.h"

#include <cmath>
#include <vector>

namespace shellmorph {

QuasiNewtonMemory::QuasiNewtonMemory(int pairs) : pairs_(pairs > 0 ? pairs : 0) {
  if (pairs < 1) throw SolverError("a quasi-Newton memory needs at least one pair");
}

void QuasiNewtonMemory::clear() { kept_.clear(); }

bool QuasiNewtonMemory::add(const Eigen::VectorXd& s, const Eigen::VectorXd& y) {
  const double sy = s.dot(y);
  // A curvature this small next to |s| |y| is rounding, not curvature.
  if (!(sy > 1e-12 * s.norm() * y.norm()) || !std::isfinite(sy)) return false;
  if (kept_.size() == pairs_) kept_.pop_front();
  kept_.push_back({s, y, 1 / sy});
  return true;
}

Eigen::VectorXd QuasiNewtonMemory::apply(
    const Eigen::VectorXd& v,
    const std::function<Eigen::VectorXd(const Eigen::VectorXd&)>& initial) const {
  Eigen::VectorXd q = v;
  std::vector<double> along(kept_.size());
  for (size_t i = kept_.size(); i-- > 0;) {
    along[i] = kept_[i].inverse_curvature * kept_[i].s.dot(q);
    q -= along[i] * kept_[i].y;
  }
  Eigen::VectorXd r = initial(q);
  for (size_t i = 0; i < kept_.size(); ++i) {
    const double back = kept_[i].inverse_curvature * kept_[i].y.dot(r);
    r += (along[i] - back) * kept_[i].s;
  }
  return r;
}

}  // namespace shellmorph
