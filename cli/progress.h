// The progress bar of interpolate on a terminal's stderr: one line, redrawn
// in place, erased when done.
#pragma once

#include <chrono>

namespace shellmorph::cli {

class ProgressBar {
 public:
  //! `frames`: in-between frames to solve.
  explicit ProgressBar(int frames);
  //! Frame `done` of `frames` finished; `iterations` so far in all frames.
  void update(int done, int iterations);
  //! Moves off the bar's line, so that a warning starts on a line of its own
  //! (the next update draws the bar again below it).
  void interrupt();
  //! Erases the bar.
  void finish();

 private:
  int frames_;
  bool drawn_ = false;
  std::chrono::steady_clock::time_point start_;
};

}  // namespace shellmorph::cli
