#include "arap_interpolation.h"

#include <Eigen/Eigenvalues>

#include <array>

namespace shellmorph {
namespace {

//! How strongly interpolate() holds a free vertex where `x` has it, against
//! a weight of 1 per triangle edge: enough to fix the translation of a
//! component without fixed vertices, too little to move any other.
constexpr double kHold = 1e-8;

//! The columns e1, e2 and the unit normal of triangle t of `mesh`.
Eigen::Matrix3d triangle_frame(const TriangleMesh& mesh, const Triangle& t) {
  const Vec3 e1 = mesh.positions[t[1]] - mesh.positions[t[0]];
  const Vec3 e2 = mesh.positions[t[2]] - mesh.positions[t[0]];
  Eigen::Matrix3d frame;
  frame << e1, e2, e1.cross(e2).normalized();
  return frame;
}

}  // namespace

ArapInterpolation::ArapInterpolation(const TriangleMesh& source, const TriangleMesh& target,
                                     const std::vector<bool>& fixed)
    : source_(source), unknown_(source.positions.size(), -1) {
  int unknowns = 0;
  for (size_t v = 0; v < unknown_.size(); ++v)
    if (!fixed.at(v)) unknown_[v] = unknowns++;
  maps_.reserve(source.triangles.size());
  for (const Triangle& t : source.triangles) {
    // The map takes the source triangle's edges and normal to the target's.
    const Eigen::Matrix3d map = triangle_frame(target, t) * triangle_frame(source, t).inverse();
    // Polar decomposition map = R S: S = sqrt(map^T map), with the smallest
    // principal stretch negative where the map reflects, so that R turns.
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eigen;
    eigen.computeDirect(map.transpose() * map);  // eigenvalues ascending
    Eigen::Vector3d root = eigen.eigenvalues().cwiseMax(0.0).cwiseSqrt();
    if (map.determinant() < 0) root[0] = -root[0];
    const Eigen::Matrix3d& v = eigen.eigenvectors();
    const Eigen::Matrix3d stretch = v * root.asDiagonal() * v.transpose();
    const Eigen::Matrix3d rotation = map * v * root.cwiseInverse().asDiagonal() * v.transpose();
    maps_.push_back({Eigen::Quaterniond(rotation).normalized(), stretch});
  }
  // Each triangle edge (a, b) asks x_b - x_a = its blended map times
  // p_b - p_a; the normal equations' matrix is the edges' graph Laplacian
  // over the free vertices, the same at every t.
  std::vector<Eigen::Triplet<double>> entries;
  for (int u = 0; u < unknowns; ++u) entries.emplace_back(u, u, kHold);
  for (const Triangle& t : source.triangles)
    for (int s = 0; s < 3; ++s) {
      const int a = unknown_[t[s]], b = unknown_[t[(s + 1) % 3]];
      if (a >= 0) entries.emplace_back(a, a, 1.0);
      if (b >= 0) entries.emplace_back(b, b, 1.0);
      if (a >= 0 && b >= 0) {
        entries.emplace_back(a, b, -1.0);
        entries.emplace_back(b, a, -1.0);
      }
    }
  Eigen::SparseMatrix<double> laplacian(unknowns, unknowns);
  laplacian.setFromTriplets(entries.begin(), entries.end());
  factor_.compute(laplacian);
  factored_ = unknowns > 0 && factor_.info() == Eigen::Success;
}

bool ArapInterpolation::interpolate(double t, std::vector<Vec3>& x) const {
  if (!factored_ || x.size() != unknown_.size()) return false;
  Eigen::MatrixXd rhs = Eigen::MatrixXd::Zero(factor_.rows(), 3);
  for (size_t v = 0; v < x.size(); ++v)
    if (unknown_[v] >= 0) rhs.row(unknown_[v]) = kHold * x[v].transpose();
  const Eigen::Quaterniond identity = Eigen::Quaterniond::Identity();
  for (size_t f = 0; f < source_.triangles.size(); ++f) {
    const Triangle& tri = source_.triangles[f];
    const TriangleMap& map = maps_[f];
    const Eigen::Matrix3d blended = identity.slerp(t, map.rotation).toRotationMatrix() *
                                    ((1 - t) * Eigen::Matrix3d::Identity() + t * map.stretch);
    for (int s = 0; s < 3; ++s) {
      const int i = tri[s], j = tri[(s + 1) % 3];
      const Vec3 d = blended * (source_.positions[j] - source_.positions[i]);
      const int a = unknown_[i], b = unknown_[j];
      // Rows of x_b - x_a = d, a fixed end moved to the right-hand side.
      if (b >= 0) rhs.row(b) += (d + (a < 0 ? x[i] : Vec3::Zero())).transpose();
      if (a >= 0) rhs.row(a) += (-d + (b < 0 ? x[j] : Vec3::Zero())).transpose();
    }
  }
  const Eigen::MatrixXd solved = factor_.solve(rhs);
  if (factor_.info() != Eigen::Success || !solved.allFinite()) return false;
  for (size_t v = 0; v < x.size(); ++v)
    if (unknown_[v] >= 0) x[v] = solved.row(unknown_[v]).transpose();
  return true;
}

}  // namespace shellmorph
