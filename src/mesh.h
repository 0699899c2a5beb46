// Plain data shared by every stage: a welded triangle mesh for the solver and
// the file's own vertex layout for the output. No stage reaches back.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>  // cross products

#include <array>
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

//! A mesh as read from a file. The solver works on `mesh`, whose vertices are
//! welded by position; the output keeps the file's own vertex layout, so that
//! vertices split at UV seams or hard edges stay split.
struct MeshFile {
  std::string path;                   //!< as given by the user, for messages
  TriangleMesh mesh;                  //!< welded, triangulated
  std::vector<Vec3> file_positions;   //!< the file's vertices, in file order
  std::vector<Triangle> file_triangles;  //!< triangles in file vertex numbers
  std::vector<int> welded_index;      //!< file vertex -> vertex of `mesh`
  std::vector<int> source_face;       //!< triangle -> face number in the file
};

}  // namespace shellmorph
