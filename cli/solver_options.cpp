// Options and checks shared by the commands that solve (interpolate, deform).

#include "commands.h"
#include "errors.h"

#include <unistd.h>

#include <filesystem>

namespace shellmorph::cli {

namespace {

SolverBackend parse_backend(const std::string& text) {
  if (text == "shellmorph") return SolverBackend::shellmorph;
  if (text == "ceres-cgnr") return SolverBackend::ceres_cgnr;
  if (text == "ceres-cholesky") return SolverBackend::ceres_sparse_normal_cholesky;
  throw UsageError("--solver: unknown solver '" + text +
                   "' (expected shellmorph, ceres-cgnr or ceres-cholesky)");
}

}  // namespace

bool read_solver_option(OptionReader& reader, SolverOptions& solver) {
  std::string text;
  if (reader.value("--max-iterations", text)) {
    solver.max_iterations = parse_integer("--max-iterations", text, 1, 100000);
  } else if (reader.value("--solver", text)) {
    solver.backend = parse_backend(text);
  } else if (reader.value("--threads", text)) {
    solver.threads = parse_integer("--threads", text, 0, 1024);
  } else {
    return false;
  }
  return true;
}

void check_output_path(const std::string& output, const std::vector<std::string>& inputs) {
  namespace fs = std::filesystem;
  if (output == "-") {
    if (isatty(STDOUT_FILENO))
      throw UsageError(
          "-o -: standard output is a terminal (expected a pipe or a file for the GLB)");
    return;
  }
  std::error_code ec;
  for (const std::string& input : inputs)
    if (fs::equivalent(output, input, ec))
      throw UsageError(output + ": output is the input file " + input +
                       " (expected a new file name)");
  const fs::path dir = fs::path(output).parent_path();
  if (!dir.empty() && !fs::is_directory(dir, ec))
    throw OutputError(output + ": cannot write (" +
                      (fs::exists(dir, ec) ? dir.string() + " is not a directory"
                                           : "directory " + dir.string() + " does not exist") +
                      ")");
}

}  // namespace shellmorph::cli
