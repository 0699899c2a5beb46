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

//! The wedge's edge e = x_j - x_i and its triangles' normals n1 (of i, j, k)
//! and n2 (of j, i, l), unnormalized: what every dihedral function below
//! starts from.
struct WedgeNormals {
  Vec3 e, n1, n2;
};
inline WedgeNormals wedge_normals(const Vec3& xi, const Vec3& xj, const Vec3& xk, const Vec3& xl) {
  const Vec3 e = xj - xi;
  return {e, e.cross(xk - xi), (xl - xi).cross(e)};
}

//! Signed dihedral angle of the wedge with edge (i, j), k opposite in the
//! triangle (i, j, k) and l opposite in the triangle (j, i, l): 0 when flat,
//! positive where the surface is convex (a ridge seen from the side the
//! normals point to), in (-pi, pi]. Uses atan2, so it is accurate near 0
//! and near +-pi, where acos of a dot product is not.
inline double dihedral_angle(const Vec3& xi, const Vec3& xj, const Vec3& xk, const Vec3& xl) {
  const auto [e, n1, n2] = wedge_normals(xi, xj, xk, xl);
  const double sin_part = n1.cross(n2).dot(e) / e.norm();
  return std::atan2(sin_part, n1.dot(n2));
}

//! The angle of (c, s) minus the angle of (ct, st), in (-pi, pi]: the angle
//! of (c, s) turned back by the second. (c, s) need not be a unit vector,
//! (ct, st) must be (the cosine and sine of a target angle). That is
//! wrap_angle of the difference of their atan2s, from one atan2 of a small
//! angle where a solve's dihedral residuals lie, which std::atan2 takes a
//! shorter way to than the dihedral angles themselves (bench_evaluation on
//! the twisted camel, one thread: a linearization in 2.75 to 2.80 instead
//! of 3.84 to 3.87 ms, an energy in 1.64 instead of 1.86 to 1.91; a series
//! for atan near 0 was slower than std::atan2 there, 3.0 to 3.1 and 1.87 to
//! 1.93).
inline double angle_from(double s, double c, double ct, double st) {
  return std::atan2(s * ct - c * st, c * ct + s * st);
}

//! Gradient of dihedral_angle with respect to the four wedge vertices
//! (Bridson et al. 2003, with the sign of our convention).
struct WedgeGradient {
  Vec3 i, j, k, l;
};

//! The dihedral angle's sine and cosine, both times the same positive
//! factor (the normals' lengths and the edge's): dihedral_angle is
//! atan2(s, c). Without dihedral_angle's division by the edge's length.
inline void dihedral_sine_cosine(const Vec3& xi, const Vec3& xj, const Vec3& xk, const Vec3& xl,
                                 double& s, double& c) {
  const auto [e, n1, n2] = wedge_normals(xi, xj, xk, xl);
  s = n1.cross(n2).dot(e);
  c = n1.dot(n2) * e.norm();
}

//! The dihedral angle's sine and cosine times the normals' lengths, and its
//! gradient into `g`: one pass for both, sharing the edge, its length and
//! the normals.
inline void dihedral_sine_cosine_and_gradient(const Vec3& xi, const Vec3& xj, const Vec3& xk,
                                              const Vec3& xl, double& s, double& c,
                                              WedgeGradient& g) {
  const auto [e, n1, n2] = wedge_normals(xi, xj, xk, xl);
  const double len = e.norm();
  s = n1.cross(n2).dot(e) / len;
  c = n1.dot(n2);
  const Vec3 u1 = n1 / n1.squaredNorm();
  const Vec3 u2 = n2 / n2.squaredNorm();
  g.k = -len * u1;
  g.l = -len * u2;
  g.i = -((xk - xj).dot(e) / len) * u1 - ((xl - xj).dot(e) / len) * u2;
  g.j = ((xk - xi).dot(e) / len) * u1 + ((xl - xi).dot(e) / len) * u2;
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
