#include "rigid.h"

#include <Eigen/Eigenvalues>
#include <Eigen/SVD>

#include <cmath>

#include "errors.h"

namespace shellmorph {
namespace {

Vec3 masked_centroid(const std::vector<Vec3>& x, const std::vector<bool>& mask) {
  Vec3 sum = Vec3::Zero();
  int count = 0;
  for (size_t v = 0; v < x.size(); ++v)
    if (mask[v]) sum += x[v], ++count;
  return count > 0 ? Vec3(sum / count) : Vec3(Vec3::Zero());
}

Vec3 centroid_of(const std::vector<Vec3>& x, const std::vector<int>& vertices) {
  Vec3 sum = Vec3::Zero();
  for (int v : vertices) sum += x[v];
  return sum / static_cast<double>(vertices.size());
}

//! Eigen-decomposition of the pins' scatter, to classify their layout.
Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> pin_scatter(const std::vector<Vec3>& x,
                                                           const std::vector<int>& pins) {
  const Vec3 c = centroid_of(x, pins);
  Eigen::Matrix3d scatter = Eigen::Matrix3d::Zero();
  for (int v : pins) scatter += (x[v] - c) * (x[v] - c).transpose();
  return Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(scatter / pins.size());
}

double bounding_diagonal(const std::vector<Vec3>& x, const std::vector<bool>& mask) {
  Eigen::AlignedBox3d box;
  for (size_t v = 0; v < x.size(); ++v)
    if (mask[v]) box.extend(x[v]);
  return box.isEmpty() ? 0.0 : box.diagonal().norm();
}

}  // namespace

Eigen::Matrix3d best_fit_rotation(const std::vector<Vec3>& a, const Vec3& a_center,
                                  const std::vector<Vec3>& b, const Vec3& b_center,
                                  const std::vector<bool>& mask) {
  Eigen::Matrix3d covariance = Eigen::Matrix3d::Zero();
  for (size_t v = 0; v < a.size(); ++v)
    if (mask[v]) covariance += (a[v] - a_center) * (b[v] - b_center).transpose();
  Eigen::JacobiSVD<Eigen::Matrix3d> svd(covariance, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Matrix3d reflection_fix = Eigen::Matrix3d::Identity();
  reflection_fix(2, 2) = (svd.matrixV() * svd.matrixU().transpose()).determinant() < 0 ? -1 : 1;
  return svd.matrixV() * reflection_fix * svd.matrixU().transpose();
}

RigidPlacement::RigidPlacement(const std::vector<Vec3>& source, const std::vector<Vec3>& target,
                               const std::vector<bool>& used, const std::vector<int>& pins)
    : source_(source), used_(used), pins_(pins) {
  if (pins.empty()) {
    free_motion_ = FreeMotion::rigid;
  } else {
    const double size = bounding_diagonal(source, used);
    const Eigen::Vector3d spread =
        pin_scatter(source, pins).eigenvalues().cwiseSqrt();  // ascending
    const double tolerance = 1e-6 * size;
    if (spread[2] <= tolerance)
      free_motion_ = FreeMotion::point_rotation;
    else if (spread[1] <= tolerance)
      free_motion_ = FreeMotion::axis_rotation;
    else
      free_motion_ = FreeMotion::none;
  }
  source_center_ = masked_centroid(source, used);
  target_center_ = masked_centroid(target, used);
  rotation_ =
      Eigen::Quaterniond(best_fit_rotation(source, source_center_, target, target_center_, used));
}

std::vector<Vec3> RigidPlacement::rigid_interpolation(double t) const {
  const Eigen::Matrix3d rotation =
      Eigen::Quaterniond::Identity().slerp(t, rotation_).toRotationMatrix();
  const Vec3 center = (1 - t) * source_center_ + t * target_center_;
  std::vector<Vec3> y(source_.size());
  for (size_t v = 0; v < y.size(); ++v) y[v] = rotation * (source_[v] - source_center_) + center;
  return y;
}

void RigidPlacement::place(double t, std::vector<Vec3>& x) const {
  if (free_motion_ == FreeMotion::none) return;
  const std::vector<Vec3> y = rigid_interpolation(t);
  Eigen::Matrix3d rotation;
  Vec3 x_center, y_center;
  if (free_motion_ == FreeMotion::rigid) {
    x_center = masked_centroid(x, used_);
    y_center = masked_centroid(y, used_);
    rotation = best_fit_rotation(x, x_center, y, y_center, used_);
  } else if (free_motion_ == FreeMotion::point_rotation) {
    x_center = y_center = centroid_of(x, pins_);
    rotation = best_fit_rotation(x, x_center, y, y_center, used_);
  } else {
    // The angle about the pins' line that best fits the projections of x
    // onto y in the plane perpendicular to it.
    x_center = y_center = centroid_of(x, pins_);
    const Vec3 axis = pin_scatter(x, pins_).eigenvectors().col(2).normalized();
    double along = 0, across = 0;
    for (size_t v = 0; v < x.size(); ++v) {
      if (!used_[v]) continue;
      Vec3 a = x[v] - x_center, b = y[v] - y_center;
      a -= axis.dot(a) * axis;
      b -= axis.dot(b) * axis;
      along += a.dot(b);
      across += axis.dot(a.cross(b));
    }
    rotation = Eigen::AngleAxisd(std::atan2(across, along), axis).toRotationMatrix();
  }
  for (size_t v = 0; v < x.size(); ++v)
    if (used_[v]) x[v] = rotation * (x[v] - x_center) + y_center;
}

PinPaths::PinPaths(const std::vector<Vec3>& source, const std::vector<Vec3>& target,
                   const std::vector<std::vector<int>>& rigid_groups,
                   const std::vector<std::string>& group_names)
    : source_(source) {
  const double size = bounding_diagonal(source, std::vector<bool>(source.size(), true));
  for (size_t g = 0; g < rigid_groups.size(); ++g) {
    const std::vector<int>& vertices = rigid_groups[g];
    const std::string name =
        g < group_names.size() ? group_names[g] : "rigid pin group " + std::to_string(g + 1);
    if (vertices.size() < 3 ||
        pin_scatter(source, vertices).eigenvalues()[1] <= 1e-12 * size * size)
      throw InputError(name +
                       ": a rigid pin group moves as one body (expected at least three vertices "
                       "not on one line)");
    Group group;
    group.vertices = vertices;
    group.source_center = centroid_of(source, vertices);
    group.target_center = centroid_of(target, vertices);
    std::vector<bool> mask(source.size(), false);
    for (int v : vertices) mask[v] = true;
    group.rotation = Eigen::Quaterniond(
        best_fit_rotation(source, group.source_center, target, group.target_center, mask));
    groups_.push_back(std::move(group));
  }
}

void PinPaths::place(double t, std::vector<Vec3>& x) const {
  for (const Group& group : groups_) {
    const Eigen::Matrix3d rotation =
        Eigen::Quaterniond::Identity().slerp(t, group.rotation).toRotationMatrix();
    const Vec3 center = (1 - t) * group.source_center + t * group.target_center;
    for (int v : group.vertices) x[v] = rotation * (source_[v] - group.source_center) + center;
  }
}

}  // namespace shellmorph
