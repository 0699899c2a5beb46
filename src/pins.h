// Pin lists (DESIGN.md §1): text files of 0-based file vertex indices,
// separated by whitespace and/or commas, with `a-b` inclusive ranges and `#`
// comments to the end of the line. Example:
//
//   # left hand
//   12, 15 40-52
//   7
#pragma once

#include <string>
#include <vector>

namespace shellmorph {

//! Parses the text of a pin list; `name` is used in messages (`name:line:`).
//! Accepts arbitrary bytes: anything unexpected is an error, never a crash.
//! \pre vertex_count >= 0 (file vertices of the mesh the pins refer to)
//! \return sorted, unique vertex indices, at least one.
//! \throw InputError "NAME:LINE: 'abc' is not a vertex index (expected an
//!        integer or a range a-b)", "NAME:LINE: '-5' is negative (expected a
//!        vertex index from 0)", "NAME:LINE: vertex 5301 out of range (mesh has
//!        5261 vertices)", "NAME:LINE: range 9-3 is reversed (expected a-b with
//!        a <= b)", or "NAME: no vertex indices (expected at least one)".
std::vector<int> parse_pin_list(const std::string& text, const std::string& name, int vertex_count);

//! Reads and parses the pin list at `path` (the path names it in messages).
//! \throw InputError "PATH: cannot open (No such file or directory)" and the
//!        errors of parse_pin_list.
std::vector<int> read_pin_list(const std::string& path, int vertex_count);

}  // namespace shellmorph
