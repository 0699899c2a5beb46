// Loading what a command works on: keyframes read, validated and checked
// against each other; pin lists mapped onto the welded mesh.
#pragma once

#include "mesh.h"

#include <string>
#include <vector>

namespace shellmorph {

//! Reads and validates a mesh; if `reference` is given, also checks that
//! the mesh has the reference's connectivity.
//! \throw InputError, TopologyError naming the file and element
MeshFile load_keyframe(const std::string& path, const MeshFile* reference = nullptr);

//! Reads pin lists (file vertex numbers of `mesh`'s file) and returns the
//! sorted, unique welded vertex numbers they name.
//! \throw InputError naming the pin file and line
std::vector<int> load_pins(const std::vector<std::string>& paths, const MeshFile& mesh);

}  // namespace shellmorph
