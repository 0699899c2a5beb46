#include "cost_functions.h"

#include "geometry.h"

#include <algorithm>

namespace shellmorph {
namespace {

Vec3 point(const double* p) { return Vec3(p[0], p[1], p[2]); }

void store(const Vec3& g, double scale, double* jacobian) {
  if (jacobian == nullptr) return;
  for (int c = 0; c < 3; ++c) jacobian[c] = scale * g[c];
}

}  // namespace

bool EdgeLengthCost::Evaluate(double const* const* x, double* residual, double** jacobians) const {
  const Vec3 d = point(x[1]) - point(x[0]);
  const double length = d.norm();
  residual[0] = weight_ * (length - *target_);
  if (jacobians != nullptr) {
    if (!(length > 0)) return false;  // the gradient of |d| is undefined at 0
    const Vec3 u = d / length;
    store(-u, weight_, jacobians[0]);
    store(u, weight_, jacobians[1]);
  }
  return std::isfinite(residual[0]);
}

bool DihedralAngleCost::Evaluate(double const* const* x, double* residual,
                                 double** jacobians) const {
  const Vec3 xi = point(x[0]), xj = point(x[1]), xk = point(x[2]), xl = point(x[3]);
  residual[0] = weight_ * wrap_angle(dihedral_angle(xi, xj, xk, xl) - *target_);
  if (jacobians != nullptr) {
    const WedgeGradient g = dihedral_gradient(xi, xj, xk, xl);
    store(g.i, weight_, jacobians[0]);
    store(g.j, weight_, jacobians[1]);
    store(g.k, weight_, jacobians[2]);
    store(g.l, weight_, jacobians[3]);
    for (int b = 0; b < 4; ++b)
      if (jacobians[b] && !std::isfinite(jacobians[b][0] + jacobians[b][1] + jacobians[b][2]))
        return false;  // a triangle of the wedge collapsed
  }
  return std::isfinite(residual[0]);
}

std::vector<int> component_vertices(const std::vector<Triangle>& triangles) {
  std::vector<int> vertices;
  vertices.reserve(3 * triangles.size());
  for (const Triangle& t : triangles) vertices.insert(vertices.end(), t.begin(), t.end());
  std::sort(vertices.begin(), vertices.end());
  vertices.erase(std::unique(vertices.begin(), vertices.end()), vertices.end());
  return vertices;
}

VolumeCost::VolumeCost(const std::vector<Triangle>& triangles, const std::vector<int>& vertices,
                       double weight, const double* target)
    : weight_(weight), target_(target) {
  set_num_residuals(1);
  mutable_parameter_block_sizes()->assign(vertices.size(), 3);
  local_triangles_.reserve(triangles.size());
  auto local = [&](int v) {
    return static_cast<int>(std::lower_bound(vertices.begin(), vertices.end(), v) -
                            vertices.begin());
  };
  for (const Triangle& t : triangles)
    local_triangles_.push_back({local(t[0]), local(t[1]), local(t[2])});
}

bool VolumeCost::Evaluate(double const* const* x, double* residual, double** jacobians) const {
  if (jacobians != nullptr) {
    for (size_t b = 0; b < parameter_block_sizes().size(); ++b)
      if (jacobians[b]) std::fill(jacobians[b], jacobians[b] + 3, 0.0);
  }
  double volume = 0;
  for (const auto& t : local_triangles_) {
    const Vec3 a = point(x[t[0]]), b = point(x[t[1]]), c = point(x[t[2]]);
    volume += signed_volume(a, b, c);
    if (jacobians == nullptr) continue;
    // dV/dx_a = (x_b x x_c) / 6, cyclically.
    const Vec3 corner_gradients[3] = {b.cross(c), c.cross(a), a.cross(b)};
    for (int corner = 0; corner < 3; ++corner) {
      double* jacobian = jacobians[t[corner]];
      if (jacobian == nullptr) continue;
      for (int d = 0; d < 3; ++d) jacobian[d] += weight_ * corner_gradients[corner][d] / 6.0;
    }
  }
  residual[0] = weight_ * (volume - *target_);
  return std::isfinite(residual[0]);
}

void make_cost_blocks(
    const ShellModel& model, const ShellQuantities& targets,
    const std::function<void(ceres::CostFunction*, const std::vector<int>&, BlockKind)>& add) {
  const ShellTopology& topology = model.topology();
  const ShellWeights& w = model.weights();
  for (size_t e = 0; e < topology.edges.size(); ++e) {
    const Edge& edge = topology.edges[e];
    add(EdgeLengthCost::Create(w.stretch[e], &targets.lengths[e]), {edge.i, edge.j},
        BlockKind::edge);
  }
  for (size_t i = 0; i < topology.wedges.size(); ++i) {
    const Wedge& wedge = topology.wedges[i];
    add(DihedralAngleCost::Create(w.bend[i], &targets.angles[i]),
        {wedge.i, wedge.j, wedge.k, wedge.l}, BlockKind::wedge);
  }
  for (size_t c = 0; c < topology.closed_components.size(); ++c) {
    const std::vector<int> vertices = component_vertices(topology.closed_components[c]);
    add(VolumeCost::Create(topology.closed_components[c], vertices, w.volume[c],
                           &targets.volumes[c]),
        vertices, BlockKind::volume);
  }
}

}  // namespace shellmorph
