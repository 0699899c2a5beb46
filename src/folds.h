// Dents and wrinkles in solved frames: interior edges that bend the other way
// than in both keyframes. A shell whose interpolated edge lengths enclose more
// than its interpolated volume (a closed shape squashed at constant volume)
// buckles, and its in-between frames dent (the README, "Squash at constant
// volume"); this is how the tool notices and says so.
#pragma once

#include "shell.h"

#include <vector>

namespace shellmorph {

//! Counts the wedges of a frame that fold against a pair of keyframes. A
//! wedge counts when both keyframes bend it the same way by more than the
//! angle threshold and the frame bends it the other way by more than that
//! too, every angle below 90 degrees (so an angle that passes through 180
//! degrees is not a fold). The threshold is half the median, over the wedges
//! not flat in both keyframes, of the larger of their two angles: it follows
//! the mesh's resolution (a finer sphere's wedges bend less).
class FoldCounter {
 public:
  //! \param topology  the keyframes' shell; must outlive the counter
  //! \param from, to  the two keyframes' positions, topology's vertices
  FoldCounter(const ShellTopology& topology, const std::vector<Vec3>& from,
              const std::vector<Vec3>& to);

  //! The wedges of `positions` folded against both keyframes.
  int count(const std::vector<Vec3>& positions) const;

  //! The fewest folded wedges that make a frame dented: 0.1 % of the
  //! wedges, and at least 4. Below that, single edges fold where a solve
  //! leaves small residuals (none in the bends and twists of bench/scale.sh).
  int dent_threshold() const;

  double angle_threshold() const { return threshold_; }

 private:
  const ShellTopology& topology_;
  //! Per wedge: +1 or -1 when both keyframes bend it that way beyond the
  //! threshold, else 0.
  std::vector<signed char> bend_;
  double threshold_ = 0;
};

}  // namespace shellmorph
