#include "folds.h"

#include "geometry.h"

#include <algorithm>
#include <cmath>

namespace shellmorph {
namespace {

//! Angles at or below this are flat (rounding of a planar face pair).
constexpr double kFlat = 1e-6;
constexpr double kRightAngle = 1.5707963267948966;

double wedge_angle(const Wedge& w, const std::vector<Vec3>& x) {
  return dihedral_angle(x[w.i], x[w.j], x[w.k], x[w.l]);
}

//! +1 or -1 when `angle` bends beyond `threshold` and below a right angle,
//! else 0.
signed char bend_sign(double angle, double threshold) {
  const double size = std::abs(angle);
  if (!(size > threshold && size < kRightAngle)) return 0;
  return angle > 0 ? 1 : -1;
}

}  // namespace

FoldCounter::FoldCounter(const ShellTopology& topology, const std::vector<Vec3>& from,
                         const std::vector<Vec3>& to)
    : topology_(topology) {
  const size_t wedges = topology.wedges.size();
  std::vector<double> a(wedges), b(wedges), larger;
  larger.reserve(wedges);
  for (size_t w = 0; w < wedges; ++w) {
    a[w] = wedge_angle(topology.wedges[w], from);
    b[w] = wedge_angle(topology.wedges[w], to);
    const double m = std::max(std::abs(a[w]), std::abs(b[w]));
    if (m > kFlat) larger.push_back(m);
  }
  if (larger.empty()) {
    bend_.assign(wedges, 0);  // flat everywhere: nothing can fold against it
    return;
  }
  const auto middle = larger.begin() + static_cast<std::ptrdiff_t>(larger.size() / 2);
  std::nth_element(larger.begin(), middle, larger.end());
  threshold_ = std::max(0.5 * *middle, kFlat);
  bend_.resize(wedges);
  for (size_t w = 0; w < wedges; ++w) {
    const signed char s = bend_sign(a[w], threshold_);
    bend_[w] = s == bend_sign(b[w], threshold_) ? s : 0;
  }
}

int FoldCounter::count(const std::vector<Vec3>& positions) const {
  int folded = 0;
  for (size_t w = 0; w < bend_.size(); ++w) {
    if (bend_[w] == 0) continue;
    if (bend_sign(wedge_angle(topology_.wedges[w], positions), threshold_) == -bend_[w]) ++folded;
  }
  return folded;
}

int FoldCounter::dent_threshold() const {
  const int share = static_cast<int>(std::ceil(0.001 * static_cast<double>(bend_.size())));
  return std::max(4, share);
}

}  // namespace shellmorph
