// Writing an output file so that readers only ever see the old file or the
// complete new one, never a half-written mixture.
#pragma once

#include <functional>
#include <ostream>
#include <string>

namespace shellmorph {

//! Writes `path` through `write_contents`, atomically.
//!
//! The contents go to a temporary file next to `path` ("PATH.tmp-XXXXXX"),
//! which is flushed, fsync'ed and then renamed over `path`. A file that
//! already exists at `path` keeps its permission bits; a new file gets
//! 0666 & ~umask, like one created by open(2). If `path` is a symbolic link,
//! the link itself is replaced, not the file it points to.
//!
//! \throw OutputError "PATH: cannot write (REASON)" if anything fails (missing
//!        or read-only directory, disk full, the stream put into a failed
//!        state by `write_contents`, rename refused). Then the temporary is
//!        removed and an existing `path` is untouched.
//! Any exception thrown by `write_contents` itself propagates unchanged, after
//! the same clean-up.
void write_file_atomically(const std::string& path,
                           const std::function<void(std::ostream&)>& write_contents);

}  // namespace shellmorph
