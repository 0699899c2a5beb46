#include "gltf_validator.h"

#include <sys/wait.h>

#include <array>
#include <cstdio>
#include <string>

namespace shellmorph {
namespace {

//! The project directory: SHELLMORPH_SAMPLES_DIR is "<project>/samples".
std::string project_dir() {
  const std::string samples = SHELLMORPH_SAMPLES_DIR;
  const std::string::size_type slash = samples.rfind('/');
  return slash == std::string::npos ? "." : samples.substr(0, slash);
}

//! Quotes `text` for /bin/sh.
std::string shell_quoted(const std::string& text) {
  std::string quoted = "'";
  for (const char c : text) {
    if (c == '\'') {
      quoted += "'\\''";
    } else {
      quoted += c;
    }
  }
  return quoted + "'";
}

}  // namespace

::testing::AssertionResult passes_gltf_validator(const std::string& path) {
  const std::string command = "node " + shell_quoted(project_dir() + "/tests/validate_gltf.js") +
                              " " + shell_quoted(path) + " 2>&1";
  FILE* pipe = ::popen(command.c_str(), "r");
  if (pipe == nullptr) {
    return ::testing::AssertionFailure() << "cannot run: " << command;
  }
  std::string output;
  std::array<char, 4096> chunk;
  size_t read = 0;
  while ((read = std::fread(chunk.data(), 1, chunk.size(), pipe)) > 0) {
    output.append(chunk.data(), read);
  }
  const int status = ::pclose(pipe);

  if (status != -1 && WIFEXITED(status) && WEXITSTATUS(status) == 0) {
    return ::testing::AssertionSuccess() << output;
  }
  const int code = (status != -1 && WIFEXITED(status)) ? WEXITSTATUS(status) : -1;
  auto failure = ::testing::AssertionFailure() << "glTF-Validator rejected " << path << " ("
                                               << command << " exited with " << code << "):\n"
                                               << output;
  if (code == 127) failure << "(is node installed and on PATH?)\n";
  return failure;
}

}  // namespace shellmorph
