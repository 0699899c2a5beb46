// Small text inputs (pin lists, handle files): reading one whole, and showing
// a piece of it in a message.
#pragma once

#include <string>

namespace shellmorph {

//! The bytes of the file at `path`.
//! \throw InputError "PATH: cannot open (REASON)" or "PATH: cannot read (REASON)"
std::string read_text_file(const std::string& path);

//! A token as the user should see it in a message: printable ASCII with
//! other bytes as \xNN, and at most 40 characters (then "...") even when the
//! input is a megabyte of garbage.
std::string printable(const std::string& token);

}  // namespace shellmorph
