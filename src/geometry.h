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

//! atan2(y, x), by atan's Taylor series in z = y / x where |z| <= 1/8 and x
//! > 0 (an angle within 7.1 degrees of 0, where a solve's dihedral residuals
//! lie): its terms to z^19, the rest below 1e-19 of the result. Elsewhere,
//! and for non-finite input, std::atan2. Within an ulp of std::atan2
//! (cost_functions_test.cpp), in 8.0 instead of 27.7 ns on this project's
//! machine; std::atan2 had taken 6 % of a solve's samples on the camel.
inline double small_angle_atan2(double y, double x) {
  if (!(x > 0 && std::abs(y) <= 0.125 * x)) return std::atan2(y, x);
  const double z = y / x, z2 = z * z;
  // z - z^3/3 + z^5/5 - ... - z^19/19, as z + z z^2 (-1/3 + z^2 (1/5 - ...)).
  const double series =
      -1.0 / 3 +
      z2 * (1.0 / 5 +
            z2 * (-1.0 / 7 +
                  z2 * (1.0 / 9 +
                        z2 * (-1.0 / 11 +
                              z2 * (1.0 / 13 +
                                    z2 * (-1.0 / 15 + z2 * (1.0 / 17 + z2 * (-1.0 / 19))))))));
  return z + z * z2 * series;
}

//! The angle of (c, s) minus the angle of (ct, st), in (-pi, pi]: the angle
//! of (c, s) turned back by the second. (c, s) need not be a unit vector,
//! (ct, st) must be (the cosine and sine of a target angle): wrap_angle of
//! the difference of the two atan2s, without the first, and by
//! small_angle_atan2 where the difference is small.
inline double angle_from(double s, double c, double ct, double st) {
  return small_angle_atan2(s * ct - c * st, c * ct + s * st);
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
  const Vec3 e = xj - xi;
  const Vec3 n1 = e.cross(xk - xi);
  const Vec3 n2 = (xl - xi).cross(e);
  s = n1.cross(n2).dot(e);
  c = n1.dot(n2) * e.norm();
}

//! The dihedral angle's sine and cosine times the normals' lengths, and its
//! gradient into `g`: one pass for both, sharing the edge, its length and
//! the normals.
inline void dihedral_sine_cosine_and_gradient(const Vec3& xi, const Vec3& xj, const Vec3& xk,
                                              const Vec3& xl, double& s, double& c,
                                              WedgeGradient& g) {
  const Vec3 e = xj - xi;
  const double len = e.norm();
  const Vec3 n1 = e.cross(xk - xi);
  const Vec3 n2 = (xl - xi).cross(e);
  s = n1.cross(n2).dot(e) / len;
  c = n1.dot(n2);
  const Vec3 u1 = n1 / n1.squaredNorm();
  const Vec3 u2 = n2 / n2.squaredNorm();
  g.k = -len * u1;
  g.l = -len * u2;
  g.i = -((xk - xj).dot(e) / len) * u1 - ((xl - xj).dot(e) / len) * u2;
  g.j = ((xk - xi).dot(e) / len) * u1 + ((xl - xi).dot(e) / len) * u2;
}

//! dihedral_angle, and its gradient into `g`.
inline double dihedral_angle_and_gradient(const Vec3& xi, const Vec3& xj, const Vec3& xk,
                                          const Vec3& xl, WedgeGradient& g) {
  double s, c;
  dihedral_sine_cosine_and_gradient(xi, xj, xk, xl, s, c, g);
  return std::atan2(s, c);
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
