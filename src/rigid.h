// Rigid placement of frames whose pins leave rigid motions free (DESIGN.md
// §2, "Frames"): the shell energy cannot tell where such a frame sits, so it
// is moved, by the motions the pins allow, onto the rigid interpolation of
// the keyframes (best-fit rotation from source to target slerped, centroid
// blended).
#pragma once

#include "mesh.h"

#include <Eigen/Geometry>

#include <string>
#include <vector>

namespace shellmorph {

//! The rotation R minimizing sum |R (a_i - a_center) - (b_i - b_center)|^2
//! over the masked points (Kabsch); a proper rotation (det = +1).
Eigen::Matrix3d best_fit_rotation(const std::vector<Vec3>& a, const Vec3& a_center,
                                  const std::vector<Vec3>& b, const Vec3& b_center,
                                  const std::vector<bool>& mask);

//! What the pins leave free.
enum class FreeMotion {
  none,            //!< three or more non-collinear pins
  axis_rotation,   //!< collinear pins: rotation about their line
  point_rotation,  //!< pins at one point: rotation about it
  rigid            //!< no pins: rotation and translation
};

class RigidPlacement {
 public:
  //! \param used  the vertices that define the shape (on a triangle)
  //! \param pins  pinned vertex numbers
  RigidPlacement(const std::vector<Vec3>& source, const std::vector<Vec3>& target,
                 const std::vector<bool>& used, const std::vector<int>& pins);

  FreeMotion free_motion() const { return free_motion_; }

  //! The keyframes' rigid interpolation at t: the source moved by the
  //! slerped best-fit rotation about the blended centroid.
  std::vector<Vec3> rigid_interpolation(double t) const;

  //! Moves `positions` (a frame at time t whose pins are in place) by the
  //! free motion that best fits it onto rigid_interpolation(t).
  void place(double t, std::vector<Vec3>& positions) const;

 private:
  const std::vector<Vec3>& source_;
  std::vector<bool> used_;
  std::vector<int> pins_;
  FreeMotion free_motion_;
  Vec3 source_center_, target_center_;
  Eigen::Quaterniond rotation_;  //!< best fit from source to target
};

//! Where pinned vertices are at time t. Plain pins move on the straight
//! line between their keyframe positions; each rigid group moves by the
//! best-fit rigid motion between its keyframe positions, the rotation
//! slerped about the group's blended centroid, so a handle that turns stays
//! the same shape instead of being squashed at mid-time.
class PinPaths {
 public:
  //! \throw InputError naming the group if it has fewer than three
  //! vertices not on one line (its rotation would be undefined)
  PinPaths(const std::vector<Vec3>& source, const std::vector<Vec3>& target,
           const std::vector<std::vector<int>>& rigid_groups,
           const std::vector<std::string>& group_names = {});

  //! Moves every vertex of every rigid group to its place at time t.
  void place(double t, std::vector<Vec3>& positions) const;

 private:
  struct Group {
    std::vector<int> vertices;
    Vec3 source_center, target_center;
    Eigen::Quaterniond rotation;  //!< best fit from source to target
  };
  const std::vector<Vec3>& source_;
  std::vector<Group> groups_;
};

}  // namespace shellmorph
