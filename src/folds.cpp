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

FoldCounter::FoldCounter(const ShellTopology& topology,
                         const std::vector<const std::vector<Vec3>*>& shapes)
    : topology_(topology) {
  const size_t wedges = topology.wedges.size();
  // angles[s * wedges + w]: wedge w in shape s.
  std::vector<double> angles(shapes.size() * wedges), largest;
  largest.reserve(wedges);
  for (size_t w = 0; w < wedges; ++w) {
    double m = 0;
    for (size_t s = 0; s < shapes.size(); ++s) {
      angles[s * wedges + w] = wedge_angle(topology.wedges[w], *shapes[s]);
      m = std::max(m, std::abs(angles[s * wedges + w]));
    }
    if (m > kFlat) largest.push_back(m);
  }
  bend_.assign(wedges, 0);
  if (largest.empty() || shapes.empty()) return;  // flat everywhere: nothing can fold
  const auto middle = largest.begin() + static_cast<std::ptrdiff_t>(largest.size() / 2);
  std::nth_element(largest.begin(), middle, largest.end());
  threshold_ = std::max(0.5 * *middle, kFlat);
  for (size_t w = 0; w < wedges; ++w) {
    signed char sign = bend_sign(angles[w], threshold_);
    for (size_t s = 1; s < shapes.size() && sign != 0; ++s)
      if (bend_sign(angles[s * wedges + w], threshold_) != sign) sign = 0;
    bend_[w] = sign;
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
