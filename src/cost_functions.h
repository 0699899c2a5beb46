// The residual blocks of the shell energy as Ceres cost functions with
// analytic Jacobians. Each block reads its target from memory owned by the
// caller, so one set of blocks serves every frame of an animation.
#pragma once

#include "geometry.h"
#include "mesh.h"
#include "shell.h"

#include <ceres/cost_function.h>
#include <ceres/sized_cost_function.h>

#include <functional>
#include <memory>
#include <vector>

namespace shellmorph {

//! The edge and wedge residuals, shared by their cost functions below and by
//! the solver's linearization, which evaluates them block by block from its
//! own packed weights and targets (linearization.cpp). `jacobians`: also
//! write each vertex's row of the Jacobian where its pointer is not null.
//! False where the residual is not finite or the Jacobian is undefined (a
//! zero-length edge, a collapsed triangle of a wedge).

//! r = w (|x_j - x_i| - l*); rows -w u and w u, u the unit edge vector.
inline bool edge_length_residual(const Vec3& xi, const Vec3& xj, double weight, double target,
                                 bool jacobians, double& residual, double* ji, double* jj) {
  const Vec3 d = xj - xi;
  const double length = d.norm();
  residual = weight * (length - target);
  if (jacobians) {
    if (!(length > 0)) return false;  // the gradient of |d| is undefined at 0
    const Vec3 u = d / length;
    for (int c = 0; c < 3; ++c) {
      if (ji) ji[c] = weight * -u[c];
      if (jj) jj[c] = weight * u[c];
    }
  }
  return std::isfinite(residual);
}

//! r = w wrap(theta(x_i, x_j, x_k, x_l) - theta*); rows w dtheta/dx. The
//! target angle theta* comes as its cosine and sine (angle_from).
inline bool dihedral_angle_residual(const Vec3& xi, const Vec3& xj, const Vec3& xk, const Vec3& xl,
                                    double weight, double target_cos, double target_sin,
                                    bool jacobians, double& residual, double* const rows[4]) {
  double s, c;
  if (!jacobians) {
    dihedral_sine_cosine(xi, xj, xk, xl, s, c);
    residual = weight * angle_from(s, c, target_cos, target_sin);
    return std::isfinite(residual);
  }
  WedgeGradient g;
  dihedral_sine_cosine_and_gradient(xi, xj, xk, xl, s, c, g);
  residual = weight * angle_from(s, c, target_cos, target_sin);
  const Vec3* gradient[4] = {&g.i, &g.j, &g.k, &g.l};
  for (int b = 0; b < 4; ++b) {
    if (rows[b] == nullptr) continue;
    for (int d = 0; d < 3; ++d) rows[b][d] = weight * (*gradient[b])[d];
    if (!std::isfinite(rows[b][0] + rows[b][1] + rows[b][2]))
      return false;  // a triangle of the wedge collapsed
  }
  return std::isfinite(residual);
}

//! r = w (|x_j - x_i| - l*). Parameters: x_i, x_j (3 each).
class EdgeLengthCost final : public ceres::SizedCostFunction<1, 3, 3> {
 public:
  EdgeLengthCost(double weight, const double* target) : weight_(weight), target_(target) {}
  static ceres::CostFunction* Create(double weight, const double* target) {
    return new EdgeLengthCost(weight, target);
  }
  bool Evaluate(double const* const* x, double* residual, double** jacobians) const override;

 private:
  double weight_;
  const double* target_;  //!< l*, owned by the caller
};

//! r = w wrap(theta(x_i, x_j, x_k, x_l) - theta*), with theta the signed
//! dihedral angle of the wedge (geometry.h). Parameters: x_i, x_j, x_k, x_l.
class DihedralAngleCost final : public ceres::SizedCostFunction<1, 3, 3, 3, 3> {
 public:
  DihedralAngleCost(double weight, const double* target) : weight_(weight), target_(target) {}
  static ceres::CostFunction* Create(double weight, const double* target) {
    return new DihedralAngleCost(weight, target);
  }
  bool Evaluate(double const* const* x, double* residual, double** jacobians) const override;

 private:
  double weight_;
  const double* target_;  //!< theta*, owned by the caller
};

//! r = w (V(x) - V*) for one closed component. Parameters: the component's
//! vertices (3 each) in the order of `vertices`; this block touches all of
//! them, which is why the solver keeps it out of the sparse factorization.
class VolumeCost final : public ceres::CostFunction {
 public:
  //! \param triangles the component's triangles, in mesh vertex numbers
  //! \param vertices  sorted mesh vertex numbers of the component; parameter
  //!                  block b is vertex vertices[b]
  VolumeCost(const std::vector<Triangle>& triangles, const std::vector<int>& vertices,
             double weight, const double* target);
  static ceres::CostFunction* Create(const std::vector<Triangle>& triangles,
                                     const std::vector<int>& vertices, double weight,
                                     const double* target) {
    return new VolumeCost(triangles, vertices, weight, target);
  }
  bool Evaluate(double const* const* x, double* residual, double** jacobians) const override;

 private:
  std::vector<std::array<int, 3>> local_triangles_;  //!< parameter block numbers
  double weight_;
  const double* target_;  //!< V*, owned by the caller
};

//! The sorted vertex numbers of a component's triangles.
std::vector<int> component_vertices(const std::vector<Triangle>& triangles);

enum class BlockKind { edge, wedge, volume };

//! A block of the shell energy whose target is blended from example weights
//! alpha (DESIGN.md §3): r(x, alpha) = inner(x; rest + sum_i alpha_i delta_i).
//! Parameters: the inner block's, then alpha (one value per example). Every
//! inner block's residual is w (q(x) - q*), so dr/dalpha_i = -w delta_i.
//! The blended target lives in this object: Ceres evaluates a residual block
//! from one thread at a time, which is all this needs.
class ExampleWeightsCost final : public ceres::CostFunction {
 public:
  //! \param make_inner creates the inner block reading its target from the
  //!        address it is given (this object's)
  ExampleWeightsCost(const std::function<ceres::CostFunction*(const double*)>& make_inner,
                     double weight, double rest, std::vector<double> deltas);
  bool Evaluate(double const* const* x, double* residual, double** jacobians) const override;

 private:
  mutable double target_ = 0;
  std::unique_ptr<ceres::CostFunction> inner_;
  double weight_, rest_;
  std::vector<double> deltas_;  //!< per example
};

//! The order in which make_cost_blocks creates the edge and wedge blocks:
//! element numbers of each kind (a permutation of the topology's), or empty
//! for the topology's own order.
struct BlockOrder {
  std::vector<int> edges, wedges;
};

//! Creates every residual block of the model, reading its targets from
//! `targets` (which must outlive the blocks), in a fixed order: edges,
//! wedges (each kind in `order`), closed components. `add` takes ownership
//! of each cost function and gets the mesh vertices of its parameter blocks,
//! in order.
void make_cost_blocks(
    const ShellModel& model, const ShellQuantities& targets,
    const std::function<void(ceres::CostFunction*, const std::vector<int>&, BlockKind)>& add,
    const BlockOrder& order = {});

//! The same blocks, in the same order, each wrapped in an ExampleWeightsCost
//! of the model's examples: the energy as a function of positions and
//! example weights, for solving the weights too (deformation). `add` gets the
//! mesh vertices of the parameter blocks before alpha.
void make_example_weight_blocks(
    const ShellModel& model,
    const std::function<void(ceres::CostFunction*, const std::vector<int>&, BlockKind)>& add);

}  // namespace shellmorph
