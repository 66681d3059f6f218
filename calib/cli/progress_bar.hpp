// A text progress bar for long steps of gyrocal (the demo's training).
//
// format_progress_bar is pure. ProgressBar draws onto a stream it does not own: on a terminal it
// redraws one line in place ('\r'); elsewhere (a log, a pipe) it prints a line only when the
// label changes or the bar reaches 100 %, so logs stay short. Not thread-safe: call it from one
// thread.
#pragma once

#include <iosfwd>
#include <string>

namespace gyrogate::calib {

// "[##########----------]  50%": `width` cells of '#' (done) and '-' (to do), then the
// percentage rounded down. fraction is clamped to [0, 1]; width must be >= 1.
[[nodiscard]] std::string format_progress_bar(double fraction, int width);

class ProgressBar {
 public:
  // `out` must outlive the bar. interactive: redraw in place (for a terminal).
  ProgressBar(std::ostream& out, bool interactive, int width = 30);
  ProgressBar(const ProgressBar&) = delete;
  ProgressBar& operator=(const ProgressBar&) = delete;
  ~ProgressBar();  // ends the line if one is open

  // Shows `fraction` done, with what is being done now (`label`) and how far that is (`detail`,
  // shown on a terminal only, e.g. "iteration 40/100").
  void update(double fraction, const std::string& label, const std::string& detail = "");
  // Ends the line of an interactive bar (no-op otherwise).
  void finish();

 private:
  std::ostream& out_;
  bool interactive_;
  int width_;
  std::string last_label_;
  std::size_t last_width_ = 0;  // characters of the last interactive line
  bool line_open_ = false;
  bool completed_ = false;
};

}  // namespace gyrogate::calib
