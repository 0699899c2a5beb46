// Writing every frame of an interpolation as its own mesh file, for
// renderers and tools that do not read morph targets.
#pragma once

#include <string>
#include <vector>

#include "mesh.h"

namespace shellmorph {

enum class FrameFormat { kObj, kPly };

//! "obj" or "ply" (case-insensitive) -> the format.
//! \throw UsageError "--frames-format: ..." for anything else.
FrameFormat parse_frame_format(const std::string& text);

//! The file frame `frame` goes to: DIR/frame_0000.obj, DIR/frame_0001.obj, ...
std::string frame_path(const std::string& dir, int frame, FrameFormat format);

//! Writes frames[k] to frame_path(dir, k, format) for every k, each file
//! atomically (write_file_atomically); `dir` is created if it is missing.
//! Vertices are in the source FILE's layout and order (`file_positions`,
//! so a pin list or a vertex number means the same vertex as in the input),
//! faces are the file's triangles. Numbers are written in their shortest form
//! that reads back as the same double; same frames, same bytes.
//! - OBJ: `v` per file vertex; `vn` (the frame's normals, ShadingModel) and,
//!   when the source has TEXCOORD_0, `vt` per output vertex (output_layout.h),
//!   with v flipped back to OBJ's bottom-left origin; `f v/vt/vn` (or
//!   `v//vn`) per triangle, so seams and hard edges survive.
//! - PLY: ASCII, `x y z` doubles per file vertex and the triangles; nothing
//!   else (PLY has no per-corner attributes).
//! \param frames frames[k][v]: position of WELDED vertex v of `source.mesh`.
//! \return the paths written, in frame order.
//! \throw OutputError naming the file if `dir` cannot be created or a file
//!        cannot be written, or if a frame has the wrong vertex count or a
//!        non-finite coordinate (checked before anything is written).
std::vector<std::string> write_frame_meshes(const std::string& dir, const MeshFile& source,
                                            const std::vector<std::vector<Vec3>>& frames,
                                            FrameFormat format);

//! "obj", "ply", "off", "gltf" or "glb" from the extension of `path`
//! (case-insensitive). \throw UsageError "PATH: unknown output format ..."
std::string mesh_format_of(const std::string& path);

//! Writes one mesh, `positions` (welded vertices of `source.mesh`), in the
//! format of `path`'s extension, atomically: OBJ and PLY as
//! write_frame_meshes writes a frame, OFF (ASCII, the file's vertices and
//! triangles), or glTF/GLB as write_gltf_mesh. `comment` goes into the
//! header (after "shellmorph VERSION ") of OBJ and PLY.
//! \throw UsageError for another extension; OutputError as write_frame_meshes
void write_mesh_file(const std::string& path, const MeshFile& source,
                     const std::vector<Vec3>& positions, const std::string& comment);

}  // namespace shellmorph
