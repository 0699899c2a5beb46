// The exception hierarchy of shellmorph. Errors are thrown where the problem
// is found and caught once, in the command-line front end, which maps each
// kind to an exit code (DESIGN.md §5).
#pragma once

#include <stdexcept>
#include <string>

namespace shellmorph {

//! Base of every shellmorph error; what() is the whole message without the
//! leading "error: ".
class Error : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
  //! Process exit code for this kind of error.
  virtual int exit_code() const noexcept = 0;
};

//! Bad command line: unknown option, missing or malformed value. Exit 1.
class UsageError : public Error {
 public:
  using Error::Error;
  int exit_code() const noexcept override { return 1; }
};

//! Bad input file: unreadable, malformed, non-finite, out of range. Exit 2.
class InputError : public Error {
 public:
  using Error::Error;
  int exit_code() const noexcept override { return 2; }
};

//! Input that parses but whose mesh cannot be used: non-manifold, degenerate,
//! keyframes whose connectivity differs. Exit 2.
class TopologyError : public InputError {
 public:
  using InputError::InputError;
};

//! The solver could not produce a usable frame. Exit 3.
class SolverError : public Error {
 public:
  using Error::Error;
  int exit_code() const noexcept override { return 3; }
};

//! The output cannot be written. Exit 4.
class OutputError : public Error {
 public:
  using Error::Error;
  int exit_code() const noexcept override { return 4; }
};

}  // namespace shellmorph
