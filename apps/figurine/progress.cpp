#include "progress.hpp"

#include <unistd.h>

#include <cstdio>
#include <utility>

namespace figurine::app {

ProgressBar::ProgressBar(std::string unit) : unit_(std::move(unit)), terminal_(isatty(STDERR_FILENO) == 1) {}

void ProgressBar::update(const std::string& label, int done, int total) {
  if (label != label_) {
    label_ = label;
    last_quarter_ = -1;
  }
  const bool finished = done >= total;
  const char* space = unit_.empty() ? "" : " ";
  if (terminal_) {
    if (done % 5 != 0 && !finished) return;  // redraw at most every fifth step
    const int width = 30;
    const int filled = total > 0 ? (done < total ? done * width / total : width) : width;
    std::fprintf(stderr, "\r%-20s [%s%s] %4d/%d%s%s", label.c_str(), std::string(static_cast<std::size_t>(filled), '#').c_str(),
                 std::string(static_cast<std::size_t>(width - filled), '.').c_str(), done, total, space, unit_.c_str());
    if (finished) std::fprintf(stderr, "\n");
    open_ = !finished;
    std::fflush(stderr);
    return;
  }
  const int quarter = total > 0 ? (finished ? 4 : done * 4 / total) : 4;
  if (quarter == last_quarter_ || (quarter == 0 && done > 0)) return;
  last_quarter_ = quarter;
  std::fprintf(stderr, "%s: %d %% (%d/%d%s%s)\n", label.c_str(), quarter * 25, done, total, space, unit_.c_str());
  std::fflush(stderr);
}

void ProgressBar::interrupt() {
  if (!open_) return;
  std::fprintf(stderr, "\n");
  std::fflush(stderr);
  open_ = false;
}

}  // namespace figurine::app
