#include "output_layout.h"

#include <Eigen/SVD>
#include <algorithm>
#include <cmath>
#include <numeric>

#include "source_asset.h"

namespace shellmorph {
namespace {

//! Area-weighted vertex normals: each triangle adds its unnormalized cross
//! product (twice its area times its unit normal) to its three corners. Where
//! the sum vanishes or overflows, `fallback[v]` is used.
std::vector<Vec3> vertex_normals(const std::vector<Vec3>& positions,
                                 const std::vector<Triangle>& triangles,
                                 const std::vector<Vec3>& fallback) {
  std::vector<Vec3> normals(positions.size(), Vec3::Zero());
  for (const Triangle& t : triangles) {
    const Vec3 area_normal =
        (positions[t[1]] - positions[t[0]]).cross(positions[t[2]] - positions[t[0]]);
    for (const int corner : t) normals[corner] += area_normal;
  }
  for (size_t v = 0; v < normals.size(); ++v) {
    const double length = normals[v].norm();
    normals[v] = (length > 0 && std::isfinite(length)) ? Vec3(normals[v] / length) : fallback[v];
  }
  return normals;
}

//! The first three components of each element of `attribute`.
std::vector<Vec3> xyz_of(const VertexAttribute& attribute) {
  std::vector<Vec3> vectors(attribute.values.size() / attribute.components);
  for (size_t v = 0; v < vectors.size(); ++v) {
    const float* element = attribute.values.data() + v * attribute.components;
    vectors[v] = Vec3(element[0], element[1], element[2]);
  }
  return vectors;
}

const VertexAttribute* find_attribute(const MeshFile& source, const std::string& name,
                                      int components, size_t count) {
  if (!source.asset) return nullptr;
  const auto found = source.asset->attributes.find(name);
  if (found == source.asset->attributes.end()) return nullptr;
  const VertexAttribute& attribute = found->second;
  const bool usable = attribute.components == components &&
                      attribute.values.size() == count * static_cast<size_t>(components);
  return usable ? &attribute : nullptr;
}

}  // namespace

OutputLayout output_layout(const MeshFile& file) {
  OutputLayout layout;
  if (file.asset && !file.asset->file_vertex.empty()) {
    layout.file_vertex = file.asset->file_vertex;
    layout.triangles = file.asset->triangles;
  } else {
    layout.file_vertex.resize(file.file_positions.size());
    std::iota(layout.file_vertex.begin(), layout.file_vertex.end(), 0);
    layout.triangles = file.file_triangles;
  }
  layout.welded_vertex.resize(layout.file_vertex.size());
  for (size_t v = 0; v < layout.file_vertex.size(); ++v) {
    layout.welded_vertex[v] = file.welded_index[layout.file_vertex[v]];
  }
  return layout;
}

std::vector<Vec3> output_positions(const OutputLayout& layout, const std::vector<Vec3>& welded) {
  std::vector<Vec3> positions(layout.welded_vertex.size());
  for (size_t v = 0; v < positions.size(); ++v) positions[v] = welded[layout.welded_vertex[v]];
  return positions;
}

ShadingModel::ShadingModel(const MeshFile& source, const OutputLayout& layout)
    : triangles_(layout.triangles) {
  const size_t count = layout.file_vertex.size();
  base_positions_.resize(count);
  for (size_t v = 0; v < count; ++v) {
    base_positions_[v] = source.file_positions[layout.file_vertex[v]];
  }
  computed_base_ =
      vertex_normals(base_positions_, triangles_, std::vector<Vec3>(count, Vec3::UnitZ()));
  if (const VertexAttribute* normal = find_attribute(source, "NORMAL", 3, count)) {
    base_.normals = xyz_of(*normal);
    source_normals_ = true;
  } else {
    base_.normals = computed_base_;
  }
  if (const VertexAttribute* tangent = find_attribute(source, "TANGENT", 4, count)) {
    base_.tangents = xyz_of(*tangent);
  }
  if (source_normals_ || !base_.tangents.empty()) {
    neighbours_.resize(count);
    for (const Triangle& t : triangles_) {
      for (int corner = 0; corner < 3; ++corner) {
        for (const int other : {t[(corner + 1) % 3], t[(corner + 2) % 3]}) {
          std::vector<int>& list = neighbours_[t[corner]];
          if (std::find(list.begin(), list.end(), other) == list.end()) list.push_back(other);
        }
      }
    }
  }
}

std::vector<Eigen::Matrix3d> ShadingModel::local_rotations(const std::vector<Vec3>& positions,
                                                           const std::vector<Vec3>& normals) const {
  std::vector<Eigen::Matrix3d> rotations(positions.size(), Eigen::Matrix3d::Identity());
  for (size_t v = 0; v < positions.size(); ++v) {
    if (neighbours_[v].empty()) continue;
    // Kabsch on the one-ring edges, plus the normal (scaled like an edge) so
    // that a flat neighbourhood still determines the rotation.
    Eigen::Matrix3d covariance = Eigen::Matrix3d::Zero();
    double length = 0;
    for (const int n : neighbours_[v]) {
      const Vec3 before = base_positions_[n] - base_positions_[v];
      covariance += (positions[n] - positions[v]) * before.transpose();
      length += before.norm();
    }
    length /= static_cast<double>(neighbours_[v].size());
    covariance += length * length * normals[v] * computed_base_[v].transpose();
    const Eigen::JacobiSVD<Eigen::Matrix3d> svd(covariance,
                                                Eigen::ComputeFullU | Eigen::ComputeFullV);
    Eigen::Matrix3d flip = Eigen::Matrix3d::Identity();
    flip(2, 2) = (svd.matrixU() * svd.matrixV().transpose()).determinant() < 0 ? -1 : 1;
    rotations[v] = svd.matrixU() * flip * svd.matrixV().transpose();
    if (!rotations[v].allFinite()) rotations[v].setIdentity();
  }
  return rotations;
}

Shading ShadingModel::frame(const std::vector<Vec3>& output_positions) const {
  Shading shading;
  const std::vector<Vec3> computed = vertex_normals(output_positions, triangles_, computed_base_);
  if (!source_normals_ && base_.tangents.empty()) {
    shading.normals = computed;
    return shading;
  }
  const std::vector<Eigen::Matrix3d> turn = local_rotations(output_positions, computed);
  shading.normals.resize(computed.size());
  shading.tangents.resize(base_.tangents.size());
  for (size_t v = 0; v < computed.size(); ++v) {
    shading.normals[v] = source_normals_ ? Vec3(turn[v] * base_.normals[v]) : computed[v];
    if (!shading.tangents.empty()) shading.tangents[v] = turn[v] * base_.tangents[v];
  }
  return shading;
}

}  // namespace shellmorph
