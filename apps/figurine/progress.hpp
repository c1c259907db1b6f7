// Progress bars on stderr for the long-running commands (drape, tryon, animate).
//
// On a terminal the bar is redrawn in place; when stderr is a pipe or a log file (CI, scripts,
// tests) a redrawn bar would write hundreds of carriage-return frames into the log, so there it
// prints one line per quarter instead: "skirt:38: 50 % (175/350 frames)".
#pragma once

#include <string>

namespace figurine::app {

class ProgressBar {
 public:
  /// `unit` follows the counts, e.g. "frames" (may be empty).
  explicit ProgressBar(std::string unit = "");

  /// Reports `done` of `total` for the stage `label`; a new label starts a new bar. The bar ends
  /// its line when done == total.
  void update(const std::string& label, int done, int total);

  /// Ends a bar left unfinished on a terminal (e.g. before an error message), so the next line
  /// starts on its own line.
  void interrupt();

 private:
  std::string unit_;
  bool terminal_;
  std::string label_;
  int last_quarter_ = -1;
  bool open_ = false;  ///< a terminal bar is drawn without its newline
};

}  // namespace figurine::app
