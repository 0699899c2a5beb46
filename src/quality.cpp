#include "quality.h"

#include "geometry.h"

#include <algorithm>
#include <cmath>

namespace shellmorph {

FrameQuality measure_quality(const ShellModel& model, const ShellQuantities& targets,
                             const std::vector<Vec3>& positions) {
  const ShellQuantities q = measure_shell(model.topology(), positions);
  FrameQuality quality;
  double sum = 0;
  for (size_t e = 0; e < q.lengths.size(); ++e) {
    const double relative = (q.lengths[e] - targets.lengths[e]) / targets.lengths[e];
    sum += relative * relative;
  }
  quality.edge_length_error = q.lengths.empty() ? 0 : std::sqrt(sum / q.lengths.size());
  sum = 0;
  for (size_t w = 0; w < q.angles.size(); ++w) {
    const double error = wrap_angle(q.angles[w] - targets.angles[w]);
    sum += error * error;
  }
  quality.dihedral_error = q.angles.empty() ? 0 : std::sqrt(sum / q.angles.size());
  for (size_t c = 0; c < q.volumes.size(); ++c)
    quality.volume_error =
        std::max(quality.volume_error,
                 std::abs(q.volumes[c] - targets.volumes[c]) / std::abs(targets.volumes[c]));
  return quality;
}

}  // namespace shellmorph
