// Plain data shared by every stage: a welded triangle mesh for the solver and
// the file's own vertex layout for the output. No stage reaches back.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>  // cross products

#include <array>
#include <memory>
#include <string>
#include <vector>

namespace shellmorph {

using Vec3 = Eigen::Vector3d;
using Triangle = std::array<int, 3>;

//! A triangle mesh: positions and counter-clockwise (outward) triangles.
struct TriangleMesh {
  std::vector<Vec3> positions;
  std::vector<Triangle> triangles;

  int vertex_count() const { return static_cast<int>(positions.size()); }
  int triangle_count() const { return static_cast<int>(triangles.size()); }
};

//! What a file carries beyond positions and triangles, kept so that the output
//! can re-emit it (glTF attributes, material, textures, node transform; OBJ
//! texture coordinates and normals per corner). Defined in source_asset.h,
//! which only the readers and writers include.
struct SourceAsset;

//! Which mesh of a file with several to read (glTF/GLB; other formats hold
//! one). The defaults read the only mesh and its only triangle primitive.
struct MeshSelection {
  std::string mesh;    //!< mesh name, or its index; empty: the file's only mesh
  int primitive = -1;  //!< primitive index in that mesh; -1: its only TRIANGLES one
};

//! A mesh as read from a file. The solver works on `mesh`, whose vertices are
//! welded by position; the output keeps the file's own vertex layout, so that
//! vertices split at UV seams or hard edges stay split.
struct MeshFile {
  std::string path;                      //!< as given by the user, for messages
  TriangleMesh mesh;                     //!< welded, triangulated
  std::vector<Vec3> file_positions;      //!< the file's vertices, in file order
  std::vector<Triangle> file_triangles;  //!< triangles in file vertex numbers
  std::vector<int> welded_index;         //!< file vertex -> vertex of `mesh`
  std::vector<int> source_face;          //!< triangle -> face number in the file
  //! Null when the file has nothing beyond positions and faces.
  std::shared_ptr<const SourceAsset> asset;
};

}  // namespace shellmorph
