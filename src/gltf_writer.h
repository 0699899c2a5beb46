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
  //! The number, in the whole animation, of frames.front(): target names
  //! count from it. A part that starts later (first_frame > 0, see
  //! write_gltf_animation_parts) has frames.front() as its base mesh instead
  //! of the source, and its animation starts at time 0.
  int first_frame = 0;
};

//! Writes `frames` as one mesh with one morph target per frame after the
//! first, and one animation that shows each frame in turn.
//!
//! The format follows the extension of `path`: ".glb" is binary glTF, ".gltf"
//! is JSON with the buffer embedded as a base64 data URI, so that either way
//! the output is one file, written atomically (write_file_atomically).
//! Same inputs give the same bytes, and both formats hold the same JSON text
//! (indented by 2): the .glb's JSON chunk is the .gltf file without the
//! buffer's "uri" member, followed by spaces up to a multiple of 4 bytes.
//! No NaN or infinity is ever written; every number reads back as the float
//! or double that was meant.
//!
//! Layout: one scene, one mesh, one triangle primitive whose base is the
//! source in its output vertex layout (output_layout.h: the file's own, or
//! split at OBJ corners with different vt/vn), so vertices split at seams and
//! hard edges stay split. The base keeps the source's NORMAL, TANGENT,
//! TEXCOORD_n and COLOR_n and its material with every texture, sampler and
//! image (images embedded in the buffer); without source normals it gets
//! area-weighted vertex normals (ShadingModel). A glTF source's node path
//! (names, matrix or TRS, extras) places the mesh; otherwise one node named
//! after the file. Target k-1 holds the POSITION, NORMAL (and, with source
//! tangents, TANGENT) deltas of frame k (k = 1..N-1) from the base; a delta
//! component is exactly 0 where the float coordinates agree, and a target
//! accessor is sparse whenever its indices and non-zero values take fewer
//! bytes than the dense array (all-zero: no data at all, which glTF reads as
//! zeros). `mesh.extras.targetNames` names the targets "frame_0001", ... (by
//! first_frame + k). The animation "interpolation" drives the mesh node's
//! weights with a LINEAR sampler: at time k / fps the weights are zero except
//! for target k-1, which is one.
//!
//! \param frames frames[k][v]: position of WELDED vertex v (of `source.mesh`)
//!        in frame k; frames.front() is the source (or, with first_frame > 0,
//!        the part's first frame), frames.back() the last frame.
//! \pre `source` is consistent: `welded_index` maps every file vertex to a
//!      vertex of `source.mesh`, `file_triangles` index `file_positions`,
//!      `source.asset` (if any) matches them.
//! \throw OutputError if `path` has another extension; if there are fewer than
//!        2 or more than kMaxMorphTargets + 1 frames; if a frame has the wrong
//!        vertex count or a non-finite coordinate; if `source` is empty or
//!        inconsistent; if `options.fps` is not positive and finite; or if the
//!        file cannot be written.
void write_gltf_animation(const std::string& path, const MeshFile& source,
                          const std::vector<std::vector<Vec3>>& frames,
                          const GltfAnimationOptions& options);

//! Writes one still mesh: the source's layout, attributes, material and node
//! path as write_gltf_animation writes its base, with `positions` (welded
//! vertices of `source.mesh`) as POSITION and normals made for them; no
//! morph targets, no animation. Same format rules and atomic write.
//! \throw OutputError as write_gltf_animation
void write_gltf_mesh(const std::string& path, const MeshFile& source,
                     const std::vector<Vec3>& positions,
                     const std::string& generator = "shellmorph " SHELLMORPH_VERSION);

//! The file names of an animation split into parts: "DIR/NAME.EXT" becomes
//! "DIR/NAME_part001.EXT", "DIR/NAME_part002.EXT", ...
std::vector<std::string> part_paths(const std::string& path, int parts);

//! Writes an animation of any length as consecutive files of at most
//! `targets_per_part` morph targets each (1..kMaxMorphTargets), named by
//! part_paths. Part p holds frames p·T .. min((p+1)·T, N-1): its base is frame
//! p·T (the source for p = 0), so the last frame of one part is the base of
//! the next, and its animation runs from time 0. Each file is written
//! atomically; a failure part-way leaves the parts written so far.
//! \return the paths written, in order.
//! \throw OutputError as write_gltf_animation, or for `targets_per_part`
//!        out of range.
std::vector<std::string> write_gltf_animation_parts(const std::string& path, const MeshFile& source,
                                                    const std::vector<std::vector<Vec3>>& frames,
                                                    const GltfAnimationOptions& options,
                                                    int targets_per_part);

}  // namespace shellmorph
