#include "progress.h"

#include <sys/ioctl.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <string>

namespace shellmorph::cli {
namespace {

int terminal_columns() {
  winsize size{};
  if (::ioctl(STDERR_FILENO, TIOCGWINSZ, &size) == 0 && size.ws_col > 0) return size.ws_col;
  return 80;
}

std::string clock_text(double seconds) {
  const long s = static_cast<long>(seconds + 0.5);
  char text[32];
  if (s >= 3600)
    std::snprintf(text, sizeof text, "%ld:%02ld:%02ld", s / 3600, s / 60 % 60, s % 60);
  else
    std::snprintf(text, sizeof text, "%ld:%02ld", s / 60, s % 60);
  return text;
}

}  // namespace

ProgressBar::ProgressBar(int frames)
    : frames_(std::max(frames, 1)), start_(std::chrono::steady_clock::now()) {}

void ProgressBar::update(int done, int iterations) {
  const double elapsed =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  const double eta = done > 0 ? elapsed / done * (frames_ - done) : 0;
  char tail[160];
  std::snprintf(tail, sizeof tail, " frame %d of %d  %d iterations  elapsed %s  ETA %s", done,
                frames_, iterations, clock_text(elapsed).c_str(),
                done > 0 ? clock_text(eta).c_str() : "?");
  const int columns = terminal_columns() - 1;  // the last column would wrap on some terminals
  const int width = std::min(40, columns - static_cast<int>(std::string(tail).size()) - 2);
  std::string line;
  if (width >= 5) {
    const int filled = width * done / frames_;
    line = "[" + std::string(filled, '#') + std::string(width - filled, '.') + "]";
  }
  line += tail;
  if (static_cast<int>(line.size()) > columns) line.resize(std::max(columns, 0));
  std::fprintf(stderr, "\r%s\033[K", line.c_str());
  std::fflush(stderr);
  drawn_ = true;
}

void ProgressBar::interrupt() {
  if (drawn_) std::fprintf(stderr, "\r\033[K");
  drawn_ = false;
}

void ProgressBar::finish() { interrupt(); }

}  // namespace shellmorph::cli
