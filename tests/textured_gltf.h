// Test helper: a textured glTF keyframe, written by tinygltf, with everything
// an artist's asset carries (split vertices, normals, tangents, two UV sets,
// vertex colors, a textured material with an extension, a node path).
#pragma once

#include <string>

namespace shellmorph {

struct TexturedBoxOptions {
  bool binary = false;          //!< .glb instead of .gltf (follows the name, too)
  bool external_image = false;  //!< the PNG as a file beside the glTF, not in a buffer view
  bool matrix = false;          //!< the mesh node placed by a matrix instead of TRS
  double stretch = 1.0;         //!< x scale of the positions, for a target keyframe
  bool joints = false;          //!< add JOINTS_0 and WEIGHTS_0 (which the output drops)
  int extra_meshes = 0;         //!< more meshes after mesh 0 "box", named "box1", ...
  int extra_primitives = 0;     //!< more TRIANGLES primitives in mesh 0
};

//! The unit box [0, 1]³ as six faces of four vertices each (24 vertices, 12
//! triangles, counter-clockwise from outside), with per-face NORMAL and
//! TANGENT, TEXCOORD_0, TEXCOORD_1, COLOR_0 (normalized unsigned bytes), the
//! material "painted" (base color and normal textures of one 1x2 PNG, the
//! first with KHR_texture_transform), one sampler, and nodes "root"
//! (translation) -> "box" (rotation and scale, or a matrix) drawing mesh 0.
//! Written into temp_dir() as `name`; returns its path.
std::string write_textured_box(const std::string& name, const TexturedBoxOptions& options = {});

//! The PNG the box's textures use.
std::string textured_box_png();

}  // namespace shellmorph
