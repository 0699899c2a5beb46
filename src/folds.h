// Dents and wrinkles in solved shapes: interior edges that bend the other way
// than in both keyframes (or in a deformation's rest shape and every
// example). A shell whose interpolated edge lengths enclose more than its
// interpolated volume (a closed shape squashed at constant volume) buckles,
// and its in-between frames dent (the README, "Squash at constant volume");
// this is how the tool notices and says so.
#pragma once

#include "shell.h"

#include <vector>

namespace shellmorph {

//! Counts the wedges of a frame that fold against its reference shapes (the
//! two keyframes of an interpolation, or a deformation's rest shape and
//! examples). A wedge counts when every reference shape bends it the same
//! way by more than the angle threshold and the frame bends it the other way
//! by more than that too, every angle below 90 degrees (so an angle that
//! passes through 180 degrees is not a fold). The threshold is half the
//! median, over the wedges not flat in every shape, of the largest of their
//! angles: it follows the mesh's resolution (a finer sphere's wedges bend
//! less).
class FoldCounter {
 public:
  //! \param topology  the shapes' shell; must outlive the counter
  //! \param shapes  the reference shapes' positions, topology's vertices;
  //!        at least one
  FoldCounter(const ShellTopology& topology, const std::vector<const std::vector<Vec3>*>& shapes);

  //! The wedges of `positions` folded against every reference shape.
  int count(const std::vector<Vec3>& positions) const;

  //! The fewest folded wedges that make a frame dented: 0.1 % of the
  //! wedges, and at least 4. Below that, single edges fold where a solve
  //! leaves small residuals (none in the bends and twists of bench/scale.sh).
  int dent_threshold() const;

  double angle_threshold() const { return threshold_; }

 private:
  const ShellTopology& topology_;
  //! Per wedge: +1 or -1 when every reference shape bends it that way beyond
  //! the threshold, else 0.
  std::vector<signed char> bend_;
  double threshold_ = 0;
};

}  // namespace shellmorph
