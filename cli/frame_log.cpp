#include "frame_log.h"

#include "errors.h"
#include "options.h"
#include "quality.h"

#include <algorithm>
#include <cerrno>
#include <cstring>

namespace shellmorph::cli {
namespace {

std::string field(const char* name, double value) {
  return std::string("\"") + name + "\":" + format_number(value);
}

std::string field(const char* name, int value) {
  return std::string("\"") + name + "\":" + std::to_string(value);
}

std::string field(const char* name, bool value) {
  return std::string("\"") + name + "\":" + (value ? "true" : "false");
}

}  // namespace

FrameLog::FrameLog(const std::string& path) : path_(path) {
  file_ = path == "-" ? stdout : std::fopen(path.c_str(), "w");
  if (!file_) throw OutputError(path + ": cannot write (" + std::strerror(errno) + ")");
}

FrameLog::~FrameLog() {
  if (file_ && file_ != stdout) std::fclose(file_);
}

void FrameLog::write_line(const std::string& line) {
  if (std::fputs(line.c_str(), file_) < 0 || std::fputc('\n', file_) < 0 || std::fflush(file_) != 0)
    failed_ = true;
}

void FrameLog::write_frame(const FrameReport& r, const SegmentModel& segment,
                           const std::vector<Vec3>& positions, int folded) {
  const ShellQuantities targets = segment.targets(r.t);
  const EnergyTerms e = shell_energy(segment.model(), targets, positions);
  const FrameQuality q = measure_quality(segment.model(), targets, positions);
  const std::vector<std::string> fields = {"\"type\":\"frame\"",
                                           field("frame", r.frame),
                                           field("segment", r.segment),
                                           field("t", r.t),
                                           field("solves", r.solves),
                                           field("continuations", r.continuations),
                                           field("damped_restarts", r.damped_restarts),
                                           field("iterations", r.solve.iterations),
                                           field("factorizations", r.solve.factorizations),
                                           field("subspace_steps", r.solve.subspace_steps),
                                           field("quasi_newton_steps", r.solve.quasi_newton_steps),
                                           field("stretch", e.stretch),
                                           field("bend", e.bend),
                                           field("volume", e.volume),
                                           field("energy", e.total()),
                                           field("edge_length_error", q.edge_length_error),
                                           field("dihedral_error", q.dihedral_error),
                                           field("volume_error", q.volume_error),
                                           field("folded_edges", folded),
                                           field("seconds", r.seconds),
                                           field("converged", r.solve.converged)};
  std::string line = "{";
  for (size_t i = 0; i < fields.size(); ++i) line += (i ? "," : "") + fields[i];
  write_line(line + "}");
  ++solved_;
  converged_ += r.solve.converged ? 1 : 0;
  iterations_ += r.solve.iterations;
  factorizations_ += r.solve.factorizations;
  subspace_steps_ += r.solve.subspace_steps;
  quasi_newton_steps_ += r.solve.quasi_newton_steps;
  solves_ += r.solves;
  continuations_ += r.continuations;
  damped_restarts_ += r.damped_restarts;
  solve_seconds_ += r.seconds;
  max_edge_error_ = std::max(max_edge_error_, q.edge_length_error);
  max_dihedral_error_ = std::max(max_dihedral_error_, q.dihedral_error);
  max_volume_error_ = std::max(max_volume_error_, q.volume_error);
  max_folded_ = std::max(max_folded_, folded);
}

void FrameLog::write_summary(int frames, double seconds) {
  write_line(
      std::string("{\"type\":\"summary\",") + field("frames", frames) + "," +
      field("solved_frames", solved_) + "," + field("converged_frames", converged_) + "," +
      field("solves", solves_) + "," + field("continuations", continuations_) + "," +
      field("damped_restarts", damped_restarts_) + "," + field("iterations", iterations_) + "," +
      field("factorizations", factorizations_) + "," + field("subspace_steps", subspace_steps_) +
      "," + field("quasi_newton_steps", quasi_newton_steps_) + "," +
      field("max_edge_length_error", max_edge_error_) + "," +
      field("max_dihedral_error", max_dihedral_error_) + "," +
      field("max_volume_error", max_volume_error_) + "," + field("max_folded_edges", max_folded_) +
      "," + field("solve_seconds", solve_seconds_) + "," + field("seconds", seconds) + "," +
      field("converged", converged_ == solved_) + "}");
  if (failed_) throw OutputError(path_ + ": cannot write (" + std::strerror(errno) + ")");
}

}  // namespace shellmorph::cli
