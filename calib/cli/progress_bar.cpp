#include "calib/cli/progress_bar.hpp"

#include <algorithm>
#include <cmath>
#include <ostream>

namespace gyrogate::calib {

std::string format_progress_bar(double fraction, int width) {
  const double f = std::isnan(fraction) ? 0.0 : std::clamp(fraction, 0.0, 1.0);
  const int cells = std::max(width, 1);
  const int done = static_cast<int>(std::floor(f * cells + 1e-9));
  const int percent = static_cast<int>(std::floor(f * 100.0 + 1e-9));
  std::string bar = "[";
  bar.append(static_cast<std::size_t>(done), '#');
  bar.append(static_cast<std::size_t>(cells - done), '-');
  bar += "] ";
  const std::string p = std::to_string(percent);
  bar.append(3 - std::min<std::size_t>(3, p.size()), ' ');
  return bar + p + "%";
}

ProgressBar::ProgressBar(std::ostream& out, bool interactive, int width)
    : out_(out), interactive_(interactive), width_(width) {}

ProgressBar::~ProgressBar() { finish(); }

void ProgressBar::update(double fraction, const std::string& label, const std::string& detail) {
  if (completed_) return;
  const bool complete = fraction >= 1.0;
  const std::string line = "   " + format_progress_bar(fraction, width_) + "  " + label;
  if (interactive_) {
    const std::string shown = detail.empty() ? line : line + "  " + detail;
    // Pad so that a shorter line fully covers the previous one.
    out_ << '\r' << shown
         << std::string(last_width_ > shown.size() ? last_width_ - shown.size() : 0, ' ')
         << std::flush;
    last_width_ = shown.size();
    line_open_ = true;
  } else if (label != last_label_ || complete) {
    out_ << line << '\n' << std::flush;
  }
  last_label_ = label;
  if (complete) {
    completed_ = true;
    finish();
  }
}

void ProgressBar::finish() {
  if (line_open_) out_ << '\n' << std::flush;
  line_open_ = false;
}

}  // namespace gyrogate::calib
