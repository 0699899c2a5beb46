// How well a frame matches its targets (DESIGN.md §6): the figures users and
// benchmarks compare, with linear blending as the baseline.
#pragma once

#include "shell.h"

namespace shellmorph {

struct FrameQuality {
  double edge_length_error = 0;  //!< RMS of |l - l*| / l* over edges
  double dihedral_error = 0;     //!< RMS of |wrap(theta - theta*)| over wedges, radians
  double volume_error = 0;       //!< largest |V - V*| / |V*| over closed components
};

FrameQuality measure_quality(const ShellModel& model, const ShellQuantities& targets,
                             const std::vector<Vec3>& positions);

}  // namespace shellmorph
