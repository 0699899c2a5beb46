// What a keyframe file carries beyond positions and triangles (DESIGN.md §1,
// "UVs, normals and materials of the source survive"). mesh_io fills it;
// gltf_writer and frame_export re-emit it; the solver never sees it.
#pragma once

#include <tiny_gltf.h>

#include <map>
#include <string>
#include <vector>

#include "mesh.h"

namespace shellmorph {

//! One per-vertex attribute of the output layout, decoded to floats.
struct VertexAttribute {
  int components = 0;         //!< 2 (TEXCOORD_n), 3 (NORMAL, COLOR_n), 4 (TANGENT, COLOR_n)
  std::vector<float> values;  //!< `components` floats per output vertex
};

struct SourceAsset {
  //! Output vertex -> file vertex, when the output splits the file's vertices
  //! (OBJ corners whose `vt`/`vn` differ); empty when the layouts agree.
  std::vector<int> file_vertex;
  //! Output triangles, one per MeshFile::file_triangles entry; empty when the
  //! layouts agree.
  std::vector<Triangle> triangles;
  //! By glTF attribute name: NORMAL, TANGENT, TEXCOORD_n, COLOR_n.
  std::map<std::string, VertexAttribute> attributes;

  // glTF sources only.
  std::string mesh_name;  //!< the source mesh's name, or empty
  //! Nodes from a scene root down to the node that draws the mesh, names and
  //! transforms only (children, mesh, skin, camera cleared); empty if no node
  //! draws it.
  std::vector<tinygltf::Node> node_path;
  //! The primitive's material in `materials.materials`, or -1.
  int material = -1;
  //! The source's materials, textures, samplers and images (each image with
  //! its encoded bytes in `image`, or only its `uri` when they could not be
  //! read), the extensions those use (extensionsUsed/-Required), and the
  //! source's asset.copyright.
  tinygltf::Model materials;

  //! What the source has that the output does not keep ("JOINTS_0",
  //! "2 morph targets", "skin"), for a warning.
  std::vector<std::string> dropped;
};

}  // namespace shellmorph
