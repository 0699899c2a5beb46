// The subcommands of the shellmorph executable. Each parses its arguments
// into a settings struct and calls the library; errors propagate as
// shellmorph::Error to main, which maps them to exit codes.
#pragma once

#include "options.h"
#include "shell.h"
#include "solver.h"

#include <string>
#include <vector>

namespace shellmorph::cli {

int run_interpolate(const std::vector<std::string>& args);
int run_energy(const std::vector<std::string>& args);
int run_check(const std::vector<std::string>& args);
int run_compare(const std::vector<std::string>& args);
int run_batch(const std::vector<std::string>& args);
int run_preview(const std::vector<std::string>& args);
int run_deform(const std::vector<std::string>& args);

//! Reads --stretch, --bend, --volume if the current argument is one of them.
//! `volume_given` records whether the user chose nu.
bool read_stiffness(OptionReader& reader, Stiffness& stiffness, bool& volume_given);

//! The help lines of those three options, their texts starting at `column`.
std::string stiffness_help(size_t column);

//! Reads --max-iterations, --solver or --threads if the current argument is
//! one of them. \throw UsageError for a bad value
bool read_solver_option(OptionReader& reader, SolverOptions& solver);

//! Refuses, before any work, an output that would overwrite one of `inputs`
//! or whose directory does not exist; "-" (standard output) only if it is
//! not a terminal.
//! \throw UsageError, OutputError
void check_output_path(const std::string& output, const std::vector<std::string>& inputs);

}  // namespace shellmorph::cli
