// Interpolation between two keyframes (DESIGN.md §2, "Frames"): frame k of
// N sits at t = k/(N-1); its targets are the keyframes' quantities blended
// linearly, its pins the keyframe positions blended, and its solve starts
// from the frames before it.
#pragma once

#include "easing.h"
#include "shell.h"
#include "solver.h"

#include <functional>
#include <string>
#include <vector>

namespace shellmorph {

struct InterpolationOptions {
  int frames = 24;       //!< N >= 2 per segment, both keyframes included
  Stiffness stiffness;   //!< lambda, mu, nu
  SolverOptions solver;  //!< per-frame iteration limits and tolerances
  //! Start frame k from the polynomial through the last two to four solved
  //! frames with the lowest energy at its targets (true), or from frame k-1
  //! itself (false).
  bool extrapolate = true;
  //! A solve that reaches the iteration limit while still lowering the
  //! energy goes on from where it stopped up to this many times before the
  //! step is split into substeps (0: split at once). animation.cpp says
  //! why 10.
  int continuations = 10;
  //! Groups of vertices (welded numbers) that move as rigid bodies between
  //! their keyframe positions (PinPaths), with a name each for messages.
  std::vector<std::vector<int>> rigid_pin_groups;
  std::vector<std::string> rigid_pin_group_names;
  //! Keyframe times in seconds, one per keyframe, increasing; frames are
  //! then placed at k/fps. Empty: `frames` per segment instead.
  std::vector<double> keyframe_times;
  double fps = 24;  //!< with keyframe_times: the frame rate
  //! The mesh whose edges and areas weight the energy; null: each segment's
  //! first keyframe.
  const TriangleMesh* rest = nullptr;
  //! Maps frame k's place k/(N-1) to its interpolation time t.
  Easing timing;
};

//! What happened in one frame.
struct FrameReport {
  int frame = 0;
  double t = 0;
  FrameResult solve;  //!< iterations, energies, convergence, summed over solves
  int segment = 0;    //!< 0 for the first pair of keyframes, and so on
  int solves = 0;     //!< 1, or more when the step from the previous frame was split
  //! Substeps that failed at the deepest split and were solved again from
  //! the last good state with heavy damping (each also counts in `solves`).
  int damped_restarts = 0;
  //! Solves that went on from where one stopped at --max-iterations, still
  //! lowering the energy (not counted in `solves`).
  int continuations = 0;
  double seconds = 0;  //!< wall time of the solve
};

struct Interpolation {
  //! frames[k][v]: vertex v in frame k; frames.front() is the source and
  //! frames.back() the target, bit for bit.
  std::vector<std::vector<Vec3>> frames;
  std::vector<FrameReport> reports;  //!< one per in-between frame
  int open_components = 0;           //!< connected components with a boundary: no volume term
};

//! Called after each solved frame (progress, warnings).
//! Gets the frame's report and its solved positions as soon as it is done.
using FrameCallback = std::function<void(const FrameReport&, const std::vector<Vec3>&)>;

//! Interpolates source -> target.
//! \pre the meshes are validated and have the same triangles
//! \param pins  vertex numbers (of the welded mesh) that follow the keyframes
//! \throw SolverError naming the frame and the reason when a frame's solve
//!        does not converge even in substeps and after a damped restart
Interpolation interpolate(const TriangleMesh& source, const TriangleMesh& target,
                          const std::vector<int>& pins, const InterpolationOptions& options,
                          const FrameCallback& on_frame = {});

//! Interpolates through several keyframes of the same connectivity, one
//! segment after another, warm-starting across their boundaries; frame
//! numbers run on through all segments and every keyframe is reproduced
//! exactly at its frame. interpolate() is the two-keyframe case.
//! \throw UsageError for a bad schedule (times), SolverError as interpolate()
Interpolation interpolate_sequence(const std::vector<const TriangleMesh*>& keyframes,
                                   const std::vector<int>& pins,
                                   const InterpolationOptions& options,
                                   const FrameCallback& on_frame = {});

//! The energy of one segment, as interpolate_sequence solves it: weights
//! from the segment's first keyframe or from options.rest, targets blending
//! the segment's two keyframes.
class SegmentModel {
 public:
  SegmentModel(const TriangleMesh& from, const TriangleMesh& to,
               const InterpolationOptions& options);
  const ShellModel& model() const { return model_; }
  //! Target quantities at the segment's time t in [0, 1].
  ShellQuantities targets(double t) const;

 private:
  bool rest_given_;
  ShellModel model_;
};

//! How many frames interpolate_sequence writes for `keyframes` keyframes,
//! both ends included. \throw UsageError for a bad schedule
int scheduled_frame_count(int keyframes, const InterpolationOptions& options);

//! The rest shape's bounding-box diagonal: the length unit of tolerances.
double length_scale(const TriangleMesh& mesh);

}  // namespace shellmorph
