// Standard input and output as files: the mesh readers and the glTF writer
// work on paths (OpenMesh and tinygltf choose the format by extension), so a
// pipe is spooled through a temporary file of the right extension.
#pragma once

#include <memory>
#include <string>

#include "signal_cleanup.h"

namespace shellmorph {

//! The formats a keyframe can be read in from standard input: "obj", "off",
//! "ply", "stl", "glb" (a .gltf file may name other files, so it cannot be).
bool is_stdin_format(const std::string& format);

//! A temporary file, "$TMPDIR/shellmorph-XXXXXX.EXT", removed when the object
//! goes out of scope, or by a signal that ends the process (RemovedOnSignal).
class TemporaryFile {
 public:
  //! \throw OutputError if the file cannot be created
  explicit TemporaryFile(const std::string& extension);
  ~TemporaryFile();
  TemporaryFile(const TemporaryFile&) = delete;
  TemporaryFile& operator=(const TemporaryFile&) = delete;

  const std::string& path() const { return path_; }

 private:
  std::string path_;
  std::unique_ptr<RemovedOnSignal> on_signal_;
};

//! Copies all of standard input into a new temporary file with extension
//! `format` (see is_stdin_format).
//! \throw InputError "-: ..." if standard input cannot be read or is empty
//!        (a terminal counts as a mistake: there is nothing to read).
void spool_stdin(const TemporaryFile& file);

//! Copies the file at `path` to standard output, byte for byte, and flushes.
//! \throw OutputError "-: cannot write (...)" (a closed pipe, a full disk)
void copy_to_stdout(const std::string& path);

//! `message` with every occurrence of `path` replaced by "-", so that errors
//! about a spooled input name what the user gave.
std::string name_as_stdin(std::string message, const std::string& path);

}  // namespace shellmorph
