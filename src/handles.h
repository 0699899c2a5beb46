// Handle files for deformation (DESIGN.md §3): one handle a line,
// `INDEX X Y Z`, a 0-based file vertex index and the position the vertex is
// dragged to; numbers separated by whitespace and/or commas, `#` comments to
// the end of the line, blank lines ignored. Example:
//
//   # fingertip, pulled up
//   412  0.10 2.35 -0.02
//   413  0.12 2.31 -0.01
#pragma once

#include "mesh.h"

#include <string>
#include <vector>

namespace shellmorph {

struct Handle {
  int vertex;     //!< file vertex index (welded, after load_handles)
  Vec3 position;  //!< where it is held
};

//! Parses the text of a handle file; `name` is used in messages (`name:line:`).
//! Accepts arbitrary bytes: anything unexpected is an error, never a crash.
//! \return the handles sorted by vertex, at least one.
//! \throw InputError "NAME:LINE: expected INDEX X Y Z (got 3 fields)",
//!        "NAME:LINE: 'abc' is not a vertex index (expected an integer from 0)",
//!        "NAME:LINE: vertex 9 out of range (mesh has 8 vertices)",
//!        "NAME:LINE: 'nan' is not a coordinate (expected a finite number)",
//!        "NAME:LINE: vertex 3 is given twice (first on line 2)", or
//!        "NAME: no handles (expected at least one line INDEX X Y Z)".
std::vector<Handle> parse_handle_list(const std::string& text, const std::string& name,
                                      int vertex_count);

//! Reads and parses the handle file at `path`.
//! \throw InputError "PATH: cannot open (...)" and the errors of parse_handle_list.
std::vector<Handle> read_handle_list(const std::string& path, int vertex_count);

}  // namespace shellmorph
