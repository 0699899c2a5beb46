// The vertex layout the writers emit, and how its normals follow the motion.
#pragma once

#include <Eigen/Core>
#include <vector>

#include "mesh.h"

namespace shellmorph {

//! The file's own vertex layout, or for OBJ files whose corners carry
//! different `vt`/`vn` one vertex per distinct (v, vt, vn) (SourceAsset).
struct OutputLayout {
  std::vector<int> file_vertex;     //!< output vertex -> file vertex
  std::vector<int> welded_vertex;   //!< output vertex -> vertex of MeshFile::mesh
  std::vector<Triangle> triangles;  //!< output vertex numbers, one per file triangle

  int vertex_count() const { return static_cast<int>(file_vertex.size()); }
};

//! \pre `file` is consistent (as MeshFile documents).
OutputLayout output_layout(const MeshFile& file);

//! The positions of one frame (one per welded vertex) in the output layout.
std::vector<Vec3> output_positions(const OutputLayout& layout, const std::vector<Vec3>& welded);

//! Normals, and the xyz of tangents when the source has TANGENT, of one frame.
struct Shading {
  std::vector<Vec3> normals;   //!< one per output vertex
  std::vector<Vec3> tangents;  //!< one per output vertex, or empty
};

//! How shading follows the motion. Each frame gets area-weighted vertex
//! normals in the output layout, so vertices split at hard edges keep their
//! own face's normal. Where the source has its own NORMAL (and TANGENT), those
//! are carried along by each vertex's local rotation instead: the rotation
//! that best maps its edges to the frame's (and its computed normal to the
//! frame's computed normal), found by polar decomposition. Authored normals
//! survive, a rigid motion turns them exactly, and frame 0 is the source
//! exactly. A vertex that no triangle gives a normal to gets +Z in the base and
//! keeps its base normal in every frame.
class ShadingModel {
 public:
  ShadingModel(const MeshFile& source, const OutputLayout& layout);

  const Shading& base() const { return base_; }
  Shading frame(const std::vector<Vec3>& output_positions) const;

 private:
  //! The rotation of each output vertex's neighbourhood from the source.
  std::vector<Eigen::Matrix3d> local_rotations(const std::vector<Vec3>& positions,
                                               const std::vector<Vec3>& normals) const;

  std::vector<Triangle> triangles_;
  std::vector<std::vector<int>> neighbours_;  //!< per output vertex, in its triangles
  std::vector<Vec3> base_positions_;          //!< the source in the output layout
  std::vector<Vec3> computed_base_;           //!< area-weighted normals of the source
  bool source_normals_ = false;               //!< base_.normals are the source's own
  Shading base_;
};

}  // namespace shellmorph
