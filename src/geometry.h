// The discrete-shell quantities of one element and their gradients: edge
// length, signed dihedral angle of a wedge, signed volume of a triangle fan.
// Pure functions on positions; everything else builds on these.
#pragma once

#include "mesh.h"

#include <cmath>

namespace shellmorph {

//! Wraps an angle into (-pi, pi].
inline double wrap_angle(double a) {
  // Most residual angles are already there; std::remainder, exact but slow,
  // took 1.4 % of a solve's samples on the armadillo.
  if (a > -M_PI && a <= M_PI) return a;
  a = std::remainder(a, 2.0 * M_PI);  // in [-pi, pi]
  return a <= -M_PI ? a + 2.0 * M_PI : a;
}

inline double edge_length(const Vec3& xi, const Vec3& xj) { return (xj - xi).norm(); }

//! Signed dihedral angle of the wedge with edge (i, j), k opposite in the
//! triangle (i, j, k) and l opposite in the triangle (j, i, l): 0 when flat,
//! positive where the surface is convex (a ridge seen from the side the
//! normals point to), in (-pi, pi]. Uses atan2, so it is accurate near 0
//! and near +-pi, where acos of a dot product is not.
inline double dihedral_angle(const Vec3& xi, const Vec3& xj, const Vec3& xk, const Vec3& xl) {
  const Vec3 e = xj - xi;
  const Vec3 n1 = e.cross(xk - xi);
  const Vec3 n2 = (xl - xi).cross(e);
  const double sin_part = n1.cross(n2).dot(e) / e.norm();
  return std::atan2(sin_part, n1.dot(n2));
}

//! Gradient of dihedral_angle with respect to the four wedge vertices
//! (Bridson et al. 2003, with the sign of our convention).
struct WedgeGradient {
  Vec3 i, j, k, l;
};

//! dihedral_angle, and its gradient into `g`: one pass for both, sharing the
//! edge, its length and the normals (the same values as the angle alone).
inline double dihedral_angle_and_gradient(const Vec3& xi, const Vec3& xj, const Vec3& xk,
                                          const Vec3& xl, WedgeGradient& g) {
  const Vec3 e = xj - xi;
  const double len = e.norm();
  const Vec3 n1 = e.cross(xk - xi);
  const Vec3 n2 = (xl - xi).cross(e);
  const double angle = std::atan2(n1.cross(n2).dot(e) / len, n1.dot(n2));
  const Vec3 u1 = n1 / n1.squaredNorm();
  const Vec3 u2 = n2 / n2.squaredNorm();
  g.k = -len * u1;
  g.l = -len * u2;
  g.i = -((xk - xj).dot(e) / len) * u1 - ((xl - xj).dot(e) / len) * u2;
  g.j = ((xk - xi).dot(e) / len) * u1 + ((xl - xi).dot(e) / len) * u2;
  return angle;
}

//! Signed volume of the tetrahedron (origin, a, b, c); summed over the
//! triangles of a closed, consistently oriented surface it is the enclosed
//! volume (positive when the triangles face outward).
inline double signed_volume(const Vec3& a, const Vec3& b, const Vec3& c) {
  return a.cross(b).dot(c) / 6.0;
}

//! Area of the triangle (a, b, c).
inline double triangle_area(const Vec3& a, const Vec3& b, const Vec3& c) {
  return 0.5 * (b - a).cross(c - a).norm();
}

}  // namespace shellmorph
