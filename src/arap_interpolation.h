// As-rigid-as-possible interpolation of two keyframes (Alexa, Cohen-Or and
// Levin 2000): each triangle's map from source to target is split into a
// rotation and a stretch (polar decomposition), the rotation slerped and the
// stretch blended linearly, and the free vertices are placed where the
// triangles' edges fit the blended maps best in least squares, the fixed
// ones held. A twist or a bend turns the free parts, which the linear blend
// of the positions shrinks; the first frame starts from the better of the
// two (animation.cpp).
#pragma once

#include "mesh.h"

#include <Eigen/Geometry>
#include <Eigen/SparseCholesky>

#include <vector>

namespace shellmorph {

class ArapInterpolation {
 public:
  //! \param fixed per vertex: held where interpolate() finds them
  //! \pre source and target have the same triangles
  ArapInterpolation(const TriangleMesh& source, const TriangleMesh& target,
                    const std::vector<bool>& fixed);

  //! Places the free vertices of `x` at t; its fixed vertices are where
  //! they belong at t, and its free ones where a component without fixed
  //! vertices is to be (least squares with a weight of kHold pulls them
  //! there, which fixes such a component's translation). False, with `x`
  //! unchanged, if the system could not be factored or solved.
  bool interpolate(double t, std::vector<Vec3>& x) const;

 private:
  //! A triangle's map from source to target: rotation times stretch.
  struct TriangleMap {
    Eigen::Quaterniond rotation;
    Eigen::Matrix3d stretch;
  };

  const TriangleMesh& source_;
  std::vector<int> unknown_;  //!< vertex -> row of the system, -1 when fixed
  std::vector<TriangleMap> maps_;
  Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>> factor_;
  bool factored_ = false;
};

}  // namespace shellmorph
