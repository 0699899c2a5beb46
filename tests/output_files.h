// Test helpers for written outputs: reading them, the JSON of a .glb, and
// running the shellmorph executable.
#pragma once

#include <string>
#include <vector>

namespace shellmorph {

//! The bytes of the file at `path` ("" if it cannot be read).
std::string file_bytes(const std::string& path);

//! The JSON chunk of .glb `bytes`, without its padding spaces.
std::string glb_json(const std::string& bytes);

//! A .gltf text as the writer produces it without the buffer's data URI
//! member: what the JSON chunk of the matching .glb must be. "" if the text
//! has no such member.
std::string without_buffer_uri(std::string gltf);

//! What a run of the shellmorph executable did.
struct CommandRun {
  int exit_code = -1;  //!< -1 if it did not exit normally
  std::string out;     //!< its standard output
  std::string err;     //!< its standard error
};

//! Runs SHELLMORPH_BINARY with `arguments` (each quoted for the shell), stdin
//! closed, OPENBLAS_NUM_THREADS=1.
CommandRun run_shellmorph(const std::vector<std::string>& arguments);

}  // namespace shellmorph
