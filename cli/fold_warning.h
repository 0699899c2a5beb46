// The warnings for shapes that dent (FoldCounter): interpolate's, each solved
// frame's wedges folded against its segment's keyframes, for the --log line,
// and after solving one line naming the dented frames; deform's, for its
// steps against the rest shape and the examples. Also the self-intersection
// warning both commands print in the same words.
#pragma once

#include "animation.h"
#include "folds.h"
#include "mesh.h"
#include "shell.h"

#include <memory>
#include <string>
#include <vector>

namespace shellmorph::cli {

//! "warning: frames 7-9, 12 self-intersect (the surface passes through
//! itself)", or "frame 7 self-intersects ..."; `unit` "frame" or "step".
std::string crossing_warning(const std::string& unit, const std::vector<int>& numbers);

//! What the dent warnings advise: for a shell with a volume term (a closed
//! component and --volume above 0) "the shell buckles, ... A lower --volume
//! (now N) lets the volume give, a higher --bend (now M) resists dents; ...",
//! without one only the --bend advice.
std::string dent_advice(const Stiffness& stiffness, const ShellTopology& topology);

//! deform's warning for its steps, or "" when none dents: the wedges of
//! `frames[1..]` (frames[0] is the rest shape, as Deformation::frames)
//! folded against `rest` and every example (FoldCounter). One step: "the
//! deformed surface dents: ..."; more: "steps 3-8 dent: up to ...".
std::string deformation_dent_warning(const TriangleMesh& rest,
                                     const std::vector<const TriangleMesh*>& examples,
                                     const std::vector<std::vector<Vec3>>& frames,
                                     const Stiffness& stiffness);

class FoldWarning {
 public:
  //! \param keyframes  the animation's keyframes in order, of one
  //!        connectivity; they must outlive this object
  //! \param stiffness  the energy's, for the message's advice
  FoldWarning(const std::vector<const TriangleMesh*>& keyframes, const Stiffness& stiffness);

  //! Counts the folded wedges of solved frame `report.frame` at `positions`
  //! against the keyframes of `report.segment`, and keeps the frame when it
  //! dents (FoldCounter::dent_threshold).
  int add(const FrameReport& report, const std::vector<Vec3>& positions);

  //! "warning: frames 3-21 dent: ...", or "" when no frame dented.
  std::string message() const;

 private:
  std::vector<const TriangleMesh*> keyframes_;
  Stiffness stiffness_;
  ShellTopology topology_;
  std::unique_ptr<FoldCounter> counter_;  //!< for segment_
  int segment_ = -1;
  std::vector<int> dented_;  //!< frame numbers, in order
  int most_ = 0, most_frame_ = -1,
      most_of_ = 0;  //!< the largest count, its frame, of how many wedges
};

}  // namespace shellmorph::cli
