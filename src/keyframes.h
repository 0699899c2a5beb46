// Loading what a command works on: keyframes read, validated and checked
// against each other; pin lists mapped onto the welded mesh.
#pragma once

#include "handles.h"
#include "mesh.h"

#include <string>
#include <vector>

namespace shellmorph {

//! Reads and validates a mesh; if `reference` is given, also checks that
//! the mesh has the reference's connectivity. `selection` chooses the mesh of
//! a glTF file with several (read_mesh).
//! \throw InputError, TopologyError naming the file and element
MeshFile load_keyframe(const std::string& path, const MeshFile* reference = nullptr,
                       const MeshSelection& selection = {});

//! What interpolate tells the user, before solving, about keyframes that are
//! usable but not plain closed outward surfaces: open surfaces (no volume
//! term, no bending at boundary edges), inward orientation, several
//! components, vertices on no face, near-duplicate vertices, self-intersecting
//! keyframes, and a closed component whose volume changes sign between the
//! keyframes. One line per finding, each starting "warning: " or "note: " and
//! naming the file; no line twice.
//! \param volume_requested the user chose a volume stiffness > 0 (an open
//!        surface is then a warning, not a note)
//! \param threads above 1: the two keyframes are inspected side by side
//!        (the 100k-vertex tube's pair: 1.95 s one after the other)
//! \pre both keyframes loaded by load_keyframe, `target` against `source`.
std::vector<std::string> keyframe_notes(const MeshFile& source, const MeshFile& target,
                                        bool volume_requested, int threads = 1);

//! Reads pin lists (file vertex numbers of `mesh`'s file) and returns the
//! sorted, unique welded vertex numbers they name.
//! \throw InputError naming the pin file and line
std::vector<int> load_pins(const std::vector<std::string>& paths, const MeshFile& mesh);

//! Reads a handle file (file vertex numbers of `mesh`'s file) and returns its
//! handles on the welded mesh, sorted by vertex; file vertices welded into
//! one must be given the same position.
//! \throw InputError naming the handle file and line, or the two file
//!        vertices that disagree
std::vector<Handle> load_handles(const std::string& path, const MeshFile& mesh);

}  // namespace shellmorph
