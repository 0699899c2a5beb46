// The vertex layout the writers emit, and how its normals follow the motion.
#pragma once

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
//! are carried along by the rotation that takes the computed source normal to
//! the computed frame normal: authored normals survive, and frame 0 is the
//! source exactly. A vertex that no triangle gives a normal to gets +Z in the
//! base and keeps its base normal in every frame.
class ShadingModel {
 public:
  ShadingModel(const MeshFile& source, const OutputLayout& layout);

  const Shading& base() const { return base_; }
  Shading frame(const std::vector<Vec3>& output_positions) const;

 private:
  std::vector<Triangle> triangles_;
  std::vector<Vec3> computed_base_;  //!< area-weighted normals of the source
  bool source_normals_ = false;      //!< base_.normals are the source's own
  Shading base_;
};

}  // namespace shellmorph
