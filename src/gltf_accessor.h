// Reading glTF accessors into plain numbers: every component type, strided
// and matrix layouts, normalized integers and sparse substitution, each read
// checked against its buffer. Shared by the mesh reader and `compare`.
#pragma once

#include <tiny_gltf.h>

#include <string>
#include <vector>

namespace shellmorph {

//! Components per element of a tinygltf accessor type (SCALAR 1 ... MAT4 16),
//! or 0 for an unknown type.
int component_count(int type);

//! The accessor's type as glTF spells it ("SCALAR", "VEC3", ...).
std::string type_name(int type);

//! The elements of accessor `index`, component_count(type) numbers each, in
//! order. Integers keep their values, normalized integers are mapped to
//! [0, 1] or [-1, 1] as glTF 2.0 §3.11 says; an accessor without a buffer view
//! starts as zeros; sparse substitutions are applied.
//! \throw InputError "WHERE: accessor N (ROLE) ..." for an index out of
//!        range, an unknown type or component type, or data outside its buffer.
std::vector<double> decode_accessor(const tinygltf::Model& model, int index,
                                    const std::string& where, const std::string& role = "");

}  // namespace shellmorph
