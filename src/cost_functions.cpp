#include "cost_functions.h"

#include "errors.h"
#include "geometry.h"

#include <algorithm>
#include <cmath>

namespace shellmorph {
namespace {

Vec3 point(const double* p) { return Vec3(p[0], p[1], p[2]); }

}  // namespace

bool EdgeLengthCost::Evaluate(double const* const* x, double* residual, double** jacobians) const {
  return edge_length_residual(point(x[0]), point(x[1]), weight_, *target_, jacobians != nullptr,
                              residual[0], jacobians ? jacobians[0] : nullptr,
                              jacobians ? jacobians[1] : nullptr);
}

bool DihedralAngleCost::Evaluate(double const* const* x, double* residual,
                                 double** jacobians) const {
  double* const none[4] = {nullptr, nullptr, nullptr, nullptr};
  return dihedral_angle_residual(point(x[0]), point(x[1]), point(x[2]), point(x[3]), weight_,
                                 std::cos(*target_), std::sin(*target_), jacobians != nullptr,
                                 residual[0], jacobians ? jacobians : none);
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

ExampleWeightsCost::ExampleWeightsCost(
    const std::function<ceres::CostFunction*(const double*)>& make_inner, double weight,
    double rest, std::vector<double> deltas)
    : inner_(make_inner(&target_)), weight_(weight), rest_(rest), deltas_(std::move(deltas)) {
  set_num_residuals(1);
  *mutable_parameter_block_sizes() = inner_->parameter_block_sizes();
  mutable_parameter_block_sizes()->push_back(static_cast<int>(deltas_.size()));
}

bool ExampleWeightsCost::Evaluate(double const* const* x, double* residual,
                                  double** jacobians) const {
  const size_t alpha_block = inner_->parameter_block_sizes().size();
  const double* alpha = x[alpha_block];
  target_ = rest_;
  for (size_t i = 0; i < deltas_.size(); ++i) target_ += alpha[i] * deltas_[i];
  if (!inner_->Evaluate(x, residual, jacobians)) return false;
  if (jacobians != nullptr && jacobians[alpha_block] != nullptr)
    for (size_t i = 0; i < deltas_.size(); ++i) jacobians[alpha_block][i] = -weight_ * deltas_[i];
  return true;
}

namespace {

//! The n elements of a kind in `order`, or 0 .. n-1 when it is empty.
std::vector<size_t> elements_in(const std::vector<int>& order, size_t n) {
  std::vector<size_t> elements(n);
  for (size_t k = 0; k < n; ++k) elements[k] = order.empty() ? k : static_cast<size_t>(order.at(k));
  return elements;
}

//! Calls `visit(kind, element, weight, vertices, make)` for every element of
//! the model in block order (edges, wedges, closed components; edges and
//! wedges as `order` says); `make` creates the element's block reading its
//! target from a given address.
template <typename Visit>
void for_each_block(const ShellModel& model, Visit visit, const BlockOrder& order = {}) {
  const ShellTopology& topology = model.topology();
  const ShellWeights& w = model.weights();
  if ((!order.edges.empty() && order.edges.size() != topology.edges.size()) ||
      (!order.wedges.empty() && order.wedges.size() != topology.wedges.size()))
    throw SolverError("internal: a block order needs one number per edge and per wedge");
  for (size_t e : elements_in(order.edges, topology.edges.size())) {
    const Edge& edge = topology.edges[e];
    const double weight = w.stretch[e];
    visit(BlockKind::edge, e, weight, std::vector<int>{edge.i, edge.j},
          [weight](const double* target) { return EdgeLengthCost::Create(weight, target); });
  }
  for (size_t i : elements_in(order.wedges, topology.wedges.size())) {
    const Wedge& wedge = topology.wedges[i];
    const double weight = w.bend[i];
    visit(BlockKind::wedge, i, weight, std::vector<int>{wedge.i, wedge.j, wedge.k, wedge.l},
          [weight](const double* target) { return DihedralAngleCost::Create(weight, target); });
  }
  for (size_t c = 0; c < topology.closed_components.size(); ++c) {
    const std::vector<Triangle>& triangles = topology.closed_components[c];
    const std::vector<int> vertices = component_vertices(triangles);
    const double weight = w.volume[c];
    visit(BlockKind::volume, c, weight, vertices, [&, weight](const double* target) {
      return VolumeCost::Create(triangles, vertices, weight, target);
    });
  }
}

//! Where element `index`'s value is among the quantities of its kind.
const double* quantity(const ShellQuantities& q, BlockKind kind, size_t index) {
  switch (kind) {
    case BlockKind::edge:
      return &q.lengths[index];
    case BlockKind::wedge:
      return &q.angles[index];
    case BlockKind::volume:
      break;
  }
  return &q.volumes[index];
}

}  // namespace

void make_cost_blocks(
    const ShellModel& model, const ShellQuantities& targets,
    const std::function<void(ceres::CostFunction*, const std::vector<int>&, BlockKind)>& add,
    const BlockOrder& order) {
  for_each_block(
      model,
      [&](BlockKind kind, size_t index, double, const std::vector<int>& vertices,
          const auto& make) { add(make(quantity(targets, kind, index)), vertices, kind); },
      order);
}

void make_example_weight_blocks(
    const ShellModel& model,
    const std::function<void(ceres::CostFunction*, const std::vector<int>&, BlockKind)>& add) {
  for_each_block(model, [&](BlockKind kind, size_t index, double weight,
                            const std::vector<int>& vertices, const auto& make) {
    std::vector<double> deltas;
    for (int i = 0; i < model.example_count(); ++i)
      deltas.push_back(*quantity(model.example_delta(i), kind, index));
    add(new ExampleWeightsCost(make, weight, *quantity(model.rest(), kind, index),
                               std::move(deltas)),
        vertices, kind);
  });
}

}  // namespace shellmorph
