// Checks that a keyframe can be used by the solver (DESIGN.md §1): finite,
// non-degenerate, an oriented manifold surface, and the same connectivity in
// both keyframes. Messages use the file's own numbers: face numbers from
// MeshFile::source_face and file vertex numbers (a welded vertex is named by
// its first file vertex), all counted from 0 as in pin lists.
#pragma once

#include "mesh.h"

namespace shellmorph {

//! \throw InputError "FILE: vertex 17 has a non-finite coordinate (nan, 0, 1)
//!        (expected finite numbers)" for the first such file vertex.
void check_finite(const MeshFile& file);

//! Checks, in this order: the mesh is not empty; every coordinate is finite;
//! every triangle refers to existing vertices, has three distinct vertices
//! after welding and an area above 1e-12 × (bounding-box diagonal)²; no edge
//! is shared by more than two triangles; triangles sharing an edge use it in
//! opposite directions; the triangles around each vertex form a single fan.
//! Runs in O(n log n) for n triangles.
//! \pre `file` as made by read_mesh or make_mesh_file (sizes consistent).
//! \throw InputError for a non-finite coordinate or an index out of range.
//! \throw TopologyError for every other problem, naming the file and element.
void validate_mesh(const MeshFile& file);

//! Checks that `target` is `source` in another pose: the same number of
//! welded vertices and the same welded triangles in the same order.
//! \throw TopologyError naming the target file, and the first differing face
//!        with both index triples.
void check_same_connectivity(const MeshFile& source, const MeshFile& target);

}  // namespace shellmorph
