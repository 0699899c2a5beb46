// Contact sheets of an animation: a few evenly spaced frames side by side,
// each drawn by a small z-buffer rasterizer with Lambert shading from one
// fixed orthographic camera that frames the whole animation, so that motion
// between tiles is motion of the mesh, never of the camera.
#pragma once

#include "mesh.h"

#include <cstdint>
#include <string>
#include <vector>

namespace shellmorph {

//! The frames of a glTF morph-target animation, as positions.
struct AnimationFrames {
  std::vector<Triangle> triangles;
  std::vector<std::vector<Vec3>> frames;  //!< in the animation's order of time
  std::vector<double> times;              //!< seconds, one per frame
};

//! Reads a .glb or .gltf written by shellmorph (or any file with one mesh
//! with one triangle primitive): the base POSITION plus each frame's morph
//! target weights, frames in the order of the weights animation's key times.
//! Without an animation, the frames are the base and then each target in turn.
//! Node transforms are not applied.
//! \throw InputError naming `path` and what is missing
AnimationFrames read_animation_frames(const std::string& path);

struct PreviewOptions {
  int frames = 8;               //!< tiles, evenly spaced over the animation
  int width = 1600;             //!< the whole sheet, pixels
  int height = 240;             //!< the whole sheet, pixels
  bool compare_linear = false;  //!< draw the linear blend faintly behind each frame
};

//! An 8-bit RGB picture, rows top to bottom.
struct Image {
  int width = 0, height = 0;
  std::vector<std::uint8_t> rgb;  //!< 3 bytes a pixel
};

//! The background colour of every tile (what a tile without the mesh shows).
constexpr std::uint8_t kPreviewBackground[3] = {250, 250, 250};

//! The indices of `count` frames evenly spaced from the first to the last of
//! `frame_count` (count >= 1; at most frame_count are returned).
std::vector<int> preview_frame_indices(int frame_count, int count);

//! One row of tiles, one per chosen frame, left to right.
//! \pre animation.frames is not empty; options.width >= options.frames
Image render_contact_sheet(const AnimationFrames& animation, const PreviewOptions& options);

//! Writes `image` as PNG (libpng), atomically.
//! \throw OutputError "PATH: cannot write (...)"
void write_png(const std::string& path, const Image& image);

}  // namespace shellmorph
