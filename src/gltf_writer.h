// Writes an interpolated sequence of frames as a glTF 2.0 morph-target
// animation (DESIGN.md §4).
#pragma once

#include <string>
#include <vector>

#include "mesh.h"

namespace shellmorph {

//! Morph targets per mesh that common viewers support (Filament, Bevy, WebGL2
//! texture-array layers); a file with more would load but not play.
constexpr int kMaxMorphTargets = 256;

struct GltfAnimationOptions {
  //! Playback rate: frame k is shown at time k / fps seconds. Positive, finite.
  double fps = 24.0;
  //! Written as asset.generator.
  std::string generator = "shellmorph " SHELLMORPH_VERSION;
};

//! Writes `frames` as one mesh with one morph target per frame after the
//! first, and one animation that shows each frame in turn.
//!
//! The format follows the extension of `path`: ".glb" is binary glTF, ".gltf"
//! is JSON with the buffer embedded as a base64 data URI, so that either way
//! the output is one file, written atomically (write_file_atomically). Same
//! inputs give the same bytes.
//!
//! Layout: one scene, one node, one mesh, one triangle primitive whose base is
//! the source in its FILE vertex layout (`file_positions`, `file_triangles`),
//! with area-weighted vertex normals computed in that layout, so vertices split
//! at hard edges keep their own normals. Target k-1 holds the POSITION and
//! NORMAL deltas of frame k (k = 1..N-1) from the base; `mesh.extras.
//! targetNames` names them "frame_0001", "frame_0002", ... The animation
//! "interpolation" drives the node's weights with a LINEAR sampler: at time
//! k / fps the weights are zero except for target k-1, which is one.
//! A vertex that no triangle gives a normal to (isolated, or only in
//! degenerate triangles) gets +Z in the base, and the base normal in a frame
//! where its own normal vanishes.
//!
//! \param frames frames[k][v]: position of WELDED vertex v (of `source.mesh`)
//!        in frame k; frames.front() is the source, frames.back() the target.
//! \pre `source` is consistent: `welded_index` maps every file vertex to a
//!      vertex of `source.mesh`, `file_triangles` index `file_positions`.
//! \throw OutputError if `path` has another extension; if there are fewer than
//!        2 or more than kMaxMorphTargets + 1 frames; if a frame has the wrong
//!        vertex count or a non-finite coordinate; if `source` is empty or
//!        inconsistent; if `options.fps` is not positive and finite; or if the
//!        file cannot be written.
void write_gltf_animation(const std::string& path, const MeshFile& source,
                          const std::vector<std::vector<Vec3>>& frames,
                          const GltfAnimationOptions& options);

}  // namespace shellmorph
