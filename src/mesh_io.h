// Reading keyframe meshes (DESIGN.md §1): OBJ, OFF, PLY and STL through
// OpenMesh, glTF and GLB through tinygltf. Every format ends in the same
// MeshFile: the file's own vertices and faces, fan-triangulated, plus a copy
// welded by position for the solver.
#pragma once

#include <string>
#include <vector>

#include "mesh.h"

namespace shellmorph {

//! Reads the mesh file at `path`, chosen by its extension (case-insensitive).
//! Polygons are fan-triangulated in their given order; `source_face` keeps the
//! file face of each triangle (for glTF: the triangle number in the primitive).
//! For glTF/GLB, `selection` chooses the mesh (by name or index) and the
//! primitive; by default the file must have one mesh with one TRIANGLES
//! primitive (other modes are skipped). It is read in the mesh's own space
//! (node transforms are not applied but kept, see below). `selection` is
//! ignored for the other formats.
//! `asset` keeps what the file carries beyond positions and faces, for the
//! output: glTF NORMAL, TANGENT, TEXCOORD_n and COLOR_n (decoded to floats),
//! the mesh name, the node path that places it, the materials, textures,
//! samplers and images (encoded bytes); OBJ `vt` and `vn` per corner, with an
//! output layout that splits a `v` whose corners differ. It lists what it
//! does not keep (skins, other attributes, the source's own morph targets).
//! Vertices at the same position (bit-identical, with -0 == +0) are welded;
//! the welded vertices are numbered in order of first occurrence, so a file
//! without duplicates keeps its numbering exactly.
//! \pre nothing; no global state is read or kept.
//! \throw InputError for an unsupported extension, a file that cannot be opened
//!        or parsed, an index out of range, a face with fewer than three
//!        vertices, an empty mesh, or a non-finite coordinate or attribute
//!        value; for glTF files with several meshes or TRIANGLES primitives
//!        and no selection, or a selection that names none, listing the
//!        file's meshes and primitives. The message starts with `path` and
//!        names the element.
MeshFile read_mesh(const std::string& path, const MeshSelection& selection = {});

//! "warning: PATH: not kept in the output: JOINTS_0, skin 0, ..." for what
//! read_mesh found in the file but the output cannot carry; "" if nothing.
std::string unkept_warning(const MeshFile& file);

//! Builds a MeshFile from polygons in file vertex numbers (the last step of
//! read_mesh, usable for procedural meshes): fan-triangulates and welds.
//! Face numbers in `source_face` are positions in `polygons`.
//! \throw InputError naming `path` if a polygon has fewer than three vertices
//!        or refers to a vertex outside `positions`.
MeshFile make_mesh_file(const std::string& path, std::vector<Vec3> positions,
                        const std::vector<std::vector<int>>& polygons);

//! Same for a triangle mesh: each triangle is its own face.
//! \throw InputError as above.
MeshFile make_mesh_file(const std::string& path, const TriangleMesh& mesh);

}  // namespace shellmorph
