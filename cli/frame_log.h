// interpolate --log: one JSON object a line per solved frame and a final line
// with totals (the fields are documented in man/shellmorph.1, LOG FORMAT).
#pragma once

#include "animation.h"
#include "shell.h"

#include <cstdio>
#include <string>
#include <vector>

namespace shellmorph::cli {

class FrameLog {
 public:
  //! Opens `path` for writing ("-": standard output) before any work is done.
  //! \throw OutputError "PATH: cannot write (...)"
  explicit FrameLog(const std::string& path);
  ~FrameLog();
  FrameLog(const FrameLog&) = delete;
  FrameLog& operator=(const FrameLog&) = delete;

  //! One "frame" line for frame `report.frame` at `positions`, measured
  //! against `model`'s targets at report.t, with its `folded` wedges
  //! (FoldCounter); flushed at once.
  void write_frame(const FrameReport& report, const SegmentModel& segment,
                   const std::vector<Vec3>& positions, int folded);
  //! The "summary" line: totals over the frames written. Flushed.
  //! \throw OutputError if any write failed
  void write_summary(int frames, double seconds);

 private:
  void write_line(const std::string& line);

  std::string path_;
  std::FILE* file_ = nullptr;
  bool failed_ = false;
  int solved_ = 0, converged_ = 0, iterations_ = 0, factorizations_ = 0, solves_ = 0;
  int continuations_ = 0, damped_restarts_ = 0, subspace_steps_ = 0, quasi_newton_steps_ = 0,
      max_folded_ = 0;
  double solve_seconds_ = 0, max_edge_error_ = 0, max_dihedral_error_ = 0, max_volume_error_ = 0;
};

}  // namespace shellmorph::cli
