#include "full_turn_meshes.h"

#include <cmath>

namespace shellmorph {
namespace {

//! The point at arc length s, offset (u, v) across the centerline, of a
//! centerline of length `length` bent by `angle` into an arc in the x-z
//! plane toward +x; u runs along the arc's in-plane normal, v along y.
Vec3 arc_point(double s, double u, double v, double angle, double length) {
  if (std::abs(angle) < 1e-15) return Vec3(u, v, s);
  const double radius = length / angle;
  const double theta = s / radius;
  return Vec3(radius * (1 - std::cos(theta)) + u * std::cos(theta), v,
              radius * std::sin(theta) - u * std::sin(theta));
}

//! Sides and caps of a capped prism whose `rings` rings of `n` vertices
//! each run counter-clockwise seen from +z, followed by the two cap centres.
std::vector<Triangle> capped_prism_triangles(int rings, int n) {
  std::vector<Triangle> triangles;
  for (int r = 0; r + 1 < rings; ++r) {
    for (int j = 0; j < n; ++j) {
      const int a = r * n + j, b = r * n + (j + 1) % n;
      triangles.push_back({a, b, b + n});
      triangles.push_back({a, b + n, a + n});
    }
  }
  const int start_cap = rings * n, end_cap = start_cap + 1, last = (rings - 1) * n;
  for (int j = 0; j < n; ++j) {
    triangles.push_back({start_cap, (j + 1) % n, j});
    triangles.push_back({end_cap, last + j, last + (j + 1) % n});
  }
  return triangles;
}

std::vector<int> first_ring_and_cap(int rings, int n) {
  std::vector<int> pins = ring_vertices(0, n);
  pins.push_back(rings * n);
  return pins;
}

}  // namespace

TriangleMesh bent_tube(double angle, const TubeShape& shape) {
  TriangleMesh tube;
  const int n = shape.segments;
  for (int r = 0; r < shape.rings; ++r) {
    const double s = shape.length * r / (shape.rings - 1);
    for (int j = 0; j < n; ++j) {
      const double phi = 2 * M_PI * j / n;
      tube.positions.push_back(arc_point(s, shape.radius * std::cos(phi),
                                         shape.radius * std::sin(phi), angle, shape.length));
    }
  }
  tube.positions.push_back(arc_point(0, 0, 0, angle, shape.length));
  tube.positions.push_back(arc_point(shape.length, 0, 0, angle, shape.length));
  tube.triangles = capped_prism_triangles(shape.rings, n);
  return tube;
}

std::vector<int> tube_end_pins(const TubeShape& shape) {
  return first_ring_and_cap(shape.rings, shape.segments);
}

TriangleMesh twisted_bar(double twist, const SquareBarShape& shape) {
  const double w = shape.width / 2;
  const Vec3 corners[4] = {Vec3(w, -w, 0), Vec3(w, w, 0), Vec3(-w, w, 0), Vec3(-w, -w, 0)};
  const int m = shape.per_side;
  TriangleMesh bar;
  for (int r = 0; r < shape.sections; ++r) {
    const double z = shape.length * r / (shape.sections - 1);
    const Eigen::Matrix3d turn =
        Eigen::AngleAxisd(twist * z / shape.length, Vec3::UnitZ()).toRotationMatrix();
    for (int j = 0; j < shape.ring_size(); ++j) {
      const int side = j / m;
      const double f = static_cast<double>(j % m) / m;
      const Vec3 p = corners[side] + f * (corners[(side + 1) % 4] - corners[side]);
      bar.positions.push_back(turn * p + Vec3(0, 0, z));
    }
  }
  bar.positions.push_back(Vec3::Zero());
  bar.positions.push_back(Vec3(0, 0, shape.length));
  bar.triangles = capped_prism_triangles(shape.sections, shape.ring_size());
  return bar;
}

std::vector<int> bar_end_pins(const SquareBarShape& shape) {
  return first_ring_and_cap(shape.sections, shape.ring_size());
}

std::vector<int> ring_vertices(int r, int ring_size) {
  std::vector<int> ring;
  for (int j = 0; j < ring_size; ++j) ring.push_back(r * ring_size + j);
  return ring;
}

TriangleMesh hinge(double fold) {
  TriangleMesh mesh;
  mesh.positions = {Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(0.5, 1, 0),
                    Vec3(0.3, -0.8 * std::cos(fold), 0.8 * std::sin(fold))};
  mesh.triangles = {{0, 1, 2}, {1, 0, 3}};
  return mesh;
}

}  // namespace shellmorph
